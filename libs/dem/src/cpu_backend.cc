#include "cpu_backend.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "binary_io.h"
#include "blendsim/common/status_macros.h"
#include "buffers.h"
#include "contact/batch_kernel.h"
#include "rebuild.h"
#include "store_access.h"

namespace blendsim::dem::internal {

CpuBackend::CpuBackend(Simulation::Impl& owner)
    : core(owner),
      config(owner.config),
      state(owner.state),
      walls(owner.walls),
      counters(owner.counters) {}

// ---------------------------------------------------------------------------------------
// Walls

void CpuBackend::ComputeWallSkin() {
  double vtip = 0.0;
  for (const auto& w : walls) {
    const internal::MotionState& m = w.motion;
    if (m.motion.is_static()) continue;
    // Farthest relevant wall point from the (current) rotation axis.
    const Vec3 c = w.pose.ToWorld(w.region_center_body);
    const Vec3 d = c - w.pose.axis_point_m;
    const double lever =
        Norm(d - Dot(d, m.motion.axis_direction) * m.motion.axis_direction) + w.region_radius;
    vtip = std::max(vtip, Norm(m.motion.velocity_m_s) + std::abs(m.omega) * lever);
  }
  lists.wall_skin = config.skin + config.options.wall_skin_steps * config.dt * vtip;
}

bool CpuBackend::NeedsRebuild(double max_disp2) const {
  const double d = std::sqrt(max_disp2);
  if (2.0 * d >= config.skin) return true;
  for (const auto& w : walls) {
    if (w.motion.motion.is_static() && w.motion.set_time == 0.0) continue;
    const Mat3 r = PoseRotation(w.pose);
    const Vec3 shift = (r * w.region_center_body + w.pose.translation_m) -
                       (w.rebuild_rotation * w.region_center_body + w.rebuild_translation);
    // |R - R0| = 2 sin(phi / 2) = sqrt(3 - tr(R R0^T)) for the relative rotation angle phi.
    double tr = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) tr += r.m[i][k] * w.rebuild_rotation.m[i][k];
    const double spin = std::sqrt(std::max(0.0, 3.0 - tr));
    if (d + Norm(shift) + spin * w.region_radius >= lists.wall_skin) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------
// Neighbour lists

void CpuBackend::BuildWallCandidates() {
  const std::size_t n = state.store.size();
  lists.wall_offsets.assign(n + 1, 0);
  lists.wall_cand.clear();
  if (walls.empty() || n == 0) return;
  auto a = ParticleStoreAccess::Get(state.store);
  const int nt = schedule.threads;
  std::vector<std::vector<WallCandidate>>& per = scratch.rebuild.wall_cand;
  per.resize(nt);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    std::vector<WallCandidate> out = std::move(per[t]);  // local: the headers share lines
    out.clear();
    std::vector<uint32_t> tris;
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 x{a.x[i], a.y[i], a.z[i]};
      const double reach = a.radius[i] + lists.wall_skin + state.range;
      uint32_t count = 0;
      for (uint32_t w = 0; w < walls.size(); ++w) {
        const WallRuntime& wall = walls[w];
        const Vec3 X = wall.pose.ToBody(x);
        if (wall.kind != WallKind::kMesh) {
          Vec3 cp, nrm;
          double dist;
          AnalyticClosest(wall, X, cp, nrm, dist);
          if (dist < reach) {
            out.push_back({w, 0});
            ++count;
          }
          continue;
        }
        tris.clear();
        wall.mesh.Query(X, reach, tris);
        std::sort(tris.begin(), tris.end());
        tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
        for (uint32_t tri : tris) {
          const auto cp = internal::ClosestPointOnTriangle(wall.mesh.triangles[tri], X);
          if (Norm2(X - cp.point) < reach * reach) {
            out.push_back({w, tri});
            ++count;
          }
        }
      }
      lists.wall_offsets[i + 1] = count;
    }
    per[t] = std::move(out);
  }
  for (std::size_t i = 0; i < n; ++i) lists.wall_offsets[i + 1] += lists.wall_offsets[i];
  internal::ReserveDiscarding(lists.wall_cand, lists.wall_offsets[n]);
  for (int t = 0; t < nt; ++t)
    lists.wall_cand.insert(lists.wall_cand.end(), per[t].begin(), per[t].end());
}

// Cost model, in units of one pair candidate's distance test (~7 ns): per particle 3 (its row,
// the accumulation, the half kicks), per candidate 1, per touching pair 3.5 (law and scatter),
// per wall candidate 3.5, per touching wall contact 12; a least-squares fit of the force
// loop's per-batch times on the drum and V-blender benchmarks (docs/dem.md). "Touching" is
// the history's flag: contacts live longer than a list.
double CpuBackend::ParticleCost(std::size_t i) const {
  constexpr double kPerParticle = 3.0, kPerCandidate = 1.0, kPerContact = 3.5,
                   kPerWallCandidate = 3.5, kPerWallContact = 12.0;
  double c = kPerParticle;
  for (uint32_t k = lists.nbr_offsets[i]; k < lists.nbr_offsets[i + 1]; ++k) {
    c += lists.nbr_state[k].active() ? kPerCandidate + kPerContact : kPerCandidate;
  }
  for (uint32_t k = lists.wall_offsets[i]; k < lists.wall_offsets[i + 1]; ++k) {
    c += lists.wall_state[k].active() ? kPerWallCandidate + kPerWallContact : kPerWallCandidate;
  }
  return c;
}

// With automatic chunks on several threads, the homes are slabs: the kept particles are cut
// across the axis along which they extend farthest, at the quantiles of their cost (the
// current lists'; one each at the first rebuild), into one slab per thread. In each slab but
// the last, the particles that may pair with the next slab come first: zone 2h is that layer
// of home h, zone 2h + 1 the rest of it. Pairs live under the smaller index, so home h + 1's
// chunks then receive ghost rows only from home h's first chunks, which its thread runs first,
// and every chunk can be kicked as soon as its own forces are done. (Cut along the Morton
// order, the homes met along a staircase: on drum_mono_10k a third of the second home waited
// for the first home's last chunks, and the first thread idled while they were kicked.)
bool CpuBackend::HomeZones(const std::vector<uint32_t>& keep, int nt) {
  schedule.home_begin.clear();
  const std::size_t n = keep.size();
  if (nt < 2 || !ChunksFollowThreads() || n == 0) return false;
  RebuildScratch& sc = scratch.rebuild;
  const auto a = ParticleStoreAccess::Get(state.store);
  const double* coord[3] = {a.x, a.y, a.z};
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0.0;
  for (uint32_t i : keep) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], coord[d][i]);
      hi[d] = std::max(hi[d], coord[d][i]);
    }
    rmax = std::max(rmax, a.radius[i]);
  }
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
  }
  const double* s = coord[axis];
  constexpr int kBins = 4096;
  const double width = (hi[axis] - lo[axis]) / kBins;
  if (!(width > 0.0)) return false;
  const bool have_lists = lists.nbr_offsets.size() == state.store.size() + 1 &&
                          lists.nbr_state.size() == lists.nbr.size() &&
                          lists.wall_offsets.size() == state.store.size() + 1 &&
                          lists.wall_state.size() == lists.wall_cand.size();
  std::vector<double>& hist = sc.home_hist;
  hist.assign(kBins, 0.0);
  for (uint32_t i : keep) {
    const int b = std::min(kBins - 1, static_cast<int>((s[i] - lo[axis]) / width));
    hist[b] += have_lists ? ParticleCost(i) : 1.0;
  }
  double total = 0.0;
  for (double h : hist) total += h;
  // plane[h] is where home h begins (h = 1 .. nt-1): the upper edge of the bin in which the
  // cumulated cost reaches h / nt of the total.
  std::vector<double> plane(nt + 1, -std::numeric_limits<double>::infinity());
  plane[nt] = std::numeric_limits<double>::infinity();
  double cum = 0.0;
  for (int b = 0, h = 1; b < kBins && h < nt; ++b) {
    cum += hist[b];
    for (; h < nt && cum >= total * h / nt; ++h) plane[h] = lo[axis] + (b + 1) * width;
  }
  // A pair (i, j) is listed when |x_i - x_j| < r_i + r_j + skin + range.
  const double reach = rmax + config.skin + state.range;
  std::vector<uint32_t>& zone = sc.zone;
  ResizeForOverwrite(zone, n);
  std::vector<uint32_t> count(nt, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const uint32_t i = keep[k];
    const int h = static_cast<int>(std::upper_bound(plane.begin() + 1, plane.end() - 1, s[i]) -
                                   plane.begin()) -
                  1;
    const bool layer = h + 1 < nt && s[i] >= plane[h + 1] - (a.radius[i] + reach);
    zone[k] = 2 * static_cast<uint32_t>(h) + (layer ? 0u : 1u);
    ++count[h];
  }
  const std::size_t min_home = static_cast<std::size_t>(ChunksFor(n) / nt);
  for (uint32_t c : count) {
    if (c < std::max<std::size_t>(min_home, 1)) return false;
  }
  schedule.home_begin.assign(nt + 1, 0);
  for (int h = 0; h < nt; ++h) schedule.home_begin[h + 1] = schedule.home_begin[h] + count[h];
  return true;
}

bool CpuBackend::UsablePartition(const std::vector<uint32_t>& p) const {
  const std::size_t n = state.store.size();
  if (p.size() != static_cast<std::size_t>(ChunksFor(n)) + 1 || p.front() != 0 || p.back() != n) {
    return false;
  }
  return std::is_sorted(p.begin(), p.end());
}

void CpuBackend::Partition(const std::vector<uint32_t>* saved) {
  const std::size_t n = state.store.size();
  schedule.threads = ThreadsFor(n);
  schedule.chunks = ChunksFor(n);
  const int nc = schedule.chunks;
  if (saved && UsablePartition(*saved)) {
    schedule.plan.part = *saved;
  } else {
    // The flags that ParticleCost reads change between rebuilds, so a restored run cannot
    // recompute the partition: checkpoints store it (format v2), as they store the lists.
    std::vector<double>& cost = scratch.rebuild.cost;
    ResizeForOverwrite(cost, n + 1);
    cost[0] = 0.0;
    for (std::size_t i = 0; i < n; ++i) cost[i + 1] = cost[i] + ParticleCost(i);
    // Each home (a slab of HomeZones, else a share of the cost) is split so that the chunks at
    // its ends are smaller. The last chunks a thread runs (its own last, or those it takes
    // from the back of another home) are then small, so the threads finish closer together,
    // and the next home's chunks wait for a quick first chunk. Equal chunks when they do not
    // follow the thread count (options.num_chunks, thread_independent_chunks).
    internal::DrawChunkRanges(cost, nc, schedule.threads, schedule.home_begin,
                              ChunksFollowThreads(), kEndChunkWeight, schedule.plan.part);
  }
  internal::BuildChunkPlan(lists.nbr_offsets, lists.nbr, schedule.threads, schedule.plan);
  const std::size_t rows = n + schedule.plan.ghost_rows();
  if (packed.acc.capacity() < rows) packed.acc.reserve(rows + rows / 4);
  packed.acc.resize(rows);  // keeps the particles' rows (FillHot's forces)
  schedule.chunk_done.Resize(nc);
  scratch.chunk_wall_force.assign(std::size_t(nc) * walls.size(), Vec3{});
  scratch.chunk_wall_torque.assign(std::size_t(nc) * walls.size(), Vec3{});
  scratch.thread_max_disp2.assign(schedule.threads, 0.0);
  timers.thread_wait_seconds.assign(schedule.threads, 0.0);
  timers.thread_done_time.assign(schedule.threads, 0.0);
  scratch.thread_batch.resize(schedule.threads);
  lists.nbr_active.resize(lists.nbr_state.size());
  for (std::size_t k = 0; k < lists.nbr_state.size(); ++k)
    lists.nbr_active[k] = lists.nbr_state[k].flags != 0;
  scratch.thread_pair_contacts.assign(schedule.threads, 0);
  scratch.thread_wall_contacts.assign(schedule.threads, 0);
}

// Store -> step state (after a rebuild's reordering, a restore).
void CpuBackend::FillHot() {
  const std::size_t n = state.store.size();
  auto a = ParticleStoreAccess::Get(state.store);
  ResizeForOverwrite(packed.hot, n);
  ResizeForOverwrite(packed.acc, n);
  const int nt = ThreadsFor(n);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    for (std::size_t i = begin; i < end; ++i) {
      packed.hot[i] = {.position = {a.x[i], a.y[i], a.z[i]},
                       .radius = a.radius[i],
                       .velocity = {a.vx[i], a.vy[i], a.vz[i]},
                       .inv_mass = a.inv_mass[i],
                       .angular_velocity = {a.wx[i], a.wy[i], a.wz[i]},
                       .inv_inertia = a.inv_inertia[i]};
      packed.acc[i] = {.force = {a.fx[i], a.fy[i], a.fz[i]}, .torque = {a.tx[i], a.ty[i], a.tz[i]}};
    }
  }
}

void CpuBackend::Rebuild(const std::vector<uint8_t>* remove) {
  SyncStore();
  ++counters.rebuilds;
  lists.need_rebuild = false;
  const std::size_t old_n = state.store.size();
  auto a = ParticleStoreAccess::Get(state.store);
  RebuildScratch& sc = scratch.rebuild;
  // Keep set: not removed, inside the domain box.
  std::vector<uint32_t>& keep = sc.keep;
  counters.lost += static_cast<int64_t>(
      internal::KeptParticles({a.x, old_n}, {a.y, old_n}, {a.z, old_n}, remove,
                              config.options.domain_min_m, config.options.domain_max_m, keep));
  const std::size_t n = keep.size();
  const int nt = ThreadsFor(n);
  // Spatial order of the kept particles: by home slab (HomeZones), then the Morton order of
  // cells about one diameter wide.
  ResizeForOverwrite(scratch.order, n);
  schedule.home_begin.clear();
  if (n > 0) {
    double rmin = std::numeric_limits<double>::infinity();
    for (uint32_t i : keep) rmin = std::min(rmin, a.radius[i]);
    std::vector<uint32_t>& sub = sc.sub;
    const uint32_t* zone = HomeZones(keep, nt) ? sc.zone.data() : nullptr;
    if (n == old_n) {  // the usual case (nothing removed): sort the store's own arrays
      scratch.builder.SpatialOrder({a.x, a.y, a.z, a.radius, n}, 2.0 * rmin + config.skin, zone,
                                   a.id, nt, scratch.order);
    } else {
      for (auto* v : {&sc.kx, &sc.ky, &sc.kz}) ResizeForOverwrite(*v, n);
      ResizeForOverwrite(sc.kid, n);
      for (std::size_t k = 0; k < n; ++k) {
        sc.kx[k] = a.x[keep[k]];
        sc.ky[k] = a.y[keep[k]];
        sc.kz[k] = a.z[keep[k]];
        sc.kid[k] = a.id[keep[k]];
      }
      scratch.builder.SpatialOrder({sc.kx.data(), sc.ky.data(), sc.kz.data(), nullptr, n},
                                   2.0 * rmin + config.skin, zone, sc.kid.data(), nt, sub);
      for (std::size_t k = 0; k < n; ++k) scratch.order[k] = keep[sub[k]];
    }
  }
  // Reorder every array, through a scratch block of its type (the old block becomes the next
  // scratch block).
  ParticleStoreAccess::ForEachArray(state.store, [&](auto& v) {
    auto& tmp = sc.Block<typename std::remove_reference_t<decltype(v)>::value_type>();
    ResizeForOverwrite(tmp, n);
#pragma omp parallel for num_threads(nt) schedule(static)
    for (std::size_t k = 0; k < n; ++k) tmp[k] = v[scratch.order[k]];
    v.swap(tmp);
  });
  a = ParticleStoreAccess::Get(state.store);
  // Pair list.
  std::swap(scratch.old_nbr_offsets, lists.nbr_offsets);
  std::swap(scratch.old_nbr, lists.nbr);
  std::swap(scratch.old_nbr_state, lists.nbr_state);
  std::swap(scratch.old_wall_offsets, lists.wall_offsets);
  std::swap(scratch.old_wall_cand, lists.wall_cand);
  std::swap(scratch.old_wall_state, lists.wall_state);
  core.UpdateRange();  // for the kept particles
  schedule.threads = nt;
  scratch.builder.Build({a.x, a.y, a.z, a.radius, n}, config.skin + state.range, schedule.threads,
                        lists.nbr_offsets, lists.nbr);
  AssignReusing(lists.nbr_state, lists.nbr.size(), ContactState{});
  // Wall candidates (with the wall skin for the current motions).
  for (auto& w : walls) {
    if (w.kind == WallKind::kMesh) {
      w.region_center_body = 0.5 * (w.mesh.lo + w.mesh.hi);
      w.region_radius = 0.5 * Norm(w.mesh.hi - w.mesh.lo);
    } else if (n > 0) {
      Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
      for (std::size_t i = 0; i < n; ++i) {
        lo = {std::min(lo.x, a.x[i]), std::min(lo.y, a.y[i]), std::min(lo.z, a.z[i])};
        hi = {std::max(hi.x, a.x[i]), std::max(hi.y, a.y[i]), std::max(hi.z, a.z[i])};
      }
      w.region_center_body = w.pose.ToBody(0.5 * (lo + hi));
      w.region_radius = 0.5 * Norm(hi - lo) + 4.0 * config.skin;
    }
    w.rebuild_rotation = PoseRotation(w.pose);
    w.rebuild_translation = w.pose.translation_m;
  }
  ComputeWallSkin();
  BuildWallCandidates();
  AssignReusing(lists.wall_state, lists.wall_cand.size(), ContactState{});
  // Contact history follows its pair through the reordering.
  internal::TransferContactHistory(
      std::span<const uint32_t>(scratch.order.data(), n),
      {scratch.old_nbr_offsets, scratch.old_nbr, scratch.old_nbr_state, scratch.old_wall_offsets,
       scratch.old_wall_cand, scratch.old_wall_state},
      {lists.nbr_offsets, lists.nbr, lists.nbr_state, lists.wall_offsets, lists.wall_cand,
       lists.wall_state},
      nt);
  lists.x0.assign(a.x, a.x + n);
  lists.y0.assign(a.y, a.y + n);
  lists.z0.assign(a.z, a.z + n);
  FillHot();
  Partition();
}

// ---------------------------------------------------------------------------------------
// Integration (integration.h)

// The first half kick and drift of a Step() call, in a region of its own (the later steps
// run theirs in the force pass). Returns the largest squared displacement since the last
// rebuild.
double CpuBackend::FirstKickDrift() {
  packed.store_stale = true;
  schedule.integrate_queue.Reset(schedule.threads, schedule.chunks);
#pragma omp parallel num_threads(schedule.threads)
  {
    const int t = omp_get_thread_num();
    double m2 = 0.0;
    for (int c; (c = schedule.integrate_queue.NextOwn(t)) >= 0;)
      m2 = std::max(m2, KickChunk<false, true>(c));
    scratch.thread_max_disp2[t] = m2;
  }
  return MaxDisplacement2();
}

// A max over threads, hence independent of which thread kicked which chunk.
double CpuBackend::MaxDisplacement2() const {
  double max_disp2 = 0.0;
  for (int t = 0; t < schedule.threads; ++t)
    max_disp2 = std::max(max_disp2, scratch.thread_max_disp2[t]);
  return max_disp2;
}

void CpuBackend::Advance(int64_t nsteps) {
  if (nsteps <= 0) return;
  double t0 = omp_get_wtime();
  double max_disp2 = FirstKickDrift();
  for (int64_t k = 0; k < nsteps; ++k) {
    ++state.step;
    core.UpdateWallPoses();
    const double t_drift = omp_get_wtime();
    if (lists.need_rebuild || NeedsRebuild(max_disp2)) Rebuild(nullptr);
    const double t_rebuilt = omp_get_wtime();
    // Forces, each chunk's second half kick and (but in the last step) the next step's first
    // half kick and drift: one parallel region per step.
    const bool last = k + 1 == nsteps;
    ComputeAllForces(last ? AfterForces::kKick : AfterForces::kKickDrift);
    if (!last) max_disp2 = MaxDisplacement2();
    for (auto& w : walls) {
      w.load.impulse_n_s += config.dt * w.load.force_n;
      w.load.angular_impulse_n_m_s += config.dt * w.load.torque_n_m;
    }
    counters.particle_steps += static_cast<int64_t>(state.store.size());
    const double t_end = omp_get_wtime();
    // The kicks overlap the other threads' forces; thread 0's time in them counts as
    // integration.
    counters.seconds_integrate += (t_drift - t0) + timers.finish_seconds;
    counters.seconds_neighbor += t_rebuilt - t_drift;
    counters.seconds_force += (t_end - t_rebuilt) - timers.finish_seconds;
    t0 = t_end;
  }
}

// Step state -> store (the fields that never change, r 1/m 1/I, are copied back unchanged).
void CpuBackend::SyncStore() {
  if (!packed.store_stale) return;
  packed.store_stale = false;
  const std::size_t n = state.store.size();
  auto a = ParticleStoreAccess::Get(state.store);
  for (std::size_t i = 0; i < n; ++i) {
    const internal::ParticleRow& r = packed.hot[i];
    a.x[i] = r.position.x;
    a.y[i] = r.position.y;
    a.z[i] = r.position.z;
    a.radius[i] = r.radius;
    a.vx[i] = r.velocity.x;
    a.vy[i] = r.velocity.y;
    a.vz[i] = r.velocity.z;
    a.inv_mass[i] = r.inv_mass;
    a.wx[i] = r.angular_velocity.x;
    a.wy[i] = r.angular_velocity.y;
    a.wz[i] = r.angular_velocity.z;
    a.inv_inertia[i] = r.inv_inertia;
    const internal::ForceRow& f = packed.acc[i];
    a.fx[i] = f.force.x;
    a.fy[i] = f.force.y;
    a.fz[i] = f.force.z;
    a.tx[i] = f.torque.x;
    a.ty[i] = f.torque.y;
    a.tz[i] = f.torque.z;
  }
}

// ---------------------------------------------------------------------------------------
// Contact history by body ids (the physical state's form)

namespace {

bool Empty(const ContactState& s) {
  static constexpr ContactState kEmpty{};
  return std::memcmp(&s, &kEmpty, sizeof s) == 0;
}

// (smaller id, larger id) of a pair, and (id, wall, feature) of a wall contact.
struct PairKey {
  uint64_t a = 0, b = 0;
  bool operator==(const PairKey&) const = default;
  template <typename H>
  friend H AbslHashValue(H h, const PairKey& k) {
    return H::combine(std::move(h), k.a, k.b);
  }
};
struct WallKey {
  uint64_t id = 0;
  uint32_t wall = 0, feature = 0;
  bool operator==(const WallKey&) const = default;
  template <typename H>
  friend H AbslHashValue(H h, const WallKey& k) {
    return H::combine(std::move(h), k.id, k.wall, k.feature);
  }
};

}  // namespace

void HistoryFromLists(std::span<const uint64_t> id, std::span<const uint32_t> nbr_offsets,
                      std::span<const uint32_t> nbr, std::span<const ContactState> nbr_state,
                      std::span<const uint32_t> wall_offsets,
                      std::span<const WallCandidate> wall_cand,
                      std::span<const ContactState> wall_state, std::vector<PairHistory>& pairs,
                      std::vector<WallHistory>& walls) {
  pairs.clear();
  walls.clear();
  for (std::size_t i = 0; i + 1 < nbr_offsets.size(); ++i) {
    for (uint32_t k = nbr_offsets[i]; k < nbr_offsets[i + 1]; ++k) {
      ContactState s = nbr_state[k];
      if (Empty(s)) continue;
      uint64_t a = id[i], b = id[nbr[k]];
      if (a > b) {  // the spring of b relative to a is the opposite one (exact)
        std::swap(a, b);
        s.tangential_spring = -s.tangential_spring;
      }
      pairs.push_back({.id_a = a, .id_b = b, .state = s});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const PairHistory& x, const PairHistory& y) {
    return std::tie(x.id_a, x.id_b) < std::tie(y.id_a, y.id_b);
  });
  for (std::size_t i = 0; i + 1 < wall_offsets.size(); ++i) {
    for (uint32_t k = wall_offsets[i]; k < wall_offsets[i + 1]; ++k) {
      if (Empty(wall_state[k])) continue;
      walls.push_back({.id = id[i],
                       .wall = wall_cand[k].wall,
                       .feature = wall_cand[k].feature,
                       .state = wall_state[k]});
    }
  }
  std::sort(walls.begin(), walls.end(), [](const WallHistory& x, const WallHistory& y) {
    return std::tie(x.id, x.wall, x.feature) < std::tie(y.id, y.wall, y.feature);
  });
}

void CpuBackend::ExportHistory(std::vector<PairHistory>& pairs,
                               std::vector<WallHistory>& wall_history) const {
  HistoryFromLists(state.store.id(), lists.nbr_offsets, lists.nbr, lists.nbr_state,
                   lists.wall_offsets, lists.wall_cand, lists.wall_state, pairs, wall_history);
}

std::size_t CpuBackend::ImportHistory(std::span<const PairHistory> pairs,
                                      std::span<const WallHistory> wall_history) {
  absl::flat_hash_map<PairKey, const PairHistory*> by_pair;
  by_pair.reserve(pairs.size());
  for (const PairHistory& p : pairs) by_pair[{p.id_a, p.id_b}] = &p;
  absl::flat_hash_map<WallKey, const WallHistory*> by_wall;
  by_wall.reserve(wall_history.size());
  for (const WallHistory& w : wall_history) by_wall[{w.id, w.wall, w.feature}] = &w;
  const auto id = state.store.id();
  std::size_t placed = 0;
  for (std::size_t i = 0; i + 1 < lists.nbr_offsets.size(); ++i) {
    for (uint32_t k = lists.nbr_offsets[i]; k < lists.nbr_offsets[i + 1]; ++k) {
      const uint64_t a = id[i], b = id[lists.nbr[k]];
      const auto it = by_pair.find(PairKey{std::min(a, b), std::max(a, b)});
      if (it == by_pair.end()) continue;
      ContactState s = it->second->state;
      if (a > b) s.tangential_spring = -s.tangential_spring;  // listed under the larger id
      lists.nbr_state[k] = s;                                 // nbr_active follows in Partition()
      ++placed;
    }
  }
  for (std::size_t i = 0; i + 1 < lists.wall_offsets.size(); ++i) {
    for (uint32_t k = lists.wall_offsets[i]; k < lists.wall_offsets[i + 1]; ++k) {
      const auto it =
          by_wall.find(WallKey{id[i], lists.wall_cand[k].wall, lists.wall_cand[k].feature});
      if (it == by_wall.end()) continue;
      lists.wall_state[k] = it->second->state;
      ++placed;
    }
  }
  // The chunk ranges follow the cost of the contacts now known.
  Partition();
  return pairs.size() + wall_history.size() - placed;
}

// ---------------------------------------------------------------------------------------
// Checkpoint section (little-endian, version 1):
//   u32 version | f64 wall_skin | u8 rebuild pending | x0 y0 z0 (positions at the last
//   rebuild) | pair list: offsets, neighbours, states | wall list: offsets, candidates, states |
//   u32 walls | per wall: rebuild rotation, rebuild translation, region centre (body frame),
//   region radius | chunk ranges (u32 vector)
// with vectors as u64 count + raw elements. The lists are saved so that the resumed run
// rebuilds at the same steps, the chunk ranges because the cost model drew them from contact
// flags that have changed since.

namespace {

constexpr uint32_t kSectionVersion = 1;

// The section's content as it is held, by the running backend's lists or by a Section.
struct SectionView {
  double wall_skin = 0.0;
  bool pending = false;
  std::span<const double> x0 = {}, y0 = {}, z0 = {};
  std::span<const uint32_t> nbr_offsets = {}, nbr = {};
  std::span<const ContactState> nbr_state = {};
  std::span<const uint32_t> wall_offsets = {};
  std::span<const WallCandidate> wall_cand = {};
  std::span<const ContactState> wall_state = {};
  std::span<const CpuBackend::Section::Wall> walls = {};
  std::span<const uint32_t> part = {};
};

void WriteSection(BinaryWriter& w, const SectionView& s) {
  w.Pod(kSectionVersion);
  w.Pod(s.wall_skin);
  w.Pod(static_cast<uint8_t>(s.pending ? 1 : 0));
  w.Vector(s.x0);
  w.Vector(s.y0);
  w.Vector(s.z0);
  w.Vector(s.nbr_offsets);
  w.Vector(s.nbr);
  w.Vector(s.nbr_state);
  w.Vector(s.wall_offsets);
  w.Vector(s.wall_cand);
  w.Vector(s.wall_state);
  w.Pod(static_cast<uint32_t>(s.walls.size()));
  for (const CpuBackend::Section::Wall& wall : s.walls) {
    w.Pod(wall.rebuild_rotation);
    w.Pod(wall.rebuild_translation);
    w.Pod(wall.region_center_body);
    w.Pod(wall.region_radius);
  }
  w.Vector(s.part);
}

// The lists' fields of the section.
SectionView ViewOfLists(const CpuBackend::ContactLists& s) {
  return {.wall_skin = s.wall_skin,
          .pending = s.need_rebuild,
          .x0 = s.x0,
          .y0 = s.y0,
          .z0 = s.z0,
          .nbr_offsets = s.nbr_offsets,
          .nbr = s.nbr,
          .nbr_state = s.nbr_state,
          .wall_offsets = s.wall_offsets,
          .wall_cand = s.wall_cand,
          .wall_state = s.wall_state};
}

absl::Status CorruptSection(const char* what) {
  return absl::DataLossError(
      absl::StrCat("checkpoint: truncated or corrupt cpu backend section (", what, ")"));
}

struct StagedSection final : Backend::StagedState {
  CpuBackend::Section section;
};

}  // namespace

void CpuBackend::WriteState(BinaryWriter& w) const {
  absl::InlinedVector<Section::Wall, 4> rebuild_poses;  // a few values per wall
  for (const WallRuntime& wall : walls) {
    rebuild_poses.push_back({.rebuild_rotation = wall.rebuild_rotation,
                             .rebuild_translation = wall.rebuild_translation,
                             .region_center_body = wall.region_center_body,
                             .region_radius = wall.region_radius});
  }
  SectionView v = ViewOfLists(lists);
  v.walls = rebuild_poses;
  v.part = schedule.plan.part;
  WriteSection(w, v);
}

absl::StatusOr<CpuBackend::Section> CpuBackend::ReadSection(BinaryReader& r, std::size_t n) const {
  uint32_t version = 0;
  if (!r.Pod(version)) return CorruptSection("header");
  if (version != kSectionVersion) {
    return absl::InvalidArgumentError(absl::StrCat("checkpoint: cpu backend section version ",
                                                   version, " is not supported (expected ",
                                                   kSectionVersion, ")"));
  }
  Section s;
  uint8_t pending = 0;
  if (!(r.Pod(s.wall_skin) && r.Pod(pending))) return CorruptSection("header");
  s.pending = pending != 0;
  if (!ReadLists(r, s)) return CorruptSection("neighbour lists");
  uint32_t nwalls = 0;
  if (!r.Pod(nwalls) || nwalls != walls.size()) return CorruptSection("walls");
  s.walls.resize(nwalls);
  for (Section::Wall& w : s.walls) {
    if (!(r.Pod(w.rebuild_rotation) && r.Pod(w.rebuild_translation) &&
          r.Pod(w.region_center_body) && r.Pod(w.region_radius))) {
      return CorruptSection("wall state");
    }
  }
  if (!r.Vector(s.part, 1u << 16)) return CorruptSection("chunk ranges");
  BLENDSIM_RETURN_IF_ERROR(CheckSection(s, n, walls));
  return s;
}

bool CpuBackend::ReadLists(BinaryReader& r, Section& s) {
  return r.Vector(s.x0) && r.Vector(s.y0) && r.Vector(s.z0) && r.Vector(s.nbr_offsets) &&
         r.Vector(s.nbr) && r.Vector(s.nbr_state) && r.Vector(s.wall_offsets) &&
         r.Vector(s.wall_cand) && r.Vector(s.wall_state);
}

absl::Status CpuBackend::CheckSection(const Section& s, std::size_t n,
                                      const std::vector<WallRuntime>& walls) {
  if (s.x0.size() != n || s.y0.size() != n || s.z0.size() != n || s.nbr_offsets.size() != n + 1 ||
      s.nbr.size() != s.nbr_state.size() || s.nbr_offsets.back() != s.nbr.size() ||
      s.wall_offsets.size() != n + 1 || s.wall_cand.size() != s.wall_state.size() ||
      s.wall_offsets.back() != s.wall_cand.size() || s.walls.size() != walls.size()) {
    return CorruptSection("inconsistent sizes");
  }
  for (const uint32_t j : s.nbr) {
    if (j >= n) return CorruptSection("neighbour index");
  }
  for (const WallCandidate& c : s.wall_cand) {
    if (c.wall >= walls.size()) return CorruptSection("wall index");
    const WallRuntime& wall = walls[c.wall];
    if (wall.kind == WallKind::kMesh && c.feature >= wall.mesh.triangles.size()) {
      return CorruptSection("wall feature");
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<Backend::StagedState>> CpuBackend::StageState(
    BinaryReader& section, std::size_t particles) {
  auto staged = std::make_unique<StagedSection>();
  BLENDSIM_ASSIGN_OR_RETURN(staged->section, ReadSection(section, particles));
  return staged;
}

std::unique_ptr<Backend::StagedState> CpuBackend::Stage(Section s) {
  auto staged = std::make_unique<StagedSection>();
  staged->section = std::move(s);
  return staged;
}

void CpuBackend::ApplyState(std::unique_ptr<StagedState> staged) {
  // The core passes back what this backend's StageState returned.
  Apply(std::move(static_cast<StagedSection&>(*staged).section));
}

void CpuBackend::Apply(Section s) {
  lists.wall_skin = s.wall_skin;
  lists.x0 = std::move(s.x0);
  lists.y0 = std::move(s.y0);
  lists.z0 = std::move(s.z0);
  lists.nbr_offsets = std::move(s.nbr_offsets);
  lists.nbr = std::move(s.nbr);
  lists.nbr_state = std::move(s.nbr_state);
  lists.wall_offsets = std::move(s.wall_offsets);
  lists.wall_cand = std::move(s.wall_cand);
  lists.wall_state = std::move(s.wall_state);
  for (std::size_t w = 0; w < walls.size(); ++w) {
    walls[w].rebuild_rotation = s.walls[w].rebuild_rotation;
    walls[w].rebuild_translation = s.walls[w].rebuild_translation;
    walls[w].region_center_body = s.walls[w].region_center_body;
    walls[w].region_radius = s.walls[w].region_radius;
  }
  FillHot();
  packed.store_stale = false;
  // Ranges of another chunk count (another thread count, or a version 1 file's none) do not
  // fit: Partition() recomputes them (the run continues, not bitwise).
  Partition(&s.part);
  lists.need_rebuild = s.pending;
}

std::size_t CpuBackend::LoadPhysicalState(std::span<const PairHistory> pairs,
                                          std::span<const WallHistory> wall_history) {
  packed.store_stale = false;  // the store is the checkpoint's
  lists = ContactLists{};      // nothing for the rebuild to carry across
  Rebuild(nullptr);
  return ImportHistory(pairs, wall_history);
}

void CpuBackend::AddStats(SimulationStats& s) const {
  s.pair_candidates = static_cast<int64_t>(lists.nbr.size());
  s.wall_candidates = static_cast<int64_t>(lists.wall_cand.size());
  s.chunk_ranges = schedule.plan.part;
  s.chunks_moved = schedule.force_queue.moved();  // integrate_queue hands out homes only
  s.batch_kernel = ActiveBatchKernel().name;
  s.memory.particles += packed.memory_bytes();
  s.memory.lists = lists.memory_bytes();
  s.memory.schedule = schedule.memory_bytes();
  s.memory.scratch = scratch.memory_bytes();
  s.memory.counters += timers.memory_bytes();
}

// ---------------------------------------------------------------------------------------
// Memory, per lifetime group: the capacity of every heap block the group owns.

namespace {

template <typename T>
std::size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace

std::size_t CpuBackend::Rows::memory_bytes() const { return Bytes(hot) + Bytes(acc); }

std::size_t CpuBackend::Timers::memory_bytes() const {
  return Bytes(thread_wait_seconds) + Bytes(thread_done_time);
}

std::size_t CpuBackend::ContactLists::memory_bytes() const {
  return Bytes(nbr_offsets) + Bytes(nbr) + Bytes(nbr_state) + Bytes(nbr_active) +
         Bytes(wall_offsets) + Bytes(wall_cand) + Bytes(wall_state) + Bytes(x0) + Bytes(y0) +
         Bytes(z0);
}

std::size_t CpuBackend::Schedule::memory_bytes() const {
  return plan.memory_bytes() + Bytes(home_begin) + chunk_done.memory_bytes() +
         force_queue.memory_bytes() + integrate_queue.memory_bytes();
}

std::size_t CpuBackend::RebuildScratch::memory_bytes() const {
  std::size_t b = Bytes(keep) + Bytes(sub) + Bytes(kx) + Bytes(ky) + Bytes(kz) + Bytes(cost) +
                  Bytes(home_hist) + Bytes(zone) + Bytes(kid) + Bytes(std::get<0>(blocks)) +
                  Bytes(std::get<1>(blocks)) + Bytes(std::get<2>(blocks)) + Bytes(wall_cand);
  for (const auto& v : wall_cand) b += Bytes(v);
  return b;
}

std::size_t CpuBackend::Scratch::memory_bytes() const {
  std::size_t b = builder.memory_bytes() + Bytes(thread_batch) + Bytes(chunk_wall_force) +
                  Bytes(chunk_wall_torque) + Bytes(thread_max_disp2) + Bytes(thread_pair_contacts) +
                  Bytes(thread_wall_contacts) + Bytes(old_nbr_offsets) + Bytes(old_nbr) +
                  Bytes(old_wall_offsets) + Bytes(old_nbr_state) + Bytes(old_wall_state) +
                  Bytes(old_wall_cand) + Bytes(order) + rebuild.memory_bytes();
  for (const internal::PairBatch& pb : thread_batch) b += pb.memory_bytes();
  return b;
}

}  // namespace blendsim::dem::internal
