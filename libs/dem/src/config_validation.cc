#include "config_validation.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <variant>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "backend.h"

namespace blendsim::dem::internal {

void ValidateMotion(const WallMotion& m, const std::string& path, FieldErrors& errors) {
  if (m.speed_rpm != 0.0 && !(Norm2(m.axis_direction) > 0.0)) {
    errors.Add(JoinPath(path, "axis_direction"), "must be non-zero when speed_rpm != 0");
  }
  if (!std::isfinite(m.speed_rpm)) errors.Add(JoinPath(path, "speed_rpm"), "must be finite");
  if (!Finite(m.velocity_m_s) || !Finite(m.axis_point_m)) {
    errors.Add(path, "velocity_m_s and axis_point_m must be finite");
  }
  errors.RequireAtLeast(JoinPath(path, "start_time_s"), m.start_time_s, 0.0);
  errors.RequireAtLeast(JoinPath(path, "ramp_s"), m.ramp_s, 0.0);
}

absl::Status ValidateOptionsAndWalls(const SimulationConfig& config, int nmat) {
  const SimulationOptions& o = config.options;
  FieldErrors errors;
  if (!Finite(o.gravity_m_s2)) errors.Add("options.gravity_m_s2", "must be finite");
  if (o.time_step_s) errors.RequireGreater("options.time_step_s", *o.time_step_s, 0.0);
  if (!(o.rayleigh_fraction > 0.0 && o.rayleigh_fraction <= 1.0)) {
    errors.Add("options.rayleigh_fraction",
               absl::StrCat("must be in (0, 1], got ", o.rayleigh_fraction));
  }
  if (o.min_radius_hint_m) {
    errors.RequireGreater("options.min_radius_hint_m", *o.min_radius_hint_m, 0.0);
  }
  if (o.skin_m) errors.RequireGreater("options.skin_m", *o.skin_m, 0.0);
  errors.RequireAtLeast("options.wall_skin_steps", o.wall_skin_steps, 0.0);
  errors.RequireGreater("options.characteristic_velocity_m_s", o.characteristic_velocity_m_s, 0.0);
  if (o.domain_min_m.has_value() != o.domain_max_m.has_value()) {
    errors.Add("options.domain_min_m", "and options.domain_max_m must be given together");
  } else if (o.domain_min_m) {
    const Vec3 &lo = *o.domain_min_m, &hi = *o.domain_max_m;
    if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z)) {
      errors.Add("options.domain_max_m", "must exceed options.domain_min_m in x, y and z");
    }
  }
  errors.RequireAtLeast("options.num_threads", o.num_threads, 0);
  errors.RequireInRange("options.num_chunks", o.num_chunks, 0, SimulationOptions::kMaxChunks);
  if (o.coulomb_cap != SimulationOptions::CoulombCap::kTotalNormalForce &&
      o.coulomb_cap != SimulationOptions::CoulombCap::kElasticNormalForce) {
    errors.Add("options.coulomb_cap",
               absl::StrCat("must be kTotalNormalForce or kElasticNormalForce, got ",
                            static_cast<int>(o.coulomb_cap)));
  }
  for (std::size_t w = 0; w < config.walls.size(); ++w) {
    const WallSpec& spec = config.walls[w];
    const std::string path = IndexPath("walls", static_cast<int>(w));
    if (spec.material < 0 || spec.material >= nmat) {
      errors.Add(JoinPath(path, "material"),
                 absl::StrCat("must be in [0, ", nmat - 1, "], got ", spec.material));
    }
    ValidateMotion(spec.motion, JoinPath(path, "motion"), errors);
    if (const auto* p = std::get_if<PlaneWall>(&spec.geometry)) {
      if (!(Norm2(p->normal) > 0.0)) errors.Add(JoinPath(path, "plane.normal"), "must be non-zero");
    } else if (const auto* c = std::get_if<CylinderWall>(&spec.geometry)) {
      const std::string cp = JoinPath(path, "cylinder");
      if (!(Norm2(c->axis_direction) > 0.0)) {
        errors.Add(JoinPath(cp, "axis_direction"), "must be non-zero");
      }
      errors.RequireGreater(JoinPath(cp, "radius_m"), c->radius_m, 0.0);
      if (c->axial_min_m.has_value() != c->axial_max_m.has_value()) {
        errors.Add(JoinPath(cp, "axial_min_m"), "and axial_max_m must be given together");
      } else if (c->axial_min_m && !(*c->axial_min_m < *c->axial_max_m)) {
        errors.Add(
            JoinPath(cp, "axial_max_m"),
            absl::StrCat("must be > axial_min_m (", *c->axial_min_m, "), got ", *c->axial_max_m));
      }
    } else {
      const auto& m = std::get<MeshWall>(spec.geometry);
      if (m.mesh.triangles.empty()) errors.Add(JoinPath(path, "mesh"), "has no triangles");
    }
  }
  const std::vector<std::string> backends = BackendNames();
  if (std::find(backends.begin(), backends.end(), o.backend) == backends.end()) {
    errors.Add("options.backend", absl::StrCat("must be one of ", absl::StrJoin(backends, ", "),
                                               "; got \"", o.backend, "\""));
  }
  return errors.ToStatus();
}

absl::Status ValidateParticles(std::span<const ParticleInit> particles, const std::string& path,
                               int64_t index_base, int nmat) {
  FieldErrors errors;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const ParticleInit& p = particles[i];
    const std::string pp = IndexPath(path, static_cast<int>(index_base + i));
    if (!(p.radius_m > 0.0) || !std::isfinite(p.radius_m)) {
      errors.RequireGreater(JoinPath(pp, "radius_m"), p.radius_m, 0.0);
    }
    if (p.material < 0 || p.material >= nmat) {
      errors.Add(JoinPath(pp, "material"),
                 absl::StrCat("must be in [0, ", nmat - 1, "], got ", p.material));
    }
    if (!Finite(p.position_m) || !Finite(p.velocity_m_s) || !Finite(p.angular_velocity_rad_s)) {
      errors.Add(pp, "position, velocity and angular velocity must be finite");
    }
    if (errors.errors().size() >= 20) break;
  }
  return errors.ToStatus();
}

}  // namespace blendsim::dem::internal
