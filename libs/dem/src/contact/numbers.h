// The number types a contact law is written for. A law (and each sub-model of contact.h) is
// written once, as a function template over a number policy N:
//   N::Real      a double, or a vector of doubles holding one contact per lane;
//   N::Mask      what comparing two Reals gives: bool, or a vector of all-0 / all-1 lanes;
//   N::Vec       a 3-vector of Reals: Vec3 for doubles, LaneVec3<N> for lanes;
//   N::Splat(x)  the Real holding the constant x;
//   N::Sqrt(x)   the correctly rounded square root;
//   N::Cbrt(x)   std::cbrt, lane by lane (libm's, so every instantiation gives its bits);
//   N::Abs(x)    |x| (the sign bit cleared);
//   N::Any(m)    whether any lane of m is set (the scalar's bool itself): a loop that runs
//                while Any(m), its updates selected by m, is a loop with a per-lane exit.
// Branches are written as selects (`m ? a : b` on Reals, Select on Vecs; !, && and || on
// Masks): both sides are evaluated, and with GCC's vector extensions the choice is made lane
// by lane. A lane thus does the IEEE operations (+, -, *, /, sqrt) that the double does, in
// the same order, and every instantiation gives the same bits; every target compiles with
// -ffp-contract=off, so none of them becomes a fused multiply-add.
//
// On scalars `m ? a : b` evaluates one side only, so a costly side that the other lanes need
// (JKR's tensile range) costs the scalar path nothing where it is not taken.
//
// ScalarNumbers is the engine's scalar path. The vector policy lives in the batch kernels
// (batch_kernel_body.cc), in an anonymous namespace: its square root is the instruction of the
// variant being compiled, and its instantiations must not leave that compilation
// (batch_kernel.h says why); a template instantiated with a type of internal linkage has
// internal linkage itself.
#ifndef BLENDSIM_DEM_SRC_CONTACT_NUMBERS_H_
#define BLENDSIM_DEM_SRC_CONTACT_NUMBERS_H_

#include <cmath>

#include "blendsim/dem/vec3.h"

namespace blendsim::dem::internal {

struct ScalarNumbers {
  using Real = double;
  using Mask = bool;
  using Vec = Vec3;
  static constexpr double Splat(double x) { return x; }
  static double Sqrt(double x) { return std::sqrt(x); }
  static double Cbrt(double x) { return std::cbrt(x); }
  static double Abs(double x) { return std::abs(x); }
  static constexpr bool Any(bool m) { return m; }
};

// A 3-vector of lanes with Vec3's operations, each doing Vec3's arithmetic in Vec3's order.
template <typename N>
struct LaneVec3 {
  using Real = typename N::Real;
  Real x = {};
  Real y = {};
  Real z = {};
};

template <typename N>
inline LaneVec3<N> operator+(const LaneVec3<N>& a, const LaneVec3<N>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename N>
inline LaneVec3<N> operator-(const LaneVec3<N>& a, const LaneVec3<N>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename N>
inline LaneVec3<N> operator*(const typename N::Real& s, const LaneVec3<N>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <typename N>
inline typename N::Real Dot(const LaneVec3<N>& a, const LaneVec3<N>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename N>
inline LaneVec3<N> Cross(const LaneVec3<N>& a, const LaneVec3<N>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename N>
inline typename N::Real Norm2(const LaneVec3<N>& a) {
  return Dot(a, a);
}

// m ? a : b for 3-vectors (Vec3 with a bool, LaneVec3 with a lane mask).
template <typename Mask, typename V>
requires requires(V v) { v.x; }
inline V Select(const Mask& m, const V& a, const V& b) {
  return V{m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONTACT_NUMBERS_H_
