#include "rebuild.h"

#include "buffers.h"

namespace blendsim::dem::internal {

std::size_t KeptParticles(std::span<const double> x, std::span<const double> y,
                          std::span<const double> z, const std::vector<uint8_t>* remove,
                          const std::optional<Vec3>& domain_min,
                          const std::optional<Vec3>& domain_max, std::vector<uint32_t>& keep) {
  const std::size_t old_n = x.size();
  ResizeForOverwrite(keep, old_n);
  std::size_t kept = 0, lost = 0;
  for (std::size_t i = 0; i < old_n; ++i) {
    if (remove && (*remove)[i]) continue;
    if (domain_min) {
      const Vec3 &lo = *domain_min, &hi = *domain_max;
      if (!(x[i] >= lo.x && x[i] <= hi.x && y[i] >= lo.y && y[i] <= hi.y && z[i] >= lo.z &&
            z[i] <= hi.z)) {
        ++lost;
        continue;
      }
    }
    keep[kept++] = static_cast<uint32_t>(i);
  }
  keep.resize(kept);
  return lost;
}

void TransferContactHistory(std::span<const uint32_t> order, const OldContactLists& old_lists,
                            const ContactLists& lists, int threads) {
  const std::size_t n = order.size();
  const std::size_t old_list_n =
      old_lists.nbr_offsets.empty() ? 0 : old_lists.nbr_offsets.size() - 1;
  const bool had_history = old_list_n > 0;
  const uint32_t* const old_nbr_offsets = old_lists.nbr_offsets.data();
  const uint32_t* const old_nbr = old_lists.nbr.data();
  const ContactState* const old_nbr_state = old_lists.nbr_state.data();
  const std::size_t old_wall_offsets_size = old_lists.wall_offsets.size();
  const uint32_t* const old_wall_offsets = old_lists.wall_offsets.data();
  const WallCandidate* const old_wall_cand = old_lists.wall_cand.data();
  const ContactState* const old_wall_state = old_lists.wall_state.data();
  const uint32_t* const nbr_offsets = lists.nbr_offsets.data();
  const uint32_t* const nbr = lists.nbr.data();
  ContactState* const nbr_state = lists.nbr_state.data();
  const uint32_t* const wall_offsets = lists.wall_offsets.data();
  const WallCandidate* const wall_cand = lists.wall_cand.data();
  ContactState* const wall_state = lists.wall_state.data();
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    if (!had_history) continue;
    const uint32_t oi = order[i];
    for (uint32_t k = nbr_offsets[i]; k < nbr_offsets[i + 1]; ++k) {
      const uint32_t oj = order[nbr[k]];
      bool found = false;
      if (oi < old_list_n) {
        for (uint32_t q = old_nbr_offsets[oi]; q < old_nbr_offsets[oi + 1]; ++q) {
          if (old_nbr[q] == oj) {
            if (old_nbr_state[q].active()) nbr_state[k] = old_nbr_state[q];
            found = true;
            break;
          }
        }
      }
      if (!found && oj < old_list_n) {
        for (uint32_t q = old_nbr_offsets[oj]; q < old_nbr_offsets[oj + 1]; ++q) {
          if (old_nbr[q] == oi) {
            if (old_nbr_state[q].active()) {
              nbr_state[k] = old_nbr_state[q];
              nbr_state[k].tangential_spring = -nbr_state[k].tangential_spring;
            }
            break;
          }
        }
      }
    }
    if (oi < old_list_n && oi + 1 < old_wall_offsets_size) {
      for (uint32_t k = wall_offsets[i]; k < wall_offsets[i + 1]; ++k) {
        for (uint32_t q = old_wall_offsets[oi]; q < old_wall_offsets[oi + 1]; ++q) {
          if (old_wall_cand[q].wall == wall_cand[k].wall &&
              old_wall_cand[q].feature == wall_cand[k].feature) {
            if (old_wall_state[q].active()) wall_state[k] = old_wall_state[q];
            break;
          }
        }
      }
    }
  }
}

}  // namespace blendsim::dem::internal
