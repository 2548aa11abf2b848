#include "blendsim/blend/filling.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "blendsim/blend/vessel.h"
#include "filling_checks.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace blendsim::blend {
namespace {

// 1200 particles of 3.5-5 mm radius, every tenth the API (smaller).
Particles Mixture() {
  Particles p;
  for (int i = 0; i < 1200; ++i) {
    const bool api = i % 10 == 0;
    p.is_api.push_back(api ? 1 : 0);
    p.radii.push_back(api ? 3.5e-3 : (i % 3 == 0 ? 5e-3 : 4.2e-3));
  }
  return p;
}

TEST(Filling, ApiTopInLabVBlenderIsInsideWithoutOverlapsAndApiAbove) {
  const Vessel v = *MakePreset("lab-v-3l");
  const MeshQuery q(v.mesh);
  const Particles p = Mixture();
  FillOptions options;
  options.pattern = LoadingPattern::kApiTop;
  absl::StatusOr<FillResult> f = FillVessel(q, p.radii, p.is_api, options);
  ASSERT_TRUE(f.ok()) << f.status();
  ExpectInsideAndApart(q, p, *f);
  // Every API particle sits in the upper layers: its centroid well above the excipient's.
  EXPECT_GT(MeanCoordinate(*f, p, true, 2), MeanCoordinate(*f, p, false, 2) + 0.02);
  EXPECT_GT(f->solid_fraction, 0.15);
  EXPECT_LT(f->solid_fraction, 0.6);
  EXPECT_LT(f->bed_top_z_m, BoundingBox(v.mesh).max.z());
  EXPECT_FALSE(f->lattice);
}

TEST(Filling, ApiBottomAndApiSidePutTheApiBelowOrToTheLeft) {
  const Vessel v = *MakePreset("lab-v-3l");
  const MeshQuery q(v.mesh);
  const Particles p = Mixture();
  FillOptions options;
  options.pattern = LoadingPattern::kApiBottom;
  absl::StatusOr<FillResult> bottom = FillVessel(q, p.radii, p.is_api, options);
  ASSERT_TRUE(bottom.ok()) << bottom.status();
  EXPECT_LT(MeanCoordinate(*bottom, p, true, 2), MeanCoordinate(*bottom, p, false, 2) - 0.01);
  options.pattern = LoadingPattern::kApiSide;
  absl::StatusOr<FillResult> side = FillVessel(q, p.radii, p.is_api, options);
  ASSERT_TRUE(side.ok()) << side.status();
  ExpectInsideAndApart(q, p, *side);
  EXPECT_LT(MeanCoordinate(*side, p, true, 0), MeanCoordinate(*side, p, false, 0) - 0.02);
}

TEST(Filling, RandomPatternIsDeterministicForASeedAndMixed) {
  const Vessel v = *MakeDrum({0.2, 0.15, 48});
  const MeshQuery q(v.mesh);
  const Particles p = Mixture();
  FillOptions options;
  options.pattern = LoadingPattern::kRandom;
  options.seed = 11;
  absl::StatusOr<FillResult> a = FillVessel(q, p.radii, p.is_api, options);
  absl::StatusOr<FillResult> b = FillVessel(q, p.radii, p.is_api, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->positions_m, b->positions_m);
  ExpectInsideAndApart(q, p, *a);
  EXPECT_NEAR(MeanCoordinate(*a, p, true, 2), MeanCoordinate(*a, p, false, 2), 0.015);
}

// A 12:1 size range like the study's coarse-grained mixes: the 3.5 % largest particles go into
// the coarse grid of the overlap test, the rest into the fine one, and a query must search
// both (a small particle next to a large one, a large one among small ones).
TEST(Filling, WideSizeRangeUsesBothGridsWithoutOverlaps) {
  const Vessel v = *MakePreset("lab-v-3l");
  const MeshQuery q(v.mesh);
  Particles p;
  for (int i = 0; i < 3000; ++i) {
    p.is_api.push_back(i % 8 == 0 ? 1 : 0);
    p.radii.push_back(i % 40 == 7 ? 6e-3 : (i % 97 == 3 ? 9e-3 : 0.75e-3 + 0.25e-3 * (i % 5)));
  }
  FillOptions options;
  options.pattern = LoadingPattern::kRandom;
  absl::StatusOr<FillResult> f = FillVessel(q, p.radii, p.is_api, options);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_FALSE(f->lattice);
  ExpectInsideAndApart(q, p, *f);
}

TEST(Filling, TooManyParticlesIsResourceExhausted) {
  const Vessel v = *MakeDrum({0.05, 0.05, 24});
  const MeshQuery q(v.mesh);
  const Particles p = Mixture();
  absl::Status s = FillVessel(q, p.radii, p.is_api, FillOptions{}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr("lower the fill level"));
}

TEST(Filling, ReportsProgressAndStopsWhenAsked) {
  const Vessel v = *MakePreset("lab-v-3l");
  const MeshQuery q(v.mesh);
  const Particles p = Mixture();
  FillOptions options;
  std::vector<std::size_t> placed;
  options.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, p.radii.size());
    placed.push_back(done);
    return true;
  };
  absl::StatusOr<FillResult> f = FillVessel(q, p.radii, p.is_api, options);
  ASSERT_TRUE(f.ok()) << f.status();
  // Every 0.5 % (6 particles) and once at the end, rising.
  ASSERT_EQ(placed.size(), 200u);
  EXPECT_EQ(placed.front(), 6u);
  EXPECT_EQ(placed.back(), p.radii.size());
  EXPECT_TRUE(std::is_sorted(placed.begin(), placed.end()));
  // The same placements as without a callback.
  absl::StatusOr<FillResult> plain = FillVessel(q, p.radii, p.is_api, FillOptions{});
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->positions_m, f->positions_m);

  options.progress = [](std::size_t done, std::size_t) { return done < 600; };
  absl::Status stopped = FillVessel(q, p.radii, p.is_api, options).status();
  EXPECT_EQ(stopped.code(), absl::StatusCode::kCancelled);
  EXPECT_THAT(std::string(stopped.message()), ::testing::HasSubstr("after 600 of 1200"));
}

}  // namespace
}  // namespace blendsim::blend
