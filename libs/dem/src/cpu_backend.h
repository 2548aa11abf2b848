// The CPU backend (backend.h): Verlet lists rebuilt on a Morton order, a force pass over chunks
// of the particle order that the OpenMP threads share out as they go (chunk_plan.h,
// chunk_queue.h, force_pass.h), and velocity Verlet on packed rows (packed_rows.h,
// integration.h). Every sum runs in an order fixed by the chunks and the lists, never by the
// threads, so a run is bitwise reproducible for a given chunk count, and a checkpoint of this
// backend resumes bit for bit (WriteState holds the lists, the chunk ranges and whether a
// rebuild is pending).
//
// Files: cpu_backend.cc (rebuild, schedule, integration, checkpoint section, history by ids),
// force_pass.cc (the force pass), rebuild.cc (the rebuild's pure steps), neighbor.cc (the
// spatial sort and the pair lists), wall_contacts.cc.
#ifndef BLENDSIM_DEM_SRC_CPU_BACKEND_H_
#define BLENDSIM_DEM_SRC_CPU_BACKEND_H_

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "absl/container/inlined_vector.h"
#include "backend.h"
#include "binary_io.h"
#include "chunk_plan.h"
#include "chunk_queue.h"
#include "contact/contact.h"
#include "force_pass.h"
#include "integration.h"
#include "neighbor.h"
#include "packed_rows.h"
#include "simulation_impl.h"
#include "wall_contacts.h"

namespace blendsim::dem::internal {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(Simulation::Impl& owner);

  std::string_view name() const override { return "cpu"; }
  void Rebuild(const std::vector<uint8_t>* remove) override;
  void RequestRebuild() override { lists.need_rebuild = true; }
  void ComputeForces() override { ComputeAllForces(AfterForces::kReduce); }
  void Advance(int64_t nsteps) override;
  void SyncStore() override;
  void ExportHistory(std::vector<PairHistory>& pairs,
                     std::vector<WallHistory>& walls) const override;
  std::size_t LoadPhysicalState(std::span<const PairHistory> pairs,
                                std::span<const WallHistory> walls) override;
  void WriteState(BinaryWriter& w) const override;
  absl::StatusOr<std::unique_ptr<StagedState>> StageState(BinaryReader& section,
                                                          std::size_t particles) override;
  void ApplyState(std::unique_ptr<StagedState> staged) override;
  void AddStats(SimulationStats& s) const override;

  // The checkpoint section's content (cpu_backend.cc gives its layout).
  struct Section {
    double wall_skin = 0.0;
    bool pending = false;
    std::vector<double> x0, y0, z0;
    std::vector<uint32_t> nbr_offsets, nbr, wall_offsets;
    std::vector<ContactState> nbr_state, wall_state;
    std::vector<WallCandidate> wall_cand;
    struct Wall {
      Mat3 rebuild_rotation;
      Vec3 rebuild_translation;
      Vec3 region_center_body;
      double region_radius = 0.0;
    };
    std::vector<Wall> walls;
    std::vector<uint32_t> part;  // chunk ranges; empty: recomputed
  };
  // A section that fits n particles and these walls, or DataLoss naming what does not.
  static absl::Status CheckSection(const Section& s, std::size_t n,
                                   const std::vector<WallRuntime>& walls);
  // The section's lists, from x0 to the wall states, in their order in the section (and in
  // checkpoints of version 1 and 2).
  static bool ReadLists(BinaryReader& r, Section& s);
  // A section read and checked elsewhere (a version 1 or 2 checkpoint's lists), staged as
  // StageState stages the bytes WriteState wrote: ApplyState takes it, without a copy.
  static std::unique_ptr<StagedState> Stage(Section s);

  // The step state, one row per particle (packed_rows.h). Authoritative while stepping; the
  // store's arrays follow via SyncStore (store_stale), and FillHot goes the other way.
  struct Rows {
    std::vector<ParticleRow> hot;
    // Force loop output, one ForceRow per particle: n particle rows, then the ghost rows
    // (Partition). After ReduceGhosts the particle rows hold the total of the last evaluation
    // (the state the half kicks read); SyncStore copies them to the store.
    std::vector<ForceRow> acc;
    bool store_stale = false;  // hot/acc are ahead of the store's arrays
    std::size_t memory_bytes() const;
  };

  // Replaced at each neighbour-list rebuild; the contact history follows its pairs across.
  struct ContactLists {
    // Verlet pair list (each pair once, under the smaller index) with its contact history.
    std::vector<uint32_t> nbr_offsets, nbr;
    std::vector<ContactState> nbr_state;
    // nbr_active[k] = nbr_state[k].flags != 0, so that the force loop's distance pre-filter
    // does not read the (32-byte) history of pairs that are apart (rebuilt by Partition()).
    std::vector<uint8_t> nbr_active;
    // Particle-wall candidate list with history.
    std::vector<uint32_t> wall_offsets;
    std::vector<WallCandidate> wall_cand;
    std::vector<ContactState> wall_state;
    std::vector<double> x0, y0, z0;  // positions at the last rebuild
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
    ChunkPlan plan;
    // Thread h's home is particles [home_begin[h], home_begin[h + 1]) as the last rebuild
    // sorted them (HomeZones); empty where the homes are shares of the cost along the Morton
    // order.
    std::vector<uint32_t> home_begin;
    ChunkDone chunk_done;
    uint64_t force_pass = 0;                  // numbers the force passes for chunk_done
    ChunkQueue force_queue, integrate_queue;  // integrate_queue: FirstKickDrift only
    std::size_t memory_bytes() const;
  };

  // Rebuild's working arrays, kept between rebuilds (buffers.h says why).
  struct RebuildScratch {
    std::vector<uint32_t> keep, sub;
    std::vector<double> kx, ky, kz, cost, home_hist;
    std::vector<uint32_t> zone;
    std::vector<uint64_t> kid;
    std::vector<std::vector<WallCandidate>> wall_cand;  // per thread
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
    PairListBuilder builder;
    // Per-thread scratch of the batched pair loop (force_pass.h).
    std::vector<PairBatch> thread_batch;
    // Wall loads of chunk c: chunk_wall_force[c * walls.size() + w] (summed in chunk order).
    std::vector<Vec3> chunk_wall_force, chunk_wall_torque;
    // Per-thread results of the last pass.
    std::vector<double> thread_max_disp2;
    std::vector<int64_t> thread_pair_contacts, thread_wall_contacts;
    // The lists before the last rebuild (their blocks become the next rebuild's lists).
    std::vector<uint32_t> old_nbr_offsets, old_nbr, old_wall_offsets;
    std::vector<ContactState> old_nbr_state, old_wall_state;
    std::vector<WallCandidate> old_wall_cand;
    std::vector<uint32_t> order;  // the rebuild's sort: new particle k was old order[k]
    RebuildScratch rebuild;
    std::size_t memory_bytes() const;
  };

  // Per-thread timers of the last force pass; they depend on timing and never change a result.
  struct Timers {
    double finish_seconds = 0.0;  // thread 0's time kicking chunks in the last force pass
    std::vector<double> thread_wait_seconds, thread_done_time;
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

  // The engine core's state that the backend reads and writes (simulation_impl.h).
  Simulation::Impl& core;
  const Simulation::Impl::Config& config;
  Simulation::Impl::ParticleState& state;
  std::vector<WallRuntime>& walls;
  Simulation::Impl::Counters& counters;
  // The backend's own.
  Rows packed;
  ContactLists lists;
  Schedule schedule;
  Scratch scratch;
  Timers timers;

 private:
  absl::StatusOr<Section> ReadSection(BinaryReader& r, std::size_t n) const;
  // Puts a checked section in force for the core's current store.
  void Apply(Section s);
  // Puts history onto the current lists by ids; returns the entries that found no list entry.
  std::size_t ImportHistory(std::span<const PairHistory> pairs, std::span<const WallHistory> walls);

 public:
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
  double FirstKickDrift();
  // Particles [part[c], part[c + 1]): kSecondKick, the second half kick of the step whose
  // forces acc holds; kKickDrift, the next step's first half kick and drift. Returns the
  // largest squared displacement since the last rebuild (0 without kKickDrift).
  template <bool kSecondKick, bool kKickDrift>
  double KickChunk(int c) {
    return KickRows<kSecondKick, kKickDrift>(
        packed.hot.data(), packed.acc.data(), schedule.plan.part[c], schedule.plan.part[c + 1],
        lists.x0.data(), lists.y0.data(), lists.z0.data(), config.dt, config.options.gravity_m_s2);
  }
  double MaxDisplacement2() const;
  // What a force pass does with each chunk once its forces are final: add its ghost rows
  // (kReduce), then also the second half kick (kKick), or that and the next step's first
  // half kick and drift (kKickDrift, which sets thread_max_disp2).
  enum class AfterForces { kReduce, kKick, kKickDrift };
  void ComputeAllForces(AfterForces after);
  void FillHot();
  // The force pass (force_pass.cc) for registry law kModel, or any law (-1).
  template <int kModel>
  void ForcePass(AfterForces after);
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
};

// The contact history of CPU lists keyed by body ids (the physical state's form): `id` is the
// id of each list index. Shared by ExportHistory and the reader of version 1 and 2 checkpoints.
void HistoryFromLists(std::span<const uint64_t> id, std::span<const uint32_t> nbr_offsets,
                      std::span<const uint32_t> nbr, std::span<const ContactState> nbr_state,
                      std::span<const uint32_t> wall_offsets,
                      std::span<const WallCandidate> wall_cand,
                      std::span<const ContactState> wall_state, std::vector<PairHistory>& pairs,
                      std::vector<WallHistory>& walls);

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CPU_BACKEND_H_
