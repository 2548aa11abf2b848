// Hands out the chunks of a pass (force loop, integration) to the threads of a parallel region.
// Thread t first takes its home chunks [t K / T, (t + 1) K / T) from the front, in order, so
// that on a balanced machine each chunk stays with the core that touched it last step; once
// its home is empty it takes chunks from the back of the other threads' homes. A core that is
// slower (a busy sibling hyperthread, a preempted vCPU) thus hands its last chunks to a fast
// one. Which thread runs a chunk never changes a result: a chunk writes only its own outputs.
#ifndef BLENDSIM_DEM_SRC_CHUNK_QUEUE_H_
#define BLENDSIM_DEM_SRC_CHUNK_QUEUE_H_

#include <atomic>
#include <cstdint>
#include <memory>

namespace blendsim::dem::internal {

class ChunkQueue {
 public:
  // Outside any parallel region (or before a barrier that precedes every Next()).
  void Reset(int threads, int chunks) {
    if (threads > capacity_) {
      moved_before_ = moved();
      homes_ = std::make_unique<Home[]>(threads);
      capacity_ = threads;
    }
    threads_ = threads;
    for (int t = 0; t < threads; ++t) {
      const uint64_t begin = uint64_t(chunks) * t / threads;
      const uint64_t end = uint64_t(chunks) * (t + 1) / threads;
      homes_[t].range.store(end << 32 | begin, std::memory_order_relaxed);
    }
  }

  // The next chunk of thread t's own share, or -1 when it is empty. Thread-safe.
  int NextOwn(int t) { return Take(homes_[t].range, /*front=*/true); }

  // The next chunk for thread t (its own, else another share's last), or -1 when every
  // chunk is taken. Thread-safe.
  int Next(int t) {
    if (const int c = NextOwn(t); c >= 0) return c;
    for (int s = 1; s < threads_; ++s) {
      Home& victim = homes_[(t + s) % threads_];
      if (const int c = Take(victim.range, /*front=*/false); c >= 0) {
        victim.moved.fetch_add(1, std::memory_order_relaxed);
        return c;
      }
    }
    return -1;
  }

  // Chunks run by a thread other than their home's since construction (depends on timing:
  // a diagnostic of how often the balance moved, never an input to a result).
  int64_t moved() const {
    int64_t m = 0;
    for (int t = 0; t < capacity_; ++t) m += homes_[t].moved.load(std::memory_order_relaxed);
    return m + moved_before_;
  }

 private:
  // [low 32 bits, high 32 bits): the chunks of a home not yet taken.
  struct alignas(64) Home {
    std::atomic<uint64_t> range{0};
    std::atomic<int64_t> moved{0};
  };

  static int Take(std::atomic<uint64_t>& range, bool front) {
    // Relaxed: the chunks' data is ordered by the region's barriers, not by the queue.
    uint64_t v = range.load(std::memory_order_relaxed);
    for (;;) {
      const uint64_t begin = v & 0xffffffffu, end = v >> 32;
      if (begin >= end) return -1;
      const uint64_t next = front ? (end << 32 | (begin + 1)) : ((end - 1) << 32 | begin);
      if (range.compare_exchange_weak(v, next, std::memory_order_relaxed)) {
        return static_cast<int>(front ? begin : end - 1);
      }
    }
  }

  std::unique_ptr<Home[]> homes_;
  int threads_ = 0, capacity_ = 0;
  int64_t moved_before_ = 0;
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CHUNK_QUEUE_H_
