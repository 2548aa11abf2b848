// Conservation and reproducibility scenarios.
//   energy: elastic (e = 1), frictionless particles in a box of planes, no gravity; the
//     reference is the initial total energy, kinetic plus Hertz elastic energy
//     (8/15) E* sqrt(R*) delta^(5/2) of every contact, computed here independently;
//   momentum: a free cluster with friction, rolling friction and damping keeps its linear and
//     angular momentum (about the origin, spin included);
//   determinism and checkpoint/restart: bitwise equality of particle arrays; a checkpoint of an
//     earlier engine version still loads.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>

#include "contact/batch_kernel.h"
#include "gtest/gtest.h"
#include "test_util.h"

namespace blendsim::dem {
namespace {

using testing::MakeMaterial;
using testing::MustCreate;
using testing::Sphere;

std::vector<ParticleInit> Lattice(int n_side, double spacing, double r, double speed, unsigned seed,
                                  Vec3 origin = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<ParticleInit> out;
  for (int i = 0; i < n_side; ++i)
    for (int j = 0; j < n_side; ++j)
      for (int k = 0; k < n_side; ++k) {
        const Vec3 x = origin + Vec3{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing};
        out.push_back(
            Sphere(x, speed * Vec3{u(rng), u(rng), u(rng)}, r * (0.8 + 0.2 * u(rng) * u(rng))));
      }
  return out;
}

double TotalEnergy(const Simulation& sim, double estar_pair, double estar_wall, double box) {
  const ParticleStore& p = sim.particles();
  double e = sim.kinetic_energy_j();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = Norm(p.position(i) - p.position(j));
      const double overlap = p.radius()[i] + p.radius()[j] - d;
      if (overlap > 0) {
        const double rs = p.radius()[i] * p.radius()[j] / (p.radius()[i] + p.radius()[j]);
        e += 8.0 / 15.0 * estar_pair * std::sqrt(rs) * std::pow(overlap, 2.5);
      }
    }
    const double c[3] = {p.x()[i], p.y()[i], p.z()[i]};
    for (double q : c) {
      for (double dist : {q, box - q}) {
        const double overlap = p.radius()[i] - dist;
        if (overlap > 0)
          e += 8.0 / 15.0 * estar_wall * std::sqrt(p.radius()[i]) * std::pow(overlap, 2.5);
      }
    }
  }
  return e;
}

// Measured: relative energy drift 3.0e-5 over 20000 steps (about 200 collisions per
// particle); the bound asserted is 1e-4.
TEST(EnergyConservation, ElasticFrictionlessBoxConservesEnergy) {
  const double E = 1e7, nu = 0.3, rho = 1000, r = 1e-3, box = 10 * 2.4e-3;
  auto cfg = testing::OneMaterialConfig(MakeMaterial(E, nu, rho, 1.0, 0.0), 0.0);
  cfg.options.time_step_s.reset();
  cfg.options.rayleigh_fraction = 0.1;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 n{}, p{};
    (axis == 0 ? n.x : axis == 1 ? n.y : n.z) = 1.0;
    cfg.walls.push_back(testing::Plane(p, n));
    Vec3 q{};
    (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = box;
    cfg.walls.push_back(testing::Plane(q, -n));
  }
  cfg.particles = Lattice(10, 2.4e-3, r, 0.5, 7);
  auto sim = MustCreate(std::move(cfg));
  const double estar = E / (2 * (1 - nu * nu));
  const double e0 = TotalEnergy(*sim, estar, estar, box);
  double worst = 0.0;
  for (int chunk = 0; chunk < 20; ++chunk) {
    sim->Step(1000);
    worst = std::max(worst, std::abs(TotalEnergy(*sim, estar, estar, box) / e0 - 1.0));
  }
  RecordProperty("max_relative_energy_drift", std::to_string(worst));
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(sim->stats().pair_contacts + sim->stats().wall_contacts, 0);
}

Vec3 AngularMomentum(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  Vec3 l;
  for (std::size_t i = 0; i < p.size(); ++i) {
    l += (1.0 / p.inv_mass()[i]) * Cross(p.position(i), p.velocity(i));
    l += (1.0 / p.inv_inertia()[i]) * p.angular_velocity(i);
  }
  return l;
}

TEST(MomentumConservation, FreeClusterWithFrictionAndRollingKeepsMomentum) {
  auto cfg = testing::OneMaterialConfig(MakeMaterial(1e7, 0.3, 1000, 0.5, 0.5, 0.2), 0.0);
  cfg.options.time_step_s.reset();
  // A dense cluster (spacing below the diameter) that explodes and collides.
  cfg.particles = Lattice(6, 1.9e-3, 1e-3, 0.3, 11);
  auto sim = MustCreate(std::move(cfg));
  const Vec3 p0 = sim->total_momentum_kg_m_s();
  const Vec3 l0 = AngularMomentum(*sim);
  const double scale_p = 216 * 4.2e-6 * 0.3;  // sum of |m v|
  const double scale_l = scale_p * 1e-2;
  sim->Step(3000);
  EXPECT_GT(sim->stats().neighbor_rebuilds, 1);
  const Vec3 p1 = sim->total_momentum_kg_m_s();
  const Vec3 l1 = AngularMomentum(*sim);
  EXPECT_LT(Norm(p1 - p0), 1e-12 * scale_p);
  EXPECT_LT(Norm(l1 - l0), 1e-12 * scale_l);
}

// A rotating mesh drum half full of particles, with gravity, on two threads.
SimulationConfig DrumConfig(int threads) {
  Material m = MakeMaterial(1e7 * 2.5, 0.25, 1500, 0.3, 0.4, 0.2);
  auto cfg = testing::OneMaterialConfig(m, 1e-5);
  cfg.options.gravity_m_s2 = {0, 0, -9.81};
  cfg.options.num_threads = threads;
  // Mesh cylinder of radius 0.03 m around y, length 0.03 m, closed by two caps.
  TriangleMesh mesh;
  const int nth = 48;
  const double rd = 0.03, half = 0.015;
  for (int k = 0; k < nth; ++k) {
    const double a0 = 2 * M_PI * k / nth, a1 = 2 * M_PI * (k + 1) / nth;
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
  cfg.walls.push_back(drum);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 12; ++j)
      for (int k = 0; k < 10; ++k) {
        const Vec3 x{-0.024 + i * 2.4e-3, -0.0135 + j * 2.3e-3, -0.028 + k * 2.4e-3};
        if (x.x * x.x + x.z * x.z > 0.0285 * 0.0285) continue;
        cfg.particles.push_back(
            Sphere(x + 1e-4 * Vec3{u(rng), u(rng), u(rng)}, {}, 1e-3 * (1 + 0.1 * u(rng))));
      }
  return cfg;
}

bool SameState(const Simulation& a, const Simulation& b) {
  const ParticleStore &p = a.particles(), &q = b.particles();
  if (p.size() != q.size()) return false;
  auto same = [](std::span<const double> x, std::span<const double> y) {
    return std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  return same(p.x(), q.x()) && same(p.y(), q.y()) && same(p.z(), q.z()) && same(p.vx(), q.vx()) &&
         same(p.vy(), q.vy()) && same(p.vz(), q.vz()) && same(p.wx(), q.wx()) &&
         same(p.wy(), q.wy()) && same(p.wz(), q.wz()) && same(p.fx(), q.fx()) &&
         std::memcmp(&a.wall_load(0), &b.wall_load(0), sizeof(WallLoad)) == 0;
}

// Automatic chunks are smaller at the ends of each thread's home (kEndChunkWeight); a fixed
// chunk count gives equal chunks, so that they do not depend on the thread count.
TEST(Determinism, AutomaticChunksAreSmallAtTheEndsOfEachHome) {
  Material m = MakeMaterial(1e7 * 2.5, 0.25, 1500, 0.3, 0.4, 0.2);
  auto config = [&](int chunks) {
    SimulationConfig c = testing::OneMaterialConfig(m, 1e-5);
    c.options.num_threads = 2;
    c.options.num_chunks = chunks;
    for (int i = 0; i < 20; ++i)  // a uniform lattice: every particle costs the same
      for (int j = 0; j < 20; ++j)
        for (int k = 0; k < 20; ++k)
          c.particles.push_back(Sphere({i * 2.1e-3, j * 2.1e-3, k * 2.1e-3}, {}, 1e-3));
    return c;
  };
  auto sizes = [](const Simulation& sim) {
    const auto& r = sim.stats().chunk_ranges;
    std::vector<double> v;
    for (std::size_t c = 0; c + 1 < r.size(); ++c) v.push_back(r[c + 1] - r[c]);
    return v;
  };
  const std::vector<double> automatic = sizes(*MustCreate(config(0)));
  ASSERT_EQ(automatic.size(), 14u);  // 8000 / (512 x 2) = 7 per home
  for (int home : {0, 7}) {
    const double middle = automatic[home + 3];
    EXPECT_LT(automatic[home], 0.2 * middle) << home;
    EXPECT_LT(automatic[home + 6], 0.2 * middle) << home;
    EXPECT_GT(automatic[home], 0.05 * middle) << home;
  }
  EXPECT_NEAR(std::accumulate(automatic.begin(), automatic.begin() + 7, 0.0), 4000, 40);
  const std::vector<double> fixed = sizes(*MustCreate(config(14)));
  for (double n : fixed) EXPECT_NEAR(n, 8000.0 / 14, 60);
}

// With automatic chunks the threads' homes are slabs across the longest extent, and the first
// home's particles that may pair with the second home come first in it (HomeZones), so that
// the second home's chunks wait only for the first home's first chunks.
TEST(Determinism, AutomaticHomesAreSlabsWithTheSharedLayerFirst) {
  Material m = MakeMaterial(1e7 * 2.5, 0.25, 1500, 0.3, 0.4, 0.2);
  constexpr double kSpacing = 2.1e-3;
  SimulationConfig c = testing::OneMaterialConfig(m, 1e-5);
  c.options.num_threads = 2;
  for (int i = 0; i < 40; ++i)  // longest along x; every particle costs the same
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k)
        c.particles.push_back(Sphere({i * kSpacing, j * kSpacing, k * kSpacing}, {}, 1e-3));
  auto sim = MustCreate(std::move(c));
  // The first home ends at x < the second's; its last layer (next to the second home)
  // precedes its layers three and more spacings away, which cannot pair with the second home.
  auto expect_slabs = [&](const char* when) {
    const auto& ranges = sim->stats().chunk_ranges;
    ASSERT_EQ(ranges.size(), 7u) << when;  // 3 chunks per home
    const std::size_t second = ranges[3];
    const auto x = sim->particles().x();
    const double first_max = *std::max_element(x.begin(), x.begin() + second);
    const double second_min = *std::min_element(x.begin() + second, x.end());
    EXPECT_LT(first_max, second_min) << when;
    std::size_t last_layer_end = 0, far_begin = second;
    for (std::size_t i = 0; i < second; ++i) {
      if (x[i] > first_max - 0.5 * kSpacing) last_layer_end = i + 1;
      if (x[i] < first_max - 2.5 * kSpacing) far_begin = std::min(far_begin, i);
    }
    EXPECT_LE(last_layer_end, far_begin) << when;
    EXPECT_GE(last_layer_end, 100u) << when;  // the whole 10 x 10 layer
  };
  ASSERT_NO_FATAL_FAILURE(expect_slabs("after Create"));
  EXPECT_EQ(sim->stats().chunk_ranges[3], 2000u);  // the plane between layers 20 and 21
  // Removing particles takes the rebuild's other path (the kept particles are copied out).
  std::vector<uint64_t> remove;
  for (std::size_t i = 0; i < sim->particles().size(); ++i) {
    if (sim->particles().x()[i] < 4.5 * kSpacing) remove.push_back(sim->particles().id()[i]);
  }
  ASSERT_EQ(sim->RemoveParticles(remove), 500u);
  expect_slabs("after removing the first five layers");
}

TEST(Determinism, TwoRunsOnTwoThreadsAreBitwiseEqual) {
  auto a = MustCreate(DrumConfig(2));
  auto b = MustCreate(DrumConfig(2));
  ASSERT_GT(a->particles().size(), 1024u);  // large enough to run on two threads
  a->Step(1500);
  b->Step(1500);
  EXPECT_GT(a->stats().neighbor_rebuilds, 1);
  EXPECT_GT(a->stats().wall_contacts, 0);
  EXPECT_TRUE(SameState(*a, *b));
}

// With the chunk count fixed, which thread runs which chunk (one thread runs them all; two
// and three share them out as they go, timing-dependent) changes no bit.
TEST(Determinism, FixedChunksGiveTheSameBitsOnOneTwoAndThreeThreads) {
  std::vector<std::unique_ptr<Simulation>> runs;
  for (int threads : {1, 2, 3}) {
    SimulationConfig cfg = DrumConfig(threads);
    cfg.options.num_chunks = 7;
    runs.push_back(MustCreate(std::move(cfg)));
    runs.back()->Step(1500);
    EXPECT_EQ(runs.back()->stats().chunk_ranges.size(), 8u);
  }
  ASSERT_GE(runs[0]->particles().size(), 3 * 512u);  // large enough to run on three threads
  EXPECT_GT(runs[0]->stats().neighbor_rebuilds, 1);
  EXPECT_TRUE(SameState(*runs[0], *runs[1]));
  EXPECT_TRUE(SameState(*runs[0], *runs[2]));
  // Automatic chunks: one on one thread, several on two (a whole number per thread, so that
  // the homes are even), so those runs round differently.
  auto one = MustCreate(DrumConfig(1));
  auto two = MustCreate(DrumConfig(2));
  EXPECT_EQ(one->stats().chunk_ranges.size(), 2u);
  const std::size_t two_chunks = two->stats().chunk_ranges.size() - 1;
  EXPECT_GE(two_chunks, 2u);
  EXPECT_EQ(two_chunks % 2, 0u);
}

// Thread-independent chunks (calibration trials, sweep children: any worker may run them):
// the count follows n alone, n / 512 = 3 here, and the ranges are equal cost shares of the
// Morton order, so 1, 2 and 3 threads give the same chunks and the same bits.
TEST(Determinism, ThreadIndependentChunksGiveTheSameBitsOnOneTwoAndThreeThreads) {
  std::vector<std::unique_ptr<Simulation>> runs;
  for (int threads : {1, 2, 3}) {
    SimulationConfig cfg = DrumConfig(threads);
    cfg.options.thread_independent_chunks = true;
    runs.push_back(MustCreate(std::move(cfg)));
    runs.back()->Step(1500);
  }
  const std::size_t n = runs[0]->particles().size();
  ASSERT_GE(n, 3 * 512u);  // large enough to run on three threads
  ASSERT_LT(n, 4 * 512u);
  EXPECT_GT(runs[0]->stats().neighbor_rebuilds, 1);
  EXPECT_EQ(runs[0]->stats().chunk_ranges.size(), 4u);
  for (int r : {1, 2}) {
    EXPECT_EQ(runs[r]->stats().chunk_ranges, runs[0]->stats().chunk_ranges) << r;
    EXPECT_TRUE(SameState(*runs[0], *runs[r])) << r;
  }
  // The same bed with chunks that follow the threads: 1 chunk on one thread, slabs on two.
  auto one = MustCreate(DrumConfig(1));
  one->Step(1500);
  EXPECT_EQ(one->stats().chunk_ranges.size(), 2u);
  EXPECT_FALSE(SameState(*one, *runs[0]));
}

// A bed filled in batches and then partly emptied: the chunk count follows n at each rebuild
// (1, 3, 4 chunks, then fewer), the same on 1, 2 and 3 threads, and a checkpoint written on
// two threads resumes on three with the bits of the uninterrupted one-thread run.
TEST(Determinism, ThreadIndependentChunksFollowTheParticleCountWhileFillingAndEmptying) {
  const std::vector<ParticleInit> bed = DrumConfig(1).particles;
  std::vector<ParticleInit> first, second, third;
  for (std::size_t i = 0; i < bed.size(); ++i) (i % 2 == 0 ? first : second).push_back(bed[i]);
  for (int i = 0; i < 20; ++i)  // a layer above the bed
    for (int j = 0; j < 12; ++j)
      for (int k = 0; k < 2; ++k) {
        const Vec3 x{-0.024 + i * 2.4e-3, -0.0135 + j * 2.3e-3, 0.002 + k * 2.4e-3};
        if (x.x * x.x + x.z * x.z < 0.0285 * 0.0285) third.push_back(Sphere(x, {}, 1e-3));
      }
  auto config = [&](int threads) {
    SimulationConfig cfg = DrumConfig(threads);
    cfg.options.thread_independent_chunks = true;
    cfg.particles = first;
    return cfg;
  };
  auto chunks = [](const Simulation& sim) { return sim.stats().chunk_ranges.size() - 1; };
  // Runs the schedule from step `from` (0, 300, ... in units of 300 steps) to `to`.
  auto run = [&](Simulation& sim, int from, int to, std::vector<std::size_t>* counts) {
    for (int phase = from; phase < to; ++phase) {
      if (phase == 1) {
        ASSERT_TRUE(sim.AddParticles(second).ok());
      }
      if (phase == 2) {
        ASSERT_TRUE(sim.AddParticles(third).ok());
      }
      if (phase == 3) {
        const auto x = sim.particles().x();
        ASSERT_GT(sim.RemoveParticlesIf([&](std::size_t i) { return x[i] > 0.0; }), 500u);
      }
      sim.Step(300);
      if (counts) counts->push_back(chunks(sim));
    }
  };
  std::vector<std::unique_ptr<Simulation>> runs;
  std::vector<std::size_t> counts;
  for (int threads : {1, 2, 3}) {
    runs.push_back(MustCreate(config(threads)));
    run(*runs.back(), 0, 5, threads == 1 ? &counts : nullptr);
  }
  ASSERT_EQ(counts.size(), 5u);
  EXPECT_EQ(counts[0], 1u);  // 984 particles
  EXPECT_EQ(counts[1], 3u);  // 1968
  EXPECT_EQ(counts[2], 4u);  // + the layer above
  EXPECT_LT(counts[3], counts[2]);
  EXPECT_TRUE(SameState(*runs[0], *runs[1]));
  EXPECT_TRUE(SameState(*runs[0], *runs[2]));
  EXPECT_EQ(runs[2]->stats().chunk_ranges, runs[0]->stats().chunk_ranges);
  // Interrupted after the second batch on two threads, resumed on three.
  auto writer = MustCreate(config(2));
  run(*writer, 0, 3, nullptr);
  std::stringstream buffer;
  ASSERT_TRUE(writer->WriteCheckpoint(buffer).ok());
  auto resumed = MustCreate(config(3));
  ASSERT_TRUE(resumed->ReadCheckpoint(buffer).ok());
  run(*resumed, 3, 5, nullptr);
  EXPECT_TRUE(SameState(*runs[0], *resumed));
}

// A run gives the same bits whichever variant of the contact kernel (one per instruction set,
// chosen at run time) the CPU running it takes: a 24-core AVX-512 server and an AVX2 laptop
// agree. Every variant this CPU runs against the x86-64 baseline.
TEST(Determinism, EveryKernelVariantThisCpuRunsGivesTheSameBits) {
  const std::span<const internal::BatchKernel> kernels = internal::BatchKernels();
  auto run = [](const internal::BatchKernel& kernel) {
    internal::SetBatchKernelForTesting(&kernel);
    auto sim = MustCreate(DrumConfig(2));
    sim->Step(4000);  // the bed has settled into the drum: hundreds of touching pairs
    EXPECT_EQ(sim->stats().batch_kernel, kernel.name);
    EXPECT_GT(sim->stats().pair_contacts, 100);
    internal::SetBatchKernelForTesting(nullptr);
    return sim;
  };
  ASSERT_EQ(std::string(kernels.back().name), "sse2");
  const auto base = run(kernels.back());
  int compared = 0;
  for (const internal::BatchKernel& kernel : kernels.first(kernels.size() - 1)) {
    if (!kernel.cpu_supports()) continue;
    ++compared;
    EXPECT_TRUE(SameState(*run(kernel), *base)) << kernel.name << " vs sse2";
  }
  RecordProperty("variants_compared_with_sse2", compared);
}

TEST(Checkpoint, ResumedRunMatchesUninterruptedRunBitForBit) {
  auto straight = MustCreate(DrumConfig(2));
  straight->Step(1500);
  auto first = MustCreate(DrumConfig(2));
  first->Step(700);
  std::stringstream buffer;
  ASSERT_TRUE(first->WriteCheckpoint(buffer).ok());
  auto resumed = MustCreate(DrumConfig(2));
  ASSERT_TRUE(resumed->ReadCheckpoint(buffer).ok());
  EXPECT_EQ(resumed->step_count(), 700);
  resumed->Step(800);
  EXPECT_TRUE(SameState(*straight, *resumed));
  EXPECT_EQ(straight->particle_steps(), resumed->particle_steps());
}

// Restore: the particles of the config size the automatic time step and the skin but are not
// placed (a blending job's filling is skipped on resume); the checkpoint's particles continue
// bit for bit.
TEST(Checkpoint, RestoreSizesTheRunFromTheParticlesWithoutPlacingThem) {
  auto config = [] {
    SimulationConfig c = DrumConfig(2);
    c.options.time_step_s.reset();  // automatic: from the smallest particle
    return c;
  };
  auto straight = MustCreate(config());
  straight->Step(900);
  auto first = MustCreate(config());
  first->Step(400);
  std::stringstream buffer;
  ASSERT_TRUE(first->WriteCheckpoint(buffer).ok());
  const std::string saved = buffer.str();
  // The same radii and materials, all at one point (Create would refuse nothing here, but
  // would build lists of every pair).
  SimulationConfig sizing = config();
  for (auto& p : sizing.particles) p.position_m = {};
  std::istringstream in(saved);
  auto resumed = Simulation::Restore(sizing, in);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ((*resumed)->time_step_s(), straight->time_step_s());
  EXPECT_EQ((*resumed)->step_count(), 400);
  EXPECT_TRUE((*resumed)->warnings() == first->warnings());
  (*resumed)->Step(500);
  EXPECT_TRUE(SameState(*straight, **resumed));
  // A smaller particle sizes a shorter time step, which the checkpoint does not fit.
  sizing.particles[0].radius_m *= 0.5;
  std::istringstream again(saved);
  EXPECT_EQ(Simulation::Restore(sizing, again).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

// The cost model that draws the chunk ranges counts touching contacts as of the last rebuild;
// by the time a checkpoint is written they have changed, so the ranges travel with it. Here
// the first half of the bed is a loose lattice (no contacts), the second a pressed one: the
// list was built (at creation) before any contact was seen, so ranges recomputed from the
// checkpoint's contact flags would differ, and with them the rounding of the ghost sums.
TEST(Checkpoint, ResumedRunKeepsTheChunkRangesOfTheRunThatWroteIt) {
  Material m = MakeMaterial(1e7 * 2.5, 0.25, 1500, 0.3, 0.4, 0.2);
  auto config = [&] {
    auto cfg = testing::OneMaterialConfig(m, 1e-5);
    cfg.options.num_threads = 2;
    cfg.walls.push_back(testing::Plane({0, 0, -1}, {0, 0, 1}));  // far away: a wall load to compare
    const double r = 1e-3;
    for (int i = 0; i < 24; ++i)
      for (int j = 0; j < 12; ++j)
        for (int k = 0; k < 12; ++k) {
          const double pitch = i < 12 ? 2.0 * r + 1.5e-3 : 2.0 * r * (1.0 - 2e-4);
          const double x = i < 12 ? i * (2.0 * r + 1.5e-3) : 0.05 + (i - 12) * pitch;
          cfg.particles.push_back(Sphere({x, j * pitch, k * pitch}, {}, r));
        }
    return cfg;
  };
  auto straight = MustCreate(config());
  straight->Step(40);
  auto first = MustCreate(config());
  first->Step(20);
  ASSERT_EQ(first->stats().neighbor_rebuilds, 1);  // the lists (and ranges) of creation
  ASSERT_GT(first->stats().pair_contacts, 1000);
  std::stringstream buffer;
  ASSERT_TRUE(first->WriteCheckpoint(buffer).ok());
  auto resumed = MustCreate(config());
  ASSERT_TRUE(resumed->ReadCheckpoint(buffer).ok());
  EXPECT_EQ(resumed->stats().chunk_ranges, first->stats().chunk_ranges);
  resumed->Step(20);
  EXPECT_EQ(straight->stats().neighbor_rebuilds, 1);
  EXPECT_TRUE(SameState(*straight, *resumed));
}

TEST(Checkpoint, RefusesCheckpointOfDifferentConfig) {
  auto a = MustCreate(DrumConfig(1));
  a->Step(10);
  std::stringstream buffer;
  ASSERT_TRUE(a->WriteCheckpoint(buffer).ok());
  SimulationConfig other = DrumConfig(1);
  other.options.time_step_s = 2e-5;
  auto b = MustCreate(std::move(other));
  EXPECT_EQ(b->ReadCheckpoint(buffer).code(), absl::StatusCode::kFailedPrecondition);
  std::stringstream garbage("not a checkpoint at all");
  EXPECT_EQ(b->ReadCheckpoint(garbage).code(), absl::StatusCode::kInvalidArgument);
}

// The same config with the other Coulomb cap convention is another config.
TEST(Checkpoint, RefusesCheckpointOfTheOtherCoulombCap) {
  auto a = MustCreate(DrumConfig(1));
  a->Step(10);
  std::stringstream buffer;
  ASSERT_TRUE(a->WriteCheckpoint(buffer).ok());
  SimulationConfig other = DrumConfig(1);
  other.options.coulomb_cap = SimulationOptions::CoulombCap::kElasticNormalForce;
  auto b = MustCreate(std::move(other));
  EXPECT_EQ(b->ReadCheckpoint(buffer).code(), absl::StatusCode::kFailedPrecondition);
}

// A checkpoint written before the Coulomb cap option existed, by the engine of then (which
// capped friction with the elastic force), from this config after 200 steps:
// data/checkpoint_v2_before_coulomb_cap.bin. It matches the default (total-force) cap and
// continues under it; a run that selects the elastic cap refuses it like any other config.
TEST(Checkpoint, FileFromBeforeTheCoulombCapOptionResumesUnderTheDefaultCap) {
  auto config = [](SimulationOptions::CoulombCap cap) {
    Material m = MakeMaterial(1e7, 0.3, 2500, 0.5, 0.5, 0.3);
    Material wall = m;
    wall.name = "rigid";
    wall.shear_modulus_pa = 1e30;
    auto cfg = testing::OneMaterialConfig(m, 1e-5);
    cfg.options.coulomb_cap = cap;
    cfg.materials.materials.push_back(wall);
    cfg.materials.pairs.push_back({"m", "rigid", *m.self});
    cfg.walls.push_back(testing::Plane({0, 0, 0}, {0, 0, 1}, 1));
    cfg.options.gravity_m_s2 = {0.5, 0, -9.8};
    cfg.particles = {Sphere({0, 0, 5e-3 - 4e-6}, {0.01, 0, 0}, 5e-3)};
    return cfg;
  };
  const std::string path = BLENDSIM_DEM_TEST_DATA "/checkpoint_v2_before_coulomb_cap.bin";
  {
    auto sim = MustCreate(config(SimulationOptions::CoulombCap::kTotalNormalForce));
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path;
    ASSERT_TRUE(sim->ReadCheckpoint(in).ok());
    EXPECT_EQ(sim->step_count(), 200);
    EXPECT_EQ(sim->particles().x()[0], 1.3305568100024621e-05);  // as the old engine wrote it
    sim->Step(100);
    EXPECT_EQ(sim->step_count(), 300);
    EXPECT_GT(sim->particles().x()[0], 1.3305568100024621e-05);
  }
  auto elastic = MustCreate(config(SimulationOptions::CoulombCap::kElasticNormalForce));
  std::ifstream in(path, std::ios::binary);
  EXPECT_EQ(elastic->ReadCheckpoint(in).code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace blendsim::dem
