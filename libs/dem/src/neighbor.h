// Neighbour search: a hierarchical grid (one uniform grid per size level, cell sizes doubling)
// builds a Verlet half list with skin; exact for any size ratio (a particle searches its own
// level's 27 cells and the cells of every coarser level that its search box overlaps), and
// as cheap as a single grid for monodisperse beds.
#ifndef BLENDSIM_DEM_SRC_NEIGHBOR_H_
#define BLENDSIM_DEM_SRC_NEIGHBOR_H_

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace blendsim::dem::internal {

struct PositionsView {
  const double* x;
  const double* y;
  const double* z;
  const double* r;
  std::size_t n;
};

class PairListBuilder {
 public:
  // Finds every pair with |x_i - x_j| < r_i + r_j + extra and stores it once, under the
  // smaller index, as CSR: neighbors[offsets[i] .. offsets[i+1]) ascending, all > i.
  // Deterministic and independent of num_threads.
  void Build(const PositionsView& p, double extra, int num_threads, std::vector<uint32_t>& offsets,
             std::vector<uint32_t>& neighbors);

  // Spatial order for cache locality: indices sorted by `zone` (if given), then by the Morton
  // code of a grid with the given cell size (ties by `tiebreak`, else by index). order[new] =
  // old. The order is a strict total one, so the result does not depend on num_threads.
  void SpatialOrder(const PositionsView& p, double cell, const uint32_t* zone,
                    const uint64_t* tiebreak, int num_threads, std::vector<uint32_t>& order);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  std::size_t memory_bytes() const;

 private:
  struct Level {
    double cell = 0.0;
    double max_radius = 0.0;
    int dims[3] = {1, 1, 1};
    std::vector<uint32_t> cell_start;
    std::vector<uint32_t> items;
    std::size_t count = 0;
  };
  std::vector<Level> levels_;
  std::vector<uint8_t> level_of_;
  std::vector<uint32_t> cell_of_;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> thread_pairs_;
  std::vector<std::vector<uint32_t>> level_fill_;
  std::vector<uint32_t> row_fill_;
  struct OrderKey {
    uint32_t zone;
    uint32_t index;
    uint64_t code;
  };
  std::vector<OrderKey> keys_, merged_;  // SpatialOrder
  double lo_[3] = {0, 0, 0};
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_NEIGHBOR_H_
