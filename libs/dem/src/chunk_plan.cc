#include "chunk_plan.h"

#include <algorithm>
#include <cmath>

#include "buffers.h"

namespace blendsim::dem::internal {

std::size_t ChunkPlan::memory_bytes() const {
  std::size_t b = (part.capacity() + ghost_base.capacity() + nbr_row.capacity() +
                   reduce_begin.capacity() + reduce_from.capacity() + reduce_to.capacity() +
                   dep_begin.capacity() + dep_chunk.capacity()) *
                  sizeof(uint32_t);
  for (const auto& v : ghost_ids) b += v.capacity() * sizeof(uint32_t);
  return b;
}

void DrawChunkRanges(std::span<const double> cost, int chunks, int threads,
                     std::span<const uint32_t> home_begin, bool shape_homes,
                     double end_chunk_weight, std::vector<uint32_t>& part) {
  const std::size_t n = cost.size() - 1;
  const int nc = chunks;
  part.assign(nc + 1, 0);
  part[nc] = static_cast<uint32_t>(n);
  const int per_home = nc / threads;
  const bool slabs = home_begin.size() == std::size_t(threads) + 1 && home_begin.back() == n &&
                     nc == per_home * threads;
  const bool shaped = shape_homes && per_home > 2 && nc == per_home * threads;
  std::vector<double> home_share(per_home + 1, 0.0);  // cumulative, of one home
  for (int j = 0; j < per_home; ++j) {
    const double half = 0.5 * (per_home - 1);
    home_share[j + 1] =
        home_share[j] + (shaped ? std::pow(end_chunk_weight, std::abs(j - half) / half) : 1.0);
  }
  auto share_before = [&](int c) {  // of the whole cost, before chunk c
    if (!shaped) return static_cast<double>(c) / nc;
    return (c / per_home + home_share[c % per_home] / home_share[per_home]) / threads;
  };
  std::size_t i = 0;
  for (int c = 1; c < nc; ++c) {
    double target = cost[n] * share_before(c);
    if (slabs) {  // the home's own cost; its first chunk starts at the home's first particle
      const int h = c / per_home, j = c % per_home;
      const double lo = cost[home_begin[h]], hi = cost[home_begin[h + 1]];
      target = lo + (hi - lo) * (shaped ? home_share[j] / home_share[per_home]
                                        : static_cast<double>(j) / per_home);
    }
    while (i < n && cost[i] < target) ++i;
    part[c] = static_cast<uint32_t>(i);
  }
}

void BuildChunkPlan(std::span<const uint32_t> nbr_offsets, std::span<const uint32_t> nbr,
                    int threads, ChunkPlan& plan) {
  const std::size_t n = nbr_offsets.size() - 1;
  const std::vector<uint32_t>& part = plan.part;
  const int nc = plan.chunks();
  // Ghosts: the particles of later chunks that chunk c's pairs touch, compacted (sorted by
  // index) so that the reduction reads only them.
  plan.ghost_ids.resize(nc);
  if (nc > 1) {
    ResizeForOverwrite(plan.nbr_row, nbr.size());
  } else {
    plan.nbr_row.clear();
  }
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int c = 0; c < nc; ++c) {
    std::vector<uint32_t>& ids = plan.ghost_ids[c];
    ids.clear();
    if (nc == 1) continue;
    const uint32_t end = part[c + 1];
    const uint32_t kb = nbr_offsets[part[c]], ke = nbr_offsets[end];
    for (uint32_t k = kb; k < ke; ++k) {
      if (nbr[k] >= end) ids.push_back(nbr[k]);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  }
  std::vector<uint32_t>& ghost_base = plan.ghost_base;
  ghost_base.assign(nc + 1, 0);
  for (int c = 0; c < nc; ++c) ghost_base[c + 1] = ghost_base[c] + plan.ghost_ids[c].size();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int c = 0; c < nc; ++c) {
    if (nc == 1) continue;
    const std::vector<uint32_t>& ids = plan.ghost_ids[c];
    const uint32_t end = part[c + 1];
    const uint32_t base = static_cast<uint32_t>(n) + ghost_base[c];
    for (uint32_t k = nbr_offsets[part[c]]; k < nbr_offsets[end]; ++k) {
      const uint32_t j = nbr[k];
      plan.nbr_row[k] = j < end
                            ? j
                            : base + static_cast<uint32_t>(
                                         std::lower_bound(ids.begin(), ids.end(), j) - ids.begin());
    }
  }
  // Reduction lists: chunk s ascending, then particle ascending, grouped by the owner's chunk
  // (a stable counting sort).
  std::vector<uint32_t>& reduce_begin = plan.reduce_begin;
  reduce_begin.assign(nc + 1, 0);
  for (int s = 0; s < nc; ++s) {
    for (uint32_t j : plan.ghost_ids[s]) {
      ++reduce_begin[std::upper_bound(part.begin(), part.end(), j) - part.begin()];
    }
  }
  for (int c = 0; c < nc; ++c) reduce_begin[c + 1] += reduce_begin[c];
  ResizeForOverwrite(plan.reduce_from, reduce_begin[nc]);
  ResizeForOverwrite(plan.reduce_to, reduce_begin[nc]);
  {
    std::vector<uint32_t> fill(reduce_begin.begin(), reduce_begin.end() - 1);
    for (int s = 0; s < nc; ++s) {
      const std::vector<uint32_t>& ids = plan.ghost_ids[s];
      for (std::size_t slot = 0; slot < ids.size(); ++slot) {
        const uint32_t j = ids[slot];
        const auto c = std::upper_bound(part.begin(), part.end(), j) - part.begin() - 1;
        plan.reduce_from[fill[c]] = static_cast<uint32_t>(n + ghost_base[s] + slot);
        plan.reduce_to[fill[c]++] = j;
      }
    }
  }
  // Dependencies: the distinct writers of each chunk's reduction entries (sorted by writer).
  std::vector<uint32_t>& dep_chunk = plan.dep_chunk;
  plan.dep_begin.assign(nc + 1, 0);
  dep_chunk.clear();
  for (int c = 0; c < nc; ++c) {
    for (uint32_t e = reduce_begin[c]; e < reduce_begin[c + 1]; ++e) {
      const uint32_t row = plan.reduce_from[e] - static_cast<uint32_t>(n);
      const auto w = static_cast<uint32_t>(
          std::upper_bound(ghost_base.begin(), ghost_base.end(), row) - ghost_base.begin() - 1);
      if (dep_chunk.size() == plan.dep_begin[c] || dep_chunk.back() != w) dep_chunk.push_back(w);
    }
    plan.dep_begin[c + 1] = static_cast<uint32_t>(dep_chunk.size());
  }
}

}  // namespace blendsim::dem::internal
