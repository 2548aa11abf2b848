#include "blendsim/spec/plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/dem/materials.h"
#include "blendsim/dem/simulation.h"
#include "blendsim/spec/blend_plan.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/defaults.h"
#include "blendsim/spec/spec_io.h"
#include "blendsim/spec/translate.h"

namespace blendsim::spec {
namespace {

// Bytes of one particle in one snapshot: position and velocity (3 doubles each), radius
// (double), material index (int32); see libs/results SnapshotView.
constexpr double kSnapshotBytesPerParticle = 7 * 8 + 4;

}  // namespace

void AddComponentReports(const blend::FormulationResult& particles, v1::RunReport* report) {
  for (const auto& comp : particles.components) {
    auto* r = report->add_components();
    r->set_material(comp.material);
    r->set_scale_factor(comp.scale_factor);
    r->set_particles(comp.particles);
    r->set_requested_mass_fraction_pct(comp.requested_mass_fraction_pct);
    r->set_actual_mass_fraction_pct(comp.actual_mass_fraction_pct);
  }
  report->set_fill_mass_kg(particles.total_mass_kg);
  for (const auto& w : particles.warnings) report->add_warnings(w);
}

absl::StatusOr<BlendPlan> PlanBlend(const v1::JobSpec& spec, const JobFiles& files) {
  BlendPlan plan;
  const auto& b = spec.blending();
  BLENDSIM_ASSIGN_OR_RETURN(plan.vessel, BuildVessel(b.vessel(), files));
  plan.components = ToComponents(spec);
  const double fill_mass =
      blend::FillMassKg(plan.vessel.volume_m3, b.filling().fill_level_pct(), plan.components);
  auto particles = blend::BuildParticles(ToFormulationSpec(spec, fill_mass));
  if (!particles.ok()) {
    return absl::Status(particles.status().code(),
                        absl::StrCat("blending.formulation: ", particles.status().message()));
  }
  plan.particles = *std::move(particles);
  return plan;
}

namespace {

// Every pair of materials that can touch in the run (particles with particles and with each
// wall) resolves to contact parameters: the check the engine makes when particles are added,
// with the spec's field names.
absl::Status CheckPairsThatMeet(const v1::JobSpec& spec) {
  BLENDSIM_ASSIGN_OR_RETURN(
      dem::MaterialTable table,
      dem::MaterialTable::Create(ToMaterialTableConfig(spec), "", "interactions"));
  std::vector<std::string> particles, walls;
  if (spec.has_blending()) {
    for (const auto& c : spec.blending().formulation().components()) {
      particles.push_back(c.material());
    }
    walls.push_back(spec.blending().vessel().wall_material());
  } else {
    for (const auto& p : spec.simulation().particles()) particles.push_back(p.material());
    for (const auto& w : spec.simulation().walls()) walls.push_back(w.material());
  }
  const auto index = [&](const std::string& name) { return table.FindMaterial(name); };
  std::vector<std::string> problems;
  const auto check = [&](const std::string& a, const std::string& b) {
    const std::optional<int> ia = index(a), ib = index(b);
    if (!ia || !ib) return;  // ValidateJobSpec names unknown materials
    const std::string& unresolved = table.interaction(*ia, *ib).unresolved;
    if (!unresolved.empty() &&
        std::find(problems.begin(), problems.end(), unresolved) == problems.end()) {
      problems.push_back(unresolved);
    }
  };
  for (size_t i = 0; i < particles.size(); ++i) {
    for (size_t j = i; j < particles.size(); ++j) check(particles[i], particles[j]);
    for (const std::string& wall : walls) check(particles[i], wall);
  }
  if (problems.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrJoin(problems, "; "));
}

}  // namespace

absl::StatusOr<v1::RunReport> PlanJob(const v1::JobSpec& spec, const JobFiles& files) {
  BLENDSIM_RETURN_IF_ERROR(ValidateJobSpec(spec));
  // A bulk test fills and settles as its blending job does (spec/bulk_tests.h).
  if (spec.has_drum_test()) return PlanJob(DrumTestAsBlending(spec), files);
  if (spec.has_heap_test() || spec.has_ft4_test() || spec.has_tapped_density_test()) {
    const v1::JobSpec blending = spec.has_heap_test()  ? HeapTestAsBlending(spec)
                                 : spec.has_ft4_test() ? Ft4TestAsBlending(spec)
                                                       : TappedDensityTestAsBlending(spec);
    BLENDSIM_ASSIGN_OR_RETURN(v1::RunReport report, PlanJob(blending, files));
    report.clear_vessel_volume_m3();
    return report;
  }
  BLENDSIM_RETURN_IF_ERROR(CheckPairsThatMeet(spec));
  v1::RunReport report;
  const double fraction =
      spec.engine().rayleigh_fraction() > 0 ? spec.engine().rayleigh_fraction() : 0.2;
  // The engine's automatic step, from the smallest particle of each material.
  BLENDSIM_ASSIGN_OR_RETURN(
      dem::MaterialTable table,
      dem::MaterialTable::Create(ToMaterialTableConfig(spec), "", "interactions"));
  std::vector<double> smallest(table.size(), std::numeric_limits<double>::infinity());
  auto consider = [&](double radius, const std::string& material) {
    if (const std::optional<int> m = table.FindMaterial(material)) {
      smallest[*m] = std::min(smallest[*m], radius);
    }
  };
  if (spec.has_blending()) {
    BLENDSIM_ASSIGN_OR_RETURN(BlendPlan plan, PlanBlend(spec, files));
    AddComponentReports(plan.particles, &report);
    report.set_vessel_volume_m3(plan.vessel.volume_m3);
    report.set_particles(plan.particles.particles);
    for (std::size_t i = 0; i < plan.particles.radii_m.size(); ++i) {
      consider(plan.particles.radii_m[i],
               plan.components[plan.particles.component_index[i]].material);
    }
  } else {
    BLENDSIM_RETURN_IF_ERROR(ToSimulationConfig(spec, files).status());
    report.set_particles(spec.simulation().particles_size());
    for (const auto& p : spec.simulation().particles()) consider(p.radius_m(), p.material());
  }
  const double dt = dem::AutomaticTimeStep(table, smallest, fraction);
  report.set_time_step_s(spec.engine().time_step_s() > 0 ? spec.engine().time_step_s() : dt);
  return report;
}

v1::EndPointTargets ResolvedEndPointTargets(const v1::EndPointTargets& targets) {
  const blend::EndPointTargets resolved = ToEndPointTargets(targets);
  v1::EndPointTargets out;
  out.set_content_min_pct(resolved.content_min_pct);
  out.set_content_max_pct(resolved.content_max_pct);
  out.set_cu_max_pct(resolved.cu_max_pct);
  return out;
}

double SaveIntervalS(const v1::JobSpec& spec) {
  if (spec.has_drum_test()) return SaveIntervalS(DrumTestAsBlending(spec));
  if (spec.output().save_interval_s() > 0) return spec.output().save_interval_s();
  if (spec.has_blending()) return 60.0 / spec.blending().vessel().speed_rpm();
  return kSaveIntervalS;
}

JobCost CostOf(const v1::JobSpec& spec, const v1::RunReport& report) {
  if (spec.has_drum_test()) return CostOf(DrumTestAsBlending(spec), report);
  if (spec.has_heap_test() || spec.has_ft4_test() || spec.has_tapped_density_test()) {
    JobCost cost;
    cost.particles = report.particles();
    cost.time_step_s = report.time_step_s();
    if (spec.has_heap_test()) {
      cost.simulated_s = ResolvedHeapTest(spec).duration_max_s();
    } else if (spec.has_ft4_test()) {  // settling (at most) + the blade programme
      const v1::Ft4TestSpec f = ResolvedFt4Test(spec);
      cost.simulated_s = f.settle_max_s() + Ft4ProgrammeDurationS(f);
    } else {  // settling (at most) + every tap
      const v1::TappedDensityTestSpec t = ResolvedTappedDensityTest(spec);
      cost.simulated_s = t.settle_max_s() + t.max_taps() * 60.0 / t.taps_per_minute();
    }
    cost.steps = cost.time_step_s > 0 ? std::ceil(cost.simulated_s / cost.time_step_s)
                                      : std::numeric_limits<double>::infinity();
    cost.particle_steps = cost.steps * static_cast<double>(cost.particles);
    return cost;
  }
  JobCost cost;
  cost.particles = report.particles();
  cost.time_step_s = report.time_step_s();
  double active_s = 0;  // the part of the run that writes series and snapshots
  if (spec.has_blending()) {
    const auto& b = spec.blending();
    const double settle = b.filling().settle_max_s() > 0 ? b.filling().settle_max_s() : kSettleMaxS;
    active_s = b.duration_s();
    cost.simulated_s = settle + b.duration_s();
    cost.series_points = std::floor(active_s / SaveIntervalS(spec)) + 1;
  } else {
    active_s = spec.simulation().duration_s();
    cost.simulated_s = active_s;
  }
  cost.steps = cost.time_step_s > 0 ? std::ceil(cost.simulated_s / cost.time_step_s)
                                    : std::numeric_limits<double>::infinity();
  cost.particle_steps = cost.steps * static_cast<double>(cost.particles);
  const bool snapshots = spec.output().snapshots() || spec.has_simulation();
  if (snapshots) {
    const double interval = spec.output().snapshot_interval_s() > 0
                                ? spec.output().snapshot_interval_s()
                                : SaveIntervalS(spec);
    cost.snapshots = std::floor(active_s / interval) + 1;
    cost.snapshot_bytes =
        cost.snapshots * static_cast<double>(cost.particles) * kSnapshotBytesPerParticle;
  }
  return cost;
}

}  // namespace blendsim::spec
