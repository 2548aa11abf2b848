// The force pass: contact forces and torques of every particle at the current positions and
// velocities, chunk by chunk (chunk_plan.h), in these steps (force_pass.cc):
//   ClearChunkRows             zero the chunk's force rows and the ghost rows it writes;
//   per batch of kPairBatch particles of the chunk:
//     SelectTouchingCandidates   pass 1: the pair candidates within reach (branch-free test);
//     EvaluatePairsInKernel      pass 2 for a law with a batch kernel: gather the packed rows
//                                into the kernel's inputs, run it, store the new history;
//     EvaluatePairsOneByOne      pass 2 for the other laws: the law per pair;
//     ScatterPairForces          pass 3: each pair's force on i, and on j's row, in list order;
//     AddWallContacts            the particle's wall and mesh-feature contacts;
//   then, once the chunks it depends on are done, the chunk's ghost rows are reduced into its
//   particles' rows and the chunk is kicked (CpuBackend::FinishReadyChunks).
// Every sum runs in an order fixed by the chunks and the lists, never by the threads.
#ifndef BLENDSIM_DEM_SRC_FORCE_PASS_H_
#define BLENDSIM_DEM_SRC_FORCE_PASS_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "contact/contact.h"

namespace blendsim::dem::internal {

// Particles per batch of the pair loop.
inline constexpr uint32_t kPairBatch = 64;

// One thread's scratch of the pair loop (one per thread, on cache lines of its own).
struct alignas(64) PairBatch {
  std::vector<uint32_t> k;      // touching candidates of the batch, in list order
  std::vector<uint32_t> clear;  // the others (their history is dropped)
  std::vector<uint32_t> row;    // row[p]: end in `k` of the batch's p-th particle
  ContactBatch soa;             // law inputs (batched laws) and outputs of the touching ones
  void Reserve(std::size_t candidates, std::size_t rows) {
    if (k.size() < candidates) {
      k.resize(candidates);
      clear.resize(candidates);
    }
    if (row.size() < rows) row.resize(rows);
    soa.Reserve(candidates);
  }
  std::size_t memory_bytes() const {
    return (k.capacity() + clear.capacity() + row.capacity()) * sizeof(uint32_t) +
           soa.data.capacity() * sizeof(double);
  }
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_FORCE_PASS_H_
