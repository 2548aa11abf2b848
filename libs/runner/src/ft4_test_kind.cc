// The FT4 bulk test (basic flow energy, docs/bulk-tests.md "FT4"). The vessel (cylinder_bed.h)
// is filled with (1 + kFt4Overfill) x the split bed, settles, and is split: grains whose centre
// is above bed_height_m are removed. The blade, parked above the fill column, moves down to
// the traverse start and runs spec::Ft4Programme: each pass a rotation plus a translation
// along z (a helix, bulk::ComputeBladeKinematics). During a test traverse the wall impulses of
// the blade give its mean torque and axial force over each depth interval; E of the traverse
// is bulk::ComputeFlowEnergy over those means.
//
// The blade: two thin twisted blades from 0.1 D to the tip, each a piece of the helicoid whose
// pitch is the conditioning helix's, 2 pi R tan|a|, spanning 60 degrees. A conditioning pass
// going down (clockwise) screws it through the bed along its own surface, the slicing action of
// the instrument's conditioning; a test traverse (anticlockwise) pushes the bed with its face
// at twice the helicoid's local angle; an upward pass turning clockwise lifts the bed with it.
// No shaft, no thickness.
//
// What a checkpoint carries: the phase (SETTLING until the split, TESTING after it, with
// rotation_start_s the programme's start), and the record "_ft4_trace" in the report: per
// test-traverse row, (cycle, kind 0 start / 1 interval end, time [s], blade height [m],
// blade angle [rad], torque [N m], force [N]), and "_segment", the last schedule segment begun
// (RunSegment): every motion change happens at a time fixed by the spec.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <vector>

#include "absl/strings/str_cat.h"
#include "blendsim/bulk/ft4.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/bulk_tests.h"
#include "cylinder_bed.h"
#include "job_kind.h"
#include "vessel_charge.h"

namespace blendsim::runner {
namespace {

constexpr char kTrace[] = "_ft4_trace";
constexpr int kRowSize = 7;
constexpr int kBladeWall = 2;
constexpr double kPositioningSpeedMS = 1.0;  // from the parking height to the traverse start
constexpr double kHubFraction = 0.1;         // hub radius / blade diameter
constexpr double kBladeSpan = std::numbers::pi / 3;
constexpr int kRadialSegments = 6, kAngularSegments = 8;

struct Row {
  int cycle = 0;
  bool start = false;
  double time_s = 0, height_m = 0, angle_rad = 0, torque_n_m = 0, force_n = 0;
};

// The two blades; each one's edge at theta_0 (0 and pi) is its lowest, at z = lowest_z.
dem::TriangleMesh BladeMesh(double diameter_m, double helix_angle_deg, double lowest_z) {
  const double tip = 0.5 * diameter_m, hub = kHubFraction * diameter_m;
  const double rise_per_rad = tip * std::tan(std::abs(helix_angle_deg) * std::numbers::pi / 180);
  auto point = [&](double r, double theta0, double u) {
    const double theta = theta0 + u * kBladeSpan;
    return dem::Vec3{r * std::cos(theta), r * std::sin(theta),
                     lowest_z + rise_per_rad * u * kBladeSpan};
  };
  dem::TriangleMesh mesh;
  for (double theta0 : {0.0, std::numbers::pi}) {
    for (int i = 0; i < kRadialSegments; ++i) {
      const double r0 = hub + (tip - hub) * i / kRadialSegments;
      const double r1 = hub + (tip - hub) * (i + 1) / kRadialSegments;
      for (int j = 0; j < kAngularSegments; ++j) {
        const double u0 = static_cast<double>(j) / kAngularSegments;
        const double u1 = static_cast<double>(j + 1) / kAngularSegments;
        mesh.triangles.push_back(
            {point(r0, theta0, u0), point(r1, theta0, u0), point(r1, theta0, u1)});
        mesh.triangles.push_back(
            {point(r0, theta0, u0), point(r1, theta0, u1), point(r0, theta0, u1)});
      }
    }
  }
  return mesh;
}

class Ft4TestKind : public JobKind {
 public:
  explicit Ft4TestKind(const v1::JobSpec& spec)
      : test_(spec::ResolvedFt4Test(spec)),
        plan_spec_(spec::Ft4TestAsBlending(spec)),
        programme_(spec::Ft4Programme(test_)),
        settle_(plan_spec_, "ft4_test.settle_max_s") {
    bed_.radius_m = 0.5 * test_.vessel_diameter_m();
    bed_.bulk_volume_m3 = (1 + spec::kFt4Overfill) * std::numbers::pi * bed_.radius_m *
                          bed_.radius_m * test_.bed_height_m();
    bed_.wall_material = test_.wall_material();
    bed_.seed = test_.seed();
    park_height_m_ = bed_.WallHeightM() + 0.1 * test_.vessel_diameter_m();
    start_height_m_ = spec::Ft4TraverseStartHeightM(test_);
  }

  absl::Status SetUp(JobRun& run, std::istream* engine) override {
    BLENDSIM_ASSIGN_OR_RETURN(dem::SimulationConfig config,
                              CylinderBedConfig(run, plan_spec_, bed_, engine != nullptr));
    dem::WallSpec blade;
    blade.name = "blade";
    blade.material = config.walls[kCylinderSideWall].material;
    blade.geometry =
        dem::MeshWall{BladeMesh(test_.blade_diameter_m(), test_.helix_angle_deg(), park_height_m_)};
    blade.torque_reference_m = dem::Vec3{0, 0, park_height_m_};
    config.walls.push_back(std::move(blade));
    vessel_ = MeshWallParts(config.walls);  // the blade
    BLENDSIM_RETURN_IF_ERROR(run.CreateSimulation(std::move(config), engine));
    run.state().set_phase(v1::RunnerCheckpoint::SETTLING);
    return absl::OkStatus();
  }

  void StartFresh(JobRun& run) override {
    std::error_code ignored;
    std::filesystem::remove(run.options().out_dir / "ft4_trace.csv", ignored);
  }

  // Settles the poured bed and splits it at bed_height_m.
  absl::Status Prepare(JobRun& run) override {
    if (run.state().phase() != v1::RunnerCheckpoint::SETTLING) return absl::OkStatus();
    BLENDSIM_RETURN_IF_ERROR(settle_.Settle(run));
    dem::Simulation& sim = run.sim();
    const double split = test_.bed_height_m();
    sim.RemoveParticlesIf([&](std::size_t i) { return sim.particles().z()[i] > split; });
    const auto& p = sim.particles();
    const double d50 = MassMedianDiameter(p);
    WarnIfTooSmall(run, bulk::BulkTestDimension::kFt4Bore, test_.vessel_diameter_m(), d50);
    WarnIfTooSmall(run, bulk::BulkTestDimension::kFt4BladeGap,
                   0.5 * (test_.vessel_diameter_m() - test_.blade_diameter_m()), d50);
    const double surface = BedSurfaceHeight(p, bed_.radius_m, 0);
    if (surface < 0.98 * split) {
      run.AddWarning(absl::StrCat("ft4_test: the settled bed (", surface,
                                  " m) is lower than the split at bed_height_m = ", split,
                                  " m; the vessel is not full"));
    }
    double mass = 0;
    for (double inv : p.inv_mass()) mass += inv > 0 ? 1 / inv : 0;
    v1::Measurement& density = *run.state().mutable_report()->add_measurements();
    density.set_name("split_bulk_density");
    density.set_unit("kg/m3");
    density.set_mean(mass / (std::numbers::pi * bed_.radius_m * bed_.radius_m * split));
    density.add_samples(density.mean());
    run.state().mutable_report()->set_particles(static_cast<int64_t>(p.size()));
    run.state().set_rotation_start_s(sim.time_s());
    run.state().set_phase(v1::RunnerCheckpoint::TESTING);
    return absl::OkStatus();
  }

  // Segment 0 is the positioning, segment k + 1 the programme's pass k.
  absl::Status Execute(JobRun& run) override {
    dem::Simulation& sim = run.sim();
    double t = run.state().rotation_start_s() + PositioningS(sim);
    BLENDSIM_RETURN_IF_ERROR(RunSegment(run, 0, t, [&] {
      dem::WallMotion motion;
      motion.velocity_m_s =
          dem::Vec3{0, 0, -(park_height_m_ - start_height_m_) / PositioningS(sim)};
      motion.start_time_s = sim.time_s();
      return sim.SetWallMotion(kBladeWall, motion);
    }));
    for (std::size_t k = 0; k < programme_.size(); ++k) {
      const spec::Ft4Pass& pass = programme_[k];
      BLENDSIM_ASSIGN_OR_RETURN(const Motion m, MotionOf(pass));
      const double duration = std::abs(pass.to_height_m - pass.from_height_m) / std::abs(m.axial);
      const auto begin = [&] {
        dem::WallMotion motion;
        motion.axis_direction = dem::Vec3{0, 0, 1};
        motion.speed_rpm = m.omega * 30 / std::numbers::pi;
        motion.velocity_m_s = dem::Vec3{0, 0, m.axial};
        motion.start_time_s = sim.time_s();
        BLENDSIM_RETURN_IF_ERROR(sim.SetWallMotion(kBladeWall, motion));
        if (pass.kind == spec::Ft4Pass::kTest) {
          sim.ResetWallImpulses();
          AddRow(run, {pass.cycle, true, sim.time_s(), BladeHeight(sim), BladeAngle(sim), 0, 0});
        }
        return absl::OkStatus();
      };
      const int segment = static_cast<int>(k) + 1;
      if (pass.kind != spec::Ft4Pass::kTest) {
        BLENDSIM_RETURN_IF_ERROR(RunSegment(run, segment, t + duration, begin));
      } else {
        BLENDSIM_RETURN_IF_ERROR(BeginSegment(run, segment, begin));
        BLENDSIM_RETURN_IF_ERROR(Traverse(run, pass, m, t, duration));
      }
      t += duration;
    }
    return run.MaybeSnapshot();
  }

  void Conclude(JobRun& run) override {
    std::vector<Row> rows = Rows(run);
    DropRecords(run);
    const int cycles = test_.test_cycles() + test_.flow_rate_tip_speeds_m_s_size();
    std::vector<double> energies(cycles, 0.0), ends(cycles, 0.0);
    std::ofstream csv(run.options().out_dir / "ft4_trace.csv");
    csv << "cycle,tip_speed_m_s,time_s,blade_height_m,blade_angle_rad,mid_height_m,depth_m,"
           "torque_n_m,force_n,energy_gradient_mj_mm,cumulative_energy_mj\n";
    results::NamedSeries trace;  // the CSV's columns
    trace.name = "ft4_trace";
    trace.description =
        "each test traverse's depth intervals: the blade's pose at the interval's end, its mean "
        "torque and axial force over the interval, the energy gradient and the cumulative energy "
        "(time since the programme started)";
    trace.columns = {{"cycle", "1", {}},
                     {"tip_speed_m_s", "m/s", {}},
                     {"time_s", "s", {}},
                     {"blade_height_m", "m", {}},
                     {"blade_angle_rad", "rad", {}},
                     {"mid_height_m", "m", {}},
                     {"depth_m", "m", {}},
                     {"torque_n_m", "N.m", {}},
                     {"force_n", "N", {}},
                     {"energy_gradient_mj_mm", "mJ/mm", {}},
                     {"cumulative_energy_mj", "mJ", {}}};
    // Written with whatever cycles have a trace, also when a later one has none.
    struct AddTrace {
      JobRun& run;
      results::NamedSeries& trace;
      ~AddTrace() { run.AddKindSeries(std::move(trace)); }
    } add_trace{run, trace};
    for (int c = 0; c < cycles; ++c) {
      std::vector<const Row*> traverse;
      for (const Row& r : rows) {
        if (r.cycle == c) traverse.push_back(&r);
      }
      if (traverse.size() < 2 || !traverse[0]->start) {
        run.AddWarning(absl::StrCat("ft4_test: test cycle ", c + 1, " has no trace"));
        return;
      }
      absl::StatusOr<bulk::FlowEnergy> energy = Energy(traverse, TipSpeed(c));
      if (!energy.ok()) {
        run.AddWarning(absl::StrCat("ft4_test: the flow energy of test cycle ", c + 1,
                                    " could not be computed: ", energy.status().message()));
        return;
      }
      energies[c] = energy->energy_j;
      ends[c] = traverse.back()->time_s - run.state().rotation_start_s();
      for (std::size_t i = 1; i < traverse.size(); ++i) {
        const Row& r = *traverse[i];
        const double mid = 0.5 * (traverse[i - 1]->height_m + r.height_m);
        const std::initializer_list<double> row = {static_cast<double>(c + 1),
                                                   TipSpeed(c),
                                                   r.time_s - run.state().rotation_start_s(),
                                                   r.height_m,
                                                   r.angle_rad,
                                                   mid,
                                                   test_.bed_height_m() - mid,
                                                   r.torque_n_m,
                                                   r.force_n,
                                                   Gradient(r),
                                                   1e3 * energy->cumulative_energy_j[i]};
        csv << CsvNumbers(row);
        std::size_t column = 0;
        for (double v : row) trace.columns[column++].values.push_back(v);
      }
    }
    Report(run, energies, ends);
    // The split bulk density, measured first, after the energies.
    auto* measurements = run.state().mutable_report()->mutable_measurements();
    for (int i = 0; i + 1 < measurements->size(); ++i) {
      if (measurements->Get(i).name() == "split_bulk_density") measurements->SwapElements(i, i + 1);
    }
  }

  double PlannedDuration(const JobRun& run) const override {
    const double start = run.state().phase() == v1::RunnerCheckpoint::TESTING
                             ? run.state().rotation_start_s()
                             : test_.settle_max_s();
    double total = start + PositioningS(run.sim());
    for (const spec::Ft4Pass& pass : programme_) {
      total += spec::Ft4PassDurationS(pass, test_.helix_angle_deg());
    }
    return total;
  }
  std::string PhaseName(const JobRun& run) const override {
    return VesselPhaseName(run, "ft4 cycles");
  }
  std::optional<VesselParts> ResultsVessel(const JobRun&) const override { return vessel_; }
  std::string MeasurementDescription(const std::string& name) const override {
    if (name == "basic_flow_energy") {
      return "flow energy E of each repeatability test traverse that followed a conditioning "
             "pass (work of the blade's torque and axial force)";
    }
    if (name == "stability_index") return "stability index E_n / E_1 of the repeatability cycles";
    if (name == "flow_rate_index") {
      return "flow rate index: E at the slowest / E at the fastest variable-rate tip speed";
    }
    if (name == "split_bulk_density") return "mass below bed_height_m after the split / its volume";
    return "";
  }
  double ResultsTimeOrigin(const JobRun& run) const override {
    return run.state().rotation_start_s();
  }

 private:
  struct Motion {
    double omega = 0;  // about +z [rad/s]
    double axial = 0;  // along +z [m/s]
  };

  // The move from the parking height to the traverse start, at about kPositioningSpeedMS and
  // in a whole number of steps, so that the blade stops exactly at the start.
  double PositioningS(const dem::Simulation& sim) const {
    const double dt = sim.time_step_s();
    return dt * std::ceil((park_height_m_ - start_height_m_) / (kPositioningSpeedMS * dt));
  }

  double TipSpeed(int cycle) const {
    return cycle < test_.test_cycles()
               ? test_.tip_speed_m_s()
               : test_.flow_rate_tip_speeds_m_s(cycle - test_.test_cycles());
  }

  // The blade's angular and axial speed on a pass: a test traverse on the spec's helix (a < 0:
  // anticlockwise going down); every other pass turns clockwise on a helix of the same |a|.
  absl::StatusOr<Motion> MotionOf(const spec::Ft4Pass& pass) const {
    const bool test_helix =
        pass.kind == spec::Ft4Pass::kTest || pass.kind == spec::Ft4Pass::kTestReturn;
    BLENDSIM_ASSIGN_OR_RETURN(
        const bulk::BladeKinematics k,
        bulk::ComputeBladeKinematics(
            {test_.blade_diameter_m(),
             test_helix ? test_.helix_angle_deg() : -test_.helix_angle_deg(), pass.tip_speed_m_s}));
    const double omega = -std::abs(k.angular_speed_rad_s);  // clockwise
    switch (pass.kind) {
      case spec::Ft4Pass::kTest:
        return Motion{k.angular_speed_rad_s, k.axial_speed_m_s};
      case spec::Ft4Pass::kConditioningDown:
        return Motion{omega, k.axial_speed_m_s};
      case spec::Ft4Pass::kConditioningUp:
      case spec::Ft4Pass::kTestReturn:
        return Motion{omega, -k.axial_speed_m_s};
    }
    return absl::InternalError("unknown FT4 pass");
  }

  // The blade's lowest point above the base: its parking height plus its translation.
  double BladeHeight(const dem::Simulation& sim) const {
    return park_height_m_ + sim.wall_pose(kBladeWall).translation_m.z;
  }

  // The rotation's angle about +z, in (-pi, pi].
  static double BladeAngle(const dem::Simulation& sim) {
    const auto& r = sim.wall_pose(kBladeWall).rotation;
    return std::atan2(r[1][0], r[0][0]);
  }

  // A test traverse in depth intervals of about depth_interval_m: at each interval's end the
  // blade's pose and its mean torque and force over the interval (impulses / duration).
  absl::Status Traverse(JobRun& run, const spec::Ft4Pass& pass, const Motion& m, double start,
                        double duration) {
    dem::Simulation& sim = run.sim();
    const int intervals = std::max(
        1, static_cast<int>(std::ceil(
               std::abs(pass.from_height_m - pass.to_height_m) / test_.depth_interval_m() - 1e-9)));
    int done = 0;  // intervals recorded (before a resume)
    for (const Row& r : Rows(run)) done += r.cycle == pass.cycle && !r.start ? 1 : 0;
    for (int i = done + 1; i <= intervals; ++i) {
      const double end = start + duration * i / intervals;
      BLENDSIM_RETURN_IF_ERROR(run.AdvanceTo(end));
      BLENDSIM_RETURN_IF_ERROR(run.MaybeSnapshot());
      const std::vector<Row> rows = Rows(run);
      const Row& last = rows.back();
      const double dt = sim.time_s() - last.time_s;
      const dem::WallLoad& load = sim.wall_load(kBladeWall);
      Row row;
      row.cycle = pass.cycle;
      row.time_s = sim.time_s();
      row.height_m = BladeHeight(sim);
      // The rotation's angle, unwrapped towards the expected turn since the last row.
      const double expected = last.angle_rad + m.omega * dt;
      row.angle_rad = expected + std::remainder(BladeAngle(sim) - expected, 2 * std::numbers::pi);
      // Resisting magnitudes: the particles' torque and force on the blade against its motion.
      row.torque_n_m = -std::copysign(1.0, m.omega) * load.angular_impulse_n_m_s.z / dt;
      row.force_n = -std::copysign(1.0, m.axial) * load.impulse_n_s.z / dt;
      AddRow(run, row);
      sim.ResetWallImpulses();
    }
    return absl::OkStatus();
  }

  static void AddRow(JobRun& run, const Row& r) {
    v1::Measurement& trace = Record(run, kTrace);
    for (double v : {static_cast<double>(r.cycle), r.start ? 0.0 : 1.0, r.time_s, r.height_m,
                     r.angle_rad, r.torque_n_m, r.force_n}) {
      trace.add_samples(v);
    }
  }

  static std::vector<Row> Rows(JobRun& run) {
    const v1::Measurement& trace = Record(run, kTrace);
    std::vector<Row> rows;
    for (int k = 0; k + kRowSize <= trace.samples_size(); k += kRowSize) {
      rows.push_back({static_cast<int>(trace.samples(k)), trace.samples(k + 1) == 0,
                      trace.samples(k + 2), trace.samples(k + 3), trace.samples(k + 4),
                      trace.samples(k + 5), trace.samples(k + 6)});
    }
    return rows;
  }

  bulk::BladeOptions BladeAt(double tip_speed) const {
    return {test_.blade_diameter_m(), test_.helix_angle_deg(), tip_speed};
  }

  // g = T / (R |tan a|) + F [J/m = mJ/mm].
  double Gradient(const Row& r) const {
    const double radius = 0.5 * test_.blade_diameter_m();
    const double tan_a = std::abs(std::tan(test_.helix_angle_deg() * std::numbers::pi / 180));
    return r.torque_n_m / (radius * tan_a) + r.force_n;
  }

  // The traverse's interval means at their mid heights, with the first and the last repeated at
  // the traverse's ends: the trapezoid rule of bulk::ComputeFlowEnergy then gives exactly the
  // work sum of (mean g) |dh| over the intervals.
  absl::StatusOr<bulk::FlowEnergy> Energy(const std::vector<const Row*>& traverse,
                                          double tip_speed) const {
    std::vector<bulk::Ft4Sample> samples;
    samples.push_back({traverse[0]->height_m, traverse[1]->torque_n_m, traverse[1]->force_n});
    for (std::size_t i = 1; i < traverse.size(); ++i) {
      const Row& r = *traverse[i];
      samples.push_back({0.5 * (traverse[i - 1]->height_m + r.height_m), r.torque_n_m, r.force_n});
    }
    samples.push_back(
        {traverse.back()->height_m, traverse.back()->torque_n_m, traverse.back()->force_n});
    return bulk::ComputeFlowEnergy(samples, BladeAt(tip_speed));
  }

  // basic_flow_energy: the E of the repeatability cycles that followed a conditioning pass (all
  // with full_conditioning, else all but the first, which meets the poured bed), their mean and
  // sd. stability_index = E_n / E_1 and flow_rate_index from bulk::ComputeFt4Indices.
  void Report(JobRun& run, const std::vector<double>& energies, const std::vector<double>& ends) {
    const int n = test_.test_cycles();
    const int first = test_.full_conditioning() || n == 1 ? 0 : 1;
    v1::Measurement& bfe = *run.state().mutable_report()->add_measurements();
    bfe.set_name("basic_flow_energy");
    bfe.set_unit("mJ");
    for (int c = first; c < n; ++c) {
      bfe.add_samples(1e3 * energies[c]);
      bfe.add_sample_times_s(ends[c]);
    }
    SetMeanAndSd(bfe);
    if (n == 1 && !test_.full_conditioning()) {
      run.AddWarning(
          "ft4_test: one test cycle, on the poured bed: its energy has no conditioning before it "
          "and no spread");
    }
    bulk::Ft4Programme programme;
    programme.repeatability_cycles = n;
    programme.variable_rate_tip_speeds_m_s.assign(test_.flow_rate_tip_speeds_m_s().begin(),
                                                  test_.flow_rate_tip_speeds_m_s().end());
    absl::StatusOr<bulk::Ft4Indices> indices = bulk::ComputeFt4Indices(energies, programme);
    if (!indices.ok()) {
      run.AddWarning(
          absl::StrCat("ft4_test: no stability or flow rate index: ", indices.status().message()));
      return;
    }
    auto add = [&](const char* name, double value) {
      v1::Measurement& m = *run.state().mutable_report()->add_measurements();
      m.set_name(name);
      m.set_unit("1");
      m.set_mean(value);
      m.add_samples(value);
    };
    if (n >= 2) add("stability_index", indices->stability_index);
    if (test_.flow_rate_tip_speeds_m_s_size() > 0) add("flow_rate_index", indices->flow_rate_index);
  }

  v1::Ft4TestSpec test_;
  v1::JobSpec plan_spec_;
  std::optional<VesselParts> vessel_;
  std::vector<spec::Ft4Pass> programme_;
  VesselCharge settle_;  // only its Settle, with the test's filling settings
  CylinderBed bed_;
  double park_height_m_ = 0;
  double start_height_m_ = 0;
};

}  // namespace

std::unique_ptr<JobKind> MakeFt4TestKind(const v1::JobSpec& spec) {
  return std::make_unique<Ft4TestKind>(spec);
}

}  // namespace blendsim::runner
