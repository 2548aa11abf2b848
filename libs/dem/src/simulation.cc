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

Mat3 PoseRotation(const WallPose& p) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = p.rotation[i][j];
  return r;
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

absl::Status Simulation::Impl::CheckPairsResolved(std::span<const ParticleInit> particles) const {
  std::vector<char> batch(nmat, 0), partners(nmat, 0);
  for (const auto& p : particles) batch[p.material] = partners[p.material] = 1;
  for (const int32_t m : store.material()) partners[m] = 1;
  for (const auto& w : walls) partners[w.spec.material] = 1;
  for (int a = 0; a < nmat; ++a) {
    if (!batch[a]) continue;
    for (int b = 0; b < nmat; ++b) {
      const ResolvedInteraction& r = materials.interaction(a, b);
      if (partners[b] && !r.unresolved.empty()) return absl::InvalidArgumentError(r.unresolved);
    }
  }
  return absl::OkStatus();
}

void Simulation::Impl::AppendParticles(std::span<const ParticleInit> particles) {
  const std::size_t n0 = store.size(), n = n0 + particles.size();
  ParticleStoreAccess::ForEachArray(store, [&](auto& v) { v.resize(n, {}); });
  auto a = ParticleStoreAccess::Get(store);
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
    const double rho = materials.material(p.material).density_kg_m3;
    const double mass = rho * 4.0 / 3.0 * M_PI * p.radius_m * p.radius_m * p.radius_m;
    a.inv_mass[i] = p.fixed ? 0.0 : 1.0 / mass;
    a.inv_inertia[i] = p.fixed ? 0.0 : 1.0 / (0.4 * mass * p.radius_m * p.radius_m);
    a.material[i] = p.material;
    a.id[i] = next_id++;
  }
}

void Simulation::Impl::UpdateRange() {
  double rmax = assumed_min_radius;
  for (double r : store.radius()) rmax = std::max(rmax, r);
  range = 0.0;
  for (const auto& c : coeffs) {
    internal::DispatchContactLaw(c.model, [&](auto law) {
      range = std::max(range, decltype(law)::InteractionRange(c, rmax));
    });
  }
}

void Simulation::Impl::CheckContactResolution() {
  // The duration of an impact of the pair (a, b) at speed v, as its law gives it.
  auto contact_duration = [&](int a, int b, double effective_radius, double effective_mass,
                              double v) {
    const ContactCoefficients& c = coeffs[a * nmat + b];
    return internal::DispatchContactLaw(c.model, [&](auto law) {
      return decltype(law)::ContactDuration(c, effective_radius, effective_mass, v);
    });
  };
  double v = options.characteristic_velocity_m_s;
  for (const auto& w : walls) {
    const double reach = Norm(w.mesh.hi - w.mesh.lo);
    v = std::max(v, Norm(w.motion.motion.velocity_m_s) + std::abs(w.motion.omega) * reach);
  }
  std::vector<double> rmin(nmat, std::numeric_limits<double>::infinity());
  auto r = store.radius();
  auto m = store.material();
  for (std::size_t i = 0; i < r.size(); ++i) rmin[m[i]] = std::min(rmin[m[i]], r[i]);
  if (r.empty()) std::fill(rmin.begin(), rmin.end(), assumed_min_radius);
  for (int a = 0; a < nmat; ++a) {
    if (!std::isfinite(rmin[a])) continue;
    const double mass_a =
        materials.material(a).density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(rmin[a], 3);
    for (int b = a; b < nmat; ++b) {
      if (!std::isfinite(rmin[b])) continue;
      const double mass_b =
          materials.material(b).density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(rmin[b], 3);
      const double rs = rmin[a] * rmin[b] / (rmin[a] + rmin[b]);
      const double ms = mass_a * mass_b / (mass_a + mass_b);
      const double tc = contact_duration(a, b, rs, ms, v);
      if (tc < 10.0 * dt) {
        warnings.push_back(absl::StrFormat(
            "contact (%s, %s) of the smallest particles at %.3g m/s lasts %.3g s = %.1f time "
            "steps (< 10); reduce options.time_step_s",
            materials.material(a).name, materials.material(b).name, v, tc, tc / dt));
      }
    }
  }
  for (const auto& w : walls) {
    const int b = w.spec.material;
    for (int a = 0; a < nmat; ++a) {
      if (!std::isfinite(rmin[a])) continue;
      const double mass_a =
          materials.material(a).density_kg_m3 * 4.0 / 3.0 * M_PI * std::pow(rmin[a], 3);
      const double tc = contact_duration(a, b, rmin[a], mass_a, v);
      if (tc < 10.0 * dt) {
        warnings.push_back(absl::StrFormat(
            "contact of %s with wall \"%s\" at %.3g m/s lasts %.3g s = %.1f time steps (< 10); "
            "reduce options.time_step_s",
            materials.material(a).name, w.spec.name, v, tc, tc / dt));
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
  BLENDSIM_ASSIGN_OR_RETURN(impl->materials, MaterialTable::Create(config.materials));
  Impl& s = *impl;
  s.nmat = s.materials.size();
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
    if (spec.material < 0 || spec.material >= s.nmat) {
      errors.Add(JoinPath(path, "material"),
                 absl::StrCat("must be in [0, ", s.nmat - 1, "], got ", spec.material));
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

  s.options = o;
  s.max_threads = o.num_threads > 0 ? o.num_threads : omp_get_max_threads();
  s.threads = 1;
  // Contact coefficients per material pair.
  s.coeffs.resize(s.nmat * s.nmat);
  for (int a = 0; a < s.nmat; ++a) {
    for (int b = 0; b < s.nmat; ++b) {
      ContactCoefficients& c = s.coeffs[a * s.nmat + b];  // zero-initialised by resize
      internal::SetUpContactCoefficients(s.materials.interaction(a, b), c);
      c.coulomb_damping =
          o.coulomb_cap == SimulationOptions::CoulombCap::kTotalNormalForce ? 1.0 : 0.0;
    }
  }
  s.uniform_model = s.coeffs[0].model;
  for (const auto& c : s.coeffs) {
    if (c.model != s.uniform_model) s.uniform_model = -1;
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
  s.assumed_min_radius = rmin;
  if (o.time_step_s) {
    s.dt = *o.time_step_s;
  } else {
    std::vector<double> rm(s.nmat,
                           o.min_radius_hint_m.value_or(std::numeric_limits<double>::infinity()));
    for (const auto& p : config.particles) rm[p.material] = std::min(rm[p.material], p.radius_m);
    s.dt = AutomaticTimeStep(s.materials, rm, o.rayleigh_fraction);
  }
  s.skin = o.skin_m.value_or(0.5 * rmin);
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
    for (const auto& c : s.coeffs) add(&c, offsetof(ContactCoefficients, coulomb_damping));
    // The law slots of the laws that have parameters there (none for the Hertz laws, so that
    // their fingerprints are as before the slots existed).
    for (const auto& c : s.coeffs) {
      if (internal::ContactLawDescription(c.model).has_slot_parameters) add(c.law, sizeof c.law);
    }
    for (int m = 0; m < s.nmat; ++m) {
      const Material& mat = s.materials.material(m);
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
    add(&s.dt, sizeof(double));
    add(&s.skin, sizeof(double));
    add(&o.gravity_m_s2, sizeof(Vec3));
    if (o.coulomb_cap != SimulationOptions::CoulombCap::kTotalNormalForce) f += "elastic-cap";
    s.fingerprint = internal::Fnv1a(f.data(), f.size());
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
  wall_skin = skin + options.wall_skin_steps * dt * vtip;
}

bool Simulation::Impl::NeedsRebuild(double max_disp2) const {
  const double d = std::sqrt(max_disp2);
  if (2.0 * d >= skin) return true;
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
    if (d + Norm(shift) + spin * w.region_radius >= wall_skin) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------
// Neighbour lists

void Simulation::Impl::BuildWallCandidates() {
  const std::size_t n = store.size();
  wall_offsets.assign(n + 1, 0);
  wall_cand.clear();
  if (walls.empty() || n == 0) return;
  auto a = ParticleStoreAccess::Get(store);
  const int nt = threads;
  std::vector<std::vector<WallCandidate>>& per = rebuild_scratch.wall_cand;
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
      const double reach = a.radius[i] + wall_skin + range;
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
      wall_offsets[i + 1] = count;
    }
    per[t] = std::move(out);
  }
  for (std::size_t i = 0; i < n; ++i) wall_offsets[i + 1] += wall_offsets[i];
  internal::ReserveDiscarding(wall_cand, wall_offsets[n]);
  for (int t = 0; t < nt; ++t) wall_cand.insert(wall_cand.end(), per[t].begin(), per[t].end());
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
  for (uint32_t k = nbr_offsets[i]; k < nbr_offsets[i + 1]; ++k) {
    c += nbr_state[k].active() ? kPerCandidate + kPerContact : kPerCandidate;
  }
  for (uint32_t k = wall_offsets[i]; k < wall_offsets[i + 1]; ++k) {
    c += wall_state[k].active() ? kPerWallCandidate + kPerWallContact : kPerWallCandidate;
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
  home_begin.clear();
  const std::size_t n = keep.size();
  if (nt < 2 || !ChunksFollowThreads() || n == 0) return false;
  RebuildScratch& sc = rebuild_scratch;
  const auto a = ParticleStoreAccess::Get(store);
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
  const bool lists = nbr_offsets.size() == store.size() + 1 && nbr_state.size() == nbr.size() &&
                     wall_offsets.size() == store.size() + 1 &&
                     wall_state.size() == wall_cand.size();
  std::vector<double>& hist = sc.home_hist;
  hist.assign(kBins, 0.0);
  for (uint32_t i : keep) {
    const int b = std::min(kBins - 1, static_cast<int>((s[i] - lo[axis]) / width));
    hist[b] += lists ? ParticleCost(i) : 1.0;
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
  const double reach = rmax + skin + range;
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
  home_begin.assign(nt + 1, 0);
  for (int h = 0; h < nt; ++h) home_begin[h + 1] = home_begin[h] + count[h];
  return true;
}

bool Simulation::Impl::UsablePartition(const std::vector<uint32_t>& p) const {
  const std::size_t n = store.size();
  if (p.size() != static_cast<std::size_t>(ChunksFor(n)) + 1 || p.front() != 0 || p.back() != n) {
    return false;
  }
  return std::is_sorted(p.begin(), p.end());
}

void Simulation::Impl::Partition(const std::vector<uint32_t>* saved) {
  const std::size_t n = store.size();
  threads = ThreadsFor(n);
  chunks = ChunksFor(n);
  const int nc = chunks;
  if (saved && UsablePartition(*saved)) {
    plan.part = *saved;
  } else {
    // The flags that ParticleCost reads change between rebuilds, so a restored run cannot
    // recompute the partition: checkpoints store it (format v2), as they store the lists.
    std::vector<double>& cost = rebuild_scratch.cost;
    ResizeForOverwrite(cost, n + 1);
    cost[0] = 0.0;
    for (std::size_t i = 0; i < n; ++i) cost[i + 1] = cost[i] + ParticleCost(i);
    // Each home (a slab of HomeZones, else a share of the cost) is split so that the chunks at
    // its ends are smaller. The last chunks a thread runs (its own last, or those it takes
    // from the back of another home) are then small, so the threads finish closer together,
    // and the next home's chunks wait for a quick first chunk. Equal chunks when they do not
    // follow the thread count (options.num_chunks, thread_independent_chunks).
    internal::DrawChunkRanges(cost, nc, threads, home_begin, ChunksFollowThreads(), kEndChunkWeight,
                              plan.part);
  }
  internal::BuildChunkPlan(nbr_offsets, nbr, threads, plan);
  const std::size_t rows = n + plan.ghost_rows();
  if (acc.capacity() < 6 * rows) acc.reserve(6 * rows + 6 * rows / 4);
  acc.resize(6 * rows);  // keeps the particles' rows (FillHot's forces)
  chunk_done.Resize(nc);
  chunk_wall_force.assign(std::size_t(nc) * walls.size(), Vec3{});
  chunk_wall_torque.assign(std::size_t(nc) * walls.size(), Vec3{});
  thread_max_disp2.assign(threads, 0.0);
  thread_wait_seconds.assign(threads, 0.0);
  thread_done_time.assign(threads, 0.0);
  thread_batch.resize(threads);
  nbr_active.resize(nbr_state.size());
  for (std::size_t k = 0; k < nbr_state.size(); ++k) nbr_active[k] = nbr_state[k].flags != 0;
  thread_pair_contacts.assign(threads, 0);
  thread_wall_contacts.assign(threads, 0);
}

namespace {

// Where each store array lives in the packed step state: row width and column (simulation_impl.h).
struct PackedColumn {
  double* ParticleStoreAccess::Arrays::*array;
  bool hot;  // in `hot` (12 per particle), else in `acc` (6 per particle)
  int column;
};
using A = ParticleStoreAccess::Arrays;
constexpr PackedColumn kPackedColumns[] = {
    {&A::x, true, 0},   {&A::y, true, 1},   {&A::z, true, 2},   {&A::radius, true, 3},
    {&A::vx, true, 4},  {&A::vy, true, 5},  {&A::vz, true, 6},  {&A::inv_mass, true, 7},
    {&A::wx, true, 8},  {&A::wy, true, 9},  {&A::wz, true, 10}, {&A::inv_inertia, true, 11},
    {&A::fx, false, 0}, {&A::fy, false, 1}, {&A::fz, false, 2}, {&A::tx, false, 3},
    {&A::ty, false, 4}, {&A::tz, false, 5},
};

}  // namespace

// Store -> step state (after a rebuild's reordering, a restore).
void Simulation::Impl::FillHot() {
  const std::size_t n = store.size();
  auto a = ParticleStoreAccess::Get(store);
  ResizeForOverwrite(hot, 12 * n);
  ResizeForOverwrite(acc, 6 * n);
  const int nt = ThreadsFor(n);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    for (const PackedColumn& c : kPackedColumns) {
      const double* from = a.*c.array;
      double* to = (c.hot ? hot.data() : acc.data()) + c.column;
      const std::size_t stride = c.hot ? 12 : 6;
      for (std::size_t i = begin; i < end; ++i) to[stride * i] = from[i];
    }
  }
}

void Simulation::Impl::Rebuild(const std::vector<uint8_t>* remove) {
  SyncStore();
  ++rebuilds;
  need_rebuild = false;
  const std::size_t old_n = store.size();
  auto a = ParticleStoreAccess::Get(store);
  RebuildScratch& sc = rebuild_scratch;
  // Keep set: not removed, inside the domain box.
  std::vector<uint32_t>& keep = sc.keep;
  lost += static_cast<int64_t>(internal::KeptParticles({a.x, old_n}, {a.y, old_n}, {a.z, old_n},
                                                       remove, options.domain_min_m,
                                                       options.domain_max_m, keep));
  const std::size_t n = keep.size();
  const int nt = ThreadsFor(n);
  // Spatial order of the kept particles: by home slab (HomeZones), then the Morton order of
  // cells about one diameter wide.
  ResizeForOverwrite(order, n);
  home_begin.clear();
  if (n > 0) {
    double rmin = std::numeric_limits<double>::infinity();
    for (uint32_t i : keep) rmin = std::min(rmin, a.radius[i]);
    std::vector<uint32_t>& sub = sc.sub;
    const uint32_t* zone = HomeZones(keep, nt) ? sc.zone.data() : nullptr;
    if (n == old_n) {  // the usual case (nothing removed): sort the store's own arrays
      builder.SpatialOrder({a.x, a.y, a.z, a.radius, n}, 2.0 * rmin + skin, zone, a.id, nt, order);
    } else {
      for (auto* v : {&sc.kx, &sc.ky, &sc.kz}) ResizeForOverwrite(*v, n);
      ResizeForOverwrite(sc.kid, n);
      for (std::size_t k = 0; k < n; ++k) {
        sc.kx[k] = a.x[keep[k]];
        sc.ky[k] = a.y[keep[k]];
        sc.kz[k] = a.z[keep[k]];
        sc.kid[k] = a.id[keep[k]];
      }
      builder.SpatialOrder({sc.kx.data(), sc.ky.data(), sc.kz.data(), nullptr, n},
                           2.0 * rmin + skin, zone, sc.kid.data(), nt, sub);
      for (std::size_t k = 0; k < n; ++k) order[k] = keep[sub[k]];
    }
  }
  // Reorder every array, through a scratch block of its type (the old block becomes the next
  // scratch block).
  ParticleStoreAccess::ForEachArray(store, [&](auto& v) {
    auto& tmp = sc.Block<typename std::remove_reference_t<decltype(v)>::value_type>();
    ResizeForOverwrite(tmp, n);
#pragma omp parallel for num_threads(nt) schedule(static)
    for (std::size_t k = 0; k < n; ++k) tmp[k] = v[order[k]];
    v.swap(tmp);
  });
  a = ParticleStoreAccess::Get(store);
  // Pair list.
  std::swap(old_nbr_offsets, nbr_offsets);
  std::swap(old_nbr, nbr);
  std::swap(old_nbr_state, nbr_state);
  std::swap(old_wall_offsets, wall_offsets);
  std::swap(old_wall_cand, wall_cand);
  std::swap(old_wall_state, wall_state);
  UpdateRange();
  threads = nt;
  builder.Build({a.x, a.y, a.z, a.radius, n}, skin + range, threads, nbr_offsets, nbr);
  AssignReusing(nbr_state, nbr.size(), ContactState{});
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
      w.region_radius = 0.5 * Norm(hi - lo) + 4.0 * skin;
    }
    w.rebuild_rotation = PoseRotation(w.pose);
    w.rebuild_translation = w.pose.translation_m;
  }
  ComputeWallSkin();
  BuildWallCandidates();
  AssignReusing(wall_state, wall_cand.size(), ContactState{});
  // Contact history follows its pair through the reordering.
  internal::TransferContactHistory(
      std::span<const uint32_t>(order.data(), n),
      {old_nbr_offsets, old_nbr, old_nbr_state, old_wall_offsets, old_wall_cand, old_wall_state},
      {nbr_offsets, nbr, nbr_state, wall_offsets, wall_cand, wall_state}, nt);
  x0.assign(a.x, a.x + n);
  y0.assign(a.y, a.y + n);
  z0.assign(a.z, a.z + n);
  FillHot();
  Partition();
}

// ---------------------------------------------------------------------------------------
// Forces

namespace {

template <int kModel>
inline bool EvaluateLaw(const ContactGeometry& g, const ContactCoefficients& c, ContactState& s,
                        ContactForces& f) {
  if constexpr (kModel >= 0) {
    return internal::LawAt<kModel>::Evaluate(g, c, s, f);
  } else {
    return internal::DispatchContactLaw(
        c.model, [&](auto law) { return decltype(law)::Evaluate(g, c, s, f); });
  }
}

}  // namespace

template <int kModel>
void Simulation::Impl::ComputeForces(AfterForces after) {
  constexpr bool kBatched = [] {
    if constexpr (kModel >= 0) {
      return requires { &internal::LawAt<kModel>::EvaluateBatch; };
    } else {
      return false;
    }
  }();
  const std::size_t n = store.size();
  auto a = ParticleStoreAccess::Get(store);
  const int nt = threads;
  const double range2_extra = range;
  const uint32_t* off = nbr_offsets.data();
  const uint32_t* nb = nbr.data();
  ContactState* st = nbr_state.data();
  uint8_t* act = nbr_active.data();
  const ContactCoefficients* cf = coeffs.data();
  const int nm = nmat;
  const double step_dt = dt;
  const double* hot_data = hot.data();
  const std::size_t nw = walls.size();
  const uint64_t pass = force_pass;
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    // Chunks this thread ran and has not kicked yet (finish_ready).
    absl::InlinedVector<int, 2 * kChunksPerThread> pending;
    double max_disp2 = 0.0, finish_s = 0.0, wait_s = 0.0;
    // Finishes the pending chunks whose dependencies are done; with `wait`, all of them.
    auto finish_ready = [&](bool wait) {
      uint32_t spins = 0;
      double wait_from = 0.0;
      while (!pending.empty()) {
        std::size_t kept = 0;
        for (const int c : pending) {
          bool ready = true;
          for (uint32_t d = plan.dep_begin[c]; d < plan.dep_begin[c + 1] && ready; ++d) {
            ready = chunk_done.Done(static_cast<int>(plan.dep_chunk[d]), pass);
          }
          if (!ready) {
            pending[kept++] = c;
            continue;
          }
          const double t0 = t == 0 ? omp_get_wtime() : 0.0;
          ReduceGhosts(c);
          if (after == AfterForces::kKick) KickChunk<true, false>(c);
          if (after == AfterForces::kKickDrift) {
            max_disp2 = std::max(max_disp2, KickChunk<true, true>(c));
          }
          if (t == 0) finish_s += omp_get_wtime() - t0;
        }
        pending.resize(kept);
        if (!wait) return;
        if (pending.empty()) break;
        if (spins == 0) wait_from = omp_get_wtime();
        internal::SpinPause(spins);
      }
      if (spins > 0) wait_s += omp_get_wtime() - wait_from;
    };
    double* acc_data = acc.data();
    // The acc row of each candidate's neighbour (ghost rows for later chunks).
    const uint32_t* nrow = chunks > 1 ? plan.nbr_row.data() : nbr.data();
    // Written per contact, so kept on this thread's stack: vectors shared between threads
    // (their headers, or small heap blocks next to each other) would share cache lines.
    absl::InlinedVector<Vec3, 4> wf(nw), wt(nw);
    internal::WallHits hits;
    int64_t pc = 0, wc = 0;
    ContactGeometry g;
    g.dt = step_dt;
    ContactForces out;
    PairBatch& pb = thread_batch[t];
    for (int chunk; (chunk = force_queue.Next(t)) >= 0;) {
      const uint32_t begin = plan.part[chunk], end = plan.part[chunk + 1];
      std::fill(acc_data + 6 * std::size_t(begin), acc_data + 6 * std::size_t(end), 0.0);
      // The writer clears its ghost rows (the owner only reads them in ReduceGhosts): a line
      // then crosses between the cores once per step instead of twice.
      std::fill(acc_data + 6 * (n + plan.ghost_base[chunk]),
                acc_data + 6 * (n + plan.ghost_base[chunk + 1]), 0.0);
      std::fill(wf.begin(), wf.end(), Vec3{});
      std::fill(wt.begin(), wt.end(), Vec3{});
      // Batches of particles: pass 1 keeps the touching candidates (branch-free distance test),
      // pass 2 evaluates the law for them only, pass 3 accumulates in list order (the same
      // order, hence the same sums, as one fused loop).
      constexpr uint32_t kBatch = 64;
      for (uint32_t i0 = begin; i0 < end;) {
        const uint32_t i1 = end - i0 > kBatch ? i0 + kBatch : end;
        pb.Reserve(off[i1] - off[i0], i1 - i0);
        uint32_t* bk = pb.k.data();
        uint32_t* bc = pb.clear.data();
        uint32_t* row = pb.row.data();
        uint32_t m = 0, mc = 0;
        for (uint32_t i = i0; i < i1; ++i) {
          const double* hi = hot_data + 12 * std::size_t(i);
          const double xi = hi[0], yi = hi[1], zi = hi[2], ri = hi[3];
          for (uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const double* hj = hot_data + 12 * std::size_t(nb[k]);
            const double dx = xi - hj[0], dy = yi - hj[1], dz = zi - hj[2];
            const double d2 = dx * dx + dy * dy + dz * dz;
            const double reach = (ri + hj[3]) + range2_extra;
            const bool touch = d2 < reach * reach;
            bk[m] = k;
            bc[mc] = k;
            m += touch ? 1u : 0u;
            mc += (touch ? 0u : 1u) & act[k];  // act is 0 or 1; no branch
          }
          row[i - i0] = m;
        }
        for (uint32_t q = 0; q < mc; ++q) {
          st[bc[q]] = ContactState{};
          act[bc[q]] = 0;
        }
        // Pass 2: the law for the touching candidates; outputs into pb.soa.
        using B = internal::ContactBatch;
        B& cb = pb.soa;
        cb.n = m;
        double* const o_fx = cb[B::kFx];
        double* const o_fy = cb[B::kFy];
        double* const o_fz = cb[B::kFz];
        double* const o_tix = cb[B::kTix];
        double* const o_tiy = cb[B::kTiy];
        double* const o_tiz = cb[B::kTiz];
        double* const o_tjx = cb[B::kTjx];
        double* const o_tjy = cb[B::kTjy];
        double* const o_tjz = cb[B::kTjz];
        double* const o_ok = cb[B::kOk];
        if constexpr (kBatched) {
          cb.uniform = nm == 1;
          cb.coefficients = cf[0];
          cb.dt = step_dt;
          double* const in_dx = cb[B::kDx];
          double* const in_dy = cb[B::kDy];
          double* const in_dz = cb[B::kDz];
          double* const in_ri = cb[B::kRi];
          double* const in_rj = cb[B::kRj];
          double* const in_dvx = cb[B::kDvx];
          double* const in_dvy = cb[B::kDvy];
          double* const in_dvz = cb[B::kDvz];
          double* const in_wix = cb[B::kWix];
          double* const in_wiy = cb[B::kWiy];
          double* const in_wiz = cb[B::kWiz];
          double* const in_wjx = cb[B::kWjx];
          double* const in_wjy = cb[B::kWjy];
          double* const in_wjz = cb[B::kWjz];
          double* const in_im = cb[B::kInvMass];
          double* const in_iii = cb[B::kInvInertiaI];
          double* const in_iij = cb[B::kInvInertiaJ];
          double* const in_sx = cb[B::kSx];
          double* const in_sy = cb[B::kSy];
          double* const in_sz = cb[B::kSz];
          uint32_t cc = 0;
          for (uint32_t i = i0; i < i1; ++i) {
            const double* hi = hot_data + 12 * std::size_t(i);
            const int mi = a.material[i];
            for (const uint32_t ce = row[i - i0]; cc < ce; ++cc) {
              const uint32_t k = bk[cc];
              const uint32_t j = nb[k];
              const double* hj = hot_data + 12 * std::size_t(j);
              in_dx[cc] = hi[0] - hj[0];
              in_dy[cc] = hi[1] - hj[1];
              in_dz[cc] = hi[2] - hj[2];
              in_ri[cc] = hi[3];
              in_rj[cc] = hj[3];
              in_dvx[cc] = hi[4] - hj[4];
              in_dvy[cc] = hi[5] - hj[5];
              in_dvz[cc] = hi[6] - hj[6];
              in_im[cc] = hi[7] + hj[7];
              in_wix[cc] = hi[8];
              in_wiy[cc] = hi[9];
              in_wiz[cc] = hi[10];
              in_iii[cc] = hi[11];
              in_iij[cc] = hj[11];
              in_wjx[cc] = hj[8];
              in_wjy[cc] = hj[9];
              in_wjz[cc] = hj[10];
              const Vec3& sp = st[k].tangential_spring;
              in_sx[cc] = sp.x;
              in_sy[cc] = sp.y;
              in_sz[cc] = sp.z;
              if (nm != 1) {
                const ContactCoefficients& c = cf[mi * nm + a.material[j]];
                cb[B::kYoungs][cc] = c.youngs;
                cb[B::kShear][cc] = c.shear;
                cb[B::kDamping][cc] = c.damping;
                cb[B::kFriction][cc] = c.friction;
                cb[B::kRolling][cc] = c.rolling;
                cb[B::kTangentialDamping][cc] = c.tangential_damping_ratio;
              }
            }
          }
          internal::LawAt<kModel>::EvaluateBatch(cb);
          const double* const o_sx = cb[B::kNsx];
          const double* const o_sy = cb[B::kNsy];
          const double* const o_sz = cb[B::kNsz];
          for (uint32_t q = 0; q < m; ++q) {
            ContactState& sk = st[bk[q]];
            if (o_ok[q] != 0.0) {
              sk.tangential_spring = Vec3{o_sx[q], o_sy[q], o_sz[q]};
              sk.flags |= ContactState::kInContact;
            } else {
              sk = ContactState{};
            }
            act[bk[q]] = sk.flags != 0 ? 1 : 0;
          }
        } else {
          uint32_t cc = 0;
          for (uint32_t i = i0; i < i1; ++i) {
            const double* hi = hot_data + 12 * std::size_t(i);
            const double xi = hi[0], yi = hi[1], zi = hi[2], ri = hi[3];
            const Vec3 vi{hi[4], hi[5], hi[6]};
            const Vec3 wi{hi[8], hi[9], hi[10]};
            const double imi = hi[7], iii = hi[11];
            const int mi = a.material[i];
            for (const uint32_t ce = row[i - i0]; cc < ce; ++cc) {
              const uint32_t k = bk[cc];
              const uint32_t j = nb[k];
              const double* hj = hot_data + 12 * std::size_t(j);
              // The pair's geometry and its accumulation terms as the batch kernel computes
              // them (contact/hertz_mindlin_law.h), for any law.
              internal::law::ParticlePair<internal::ScalarNumbers> pair;
              pair.separation = Vec3{xi - hj[0], yi - hj[1], zi - hj[2]};
              pair.radius_i = ri;
              pair.radius_j = hj[3];
              pair.velocity_difference = vi - Vec3{hj[4], hj[5], hj[6]};
              pair.spin_i = wi;
              pair.spin_j = Vec3{hj[8], hj[9], hj[10]};
              pair.inverse_mass_sum = imi + hj[7];
              pair.inverse_inertia_i = iii;
              pair.inverse_inertia_j = hj[11];
              const internal::law::PairContact<internal::ScalarNumbers> contact =
                  internal::law::PairContactGeometry<internal::ScalarNumbers>(pair, g.dt);
              const ContactCoefficients& c = cf[mi * nm + a.material[j]];
              if (!EvaluateLaw<kModel>(contact.geometry, c, st[k], out)) {
                st[k] = ContactState{};
                act[k] = 0;
                o_ok[cc] = 0.0;
                continue;
              }
              act[k] = st[k].flags != 0 ? 1 : 0;
              o_ok[cc] = 1.0;
              const internal::law::PairTerms<internal::ScalarNumbers> terms =
                  internal::law::PairAccumulationTerms<internal::ScalarNumbers>(contact, out);
              const Vec3& f = terms.force_i;
              const Vec3& tiv = terms.torque_i;
              const Vec3& tj = terms.torque_j;
              o_fx[cc] = f.x;
              o_fy[cc] = f.y;
              o_fz[cc] = f.z;
              o_tix[cc] = tiv.x;
              o_tiy[cc] = tiv.y;
              o_tiz[cc] = tiv.z;
              o_tjx[cc] = tj.x;
              o_tjy[cc] = tj.y;
              o_tjz[cc] = tj.z;
            }
          }
        }
        // Pass 3: accumulation in list order, then the walls of each particle.
        uint32_t cc = 0;
        for (uint32_t i = i0; i < i1; ++i) {
          Vec3 fi, ti;
          for (const uint32_t ce = row[i - i0]; cc < ce; ++cc) {
            if (o_ok[cc] == 0.0) continue;
            ++pc;
            fi += Vec3{o_fx[cc], o_fy[cc], o_fz[cc]};
            ti += Vec3{o_tix[cc], o_tiy[cc], o_tiz[cc]};
            double* q = acc_data + 6 * std::size_t(nrow[bk[cc]]);
            q[0] -= o_fx[cc];
            q[1] -= o_fy[cc];
            q[2] -= o_fz[cc];
            q[3] += o_tjx[cc];
            q[4] += o_tjy[cc];
            q[5] += o_tjz[cc];
          }
          const double* hi = hot_data + 12 * std::size_t(i);
          const double xi = hi[0], yi = hi[1], zi = hi[2], ri = hi[3];
          const Vec3 vi{hi[4], hi[5], hi[6]};
          const Vec3 wi{hi[8], hi[9], hi[10]};
          const double imi = hi[7], iii = hi[11];
          const int mi = a.material[i];
          // Wall contacts of particle i (same law evaluation; the other body is a wall).
          const uint32_t wb = wall_offsets[i], we = wall_offsets[i + 1];
          if (wb != we) {
            const Vec3 x{xi, yi, zi};
            uint32_t k = wb;
            while (k < we) {
              const uint32_t w = wall_cand[k].wall;
              uint32_t kend = k;
              while (kend < we && wall_cand[kend].wall == w) ++kend;
              const WallRuntime& wall = walls[w];
              const Vec3 X = wall.pose.ToBody(x);
              const ContactCoefficients& c = cf[mi * nm + wall.spec.material];
              const double touch = ri + range2_extra;
              hits.clear();
              internal::FindWallHits(wall, X, touch, wall_cand.data(), k, kend, wall_state.data(),
                                     hits);
              if (wall.kind == WallKind::kMesh && hits.size() > 1) {
                internal::MergeMeshFeatureHits(wall.mesh, std::span<WallHit>(hits),
                                               wall_state.data());
              }
              const Mat3 rot = PoseRotation(wall.pose);
              const Vec3 ref = wall.pose.ToWorld(wall.torque_reference_body);
              for (const WallHit& h : hits) {
                if (!h.keep) continue;
                g.normal = rot * internal::WallContactNormalBody(wall, X, h);
                g.overlap = ri - h.distance;
                const double ai = ri - 0.5 * g.overlap;
                const Vec3 contact = x - ai * g.normal;
                g.relative_velocity =
                    vi - ai * Cross(wi, g.normal) - wall.pose.PointVelocity(contact);
                g.relative_angular_velocity = wi - wall.pose.angular_velocity_rad_s;
                g.effective_radius = ri;
                g.effective_mass = imi > 0.0 ? 1.0 / imi : 0.0;
                g.rolling_inverse_inertia = iii;
                g.roll_coupling = -ai * iii;
                if (!EvaluateLaw<kModel>(g, c, wall_state[h.k], out)) {
                  wall_state[h.k] = ContactState{};
                  continue;
                }
                ++wc;
                const Vec3 f = out.normal_force * g.normal + out.tangential_force;
                fi += f;
                ti += out.rolling_torque - ai * Cross(g.normal, out.tangential_force);
                wf[w] -= f;
                wt[w] -= Cross(contact - ref, f) + out.rolling_torque;
              }
              k = kend;
            }
          }
          double* q = acc_data + 6 * std::size_t(i);
          q[0] += fi.x;
          q[1] += fi.y;
          q[2] += fi.z;
          q[3] += ti.x;
          q[4] += ti.y;
          q[5] += ti.z;
        }
        i0 = i1;
      }
      std::copy(wf.begin(), wf.end(), chunk_wall_force.begin() + chunk * nw);
      std::copy(wt.begin(), wt.end(), chunk_wall_torque.begin() + chunk * nw);
      chunk_done.Mark(chunk, pass);
      pending.push_back(chunk);
      finish_ready(/*wait=*/false);
    }
    finish_ready(/*wait=*/true);
    thread_pair_contacts[t] = pc;
    thread_wall_contacts[t] = wc;
    if (after == AfterForces::kKickDrift) thread_max_disp2[t] = max_disp2;
    if (t == 0) finish_seconds = finish_s;
    thread_wait_seconds[t] = wait_s;
    thread_done_time[t] = omp_get_wtime();
  }
  (void)n;
}

// ---------------------------------------------------------------------------------------
// Integration (velocity Verlet: half kick, drift, forces, half kick)
//
// The state a step reads and writes lives in `hot` (x r | v 1/m | w 1/I per particle) and
// `acc` (the reduced force and torque of the last evaluation); the store's SoA arrays are
// brought up to date only when somebody looks (SyncStore), so a step streams 144 bytes per
// particle instead of the ~400 that the store's 18 arrays plus the mirror cost. The second
// half kick of step k and the first half kick and drift of step k+1 run together, chunk by
// chunk, inside the force pass (AfterForces::kKickDrift): a chunk is kicked as soon as its
// forces are final, by the thread that computed them, while its rows are still in that
// core's cache and with no barrier between forces and kicks. They are the same two roundings
// as two separate passes, so how Step() calls are chunked (and checkpoints between them) does
// not change a bit, and neither does which thread kicked which chunk.

namespace {

// One half kick of one particle's 6 velocity components from its force/torque f[0..5].
inline void HalfKick(double* hh, const double* f, double h, const Vec3& g) {
  const double im = hh[7], ii = hh[11];
  const double gm = im > 0.0 ? 1.0 : 0.0;
  hh[4] += h * (f[0] * im + gm * g.x);
  hh[5] += h * (f[1] * im + gm * g.y);
  hh[6] += h * (f[2] * im + gm * g.z);
  hh[8] += h * f[3] * ii;
  hh[9] += h * f[4] * ii;
  hh[10] += h * f[5] * ii;
}

}  // namespace

// The first half kick and drift of a Step() call, in a region of its own (the later steps
// run theirs in the force pass). Returns the largest squared displacement since the last
// rebuild.
double Simulation::Impl::FirstKickDrift() {
  store_stale = true;
  integrate_queue.Reset(threads, chunks);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    double m2 = 0.0;
    for (int c; (c = integrate_queue.NextOwn(t)) >= 0;)
      m2 = std::max(m2, KickChunk<false, true>(c));
    thread_max_disp2[t] = m2;
  }
  return MaxDisplacement2();
}

// A max over threads, hence independent of which thread kicked which chunk.
double Simulation::Impl::MaxDisplacement2() const {
  double max_disp2 = 0.0;
  for (int t = 0; t < threads; ++t) max_disp2 = std::max(max_disp2, thread_max_disp2[t]);
  return max_disp2;
}

template <bool kSecondKick, bool kKickDrift>
double Simulation::Impl::KickChunk(int c) {
  const double h = 0.5 * dt, step_dt = dt;
  const Vec3 g = options.gravity_m_s2;
  double* hot_data = hot.data();
  const double* acc_data = acc.data();
  const double *px0 = x0.data(), *py0 = y0.data(), *pz0 = z0.data();
  double m2 = 0.0;
  for (uint32_t i = plan.part[c], end = plan.part[c + 1]; i < end; ++i) {
    double* hh = hot_data + 12 * std::size_t(i);
    const double* f = acc_data + 6 * std::size_t(i);
    if constexpr (kSecondKick) HalfKick(hh, f, h, g);
    if constexpr (kKickDrift) {
      HalfKick(hh, f, h, g);
      hh[0] += step_dt * hh[4];
      hh[1] += step_dt * hh[5];
      hh[2] += step_dt * hh[6];
      const double ddx = hh[0] - px0[i], ddy = hh[1] - py0[i], ddz = hh[2] - pz0[i];
      m2 = std::max(m2, ddx * ddx + ddy * ddy + ddz * ddz);
    }
  }
  return m2;
}

void Simulation::Impl::Advance(int64_t nsteps) {
  if (nsteps <= 0) return;
  double t0 = omp_get_wtime();
  double max_disp2 = FirstKickDrift();
  for (int64_t k = 0; k < nsteps; ++k) {
    ++step;
    UpdateWallPoses();
    const double t_drift = omp_get_wtime();
    if (need_rebuild || NeedsRebuild(max_disp2)) Rebuild(nullptr);
    const double t_rebuilt = omp_get_wtime();
    // Forces, each chunk's second half kick and (but in the last step) the next step's first
    // half kick and drift: one parallel region per step.
    const bool last = k + 1 == nsteps;
    ComputeAllForces(last ? AfterForces::kKick : AfterForces::kKickDrift);
    if (!last) max_disp2 = MaxDisplacement2();
    for (auto& w : walls) {
      w.load.impulse_n_s += dt * w.load.force_n;
      w.load.angular_impulse_n_m_s += dt * w.load.torque_n_m;
    }
    particle_steps += static_cast<int64_t>(store.size());
    const double t_end = omp_get_wtime();
    // The kicks overlap the other threads' forces; thread 0's time in them counts as
    // integration.
    seconds_integrate += (t_drift - t0) + finish_seconds;
    seconds_neighbor += t_rebuilt - t_drift;
    seconds_force += (t_end - t_rebuilt) - finish_seconds;
    t0 = t_end;
  }
}

// Step state -> store (the columns that never change, r 1/m 1/I, are copied back unchanged).
void Simulation::Impl::SyncStore() {
  if (!store_stale) return;
  store_stale = false;
  const std::size_t n = store.size();
  auto a = ParticleStoreAccess::Get(store);
  for (const PackedColumn& c : kPackedColumns) {
    double* to = a.*c.array;
    const double* from = (c.hot ? hot.data() : acc.data()) + c.column;
    const std::size_t stride = c.hot ? 12 : 6;
    for (std::size_t i = 0; i < n; ++i) to[i] = from[stride * i];
  }
}

// Adds the earlier chunks' contributions to the forces of chunk c's particles in acc, in
// fixed chunk order (bitwise reproducible). Called inside a parallel region.
void Simulation::Impl::ReduceGhosts(int c) {
  double* a = acc.data();
  for (uint32_t e = plan.reduce_begin[c]; e < plan.reduce_begin[c + 1]; ++e) {
    const double* q = a + 6 * std::size_t(plan.reduce_from[e]);
    double* p = a + 6 * std::size_t(plan.reduce_to[e]);
    for (int k = 0; k < 6; ++k) p[k] += q[k];
  }
}

// Forces at the current positions and velocities (contact loop, ghost rows reduced, wall
// loads), and what `after` asks for.
void Simulation::Impl::ComputeAllForces(AfterForces after) {
  store_stale = true;
  force_queue.Reset(threads, chunks);
  ++force_pass;
  if (uniform_model >= 0) {
    [&]<int... K>(std::integer_sequence<int, K...>) {
      ((uniform_model == K ? (ComputeForces<K>(after), true) : false) || ...);
    }
    (std::make_integer_sequence<int, internal::ContactLaws::kCount>{});
  } else {
    ComputeForces<-1>(after);
  }
  const double t_joined = omp_get_wtime();
  pair_contacts = wall_contacts = 0;
  for (int t = 0; t < threads; ++t) {
    seconds_waiting += thread_wait_seconds[t] + (t_joined - thread_done_time[t]);
    pair_contacts += thread_pair_contacts[t];
    wall_contacts += thread_wall_contacts[t];
  }
  const std::size_t nw = walls.size();
  for (std::size_t w = 0; w < nw; ++w) {
    Vec3 f, tq;
    for (int c = 0; c < chunks; ++c) {
      f += chunk_wall_force[c * nw + w];
      tq += chunk_wall_torque[c * nw + w];
    }
    walls[w].load.force_n = f;
    walls[w].load.torque_n_m = tq;
  }
}

// ---------------------------------------------------------------------------------------
// Public API

void Simulation::Step(int64_t n) { impl_->Advance(n); }

double Simulation::time_s() const { return impl_->time(); }
double Simulation::time_step_s() const { return impl_->dt; }
int64_t Simulation::step_count() const { return impl_->step; }
int64_t Simulation::particle_steps() const { return impl_->particle_steps; }
int Simulation::num_threads() const { return impl_->max_threads; }
const ParticleStore& Simulation::particles() const {
  impl_->SyncStore();
  return impl_->store;
}
const MaterialTable& Simulation::materials() const { return impl_->materials; }
int Simulation::num_walls() const { return static_cast<int>(impl_->walls.size()); }
const WallSpec& Simulation::wall(int w) const { return impl_->walls[w].spec; }
const WallLoad& Simulation::wall_load(int w) const { return impl_->walls[w].load; }
WallPose Simulation::wall_pose(int w) const { return impl_->walls[w].pose; }
const std::vector<std::string>& Simulation::warnings() const { return impl_->warnings; }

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
  impl_->need_rebuild = true;  // the wall skin depends on the motion
  return absl::OkStatus();
}

absl::StatusOr<std::vector<uint64_t>> Simulation::AddParticles(
    std::span<const ParticleInit> particles) {
  BLENDSIM_RETURN_IF_ERROR(impl_->ValidateParticles(particles, "particles", 0));
  BLENDSIM_RETURN_IF_ERROR(impl_->CheckPairsResolved(particles));
  std::vector<uint64_t> ids;
  const uint64_t first = impl_->next_id;
  for (std::size_t k = 0; k < particles.size(); ++k) ids.push_back(first + k);
  double rmin = std::numeric_limits<double>::infinity();
  for (const auto& p : particles) rmin = std::min(rmin, p.radius_m);
  if (rmin < impl_->assumed_min_radius * (1.0 - 1e-12)) {
    impl_->warnings.push_back(absl::StrFormat(
        "inserted particle radius %.4g m is below the radius %.4g m the time step and skin were "
        "set for; results may be inaccurate",
        rmin, impl_->assumed_min_radius));
  }
  impl_->SyncStore();
  impl_->AppendParticles(particles);
  impl_->Rebuild(nullptr);
  return ids;
}

std::size_t Simulation::RemoveParticlesIf(const std::function<bool(std::size_t)>& remove) {
  impl_->SyncStore();
  const std::size_t n = impl_->store.size();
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
  auto id = impl_->store.id();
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

SimulationStats Simulation::stats() const {
  const Impl& m = *impl_;
  SimulationStats s;
  s.neighbor_rebuilds = m.rebuilds;
  s.pair_candidates = static_cast<int64_t>(m.nbr.size());
  s.wall_candidates = static_cast<int64_t>(m.wall_cand.size());
  s.pair_contacts = m.pair_contacts;
  s.wall_contacts = m.wall_contacts;
  s.lost_particles = m.lost;
  std::size_t b = m.store.size() * (18 * sizeof(double) + 4 + 8) + 3 * m.x0.capacity() * 8;
  b += (m.nbr.capacity() + m.old_nbr.capacity() + m.nbr_offsets.capacity() +
        m.old_nbr_offsets.capacity() + m.wall_offsets.capacity() + m.old_wall_offsets.capacity()) *
       4;
  b += (m.nbr_state.capacity() + m.old_nbr_state.capacity() + m.wall_state.capacity() +
        m.old_wall_state.capacity()) *
       sizeof(ContactState);
  b += (m.wall_cand.capacity() + m.old_wall_cand.capacity()) * sizeof(WallCandidate);
  b += m.acc.capacity() * 8;  // forces and ghost rows
  b += m.plan.memory_bytes();
  b += m.builder.memory_bytes() + m.order.capacity() * 4 + m.hot.capacity() * 8;
  const Impl::RebuildScratch& sc = m.rebuild_scratch;
  b += (sc.keep.capacity() + sc.sub.capacity()) * 4 +
       (sc.kx.capacity() + sc.ky.capacity() + sc.kz.capacity() + sc.cost.capacity() +
        sc.kid.capacity() + std::get<0>(sc.blocks).capacity() + std::get<2>(sc.blocks).capacity()) *
           8 +
       std::get<1>(sc.blocks).capacity() * 4;
  for (const auto& v : sc.wall_cand) b += v.capacity() * sizeof(WallCandidate);
  for (const auto& w : m.walls) {
    b += w.mesh.triangles.capacity() * sizeof(internal::MeshTriangle) +
         (w.mesh.cell_start.capacity() + w.mesh.cell_items.capacity()) * 4;
  }
  s.memory_bytes = b;
  s.seconds_neighbor = m.seconds_neighbor;
  s.seconds_force = m.seconds_force;
  s.seconds_integrate = m.seconds_integrate;
  s.seconds_waiting = m.seconds_waiting;
  s.chunk_ranges = m.plan.part;
  s.chunks_moved = m.force_queue.moved();  // integrate_queue hands out homes only
  s.batch_kernel = internal::ActiveBatchKernel().name;
  return s;
}

}  // namespace blendsim::dem
