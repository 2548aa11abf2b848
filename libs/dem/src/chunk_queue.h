// Hands out the chunks of a pass (force loop, integration) to the threads of a parallel region.
// Thread t first takes its home chunks [t K / T, (t + 1) K / T) from the front, in order, so
// that on a balanced machine each chunk stays with the core that touched it last step; once
// its home is empty it takes chunks from the back of the other threads' homes. A core that is
// slower (a busy sibling hyperthread, a preempted vCPU) thus hands its last chunks to a fast
// one. Which thread runs a chunk never changes a result: a chunk writes only its own outputs.
#ifndef BLENDSIM_DEM_SRC_CHUNK_QUEUE_H_
#define BLENDSIM_DEM_SRC_CHUNK_QUEUE_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>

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

  std::size_t memory_bytes() const { return std::size_t(capacity_) * sizeof(Home); }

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

// Which chunks' force loops have finished in the current force pass, so that a thread can
// finish a chunk (reduce its ghost rows, kick, drift) as soon as the chunks it depends on are
// done instead of at a barrier. Passes are numbered from 1; a flag holding the current pass's
// number means done. Mark() releases the chunk's outputs (its force and ghost rows, its wall
// loads) to the thread whose Done() sees it (acquire).
class ChunkDone {
 public:
  // Outside any parallel region; every flag reads "not done" afterwards.
  void Resize(int chunks) {
    if (chunks != size_) {
      flags_ = std::make_unique<Flag[]>(chunks);
      size_ = chunks;
    }
  }
  void Mark(int c, uint64_t pass) { flags_[c].pass.store(pass, std::memory_order_release); }
  bool Done(int c, uint64_t pass) const {
    return flags_[c].pass.load(std::memory_order_acquire) == pass;
  }

  std::size_t memory_bytes() const { return std::size_t(size_) * sizeof(Flag); }

 private:
  struct alignas(64) Flag {  // a line each: a reader polling one flag does not slow a writer
    std::atomic<uint64_t> pass{0};
  };
  std::unique_ptr<Flag[]> flags_;
  int size_ = 0;
};

// Spin-wait step: a pause hint, and a yield now and then so that a waiting thread gives its
// core back when there are more threads than cores.
inline void SpinPause(uint32_t& spins) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
  if (++spins % 4096 == 0) std::this_thread::yield();
}

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CHUNK_QUEUE_H_
