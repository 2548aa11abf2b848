#include "vessel_charge.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "absl/strings/str_cat.h"
#include "blendsim/blend/mesh.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/blend_plan.h"
#include "blendsim/spec/defaults.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/translate.h"

namespace blendsim::runner {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPollIntervalS = 0.2;  // wall clock between StopRequested polls while filling

double MaxSpeed(const dem::ParticleStore& p) {
  double max2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    max2 = std::max(max2, p.vx()[i] * p.vx()[i] + p.vy()[i] * p.vy()[i] + p.vz()[i] * p.vz()[i]);
  }
  return std::sqrt(max2);
}

}  // namespace

std::string VesselPhaseName(const JobRun& run, const char* turning) {
  switch (run.state().phase()) {
    case v1::RunnerCheckpoint::SETTLING:
      return "settling";
    case v1::RunnerCheckpoint::BLENDING:
      return turning;
    default:
      return "simulating";
  }
}

double VesselCharge::PlannedDuration(const JobRun& run, double turning_s) const {
  const auto& filling = spec_.blending().filling();
  const double settle = filling.settle_max_s() > 0 ? filling.settle_max_s() : spec::kSettleMaxS;
  const double rotation_start = run.state().phase() == v1::RunnerCheckpoint::BLENDING
                                    ? run.state().rotation_start_s()
                                    : settle;
  return rotation_start + turning_s;
}

absl::Status VesselCharge::SetUp(JobRun& run, std::istream* engine) {
  const v1::JobSpec& spec = spec_;
  const auto& b = spec.blending();
  BLENDSIM_ASSIGN_OR_RETURN(spec::BlendPlan plan, spec::PlanBlend(spec, run.options().files));
  vessel_ = std::move(plan.vessel);
  const auto& components = plan.components;
  const auto* particles = &plan.particles;
  // Restored: the particles only size the time step and skin (Simulation::Restore); any point
  // inside the domain box will do.
  std::vector<blend::Vec3> positions(particles->radii_m.size(), vessel_.axis_point_m);
  if (!engine) {
    BLENDSIM_ASSIGN_OR_RETURN(positions, Fill(run, *particles));
  }

  dem::SimulationConfig config;
  config.materials = spec::ToMaterialTableConfig(spec);
  BLENDSIM_ASSIGN_OR_RETURN(auto table, dem::MaterialTable::Create(config.materials));
  for (const auto& m : config.materials.materials) run.material_names().push_back(m.name);
  dem::WallSpec wall;
  wall.name = "vessel";
  wall.material = *table.FindMaterial(b.vessel().wall_material());
  wall.geometry = dem::MeshWall{spec::ToDemMesh(vessel_.mesh)};
  wall.torque_reference_m = spec::ToDemVec(vessel_.axis_point_m);
  config.walls.push_back(std::move(wall));

  std::vector<int> material_of_component;
  for (const auto& c : components) material_of_component.push_back(*table.FindMaterial(c.material));
  api_material_ = material_of_component[particles->api_component];
  config.particles.reserve(particles->radii_m.size());
  for (std::size_t i = 0; i < particles->radii_m.size(); ++i) {
    dem::ParticleInit init;
    init.position_m = spec::ToDemVec(positions[i]);
    init.radius_m = particles->radii_m[i];
    init.material = material_of_component[particles->component_index[i]];
    config.particles.push_back(init);
  }
  config.options = spec::ToSimulationOptions(spec.engine(), run.options().threads);
  // Particles that escape the vessel (they should not) are dropped: a box around the sphere
  // swept by the turning vessel.
  double reach = 0;
  for (const auto& v : vessel_.mesh.vertices)
    reach = std::max(reach, (v - vessel_.axis_point_m).norm());
  reach *= 1.1;
  const dem::Vec3 c = spec::ToDemVec(vessel_.axis_point_m);
  config.options.domain_min_m = dem::Vec3{c.x - reach, c.y - reach, c.z - reach};
  config.options.domain_max_m = dem::Vec3{c.x + reach, c.y + reach, c.z + reach};
  BLENDSIM_RETURN_IF_ERROR(run.CreateSimulation(std::move(config), engine));

  spec::AddComponentReports(*particles, run.state().mutable_report());
  run.state().mutable_report()->set_vessel_volume_m3(vessel_.volume_m3);
  run.state().set_phase(v1::RunnerCheckpoint::SETTLING);
  return absl::OkStatus();
}

absl::Status VesselCharge::Settle(JobRun& run) {
  dem::Simulation& sim = run.sim();
  const auto& filling = spec_.blending().filling();
  const double max_s = filling.settle_max_s() > 0 ? filling.settle_max_s() : spec::kSettleMaxS;
  const double rest =
      filling.settle_velocity_m_s() > 0 ? filling.settle_velocity_m_s() : spec::kSettleVelocityMS;
  constexpr double kCheckS = 0.01, kMinS = 0.05;
  while (sim.time_s() < max_s) {
    BLENDSIM_RETURN_IF_ERROR(run.AdvanceTo(std::min(max_s, sim.time_s() + kCheckS)));
    if (sim.time_s() >= kMinS && MaxSpeed(sim.particles()) < rest) break;
  }
  if (sim.time_s() >= max_s - 0.5 * sim.time_step_s()) {
    run.state().mutable_report()->add_warnings(absl::StrCat(
        "bed not at rest after ", settle_field_, " = ", max_s, " s (max particle speed ",
        MaxSpeed(sim.particles()), " m/s); rotation starts anyway"));
  }
  return absl::OkStatus();
}

absl::Status VesselCharge::StartRotation(JobRun& run) {
  dem::Simulation& sim = run.sim();
  const auto& v = spec_.blending().vessel();
  dem::WallMotion motion;
  motion.axis_point_m = spec::ToDemVec(vessel_.axis_point_m);
  motion.axis_direction = spec::ToDemVec(vessel_.axis_direction);
  motion.speed_rpm = v.speed_rpm();
  motion.ramp_s = v.ramp_s();
  motion.start_time_s = sim.time_s();
  BLENDSIM_RETURN_IF_ERROR(sim.SetWallMotion(0, motion));
  run.state().set_rotation_start_s(sim.time_s());
  run.state().set_phase(v1::RunnerCheckpoint::BLENDING);
  return absl::OkStatus();
}

absl::StatusOr<std::vector<blend::Vec3>> VesselCharge::Fill(
    JobRun& run, const blend::FormulationResult& particles) {
  const auto& b = spec_.blending();
  std::vector<uint8_t> is_api(particles.radii_m.size());
  for (std::size_t i = 0; i < is_api.size(); ++i) {
    is_api[i] = particles.component_index[i] == particles.api_component ? 1 : 0;
  }
  blend::FillOptions fill;
  fill.pattern = spec::ToLoadingPattern(b.filling().pattern());
  fill.seed = b.filling().seed();
  // Stop requests are polled at the first report and then every kPollIntervalS, as while
  // stepping (a worker's poll may wait on purpose in its fault tests).
  std::optional<Clock::time_point> last_poll;
  fill.progress = [&](std::size_t placed, std::size_t total) {
    run.EmitSetUpProgress("filling", placed, total);
    const auto now = Clock::now();
    if (last_poll && std::chrono::duration<double>(now - *last_poll).count() < kPollIntervalS) {
      return true;
    }
    last_poll = now;
    return !run.observer().StopRequested();
  };
  const blend::MeshQuery query(vessel_.mesh);
  auto filled = blend::FillVessel(query, particles.radii_m, is_api, fill);
  if (absl::IsCancelled(filled.status())) {
    return absl::CancelledError(absl::StrCat("run stopped on request: ", filled.status().message(),
                                             "; no checkpoint yet (a new run fills again)"));
  }
  if (!filled.ok()) {
    return absl::Status(filled.status().code(),
                        absl::StrCat("blending.filling: ", filled.status().message()));
  }
  return std::move(filled->positions_m);
}

}  // namespace blendsim::runner
