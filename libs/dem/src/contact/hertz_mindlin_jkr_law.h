// Hertz-Mindlin with JKR cohesion, written once over the number policy N (numbers.h):
// HertzMindlinJkr::Evaluate (hertz_mindlin_jkr.h) instantiates it for doubles, the batch kernel
// (batch_kernel_body.cc) for each variant's vector lanes, so both give the same bits. The
// equations and their sources are in hertz_mindlin_jkr.h. The contact radius's Newton iteration
// runs per lane: a lane that has converged keeps its value (selects) while the others iterate.
#ifndef BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_JKR_LAW_H_
#define BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_JKR_LAW_H_

#include <cmath>

#include "contact/contact.h"
#include "contact/hertz_mindlin_law.h"
#include "contact/numbers.h"
#include "contact/particle_pair.h"

namespace blendsim::dem::internal::law {

// A pair's coefficients, one per lane: Hertz-Mindlin's and the surface energy.
template <typename N>
struct JkrCoefficients {
  HertzMindlinCoefficients<N> hertz;
  typename N::Real surface_energy = {};  // gamma [J/m^2]
};

// |delta_c| = 3 a_c^2 / R*, a_c = (pi gamma R*^2 / (4 E*))^(1/3); 0 where gamma <= 0.
template <typename N>
inline typename N::Real JkrSeparationRange(const typename N::Real& effective_radius,
                                           const typename N::Real& youngs,
                                           const typename N::Real& surface_energy) {
  using Real = typename N::Real;
  const Real r = effective_radius;
  const Real ac = N::Cbrt(M_PI * surface_energy * r * r / (4.0 * youngs));
  return surface_energy <= N::Splat(0.0) ? N::Splat(0.0) : 3.0 * ac * ac / r;
}

// JKR contact radius a(delta) on the stable branch (a >= a_c) for gamma > 0; delta >= delta_c
// required. Newton on s = sqrt(a): f(s) = s^4/R - 2 k s - delta, k = sqrt(pi gamma / E*); f is
// convex, so iterates started right of the root decrease monotonically to it (at most 60 steps,
// until a step is below 1e-13 s). `warm_start_radius` > 0: the last step's a, the start when it
// lies right of the root. Lanes outside `solve` keep their start (the caller drops them).
template <typename N>
inline typename N::Real JkrNewtonContactRadius(const typename N::Mask& solve,
                                               const typename N::Real& overlap,
                                               const typename N::Real& effective_radius,
                                               const typename N::Real& youngs,
                                               const typename N::Real& surface_energy,
                                               const typename N::Real& warm_start_radius) {
  using Real = typename N::Real;
  using Mask = typename N::Mask;
  const Real zero = N::Splat(0.0);
  const Real r = effective_radius;
  const Real k = N::Sqrt(M_PI * surface_energy / youngs);
  auto f = [&](const Real& s) { return s * s * s * s / r - 2.0 * k * s - overlap; };
  // Upper bound: s^4/R >= 2|delta| and s^3 >= 4 R k give f(s) >= 0.
  const Real s_delta = N::Sqrt(N::Sqrt(2.0 * r * N::Abs(overlap)));
  const Real s_k = N::Cbrt(4.0 * r * k);
  Real s = s_delta < s_k ? s_k : s_delta;  // std::max(s_delta, s_k)
  const Real sw = N::Sqrt(warm_start_radius) * 1.0001;
  const Mask warm = (warm_start_radius > zero) && (sw < s) && (f(sw) >= zero);
  s = warm ? sw : s;
  // Stable-branch lower bound: s_c^3 = R k / 2 (where f' = 0).
  const Real s_c = N::Cbrt(0.5 * r * k);
  Mask run = solve;
  for (int it = 0; it < 60 && N::Any(run); ++it) {
    const Real fp = 4.0 * s * s * s / r - 2.0 * k;
    run = run && !(fp <= zero);
    const Real step = f(s) / fp;
    const Real next = s - step;
    const Mask below = next < s_c;
    s = run ? (below ? s_c : next) : s;
    run = run && !below && !(N::Abs(step) <= 1e-13 * next);
  }
  return s * s;
}

// The contact radius for any gamma >= 0: JkrNewtonContactRadius, or for gamma = 0 Hertz's
// a = sqrt(R* max(delta, 0)).
template <typename N>
inline typename N::Real JkrContactRadius(const typename N::Mask& solve,
                                         const typename N::Real& overlap,
                                         const typename N::Real& effective_radius,
                                         const typename N::Real& youngs,
                                         const typename N::Real& surface_energy,
                                         const typename N::Real& warm_start_radius) {
  const typename N::Real zero = N::Splat(0.0);
  const auto cohesive = surface_energy > zero;
  // On scalars only the side taken is computed (numbers.h).
  return cohesive ? JkrNewtonContactRadius<N>(solve && cohesive, overlap, effective_radius, youngs,
                                              surface_energy, warm_start_radius)
                  : N::Sqrt(effective_radius * (overlap < zero ? zero : overlap));
}

// Whether the contact acts: a new one (not `active` at the last evaluation) from touch
// (delta >= 0), an active one with gamma > 0 until delta < -delta_c, one with gamma = 0 while
// delta > 0.
template <typename N>
inline typename N::Mask JkrInContact(const typename N::Mask& active,
                                     const typename N::Real& overlap,
                                     const typename N::Real& effective_radius,
                                     const JkrCoefficients<N>& c) {
  using Real = typename N::Real;
  const Real zero = N::Splat(0.0);
  const auto cohesive = active && (c.surface_energy > zero);
  // On scalars the range is computed only where it counts (numbers.h).
  const Real range =
      cohesive ? JkrSeparationRange<N>(effective_radius, c.hertz.youngs, c.surface_energy) : zero;
  return cohesive ? !(overlap < -range) : (active ? !(overlap <= zero) : !(overlap < zero));
}

// The forces of an acting contact (JkrInContact; lanes outside `acting` only keep their
// history) and its new tangential spring and contact radius a (`contact_radius`: the last
// step's a as the Newton start, 0 for none):
//   HertzFamilyForces with elastic = F_JKR = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^1.5,
//   load = F_JKR + 2 F_c (F_c = 3 pi gamma R*), S_n = 2 E* a, S_t = 8 G* a.
template <typename N>
inline ContactForcesOf<N> JkrForces(const typename N::Mask& acting, const ContactGeometryOf<N>& g,
                                    const JkrCoefficients<N>& c, typename N::Vec& spring,
                                    typename N::Real& contact_radius) {
  using Real = typename N::Real;
  const HertzMindlinCoefficients<N>& h = c.hertz;
  const Real r = g.effective_radius;
  const Real a =
      JkrContactRadius<N>(acting, g.overlap, r, h.youngs, c.surface_energy, contact_radius);
  contact_radius = a;
  const Real a32 = a * N::Sqrt(a);
  const Real jkr = 4.0 * h.youngs * a * a * a / (3.0 * r) -
                   4.0 * N::Sqrt(M_PI * c.surface_energy * h.youngs) * a32;
  const Real sn = 2.0 * h.youngs * a;
  const Real load = jkr + 2.0 * (3.0 * M_PI * c.surface_energy * r);
  const Real st = 8.0 * h.shear * a;
  return HertzFamilyForces<N>(g, h, jkr, load, sn, st, spring);
}

// The law on a particle pair as the batch kernel evaluates it, every lane at once: `touching`
// where the contact acts (JkrInContact with `active`, the pair's last state); `spring` and
// `contact_radius` are updated there. `lanes`: the lanes that hold a contact (the Newton
// iteration ignores the others).
template <typename N>
inline PairResult<N> JkrPair(const ParticlePair<N>& pair, const JkrCoefficients<N>& c,
                             const typename N::Real& dt, const typename N::Mask& lanes,
                             const typename N::Mask& active, typename N::Vec& spring,
                             typename N::Real& contact_radius) {
  const PairContact<N> contact = PairContactGeometry<N>(pair, dt);
  const ContactGeometryOf<N>& g = contact.geometry;
  PairResult<N> out;
  out.touching = JkrInContact<N>(active, g.overlap, g.effective_radius, c);
  out.terms = PairAccumulationTerms<N>(
      contact, JkrForces<N>(out.touching && lanes, g, c, spring, contact_radius));
  return out;
}

}  // namespace blendsim::dem::internal::law

#endif  // BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_JKR_LAW_H_
