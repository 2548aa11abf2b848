#include "job_run.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <variant>

#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/common/version.h"
#include "blendsim/results/series_export.h"
#include "blendsim/spec/defaults.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/spec_io.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "job_kind.h"

namespace blendsim::runner {
namespace {

using Clock = std::chrono::steady_clock;
constexpr uint32_t kCheckpointFormat = 1;
constexpr double kProgressIntervalS = 0.5;  // wall clock
constexpr double kPollIntervalS = 0.2;      // wall clock between StopRequested polls

// FNV-1a over the deterministic serialization: a checkpoint only resumes the spec it came from.
uint64_t Fingerprint(const v1::JobSpec& spec) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    spec.SerializeToCodedStream(&coded);
  }
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::array<double, 3> ToArray(const blend::Vec3& v) { return {v.x(), v.y(), v.z()}; }

results::VesselRecord ToVesselRecord(const blend::Vessel& vessel) {
  results::VesselRecord out;
  out.name = vessel.name;
  for (const blend::Vec3& v : vessel.mesh.vertices) {
    out.vertices_m.insert(out.vertices_m.end(), {v.x(), v.y(), v.z()});
  }
  for (const auto& t : vessel.mesh.triangles)
    out.triangles.insert(out.triangles.end(), t.begin(), t.end());
  out.axis_point_m = ToArray(vessel.axis_point_m);
  out.axis_direction = ToArray(vessel.axis_direction.normalized());
  out.volume_m3 = vessel.volume_m3;
  return out;
}

results::BinCylinder ToBinCylinder(const blend::SamplingBin& bin) {
  return {ToArray(bin.center_m), ToArray(bin.axis_direction.normalized()), bin.radius_m,
          bin.height_m};
}

std::vector<std::string> BinNames(const std::vector<blend::SamplingBin>& bins) {
  std::vector<std::string> names;
  for (const auto& bin : bins) names.push_back(bin.name);
  return names;
}

// Steps needed to reach simulated time `target` from `now` (at least 1).
// walls.csv: one row per wall and save; every number in its shortest round-trip form.
constexpr const char* kWallLoadsHeader =
    "time_s,wall,fx_n,fy_n,fz_n,tx_n_m,ty_n_m,tz_n_m,impulse_x_n_s,impulse_y_n_s,"
    "impulse_z_n_s,angular_impulse_x_n_m_s,angular_impulse_y_n_m_s,angular_impulse_z_n_m_s";
// The header before the angular impulse columns (and six-digit numbers).
constexpr const char* kWallLoadsHeaderWithoutAngularImpulse =
    "time_s,wall,fx_n,fy_n,fz_n,tx_n_m,ty_n_m,tz_n_m,impulse_x_n_s,impulse_y_n_s,"
    "impulse_z_n_s";

std::string RoundTrip(double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return ec == std::errc() ? std::string(buffer, end) : absl::StrCat(v);
}

// A walls.csv of the previous layout (a run resumed after an upgrade) gets the angular
// impulse columns, empty in its old rows, so the file keeps one header.
absl::Status UpgradeWallLoads(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string header;
  if (!in || !std::getline(in, header) || header != kWallLoadsHeaderWithoutAngularImpulse) {
    return absl::OkStatus();
  }
  std::ostringstream rows;
  rows << kWallLoadsHeader << "\n";
  for (std::string line; std::getline(in, line);) rows << line << ",,,\n";
  in.close();
  const auto tmp = std::filesystem::path(path.string() + ".tmp");
  std::ofstream(tmp) << rows.str();
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    return absl::InternalError(absl::StrCat("cannot rewrite ", path.string(), ": ", ec.message()));
  return absl::OkStatus();
}

int64_t StepsUntil(double now, double target, double dt) {
  return std::max<int64_t>(1, static_cast<int64_t>(std::ceil((target - now) / dt - 1e-6)));
}

}  // namespace

VesselParts TurningVessel(const blend::Vessel& vessel) {
  VesselParts parts;
  parts.mesh = ToVesselRecord(vessel);
  parts.walls = {0};
  parts.axes = {parts.mesh.axis_direction};
  return parts;
}

std::optional<VesselParts> MeshWallParts(std::span<const dem::WallSpec> walls) {
  VesselParts parts;
  results::VesselRecord& mesh = parts.mesh;
  mesh.name = "mesh walls";
  for (int w = 0; w < static_cast<int>(walls.size()); ++w) {
    const dem::WallSpec& wall = walls[w];
    const auto* geometry = std::get_if<dem::MeshWall>(&wall.geometry);
    if (geometry == nullptr || geometry->mesh.triangles.empty()) continue;
    const int32_t part = static_cast<int32_t>(parts.walls.size());
    std::map<std::array<double, 3>, int32_t> index;  // this wall's vertices, merged
    for (const auto& triangle : geometry->mesh.triangles) {
      for (const dem::Vec3& v : triangle) {
        const std::array<double, 3> key = {v.x, v.y, v.z};
        auto [it, added] = index.emplace(key, static_cast<int32_t>(mesh.vertices_m.size() / 3));
        if (added) mesh.vertices_m.insert(mesh.vertices_m.end(), key.begin(), key.end());
        mesh.triangles.push_back(it->second);
      }
      mesh.triangle_part.push_back(part);
    }
    const dem::Vec3 a = wall.motion.axis_direction;
    const double n = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
    parts.axes.push_back(n > 0 ? std::array<double, 3>{a.x / n, a.y / n, a.z / n}
                               : std::array<double, 3>{0, 0, 1});
    if (part == 0) {
      const dem::Vec3 p = wall.motion.axis_point_m;
      mesh.axis_point_m = {p.x, p.y, p.z};
      mesh.axis_direction = parts.axes[0];
    }
    parts.walls.push_back(w);
    mesh.part_names.push_back(wall.name);
  }
  if (parts.walls.empty()) return std::nullopt;
  return parts;
}

double AngleAbout(const std::array<double, 9>& r, const std::array<double, 3>& a) {
  const double sine = 0.5 * (a[0] * (r[7] - r[5]) + a[1] * (r[2] - r[6]) + a[2] * (r[3] - r[1]));
  const double cosine = 0.5 * (r[0] + r[4] + r[8] - 1);
  return std::atan2(sine, cosine);
}

JobRun::JobRun(const v1::JobSpec& spec, const RunOptions& options, RunObserver& observer)
    : spec_(spec), options_(options), observer_(observer), started_(Clock::now()) {}

JobRun::~JobRun() = default;

void JobRun::EmitProgress(bool force) {
  const auto now = Clock::now();
  if (!force && Seconds(now - last_progress_) < kProgressIntervalS) return;
  last_progress_ = now;
  v1::Progress p;
  p.set_phase(kind_->PhaseName(*this));
  const double total = kind_->PlannedDuration(*this);
  p.set_simulated_time_s(sim_->time_s());
  p.set_duration_s(total);
  p.set_percent(std::clamp(100.0 * sim_->time_s() / total, 0.0, 100.0));
  const double wall = Seconds(now - started_);
  const double steps = static_cast<double>(sim_->particle_steps() - particle_steps_at_start_);
  p.set_particle_steps_per_s(wall > 0 ? steps / wall : 0);
  // This attempt's own rate: a resumed run did not simulate the time before its checkpoint.
  const double rate = wall > 0 ? (sim_->time_s() - time_at_start_) / wall : 0;
  p.set_eta_s(rate > 0 ? std::max(0.0, (total - sim_->time_s()) / rate) : -1);
  p.set_particles(static_cast<int64_t>(sim_->particles().size()));
  observer_.OnProgress(p);
}

void JobRun::EmitSetUpProgress(const std::string& phase, std::size_t done, std::size_t total) {
  const auto now = Clock::now();
  if (done < total && Seconds(now - last_progress_) < kProgressIntervalS) return;
  last_progress_ = now;
  v1::Progress p;
  p.set_phase(phase);
  p.set_particles(static_cast<int64_t>(total));
  p.set_placed(static_cast<int64_t>(done));
  const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1;
  p.set_percent(100.0 * fraction);
  const double wall = Seconds(now - started_);
  p.set_eta_s(fraction > 0 ? wall * (1 - fraction) / fraction : -1);
  p.set_duration_s(kind_->PlannedDuration(*this));
  observer_.OnProgress(p);
}

absl::Status JobRun::AdvanceTo(double target) {
  const double dt = sim_->time_step_s();
  const bool snapshots =
      snapshot_every_interval_ && (spec_.output().snapshots() || kind_->SnapshotsAlways());
  while (sim_->time_s() < target - 0.5 * dt) {
    double stop = target;
    if (snapshots) {
      BLENDSIM_RETURN_IF_ERROR(MaybeSnapshot());  // one due now (at the clock's start)
      stop = std::min(
          stop, kind_->ResultsTimeOrigin(*this) + state_.snapshots_written() * SnapshotInterval());
    }
    // Chunks of roughly kPollIntervalS wall time, estimated from the last chunk.
    const int64_t remaining = StepsUntil(sim_->time_s(), stop, dt);
    const int64_t chunk = std::min<int64_t>(remaining, chunk_steps_);
    const auto t0 = Clock::now();
    sim_->Step(chunk);
    const double took = Seconds(Clock::now() - t0);
    if (took > 0) {
      chunk_steps_ = std::clamp<int64_t>(
          static_cast<int64_t>(static_cast<double>(chunk) * kPollIntervalS / took), 10, 100000);
    }
    if (snapshots) BLENDSIM_RETURN_IF_ERROR(MaybeSnapshot());
    EmitProgress(false);
    if (observer_.StopRequested()) {
      BLENDSIM_RETURN_IF_ERROR(WriteCheckpoint());
      return absl::CancelledError("run stopped on request; checkpoint written");
    }
    const double interval =
        options_.checkpoint_interval_s > 0
            ? options_.checkpoint_interval_s
            : (spec_.output().checkpoint_interval_s() > 0 ? spec_.output().checkpoint_interval_s()
                                                          : spec::kCheckpointIntervalS);
    if (Seconds(Clock::now() - last_checkpoint_) >= interval) {
      BLENDSIM_RETURN_IF_ERROR(WriteCheckpoint());
    }
  }
  return absl::OkStatus();
}

absl::Status JobRun::CreateSimulation(dem::SimulationConfig config, std::istream* engine) {
  if (engine) {
    BLENDSIM_ASSIGN_OR_RETURN(sim_, dem::Simulation::Restore(std::move(config), *engine));
  } else {
    BLENDSIM_ASSIGN_OR_RETURN(sim_, dem::Simulation::Create(std::move(config)));
  }
  return absl::OkStatus();
}

double JobRun::SaveInterval() const { return spec::SaveIntervalS(spec_); }

double JobRun::SnapshotInterval() const {
  return spec_.output().snapshot_interval_s() > 0 ? spec_.output().snapshot_interval_s()
                                                  : SaveInterval();
}

double JobRun::ResultsTime() const { return sim_->time_s() - kind_->ResultsTimeOrigin(*this); }

absl::Status JobRun::OpenResults() {
  const std::string path = (options_.out_dir / "results.h5").string();
  vessel_ = kind_->ResultsVessel(*this);
  const bool resumed = state_.series_size() > 0 || state_.snapshots_written() > 0;
  if (resumed && std::filesystem::exists(path)) {
    auto opened = results::ResultsWriter::Open(path);
    if (opened.ok()) {
      writer_ = *std::move(opened);
      BLENDSIM_RETURN_IF_ERROR(
          writer_->KeepFirst(state_.series_size(), state_.snapshots_written()));
      if (writer_->series_rows() == state_.series_size()) return absl::OkStatus();
      writer_.reset();  // out of step with the checkpoint: rewrite from the checkpoint
    }
  }
  results::WriterOptions options;
  options.blend_series = kind_->HasBlendSeries();
  const std::vector<blend::SamplingBin> bins = kind_->SamplingBins();
  options.bin_names = BinNames(bins);
  options.n_bins = static_cast<int>(bins.size());
  for (const auto& bin : bins) options.bin_cylinders.push_back(ToBinCylinder(bin));
  if (vessel_) options.vessel = vessel_->mesh;
  BLENDSIM_ASSIGN_OR_RETURN(writer_, results::ResultsWriter::Create(path, options));
  // What is known before the run: a file the run never finishes still names its job.
  BLENDSIM_RETURN_IF_ERROR(writer_->WriteRunMetadata(Metadata()));
  for (const auto& point : state_.series()) {
    BLENDSIM_RETURN_IF_ERROR(writer_->AppendSeriesRow(ToSeriesRow(point)));
  }
  if (state_.snapshots_written() > 0) {
    AddWarning(absl::StrCat("resumed without the earlier results file: the first ",
                            state_.snapshots_written(), " particle snapshots are missing"));
  }
  return absl::OkStatus();
}

void JobRun::AddKindSeries(results::NamedSeries series) {
  for (results::NamedSeries& s : kind_series_) {
    if (s.name == series.name) {
      s = std::move(series);
      return;
    }
  }
  kind_series_.push_back(std::move(series));
}

void JobRun::AddWarning(const std::string& warning) {
  for (const auto& w : state_.report().warnings()) {
    if (w == warning) return;
  }
  state_.mutable_report()->add_warnings(warning);
}

absl::Status JobRun::MaybeSnapshot() {
  if (!spec_.output().snapshots() && !kind_->SnapshotsAlways()) return absl::OkStatus();
  const double due = state_.snapshots_written() * SnapshotInterval();
  if (ResultsTime() < due - 0.5 * sim_->time_step_s()) return absl::OkStatus();
  const auto& p = sim_->particles();
  const std::size_t n = p.size();
  std::vector<double> positions(3 * n), velocities(3 * n), angular(3 * n);
  std::vector<int64_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions[3 * i] = p.x()[i];
    positions[3 * i + 1] = p.y()[i];
    positions[3 * i + 2] = p.z()[i];
    velocities[3 * i] = p.vx()[i];
    velocities[3 * i + 1] = p.vy()[i];
    velocities[3 * i + 2] = p.vz()[i];
    angular[3 * i] = p.wx()[i];
    angular[3 * i + 1] = p.wy()[i];
    angular[3 * i + 2] = p.wz()[i];
    ids[i] = static_cast<int64_t>(p.id()[i]);
  }
  results::SnapshotView view;
  const double now = ResultsTime();
  view.time_s = std::abs(now - due) <= sim_->time_step_s() ? due : now;
  view.engine_time_s = now;
  view.positions_m = positions;
  view.radii_m = p.radius();
  view.material_index = p.material();
  view.velocities_m_s = velocities;
  view.ids = ids;
  view.angular_velocities_rad_s = angular;
  std::vector<results::VesselPose> poses;
  if (vessel_) {
    for (std::size_t part = 0; part < vessel_->walls.size(); ++part) {
      const dem::WallPose pose = sim_->wall_pose(vessel_->walls[part]);
      results::VesselPose& out = poses.emplace_back();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out.rotation[3 * i + j] = pose.rotation[i][j];
      }
      out.translation_m = {pose.translation_m.x, pose.translation_m.y, pose.translation_m.z};
      out.angle_rad = AngleAbout(out.rotation, vessel_->axes[part]);
    }
  }
  view.vessel_poses = poses;
  BLENDSIM_RETURN_IF_ERROR(writer_->AppendSnapshot(view));
  state_.set_snapshots_written(state_.snapshots_written() + 1);
  return absl::OkStatus();
}

absl::Status JobRun::WriteWallLoads() {
  if (sim_->num_walls() == 0) return absl::OkStatus();
  const auto path = options_.out_dir / "walls.csv";
  if (!wall_loads_upgraded_) {  // once per attempt: a file of the previous layout is resumed
    BLENDSIM_RETURN_IF_ERROR(UpgradeWallLoads(path));
    wall_loads_upgraded_ = true;
  }
  const bool fresh = !std::filesystem::exists(path);
  std::ofstream out(path, std::ios::app);
  if (fresh) out << kWallLoadsHeader << "\n";
  for (int w = 0; w < sim_->num_walls(); ++w) {
    const dem::WallLoad& load = sim_->wall_load(w);
    out << RoundTrip(ResultsTime()) << "," << sim_->wall(w).name;
    for (const dem::Vec3& v :
         {load.force_n, load.torque_n_m, load.impulse_n_s, load.angular_impulse_n_m_s}) {
      out << "," << RoundTrip(v.x) << "," << RoundTrip(v.y) << "," << RoundTrip(v.z);
    }
    out << "\n";
  }
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", path.string()));
  return absl::OkStatus();
}

absl::Status JobRun::WriteCheckpoint() {
  if (writer_) BLENDSIM_RETURN_IF_ERROR(writer_->Flush());
  std::ostringstream engine;
  BLENDSIM_RETURN_IF_ERROR(sim_->WriteCheckpoint(engine));
  state_.set_format_version(kCheckpointFormat);
  state_.set_spec_fingerprint(Fingerprint(spec_));
  state_.set_engine(engine.str());
  const auto path = options_.out_dir / "checkpoint.bin";
  const auto tmp = options_.out_dir / "checkpoint.bin.tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!state_.SerializeToOstream(&out) || !out.flush()) {
      return absl::InternalError(absl::StrCat("cannot write checkpoint ", tmp.string()));
    }
  }
  std::filesystem::rename(tmp, path);
  state_.clear_engine();
  last_checkpoint_ = Clock::now();
  observer_.OnCheckpoint(path, state_.series_size());
  return absl::OkStatus();
}

absl::StatusOr<v1::RunnerCheckpoint> JobRun::ReadRunnerCheckpoint(
    const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  v1::RunnerCheckpoint saved;
  if (!in || !saved.ParseFromIstream(&in)) {
    return absl::DataLossError(absl::StrCat("cannot read checkpoint ", file.string()));
  }
  if (saved.format_version() != kCheckpointFormat) {
    return absl::FailedPreconditionError(
        absl::StrCat("checkpoint format ", saved.format_version(), " is not ", kCheckpointFormat));
  }
  if (saved.spec_fingerprint() != Fingerprint(spec_)) {
    return absl::FailedPreconditionError("checkpoint belongs to a different job spec");
  }
  return saved;
}

results::RunMetadata JobRun::Metadata() const {
  const auto& report = state_.report();
  results::RunMetadata meta;
  meta.name = spec_.name();
  meta.spec_json = spec::JobSpecToJson(spec_);
  meta.software = {kVersion, kCompiler, kBuildType};
  meta.particle_count = report.particles();
  meta.time_step_s = report.time_step_s();
  meta.vessel_volume_m3 = report.vessel_volume_m3();
  meta.fill_mass_kg = report.fill_mass_kg();
  meta.material_names = material_names_;
  for (const auto& c : report.components()) {
    meta.components.push_back({c.material(), c.scale_factor(), c.particles(),
                               c.requested_mass_fraction_pct(), c.actual_mass_fraction_pct()});
  }
  meta.warnings.assign(report.warnings().begin(), report.warnings().end());
  const auto& e = report.end_point();
  meta.end_point = {e.reached(), e.first_index(), e.stable_index(), e.first_time_s(),
                    e.stable_time_s()};
  return meta;
}

absl::Status JobRun::Finish() {
  kind_->Conclude(*this);
  const results::RunMetadata meta = Metadata();
  BLENDSIM_RETURN_IF_ERROR(writer_->WriteRunMetadata(meta));
  BLENDSIM_RETURN_IF_ERROR(WriteMeasurementsAndKindSeries(false));
  BLENDSIM_RETURN_IF_ERROR(writer_->Close());
  if (!kind_->HasBlendSeries()) return absl::OkStatus();  // its quantities are in results.h5

  std::vector<results::SeriesRow> rows;
  for (const auto& p : state_.series()) rows.push_back(ToSeriesRow(p));
  const std::vector<std::string> names = BinNames(kind_->SamplingBins());
  std::ofstream(options_.out_dir / "series.csv") << results::SeriesToCsv(rows, names);
  std::ofstream(options_.out_dir / "series.json")
      << results::SeriesToJson(rows, names, kind_->HasEndPoint() ? &meta.end_point : nullptr);
  return absl::OkStatus();
}

absl::Status JobRun::WriteMeasurementsAndKindSeries(bool partial) {
  std::vector<results::MeasurementRecord> measurements;
  for (const v1::Measurement& m : state_.report().measurements()) {
    if (m.name().starts_with('_')) continue;  // a kind's internal record
    results::MeasurementRecord& r = measurements.emplace_back(results::MeasurementRecord{
        m.name(), m.unit(), kind_->MeasurementDescription(m.name()), m.mean(), m.sd(),
        std::vector<double>(m.samples().begin(), m.samples().end()),
        std::vector<double>(m.sample_times_s().begin(), m.sample_times_s().end())});
    if (partial) {  // the kind's Conclude() has not run: the mean and SD of the samples so far
      const double count = static_cast<double>(r.samples.size());
      double sum = 0, squares = 0;
      for (double x : r.samples) sum += x;
      r.mean = count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
      for (double x : r.samples) squares += (x - r.mean) * (x - r.mean);
      r.sd =
          count > 1 ? std::sqrt(squares / (count - 1)) : std::numeric_limits<double>::quiet_NaN();
      r.description =
          absl::StrCat(r.description, r.description.empty() ? "" : "; ",
                       "partial: the run was stopped after ", r.samples.size(), " samples");
    }
  }
  if (!measurements.empty()) BLENDSIM_RETURN_IF_ERROR(writer_->WriteMeasurements(measurements));
  for (const results::NamedSeries& series : kind_series_) {
    BLENDSIM_RETURN_IF_ERROR(writer_->WriteNamedSeries(series));
  }
  return absl::OkStatus();
}

absl::StatusOr<RunResult> JobRun::Run() {
  BLENDSIM_RETURN_IF_ERROR(spec::ValidateJobSpec(spec_));
  BLENDSIM_ASSIGN_OR_RETURN(kind_, MakeJobKind(spec_));
  std::error_code ec;
  std::filesystem::create_directories(options_.out_dir, ec);
  if (ec) {
    return absl::InvalidArgumentError(absl::StrCat("cannot create output directory ",
                                                   options_.out_dir.string(), ": ", ec.message()));
  }
  std::optional<v1::RunnerCheckpoint> saved;
  std::optional<std::istringstream> engine;
  if (options_.resume_checkpoint) {
    BLENDSIM_ASSIGN_OR_RETURN(saved, ReadRunnerCheckpoint(*options_.resume_checkpoint));
    engine.emplace(std::move(*saved->mutable_engine()));  // moved, not copied (hundreds of MB)
  }
  BLENDSIM_RETURN_IF_ERROR(kind_->SetUp(*this, engine ? &*engine : nullptr));
  if (saved) {
    saved->clear_engine();
    state_ = *std::move(saved);
    kind_->Restore(*this);
  } else {
    kind_->StartFresh(*this);
  }
  auto* report = state_.mutable_report();
  report->set_particles(static_cast<int64_t>(sim_->particles().size()));
  report->set_time_step_s(sim_->time_step_s());
  for (const auto& w : sim_->warnings()) AddWarning(w);
  observer_.OnReport(*report);
  particle_steps_at_start_ = sim_->particle_steps();
  time_at_start_ = sim_->time_s();
  EmitProgress(true);

  BLENDSIM_RETURN_IF_ERROR(kind_->Prepare(*this));
  BLENDSIM_RETURN_IF_ERROR(OpenResults());
  if (absl::Status executed = kind_->Execute(*this); !executed.ok()) {
    if (executed.code() == absl::StatusCode::kCancelled && writer_) {
      // A stopped run keeps what it measured so far beside its snapshots and series.
      if (absl::Status kept = WriteMeasurementsAndKindSeries(true); !kept.ok()) {
        return absl::Status(executed.code(),
                            absl::StrCat(executed.message(), "; ", kept.message()));
      }
      (void)writer_->Flush();
    }
    return executed;
  }
  EmitProgress(true);
  BLENDSIM_RETURN_IF_ERROR(Finish());

  RunResult result;
  result.report = state_.report();
  result.series.assign(state_.series().begin(), state_.series().end());
  result.results_file = options_.out_dir / "results.h5";
  return result;
}

}  // namespace blendsim::runner
