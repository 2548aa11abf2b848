#include "blendsim/dem/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/container/inlined_vector.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/common/field_errors.h"
#include "blendsim/common/status_macros.h"
#include "buffers.h"
#include "chunk_plan.h"
#include "contact/hertz_mindlin_batch.h"
#include "contact/hertz_mindlin_law.h"
#include "contact/registry.h"
#include "rebuild.h"
#include "simulation_impl.h"
#include "store_access.h"

namespace blendsim::dem {

using internal::AnalyticClosest;
using internal::AssignReusing;
using internal::ContactCoefficients;
using internal::ContactForces;
using internal::ContactGeometry;
using internal::ContactState;
using internal::Feature;
using internal::Mat3;
using internal::PoseRotation;
using internal::ResizeForOverwrite;
using internal::WallCandidate;
using internal::WallHit;
using internal::WallKind;
using internal::WallRuntime;

double RayleighTime(double radius_m, double density_kg_m3, double shear_modulus_pa,
                    double poisson_ratio) {
  return M_PI * radius_m * std::sqrt(density_kg_m3 / shear_modulus_pa) /
         (0.1631 * poisson_ratio + 0.8766);
}

double HertzContactDuration(double effective_radius_m, double effective_mass_kg,
                            double effective_youngs_modulus_pa, double impact_speed_m_s) {
  const double delta_max =
      std::pow(15.0 * effective_mass_kg * impact_speed_m_s * impact_speed_m_s /
                   (16.0 * effective_youngs_modulus_pa * std::sqrt(effective_radius_m)),
               0.4);
  // 2 * int_0^1 dx / sqrt(1 - x^(5/2)) = 2 sqrt(pi) Gamma(7/5) / Gamma(9/10) = 2.94320...
  const double factor = 2.0 * std::sqrt(M_PI) * std::tgamma(1.4) / std::tgamma(0.9);
  return factor * delta_max / impact_speed_m_s;
}

namespace {

bool Finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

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

internal::MotionState MakeMotion(const WallMotion& m, double now, const Mat3& base_rotation,
                                 const Vec3& base_translation) {
  internal::MotionState s;
  s.motion = m;
  if (Norm2(m.axis_direction) > 0.0) s.motion.axis_direction = Normalized(m.axis_direction);
  s.omega = m.speed_rpm * 2.0 * M_PI / 60.0;
  s.set_time = now;
  s.base_rotation = base_rotation;
  s.base_translation = base_translation;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Setup

absl::Status Simulation::Impl::ValidateParticles(std::span<const ParticleInit> particles,
                                                 const std::string& path,
                                                 int64_t index_base) const {
  FieldErrors errors;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const ParticleInit& p = particles[i];
    const std::string pp = IndexPath(path, static_cast<int>(index_base + i));
    if (!(p.radius_m > 0.0) || !std::isfinite(p.radius_m)) {
      errors.RequireGreater(JoinPath(pp, "radius_m"), p.radius_m, 0.0);
    }
    if (p.material < 0 || p.material >= config.nmat) {
      errors.Add(JoinPath(pp, "material"),
                 absl::StrCat("must be in [0, ", config.nmat - 1, "], got ", p.material));
    }
    if (!Finite(p.position_m) || !Finite(p.velocity_m_s) || !Finite(p.angular_velocity_rad_s)) {
      errors.Add(pp, "position, velocity and angular velocity must be finite");
    }
    if (errors.errors().size() >= 20) break;
  }
  return errors.ToStatus();
}

absl::Status Simulation::Impl::CheckPairsResolved(std::span<const ParticleInit> particles) const {
  std::vector<char> batch(config.nmat, 0), partners(config.nmat, 0);
  for (const auto& p : particles) batch[p.material] = partners[p.material] = 1;
  for (const int32_t m : state.store.material()) partners[m] = 1;
  for (const auto& w : walls) partners[w.spec.material] = 1;
  for (int a = 0; a < config.nmat; ++a) {
    if (!batch[a]) continue;
    for (int b = 0; b < config.nmat; ++b) {
      const ResolvedInteraction& r = config.materials.interaction(a, b);
      if (partners[b] && !r.unresolved.empty()) return absl::InvalidArgumentError(r.unresolved);
    }
  }
  return absl::OkStatus();
}

void Simulation::Impl::AppendParticles(std::span<const ParticleInit> particles) {
  const std::size_t n0 = state.store.size(), n = n0 + particles.size();
  ParticleStoreAccess::ForEachArray(state.store, [&](auto& v) { v.resize(n, {}); });
  auto a = ParticleStoreAccess::Get(state.store);
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const ParticleInit& p = particles[k];
    const std::size_t i = n0 + k;
    a.x[i] = p.position_m.x;
    a.y[i] = p.position_m.y;
    a.z[i] = p.position_m.z;
    a.vx[i] = p.velocity_m_s.x;
    a.vy[i] = p.velocity_m_s.y;
    a.vz[i] = p.velocity_m_s.z;
    a.wx[i] = p.angular_velocity_rad_s.x;
    a.wy[i] = p.angular_velocity_rad_s.y;
    a.wz[i] = p.angular_velocity_rad_s.z;
    a.radius[i] = p.radius_m;
    const double rho = config.materials.material(p.material).density_kg_m3;
    const double mass = rho * 4.0 / 3.0 * M_PI * p.radius_m * p.radius_m * p.radius_m;
    a.inv_mass[i] = p.fixed ? 0.0 : 1.0 / mass;
    a.inv_inertia[i] = p.fixed ? 0.0 : 1.0 / (0.4 * mass * p.radius_m * p.radius_m);
    a.material[i] = p.material;
    a.id[i] = state.next_id++;
  }
}

void Simulation::Impl::UpdateRange() {
  double rmax = config.assumed_min_radius;
  for (double r : state.store.radius()) rmax = std::max(rmax, r);
  lists.range = 0.0;
  for (const auto& c : config.coeffs) {
    internal::DispatchContactLaw(c.model, [&](auto law) {
      lists.range = std::max(lists.range, decltype(law)::InteractionRange(c, rmax));
    });
  }
}

void Simulation::Impl::CheckContactResolution() {
  // The duration of an impact of the pair (a, b) at speed v, as its law gives it.
  auto contact_duration = [&](int a, int b, double effective_radius, double effective_mass,
                              double v) {
    const ContactCoefficients& c = config.coeffs[a * config.nmat + b];
    return internal::DispatchContactLaw(c.model, [&](auto law) {
      return decltype(law)::ContactDuration(c, effective_radius, effective_mass, v);
    });
  };
  double v = config.options.characteristic_velocity_m_s;
  for (const auto& w : walls) {
    const double reach = Norm(w.mesh.hi - w.mesh.lo);
    v = std::max(v, Norm(w.motion.motion.velocity_m_s) + std::abs(w.motion.omega) * reach);
  }
  std::vector<double> rmin(config.nmat, std::numeric_limits<double>::infinity());
  auto r = state.store.radius();
  auto m = state.store.material();
  for (std::size_t i = 0; i < r.size(); ++i) rmin[m[i]] = std::min(rmin[m[i]], r[i]);
  if (r.empty()) std::fill(rmin.begin(), rmin.end(), config.assumed_min_radius);
  for (int a = 0; a < config.nmat; ++a) {
    if (!std::isfinite(rmin[a])) continue;
    const double mass_a =
        config.materials.material(a).density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(rmin[a], 3);
    for (int b = a; b < config.nmat; ++b) {
      if (!std::isfinite(rmin[b])) continue;
      const double mass_b =
          config.materials.material(b).density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(rmin[b], 3);
      const double rs = rmin[a] * rmin[b] / (rmin[a] + rmin[b]);
      const double ms = mass_a * mass_b / (mass_a + mass_b);
      const double tc = contact_duration(a, b, rs, ms, v);
      if (tc < 10.0 * config.dt) {
        counters.warnings.push_back(absl::StrFormat(
            "contact (%s, %s) of the smallest particles at %.3g m/s lasts %.3g s = %.1f time "
            "steps (< 10); reduce options.time_step_s",
            config.materials.material(a).name, config.materials.material(b).name, v, tc,
            tc / config.dt));
      }
    }
  }
  for (const auto& w : walls) {
    const int b = w.spec.material;
    for (int a = 0; a < config.nmat; ++a) {
      if (!std::isfinite(rmin[a])) continue;
      const double mass_a =
          config.materials.material(a).density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(rmin[a], 3);
      const double tc = contact_duration(a, b, rmin[a], mass_a, v);
      if (tc < 10.0 * config.dt) {
        counters.warnings.push_back(absl::StrFormat(
            "contact of %s with wall \"%s\" at %.3g m/s lasts %.3g s = %.1f time steps (< 10); "
            "reduce options.time_step_s",
            config.materials.material(a).name, w.spec.name, v, tc, tc / config.dt));
      }
    }
  }
}

absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Create(SimulationConfig config) {
  return Create(std::move(config), /*place=*/true);
}

absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Restore(SimulationConfig config,
                                                                std::istream& checkpoint) {
  BLENDSIM_ASSIGN_OR_RETURN(auto sim, Create(std::move(config), /*place=*/false));
  BLENDSIM_RETURN_IF_ERROR(sim->ReadCheckpoint(checkpoint));
  sim->impl_->CheckContactResolution();
  return sim;
}

// place = false (Restore): config.particles are validated and size the time step and the skin,
// but are not added (the contact range comes with the checkpoint).
absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Create(SimulationConfig config,
                                                               bool place) {
  // BLENDSIM_KERNEL names a kernel variant this CPU cannot run, or none at all.
  BLENDSIM_RETURN_IF_ERROR(internal::ProcessBatchKernel().status());
  auto impl = std::make_unique<Impl>();
  BLENDSIM_ASSIGN_OR_RETURN(impl->config.materials, MaterialTable::Create(config.materials));
  Impl& s = *impl;
  s.config.nmat = s.config.materials.size();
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
    if (spec.material < 0 || spec.material >= s.config.nmat) {
      errors.Add(JoinPath(path, "material"),
                 absl::StrCat("must be in [0, ", s.config.nmat - 1, "], got ", spec.material));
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
  BLENDSIM_RETURN_IF_ERROR(errors.ToStatus());
  BLENDSIM_RETURN_IF_ERROR(s.ValidateParticles(config.particles, "particles", 0));

  s.config.options = o;
  s.config.max_threads = o.num_threads > 0 ? o.num_threads : omp_get_max_threads();
  s.schedule.threads = 1;
  // Contact coefficients per material pair.
  s.config.coeffs.resize(s.config.nmat * s.config.nmat);
  for (int a = 0; a < s.config.nmat; ++a) {
    for (int b = 0; b < s.config.nmat; ++b) {
      ContactCoefficients& c =
          s.config.coeffs[a * s.config.nmat + b];  // zero-initialised by resize
      internal::SetUpContactCoefficients(s.config.materials.interaction(a, b), c);
      c.coulomb_damping =
          o.coulomb_cap == SimulationOptions::CoulombCap::kTotalNormalForce ? 1.0 : 0.0;
    }
  }
  s.config.uniform_model = s.config.coeffs[0].model;
  for (const auto& c : s.config.coeffs) {
    if (c.model != s.config.uniform_model) s.config.uniform_model = -1;
  }
  // Walls.
  for (const WallSpec& spec : config.walls) {
    WallRuntime w;
    w.spec = spec;
    if (const auto* p = std::get_if<PlaneWall>(&spec.geometry)) {
      w.kind = WallKind::kPlane;
      w.point = p->point_m;
      w.normal = Normalized(p->normal);
    } else if (const auto* c = std::get_if<CylinderWall>(&spec.geometry)) {
      w.kind = WallKind::kCylinder;
      w.point = c->axis_point_m;
      w.normal = Normalized(c->axis_direction);
      w.radius = c->radius_m;
      w.inside = c->particles_inside;
      w.finite = c->axial_min_m.has_value();
      w.axial_min = c->axial_min_m.value_or(0.0);
      w.axial_max = c->axial_max_m.value_or(0.0);
    } else {
      w.kind = WallKind::kMesh;
      w.mesh = internal::MeshGeometry::Build(std::get<MeshWall>(spec.geometry).mesh);
      if (w.mesh.triangles.empty()) {
        return absl::InvalidArgumentError(
            absl::StrCat("walls[", s.walls.size(), "].mesh has only degenerate triangles"));
      }
      std::get<MeshWall>(w.spec.geometry).mesh.triangles.clear();  // kept once, in `mesh`
      w.spec.geometry = MeshWall{};
    }
    w.torque_reference_body = spec.torque_reference_m.value_or(spec.motion.axis_point_m);
    w.motion = MakeMotion(spec.motion, 0.0, Mat3{}, Vec3{});
    s.walls.push_back(std::move(w));
  }
  BLENDSIM_RETURN_IF_ERROR(s.CheckPairsResolved(config.particles));
  // Particles, time step, skin.
  double rmin = o.min_radius_hint_m.value_or(std::numeric_limits<double>::infinity());
  for (const auto& p : config.particles) rmin = std::min(rmin, p.radius_m);
  if (!std::isfinite(rmin) && (!o.time_step_s || !o.skin_m)) {
    return absl::InvalidArgumentError(
        "options.min_radius_hint_m must be set when the run starts without particles (it "
        "sets the automatic time step and the neighbour skin)");
  }
  s.config.assumed_min_radius = rmin;
  if (o.time_step_s) {
    s.config.dt = *o.time_step_s;
  } else {
    std::vector<double> rm(s.config.nmat,
                           o.min_radius_hint_m.value_or(std::numeric_limits<double>::infinity()));
    for (const auto& p : config.particles) rm[p.material] = std::min(rm[p.material], p.radius_m);
    s.config.dt = AutomaticTimeStep(s.config.materials, rm, o.rayleigh_fraction);
  }
  s.config.skin = o.skin_m.value_or(0.5 * rmin);
  if (place) {
    s.AppendParticles(config.particles);
    s.UpdateRange();
    s.CheckContactResolution();
  }
  s.UpdateWallPoses();
  // Forces at t = 0, so that the first half kick of velocity Verlet uses them.
  s.Rebuild(nullptr);
  s.ComputeAllForces(Impl::AfterForces::kReduce);
  // Fingerprint of what a checkpoint must match.
  {
    std::string f;
    auto add = [&](const void* p, std::size_t n) { f.append(static_cast<const char*>(p), n); };
    // The coefficients up to `coulomb_damping` (as before the Coulomb cap option existed, so
    // that older checkpoints still match a run with the default cap), then the cap when it is
    // not the default.
    for (const auto& c : s.config.coeffs) add(&c, offsetof(ContactCoefficients, coulomb_damping));
    // The law slots of the laws that have parameters there (none for the Hertz laws, so that
    // their fingerprints are as before the slots existed).
    for (const auto& c : s.config.coeffs) {
      if (internal::ContactLawDescription(c.model).has_slot_parameters) add(c.law, sizeof c.law);
    }
    for (int m = 0; m < s.config.nmat; ++m) {
      const Material& mat = s.config.materials.material(m);
      f += mat.name;
      add(&mat.density_kg_m3, sizeof(double));
      add(&mat.shear_modulus_pa, sizeof(double));
      add(&mat.poisson_ratio, sizeof(double));
    }
    for (const auto& w : s.walls) {
      f += w.spec.name;
      add(&w.kind, 1);
      add(&w.point, sizeof(Vec3));
      add(&w.normal, sizeof(Vec3));
      add(&w.radius, sizeof(double));
      for (const auto& t : w.mesh.triangles) add(&t.a, 3 * sizeof(Vec3));
    }
    add(&s.config.dt, sizeof(double));
    add(&s.config.skin, sizeof(double));
    add(&o.gravity_m_s2, sizeof(Vec3));
    if (o.coulomb_cap != SimulationOptions::CoulombCap::kTotalNormalForce) f += "elastic-cap";
    s.config.fingerprint = internal::Fnv1a(f.data(), f.size());
  }
  return std::unique_ptr<Simulation>(new Simulation(std::move(impl)));
}

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;

// ---------------------------------------------------------------------------------------
// Walls

void Simulation::Impl::UpdateWallPoses() {
  const double t = time();
  for (auto& w : walls) w.pose = w.motion.PoseAt(t);
}

void Simulation::Impl::ComputeWallSkin() {
  double vtip = 0.0;
  for (const auto& w : walls) {
    const internal::MotionState& m = w.motion;
    if (m.motion.is_static()) continue;
    // Farthest relevant wall point from the (current) rotation axis.
    const Vec3 c = w.pose.ToWorld(w.region_center_body);
    const Vec3 d = c - w.pose.axis_point_m;
    const double lever =
        Norm(d - Dot(d, m.motion.axis_direction) * m.motion.axis_direction) + w.region_radius;
    vtip = std::max(vtip, Norm(m.motion.velocity_m_s) + std::abs(m.omega) * lever);
  }
  lists.wall_skin = config.skin + config.options.wall_skin_steps * config.dt * vtip;
}

bool Simulation::Impl::NeedsRebuild(double max_disp2) const {
  const double d = std::sqrt(max_disp2);
  if (2.0 * d >= config.skin) return true;
  for (const auto& w : walls) {
    if (w.motion.motion.is_static() && w.motion.set_time == 0.0) continue;
    const Mat3 r = PoseRotation(w.pose);
    const Vec3 shift = (r * w.region_center_body + w.pose.translation_m) -
                       (w.rebuild_rotation * w.region_center_body + w.rebuild_translation);
    // |R - R0| = 2 sin(phi / 2) = sqrt(3 - tr(R R0^T)) for the relative rotation angle phi.
    double tr = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) tr += r.m[i][k] * w.rebuild_rotation.m[i][k];
    const double spin = std::sqrt(std::max(0.0, 3.0 - tr));
    if (d + Norm(shift) + spin * w.region_radius >= lists.wall_skin) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------
// Neighbour lists

void Simulation::Impl::BuildWallCandidates() {
  const std::size_t n = state.store.size();
  lists.wall_offsets.assign(n + 1, 0);
  lists.wall_cand.clear();
  if (walls.empty() || n == 0) return;
  auto a = ParticleStoreAccess::Get(state.store);
  const int nt = schedule.threads;
  std::vector<std::vector<WallCandidate>>& per = scratch.rebuild.wall_cand;
  per.resize(nt);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    std::vector<WallCandidate> out = std::move(per[t]);  // local: the headers share lines
    out.clear();
    std::vector<uint32_t> tris;
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 x{a.x[i], a.y[i], a.z[i]};
      const double reach = a.radius[i] + lists.wall_skin + lists.range;
      uint32_t count = 0;
      for (uint32_t w = 0; w < walls.size(); ++w) {
        const WallRuntime& wall = walls[w];
        const Vec3 X = wall.pose.ToBody(x);
        if (wall.kind != WallKind::kMesh) {
          Vec3 cp, nrm;
          double dist;
          AnalyticClosest(wall, X, cp, nrm, dist);
          if (dist < reach) {
            out.push_back({w, 0});
            ++count;
          }
          continue;
        }
        tris.clear();
        wall.mesh.Query(X, reach, tris);
        std::sort(tris.begin(), tris.end());
        tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
        for (uint32_t tri : tris) {
          const auto cp = internal::ClosestPointOnTriangle(wall.mesh.triangles[tri], X);
          if (Norm2(X - cp.point) < reach * reach) {
            out.push_back({w, tri});
            ++count;
          }
        }
      }
      lists.wall_offsets[i + 1] = count;
    }
    per[t] = std::move(out);
  }
  for (std::size_t i = 0; i < n; ++i) lists.wall_offsets[i + 1] += lists.wall_offsets[i];
  internal::ReserveDiscarding(lists.wall_cand, lists.wall_offsets[n]);
  for (int t = 0; t < nt; ++t)
    lists.wall_cand.insert(lists.wall_cand.end(), per[t].begin(), per[t].end());
}

// Cost model, in units of one pair candidate's distance test (~7 ns): per particle 3 (its row,
// the accumulation, the half kicks), per candidate 1, per touching pair 3.5 (law and scatter),
// per wall candidate 3.5, per touching wall contact 12; a least-squares fit of the force
// loop's per-batch times on the drum and V-blender benchmarks (docs/dem.md). "Touching" is
// the history's flag: contacts live longer than a list.
double Simulation::Impl::ParticleCost(std::size_t i) const {
  constexpr double kPerParticle = 3.0, kPerCandidate = 1.0, kPerContact = 3.5,
                   kPerWallCandidate = 3.5, kPerWallContact = 12.0;
  double c = kPerParticle;
  for (uint32_t k = lists.nbr_offsets[i]; k < lists.nbr_offsets[i + 1]; ++k) {
    c += lists.nbr_state[k].active() ? kPerCandidate + kPerContact : kPerCandidate;
  }
  for (uint32_t k = lists.wall_offsets[i]; k < lists.wall_offsets[i + 1]; ++k) {
    c += lists.wall_state[k].active() ? kPerWallCandidate + kPerWallContact : kPerWallCandidate;
  }
  return c;
}

// With automatic chunks on several threads, the homes are slabs: the kept particles are cut
// across the axis along which they extend farthest, at the quantiles of their cost (the
// current lists'; one each at the first rebuild), into one slab per thread. In each slab but
// the last, the particles that may pair with the next slab come first: zone 2h is that layer
// of home h, zone 2h + 1 the rest of it. Pairs live under the smaller index, so home h + 1's
// chunks then receive ghost rows only from home h's first chunks, which its thread runs first,
// and every chunk can be kicked as soon as its own forces are done. (Cut along the Morton
// order, the homes met along a staircase: on drum_mono_10k a third of the second home waited
// for the first home's last chunks, and the first thread idled while they were kicked.)
bool Simulation::Impl::HomeZones(const std::vector<uint32_t>& keep, int nt) {
  schedule.home_begin.clear();
  const std::size_t n = keep.size();
  if (nt < 2 || !ChunksFollowThreads() || n == 0) return false;
  RebuildScratch& sc = scratch.rebuild;
  const auto a = ParticleStoreAccess::Get(state.store);
  const double* coord[3] = {a.x, a.y, a.z};
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0.0;
  for (uint32_t i : keep) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], coord[d][i]);
      hi[d] = std::max(hi[d], coord[d][i]);
    }
    rmax = std::max(rmax, a.radius[i]);
  }
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
  }
  const double* s = coord[axis];
  constexpr int kBins = 4096;
  const double width = (hi[axis] - lo[axis]) / kBins;
  if (!(width > 0.0)) return false;
  const bool have_lists = lists.nbr_offsets.size() == state.store.size() + 1 &&
                          lists.nbr_state.size() == lists.nbr.size() &&
                          lists.wall_offsets.size() == state.store.size() + 1 &&
                          lists.wall_state.size() == lists.wall_cand.size();
  std::vector<double>& hist = sc.home_hist;
  hist.assign(kBins, 0.0);
  for (uint32_t i : keep) {
    const int b = std::min(kBins - 1, static_cast<int>((s[i] - lo[axis]) / width));
    hist[b] += have_lists ? ParticleCost(i) : 1.0;
  }
  double total = 0.0;
  for (double h : hist) total += h;
  // plane[h] is where home h begins (h = 1 .. nt-1): the upper edge of the bin in which the
  // cumulated cost reaches h / nt of the total.
  std::vector<double> plane(nt + 1, -std::numeric_limits<double>::infinity());
  plane[nt] = std::numeric_limits<double>::infinity();
  double cum = 0.0;
  for (int b = 0, h = 1; b < kBins && h < nt; ++b) {
    cum += hist[b];
    for (; h < nt && cum >= total * h / nt; ++h) plane[h] = lo[axis] + (b + 1) * width;
  }
  // A pair (i, j) is listed when |x_i - x_j| < r_i + r_j + skin + range.
  const double reach = rmax + config.skin + lists.range;
  std::vector<uint32_t>& zone = sc.zone;
  ResizeForOverwrite(zone, n);
  std::vector<uint32_t> count(nt, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const uint32_t i = keep[k];
    const int h = static_cast<int>(std::upper_bound(plane.begin() + 1, plane.end() - 1, s[i]) -
                                   plane.begin()) -
                  1;
    const bool layer = h + 1 < nt && s[i] >= plane[h + 1] - (a.radius[i] + reach);
    zone[k] = 2 * static_cast<uint32_t>(h) + (layer ? 0u : 1u);
    ++count[h];
  }
  const std::size_t min_home = static_cast<std::size_t>(ChunksFor(n) / nt);
  for (uint32_t c : count) {
    if (c < std::max<std::size_t>(min_home, 1)) return false;
  }
  schedule.home_begin.assign(nt + 1, 0);
  for (int h = 0; h < nt; ++h) schedule.home_begin[h + 1] = schedule.home_begin[h] + count[h];
  return true;
}

bool Simulation::Impl::UsablePartition(const std::vector<uint32_t>& p) const {
  const std::size_t n = state.store.size();
  if (p.size() != static_cast<std::size_t>(ChunksFor(n)) + 1 || p.front() != 0 || p.back() != n) {
    return false;
  }
  return std::is_sorted(p.begin(), p.end());
}

void Simulation::Impl::Partition(const std::vector<uint32_t>* saved) {
  const std::size_t n = state.store.size();
  schedule.threads = ThreadsFor(n);
  schedule.chunks = ChunksFor(n);
  const int nc = schedule.chunks;
  if (saved && UsablePartition(*saved)) {
    schedule.plan.part = *saved;
  } else {
    // The flags that ParticleCost reads change between rebuilds, so a restored run cannot
    // recompute the partition: checkpoints store it (format v2), as they store the lists.
    std::vector<double>& cost = scratch.rebuild.cost;
    ResizeForOverwrite(cost, n + 1);
    cost[0] = 0.0;
    for (std::size_t i = 0; i < n; ++i) cost[i + 1] = cost[i] + ParticleCost(i);
    // Each home (a slab of HomeZones, else a share of the cost) is split so that the chunks at
    // its ends are smaller. The last chunks a thread runs (its own last, or those it takes
    // from the back of another home) are then small, so the threads finish closer together,
    // and the next home's chunks wait for a quick first chunk. Equal chunks when they do not
    // follow the thread count (options.num_chunks, thread_independent_chunks).
    internal::DrawChunkRanges(cost, nc, schedule.threads, schedule.home_begin,
                              ChunksFollowThreads(), kEndChunkWeight, schedule.plan.part);
  }
  internal::BuildChunkPlan(lists.nbr_offsets, lists.nbr, schedule.threads, schedule.plan);
  const std::size_t rows = n + schedule.plan.ghost_rows();
  if (state.acc.capacity() < rows) state.acc.reserve(rows + rows / 4);
  state.acc.resize(rows);  // keeps the particles' rows (FillHot's forces)
  schedule.chunk_done.Resize(nc);
  scratch.chunk_wall_force.assign(std::size_t(nc) * walls.size(), Vec3{});
  scratch.chunk_wall_torque.assign(std::size_t(nc) * walls.size(), Vec3{});
  scratch.thread_max_disp2.assign(schedule.threads, 0.0);
  counters.thread_wait_seconds.assign(schedule.threads, 0.0);
  counters.thread_done_time.assign(schedule.threads, 0.0);
  scratch.thread_batch.resize(schedule.threads);
  lists.nbr_active.resize(lists.nbr_state.size());
  for (std::size_t k = 0; k < lists.nbr_state.size(); ++k)
    lists.nbr_active[k] = lists.nbr_state[k].flags != 0;
  scratch.thread_pair_contacts.assign(schedule.threads, 0);
  scratch.thread_wall_contacts.assign(schedule.threads, 0);
}

// Store -> step state (after a rebuild's reordering, a restore).
void Simulation::Impl::FillHot() {
  const std::size_t n = state.store.size();
  auto a = ParticleStoreAccess::Get(state.store);
  ResizeForOverwrite(state.hot, n);
  ResizeForOverwrite(state.acc, n);
  const int nt = ThreadsFor(n);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    for (std::size_t i = begin; i < end; ++i) {
      state.hot[i] = {.position = {a.x[i], a.y[i], a.z[i]},
                      .radius = a.radius[i],
                      .velocity = {a.vx[i], a.vy[i], a.vz[i]},
                      .inv_mass = a.inv_mass[i],
                      .angular_velocity = {a.wx[i], a.wy[i], a.wz[i]},
                      .inv_inertia = a.inv_inertia[i]};
      state.acc[i] = {.force = {a.fx[i], a.fy[i], a.fz[i]}, .torque = {a.tx[i], a.ty[i], a.tz[i]}};
    }
  }
}

void Simulation::Impl::Rebuild(const std::vector<uint8_t>* remove) {
  SyncStore();
  ++counters.rebuilds;
  lists.need_rebuild = false;
  const std::size_t old_n = state.store.size();
  auto a = ParticleStoreAccess::Get(state.store);
  RebuildScratch& sc = scratch.rebuild;
  // Keep set: not removed, inside the domain box.
  std::vector<uint32_t>& keep = sc.keep;
  counters.lost += static_cast<int64_t>(
      internal::KeptParticles({a.x, old_n}, {a.y, old_n}, {a.z, old_n}, remove,
                              config.options.domain_min_m, config.options.domain_max_m, keep));
  const std::size_t n = keep.size();
  const int nt = ThreadsFor(n);
  // Spatial order of the kept particles: by home slab (HomeZones), then the Morton order of
  // cells about one diameter wide.
  ResizeForOverwrite(scratch.order, n);
  schedule.home_begin.clear();
  if (n > 0) {
    double rmin = std::numeric_limits<double>::infinity();
    for (uint32_t i : keep) rmin = std::min(rmin, a.radius[i]);
    std::vector<uint32_t>& sub = sc.sub;
    const uint32_t* zone = HomeZones(keep, nt) ? sc.zone.data() : nullptr;
    if (n == old_n) {  // the usual case (nothing removed): sort the store's own arrays
      scratch.builder.SpatialOrder({a.x, a.y, a.z, a.radius, n}, 2.0 * rmin + config.skin, zone,
                                   a.id, nt, scratch.order);
    } else {
      for (auto* v : {&sc.kx, &sc.ky, &sc.kz}) ResizeForOverwrite(*v, n);
      ResizeForOverwrite(sc.kid, n);
      for (std::size_t k = 0; k < n; ++k) {
        sc.kx[k] = a.x[keep[k]];
        sc.ky[k] = a.y[keep[k]];
        sc.kz[k] = a.z[keep[k]];
        sc.kid[k] = a.id[keep[k]];
      }
      scratch.builder.SpatialOrder({sc.kx.data(), sc.ky.data(), sc.kz.data(), nullptr, n},
                                   2.0 * rmin + config.skin, zone, sc.kid.data(), nt, sub);
      for (std::size_t k = 0; k < n; ++k) scratch.order[k] = keep[sub[k]];
    }
  }
  // Reorder every array, through a scratch block of its type (the old block becomes the next
  // scratch block).
  ParticleStoreAccess::ForEachArray(state.store, [&](auto& v) {
    auto& tmp = sc.Block<typename std::remove_reference_t<decltype(v)>::value_type>();
    ResizeForOverwrite(tmp, n);
#pragma omp parallel for num_threads(nt) schedule(static)
    for (std::size_t k = 0; k < n; ++k) tmp[k] = v[scratch.order[k]];
    v.swap(tmp);
  });
  a = ParticleStoreAccess::Get(state.store);
  // Pair list.
  std::swap(scratch.old_nbr_offsets, lists.nbr_offsets);
  std::swap(scratch.old_nbr, lists.nbr);
  std::swap(scratch.old_nbr_state, lists.nbr_state);
  std::swap(scratch.old_wall_offsets, lists.wall_offsets);
  std::swap(scratch.old_wall_cand, lists.wall_cand);
  std::swap(scratch.old_wall_state, lists.wall_state);
  UpdateRange();
  schedule.threads = nt;
  scratch.builder.Build({a.x, a.y, a.z, a.radius, n}, config.skin + lists.range, schedule.threads,
                        lists.nbr_offsets, lists.nbr);
  AssignReusing(lists.nbr_state, lists.nbr.size(), ContactState{});
  // Wall candidates (with the wall skin for the current motions).
  for (auto& w : walls) {
    if (w.kind == WallKind::kMesh) {
      w.region_center_body = 0.5 * (w.mesh.lo + w.mesh.hi);
      w.region_radius = 0.5 * Norm(w.mesh.hi - w.mesh.lo);
    } else if (n > 0) {
      Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
      for (std::size_t i = 0; i < n; ++i) {
        lo = {std::min(lo.x, a.x[i]), std::min(lo.y, a.y[i]), std::min(lo.z, a.z[i])};
        hi = {std::max(hi.x, a.x[i]), std::max(hi.y, a.y[i]), std::max(hi.z, a.z[i])};
      }
      w.region_center_body = w.pose.ToBody(0.5 * (lo + hi));
      w.region_radius = 0.5 * Norm(hi - lo) + 4.0 * config.skin;
    }
    w.rebuild_rotation = PoseRotation(w.pose);
    w.rebuild_translation = w.pose.translation_m;
  }
  ComputeWallSkin();
  BuildWallCandidates();
  AssignReusing(lists.wall_state, lists.wall_cand.size(), ContactState{});
  // Contact history follows its pair through the reordering.
  internal::TransferContactHistory(
      std::span<const uint32_t>(scratch.order.data(), n),
      {scratch.old_nbr_offsets, scratch.old_nbr, scratch.old_nbr_state, scratch.old_wall_offsets,
       scratch.old_wall_cand, scratch.old_wall_state},
      {lists.nbr_offsets, lists.nbr, lists.nbr_state, lists.wall_offsets, lists.wall_cand,
       lists.wall_state},
      nt);
  lists.x0.assign(a.x, a.x + n);
  lists.y0.assign(a.y, a.y + n);
  lists.z0.assign(a.z, a.z + n);
  FillHot();
  Partition();
}

// ---------------------------------------------------------------------------------------
// Integration (integration.h)

// The first half kick and drift of a Step() call, in a region of its own (the later steps
// run theirs in the force pass). Returns the largest squared displacement since the last
// rebuild.
double Simulation::Impl::FirstKickDrift() {
  state.store_stale = true;
  schedule.integrate_queue.Reset(schedule.threads, schedule.chunks);
#pragma omp parallel num_threads(schedule.threads)
  {
    const int t = omp_get_thread_num();
    double m2 = 0.0;
    for (int c; (c = schedule.integrate_queue.NextOwn(t)) >= 0;)
      m2 = std::max(m2, KickChunk<false, true>(c));
    scratch.thread_max_disp2[t] = m2;
  }
  return MaxDisplacement2();
}

// A max over threads, hence independent of which thread kicked which chunk.
double Simulation::Impl::MaxDisplacement2() const {
  double max_disp2 = 0.0;
  for (int t = 0; t < schedule.threads; ++t)
    max_disp2 = std::max(max_disp2, scratch.thread_max_disp2[t]);
  return max_disp2;
}

void Simulation::Impl::Advance(int64_t nsteps) {
  if (nsteps <= 0) return;
  double t0 = omp_get_wtime();
  double max_disp2 = FirstKickDrift();
  for (int64_t k = 0; k < nsteps; ++k) {
    ++state.step;
    UpdateWallPoses();
    const double t_drift = omp_get_wtime();
    if (lists.need_rebuild || NeedsRebuild(max_disp2)) Rebuild(nullptr);
    const double t_rebuilt = omp_get_wtime();
    // Forces, each chunk's second half kick and (but in the last step) the next step's first
    // half kick and drift: one parallel region per step.
    const bool last = k + 1 == nsteps;
    ComputeAllForces(last ? AfterForces::kKick : AfterForces::kKickDrift);
    if (!last) max_disp2 = MaxDisplacement2();
    for (auto& w : walls) {
      w.load.impulse_n_s += config.dt * w.load.force_n;
      w.load.angular_impulse_n_m_s += config.dt * w.load.torque_n_m;
    }
    counters.particle_steps += static_cast<int64_t>(state.store.size());
    const double t_end = omp_get_wtime();
    // The kicks overlap the other threads' forces; thread 0's time in them counts as
    // integration.
    counters.seconds_integrate += (t_drift - t0) + counters.finish_seconds;
    counters.seconds_neighbor += t_rebuilt - t_drift;
    counters.seconds_force += (t_end - t_rebuilt) - counters.finish_seconds;
    t0 = t_end;
  }
}

// Step state -> store (the fields that never change, r 1/m 1/I, are copied back unchanged).
void Simulation::Impl::SyncStore() {
  if (!state.store_stale) return;
  state.store_stale = false;
  const std::size_t n = state.store.size();
  auto a = ParticleStoreAccess::Get(state.store);
  for (std::size_t i = 0; i < n; ++i) {
    const internal::ParticleRow& r = state.hot[i];
    a.x[i] = r.position.x;
    a.y[i] = r.position.y;
    a.z[i] = r.position.z;
    a.radius[i] = r.radius;
    a.vx[i] = r.velocity.x;
    a.vy[i] = r.velocity.y;
    a.vz[i] = r.velocity.z;
    a.inv_mass[i] = r.inv_mass;
    a.wx[i] = r.angular_velocity.x;
    a.wy[i] = r.angular_velocity.y;
    a.wz[i] = r.angular_velocity.z;
    a.inv_inertia[i] = r.inv_inertia;
    const internal::ForceRow& f = state.acc[i];
    a.fx[i] = f.force.x;
    a.fy[i] = f.force.y;
    a.fz[i] = f.force.z;
    a.tx[i] = f.torque.x;
    a.ty[i] = f.torque.y;
    a.tz[i] = f.torque.z;
  }
}

// ---------------------------------------------------------------------------------------
// Public API

void Simulation::Step(int64_t n) { impl_->Advance(n); }

double Simulation::time_s() const { return impl_->time(); }
double Simulation::time_step_s() const { return impl_->config.dt; }
int64_t Simulation::step_count() const { return impl_->state.step; }
int64_t Simulation::particle_steps() const { return impl_->counters.particle_steps; }
int Simulation::num_threads() const { return impl_->config.max_threads; }
const ParticleStore& Simulation::particles() const {
  impl_->SyncStore();
  return impl_->state.store;
}
const MaterialTable& Simulation::materials() const { return impl_->config.materials; }
int Simulation::num_walls() const { return static_cast<int>(impl_->walls.size()); }
const WallSpec& Simulation::wall(int w) const { return impl_->walls[w].spec; }
const WallLoad& Simulation::wall_load(int w) const { return impl_->walls[w].load; }
WallPose Simulation::wall_pose(int w) const { return impl_->walls[w].pose; }
const std::vector<std::string>& Simulation::warnings() const { return impl_->counters.warnings; }

void Simulation::ResetWallImpulses() {
  for (auto& w : impl_->walls) {
    w.load.impulse_n_s = {};
    w.load.angular_impulse_n_m_s = {};
  }
}

absl::Status Simulation::SetWallMotion(int w, const WallMotion& motion) {
  if (w < 0 || w >= num_walls()) {
    return absl::InvalidArgumentError(
        absl::StrCat("wall index must be in [0, ", num_walls() - 1, "], got ", w));
  }
  FieldErrors errors;
  ValidateMotion(motion, absl::StrCat("walls[", w, "].motion"), errors);
  BLENDSIM_RETURN_IF_ERROR(errors.ToStatus());
  WallRuntime& wall = impl_->walls[w];
  wall.motion = MakeMotion(motion, impl_->time(), PoseRotation(wall.pose), wall.pose.translation_m);
  wall.pose = wall.motion.PoseAt(impl_->time());
  impl_->lists.need_rebuild = true;  // the wall skin depends on the motion
  return absl::OkStatus();
}

absl::StatusOr<std::vector<uint64_t>> Simulation::AddParticles(
    std::span<const ParticleInit> particles) {
  BLENDSIM_RETURN_IF_ERROR(impl_->ValidateParticles(particles, "particles", 0));
  BLENDSIM_RETURN_IF_ERROR(impl_->CheckPairsResolved(particles));
  std::vector<uint64_t> ids;
  const uint64_t first = impl_->state.next_id;
  for (std::size_t k = 0; k < particles.size(); ++k) ids.push_back(first + k);
  double rmin = std::numeric_limits<double>::infinity();
  for (const auto& p : particles) rmin = std::min(rmin, p.radius_m);
  if (rmin < impl_->config.assumed_min_radius * (1.0 - 1e-12)) {
    impl_->counters.warnings.push_back(absl::StrFormat(
        "inserted particle radius %.4g m is below the radius %.4g m the time step and skin were "
        "set for; results may be inaccurate",
        rmin, impl_->config.assumed_min_radius));
  }
  impl_->SyncStore();
  impl_->AppendParticles(particles);
  impl_->Rebuild(nullptr);
  return ids;
}

std::size_t Simulation::RemoveParticlesIf(const std::function<bool(std::size_t)>& remove) {
  impl_->SyncStore();
  const std::size_t n = impl_->state.store.size();
  std::vector<uint8_t> mask(n, 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (remove(i)) {
      mask[i] = 1;
      ++count;
    }
  }
  if (count > 0) impl_->Rebuild(&mask);
  return count;
}

std::size_t Simulation::RemoveParticles(std::span<const uint64_t> ids) {
  absl::flat_hash_set<uint64_t> set(ids.begin(), ids.end());
  auto id = impl_->state.store.id();
  return RemoveParticlesIf([&](std::size_t i) { return set.contains(id[i]); });
}

double Simulation::rotational_kinetic_energy_j() const {
  const ParticleStore& s = particles();
  double e = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.inv_inertia()[i] > 0.0) e += 0.5 * Norm2(s.angular_velocity(i)) / s.inv_inertia()[i];
  }
  return e;
}

double Simulation::kinetic_energy_j() const {
  const ParticleStore& s = particles();
  double e = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.inv_mass()[i] > 0.0) e += 0.5 * Norm2(s.velocity(i)) / s.inv_mass()[i];
  }
  return e + rotational_kinetic_energy_j();
}

Vec3 Simulation::total_momentum_kg_m_s() const {
  const ParticleStore& s = particles();
  Vec3 p;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.inv_mass()[i] > 0.0) p += (1.0 / s.inv_mass()[i]) * s.velocity(i);
  }
  return p;
}

// ---------------------------------------------------------------------------------------
// Memory, per lifetime group: the capacity of every heap block the group owns.

namespace {

template <typename T>
std::size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace

std::size_t Simulation::Impl::Config::memory_bytes() const {
  std::size_t b = Bytes(coeffs);
  for (const Material& m : materials.config().materials) b += sizeof(Material) + m.name.capacity();
  b += std::size_t(nmat) * std::size_t(nmat) * sizeof(ResolvedInteraction);
  return b;
}

std::size_t Simulation::Impl::ParticleState::memory_bytes() const {
  std::size_t b = Bytes(hot) + Bytes(acc);
  auto& arrays = const_cast<ParticleStore&>(store);
  ParticleStoreAccess::ForEachArray(arrays, [&](const auto& v) { b += Bytes(v); });
  return b;
}

std::size_t Simulation::Impl::ContactLists::memory_bytes() const {
  return Bytes(nbr_offsets) + Bytes(nbr) + Bytes(nbr_state) + Bytes(nbr_active) +
         Bytes(wall_offsets) + Bytes(wall_cand) + Bytes(wall_state) + Bytes(x0) + Bytes(y0) +
         Bytes(z0);
}

std::size_t Simulation::Impl::Schedule::memory_bytes() const {
  return plan.memory_bytes() + Bytes(home_begin) + chunk_done.memory_bytes() +
         force_queue.memory_bytes() + integrate_queue.memory_bytes();
}

std::size_t Simulation::Impl::RebuildScratch::memory_bytes() const {
  std::size_t b = Bytes(keep) + Bytes(sub) + Bytes(kx) + Bytes(ky) + Bytes(kz) + Bytes(cost) +
                  Bytes(home_hist) + Bytes(zone) + Bytes(kid) + Bytes(std::get<0>(blocks)) +
                  Bytes(std::get<1>(blocks)) + Bytes(std::get<2>(blocks)) + Bytes(wall_cand);
  for (const auto& v : wall_cand) b += Bytes(v);
  return b;
}

std::size_t Simulation::Impl::Scratch::memory_bytes() const {
  std::size_t b = builder.memory_bytes() + Bytes(thread_batch) + Bytes(chunk_wall_force) +
                  Bytes(chunk_wall_torque) + Bytes(thread_max_disp2) + Bytes(thread_pair_contacts) +
                  Bytes(thread_wall_contacts) + Bytes(old_nbr_offsets) + Bytes(old_nbr) +
                  Bytes(old_wall_offsets) + Bytes(old_nbr_state) + Bytes(old_wall_state) +
                  Bytes(old_wall_cand) + Bytes(order) + rebuild.memory_bytes();
  for (const internal::PairBatch& pb : thread_batch) b += pb.memory_bytes();
  return b;
}

std::size_t Simulation::Impl::Counters::memory_bytes() const {
  std::size_t b = Bytes(thread_wait_seconds) + Bytes(thread_done_time) + Bytes(warnings);
  for (const std::string& w : warnings) b += w.capacity();
  return b;
}

std::size_t Simulation::Impl::WallsMemoryBytes() const {
  std::size_t b = Bytes(walls);
  for (const WallRuntime& w : walls) {
    b += Bytes(w.mesh.triangles) + Bytes(w.mesh.cell_start) + Bytes(w.mesh.cell_items);
  }
  return b;
}

SimulationStats::MemoryReport Simulation::Impl::MemoryReport() const {
  return {.config = config.memory_bytes(),
          .particles = state.memory_bytes(),
          .walls = WallsMemoryBytes(),
          .lists = lists.memory_bytes(),
          .schedule = schedule.memory_bytes(),
          .scratch = scratch.memory_bytes(),
          .counters = counters.memory_bytes()};
}

SimulationStats Simulation::stats() const {
  const Impl& m = *impl_;
  SimulationStats s;
  s.neighbor_rebuilds = m.counters.rebuilds;
  s.pair_candidates = static_cast<int64_t>(m.lists.nbr.size());
  s.wall_candidates = static_cast<int64_t>(m.lists.wall_cand.size());
  s.pair_contacts = m.counters.pair_contacts;
  s.wall_contacts = m.counters.wall_contacts;
  s.lost_particles = m.counters.lost;
  s.memory = m.MemoryReport();
  s.memory_bytes = s.memory.total();
  s.seconds_neighbor = m.counters.seconds_neighbor;
  s.seconds_force = m.counters.seconds_force;
  s.seconds_integrate = m.counters.seconds_integrate;
  s.seconds_waiting = m.counters.seconds_waiting;
  s.chunk_ranges = m.schedule.plan.part;
  s.chunks_moved = m.schedule.force_queue.moved();  // integrate_queue hands out homes only
  s.batch_kernel = internal::ActiveBatchKernel().name;
  return s;
}

}  // namespace blendsim::dem
