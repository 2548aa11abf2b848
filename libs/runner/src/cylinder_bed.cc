#include "cylinder_bed.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/blend/filling.h"
#include "blendsim/blend/vessel.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/blend_plan.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/translate.h"

namespace blendsim::runner {
namespace {

constexpr double kFillColumnBeds = 3.5;  // the loose random fill stands this many beds high
constexpr int kSegments = 48;
constexpr char kSegmentRecord[] = "_segment";

// Closed vertical cylinder from z = 0 to `height` for the filling: the drum generator's mesh
// (axis +x, centred) turned onto z by the cyclic map (x, y, z) -> (y, z, x), which keeps the
// winding, and lifted onto the base.
absl::StatusOr<blend::TriangleMesh> FillColumn(double radius_m, double height_m) {
  BLENDSIM_ASSIGN_OR_RETURN(blend::Vessel drum,
                            blend::MakeDrum({2 * radius_m, height_m, kSegments}));
  for (blend::Vec3& v : drum.mesh.vertices) v = blend::Vec3(v.y(), v.z(), v.x() + 0.5 * height_m);
  return std::move(drum.mesh);
}

}  // namespace

double CylinderBed::WallHeightM() const {
  return kFillColumnBeds * bulk_volume_m3 / (std::numbers::pi * radius_m * radius_m);
}

absl::StatusOr<dem::SimulationConfig> CylinderBedConfig(JobRun& run, const v1::JobSpec& plan_spec,
                                                        const CylinderBed& bed, bool restored) {
  BLENDSIM_ASSIGN_OR_RETURN(spec::BlendPlan plan, spec::PlanBlend(plan_spec, run.options().files));
  const blend::FormulationResult& particles = plan.particles;
  const double height = bed.WallHeightM();
  std::vector<blend::Vec3> positions(particles.radii_m.size(), blend::Vec3(0, 0, 0.5 * height));
  if (!restored) {
    BLENDSIM_ASSIGN_OR_RETURN(blend::TriangleMesh column, FillColumn(bed.radius_m, height));
    const std::vector<uint8_t> is_api(particles.radii_m.size(), 0);
    blend::FillOptions fill;
    fill.pattern = blend::LoadingPattern::kRandom;
    fill.seed = bed.seed;
    absl::StatusOr<blend::FillResult> filled =
        blend::FillVessel(blend::MeshQuery(std::move(column)), particles.radii_m, is_api, fill);
    if (!filled.ok()) {
      return absl::Status(filled.status().code(),
                          absl::StrCat("filling the cylinder: ", filled.status().message()));
    }
    positions = std::move(filled->positions_m);
  }

  dem::SimulationConfig config;
  config.materials = spec::ToMaterialTableConfig(run.spec());
  BLENDSIM_ASSIGN_OR_RETURN(auto table, dem::MaterialTable::Create(config.materials));
  for (const auto& m : config.materials.materials) run.material_names().push_back(m.name);
  const int wall_material = *table.FindMaterial(bed.wall_material);
  dem::WallSpec side;
  side.name = "cylinder";
  side.material = wall_material;
  side.geometry =
      dem::CylinderWall{dem::Vec3{0, 0, 0}, dem::Vec3{0, 0, 1}, bed.radius_m, true, 0.0, height};
  config.walls.push_back(std::move(side));
  dem::WallSpec base;
  base.name = "base";
  base.material = wall_material;
  base.geometry = dem::PlaneWall{dem::Vec3{0, 0, 0}, dem::Vec3{0, 0, 1}};
  config.walls.push_back(std::move(base));

  for (std::size_t i = 0; i < particles.radii_m.size(); ++i) {
    dem::ParticleInit init;
    init.position_m = spec::ToDemVec(positions[i]);
    init.radius_m = particles.radii_m[i];
    init.material = *table.FindMaterial(plan.components[particles.component_index[i]].material);
    config.particles.push_back(init);
  }
  config.options = spec::ToSimulationOptions(run.spec().engine(), run.options().threads);
  const double reach = 1.5 * bed.radius_m;
  config.options.domain_min_m = dem::Vec3{-reach, -reach, -bed.radius_m};
  config.options.domain_max_m = dem::Vec3{reach, reach, height + 2 * bed.radius_m};
  spec::AddComponentReports(particles, run.state().mutable_report());
  return config;
}

double BedSurfaceHeight(const dem::ParticleStore& p, double radius_m, double base_z_m) {
  if (p.size() == 0) return 0;
  const double mean_d = 2 * std::accumulate(p.radius().begin(), p.radius().end(), 0.0) /
                        static_cast<double>(p.size());
  const int across = std::max(1, static_cast<int>(std::floor(2 * radius_m / mean_d)));
  const double cell = 2 * radius_m / across;
  std::vector<double> top(static_cast<std::size_t>(across) * across, -1e300);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int cx = std::clamp(static_cast<int>((p.x()[i] + radius_m) / cell), 0, across - 1);
    const int cy = std::clamp(static_cast<int>((p.y()[i] + radius_m) / cell), 0, across - 1);
    double& t = top[static_cast<std::size_t>(cy) * across + cx];
    t = std::max(t, p.z()[i] + p.radius()[i]);
  }
  double sum = 0;
  int columns = 0;
  for (int cy = 0; cy < across; ++cy) {
    for (int cx = 0; cx < across; ++cx) {
      const double x = -radius_m + (cx + 0.5) * cell, y = -radius_m + (cy + 0.5) * cell;
      const double t = top[static_cast<std::size_t>(cy) * across + cx];
      if (std::hypot(x, y) > radius_m - 0.5 * mean_d || t < -1e299) continue;
      sum += t;
      ++columns;
    }
  }
  return columns > 0 ? sum / columns - base_z_m : 0;
}

double MassMedianDiameter(const dem::ParticleStore& p) {
  std::vector<std::pair<double, double>> by_size;  // (radius, mass)
  double total = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double mass = p.inv_mass()[i] > 0 ? 1 / p.inv_mass()[i] : 0;
    by_size.emplace_back(p.radius()[i], mass);
    total += mass;
  }
  std::sort(by_size.begin(), by_size.end());
  double cumulative = 0;
  for (const auto& [radius, mass] : by_size) {
    cumulative += mass;
    if (cumulative >= 0.5 * total) return 2 * radius;
  }
  return by_size.empty() ? 0 : 2 * by_size.back().first;
}

void WarnIfTooSmall(JobRun& run, bulk::BulkTestDimension dimension, double dimension_m,
                    double d50_m) {
  absl::StatusOr<bulk::SizeRatioCheck> check = bulk::CheckSizeRatio(dimension, dimension_m, d50_m);
  if (check.ok() && !check->ok) run.AddWarning(check->warning);
}

absl::Status BeginSegment(JobRun& run, int segment, const std::function<absl::Status()>& begin) {
  v1::Measurement& begun = Record(run, kSegmentRecord);
  if (begun.samples_size() > 0 && begun.samples(0) >= segment) return absl::OkStatus();
  BLENDSIM_RETURN_IF_ERROR(begin());
  begun.clear_samples();
  begun.add_samples(segment);
  return absl::OkStatus();
}

absl::Status RunSegment(JobRun& run, int segment, double end_s,
                        const std::function<absl::Status()>& begin) {
  BLENDSIM_RETURN_IF_ERROR(BeginSegment(run, segment, begin));
  return run.AdvanceTo(end_s);
}

std::string CsvNumbers(std::initializer_list<double> values) {
  std::string line;
  for (double v : values)
    absl::StrAppend(&line, line.empty() ? "" : ",", absl::StrFormat("%.12g", v));
  return line + "\n";
}

v1::Measurement& Record(JobRun& run, const std::string& name) {
  v1::RunReport& report = *run.state().mutable_report();
  for (v1::Measurement& m : *report.mutable_measurements()) {
    if (m.name() == name) return m;
  }
  v1::Measurement& m = *report.add_measurements();
  m.set_name(name);
  return m;
}

void SetMeanAndSd(v1::Measurement& m) {
  const int n = m.samples_size();
  if (n == 0) return;
  const double mean = std::accumulate(m.samples().begin(), m.samples().end(), 0.0) / n;
  double ss = 0;
  for (double v : m.samples()) ss += (v - mean) * (v - mean);
  m.set_mean(mean);
  m.set_sd(n > 1 ? std::sqrt(ss / (n - 1)) : 0.0);
}

void DropRecords(JobRun& run) {
  auto* measurements = run.state().mutable_report()->mutable_measurements();
  for (int i = measurements->size() - 1; i >= 0; --i) {
    if (absl::StartsWith(measurements->Get(i).name(), "_")) measurements->DeleteSubrange(i, 1);
  }
}

}  // namespace blendsim::runner
