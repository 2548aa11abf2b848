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
#include "config_validation.h"
#include "contact/batch_kernel.h"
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
  state.range = 0.0;
  for (const auto& c : config.coeffs) {
    internal::DispatchContactLaw(c.model, [&](auto law) {
      state.range = std::max(state.range, decltype(law)::InteractionRange(c, rmax));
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
                                                                std::istream& checkpoint,
                                                                CheckpointUse use) {
  BLENDSIM_ASSIGN_OR_RETURN(auto sim, Create(std::move(config), /*place=*/false));
  BLENDSIM_RETURN_IF_ERROR(sim->ReadCheckpoint(checkpoint, use));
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
  BLENDSIM_RETURN_IF_ERROR(internal::ValidateOptionsAndWalls(config, s.config.nmat));
  BLENDSIM_RETURN_IF_ERROR(
      internal::ValidateParticles(config.particles, "particles", 0, s.config.nmat));

  s.config.options = o;
  s.config.max_threads = o.num_threads > 0 ? o.num_threads : omp_get_max_threads();
  s.SetUpCoefficients();
  BLENDSIM_RETURN_IF_ERROR(s.AddWalls(config.walls));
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
  BLENDSIM_ASSIGN_OR_RETURN(s.backend, internal::CreateBackend(o.backend, s));
  // Forces at t = 0, so that the first half kick of velocity Verlet uses them.
  s.backend->Rebuild(nullptr);
  s.backend->ComputeForces();
  s.config.fingerprint = s.Fingerprint();
  return std::unique_ptr<Simulation>(new Simulation(std::move(impl)));
}

// The contact coefficients of every material pair, and the one law they share (or -1).
void Simulation::Impl::SetUpCoefficients() {
  config.coeffs.resize(config.nmat * config.nmat);
  for (int a = 0; a < config.nmat; ++a) {
    for (int b = 0; b < config.nmat; ++b) {
      ContactCoefficients& c = config.coeffs[a * config.nmat + b];  // zero-initialised by resize
      internal::SetUpContactCoefficients(config.materials.interaction(a, b), c);
      c.coulomb_damping =
          config.options.coulomb_cap == SimulationOptions::CoulombCap::kTotalNormalForce ? 1.0
                                                                                         : 0.0;
    }
  }
  config.uniform_model = config.coeffs[0].model;
  for (const auto& c : config.coeffs) {
    if (c.model != config.uniform_model) config.uniform_model = -1;
  }
}

// The walls as the engine runs them (the specs are validated).
absl::Status Simulation::Impl::AddWalls(const std::vector<WallSpec>& specs) {
  for (const WallSpec& spec : specs) {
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
            absl::StrCat("walls[", walls.size(), "].mesh has only degenerate triangles"));
      }
      std::get<MeshWall>(w.spec.geometry).mesh.triangles.clear();  // kept once, in `mesh`
      w.spec.geometry = MeshWall{};
    }
    w.torque_reference_body = spec.torque_reference_m.value_or(spec.motion.axis_point_m);
    w.motion = MakeMotion(spec.motion, 0.0, Mat3{}, Vec3{});
    walls.push_back(std::move(w));
  }
  return absl::OkStatus();
}

// What a checkpoint must match: FNV-1a of the coefficients, the law slots, the materials, the
// walls' geometry, the time step, the skin, gravity and the Coulomb cap.
uint64_t Simulation::Impl::Fingerprint() const {
  std::string f;
  auto add = [&](const void* p, std::size_t n) { f.append(static_cast<const char*>(p), n); };
  // The coefficients up to `coulomb_damping` (as before the Coulomb cap option existed, so
  // that older checkpoints still match a run with the default cap), then the cap when it is
  // not the default.
  for (const auto& c : config.coeffs) add(&c, offsetof(ContactCoefficients, coulomb_damping));
  // The law slots of the laws that have parameters there (none for the Hertz laws, so that
  // their fingerprints are as before the slots existed).
  for (const auto& c : config.coeffs) {
    if (internal::ContactLawDescription(c.model).has_slot_parameters) add(c.law, sizeof c.law);
  }
  for (int m = 0; m < config.nmat; ++m) {
    const Material& mat = config.materials.material(m);
    f += mat.name;
    add(&mat.density_kg_m3, sizeof(double));
    add(&mat.shear_modulus_pa, sizeof(double));
    add(&mat.poisson_ratio, sizeof(double));
  }
  for (const auto& w : walls) {
    f += w.spec.name;
    add(&w.kind, 1);
    add(&w.point, sizeof(Vec3));
    add(&w.normal, sizeof(Vec3));
    add(&w.radius, sizeof(double));
    for (const auto& t : w.mesh.triangles) add(&t.a, 3 * sizeof(Vec3));
  }
  add(&config.dt, sizeof(double));
  add(&config.skin, sizeof(double));
  add(&config.options.gravity_m_s2, sizeof(Vec3));
  if (config.options.coulomb_cap != SimulationOptions::CoulombCap::kTotalNormalForce)
    f += "elastic-cap";
  return internal::Fnv1a(f.data(), f.size());
}

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;

// ---------------------------------------------------------------------------------------
// Walls

void Simulation::Impl::UpdateWallPoses() {
  const double t = time();
  for (auto& w : walls) w.pose = w.motion.PoseAt(t);
}

// ---------------------------------------------------------------------------------------
// Public API

void Simulation::Step(int64_t n) {
  if (n > 0) impl_->backend->Advance(n);
}

double Simulation::time_s() const { return impl_->time(); }
double Simulation::time_step_s() const { return impl_->config.dt; }
int64_t Simulation::step_count() const { return impl_->state.step; }
int64_t Simulation::particle_steps() const { return impl_->counters.particle_steps; }
int Simulation::num_threads() const { return impl_->config.max_threads; }
const ParticleStore& Simulation::particles() const {
  impl_->backend->SyncStore();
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
  internal::ValidateMotion(motion, absl::StrCat("walls[", w, "].motion"), errors);
  BLENDSIM_RETURN_IF_ERROR(errors.ToStatus());
  WallRuntime& wall = impl_->walls[w];
  wall.motion = MakeMotion(motion, impl_->time(), PoseRotation(wall.pose), wall.pose.translation_m);
  wall.pose = wall.motion.PoseAt(impl_->time());
  impl_->backend->RequestRebuild();  // the wall skin depends on the motion
  return absl::OkStatus();
}

absl::StatusOr<std::vector<uint64_t>> Simulation::AddParticles(
    std::span<const ParticleInit> particles) {
  BLENDSIM_RETURN_IF_ERROR(
      internal::ValidateParticles(particles, "particles", 0, impl_->config.nmat));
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
  impl_->backend->SyncStore();
  impl_->AppendParticles(particles);
  impl_->backend->Rebuild(nullptr);
  return ids;
}

std::size_t Simulation::RemoveParticlesIf(const std::function<bool(std::size_t)>& remove) {
  impl_->backend->SyncStore();
  const std::size_t n = impl_->state.store.size();
  std::vector<uint8_t> mask(n, 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (remove(i)) {
      mask[i] = 1;
      ++count;
    }
  }
  if (count > 0) impl_->backend->Rebuild(&mask);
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
  std::size_t b = 0;
  auto& arrays = const_cast<ParticleStore&>(store);
  ParticleStoreAccess::ForEachArray(arrays, [&](const auto& v) { b += Bytes(v); });
  return b;
}

std::size_t Simulation::Impl::Counters::memory_bytes() const {
  std::size_t b = Bytes(warnings);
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
          .counters = counters.memory_bytes()};
}

SimulationStats Simulation::stats() const {
  const Impl& m = *impl_;
  SimulationStats s;
  s.neighbor_rebuilds = m.counters.rebuilds;
  s.pair_contacts = m.counters.pair_contacts;
  s.wall_contacts = m.counters.wall_contacts;
  s.lost_particles = m.counters.lost;
  s.memory = m.MemoryReport();
  m.backend->AddStats(s);  // its lists, schedule, scratch and rows
  s.memory_bytes = s.memory.total();
  s.seconds_neighbor = m.counters.seconds_neighbor;
  s.seconds_force = m.counters.seconds_force;
  s.seconds_integrate = m.counters.seconds_integrate;
  s.seconds_waiting = m.counters.seconds_waiting;
  return s;
}

}  // namespace blendsim::dem
