#include "blendsim/spec/translate.h"

#include <array>
#include <map>

#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/dem/mesh.h"
#include "blendsim/spec/defaults.h"
#include "blendsim/spec/limits.h"

namespace blendsim::spec {
namespace {

dem::InteractionParams ToInteraction(const v1::PairParams& p) {
  dem::InteractionParams out;
  out.restitution = p.restitution();
  out.static_friction = p.static_friction();
  out.rolling_friction = p.rolling_friction();
  out.contact_model = p.contact_model().empty() ? "hertz_mindlin" : p.contact_model();
  if (p.has_surface_energy_j_m2()) out.surface_energy_j_m2 = p.surface_energy_j_m2();
  out.parameters.insert(p.parameters().begin(), p.parameters().end());
  return out;
}

int MaterialIndex(const dem::MaterialTable& table, const std::string& name) {
  auto index = table.FindMaterial(name);
  return index ? *index : -1;
}

}  // namespace

dem::Vec3 ToDemVec(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }
blend::Vec3 ToEigen(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }
dem::Vec3 ToDemVec(const blend::Vec3& v) { return {v.x(), v.y(), v.z()}; }
blend::Vec3 ToEigen(const dem::Vec3& v) { return {v.x, v.y, v.z}; }

dem::MaterialTableConfig ToMaterialTableConfig(const v1::JobSpec& spec) {
  dem::MaterialTableConfig config;
  for (const auto& m : spec.materials()) {
    dem::Material material;
    material.name = m.name();
    material.density_kg_m3 = m.density_kg_m3();
    material.poisson_ratio = m.poisson_ratio();
    material.shear_modulus_pa = m.shear_modulus_pa();
    material.surface_energy_j_m2 = m.surface_energy_j_m2();
    if (m.has_self()) material.self = ToInteraction(m.self());
    config.materials.push_back(std::move(material));
  }
  for (const auto& in : spec.interactions()) {
    config.pairs.push_back({in.material_a(), in.material_b(), ToInteraction(in.params())});
  }
  return config;
}

dem::SimulationOptions ToSimulationOptions(const v1::EngineSettings& engine, int threads_override) {
  dem::SimulationOptions options;
  if (engine.has_gravity_m_s2()) options.gravity_m_s2 = ToDemVec(engine.gravity_m_s2());
  if (engine.time_step_s() > 0) options.time_step_s = engine.time_step_s();
  if (engine.rayleigh_fraction() > 0) options.rayleigh_fraction = engine.rayleigh_fraction();
  if (engine.skin_m() > 0) options.skin_m = engine.skin_m();
  options.num_threads = threads_override > 0 ? threads_override : engine.threads();
  options.num_chunks = engine.chunks();
  options.thread_independent_chunks = engine.thread_independent_chunks();
  if (!engine.backend().empty()) options.backend = engine.backend();
  options.coulomb_cap = engine.coulomb_cap() == v1::EngineSettings::COULOMB_CAP_ELASTIC_NORMAL_FORCE
                            ? dem::SimulationOptions::CoulombCap::kElasticNormalForce
                            : dem::SimulationOptions::CoulombCap::kTotalNormalForce;
  return options;
}

dem::WallMotion ToWallMotion(const v1::Motion& motion) {
  dem::WallMotion out;
  const auto& r = motion.rotation();
  out.axis_point_m = ToDemVec(r.axis_point_m());
  if (r.has_axis_direction()) out.axis_direction = ToDemVec(r.axis_direction());
  out.speed_rpm = r.speed_rpm();
  out.start_time_s = r.start_s();
  out.ramp_s = r.ramp_s();
  out.velocity_m_s = ToDemVec(motion.translation_velocity_m_s());
  return out;
}

absl::StatusOr<dem::WallSpec> ToWallSpec(const v1::Wall& wall, const dem::MaterialTable& table,
                                         const std::string& path, const JobFiles& files) {
  dem::WallSpec out;
  out.name = wall.name().empty() ? path : wall.name();
  out.material = MaterialIndex(table, wall.material());
  if (out.material < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ".material names unknown material \"", wall.material(), "\""));
  }
  switch (wall.shape_case()) {
    case v1::Wall::kPlane:
      out.geometry =
          dem::PlaneWall{ToDemVec(wall.plane().point_m()), ToDemVec(wall.plane().normal())};
      break;
    case v1::Wall::kCylinder: {
      const auto& c = wall.cylinder();
      dem::CylinderWall cyl;
      cyl.axis_point_m = ToDemVec(c.axis_point_m());
      cyl.axis_direction = ToDemVec(c.axis_direction());
      cyl.radius_m = c.radius_m();
      cyl.particles_inside = !c.outside();
      if (c.length_m() > 0) {
        // The spec's finite cylinder is centred on axis_point_m; the engine measures the axial
        // coordinate along the normalised direction.
        cyl.axial_min_m = -0.5 * c.length_m();
        cyl.axial_max_m = 0.5 * c.length_m();
      }
      out.geometry = cyl;
      break;
    }
    case v1::Wall::kMesh: {
      const double scale = wall.mesh().scale() > 0 ? wall.mesh().scale() : 1.0;
      const std::string field = absl::StrCat(path, ".mesh");
      BLENDSIM_ASSIGN_OR_RETURN(
          std::string_view bytes,
          FindJobFile(files, field, wall.mesh().stl_path(), wall.mesh().stl_sha256_hex()));
      auto mesh = dem::ParseStl(bytes, field, scale);
      if (!mesh.ok()) return mesh.status();
      out.geometry = dem::MeshWall{*std::move(mesh)};
      break;
    }
    case v1::Wall::SHAPE_NOT_SET:
      return absl::InvalidArgumentError(absl::StrCat(path, " must set one shape"));
  }
  if (wall.has_motion()) out.motion = ToWallMotion(wall.motion());
  return out;
}

absl::StatusOr<dem::SimulationConfig> ToSimulationConfig(const v1::JobSpec& spec,
                                                         const JobFiles& files,
                                                         int threads_override) {
  dem::SimulationConfig config;
  config.materials = ToMaterialTableConfig(spec);
  BLENDSIM_ASSIGN_OR_RETURN(auto table, dem::MaterialTable::Create(config.materials));
  const auto& sim = spec.simulation();
  for (int i = 0; i < sim.walls_size(); ++i) {
    BLENDSIM_ASSIGN_OR_RETURN(
        auto wall,
        ToWallSpec(sim.walls(i), table, absl::StrCat("simulation.walls[", i, "]"), files));
    config.walls.push_back(std::move(wall));
  }
  config.particles.reserve(sim.particles_size());
  for (const auto& p : sim.particles()) {
    dem::ParticleInit init;
    init.position_m = ToDemVec(p.position_m());
    init.velocity_m_s = ToDemVec(p.velocity_m_s());
    init.angular_velocity_rad_s = ToDemVec(p.angular_velocity_rad_s());
    init.radius_m = p.radius_m();
    init.material = MaterialIndex(table, p.material());
    config.particles.push_back(init);
  }
  config.options = ToSimulationOptions(spec.engine(), threads_override);
  return config;
}

absl::StatusOr<blend::Vessel> BuildVessel(const v1::Vessel& vessel, const JobFiles& files) {
  const double volume = vessel.nominal_volume_m3();
  switch (vessel.geometry_case()) {
    case v1::Vessel::kPreset:
      return blend::MakePreset(vessel.preset(), volume);
    case v1::Vessel::kVBlender: {
      blend::VBlenderParams p;
      p.arm_diameter_m = vessel.v_blender().arm_diameter_m();
      p.arm_length_m = vessel.v_blender().arm_length_m();
      p.included_angle_deg = vessel.v_blender().included_angle_deg();
      return blend::MakeVBlender(p, volume);
    }
    case v1::Vessel::kDoubleCone: {
      blend::DoubleConeParams p;
      p.cylinder_diameter_m = vessel.double_cone().cylinder_diameter_m();
      p.cylinder_length_m = vessel.double_cone().cylinder_length_m();
      p.cone_angle_deg = vessel.double_cone().cone_angle_deg();
      return blend::MakeDoubleCone(p, volume);
    }
    case v1::Vessel::kBinBlender: {
      blend::BinBlenderParams p;
      p.width_m = vessel.bin_blender().width_m();
      p.body_height_m = vessel.bin_blender().body_height_m();
      p.hopper_height_m = vessel.bin_blender().hopper_height_m();
      p.outlet_width_m = vessel.bin_blender().outlet_width_m();
      return blend::MakeBinBlender(p, volume);
    }
    case v1::Vessel::kDrum: {
      blend::DrumParams p;
      p.diameter_m = vessel.drum().diameter_m();
      p.length_m = vessel.drum().length_m();
      return blend::MakeDrum(p, volume);
    }
    case v1::Vessel::kStl: {
      const auto& stl = vessel.stl();
      BLENDSIM_ASSIGN_OR_RETURN(
          std::string_view bytes,
          FindJobFile(files, "blending.vessel.stl", stl.stl_path(), stl.stl_sha256_hex()));
      auto mesh = dem::ParseStl(bytes, "blending.vessel.stl", stl.scale() > 0 ? stl.scale() : 1.0);
      if (!mesh.ok()) return mesh.status();
      // STL is a triangle soup: weld identical vertices so the mesh can be checked closed.
      blend::TriangleMesh welded = WeldStlTriangles(*mesh);
      auto made = blend::MakeCustomVessel(std::move(welded), ToEigen(stl.axis_point_m()),
                                          ToEigen(stl.axis_direction()));
      if (!made.ok()) {
        return absl::Status(made.status().code(),
                            absl::StrCat("blending.vessel.stl: ", made.status().message()));
      }
      return made;
    }
    case v1::Vessel::GEOMETRY_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError("blending.vessel must set one geometry");
}

std::vector<blend::ComponentSpec> ToComponents(const v1::JobSpec& spec) {
  std::vector<blend::ComponentSpec> out;
  const auto& form = spec.blending().formulation();
  for (const auto& c : form.components()) {
    blend::ComponentSpec comp;
    comp.material = c.material();
    for (const auto& m : spec.materials()) {
      if (m.name() == c.material()) comp.density_kg_m3 = m.density_kg_m3();
    }
    comp.mass_fraction_pct = c.mass_fraction_pct();
    comp.d10_m = c.size().d10_m();
    comp.d50_m = c.size().d50_m();
    comp.d90_m = c.size().d90_m();
    comp.discretisation = c.size().discretisation() == v1::SizeDistribution::LOG_NORMAL
                              ? blend::Discretisation::kLogNormal
                              : blend::Discretisation::kThreeClasses;
    comp.scale_factor = c.scale_factor();
    comp.is_api = c.material() == form.api_material();
    out.push_back(std::move(comp));
  }
  return out;
}

blend::FormulationSpec ToFormulationSpec(const v1::JobSpec& spec, double fill_mass_kg) {
  const auto& form = spec.blending().formulation();
  blend::FormulationSpec out;
  out.components = ToComponents(spec);
  out.fill_mass_kg = fill_mass_kg;
  out.particle_budget = form.particle_budget() > 0 ? form.particle_budget() : kParticleBudget;
  out.min_scale_factor = form.min_scale_factor() > 0 ? form.min_scale_factor() : 1.0;
  out.max_particle_diameter_m = form.max_particle_diameter_m();
  out.budget_rule = form.budget_rule() == v1::Formulation::COMMON_D50
                        ? blend::BudgetRule::kCommonD50
                        : blend::BudgetRule::kCommonFactor;
  out.max_particles = kMaxParticles;
  out.seed = spec.blending().filling().seed() + 1;
  return out;
}

blend::LoadingPattern ToLoadingPattern(v1::Filling::Pattern pattern) {
  switch (pattern) {
    case v1::Filling::API_BOTTOM:
      return blend::LoadingPattern::kApiBottom;
    case v1::Filling::API_SIDE:
      return blend::LoadingPattern::kApiSide;
    case v1::Filling::RANDOM:
      return blend::LoadingPattern::kRandom;
    default:
      return blend::LoadingPattern::kApiTop;
  }
}

std::vector<blend::SamplingBin> ToSamplingBins(const v1::Sampling& sampling) {
  std::vector<blend::SamplingBin> out;
  for (int i = 0; i < sampling.bins_size(); ++i) {
    const auto& b = sampling.bins(i);
    blend::SamplingBin bin;
    bin.name = b.name().empty() ? absl::StrCat("bin", i) : b.name();
    bin.center_m = ToEigen(b.center_m());
    const blend::Vec3 axis = ToEigen(b.axis_direction());
    bin.axis_direction = axis.norm() > 0 ? axis : blend::Vec3::UnitZ();
    bin.radius_m = b.radius_m();
    bin.height_m = b.height_m();
    out.push_back(std::move(bin));
  }
  return out;
}

blend::EndPointTargets ToEndPointTargets(const v1::EndPointTargets& t) {
  blend::EndPointTargets out;
  if (t.content_min_pct() > 0) out.content_min_pct = t.content_min_pct();
  if (t.content_max_pct() > 0) out.content_max_pct = t.content_max_pct();
  if (t.cu_max_pct() > 0) out.cu_max_pct = t.cu_max_pct();
  return out;
}

dem::TriangleMesh ToDemMesh(const blend::TriangleMesh& mesh) {
  dem::TriangleMesh out;
  out.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    out.triangles.push_back({ToDemVec(mesh.vertices[t[0]]), ToDemVec(mesh.vertices[t[1]]),
                             ToDemVec(mesh.vertices[t[2]])});
  }
  return out;
}

blend::TriangleMesh WeldStlTriangles(const dem::TriangleMesh& soup) {
  blend::TriangleMesh out;
  std::map<std::array<double, 3>, int> index;
  for (const auto& tri : soup.triangles) {
    std::array<int, 3> ids;
    for (int k = 0; k < 3; ++k) {
      const std::array<double, 3> key = {tri[k].x, tri[k].y, tri[k].z};
      auto [it, inserted] = index.emplace(key, static_cast<int>(out.vertices.size()));
      if (inserted) out.vertices.push_back(ToEigen(tri[k]));
      ids[k] = it->second;
    }
    out.triangles.push_back(ids);
  }
  return out;
}

}  // namespace blendsim::spec
