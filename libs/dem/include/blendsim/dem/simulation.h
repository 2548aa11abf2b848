// The DEM engine: spheres, walls, contact laws, neighbour search, velocity-Verlet integration,
// OpenMP parallelism, checkpoint/restart.
//
//   SimulationConfig config;
//   config.materials = ...;            // MaterialTableConfig
//   config.walls.push_back(...);       // WallSpec
//   config.particles = ...;            // ParticleInit
//   BLENDSIM_ASSIGN_OR_RETURN(auto sim, Simulation::Create(std::move(config)));
//   for (...) { sim->Step(1000); read sim->particles(), sim->wall_load(w), ... }
//
// Determinism: a run is bitwise reproducible for a given thread count (forces are reduced in a
// fixed order; no floating-point atomics). A run resumed from a checkpoint matches the
// uninterrupted run bit for bit on the same thread count.
// Thread safety: one thread drives a Simulation; it parallelises internally with OpenMP.
#ifndef BLENDSIM_DEM_SIMULATION_H_
#define BLENDSIM_DEM_SIMULATION_H_

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "blendsim/dem/materials.h"
#include "blendsim/dem/particles.h"
#include "blendsim/dem/vec3.h"
#include "blendsim/dem/walls.h"

namespace blendsim::dem {

struct SimulationOptions {
  Vec3 gravity_m_s2{0.0, 0.0, -9.81};
  // Time step [s], > 0. Unset: AutomaticTimeStep, rayleigh_fraction * the shortest time scale
  // that the pairs' contact laws give (Hertz laws: the Rayleigh time of the smallest particle,
  // t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)).
  std::optional<double> time_step_s;
  double rayleigh_fraction = 0.2;  // (0, 1]
  // Smallest radius that will ever be inserted [m], > 0; needed for the automatic time step
  // and the grid when the run starts without particles (filling). Default: from particles.
  std::optional<double> min_radius_hint_m;
  // Verlet skin [m], > 0. Default: 0.5 * smallest radius. Lists are rebuilt when a particle
  // has moved more than half the skin since the last build.
  std::optional<double> skin_m;
  // Extra wall skin in time steps of the fastest wall's tip speed, >= 0: wall skin =
  // skin + wall_skin_steps * dt * v_tip, so that a rotating vessel does not force rebuilds.
  double wall_skin_steps = 100.0;
  // Impact speed used to warn about contacts resolved in fewer than 10 steps [m/s], > 0.
  // The check uses max(this, fastest wall tip speed).
  double characteristic_velocity_m_s = 1.0;
  // Particles leaving this box are removed at the next list rebuild (counted in
  // lost_particles()). Unset: no box.
  std::optional<Vec3> domain_min_m;
  std::optional<Vec3> domain_max_m;
  // OpenMP threads, >= 0; 0 = omp_get_max_threads().
  int num_threads = 0;
  // Work chunks of a step, in [0, kMaxChunks]; 0 = automatic: 1 on one thread, else
  // clamp(n / 512, threads, 16 * threads) for n particles. The threads share the chunks out
  // as they go (a slow core hands chunks to a fast one); the result depends on the chunks
  // only, so a fixed count gives bitwise the same run on any number of threads.
  int num_chunks = 0;
  static constexpr int kMaxChunks = 4096;
  // With num_chunks = 0: draw the automatic chunks from the particle count alone,
  // clamp(n / 512, 1, kMaxThreadIndependentChunks), cut as equal shares of the cost along the
  // Morton order (no slabs per thread, no shaped end chunks), so that a run gives the same bits
  // on any number of threads, also when particles are inserted or removed (the count follows
  // n at each rebuild). For jobs that may run on any worker (calibration trials, sweep
  // children). Off: the automatic chunks follow the thread count. Not part of the checkpoint
  // fingerprint (as num_chunks is not): chunks change the rounding, not the physics.
  bool thread_independent_chunks = false;
  static constexpr int kMaxThreadIndependentChunks = 48;
  // Which normal force caps friction, |F_t| <= mu_s F_load (docs/dem.md "Which normal force
  // caps friction"): the total normal force max(F_elastic + F_damping, 0), as LIGGGHTS
  // (tangential_model_history.h: xmu |Fn|); or the elastic Hertz force alone (JKR: the
  // Thornton-Yin load F_JKR + 2 F_c, with the damping force added under the total cap). The
  // rolling torque's load is the elastic force (JKR: Thornton-Yin) under both. Part of the
  // checkpoint fingerprint; a checkpoint written before this option existed matches the
  // default.
  enum class CoulombCap { kTotalNormalForce, kElasticNormalForce };
  CoulombCap coulomb_cap = CoulombCap::kTotalNormalForce;
  // The backend that steps the run (lists, force pass, integration; docs/dem.md "Backends"):
  // "cpu", the OpenMP backend. Not part of the checkpoint fingerprint: a checkpoint resumes
  // on any backend, bit for bit on the one that wrote it.
  std::string backend = "cpu";
};

struct SimulationConfig {
  MaterialTableConfig materials;
  std::vector<WallSpec> walls;
  std::vector<ParticleInit> particles;
  SimulationOptions options;
};

struct SimulationStats {
  int64_t neighbor_rebuilds = 0;
  int64_t pair_candidates = 0;  // entries of the Verlet list (each pair once)
  int64_t wall_candidates = 0;  // particle-wall feature entries
  int64_t pair_contacts = 0;    // touching pairs at the last step
  int64_t wall_contacts = 0;    // particle-wall contacts at the last step
  int64_t lost_particles = 0;   // removed for leaving the domain box
  // Heap held by each part of the engine [bytes], grouped by lifetime; memory_bytes is their
  // sum.
  struct MemoryReport {
    std::size_t config = 0;     // materials and the coefficient table (fixed at creation)
    std::size_t particles = 0;  // particle arrays, packed rows and force rows (with ghost rows)
    std::size_t walls = 0;      // wall meshes and their grids
    std::size_t lists = 0;      // pair and wall-candidate lists with their contact history
    std::size_t schedule = 0;   // chunk plan, dependencies and queues
    std::size_t scratch = 0;    // rebuild and force-loop buffers (no state)
    std::size_t counters = 0;   // per-thread timers and warnings
    std::size_t total() const {
      return config + particles + walls + lists + schedule + scratch + counters;
    }
  };
  MemoryReport memory;
  std::size_t memory_bytes = 0;  // memory.total(): heap held by arrays, lists and buffers
  // Chunk c of the force loop and the kicks is particles [chunk_ranges[c],
  // chunk_ranges[c + 1]) (indices of particles()), balanced at each rebuild by a cost model
  // that counts touching contacts. One chunk on one thread; the threads share the chunks out
  // as they go, and the results depend on the chunks only.
  std::vector<uint32_t> chunk_ranges;
  // Chunks that a thread took from another thread's share (it had finished its own) since
  // creation: how often the balance moved. Depends on timing; never changes a result.
  int64_t chunks_moved = 0;
  // Wall-clock seconds spent since creation in: neighbour-list rebuilds (sort, lists,
  // history transfer), contact forces (pairs and walls, reduction), integration.
  double seconds_neighbor = 0.0;
  double seconds_force = 0.0;
  double seconds_integrate = 0.0;
  // Thread-seconds spent in force passes waiting for other threads (for the forces a chunk's
  // kick needs, and at the end of the pass): with T threads, seconds_waiting / (T x the
  // passes' wall time) is the share of the cores lost to imbalance and to cores that ran
  // slow. Depends on timing; never changes a result.
  double seconds_waiting = 0.0;
  // The instruction set of the contact kernel this process runs: "avx512", "avx2" or "sse2",
  // the widest this CPU has unless BLENDSIM_KERNEL names one (docs/dem.md). Every variant
  // gives the same bits.
  std::string batch_kernel;
};

class SimulationInternals;

class Simulation {
 public:
  // Validates the whole config (field paths: "materials[1].density_kg_m3 ...",
  // "walls[0].material ...", "particles[7].radius_m ...", "options.time_step_s ...").
  static absl::StatusOr<std::unique_ptr<Simulation>> Create(SimulationConfig config);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Advances n >= 0 steps.
  void Step(int64_t n = 1);

  double time_s() const;
  double time_step_s() const;
  int64_t step_count() const;
  // Sum over steps of the particle count: the throughput measure.
  int64_t particle_steps() const;
  int num_threads() const;

  // Read-only particle arrays; see ParticleStore for index vs id.
  const ParticleStore& particles() const;
  const MaterialTable& materials() const;

  // Inserts particles (validated like config.particles, paths "particles[i]...") and returns
  // their ids. They should not overlap existing particles or walls.
  absl::StatusOr<std::vector<uint64_t>> AddParticles(std::span<const ParticleInit> particles);
  // Removes the particles with these ids (unknown ids are ignored); returns how many.
  std::size_t RemoveParticles(std::span<const uint64_t> ids);
  // Removes every particle for which remove(index) is true; returns how many were removed.
  std::size_t RemoveParticlesIf(const std::function<bool(std::size_t index)>& remove);

  int num_walls() const;
  const WallSpec& wall(int w) const;
  const WallLoad& wall_load(int w) const;
  WallPose wall_pose(int w) const;
  void ResetWallImpulses();
  // Replaces the wall's motion from now on, continuing from its current pose (e.g. start the
  // drum after the bed has settled). InvalidArgument on a bad motion or wall index.
  absl::Status SetWallMotion(int w, const WallMotion& motion);

  // Kinetic energy [J]: translational + rotational (fixed particles excluded).
  double kinetic_energy_j() const;
  double rotational_kinetic_energy_j() const;
  Vec3 total_momentum_kg_m_s() const;

  // Warnings found at setup or insertion (time step too large for the contact duration,
  // particles smaller than the time step assumed, ...). The library never prints.
  const std::vector<std::string>& warnings() const;
  SimulationStats stats() const;

  // Checkpoint: full dynamic state (time, particles in their current order, forces,
  // neighbour lists with contact history, wall poses and motions, counters) in a versioned
  // binary format. Restore into a Simulation created from the same config (checked by a
  // fingerprint of materials, walls and options; particles may differ, they are replaced).
  absl::Status WriteCheckpoint(std::ostream& out) const;
  // What a restore takes from a checkpoint: the backend's own section when this simulation's
  // backend wrote it (the run continues bit for bit), else the physical state (particles,
  // walls, time, contact history by body ids: the run continues to rounding, docs/dem.md
  // "Checkpoints"); or always the physical state.
  enum class CheckpointUse { kBackendStateWhenItsOwn, kPhysicalState };
  absl::Status ReadCheckpoint(std::istream& in,
                              CheckpointUse use = CheckpointUse::kBackendStateWhenItsOwn);
  absl::Status WriteCheckpointFile(const std::string& path) const;
  absl::Status ReadCheckpointFile(const std::string& path);
  // Create + ReadCheckpoint without placing config.particles first: they are validated and
  // size the automatic time step and the skin as in Create (so the checkpoint's fingerprint
  // matches), then the checkpoint's particles are the run's. For runs whose initial placement
  // costs more than a restore should (a blending job's filling: 1.5-2 minutes for the pilot
  // V-blender's charge).
  static absl::StatusOr<std::unique_ptr<Simulation>> Restore(
      SimulationConfig config, std::istream& checkpoint,
      CheckpointUse use = CheckpointUse::kBackendStateWhenItsOwn);

  class Impl;

 private:
  friend class SimulationInternals;  // engine internals (src/), not part of the API
  static absl::StatusOr<std::unique_ptr<Simulation>> Create(SimulationConfig config, bool place);
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The names SimulationOptions::backend takes, in registry order ("cpu" first).
std::vector<std::string> EngineBackendNames();

// Rayleigh time of a sphere [s]: pi R sqrt(rho / G) / (0.1631 nu + 0.8766).
double RayleighTime(double radius_m, double density_kg_m3, double shear_modulus_pa,
                    double poisson_ratio);
// Hertz contact duration of an elastic impact [s] at normal approach speed v:
// 2.9432 * delta_max / v, delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
double HertzContactDuration(double effective_radius_m, double effective_mass_kg,
                            double effective_youngs_modulus_pa, double impact_speed_m_s);
// The automatic time step [s] (SimulationOptions::time_step_s unset, fraction =
// rayleigh_fraction): fraction times the shortest time scale of the resolved material pairs,
// each asked of the pair's contact law for the smallest particles of its two materials
// (smallest_radius_m[m]; +inf: material m has none). Hertz laws: the Rayleigh time of the
// smaller of the two spheres; linear_spring_dashpot: its contact duration t_c / 10
// (docs/dem.md "Time step"). Create and the runner's planning both use it.
double AutomaticTimeStep(const MaterialTable& materials, std::span<const double> smallest_radius_m,
                         double fraction);

}  // namespace blendsim::dem

#endif  // BLENDSIM_DEM_SIMULATION_H_
