#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/calibration.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/spec_io.h"
#include "blendsim/spec/sweep.h"
#include "blendsim/spec/translate.h"

namespace blendsim::spec {
namespace {

v1::JobSpec Parse(const std::string& yaml) {
  auto spec = ParseJobSpec(yaml);
  EXPECT_TRUE(spec.ok()) << spec.status();
  return spec.ok() ? *spec : v1::JobSpec();
}

constexpr char kMaterials[] = R"(
materials:
  - name: glass
    density_kg_m3: 2500
    poisson_ratio: 0.25
    shear_modulus_pa: 1.0e7
    self: {restitution: 0.5, static_friction: 0.3}
  - name: steel
    density_kg_m3: 7800
    poisson_ratio: 0.3
    shear_modulus_pa: 7.0e10
interactions:
  - {material_a: glass, material_b: steel, params: {restitution: 0.6, static_friction: 0.4}}
)";

std::string ValidSimulation() {
  return std::string(kMaterials) + R"(
simulation:
  duration_s: 0.01
  particles: [{position_m: {z: 0.1}, radius_m: 0.001, material: glass}]
  walls: [{name: floor, material: steel, plane: {normal: {z: 1}}}]
)";
}

std::string ValidBlending() {
  return std::string(kMaterials) + R"(
blending:
  duration_s: 10
  formulation:
    api_material: glass
    components:
      - {material: glass, mass_fraction_pct: 10, size: {d10_m: 1e-4, d50_m: 2e-4, d90_m: 3e-4}}
      - {material: steel, mass_fraction_pct: 90, size: {d10_m: 1e-4, d50_m: 2e-4, d90_m: 3e-4}}
  vessel: {preset: lab-v-3l, wall_material: steel, speed_rpm: 24}
  filling: {fill_level_pct: 32}
)";
}

void ExpectErrors(const absl::Status& status, const std::vector<std::string>& fragments) {
  ASSERT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
  for (const auto& f : fragments) {
    EXPECT_NE(status.message().find(f), std::string::npos)
        << "missing \"" << f << "\" in: " << status.message();
  }
}

std::string ValidDrumTest() {
  return std::string(kMaterials) + R"(
drum_test:
  powder:
    components:
      - {material: glass, mass_fraction_pct: 100, size: {d10_m: 2e-3, d50_m: 2e-3, d90_m: 2e-3}}
  length_m: 0.05
  wall_material: steel
)";
}

TEST(ValidateJobSpec, ValidSimulationPasses) {
  EXPECT_TRUE(ValidateJobSpec(Parse(ValidSimulation())).ok())
      << ValidateJobSpec(Parse(ValidSimulation()));
}

TEST(ValidateJobSpec, ValidBlendingPasses) {
  EXPECT_TRUE(ValidateJobSpec(Parse(ValidBlending())).ok())
      << ValidateJobSpec(Parse(ValidBlending()));
}

// A spec that arrives as a binary gRPC message never went through the YAML reader's check.
TEST(ValidateJobSpec, EnumNumberWithoutEnumeratorIsRefused) {
  v1::JobSpec spec = Parse(ValidBlending());
  spec.mutable_blending()->mutable_filling()->set_pattern(static_cast<v1::Filling::Pattern>(99));
  const absl::Status status = ValidateJobSpec(spec);
  EXPECT_TRUE(absl::IsInvalidArgument(status));
  EXPECT_NE(status.message().find("blending.filling.pattern"), std::string::npos) << status;
  EXPECT_NE(status.message().find("got 99"), std::string::npos) << status;
}

TEST(ValidateJobSpec, NoKindIsRefused) {
  ExpectErrors(ValidateJobSpec(Parse(kMaterials)), {"kind must set one job kind"});
}

TEST(ValidateJobSpec, ReportsEveryBadFieldWithPathAndRange) {
  v1::JobSpec spec = Parse(ValidSimulation());
  spec.mutable_materials(1)->set_shear_modulus_pa(-3);
  spec.mutable_materials(0)->set_poisson_ratio(0.7);
  spec.mutable_simulation()->mutable_particles(0)->set_radius_m(0);
  spec.mutable_simulation()->mutable_particles(0)->set_material("sand");
  spec.mutable_simulation()->set_duration_s(-1);
  spec.mutable_engine()->set_chunks(-2);
  ExpectErrors(ValidateJobSpec(spec),
               {"materials[1].shear_modulus_pa must be in [1000, 1e+13], got -3",
                "materials[0].poisson_ratio must be in (-1, 0.5), got 0.7",
                "simulation.particles[0].radius_m must be in", "got 0",
                "simulation.particles[0].material names unknown material \"sand\"",
                "simulation.duration_s must be in", "engine.chunks must be in [0, 4096], got -2"});
}

// engine.backend names a registered backend; empty is the CPU one.
TEST(ValidateJobSpec, EngineBackendMustBeARegisteredOne) {
  v1::JobSpec spec = Parse(ValidSimulation());
  EXPECT_TRUE(ValidateJobSpec(spec).ok());
  EXPECT_EQ(ToSimulationOptions(spec.engine(), 0).backend, "cpu");
  spec.mutable_engine()->set_backend("cpu");
  EXPECT_TRUE(ValidateJobSpec(spec).ok());
  spec.mutable_engine()->set_backend("cuda");
  ExpectErrors(ValidateJobSpec(spec),
               {"engine.backend must be one of cpu (or empty: cpu), got \"cuda\""});
}

TEST(ValidateJobSpec, DuplicateMaterialNameIsRefused) {
  v1::JobSpec spec = Parse(ValidSimulation());
  spec.mutable_materials(1)->set_name("glass");
  ExpectErrors(ValidateJobSpec(spec), {"materials[1].name \"glass\" is listed twice"});
}

TEST(ValidateJobSpec, UnknownContactModelIsRefused) {
  v1::JobSpec spec = Parse(ValidSimulation());
  spec.mutable_materials(0)->mutable_self()->set_contact_model("linear_spring");
  ExpectErrors(ValidateJobSpec(spec),
               {"materials[0].self.contact_model must be one of hertz_mindlin"});
}

TEST(ValidateJobSpec, RestitutionOutOfRange) {
  v1::JobSpec spec = Parse(ValidSimulation());
  spec.mutable_interactions(0)->mutable_params()->set_restitution(1.5);
  ExpectErrors(ValidateJobSpec(spec), {"interactions[0].params.restitution must be in"});
}

TEST(ValidateJobSpec, WallWithoutShape) {
  v1::JobSpec spec = Parse(ValidSimulation());
  spec.mutable_simulation()->mutable_walls(0)->clear_plane();
  ExpectErrors(ValidateJobSpec(spec), {"simulation.walls[0] must set one shape"});
}

TEST(ValidateJobSpec, ZeroPlaneNormal) {
  v1::JobSpec spec = Parse(ValidSimulation());
  spec.mutable_simulation()->mutable_walls(0)->mutable_plane()->mutable_normal()->set_z(0);
  ExpectErrors(ValidateJobSpec(spec), {"simulation.walls[0].plane.normal must be a non-zero"});
}

TEST(ValidateJobSpec, MassFractionsMustSumTo100) {
  v1::JobSpec spec = Parse(ValidBlending());
  spec.mutable_blending()->mutable_formulation()->mutable_components(1)->set_mass_fraction_pct(80);
  ExpectErrors(ValidateJobSpec(spec), {"mass_fraction_pct must sum to 100", "got 90"});
}

TEST(ValidateJobSpec, SizeOrderAndApiAndPreset) {
  v1::JobSpec spec = Parse(ValidBlending());
  auto* blend = spec.mutable_blending();
  blend->mutable_formulation()->mutable_components(0)->mutable_size()->set_d10_m(5e-4);
  blend->mutable_formulation()->set_api_material("steel_dust");
  blend->mutable_vessel()->set_preset("lab-v-5l");
  blend->mutable_filling()->set_fill_level_pct(120);
  ExpectErrors(ValidateJobSpec(spec),
               {"blending.formulation.components[0].size must satisfy d10_m <= d50_m <= d90_m",
                "blending.formulation.api_material must be one of the components",
                "blending.vessel.preset must be one of lab-v-3l",
                "blending.filling.fill_level_pct must be in [1, 90], got 120"});
}

TEST(ValidateJobSpec, SingleSamplingBinIsRefused) {
  v1::JobSpec spec = Parse(ValidBlending());
  auto* bin = spec.mutable_blending()->mutable_sampling()->add_bins();
  bin->set_radius_m(0.01);
  bin->set_height_m(0.02);
  ExpectErrors(ValidateJobSpec(spec), {"blending.sampling.bins must list at least 2"});
}

TEST(ValidateJobSpec, NaNIsRefused) {
  v1::JobSpec spec = Parse(ValidSimulation());
  spec.mutable_simulation()->mutable_particles(0)->mutable_position_m()->set_x(NAN);
  ExpectErrors(ValidateJobSpec(spec), {"simulation.particles[0].position_m must have finite"});
}

}  // namespace
}  // namespace blendsim::spec

namespace blendsim::spec {
namespace {

TEST(ValidateJobSpec, ValidDrumTestPassesWithTheStudysDefaults) {
  const v1::JobSpec spec = Parse(ValidDrumTest());
  EXPECT_TRUE(ValidateJobSpec(spec).ok()) << ValidateJobSpec(spec);
  const v1::DrumTestSpec d = ResolvedDrumTest(spec);
  EXPECT_EQ(d.diameter_m(), 0.4);
  EXPECT_EQ(d.fill_level_pct(), 30.0);
  EXPECT_EQ(d.speed_rpm(), 25.0);
  // Its blending job: the drum as vessel, spin-up and sampled revolutions as the duration,
  // one save interval per sample.
  const v1::JobSpec blend = DrumTestAsBlending(spec);
  EXPECT_TRUE(ValidateJobSpec(blend).ok()) << ValidateJobSpec(blend);
  EXPECT_EQ(blend.blending().vessel().drum().diameter_m(), 0.4);
  EXPECT_DOUBLE_EQ(blend.blending().duration_s(), 3 * 60.0 / 25.0);
  EXPECT_DOUBLE_EQ(SaveIntervalS(spec), 60.0 / 25.0 / 8);
}

TEST(ValidateJobSpec, BadDrumTestFieldsAreNamedWithTheirRanges) {
  v1::JobSpec spec = Parse(ValidDrumTest());
  auto* d = spec.mutable_drum_test();
  d->set_length_m(0);
  d->set_fill_level_pct(95);
  d->set_wall_material("unobtainium");
  d->set_samples_per_revolution(-1);
  d->set_fit_fraction(1.5);
  d->mutable_powder()->mutable_components(0)->set_mass_fraction_pct(50);
  ExpectErrors(ValidateJobSpec(spec),
               {"drum_test.length_m must be in [0.001, 10]", "drum_test.fill_level_pct must be in",
                "drum_test.wall_material", "drum_test.samples_per_revolution must be in",
                "drum_test.fit_fraction must be in", "drum_test.powder.components"});
}

}  // namespace
}  // namespace blendsim::spec

namespace blendsim::spec {
namespace {

std::string Calibration(const std::string& parameter, const std::string& target) {
  std::string test;
  for (absl::string_view line : absl::StrSplit(ValidDrumTest(), '\n')) {
    if (!line.empty()) absl::StrAppend(&test, "        ", line, "\n");
  }
  return absl::StrCat("calibration:\n  parameters:\n    - ", parameter, "\n  targets:\n    - ",
                      target, "\n  tests:\n    - name: drum\n      spec:\n", test);
}

constexpr char kFriction[] =
    R"({field: "materials[0].self.static_friction", lower: 0.1, upper: 0.9})";
constexpr char kAngle[] =
    "{test: drum, measurement: dynamic_angle_of_repose, measured: 40, measured_sd: 1, unit: deg}";

TEST(ValidateCalibration, AValidCalibrationPassesAndItsTrialsSetTheParameters) {
  const v1::JobSpec spec = Parse(Calibration(kFriction, kAngle));
  ASSERT_TRUE(ValidateJobSpec(spec).ok()) << ValidateJobSpec(spec);
  auto trials = CalibrationTrialSpecs(spec, 7, {0.55});
  ASSERT_TRUE(trials.ok()) << trials.status();
  ASSERT_EQ(trials->size(), 1u);
  EXPECT_EQ((*trials)[0].name(), "calibration/trial-7/drum");
  EXPECT_EQ((*trials)[0].materials(0).self().static_friction(), 0.55);
  EXPECT_EQ(*GetNumberByPath((*trials)[0], "materials[0].self.static_friction"), 0.55);
  const CalibrationSettings settings = ResolvedCalibration(spec.calibration());
  EXPECT_EQ(settings.tolerance, 0.10);
  EXPECT_EQ(settings.trial_budget, 40);
}

TEST(ValidateCalibration, EveryBadFieldIsNamed) {
  // A path the test spec lacks; a bound outside what the validator allows; a target with no
  // unit, of an unknown test, and a tolerance of 0.
  ExpectErrors(
      ValidateJobSpec(Parse(Calibration(
          R"({field: "materials[5].self.static_friction", lower: 0.1, upper: 0.9})", kAngle))),
      {"calibration.parameters[0].field", "needs the index of an existing element"});
  ExpectErrors(ValidateJobSpec(Parse(Calibration(
                   R"({field: "materials[0].self.restitution", lower: 0.2, upper: 1.5})", kAngle))),
               {"with every parameter at its upper bound", "restitution"});
  ExpectErrors(ValidateJobSpec(Parse(Calibration(
                   kFriction, "{test: drum, measurement: dynamic_angle_of_repose, measured: 40}"))),
               {"calibration.targets[0].unit must be given (deg)"});
  ExpectErrors(ValidateJobSpec(Parse(
                   Calibration(kFriction,
                               "{test: heap, measurement: dynamic_angle_of_repose, measured: 40, "
                               "unit: deg}"))),
               {"calibration.targets[0].test must name one of calibration.tests"});
  v1::JobSpec zero = Parse(Calibration(kFriction, kAngle));
  zero.mutable_calibration()->set_tolerance(0);
  ExpectErrors(ValidateJobSpec(zero), {"calibration.tolerance must be in (0, 1]"});
}

}  // namespace
}  // namespace blendsim::spec

namespace blendsim::spec {
namespace {

// A heap test of 2 mm glass on steel, every geometry field at its default; `method` is a line
// of the heap_test block ("" = the default method).
v1::JobSpec GlassHeapTest(const std::string& method) {
  return Parse(absl::StrCat(kMaterials, "\nheap_test:\n", method, R"(
  powder:
    components:
      - {material: glass, mass_fraction_pct: 100, size: {d10_m: 2e-3, d50_m: 2e-3, d90_m: 2e-3}}
  wall_material: steel
)"));
}

TEST(ValidateJobSpec, HeapTestDefaultsAreTheStudysAndBadFieldsAreNamed) {
  v1::JobSpec spec = GlassHeapTest("");
  ASSERT_TRUE(ValidateJobSpec(spec).ok()) << ValidateJobSpec(spec);
  const v1::HeapTestSpec h = ResolvedHeapTest(spec);
  EXPECT_EQ(h.orifice_diameter_m(), 0.06);
  EXPECT_EQ(h.plate_diameter_m(), 0.2);
  EXPECT_EQ(h.sectors(), 8);
  EXPECT_EQ(MeasurementsOf(spec)[0].name, "static_angle_of_repose");
  spec.mutable_heap_test()->set_orifice_diameter_m(0.05);
  spec.mutable_heap_test()->set_funnel_top_diameter_m(0.04);
  spec.mutable_heap_test()->set_sectors(100);
  spec.mutable_heap_test()->set_wall_material("wood");
  ExpectErrors(ValidateJobSpec(spec),
               {"heap_test.funnel_top_diameter_m must be > orifice",
                "heap_test.sectors must be in [0, 72]", "heap_test.wall_material"});
}

TEST(ValidateJobSpec, LiftedCylinderDefaultsFollowTheBoreAndBadFieldsAreNamed) {
  v1::JobSpec spec = GlassHeapTest("  method: HEAP_METHOD_LIFTED_CYLINDER\n");
  ASSERT_TRUE(ValidateJobSpec(spec).ok()) << ValidateJobSpec(spec);
  const v1::HeapTestSpec h = ResolvedHeapTest(spec);
  EXPECT_DOUBLE_EQ(h.cylinder_diameter_m(), 0.08);  // 0.4 x the 200 mm plate
  EXPECT_EQ(h.lift_speed_m_s(), 0.05);
  // Filled 1.5 bores high; 1 s to settle, the lift over 1.25 fill heights, 3 s to rest.
  EXPECT_NEAR(h.bulk_volume_m3(), M_PI * 0.04 * 0.04 * 0.12, 1e-15);
  EXPECT_NEAR(HeapCylinderFillHeightM(h), 0.12, 1e-12);
  EXPECT_NEAR(h.duration_max_s(), 1 + 1.25 * 0.12 / 0.05 + 3, 1e-12);
  // The funnel's defaults are unchanged by the method.
  const v1::HeapTestSpec funnel = ResolvedHeapTest(GlassHeapTest(""));
  EXPECT_EQ(funnel.method(), v1::HeapTestSpec::HEAP_METHOD_FUNNEL);
  EXPECT_EQ(funnel.duration_max_s(), 5.0);
  EXPECT_EQ(funnel.cylinder_diameter_m(), 0.0);
  spec.mutable_heap_test()->set_cylinder_diameter_m(0.3);
  spec.mutable_heap_test()->set_lift_speed_m_s(2);
  ExpectErrors(ValidateJobSpec(spec), {"heap_test.cylinder_diameter_m must be < plate_diameter_m",
                                       "heap_test.lift_speed_m_s must be"});
}

}  // namespace
}  // namespace blendsim::spec
