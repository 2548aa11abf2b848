// The tapped-density job kind on a small cylinder (docs/bulk-tests.md "Tapped density"): taps
// compact the poured bed, and more so the rougher the grains.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/results/results_file.h"
#include "blendsim/runner/runner.h"
#include "blendsim/spec/spec_io.h"
#include "bulk_kind_test_util.h"

namespace blendsim::runner {
namespace {

namespace fs = std::filesystem;

// About 880 soft 2.5 mm grains (static friction `mu_s`, particle-particle and particle-wall)
// poured into a 25 mm cylinder and tapped as USP <616> method 2 (3 mm drop, 250 taps a
// minute), at most 12 times.
std::string SmallTappedDensity(double mu_s) {
  return absl::StrCat(bulk_kind_test::SoftPowderAndSteel(mu_s),
                      "name: tapped\ntapped_density_test:", bulk_kind_test::kPowder, R"(
  cylinder_diameter_m: 0.025
  fill_height_m: 0.024
  max_taps: 12
  settle_window_taps: 4
  settle_max_s: 0.4
)");
}

using bulk_kind_test::FindMeasurement;

// Tapping never loosens the bed: tapped >= bulk density, Carr index >= 0 and Hausner ratio
// >= 1, in their closed forms from the two densities. Frictional grains pour into a looser
// bed that the taps compact further: the Carr index rises with static friction.
TEST(TappedDensityKind, TapsCompactTheBedAndTheCarrIndexRisesWithFriction) {
  const double mu_s[2] = {0.05, 0.8};
  double carr[2] = {0, 0}, bulk[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    const fs::path out = bulk_kind_test::FreshDir(absl::StrCat("tapped_", i));
    absl::StatusOr<v1::JobSpec> spec = spec::ParseJobSpec(SmallTappedDensity(mu_s[i]));
    ASSERT_TRUE(spec.ok()) << spec.status();
    RunOptions options;
    options.out_dir = out;
    RunObserver observer;
    absl::StatusOr<RunResult> result = RunJob(*spec, options, observer);
    ASSERT_TRUE(result.ok()) << result.status();
    for (const auto& w : result->report.warnings()) std::printf("warning: %s\n", w.c_str());
    const v1::Measurement* rho_b = FindMeasurement(result->report, "bulk_density");
    const v1::Measurement* rho_t = FindMeasurement(result->report, "tapped_density");
    const v1::Measurement* ci = FindMeasurement(result->report, "carr_index");
    const v1::Measurement* hr = FindMeasurement(result->report, "hausner_ratio");
    ASSERT_TRUE(rho_b && rho_t && ci && hr);
    EXPECT_EQ(rho_b->unit(), "kg/m3");
    EXPECT_EQ(ci->unit(), "%");
    EXPECT_GT(rho_b->mean(), 0.4 * 1500);  // a solid fraction of a random packing
    EXPECT_LT(rho_t->mean(), 0.75 * 1500);
    EXPECT_GE(rho_t->mean(), rho_b->mean());
    EXPECT_NEAR(ci->mean(), 100 * (rho_t->mean() - rho_b->mean()) / rho_t->mean(), 1e-9);
    EXPECT_NEAR(hr->mean(), rho_t->mean() / rho_b->mean(), 1e-12);
    EXPECT_EQ(FindMeasurement(result->report, "_tap_heights"),
              nullptr);  // the internal record is dropped
    std::ifstream csv(out / "tap_heights.csv");
    std::string line;
    int rows = -1;  // the header
    while (std::getline(csv, line)) ++rows;
    EXPECT_GE(rows, 6);  // the poured bed and at least settle_window_taps + 1 taps
    // results.h5: the four measurements and the heights per tap as in the CSV, no blend series.
    const std::string h5 = (out / "results.h5").string();
    auto measurements = results::ReadMeasurements(h5);
    ASSERT_TRUE(measurements.ok()) << measurements.status();
    ASSERT_EQ(measurements->size(), 4u);
    EXPECT_EQ((*measurements)[2].name, "carr_index");
    EXPECT_EQ((*measurements)[2].units, "%");
    EXPECT_EQ((*measurements)[2].mean, ci->mean());
    EXPECT_EQ((*measurements)[3].description, "Hausner ratio tapped / bulk density");
    auto series = results::ReadNamedSeries(h5);
    ASSERT_TRUE(series.ok()) << series.status();
    ASSERT_EQ(series->size(), 1u);
    EXPECT_EQ((*series)[0].name, "tap_heights");
    ASSERT_EQ((*series)[0].columns.size(), 4u);
    EXPECT_EQ((*series)[0].columns[2].name, "bed_height_m");
    EXPECT_EQ((*series)[0].columns[2].units, "m");
    EXPECT_EQ(static_cast<int>((*series)[0].columns[2].values.size()), rows);
    auto blend = results::ReadSeries(h5);
    ASSERT_TRUE(blend.ok()) << blend.status();
    EXPECT_TRUE(blend->empty());
    std::printf(
        "mu_s = %g: bulk %.1f, tapped %.1f kg/m3, Carr %.2f %%, Hausner %.3f, %d taps "
        "(%lld particles)\n",
        mu_s[i], rho_b->mean(), rho_t->mean(), ci->mean(), hr->mean(), rows - 1,
        static_cast<long long>(result->report.particles()));
    carr[i] = ci->mean();
    bulk[i] = rho_b->mean();
    fs::remove_all(out);
  }
  EXPECT_LT(bulk[1], bulk[0]);  // the rough grains pour looser
  EXPECT_GT(carr[1], carr[0] + 1.0);
}

}  // namespace
}  // namespace blendsim::runner
