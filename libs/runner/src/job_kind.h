// A job kind: what one kind of job builds, runs and reports, on the engine driving JobRun
// shares. Adding a kind is a file with a class implementing JobKind, its factory declared
// here, and a row in kKinds (job_kinds.cc); nothing else in the runner branches on the kind.
#ifndef BLENDSIM_RUNNER_SRC_JOB_KIND_H_
#define BLENDSIM_RUNNER_SRC_JOB_KIND_H_

#include <istream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "blendsim/blend/mixing.h"
#include "blendsim/blend/vessel.h"
#include "blendsim/v1/spec.pb.h"
#include "job_run.h"

namespace blendsim::runner {

class JobKind {
 public:
  virtual ~JobKind() = default;

  // Builds the engine with run.CreateSimulation, restored from `engine` when the run resumes
  // (a kind that fills a vessel then skips the filling), and sets the first phase.
  virtual absl::Status SetUp(JobRun& run, std::istream* engine) = 0;
  // After a resume: takes the kind's part of the restored run.state().
  virtual void Restore(JobRun& run) {}
  // A fresh start: removes output a previous attempt in the same directory may have left.
  virtual void StartFresh(JobRun& run) {}
  // Runs before the results file opens (settling, placing the sampling bins).
  virtual absl::Status Prepare(JobRun& run) { return absl::OkStatus(); }
  // The main phase: advances the engine, measures, writes series points and snapshots.
  virtual absl::Status Execute(JobRun& run) = 0;
  // Adds the kind's conclusions (an end point, a measured angle) to run.state().report().
  virtual void Conclude(JobRun& run) {}

  // Simulated time the whole job takes [s], for progress and ETA.
  virtual double PlannedDuration(const JobRun& run) const = 0;
  // The progress phase word for the current run.state().phase().
  virtual std::string PhaseName(const JobRun& run) const = 0;
  // Simulated time at which the results file's time is 0 [s].
  virtual double ResultsTimeOrigin(const JobRun& run) const { return 0.0; }
  // The sampling bins of the series in the vessel frame, in series order (results file,
  // series.csv); empty: none. Known from Prepare on.
  virtual std::vector<blend::SamplingBin> SamplingBins() const { return {}; }
  // The vessel the results file draws and poses at each snapshot (a blending vessel, or the
  // engine config's mesh walls: MeshWallParts); nullopt: none. Known from SetUp on.
  virtual std::optional<VesselParts> ResultsVessel(const JobRun& run) const { return std::nullopt; }
  // The file has the blend series /series (a blending job).
  virtual bool HasBlendSeries() const { return false; }
  // One line on what a RunReport measurement of this kind is (results file /measurements).
  virtual std::string MeasurementDescription(const std::string& name) const { return ""; }
  // Snapshots are written whatever output.snapshots says.
  virtual bool SnapshotsAlways() const { return false; }
  // series.json carries the blend end point.
  virtual bool HasEndPoint() const { return false; }
};

// The kinds' factories; each is given the (validated) spec it runs.
std::unique_ptr<JobKind> MakeSimulationKind(const v1::JobSpec& spec);     // simulation_kind.cc
std::unique_ptr<JobKind> MakeBlendingKind(const v1::JobSpec& spec);       // blending_kind.cc
std::unique_ptr<JobKind> MakeDrumTestKind(const v1::JobSpec& spec);       // drum_test_kind.cc
std::unique_ptr<JobKind> MakeHeapTestKind(const v1::JobSpec& spec);       // heap_test_kind.cc
std::unique_ptr<JobKind> MakeFt4TestKind(const v1::JobSpec& spec);        // ft4_test_kind.cc
std::unique_ptr<JobKind> MakeTappedDensityKind(const v1::JobSpec& spec);  // tapped_density_kind.cc

// The kind that runs `spec` (kKinds in job_kinds.cc), or an error naming the spec's kind when
// the runner has none for it (a sweep is a parent job: only a server runs it).
absl::StatusOr<std::unique_ptr<JobKind>> MakeJobKind(const v1::JobSpec& spec);

}  // namespace blendsim::runner

#endif  // BLENDSIM_RUNNER_SRC_JOB_KIND_H_
