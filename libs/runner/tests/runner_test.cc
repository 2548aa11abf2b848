#include "blendsim/runner/runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "blendsim/common/version.h"
#include "blendsim/results/results_file.h"
#include "blendsim/spec/spec_files.h"
#include "blendsim/spec/spec_io.h"
#include "google/protobuf/util/message_differencer.h"
#include "test_specs.h"

namespace blendsim::runner {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;

std::vector<fs::path>& CreatedDirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}

// Removes the test's output directories when the test program ends.
class RemoveTempDirs : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ignored;
    for (const fs::path& dir : CreatedDirs()) fs::remove_all(dir, ignored);
  }
};
::testing::Environment* const kRemoveTempDirs =
    ::testing::AddGlobalTestEnvironment(new RemoveTempDirs);

fs::path TempDir(const std::string& name) {
  // Per process: concurrent runs of this test (another build tree, CI) must not share files.
  const fs::path dir =
      fs::temp_directory_path() / ("blendsim_runner_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  CreatedDirs().push_back(dir);
  return dir;
}

RunOptions Options(const fs::path& out_dir, std::optional<fs::path> resume = std::nullopt) {
  RunOptions options;
  options.out_dir = out_dir;
  options.resume_checkpoint = std::move(resume);
  return options;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

v1::JobSpec Parse(const std::string& yaml) {
  auto spec = spec::ParseJobSpec(yaml);
  EXPECT_TRUE(spec.ok()) << spec.status();
  return *spec;
}

using test_specs::DrumJob;
using test_specs::kSoftMaterials;

class StopAfterPolls : public RunObserver {
 public:
  explicit StopAfterPolls(int polls) : polls_(polls) {}
  bool StopRequested() override { return polls_ >= 0 && --polls_ < 0; }
  void OnCheckpoint(const fs::path& file, int series_points) override {
    checkpoints_++;
    last_series_points_ = series_points;
  }
  void OnSeriesPoint(const v1::SeriesPoint& p) override { points_.push_back(p); }
  void OnProgress(const v1::Progress& p) override { filled_ |= p.phase() == "filling"; }
  bool filled_ = false;  // reported progress of a filling
  int checkpoints_ = 0;
  int last_series_points_ = -1;
  std::vector<v1::SeriesPoint> points_;

 private:
  int polls_;
};

TEST(RunJob, InvalidSpecIsRefusedWithFieldPaths) {
  v1::JobSpec spec = Parse(DrumJob(0.2));
  spec.mutable_blending()->mutable_vessel()->set_speed_rpm(-5);
  spec.mutable_materials(0)->set_density_kg_m3(0);
  RunObserver observer;
  auto result = RunJob(spec, Options(TempDir("invalid")), observer);
  ASSERT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(result.status().message().find("blending.vessel.speed_rpm"), std::string::npos);
  EXPECT_NE(result.status().message().find("materials[0].density_kg_m3"), std::string::npos);
}

TEST(RunJob, ASweepIsAParentJobThatOnlyAServerRuns) {
  v1::JobSpec spec;
  *spec.mutable_sweep()->mutable_base() = Parse(DrumJob(0.2));
  auto* axis = spec.mutable_sweep()->add_axes();
  axis->set_field("blending.vessel.speed_rpm");
  axis->add_values()->set_number_value(60);
  RunObserver observer;
  const fs::path dir = TempDir("sweep");
  auto result = RunJob(spec, Options(dir / "out"), observer);
  ASSERT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument) << result.status();
  EXPECT_NE(result.status().message().find("sweep is a parent job"), std::string::npos)
      << result.status();
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(RunJob, SimulationJobWritesSnapshotsAndWallLoads) {
  const auto dir = TempDir("drop");
  v1::JobSpec spec = Parse(std::string(kSoftMaterials) + R"(
engine: {threads: 1}
output: {save_interval_s: 0.01}
simulation:
  duration_s: 0.05
  particles:
    - {position_m: {z: 0.01}, radius_m: 0.002, material: api}
    - {position_m: {x: 0.01, z: 0.01}, radius_m: 0.002, material: filler}
  walls: [{name: floor, material: steel, plane: {normal: {z: 1}}}]
)");
  RunObserver observer;
  auto result = RunJob(spec, Options(dir), observer);
  ASSERT_TRUE(result.ok()) << result.status();
  auto snapshots = results::ListSnapshots((dir / "results.h5").string());
  ASSERT_TRUE(snapshots.ok()) << snapshots.status();
  EXPECT_EQ(snapshots->size(), 6u);  // t = 0, 0.01, ..., 0.05
  auto last = results::ReadSnapshot((dir / "results.h5").string(), 5);
  ASSERT_TRUE(last.ok()) << last.status();
  EXPECT_EQ(last->radii_m.size(), 2u);
  EXPECT_LT(last->positions_m[2], 0.01);  // fell
  std::ifstream walls(dir / "walls.csv");
  std::string line;
  int rows = 0;
  while (std::getline(walls, line)) rows++;
  EXPECT_EQ(rows, 1 + 5);  // header + one row per save interval
}

// A snapshot interval finer than the save interval is honoured: a snapshot at every 5 ms with
// its nominal time, the engine's time within a step of it, the particles' ids and spins; and
// walls.csv holds every number in full (shortest round-trip) and the angular impulse.
TEST(RunJob, AFinerSnapshotIntervalIsHonouredWithNominalTimesIdsAndSpins) {
  const auto dir = TempDir("fine_snapshots");
  v1::JobSpec spec = Parse(std::string(kSoftMaterials) + R"(
engine: {threads: 1}
output: {save_interval_s: 0.01, snapshot_interval_s: 0.005}
simulation:
  duration_s: 0.03
  particles:
    - {position_m: {z: 0.0021}, radius_m: 0.002, material: api, angular_velocity_rad_s: {y: 30}}
    - {position_m: {x: 0.01, z: 0.01}, radius_m: 0.002, material: filler}
  walls: [{name: floor, material: steel, plane: {normal: {z: 1}}}]
)");
  RunObserver observer;
  auto result = RunJob(spec, Options(dir), observer);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::string h5 = (dir / "results.h5").string();
  auto snapshots = results::ListSnapshots(h5);
  ASSERT_TRUE(snapshots.ok()) << snapshots.status();
  ASSERT_EQ(snapshots->size(), 7u);  // t = 0, 0.005, ..., 0.03
  const double dt = result->report.time_step_s();
  for (const results::SnapshotInfo& info : *snapshots) {
    auto snapshot = results::ReadSnapshot(h5, info.index);
    ASSERT_TRUE(snapshot.ok()) << snapshot.status();
    EXPECT_EQ(snapshot->time_s, info.index * 0.005);
    EXPECT_LE(std::abs(snapshot->engine_time_s - snapshot->time_s), dt) << info.index;
    ASSERT_EQ(snapshot->ids.size(), 2u);
    ASSERT_EQ(snapshot->angular_velocities_rad_s.size(), 6u);
    EXPECT_NE(snapshot->ids[0], snapshot->ids[1]);
    if (info.index == 0) {
      EXPECT_EQ(snapshot->angular_velocities_rad_s[1], 30.0);
    }
  }
  std::ifstream walls(dir / "walls.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(walls, header));
  EXPECT_EQ(header,
            "time_s,wall,fx_n,fy_n,fz_n,tx_n_m,ty_n_m,tz_n_m,impulse_x_n_s,impulse_y_n_s,"
            "impulse_z_n_s,angular_impulse_x_n_m_s,angular_impulse_y_n_m_s,"
            "angular_impulse_z_n_m_s");
  int rows = 0;
  bool long_number = false;
  while (std::getline(walls, row)) {
    const std::vector<std::string> cells = absl::StrSplit(row, ',');
    ASSERT_EQ(cells.size(), 14u) << row;
    for (std::size_t c = 2; c < cells.size(); ++c) {
      double v = 0;
      EXPECT_TRUE(absl::SimpleAtod(cells[c], &v)) << cells[c];
      long_number |= cells[c].find_first_of("123456789") != std::string::npos &&
                     cells[c].size() > 10;  // more than six significant digits
    }
    ++rows;
  }
  EXPECT_EQ(rows, 3);  // one per save interval
  EXPECT_TRUE(long_number);
}

// A run stopped under the previous walls.csv layout (11 columns, no angular impulse) and
// resumed under this one keeps one header: its old rows get the three columns, empty.
TEST(RunJob, AResumedRunUpgradesAWallsCsvOfThePreviousLayout) {
  const auto dir = TempDir("walls_upgrade");
  v1::JobSpec spec = Parse(std::string(kSoftMaterials) + R"(
engine: {threads: 1}
output: {save_interval_s: 0.01}
simulation:
  duration_s: 0.08
  particles:
    - {position_m: {z: 0.0021}, radius_m: 0.002, material: api}
  walls: [{name: floor, material: steel, plane: {normal: {z: 1}}}]
)");
  StopAfterPolls stopper(3);
  auto stopped = RunJob(spec, Options(dir), stopper);
  ASSERT_EQ(stopped.status().code(), absl::StatusCode::kCancelled) << stopped.status();
  std::vector<std::string> old_rows;
  {
    std::ifstream in(dir / "walls.csv");
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    while (std::getline(in, line)) {
      const std::vector<std::string> cells = absl::StrSplit(line, ',');
      ASSERT_EQ(cells.size(), 14u);
      old_rows.push_back(absl::StrJoin(cells.begin(), cells.begin() + 11, ","));
    }
  }
  ASSERT_GE(old_rows.size(), 1u);
  ASSERT_LT(old_rows.size(), 8u);
  {
    std::ofstream out(dir / "walls.csv");  // as the previous layout wrote it
    out << "time_s,wall,fx_n,fy_n,fz_n,tx_n_m,ty_n_m,tz_n_m,impulse_x_n_s,impulse_y_n_s,"
           "impulse_z_n_s\n";
    for (const std::string& row : old_rows) out << row << "\n";
  }
  StopAfterPolls never(-1);
  auto resumed = RunJob(spec, Options(dir, dir / "checkpoint.bin"), never);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  const std::string text = ReadText(dir / "walls.csv");
  std::istringstream in(text);
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_TRUE(absl::EndsWith(header, ",angular_impulse_z_n_m_s")) << header;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = absl::StrSplit(line, ',');
    ASSERT_EQ(cells.size(), 14u) << line;
    if (rows < old_rows.size()) {
      EXPECT_EQ(line, old_rows[rows] + ",,,");
    } else {
      EXPECT_FALSE(cells[13].empty()) << line;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 8u) << old_rows.size() << " old rows\n" << text;  // one per save, none twice
}

// A simulation job's mesh walls are its results file's vessel, posed at every snapshot: a
// square paddle (two triangles, four vertices) below the floor turns about z at 100 rpm, so at
// t its vertices are the rest ones turned by 2 pi (100 / 60) t about z (30 degrees every
// 0.05 s save interval, never a whole revolution); the floor plane is no part of it.
TEST(RunJob, ASimulationJobsMeshWallsAreDrawnInTheirPoseAtEachSnapshot) {
  const auto dir = TempDir("paddle");
  std::ofstream(dir / "paddle.stl") << R"(solid paddle
facet normal 0 0 1
outer loop
vertex -0.03 -0.01 -0.005
vertex 0.03 -0.01 -0.005
vertex 0.03 0.01 -0.005
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.03 -0.01 -0.005
vertex 0.03 0.01 -0.005
vertex -0.03 0.01 -0.005
endloop
endfacet
endsolid paddle
)";
  v1::JobSpec spec = Parse(std::string(kSoftMaterials) + R"(
engine: {threads: 1}
output: {save_interval_s: 0.05}
simulation:
  duration_s: 0.2
  particles:
    - {position_m: {z: 0.01}, radius_m: 0.002, material: api}
  walls:
    - {name: floor, material: steel, plane: {normal: {z: 1}}}
    - name: paddle
      material: steel
      mesh: {stl_path: paddle.stl}
      motion: {rotation: {axis_direction: {z: 1}, speed_rpm: 100}}
)");
  auto files = spec::AttachSpecFiles(spec, dir);
  ASSERT_TRUE(files.ok()) << files.status();
  RunOptions options = Options(dir);
  options.files = *files;
  RunObserver observer;
  auto result = RunJob(spec, options, observer);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::string h5 = (dir / "results.h5").string();
  auto vessel = results::ReadVessel(h5);
  ASSERT_TRUE(vessel.ok()) << vessel.status();
  EXPECT_THAT(vessel->part_names, ElementsAre("paddle"));
  EXPECT_THAT(vessel->triangle_part, ElementsAre(0, 0));
  ASSERT_EQ(vessel->vertices_m.size(), 3u * 4);  // the shared diagonal merged
  ASSERT_EQ(vessel->triangles.size(), 3u * 2);
  auto snapshots = results::ListSnapshots(h5);
  ASSERT_TRUE(snapshots.ok()) << snapshots.status();
  ASSERT_EQ(snapshots->size(), 5u);  // t = 0, 0.05, ..., 0.2
  double largest_error = 0;
  for (const results::SnapshotInfo& info : *snapshots) {
    auto snapshot = results::ReadSnapshot(h5, info.index);
    ASSERT_TRUE(snapshot.ok()) << snapshot.status();
    // The nominal time, and the engine's time of the state (the poses') within a step of it.
    EXPECT_EQ(snapshot->time_s, info.index * 0.05);
    EXPECT_LE(std::abs(snapshot->engine_time_s - snapshot->time_s), result->report.time_step_s());
    const double angle = 2 * std::numbers::pi * 100.0 / 60.0 * snapshot->engine_time_s;
    ASSERT_EQ(snapshot->vessel_poses.size(), 1u);
    EXPECT_NEAR(snapshot->vessel_poses[0].angle_rad, std::remainder(angle, 2 * std::numbers::pi),
                1e-9)
        << "t = " << snapshot->time_s;
    ASSERT_EQ(snapshot->vessel_vertices_m.size(), vessel->vertices_m.size());
    for (std::size_t v = 0; v < 4; ++v) {
      const double x = vessel->vertices_m[3 * v], y = vessel->vertices_m[3 * v + 1];
      const double want[3] = {std::cos(angle) * x - std::sin(angle) * y,
                              std::sin(angle) * x + std::cos(angle) * y,
                              vessel->vertices_m[3 * v + 2]};
      for (int d = 0; d < 3; ++d) {
        largest_error =
            std::max(largest_error, std::abs(snapshot->vessel_vertices_m[3 * v + d] - want[d]));
      }
    }
  }
  EXPECT_LT(largest_error, 1e-12);
  std::printf("paddle vertices: largest deviation from the turned rest vertices %.3g m\n",
              largest_error);
  std::ifstream in(dir / "results.xdmf");
  const std::string xdmf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(xdmf.find("results.h5:/snapshots/000003/vessel_vertices_m"), std::string::npos);
  auto series = results::ReadSeries(h5);  // no blend series in a simulation job's file
  ASSERT_TRUE(series.ok()) << series.status();
  EXPECT_TRUE(series->empty());
}

TEST(RunJob, BlendingJobProducesSeriesAndEndPoint) {
  const auto dir = TempDir("drum");
  v1::JobSpec spec = Parse(DrumJob(2.5));
  RunObserver observer;
  auto result = RunJob(spec, Options(dir), observer);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->series.size(), 6u);  // T_0 .. T_5, one revolution (0.5 s) apart
  EXPECT_EQ(result->report.components_size(), 2);
  EXPECT_GT(result->report.particles(), 100);
  EXPECT_EQ(result->series[0].bin_content_pct_size(), 8);  // the default eight bins
  // Loaded API on top: at T_0 the top bins hold far more API than the bottom ones.
  EXPECT_GT(result->series[0].cu_pct(), 20.0);
  // Every T_i sees the vessel in its rest orientation, so the bins in the bottom layer hold
  // powder (the top ones may not: the turning bed's surface is inclined).
  // Mixing: the whole-bed indices move from the top-loaded state towards random.
  EXPECT_GT(result->series.back().lacey_index(), result->series[0].lacey_index() + 0.1);
  EXPECT_LT(result->series.back().grid_rsd_pct(), 0.6 * result->series[0].grid_rsd_pct());
  auto names = results::ReadBinNames(result->results_file.string());
  ASSERT_TRUE(names.ok()) << names.status();
  for (const auto& point : result->series) {
    for (int b = 0; b < point.bin_particles_size(); ++b) {
      if ((*names)[b].ends_with("bottom")) {
        EXPECT_GT(point.bin_particles(b), 0) << (*names)[b] << " at T_" << point.index();
      }
    }
  }
  auto rows = results::ReadSeries(result->results_file.string());
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 6u);
  EXPECT_DOUBLE_EQ((*rows)[3].cu_pct, result->series[3].cu_pct());
  EXPECT_TRUE(fs::exists(dir / "series.csv"));
  EXPECT_TRUE(fs::exists(dir / "results.xdmf"));
}

// CU needs bins that hold enough particles: four user bins, two layers of two, each about
// a fifth of the 500-particle bed (the default eight hold 4-9 here, too few for CU). API loaded
// on top: at T_0 the upper bins are rich and the lower ones empty of API; turning mixes them.
TEST(RunJob, CuFallsInUserBinsAsTheDrumMixes) {
  std::string yaml = DrumJob(2.5);
  yaml += R"(
  sampling:
    min_particles_per_bin: 15
    bins:
      - {name: upper-left, center_m: {x: -0.007, y: 0, z: -0.010}, radius_m: 0.0075, height_m: 0.007}
      - {name: upper-right, center_m: {x: 0.007, y: 0, z: -0.010}, radius_m: 0.0075, height_m: 0.007}
      - {name: lower-left, center_m: {x: -0.007, y: 0, z: -0.019}, radius_m: 0.0075, height_m: 0.007}
      - {name: lower-right, center_m: {x: 0.007, y: 0, z: -0.019}, radius_m: 0.0075, height_m: 0.007}
)";
  RunObserver observer;
  const v1::JobSpec spec = Parse(yaml);
  auto result = RunJob(spec, Options(TempDir("cu")), observer);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->series.size(), 6u);
  for (const auto& point : result->series) {
    ASSERT_EQ(point.bin_particles_size(), 4);
    for (int b = 0; b < 4; ++b) EXPECT_GE(point.bin_particles(b), 15) << "T_" << point.index();
  }
  const auto& first = result->series.front();
  const auto& last = result->series.back();
  EXPECT_GT(first.cu_pct(), 60.0);
  EXPECT_LT(last.cu_pct(), 0.6 * first.cu_pct());
  EXPECT_GT(last.lacey_index(), first.lacey_index() + 0.1);

  // The report and the results file name the bins; the file holds them as the spec gives them,
  // the drum's mesh, the spec and the software.
  EXPECT_THAT(result->report.bin_names(),
              ElementsAre("upper-left", "upper-right", "lower-left", "lower-right"));
  const std::string h5 = result->results_file.string();
  auto names = results::ReadBinNames(h5);
  ASSERT_TRUE(names.ok()) << names.status();
  EXPECT_THAT(*names, ElementsAre("upper-left", "upper-right", "lower-left", "lower-right"));
  auto bins = results::ReadBinCylinders(h5);
  ASSERT_TRUE(bins.ok()) << bins.status();
  ASSERT_EQ(bins->size(), 4u);
  EXPECT_THAT((*bins)[3].center_m, ElementsAre(0.007, 0.0, -0.019));
  EXPECT_THAT((*bins)[3].axis_direction, ElementsAre(0.0, 0.0, 1.0));
  EXPECT_EQ((*bins)[3].radius_m, 0.0075);
  EXPECT_EQ((*bins)[3].height_m, 0.007);
  auto vessel = results::ReadVessel(h5);
  ASSERT_TRUE(vessel.ok()) << vessel.status();
  EXPECT_EQ(vessel->volume_m3, result->report.vessel_volume_m3());
  // The mesh encloses the reported volume (divergence theorem over its triangles).
  double volume = 0;
  const auto& x = vessel->vertices_m;
  for (size_t t = 0; t + 2 < vessel->triangles.size(); t += 3) {
    const double* a = &x[3 * vessel->triangles[t]];
    const double* b = &x[3 * vessel->triangles[t + 1]];
    const double* c = &x[3 * vessel->triangles[t + 2]];
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
               a[2] * (b[0] * c[1] - b[1] * c[0])) /
              6;
  }
  EXPECT_NEAR(volume, vessel->volume_m3, 1e-9 * vessel->volume_m3);
  auto meta = results::ReadRunMetadata(h5);
  ASSERT_TRUE(meta.ok()) << meta.status();
  auto stored = spec::ParseJobSpec(meta->spec_json);
  ASSERT_TRUE(stored.ok()) << stored.status();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*stored, spec));
  EXPECT_EQ(meta->software.version, kVersion);
  EXPECT_EQ(meta->software.build_type, kBuildType);
  EXPECT_FALSE(meta->software.compiler.empty());
}

TEST(RunJob, StopAndResumeMatchesUninterruptedRun) {
  const v1::JobSpec spec = Parse(DrumJob(1.5));
  RunObserver plain;
  auto reference = RunJob(spec, Options(TempDir("ref")), plain);
  ASSERT_TRUE(reference.ok()) << reference.status();

  const auto dir = TempDir("resume");
  StopAfterPolls stopper(40);
  auto stopped = RunJob(spec, Options(dir), stopper);
  ASSERT_EQ(stopped.status().code(), absl::StatusCode::kCancelled) << stopped.status();
  ASSERT_EQ(stopper.checkpoints_, 1);
  ASSERT_TRUE(fs::exists(dir / "checkpoint.bin"));

  StopAfterPolls never(-1);
  auto resumed = RunJob(spec, Options(dir, dir / "checkpoint.bin"), never);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_TRUE(stopper.filled_);
  EXPECT_FALSE(never.filled_);  // the resumed run restores the engine without filling again
  EXPECT_EQ(resumed->report.particles(), reference->report.particles());
  ASSERT_EQ(resumed->series.size(), reference->series.size());
  // The resumed attempt reports only the points after the checkpoint.
  EXPECT_EQ(stopper.points_.size() + never.points_.size(), reference->series.size());
  for (std::size_t i = 0; i < reference->series.size(); ++i) {
    EXPECT_EQ(resumed->series[i].SerializeAsString(), reference->series[i].SerializeAsString())
        << "series point " << i;
  }
  auto rows = results::ReadSeries(resumed->results_file.string());
  ASSERT_TRUE(rows.ok()) << rows.status();
  EXPECT_EQ(rows->size(), reference->series.size());
}

// Records the progress events; with stop_while_filling, asks to stop at the first poll while
// the vessel is being filled.
class ProgressRecorder : public RunObserver {
 public:
  explicit ProgressRecorder(bool stop_while_filling) : stop_(stop_while_filling) {}
  void OnProgress(const v1::Progress& p) override { progress_.push_back(p); }
  bool StopRequested() override {
    return stop_ && !progress_.empty() && progress_.back().phase() == "filling";
  }
  std::vector<v1::Progress> progress_;

 private:
  bool stop_;
};

TEST(RunJob, FillingReportsProgressAndCanBeStopped) {
  const v1::JobSpec spec = Parse(DrumJob(0.5));
  ProgressRecorder recorder(false);
  auto done = RunJob(spec, Options(TempDir("fill_progress")), recorder);
  ASSERT_TRUE(done.ok()) << done.status();
  // The placement's report first, complete before the simulation's reports start.
  ASSERT_GE(recorder.progress_.size(), 2u);
  std::size_t filling = 0;
  while (filling < recorder.progress_.size() && recorder.progress_[filling].phase() == "filling") {
    ++filling;
  }
  ASSERT_GE(filling, 1u);
  const v1::Progress& placed = recorder.progress_[filling - 1];
  EXPECT_EQ(placed.placed(), placed.particles());
  EXPECT_EQ(placed.particles(), done->report.particles());
  EXPECT_DOUBLE_EQ(placed.percent(), 100.0);
  for (std::size_t i = filling; i < recorder.progress_.size(); ++i) {
    EXPECT_NE(recorder.progress_[i].phase(), "filling") << i;
  }

  ProgressRecorder stopper(true);
  const auto dir = TempDir("fill_stop");
  auto stopped = RunJob(spec, Options(dir), stopper);
  ASSERT_EQ(stopped.status().code(), absl::StatusCode::kCancelled) << stopped.status();
  EXPECT_NE(stopped.status().message().find("the filling was stopped after"), std::string::npos)
      << stopped.status();
  EXPECT_FALSE(fs::exists(dir / "checkpoint.bin"));
  ASSERT_EQ(stopper.progress_.size(), 1u);  // stopped at its first poll
  const v1::Progress& first = stopper.progress_.front();
  EXPECT_EQ(first.phase(), "filling");
  EXPECT_EQ(first.particles(), done->report.particles());
  EXPECT_GT(first.placed(), 0);
  EXPECT_LT(first.placed(), first.particles());
  EXPECT_NEAR(first.percent(), 100.0 * first.placed() / first.particles(), 1e-9);
}

TEST(RunJob, CheckpointOfAnotherSpecIsRefused) {
  const auto dir = TempDir("other");
  StopAfterPolls stopper(5);
  ASSERT_EQ(RunJob(Parse(DrumJob(1.0)), Options(dir), stopper).status().code(),
            absl::StatusCode::kCancelled);
  RunObserver observer;
  auto result = RunJob(Parse(DrumJob(1.5)), Options(dir, dir / "checkpoint.bin"), observer);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kFailedPrecondition) << result.status();
}

}  // namespace
}  // namespace blendsim::runner

namespace blendsim::runner {
namespace {

// A small rotating drum (about 800 particles of 2.4 mm in a 60 mm drum, half a revolution of
// spin-up and half a revolution sampled) with the powder's rolling friction `mu_r`.
std::string SmallDrumTest(double mu_r) {
  return absl::StrFormat(R"(
materials:
  - name: powder
    density_kg_m3: 1500
    poisson_ratio: 0.25
    shear_modulus_pa: 1.0e6
    self: {restitution: 0.3, static_friction: 0.5, rolling_friction: %g}
  - name: steel
    density_kg_m3: 7800
    poisson_ratio: 0.3
    shear_modulus_pa: 1.0e8
interactions:
  - {material_a: powder, material_b: steel, params: {restitution: 0.3, static_friction: 0.5, rolling_friction: %g}}
name: drum-aor
engine: {threads: 1}
drum_test:
  powder:
    components:
      - {material: powder, mass_fraction_pct: 100, size: {d10_m: 2.2e-3, d50_m: 2.4e-3, d90_m: 2.6e-3}, scale_factor: 1}
  diameter_m: 0.06
  length_m: 0.012
  wall_material: steel
  speed_rpm: 30
  spin_up_revolutions: 0.5
  revolutions: 0.5
  samples_per_revolution: 8
  settle_max_s: 0.3
)",
                         mu_r, mu_r);
}

const v1::Measurement* FindMeasurement(const v1::RunReport& report, const std::string& name) {
  for (const auto& m : report.measurements()) {
    if (m.name() == name) return &m;
  }
  return nullptr;
}

TEST(DrumTestKind, TheDynamicAngleRisesWithRollingFriction) {
  double angle[2] = {0, 0};
  const double mu_r[2] = {0.02, 0.4};
  for (int i = 0; i < 2; ++i) {
    RunObserver observer;
    auto result =
        RunJob(Parse(SmallDrumTest(mu_r[i])), Options(TempDir(absl::StrCat("drum_", i))), observer);
    ASSERT_TRUE(result.ok()) << result.status();
    const v1::Measurement* m = FindMeasurement(result->report, "dynamic_angle_of_repose");
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->unit(), "deg");
    ASSERT_EQ(m->samples_size(), 4);
    ASSERT_EQ(m->sample_times_s_size(), 4);
    EXPECT_NEAR(m->sample_times_s(0), 1.0, 1e-3);  // after half a revolution at 30 rpm
    EXPECT_GT(m->mean(), 5.0);
    EXPECT_LT(m->mean(), 80.0);
    EXPECT_GE(m->sd(), 0.0);
    // Less than a revolution sampled: one cohesive index over the 4 profiles, a fluctuation of
    // the surface well below a grain (2.4 mm) over the 60 mm drum; the records are gone.
    const v1::Measurement* ci = FindMeasurement(result->report, "dynamic_cohesive_index");
    ASSERT_NE(ci, nullptr);
    EXPECT_EQ(ci->unit(), "1");
    ASSERT_EQ(ci->samples_size(), 1);
    EXPECT_NEAR(ci->sample_times_s(0), m->sample_times_s(3), 1e-12);
    EXPECT_GT(ci->mean(), 0.0);
    EXPECT_LT(ci->mean(), 2.4e-3 / 0.06);
    for (const auto& record : result->report.measurements()) EXPECT_NE(record.name()[0], '_');
    // 60 mm / 2.4 mm = 25 grains across, below the 30 the drum rule asks for: said once.
    int size_warnings = 0;
    for (const auto& w : result->report.warnings()) {
      size_warnings += absl::StrContains(w, "drum diameter / d50 = 25") ? 1 : 0;
    }
    EXPECT_EQ(size_warnings, 1);
    // The results file holds the measurements and the angle per sample, no blend series.
    const std::string h5 = result->results_file.string();
    auto measurements = results::ReadMeasurements(h5);
    ASSERT_TRUE(measurements.ok()) << measurements.status();
    ASSERT_EQ(measurements->size(), 2u);
    EXPECT_EQ((*measurements)[0].name, "dynamic_angle_of_repose");
    EXPECT_EQ((*measurements)[0].units, "deg");
    EXPECT_EQ((*measurements)[0].mean, m->mean());
    EXPECT_EQ((*measurements)[0].sd, m->sd());
    EXPECT_THAT((*measurements)[0].samples,
                ElementsAre(m->samples(0), m->samples(1), m->samples(2), m->samples(3)));
    EXPECT_FALSE((*measurements)[0].description.empty());
    EXPECT_EQ((*measurements)[1].name, "dynamic_cohesive_index");
    auto kind_series = results::ReadNamedSeries(h5);
    ASSERT_TRUE(kind_series.ok()) << kind_series.status();
    ASSERT_EQ(kind_series->size(), 1u);
    const results::NamedSeries& drum = (*kind_series)[0];
    EXPECT_EQ(drum.name, "drum_angle");
    ASSERT_EQ(drum.columns.size(), 3u);
    EXPECT_EQ(drum.columns[0].name, "time_s");
    EXPECT_EQ(drum.columns[2].units, "deg");
    ASSERT_EQ(drum.columns[2].values.size(), 4u);
    EXPECT_EQ(drum.columns[2].values[3], m->samples(3));
    EXPECT_NEAR(drum.columns[1].values[0], 0.5, 1e-3);  // revolutions at 1 s, 30 rpm
    auto rows = results::ReadSeries(h5);
    ASSERT_TRUE(rows.ok()) << rows.status();
    EXPECT_TRUE(rows->empty());
    EXPECT_FALSE(fs::exists(result->results_file.parent_path() / "series.csv"));
    EXPECT_FALSE(fs::exists(result->results_file.parent_path() / "series.json"));
    std::printf("mu_r = %g: dynamic angle %.2f +- %.2f deg, cohesive index %.4f\n", mu_r[i],
                m->mean(), m->sd(), ci->mean());
    angle[i] = m->mean();
  }
  EXPECT_GT(angle[1], angle[0] + 3.0);
}

// Stops a run once its simulated time has passed `time_s`.
class StopAfterSimulatedTime : public RunObserver {
 public:
  explicit StopAfterSimulatedTime(double time_s) : time_s_(time_s) {}
  void OnProgress(const v1::Progress& p) override { simulated_s_ = p.simulated_time_s(); }
  bool StopRequested() override { return simulated_s_ > time_s_; }

 private:
  double time_s_;
  double simulated_s_ = 0;
};

// A stopped drum test keeps what it measured: results.h5 holds the samples taken so far, their
// mean and SD, and says that they are partial.
TEST(DrumTestKind, AStoppedTestKeepsItsSamplesSoFarInTheResultsFile) {
  const auto dir = TempDir("drum_stopped");
  StopAfterSimulatedTime stopper(1.75);  // settling <= 0.3 s, spin-up 1 s, samples every 0.25 s
  auto result = RunJob(Parse(SmallDrumTest(0.2)), Options(dir), stopper);
  ASSERT_EQ(result.status().code(), absl::StatusCode::kCancelled) << result.status();
  auto measurements = results::ReadMeasurements((dir / "results.h5").string());
  ASSERT_TRUE(measurements.ok()) << measurements.status();
  ASSERT_GE(measurements->size(), 1u);
  const results::MeasurementRecord& angle = (*measurements)[0];
  EXPECT_EQ(angle.name, "dynamic_angle_of_repose");
  ASSERT_GE(angle.samples.size(), 1u);
  ASSERT_LT(angle.samples.size(), 4u);  // not all four
  double sum = 0;
  for (double a : angle.samples) sum += a;
  EXPECT_DOUBLE_EQ(angle.mean, sum / static_cast<double>(angle.samples.size()));
  EXPECT_NE(angle.description.find("partial: the run was stopped after"), std::string::npos)
      << angle.description;
  EXPECT_TRUE(fs::exists(dir / "checkpoint.bin"));
}

}  // namespace
}  // namespace blendsim::runner

namespace blendsim::runner {
namespace {

// A small funnel test (about 1,200 grains of 2.4 mm poured through a 20 mm orifice onto a
// 60 mm plate) with the powder's static friction `mu_s`.
std::string SmallHeapTest(double mu_s) {
  return absl::StrFormat(R"(
materials:
  - name: powder
    density_kg_m3: 1500
    poisson_ratio: 0.25
    shear_modulus_pa: 1.0e6
    self: {restitution: 0.3, static_friction: %g, rolling_friction: 0.2}
  - name: steel
    density_kg_m3: 7800
    poisson_ratio: 0.3
    shear_modulus_pa: 1.0e8
interactions:
  - {material_a: powder, material_b: steel, params: {restitution: 0.3, static_friction: 0.6, rolling_friction: 0.2}}
name: heap-aor
engine: {threads: 1}
heap_test:
  powder:
    components:
      - {material: powder, mass_fraction_pct: 100, size: {d10_m: 2.2e-3, d50_m: 2.4e-3, d90_m: 2.6e-3}, scale_factor: 1}
  orifice_diameter_m: 0.02
  funnel_top_diameter_m: 0.05
  funnel_height_m: 0.03
  drop_height_m: 0.03
  plate_diameter_m: 0.06
  bulk_volume_m3: 1.5e-5
  wall_material: steel
  duration_max_s: 2.0
  rest_velocity_m_s: 0.02
)",
                         mu_s);
}

TEST(HeapTestKind, TheStaticAngleRisesWithStaticFriction) {
  double angle[2] = {0, 0};
  const double mu_s[2] = {0.15, 0.8};
  for (int i = 0; i < 2; ++i) {
    RunObserver observer;
    auto result =
        RunJob(Parse(SmallHeapTest(mu_s[i])), Options(TempDir(absl::StrCat("heap_", i))), observer);
    ASSERT_TRUE(result.ok()) << result.status();
    for (const auto& w : result->report.warnings()) std::printf("warning: %s\n", w.c_str());
    const v1::Measurement* m = FindMeasurement(result->report, "static_angle_of_repose");
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->unit(), "deg");
    EXPECT_EQ(m->samples_size(), 8);  // one per sector
    EXPECT_GT(m->mean(), 0.5);
    EXPECT_LT(m->mean(), 70.0);
    std::printf("mu_s = %g: static angle %.2f +- %.2f deg (%lld particles)\n", mu_s[i], m->mean(),
                m->sd(), static_cast<long long>(result->report.particles()));
    angle[i] = m->mean();
  }
  EXPECT_GT(angle[1], angle[0] + 3.0);
}

// The lifted-cylinder heap of the same powder: a 24 mm tube filled 1.5 bores high (about 1,300
// grains), lifted at 0.1 m/s onto the 60 mm plate.
std::string SmallLiftedCylinder(double mu_s) {
  std::string spec = SmallHeapTest(mu_s);
  const std::string funnel = R"(  orifice_diameter_m: 0.02
  funnel_top_diameter_m: 0.05
  funnel_height_m: 0.03
  drop_height_m: 0.03
)";
  spec.replace(spec.find(funnel), funnel.size(),
               "  method: HEAP_METHOD_LIFTED_CYLINDER\n  cylinder_diameter_m: 0.024\n"
               "  lift_speed_m_s: 0.1\n");
  spec.replace(spec.find("  bulk_volume_m3: 1.5e-5\n"), 24, "");
  spec.replace(spec.find("duration_max_s: 2.0"), 19, "duration_max_s: 2.5");
  return spec;
}

TEST(HeapTestKind, ALiftedCylinderLeavesAHeapWhoseAngleRisesWithStaticFriction) {
  double angle[2] = {0, 0};
  const double mu_s[2] = {0.05, 0.8};
  for (int i = 0; i < 2; ++i) {
    RunObserver observer;
    const fs::path dir = TempDir(absl::StrCat("lifted_", i));
    auto result = RunJob(Parse(SmallLiftedCylinder(mu_s[i])), Options(dir), observer);
    ASSERT_TRUE(result.ok()) << result.status();
    for (const auto& w : result->report.warnings()) std::printf("warning: %s\n", w.c_str());
    const v1::Measurement* m = FindMeasurement(result->report, "static_angle_of_repose");
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->samples_size(), 8);
    EXPECT_GT(m->mean(), 0.5);
    EXPECT_LT(m->mean(), 70.0);
    for (const auto& record : result->report.measurements()) EXPECT_NE(record.name()[0], '_');
    // The powder filled the tube 1.5 bores high: pi (12 mm)^2 x 36 mm of bulk volume.
    EXPECT_GT(result->report.particles(), 800);
    std::printf("lifted cylinder, mu_s = %g: static angle %.2f +- %.2f deg (%lld particles)\n",
                mu_s[i], m->mean(), m->sd(), static_cast<long long>(result->report.particles()));
    angle[i] = m->mean();
  }
  EXPECT_GT(angle[1], angle[0] + 3.0);
}

}  // namespace
}  // namespace blendsim::runner
