// The engine's backend seam: the parts that a GPU (or any other target) replaces.
//
// The engine core (Simulation::Impl, simulation.cc) owns what a run is: the configuration
// (materials, coefficients, time step, skin), the particle store (ParticleStore: positions,
// velocities, forces of the last evaluation, ids), the walls (geometry, motion, pose, loads),
// the step count and the counters. A backend owns how the run is stepped: its neighbour lists
// and the contact history on them, its work schedule, its own copy of the step state (the CPU
// backend's packed rows, a GPU backend's device arrays) and its scratch. The core calls it at
// three points, the rebuild, the force pass and the integration, and asks it to bring the store
// up to date before anybody reads the store.
//
// Checkpoints (checkpoint.cc) hold the physical state written by the core (particles, walls,
// time, and the contact history keyed by the ids of the two bodies, ExportHistory) and then the
// backend's own section (WriteState), streamed from the backend's state without a copy of it.
// A checkpoint resumes bit for bit on the backend that wrote it (StageState, ApplyState); on
// another backend, or when asked
// (CheckpointUse::kPhysicalState), it resumes from the physical state: the backend rebuilds its
// lists for the stored particles and takes the history back by ids (LoadPhysicalState). The two
// differ by rounding only, from the order of the sums in the steps after (docs/dem.md
// "Checkpoints").
//
// To add a backend: a file pair with a class derived from Backend, and one row in
// backend_registry.cc; SimulationOptions::backend then selects it by name.
#ifndef BLENDSIM_DEM_SRC_BACKEND_H_
#define BLENDSIM_DEM_SRC_BACKEND_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "binary_io.h"
#include "blendsim/dem/simulation.h"
#include "physical_state.h"

namespace blendsim::dem::internal {

class Backend {
 public:
  virtual ~Backend() = default;

  // The registry name ("cpu"), written into checkpoints.
  virtual std::string_view name() const = 0;

  // New lists for the store's particles: drops those marked in `remove` (null: none) and those
  // outside the domain box (counted in counters.lost), may reorder the store, carries the
  // contact history of the kept pairs across, and counts the rebuild.
  virtual void Rebuild(const std::vector<uint8_t>* remove) = 0;
  // The next step rebuilds first (a wall's motion changed, particles were added).
  virtual void RequestRebuild() = 0;
  // Contact forces and torques at the current state into the step state (and, on the next
  // SyncStore, the store), with the walls' loads; no kick. At creation, before the first step.
  virtual void ComputeForces() = 0;
  // nsteps >= 1 steps of velocity Verlet: poses, rebuilds when due, forces, kicks, the walls'
  // impulses, the step count and particle_steps, the timers.
  virtual void Advance(int64_t nsteps) = 0;
  // Brings the store's arrays up to date with the backend's step state (no-op when they are).
  virtual void SyncStore() = 0;
  // The contact history on the backend's lists, keyed by body ids (PhysicalState's order).
  virtual void ExportHistory(std::vector<PairHistory>& pairs,
                             std::vector<WallHistory>& walls) const = 0;
  // The core replaced the store with a checkpoint's physical state: lists built afresh for it
  // (a Rebuild with no history to carry), then this history put back onto them by ids, and
  // the forces of the store as the last evaluation. Returns how many history entries found no
  // list entry (none, as the lists cover every pair and feature within reach).
  virtual std::size_t LoadPhysicalState(std::span<const PairHistory> pairs,
                                        std::span<const WallHistory> walls) = 0;

  // The backend's own checkpoint section: everything beyond the physical state that makes the
  // resumed run continue bit for bit (lists, schedule, pending rebuild), written from the
  // backend's state as it is. The core calls it twice per checkpoint, first with a counting
  // writer for the section's length (written before it), so both calls write the same bytes.
  virtual void WriteState(BinaryWriter& w) const = 0;
  // What StageState read, kept aside until ApplyState puts it in force (dropped unused when
  // the rest of the checkpoint fails).
  struct StagedState {
    virtual ~StagedState() = default;
  };
  // Reads WriteState's section for a store of `particles` particles from `section`, a reader
  // limited to the section's bytes: DataLoss on a section that does not fit, and the run is as
  // it was. Then the core replaces its state with the checkpoint's and calls ApplyState with
  // what this returned (or, for a version 1 or 2 checkpoint, which holds the CPU backend's
  // lists, with CpuBackend::Stage's value).
  virtual absl::StatusOr<std::unique_ptr<StagedState>> StageState(BinaryReader& section,
                                                                  std::size_t particles) = 0;
  virtual void ApplyState(std::unique_ptr<StagedState> staged) = 0;

  // The backend's figures in stats(): candidates, chunk ranges, moved chunks, and its memory
  // (it adds its lists, schedule, scratch and step-state rows to `s.memory`).
  virtual void AddStats(SimulationStats& s) const = 0;
};

// A backend of this name for the engine core `core`, or InvalidArgument naming
// options.backend and the registered names.
absl::StatusOr<std::unique_ptr<Backend>> CreateBackend(std::string_view name,
                                                       Simulation::Impl& core);
// The registered names, in registry order.
std::vector<std::string> BackendNames();

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_BACKEND_H_
