// The rebuild's steps as functions: which particles stay, and contact history that follows
// its pairs and wall candidates through a reordering.
#include "rebuild.h"

#include <vector>

#include "gtest/gtest.h"

namespace blendsim::dem::internal {
namespace {

using V = std::vector<uint32_t>;

ContactState Live(double spring) {
  ContactState s;
  s.tangential_spring = {spring, 0, 0};
  s.flags = ContactState::kInContact;
  return s;
}

TEST(RebuildKeep, DropsRemovedParticlesAndCountsThoseOutsideTheBox) {
  const std::vector<double> x = {0.5, 2.0, 0.5, 0.5}, y = {0.5, 0.5, 0.5, -1.0},
                            z = {0.5, 0.5, 0.5, 0.5};
  const std::vector<uint8_t> remove = {0, 0, 1, 0};
  V keep;
  EXPECT_EQ(KeptParticles(x, y, z, &remove, Vec3{0, 0, 0}, Vec3{1, 1, 1}, keep), 2u);
  EXPECT_EQ(keep, (V{0}));
  EXPECT_EQ(KeptParticles(x, y, z, nullptr, std::nullopt, std::nullopt, keep), 0u);
  EXPECT_EQ(keep, (V{0, 1, 2, 3}));
}

// Old particles 0, 1, 2 with pairs 0-1 (live, spring 1), 0-2 (live, 2), 1-2 (apart, 3), and
// old particle 0 touching wall 0's triangle 5 (live, 4). New order: new i = old order[i] with
// order = {2, 0, 1}: old 0-1 is new 1-2 (same orientation), old 0-2 is new 1-0 and old 1-2 new
// 2-0, both listed under new particle 0 now (the spring turns round).
TEST(RebuildHistory, FollowsPairsAndWallCandidatesThroughTheReordering) {
  const V old_offsets = {0, 2, 3, 3}, old_nbr = {1, 2, 2};
  const std::vector<ContactState> old_state = {Live(1), Live(2), ContactState{}};
  const V old_wall_offsets = {0, 1, 1, 1};
  const std::vector<WallCandidate> old_cand = {{0, 5}};
  const std::vector<ContactState> old_wall_state = {Live(4)};
  const V order = {2, 0, 1};
  const V offsets = {0, 2, 3, 3}, nbr = {1, 2, 2};  // new 0-1, 0-2, 1-2
  std::vector<ContactState> state(3);
  const V wall_offsets = {0, 0, 2, 2};
  const std::vector<WallCandidate> cand = {{0, 5}, {0, 6}};
  std::vector<ContactState> wall_state(2);
  TransferContactHistory(
      order, {old_offsets, old_nbr, old_state, old_wall_offsets, old_cand, old_wall_state},
      {offsets, nbr, state, wall_offsets, cand, wall_state}, 2);
  // New 0-1 = old 2-0 (found under old 0 as 0-2): live, spring -2.
  EXPECT_TRUE(state[0].active());
  EXPECT_EQ(state[0].tangential_spring.x, -2.0);
  // New 0-2 = old 2-1 (under old 1 as 1-2): apart, so no history.
  EXPECT_FALSE(state[1].active());
  // New 1-2 = old 0-1: live, spring 1.
  EXPECT_TRUE(state[2].active());
  EXPECT_EQ(state[2].tangential_spring.x, 1.0);
  // New particle 1 (old 0) keeps its contact with triangle 5; triangle 6 is new.
  EXPECT_TRUE(wall_state[0].active());
  EXPECT_EQ(wall_state[0].tangential_spring.x, 4.0);
  EXPECT_FALSE(wall_state[1].active());
}

// At the first rebuild there are no old lists: nothing is copied.
TEST(RebuildHistory, FirstRebuildStartsWithoutHistory) {
  const V order = {1, 0}, offsets = {0, 1, 1}, nbr = {1}, wall_offsets = {0, 0, 0};
  std::vector<ContactState> state(1), wall_state;
  TransferContactHistory(order, {}, {offsets, nbr, state, wall_offsets, {}, wall_state}, 1);
  EXPECT_FALSE(state[0].active());
}

}  // namespace
}  // namespace blendsim::dem::internal
