// Steps of the neighbour-list rebuild that are functions of their inputs alone: which
// particles stay, and the contact history that follows its pairs and wall candidates through
// the reordering. CpuBackend::Rebuild sorts the kept particles, builds the new lists
// and calls these between.
#ifndef BLENDSIM_DEM_SRC_REBUILD_H_
#define BLENDSIM_DEM_SRC_REBUILD_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "blendsim/dem/vec3.h"
#include "contact/contact.h"
#include "wall_contacts.h"

namespace blendsim::dem::internal {

// The indices i < x.size() that stay, ascending, into `keep`: not marked in `remove` (null:
// none is), and inside the box [domain_min, domain_max] when one is given (both or neither).
// Returns how many were outside the box.
std::size_t KeptParticles(std::span<const double> x, std::span<const double> y,
                          std::span<const double> z, const std::vector<uint8_t>* remove,
                          const std::optional<Vec3>& domain_min,
                          const std::optional<Vec3>& domain_max, std::vector<uint32_t>& keep);

// A pair list (particle i's partners nbr[nbr_offsets[i] .. nbr_offsets[i + 1]), each pair once,
// under its smaller index) and a wall-candidate list, with one history entry per entry.
template <typename State>
struct ContactListsOf {
  std::span<const uint32_t> nbr_offsets, nbr;
  std::span<State> nbr_state;
  std::span<const uint32_t> wall_offsets;
  std::span<const WallCandidate> wall_cand;
  std::span<State> wall_state;
};
using ContactLists = ContactListsOf<ContactState>;
using OldContactLists = ContactListsOf<const ContactState>;

// Copies the live history of the old lists into the new ones (whose states start empty):
// new particle i was old particle order[i]. A pair found under its other partner in the old
// list (the order of the two changed) gets its tangential spring negated; a wall candidate
// keeps the history of the old candidate of the same wall and feature. Old lists without
// entries (the first rebuild) leave the new ones empty. Runs on `threads` threads; the result
// does not depend on them.
void TransferContactHistory(std::span<const uint32_t> order, const OldContactLists& old_lists,
                            const ContactLists& lists, int threads);

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_REBUILD_H_
