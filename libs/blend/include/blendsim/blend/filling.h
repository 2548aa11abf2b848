// Initial particle positions inside a vessel: random sequential placement in rising horizontal
// slabs from the vessel bottom, layered by loading pattern. The placement is looser (solid
// fraction ~0.2-0.4) and so taller than the settled bed; the engine settles it under gravity.
// When the charge does not fit that way (fill levels above ~45 %), the particles are placed on
// a jittered face-centred cubic lattice instead (solid fraction ~0.5 for similar sizes, enough
// for fill levels up to ~75 % of a V-blender), in the same order and lanes.
#ifndef BLENDSIM_BLEND_FILLING_H_
#define BLENDSIM_BLEND_FILLING_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "blendsim/blend/mesh.h"

namespace blendsim::blend {

enum class LoadingPattern {
  kApiTop,     // API placed after (above) all other components
  kApiBottom,  // API placed first (at the bottom)
  kApiSide,    // API on the -x side: per slab, the API gets the part of the cross-section with
               // the smallest x, in proportion to its share of solid volume (a V-blender's
               // left arm, a drum's left end)
  kRandom,     // all components in one random order
};

struct FillOptions {
  LoadingPattern pattern = LoadingPattern::kApiTop;
  uint64_t seed = 1;
  // Clearance added to every contact distance (particle-particle and wall), as a fraction of
  // the smaller radius, >= 0: placed particles never touch.
  double gap_fraction = 0.02;
  int attempts_per_slab = 60;  // random tries per particle per slab, >= 1
  // Optional: called with (particles placed, particles to place) every 0.5 % of the random
  // placement (the part that takes time: a minute or two for the study's pilot charges) and
  // once at its end; returning false stops the filling, and FillVessel returns Cancelled.
  std::function<bool(std::size_t placed, std::size_t total)> progress;
};

struct FillResult {
  std::vector<Vec3> positions_m;  // same order as the input particles
  double bed_top_z_m = 0.0;       // highest particle top
  double solid_fraction = 0.0;    // solid volume / vessel volume below bed_top_z_m
  bool lattice = false;           // placed on the lattice (the random placement did not fit)
};

// Places radii_m.size() particles inside `vessel` (a MeshQuery over the vessel mesh, frame as
// in vessel.h: gravity along -z). is_api[i] != 0 marks API particles. Preconditions: equal
// sizes, radii > 0. Returns ResourceExhausted when the particles do not fit (the message gives
// how many were placed and suggests a lower fill level or larger scale factor), Cancelled when
// options.progress asked to stop. Deterministic for a given seed.
absl::StatusOr<FillResult> FillVessel(const MeshQuery& vessel, std::span<const double> radii_m,
                                      std::span<const uint8_t> is_api, const FillOptions& options);

}  // namespace blendsim::blend

#endif  // BLENDSIM_BLEND_FILLING_H_
