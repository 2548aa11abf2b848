// Integration: velocity Verlet (half kick, drift, forces, half kick) on the packed rows.
//
// The state a step reads and writes lives in the particle rows (position, radius, velocity,
// 1/m, angular velocity, 1/I) and the force rows (the reduced force and torque of the last
// evaluation, packed_rows.h); the store's SoA arrays are brought up to date only when somebody
// looks (CpuBackend::SyncStore), so a step streams 144 bytes per particle instead of the
// ~400 that the store's 18 arrays plus the mirror cost. The second half kick of step k and the
// first half kick and drift of step k+1 run together, chunk by chunk, inside the force pass
// (AfterForces::kKickDrift): a chunk is kicked as soon as its forces are final, by the thread
// that computed them, while its rows are still in that core's cache and with no barrier
// between forces and kicks. They are the same two roundings as two separate passes, so how
// Step() calls are chunked (and checkpoints between them) does not change a bit, and neither
// does which thread kicked which chunk.
#ifndef BLENDSIM_DEM_SRC_INTEGRATION_H_
#define BLENDSIM_DEM_SRC_INTEGRATION_H_

#include <algorithm>
#include <cstdint>

#include "blendsim/dem/vec3.h"
#include "packed_rows.h"

namespace blendsim::dem::internal {

// One half kick of a particle's velocity and angular velocity by its force and torque (and
// gravity g [m/s^2], on movable particles) over h = dt / 2 [s]:
//   v += h (F / m + g),  w += h T / I  (1/I = I^-1 of a sphere, a scalar).
inline void HalfKick(ParticleRow& p, const ForceRow& f, double h, const Vec3& g) {
  const double im = p.inv_mass, ii = p.inv_inertia;
  const double gm = im > 0.0 ? 1.0 : 0.0;
  p.velocity.x += h * (f.force.x * im + gm * g.x);
  p.velocity.y += h * (f.force.y * im + gm * g.y);
  p.velocity.z += h * (f.force.z * im + gm * g.z);
  p.angular_velocity.x += h * f.torque.x * ii;
  p.angular_velocity.y += h * f.torque.y * ii;
  p.angular_velocity.z += h * f.torque.z * ii;
}

// Particles [begin, end): kSecondKick, the second half kick of the step whose forces `forces`
// holds; kKickDrift, the next step's first half kick and the drift x += dt v. Returns the
// largest squared displacement from (x0, y0, z0), the positions at the last rebuild (0
// without kKickDrift).
template <bool kSecondKick, bool kKickDrift>
inline double KickRows(ParticleRow* rows, const ForceRow* forces, uint32_t begin, uint32_t end,
                       const double* x0, const double* y0, const double* z0, double dt,
                       const Vec3& g) {
  const double h = 0.5 * dt;
  double m2 = 0.0;
  for (uint32_t i = begin; i < end; ++i) {
    ParticleRow& p = rows[i];
    const ForceRow& f = forces[i];
    if constexpr (kSecondKick) HalfKick(p, f, h, g);
    if constexpr (kKickDrift) {
      HalfKick(p, f, h, g);
      p.position.x += dt * p.velocity.x;
      p.position.y += dt * p.velocity.y;
      p.position.z += dt * p.velocity.z;
      const double ddx = p.position.x - x0[i], ddy = p.position.y - y0[i],
                   ddz = p.position.z - z0[i];
      m2 = std::max(m2, ddx * ddx + ddy * ddy + ddz * ddz);
    }
  }
  return m2;
}

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_INTEGRATION_H_
