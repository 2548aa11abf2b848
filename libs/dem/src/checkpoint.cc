// Checkpoint format (little-endian, version 3):
//   "BLSMDEMC" | u32 version | u64 config fingerprint | i64 step, particle_steps, rebuilds,
//   lost | u64 next_id | f64 dt, interaction range | u64 n | per-particle arrays (ParticleStore
//   order of ParticleStoreAccess::ForEachArray, the engine's current order) | u32 walls | per
//   wall: motion, load | pair history | wall history (PhysicalState's, by body ids) | backend
//   name | backend section (Backend::WriteState) | "END!"
// Vectors and strings are written as u64 count + raw elements. Everything up to the backend
// name is the physical state, which any backend resumes from (backend.h); the backend's section
// holds what makes its own resumed run continue bit for bit (the CPU backend's: cpu_backend.cc).
//
// Versions 1 and 2 (read, not written) held the CPU backend's lists in place of the history:
//   ... | u64 next_id | f64 dt, range, wall_skin | u8 rebuild pending | u64 n | per-particle
//   arrays | x0 y0 z0 | pair list: offsets, neighbours, states | wall list: offsets, candidates,
//   states | u32 walls | per wall: motion, rebuild pose and region, load | chunk ranges (v2
//   only: u32 vector) | "END!"
// They are read as a version 3 file whose backend section is the CPU backend's.
#include <cstring>
#include <fstream>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "binary_io.h"
#include "blendsim/common/status_macros.h"
#include "cpu_backend.h"
#include "physical_state.h"
#include "simulation_impl.h"
#include "store_access.h"

namespace blendsim::dem {
namespace {

constexpr char kMagic[8] = {'B', 'L', 'S', 'M', 'D', 'E', 'M', 'C'};
constexpr uint32_t kVersion = 3;
constexpr uint32_t kOldestReadable = 1;
static_assert(sizeof(internal::ContactState) == 32);
static_assert(sizeof(internal::WallCandidate) == 8);
static_assert(sizeof(internal::PairHistory) == 48);
static_assert(sizeof(internal::WallHistory) == 48);
using Reader = internal::BinaryReader;
using Writer = internal::BinaryWriter;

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
  s.backend->SyncStore();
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
  w.Pod(s.state.range);
  ParticleStoreAccess::ForEachArray(s.state.store, [&](const auto& v) { w.Vector(v); });
  w.Pod(static_cast<uint32_t>(s.walls.size()));
  for (const auto& wall : s.walls) {
    WriteMotion(w, wall.motion);
    w.Pod(wall.load);
  }
  std::vector<internal::PairHistory> pairs;
  std::vector<internal::WallHistory> wall_history;
  s.backend->ExportHistory(pairs, wall_history);
  w.Vector(pairs);
  w.Vector(wall_history);
  w.String(s.backend->name());
  // The section's length, then the section, both from the backend's state as it is.
  Writer length;
  s.backend->WriteState(length);
  w.Pod(length.bytes());
  const uint64_t section_at = w.bytes();
  s.backend->WriteState(w);
  if (w.bytes() - section_at != length.bytes()) {
    return absl::InternalError("checkpoint: the backend section changed while it was written");
  }
  out.write("END!", 4);
  if (!w.ok()) return absl::DataLossError("checkpoint: write failed");
  return absl::OkStatus();
}

namespace {

absl::Status Corrupt(const char* what) {
  return absl::DataLossError(absl::StrCat("checkpoint: truncated or corrupt (", what, ")"));
}

// What a checkpoint holds, read and checked before anything of the running simulation changes.
struct CheckpointContent {
  int64_t step = 0, particle_steps = 0, rebuilds = 0, lost = 0;
  uint64_t next_id = 0;
  double dt = 0.0, range = 0.0;
  ParticleStore store;
  std::vector<internal::WallRuntime> walls;  // motion and load from the file
  std::vector<internal::PairHistory> pairs;
  std::vector<internal::WallHistory> wall_history;
  std::string backend;  // the name of the backend that wrote the section
  // Version 3: the section's length; its bytes follow in the stream, read by ReadSection.
  uint64_t section_bytes = 0;
  // Versions 1 and 2: the CPU backend's section made from the file's lists, read and checked.
  std::unique_ptr<internal::Backend::StagedState> cpu_section;
};

absl::Status ReadParticles(Reader& r, ParticleStore& store) {
  bool ok = true;
  ParticleStoreAccess::ForEachArray(store, [&](auto& v) { ok = ok && r.Vector(v); });
  if (!ok) return Corrupt("particles");
  const std::size_t n = store.id().size();
  bool sizes = true;
  ParticleStoreAccess::ForEachArray(store, [&](auto& v) { sizes = sizes && v.size() == n; });
  if (!sizes) return Corrupt("inconsistent sizes");
  return absl::OkStatus();
}

bool ValidFeature(const std::vector<internal::WallRuntime>& walls, uint32_t wall,
                  uint32_t feature) {
  if (wall >= walls.size()) return false;
  return walls[wall].kind != internal::WallKind::kMesh ||
         feature < walls[wall].mesh.triangles.size();
}

absl::Status ReadVersion3(Reader& r, CheckpointContent& c) {
  if (!(r.Pod(c.step) && r.Pod(c.particle_steps) && r.Pod(c.rebuilds) && r.Pod(c.lost) &&
        r.Pod(c.next_id) && r.Pod(c.dt) && r.Pod(c.range))) {
    return Corrupt("counters");
  }
  BLENDSIM_RETURN_IF_ERROR(ReadParticles(r, c.store));
  uint32_t nwalls;
  if (!r.Pod(nwalls) || nwalls != c.walls.size()) return Corrupt("walls");
  for (auto& wall : c.walls) {
    if (!(ReadMotion(r, wall.motion) && r.Pod(wall.load))) return Corrupt("wall state");
  }
  if (!(r.Vector(c.pairs) && r.Vector(c.wall_history))) return Corrupt("contact history");
  for (const auto& h : c.wall_history) {
    if (!ValidFeature(c.walls, h.wall, h.feature)) return Corrupt("wall history feature");
  }
  if (!(r.String(c.backend, 64) && r.Pod(c.section_bytes))) {
    return Corrupt("backend section");
  }
  return absl::OkStatus();
}

absl::Status ReadVersion1Or2(Reader& r, uint32_t version, CheckpointContent& c) {
  double wall_skin;
  uint8_t pending;
  if (!(r.Pod(c.step) && r.Pod(c.particle_steps) && r.Pod(c.rebuilds) && r.Pod(c.lost) &&
        r.Pod(c.next_id) && r.Pod(c.dt) && r.Pod(c.range) && r.Pod(wall_skin) && r.Pod(pending))) {
    return Corrupt("counters");
  }
  BLENDSIM_RETURN_IF_ERROR(ReadParticles(r, c.store));
  internal::CpuBackend::Section cpu;
  cpu.wall_skin = wall_skin;
  cpu.pending = pending != 0;
  if (!internal::CpuBackend::ReadLists(r, cpu)) return Corrupt("neighbour lists");
  uint32_t nwalls;
  if (!r.Pod(nwalls) || nwalls != c.walls.size()) return Corrupt("walls");
  cpu.walls.resize(nwalls);
  for (std::size_t w = 0; w < nwalls; ++w) {
    internal::WallRuntime& wall = c.walls[w];
    internal::CpuBackend::Section::Wall& rebuild = cpu.walls[w];
    if (!(ReadMotion(r, wall.motion) && r.Pod(rebuild.rebuild_rotation) &&
          r.Pod(rebuild.rebuild_translation) && r.Pod(rebuild.region_center_body) &&
          r.Pod(rebuild.region_radius) && r.Pod(wall.load))) {
      return Corrupt("wall state");
    }
  }
  // Version 1 has no ranges; version 2 files from before the chunks hold one per thread (they
  // do not fit, and Partition() draws new ones).
  if (version >= 2 && !r.Vector(cpu.part, 1u << 16)) return Corrupt("chunk ranges");
  // Read as a version 3 file: the history from the lists, the lists as the CPU section.
  BLENDSIM_RETURN_IF_ERROR(internal::CpuBackend::CheckSection(cpu, c.store.size(), c.walls));
  internal::HistoryFromLists(c.store.id(), cpu.nbr_offsets, cpu.nbr, cpu.nbr_state,
                             cpu.wall_offsets, cpu.wall_cand, cpu.wall_state, c.pairs,
                             c.wall_history);
  c.backend = "cpu";
  c.cpu_section = internal::CpuBackend::Stage(std::move(cpu));
  return absl::OkStatus();
}

// The backend section of `bytes` bytes at `in`'s position: staged by `backend` when `stage`,
// else passed over (null).
absl::StatusOr<std::unique_ptr<internal::Backend::StagedState>> ReadSection(
    std::istream& in, uint64_t bytes, bool stage, internal::Backend& backend,
    std::size_t particles) {
  Reader r(in, bytes);
  if (!stage) {
    if (!r.Skip(bytes)) return Corrupt("backend section");
    return nullptr;
  }
  BLENDSIM_ASSIGN_OR_RETURN(auto staged, backend.StageState(r, particles));
  if (r.left() != 0) return Corrupt("backend section length");
  return staged;
}

}  // namespace

absl::Status Simulation::ReadCheckpoint(std::istream& in, CheckpointUse use) {
  Impl& s = *impl_;
  Reader r(in);
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, kMagic, 8) != 0) {
    return absl::InvalidArgumentError("checkpoint: not a blendsim DEM checkpoint");
  }
  uint32_t version;
  uint64_t fingerprint;
  if (!r.Pod(version)) return Corrupt("header");
  if (version < kOldestReadable || version > kVersion) {
    return absl::InvalidArgumentError(absl::StrCat("checkpoint: version ", version,
                                                   " is not supported (expected ", kOldestReadable,
                                                   " to ", kVersion, ")"));
  }
  if (!r.Pod(fingerprint)) return Corrupt("header");
  if (fingerprint != s.config.fingerprint) {
    return absl::FailedPreconditionError(
        "checkpoint: was written by a simulation with different materials, walls, time step, "
        "skin or gravity");
  }
  CheckpointContent c;
  c.walls = s.walls;
  BLENDSIM_RETURN_IF_ERROR(version >= 3 ? ReadVersion3(r, c) : ReadVersion1Or2(r, version, c));
  const std::size_t n = c.store.size();
  const bool own = use == CheckpointUse::kBackendStateWhenItsOwn && c.backend == s.backend->name();
  // Version 3's section follows in the stream; a version 1 or 2 file's was read and checked
  // with its lists (and own means the backend is the CPU one, which staged it).
  std::unique_ptr<internal::Backend::StagedState> staged;
  if (version >= 3) {
    BLENDSIM_ASSIGN_OR_RETURN(staged, ReadSection(in, c.section_bytes, own, *s.backend, n));
  } else if (own) {
    staged = std::move(c.cpu_section);
  }
  c.cpu_section.reset();
  char end[4];
  in.read(end, 4);
  if (!in || std::memcmp(end, "END!", 4) != 0) return Corrupt("end marker");

  // Everything is read and fits: the run becomes the checkpoint's.
  s.backend->SyncStore();  // the backend's rows belong to the store being replaced
  s.state.store = std::move(c.store);
  s.state.step = c.step;
  s.state.next_id = c.next_id;
  s.state.range = c.range;
  s.counters.particle_steps = c.particle_steps;
  s.counters.rebuilds = c.rebuilds;
  s.counters.lost = c.lost;
  s.walls = std::move(c.walls);
  s.UpdateWallPoses();
  if (own) {
    s.backend->ApplyState(std::move(staged));
  } else {
    const std::size_t unplaced = s.backend->LoadPhysicalState(c.pairs, c.wall_history);
    if (unplaced > 0) {
      s.counters.warnings.push_back(
          absl::StrCat("checkpoint: ", unplaced,
                       " contact history entries found no neighbour-list entry and were dropped"));
    }
  }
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
