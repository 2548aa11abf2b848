// The laws' EvaluateBatch entries and the run-time choice of the kernels' variant
// (batch_kernel.h; the kernels' body is batch_kernel_body.cc).
#include "contact/batch_kernel.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "contact/hertz_mindlin.h"
#include "contact/hertz_mindlin_jkr.h"
#include "contact/linear_spring_dashpot.h"

namespace blendsim::dem::internal {

namespace {

bool Avx2Supported() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
bool Avx512Supported() {
  return Avx2Supported() && __builtin_cpu_supports("avx512f") &&
         __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
}
bool Sse2Supported() { return true; }  // the x86-64 baseline

// The -m flags of each variant are in libs/dem/CMakeLists.txt; cpu_supports checks the same set.
constexpr BatchKernel kKernels[] = {
    {.name = "avx512",
     .lanes = 8,
     .hertz_mindlin = &HertzMindlinBatchAvx512,
     .hertz_mindlin_jkr = &HertzMindlinJkrBatchAvx512,
     .linear_spring_dashpot = &LinearSpringDashpotBatchAvx512,
     .cpu_supports = &Avx512Supported},
    {.name = "avx2",
     .lanes = 4,
     .hertz_mindlin = &HertzMindlinBatchAvx2,
     .hertz_mindlin_jkr = &HertzMindlinJkrBatchAvx2,
     .linear_spring_dashpot = &LinearSpringDashpotBatchAvx2,
     .cpu_supports = &Avx2Supported},
    {.name = "sse2",
     .lanes = 2,
     .hertz_mindlin = &HertzMindlinBatchSse2,
     .hertz_mindlin_jkr = &HertzMindlinJkrBatchSse2,
     .linear_spring_dashpot = &LinearSpringDashpotBatchSse2,
     .cpu_supports = &Sse2Supported},
};

std::atomic<const BatchKernel*> test_kernel{nullptr};

BatchView View(ContactBatch& batch) {
  return BatchView{.data = batch.data.data(),
                   .cap = batch.cap,
                   .n = batch.n,
                   .uniform = batch.uniform,
                   .coefficients = batch.coefficients,
                   .dt = batch.dt};
}

}  // namespace

std::span<const BatchKernel> BatchKernels() { return kKernels; }

absl::StatusOr<const BatchKernel*> ChooseBatchKernel(std::string_view forced) {
  std::vector<std::string> runs;
  for (const BatchKernel& k : kKernels) {
    if (k.cpu_supports()) runs.push_back(k.name);
  }
  for (const BatchKernel& k : kKernels) {
    if (forced.empty() && k.cpu_supports()) return &k;
    if (forced != k.name) continue;
    if (k.cpu_supports()) return &k;
    return absl::FailedPreconditionError(absl::StrCat("BLENDSIM_KERNEL=", std::string(forced),
                                                      ": this CPU lacks its instructions (it runs ",
                                                      absl::StrJoin(runs, ", "), ")"));
  }
  std::vector<std::string> names;
  for (const BatchKernel& k : kKernels) names.push_back(k.name);
  return absl::InvalidArgumentError(absl::StrCat("BLENDSIM_KERNEL=", std::string(forced),
                                                 ": unknown kernel; expected one of ",
                                                 absl::StrJoin(names, ", "), " or unset"));
}

const absl::StatusOr<const BatchKernel*>& ProcessBatchKernel() {
  static const absl::StatusOr<const BatchKernel*> chosen = [] {
    const char* forced = std::getenv("BLENDSIM_KERNEL");
    return ChooseBatchKernel(forced == nullptr ? "" : forced);
  }();
  return chosen;
}

const BatchKernel& ActiveBatchKernel() {
  if (const BatchKernel* k = test_kernel.load(std::memory_order_relaxed)) return *k;
  const absl::StatusOr<const BatchKernel*>& chosen = ProcessBatchKernel();
  if (!chosen.ok()) {
    // Simulation::Create refuses to create an engine first; only a direct caller gets here.
    std::fprintf(stderr, "blendsim: %s\n", std::string(chosen.status().message()).c_str());
    std::abort();
  }
  return **chosen;
}

void SetBatchKernelForTesting(const BatchKernel* kernel) {
  test_kernel.store(kernel, std::memory_order_relaxed);
}

void HertzMindlin::EvaluateBatch(ContactBatch& batch) {
  ActiveBatchKernel().hertz_mindlin(View(batch));
}
void HertzMindlinJkr::EvaluateBatch(ContactBatch& batch) {
  ActiveBatchKernel().hertz_mindlin_jkr(View(batch));
}
void LinearSpringDashpot::EvaluateBatch(ContactBatch& batch) {
  ActiveBatchKernel().linear_spring_dashpot(View(batch));
}

}  // namespace blendsim::dem::internal
