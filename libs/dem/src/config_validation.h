// Field-path checks of a simulation's configuration, each error naming the field and the
// allowed range ("options.time_step_s must be > 0, got -1", "walls[2].cylinder.radius_m ...",
// "particles[7].material must be in [0, 1], got 3"). The materials are MaterialTable::Create's;
// whether every pair that can meet is resolved is Simulation::Impl::CheckPairsResolved's.
#ifndef BLENDSIM_DEM_SRC_CONFIG_VALIDATION_H_
#define BLENDSIM_DEM_SRC_CONFIG_VALIDATION_H_

#include <cmath>
#include <cstdint>
#include <span>
#include <string>

#include "absl/status/status.h"
#include "blendsim/common/field_errors.h"
#include "blendsim/dem/simulation.h"

namespace blendsim::dem::internal {

inline bool Finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// config.options and config.walls, for a table of nmat materials (every error at once).
absl::Status ValidateOptionsAndWalls(const SimulationConfig& config, int nmat);

// A wall motion at `path` ("walls[0].motion").
void ValidateMotion(const WallMotion& m, const std::string& path, FieldErrors& errors);

// Particles at path[index_base + i] (the first 20 errors).
absl::Status ValidateParticles(std::span<const ParticleInit> particles, const std::string& path,
                               int64_t index_base, int nmat);

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONFIG_VALIDATION_H_
