// Contact-law registry.
//
// To add a contact model:
//   1. write src/contact/<law>.h (and a .cc, listed in libs/dem/CMakeLists.txt, for what is
//      not inline) with a value type that has
//        static constexpr const char* kName;                 // the spec's contact_model
//        static constexpr std::array<LawParameter, N> kParameters;  // name, unit, range,
//                                      // default or required, mixing rule, coefficient slot
//        static constexpr LawTraits kTraits;                 // history kept, cohesive
//        static void SetUp(const ResolvedInteraction&, ContactCoefficients&);  // derive slots
//        static double InteractionRange(const ContactCoefficients&, double max_radius);
//        static double TimeScale(const ContactCoefficients&, const SmallestSphere&,
//                                const SmallestSphere&);  // automatic dt = fraction * this
//        static double ContactDuration(const ContactCoefficients&, double effective_radius,
//                                      double effective_mass, double impact_speed);
//        static bool Evaluate(const ContactGeometry&, const ContactCoefficients&,
//                             ContactState&, ContactForces&);      // false: not touching
//      (reuse MindlinTangentialForce / ConstantDirectionalRollingTorque from contact.h);
//      optionally, for the force loop's vectorised path of one-law runs (every law here has
//      one), write the arithmetic once as a template over the number type (contact/<law>_law.h)
//      that Evaluate instantiates for doubles, and add
//        static void EvaluateBatch(ContactBatch&);
//        static void GatherBatchCoefficients(const ContactCoefficients&, ContactBatch&,
//                                            std::size_t contact);  // per-contact inputs
//      with the law's adapter in batch_kernel_body.cc and its pointer in BatchKernel
//      (batch_kernel.h); without EvaluateBatch the force loop calls Evaluate per pair;
//   2. append the type to ContactLaws below (one row).
// The spec (PairParams.parameters), its validation (MaterialTable::Create, against
// kParameters), the mixing rules of unlike pairs, the time step and the force loop (through
// DispatchContactLaw) are not edited. Names are resolved at setup; an unknown name or
// parameter is refused, never defaulted.
#ifndef BLENDSIM_DEM_SRC_CONTACT_REGISTRY_H_
#define BLENDSIM_DEM_SRC_CONTACT_REGISTRY_H_

#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <tuple>
#include <utility>

#include "blendsim/dem/materials.h"
#include "contact/hertz_mindlin.h"
#include "contact/hertz_mindlin_jkr.h"
#include "contact/linear_spring_dashpot.h"

namespace blendsim::dem::internal {

template <typename... Laws>
struct LawList {
  static constexpr int kCount = sizeof...(Laws);
};

using ContactLaws = LawList<HertzMindlin,          // 0
                            HertzMindlinJkr,       // 1
                            LinearSpringDashpot>;  // 2

namespace registry_detail {
template <int I, typename F, typename First, typename... Rest>
inline decltype(auto) Dispatch(int model, F&& f, LawList<First, Rest...>*) {
  if constexpr (sizeof...(Rest) == 0) {
    return f(First{});
  } else {
    if (model == I) return f(First{});
    return Dispatch<I + 1>(model, std::forward<F>(f), static_cast<LawList<Rest...>*>(nullptr));
  }
}
template <typename... Laws>
constexpr const char* NameAt(int model, LawList<Laws...>*) {
  const char* names[] = {Laws::kName...};
  return names[model];
}
}  // namespace registry_detail

template <int I, typename L>
struct LawAtImpl;
template <int I, typename... Laws>
struct LawAtImpl<I, LawList<Laws...>> {
  using type = std::tuple_element_t<I, std::tuple<Laws...>>;
};
// The law type with registry index I.
template <int I>
using LawAt = typename LawAtImpl<I, ContactLaws>::type;

// Calls f(Law{}) for the law with index `model` (0 <= model < ContactLaws::kCount).
template <typename F>
inline decltype(auto) DispatchContactLaw(int model, F&& f) {
  return registry_detail::Dispatch<0>(model, std::forward<F>(f),
                                      static_cast<ContactLaws*>(nullptr));
}

inline const char* ContactLawName(int model) {
  return registry_detail::NameAt(model, static_cast<ContactLaws*>(nullptr));
}

std::optional<int> FindContactLaw(std::string_view name);

// What a law declares, at run time (MaterialTable's validation and mixing, the fingerprint).
struct LawDescription {
  const char* name = "";
  std::span<const LawParameter> parameters;
  LawTraits traits;
  bool has_slot_parameters = false;  // a parameter lives in ContactCoefficients::law
};
const LawDescription& ContactLawDescription(int model);

// The coefficients of a resolved pair (all but coulomb_damping, a run option), into `c` as
// zero-initialised by the caller: the padding bytes are part of the checkpoint fingerprint.
void SetUpContactCoefficients(const ResolvedInteraction& r, ContactCoefficients& c);

namespace registry_detail {
template <typename Law>
constexpr bool SlotsValid() {
  for (const LawParameter& p : Law::kParameters) {
    if (p.slot != kSurfaceEnergySlot && (p.slot < 0 || p.slot >= kLawSlots)) return false;
  }
  return true;
}
template <typename... Laws>
constexpr bool AllValid(LawList<Laws...>*) {
  return (SlotsValid<Laws>() && ...) && ((ContactState::HistoryBytes(Laws::kTraits.history) <=
                                          int{offsetof(ContactState, flags)}) &&
                                         ...);
}
}  // namespace registry_detail
// A parameter outside the slots, or history that ContactState does not hold, fails here: raise
// kLawSlots, or add the field to ContactState (and the checkpoint's version).
static_assert(registry_detail::AllValid(static_cast<ContactLaws*>(nullptr)));

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONTACT_REGISTRY_H_
