// Walls as the engine runs them, and the geometric half of a particle-wall contact: which of
// a particle's wall candidates it touches (closest point, distance, the mesh feature), one
// contact per mesh feature (MergeMeshFeatureHits), and the contact normal. The contact law is
// evaluated by the force loop, as for a pair (simulation.cc).
#ifndef BLENDSIM_DEM_SRC_WALL_CONTACTS_H_
#define BLENDSIM_DEM_SRC_WALL_CONTACTS_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

#include "absl/container/inlined_vector.h"
#include "blendsim/dem/simulation.h"
#include "contact/contact.h"
#include "wall_geometry.h"

namespace blendsim::dem::internal {

enum class WallKind : uint8_t { kPlane, kCylinder, kMesh };

struct WallRuntime {
  WallSpec spec;  // as given (the mesh triangles live in `mesh`)
  WallKind kind = WallKind::kPlane;
  Vec3 point;   // plane point / cylinder axis point (body frame)
  Vec3 normal;  // plane normal / cylinder axis (unit)
  double radius = 0.0;
  bool inside = true;
  bool finite = false;
  double axial_min = 0.0, axial_max = 0.0;
  MeshGeometry mesh;
  Vec3 torque_reference_body;
  MotionState motion;
  WallPose pose;  // at the current time
  // Neighbour bookkeeping: pose at the last rebuild and the region of the wall that matters.
  Mat3 rebuild_rotation;
  Vec3 rebuild_translation;
  Vec3 region_center_body;
  double region_radius = 0.0;
  WallLoad load;
};

// The pose's rotation (body to world) as a Mat3.
inline Mat3 PoseRotation(const WallPose& p) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = p.rotation[i][j];
  return r;
}

struct WallCandidate {
  uint32_t wall = 0;
  uint32_t feature = 0;  // triangle index for meshes, 0 otherwise
};

// A touching (or tensile-range) wall contact found in one step, before feature dedupe.
struct WallHit {
  uint32_t k = 0;  // candidate entry
  Vec3 point;      // closest point, body frame
  double distance = 0.0;
  Feature feature = Feature::kFace;
  uint32_t feature_id = 0;  // triangle / edge / vertex id
  uint32_t triangle = 0;
  bool keep = true;
};

using WallHits = absl::InlinedVector<WallHit, 16>;

// Closest point `cp`, outward normal `n` (towards X) and signed distance of body-frame point X
// on an analytic wall (plane, cylinder).
inline void AnalyticClosest(const WallRuntime& w, const Vec3& X, Vec3& cp, Vec3& n, double& dist) {
  if (w.kind == WallKind::kPlane) {
    dist = Dot(X - w.point, w.normal);
    n = w.normal;
    cp = X - dist * w.normal;
    return;
  }
  const Vec3 d = X - w.point;
  const double s = Dot(d, w.normal);
  const Vec3 rho = d - s * w.normal;
  const double rm = Norm(rho);
  Vec3 rhat;
  if (rm > 0.0) {
    rhat = (1.0 / rm) * rho;
  } else {  // on the axis: any radial direction
    rhat = std::abs(w.normal.x) < 0.9 ? Normalized(Cross(w.normal, Vec3{1, 0, 0}))
                                      : Normalized(Cross(w.normal, Vec3{0, 1, 0}));
  }
  if (w.finite && (s < w.axial_min || s > w.axial_max)) {
    const double sc = std::clamp(s, w.axial_min, w.axial_max);
    cp = w.point + sc * w.normal + w.radius * rhat;
    const Vec3 e = X - cp;
    dist = Norm(e);
    n = dist > 0.0 ? (1.0 / dist) * e : (w.inside ? -rhat : rhat);
    return;
  }
  cp = w.point + s * w.normal + w.radius * rhat;
  if (w.inside) {
    dist = w.radius - rm;
    n = -rhat;
  } else {
    dist = rm - w.radius;
    n = rhat;
  }
}

// The candidates [k, kend) of one wall (wall_cand[q].wall is `wall` for each) that body-frame
// point X touches within `touch` (its radius plus the tensile range), appended to `hits`; the
// history of the others is dropped (wall_state[q] reset).
inline void FindWallHits(const WallRuntime& wall, const Vec3& X, double touch,
                         const WallCandidate* wall_cand, uint32_t k, uint32_t kend,
                         ContactState* wall_state, WallHits& hits) {
  for (uint32_t q = k; q < kend; ++q) {
    WallHit h;
    h.k = q;
    if (wall.kind == WallKind::kMesh) {
      const uint32_t tri = wall_cand[q].feature;
      const MeshTriangle& T = wall.mesh.triangles[tri];
      // The distance to the triangle is at least the distance to its plane.
      const double plane = Dot(X - T.a, T.normal);
      if (plane >= touch || plane <= -touch) {
        if (wall_state[q].flags) wall_state[q] = ContactState{};
        continue;
      }
      const auto cp = ClosestPointOnTriangle(T, X);
      h.point = cp.point;
      h.feature = cp.feature;
      h.triangle = tri;
      h.feature_id = cp.feature == Feature::kFace   ? tri
                     : cp.feature == Feature::kEdge ? T.e[cp.local]
                                                    : T.v[cp.local];
      const Vec3 e = X - cp.point;
      h.distance = std::sqrt(Norm2(e));
    } else {
      Vec3 nrm;
      AnalyticClosest(wall, X, h.point, nrm, h.distance);
    }
    if (h.distance < touch) {
      hits.push_back(h);
    } else if (wall_state[q].flags) {
      wall_state[q] = ContactState{};
    }
  }
}

// Whether mesh hit `big` covers `small`: a face covers its edges and vertices, an edge its
// two vertices, and every feature itself.
bool MeshFeatureCovers(const MeshGeometry& mesh, const WallHit& big, const WallHit& small);

// One contact per feature among one mesh's hits of one particle: an edge (vertex) covered by a
// touched face (face or edge) of an adjacent triangle is dropped (keep = false), duplicates of
// one feature merged, keeping the one with live history, else the first; the history of a
// dropped contact moves to the one that covers it when that has none. wall_state is indexed
// by the hits' candidate entries (WallHit::k).
void MergeMeshFeatureHits(const MeshGeometry& mesh, std::span<WallHit> hits,
                          ContactState* wall_state);

// Unit normal of a kept hit, body frame, from the wall towards X.
inline Vec3 WallContactNormalBody(const WallRuntime& wall, const Vec3& X, const WallHit& h) {
  Vec3 nb_body;
  if (wall.kind == WallKind::kMesh) {
    nb_body = h.distance > 0.0 ? (1.0 / h.distance) * (X - h.point)
                               : wall.mesh.triangles[h.triangle].normal;
  } else {
    Vec3 cp;
    double dist;
    AnalyticClosest(wall, X, cp, nb_body, dist);
  }
  return nb_body;
}

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_WALL_CONTACTS_H_
