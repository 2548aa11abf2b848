// The engine driving that every job kind shares: the simulation, its advance to a time in
// chunks (progress, stop requests, checkpoints), the runner checkpoint, the results file, and
// the job's report and warnings. A kind (job_kind.h) builds the engine and decides what to
// advance to and what to measure; JobRun does the rest.
#ifndef BLENDSIM_RUNNER_SRC_JOB_RUN_H_
#define BLENDSIM_RUNNER_SRC_JOB_RUN_H_

#include <array>
#include <chrono>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "blendsim/blend/vessel.h"
#include "blendsim/dem/simulation.h"
#include "blendsim/results/results_file.h"
#include "blendsim/runner/runner.h"
#include "blendsim/v1/checkpoint.pb.h"
#include "blendsim/v1/spec.pb.h"

namespace blendsim::runner {

class JobKind;
class JobRun;

// What the results file draws as the vessel (/vessel): its mesh in the body frame, part p of
// which moves with engine wall walls[p]; the part's angle is about axes[p] (a unit vector).
struct VesselParts {
  results::VesselRecord mesh;
  std::vector<int> walls;
  std::vector<std::array<double, 3>> axes;
};
// A blending vessel, turned as engine wall 0.
VesselParts TurningVessel(const blend::Vessel& vessel);
// The mesh walls of an engine config (walls[w] is engine wall w), each a part (vertices
// shared within a wall merged); nullopt when there are none. Taken from the config: the engine
// keeps a wall's mesh only in its own contact geometry.
std::optional<VesselParts> MeshWallParts(std::span<const dem::WallSpec> walls);
// The rotation angle of `rotation` (row-major 3 x 3) about the unit `axis`, in (-pi, pi]:
// atan2(a . vee(R - R^T) / 2, (tr R - 1) / 2), exact for a rotation about that axis [rad].
double AngleAbout(const std::array<double, 9>& rotation, const std::array<double, 3>& axis);

class JobRun {
 public:
  JobRun(const v1::JobSpec& spec, const RunOptions& options, RunObserver& observer);
  ~JobRun();

  absl::StatusOr<RunResult> Run();

  // ---- for the kinds ----
  const v1::JobSpec& spec() const { return spec_; }
  const RunOptions& options() const { return options_; }
  RunObserver& observer() { return observer_; }
  dem::Simulation& sim() { return *sim_; }
  const dem::Simulation& sim() const { return *sim_; }
  // Phase, series, report and kind state: what a checkpoint carries besides the engine.
  v1::RunnerCheckpoint& state() { return state_; }
  const v1::RunnerCheckpoint& state() const { return state_; }
  results::ResultsWriter& writer() { return *writer_; }
  std::vector<std::string>& material_names() { return material_names_; }

  // Creates the simulation, or restores it from `engine` (a resumed run).
  absl::Status CreateSimulation(dem::SimulationConfig config, std::istream* engine);
  // Advances to simulated time `target` in chunks of about 0.2 s of wall time, reporting
  // progress, polling for stop (then a checkpoint and CancelledError) and writing
  // checkpoints every checkpoint interval.
  absl::Status AdvanceTo(double target);
  absl::Status WriteCheckpoint();
  void EmitProgress(bool force);
  // Progress of a set-up phase before the engine exists (e.g. "filling").
  void EmitSetUpProgress(const std::string& phase, std::size_t done, std::size_t total);
  void AddWarning(const std::string& warning);
  // A kind-specific series for the results file (/kind_series), written when the run ends;
  // one of the same name replaces it.
  void AddKindSeries(results::NamedSeries series);
  // A particle snapshot when one is due (every snapshot interval of results time). Its time_s
  // is the nominal k * interval when the state is within a time step of it (always, with
  // SnapshotEveryInterval()), else the results time of an event-driven call (a tap, a
  // cycle's end); engine_time_s is the results time of the state.
  absl::Status MaybeSnapshot();
  // From now on AdvanceTo() stops at every snapshot time on its way and takes the snapshot, so
  // a snapshot interval finer than the kind's own cadence (the save interval, the drum's
  // samples) is honoured. For kinds whose results clock runs (ResultsTime() >= 0) from here on.
  void SnapshotEveryInterval() { snapshot_every_interval_ = true; }
  // One row per wall of forces, torques and impulses at the current results time (walls.csv).
  absl::Status WriteWallLoads();
  // output.save_interval_s with the kind's default (spec::SaveIntervalS).
  double SaveInterval() const;
  // Time in the reckoning of the results file (the kind's).
  double ResultsTime() const;

 private:
  absl::StatusOr<v1::RunnerCheckpoint> ReadRunnerCheckpoint(const std::filesystem::path& file);
  absl::Status OpenResults();
  absl::Status Finish();
  // The results file's /run: the spec, the software and the report so far.
  results::RunMetadata Metadata() const;
  double SnapshotInterval() const;
  // Writes /measurements and /kind_series as they stand (at the end, or when cancelled).
  absl::Status WriteMeasurementsAndKindSeries(bool partial);

  using Clock = std::chrono::steady_clock;
  const v1::JobSpec& spec_;
  RunOptions options_;
  RunObserver& observer_;
  std::unique_ptr<JobKind> kind_;
  Clock::time_point started_;
  Clock::time_point last_progress_{};
  Clock::time_point last_checkpoint_{Clock::now()};
  int64_t particle_steps_at_start_ = 0;
  double time_at_start_ = 0.0;  // simulated time when this attempt started stepping (resumed)
  int64_t chunk_steps_ = 50;
  bool snapshot_every_interval_ = false;
  bool wall_loads_upgraded_ = false;  // walls.csv checked for the previous layout

  std::unique_ptr<dem::Simulation> sim_;
  v1::RunnerCheckpoint state_;
  std::unique_ptr<results::ResultsWriter> writer_;
  std::vector<std::string> material_names_;
  std::optional<VesselParts> vessel_;  // what the snapshots pose, from OpenResults on
  std::vector<results::NamedSeries> kind_series_;
};

}  // namespace blendsim::runner

#endif  // BLENDSIM_RUNNER_SRC_JOB_RUN_H_
