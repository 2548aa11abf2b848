// Hertz-Mindlin, written once (contact/hertz_mindlin_law.h) and instantiated for doubles (the
// scalar path, HertzMindlin::Evaluate) and for each kernel variant's vector lanes (the batch
// path, HertzMindlin::EvaluateBatch):
//   - the law against closed forms computed here from the equations, never from the code under
//     test: Hertz's normal force 4/3 E* sqrt(R*) delta^1.5, Mindlin's tangential stiffness
//     8 G* sqrt(R* delta), the damping from the restitution as LIGGGHTS computes it (Tsuji:
//     beta = ln e / sqrt(ln^2 e + pi^2), F_d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n), the Coulomb
//     cap under both conventions, the rolling torque's two branches; E* and G* from the
//     materials by their definitions;
//   - the pair geometry against its definition, on numbers worked out by hand;
//   - the batch kernel against the scalar path bit for bit, contact by contact, and a whole
//     engine run through each path; the variants against each other; the choice of variant.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "blendsim/dem/materials.h"
#include "blendsim/dem/simulation.h"
#include "contact/batch_kernel.h"
#include "contact/hertz_mindlin.h"
#include "contact/hertz_mindlin_law.h"
#include "contact/registry.h"
#include "gtest/gtest.h"

namespace blendsim::dem::internal {
namespace {

using B = ContactBatch;

// ---- The law against closed forms ----

// Two materials and their unlike pair, resolved by the material table; the closed forms of
// the pair's constants from their definitions.
struct LawCase {
  ContactCoefficients c;
  double youngs_star = 0.0;  // E* = 1 / ((1 - nu_a^2) / E_a + (1 - nu_b^2) / E_b), E = 2 G (1 + nu)
  double shear_star = 0.0;   // G* = 1 / ((2 - nu_a) / G_a + (2 - nu_b) / G_b)
  double beta = 0.0;         // ln e / sqrt(ln^2 e + pi^2)
};
LawCase MakeLawCase(double restitution, double friction, double rolling,
                    SimulationOptions::CoulombCap cap) {
  const double ga = 4e6, nua = 0.3, gb = 9e6, nub = 0.2;
  auto material = [&](const char* name, double g, double nu) {
    Material m;
    m.name = name;
    m.density_kg_m3 = 1500;
    m.shear_modulus_pa = g;
    m.poisson_ratio = nu;
    InteractionParams p;
    p.restitution = restitution;
    p.static_friction = friction;
    p.rolling_friction = rolling;
    m.self = p;
    return m;
  };
  MaterialTableConfig config;
  config.materials = {material("a", ga, nua), material("b", gb, nub)};
  absl::StatusOr<MaterialTable> table = MaterialTable::Create(std::move(config));
  EXPECT_TRUE(table.ok()) << table.status();
  LawCase out;
  SetUpContactCoefficients(table->interaction(0, 1), out.c);
  out.c.coulomb_damping = cap == SimulationOptions::CoulombCap::kTotalNormalForce ? 1.0 : 0.0;
  const double ea = 2.0 * ga * (1.0 + nua), eb = 2.0 * gb * (1.0 + nub);
  out.youngs_star = 1.0 / ((1.0 - nua * nua) / ea + (1.0 - nub * nub) / eb);
  out.shear_star = 1.0 / ((2.0 - nua) / ga + (2.0 - nub) / gb);
  const double ln_e = std::log(restitution);
  out.beta = ln_e / std::sqrt(ln_e * ln_e + M_PI * M_PI);
  return out;
}

constexpr double kDt = 2e-6;
constexpr double kRadius = 6e-4;  // R*
constexpr double kMass = 3e-6;    // m*
const Vec3 kNormal{1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0};
const Vec3 kTangent = Normalized(Vec3{2.0, -1.0, 0.0});  // a unit vector normal to kNormal

ContactGeometry Touching(double overlap, const Vec3& relative_velocity) {
  ContactGeometry g;
  g.normal = kNormal;
  g.overlap = overlap;
  g.relative_velocity = relative_velocity;
  g.effective_radius = kRadius;
  g.effective_mass = kMass;
  g.rolling_inverse_inertia = 1.0 / 2e-12;
  g.roll_coupling = 0.0;
  g.dt = kDt;
  return g;
}

double Hertz(const LawCase& k, double overlap) {
  return 4.0 / 3.0 * k.youngs_star * std::sqrt(kRadius) * std::pow(overlap, 1.5);
}
// Tsuji's damping force as LIGGGHTS writes it, -2 sqrt(5/6) beta sqrt(S_n m*) v_n, with v_n the
// approach speed (> 0 approaching); here v_n = (v_i - v_j) . n < 0 approaching, so the sign
// flips: repulsive while approaching (beta < 0).
double TsujiDamping(const LawCase& k, double overlap, double vn) {
  const double sn = 2.0 * k.youngs_star * std::sqrt(kRadius * overlap);
  return 2.0 * std::sqrt(5.0 / 6.0) * k.beta * std::sqrt(sn * kMass) * vn;
}
double MindlinStiffness(const LawCase& k, double overlap) {
  return 8.0 * k.shear_star * std::sqrt(kRadius * overlap);
}

void ExpectClose(double got, double want, const char* what) {
  EXPECT_NEAR(got, want, 1e-12 * std::abs(want)) << what;
}
void ExpectClose(const Vec3& got, const Vec3& want, const char* what) {
  const double tol = 1e-12 * Norm(want);
  EXPECT_NEAR(got.x, want.x, tol) << what;
  EXPECT_NEAR(got.y, want.y, tol) << what;
  EXPECT_NEAR(got.z, want.z, tol) << what;
}

constexpr auto kTotal = SimulationOptions::CoulombCap::kTotalNormalForce;
constexpr auto kElastic = SimulationOptions::CoulombCap::kElasticNormalForce;

TEST(HertzMindlinLaw, NormalForceIsHertzPlusTsujiDampingFromTheRestitution) {
  for (const double e : {0.1, 0.5, 0.9}) {
    const LawCase k = MakeLawCase(e, 0.4, 0.0, kTotal);
    for (const double overlap : {1e-8, 1e-6, 3e-5}) {
      for (const double vn : {-0.7, 0.0, 0.4}) {
        ContactState state;
        ContactForces out;
        ASSERT_TRUE(HertzMindlin::Evaluate(Touching(overlap, vn * kNormal), k.c, state, out));
        ExpectClose(out.normal_force, Hertz(k, overlap) + TsujiDamping(k, overlap, vn),
                    "normal force");
        EXPECT_TRUE(state.active());
        // Damping resists the motion: more force approaching, less separating.
        if (vn < 0.0) {
          EXPECT_GT(out.normal_force, Hertz(k, overlap));
        } else if (vn > 0.0) {
          EXPECT_LT(out.normal_force, Hertz(k, overlap));
        }
      }
    }
  }
}

TEST(HertzMindlinLaw, DampedNormalForceIsNotClampedWhenSeparatingFast) {
  const LawCase k = MakeLawCase(0.1, 0.4, 0.0, kTotal);
  const double overlap = 1e-7, vn = 2.0;
  ContactState state;
  ContactForces out;
  ASSERT_TRUE(HertzMindlin::Evaluate(Touching(overlap, vn * kNormal), k.c, state, out));
  ASSERT_LT(Hertz(k, overlap) + TsujiDamping(k, overlap, vn), 0.0);
  ExpectClose(out.normal_force, Hertz(k, overlap) + TsujiDamping(k, overlap, vn), "tension");
}

TEST(HertzMindlinLaw, TangentialForceOfAStoredSpringIsMindlinStiffnessTimesDisplacement) {
  const LawCase k = MakeLawCase(0.5, 0.9, 0.0, kTotal);
  const double overlap = 2e-6;
  const Vec3 spring = 1e-8 * kTangent;  // in the tangent plane, far below the Coulomb cap
  ContactState state;
  state.tangential_spring = spring;
  ContactForces out;
  ASSERT_TRUE(HertzMindlin::Evaluate(Touching(overlap, {}), k.c, state, out));
  ExpectClose(out.tangential_force, -MindlinStiffness(k, overlap) * spring, "F_t = -S_t xi");
  ExpectClose(state.tangential_spring, spring, "spring kept");
}

TEST(HertzMindlinLaw, TangentialDampingUsesTheMindlinStiffness) {
  const LawCase k = MakeLawCase(0.3, 0.9, 0.0, kTotal);
  const double overlap = 2e-6;
  const Vec3 vt = 1e-3 * kTangent;
  ContactState state;  // a fresh contact: the spring is this step's increment
  ContactForces out;
  ASSERT_TRUE(HertzMindlin::Evaluate(Touching(overlap, vt), k.c, state, out));
  const double st = MindlinStiffness(k, overlap);
  const double ct = -2.0 * std::sqrt(5.0 / 6.0) * k.beta * std::sqrt(st * kMass);
  ExpectClose(state.tangential_spring, kDt * vt, "xi = v_t dt");
  ExpectClose(out.tangential_force, -(st * kDt + ct) * vt, "F_t = -S_t xi - c_t v_t");
}

TEST(HertzMindlinLaw, OldSpringIsTurnedIntoTheNewTangentPlaneKeepingItsLength) {
  const LawCase k = MakeLawCase(0.5, 0.9, 0.0, kTotal);
  const double overlap = 2e-6;
  const Vec3 spring = 1e-8 * Normalized(kTangent + 0.5 * kNormal);
  ContactState state;
  state.tangential_spring = spring;
  ContactForces out;
  ASSERT_TRUE(HertzMindlin::Evaluate(Touching(overlap, {}), k.c, state, out));
  const Vec3 turned = 1e-8 * kTangent;
  ExpectClose(state.tangential_spring, turned, "spring");
  ExpectClose(out.tangential_force, -MindlinStiffness(k, overlap) * turned, "force");
}

TEST(HertzMindlinLaw, CoulombCapIsMuTimesTheTotalOrTheElasticNormalForce) {
  const double mu = 0.3, overlap = 2e-6, vn = -0.2;
  const Vec3 spring = 1e-5 * kTangent;  // far beyond the cap
  for (const auto cap : {kTotal, kElastic}) {
    const LawCase k = MakeLawCase(0.5, mu, 0.0, cap);
    ContactState state;
    state.tangential_spring = spring;
    ContactForces out;
    ASSERT_TRUE(HertzMindlin::Evaluate(Touching(overlap, vn * kNormal), k.c, state, out));
    const double load = Hertz(k, overlap) + (cap == kTotal ? TsujiDamping(k, overlap, vn) : 0.0);
    const Vec3 want = -mu * load * kTangent;
    ExpectClose(out.tangential_force, want, cap == kTotal ? "total cap" : "elastic cap");
    ExpectClose(state.tangential_spring, (-1.0 / MindlinStiffness(k, overlap)) * want,
                "xi = -F_t / S_t on sliding");
  }
}

TEST(HertzMindlinLaw, TotalForceCapGivesNoFrictionInTension) {
  const double overlap = 1e-7, vn = 2.0;
  for (const auto cap : {kTotal, kElastic}) {
    const LawCase k = MakeLawCase(0.1, 0.4, 0.0, cap);
    ContactState state;
    state.tangential_spring = 1e-6 * kTangent;
    ContactForces out;
    ASSERT_TRUE(HertzMindlin::Evaluate(Touching(overlap, vn * kNormal), k.c, state, out));
    ASSERT_LT(out.normal_force, 0.0);
    const double want = cap == kTotal ? 0.0 : 0.4 * Hertz(k, overlap);
    EXPECT_NEAR(Norm(out.tangential_force), want, 1e-12 * Hertz(k, overlap));
  }
}

TEST(HertzMindlinLaw, RollingTorqueIsMuRTimesTheElasticLoadAgainstTheRollingVelocity) {
  const double mu_r = 0.2, overlap = 2e-6;
  const LawCase k = MakeLawCase(0.5, 0.4, mu_r, kTotal);
  const Vec3 rolling = 300.0 * Normalized(Cross(kNormal, kTangent));
  ContactGeometry g = Touching(overlap, {});
  g.relative_angular_velocity = rolling + 50.0 * kNormal;  // the spin does not count
  ContactState state;
  ContactForces out;
  ASSERT_TRUE(HertzMindlin::Evaluate(g, k.c, state, out));
  ExpectClose(out.rolling_torque, (-mu_r * Hertz(k, overlap) * kRadius / Norm(rolling)) * rolling,
              "rolling");
}

TEST(HertzMindlinLaw, RollingTorqueBelowTheCapStopsTheRollingWithinAStep) {
  const double mu_r = 0.2, overlap = 2e-6;
  const LawCase k = MakeLawCase(0.5, 0.4, mu_r, kTotal);
  ContactGeometry g = Touching(overlap, {});  // no tangential force, so no coupling term
  const Vec3 rolling = 1e-3 * Normalized(Cross(kNormal, kTangent));
  g.relative_angular_velocity = rolling;
  ContactState state;
  ContactForces out;
  ASSERT_TRUE(HertzMindlin::Evaluate(g, k.c, state, out));
  const Vec3 hold = (-1.0 / (kDt * g.rolling_inverse_inertia)) * rolling;
  ASSERT_LT(Norm(hold), mu_r * Hertz(k, overlap) * kRadius);
  ExpectClose(out.rolling_torque, hold, "holding torque");
}

TEST(HertzMindlinLaw, BodiesApartAreNotEvaluated) {
  const LawCase k = MakeLawCase(0.5, 0.4, 0.2, kTotal);
  for (const double overlap : {0.0, -1e-9}) {
    ContactState state;
    ContactForces out;
    EXPECT_FALSE(HertzMindlin::Evaluate(Touching(overlap, {}), k.c, state, out));
  }
}

// ---- The pair geometry against its definition ----

// Spheres of radius 1 and 3.5 with centres 4 apart along x (every number exact in binary but
// R*).
TEST(HertzMindlinPairGeometry, TwoSpheresAlongXWorkedOutByHand) {
  const law::ParticlePair<ScalarNumbers> pair = {.separation = {4, 0, 0},
                                                 .radius_i = 1.0,
                                                 .radius_j = 3.5,
                                                 .velocity_difference = {0.125, 0.25, 0.5},
                                                 .spin_i = {0, 0, 2},
                                                 .spin_j = {0, 4, 0},
                                                 .inverse_mass_sum = 0.5 + 0.25,
                                                 .inverse_inertia_i = 0.5,
                                                 .inverse_inertia_j = 0.125};
  const law::PairContact<ScalarNumbers> p = law::PairContactGeometry<ScalarNumbers>(pair, kDt);
  const ContactGeometry& g = p.geometry;
  EXPECT_EQ(g.normal, (Vec3{1, 0, 0}));  // from j towards i
  EXPECT_EQ(g.overlap, 0.5);
  EXPECT_EQ(p.branch_i, 0.75);  // r_i - overlap / 2
  EXPECT_EQ(p.branch_j, 3.25);
  // The contact point moves with v_i + w_i x (-a_i n) on i and v_j + w_j x (a_j n) on j;
  // w_i x n = (0, 2, 0), w_j x n = (0, 0, -4): (v_i - v_j) - a_i (0, 2, 0) - a_j (0, 0, -4).
  EXPECT_EQ(g.relative_velocity, (Vec3{0.125, 0.25 - 1.5, 0.5 + 13.0}));
  EXPECT_EQ(g.relative_angular_velocity, (Vec3{0, -4, 2}));
  EXPECT_NEAR(g.effective_radius, 7.0 / 9.0, 1e-15);  // 1 * 3.5 / (1 + 3.5)
  EXPECT_NEAR(g.effective_mass, 4.0 / 3.0, 1e-15);    // 1 / (1/m_i + 1/m_j)
  EXPECT_EQ(g.rolling_inverse_inertia, 0.625);
  EXPECT_EQ(g.roll_coupling, 3.25 * 0.125 - 0.75 * 0.5);  // a_j / I_j - a_i / I_i
  EXPECT_EQ(g.dt, kDt);
}

TEST(HertzMindlinPairGeometry, TwoImmovableBodiesHaveNoEffectiveMass) {
  const law::ParticlePair<ScalarNumbers> pair = {
      .separation = {0, 0, 1.5}, .radius_i = 1.0, .radius_j = 1.0, .inverse_mass_sum = 0.0};
  EXPECT_EQ(law::PairContactGeometry<ScalarNumbers>(pair, kDt).geometry.effective_mass, 0.0);
}

// ---- The batch kernel against the scalar path, bit for bit ----

struct PairInput {
  law::ParticlePair<ScalarNumbers> pair;
  Vec3 spring;
  ContactCoefficients c;
};

// 37 contacts (not a whole number of vectors, so the tail lanes count too) that cover every
// select of the law: apart (overlap <= 0), fresh springs and old ones in another tangent
// plane, sticking and sliding, a normal force in tension, rolling and resting spins (the
// rolling torque's holding branch and its cap), fixed partners, mu_r = 0,
// and (per-contact coefficients) mixed materials.
struct FilledBatch {
  std::vector<PairInput> pairs;
  ContactBatch batch;
};
FilledBatch MakeBatch(bool uniform, double coulomb_damping) {
  constexpr int n = 37;
  FilledBatch out;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&](double s) { return Vec3{s * u(rng), s * u(rng), s * u(rng)}; };
  ContactCoefficients base;
  base.youngs = 1.2e7;
  base.shear = 4.0e6;
  base.damping = 0.9;
  base.friction = 0.4;
  base.rolling = 0.2;
  base.tangential_damping_ratio = std::sqrt(4.0 * base.shear / base.youngs);
  base.coulomb_damping = coulomb_damping;
  std::vector<PairInput>& pairs = out.pairs;
  pairs.resize(n);
  ContactBatch& b = out.batch;
  b.Reserve(n);
  b.n = n;
  b.uniform = uniform;
  b.coefficients = base;
  b.dt = kDt;
  for (int c = 0; c < n; ++c) {
    PairInput& in = pairs[c];
    law::ParticlePair<ScalarNumbers>& p = in.pair;
    p.radius_i = 1e-3 * (1.0 + 0.9 * u(rng));
    p.radius_j = 1e-3 * (1.0 + 0.9 * u(rng));
    Vec3 dir = vec(1.0);
    dir = (1.0 / std::sqrt(Norm2(dir))) * dir;
    // Overlaps of 0-2 % of the radii sum; every seventh pair is just apart.
    const double rsum = p.radius_i + p.radius_j;
    const double gap = c % 7 == 3 ? 1e-6 : -0.01 * (1.0 + u(rng)) * rsum;
    p.separation = (rsum + gap) * dir;
    // Every fourth pair moves slowly enough to stick.
    p.velocity_difference = vec(c % 4 == 1 ? 1e-4 : 0.3);
    p.spin_i = c % 6 == 1 ? Vec3{} : vec(c % 4 == 1 ? 0.01 : 40.0);
    p.spin_j = c % 6 == 1 ? Vec3{} : vec(c % 4 == 1 ? 0.01 : 40.0);
    p.inverse_mass_sum = 1.0 / 4e-6 + 1.0 / 9e-6;
    p.inverse_inertia_i = 1.0 / 1.6e-12;
    p.inverse_inertia_j = c % 9 == 4 ? 0.0 : 1.0 / 3.6e-12;  // some fixed partners
    // No history (new contacts), small springs (sticking), long ones (sliding).
    in.spring = c % 5 == 0 ? Vec3{} : vec(c % 3 == 0 ? 1e-4 : 1e-7);
    in.c = base;
    if (!uniform) {
      in.c.youngs *= 1.0 + 0.5 * u(rng);
      in.c.shear *= 1.0 + 0.5 * u(rng);
      in.c.damping *= 1.0 + 0.5 * u(rng);
      in.c.friction = 0.3 + 0.2 * u(rng);
      in.c.rolling = c % 4 == 2 ? 0.0 : 0.2 + 0.1 * u(rng);
      in.c.tangential_damping_ratio = std::sqrt(4.0 * in.c.shear / in.c.youngs);
      b[B::kYoungs][c] = in.c.youngs;
      b[B::kShear][c] = in.c.shear;
      b[B::kDamping][c] = in.c.damping;
      b[B::kFriction][c] = in.c.friction;
      b[B::kRolling][c] = in.c.rolling;
      b[B::kTangentialDamping][c] = in.c.tangential_damping_ratio;
    }
    // Vector inputs are three consecutive fields (x, y, z).
    auto put = [&](int f, const Vec3& v) {
      b[f][c] = v.x;
      b[f + 1][c] = v.y;
      b[f + 2][c] = v.z;
    };
    put(B::kDx, p.separation);
    put(B::kDvx, p.velocity_difference);
    put(B::kWix, p.spin_i);
    put(B::kWjx, p.spin_j);
    put(B::kSx, in.spring);
    b[B::kRi][c] = p.radius_i;
    b[B::kRj][c] = p.radius_j;
    b[B::kInvMass][c] = p.inverse_mass_sum;
    b[B::kInvInertiaI][c] = p.inverse_inertia_i;
    b[B::kInvInertiaJ][c] = p.inverse_inertia_j;
  }
  return out;
}

// The scalar path for a particle pair: its geometry, HertzMindlin::Evaluate, and the terms the
// force loop accumulates; with which branches the contact took.
enum class Roll { kNone, kHold, kAgainstSpin };
struct ScalarResult {
  bool ok = false;
  bool stuck = false;       // below the Coulomb limit: the spring is the old one plus dt v_t
  bool tension = false;     // the total normal force is attractive (Coulomb load clamped at 0)
  Roll roll = Roll::kNone;  // which branch of the rolling torque
  law::PairTerms<ScalarNumbers> terms;
  Vec3 spring;
};
ScalarResult Scalar(const PairInput& in) {
  const law::PairContact<ScalarNumbers> p = law::PairContactGeometry<ScalarNumbers>(in.pair, kDt);
  const ContactGeometry& g = p.geometry;
  ContactState state;
  state.tangential_spring = in.spring;
  ContactForces out;
  ScalarResult r;
  r.ok = HertzMindlin::Evaluate(g, in.c, state, out);
  if (!r.ok) return r;
  r.terms = law::PairAccumulationTerms<ScalarNumbers>(p, out);
  r.spring = state.tangential_spring;
  ContactState rotated;
  rotated.tangential_spring = in.spring;
  RotateIntoTangentPlane(rotated, g.normal);
  const Vec3 vt = g.relative_velocity - Dot(g.relative_velocity, g.normal) * g.normal;
  r.stuck = Norm2(r.spring - (rotated.tangential_spring + kDt * vt)) <= 1e-24 * Norm2(r.spring);
  r.tension = out.normal_force < 0.0;
  const double elastic =
      4.0 / 3.0 * in.c.youngs * std::sqrt(g.effective_radius) * std::pow(g.overlap, 1.5);
  const double cap = in.c.rolling * elastic * g.effective_radius;
  const double torque = Norm(out.rolling_torque);
  if (torque == 0.0) {
    r.roll = Roll::kNone;  // mu_r = 0, or no relative rolling
  } else if (torque < (1.0 - 1e-9) * cap) {
    r.roll = Roll::kHold;  // within the cap: the holding torque
  } else {
    r.roll = Roll::kAgainstSpin;  // at the cap, against w_r
  }
  return r;
}

FilledBatch RunKernel(const BatchKernel& kernel, bool uniform, double coulomb_damping) {
  FilledBatch filled = MakeBatch(uniform, coulomb_damping);
  ContactBatch& b = filled.batch;
  kernel.hertz_mindlin(BatchView{.data = b.data.data(),
                                 .cap = b.cap,
                                 .n = b.n,
                                 .uniform = b.uniform,
                                 .coefficients = b.coefficients,
                                 .dt = b.dt});
  return filled;
}

uint64_t Bits(double x) { return std::bit_cast<uint64_t>(x); }

// Parameters: uniform coefficients (else per contact), and the Coulomb cap convention
// (coefficients.coulomb_damping: 1 = total normal force, 0 = elastic).
class HertzMindlinBatch : public ::testing::TestWithParam<std::tuple<bool, double>> {};

TEST_P(HertzMindlinBatch, EveryVariantGivesTheScalarPathsBitsContactByContact) {
  const auto [uniform, coulomb_damping] = GetParam();
  int compared = 0;
  for (const BatchKernel& kernel : BatchKernels()) {
    if (!kernel.cpu_supports()) continue;
    ++compared;
    FilledBatch filled = RunKernel(kernel, uniform, coulomb_damping);
    ContactBatch& b = filled.batch;
    int touching = 0, stuck = 0, sliding = 0, tension = 0;
    int roll[3] = {0, 0, 0};
    for (int c = 0; c < static_cast<int>(b.n); ++c) {
      const ScalarResult want = Scalar(filled.pairs[c]);
      ASSERT_EQ(b[B::kOk][c] != 0.0, want.ok) << kernel.name << ": contact " << c;
      auto expect_bits = [&](int field, const Vec3& v, const char* what) {
        EXPECT_EQ(Bits(b[field][c]), Bits(v.x)) << kernel.name << ": " << what << ".x of " << c;
        EXPECT_EQ(Bits(b[field + 1][c]), Bits(v.y)) << kernel.name << ": " << what << ".y of " << c;
        EXPECT_EQ(Bits(b[field + 2][c]), Bits(v.z)) << kernel.name << ": " << what << ".z of " << c;
      };
      if (!want.ok) {
        expect_bits(B::kNsx, Vec3{}, "history of an apart contact");
        continue;
      }
      ++touching;
      expect_bits(B::kFx, want.terms.force_i, "force on i");
      expect_bits(B::kTix, want.terms.torque_i, "torque on i");
      expect_bits(B::kTjx, want.terms.torque_j, "torque on j");
      expect_bits(B::kNsx, want.spring, "spring");
      ++(want.stuck ? stuck : sliding);
      tension += want.tension ? 1 : 0;
      ++roll[static_cast<int>(want.roll)];
    }
    EXPECT_GE(touching, 25);
    EXPECT_GE(stuck, 3);  // both sides of the Coulomb cap's select were exercised
    EXPECT_GE(sliding, 3);
    EXPECT_GE(tension, 1);
    EXPECT_GE(roll[static_cast<int>(Roll::kHold)], 3);
    EXPECT_GE(roll[static_cast<int>(Roll::kAgainstSpin)], 3);
  }
  EXPECT_GE(compared, 1);  // sse2, the x86-64 baseline, at least
  RecordProperty("variants_compared_with_the_scalar_path", compared);
}

INSTANTIATE_TEST_SUITE_P(Coefficients, HertzMindlinBatch,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(1.0, 0.0)),
                         [](const auto& p) {
                           return std::string(std::get<0>(p.param) ? "Uniform" : "PerContact") +
                                  (std::get<1>(p.param) == 1.0 ? "TotalCap" : "ElasticCap");
                         });

// Every variant this CPU runs gives the bits of the 2-lane baseline in every output field
// (the apart contacts' lanes too): a lane does the same IEEE operations in each (no FMA
// contraction, correctly rounded square roots), whatever the width.
TEST_P(HertzMindlinBatch, EveryKernelVariantThisCpuRunsGivesTheSameBits) {
  const auto [uniform, coulomb_damping] = GetParam();
  const std::span<const BatchKernel> kernels = BatchKernels();
  ASSERT_EQ(std::string(kernels.back().name), "sse2");
  FilledBatch base = RunKernel(kernels.back(), uniform, coulomb_damping);
  int compared = 0;
  for (const BatchKernel& kernel : kernels.first(kernels.size() - 1)) {
    if (!kernel.cpu_supports()) continue;
    ++compared;
    FilledBatch got = RunKernel(kernel, uniform, coulomb_damping);
    for (int f = B::kNumIn; f < B::kNumFields; ++f) {
      for (std::size_t c = 0; c < base.batch.n; ++c) {
        EXPECT_EQ(Bits(got.batch[f][c]), Bits(base.batch[f][c]))
            << kernel.name << " vs sse2: field " << f << " of contact " << c << ": "
            << got.batch[f][c] << " vs " << base.batch[f][c];
      }
    }
  }
  RecordProperty("variants_compared_with_sse2", compared);
}

// The engine's scalar path for particle pairs (a run whose material table holds more than one
// law: the force loop calls Evaluate per pair, with its own geometry) and its batch path (one
// law: EvaluateBatch) give the same bits over a settling, rolling bed with walls and fixed
// particles. The second material is JKR at zero surface energy (no interaction range) and no
// particle has it, so both runs have the same pairs, coefficients and lists.
SimulationConfig BedConfig(bool with_second_law) {
  SimulationConfig c;
  Material m;
  m.name = "m";
  m.density_kg_m3 = 1500;
  m.poisson_ratio = 0.25;
  m.shear_modulus_pa = 1e7;
  InteractionParams p;
  p.restitution = 0.3;
  p.static_friction = 0.4;
  p.rolling_friction = 0.2;
  m.self = p;
  c.materials.materials.push_back(m);
  if (with_second_law) {
    Material j = m;
    j.name = "jkr";
    j.self->contact_model = "hertz_mindlin_jkr";
    c.materials.materials.push_back(j);
  }
  c.options.time_step_s = 1e-5;
  c.options.num_threads = 1;
  const int side = 7;
  const double s = 2.1e-3, l = side * s;
  const std::pair<Vec3, Vec3> planes[] = {{{0, 0, 0}, {0, 0, 1}},
                                          {{0, 0, 0}, {1, 0, 0}},
                                          {{l, 0, 0}, {-1, 0, 0}},
                                          {{0, 0, 0}, {0, 1, 0}},
                                          {{0, l, 0}, {0, -1, 0}}};
  for (const auto& [x, n] : planes) {
    WallSpec w;
    w.name = "p";
    w.geometry = PlaneWall{x, n};
    c.walls.push_back(w);
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < side * side * side; ++i) {
    ParticleInit q;
    q.position_m = {(i % side + 0.5) * s, (i / side % side + 0.5) * s, (i / side / side + 0.5) * s};
    q.velocity_m_s = {0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)};
    q.angular_velocity_rad_s = {50 * u(rng), 50 * u(rng), 50 * u(rng)};
    q.radius_m = 1e-3 * (1 + 0.05 * u(rng));
    q.fixed = i % 41 == 0;
    c.particles.push_back(q);
  }
  return c;
}

TEST(HertzMindlinBatch, AnEngineRunThroughTheScalarPathGivesTheBatchPathsBits) {
  absl::StatusOr<std::unique_ptr<Simulation>> batch = Simulation::Create(BedConfig(false));
  absl::StatusOr<std::unique_ptr<Simulation>> scalar = Simulation::Create(BedConfig(true));
  ASSERT_TRUE(batch.ok()) << batch.status();
  ASSERT_TRUE(scalar.ok()) << scalar.status();
  (*batch)->Step(1500);
  (*scalar)->Step(1500);
  const ParticleStore &p = (*batch)->particles(), &q = (*scalar)->particles();
  ASSERT_EQ(p.size(), q.size());
  EXPECT_GT((*batch)->stats().pair_contacts, 0);
  auto same = [](std::span<const double> x, std::span<const double> y) {
    return std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  EXPECT_TRUE(same(p.x(), q.x()) && same(p.y(), q.y()) && same(p.z(), q.z()));
  EXPECT_TRUE(same(p.vx(), q.vx()) && same(p.vy(), q.vy()) && same(p.vz(), q.vz()));
  EXPECT_TRUE(same(p.wx(), q.wx()) && same(p.wy(), q.wy()) && same(p.wz(), q.wz()));
}

// ---- The choice of the variant, and the batch's layout ----

TEST(BatchKernelChoice, UnsetTakesTheWidestVariantThisCpuRuns) {
  const absl::StatusOr<const BatchKernel*> chosen = ChooseBatchKernel("");
  ASSERT_TRUE(chosen.ok()) << chosen.status();
  for (const BatchKernel& k : BatchKernels()) {
    if (!k.cpu_supports()) continue;
    EXPECT_EQ(*chosen, &k);  // the first supported one: the list is widest first
    break;
  }
  EXPECT_EQ(*ChooseBatchKernel("sse2"), &BatchKernels().back());  // x86-64 baseline: always
  for (const BatchKernel& k : BatchKernels()) {
    const absl::StatusOr<const BatchKernel*> forced = ChooseBatchKernel(k.name);
    if (k.cpu_supports()) {
      EXPECT_EQ(*forced, &k);
    } else {
      EXPECT_EQ(forced.status().code(), absl::StatusCode::kFailedPrecondition);
      EXPECT_NE(forced.status().message().find("this CPU lacks"), std::string::npos);
    }
  }
}

TEST(BatchKernelChoice, AnUnknownNameIsRefusedWithTheNamesThatExist) {
  const absl::StatusOr<const BatchKernel*> chosen = ChooseBatchKernel("avx");
  EXPECT_EQ(chosen.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(chosen.status().message(),
            "BLENDSIM_KERNEL=avx: unknown kernel; expected one of avx512, avx2, sse2 or unset");
}

// The fields' stride is whole vectors of 8 and an odd number of cache lines, so that the
// fields of one contact never share an L1 set (a 512-double stride put all of them in one).
TEST(ContactBatch, FieldStrideIsAnOddNumberOfCacheLines) {
  for (std::size_t count = 1; count < 5000; count += 7) {
    ContactBatch b;
    b.Reserve(count);
    EXPECT_GE(b.cap, count);
    EXPECT_EQ(b.cap % 8, 0u) << count;
    EXPECT_EQ(b.cap / 8 % 2, 1u) << count;
    EXPECT_EQ(b[1] - b[0], static_cast<std::ptrdiff_t>(b.cap));
  }
}

}  // namespace
}  // namespace blendsim::dem::internal
