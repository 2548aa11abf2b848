// ChunkQueue: every chunk of a pass goes to exactly one thread; a thread runs its own share
// front to back, then takes the other shares' last chunks.
#include "chunk_queue.h"

#include <atomic>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace blendsim::dem::internal {
namespace {

TEST(ChunkQueue, OneThreadRunsItsShareThenTakesTheOthersFromTheBack) {
  ChunkQueue q;
  q.Reset(3, 10);  // shares [0, 3), [3, 6), [6, 10)
  std::vector<int> got;
  for (int c; (c = q.Next(0)) >= 0;) got.push_back(c);
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 5, 4, 3, 9, 8, 7, 6}));
  EXPECT_EQ(q.moved(), 7);
  EXPECT_EQ(q.Next(1), -1);
  q.Reset(3, 10);  // a new pass hands every chunk out again
  EXPECT_EQ(q.Next(2), 6);
  EXPECT_EQ(q.Next(1), 3);
  EXPECT_EQ(q.moved(), 7);
}

TEST(ChunkQueue, NextOwnNeverTakesFromAnotherShare) {
  ChunkQueue q;
  q.Reset(2, 5);  // shares [0, 2), [2, 5)
  EXPECT_EQ(q.NextOwn(0), 0);
  EXPECT_EQ(q.NextOwn(0), 1);
  EXPECT_EQ(q.NextOwn(0), -1);
  EXPECT_EQ(q.Next(1), 2);
  EXPECT_EQ(q.moved(), 0);
}

TEST(ChunkQueue, MoreThreadsThanChunksLeavesSomeSharesEmpty) {
  ChunkQueue q;
  q.Reset(4, 2);            // shares [0, 0), [0, 1), [1, 1), [1, 2)
  EXPECT_EQ(q.Next(0), 0);  // taken from thread 1's share
  EXPECT_EQ(q.Next(3), 1);
  EXPECT_EQ(q.Next(1), -1);
  EXPECT_EQ(q.moved(), 1);
}

TEST(ChunkQueue, ConcurrentThreadsTakeEveryChunkExactlyOnce) {
  constexpr int kThreads = 4, kChunks = 5000, kPasses = 20;
  ChunkQueue q;
  std::vector<std::atomic<int>> taken(kChunks);
  for (int pass = 0; pass < kPasses; ++pass) {
    q.Reset(kThreads, kChunks);
    std::vector<std::thread> pool;
    for (int t = 0; t < kThreads; ++t) {
      pool.emplace_back([&, t] {
        for (int c; (c = q.Next(t)) >= 0;) taken[c].fetch_add(1);
      });
    }
    for (auto& th : pool) th.join();
  }
  for (int c = 0; c < kChunks; ++c) ASSERT_EQ(taken[c].load(), kPasses) << "chunk " << c;
}

}  // namespace
}  // namespace blendsim::dem::internal
