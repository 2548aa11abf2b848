// The backends, by name (backend.h). To add one: its file pair and a row here.
#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "backend.h"
#include "cpu_backend.h"

namespace blendsim::dem::internal {
namespace {

struct BackendRow {
  const char* name;
  std::unique_ptr<Backend> (*make)(Simulation::Impl& core);
};

constexpr std::array kBackends = {
    BackendRow{"cpu",
               [](Simulation::Impl& core) -> std::unique_ptr<Backend> {
                 return std::make_unique<CpuBackend>(core);
               }},
};

}  // namespace

std::vector<std::string> BackendNames() {
  std::vector<std::string> names;
  for (const BackendRow& row : kBackends) names.emplace_back(row.name);
  return names;
}

absl::StatusOr<std::unique_ptr<Backend>> CreateBackend(std::string_view name,
                                                       Simulation::Impl& core) {
  for (const BackendRow& row : kBackends) {
    if (name == row.name) return row.make(core);
  }
  return absl::InvalidArgumentError(absl::StrCat("options.backend must be one of ",
                                                 absl::StrJoin(BackendNames(), ", "), "; got \"",
                                                 std::string(name), "\""));
}

}  // namespace blendsim::dem::internal

namespace blendsim::dem {
std::vector<std::string> EngineBackendNames() { return internal::BackendNames(); }
}  // namespace blendsim::dem
