// The geometric half of particle-wall contacts: one contact per mesh feature. A unit square of
// two triangles, T0 = (0,0)(1,0)(1,1) and T1 = (0,0)(1,1)(0,1), sharing the diagonal edge.
#include "wall_contacts.h"

#include <vector>

#include "gtest/gtest.h"

namespace blendsim::dem::internal {
namespace {

WallRuntime SquareWall() {
  TriangleMesh mesh;
  mesh.triangles.push_back({Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}});
  mesh.triangles.push_back({Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}});
  WallRuntime w;
  w.kind = WallKind::kMesh;
  w.mesh = MeshGeometry::Build(mesh);
  return w;
}

// The hits of a point against both triangles (candidates 0 and 1), within `touch`.
WallHits HitsAt(const WallRuntime& w, Vec3 x, double touch, std::vector<ContactState>& state) {
  const WallCandidate cand[2] = {{0, 0}, {0, 1}};
  WallHits hits;
  FindWallHits(w, x, touch, cand, 0, 2, state.data(), hits);
  return hits;
}

ContactState Live(double spring) {
  ContactState s;
  s.tangential_spring = {spring, 0, 0};
  s.flags = ContactState::kInContact;
  return s;
}

// Above the shared edge both triangles find the same edge: one contact, the first one.
TEST(MeshFeatureMerge, SharedEdgeTouchedFromBothTrianglesIsOneContact) {
  const WallRuntime w = SquareWall();
  std::vector<ContactState> state(2);
  WallHits hits = HitsAt(w, {0.5, 0.5, 1e-3}, 2e-3, state);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].feature, Feature::kEdge);
  EXPECT_EQ(hits[1].feature, Feature::kEdge);
  EXPECT_EQ(hits[0].feature_id, hits[1].feature_id);
  EXPECT_DOUBLE_EQ(hits[0].distance, 1e-3);
  MergeMeshFeatureHits(w.mesh, hits, state.data());
  EXPECT_TRUE(hits[0].keep);
  EXPECT_FALSE(hits[1].keep);
  // With live history on the second candidate, the second is kept and its history stays.
  state[1] = Live(7.0);
  hits = HitsAt(w, {0.5, 0.5, 1e-3}, 2e-3, state);
  MergeMeshFeatureHits(w.mesh, hits, state.data());
  EXPECT_FALSE(hits[0].keep);
  EXPECT_TRUE(hits[1].keep);
  EXPECT_EQ(state[1].tangential_spring.x, 7.0);
  EXPECT_FALSE(state[0].active());
}

// Over T0's face next to the diagonal, T1's closest point is on the diagonal: the edge is
// covered by T0's face and dropped, and its history moves to the face's contact.
TEST(MeshFeatureMerge, EdgeCoveredByTheFaceOfTheNeighbourIsDroppedAndItsHistoryMoves) {
  const WallRuntime w = SquareWall();
  std::vector<ContactState> state = {ContactState{}, Live(3.0)};
  WallHits hits = HitsAt(w, {0.502, 0.498, 1e-3}, 5e-3, state);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].feature, Feature::kFace);
  EXPECT_EQ(hits[1].feature, Feature::kEdge);
  MergeMeshFeatureHits(w.mesh, hits, state.data());
  EXPECT_TRUE(hits[0].keep);
  EXPECT_FALSE(hits[1].keep);
  EXPECT_TRUE(state[0].active());
  EXPECT_EQ(state[0].tangential_spring.x, 3.0);
  EXPECT_FALSE(state[1].active());
  // The face's own history wins over the dropped edge's.
  state = {Live(1.0), Live(3.0)};
  hits = HitsAt(w, {0.502, 0.498, 1e-3}, 5e-3, state);
  MergeMeshFeatureHits(w.mesh, hits, state.data());
  EXPECT_EQ(state[0].tangential_spring.x, 1.0);
  EXPECT_FALSE(state[1].active());
}

// Beyond the shared corner (1, 1) both triangles find the vertex: one contact. Far from the
// square's plane nothing touches, and stale history is dropped.
TEST(MeshFeatureMerge, SharedVertexIsOneContactAndApartCandidatesLoseTheirHistory) {
  const WallRuntime w = SquareWall();
  std::vector<ContactState> state(2);
  WallHits hits = HitsAt(w, {1.001, 1.001, 0}, 2e-3, state);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].feature, Feature::kVertex);
  EXPECT_EQ(hits[1].feature, Feature::kVertex);
  MergeMeshFeatureHits(w.mesh, hits, state.data());
  EXPECT_EQ(int(hits[0].keep) + int(hits[1].keep), 1);
  state = {Live(1.0), Live(2.0)};
  EXPECT_TRUE(HitsAt(w, {0.5, 0.5, 5e-3}, 2e-3, state).empty());
  EXPECT_FALSE(state[0].active());
  EXPECT_FALSE(state[1].active());
}

// A face covers its edges and vertices, an edge its two ends; nothing covers a larger feature.
TEST(MeshFeatureMerge, CoverageGoesFromFacesToEdgesToVertices) {
  const WallRuntime w = SquareWall();
  const MeshTriangle& t0 = w.mesh.triangles[0];
  auto hit = [](Feature f, uint32_t id, uint32_t triangle) {
    WallHit h;
    h.feature = f;
    h.feature_id = id;
    h.triangle = triangle;
    return h;
  };
  const WallHit face0 = hit(Feature::kFace, 0, 0);
  const WallHit diagonal = hit(Feature::kEdge, t0.e[2], 0);  // ca: (1,1)-(0,0)
  const WallHit corner = hit(Feature::kVertex, t0.v[2], 0);  // c = (1,1)
  EXPECT_TRUE(MeshFeatureCovers(w.mesh, face0, diagonal));
  EXPECT_TRUE(MeshFeatureCovers(w.mesh, face0, corner));
  EXPECT_TRUE(MeshFeatureCovers(w.mesh, diagonal, corner));
  EXPECT_TRUE(MeshFeatureCovers(w.mesh, diagonal, diagonal));
  EXPECT_FALSE(MeshFeatureCovers(w.mesh, diagonal, face0));
  EXPECT_FALSE(MeshFeatureCovers(w.mesh, corner, diagonal));
  const WallHit b = hit(Feature::kVertex, t0.v[1], 0);  // (1,0): not on the diagonal
  EXPECT_FALSE(MeshFeatureCovers(w.mesh, diagonal, b));
  EXPECT_FALSE(MeshFeatureCovers(w.mesh, hit(Feature::kFace, 1, 1), b));
}

}  // namespace
}  // namespace blendsim::dem::internal
