// The blending job. Phases: build the vessel and the particles (coarse-grained), fill, settle
// with the vessel at rest, place the sampling bins on the settled bed, turn the vessel and
// analyse the bed at every save interval T_i; at the end, the blend end point. Figures of the
// series and of the bed at a few T_i are written beside the results (blending_figures.h).
#include <algorithm>
#include <cmath>
#include <optional>

#include "absl/strings/str_cat.h"
#include "blending_figures.h"
#include "blendsim/blend/mesh.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/defaults.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/translate.h"
#include "job_kind.h"
#include "vessel_charge.h"

namespace blendsim::runner {
namespace {

v1::Vec3 ToProto(const blend::Vec3& v) {
  v1::Vec3 out;
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
  return out;
}

class BlendingKind : public JobKind {
 public:
  explicit BlendingKind(const v1::JobSpec& spec) : charge_(spec, "blending.filling.settle_max_s") {}

  absl::Status SetUp(JobRun& run, std::istream* engine) override {
    return charge_.SetUp(run, engine);
  }
  void Restore(JobRun& run) override;
  void StartFresh(JobRun& run) override { BlendingFigures::RemoveAll(run.options().out_dir); }
  absl::Status Prepare(JobRun& run) override;
  absl::Status Execute(JobRun& run) override;
  void Conclude(JobRun& run) override;

  double PlannedDuration(const JobRun& run) const override {
    return charge_.PlannedDuration(run, charge_.blending().duration_s());
  }
  std::string PhaseName(const JobRun& run) const override { return VesselPhaseName(run); }
  double ResultsTimeOrigin(const JobRun& run) const override {
    return run.state().rotation_start_s();
  }
  std::vector<blend::SamplingBin> SamplingBins() const override { return bins_; }
  std::optional<VesselParts> ResultsVessel(const JobRun&) const override {
    return TurningVessel(charge_.vessel());
  }
  bool HasBlendSeries() const override { return true; }
  bool HasEndPoint() const override { return true; }

 private:
  // Settles the bed, places the sampling bins on it and starts the rotation.
  absl::Status Settle(JobRun& run);
  absl::Status RecordSeriesPoint(JobRun& run, int index);
  double SeriesTime(const JobRun& run, int index) const;

  VesselCharge charge_;
  std::vector<blend::SamplingBin> bins_;
  std::optional<BlendingFigures> figures_;  // from the main phase on
};

void BlendingKind::Restore(JobRun& run) {
  v1::Sampling sampling;
  *sampling.mutable_bins() = run.state().bins();
  bins_ = spec::ToSamplingBins(sampling);
  BlendingFigures::RemoveParts(run.options().out_dir);
}

absl::Status BlendingKind::Prepare(JobRun& run) {
  if (run.state().phase() != v1::RunnerCheckpoint::SETTLING) return absl::OkStatus();
  return Settle(run);
}

absl::Status BlendingKind::Settle(JobRun& run) {
  const v1::JobSpec& spec = run.spec();
  dem::Simulation& sim = run.sim();
  BLENDSIM_RETURN_IF_ERROR(charge_.Settle(run));

  // Sampling bins in the vessel frame, which is the world frame while the vessel is at rest.
  bins_ = spec::ToSamplingBins(spec.blending().sampling());
  if (bins_.empty()) {
    const auto& p = sim.particles();
    std::vector<blend::Vec3> positions(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) positions[i] = {p.x()[i], p.y()[i], p.z()[i]};
    BLENDSIM_ASSIGN_OR_RETURN(bins_, blend::PlaceDefaultBins(positions, p.radius()));
  }
  for (const auto& bin : bins_) {
    run.state().mutable_report()->add_bin_names(bin.name);
    auto* out = run.state().add_bins();
    out->set_name(bin.name);
    *out->mutable_center_m() = ToProto(bin.center_m);
    *out->mutable_axis_direction() = ToProto(bin.axis_direction);
    out->set_radius_m(bin.radius_m);
    out->set_height_m(bin.height_m);
  }

  BLENDSIM_RETURN_IF_ERROR(charge_.StartRotation(run));
  const auto& v = spec.blending().vessel();
  const double period = 60.0 / v.speed_rpm();
  const double turns = run.SaveInterval() / period;
  if (std::abs(turns - std::round(turns)) > 1e-6 || std::round(turns) < 1) {
    run.AddWarning(
        absl::StrCat("output.save_interval_s = ", run.SaveInterval(),
                     " s is not a whole number of revolutions (", period,
                     " s each): the sampling bins, fixed in the vessel frame, are read with the "
                     "vessel turned and may miss the bed; leave it 0 for one revolution"));
  }
  return absl::OkStatus();
}

// Simulated time of T_i. The start-up ramp makes the vessel lag a steady turn by ramp/2, so
// T_i (i >= 1) is shifted by that lag: with a save interval of whole revolutions the vessel
// is then back in its rest orientation at every T_i.
double BlendingKind::SeriesTime(const JobRun& run, int index) const {
  const double ramp = run.spec().blending().vessel().ramp_s();
  return run.state().rotation_start_s() + index * run.SaveInterval() +
         (index > 0 ? 0.5 * ramp : 0.0);
}

absl::Status BlendingKind::RecordSeriesPoint(JobRun& run, int index) {
  const auto& p = run.sim().particles();
  const dem::WallPose pose = run.sim().wall_pose(0);
  std::vector<blend::Vec3> positions(p.size());
  std::vector<double> masses(p.size());
  std::vector<uint8_t> is_api(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    positions[i] = spec::ToEigen(pose.ToBody({p.x()[i], p.y()[i], p.z()[i]}));
    masses[i] = 1.0 / p.inv_mass()[i];
    is_api[i] = p.material()[i] == charge_.api_material() ? 1 : 0;
  }
  const auto& sampling = run.spec().blending().sampling();
  blend::MixingOptions mixing;
  mixing.min_particles_per_bin = sampling.min_particles_per_bin() > 0
                                     ? sampling.min_particles_per_bin()
                                     : spec::kMinParticlesPerBin;
  mixing.grid_cells_per_axis =
      sampling.grid_cells_per_axis() > 0
          ? sampling.grid_cells_per_axis()
          : std::clamp(static_cast<int>(std::cbrt(static_cast<double>(p.size()) / 25.0)), 2, 20);
  BLENDSIM_ASSIGN_OR_RETURN(auto result,
                            blend::AnalyzeMixing(positions, masses, is_api, bins_, mixing));
  for (const auto& w : result.warnings) run.AddWarning(w);
  v1::SeriesPoint point;
  point.set_index(index);
  point.set_time_s(index * run.SaveInterval());
  for (const auto& bin : result.bins) {
    point.add_bin_content_pct(bin.content_pct);
    point.add_bin_particles(bin.particles);
  }
  point.set_mean_content_pct(result.mean_content_pct);
  point.set_cu_pct(result.cu_pct);
  point.set_lacey_index(result.lacey_index);
  point.set_grid_rsd_pct(result.grid_rsd_pct);
  *run.state().add_series() = point;
  BLENDSIM_RETURN_IF_ERROR(run.writer().AppendSeriesRow(ToSeriesRow(point)));
  run.observer().OnSeriesPoint(point);
  return absl::OkStatus();
}

absl::Status BlendingKind::Execute(JobRun& run) {
  run.SnapshotEveryInterval();
  const double duration = run.spec().blending().duration_s();
  const int points = static_cast<int>(std::floor(duration / run.SaveInterval() + 1e-9)) + 1;
  figures_.emplace(charge_.vessel(), charge_.api_material(), points);
  for (int i = run.state().series_size(); i < points; ++i) {
    BLENDSIM_RETURN_IF_ERROR(run.AdvanceTo(SeriesTime(run, i)));
    BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
    BLENDSIM_RETURN_IF_ERROR(RecordSeriesPoint(run, i));
    figures_->AfterSeriesPoint(run, i);
  }
  return run.AdvanceTo(run.state().rotation_start_s() + duration);
}

void BlendingKind::Conclude(JobRun& run) {
  const blend::EndPoint end = SeriesEndPoint(run);
  auto* e = run.state().mutable_report()->mutable_end_point();
  const double save = run.SaveInterval();
  e->set_reached(end.reached);
  e->set_first_index(end.first_index);
  e->set_stable_index(end.stable_index);
  e->set_first_time_s(end.first_index >= 0 ? end.first_index * save : -1);
  e->set_stable_time_s(end.stable_index >= 0 ? end.stable_index * save : -1);
  if (figures_) figures_->WriteSeriesCharts(run);
}

}  // namespace

std::unique_ptr<JobKind> MakeBlendingKind(const v1::JobSpec& spec) {
  return std::make_unique<BlendingKind>(spec);
}

}  // namespace blendsim::runner
