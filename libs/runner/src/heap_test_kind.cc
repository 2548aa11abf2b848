// The heap bulk test (static angle of repose, docs/bulk-tests.md). A HeapFormation builds the
// heap on a round plate: the funnel (a fixed conical funnel, orifice drop_height_m above the
// plate, holding the powder placed at rest on a jittered lattice in it and in a column above
// it, discharges onto the plate) or the lifted cylinder (an open tube standing on the plate is
// filled the same way, the powder settles in it, and the tube is lifted at lift_speed_m_s until
// it clears the powder). What falls off the plate leaves the domain. Once every particle on the
// plate is slower than rest_velocity_m_s (checked every 50 ms after 0.3 s) or at
// duration_max_s, the heap's surface angle is measured per azimuthal sector
// (bulk::MeasureHeapAngle). The result is RunReport.measurements "static_angle_of_repose"
// [deg]: the sector angles as samples, their mean and sample standard deviation.
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <numeric>
#include <random>

#include "absl/strings/str_cat.h"
#include "blendsim/bulk/heap_angle.h"
#include "blendsim/bulk/scale_check.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/blend_plan.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/translate.h"
#include "cylinder_bed.h"
#include "job_kind.h"

namespace blendsim::runner {
namespace {

constexpr char kAngleName[] = "static_angle_of_repose";
constexpr int kSegments = 48;  // of the funnel and plate meshes
constexpr double kCheckS = 0.05, kMinS = 0.3;

dem::Vec3 Ring(double radius, double angle, double z) {
  return {radius * std::cos(angle), radius * std::sin(angle), z};
}

// Surface of the cone frustum from radius r0 at z0 to r1 at z1, open at both ends.
dem::TriangleMesh Frustum(double r0, double z0, double r1, double z1) {
  dem::TriangleMesh mesh;
  for (int k = 0; k < kSegments; ++k) {
    const double a = 2 * std::numbers::pi * k / kSegments;
    const double b = 2 * std::numbers::pi * (k + 1) / kSegments;
    mesh.triangles.push_back({Ring(r0, a, z0), Ring(r0, b, z0), Ring(r1, b, z1)});
    mesh.triangles.push_back({Ring(r0, a, z0), Ring(r1, b, z1), Ring(r1, a, z1)});
  }
  return mesh;
}

// Disk of radius r at z = 0 (the plate's top surface).
dem::TriangleMesh Disk(double r) {
  dem::TriangleMesh mesh;
  for (int k = 0; k < kSegments; ++k) {
    const double a = 2 * std::numbers::pi * k / kSegments;
    const double b = 2 * std::numbers::pi * (k + 1) / kSegments;
    mesh.triangles.push_back({dem::Vec3{0, 0, 0}, Ring(r, a, 0), Ring(r, b, 0)});
  }
  return mesh;
}

// Particles still in play (above the plate's level or on it): those that fell off are ignored
// for the rest criterion.
double MaxSpeedInPlay(const dem::Simulation& sim) {
  const auto& p = sim.particles();
  double max2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.z()[i] < -p.radius()[i]) continue;
    max2 = std::max(max2, p.vx()[i] * p.vx()[i] + p.vy()[i] * p.vy()[i] + p.vz()[i] * p.vz()[i]);
  }
  return std::sqrt(max2);
}

// A jittered cubic lattice of spacing 2.1 r_max, layers from z_first up, columns over
// [-across, across] kept where the point is within limit(z) of the axis; the particles (grouped
// by size class) are assigned to its points in a shuffled order so that sizes are mixed.
absl::StatusOr<std::vector<dem::Vec3>> PlaceOnLattice(const blend::FormulationResult& particles,
                                                      double z_first, double across_m,
                                                      const std::function<double(double)>& limit,
                                                      uint64_t seed) {
  const std::size_t n = particles.radii_m.size();
  const double spacing = 2.1 * particles.max_radius_m;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.02 * spacing, 0.02 * spacing);
  std::vector<dem::Vec3> points;
  const int across = static_cast<int>(std::ceil(across_m / spacing));
  for (int layer = 0; points.size() < n; ++layer) {
    const double z = z_first + layer * spacing;
    const double radius = limit(z);
    for (int i = -across; i <= across && points.size() < n; ++i) {
      for (int j = -across; j <= across && points.size() < n; ++j) {
        const double x = i * spacing, y = j * spacing;
        if (std::hypot(x, y) > radius) continue;
        points.push_back({x + jitter(rng), y + jitter(rng), z + jitter(rng)});
      }
    }
    if (layer > 1000000) return absl::InternalError("heap_test: placing the powder failed");
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<dem::Vec3> positions(n);
  for (std::size_t k = 0; k < n; ++k) positions[order[k]] = points[k];
  return positions;
}

// How the heap is formed: the walls besides the plate (they come first, the plate after them),
// where the powder starts, and what runs before the heap is left to come to rest.
class HeapFormation {
 public:
  virtual ~HeapFormation() = default;
  // The formation's walls for powder of largest radius r_max; `top_m` is the powder's top.
  virtual void AddWalls(int wall_material, double r_max, double top_m,
                        std::vector<dem::WallSpec>& walls) const = 0;
  virtual absl::StatusOr<std::vector<dem::Vec3>> Place(
      const blend::FormulationResult& particles) const = 0;
  // The first phase of a fresh run.
  virtual v1::RunnerCheckpoint::Phase FirstPhase() const {
    return v1::RunnerCheckpoint::SIMULATING;
  }
  // Runs what forms the heap before the rest criterion applies (resumable).
  virtual absl::Status Form(JobRun& run) { return absl::OkStatus(); }
  // Whether a particle at height z belongs to the heap measured (not still in a funnel).
  virtual bool InHeap(double z_m) const = 0;
  virtual std::string PhaseName(const JobRun& run) const = 0;
  // Horizontal half-width of the domain the walls need [m].
  virtual double Reach() const = 0;
  // Warns when the formation's own opening is too small for powder of mass-median d50_m.
  virtual void WarnIfTooSmall(JobRun& run, double d50_m) const {}
  // The domain reaches at least this high (4 largest radii above it, as above the powder) [m].
  virtual double DomainTop() const { return 0.0; }
};

class FunnelPour : public HeapFormation {
 public:
  explicit FunnelPour(const v1::HeapTestSpec& test) : test_(test) {}

  void AddWalls(int wall_material, double, double,
                std::vector<dem::WallSpec>& walls) const override {
    dem::WallSpec funnel;
    funnel.name = "funnel";
    funnel.material = wall_material;
    funnel.geometry = dem::MeshWall{Frustum(r_orifice(), z_orifice(), r_top(), z_top())};
    walls.push_back(std::move(funnel));
  }

  absl::StatusOr<std::vector<dem::Vec3>> Place(
      const blend::FormulationResult& particles) const override {
    const double rmax = particles.max_radius_m;
    if (r_orifice() < 1.5 * rmax) {
      return absl::InvalidArgumentError(
          absl::StrCat("heap_test.orifice_diameter_m = ", test_.orifice_diameter_m(),
                       " m is narrower than three of the largest particles (", 2 * rmax, " m)"));
    }
    // Inside the funnel, then in a column of the funnel's top radius above it.
    const double r0 = r_orifice(), r1 = r_top(), z0 = z_orifice(), z1 = z_top();
    auto limit = [=](double z) {
      const double cone = z < z1 ? r0 + (r1 - r0) * (z - z0) / (z1 - z0) : r1;
      return cone - 1.2 * rmax;
    };
    return PlaceOnLattice(particles, z0 + rmax, r1, limit, test_.seed());
  }

  bool InHeap(double z_m) const override { return z_m <= test_.drop_height_m(); }
  void WarnIfTooSmall(JobRun& run, double d50_m) const override {
    runner::WarnIfTooSmall(run, bulk::BulkTestDimension::kFunnelOrifice, test_.orifice_diameter_m(),
                           d50_m);
  }
  std::string PhaseName(const JobRun&) const override { return "pouring"; }
  double Reach() const override { return 0.75 * test_.funnel_top_diameter_m(); }
  double DomainTop() const override { return z_top(); }

 private:
  double r_orifice() const { return 0.5 * test_.orifice_diameter_m(); }
  double r_top() const { return 0.5 * test_.funnel_top_diameter_m(); }
  double z_orifice() const { return test_.drop_height_m(); }
  double z_top() const { return z_orifice() + test_.funnel_height_m(); }

  const v1::HeapTestSpec& test_;
};

// The lifted cylinder: the tube (wall 0) stands on the plate; the powder settles in it for at
// most kHeapTestCylinderSettleS, then the tube rises at lift_speed_m_s until its bottom is 4
// largest radii above the settled powder's top, and stops there. The lift's end time is a
// record of the run (cylinder_bed.h), so a resumed run lifts to the same height.
class LiftedCylinder : public HeapFormation {
 public:
  explicit LiftedCylinder(const v1::HeapTestSpec& test) : test_(test) {}

  void AddWalls(int wall_material, double r_max, double top_m,
                std::vector<dem::WallSpec>& walls) const override {
    dem::WallSpec tube;
    tube.name = "cylinder";
    tube.material = wall_material;
    const double r = 0.5 * test_.cylinder_diameter_m();
    tube.geometry = dem::MeshWall{Frustum(r, 0, r, top_m + 2 * r_max)};
    walls.push_back(std::move(tube));
  }

  absl::StatusOr<std::vector<dem::Vec3>> Place(
      const blend::FormulationResult& particles) const override {
    const double rmax = particles.max_radius_m, r = 0.5 * test_.cylinder_diameter_m();
    if (r < 3 * rmax) {
      return absl::InvalidArgumentError(
          absl::StrCat("heap_test.cylinder_diameter_m = ", test_.cylinder_diameter_m(),
                       " m is narrower than six of the largest particles (", 2 * rmax, " m)"));
    }
    return PlaceOnLattice(
        particles, 1.05 * rmax, r, [=](double) { return r - 1.2 * rmax; }, test_.seed());
  }

  v1::RunnerCheckpoint::Phase FirstPhase() const override { return v1::RunnerCheckpoint::SETTLING; }

  absl::Status Form(JobRun& run) override {
    dem::Simulation& sim = run.sim();
    if (run.state().phase() == v1::RunnerCheckpoint::SETTLING) {
      const double settle_end = spec::kHeapTestCylinderSettleS;
      while (sim.time_s() < settle_end - 0.5 * sim.time_step_s()) {
        BLENDSIM_RETURN_IF_ERROR(run.AdvanceTo(std::min(settle_end, sim.time_s() + kCheckS)));
        BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
        if (sim.time_s() >= kMinS && MaxSpeedInPlay(sim) < test_.rest_velocity_m_s()) break;
      }
      const auto& p = sim.particles();
      double top = 0, rmax = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        top = std::max(top, p.z()[i] + p.radius()[i]);
        rmax = std::max(rmax, p.radius()[i]);
      }
      Record(run, kLiftEndRecord)
          .add_samples(sim.time_s() + (top + 4 * rmax) / test_.lift_speed_m_s());
      run.state().set_phase(v1::RunnerCheckpoint::SIMULATING);
    }
    const double lift_end = Record(run, kLiftEndRecord).samples(0);
    BLENDSIM_RETURN_IF_ERROR(RunSegment(run, 0, lift_end, [&] {
      dem::WallMotion motion;
      motion.velocity_m_s = dem::Vec3{0, 0, test_.lift_speed_m_s()};
      motion.start_time_s = sim.time_s();
      return sim.SetWallMotion(kTube, motion);
    }));
    return BeginSegment(run, 1, [&] { return sim.SetWallMotion(kTube, dem::WallMotion{}); });
  }

  bool InHeap(double) const override { return true; }
  std::string PhaseName(const JobRun& run) const override {
    return run.state().phase() == v1::RunnerCheckpoint::SETTLING ? "settling" : "lifting";
  }
  double Reach() const override { return 0.75 * test_.cylinder_diameter_m(); }

 private:
  static constexpr int kTube = 0;
  static constexpr char kLiftEndRecord[] = "_lift_end_s";
  const v1::HeapTestSpec& test_;
};

class HeapTestKind : public JobKind {
 public:
  explicit HeapTestKind(const v1::JobSpec& spec)
      : test_(spec::ResolvedHeapTest(spec)), plan_spec_(spec::HeapTestAsBlending(spec)) {
    if (test_.method() == v1::HeapTestSpec::HEAP_METHOD_LIFTED_CYLINDER) {
      formation_ = std::make_unique<LiftedCylinder>(test_);
    } else {
      formation_ = std::make_unique<FunnelPour>(test_);
    }
  }

  absl::Status SetUp(JobRun& run, std::istream* engine) override {
    BLENDSIM_ASSIGN_OR_RETURN(spec::BlendPlan plan,
                              spec::PlanBlend(plan_spec_, run.options().files));
    const blend::FormulationResult& particles = plan.particles;
    dem::SimulationConfig config;
    config.materials = spec::ToMaterialTableConfig(run.spec());
    BLENDSIM_ASSIGN_OR_RETURN(auto table, dem::MaterialTable::Create(config.materials));
    for (const auto& m : config.materials.materials) run.material_names().push_back(m.name);
    const int wall_material = *table.FindMaterial(test_.wall_material());

    std::vector<int> material_of_component;
    for (const auto& c : plan.components) {
      material_of_component.push_back(*table.FindMaterial(c.material));
    }
    // A resumed run's particles come from its checkpoint; the walls are built from the placement
    // all the same (it is deterministic), so that they are those the checkpoint was written with.
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<dem::Vec3> positions, formation_->Place(particles));
    double top = 0;
    for (std::size_t i = 0; i < positions.size(); ++i) {
      top = std::max(top, positions[i].z + particles.radii_m[i]);
    }
    formation_->AddWalls(wall_material, particles.max_radius_m, top, config.walls);
    dem::WallSpec plate;
    plate.name = "plate";
    plate.material = wall_material;
    plate.geometry = dem::MeshWall{Disk(0.5 * test_.plate_diameter_m())};
    config.walls.push_back(std::move(plate));
    vessel_ = MeshWallParts(config.walls);
    double domain_top = formation_->DomainTop();
    for (std::size_t i = 0; i < particles.radii_m.size(); ++i) {
      dem::ParticleInit init;
      init.position_m = positions[i];
      init.radius_m = particles.radii_m[i];
      init.material = material_of_component[particles.component_index[i]];
      config.particles.push_back(init);
      domain_top = std::max(domain_top, positions[i].z);
    }
    config.options = spec::ToSimulationOptions(run.spec().engine(), run.options().threads);
    // What falls off the plate leaves the domain a plate radius below it.
    const double reach = std::max(0.75 * test_.plate_diameter_m(), formation_->Reach());
    config.options.domain_min_m = dem::Vec3{-reach, -reach, -0.5 * test_.plate_diameter_m()};
    config.options.domain_max_m = dem::Vec3{reach, reach, domain_top + 4 * particles.max_radius_m};
    BLENDSIM_RETURN_IF_ERROR(run.CreateSimulation(std::move(config), engine));
    spec::AddComponentReports(particles, run.state().mutable_report());
    if (!engine) run.state().set_phase(formation_->FirstPhase());
    return absl::OkStatus();
  }

  absl::Status Execute(JobRun& run) override {
    dem::Simulation& sim = run.sim();
    BLENDSIM_RETURN_IF_ERROR(formation_->Form(run));
    while (sim.time_s() < test_.duration_max_s() - 0.5 * sim.time_step_s()) {
      BLENDSIM_RETURN_IF_ERROR(
          run.AdvanceTo(std::min(test_.duration_max_s(), sim.time_s() + kCheckS)));
      BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
      if (sim.time_s() >= kMinS && MaxSpeedInPlay(sim) < test_.rest_velocity_m_s()) break;
    }
    if (MaxSpeedInPlay(sim) >= test_.rest_velocity_m_s()) {
      run.AddWarning(
          absl::StrCat("heap not at rest after heap_test.duration_max_s = ", test_.duration_max_s(),
                       " s (max particle speed ", MaxSpeedInPlay(sim), " m/s); measured anyway"));
    }
    return absl::OkStatus();
  }

  void Conclude(JobRun& run) override {
    DropRecords(run);
    const auto& p = run.sim().particles();
    const double d50 = MassMedianDiameter(p);
    WarnIfTooSmall(run, bulk::BulkTestDimension::kHeapPlate, test_.plate_diameter_m(), d50);
    formation_->WarnIfTooSmall(run, d50);
    std::vector<bulk::Vec3> centers;
    std::vector<double> radii;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!formation_->InHeap(p.z()[i])) continue;
      centers.emplace_back(p.x()[i], p.y()[i], p.z()[i]);
      radii.push_back(p.radius()[i]);
    }
    bulk::HeapAngleOptions options;
    options.sectors = test_.sectors();
    absl::StatusOr<bulk::HeapAngleResult> heap =
        bulk::MeasureHeapAngle(centers, radii, bulk::HeapPlate{}, options);
    if (!heap.ok()) {
      run.AddWarning(absl::StrCat("heap_test: the heap could not be measured (",
                                  heap.status().message(),
                                  "); more powder (bulk_volume_m3) or a finer one gives the fit "
                                  "more points"));
      return;
    }
    v1::Measurement& m = *run.state().mutable_report()->add_measurements();
    m.set_name(kAngleName);
    m.set_unit("deg");
    for (const auto& sector : heap->sectors) m.add_samples(sector.angle_deg);
    m.set_mean(heap->mean_angle_deg);
    m.set_sd(heap->sd_angle_deg);
    results::NamedSeries series;
    series.name = "heap_sectors";
    series.description =
        "the heap's flank per azimuthal sector: its azimuth range, the fitted angle and slope, "
        "the fit's height at the axis and the heap's outer radius";
    series.columns = {{"start_deg", "deg", {}}, {"end_deg", "deg", {}},
                      {"angle_deg", "deg", {}}, {"slope", "1", {}},
                      {"intercept_m", "m", {}}, {"heap_radius_m", "m", {}},
                      {"fit_points", "1", {}}};
    for (const auto& sector : heap->sectors) {
      const double row[] = {sector.start_deg,
                            sector.end_deg,
                            sector.angle_deg,
                            sector.slope,
                            sector.intercept_m,
                            sector.heap_radius_m,
                            static_cast<double>(sector.fit_points)};
      for (std::size_t c = 0; c < series.columns.size(); ++c) {
        series.columns[c].values.push_back(row[c]);
      }
    }
    run.AddKindSeries(std::move(series));
  }

  std::string MeasurementDescription(const std::string& name) const override {
    return name == kAngleName ? "static angle of repose: the heap's flank angle atan(-slope) in "
                                "each azimuthal sector"
                              : "";
  }

  double PlannedDuration(const JobRun&) const override { return test_.duration_max_s(); }
  std::string PhaseName(const JobRun& run) const override { return formation_->PhaseName(run); }
  std::optional<VesselParts> ResultsVessel(const JobRun&) const override { return vessel_; }

 private:
  std::optional<VesselParts> vessel_;  // the funnel or the tube, and the plate
  v1::HeapTestSpec test_;
  v1::JobSpec plan_spec_;
  std::unique_ptr<HeapFormation> formation_;
};

}  // namespace

std::unique_ptr<JobKind> MakeHeapTestKind(const v1::JobSpec& spec) {
  return std::make_unique<HeapTestKind>(spec);
}

}  // namespace blendsim::runner
