// Simulation::Impl: the engine's state and loops (simulation.cc, force_pass.cc, checkpoint.cc,
// physical_state.cc).
#ifndef BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_
#define BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_

#include <algorithm>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "absl/container/inlined_vector.h"
#include "absl/functional/function_ref.h"
#include "blendsim/dem/simulation.h"
#include "chunk_plan.h"
#include "chunk_queue.h"
#include "contact/contact.h"
#include "force_pass.h"
#include "integration.h"
#include "neighbor.h"
#include "packed_rows.h"
#include "wall_contacts.h"
#include "wall_geometry.h"

namespace blendsim::dem {

// The engine's state, grouped by lifetime (as LevelDB groups DBImpl's members): what is fixed
// when Create returns (Config), what each step changes (ParticleState, the walls' motion), what
// each neighbour-list rebuild replaces (ContactLists), how the work is cut and shared
// (Schedule), buffers that carry no state (Scratch), and counters and timers (Counters). Each
// group reports the heap it holds; MemoryReport() adds them up for stats().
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

  // What each step changes: the particles (the store and the packed rows) and the step count.
  struct ParticleState {
    ParticleStore store;
    // Step state, one row per particle (packed_rows.h). Authoritative while stepping; the
    // store's arrays follow via SyncStore (store_stale), and FillHot goes the other way.
    std::vector<internal::ParticleRow> hot;
    // Force loop output, one ForceRow per particle: n particle rows, then the ghost rows
    // (Partition). After ReduceGhosts the particle rows hold the total of the last evaluation
    // (the state the half kicks read); SyncStore copies them to the store.
    std::vector<internal::ForceRow> acc;
    bool store_stale = false;  // hot/acc are ahead of the store's arrays
    int64_t step = 0;
    uint64_t next_id = 0;
    std::size_t memory_bytes() const;
  };

  // Replaced at each neighbour-list rebuild; the contact history follows its pairs across.
  struct ContactLists {
    // Verlet pair list (each pair once, under the smaller index) with its contact history.
    std::vector<uint32_t> nbr_offsets, nbr;
    std::vector<internal::ContactState> nbr_state;
    // nbr_active[k] = nbr_state[k].flags != 0, so that the force loop's distance pre-filter
    // does not read the (32-byte) history of pairs that are apart (rebuilt by Partition()).
    std::vector<uint8_t> nbr_active;
    // Particle-wall candidate list with history.
    std::vector<uint32_t> wall_offsets;
    std::vector<internal::WallCandidate> wall_cand;
    std::vector<internal::ContactState> wall_state;
    std::vector<double> x0, y0, z0;  // positions at the last rebuild
    double range = 0.0;              // largest tensile interaction range [m]
    double wall_skin = 0.0;          // [m]
    bool need_rebuild = true;
    std::size_t memory_bytes() const;
  };

  // How the work is cut into chunks and shared among the threads.
  struct Schedule {
    int threads = 1;  // active: min(max_threads, n / kParticlesPerThread), set by Partition()
    // The force loop and the integration run over chunks of the particle order (ChunksFor);
    // every sum's order depends on the chunks only, never on which thread ran which chunk.
    int chunks = 1;
    // Chunk ranges, ghost rows, reduction lists and dependencies (Partition).
    internal::ChunkPlan plan;
    // Thread h's home is particles [home_begin[h], home_begin[h + 1]) as the last rebuild
    // sorted them (HomeZones); empty where the homes are shares of the cost along the Morton
    // order.
    std::vector<uint32_t> home_begin;
    internal::ChunkDone chunk_done;
    uint64_t force_pass = 0;                            // numbers the force passes for chunk_done
    internal::ChunkQueue force_queue, integrate_queue;  // integrate_queue: FirstKickDrift only
    std::size_t memory_bytes() const;
  };

  // Rebuild's working arrays, kept between rebuilds (buffers.h says why).
  struct RebuildScratch {
    std::vector<uint32_t> keep, sub;
    std::vector<double> kx, ky, kz, cost, home_hist;
    std::vector<uint32_t> zone;
    std::vector<uint64_t> kid;
    std::vector<std::vector<internal::WallCandidate>> wall_cand;  // per thread
    // One block per element type of the store's arrays, for reordering them.
    std::tuple<std::vector<double>, std::vector<int32_t>, std::vector<uint64_t>> blocks;
    template <typename T>
    std::vector<T>& Block() {
      return std::get<std::vector<T>>(blocks);
    }
    std::size_t memory_bytes() const;
  };

  // Buffers reused between steps and rebuilds; they hold no state between them.
  struct Scratch {
    internal::PairListBuilder builder;
    // Per-thread scratch of the batched pair loop (force_pass.h).
    std::vector<internal::PairBatch> thread_batch;
    // Wall loads of chunk c: chunk_wall_force[c * walls.size() + w] (summed in chunk order).
    std::vector<Vec3> chunk_wall_force, chunk_wall_torque;
    // Per-thread results of the last pass.
    std::vector<double> thread_max_disp2;
    std::vector<int64_t> thread_pair_contacts, thread_wall_contacts;
    // The lists before the last rebuild (their blocks become the next rebuild's lists).
    std::vector<uint32_t> old_nbr_offsets, old_nbr, old_wall_offsets;
    std::vector<internal::ContactState> old_nbr_state, old_wall_state;
    std::vector<internal::WallCandidate> old_wall_cand;
    std::vector<uint32_t> order;  // the rebuild's sort: new particle k was old order[k]
    RebuildScratch rebuild;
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
    double finish_seconds = 0.0;  // thread 0's time kicking chunks in the last force pass
    std::vector<double> thread_wait_seconds, thread_done_time;  // of the last force pass
    std::vector<std::string> warnings;
    std::size_t memory_bytes() const;
  };

  static constexpr std::size_t kParticlesPerThread = 512;
  static constexpr std::size_t kParticlesPerChunk = 512;
  static constexpr int kChunksPerThread = 16;
  // Cost of a home's end chunks relative to its middle ones (Partition). With 0.1 the time
  // the threads spent waiting for each other fell from 7.6 % to 3.8 % on drum_mono_10k (2
  // threads, 18 chunks) and p-steps/s rose 1-6 % on drum_mono_10k, drum_poly_10k and
  // drum_mono_50k (interleaved runs, medians of 5-8).
  static constexpr double kEndChunkWeight = 0.1;

  Config config;
  ParticleState state;
  // The walls: geometry fixed at creation; motion (SetWallMotion), pose, rebuild pose and
  // loads change as the run goes.
  std::vector<internal::WallRuntime> walls;
  ContactLists lists;
  Schedule schedule;
  Scratch scratch;
  Counters counters;

  std::size_t WallsMemoryBytes() const;
  SimulationStats::MemoryReport MemoryReport() const;

  double time() const { return static_cast<double>(state.step) * config.dt; }
  // Small systems run on fewer threads (waking threads costs more than it saves); the choice
  // depends only on n, so runs stay reproducible.
  int ThreadsFor(std::size_t n) const {
    return static_cast<int>(std::clamp<std::size_t>(n / kParticlesPerThread, 1,
                                                    static_cast<std::size_t>(config.max_threads)));
  }
  // options.num_chunks if set; else, with options.thread_independent_chunks, one per
  // kParticlesPerChunk particles (1 to kMaxThreadIndependentChunks, from n alone); else one
  // chunk on one thread (no ghosts), else 1 to
  // kChunksPerThread per thread, so that a slow core's share can move (ChunkQueue), and at
  // least kParticlesPerChunk particles each. A whole number per thread: with 19 chunks on 2
  // threads one home held 10, so a chunk changed core every step and the integration, which
  // then ran each home's own chunks, was 5 % out of balance (drum_poly_10k: 18 or 20 chunks
  // ran 2-4 % faster than 19, interleaved runs).
  int ChunksFor(std::size_t n) const {
    if (config.options.num_chunks > 0) return config.options.num_chunks;
    if (config.options.thread_independent_chunks) {
      return static_cast<int>(std::clamp<std::size_t>(
          n / kParticlesPerChunk, 1,
          static_cast<std::size_t>(SimulationOptions::kMaxThreadIndependentChunks)));
    }
    const int nt = ThreadsFor(n);
    if (nt == 1) return 1;
    const std::size_t per_thread = std::clamp<std::size_t>(
        n / (kParticlesPerChunk * std::size_t(nt)), 1, std::size_t(kChunksPerThread));
    return static_cast<int>(per_thread * std::size_t(nt));
  }

  // Whether the automatic chunks follow the thread count: then the homes are slabs
  // (HomeZones) and the chunks at a home's ends are small (Partition). Otherwise the chunks
  // are equal shares of the cost along the Morton order, whatever the thread count.
  bool ChunksFollowThreads() const {
    return config.options.num_chunks == 0 && !config.options.thread_independent_chunks;
  }

  void UpdateWallPoses();
  void Rebuild(const std::vector<uint8_t>* remove);
  void BuildWallCandidates();
  // Chunk ranges (part), ghosts and per-thread scratch for the current lists. `saved`: the
  // ranges a checkpoint recorded, used when they fit this simulation's chunk count.
  void Partition(const std::vector<uint32_t>* saved = nullptr);
  bool UsablePartition(const std::vector<uint32_t>& p) const;
  bool NeedsRebuild(double max_disp2) const;
  // Particle i's share of the force pass in Partition's cost model, from the current lists.
  double ParticleCost(std::size_t i) const;
  // Zones for the rebuild's sort (sc.zone, per kept particle) that cut the particles into
  // one slab per thread, and where each slab will begin in the sorted order (home_begin).
  // False where the homes stay shares of the Morton order.
  bool HomeZones(const std::vector<uint32_t>& keep, int nt);
  void Advance(int64_t nsteps);
  double FirstKickDrift();
  // Particles [part[c], part[c + 1]): kSecondKick, the second half kick of the step whose
  // forces acc holds; kKickDrift, the next step's first half kick and drift. Returns the
  // largest squared displacement since the last rebuild (0 without kKickDrift).
  template <bool kSecondKick, bool kKickDrift>
  double KickChunk(int c) {
    return internal::KickRows<kSecondKick, kKickDrift>(
        state.hot.data(), state.acc.data(), schedule.plan.part[c], schedule.plan.part[c + 1],
        lists.x0.data(), lists.y0.data(), lists.z0.data(), config.dt, config.options.gravity_m_s2);
  }
  double MaxDisplacement2() const;
  void SyncStore();
  // What a force pass does with each chunk once its forces are final: add its ghost rows
  // (kReduce), then also the second half kick (kKick), or that and the next step's first
  // half kick and drift (kKickDrift, which sets thread_max_disp2).
  enum class AfterForces { kReduce, kKick, kKickDrift };
  void ComputeAllForces(AfterForces after);
  void FillHot();
  // The force pass (force_pass.cc) for registry law kModel, or any law (-1).
  template <int kModel>
  void ComputeForces(AfterForces after);
  // A thread's chunks whose forces are done and that wait for their dependencies (ghost rows
  // written by other chunks) before FinishReadyChunks reduces and kicks them.
  struct PendingChunks {
    absl::InlinedVector<int, 2 * kChunksPerThread> chunks;
    double max_disp2 = 0.0;       // of the kicked chunks (kKickDrift)
    double finish_seconds = 0.0;  // thread 0's time reducing and kicking
    double wait_seconds = 0.0;    // time spent waiting for dependencies
  };
  void FinishReadyChunks(PendingChunks& p, int t, AfterForces after, bool wait);
  void ReduceGhosts(int c);
  void SumWallLoads();
  void ComputeWallSkin();
  absl::Status ValidateParticles(std::span<const ParticleInit> particles, const std::string& path,
                                 int64_t index_base) const;
  // Every pair these particles can meet (each other, particles already present, the walls)
  // must have resolved interaction values; a pair nobody touches (steel-steel) need not.
  absl::Status CheckPairsResolved(std::span<const ParticleInit> particles) const;
  void AppendParticles(std::span<const ParticleInit> particles);
  void CheckContactResolution();
  void UpdateRange();
};

}  // namespace blendsim::dem

#endif  // BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_
