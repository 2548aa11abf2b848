// The contact laws' batch kernels in one variant per instruction set, and the run-time choice
// among them: one portable binary runs on every x86-64 node and uses the widest vectors the
// node has. The kernels' body (batch_kernel_body.cc) is compiled once per variant with that
// variant's -m flags (libs/dem/CMakeLists.txt); every variant does the same IEEE operations
// lane by lane (no FMA contraction anywhere), so the variants agree bit for bit with each other
// and with the laws' scalar Evaluate, and a run's results do not depend on the node that ran it
// (docs/dem.md "Parallelism and determinism").
//
// Batched laws: hertz_mindlin, hertz_mindlin_jkr, linear_spring_dashpot. To batch another one:
// write its law as a template over N (as contact/<law>_law.h do), give it EvaluateBatch and
// GatherBatchCoefficients, add its kernel to batch_kernel_body.cc (an adapter: coefficients
// and history to lanes) and a pointer here.
#ifndef BLENDSIM_DEM_SRC_CONTACT_BATCH_KERNEL_H_
#define BLENDSIM_DEM_SRC_CONTACT_BATCH_KERNEL_H_

#include <cstddef>
#include <span>
#include <string_view>

#include "absl/status/statusor.h"
#include "contact/contact.h"

namespace blendsim::dem::internal {

// A ContactBatch's storage as plain data: the variants are compiled for other instruction
// sets than the rest of the engine, so they call no inline function of a shared header (an
// inline function they emitted could be the copy the linker keeps for the whole program).
struct BatchView {
  double* data = nullptr;  // field f of contact c at data[f * cap + c]
  std::size_t cap = 0;     // a multiple of 8: every variant may read and write up to it
  std::size_t n = 0;
  bool uniform = true;
  ContactCoefficients coefficients = {};
  double dt = 0.0;
};

// One variant's kernels (batch_kernel_body.cc compiled three times), a law each.
using BatchKernelFunction = void (*)(const BatchView& batch);
#define BLENDSIM_DECLARE_BATCH_VARIANT(variant)               \
  void HertzMindlinBatch##variant(const BatchView& batch);    \
  void HertzMindlinJkrBatch##variant(const BatchView& batch); \
  void LinearSpringDashpotBatch##variant(const BatchView& batch)
BLENDSIM_DECLARE_BATCH_VARIANT(Sse2);    // 2 lanes, x86-64 baseline
BLENDSIM_DECLARE_BATCH_VARIANT(Avx2);    // 4 lanes, AVX2 + FMA CPUs
BLENDSIM_DECLARE_BATCH_VARIANT(Avx512);  // 8 lanes, AVX-512 F/CD/VL/BW/DQ CPUs
#undef BLENDSIM_DECLARE_BATCH_VARIANT

struct BatchKernel {
  const char* name = "";  // the BLENDSIM_KERNEL value: "avx512", "avx2", "sse2"
  int lanes = 0;
  BatchKernelFunction hertz_mindlin = nullptr;
  BatchKernelFunction hertz_mindlin_jkr = nullptr;
  BatchKernelFunction linear_spring_dashpot = nullptr;
  bool (*cpu_supports)() = nullptr;  // this CPU (and its OS) runs the variant's instructions
};

// Every variant, widest first.
std::span<const BatchKernel> BatchKernels();

// `forced` empty: the widest variant this CPU runs; else the variant of that name, refused when
// the name is unknown or this CPU lacks its instructions (the message names BLENDSIM_KERNEL).
absl::StatusOr<const BatchKernel*> ChooseBatchKernel(std::string_view forced);

// ChooseBatchKernel(getenv("BLENDSIM_KERNEL")), evaluated once per process. Simulation::Create
// refuses to create an engine while it is an error. Thread-safe.
const absl::StatusOr<const BatchKernel*>& ProcessBatchKernel();

// The variant the laws' EvaluateBatch call: ProcessBatchKernel(), or the one a test set.
const BatchKernel& ActiveBatchKernel();

// Tests only: makes EvaluateBatch call `kernel` (nullptr: ProcessBatchKernel() again). Not
// while an engine steps on another thread.
void SetBatchKernelForTesting(const BatchKernel* kernel);

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONTACT_BATCH_KERNEL_H_
