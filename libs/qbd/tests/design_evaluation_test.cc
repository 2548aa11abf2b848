// Design evaluation: efficiencies, the I criterion, G-efficiency, VIFs, term power (noncentral
// F) and the fraction-of-design-space curve, against base R computed from the definitions
// (reference/optimal_designs.R, output in optimal_designs.out) and against closed forms.
#include "blendsim/qbd/design_evaluation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "blendsim/qbd/design.h"
#include "blendsim/qbd/mixture_design.h"
#include "coded_box.h"
#include "gtest/gtest.h"

namespace blendsim::qbd {
namespace {

using testing::CodedBox;

const TermEvaluation& Find(const DesignEvaluation& e, const std::string& term) {
  for (const TermEvaluation& t : e.terms) {
    if (t.term == term) return t;
  }
  ADD_FAILURE() << "no term " << term;
  return e.terms.front();
}

TEST(QbdDesignEvaluation, ThreeSquaredFactorialForTheQuadraticAgainstR) {
  auto design = FullFactorial({3, 3});
  auto terms = ParseModel("quadratic", 2);
  ASSERT_TRUE(design.ok() && terms.ok());
  auto e = EvaluateDesign(design->coded, *terms, CodedBox(2));
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->residual_df, 3);
  EXPECT_NEAR(e->d_efficiency, 46.224084956709, 1e-9);
  EXPECT_NEAR(e->a_efficiency, 31.1688311688312, 1e-9);
  // Exact moments of the square: mean SPV 4.05.
  EXPECT_NEAR(e->i_criterion, 4.05, 1e-12);
  // Max SPV 7.25 at the corners, G = 600 / 7.25 %.
  EXPECT_NEAR(e->max_spv, 7.25, 1e-12);
  EXPECT_NEAR(e->g_efficiency, 82.7586206896552, 1e-9);
  // Power at delta / sigma = 2 (x1: b = 1; x1^2: range 1, b = 2), alpha 0.05, 3 df.
  EXPECT_NEAR(Find(*e, "x1").power, 0.395337973196529, 1e-9);
  EXPECT_NEAR(Find(*e, "x1^2").power, 0.490027296322318, 1e-9);
  EXPECT_NEAR(Find(*e, "x1").range, 2, 1e-15);
  EXPECT_NEAR(Find(*e, "x1^2").range, 1, 1e-15);
  EXPECT_TRUE(std::isnan(e->terms[0].power));
}

TEST(QbdDesignEvaluation, TwoCubedFactorialFirstOrderClosedForms) {
  auto design = FullFactorial({2, 2, 2});
  auto terms = ParseModel("linear", 3);
  ASSERT_TRUE(design.ok() && terms.ok());
  auto e = EvaluateDesign(design->coded, *terms, CodedBox(3));
  ASSERT_TRUE(e.ok()) << e.status();
  // X'X = 8 I: D = A = G = 100 %, SPV(x) = 1 + |x|^2 with mean 1 + 3/3 on the cube.
  EXPECT_NEAR(e->d_efficiency, 100, 1e-9);
  EXPECT_NEAR(e->a_efficiency, 100, 1e-9);
  EXPECT_NEAR(e->g_efficiency, 100, 1e-9);
  EXPECT_NEAR(e->i_criterion, 2, 1e-12);
  for (int j = 1; j <= 3; ++j) {
    EXPECT_NEAR(e->terms[j].vif, 1, 1e-12);
    // lambda = 1 / (1/8) = 8 on 4 df: R's 1 - pf(qf(.95, 1, 4), 1, 4, ncp = 8).
    EXPECT_NEAR(e->terms[j].noncentrality, 8, 1e-12);
    EXPECT_NEAR(e->terms[j].power, 0.571609458437339, 1e-9);
  }
  // FDS: SPV runs from 1 (centre) to 4 (corners); the midpoint quadrature comes close to both
  // ends, and its median is that of 1 + x1^2 + x2^2 + x3^2 for x uniform (1.970 by Monte Carlo in
  // R).
  ASSERT_EQ(e->fds.size(), 21u);
  EXPECT_EQ(e->fds.front().fraction, 0);
  EXPECT_EQ(e->fds.back().fraction, 1);
  EXPECT_GE(e->fds.front().spv, 1.0);
  EXPECT_LT(e->fds.front().spv, 1.01);
  EXPECT_LT(e->fds.back().spv, 4.0);
  EXPECT_GT(e->fds.back().spv, 3.85);
  EXPECT_NEAR(e->fds[10].spv, 1.970, 0.01);
  for (size_t i = 1; i < e->fds.size(); ++i) EXPECT_GE(e->fds[i].spv, e->fds[i - 1].spv);
}

TEST(QbdDesignEvaluation, BoxBehnkenThreeFactorsQuadraticAgainstR) {
  auto design = BoxBehnken(3, 3);
  auto terms = ParseModel("quadratic", 3);
  ASSERT_TRUE(design.ok() && terms.ok());
  auto e = EvaluateDesign(design->coded, *terms, CodedBox(3));
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_NEAR(e->d_efficiency, 36.6429016084437, 1e-9);
  EXPECT_NEAR(Find(*e, "x1").power, 0.622802674481135, 1e-9);
  EXPECT_NEAR(Find(*e, "x1x2").power, 0.368157514256506, 1e-9);
  EXPECT_NEAR(Find(*e, "x1^2").power, 0.862775443587513, 1e-9);
  // The VIFs docs/qbd.md gives for this design: 1 for linear and interaction terms, 91/90
  // for the squares.
  EXPECT_NEAR(Find(*e, "x2").vif, 1, 1e-12);
  EXPECT_NEAR(Find(*e, "x1x3").vif, 1, 1e-12);
  EXPECT_NEAR(Find(*e, "x3^2").vif, 91.0 / 90.0, 1e-12);
}

TEST(QbdDesignEvaluation, ConstrainedRegionAveragesOverItsPart) {
  DesignRegion region = CodedBox(2);
  auto c = ParseLinearConstraint("x1 + x2 <= 0", region.factors);
  ASSERT_TRUE(c.ok());
  region.constraints.push_back(*c);
  auto design = FullFactorial({2, 2});
  auto terms = ParseModel("linear", 2);
  ASSERT_TRUE(design.ok() && terms.ok());
  // Over the half x1 + x2 <= 0 of the square, E[x1^2] is still 1/3 (symmetry) but
  // E[x1] = -1/3 (a triangle's centroid), so the mean SPV is 1 + 2/3 as well. The midpoint
  // quadrature (316^2 cells) counts the cells on the diagonal whole: an O(1/316) error.
  auto moments = RegionMoments(*terms, region);
  ASSERT_TRUE(moments.ok());
  EXPECT_NEAR((*moments)(0, 1), -1.0 / 3.0, 2e-3);
  EXPECT_NEAR((*moments)(1, 1), 1.0 / 3.0, 2e-3);
  auto e = EvaluateDesign(design->coded, *terms, region);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_NEAR(e->i_criterion, 1 + 2.0 / 3.0, 2e-3);
}

TEST(QbdDesignEvaluation, SaturatedOrSingularDesigns) {
  auto terms = ParseModel("quadratic", 2);
  ASSERT_TRUE(terms.ok());
  auto two_level = FullFactorial({2, 2});
  ASSERT_TRUE(two_level.ok());
  auto singular = EvaluateDesign(two_level->coded, *terms, CodedBox(2));
  EXPECT_EQ(singular.status().code(), absl::StatusCode::kFailedPrecondition);
  // Six points for six terms: no residual df, no power.
  Eigen::MatrixXd six(6, 2);
  six << -1, -1, 1, -1, -1, 1, 1, 1, 0, 0, 1, 0;
  auto e = EvaluateDesign(six, *terms, CodedBox(2));
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->residual_df, 0);
  EXPECT_TRUE(std::isnan(e->terms[1].power));
  EXPECT_NEAR(TermTestPower(0, 5, 0.05), 0.05, 1e-15);
  EvaluationOptions bad;
  bad.signal_to_noise = 0;
  EXPECT_EQ(EvaluateDesign(six, *terms, CodedBox(2), bad).status().message(),
            "--signal-to-noise must be > 0, got 0");
}

MixtureOptions Simplex(int q) {
  MixtureOptions o;
  for (int i = 0; i < q; ++i) o.components.push_back({"c" + std::to_string(i + 1), 0, 1});
  return o;
}

absl::StatusOr<DesignEvaluation> EvaluateMixture(const MixtureDesign& d,
                                                 const std::vector<Term>& terms,
                                                 const MixtureRegion& region) {
  std::vector<std::string> names;
  for (const Term& t : terms) names.push_back(MixtureTermName(t, d.num_components()));
  return EvaluateModelMatrix(ModelMatrix(terms, d.ModelCoordinates()), names, false, region.region,
                             region.quadrature, region.moments);
}

// The sampled region of bounds 0..1 is the simplex, so its numbers are the exact simplex
// path's within the Monte Carlo error of 20,000 draws: the {3, 2} lattice for the quadratic,
// and the pure blends (extreme vertices of bounds 0..1) for the linear model against the
// {3, 1} lattice, the same design.
TEST(QbdMixtureEvaluation, SampledSimplexMatchesTheExactSimplexPath) {
  const auto quadratic = ScheffeModel(3, ScheffeOrder::kQuadratic);
  auto lattice = SimplexLattice(2, Simplex(3));
  auto exact = MixtureEvaluationRegion(quadratic, 3, 0);
  auto sampled = SampledMixtureRegion(quadratic, Simplex(3).components, 0, 20000, 1);
  ASSERT_TRUE(lattice.ok() && exact.ok() && sampled.ok()) << sampled.status();
  EXPECT_EQ(sampled->draws, 20000);
  EXPECT_EQ(sampled->method, "rejection from the L-simplex");
  auto e = EvaluateMixture(*lattice, quadratic, *exact);
  auto m = EvaluateMixture(*lattice, quadratic, *sampled);
  ASSERT_TRUE(e.ok() && m.ok());
  EXPECT_DOUBLE_EQ(m->d_efficiency, e->d_efficiency);  // the design alone
  EXPECT_NEAR(m->i_criterion / e->i_criterion, 1, 0.02);
  EXPECT_NEAR(m->fds[10].spv / e->fds[10].spv, 1, 0.02);  // the medians
  EXPECT_NEAR(m->max_spv / e->max_spv, 1, 0.02);

  const auto linear = ScheffeModel(3, ScheffeOrder::kLinear);
  auto pure = ExtremeVertices(Simplex(3));
  auto vertices = SimplexLattice(1, Simplex(3));
  auto exact_linear = MixtureEvaluationRegion(linear, 3, 0);
  auto sampled_linear = SampledMixtureRegion(linear, Simplex(3).components, 0, 20000, 2);
  ASSERT_TRUE(pure.ok() && vertices.ok() && exact_linear.ok() && sampled_linear.ok());
  auto a = EvaluateMixture(*vertices, linear, *exact_linear);
  auto b = EvaluateMixture(*pure, linear, *sampled_linear);
  ASSERT_TRUE(a.ok() && b.ok());
  // SPV = 3 |x|^2: 3 at the vertices, the exact mean 3 * 3 E[x1^2] = 3 * 3 / 6 = 1.5.
  EXPECT_NEAR(a->i_criterion, 1.5, 1e-12);
  EXPECT_NEAR(b->i_criterion, 1.5, 0.02);
  EXPECT_NEAR(b->max_spv, 3, 1e-12);
  EXPECT_NEAR(b->fds[10].spv / a->fds[10].spv, 1, 0.02);
}

// The trapezoid x1 <= 0.5 of the 3-component simplex, its four extreme vertices, linear model:
// SPV(x) = 4 x' (X'X)^-1 x. Independent reference: the SPV at the midpoints of a fine grid over
// the trapezoid (not random), its median and mean. Every sampled point meets x1 <= 0.5.
TEST(QbdMixtureEvaluation, TrapezoidFdsMedianAgainstAGridOfTheRegion) {
  MixtureOptions o = Simplex(3);
  o.components[0].upper = 0.5;
  auto d = ExtremeVertices(o);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->num_runs(), 4);
  const auto linear = ScheffeModel(3, ScheffeOrder::kLinear);
  auto region = SampledMixtureRegion(linear, o.components, 0, 20000, 7);
  ASSERT_TRUE(region.ok()) << region.status();
  EXPECT_TRUE((region->quadrature.col(0).array() <= 0.5 + 1e-12).all());
  EXPECT_TRUE((region->quadrature.array() >= -1e-12).all());
  auto e = EvaluateMixture(*d, linear, *region);
  ASSERT_TRUE(e.ok()) << e.status();

  const Eigen::Matrix3d inverse = (d->pseudo.transpose() * d->pseudo).inverse();
  std::vector<double> spv;
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 2 * n; ++j) {
      const Eigen::Vector3d x((i + 0.5) / (2.0 * n), (j + 0.5) / (2.0 * n),
                              1 - (i + 0.5) / (2.0 * n) - (j + 0.5) / (2.0 * n));
      if (x(2) < 0) continue;
      spv.push_back(4 * x.dot(inverse * x));
    }
  }
  std::vector<double> sorted = spv;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  double mean = 0;
  for (double v : spv) mean += v / spv.size();
  EXPECT_NEAR(e->fds[10].spv / median, 1, 0.01) << median;
  EXPECT_NEAR(e->i_criterion / mean, 1, 0.01) << mean;
  EXPECT_NEAR(e->max_spv,
              4 * std::max({inverse(0, 0) * 0.25 + inverse(1, 1) * 0.25 + 2 * inverse(0, 1) * 0.25,
                            inverse(1, 1), inverse(2, 2)}),
              0.05);
}

}  // namespace
}  // namespace blendsim::qbd
