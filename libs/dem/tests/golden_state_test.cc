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
#include <fstream>
#include <iterator>
#include <memory>
#include <ostream>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "binary_io.h"
#include "blendsim/dem/simulation.h"
#include "contact/batch_kernel.h"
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

// A checkpoint of format version 2, written by the engine of commit 73a384d (before the
// backend seam) from the jkr_with_hertz_mindlin drum: created, every particle but those with
// x < -8 mm and z < -12 mm removed (312 stay), 3000 steps (60 touching pairs, 46 wall
// contacts), WriteCheckpointFile. That engine's hashes of its physical state then, and after
// 200 more steps.
constexpr char kCheckpointV2[] = BLENDSIM_DEM_TEST_DATA "/checkpoint_v2_golden_drum.bin";
constexpr uint64_t kCheckpointV2Hash = 0x4e5c5ad83720038c;
constexpr uint64_t kCheckpointV2HashAfter200 = 0xbb17a485f97156dc;

std::unique_ptr<Simulation> RestoreFile(const std::string& path, Simulation::CheckpointUse use) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  auto sim = Simulation::Restore(GoldenDrum(kCases[4], 2), in, use);
  EXPECT_TRUE(sim.ok()) << sim.status();
  return sim.ok() ? std::move(*sim) : nullptr;
}

// The largest distance between the positions of the same particle in two states [m].
double LargestPositionGap(const internal::PhysicalState& a, const internal::PhysicalState& b) {
  EXPECT_EQ(a.id, b.id);
  double gap = 0.0;
  for (std::size_t i = 0; i < a.id.size() && i < b.id.size(); ++i) {
    gap = std::max(gap, Norm(a.position_m[i] - b.position_m[i]));
  }
  return gap;
}

// The version 2 file resumes on the CPU backend from its lists, bit for bit as the engine
// that wrote it continued.
TEST(CheckpointVersion2, ResumesBitForBitAsTheEngineThatWroteItContinued) {
  auto sim = RestoreFile(kCheckpointV2, Simulation::CheckpointUse::kBackendStateWhenItsOwn);
  ASSERT_NE(sim, nullptr);
  EXPECT_EQ(sim->step_count(), 3000);
  EXPECT_EQ(absl::StrFormat("%016x", HashState(internal::CapturePhysicalState(*sim))),
            absl::StrFormat("%016x", kCheckpointV2Hash));
  sim->Step(200);
  EXPECT_EQ(absl::StrFormat("%016x", HashState(internal::CapturePhysicalState(*sim))),
            absl::StrFormat("%016x", kCheckpointV2HashAfter200));
}

// Resumed from its physical state alone (the path of a backend that did not write it), the
// version 2 file gives the same physical state exactly, and after 200 steps positions within
// 1e-12 m (1e-9 of a radius) of the bitwise continuation: the lists are built afresh, so the
// sums run in another order.
TEST(CheckpointVersion2, ResumesFromItsPhysicalStateToRounding) {
  auto own = RestoreFile(kCheckpointV2, Simulation::CheckpointUse::kBackendStateWhenItsOwn);
  auto physical = RestoreFile(kCheckpointV2, Simulation::CheckpointUse::kPhysicalState);
  ASSERT_NE(own, nullptr);
  ASSERT_NE(physical, nullptr);
  const internal::PhysicalState at = internal::CapturePhysicalState(*physical);
  EXPECT_EQ(absl::StrFormat("%016x", HashState(at)), absl::StrFormat("%016x", kCheckpointV2Hash));
  EXPECT_EQ(at.pair_history.size(), 60u);
  EXPECT_EQ(at.wall_history.size(), 46u);
  EXPECT_TRUE(physical->warnings().empty() ||
              physical->warnings().back().find("dropped") == std::string::npos);
  own->Step(200);
  physical->Step(200);
  const internal::PhysicalState a = internal::CapturePhysicalState(*own);
  const internal::PhysicalState b = internal::CapturePhysicalState(*physical);
  const double gap = LargestPositionGap(a, b);
  RecordProperty("largest_position_gap_m", absl::StrFormat("%.3g", gap));
  EXPECT_LT(gap, 1e-12);
  EXPECT_EQ(a.pair_history.size(), b.pair_history.size());
}

// A version 3 checkpoint holds the physical state and the backend's section: it resumes bit for
// bit from the section, and from the physical state to the same state exactly at the restore.
TEST(CheckpointVersion3, ResumesFromTheBackendSectionOrFromThePhysicalState) {
  auto created = Simulation::Create(GoldenDrum(kCases[4], 2));
  ASSERT_TRUE(created.ok()) << created.status();
  Simulation& sim = **created;
  sim.Step(300);
  std::stringstream checkpoint;
  ASSERT_TRUE(sim.WriteCheckpoint(checkpoint).ok());
  const uint64_t at = HashState(internal::CapturePhysicalState(sim));
  sim.Step(100);
  const internal::PhysicalState continued = internal::CapturePhysicalState(sim);
  for (const auto use : {Simulation::CheckpointUse::kBackendStateWhenItsOwn,
                         Simulation::CheckpointUse::kPhysicalState}) {
    std::stringstream in(checkpoint.str());
    auto restored = Simulation::Restore(GoldenDrum(kCases[4], 2), in, use);
    ASSERT_TRUE(restored.ok()) << restored.status();
    EXPECT_EQ(HashState(internal::CapturePhysicalState(**restored)), at);
    (*restored)->Step(100);
    const internal::PhysicalState s = internal::CapturePhysicalState(**restored);
    if (use == Simulation::CheckpointUse::kBackendStateWhenItsOwn) {
      EXPECT_EQ(HashState(s), HashState(continued));
    } else {
      const double gap = LargestPositionGap(s, continued);
      RecordProperty("largest_position_gap_m", absl::StrFormat("%.3g", gap));
      EXPECT_LT(gap, 1e-12);
    }
  }
}

// A checkpoint's bytes, and where the backend's name (u64 3, "cpu") and the section's length
// (u64, the section after it) are.
struct CheckpointBytes {
  std::string bytes;
  std::size_t name_at = std::string::npos;
  std::size_t length_at = std::string::npos;
};

CheckpointBytes CheckpointOf(const Simulation& sim) {
  std::stringstream checkpoint;
  EXPECT_TRUE(sim.WriteCheckpoint(checkpoint).ok());
  CheckpointBytes c{.bytes = checkpoint.str()};
  const std::string name("\x03\0\0\0\0\0\0\0cpu", 11);
  c.name_at = c.bytes.rfind(name);
  if (c.name_at != std::string::npos) c.length_at = c.name_at + name.size();
  return c;
}

// A backend section that does not fit is refused before anything changes.
TEST(CheckpointVersion3, RefusesACorruptBackendSectionAndKeepsTheRun) {
  auto created = Simulation::Create(GoldenDrum(kCases[2], 2));
  ASSERT_TRUE(created.ok()) << created.status();
  Simulation& sim = **created;
  sim.Step(50);
  CheckpointBytes c = CheckpointOf(sim);
  ASSERT_NE(c.length_at, std::string::npos);
  std::string& bytes = c.bytes;
  // The section: u32 version, f64 wall skin, u8 pending, then x0's count, n. Make that n + 1.
  const std::size_t count_at = c.length_at + 8 + 4 + 8 + 1;
  uint64_t count;
  std::memcpy(&count, bytes.data() + count_at, sizeof count);
  ASSERT_EQ(count, sim.particles().size());
  ++count;
  std::memcpy(bytes.data() + count_at, &count, sizeof count);
  sim.Step(10);
  const uint64_t before = HashState(internal::CapturePhysicalState(sim));
  std::stringstream in(bytes);
  const absl::Status status = sim.ReadCheckpoint(in);
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << status;
  EXPECT_NE(status.message().find("cpu backend section"), std::string::npos) << status;
  EXPECT_EQ(sim.step_count(), 60);
  EXPECT_EQ(HashState(internal::CapturePhysicalState(sim)), before);
}

// The section's recorded length must be what the backend reads: four bytes more (and four
// bytes of padding before the end marker) are refused, and the run is as it was.
TEST(CheckpointVersion3, RefusesASectionLongerThanItsContent) {
  auto created = Simulation::Create(GoldenDrum(kCases[2], 2));
  ASSERT_TRUE(created.ok()) << created.status();
  Simulation& sim = **created;
  sim.Step(50);
  CheckpointBytes c = CheckpointOf(sim);
  ASSERT_NE(c.length_at, std::string::npos);
  std::string& bytes = c.bytes;
  uint64_t length;
  std::memcpy(&length, bytes.data() + c.length_at, sizeof length);
  ASSERT_EQ(c.length_at + 8 + length + 4, bytes.size());
  length += 4;
  std::memcpy(bytes.data() + c.length_at, &length, sizeof length);
  bytes.insert(bytes.size() - 4, "pad!");
  const uint64_t before = HashState(internal::CapturePhysicalState(sim));
  std::stringstream in(bytes);
  const absl::Status status = sim.ReadCheckpoint(in);
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << status;
  EXPECT_NE(status.message().find("backend section length"), std::string::npos) << status;
  EXPECT_EQ(HashState(internal::CapturePhysicalState(sim)), before);
  // The same file from its physical state passes the section over: it loads.
  std::stringstream again(bytes);
  EXPECT_TRUE(sim.ReadCheckpoint(again, Simulation::CheckpointUse::kPhysicalState).ok());
}

// A section length beyond the end of the file is refused whether the section is read (its
// own backend) or passed over (the physical state), and the run is as it was.
TEST(CheckpointVersion3, RefusesASectionLengthBeyondTheFile) {
  auto created = Simulation::Create(GoldenDrum(kCases[2], 2));
  ASSERT_TRUE(created.ok()) << created.status();
  Simulation& sim = **created;
  sim.Step(50);
  CheckpointBytes c = CheckpointOf(sim);
  ASSERT_NE(c.length_at, std::string::npos);
  const uint64_t length = uint64_t(1) << 40;
  std::memcpy(c.bytes.data() + c.length_at, &length, sizeof length);
  sim.Step(10);
  const uint64_t before = HashState(internal::CapturePhysicalState(sim));
  for (const auto use : {Simulation::CheckpointUse::kBackendStateWhenItsOwn,
                         Simulation::CheckpointUse::kPhysicalState}) {
    std::stringstream in(c.bytes);
    const absl::Status status = sim.ReadCheckpoint(in, use);
    EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << status;
    EXPECT_NE(status.message().find("backend section"), std::string::npos) << status;
    EXPECT_EQ(sim.step_count(), 60);
    EXPECT_EQ(HashState(internal::CapturePhysicalState(sim)), before);
  }
}

// A version 1 file is a version 2 file without the chunk ranges: made here from the version 2
// file. It loads, its ranges are drawn again, and it runs on; a version above 3 is refused.
TEST(CheckpointVersion1, LoadsAndRecomputesTheRanges) {
  std::ifstream file(kCheckpointV2, std::ios::binary);
  ASSERT_TRUE(file) << kCheckpointV2;
  const std::string v2((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  // The ranges of one chunk: u64 count 2, u32 0, u32 n (312), before "END!".
  const std::size_t ranges = 8 + 4 * 2;
  uint32_t n;
  std::memcpy(&n, v2.data() + v2.size() - 8, 4);
  ASSERT_EQ(n, 312u);
  std::string v1 = v2.substr(0, v2.size() - 4 - ranges) + "END!";
  const uint32_t one = 1;
  std::memcpy(v1.data() + 8, &one, 4);
  std::stringstream old(v1);
  auto resumed = Simulation::Restore(GoldenDrum(kCases[4], 2), old);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ((*resumed)->step_count(), 3000);
  EXPECT_EQ((*resumed)->stats().chunk_ranges, (std::vector<uint32_t>{0, 312}));
  EXPECT_EQ(HashState(internal::CapturePhysicalState(**resumed)), kCheckpointV2Hash);
  (*resumed)->Step(10);
  EXPECT_EQ((*resumed)->step_count(), 3010);
  std::string future = v2;
  const uint32_t four = 4;
  std::memcpy(future.data() + 8, &four, 4);
  std::stringstream in(future);
  const absl::Status status = (*resumed)->ReadCheckpoint(in);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
  EXPECT_EQ((*resumed)->step_count(), 3010);
}

// A version 2 file whose pair list names a particle beyond its n is refused, whichever way it
// is resumed, and the run is as it was: its lists are checked once, as they are read, before
// the CPU backend takes them over.
TEST(CheckpointVersion2, RefusesANeighbourBeyondItsParticlesAndKeepsTheRun) {
  std::ifstream file(kCheckpointV2, std::ios::binary);
  ASSERT_TRUE(file) << kCheckpointV2;
  std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  // The pair list's offsets: u64 count n + 1 (313), then u32 0 first; then the neighbours'
  // u64 count, the last offset, and the neighbours.
  const uint64_t offsets = 313;
  const uint32_t first = 0;
  std::string head(reinterpret_cast<const char*>(&offsets), 8);
  head.append(reinterpret_cast<const char*>(&first), 4);
  const std::size_t at = bytes.find(head);
  ASSERT_NE(at, std::string::npos);
  const std::size_t nbr_at = at + 8 + 4 * offsets;
  uint32_t last;
  uint64_t pairs;
  std::memcpy(&last, bytes.data() + nbr_at - 4, 4);
  std::memcpy(&pairs, bytes.data() + nbr_at, 8);
  ASSERT_EQ(pairs, last);
  ASSERT_GT(pairs, 0u);
  const uint32_t beyond = 312;
  std::memcpy(bytes.data() + nbr_at + 8, &beyond, 4);

  auto sim = RestoreFile(kCheckpointV2, Simulation::CheckpointUse::kBackendStateWhenItsOwn);
  ASSERT_NE(sim, nullptr);
  sim->Step(10);
  const uint64_t before = HashState(internal::CapturePhysicalState(*sim));
  for (const auto use : {Simulation::CheckpointUse::kBackendStateWhenItsOwn,
                         Simulation::CheckpointUse::kPhysicalState}) {
    std::stringstream in(bytes);
    const absl::Status status = sim->ReadCheckpoint(in, use);
    EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << status;
    EXPECT_NE(status.message().find("neighbour index"), std::string::npos) << status;
    EXPECT_EQ(sim->step_count(), 3010);
    EXPECT_EQ(HashState(internal::CapturePhysicalState(*sim)), before);
  }
}

// A checkpoint of a backend this build does not have (here: its name changed to "gpu") resumes
// from its physical state: the same state hash at the restore, and the run goes on.
TEST(CheckpointVersion3, AnotherBackendsCheckpointResumesFromThePhysicalState) {
  auto created = Simulation::Create(GoldenDrum(kCases[4], 2));
  ASSERT_TRUE(created.ok()) << created.status();
  (*created)->Step(200);
  CheckpointBytes c = CheckpointOf(**created);
  ASSERT_NE(c.name_at, std::string::npos);
  std::string& bytes = c.bytes;
  bytes.replace(c.name_at + 8, 3, "gpu");
  std::stringstream in(bytes);
  auto restored = Simulation::Restore(GoldenDrum(kCases[4], 2), in);
  ASSERT_TRUE(restored.ok()) << restored.status();
  EXPECT_EQ(HashState(internal::CapturePhysicalState(**restored)),
            HashState(internal::CapturePhysicalState(**created)));
  // The lists were built afresh: one rebuild more than the run that wrote it.
  EXPECT_EQ((*restored)->stats().neighbor_rebuilds, (*created)->stats().neighbor_rebuilds + 1);
  (*restored)->Step(10);
  EXPECT_EQ((*restored)->step_count(), 210);
}

// A vector whose count is larger than the data fails at the end of the data, without
// allocating what the count claims (2^33 doubles would be 64 GiB).
TEST(BinaryReader, ACorruptCountFailsWithoutAllocatingIt) {
  std::string bytes(8, '\0');
  const uint64_t count = uint64_t(1) << 33;
  std::memcpy(bytes.data(), &count, 8);
  bytes += std::string(100, 'x');
  std::istringstream in(bytes);
  internal::BinaryReader r(in);
  std::vector<double> v;
  EXPECT_FALSE(r.Vector(v));
  EXPECT_LT(v.capacity() * sizeof(double), std::size_t(4) << 20);
  std::istringstream again(bytes);
  internal::BinaryReader r2(again);
  std::string s;
  EXPECT_FALSE(r2.String(s, uint64_t(1) << 40));
  EXPECT_LT(s.capacity(), std::size_t(4) << 20);
}

// A counting writer counts what a stream writer writes; a vector read whole holds its size and
// no more; a reader limited to a record's bytes refuses to read beyond them.
TEST(BinaryReader, ReadsWholeVectorsAtTheirSizeAndStopsAtItsLimit) {
  std::vector<double> values(400'000);  // 3.2 MB: four blocks
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 0.5 * static_cast<double>(i);
  std::stringstream bytes;
  internal::BinaryWriter w(bytes);
  internal::BinaryWriter counter;
  w.Vector(values);
  counter.Vector(values);
  w.Pod(uint32_t{7});
  counter.Pod(uint32_t{7});
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w.bytes(), bytes.str().size());
  EXPECT_EQ(counter.bytes(), w.bytes());

  internal::BinaryReader r(bytes);
  std::vector<double> read;
  ASSERT_TRUE(r.Vector(read));
  EXPECT_EQ(read, values);
  EXPECT_EQ(read.capacity(), read.size());

  std::istringstream in(bytes.str());
  internal::BinaryReader limited(in, 8 + 8 * 1000);
  EXPECT_FALSE(limited.Vector(read));  // 400,000 elements do not fit in 1,000
  std::istringstream again(bytes.str());
  internal::BinaryReader skipping(again, 100);
  EXPECT_TRUE(skipping.Skip(60));
  EXPECT_EQ(skipping.left(), 40u);
  EXPECT_FALSE(skipping.Skip(41));
  uint64_t count = 0;
  std::istringstream whole(bytes.str());
  internal::BinaryReader exact(whole, 8);
  EXPECT_TRUE(exact.Pod(count));
  EXPECT_EQ(count, values.size());
  EXPECT_FALSE(exact.Pod(count));
}

TEST(Backend, AnUnknownBackendIsRefusedNamingTheField) {
  SimulationConfig config = GoldenDrum(kCases[2], 1);
  config.options.backend = "cuda";
  const auto sim = Simulation::Create(std::move(config));
  ASSERT_FALSE(sim.ok());
  EXPECT_EQ(sim.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(sim.status().message().find("options.backend must be one of cpu; got \"cuda\""),
            std::string::npos)
      << sim.status();
}

}  // namespace
}  // namespace blendsim::dem
