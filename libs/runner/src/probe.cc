#include "blendsim/runner/probe.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/dem/simulation.h"
#include "blendsim/spec/blend_plan.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/translate.h"

namespace blendsim::runner {
namespace {

// Neighbours in a layer (and stacked equal layers) sit this fraction of a diameter closer than
// touching: an overlap of 2e-4 radii, a resting bed's, not an impact's.
constexpr double kTouch = 1.0 - 1e-4;
// Each velocity component uniform in [-kSpeed, kSpeed] [m/s]: about a blender's bed speeds
// (a 20 rpm vessel of 0.15 m radius moves its wall at 0.3 m/s).
constexpr double kSpeedMS = 0.2;
constexpr int kUntimedSteps = 10;  // the first steps build the neighbour lists
constexpr int kBatchSteps = 10;
constexpr int kMinTimedSteps = 100;

struct Grain {
  double radius_m = 0;
  std::string material;
};

// Up to `n` of `grains`, evenly spread over them (they come grouped by component and class).
std::vector<Grain> Sample(std::vector<Grain> grains, int n) {
  if (static_cast<int64_t>(grains.size()) <= n) return grains;
  std::vector<Grain> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    out.push_back(grains[static_cast<size_t>((i + 0.5) * grains.size() / n)]);
  }
  return out;
}

// The spec's particles, and the material of the walls they touch ("" when none).
absl::StatusOr<std::pair<std::vector<Grain>, std::string>> SpecGrains(const v1::JobSpec& spec,
                                                                      const spec::JobFiles& files) {
  // A bulk test probes as the blending job its particle plan is made from.
  if (spec.has_drum_test()) return SpecGrains(spec::DrumTestAsBlending(spec), files);
  if (spec.has_heap_test()) return SpecGrains(spec::HeapTestAsBlending(spec), files);
  if (spec.has_ft4_test()) return SpecGrains(spec::Ft4TestAsBlending(spec), files);
  if (spec.has_tapped_density_test()) {
    return SpecGrains(spec::TappedDensityTestAsBlending(spec), files);
  }
  std::vector<Grain> grains;
  std::string wall;
  if (spec.has_blending()) {
    BLENDSIM_ASSIGN_OR_RETURN(spec::BlendPlan plan, spec::PlanBlend(spec, files));
    for (size_t i = 0; i < plan.particles.radii_m.size(); ++i) {
      grains.push_back(
          {plan.particles.radii_m[i], plan.components[plan.particles.component_index[i]].material});
    }
    wall = spec.blending().vessel().wall_material();
  } else {
    for (const auto& p : spec.simulation().particles())
      grains.push_back({p.radius_m(), p.material()});
    if (spec.simulation().walls_size() > 0) wall = spec.simulation().walls(0).material();
  }
  return std::pair{std::move(grains), std::move(wall)};
}

int MaterialIndex(const dem::MaterialTableConfig& materials, const std::string& name) {
  for (size_t i = 0; i < materials.materials.size(); ++i) {
    if (materials.materials[i].name == name) return static_cast<int>(i);
  }
  return 0;  // PlanJob has checked every name
}

// The grains, largest first, in rows, rows in layers, layers on a floor inside four side walls
// (when there is a wall material): each grain touches the one before it in its row, each row
// the row before it and each layer the layer below where their grains meet (sorted, the grains
// of a row are nearly of a size). Random velocities.
dem::SimulationConfig LayeredBed(std::vector<Grain> grains, const std::string& wall,
                                 dem::SimulationConfig config) {
  std::sort(grains.begin(), grains.end(),
            [](const Grain& a, const Grain& b) { return a.radius_m > b.radius_m; });
  const double median_m = grains[grains.size() / 2].radius_m;
  const double side_m =
      std::max(std::ceil(std::cbrt(static_cast<double>(grains.size()))) * 2.0 * median_m,
               2.0 * grains.front().radius_m);
  std::mt19937_64 random(1);
  std::uniform_real_distribution<double> speed(-kSpeedMS, kSpeedMS);
  const double r0 = grains.front().radius_m;
  dem::Vec3 at{r0, r0, r0};
  double row_r = r0, layer_r = r0;  // the first (largest) radius of the row and the layer
  for (size_t k = 0; k < grains.size(); ++k) {
    const double r = grains[k].radius_m;
    if (k > 0) {
      at.x += (grains[k - 1].radius_m + r) * kTouch;
      if (at.x + r > side_m) {  // a new row
        at.x = r;
        at.y += (row_r + r) * kTouch;
        row_r = r;
        if (at.y + r > side_m) {  // a new layer
          at.y = r;
          at.z += (layer_r + r) * kTouch;
          layer_r = r;
        }
      }
    }
    dem::ParticleInit p;
    p.position_m = at;
    p.velocity_m_s = {speed(random), speed(random), speed(random)};
    p.radius_m = r;
    p.material = MaterialIndex(config.materials, grains[k].material);
    config.particles.push_back(p);
  }
  if (!wall.empty()) {
    const int material = MaterialIndex(config.materials, wall);
    const std::pair<dem::Vec3, dem::Vec3> planes[] = {{{0, 0, 0}, {0, 0, 1}},
                                                      {{0, 0, 0}, {1, 0, 0}},
                                                      {{0, 0, 0}, {0, 1, 0}},
                                                      {{side_m, 0, 0}, {-1, 0, 0}},
                                                      {{0, side_m, 0}, {0, -1, 0}}};
    for (const auto& [point, normal] : planes) {
      dem::WallSpec w;
      w.name = absl::StrCat("probe-", config.walls.size());
      w.material = material;
      w.geometry = dem::PlaneWall{point, normal};
      config.walls.push_back(std::move(w));
    }
  }
  return config;
}

}  // namespace

absl::StatusOr<ProbeResult> ProbeThroughput(const v1::JobSpec& spec, const spec::JobFiles& files,
                                            const ProbeOptions& options) {
  dem::SimulationConfig config;
  if (spec.has_simulation() && spec.simulation().particles_size() <= options.max_particles) {
    BLENDSIM_ASSIGN_OR_RETURN(config, spec::ToSimulationConfig(spec, files));
  } else {
    BLENDSIM_ASSIGN_OR_RETURN(auto grains, SpecGrains(spec, files));
    if (grains.first.empty()) return absl::FailedPreconditionError("the spec has no particles");
    dem::SimulationConfig bed;  // a drum test's blending job has the same materials and engine
    bed.materials = spec::ToMaterialTableConfig(spec);
    bed.options = spec::ToSimulationOptions(spec.engine());
    bed.options.num_chunks = 0;  // the probe's size, not the run's
    config = LayeredBed(Sample(std::move(grains.first), options.max_particles), grains.second,
                        std::move(bed));
  }
  config.options.num_threads = options.threads;
  BLENDSIM_ASSIGN_OR_RETURN(auto sim, dem::Simulation::Create(std::move(config)));
  sim->Step(kUntimedSteps);
  // The rate is the median batch's: a core that another process takes for a moment (a shared
  // machine, OpenMP threads waiting at a barrier for a preempted one) slows a few batches, not
  // the estimate.
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  std::vector<double> batch_rates;
  ProbeResult result;
  for (;;) {
    const Clock::time_point batch_start = Clock::now();
    const int64_t before = sim->particle_steps();
    sim->Step(kBatchSteps);
    const Clock::time_point now = Clock::now();
    const double batch_s = std::chrono::duration<double>(now - batch_start).count();
    batch_rates.push_back(static_cast<double>(sim->particle_steps() - before) /
                          std::max(batch_s, 1e-9));
    result.steps += kBatchSteps;
    result.seconds = std::chrono::duration<double>(now - start).count();
    if (result.seconds >= 2 * options.seconds ||
        (result.steps >= kMinTimedSteps && result.seconds >= options.seconds)) {
      break;
    }
  }
  std::nth_element(batch_rates.begin(), batch_rates.begin() + batch_rates.size() / 2,
                   batch_rates.end());
  result.particles = static_cast<int64_t>(sim->particles().size());
  result.threads = sim->num_threads();
  result.particle_steps_per_s = batch_rates[batch_rates.size() / 2];
  return result;
}

}  // namespace blendsim::runner
