// A particle pair as the force loop reads it, its contact geometry and what the loop
// accumulates, written once over the number policy N (numbers.h): the scalar path (force_pass.cc,
// one pair at a time, any law) and every law's batch kernel (batch_kernel_body.cc) instantiate
// the same templates, so the geometry has the same bits on both.
#ifndef BLENDSIM_DEM_SRC_CONTACT_PARTICLE_PAIR_H_
#define BLENDSIM_DEM_SRC_CONTACT_PARTICLE_PAIR_H_

#include "contact/contact.h"
#include "contact/numbers.h"

namespace blendsim::dem::internal::law {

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

// A law's batch form on particle pairs gives, every lane at once, which lanes are in contact
// (the caller keeps those, and drops the others' history) and their accumulation terms.
template <typename N>
struct PairResult {
  typename N::Mask touching = {};
  PairTerms<N> terms;
};

}  // namespace blendsim::dem::internal::law

#endif  // BLENDSIM_DEM_SRC_CONTACT_PARTICLE_PAIR_H_
