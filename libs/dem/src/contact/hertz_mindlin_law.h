// Hertz-Mindlin (no slip) with viscous damping and rolling friction, written once over the
// number policy N (numbers.h): HertzMindlin::Evaluate (hertz_mindlin.h) instantiates it for
// doubles, the batch kernel (batch_kernel_body.cc) for each variant's vector lanes, so both
// give the same bits. The equations and their sources are in hertz_mindlin.h.
#ifndef BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_LAW_H_
#define BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_LAW_H_

#include "contact/contact.h"
#include "contact/numbers.h"
#include "contact/particle_pair.h"

namespace blendsim::dem::internal::law {

// A pair's coefficients (ContactCoefficients' fields that the law reads), one per lane.
template <typename N>
struct HertzMindlinCoefficients {
  using Real = typename N::Real;
  Real youngs = {};                    // E* [Pa]
  Real shear = {};                     // G* [Pa]
  Real damping = {};                   // -2 sqrt(5/6) beta >= 0
  Real friction = {};                  // mu_s
  Real rolling = {};                   // mu_r
  Real tangential_damping_ratio = {};  // sqrt(S_t / S_n)
  Real coulomb_damping = {};           // 1: total-force Coulomb cap, 0: elastic
};

// The Hertz family's forces around an elastic normal force (Hertz's, or JKR's) and the load of
// friction and rolling: F_n = elastic - c_n v_n, c_n = damping sqrt(S_n m*); F_t Mindlin with
// stiffness S_t, c_t = c_n tangential_damping_ratio, capped by mu_s CoulombLoad(load, c_n, v_n);
// the rolling torque with `load`. `spring` is updated.
template <typename N>
inline ContactForcesOf<N> HertzFamilyForces(const ContactGeometryOf<N>& g,
                                            const HertzMindlinCoefficients<N>& c,
                                            const typename N::Real& elastic,
                                            const typename N::Real& load,
                                            const typename N::Real& sn, const typename N::Real& st,
                                            typename N::Vec& spring) {
  using Real = typename N::Real;
  const Real vn = Dot(g.relative_velocity, g.normal);
  const Real cn = c.damping * N::Sqrt(sn * g.effective_mass);
  const Real limit = c.friction * CoulombLoad<N>(c.coulomb_damping, load, cn, vn);
  ContactForcesOf<N> out;
  out.normal_force = elastic - cn * vn;
  out.tangential_force =
      MindlinTangentialForce<N>(g, st, cn * c.tangential_damping_ratio, limit, spring);
  out.rolling_torque =
      ConstantDirectionalRollingTorque<N>(g, c.rolling, load, out.tangential_force);
  return out;
}

// The forces of a touching contact (overlap > 0; the caller decides where it is not) and its
// new tangential spring: HertzFamilyForces with
//   elastic = load = 4/3 E* sqrt(R*) d^1.5, S_n = 2 E* sqrt(R* d), S_t = 8 G* sqrt(R* d).
template <typename N>
inline ContactForcesOf<N> HertzMindlinForces(const ContactGeometryOf<N>& g,
                                             const HertzMindlinCoefficients<N>& c,
                                             typename N::Vec& spring) {
  using Real = typename N::Real;
  const Real overlap = g.overlap;
  const Real sqrt_rd = N::Sqrt(g.effective_radius * overlap);
  const Real elastic = (4.0 / 3.0) * c.youngs * sqrt_rd * overlap;
  const Real sn = 2.0 * c.youngs * sqrt_rd;
  const Real st = 8.0 * c.shear * sqrt_rd;
  return HertzFamilyForces<N>(g, c, elastic, elastic, sn, st, spring);
}

// Hertz-Mindlin on a particle pair as the batch kernel evaluates it, every lane at once:
// `touching` where overlap > 0; elsewhere the law runs on an overlap of 1 (its square roots stay
// finite) and the caller drops the lane. `spring` is updated where touching.
template <typename N>
inline PairResult<N> HertzMindlinPair(const ParticlePair<N>& pair,
                                      const HertzMindlinCoefficients<N>& c,
                                      const typename N::Real& dt, typename N::Vec& spring) {
  const typename N::Real zero = N::Splat(0.0), one = N::Splat(1.0);
  PairContact<N> contact = PairContactGeometry<N>(pair, dt);
  PairResult<N> out;
  out.touching = contact.geometry.overlap > zero;
  contact.geometry.overlap = out.touching ? contact.geometry.overlap : one;
  const ContactForcesOf<N> forces = HertzMindlinForces<N>(contact.geometry, c, spring);
  out.terms = PairAccumulationTerms<N>(contact, forces);
  return out;
}

}  // namespace blendsim::dem::internal::law

#endif  // BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_LAW_H_
