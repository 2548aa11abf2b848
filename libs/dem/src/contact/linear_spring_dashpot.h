// Linear spring-dashpot with Coulomb friction (Cundall & Strack 1979, Geotechnique 29:47-65),
// as LIGGGHTS' `model hooke/stiffness tangential history` and LAMMPS' `gran/hooke/history`
// define it, with the stiffness given per pair:
//   F_n = k_n delta - c_n v_n,  c_n = 2 zeta sqrt(k_n m*),  zeta = -ln e / sqrt(ln^2 e + pi^2)
//   (the damped linear oscillator's closed form: e = exp(-pi zeta / sqrt(1 - zeta^2)));
//   F_t = -k_t xi - c_t v_t, k_t = ratio k_n, c_t = 2 zeta sqrt(k_t m*), incremental xi rotated
//   into the tangent plane, |F_t| <= mu_s F_load with the run's Coulomb cap (load k_n delta, or
//   with the total-force cap max(F_n, 0)), as hertz_mindlin's;
//   rolling: the constant directional torque with load k_n delta.
// The stiffness does not depend on the overlap, so a normal impact lasts
// t_c = pi / sqrt(k_n / m* - (c_n / 2 m*)^2) and rebounds with e at any speed (unlike Hertz).
// The damped normal force is not clamped (docs/dem.md), which keeps the restitution exactly e.
// Written once in linear_spring_dashpot_law.h, for Evaluate and for the batch kernel.
#ifndef BLENDSIM_DEM_SRC_CONTACT_LINEAR_SPRING_DASHPOT_H_
#define BLENDSIM_DEM_SRC_CONTACT_LINEAR_SPRING_DASHPOT_H_

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "blendsim/dem/materials.h"
#include "contact/contact.h"
#include "contact/linear_spring_dashpot_law.h"
#include "contact/numbers.h"

namespace blendsim::dem::internal {

struct LinearSpringDashpot {
  static constexpr const char* kName = "linear_spring_dashpot";

  // ContactCoefficients::law slots: the two parameters, then what SetUp derives.
  enum Slot : int {
    kNormalStiffness,      // k_n [N/m]
    kStiffnessRatio,       // k_t / k_n [-]
    kTangentialStiffness,  // k_t [N/m]
    kDampingFactor,        // 2 zeta [-]: c = 2 zeta sqrt(k m*)
  };
  static_assert(kDampingFactor < kLawSlots);

  // k_t / k_n defaults to 2/7: LAMMPS gran/hooke/history's default (Kt = NULL) after Silbert et
  // al. 2001 (Phys. Rev. E 64, 051302), for which the tangential oscillation of a solid sphere
  // (effective mass 2/7 m*) has the period of the normal one. LIGGGHTS `model hooke` uses
  // k_t = k_n unless `ktToKnUser on` (2/7); give 1 to match it.
  static constexpr std::array<LawParameter, 2> kParameters = {{
      {.name = "normal_stiffness_n_m",
       .unit = "N/m",
       .min = 0.0,
       .max = 1e9,
       .required = true,
       .mixing = MixingRule::kHarmonicMean,
       .slot = kNormalStiffness},
      {.name = "tangential_stiffness_ratio",
       .unit = "-",
       .min = 0.0,
       .max = 2.0,
       .default_value = 2.0 / 7.0,
       .mixing = MixingRule::kArithmeticMean,
       .slot = kStiffnessRatio},
  }};
  static constexpr LawTraits kTraits = {.history = ContactState::kHistoryTangentialSpring};

  static void SetUp(const ResolvedInteraction& r, ContactCoefficients& c) {
    c.law[kTangentialStiffness] = c.law[kStiffnessRatio] * c.law[kNormalStiffness];
    c.law[kDampingFactor] = -2.0 * r.damping_beta;  // beta = ln e / sqrt(ln^2 e + pi^2) = -zeta
  }

  static double InteractionRange(const ContactCoefficients&, double) { return 0.0; }

  // t_c = pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m*); any radius and speed.
  static double ContactDuration(const ContactCoefficients& c, double, double effective_mass,
                                double) {
    const double zeta = 0.5 * c.law[kDampingFactor];
    return M_PI / std::sqrt(c.law[kNormalStiffness] / effective_mass * (1.0 - zeta * zeta));
  }

  // The automatic time step's scale: t_c / 10 of the two smallest spheres (one of them alone
  // when the other side has no particles, as against a wall), so the default fraction 0.2 gives
  // 50 steps per contact; velocity Verlet is stable up to 2 / omega_0 = 0.64 t_c.
  static constexpr double kTimeScalesPerContact = 10.0;
  static double TimeScale(const ContactCoefficients& c, const SmallestSphere& a,
                          const SmallestSphere& b) {
    const double ma = std::isfinite(a.radius) ? a.Mass() : 0.0;
    const double mb = std::isfinite(b.radius) ? b.Mass() : 0.0;
    if (ma == 0.0 && mb == 0.0) return std::numeric_limits<double>::infinity();
    const double m = ma > 0.0 && mb > 0.0 ? ma * mb / (ma + mb) : ma + mb;
    return ContactDuration(c, 0.0, m, 0.0) / kTimeScalesPerContact;
  }

  // The force loop's vectorised path for a batch of particle pairs: law::LinearSpringDashpotPair
  // (linear_spring_dashpot_law.h, the same template as Evaluate) on vector lanes, in the
  // variant for this CPU (batch_kernel.h).
  static void EvaluateBatch(ContactBatch& batch);
  // The coefficients EvaluateBatch reads per contact (batch.uniform false), of contact k.
  static void GatherBatchCoefficients(const ContactCoefficients& c, ContactBatch& batch,
                                      std::size_t k) {
    for (const int slot : {kNormalStiffness, kTangentialStiffness, kDampingFactor}) {
      batch[ContactBatch::LawField(slot)][k] = c.law[slot];
    }
    batch[ContactBatch::kFriction][k] = c.friction;
    batch[ContactBatch::kRolling][k] = c.rolling;
  }

  // law::LinearSpringDashpotForces for doubles. Returns false when the bodies do not touch (the
  // caller clears the state).
  static bool Evaluate(const ContactGeometry& g, const ContactCoefficients& c, ContactState& state,
                       ContactForces& out) {
    if (g.overlap <= 0.0) return false;
    out =
        law::LinearSpringDashpotForces<ScalarNumbers>(g, Coefficients(c), state.tangential_spring);
    state.flags |= ContactState::kInContact;
    return true;
  }

  static law::LinearSpringDashpotCoefficients<ScalarNumbers> Coefficients(
      const ContactCoefficients& c) {
    return {.normal_stiffness = c.law[kNormalStiffness],
            .tangential_stiffness = c.law[kTangentialStiffness],
            .damping_factor = c.law[kDampingFactor],
            .friction = c.friction,
            .rolling = c.rolling,
            .coulomb_damping = c.coulomb_damping};
  }
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONTACT_LINEAR_SPRING_DASHPOT_H_
