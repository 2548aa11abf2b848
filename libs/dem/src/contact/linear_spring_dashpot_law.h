// The linear spring-dashpot with Coulomb friction, written once over the number policy N
// (numbers.h): LinearSpringDashpot::Evaluate (linear_spring_dashpot.h) instantiates it for
// doubles, the batch kernel (batch_kernel_body.cc) for each variant's vector lanes, so both
// give the same bits. The equations and their sources are in linear_spring_dashpot.h.
#ifndef BLENDSIM_DEM_SRC_CONTACT_LINEAR_SPRING_DASHPOT_LAW_H_
#define BLENDSIM_DEM_SRC_CONTACT_LINEAR_SPRING_DASHPOT_LAW_H_

#include "contact/contact.h"
#include "contact/numbers.h"
#include "contact/particle_pair.h"

namespace blendsim::dem::internal::law {

// A pair's coefficients (what LinearSpringDashpot::SetUp leaves in ContactCoefficients), one
// per lane.
template <typename N>
struct LinearSpringDashpotCoefficients {
  using Real = typename N::Real;
  Real normal_stiffness = {};      // k_n [N/m]
  Real tangential_stiffness = {};  // k_t [N/m]
  Real damping_factor = {};        // 2 zeta [-]: c = 2 zeta sqrt(k m*)
  Real friction = {};              // mu_s
  Real rolling = {};               // mu_r
  Real coulomb_damping = {};       // 1: total-force Coulomb cap, 0: elastic
};

// The forces of a touching contact (overlap > 0; the caller decides where it is not) and its
// new tangential spring:
//   F_n = k_n delta - c_n v_n, c_n = 2 zeta sqrt(k_n m*);
//   F_t Mindlin-style with k_t, c_t = 2 zeta sqrt(k_t m*), capped by
//   mu_s CoulombLoad(k_n delta, c_n, v_n);
//   rolling torque with the elastic force as its load.
template <typename N>
inline ContactForcesOf<N> LinearSpringDashpotForces(const ContactGeometryOf<N>& g,
                                                    const LinearSpringDashpotCoefficients<N>& c,
                                                    typename N::Vec& spring) {
  using Real = typename N::Real;
  const Real elastic = c.normal_stiffness * g.overlap;
  const Real vn = Dot(g.relative_velocity, g.normal);
  const Real cn = c.damping_factor * N::Sqrt(c.normal_stiffness * g.effective_mass);
  const Real ct = c.damping_factor * N::Sqrt(c.tangential_stiffness * g.effective_mass);
  const Real limit = c.friction * CoulombLoad<N>(c.coulomb_damping, elastic, cn, vn);
  ContactForcesOf<N> out;
  out.normal_force = elastic - cn * vn;
  out.tangential_force = MindlinTangentialForce<N>(g, c.tangential_stiffness, ct, limit, spring);
  out.rolling_torque =
      ConstantDirectionalRollingTorque<N>(g, c.rolling, elastic, out.tangential_force);
  return out;
}

// The law on a particle pair as the batch kernel evaluates it, every lane at once: `touching`
// where overlap > 0 (the law stays finite elsewhere; the caller drops those lanes). `spring`
// is updated where touching.
template <typename N>
inline PairResult<N> LinearSpringDashpotPair(const ParticlePair<N>& pair,
                                             const LinearSpringDashpotCoefficients<N>& c,
                                             const typename N::Real& dt, typename N::Vec& spring) {
  const PairContact<N> contact = PairContactGeometry<N>(pair, dt);
  PairResult<N> out;
  out.touching = contact.geometry.overlap > N::Splat(0.0);
  out.terms =
      PairAccumulationTerms<N>(contact, LinearSpringDashpotForces<N>(contact.geometry, c, spring));
  return out;
}

}  // namespace blendsim::dem::internal::law

#endif  // BLENDSIM_DEM_SRC_CONTACT_LINEAR_SPRING_DASHPOT_LAW_H_
