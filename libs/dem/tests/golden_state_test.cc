// Golden state: each case runs a small rotating mesh drum with a plane floor for a few hundred
// steps and hashes its physical state (internal::CapturePhysicalState: particles by id, contact
// history by the ids of its bodies, wall poses and loads, time) with FNV-1a over the IEEE bytes
// of every field, in the order of HashState below. The hash is independent of the engine's
// layout (particle order, list positions, packed rows, checkpoint format), so a refactor of the
// engine must reproduce it exactly.
//
// These hashes pin the engine's bits on x86-64 with -ffp-contract=off (the build's flags). A
// deliberate physics change updates the table in the same commit and says why. They were
// recorded from the engine of commit 1906a61 (before the force pass was split into steps).
//
// The cases cover the Hertz-Mindlin batch kernel (one and two materials, the second with
// per-contact coefficients), JKR (the per-pair path of a uniform law), the linear spring-dashpot
// (per-pair path of a law with slot parameters), a JKR/Hertz-Mindlin mixture (the per-contact
// law dispatch), insertion and removal, a mesh wall and a plane wall, rolling friction in every
// pair. Each runs with every kernel variant this CPU supports; the thread-independent case also
// on 1, 2 and 3 threads. The rolling law (constant directional torque) keeps no history of its
// own: ContactState is all the history there is.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "blendsim/dem/simulation.h"
#include "contact/hertz_mindlin_batch.h"
#include "gtest/gtest.h"
#include "physical_state.h"

namespace blendsim::dem {
namespace {

// FNV-1a, 64 bit (Fowler, Noll, Vo; offset basis and prime from the reference description).
class Fnv1a {
 public:
  void Bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < size; ++k) {
      hash_ ^= p[k];
      hash_ *= 1099511628211ull;
    }
  }
  template <typename T>
  void Value(const T& v) {
    static_assert(std::is_arithmetic_v<T>);
    Bytes(&v, sizeof v);
  }
  void Vector(const Vec3& v) {
    Value(v.x);
    Value(v.y);
    Value(v.z);
  }
  uint64_t hash() const { return hash_; }

 private:
  uint64_t hash_ = 1469598103934665603ull;
};

void HashContactState(Fnv1a& h, const internal::ContactState& s) {
  h.Vector(s.tangential_spring);
  h.Value(s.contact_radius);
  h.Value(s.flags);
}

uint64_t HashState(const internal::PhysicalState& s) {
  Fnv1a h;
  h.Value(s.step);
  h.Value(s.time_s);
  h.Value(static_cast<uint64_t>(s.id.size()));
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    h.Value(s.id[i]);
    h.Vector(s.position_m[i]);
    h.Vector(s.velocity_m_s[i]);
    h.Vector(s.angular_velocity_rad_s[i]);
    h.Vector(s.force_n[i]);
    h.Vector(s.torque_n_m[i]);
    h.Value(s.radius_m[i]);
    h.Value(s.inv_mass_1_kg[i]);
    h.Value(s.inv_inertia_1_kg_m2[i]);
    h.Value(s.material[i]);
  }
  h.Value(static_cast<uint64_t>(s.pair_history.size()));
  for (const internal::PairHistory& p : s.pair_history) {
    h.Value(p.id_a);
    h.Value(p.id_b);
    HashContactState(h, p.state);
  }
  h.Value(static_cast<uint64_t>(s.wall_history.size()));
  for (const internal::WallHistory& w : s.wall_history) {
    h.Value(w.id);
    h.Value(w.wall);
    h.Value(w.feature);
    HashContactState(h, w.state);
  }
  for (std::size_t w = 0; w < s.wall_pose.size(); ++w) {
    const WallPose& p = s.wall_pose[w];
    for (const auto& row : p.rotation)
      for (const double r : row) h.Value(r);
    h.Vector(p.translation_m);
    h.Vector(p.angular_velocity_rad_s);
    h.Vector(p.velocity_m_s);
    h.Vector(p.axis_point_m);
    const WallLoad& l = s.wall_load[w];
    h.Vector(l.force_n);
    h.Vector(l.torque_n_m);
    h.Vector(l.impulse_n_s);
    h.Vector(l.angular_impulse_n_m_s);
  }
  return h.hash();
}

enum class Law { kHertzMindlin, kJkr, kLinearSpring, kJkrWithHertzMindlin };

struct GoldenCase {
  const char* name = "";
  Law law = Law::kHertzMindlin;
  int materials = 1;
  bool thread_independent_chunks = false;
  bool insert_and_remove = false;
  uint64_t expected = 0;
};

Material DrumMaterial(const char* name, double shear_modulus_pa, double density, double e,
                      double mu, double mu_r, Law law) {
  Material m;
  m.name = name;
  m.density_kg_m3 = density;
  m.poisson_ratio = 0.25;
  m.shear_modulus_pa = shear_modulus_pa;
  InteractionParams p;
  p.restitution = e;
  p.static_friction = mu;
  p.rolling_friction = mu_r;
  switch (law) {
    case Law::kHertzMindlin:
      p.contact_model = "hertz_mindlin";
      break;
    case Law::kJkr:
    case Law::kJkrWithHertzMindlin:
      p.contact_model = "hertz_mindlin_jkr";
      m.surface_energy_j_m2 = 0.05;
      break;
    case Law::kLinearSpring:
      p.contact_model = "linear_spring_dashpot";
      p.parameters["normal_stiffness_n_m"] = 2000.0;
      break;
  }
  m.self = p;
  return m;
}

// A mesh drum (radius 30 mm, 30 mm long, closed by two caps, 60 rpm about y) with a plane
// floor across its bottom, filled with a loose lattice of spheres of radius 1 mm +- 5 % moving
// at up to 0.3 m/s: they collide with each other and the walls within a few tens of steps.
SimulationConfig GoldenDrum(const GoldenCase& k, int threads) {
  SimulationConfig c;
  c.materials.materials.push_back(DrumMaterial("a", 1e7, 1500, 0.3, 0.4, 0.2, k.law));
  if (k.materials > 1) {
    c.materials.materials.push_back(
        DrumMaterial("b", 2e7, 2500, 0.5, 0.3, 0.1,
                     k.law == Law::kJkrWithHertzMindlin ? Law::kHertzMindlin : k.law));
  }
  c.options.time_step_s = 1e-5;
  c.options.gravity_m_s2 = {0, 0, -9.81};
  c.options.num_threads = threads;
  c.options.thread_independent_chunks = k.thread_independent_chunks;
  TriangleMesh mesh;
  const int nth = 48;
  const double rd = 0.03, half = 0.015;
  for (int s = 0; s < nth; ++s) {
    const double a0 = 2 * M_PI * s / nth, a1 = 2 * M_PI * (s + 1) / nth;
    const Vec3 p0{rd * std::cos(a0), -half, rd * std::sin(a0)},
        p1{rd * std::cos(a1), -half, rd * std::sin(a1)};
    const Vec3 q0{p0.x, half, p0.z}, q1{p1.x, half, p1.z};
    mesh.triangles.push_back({p0, p1, q1});
    mesh.triangles.push_back({p0, q1, q0});
    mesh.triangles.push_back({Vec3{0, -half, 0}, p1, p0});
    mesh.triangles.push_back({Vec3{0, half, 0}, q0, q1});
  }
  WallSpec drum;
  drum.name = "drum";
  drum.geometry = MeshWall{mesh};
  drum.motion.axis_direction = {0, 1, 0};
  drum.motion.speed_rpm = 60;
  c.walls.push_back(drum);
  WallSpec floor;
  floor.name = "floor";
  floor.material = k.materials - 1;
  floor.geometry = PlaneWall{{0, 0, -0.0262}, {0, 0, 1}};
  c.walls.push_back(floor);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int index = 0;
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 12; ++j)
      for (int l = 0; l < 11; ++l) {
        const Vec3 x{-0.0259 + i * 2.25e-3, -0.0124 + j * 2.25e-3, -0.0250 + l * 2.25e-3};
        if (x.x * x.x + x.z * x.z > 0.0275 * 0.0275) continue;
        ParticleInit p;
        p.position_m = x + 5e-5 * Vec3{u(rng), u(rng), u(rng)};
        p.radius_m = 1e-3 * (1 + 0.05 * u(rng));
        p.velocity_m_s = 0.3 * Vec3{u(rng), u(rng), u(rng)};
        p.material = index++ % k.materials;
        c.particles.push_back(p);
      }
  return c;
}

struct Outcome {
  uint64_t hash = 0;
  SimulationStats stats;
  internal::PhysicalState state;
};

Outcome RunCase(const GoldenCase& k, int threads) {
  auto created = Simulation::Create(GoldenDrum(k, threads));
  EXPECT_TRUE(created.ok()) << created.status();
  if (!created.ok()) return {};
  Simulation& sim = **created;
  sim.Step(250);
  if (k.insert_and_remove) {
    std::vector<ParticleInit> added;
    for (int i = 0; i < 100; ++i) {
      ParticleInit p;
      p.position_m = {-0.01 + (i % 10) * 2.2e-3, -0.01 + (i / 10) * 2.2e-3, 0.02};
      p.radius_m = 1e-3;
      p.material = i % k.materials;
      added.push_back(p);
    }
    EXPECT_TRUE(sim.AddParticles(added).ok());
    sim.Step(50);
    const auto x = sim.particles().x();
    EXPECT_GT(sim.RemoveParticlesIf([&](std::size_t i) { return x[i] > 0.015; }), 50u);
  }
  sim.Step(k.insert_and_remove ? 100 : 150);
  Outcome o;
  o.state = internal::CapturePhysicalState(sim);
  o.hash = HashState(o.state);
  o.stats = sim.stats();
  return o;
}

const GoldenCase kCases[] = {
    {.name = "hertz_mindlin_batch_kernel",
     .law = Law::kHertzMindlin,
     .thread_independent_chunks = true,
     .expected = 0xbefdcce1ee76e910},
    {.name = "hertz_mindlin_two_materials_insert_remove",
     .law = Law::kHertzMindlin,
     .materials = 2,
     .insert_and_remove = true,
     .expected = 0x5d6030a8ace1efd7},
    {.name = "jkr", .law = Law::kJkr, .expected = 0x53c5d4afdf6eec02},
    {.name = "linear_spring_dashpot", .law = Law::kLinearSpring, .expected = 0x8c0e413bade78143},
    {.name = "jkr_with_hertz_mindlin",
     .law = Law::kJkrWithHertzMindlin,
     .materials = 2,
     .expected = 0x6e3992773d214a35},
};

void PrintTo(const GoldenCase& k, std::ostream* os) { *os << k.name; }

class GoldenState : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenState, EveryKernelVariantReproducesTheRecordedHash) {
  const GoldenCase& k = GetParam();
  int variants = 0;
  for (const internal::BatchKernel& kernel : internal::BatchKernels()) {
    if (!kernel.cpu_supports()) continue;
    ++variants;
    internal::SetBatchKernelForTesting(&kernel);
    const Outcome o = RunCase(k, 2);
    internal::SetBatchKernelForTesting(nullptr);
    EXPECT_EQ(o.stats.batch_kernel, kernel.name);
    EXPECT_EQ(absl::StrFormat("%016x", o.hash), absl::StrFormat("%016x", k.expected))
        << k.name << " with kernel " << kernel.name;
    // The case exercises what it claims: touching pairs and wall contacts at the end.
    EXPECT_GT(o.stats.pair_contacts, 50) << kernel.name;
    EXPECT_GT(o.stats.wall_contacts, 4) << kernel.name;
    EXPECT_EQ(o.state.pair_history.size(), static_cast<std::size_t>(o.stats.pair_contacts));
    EXPECT_GE(o.state.wall_history.size(), static_cast<std::size_t>(o.stats.wall_contacts));
  }
  EXPECT_GE(variants, 1);
  RecordProperty("kernel_variants", variants);
}

INSTANTIATE_TEST_SUITE_P(Drum, GoldenState, ::testing::ValuesIn(kCases),
                         [](const auto& test_param) { return std::string(test_param.param.name); });

// With thread_independent_chunks the hash does not depend on the thread count.
TEST(GoldenStateThreads, OneTwoAndThreeThreadsGiveTheRecordedHash) {
  const GoldenCase& k = kCases[0];
  ASSERT_TRUE(k.thread_independent_chunks);
  for (const int threads : {1, 2, 3}) {
    const Outcome o = RunCase(k, threads);
    EXPECT_EQ(absl::StrFormat("%016x", o.hash), absl::StrFormat("%016x", k.expected))
        << threads << " threads";
    EXPECT_GE(o.stats.chunk_ranges.size(), 4u);  // >= 3 chunks: three threads have work
  }
}

// The hash sees every part of the state: changing one history entry's bit changes it.
TEST(GoldenStateHash, ChangesWithOneBitOfTheHistory) {
  const Outcome o = RunCase(kCases[2], 2);
  ASSERT_FALSE(o.state.pair_history.empty());
  internal::PhysicalState changed = o.state;
  float& a = changed.pair_history.back().state.contact_radius;
  uint32_t bits;
  std::memcpy(&bits, &a, sizeof bits);
  bits ^= 1u;
  std::memcpy(&a, &bits, sizeof bits);
  EXPECT_NE(HashState(changed), o.hash);
  EXPECT_EQ(HashState(o.state), o.hash);
}

}  // namespace
}  // namespace blendsim::dem
