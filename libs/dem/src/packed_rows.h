// The step state packed per particle: what the force loop and the kicks read and write, in
// rows, so that reading a neighbour touches 1.5 cache lines instead of one line per array of
// the store. CpuBackend::FillHot fills the rows from the store, SyncStore copies them
// back.
#ifndef BLENDSIM_DEM_SRC_PACKED_ROWS_H_
#define BLENDSIM_DEM_SRC_PACKED_ROWS_H_

#include <type_traits>

#include "blendsim/dem/vec3.h"

namespace blendsim::dem::internal {

// One particle's kinematic state and inverse mass properties (12 doubles, 96 bytes).
struct ParticleRow {
  Vec3 position;             // [m]
  double radius = 0.0;       // [m]
  Vec3 velocity;             // [m/s]
  double inv_mass = 0.0;     // [1/kg]; 0: fixed
  Vec3 angular_velocity;     // [rad/s]
  double inv_inertia = 0.0;  // [1/(kg m^2)]; 0: fixed
};
static_assert(sizeof(ParticleRow) == 12 * sizeof(double));
static_assert(std::is_trivially_copyable_v<ParticleRow>);

// The force loop's output for one particle, or one ghost row (6 doubles, 48 bytes: one cache
// line per scatter to a neighbour instead of six).
struct ForceRow {
  Vec3 force;   // [N]
  Vec3 torque;  // [N m]
};
static_assert(sizeof(ForceRow) == 6 * sizeof(double));
static_assert(std::is_trivially_copyable_v<ForceRow>);

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_PACKED_ROWS_H_
