// SimulationStats::memory: the heap of each lifetime group of the engine, against lower bounds
// counted from the sizes the engine must hold (per particle: 18 doubles, a material index and an
// id in the store, a 12-double row and a 6-double force row; per pair candidate: its index and
// 32 bytes of history); and what writing a checkpoint holds, from the allocator's figures.
#include <malloc.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <streambuf>

#include "blendsim/dem/simulation.h"
#include "gtest/gtest.h"
#include "test_util.h"

namespace blendsim::dem {
namespace {

using testing::MakeMaterial;
using testing::MustCreate;
using testing::OneMaterialConfig;
using testing::Plane;
using testing::Sphere;

std::unique_ptr<Simulation> Bed(int side) {
  SimulationConfig c = OneMaterialConfig(MakeMaterial(2.5e7, 0.25, 1500, 0.3, 0.4, 0.2), 1e-5);
  c.options.num_threads = 1;
  c.walls.push_back(Plane({0, 0, 0}, {0, 0, 1}));
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k)
        c.particles.push_back(
            Sphere({(i + 0.5) * 2.1e-3, (j + 0.5) * 2.1e-3, (k + 0.5) * 2.1e-3}, {}, 1e-3));
  return MustCreate(std::move(c));
}

constexpr std::size_t kParticleBytes = 18 * 8 + 4 + 8 + 12 * 8 + 6 * 8;  // 300
constexpr std::size_t kCandidateBytes = 4 + 32;

TEST(MemoryReport, GroupsAddUpToTheTotal) {
  auto sim = Bed(10);
  sim->Step(10);
  const SimulationStats s = sim->stats();
  const SimulationStats::MemoryReport& m = s.memory;
  EXPECT_EQ(m.config + m.particles + m.walls + m.lists + m.schedule + m.scratch + m.counters,
            s.memory_bytes);
  EXPECT_EQ(m.total(), s.memory_bytes);
  EXPECT_GT(m.config, 0u);
  EXPECT_GT(m.walls, 0u);
  EXPECT_GT(m.schedule, 0u);
  EXPECT_GT(m.scratch, 0u);
  EXPECT_GE(m.particles, 1000 * kParticleBytes);
  ASSERT_GT(s.pair_candidates, 0);
  EXPECT_GE(m.lists, static_cast<std::size_t>(s.pair_candidates) * kCandidateBytes);
}

TEST(MemoryReport, ParticleStateGrowsWithTheParticleCount) {
  auto small = Bed(8);   //  512 particles
  auto large = Bed(16);  // 4096
  const SimulationStats::MemoryReport a = small->stats().memory, b = large->stats().memory;
  EXPECT_GE(a.particles, 512 * kParticleBytes);
  EXPECT_GE(b.particles, 4096 * kParticleBytes);
  EXPECT_GT(b.particles, 4 * a.particles);  // 8 times the particles
  EXPECT_GT(b.lists, a.lists);
  EXPECT_EQ(b.config, a.config);  // one material either way
}

// The heap in use, from glibc's allocator (0 under an allocator that gives no figures, as
// AddressSanitizer's).
std::size_t HeapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

// An output buffer that keeps nothing and samples the heap at every write into it.
class HeapSamplingSink : public std::streambuf {
 public:
  std::size_t peak = 0;

 protected:
  std::streamsize xsputn(const char*, std::streamsize n) override {
    Sample();
    return n;
  }
  int_type overflow(int_type c) override {
    Sample();
    return traits_type::not_eof(c);
  }

 private:
  void Sample() { peak = std::max(peak, HeapInUse()); }
};

// A 40^3 lattice with gaps has its lists (about 9 MB) and no contacts, so no history by ids:
// while its checkpoint is written the heap grows by less than a twentieth of the lists. (A
// writer that copied the lists or encoded the section in memory first would hold them again.)
TEST(MemoryReport, WritingACheckpointHoldsNoCopyOfTheLists) {
  if (HeapInUse() == 0) GTEST_SKIP() << "this allocator gives no heap figures";
  auto sim = Bed(40);
  sim->Step(1);
  const std::size_t lists = sim->stats().memory.lists;
  ASSERT_GT(lists, std::size_t(4) << 20);
  HeapSamplingSink sink;
  std::ostream out(&sink);
  const std::size_t before = HeapInUse();
  sink.peak = before;
  ASSERT_TRUE(sim->WriteCheckpoint(out).ok());
  EXPECT_LT(sink.peak - before, lists / 20) << "lists " << lists << " B";
}

}  // namespace
}  // namespace blendsim::dem
