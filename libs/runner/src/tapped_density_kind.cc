// The tapped-density bulk test (USP <616> / Ph. Eur. 2.9.34, docs/bulk-tests.md "Tapped
// density"). The cylinder (cylinder_bed.h) is filled at random, the bed settles (the poured
// bed), and its surface height gives the bulk density. Then each tap, of period P = 60 /
// taps_per_minute: the cylinder and its base rise by the amplitude A over 0.4 P at constant
// speed, rest until 0.5 P, fall freely (acceleration g from rest, sqrt(2 A / g) long) and stop
// dead on the anvil, and rest for the remainder of the period; the bed height is read at the
// end of the tap. Taps stop when bulk::FirstSettledTap finds the height settled, or at max_taps.
// bulk::MeasureTappedDensity gives bulk and tapped density, Carr index and Hausner ratio.
//
// What a checkpoint carries: the phase (SETTLING, then TESTING with rotation_start_s the first
// tap's start) and the records "_tap_heights" (the poured height, then the height after every
// tap) and "_segment" (RunSegment): every motion change happens at a time fixed by the spec.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

#include "absl/strings/str_cat.h"
#include "blendsim/bulk/tapped_density.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/translate.h"
#include "cylinder_bed.h"
#include "job_kind.h"
#include "vessel_charge.h"

namespace blendsim::runner {
namespace {

constexpr char kHeights[] = "_tap_heights";
constexpr double kLiftFraction = 0.4, kDropFraction = 0.5;  // of the period: lift end, drop start

class TappedDensityKind : public JobKind {
 public:
  explicit TappedDensityKind(const v1::JobSpec& spec)
      : test_(spec::ResolvedTappedDensityTest(spec)),
        plan_spec_(spec::TappedDensityTestAsBlending(spec)),
        settle_(plan_spec_, "tapped_density_test.settle_max_s"),
        period_s_(60.0 / test_.taps_per_minute()) {
    bed_.radius_m = 0.5 * test_.cylinder_diameter_m();
    bed_.bulk_volume_m3 = std::numbers::pi * bed_.radius_m * bed_.radius_m * test_.fill_height_m();
    bed_.wall_material = test_.wall_material();
    bed_.seed = test_.seed();
    const dem::Vec3 g = spec::ToSimulationOptions(spec.engine(), 1).gravity_m_s2;
    const double gravity = std::abs(g.z);
    fall_s_ = std::sqrt(2 * test_.tap_amplitude_m() / gravity);
    impact_speed_m_s_ = gravity * fall_s_;
  }

  absl::Status SetUp(JobRun& run, std::istream* engine) override {
    BLENDSIM_ASSIGN_OR_RETURN(dem::SimulationConfig config,
                              CylinderBedConfig(run, plan_spec_, bed_, engine != nullptr));
    BLENDSIM_RETURN_IF_ERROR(run.CreateSimulation(std::move(config), engine));
    run.state().set_phase(v1::RunnerCheckpoint::SETTLING);
    return absl::OkStatus();
  }

  void StartFresh(JobRun& run) override {
    std::error_code ignored;
    std::filesystem::remove(run.options().out_dir / "tap_heights.csv", ignored);
  }

  // The poured bed: settles, then its height is the first of the record.
  absl::Status Prepare(JobRun& run) override {
    if (run.state().phase() != v1::RunnerCheckpoint::SETTLING) return absl::OkStatus();
    BLENDSIM_RETURN_IF_ERROR(settle_.Settle(run));
    const auto& p = run.sim().particles();
    WarnIfTooSmall(run, bulk::BulkTestDimension::kTapCylinder, test_.cylinder_diameter_m(),
                   MassMedianDiameter(p));
    Record(run, kHeights).add_samples(BedHeight(run.sim()));
    Record(run, kHeights).add_sample_times_s(0);
    run.state().set_rotation_start_s(run.sim().time_s());
    run.state().set_phase(v1::RunnerCheckpoint::TESTING);
    return absl::OkStatus();
  }

  absl::Status Execute(JobRun& run) override {
    dem::Simulation& sim = run.sim();
    const double t0 = run.state().rotation_start_s();
    for (int tap = Record(run, kHeights).samples_size() - 1; tap < test_.max_taps(); ++tap) {
      if (Settled(run)) break;
      const double start = t0 + tap * period_s_;
      const double lifted = start + kLiftFraction * period_s_;
      const double drop = start + kDropFraction * period_s_;
      const double end = start + period_s_;
      BLENDSIM_RETURN_IF_ERROR(RunSegment(run, 4 * tap, lifted, [&] {
        // To the top from wherever the last drop ended (within a step's travel of the base).
        const double rise = test_.tap_amplitude_m() - Lift(sim);
        dem::WallMotion motion;
        motion.velocity_m_s = dem::Vec3{0, 0, rise / (lifted - sim.time_s())};
        return Move(sim, motion);
      }));
      BLENDSIM_RETURN_IF_ERROR(RunSegment(run, 4 * tap + 1, drop, [&] { return Move(sim, {}); }));
      BLENDSIM_RETURN_IF_ERROR(RunSegment(run, 4 * tap + 2, drop + fall_s_, [&] {
        dem::WallMotion motion;  // free fall: the speed ramps at g from 0 to sqrt(2 g A)
        motion.velocity_m_s = dem::Vec3{0, 0, -impact_speed_m_s_};
        motion.ramp_s = fall_s_;
        return Move(sim, motion);
      }));
      BLENDSIM_RETURN_IF_ERROR(RunSegment(run, 4 * tap + 3, end, [&] { return Move(sim, {}); }));
      BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
      Record(run, kHeights).add_samples(BedHeight(sim));
      Record(run, kHeights).add_sample_times_s(run.ResultsTime());
    }
    if (!Settled(run)) {
      run.AddWarning(
          absl::StrCat("tapped_density_test: the bed height had not settled after "
                       "max_taps = ",
                       test_.max_taps(), " taps; the tapped density is the last tap's"));
    }
    return absl::OkStatus();
  }

  void Conclude(JobRun& run) override {
    const v1::Measurement heights = Record(run, kHeights);
    DropRecords(run);
    if (heights.samples_size() < 2) return;
    const auto& p = run.sim().particles();
    double mass = 0;
    for (double inv : p.inv_mass()) mass += inv > 0 ? 1 / inv : 0;
    std::ofstream csv(run.options().out_dir / "tap_heights.csv");
    csv << "tap,time_s,bed_height_m,density_kg_m3\n";
    results::NamedSeries series;
    series.name = "tap_heights";
    series.description =
        "the bed's height and density after each tap (tap 0: the poured bed; time since the "
        "first tap started)";
    series.columns = {{"tap", "1", {}},
                      {"time_s", "s", {}},
                      {"bed_height_m", "m", {}},
                      {"density_kg_m3", "kg/m3", {}}};
    for (int k = 0; k < heights.samples_size(); ++k) {
      const double h = heights.samples(k);
      absl::StatusOr<double> rho = bulk::CylinderBedDensity(mass, test_.cylinder_diameter_m(), h);
      csv << CsvNumbers({static_cast<double>(k), heights.sample_times_s(k), h, rho.value_or(0)});
      const double row[] = {static_cast<double>(k), heights.sample_times_s(k), h, rho.value_or(0)};
      for (int c = 0; c < 4; ++c) series.columns[c].values.push_back(row[c]);
    }
    run.AddKindSeries(std::move(series));
    const std::vector<double> after(heights.samples().begin() + 1, heights.samples().end());
    absl::StatusOr<bulk::TappedDensityResult> result = bulk::MeasureTappedDensity(
        mass, test_.cylinder_diameter_m(), heights.samples(0), after, SettleOptions());
    if (!result.ok()) {
      run.AddWarning(
          absl::StrCat("tapped_density_test: no densities: ", result.status().message()));
      return;
    }
    auto add = [&](const char* name, const char* unit, double value) {
      v1::Measurement& m = *run.state().mutable_report()->add_measurements();
      m.set_name(name);
      m.set_unit(unit);
      m.set_mean(value);
      m.add_samples(value);
    };
    add("bulk_density", "kg/m3", result->bulk_density_kg_m3);
    add("tapped_density", "kg/m3", result->tapped_density_kg_m3);
    add("carr_index", "%", result->carr_index_pct);
    add("hausner_ratio", "1", result->hausner_ratio);
  }

  double PlannedDuration(const JobRun& run) const override {
    const double start = run.state().phase() == v1::RunnerCheckpoint::TESTING
                             ? run.state().rotation_start_s()
                             : test_.settle_max_s();
    return start + test_.max_taps() * period_s_;
  }
  std::string MeasurementDescription(const std::string& name) const override {
    if (name == "bulk_density") return "mass / volume of the poured bed";
    if (name == "tapped_density") return "mass / volume of the bed once its height settled";
    if (name == "carr_index") return "Carr index 100 (tapped - bulk) / tapped";
    if (name == "hausner_ratio") return "Hausner ratio tapped / bulk density";
    return "";
  }
  std::string PhaseName(const JobRun& run) const override {
    return VesselPhaseName(run, "tapping");
  }
  double ResultsTimeOrigin(const JobRun& run) const override {
    return run.state().rotation_start_s();
  }

 private:
  bulk::TapSettleOptions SettleOptions() const {
    return {test_.settle_window_taps(), test_.settle_tolerance()};
  }

  // The cylinder's lift above its rest position [m].
  static double Lift(const dem::Simulation& sim) {
    return sim.wall_pose(kCylinderBaseWall).translation_m.z;
  }

  // The bed's surface above the (moving) base.
  double BedHeight(const dem::Simulation& sim) const {
    return BedSurfaceHeight(sim.particles(), bed_.radius_m, Lift(sim));
  }

  static absl::Status Move(dem::Simulation& sim, dem::WallMotion motion) {
    motion.start_time_s = sim.time_s();
    BLENDSIM_RETURN_IF_ERROR(sim.SetWallMotion(kCylinderSideWall, motion));
    return sim.SetWallMotion(kCylinderBaseWall, motion);
  }

  bool Settled(JobRun& run) const {
    const v1::Measurement& heights = Record(run, kHeights);
    if (heights.samples_size() < 2) return false;
    const std::vector<double> after(heights.samples().begin() + 1, heights.samples().end());
    absl::StatusOr<int> settled = bulk::FirstSettledTap(after, SettleOptions());
    return settled.ok() && *settled > 0;
  }

  v1::TappedDensityTestSpec test_;
  v1::JobSpec plan_spec_;
  VesselCharge settle_;  // only its Settle, with the test's filling settings
  CylinderBed bed_;
  double period_s_ = 0;
  double fall_s_ = 0;
  double impact_speed_m_s_ = 0;
};

}  // namespace

std::unique_ptr<JobKind> MakeTappedDensityKind(const v1::JobSpec& spec) {
  return std::make_unique<TappedDensityKind>(spec);
}

}  // namespace blendsim::runner
