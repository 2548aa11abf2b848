// The batch kernels for particle pairs: each batched law's template (contact/<law>_law.h)
// instantiated for GCC/Clang vector extensions (the auto-vectoriser does not widen std::sqrt
// while it may set errno). This file is compiled once per variant of batch_kernel.h, with that
// variant's -m flags and BLENDSIM_BATCH_VARIANT naming it (libs/dem/CMakeLists.txt); the lanes
// follow from the flags. It calls no inline function of another header (batch_kernel.h) except
// templates instantiated with its own number policy, which lives in an anonymous namespace, so
// those instantiations stay in this file. One loop (Kernel) serves every law; a law's adapter
// says which coefficients and history it reads and writes.
#include <immintrin.h>

#include <cmath>
#include <cstring>

#include "contact/batch_kernel.h"
#include "contact/hertz_mindlin_jkr_law.h"
#include "contact/hertz_mindlin_law.h"
#include "contact/linear_spring_dashpot.h"
#include "contact/linear_spring_dashpot_law.h"
#include "contact/numbers.h"

#ifndef BLENDSIM_BATCH_VARIANT
#error "BLENDSIM_BATCH_VARIANT names the variant this compilation defines (libs/dem/CMakeLists.txt)"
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
  // libm's cbrt lane by lane (no vector instruction has it; libmvec's differs in the last bit).
  static V Cbrt(V x) {
    V out;
    for (int l = 0; l < kLanes; ++l) out[l] = std::cbrt(x[l]);
    return out;
  }
  static V Abs(V x) {
    return reinterpret_cast<V>(reinterpret_cast<M>(x) & (M{} + 0x7fffffffffffffffLL));
  }
  static bool Any(M m) {
    long long any = 0;
    for (int l = 0; l < kLanes; ++l) any |= m[l];
    return any != 0;
  }
};
using LaneVec = Lanes::Vec;
using B = ContactBatch;

// The fields of contacts [i, i + kLanes) of a batch.
struct Fields {
  const BatchView& b;
  std::size_t i = 0;
  double* At(int f) const { return b.data + f * b.cap + i; }
  V In(int f) const { return Load(At(f)); }
  LaneVec In3(int f) const { return {In(f), In(f + 1), In(f + 2)}; }
  void Out(int f, const V& v) const { Store(At(f), v); }
  void Out3(int f, const LaneVec& v) const {
    Out(f, v.x);
    Out(f + 1, v.y);
    Out(f + 2, v.z);
  }
};

// ---- The laws' adapters: Uniform (a batch's one pair of materials), PerContact (the batch's
// coefficient fields, GatherBatchCoefficients of the law), Pair (the law with its history) ----

struct HertzMindlinLanes {
  using Coefficients = law::HertzMindlinCoefficients<Lanes>;
  static Coefficients Uniform(const ContactCoefficients& c) {
    return {.youngs = Lanes::Splat(c.youngs),
            .shear = Lanes::Splat(c.shear),
            .damping = Lanes::Splat(c.damping),
            .friction = Lanes::Splat(c.friction),
            .rolling = Lanes::Splat(c.rolling),
            .tangential_damping_ratio = Lanes::Splat(c.tangential_damping_ratio),
            .coulomb_damping = Lanes::Splat(c.coulomb_damping)};
  }
  static void PerContact(const Fields& f, Coefficients& c) {
    c.youngs = f.In(B::kYoungs);
    c.shear = f.In(B::kShear);
    c.damping = f.In(B::kDamping);
    c.friction = f.In(B::kFriction);
    c.rolling = f.In(B::kRolling);
    c.tangential_damping_ratio = f.In(B::kTangentialDamping);
  }
  static law::PairResult<Lanes> Pair(const Fields&, const law::ParticlePair<Lanes>& pair,
                                     const Coefficients& c, const V& dt, const M&,
                                     LaneVec& spring) {
    return law::HertzMindlinPair<Lanes>(pair, c, dt, spring);
  }
};

struct HertzMindlinJkrLanes {
  using Coefficients = law::JkrCoefficients<Lanes>;
  static Coefficients Uniform(const ContactCoefficients& c) {
    return {.hertz = HertzMindlinLanes::Uniform(c),
            .surface_energy = Lanes::Splat(c.surface_energy)};
  }
  static void PerContact(const Fields& f, Coefficients& c) {
    HertzMindlinLanes::PerContact(f, c.hertz);
    c.surface_energy = f.In(B::kSurfaceEnergy);
  }
  // History: the contact radius and the active flag in, the new contact radius out.
  static law::PairResult<Lanes> Pair(const Fields& f, const law::ParticlePair<Lanes>& pair,
                                     const Coefficients& c, const V& dt, const M& lanes,
                                     LaneVec& spring) {
    const V zero = Lanes::Splat(0.0);
    V radius = f.In(B::kContactRadius);
    const M active = f.In(B::kActive) != zero;
    const law::PairResult<Lanes> r =
        law::JkrPair<Lanes>(pair, c, dt, lanes, active, spring, radius);
    f.Out(B::kNewContactRadius, r.touching ? radius : zero);
    return r;
  }
};

struct LinearSpringDashpotLanes {
  using Coefficients = law::LinearSpringDashpotCoefficients<Lanes>;
  using Law = LinearSpringDashpot;
  static Coefficients Uniform(const ContactCoefficients& c) {
    return {.normal_stiffness = Lanes::Splat(c.law[Law::kNormalStiffness]),
            .tangential_stiffness = Lanes::Splat(c.law[Law::kTangentialStiffness]),
            .damping_factor = Lanes::Splat(c.law[Law::kDampingFactor]),
            .friction = Lanes::Splat(c.friction),
            .rolling = Lanes::Splat(c.rolling),
            .coulomb_damping = Lanes::Splat(c.coulomb_damping)};
  }
  static void PerContact(const Fields& f, Coefficients& c) {
    c.normal_stiffness = f.In(B::LawField(Law::kNormalStiffness));
    c.tangential_stiffness = f.In(B::LawField(Law::kTangentialStiffness));
    c.damping_factor = f.In(B::LawField(Law::kDampingFactor));
    c.friction = f.In(B::kFriction);
    c.rolling = f.In(B::kRolling);
  }
  static law::PairResult<Lanes> Pair(const Fields&, const law::ParticlePair<Lanes>& pair,
                                     const Coefficients& c, const V& dt, const M&,
                                     LaneVec& spring) {
    return law::LinearSpringDashpotPair<Lanes>(pair, c, dt, spring);
  }
};

// The law of adapter L on kLanes contacts at a time. Flattened: every call of the law is
// inlined, so the lanes stay in registers (GCC otherwise calls the law per vector, with its
// arguments in memory).
template <typename L, bool kUniform>
[[gnu::flatten]] void Kernel(const BatchView& b) {
  const V dt = Lanes::Splat(b.dt);
  const V zero = Lanes::Splat(0.0), one = Lanes::Splat(1.0);
  M lane_index;
  for (int l = 0; l < kLanes; ++l) lane_index[l] = l;
  typename L::Coefficients c = L::Uniform(b.coefficients);
  for (std::size_t i = 0; i < b.n; i += kLanes) {
    const Fields f{.b = b, .i = i};
    if constexpr (!kUniform) L::PerContact(f, c);
    const law::ParticlePair<Lanes> pair = {.separation = f.In3(B::kDx),
                                           .radius_i = f.In(B::kRi),
                                           .radius_j = f.In(B::kRj),
                                           .velocity_difference = f.In3(B::kDvx),
                                           .spin_i = f.In3(B::kWix),
                                           .spin_j = f.In3(B::kWjx),
                                           .inverse_mass_sum = f.In(B::kInvMass),
                                           .inverse_inertia_i = f.In(B::kInvInertiaI),
                                           .inverse_inertia_j = f.In(B::kInvInertiaJ)};
    LaneVec spring = f.In3(B::kSx);
    const M lanes = lane_index < static_cast<long long>(b.n - i);  // lanes holding a contact
    const law::PairResult<Lanes> r = L::Pair(f, pair, c, dt, lanes, spring);
    const M ok = r.touching;
    f.Out3(B::kFx, r.terms.force_i);
    f.Out3(B::kTix, r.terms.torque_i);
    f.Out3(B::kTjx, r.terms.torque_j);
    f.Out3(B::kNsx, Select(ok, spring, LaneVec{zero, zero, zero}));
    f.Out(B::kOk, ok ? one : zero);
  }
}

template <typename L>
void Run(const BatchView& batch) {
  if (batch.uniform) {
    Kernel<L, true>(batch);
  } else {
    Kernel<L, false>(batch);
  }
}

}  // namespace

// HertzMindlinBatchSse2 and the like (batch_kernel.h).
#define BLENDSIM_PASTE_(a, b) a##b
#define BLENDSIM_PASTE(a, b) BLENDSIM_PASTE_(a, b)
#define BLENDSIM_KERNEL_OF(law) BLENDSIM_PASTE(law##Batch, BLENDSIM_BATCH_VARIANT)

void BLENDSIM_KERNEL_OF(HertzMindlin)(const BatchView& batch) { Run<HertzMindlinLanes>(batch); }
void BLENDSIM_KERNEL_OF(HertzMindlinJkr)(const BatchView& batch) {
  Run<HertzMindlinJkrLanes>(batch);
}
void BLENDSIM_KERNEL_OF(LinearSpringDashpot)(const BatchView& batch) {
  Run<LinearSpringDashpotLanes>(batch);
}

}  // namespace blendsim::dem::internal
