// Hertz-Mindlin (no slip) with viscous damping and rolling friction, written once over the
// number policy N (numbers.h): HertzMindlin::Evaluate (hertz_mindlin.h) instantiates it for
// doubles, the batch kernel (hertz_mindlin_batch.cc) for each variant's vector lanes, so both
// give the same bits. The equations and their sources are in hertz_mindlin.h.
#ifndef BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_LAW_H_
#define BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_LAW_H_

#include "contact/contact.h"
#include "contact/numbers.h"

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

// The forces of a touching contact (overlap > 0; the caller decides where it is not) and its
// new tangential spring:
//   F_n = 4/3 E* sqrt(R*) d^1.5 - c_n v_n, c_n = damping sqrt(S_n m*), S_n = 2 E* sqrt(R* d);
//   F_t Mindlin with S_t = 8 G* sqrt(R* d), c_t = c_n tangential_damping_ratio, capped by
//   mu_s CoulombLoad(4/3 E* sqrt(R*) d^1.5, c_n, v_n);
//   rolling torque with the elastic force as its load.
template <typename N>
inline ContactForcesOf<N> HertzMindlinForces(const ContactGeometryOf<N>& g,
                                             const HertzMindlinCoefficients<N>& c,
                                             typename N::Vec& spring) {
  using Real = typename N::Real;
  const Real overlap = g.overlap;
  const Real sqrt_rd = N::Sqrt(g.effective_radius * overlap);
  const Real elastic = (4.0 / 3.0) * c.youngs * sqrt_rd * overlap;
  const Real sn = 2.0 * c.youngs * sqrt_rd;
  const Real vn = Dot(g.relative_velocity, g.normal);
  const Real cn = c.damping * N::Sqrt(sn * g.effective_mass);
  const Real st = 8.0 * c.shear * sqrt_rd;
  const Real limit = c.friction * CoulombLoad<N>(c.coulomb_damping, elastic, cn, vn);
  ContactForcesOf<N> out;
  out.normal_force = elastic - cn * vn;
  out.tangential_force =
      MindlinTangentialForce<N>(g, st, cn * c.tangential_damping_ratio, limit, spring);
  out.rolling_torque =
      ConstantDirectionalRollingTorque<N>(g, c.rolling, elastic, out.tangential_force);
  return out;
}

// ---- Particle pairs, as the force loop reads them ----

// One pair of spheres from the packed particle rows.
template <typename N>
struct ParticlePair {
  using Real = typename N::Real;
  using Vec = typename N::Vec;
  Vec separation = {};           // x_i - x_j [m]
  Real radius_i = {};            // [m]
  Real radius_j = {};            // [m]
  Vec velocity_difference = {};  // v_i - v_j [m/s]
  Vec spin_i = {};               // w_i [rad/s]
  Vec spin_j = {};               // w_j [rad/s]
  Real inverse_mass_sum = {};    // 1/m_i + 1/m_j [1/kg] (1/m = 0 for a fixed particle)
  Real inverse_inertia_i = {};   // 1/I_i [1/(kg m^2)]
  Real inverse_inertia_j = {};   // 1/I_j [1/(kg m^2)]
};

// The contact geometry of a pair, with the branch lengths the torques need. overlap <= 0 where
// the spheres do not touch.
template <typename N>
struct PairContact {
  ContactGeometryOf<N> geometry;
  typename N::Real branch_i = {};  // a_i = r_i - overlap / 2: centre of i to the contact [m]
  typename N::Real branch_j = {};  // a_j = r_j - overlap / 2 [m]
};

template <typename N>
inline PairContact<N> PairContactGeometry(const ParticlePair<N>& p, const typename N::Real& dt) {
  using Real = typename N::Real;
  const Real zero = N::Splat(0.0), one = N::Splat(1.0);
  PairContact<N> out;
  ContactGeometryOf<N>& g = out.geometry;
  g.dt = dt;
  const Real rsum = p.radius_i + p.radius_j;
  const Real d = N::Sqrt(Norm2(p.separation));
  const Real inv_d = 1.0 / d;
  g.normal = inv_d * p.separation;
  g.overlap = rsum - d;
  out.branch_i = p.radius_i - 0.5 * g.overlap;
  out.branch_j = p.radius_j - 0.5 * g.overlap;
  // v_i - v_j minus the spins' velocities at the contact point.
  g.relative_velocity =
      p.velocity_difference - Cross(out.branch_i * p.spin_i + out.branch_j * p.spin_j, g.normal);
  g.relative_angular_velocity = p.spin_i - p.spin_j;
  g.effective_radius = p.radius_i * p.radius_j / rsum;
  const auto movable = p.inverse_mass_sum > zero;
  g.effective_mass = movable ? one / (movable ? p.inverse_mass_sum : one) : zero;
  g.rolling_inverse_inertia = p.inverse_inertia_i + p.inverse_inertia_j;
  g.roll_coupling = out.branch_j * p.inverse_inertia_j - out.branch_i * p.inverse_inertia_i;
  return out;
}

// What the force loop accumulates for a pair: the force on i (j gets -force_i) and the torques
// on i and j: the rolling torque and the tangential force's moments -a (n x F_t).
template <typename N>
struct PairTerms {
  typename N::Vec force_i = {};   // [N]
  typename N::Vec torque_i = {};  // [N m]
  typename N::Vec torque_j = {};  // [N m]
};

template <typename N>
inline PairTerms<N> PairAccumulationTerms(const PairContact<N>& p, const ContactForcesOf<N>& f) {
  const typename N::Vec& n = p.geometry.normal;
  const typename N::Vec nxf = Cross(n, f.tangential_force);
  PairTerms<N> out;
  out.force_i = f.normal_force * n + f.tangential_force;
  out.torque_i = f.rolling_torque - p.branch_i * nxf;
  out.torque_j = (-p.branch_j) * nxf - f.rolling_torque;
  return out;
}

// Hertz-Mindlin on a particle pair as the batch kernel evaluates it, every lane at once:
// `touching` where overlap > 0; elsewhere the law runs on an overlap of 1 (its square roots stay
// finite) and the caller drops the lane. `spring` is updated where touching.
template <typename N>
struct HertzMindlinPairResult {
  typename N::Mask touching = {};
  PairTerms<N> terms;
};

template <typename N>
inline HertzMindlinPairResult<N> HertzMindlinPair(const ParticlePair<N>& pair,
                                                  const HertzMindlinCoefficients<N>& c,
                                                  const typename N::Real& dt,
                                                  typename N::Vec& spring) {
  const typename N::Real zero = N::Splat(0.0), one = N::Splat(1.0);
  PairContact<N> contact = PairContactGeometry<N>(pair, dt);
  HertzMindlinPairResult<N> out;
  out.touching = contact.geometry.overlap > zero;
  contact.geometry.overlap = out.touching ? contact.geometry.overlap : one;
  const ContactForcesOf<N> forces = HertzMindlinForces<N>(contact.geometry, c, spring);
  out.terms = PairAccumulationTerms<N>(contact, forces);
  return out;
}

}  // namespace blendsim::dem::internal::law

#endif  // BLENDSIM_DEM_SRC_CONTACT_HERTZ_MINDLIN_LAW_H_
