// Checkpoint format (little-endian, version 2):
//   "BLSMDEMC" | u32 version | u64 config fingerprint | i64 step, particle_steps, rebuilds,
//   lost | u64 next_id | f64 dt, range, wall_skin | u64 n | per-particle arrays (ParticleStore
//   order of ParticleStoreAccess::ForEachArray) | x0 y0 z0 | pair list: offsets, neighbours,
//   states | wall list: offsets, candidates, states | u32 walls | per wall: motion, rebuild
//   pose and region, load | chunk ranges (v2: u32 vector; v1 files lack it; v2 files from
//   before the chunks hold one range per thread) | "END!"
// Vectors are written as u64 count + raw elements. Everything that influences the next step is
// saved (including the neighbour lists, so the resumed run rebuilds at the same steps, and the
// chunk ranges, which the cost model drew from contact flags that have changed since).
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>
#include <type_traits>

#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"
#include "simulation_impl.h"
#include "store_access.h"

namespace blendsim::dem {
namespace {

constexpr char kMagic[8] = {'B', 'L', 'S', 'M', 'D', 'E', 'M', 'C'};
constexpr uint32_t kVersion = 2;
constexpr uint32_t kOldestReadable = 1;
static_assert(sizeof(internal::ContactState) == 32);
static_assert(sizeof(internal::WallCandidate) == 8);

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  template <typename T>
  void Pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <typename T>
  void Vector(const std::vector<T>& v) {
    Pod(static_cast<uint64_t>(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  bool ok() const { return static_cast<bool>(out_); }

 private:
  std::ostream& out_;
};

class Reader {
 public:
  explicit Reader(std::istream& in) : in_(in) {}
  template <typename T>
  bool Pod(T& v) {
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    return static_cast<bool>(in_);
  }
  template <typename T>
  bool Vector(std::vector<T>& v, uint64_t max_count = uint64_t(1) << 34) {
    uint64_t n;
    if (!Pod(n) || n > max_count) return false;
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), n * sizeof(T));
    return static_cast<bool>(in_);
  }

 private:
  std::istream& in_;
};

void WriteMotion(Writer& w, const internal::MotionState& m) {
  w.Pod(m.base_rotation);
  w.Pod(m.base_translation);
  w.Pod(m.motion.axis_point_m);
  w.Pod(m.motion.axis_direction);
  w.Pod(m.motion.speed_rpm);
  w.Pod(m.motion.velocity_m_s);
  w.Pod(m.motion.start_time_s);
  w.Pod(m.motion.ramp_s);
  w.Pod(m.set_time);
  w.Pod(m.omega);
}

bool ReadMotion(Reader& r, internal::MotionState& m) {
  return r.Pod(m.base_rotation) && r.Pod(m.base_translation) && r.Pod(m.motion.axis_point_m) &&
         r.Pod(m.motion.axis_direction) && r.Pod(m.motion.speed_rpm) &&
         r.Pod(m.motion.velocity_m_s) && r.Pod(m.motion.start_time_s) && r.Pod(m.motion.ramp_s) &&
         r.Pod(m.set_time) && r.Pod(m.omega);
}

}  // namespace

absl::Status Simulation::WriteCheckpoint(std::ostream& out) const {
  Impl& s = *impl_;
  s.SyncStore();
  Writer w(out);
  out.write(kMagic, 8);
  w.Pod(kVersion);
  w.Pod(s.config.fingerprint);
  w.Pod(s.state.step);
  w.Pod(s.counters.particle_steps);
  w.Pod(s.counters.rebuilds);
  w.Pod(s.counters.lost);
  w.Pod(s.state.next_id);
  w.Pod(s.config.dt);
  w.Pod(s.lists.range);
  w.Pod(s.lists.wall_skin);
  const uint8_t pending = s.lists.need_rebuild ? 1 : 0;
  w.Pod(pending);
  ParticleStoreAccess::ForEachArray(const_cast<ParticleStore&>(s.state.store),
                                    [&](const auto& v) { w.Vector(v); });
  w.Vector(s.lists.x0);
  w.Vector(s.lists.y0);
  w.Vector(s.lists.z0);
  w.Vector(s.lists.nbr_offsets);
  w.Vector(s.lists.nbr);
  w.Vector(s.lists.nbr_state);
  w.Vector(s.lists.wall_offsets);
  w.Vector(s.lists.wall_cand);
  w.Vector(s.lists.wall_state);
  w.Pod(static_cast<uint32_t>(s.walls.size()));
  for (const auto& wall : s.walls) {
    WriteMotion(w, wall.motion);
    w.Pod(wall.rebuild_rotation);
    w.Pod(wall.rebuild_translation);
    w.Pod(wall.region_center_body);
    w.Pod(wall.region_radius);
    w.Pod(wall.load);
  }
  w.Vector(s.schedule.plan.part);
  out.write("END!", 4);
  if (!w.ok()) return absl::DataLossError("checkpoint: write failed");
  return absl::OkStatus();
}

absl::Status Simulation::ReadCheckpoint(std::istream& in) {
  Impl& s = *impl_;
  Reader r(in);
  auto corrupt = [](const char* what) {
    return absl::DataLossError(absl::StrCat("checkpoint: truncated or corrupt (", what, ")"));
  };
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, kMagic, 8) != 0) {
    return absl::InvalidArgumentError("checkpoint: not a blendsim DEM checkpoint");
  }
  uint32_t version;
  uint64_t fingerprint;
  if (!r.Pod(version)) return corrupt("header");
  if (version < kOldestReadable || version > kVersion) {
    return absl::InvalidArgumentError(absl::StrCat("checkpoint: version ", version,
                                                   " is not supported (expected ", kOldestReadable,
                                                   " to ", kVersion, ")"));
  }
  if (!r.Pod(fingerprint)) return corrupt("header");
  if (fingerprint != s.config.fingerprint) {
    return absl::FailedPreconditionError(
        "checkpoint: was written by a simulation with different materials, walls, time step, "
        "skin or gravity");
  }
  int64_t step, psteps, rebuilds, lost;
  uint64_t next_id;
  double dt, range, wall_skin;
  uint8_t pending;
  if (!(r.Pod(step) && r.Pod(psteps) && r.Pod(rebuilds) && r.Pod(lost) && r.Pod(next_id) &&
        r.Pod(dt) && r.Pod(range) && r.Pod(wall_skin) && r.Pod(pending))) {
    return corrupt("counters");
  }
  ParticleStore store;
  bool ok = true;
  ParticleStoreAccess::ForEachArray(store, [&](auto& v) { ok = ok && r.Vector(v); });
  if (!ok) return corrupt("particles");
  const std::size_t n = store.id().size();
  bool sizes = true;
  ParticleStoreAccess::ForEachArray(store, [&](auto& v) { sizes = sizes && v.size() == n; });
  std::vector<double> x0, y0, z0;
  std::vector<uint32_t> nbr_offsets, nbr, wall_offsets;
  std::vector<internal::ContactState> nbr_state, wall_state;
  std::vector<internal::WallCandidate> wall_cand;
  if (!(r.Vector(x0) && r.Vector(y0) && r.Vector(z0) && r.Vector(nbr_offsets) && r.Vector(nbr) &&
        r.Vector(nbr_state) && r.Vector(wall_offsets) && r.Vector(wall_cand) &&
        r.Vector(wall_state))) {
    return corrupt("neighbour lists");
  }
  if (!sizes || x0.size() != n || y0.size() != n || z0.size() != n || nbr_offsets.size() != n + 1 ||
      nbr.size() != nbr_state.size() || nbr_offsets.back() != nbr.size() ||
      wall_offsets.size() != n + 1 || wall_cand.size() != wall_state.size() ||
      wall_offsets.back() != wall_cand.size()) {
    return corrupt("inconsistent sizes");
  }
  for (uint32_t j : nbr) {
    if (j >= n) return corrupt("neighbour index");
  }
  uint32_t nwalls;
  if (!r.Pod(nwalls) || nwalls != s.walls.size()) return corrupt("walls");
  for (const auto& c : wall_cand) {
    if (c.wall >= nwalls) return corrupt("wall index");
  }
  std::vector<internal::WallRuntime> walls = s.walls;
  for (auto& wall : walls) {
    if (!(ReadMotion(r, wall.motion) && r.Pod(wall.rebuild_rotation) &&
          r.Pod(wall.rebuild_translation) && r.Pod(wall.region_center_body) &&
          r.Pod(wall.region_radius) && r.Pod(wall.load))) {
      return corrupt("wall state");
    }
  }
  for (std::size_t k = 0; k < wall_cand.size(); ++k) {
    const auto& wall = walls[wall_cand[k].wall];
    if (wall.kind == internal::WallKind::kMesh &&
        wall_cand[k].feature >= wall.mesh.triangles.size()) {
      return corrupt("wall feature");
    }
  }
  // v1 files have no ranges, and ranges of another chunk count do not fit: Partition()
  // recomputes them (the run continues, not bitwise).
  std::vector<uint32_t> part;
  if (version >= 2 && !r.Vector(part, 1u << 16)) return corrupt("chunk ranges");
  char end[4];
  in.read(end, 4);
  if (!in || std::memcmp(end, "END!", 4) != 0) return corrupt("end marker");

  s.state.store = std::move(store);
  s.state.step = step;
  s.counters.particle_steps = psteps;
  s.counters.rebuilds = rebuilds;
  s.counters.lost = lost;
  s.state.next_id = next_id;
  s.lists.range = range;
  s.lists.wall_skin = wall_skin;
  s.lists.x0 = std::move(x0);
  s.lists.y0 = std::move(y0);
  s.lists.z0 = std::move(z0);
  s.lists.nbr_offsets = std::move(nbr_offsets);
  s.lists.nbr = std::move(nbr);
  s.lists.nbr_state = std::move(nbr_state);
  s.lists.wall_offsets = std::move(wall_offsets);
  s.lists.wall_cand = std::move(wall_cand);
  s.lists.wall_state = std::move(wall_state);
  s.walls = std::move(walls);
  s.UpdateWallPoses();
  s.FillHot();
  s.state.store_stale = false;
  s.Partition(&part);
  s.lists.need_rebuild = pending != 0;
  return absl::OkStatus();
}

absl::Status Simulation::WriteCheckpointFile(const std::string& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write checkpoint ", path));
  BLENDSIM_RETURN_IF_ERROR(WriteCheckpoint(out));
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat("checkpoint: write to ", path, " failed"));
  return absl::OkStatus();
}

absl::Status Simulation::ReadCheckpointFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open checkpoint ", path));
  return ReadCheckpoint(in);
}

}  // namespace blendsim::dem
