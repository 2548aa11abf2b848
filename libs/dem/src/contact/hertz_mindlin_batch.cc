// Hertz-Mindlin's batch kernel for particle pairs: the law's template (hertz_mindlin_law.h)
// instantiated for GCC/Clang vector extensions (the auto-vectoriser does not widen std::sqrt
// while it may set errno). This file is compiled once per variant of hertz_mindlin_batch.h,
// with that variant's -m flags and BLENDSIM_BATCH_KERNEL naming the function it defines
// (libs/dem/CMakeLists.txt); the lanes follow from the flags. It calls no inline function of
// another header (hertz_mindlin_batch.h) except templates instantiated with its own number
// policy, which lives in an anonymous namespace, so those instantiations stay in this file.
#include <immintrin.h>

#include <cstring>

#include "contact/hertz_mindlin_batch.h"
#include "contact/hertz_mindlin_law.h"
#include "contact/numbers.h"

#ifndef BLENDSIM_BATCH_KERNEL
#error "BLENDSIM_BATCH_KERNEL names the variant this compilation defines (libs/dem/CMakeLists.txt)"
#endif

namespace blendsim::dem::internal {

namespace {

// One native vector register per V and M: with 512-bit types on an AVX2-only CPU, GCC 12 lowers
// the selects of M lane by lane with branches (133 jumps in the kernel; 43 % of the force loop
// on an AMD EPYC 7002 VM, 23 % there with 4 lanes).
#if defined(__AVX512F__)
constexpr int kLanes = 8;
#elif defined(__AVX__)
constexpr int kLanes = 4;
#else
constexpr int kLanes = 2;
#endif
typedef double V __attribute__((vector_size(8 * kLanes)));
typedef long long M __attribute__((vector_size(8 * kLanes)));

inline V Load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(double* p, const V& v) { std::memcpy(p, &v, sizeof v); }
// The number policy of the law templates (numbers.h) for this variant's lanes.
struct Lanes {
  using Real = V;
  using Mask = M;
  using Vec = LaneVec3<Lanes>;
  static V Splat(double x) { return V{} + x; }
  // Correctly rounded, like std::sqrt.
  static V Sqrt(V x) {
#if defined(__AVX512F__)
    // The masked form with every lane set is the plain square root; GCC 12's -Wuninitialized
    // flags the _mm512_undefined_pd() inside _mm512_sqrt_pd once the law is inlined (GCC bug
    // 105593).
    const __m512d v = reinterpret_cast<__m512d>(x);
    return reinterpret_cast<V>(_mm512_mask_sqrt_pd(v, 0xFF, v));
#elif defined(__AVX__)
    return reinterpret_cast<V>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x)));
#else
    return reinterpret_cast<V>(_mm_sqrt_pd(reinterpret_cast<__m128d>(x)));
#endif
  }
};
using LaneVec = Lanes::Vec;

LaneVec Load3(const double* x, const double* y, const double* z) {
  return {Load(x), Load(y), Load(z)};
}

// law::HertzMindlinPair (hertz_mindlin_law.h) on kLanes contacts at a time. Flattened: every
// call of the law is inlined, so the lanes stay in registers (GCC otherwise calls the law per
// vector, with its arguments in memory).
template <bool kUniform>
[[gnu::flatten]] void Kernel(const BatchView& b) {
  using B = ContactBatch;
  const V dt = Lanes::Splat(b.dt);
  const V zero = Lanes::Splat(0.0), one = Lanes::Splat(1.0);
  const ContactCoefficients& cu = b.coefficients;
  law::HertzMindlinCoefficients<Lanes> c;
  c.coulomb_damping = Lanes::Splat(cu.coulomb_damping);  // a run-wide option: one value
  if constexpr (kUniform) {
    c.youngs = Lanes::Splat(cu.youngs);
    c.shear = Lanes::Splat(cu.shear);
    c.damping = Lanes::Splat(cu.damping);
    c.friction = Lanes::Splat(cu.friction);
    c.rolling = Lanes::Splat(cu.rolling);
    c.tangential_damping_ratio = Lanes::Splat(cu.tangential_damping_ratio);
  }
  for (std::size_t i = 0; i < b.n; i += kLanes) {
    auto at = [&](int f) { return b.data + f * b.cap + i; };
    auto in = [&](int f) { return Load(at(f)); };
    auto in3 = [&](int f) { return Load3(at(f), at(f + 1), at(f + 2)); };
    if constexpr (!kUniform) {
      c.youngs = in(B::kYoungs);
      c.shear = in(B::kShear);
      c.damping = in(B::kDamping);
      c.friction = in(B::kFriction);
      c.rolling = in(B::kRolling);
      c.tangential_damping_ratio = in(B::kTangentialDamping);
    }
    const law::ParticlePair<Lanes> pair = {.separation = in3(B::kDx),
                                           .radius_i = in(B::kRi),
                                           .radius_j = in(B::kRj),
                                           .velocity_difference = in3(B::kDvx),
                                           .spin_i = in3(B::kWix),
                                           .spin_j = in3(B::kWjx),
                                           .inverse_mass_sum = in(B::kInvMass),
                                           .inverse_inertia_i = in(B::kInvInertiaI),
                                           .inverse_inertia_j = in(B::kInvInertiaJ)};
    LaneVec spring = in3(B::kSx);
    const law::HertzMindlinPairResult<Lanes> r = law::HertzMindlinPair<Lanes>(pair, c, dt, spring);
    const M ok = r.touching;
    auto out3 = [&](int f, const LaneVec& v) {
      Store(at(f), v.x);
      Store(at(f + 1), v.y);
      Store(at(f + 2), v.z);
    };
    out3(B::kFx, r.terms.force_i);
    out3(B::kTix, r.terms.torque_i);
    out3(B::kTjx, r.terms.torque_j);
    out3(B::kNsx, Select(ok, spring, LaneVec{zero, zero, zero}));
    Store(at(B::kOk), ok ? one : zero);
  }
}

}  // namespace

void BLENDSIM_BATCH_KERNEL(const BatchView& batch) {
  if (batch.uniform) {
    Kernel<true>(batch);
  } else {
    Kernel<false>(batch);
  }
}

}  // namespace blendsim::dem::internal
