// The rotating-drum bulk test (dynamic angle of repose, docs/bulk-tests.md): the drum is
// filled and settled as a blending vessel is, turns for spin_up_revolutions, and then the
// free-surface angle is measured samples_per_revolution times a revolution for `revolutions`
// revolutions, in the world frame (gravity down). The results are RunReport.measurements
// "dynamic_angle_of_repose" [deg] (every sample, their mean and sample standard deviation)
// and "dynamic_cohesive_index" [1] (the GranuDrum index sigma_f / D of each whole
// revolution's surface profiles, or of all of them when less than a revolution is sampled,
// over the same central chord as the angle fit; mean and SD over the revolutions). The samples and
// profiles travel in the checkpoint's report, so a resumed run continues the series.
#include <cmath>

#include "absl/strings/str_cat.h"
#include "blendsim/bulk/drum_angle.h"
#include "blendsim/bulk/scale_check.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/translate.h"
#include "cylinder_bed.h"
#include "job_kind.h"
#include "vessel_charge.h"

namespace blendsim::runner {
namespace {

constexpr char kAngleName[] = "dynamic_angle_of_repose";
constexpr char kCohesiveName[] = "dynamic_cohesive_index";
// Internal records (cylinder_bed.h Record): the column grid (x0_m, column_width_m, columns)
// and each sample's surface profile (its columns' top_m, NaN where a column holds none).
constexpr char kGridRecord[] = "_surface_grid";
constexpr char kProfileRecord[] = "_surface_profiles";

class DrumTestKind : public JobKind {
 public:
  explicit DrumTestKind(const v1::JobSpec& spec)
      : test_(spec::ResolvedDrumTest(spec)),
        gravity_(spec::ToSimulationOptions(spec.engine(), 1).gravity_m_s2),
        charge_(spec::DrumTestAsBlending(spec), "drum_test.settle_max_s") {}

  absl::Status SetUp(JobRun& run, std::istream* engine) override {
    return charge_.SetUp(run, engine);
  }

  absl::Status Prepare(JobRun& run) override {
    if (run.state().phase() != v1::RunnerCheckpoint::SETTLING) return absl::OkStatus();
    BLENDSIM_RETURN_IF_ERROR(charge_.Settle(run));
    WarnIfTooSmall(run, bulk::BulkTestDimension::kDrumDiameter, test_.diameter_m(),
                   MassMedianDiameter(run.sim().particles()));
    return charge_.StartRotation(run);
  }

  absl::Status Execute(JobRun& run) override {
    run.SnapshotEveryInterval();
    v1::Measurement& angle = AngleMeasurement(run);
    const double period = 60.0 / test_.speed_rpm();
    const int samples =
        static_cast<int>(std::lround(test_.revolutions() * test_.samples_per_revolution()));
    const double start = run.state().rotation_start_s() + test_.spin_up_revolutions() * period;
    for (int k = angle.samples_size(); k < samples; ++k) {
      const double t = start + k * period / test_.samples_per_revolution();
      BLENDSIM_RETURN_IF_ERROR(run.AdvanceTo(t));
      BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
      BLENDSIM_ASSIGN_OR_RETURN(const bulk::DrumAngleResult measured, MeasureAngle(run));
      angle.add_samples(measured.mean_angle_deg);
      angle.add_sample_times_s(run.ResultsTime());
      KeepProfile(run, measured.slabs.front().profile);
    }
    return run.AdvanceTo(run.state().rotation_start_s() + TurningTime());
  }

  void Conclude(JobRun& run) override {
    SetMeanAndSd(AngleMeasurement(run));
    ConcludeCohesiveIndex(run);
    DropRecords(run);
    const v1::Measurement& angle = AngleMeasurement(run);
    results::NamedSeries series;
    series.name = "drum_angle";
    series.description =
        "free-surface angle of the turning bed at each sample time (time since the rotation "
        "started) and the drum's revolutions by then";
    std::vector<double> times(angle.sample_times_s().begin(), angle.sample_times_s().end());
    std::vector<double> revolutions;
    for (double t : times) revolutions.push_back(t * test_.speed_rpm() / 60.0);
    series.columns = {{"time_s", "s", times},
                      {"revolutions", "1", revolutions},
                      {"angle_deg", "deg", {angle.samples().begin(), angle.samples().end()}}};
    run.AddKindSeries(std::move(series));
  }
  std::string MeasurementDescription(const std::string& name) const override {
    if (name == kAngleName) {
      return "dynamic angle of repose: the free surface's angle in the world frame, fitted "
             "over the central chord, one sample per sample time";
    }
    if (name == kCohesiveName) {
      return "dynamic cohesive index sigma_f / D of each whole revolution's surface profiles "
             "(GranuDrum)";
    }
    return "";
  }

  double PlannedDuration(const JobRun& run) const override {
    return charge_.PlannedDuration(run, TurningTime());
  }
  std::string PhaseName(const JobRun& run) const override {
    return VesselPhaseName(run, "turning");
  }
  double ResultsTimeOrigin(const JobRun& run) const override {
    return run.state().rotation_start_s();
  }
  std::optional<VesselParts> ResultsVessel(const JobRun&) const override {
    return TurningVessel(charge_.vessel());
  }

 private:
  double TurningTime() const {
    return (test_.spin_up_revolutions() + test_.revolutions()) * 60.0 / test_.speed_rpm();
  }

  static v1::Measurement& AngleMeasurement(JobRun& run) {
    v1::RunReport& report = *run.state().mutable_report();
    for (v1::Measurement& m : *report.mutable_measurements()) {
      if (m.name() == kAngleName) return m;
    }
    v1::Measurement& m = *report.add_measurements();
    m.set_name(kAngleName);
    m.set_unit("deg");
    return m;
  }

  // Keeps one sample's surface profile for the cohesive index (one slab: the whole length).
  static void KeepProfile(JobRun& run, const bulk::SurfaceProfile& profile) {
    v1::Measurement& grid = Record(run, kGridRecord);
    if (grid.samples_size() == 0) {
      grid.add_samples(profile.x0_m);
      grid.add_samples(profile.column_width_m);
      grid.add_samples(static_cast<double>(profile.top_m.size()));
    }
    for (double top : profile.top_m) Record(run, kProfileRecord).add_samples(top);
  }

  // The cohesive index of each revolution's profiles, then their mean and sample SD; a warning
  // when it cannot be computed.
  void ConcludeCohesiveIndex(JobRun& run) const {
    const v1::Measurement& grid = Record(run, kGridRecord);
    const v1::Measurement& tops = Record(run, kProfileRecord);
    const int per_revolution = test_.samples_per_revolution();
    if (grid.samples_size() != 3 || per_revolution < 2) return;
    const std::size_t columns = static_cast<std::size_t>(grid.samples(2));
    if (columns == 0 || tops.samples_size() % columns != 0) return;
    std::vector<bulk::SurfaceProfile> profiles(tops.samples_size() / columns);
    if (static_cast<int>(profiles.size()) != Record(run, kAngleName).samples_size()) {
      run.AddWarning(
          "drum_test: no cohesive index: the run resumed from a checkpoint that kept no surface "
          "profiles for its earlier samples");
      return;
    }
    for (std::size_t t = 0; t < profiles.size(); ++t) {
      profiles[t].x0_m = grid.samples(0);
      profiles[t].column_width_m = grid.samples(1);
      profiles[t].top_m.assign(tops.samples().begin() + t * columns,
                               tops.samples().begin() + (t + 1) * columns);
      profiles[t].x_m.assign(columns, 0.0);  // not used by the index
    }
    v1::Measurement index;
    index.set_name(kCohesiveName);
    index.set_unit("1");
    // One group per whole revolution sampled; less than one revolution: all samples at once.
    const std::size_t group = std::min<std::size_t>(per_revolution, profiles.size());
    for (std::size_t r = 0; group >= 2 && r + group <= profiles.size(); r += group) {
      absl::StatusOr<bulk::CohesiveIndex> value = bulk::DynamicCohesiveIndex(
          std::span<const bulk::SurfaceProfile>(profiles).subspan(r, group), test_.diameter_m(),
          test_.fit_fraction());
      if (!value.ok()) {
        run.AddWarning(absl::StrCat("drum_test: no cohesive index for samples ", r, "..",
                                    r + group - 1, ": ", value.status().message()));
        continue;
      }
      index.add_samples(value->sigma_per_diameter);
      index.add_sample_times_s(
          Record(run, kAngleName).sample_times_s(static_cast<int>(r + group - 1)));
    }
    if (index.samples_size() == 0) return;
    SetMeanAndSd(index);
    *run.state().mutable_report()->add_measurements() = std::move(index);
  }

  // The free-surface angle of the bed now, in the world frame: the drum's axis and gravity as
  // the engine has them (docs/bulk-tests.md, rotating drum).
  absl::StatusOr<bulk::DrumAngleResult> MeasureAngle(JobRun& run) const {
    const auto& p = run.sim().particles();
    std::vector<bulk::Vec3> centers(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) centers[i] = {p.x()[i], p.y()[i], p.z()[i]};
    const blend::Vessel& vessel = charge_.vessel();
    bulk::Drum drum;
    drum.axis_point_m = vessel.axis_point_m;
    drum.axis_direction = vessel.axis_direction;
    drum.radius_m = 0.5 * test_.diameter_m();
    drum.length_m = test_.length_m();
    const dem::Vec3& g = gravity_;
    bulk::DrumAngleOptions options;
    options.fit_chord_fraction = test_.fit_fraction();
    absl::StatusOr<bulk::DrumAngleResult> result =
        bulk::MeasureDrumAngle(centers, p.radius(), drum, bulk::Vec3(g.x, g.y, g.z), options);
    if (!result.ok()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "drum_test: the free surface could not be measured at t = ", run.ResultsTime(), " s (",
          result.status().message(),
          "); a larger drum or a finer powder gives the fit more points"));
    }
    return *std::move(result);
  }

  v1::DrumTestSpec test_;
  dem::Vec3 gravity_;
  VesselCharge charge_;
};

}  // namespace

std::unique_ptr<JobKind> MakeDrumTestKind(const v1::JobSpec& spec) {
  return std::make_unique<DrumTestKind>(spec);
}

}  // namespace blendsim::runner
