#include "client/run_command.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/runner/probe.h"
#include "blendsim/runner/runner.h"
#include "blendsim/spec/calibration.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/spec_files.h"
#include "blendsim/spec/spec_io.h"
#include "blendsim/spec/study.h"
#include "blendsim/spec/sweep.h"
#include "client/exit_codes.h"
#include "client/progress.h"

namespace blendsim::client {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void OnSignal(int) { g_interrupted = 1; }

std::string Fixed(double v, int digits) {
  return std::isfinite(v) ? absl::StrFormat("%.*f", digits, v) : std::string("-");
}

// Prints the run to the terminal: progress on stderr, the series table on stdout.
class ConsoleObserver : public runner::RunObserver {
 public:
  explicit ConsoleObserver(bool quiet) : quiet_(quiet) {}

  void OnReport(const v1::RunReport& report) override {
    if (report.components_size() > 0) {
      std::printf("%-28s %8s %10s %12s %12s\n", "component", "scale", "particles", "requested %",
                  "actual %");
      for (const auto& c : report.components()) {
        std::printf("%-28s %8.2f %10lld %12.3f %12.3f\n", c.material().c_str(), c.scale_factor(),
                    static_cast<long long>(c.particles()), c.requested_mass_fraction_pct(),
                    c.actual_mass_fraction_pct());
      }
      // A heap test has no vessel: only the mass poured.
      if (report.vessel_volume_m3() > 0) {
        std::printf("vessel volume %.4g L, fill mass %.4g g\n", report.vessel_volume_m3() * 1e3,
                    report.fill_mass_kg() * 1e3);
      } else {
        std::printf("fill mass %.4g g\n", report.fill_mass_kg() * 1e3);
      }
    }
    std::printf("particles %lld, time step %.3g s\n", static_cast<long long>(report.particles()),
                report.time_step_s());
    std::fflush(stdout);
    PrintWarnings(report);
  }

  // Warnings on stderr, each once: the run adds some (a sparse bin) after the first report.
  void PrintWarnings(const v1::RunReport& report) {
    for (const auto& w : report.warnings()) {
      if (!warned_.insert(w).second) continue;
      progress_.EndLine();
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    }
  }

  void OnProgress(const v1::Progress& p) override {
    if (!quiet_) progress_.Show(p);
  }

  void OnSeriesPoint(const v1::SeriesPoint& point) override {
    progress_.EndLine();
    if (!header_printed_) {
      std::printf("%5s %9s %12s %8s %8s %10s\n", "T_i", "time_s", "content_%", "CU_%", "Lacey",
                  "grid_RSD_%");
      header_printed_ = true;
    }
    std::printf("%5d %9.2f %12s %8s %8s %10s\n", point.index(), point.time_s(),
                Fixed(point.mean_content_pct(), 2).c_str(), Fixed(point.cu_pct(), 2).c_str(),
                Fixed(point.lacey_index(), 3).c_str(), Fixed(point.grid_rsd_pct(), 2).c_str());
    std::fflush(stdout);
  }

  bool StopRequested() override { return g_interrupted != 0; }

 private:
  bool quiet_;
  bool header_printed_ = false;
  std::set<std::string> warned_;
  ProgressLine progress_;
};

struct RunArgs {
  std::string spec;
  std::string out = "blendsim-out";
  int threads = 0;
  std::string resume;
  bool overwrite = false;
  bool quiet = false;
  bool check = false;
  bool no_probe = false;
};

// A run writes into an empty (or new) --out; into a non-empty one only to resume from a
// checkpoint or, with --overwrite, after removing an earlier run's output: a directory holding
// results.h5 or checkpoint.bin and only plain files (never a directory of other things).
absl::Status PrepareOutputDirectory(const RunArgs& args) {
  namespace fs = std::filesystem;
  const fs::path out(args.out);
  std::error_code ec;
  if (!fs::exists(out, ec)) return absl::OkStatus();
  if (!fs::is_directory(out, ec)) {
    return absl::FailedPreconditionError(
        absl::StrCat("--out ", args.out, " exists and is not a directory"));
  }
  std::vector<fs::path> entries;
  for (const fs::directory_entry& e : fs::directory_iterator(out, ec)) entries.push_back(e.path());
  if (ec) return absl::FailedPreconditionError(absl::StrCat("cannot list --out ", args.out));
  if (entries.empty() || !args.resume.empty()) return absl::OkStatus();
  if (!args.overwrite) {
    return absl::FailedPreconditionError(absl::StrCat(
        "--out ", args.out, " is not empty (", entries.size(),
        " entries): pass --overwrite to replace an earlier run's output, --resume ",
        (out / "checkpoint.bin").string(), " to continue a stopped run, or another --out"));
  }
  const bool earlier_run = fs::exists(out / "results.h5") || fs::exists(out / "checkpoint.bin");
  for (const fs::path& p : entries) {
    if (!earlier_run || !fs::is_regular_file(fs::symlink_status(p))) {
      return absl::FailedPreconditionError(absl::StrCat(
          "--overwrite: --out ", args.out, " does not hold only a blendsim run's output (",
          earlier_run ? p.filename().string() + " is not a plain file"
                      : "no results.h5 or "
                        "checkpoint.bin",
          "); choose an empty or new directory"));
    }
  }
  for (const fs::path& p : entries) fs::remove(p, ec);
  return absl::OkStatus();
}

// Seconds in the largest unit that keeps the number at least 2: s, min, h, days, years.
std::string HumanDuration(double seconds) {
  if (!std::isfinite(seconds)) return "forever";
  constexpr std::pair<double, const char*> kUnits[] = {
      {365.25 * 86400, "years"}, {86400, "days"}, {3600, "h"}, {60, "min"}};
  for (const auto& [unit_s, name] : kUnits) {
    if (seconds >= 2 * unit_s) return absl::StrFormat("%.3g %s", seconds / unit_s, name);
  }
  return absl::StrFormat("%.3g s", seconds);
}

// The run's wall time on this machine from `particle_steps` and two short measured runs of
// the engine (runner/probe.h) on 1 thread and on `threads` (0 = all cores). A probe that
// cannot run is a warning: the spec is valid all the same. With `server_outlook`, also the
// time on a 24-core server at this machine's per-core rate and its measured parallel
// efficiency (an estimate, printed as one).
void PrintWallTimeEstimate(const v1::JobSpec& spec, const spec::JobFiles& files,
                           double particle_steps, int threads, bool server_outlook = false) {
  runner::ProbeOptions one;
  one.threads = 1;
  runner::ProbeOptions all = one;
  all.threads = threads;
  absl::StatusOr<runner::ProbeResult> serial = runner::ProbeThroughput(spec, files, one);
  absl::StatusOr<runner::ProbeResult> parallel =
      serial.ok() ? runner::ProbeThroughput(spec, files, all) : serial;
  if (!parallel.ok()) {
    std::fprintf(stderr, "warning: no wall-time estimate: the engine probe failed: %s\n",
                 std::string(parallel.status().message()).c_str());
    return;
  }
  std::printf("estimated wall time on this machine: %s on 1 thread",
              HumanDuration(particle_steps / serial->particle_steps_per_s).c_str());
  if (parallel->threads > 1) {
    std::printf(", %s on %s%d threads",
                HumanDuration(particle_steps / parallel->particle_steps_per_s).c_str(),
                threads > 0 ? "" : "all ", parallel->threads);
  }
  std::printf(
      " (an estimate from a probe of %lld particles x %lld steps: %.3g particle-steps/s on 1 "
      "thread",
      static_cast<long long>(serial->particles), static_cast<long long>(serial->steps),
      serial->particle_steps_per_s);
  if (parallel->threads > 1) {
    std::printf(", %.3g on %d", parallel->particle_steps_per_s, parallel->threads);
    if (parallel->particle_steps_per_s < 0.8 * serial->particle_steps_per_s) {
      std::printf("; slower than on 1: other processes hold cores, or too few particles to share");
    }
  }
  std::printf(")\n");
  if (server_outlook) {
    constexpr int kServerCores = 24;            // the study's machine
    constexpr double kAssumedEfficiency = 0.7;  // when this machine cannot measure one
    const bool measured =
        parallel->threads > 1 && parallel->particle_steps_per_s >= serial->particle_steps_per_s;
    const double efficiency =
        measured ? std::min(1.0, parallel->particle_steps_per_s /
                                     (parallel->threads * serial->particle_steps_per_s))
                 : kAssumedEfficiency;
    std::printf(
        "estimated wall time on a %d-core server: %s (this machine's 1-thread rate x %d cores x "
        "%.0f %% parallel efficiency, %s; not measured on such a server)\n",
        kServerCores,
        HumanDuration(particle_steps / (serial->particle_steps_per_s * kServerCores * efficiency))
            .c_str(),
        kServerCores, 100 * efficiency,
        measured ? "as measured here" : "assumed: the probe here could not measure one");
  }
  std::fflush(stdout);
}

// A parent job (sweep, scale-up, virtual DoE) runs on a server, its children on any worker.
// `--check` plans every child and prints the parent's size; `per_child` lists each child.
int CheckParent(const RunArgs& args, const spec::SpecWithFiles& loaded, const char* what,
                const std::vector<v1::JobSpec>& children, bool per_child) {
  if (!args.check) {
    return ReportError(absl::InvalidArgumentError(
        absl::StrCat("a ", what,
                     " is a parent job of many runs: submit it to a server (blendsim submit), or "
                     "plan it with --check")));
  }
  spec::JobCost total;
  std::printf("%s: valid %s of %zu children\n", args.spec.c_str(), what, children.size());
  for (size_t i = 0; i < children.size(); ++i) {
    absl::StatusOr<v1::RunReport> plan = spec::PlanJob(children[i], loaded.files);
    if (!plan.ok()) {
      return ReportError(absl::Status(
          plan.status().code(), absl::StrCat(what, " child ", i, ": ", plan.status().message())));
    }
    const spec::JobCost cost = spec::CostOf(children[i], *plan);
    if (per_child) {
      std::printf("  %-40s %9lld particles x %.4g steps = %.4g particle-steps\n",
                  children[i].name().c_str(), static_cast<long long>(cost.particles), cost.steps,
                  cost.particle_steps);
    }
    total.steps += cost.steps;
    total.particle_steps += cost.particle_steps;
    total.series_points += cost.series_points;
    total.snapshot_bytes += cost.snapshot_bytes;
  }
  std::printf(
      "cost of all children: %.4g steps, %.4g particle-steps, %.4g series points, "
      "%.4g GB of snapshots\n",
      total.steps, total.particle_steps, total.series_points, total.snapshot_bytes * 1e-9);
  // The children run one by one here, each as fast as the first: the probe is of the first.
  // A server with N such workers runs N children at once.
  if (!args.no_probe && !children.empty()) {
    PrintWallTimeEstimate(children[0], loaded.files, total.particle_steps, args.threads, per_child);
  }
  return kExitOk;
}

int RunSweep(const RunArgs& args, const spec::SpecWithFiles& loaded) {
  absl::StatusOr<std::vector<spec::SweepChild>> children = spec::ExpandSweep(loaded.spec.sweep());
  if (!children.ok()) return ReportError(children.status());
  std::vector<v1::JobSpec> specs;
  for (const spec::SweepChild& child : *children) specs.push_back(child.spec);
  return CheckParent(args, loaded, "sweep", specs, false);
}

int RunStudy(const RunArgs& args, const spec::SpecWithFiles& loaded) {
  std::vector<v1::JobSpec> specs;
  if (loaded.spec.has_scale_up()) {
    absl::StatusOr<std::vector<spec::ScaleUpChild>> children = spec::ExpandScaleUp(loaded.spec);
    if (!children.ok()) return ReportError(children.status());
    for (const spec::ScaleUpChild& child : *children) specs.push_back(child.spec);
    return CheckParent(args, loaded, "scale-up study", specs, true);
  }
  absl::StatusOr<spec::DoePlan> plan = spec::PlanVirtualDoe(loaded.spec);
  if (!plan.ok()) return ReportError(plan.status());
  return CheckParent(args, loaded, "virtual DoE", plan->children, true);
}

// A calibration is a parent job too. `--check` plans one trial (every test once, the
// parameters at their midpoints) and prints what the trial budget costs at most.
int RunCalibration(const RunArgs& args, const spec::SpecWithFiles& loaded) {
  if (!args.check) {
    return ReportError(absl::InvalidArgumentError(
        "a calibration is a parent job of many bulk-test trials: submit it to a server "
        "(blendsim submit), or plan it with --check"));
  }
  const v1::JobSpec& spec = loaded.spec;
  std::vector<double> middle;
  for (const auto& p : spec.calibration().parameters()) {
    middle.push_back(p.log_scale() ? std::sqrt(p.lower() * p.upper())
                                   : 0.5 * (p.lower() + p.upper()));
  }
  absl::StatusOr<std::vector<v1::JobSpec>> trial = spec::CalibrationTrialSpecs(spec, 0, middle);
  if (!trial.ok()) return ReportError(trial.status());
  const spec::CalibrationSettings settings = spec::ResolvedCalibration(spec.calibration());
  double trial_particle_steps = 0;
  std::printf("%s: valid calibration of %d parameter(s) against %d target(s)\n", args.spec.c_str(),
              spec.calibration().parameters_size(), spec.calibration().targets_size());
  for (size_t t = 0; t < trial->size(); ++t) {
    absl::StatusOr<v1::RunReport> plan = spec::PlanJob((*trial)[t], loaded.files);
    if (!plan.ok()) {
      return ReportError(
          absl::Status(plan.status().code(),
                       absl::StrCat("calibration.tests[", t, "]: ", plan.status().message())));
    }
    const spec::JobCost cost = spec::CostOf((*trial)[t], *plan);
    trial_particle_steps += cost.particle_steps;
    std::printf("test %-20s %lld particles x %.4g steps = %.4g particle-steps a trial\n",
                spec.calibration().tests(static_cast<int>(t)).name().c_str(),
                static_cast<long long>(cost.particles), cost.steps, cost.particle_steps);
  }
  std::printf(
      "cost: at most %d trials x %.4g particle-steps = %.4g particle-steps, %d trials at once\n",
      settings.trial_budget, trial_particle_steps, settings.trial_budget * trial_particle_steps,
      settings.trials_in_flight);
  // The trials run one by one here; a server with N workers runs trials_in_flight at once.
  if (!args.no_probe && !trial->empty()) {
    PrintWallTimeEstimate((*trial)[0], loaded.files, settings.trial_budget * trial_particle_steps,
                          args.threads);
  }
  return kExitOk;
}

int Run(const RunArgs& args) {
  // The files the spec names are read here, once, and reach the runner by hash: `run`,
  // `run --check` and a worker running the submitted job read meshes the same way.
  auto loaded = spec::LoadJobSpecWithFiles(args.spec);
  if (loaded.ok()) {
    if (auto valid = spec::ValidateJobSpec(loaded->spec); !valid.ok()) loaded = valid;
  }
  if (!loaded.ok()) return ReportError(loaded.status());
  const v1::JobSpec* spec = &loaded->spec;
  if (spec->has_sweep()) return RunSweep(args, *loaded);
  if (spec->has_calibration()) return RunCalibration(args, *loaded);
  if (spec->has_scale_up() || spec->has_virtual_doe()) return RunStudy(args, *loaded);
  ConsoleObserver observer(args.quiet);
  if (args.check) {
    auto plan = spec::PlanJob(*spec, loaded->files);
    if (!plan.ok()) return ReportError(plan.status());
    const auto* kind = v1::JobSpec::descriptor()->FindFieldByNumber(spec->kind_case());
    std::printf("%s: valid %s job\n", args.spec.c_str(), kind ? kind->name().c_str() : "?");
    observer.OnReport(*plan);
    const spec::JobCost cost = spec::CostOf(*spec, *plan);
    std::printf("cost: %.4g s simulated, %.4g steps, %.4g particle-steps, %.4g series points",
                cost.simulated_s, cost.steps, cost.particle_steps, cost.series_points);
    if (cost.snapshots > 0) {
      std::printf(", %.4g snapshots (%.4g GB)", cost.snapshots, cost.snapshot_bytes * 1e-9);
    }
    std::printf("\n");
    if (!args.no_probe) {
      PrintWallTimeEstimate(*spec, loaded->files, cost.particle_steps, args.threads);
    }
    return kExitOk;
  }
  if (absl::Status ready = PrepareOutputDirectory(args); !ready.ok()) return ReportError(ready);
  runner::RunOptions options;
  options.out_dir = args.out;
  options.threads = args.threads;
  if (!args.resume.empty()) options.resume_checkpoint = args.resume;
  options.files = std::move(loaded->files);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  auto result = runner::RunJob(*spec, options, observer);
  if (!result.ok()) {
    const std::filesystem::path checkpoint = std::filesystem::path(args.out) / "checkpoint.bin";
    if (result.status().code() == absl::StatusCode::kCancelled &&
        std::filesystem::exists(checkpoint)) {
      std::fprintf(stderr, "\nstopped; resume with: blendsim run %s --out %s --resume %s\n",
                   args.spec.c_str(), args.out.c_str(), checkpoint.c_str());
    }
    return ReportError(result.status());
  }
  observer.PrintWarnings(result->report);
  if (spec->has_blending()) {
    const auto& e = result->report.end_point();
    if (e.reached()) {
      std::printf("blend end-point: targets first met at T_i = %d (%.2f s)", e.first_index(),
                  e.first_time_s());
      if (e.stable_index() >= 0) {
        std::printf(", met from T_i = %d (%.2f s) on\n", e.stable_index(), e.stable_time_s());
      } else {
        std::printf(", not met at the end\n");
      }
    } else {
      std::printf("blend end-point: not reached in %.1f s of blending\n",
                  spec->blending().duration_s());
    }
  }
  for (const v1::Measurement& m : result->report.measurements()) {
    // Four significant digits: an angle of 53.03 deg and a cohesive index of 0.01262 alike.
    std::printf("%s: %.4g +- %.2g %s (mean +- sd of %d samples)\n", m.name().c_str(), m.mean(),
                m.sd(), m.unit().c_str(), m.samples_size());
  }
  const bool series_files = std::filesystem::exists(std::filesystem::path(args.out) / "series.csv");
  std::printf("results: %s (+ .xdmf for ParaView)%s in %s\n", result->results_file.c_str(),
              series_files ? ", series.csv, series.json" : "", args.out.c_str());
  return kExitOk;
}

}  // namespace

void AddRunCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand("run", "Run a job spec locally, without a server");
  run->add_option("spec", args->spec, "Job spec file (YAML or JSON)")->required();
  run->add_option("--out,-o", args->out, "Output directory")->capture_default_str();
  run->add_option("--threads,-j", args->threads, "Threads (0 = spec or all cores)")
      ->check(CLI::Range(0, 1024));
  run->add_option("--resume", args->resume, "Resume from this checkpoint file");
  run->add_flag("--overwrite", args->overwrite,
                "Replace an earlier run's output in --out (refused without it: a non-empty --out "
                "is only written to with --resume)");
  run->add_flag("--quiet,-q", args->quiet, "No progress bar");
  run->add_flag("--check", args->check,
                "Validate the spec, print particle counts, time step and cost with the wall "
                "time estimated from a short probe of the engine, and exit");
  run->add_flag("--no-probe", args->no_probe, "With --check: no probe, no wall-time estimate");
  run->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace blendsim::client
