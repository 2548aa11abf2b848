// The explicit simulation: listed particles and walls, run for simulation.duration_s with a
// particle snapshot and a row of wall loads every save interval.
#include <cmath>
#include <filesystem>

#include "blendsim/common/status_macros.h"
#include "blendsim/spec/translate.h"
#include "job_kind.h"

namespace blendsim::runner {
namespace {

class SimulationKind : public JobKind {
 public:
  absl::Status SetUp(JobRun& run, std::istream* engine) override {
    BLENDSIM_ASSIGN_OR_RETURN(auto config, spec::ToSimulationConfig(run.spec(), run.options().files,
                                                                    run.options().threads));
    for (const auto& m : config.materials.materials) run.material_names().push_back(m.name);
    vessel_ = MeshWallParts(config.walls);
    BLENDSIM_RETURN_IF_ERROR(run.CreateSimulation(std::move(config), engine));
    run.state().set_phase(v1::RunnerCheckpoint::SIMULATING);
    return absl::OkStatus();
  }

  void StartFresh(JobRun& run) override {
    std::error_code ignored;
    std::filesystem::remove(run.options().out_dir / "walls.csv", ignored);
  }

  absl::Status Execute(JobRun& run) override {
    run.SnapshotEveryInterval();
    const double duration = run.spec().simulation().duration_s();
    const double save = run.SaveInterval();
    const int saves = static_cast<int>(std::floor(duration / save + 1e-9));
    dem::Simulation& sim = run.sim();
    // A resumed run redoes the save it was heading for (checkpoints precede a save's output):
    // AdvanceTo(i save) ends at the first step at or after i save, less than a step past it, so
    // a checkpoint on the way to save i or at its end lies in [(i - 1) save + dt, i save + dt).
    const double dt = sim.time_step_s();
    const int next =
        std::max(1, static_cast<int>(std::floor((sim.time_s() - dt) / save + 1e-6)) + 1);
    if (sim.time_s() == 0) BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
    for (int i = next; i <= saves; ++i) {
      BLENDSIM_RETURN_IF_ERROR(run.AdvanceTo(i * save));
      BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
      BLENDSIM_RETURN_IF_ERROR(run.WriteWallLoads());
    }
    BLENDSIM_RETURN_IF_ERROR(run.AdvanceTo(duration));
    if (std::abs(saves * save - duration) > 0.5 * sim.time_step_s()) {
      BLENDSIM_RETURN_IF_ERROR(run.WriteWallLoads());
    }
    return absl::OkStatus();
  }

  double PlannedDuration(const JobRun& run) const override {
    return run.spec().simulation().duration_s();
  }
  std::string PhaseName(const JobRun&) const override { return "simulating"; }
  bool SnapshotsAlways() const override { return true; }
  std::optional<VesselParts> ResultsVessel(const JobRun&) const override { return vessel_; }

 private:
  std::optional<VesselParts> vessel_;  // the mesh walls
};

}  // namespace

std::unique_ptr<JobKind> MakeSimulationKind(const v1::JobSpec&) {
  return std::make_unique<SimulationKind>();
}

}  // namespace blendsim::runner
