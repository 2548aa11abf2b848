// The physical state of a run as plain values, independent of how the engine stores it: the
// particles in ascending id (not the engine's spatial order), the contact history keyed by
// the ids of the two bodies (not by list position), the walls' poses and loads, the time.
// Two runs with the same PhysicalState continue identically; a layout change of the engine's
// lists, rows or checkpoints does not change it.
#ifndef BLENDSIM_DEM_SRC_PHYSICAL_STATE_H_
#define BLENDSIM_DEM_SRC_PHYSICAL_STATE_H_

#include <cstdint>
#include <vector>

#include "blendsim/dem/simulation.h"
#include "contact/contact.h"

namespace blendsim::dem::internal {

// The history of a particle pair, oriented from the smaller id: `state` is that of body a
// against body b (the tangential spring of a relative to b), whichever of the two the engine
// lists the pair under.
struct PairHistory {
  uint64_t id_a = 0;  // id_a < id_b
  uint64_t id_b = 0;
  ContactState state;
};

struct WallHistory {
  uint64_t id = 0;       // the particle
  uint32_t wall = 0;     // wall index
  uint32_t feature = 0;  // triangle of a mesh wall, 0 for an analytic wall
  ContactState state;
};

struct PhysicalState {
  int64_t step = 0;
  double time_s = 0.0;
  // Per particle, in ascending id.
  std::vector<uint64_t> id;
  std::vector<Vec3> position_m, velocity_m_s, angular_velocity_rad_s;
  std::vector<Vec3> force_n, torque_n_m;  // contact force and torque of the last evaluation
  std::vector<double> radius_m, inv_mass_1_kg, inv_inertia_1_kg_m2;
  std::vector<int32_t> material;
  // Every history entry that is not empty (ContactState{}), ascending in (id_a, id_b),
  // respectively (id, wall, feature).
  std::vector<PairHistory> pair_history;
  std::vector<WallHistory> wall_history;
  std::vector<WallPose> wall_pose;
  std::vector<WallLoad> wall_load;
};

PhysicalState CapturePhysicalState(const Simulation& simulation);

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_PHYSICAL_STATE_H_
