// Hertz-Mindlin (no slip) with viscous damping and rolling friction, as EDEM and LIGGGHTS
// ("hertz tangential history rolling_friction cdt") define it:
//   F_n = 4/3 E* sqrt(R*) delta^(3/2) - 2 sqrt(5/6) beta sqrt(S_n m*) v_n,
//   S_n = 2 E* sqrt(R* delta), S_t = 8 G* sqrt(R* delta), tangential damping likewise with S_t,
//   beta = ln e / sqrt(ln^2 e + pi^2).
// Conventions (docs/dem.md): the damped normal force is not clamped (it may turn slightly
// attractive at the end of unloading; clamping it would raise the restitution well above the
// requested value for small e). Friction is capped by mu_s max(F_n, 0), the total normal force
// (LIGGGHTS), or with SimulationOptions::CoulombCap::kElasticNormalForce by mu_s times the
// elastic force 4/3 E* sqrt(R*) delta^(3/2). The rolling torque's load is the elastic force
// under both (LIGGGHTS rolling_model_cdt.h: kn deltan).
#ifndef BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_H_
#define BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_H_

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "blendsim/dem/simulation.h"
#include "contact/contact.h"
#include "contact/hertz_mindlin_law.h"
#include "contact/numbers.h"

namespace blendsim::dem::internal {

struct HertzMindlin {
  static constexpr const char* kName = "hertz_mindlin";
  // No parameters of its own: its coefficients are the material moduli and the pair's
  // restitution, friction and rolling friction (ContactCoefficients' fields before `law`).
  static constexpr std::array<LawParameter, 0> kParameters = {};
  static constexpr LawTraits kTraits = {.history = ContactState::kHistoryTangentialSpring};

  static void SetUp(const ResolvedInteraction&, ContactCoefficients&) {}

  // Non-cohesive: acts only in compression.
  static double InteractionRange(const ContactCoefficients&, double) { return 0.0; }

  // The automatic time step's scale: the Rayleigh time of the smaller sphere of either side.
  static double TimeScale(const ContactCoefficients&, const SmallestSphere& a,
                          const SmallestSphere& b) {
    double t = std::numeric_limits<double>::infinity();
    for (const SmallestSphere& s : {a, b}) {
      if (!std::isfinite(s.radius)) continue;
      t = std::min(t, RayleighTime(s.radius, s.density, s.shear_modulus, s.poisson_ratio));
    }
    return t;
  }

  // Duration of an elastic impact at `impact_speed` [m/s] (Hertz, Johnson sec. 11.4).
  static double ContactDuration(const ContactCoefficients& c, double effective_radius,
                                double effective_mass, double impact_speed) {
    return HertzContactDuration(effective_radius, effective_mass, c.youngs, impact_speed);
  }

  // The force loop's vectorised path for a batch of particle pairs: law::HertzMindlinPair
  // (hertz_mindlin_law.h, the same template as Evaluate) on vector lanes, in the variant for
  // this CPU (batch_kernel.h).
  static void EvaluateBatch(ContactBatch& batch);
  // The coefficients EvaluateBatch reads per contact (batch.uniform false), of contact k.
  static void GatherBatchCoefficients(const ContactCoefficients& c, ContactBatch& batch,
                                      std::size_t k) {
    batch[ContactBatch::kYoungs][k] = c.youngs;
    batch[ContactBatch::kShear][k] = c.shear;
    batch[ContactBatch::kDamping][k] = c.damping;
    batch[ContactBatch::kFriction][k] = c.friction;
    batch[ContactBatch::kRolling][k] = c.rolling;
    batch[ContactBatch::kTangentialDamping][k] = c.tangential_damping_ratio;
  }

  // law::HertzMindlinForces for doubles. Returns false when the bodies do not touch (the
  // caller clears the state).
  static bool Evaluate(const ContactGeometry& g, const ContactCoefficients& c, ContactState& state,
                       ContactForces& out) {
    if (g.overlap <= 0.0) return false;
    out = law::HertzMindlinForces<ScalarNumbers>(g, Coefficients(c), state.tangential_spring);
    state.flags |= ContactState::kInContact;
    return true;
  }

  static law::HertzMindlinCoefficients<ScalarNumbers> Coefficients(const ContactCoefficients& c) {
    return {.youngs = c.youngs,
            .shear = c.shear,
            .damping = c.damping,
            .friction = c.friction,
            .rolling = c.rolling,
            .tangential_damping_ratio = c.tangential_damping_ratio,
            .coulomb_damping = c.coulomb_damping};
  }
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_H_
