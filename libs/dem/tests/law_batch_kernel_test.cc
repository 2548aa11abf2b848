// The batch kernels of hertz_mindlin_jkr and linear_spring_dashpot against their scalar laws,
// bit for bit, in every kernel variant this CPU runs. Each law is written once
// (contact/hertz_mindlin_jkr_law.h, contact/linear_spring_dashpot_law.h) and instantiated for
// doubles (Evaluate, the scalar path of walls and of runs with several laws) and for each
// variant's lanes (EvaluateBatch, the pairs of a one-law run); the closed forms of the laws are
// tested in rolling_jkr_test.cc and linear_spring_dashpot_test.cc, the engine's bits in
// golden_state_test.cc. Here: random pairs that cover every select of the laws, through the
// scalar path (the pair geometry, Evaluate, the accumulation terms, as force_pass.cc's
// one-by-one pass) and through the kernel, compared field by field.
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "contact/batch_kernel.h"
#include "contact/hertz_mindlin_jkr.h"
#include "contact/linear_spring_dashpot.h"
#include "contact/particle_pair.h"
#include "gtest/gtest.h"

namespace blendsim::dem::internal {
namespace {

using B = ContactBatch;

constexpr double kDt = 2e-6;

struct PairCase {
  law::ParticlePair<ScalarNumbers> pair;
  ContactState state;  // the history before the step
  ContactCoefficients c;
};

uint64_t Bits(double x) { return std::bit_cast<uint64_t>(x); }

// The scalar path of one pair, as force_pass.cc's one-by-one pass evaluates it.
template <typename Law>
struct ScalarResult {
  bool ok = false;
  law::PairTerms<ScalarNumbers> terms;
  ContactState state;
  double overlap = 0.0;
  bool stuck = false;  // below the Coulomb cap: the spring is the old one plus dt v_t
};
template <typename Law>
ScalarResult<Law> Scalar(const PairCase& k) {
  const law::PairContact<ScalarNumbers> p = law::PairContactGeometry<ScalarNumbers>(k.pair, kDt);
  ScalarResult<Law> r;
  r.state = k.state;
  r.overlap = p.geometry.overlap;
  ContactForces out;
  r.ok = Law::Evaluate(p.geometry, k.c, r.state, out);
  if (!r.ok) return r;
  r.terms = law::PairAccumulationTerms<ScalarNumbers>(p, out);
  const ContactGeometry& g = p.geometry;
  ContactState rotated = k.state;
  RotateIntoTangentPlane(rotated, g.normal);
  const Vec3 vt = g.relative_velocity - Dot(g.relative_velocity, g.normal) * g.normal;
  const Vec3 stuck_spring = rotated.tangential_spring + kDt * vt;
  r.stuck = Norm2(r.state.tangential_spring - stuck_spring) <= 1e-24 * Norm2(stuck_spring);
  return r;
}

// The cases into a batch as force_pass.cc's gather fills it (geometry, history, and per contact
// the law's coefficients unless `uniform`).
template <typename Law>
ContactBatch Fill(const std::vector<PairCase>& cases, bool uniform) {
  ContactBatch b;
  b.Reserve(cases.size());
  b.n = cases.size();
  b.uniform = uniform;
  b.coefficients = cases[0].c;
  b.dt = kDt;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const PairCase& k = cases[c];
    auto put = [&](int f, const Vec3& v) {
      b[f][c] = v.x;
      b[f + 1][c] = v.y;
      b[f + 2][c] = v.z;
    };
    put(B::kDx, k.pair.separation);
    put(B::kDvx, k.pair.velocity_difference);
    put(B::kWix, k.pair.spin_i);
    put(B::kWjx, k.pair.spin_j);
    put(B::kSx, k.state.tangential_spring);
    b[B::kRi][c] = k.pair.radius_i;
    b[B::kRj][c] = k.pair.radius_j;
    b[B::kInvMass][c] = k.pair.inverse_mass_sum;
    b[B::kInvInertiaI][c] = k.pair.inverse_inertia_i;
    b[B::kInvInertiaJ][c] = k.pair.inverse_inertia_j;
    b[B::kContactRadius][c] = static_cast<double>(k.state.contact_radius);
    b[B::kActive][c] = k.state.active() ? 1.0 : 0.0;
    if (!uniform) Law::GatherBatchCoefficients(k.c, b, c);
  }
  return b;
}

void RunKernel(BatchKernelFunction kernel, ContactBatch& b) {
  kernel(BatchView{.data = b.data.data(),
                   .cap = b.cap,
                   .n = b.n,
                   .uniform = b.uniform,
                   .coefficients = b.coefficients,
                   .dt = b.dt});
}

// A random pair of spheres of radius 1 mm +- 90 % at separation rsum - overlap along a random
// direction, moving fast (sliding) or slowly (sticking), spinning or at rest, some with a fixed
// partner, with a fresh, small or long spring.
PairCase RandomPair(std::mt19937_64& rng, int c, double overlap) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&](double s) { return Vec3{s * u(rng), s * u(rng), s * u(rng)}; };
  PairCase k;
  law::ParticlePair<ScalarNumbers>& p = k.pair;
  p.radius_i = 1e-3 * (1.0 + 0.9 * u(rng));
  p.radius_j = 1e-3 * (1.0 + 0.9 * u(rng));
  Vec3 dir = vec(1.0);
  dir = (1.0 / std::sqrt(Norm2(dir))) * dir;
  p.separation = (p.radius_i + p.radius_j - overlap) * dir;
  p.velocity_difference = vec(c % 4 == 1 ? 1e-4 : 0.3);
  p.spin_i = c % 6 == 1 ? Vec3{} : vec(c % 4 == 1 ? 0.01 : 40.0);
  p.spin_j = c % 6 == 1 ? Vec3{} : vec(c % 4 == 1 ? 0.01 : 40.0);
  p.inverse_mass_sum = 1.0 / 4e-6 + 1.0 / 9e-6;
  p.inverse_inertia_i = 1.0 / 1.6e-12;
  p.inverse_inertia_j = c % 9 == 4 ? 0.0 : 1.0 / 3.6e-12;
  k.state.tangential_spring = c % 5 == 0 ? Vec3{} : vec(c % 3 == 0 ? 1e-4 : 1e-7);
  return k;
}

double EffectiveRadius(const PairCase& k) {
  return k.pair.radius_i * k.pair.radius_j / (k.pair.radius_i + k.pair.radius_j);
}

// Which branches the scalar path took over the cases, so that a test sees that it covered them.
struct Coverage {
  int touching = 0, apart = 0, stuck = 0, sliding = 0, tension = 0;
};

// Compares the kernel's outputs with the scalar path's, contact by contact; counts branches.
template <typename Law>
Coverage ExpectKernelGivesScalarBits(const BatchKernel& kernel, BatchKernelFunction run,
                                     const std::vector<PairCase>& cases, bool uniform) {
  ContactBatch b = Fill<Law>(cases, uniform);
  RunKernel(run, b);
  Coverage cov;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const ScalarResult<Law> want = Scalar<Law>(cases[c]);
    EXPECT_EQ(b[B::kOk][c] != 0.0, want.ok) << kernel.name << ": contact " << c;
    if (!want.ok || b[B::kOk][c] == 0.0) {
      ++cov.apart;
      continue;
    }
    ++cov.touching;
    auto expect_bits = [&](int f, const Vec3& v, const char* what) {
      EXPECT_EQ(Bits(b[f][c]), Bits(v.x)) << kernel.name << ": " << what << ".x of " << c;
      EXPECT_EQ(Bits(b[f + 1][c]), Bits(v.y)) << kernel.name << ": " << what << ".y of " << c;
      EXPECT_EQ(Bits(b[f + 2][c]), Bits(v.z)) << kernel.name << ": " << what << ".z of " << c;
    };
    expect_bits(B::kFx, want.terms.force_i, "force on i");
    expect_bits(B::kTix, want.terms.torque_i, "torque on i");
    expect_bits(B::kTjx, want.terms.torque_j, "torque on j");
    expect_bits(B::kNsx, want.state.tangential_spring, "spring");
    if constexpr ((Law::kTraits.history & ContactState::kHistoryContactRadius) != 0) {
      EXPECT_EQ(std::bit_cast<uint32_t>(static_cast<float>(b[B::kNewContactRadius][c])),
                std::bit_cast<uint32_t>(want.state.contact_radius))
          << kernel.name << ": contact radius of " << c;
    }
    ++(want.stuck ? cov.stuck : cov.sliding);
    cov.tension += want.overlap < 0.0 ? 1 : 0;
  }
  return cov;
}

// ExpectKernelGivesScalarBits with every variant this CPU runs; each covers at least `least`.
template <typename Law>
void ExpectEveryVariantGivesScalarBits(BatchKernelFunction BatchKernel::*function,
                                       const std::vector<PairCase>& cases, bool uniform,
                                       const Coverage& least) {
  int compared = 0;
  for (const BatchKernel& kernel : BatchKernels()) {
    if (!kernel.cpu_supports()) continue;
    ++compared;
    const Coverage cov = ExpectKernelGivesScalarBits<Law>(kernel, kernel.*function, cases, uniform);
    EXPECT_GE(cov.touching, least.touching) << kernel.name;
    EXPECT_GE(cov.apart, least.apart) << kernel.name;
    EXPECT_GE(cov.stuck, least.stuck) << kernel.name;  // both sides of the Coulomb cap
    EXPECT_GE(cov.sliding, least.sliding) << kernel.name;
    EXPECT_GE(cov.tension, least.tension) << kernel.name;
  }
  EXPECT_GE(compared, 1);  // sse2, the x86-64 baseline, at least
  ::testing::Test::RecordProperty("variants_compared_with_the_scalar_law", compared);
}

// Test names of the parameters: uniform coefficients (else per contact), and the Coulomb cap
// (coefficients.coulomb_damping: 1 = total normal force, 0 = elastic).
std::string CoefficientsName(const ::testing::TestParamInfo<std::tuple<bool, double>>& p) {
  return std::string(std::get<0>(p.param) ? "Uniform" : "PerContact") +
         (std::get<1>(p.param) == 1.0 ? "TotalCap" : "ElasticCap");
}

// ---- JKR ----

ContactCoefficients JkrBase(double coulomb_damping) {
  ContactCoefficients c;
  c.youngs = 1.2e7;
  c.shear = 4.0e6;
  c.damping = 0.9;
  c.friction = 0.4;
  c.rolling = 0.2;
  c.surface_energy = 0.05;
  c.tangential_damping_ratio = std::sqrt(4.0 * c.shear / c.youngs);
  c.coulomb_damping = coulomb_damping;
  c.model = 1;
  return c;
}

// 61 contacts (not a whole number of vectors): new and active contacts, compressed (up to 2 % of
// the radii sum), touching lightly, in tension within the pull-off range (active: kept; new:
// not formed) and beyond it (dropped); warm starts from last step's radius (the Newton start),
// from a radius left of the root (refused), none; per contact also gamma = 0 (Hertz's radius).
std::vector<PairCase> JkrCases(bool uniform, double coulomb_damping) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<PairCase> cases;
  for (int c = 0; c < 61; ++c) {
    ContactCoefficients k = JkrBase(coulomb_damping);
    if (!uniform) {
      k.youngs *= 1.0 + 0.5 * u(rng);
      k.shear *= 1.0 + 0.5 * u(rng);
      k.damping *= 1.0 + 0.5 * u(rng);
      k.friction = 0.3 + 0.2 * u(rng);
      k.rolling = c % 4 == 2 ? 0.0 : 0.2 + 0.1 * u(rng);
      k.surface_energy = c % 7 == 5 ? 0.0 : 0.05 * (1.0 + 0.5 * u(rng));
      k.tangential_damping_ratio = std::sqrt(4.0 * k.shear / k.youngs);
    }
    // The overlap kind first: it needs R*, so draw the pair at zero overlap, then set its
    // separation.
    PairCase p = RandomPair(rng, c, 0.0);
    const double r = EffectiveRadius(p);
    const double range = law::JkrSeparationRange<ScalarNumbers>(r, k.youngs, k.surface_energy);
    const double rsum = p.pair.radius_i + p.pair.radius_j;
    double overlap = 0.0;
    switch (c % 5) {
      case 0:
        overlap = 0.01 * (1.0 + u(rng)) * rsum;
        break;  // compressed
      case 1:
        overlap = 1e-8 * (1.0 + u(rng));
        break;  // touching lightly
      case 2:
        overlap = -0.5 * (1.0 + 0.9 * u(rng)) * range;
        break;  // tension within range
      case 3:
        overlap = -(1.5 + u(rng)) * range - 1e-9;
        break;  // beyond the range
      case 4:
        overlap = 0.0;
        break;  // just touching
    }
    p.pair.separation =
        ((rsum - overlap) / std::sqrt(Norm2(p.pair.separation))) * p.pair.separation;
    p.c = k;
    const bool active = c % 3 != 2;
    if (active) {
      p.state.flags = ContactState::kInContact;
      // Last step's radius at a slightly different overlap, or a start left of the root (the
      // law refuses it), or none (a contact formed at an insertion).
      const double last = law::JkrContactRadius<ScalarNumbers>(true, overlap + 1e-8 * u(rng), r,
                                                               k.youngs, k.surface_energy, 0.0);
      const int warm = c % 4;
      p.state.contact_radius = warm == 3 ? 0.f : static_cast<float>(warm == 2 ? 0.2 * last : last);
    } else {
      p.state.tangential_spring = Vec3{};
    }
    cases.push_back(p);
  }
  return cases;
}

class JkrBatchKernel : public ::testing::TestWithParam<std::tuple<bool, double>> {};

TEST_P(JkrBatchKernel, EveryVariantGivesTheScalarLawsBitsContactByContact) {
  const auto [uniform, coulomb_damping] = GetParam();
  // Held in tension: cohesive contacts at a negative overlap.
  ExpectEveryVariantGivesScalarBits<HertzMindlinJkr>(
      &BatchKernel::hertz_mindlin_jkr, JkrCases(uniform, coulomb_damping), uniform,
      {.touching = 30, .apart = 10, .stuck = 3, .sliding = 3, .tension = 4});
}

INSTANTIATE_TEST_SUITE_P(Coefficients, JkrBatchKernel,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(1.0, 0.0)),
                         CoefficientsName);

// ---- Linear spring-dashpot ----

// 45 contacts: apart (every seventh), compressed by up to 2 % of the radii sum; per contact,
// stiffnesses over two decades and the stiffness ratio over its range.
std::vector<PairCase> LinearSpringCases(bool uniform, double coulomb_damping) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto coefficients = [&](double kn, double ratio) {
    ContactCoefficients k;
    k.friction = uniform ? 0.4 : 0.3 + 0.2 * u(rng);
    k.rolling = uniform ? 0.2 : 0.2 + 0.1 * u(rng);
    k.coulomb_damping = coulomb_damping;
    k.model = 2;
    k.law[LinearSpringDashpot::kNormalStiffness] = kn;
    k.law[LinearSpringDashpot::kStiffnessRatio] = ratio;
    k.law[LinearSpringDashpot::kTangentialStiffness] = ratio * kn;
    k.law[LinearSpringDashpot::kDampingFactor] = 0.7;
    return k;
  };
  std::vector<PairCase> cases;
  for (int c = 0; c < 45; ++c) {
    const double rsum_guess = 2e-3;
    const double overlap = c % 7 == 3 ? -1e-6 : 0.01 * (1.0 + u(rng)) * rsum_guess;
    PairCase p = RandomPair(rng, c, overlap);
    p.state.flags = c % 2 == 0 ? ContactState::kInContact : 0u;
    p.c = uniform ? coefficients(2000.0, 2.0 / 7.0)
                  : coefficients(2000.0 * std::pow(10.0, u(rng)), 1.0 + 0.9 * u(rng));
    cases.push_back(p);
  }
  return cases;
}

class LinearSpringDashpotBatchKernel : public ::testing::TestWithParam<std::tuple<bool, double>> {};

TEST_P(LinearSpringDashpotBatchKernel, EveryVariantGivesTheScalarLawsBitsContactByContact) {
  const auto [uniform, coulomb_damping] = GetParam();
  ExpectEveryVariantGivesScalarBits<LinearSpringDashpot>(
      &BatchKernel::linear_spring_dashpot, LinearSpringCases(uniform, coulomb_damping), uniform,
      {.touching = 30, .apart = 5, .stuck = 3, .sliding = 3, .tension = 0});
}

INSTANTIATE_TEST_SUITE_P(Coefficients, LinearSpringDashpotBatchKernel,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(1.0, 0.0)),
                         CoefficientsName);

// ---- The variants against each other ----

// Every variant this CPU runs gives the bits of the 2-lane baseline in every output field of
// every contact (the dropped ones too), for both laws.
TEST(LawBatchKernels, EveryVariantThisCpuRunsGivesTheBaselinesBits) {
  const std::span<const BatchKernel> kernels = BatchKernels();
  ASSERT_EQ(std::string(kernels.back().name), "sse2");
  struct Law {
    const char* name;
    std::vector<PairCase> cases;
    BatchKernelFunction BatchKernel::*function;
    ContactBatch (*fill)(const std::vector<PairCase>&, bool);
  };
  const Law laws[] = {
      {"hertz_mindlin_jkr", JkrCases(false, 1.0), &BatchKernel::hertz_mindlin_jkr,
       &Fill<HertzMindlinJkr>},
      {"linear_spring_dashpot", LinearSpringCases(false, 1.0), &BatchKernel::linear_spring_dashpot,
       &Fill<LinearSpringDashpot>},
  };
  for (const Law& law : laws) {
    ContactBatch base = law.fill(law.cases, false);
    RunKernel(kernels.back().*law.function, base);
    for (const BatchKernel& kernel : kernels.first(kernels.size() - 1)) {
      if (!kernel.cpu_supports()) continue;
      ContactBatch got = law.fill(law.cases, false);
      RunKernel(kernel.*law.function, got);
      for (int f = B::kNumIn; f < B::kNumFields; ++f) {
        for (std::size_t c = 0; c < base.n; ++c) {
          EXPECT_EQ(Bits(got[f][c]), Bits(base[f][c]))
              << law.name << ", " << kernel.name << " vs sse2: field " << f << " of contact " << c;
        }
      }
    }
  }
}

}  // namespace
}  // namespace blendsim::dem::internal
