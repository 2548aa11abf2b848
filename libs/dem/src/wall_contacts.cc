#include "wall_contacts.h"

namespace blendsim::dem::internal {

bool MeshFeatureCovers(const MeshGeometry& mesh, const WallHit& big, const WallHit& small) {
  const MeshTriangle& T = mesh.triangles[big.triangle];
  if (small.feature == Feature::kEdge) {
    if (big.feature == Feature::kFace) {
      return T.e[0] == small.feature_id || T.e[1] == small.feature_id || T.e[2] == small.feature_id;
    }
    return big.feature == Feature::kEdge && big.feature_id == small.feature_id;
  }
  if (small.feature == Feature::kVertex) {
    if (big.feature == Feature::kFace) {
      return T.v[0] == small.feature_id || T.v[1] == small.feature_id || T.v[2] == small.feature_id;
    }
    if (big.feature == Feature::kEdge) {
      const auto& ev = mesh.edge_vertices[big.feature_id];
      return ev[0] == small.feature_id || ev[1] == small.feature_id;
    }
    return big.feature == Feature::kVertex && big.feature_id == small.feature_id;
  }
  return big.feature == Feature::kFace && big.feature_id == small.feature_id;
}

void MergeMeshFeatureHits(const MeshGeometry& mesh, std::span<WallHit> hits,
                          ContactState* wall_state) {
  for (std::size_t p = 0; p < hits.size(); ++p) {
    WallHit& h = hits[p];
    for (std::size_t q = 0; q < hits.size() && h.keep; ++q) {
      if (q == p || !hits[q].keep) continue;
      const WallHit& o = hits[q];
      const bool same = o.feature == h.feature && o.feature_id == h.feature_id;
      if (!MeshFeatureCovers(mesh, o, h)) continue;
      // Of duplicates keep the one with live history, else the first.
      if (same &&
          !(wall_state[h.k].active() == wall_state[o.k].active() ? q < p
                                                                 : wall_state[o.k].active())) {
        continue;
      }
      h.keep = false;
      if (wall_state[h.k].active() && !wall_state[o.k].active()) {
        wall_state[o.k] = wall_state[h.k];
      }
      wall_state[h.k] = ContactState{};
    }
  }
}

}  // namespace blendsim::dem::internal
