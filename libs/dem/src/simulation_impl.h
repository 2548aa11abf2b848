// Simulation::Impl: the engine's state and loops (shared by simulation.cc and checkpoint.cc).
#ifndef BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_
#define BLENDSIM_DEM_SRC_SIMULATION_IMPL_H_

#include <algorithm>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "absl/functional/function_ref.h"
#include "blendsim/dem/simulation.h"
#include "chunk_plan.h"
#include "chunk_queue.h"
#include "contact/contact.h"
#include "neighbor.h"
#include "wall_contacts.h"
#include "wall_geometry.h"

namespace blendsim::dem {

class Simulation::Impl {
 public:
  // --- configuration (immutable after Create, except wall motion) ---
  SimulationOptions options;
  MaterialTable materials;
  int nmat = 0;
  std::vector<internal::ContactCoefficients> coeffs;  // nmat x nmat
  int uniform_model = -1;  // the one contact law used by every pair, or -1
  std::vector<internal::WallRuntime> walls;
  double dt = 0.0;
  double skin = 0.0;
  double wall_skin = 0.0;
  double range = 0.0;  // largest tensile interaction range [m]
  double assumed_min_radius = 0.0;
  int max_threads = 1;  // configured
  int threads = 1;      // active: min(max_threads, n / kParticlesPerThread), set by Partition()
  static constexpr std::size_t kParticlesPerThread = 512;
  // The force loop and the integration run over chunks of the particle order (ChunksFor);
  // every sum's order depends on the chunks only, never on which thread ran which chunk.
  int chunks = 1;
  static constexpr std::size_t kParticlesPerChunk = 512;
  static constexpr int kChunksPerThread = 16;
  // Cost of a home's end chunks relative to its middle ones (Partition). With 0.1 the time
  // the threads spent waiting for each other fell from 7.6 % to 3.8 % on drum_mono_10k (2
  // threads, 18 chunks) and p-steps/s rose 1-6 % on drum_mono_10k, drum_poly_10k and
  // drum_mono_50k (interleaved runs, medians of 5-8).
  static constexpr double kEndChunkWeight = 0.1;
  uint64_t fingerprint = 0;
  std::vector<std::string> warnings;

  // --- dynamic state ---
  ParticleStore store;
  int64_t step = 0;
  int64_t particle_steps = 0;
  uint64_t next_id = 0;
  int64_t rebuilds = 0;
  int64_t lost = 0;
  bool need_rebuild = true;
  // hot/acc are ahead of the store's SoA arrays (SyncStore copies them back).
  bool store_stale = false;
  // Verlet pair list (each pair once, under the smaller index) with its contact history.
  std::vector<uint32_t> nbr_offsets, nbr;
  std::vector<internal::ContactState> nbr_state;
  // Particle-wall candidate list with history.
  std::vector<uint32_t> wall_offsets;
  std::vector<internal::WallCandidate> wall_cand;
  std::vector<internal::ContactState> wall_state;
  std::vector<double> x0, y0, z0;  // positions at the last rebuild
  // Step state, 12 doubles per particle: x y z r | vx vy vz 1/m | wx wy wz 1/I, so that
  // reading a neighbour touches 1.5 cache lines instead of 12. Authoritative while stepping;
  // the store's arrays follow via SyncStore (store_stale), and FillHot goes the other way.
  std::vector<double> hot;

  // --- scratch (not state) ---
  internal::PairListBuilder builder;
  // Chunk ranges, ghost rows, reduction lists and dependencies (Partition).
  internal::ChunkPlan plan;
  // Thread h's home is particles [home_begin[h], home_begin[h + 1]) as the last rebuild sorted
  // them (HomeZones); empty where the homes are shares of the cost along the Morton order.
  std::vector<uint32_t> home_begin;
  internal::ChunkDone chunk_done;
  uint64_t force_pass = 0;  // numbers the force passes for chunk_done
  // Wall loads of chunk c: chunk_wall_force[c * walls.size() + w] (summed in chunk order).
  std::vector<Vec3> chunk_wall_force, chunk_wall_torque;
  internal::ChunkQueue force_queue, integrate_queue;  // integrate_queue: FirstKickDrift only
  std::vector<double> thread_max_disp2;
  double finish_seconds = 0.0;  // thread 0's time kicking chunks in the last force pass
  std::vector<double> thread_wait_seconds, thread_done_time;  // of the last force pass
  std::vector<int64_t> thread_pair_contacts, thread_wall_contacts;
  // Force loop output, packed per particle (fx fy fz tx ty tz): one cache line per scatter to
  // a neighbour instead of six; n particle rows, then the ghost rows (Partition). After
  // ReduceGhosts the particle rows hold the total of the last evaluation (the state the half
  // kicks read); SyncStore copies them to the store.
  std::vector<double> acc;
  // nbr_active[k] = nbr_state[k].flags != 0, so that the force loop's distance pre-filter
  // does not read the (32-byte) history of pairs that are apart (rebuilt by Partition()).
  std::vector<uint8_t> nbr_active;
  // Per-thread scratch of the batched pair loop (ComputeForces).
  struct alignas(64) PairBatch {  // one per thread, on cache lines of its own
    std::vector<uint32_t> k;      // touching candidates of the batch, in list order
    std::vector<uint32_t> clear;  // the others (their history is dropped)
    std::vector<uint32_t> row;    // row[p]: end in `k` of the batch's p-th particle
    internal::ContactBatch soa;   // law inputs (batched laws) and outputs of the touching ones
    void Reserve(std::size_t cand, std::size_t rows) {
      if (k.size() < cand) {
        k.resize(cand);
        clear.resize(cand);
      }
      if (row.size() < rows) row.resize(rows);
      soa.Reserve(cand);
    }
  };
  std::vector<PairBatch> thread_batch;
  int64_t pair_contacts = 0, wall_contacts = 0;
  double seconds_neighbor = 0.0, seconds_force = 0.0, seconds_integrate = 0.0,
         seconds_waiting = 0.0;
  std::vector<uint32_t> old_nbr_offsets, old_nbr, old_wall_offsets;
  std::vector<internal::ContactState> old_nbr_state, old_wall_state;
  std::vector<internal::WallCandidate> old_wall_cand;
  std::vector<uint32_t> order;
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
  };
  RebuildScratch rebuild_scratch;

  double time() const { return static_cast<double>(step) * dt; }
  // Small systems run on fewer threads (waking threads costs more than it saves); the choice
  // depends only on n, so runs stay reproducible.
  int ThreadsFor(std::size_t n) const {
    return static_cast<int>(
        std::clamp<std::size_t>(n / kParticlesPerThread, 1, static_cast<std::size_t>(max_threads)));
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
    if (options.num_chunks > 0) return options.num_chunks;
    if (options.thread_independent_chunks) {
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
    return options.num_chunks == 0 && !options.thread_independent_chunks;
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
  double KickChunk(int c);
  double MaxDisplacement2() const;
  void SyncStore();
  // What a force pass does with each chunk once its forces are final: add its ghost rows
  // (kReduce), then also the second half kick (kKick), or that and the next step's first
  // half kick and drift (kKickDrift, which sets thread_max_disp2).
  enum class AfterForces { kReduce, kKick, kKickDrift };
  void ComputeAllForces(AfterForces after);
  void FillHot();
  void ReduceGhosts(int c);
  template <int kModel>
  void ComputeForces(AfterForces after);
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
