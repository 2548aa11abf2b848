// The chunk plan as a value: ranges, ghost rows, reduction lists and dependencies for small
// pair lists worked out by hand.
#include "chunk_plan.h"

#include <vector>

#include "gtest/gtest.h"

namespace blendsim::dem::internal {
namespace {

using V = std::vector<uint32_t>;

// Six particles in three chunks {0, 1} {2, 3} {4, 5}; pairs under the smaller index:
// 0-1 0-2 0-5 | 1-3 | 2-3 2-4 | 4-5.
TEST(ChunkPlan, GhostRowsReductionsAndDependenciesOfThreeChunks) {
  const V offsets = {0, 3, 4, 6, 6, 7, 7};
  const V nbr = {1, 2, 5, 3, 3, 4, 5};
  ChunkPlan plan;
  plan.part = {0, 2, 4, 6};
  BuildChunkPlan(offsets, nbr, /*threads=*/2, plan);
  ASSERT_EQ(plan.chunks(), 3);
  // Chunk 0's pairs reach particles 2, 3 (chunk 1) and 5 (chunk 2); chunk 1's reach 4.
  EXPECT_EQ(plan.ghost_ids[0], (V{2, 3, 5}));
  EXPECT_EQ(plan.ghost_ids[1], (V{4}));
  EXPECT_EQ(plan.ghost_ids[2], V{});
  EXPECT_EQ(plan.ghost_base, (V{0, 3, 4, 4}));
  EXPECT_EQ(plan.ghost_rows(), 4u);
  // Rows 6, 7, 8 are chunk 0's ghosts of 2, 3, 5; row 9 chunk 1's ghost of 4; a neighbour in
  // the pair's own chunk is its own row.
  EXPECT_EQ(plan.nbr_row, (V{1, 6, 8, 7, 3, 9, 5}));
  // Chunk 1 adds chunk 0's rows for 2 and 3; chunk 2 adds chunk 0's row for 5, then chunk 1's
  // for 4 (writing chunk first, then particle).
  EXPECT_EQ(plan.reduce_begin, (V{0, 0, 2, 4}));
  EXPECT_EQ(plan.reduce_from, (V{6, 7, 8, 9}));
  EXPECT_EQ(plan.reduce_to, (V{2, 3, 5, 4}));
  EXPECT_EQ(plan.dep_begin, (V{0, 0, 1, 3}));
  EXPECT_EQ(plan.dep_chunk, (V{0, 0, 1}));
}

// One chunk has no ghosts: the scatter goes to the neighbours' own rows (nbr_row is empty).
TEST(ChunkPlan, OneChunkHasNoGhostsAndNoReductions) {
  const V offsets = {0, 2, 3, 3};
  const V nbr = {1, 2, 2};
  ChunkPlan plan;
  plan.part = {0, 3};
  BuildChunkPlan(offsets, nbr, 1, plan);
  EXPECT_EQ(plan.ghost_rows(), 0u);
  EXPECT_TRUE(plan.nbr_row.empty());
  EXPECT_EQ(plan.reduce_begin, (V{0, 0}));
  EXPECT_TRUE(plan.reduce_from.empty());
  EXPECT_EQ(plan.dep_begin, (V{0, 0}));
}

// The plan does not depend on the threads that build it, and rebuilding into a used plan
// (fewer chunks, a new list) leaves nothing of the old one.
TEST(ChunkPlan, IsTheSameOnOneAndThreeThreadsAndWhenReused) {
  V offsets = {0}, nbr;
  for (uint32_t i = 0; i < 40; ++i) {
    for (uint32_t j = i + 1; j < 40; ++j) {
      if ((i * 7 + j * 3) % 5 == 0) nbr.push_back(j);
    }
    offsets.push_back(static_cast<uint32_t>(nbr.size()));
  }
  ChunkPlan one, three;
  one.part = three.part = {0, 5, 13, 20, 31, 40};
  BuildChunkPlan(offsets, nbr, 1, one);
  BuildChunkPlan(offsets, nbr, 3, three);
  EXPECT_EQ(one.nbr_row, three.nbr_row);
  EXPECT_EQ(one.reduce_from, three.reduce_from);
  EXPECT_EQ(one.reduce_to, three.reduce_to);
  EXPECT_EQ(one.dep_chunk, three.dep_chunk);
  ChunkPlan fresh;
  fresh.part = three.part = {0, 20, 40};
  BuildChunkPlan(offsets, nbr, 1, fresh);
  BuildChunkPlan(offsets, nbr, 3, three);
  EXPECT_EQ(three.ghost_ids, fresh.ghost_ids);
  EXPECT_EQ(three.ghost_base, fresh.ghost_base);
  EXPECT_EQ(three.nbr_row, fresh.nbr_row);
  EXPECT_EQ(three.reduce_begin, fresh.reduce_begin);
  EXPECT_EQ(three.reduce_from, fresh.reduce_from);
  EXPECT_EQ(three.dep_begin, fresh.dep_begin);
  EXPECT_EQ(three.dep_chunk, fresh.dep_chunk);
  // Every reduction entry adds a ghost row of an earlier chunk to a particle of its chunk.
  for (int c = 0; c < fresh.chunks(); ++c) {
    for (uint32_t e = fresh.reduce_begin[c]; e < fresh.reduce_begin[c + 1]; ++e) {
      EXPECT_GE(fresh.reduce_to[e], fresh.part[c]);
      EXPECT_LT(fresh.reduce_to[e], fresh.part[c + 1]);
      EXPECT_GE(fresh.reduce_from[e], 40u);
    }
  }
}

// Equal shares of a uniform cost: 100 particles in 4 chunks of 25.
TEST(ChunkRanges, EqualSharesOfTheCost) {
  std::vector<double> cost(101);
  for (int i = 0; i <= 100; ++i) cost[i] = i;
  V part;
  DrawChunkRanges(cost, 4, /*threads=*/2, {}, /*shape_homes=*/false, 0.1, part);
  EXPECT_EQ(part, (V{0, 25, 50, 75, 100}));
  // Particle 0 costing 100, the others 1 each (cost[i] = 99 + i for i >= 1).
  for (int i = 1; i <= 100; ++i) cost[i] = 99 + i;
  DrawChunkRanges(cost, 4, 2, {}, false, 0.1, part);
  // Targets 49.75, 99.5, 149.25 of 199: the first index i with cost[i] >= target.
  EXPECT_EQ(part, (V{0, 1, 1, 51, 100}));
}

// Shaped homes: 2 homes of 5 chunks, weights w^(|j - 2| / 2) for j = 0..4 with w = 0.25:
// 0.25 0.5 1 0.5 0.25 (sum 2.5), so the chunks begin at 0.05, 0.15, 0.35, 0.45, 0.5, ... of
// the cost. 210 particles of cost 1: the targets 10.5, 31.5, ... fall between particles, and
// a chunk begins at the first particle whose cost before it reaches its target.
TEST(ChunkRanges, ShapedHomesHaveSmallEndChunks) {
  std::vector<double> cost(211);
  for (int i = 0; i <= 210; ++i) cost[i] = i;
  V part;
  DrawChunkRanges(cost, 10, 2, {}, /*shape_homes=*/true, 0.25, part);
  EXPECT_EQ(part, (V{0, 11, 32, 74, 95, 105, 116, 137, 179, 200, 210}));
  // Slabs: the second home begins at particle 65; each home's chunks share its own slab's
  // cost (65 and 145): 6.5 19.5 45.5 58.5 | 65 + 14.5 43.5 101.5 130.5.
  const V home_begin = {0, 65, 210};
  DrawChunkRanges(cost, 10, 2, home_begin, true, 0.25, part);
  EXPECT_EQ(part, (V{0, 7, 20, 46, 59, 65, 80, 109, 167, 196, 210}));
  // Two chunks per home are never shaped: 52.5 105 157.5.
  DrawChunkRanges(cost, 4, 2, {}, true, 0.25, part);
  EXPECT_EQ(part, (V{0, 53, 105, 158, 210}));
}

}  // namespace
}  // namespace blendsim::dem::internal
