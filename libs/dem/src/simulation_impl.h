// Simulation::Impl: the engine core, what a run is (simulation.cc, checkpoint.cc,
// physical_state.cc); how it is stepped is its backend's (backend.h, cpu_backend.h).
#ifndef BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_
#define BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "backend.h"
#include "blendsim/dem/simulation.h"
#include "contact/contact.h"
#include "wall_contacts.h"

namespace blendsim::dem {

// The engine's state, grouped by lifetime (as LevelDB groups DBImpl's members): what is fixed
// when Create returns (Config), what each step changes (ParticleState, the walls' motion), and
// counters and timers (Counters); the backend holds the rest (its lists, schedule, step state
// and scratch). Each group reports the heap it holds; MemoryReport() adds them up, with the
// backend's, for stats().
class Simulation::Impl {
 public:
  // Fixed when Create returns.
  struct Config {
    SimulationOptions options;
    MaterialTable materials;
    int nmat = 0;
    std::vector<internal::ContactCoefficients> coeffs;  // nmat x nmat
    int uniform_model = -1;           // the one contact law used by every pair, or -1
    double dt = 0.0;                  // time step [s]
    double skin = 0.0;                // Verlet skin [m]
    double assumed_min_radius = 0.0;  // [m]: the smallest radius the time step and skin assume
    int max_threads = 1;              // configured
    uint64_t fingerprint = 0;         // of what a checkpoint must match
    std::size_t memory_bytes() const;
  };

  // What each step changes: the particles, the step count, the next id.
  struct ParticleState {
    // Up to date when the backend has synced it (Backend::SyncStore).
    ParticleStore store;
    int64_t step = 0;
    uint64_t next_id = 0;
    // The largest interaction range of the pairs' laws at the largest radius present [m]
    // (tensile laws: the pull-off distance; 0 for the others): pairs this far apart interact.
    double range = 0.0;
    std::size_t memory_bytes() const;
  };

  // Since creation (stats()); timers depend on timing and never change a result.
  struct Counters {
    int64_t particle_steps = 0;
    int64_t rebuilds = 0;
    int64_t lost = 0;
    int64_t pair_contacts = 0, wall_contacts = 0;  // at the last force pass
    double seconds_neighbor = 0.0, seconds_force = 0.0, seconds_integrate = 0.0,
           seconds_waiting = 0.0;
    std::vector<std::string> warnings;
    std::size_t memory_bytes() const;
  };

  Config config;
  ParticleState state;
  // The walls: geometry fixed at creation; motion (SetWallMotion), pose, rebuild pose and
  // loads change as the run goes.
  std::vector<internal::WallRuntime> walls;
  Counters counters;
  // Lists, schedule and step state: how the run is stepped (backend.h).
  std::unique_ptr<internal::Backend> backend;

  std::size_t WallsMemoryBytes() const;
  SimulationStats::MemoryReport MemoryReport() const;

  double time() const { return static_cast<double>(state.step) * config.dt; }
  void UpdateWallPoses();
  // Create's steps: the coefficient table (config.options and materials set), the walls.
  void SetUpCoefficients();
  absl::Status AddWalls(const std::vector<WallSpec>& specs);
  // Of the configuration once Create has set it up (checkpoints must match it).
  uint64_t Fingerprint() const;
  // Every pair these particles can meet (each other, particles already present, the walls)
  // must have resolved interaction values; a pair nobody touches (steel-steel) need not.
  absl::Status CheckPairsResolved(std::span<const ParticleInit> particles) const;
  void AppendParticles(std::span<const ParticleInit> particles);
  void CheckContactResolution();
  void UpdateRange();
};

}  // namespace blendsim::dem

#endif  // BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_
