// Micro-benchmarks of the DEM engine's two hot paths: a full step of a dense bed (dominated
// by the contact force loop; one case per contact law) and the hierarchical-grid neighbour
// build.
#include <benchmark/benchmark.h>

#include <random>

#include "blendsim/dem/simulation.h"
#include "neighbor.h"

namespace {

using blendsim::dem::Vec3;
namespace dem = blendsim::dem;

// The contact law of a bed: Hertz-Mindlin; JKR with a surface energy of 0.05 J/m^2 (pull-off
// force 3 pi gamma R* = 0.24 mN, four times a sphere's weight: a cohesive bed); the linear
// spring-dashpot at k_n = 2000 N/m (12 steps per contact at dt = 1e-5 s).
enum class BedLaw { kHertzMindlin, kJkr, kLinearSpring };

// n^3 spheres (R = 1 mm, +-5 % radii, 2.1 mm apart) in a box of planes, settled briefly under
// gravity. `packed`: 2 mm apart and radii 1 mm +-0.2 %, so that about half of the lattice
// neighbours start in contact (overlaps of at most 4 um, 0.4 % of a radius).
std::unique_ptr<dem::Simulation> MakeBed(int side, int threads, int settle_steps = 3000,
                                         bool packed = false, BedLaw law = BedLaw::kHertzMindlin) {
  dem::SimulationConfig c;
  dem::Material m;
  m.name = "m";
  m.density_kg_m3 = 1500;
  m.poisson_ratio = 0.25;
  m.shear_modulus_pa = 1e7;
  dem::InteractionParams p;
  p.restitution = 0.3;
  p.static_friction = 0.4;
  p.rolling_friction = 0.2;
  if (law == BedLaw::kJkr) {
    p.contact_model = "hertz_mindlin_jkr";
    m.surface_energy_j_m2 = 0.05;
  } else if (law == BedLaw::kLinearSpring) {
    p.contact_model = "linear_spring_dashpot";
    p.parameters["normal_stiffness_n_m"] = 2000.0;
  }
  m.self = p;
  c.materials.materials.push_back(m);
  c.options.time_step_s = 1e-5;
  c.options.num_threads = threads;
  const double s = packed ? 2.0e-3 : 2.1e-3, L = side * s;
  auto plane = [&](Vec3 x, Vec3 n) {
    dem::WallSpec w;
    w.name = "p";
    w.geometry = dem::PlaneWall{x, n};
    c.walls.push_back(w);
  };
  plane({0, 0, 0}, {0, 0, 1});
  plane({0, 0, 0}, {1, 0, 0});
  plane({L, 0, 0}, {-1, 0, 0});
  plane({0, 0, 0}, {0, 1, 0});
  plane({0, L, 0}, {0, -1, 0});
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        dem::ParticleInit pi;
        pi.position_m = {(i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s};
        pi.radius_m = 1e-3 * (1 + (packed ? 0.002 : 0.05) * u(rng));
        c.particles.push_back(pi);
      }
  auto sim = std::move(*dem::Simulation::Create(std::move(c)));
  sim->Step(settle_steps);
  return sim;
}

// The dense bed of one law (args: side, threads), 10 steps an iteration.
void StepBedOfLaw(benchmark::State& state, BedLaw law) {
  auto sim = MakeBed(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 3000,
                     /*packed=*/false, law);
  const int64_t n = static_cast<int64_t>(sim->particles().size());
  for (auto _ : state) sim->Step(10);
  state.SetItemsProcessed(state.iterations() * 10 * n);  // particle-steps
  state.counters["contacts_per_particle"] =
      double(sim->stats().pair_contacts + sim->stats().wall_contacts) / n;
}
void BM_StepDenseBed(benchmark::State& state) { StepBedOfLaw(state, BedLaw::kHertzMindlin); }
void BM_StepCohesiveBed(benchmark::State& state) { StepBedOfLaw(state, BedLaw::kJkr); }
void BM_StepLinearSpringBed(benchmark::State& state) { StepBedOfLaw(state, BedLaw::kLinearSpring); }
BENCHMARK(BM_StepDenseBed)->Args({22, 1})->Args({22, 2})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepCohesiveBed)->Args({22, 1})->Args({22, 2})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepLinearSpringBed)->Args({22, 1})->Args({22, 2})->Unit(benchmark::kMillisecond);

// A million particles (a packed 100^3 bed after 600 steps under gravity; the study's
// pilot-scale beds hold 179k-802k): that they fit, the heap per particle, and the speed.
void BM_StepMillionParticles(benchmark::State& state) {
  auto sim = MakeBed(100, static_cast<int>(state.range(0)), 600, /*packed=*/true);
  const int64_t n = static_cast<int64_t>(sim->particles().size());
  for (auto _ : state) sim->Step(10);
  state.SetItemsProcessed(state.iterations() * 10 * n);  // particle-steps
  state.counters["particles"] = double(n);
  state.counters["heap_bytes_per_particle"] = double(sim->stats().memory_bytes) / n;
  state.counters["contacts_per_particle"] =
      double(sim->stats().pair_contacts + sim->stats().wall_contacts) / n;
}
BENCHMARK(BM_StepMillionParticles)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();

void BM_NeighborBuild(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  const double box = std::cbrt(n * 8e-9 / 0.55);
  std::vector<double> x(n), y(n), z(n), r(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = box * u(rng);
    y[i] = box * u(rng);
    z[i] = box * u(rng);
    r[i] = state.range(1) ? 5e-4 * std::pow(4.0, u(rng)) : 1e-3;
  }
  std::vector<uint32_t> order, offsets, nbr;
  blendsim::dem::internal::PairListBuilder b;
  b.SpatialOrder({x.data(), y.data(), z.data(), r.data(), n}, 2.5e-3, nullptr, nullptr, 1, order);
  for (auto _ : state) {
    b.Build({x.data(), y.data(), z.data(), r.data(), n}, 5e-4, static_cast<int>(state.range(2)),
            offsets, nbr);
    benchmark::DoNotOptimize(nbr.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_NeighborBuild)
    ->Args({50000, 0, 1})
    ->Args({50000, 1, 1})
    ->Args({50000, 0, 2})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
