// Structural validation of a JobSpec: every error at once, each with its field path and the
// allowed range. Defaults (a 0 that means "use the default") are accepted here.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/field_errors.h"
#include "blendsim/dem/simulation.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/calibration.h"
#include "blendsim/spec/limits.h"
#include "blendsim/spec/spec_files.h"
#include "blendsim/spec/spec_io.h"
#include "blendsim/spec/study.h"
#include "blendsim/spec/sweep.h"
#include "blendsim/spec/translate.h"
#include "enum_values.h"

namespace blendsim::spec {
namespace {

using Names = std::set<std::string>;

double Norm(const v1::Vec3& v) { return std::sqrt(v.x() * v.x() + v.y() * v.y() + v.z() * v.z()); }

bool Finite(const v1::Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

void CheckFinite(FieldErrors& e, const std::string& path, const v1::Vec3& v) {
  if (!Finite(v)) e.Add(path, "must have finite x, y, z");
}

void CheckDirection(FieldErrors& e, const std::string& path, const v1::Vec3& v) {
  CheckFinite(e, path, v);
  if (Finite(v) && Norm(v) == 0) e.Add(path, "must be a non-zero vector");
}

void CheckMaterialRef(FieldErrors& e, const std::string& path, const std::string& name,
                      const Names& materials) {
  if (name.empty()) {
    e.Add(path, "must name a material");
  } else if (!materials.count(name)) {
    e.Add(path, absl::StrCat("names unknown material \"", name, "\""));
  }
}

void CheckPairParams(FieldErrors& e, const std::string& path, const v1::PairParams& p) {
  e.RequireInRange(JoinPath(path, "restitution"), p.restitution(), 1e-3, 1.0);
  e.RequireInRange(JoinPath(path, "static_friction"), p.static_friction(), 0.0, 10.0);
  e.RequireInRange(JoinPath(path, "rolling_friction"), p.rolling_friction(), 0.0, 10.0);
  if (!p.contact_model().empty() && !IsKnownContactModel(p.contact_model())) {
    e.Add(JoinPath(path, "contact_model"), absl::StrCat("must be one of ", KnownContactModelsList(),
                                                        ", got \"", p.contact_model(), "\""));
  }
  if (p.has_surface_energy_j_m2()) {
    e.RequireInRange(JoinPath(path, "surface_energy_j_m2"), p.surface_energy_j_m2(), 0.0, 10.0);
  }
}

Names CheckMaterials(FieldErrors& e, const v1::JobSpec& spec) {
  const std::size_t errors_before = e.errors().size();
  Names names;
  if (spec.materials().empty()) e.Add("materials", "must list at least one material");
  for (int i = 0; i < spec.materials_size(); ++i) {
    const auto& m = spec.materials(i);
    const std::string path = IndexPath("materials", i);
    if (m.name().empty()) {
      e.Add(JoinPath(path, "name"), "must not be empty");
    } else if (!names.insert(m.name()).second) {
      e.Add(JoinPath(path, "name"), absl::StrCat("\"", m.name(), "\" is listed twice"));
    }
    e.RequireInRange(JoinPath(path, "density_kg_m3"), m.density_kg_m3(), 1.0, 1e5);
    if (!(m.poisson_ratio() > -1.0 && m.poisson_ratio() < 0.5)) {
      e.Add(JoinPath(path, "poisson_ratio"),
            absl::StrCat("must be in (-1, 0.5), got ", m.poisson_ratio()));
    }
    e.RequireInRange(JoinPath(path, "shear_modulus_pa"), m.shear_modulus_pa(), 1e3, 1e13);
    e.RequireInRange(JoinPath(path, "surface_energy_j_m2"), m.surface_energy_j_m2(), 0.0, 10.0);
    if (m.has_self()) CheckPairParams(e, JoinPath(path, "self"), m.self());
  }
  for (int i = 0; i < spec.interactions_size(); ++i) {
    const auto& in = spec.interactions(i);
    const std::string path = IndexPath("interactions", i);
    CheckMaterialRef(e, JoinPath(path, "material_a"), in.material_a(), names);
    CheckMaterialRef(e, JoinPath(path, "material_b"), in.material_b(), names);
    CheckPairParams(e, JoinPath(path, "params"), in.params());
  }
  // The contact laws' own parameters (PairParams.parameters) and the default rule of unlike
  // pairs, checked where the engine checks them, against what each law declares; after the
  // checks above, which are the service's limits, so that no error is reported twice.
  if (e.errors().size() == errors_before) {
    dem::MaterialTable::Create(ToMaterialTableConfig(spec), "", "interactions", e);
  }
  return names;
}

// A mesh names its file by exactly one of a path (spec files) or a hash (the wire).
void CheckMeshFile(FieldErrors& e, const std::string& path, const std::string& stl_path,
                   const std::string& sha256_hex) {
  if (stl_path.empty() == sha256_hex.empty()) {
    e.Add(path, "must set exactly one of stl_path (in a spec file) and stl_sha256_hex");
  } else if (!sha256_hex.empty() && !IsSha256Hex(sha256_hex)) {
    e.Add(JoinPath(path, "stl_sha256_hex"), "must be 64 lowercase hex digits");
  }
}

void CheckRotation(FieldErrors& e, const std::string& path, const v1::Rotation& r) {
  CheckFinite(e, JoinPath(path, "axis_point_m"), r.axis_point_m());
  if (r.speed_rpm() != 0) CheckDirection(e, JoinPath(path, "axis_direction"), r.axis_direction());
  e.RequireInRange(JoinPath(path, "speed_rpm"), r.speed_rpm(), -kMaxSpeedRpm, kMaxSpeedRpm);
  e.RequireAtLeast(JoinPath(path, "start_s"), r.start_s(), 0.0);
  e.RequireAtLeast(JoinPath(path, "ramp_s"), r.ramp_s(), 0.0);
}

void CheckWall(FieldErrors& e, const std::string& path, const v1::Wall& w, const Names& mats) {
  CheckMaterialRef(e, JoinPath(path, "material"), w.material(), mats);
  switch (w.shape_case()) {
    case v1::Wall::kPlane:
      CheckFinite(e, JoinPath(path, "plane.point_m"), w.plane().point_m());
      CheckDirection(e, JoinPath(path, "plane.normal"), w.plane().normal());
      break;
    case v1::Wall::kCylinder: {
      const auto& c = w.cylinder();
      CheckFinite(e, JoinPath(path, "cylinder.axis_point_m"), c.axis_point_m());
      CheckDirection(e, JoinPath(path, "cylinder.axis_direction"), c.axis_direction());
      e.RequireGreater(JoinPath(path, "cylinder.radius_m"), c.radius_m(), 0.0);
      e.RequireAtLeast(JoinPath(path, "cylinder.length_m"), c.length_m(), 0.0);
      break;
    }
    case v1::Wall::kMesh:
      CheckMeshFile(e, JoinPath(path, "mesh"), w.mesh().stl_path(), w.mesh().stl_sha256_hex());
      e.RequireAtLeast(JoinPath(path, "mesh.scale"), w.mesh().scale(), 0.0);
      break;
    case v1::Wall::SHAPE_NOT_SET:
      e.Add(path, "must set one shape: plane, cylinder or mesh");
  }
  if (w.has_motion()) {
    CheckRotation(e, JoinPath(path, "motion.rotation"), w.motion().rotation());
    CheckFinite(e, JoinPath(path, "motion.translation_velocity_m_s"),
                w.motion().translation_velocity_m_s());
  }
}

void CheckSimulation(FieldErrors& e, const v1::SimulationSpec& sim, const Names& mats) {
  const std::string base = "simulation";
  if (sim.particles().empty()) e.Add(JoinPath(base, "particles"), "must list at least one");
  if (sim.particles_size() > kMaxParticles) {
    e.Add(JoinPath(base, "particles"),
          absl::StrCat("must hold at most ", kMaxParticles, ", got ", sim.particles_size()));
  }
  for (int i = 0; i < sim.particles_size(); ++i) {
    const auto& p = sim.particles(i);
    const std::string path = IndexPath(JoinPath(base, "particles"), i);
    CheckFinite(e, JoinPath(path, "position_m"), p.position_m());
    CheckFinite(e, JoinPath(path, "velocity_m_s"), p.velocity_m_s());
    CheckFinite(e, JoinPath(path, "angular_velocity_rad_s"), p.angular_velocity_rad_s());
    e.RequireInRange(JoinPath(path, "radius_m"), p.radius_m(), 1e-7, 10.0);
    CheckMaterialRef(e, JoinPath(path, "material"), p.material(), mats);
  }
  for (int i = 0; i < sim.walls_size(); ++i) {
    CheckWall(e, IndexPath(JoinPath(base, "walls"), i), sim.walls(i), mats);
  }
  e.RequireInRange(JoinPath(base, "duration_s"), sim.duration_s(), 1e-9, kMaxSimulatedTimeS);
}

void CheckSize(FieldErrors& e, const std::string& path, const v1::SizeDistribution& s) {
  e.RequireInRange(JoinPath(path, "d10_m"), s.d10_m(), 1e-8, 0.1);
  e.RequireInRange(JoinPath(path, "d50_m"), s.d50_m(), 1e-8, 0.1);
  e.RequireInRange(JoinPath(path, "d90_m"), s.d90_m(), 1e-8, 0.1);
  if (s.d10_m() > s.d50_m() || s.d50_m() > s.d90_m()) {
    e.Add(path, absl::StrCat("must satisfy d10_m <= d50_m <= d90_m, got ", s.d10_m(), ", ",
                             s.d50_m(), ", ", s.d90_m()));
  }
}

void CheckVessel(FieldErrors& e, const v1::Vessel& v, const Names& mats) {
  const std::string path = "blending.vessel";
  switch (v.geometry_case()) {
    case v1::Vessel::kPreset:
      if (!IsKnownVesselPreset(v.preset())) {
        e.Add(JoinPath(path, "preset"), absl::StrCat("must be one of ", KnownVesselPresetsList(),
                                                     ", got \"", v.preset(), "\""));
      }
      break;
    case v1::Vessel::kVBlender:
      e.RequireInRange(JoinPath(path, "v_blender.arm_diameter_m"), v.v_blender().arm_diameter_m(),
                       0.01, 5.0);
      e.RequireInRange(JoinPath(path, "v_blender.arm_length_m"), v.v_blender().arm_length_m(), 0.01,
                       10.0);
      e.RequireInRange(JoinPath(path, "v_blender.included_angle_deg"),
                       v.v_blender().included_angle_deg(), 20.0, 150.0);
      break;
    case v1::Vessel::kDoubleCone:
      e.RequireInRange(JoinPath(path, "double_cone.cylinder_diameter_m"),
                       v.double_cone().cylinder_diameter_m(), 0.01, 5.0);
      e.RequireInRange(JoinPath(path, "double_cone.cylinder_length_m"),
                       v.double_cone().cylinder_length_m(), 0.0, 10.0);
      e.RequireInRange(JoinPath(path, "double_cone.cone_angle_deg"),
                       v.double_cone().cone_angle_deg(), 10.0, 80.0);
      break;
    case v1::Vessel::kBinBlender: {
      const auto& b = v.bin_blender();
      e.RequireInRange(JoinPath(path, "bin_blender.width_m"), b.width_m(), 0.01, 5.0);
      e.RequireInRange(JoinPath(path, "bin_blender.body_height_m"), b.body_height_m(), 0.01, 10.0);
      e.RequireInRange(JoinPath(path, "bin_blender.hopper_height_m"), b.hopper_height_m(), 0.0,
                       10.0);
      e.RequireInRange(JoinPath(path, "bin_blender.outlet_width_m"), b.outlet_width_m(), 0.0,
                       b.width_m());
      break;
    }
    case v1::Vessel::kDrum:
      e.RequireInRange(JoinPath(path, "drum.diameter_m"), v.drum().diameter_m(), 0.01, 10.0);
      e.RequireInRange(JoinPath(path, "drum.length_m"), v.drum().length_m(), 0.001, 10.0);
      break;
    case v1::Vessel::kStl:
      CheckMeshFile(e, JoinPath(path, "stl"), v.stl().stl_path(), v.stl().stl_sha256_hex());
      e.RequireAtLeast(JoinPath(path, "stl.scale"), v.stl().scale(), 0.0);
      CheckDirection(e, JoinPath(path, "stl.axis_direction"), v.stl().axis_direction());
      break;
    case v1::Vessel::GEOMETRY_NOT_SET:
      e.Add(path,
            "must set one geometry: preset, v_blender, double_cone, bin_blender, drum or stl");
  }
  e.RequireInRange(JoinPath(path, "nominal_volume_m3"), v.nominal_volume_m3(), 0.0, 10.0);
  CheckMaterialRef(e, JoinPath(path, "wall_material"), v.wall_material(), mats);
  e.RequireInRange(JoinPath(path, "speed_rpm"), v.speed_rpm(), 0.1, kMaxSpeedRpm);
  e.RequireAtLeast(JoinPath(path, "ramp_s"), v.ramp_s(), 0.0);
}

// The formulation at `f`; `needs_api`: api_material must name one of the components.
void CheckFormulation(FieldErrors& e, const std::string& f, const v1::Formulation& form,
                      const Names& mats, bool needs_api) {
  if (form.components().empty()) e.Add(JoinPath(f, "components"), "must list at least one");
  double sum = 0;
  Names used;
  for (int i = 0; i < form.components_size(); ++i) {
    const auto& c = form.components(i);
    const std::string path = IndexPath(JoinPath(f, "components"), i);
    CheckMaterialRef(e, JoinPath(path, "material"), c.material(), mats);
    if (!c.material().empty() && !used.insert(c.material()).second) {
      e.Add(JoinPath(path, "material"), absl::StrCat("\"", c.material(), "\" is listed twice"));
    }
    e.RequireInRange(JoinPath(path, "mass_fraction_pct"), c.mass_fraction_pct(), 1e-6, 100.0);
    sum += c.mass_fraction_pct();
    CheckSize(e, JoinPath(path, "size"), c.size());
    if (c.scale_factor() != 0) {
      e.RequireInRange(JoinPath(path, "scale_factor"), c.scale_factor(), 1.0, 1e4);
    }
  }
  if (!form.components().empty() && std::abs(sum - 100.0) > 0.01) {
    e.Add(JoinPath(f, "components"),
          absl::StrCat("mass_fraction_pct must sum to 100 (+-0.01), got ", sum));
  }
  if (form.api_material().empty()) {
    if (needs_api) e.Add(JoinPath(f, "api_material"), "must name the drug component");
  } else if (!used.count(form.api_material())) {
    e.Add(JoinPath(f, "api_material"),
          absl::StrCat("must be one of the components, got \"", form.api_material(), "\""));
  }
  e.RequireInRange(JoinPath(f, "particle_budget"), static_cast<double>(form.particle_budget()), 0,
                   kMaxParticles);
  e.RequireInRange(JoinPath(f, "max_particle_diameter_m"), form.max_particle_diameter_m(), 0.0,
                   1.0);
  if (form.min_scale_factor() != 0) {
    e.RequireInRange(JoinPath(f, "min_scale_factor"), form.min_scale_factor(), 1.0, 1e4);
  }
}

void CheckBlending(FieldErrors& e, const v1::BlendingSpec& b, const Names& mats) {
  CheckFormulation(e, "blending.formulation", b.formulation(), mats, /*needs_api=*/true);

  CheckVessel(e, b.vessel(), mats);

  e.RequireInRange("blending.filling.fill_level_pct", b.filling().fill_level_pct(), 1.0, 90.0);
  e.RequireInRange("blending.filling.settle_max_s", b.filling().settle_max_s(), 0.0, 60.0);
  e.RequireAtLeast("blending.filling.settle_velocity_m_s", b.filling().settle_velocity_m_s(), 0.0);

  for (int i = 0; i < b.sampling().bins_size(); ++i) {
    const auto& bin = b.sampling().bins(i);
    const std::string path = IndexPath("blending.sampling.bins", i);
    CheckFinite(e, JoinPath(path, "center_m"), bin.center_m());
    CheckFinite(e, JoinPath(path, "axis_direction"), bin.axis_direction());
    e.RequireGreater(JoinPath(path, "radius_m"), bin.radius_m(), 0.0);
    e.RequireGreater(JoinPath(path, "height_m"), bin.height_m(), 0.0);
  }
  if (b.sampling().bins_size() == 1) {
    e.Add("blending.sampling.bins", "must list at least 2 bins for an RSD, got 1");
  }
  e.RequireInRange("blending.sampling.min_particles_per_bin", b.sampling().min_particles_per_bin(),
                   0, 1e6);
  e.RequireInRange("blending.sampling.grid_cells_per_axis", b.sampling().grid_cells_per_axis(), 0,
                   100);

  const auto& t = b.targets();
  e.RequireInRange("blending.targets.content_min_pct", t.content_min_pct(), 0.0, 200.0);
  e.RequireInRange("blending.targets.content_max_pct", t.content_max_pct(), 0.0, 200.0);
  if (t.content_max_pct() != 0 && t.content_min_pct() >= t.content_max_pct()) {
    e.Add("blending.targets", absl::StrCat("content_min_pct must be < content_max_pct, got ",
                                           t.content_min_pct(), " >= ", t.content_max_pct()));
  }
  e.RequireInRange("blending.targets.cu_max_pct", t.cu_max_pct(), 0.0, 100.0);
  e.RequireInRange("blending.duration_s", b.duration_s(), 1e-6, kMaxSimulatedTimeS);
}

// A zero stands for the default (spec/bulk_tests.h); anything else must be in range.
void RequireZeroOrInRange(FieldErrors& e, const std::string& path, double value, double lo,
                          double hi) {
  if (value != 0) e.RequireInRange(path, value, lo, hi);
}

void CheckDrumTest(FieldErrors& e, const v1::DrumTestSpec& d, const Names& mats) {
  const std::string p = "drum_test";
  CheckFormulation(e, JoinPath(p, "powder"), d.powder(), mats, /*needs_api=*/false);
  RequireZeroOrInRange(e, JoinPath(p, "diameter_m"), d.diameter_m(), 0.01, 10.0);
  e.RequireInRange(JoinPath(p, "length_m"), d.length_m(), 0.001, 10.0);
  CheckMaterialRef(e, JoinPath(p, "wall_material"), d.wall_material(), mats);
  RequireZeroOrInRange(e, JoinPath(p, "fill_level_pct"), d.fill_level_pct(), 1.0, 90.0);
  RequireZeroOrInRange(e, JoinPath(p, "speed_rpm"), d.speed_rpm(), 0.1, kMaxSpeedRpm);
  e.RequireInRange(JoinPath(p, "spin_up_revolutions"), d.spin_up_revolutions(), 0.0, 100.0);
  e.RequireInRange(JoinPath(p, "revolutions"), d.revolutions(), 0.0, 1000.0);
  e.RequireInRange(JoinPath(p, "samples_per_revolution"), d.samples_per_revolution(), 0, 360);
  e.RequireInRange(JoinPath(p, "settle_max_s"), d.settle_max_s(), 0.0, 60.0);
  RequireZeroOrInRange(e, JoinPath(p, "fit_fraction"), d.fit_fraction(), 0.1, 0.95);
}

void CheckHeapTest(FieldErrors& e, const v1::HeapTestSpec& h, const Names& mats) {
  const std::string p = "heap_test";
  CheckFormulation(e, JoinPath(p, "powder"), h.powder(), mats, /*needs_api=*/false);
  RequireZeroOrInRange(e, JoinPath(p, "orifice_diameter_m"), h.orifice_diameter_m(), 0.001, 1.0);
  RequireZeroOrInRange(e, JoinPath(p, "funnel_top_diameter_m"), h.funnel_top_diameter_m(), 0.001,
                       2.0);
  if (h.funnel_top_diameter_m() != 0 && h.orifice_diameter_m() != 0 &&
      h.funnel_top_diameter_m() <= h.orifice_diameter_m()) {
    e.Add(JoinPath(p, "funnel_top_diameter_m"),
          absl::StrCat("must be > orifice_diameter_m = ", h.orifice_diameter_m(), ", got ",
                       h.funnel_top_diameter_m()));
  }
  RequireZeroOrInRange(e, JoinPath(p, "funnel_height_m"), h.funnel_height_m(), 0.001, 2.0);
  RequireZeroOrInRange(e, JoinPath(p, "drop_height_m"), h.drop_height_m(), 0.001, 2.0);
  RequireZeroOrInRange(e, JoinPath(p, "plate_diameter_m"), h.plate_diameter_m(), 0.005, 5.0);
  RequireZeroOrInRange(e, JoinPath(p, "bulk_volume_m3"), h.bulk_volume_m3(), 1e-9, 1.0);
  CheckMaterialRef(e, JoinPath(p, "wall_material"), h.wall_material(), mats);
  e.RequireInRange(JoinPath(p, "sectors"), h.sectors(), 0, 72);
  e.RequireInRange(JoinPath(p, "duration_max_s"), h.duration_max_s(), 0.0, 120.0);
  e.RequireAtLeast(JoinPath(p, "rest_velocity_m_s"), h.rest_velocity_m_s(), 0.0);
  RequireZeroOrInRange(e, JoinPath(p, "cylinder_diameter_m"), h.cylinder_diameter_m(), 0.005, 5.0);
  const double plate = h.plate_diameter_m() != 0 ? h.plate_diameter_m() : kHeapTestPlateM;
  if (h.cylinder_diameter_m() != 0 && h.cylinder_diameter_m() >= plate) {
    e.Add(JoinPath(p, "cylinder_diameter_m"),
          absl::StrCat("must be < plate_diameter_m = ", plate, ", got ", h.cylinder_diameter_m()));
  }
  RequireZeroOrInRange(e, JoinPath(p, "lift_speed_m_s"), h.lift_speed_m_s(), 1e-4, 1.0);
}

// The FT4 and tapped-density cylinders stand on a base at z = 0 with their axis along z.
void CheckGravityDown(FieldErrors& e, const v1::JobSpec& spec, const std::string& kind) {
  if (!spec.engine().has_gravity_m_s2()) return;
  const v1::Vec3& g = spec.engine().gravity_m_s2();
  if (!(g.x() == 0 && g.y() == 0 && g.z() < 0)) {
    e.Add("engine.gravity_m_s2",
          absl::StrCat("must point along -z for ", kind, " (the cylinder's axis), got (", g.x(),
                       ", ", g.y(), ", ", g.z(), ")"));
  }
}

void CheckFt4Test(FieldErrors& e, const v1::JobSpec& spec, const Names& mats) {
  const std::string p = "ft4_test";
  const v1::Ft4TestSpec& f = spec.ft4_test();
  CheckFormulation(e, JoinPath(p, "powder"), f.powder(), mats, /*needs_api=*/false);
  RequireZeroOrInRange(e, JoinPath(p, "vessel_diameter_m"), f.vessel_diameter_m(), 0.005, 1.0);
  RequireZeroOrInRange(e, JoinPath(p, "bed_height_m"), f.bed_height_m(), 0.005, 1.0);
  RequireZeroOrInRange(e, JoinPath(p, "blade_diameter_m"), f.blade_diameter_m(), 0.004, 1.0);
  RequireZeroOrInRange(e, JoinPath(p, "helix_angle_deg"), f.helix_angle_deg(), -45.0, -1.0);
  RequireZeroOrInRange(e, JoinPath(p, "tip_speed_m_s"), f.tip_speed_m_s(), 0.001, 1.0);
  RequireZeroOrInRange(e, JoinPath(p, "conditioning_tip_speed_m_s"), f.conditioning_tip_speed_m_s(),
                       0.001, 1.0);
  CheckMaterialRef(e, JoinPath(p, "wall_material"), f.wall_material(), mats);
  e.RequireInRange(JoinPath(p, "test_cycles"), f.test_cycles(), 0, 20);
  if (f.flow_rate_tip_speeds_m_s_size() > 8) {
    e.Add(JoinPath(p, "flow_rate_tip_speeds_m_s"),
          absl::StrCat("must list at most 8 speeds, got ", f.flow_rate_tip_speeds_m_s_size()));
  }
  bool has_fast = false, has_slow = false;
  for (int i = 0; i < f.flow_rate_tip_speeds_m_s_size(); ++i) {
    const double v = f.flow_rate_tip_speeds_m_s(i);
    e.RequireInRange(IndexPath(JoinPath(p, "flow_rate_tip_speeds_m_s"), i), v, 0.001, 1.0);
    has_fast |= std::abs(v - 0.1) <= 1e-9;
    has_slow |= std::abs(v - 0.01) <= 1e-9;
  }
  if (f.flow_rate_tip_speeds_m_s_size() > 0 && !(has_fast && has_slow)) {
    e.Add(JoinPath(p, "flow_rate_tip_speeds_m_s"),
          "must include 0.1 and 0.01 (the flow rate index is E(0.01 m/s) / E(0.1 m/s))");
  }
  e.RequireInRange(JoinPath(p, "settle_max_s"), f.settle_max_s(), 0.0, 60.0);
  RequireZeroOrInRange(e, JoinPath(p, "depth_interval_m"), f.depth_interval_m(), 1e-5, 0.01);
  e.RequireAtLeast(JoinPath(p, "end_height_m"), f.end_height_m(), 0.0);
  // Cross-field, on the values the run uses (defaults applied).
  const v1::Ft4TestSpec r = ResolvedFt4Test(spec);
  if (f.blade_diameter_m() != 0 || f.vessel_diameter_m() != 0) {
    if (!(r.blade_diameter_m() < r.vessel_diameter_m())) {
      e.Add(JoinPath(p, "blade_diameter_m"),
            absl::StrCat("must be < vessel_diameter_m = ", r.vessel_diameter_m(), ", got ",
                         r.blade_diameter_m()));
    }
  }
  if (!(r.end_height_m() + 2 * r.depth_interval_m() <= r.bed_height_m())) {
    e.Add(JoinPath(p, "end_height_m"),
          absl::StrCat("must be at most bed_height_m - 2 depth_interval_m = ",
                       r.bed_height_m() - 2 * r.depth_interval_m(), ", got ", r.end_height_m()));
  }
  CheckGravityDown(e, spec, p);
}

void CheckTappedDensityTest(FieldErrors& e, const v1::JobSpec& spec, const Names& mats) {
  const std::string p = "tapped_density_test";
  const v1::TappedDensityTestSpec& t = spec.tapped_density_test();
  CheckFormulation(e, JoinPath(p, "powder"), t.powder(), mats, /*needs_api=*/false);
  RequireZeroOrInRange(e, JoinPath(p, "cylinder_diameter_m"), t.cylinder_diameter_m(), 0.005, 1.0);
  RequireZeroOrInRange(e, JoinPath(p, "fill_height_m"), t.fill_height_m(), 0.005, 2.0);
  CheckMaterialRef(e, JoinPath(p, "wall_material"), t.wall_material(), mats);
  RequireZeroOrInRange(e, JoinPath(p, "tap_amplitude_m"), t.tap_amplitude_m(), 1e-4, 0.02);
  RequireZeroOrInRange(e, JoinPath(p, "taps_per_minute"), t.taps_per_minute(), 10.0, 1200.0);
  e.RequireInRange(JoinPath(p, "max_taps"), t.max_taps(), 0, 5000);
  e.RequireInRange(JoinPath(p, "settle_window_taps"), t.settle_window_taps(), 0, 100);
  RequireZeroOrInRange(e, JoinPath(p, "settle_tolerance"), t.settle_tolerance(), 1e-6, 0.1);
  e.RequireInRange(JoinPath(p, "settle_max_s"), t.settle_max_s(), 0.0, 60.0);
  // The drop (free fall of the amplitude) must fit in the second half of a tap's period.
  const v1::TappedDensityTestSpec r = ResolvedTappedDensityTest(spec);
  const double g = spec.engine().has_gravity_m_s2() ? -spec.engine().gravity_m_s2().z() : 9.81;
  if (g > 0 && r.taps_per_minute() > 0) {
    const double fall_s = std::sqrt(2 * r.tap_amplitude_m() / g);
    const double max_rate = 60.0 / (2.5 * fall_s);
    if (r.taps_per_minute() > max_rate) {
      e.Add(JoinPath(p, "taps_per_minute"),
            absl::StrCat("must be <= ", max_rate, " for tap_amplitude_m = ", r.tap_amplitude_m(),
                         " m (its free fall, ", fall_s, " s, takes at most 40 % of a tap), got ",
                         r.taps_per_minute()));
    }
  }
  if (t.settle_window_taps() != 0 && t.max_taps() != 0 && t.settle_window_taps() > t.max_taps()) {
    e.Add(JoinPath(p, "settle_window_taps"),
          absl::StrCat("must be <= max_taps = ", t.max_taps(), ", got ", t.settle_window_taps()));
  }
  CheckGravityDown(e, spec, p);
}

}  // namespace

// A sweep is valid when it expands and every child is a valid job; errors name the child and
// its values, then the child's own field path.
absl::Status ValidateSweep(const v1::JobSpec& spec) {
  absl::StatusOr<std::vector<SweepChild>> children = ExpandSweep(spec.sweep());
  if (!children.ok()) return children.status();
  std::vector<std::string> problems;
  for (size_t i = 0; i < children->size() && problems.size() < 20; ++i) {
    const SweepChild& child = (*children)[i];
    if (absl::Status s = ValidateJobSpec(child.spec); !s.ok()) {
      problems.push_back(absl::StrCat("sweep child ", i, " (", absl::StrJoin(child.values, ", "),
                                      "): ", s.message()));
    }
  }
  if (problems.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrJoin(problems, "; "));
}

absl::Status ValidateJobSpec(const v1::JobSpec& spec) {
  if (spec.has_calibration()) {
    FieldErrors e;
    CheckEnumValues(spec, "", e);
    if (spec.name().size() > 200) e.Add("name", "must be at most 200 characters");
    if (!e.ok()) return e.ToStatus();
    return ValidateCalibration(spec);
  }
  if (spec.has_sweep() || spec.has_scale_up() || spec.has_virtual_doe()) {
    FieldErrors e;
    CheckEnumValues(spec, "", e);
    if (spec.name().size() > 200) e.Add("name", "must be at most 200 characters");
    if (!e.ok()) return e.ToStatus();
    if (spec.has_scale_up()) return ValidateScaleUp(spec);
    if (spec.has_virtual_doe()) return ValidateVirtualDoe(spec);
    return ValidateSweep(spec);
  }
  FieldErrors e;
  CheckEnumValues(spec, "", e);
  if (spec.name().size() > 200) e.Add("name", "must be at most 200 characters");
  const Names mats = CheckMaterials(e, spec);

  const auto& eng = spec.engine();
  e.RequireInRange("engine.time_step_s", eng.time_step_s(), 0.0, 1e-2);
  e.RequireInRange("engine.rayleigh_fraction", eng.rayleigh_fraction(), 0.0, 1.0);
  if (eng.has_gravity_m_s2()) CheckFinite(e, "engine.gravity_m_s2", eng.gravity_m_s2());
  e.RequireInRange("engine.threads", eng.threads(), 0, 1024);
  e.RequireInRange("engine.chunks", eng.chunks(), 0, dem::SimulationOptions::kMaxChunks);
  e.RequireInRange("engine.skin_m", eng.skin_m(), 0.0, 1.0);
  if (!eng.backend().empty()) {
    const std::vector<std::string> backends = dem::EngineBackendNames();
    if (std::find(backends.begin(), backends.end(), eng.backend()) == backends.end()) {
      e.Add("engine.backend", absl::StrCat("must be one of ", absl::StrJoin(backends, ", "),
                                           " (or empty: cpu), got \"", eng.backend(), "\""));
    }
  }

  const auto& out = spec.output();
  e.RequireInRange("output.save_interval_s", out.save_interval_s(), 0.0, kMaxSimulatedTimeS);
  e.RequireInRange("output.snapshot_interval_s", out.snapshot_interval_s(), 0.0,
                   kMaxSimulatedTimeS);
  e.RequireInRange("output.checkpoint_interval_s", out.checkpoint_interval_s(), 0.0, 86400.0);

  switch (spec.kind_case()) {
    case v1::JobSpec::kSimulation:
      CheckSimulation(e, spec.simulation(), mats);
      break;
    case v1::JobSpec::kBlending:
      CheckBlending(e, spec.blending(), mats);
      break;
    case v1::JobSpec::kSweep:
      break;  // above
    case v1::JobSpec::kDrumTest:
      CheckDrumTest(e, spec.drum_test(), mats);
      break;
    case v1::JobSpec::kHeapTest:
      CheckHeapTest(e, spec.heap_test(), mats);
      break;
    case v1::JobSpec::kFt4Test:
      CheckFt4Test(e, spec, mats);
      break;
    case v1::JobSpec::kTappedDensityTest:
      CheckTappedDensityTest(e, spec, mats);
      break;
    case v1::JobSpec::kCalibration:
    case v1::JobSpec::kScaleUp:
    case v1::JobSpec::kVirtualDoe:
      break;  // above
    case v1::JobSpec::KIND_NOT_SET:
      e.Add("kind",
            "must set one job kind: simulation, blending, drum_test, heap_test, ft4_test, "
            "tapped_density_test, sweep, calibration, scale_up or virtual_doe");
  }
  return e.ToStatus();
}

}  // namespace blendsim::spec
