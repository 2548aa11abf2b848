// Hertz-Mindlin with JKR cohesion, the commercial ("EDEM") form:
//   F_JKR = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^(3/2),
//   delta = a^2 / R* - 2 sqrt(pi gamma a / E*),
// gamma the surface energy (work of adhesion 2 gamma), so the pull-off force is
// F_c = 3 pi gamma R*. A contact forms on touch (delta >= 0) and persists in tension until
// delta < delta_c = -3 a_c^2 / R*, a_c = (pi gamma R*^2 / (4 E*))^(1/3).
// Damping as Hertz-Mindlin with S_n = 2 E* a; S_t = 8 G* a. The load of friction and rolling is
// the Thornton-Yin load F_JKR + 2 F_c (>= F_c > 0), so a cohesive contact keeps friction in
// tension; with the total-force Coulomb cap (the default) friction's load also takes the
// damping force, max(F_JKR + 2 F_c - c_n v_n, 0), as hertz_mindlin's does. With gamma = 0 this
// reduces exactly to hertz_mindlin under either cap. Written once in hertz_mindlin_jkr_law.h,
// for Evaluate and for the batch kernel.
#ifndef BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_JKR_H_
#define BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_JKR_H_

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "blendsim/dem/materials.h"
#include "contact/contact.h"
#include "contact/hertz_mindlin.h"
#include "contact/hertz_mindlin_jkr_law.h"
#include "contact/numbers.h"

namespace blendsim::dem::internal {

struct HertzMindlinJkr {
  static constexpr const char* kName = "hertz_mindlin_jkr";
  // The surface energy is the pair's surface_energy_j_m2 field (kSurfaceEnergySlot): a pair may
  // give it there or as this parameter; unset, the materials' values mix by the geometric mean.
  static constexpr std::array<LawParameter, 1> kParameters = {{
      {.name = "surface_energy_j_m2",
       .unit = "J/m^2",
       .min = 0.0,
       .min_inclusive = true,
       .max = std::numeric_limits<double>::infinity(),
       .default_value = 0.0,
       .mixing = MixingRule::kGeometricMean,
       .slot = kSurfaceEnergySlot},
  }};
  // With gamma = 0 it is hertz_mindlin, so a pair of a JKR and a hertz_mindlin material is JKR.
  static constexpr LawTraits kTraits = {
      .history = ContactState::kHistoryTangentialSpring | ContactState::kHistoryContactRadius,
      .cohesive = true,
      .cohesion_free_form = HertzMindlin::kName};

  static void SetUp(const ResolvedInteraction&, ContactCoefficients&) {}

  // Tensile range for the largest effective radius that can occur.
  static double InteractionRange(const ContactCoefficients& c, double max_effective_radius) {
    return law::JkrSeparationRange<ScalarNumbers>(max_effective_radius, c.youngs, c.surface_energy);
  }

  // As hertz_mindlin's (the cohesion does not shorten the stable step).
  static double TimeScale(const ContactCoefficients& c, const SmallestSphere& a,
                          const SmallestSphere& b) {
    return HertzMindlin::TimeScale(c, a, b);
  }
  static double ContactDuration(const ContactCoefficients& c, double effective_radius,
                                double effective_mass, double impact_speed) {
    return HertzMindlin::ContactDuration(c, effective_radius, effective_mass, impact_speed);
  }

  // The force loop's vectorised path for a batch of particle pairs: law::JkrPair
  // (hertz_mindlin_jkr_law.h, the same template as Evaluate) on vector lanes, in the variant
  // for this CPU (batch_kernel.h). The batch carries the contact radius and the active flag.
  static void EvaluateBatch(ContactBatch& batch);
  // The coefficients EvaluateBatch reads per contact (batch.uniform false), of contact k.
  static void GatherBatchCoefficients(const ContactCoefficients& c, ContactBatch& batch,
                                      std::size_t k) {
    HertzMindlin::GatherBatchCoefficients(c, batch, k);
    batch[ContactBatch::kSurfaceEnergy][k] = c.surface_energy;
  }

  // law::JkrForces for doubles where law::JkrInContact holds; else returns false (the caller
  // clears the state). The contact radius is kept as a float (ContactState).
  static bool Evaluate(const ContactGeometry& g, const ContactCoefficients& c, ContactState& state,
                       ContactForces& out) {
    const law::JkrCoefficients<ScalarNumbers> k = Coefficients(c);
    if (!law::JkrInContact<ScalarNumbers>(state.active(), g.overlap, g.effective_radius, k)) {
      return false;
    }
    double a = static_cast<double>(state.contact_radius);
    out = law::JkrForces<ScalarNumbers>(true, g, k, state.tangential_spring, a);
    state.contact_radius = static_cast<float>(a);
    state.flags |= ContactState::kInContact;
    return true;
  }

  static law::JkrCoefficients<ScalarNumbers> Coefficients(const ContactCoefficients& c) {
    return {.hertz = HertzMindlin::Coefficients(c), .surface_energy = c.surface_energy};
  }
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_JKR_H_
