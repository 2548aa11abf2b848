// Blocks: confounded blocking of two-level factorials against the textbook arrangements
// (Montgomery, "Design and Analysis of Experiments", the table of suggested blocking
// arrangements for the 2^k factorial), the exchange rule for other designs, and the blocked
// fit against R's lm() with sum-to-zero block contrasts (reference/optimal_designs.R).
#include "blendsim/qbd/blocks.h"

#include <algorithm>
#include <map>

#include "blendsim/qbd/design.h"
#include "gtest/gtest.h"
#include "study_data.h"

namespace blendsim::qbd {
namespace {

std::vector<int> Orders(const Blocking& b) {
  std::vector<int> orders;
  for (const std::string& w : b.confounded) orders.push_back(static_cast<int>(w.size()));
  std::sort(orders.begin(), orders.end());
  return orders;
}

TEST(QbdBlocks, TwoCubedInTwoBlocksConfoundsABC) {
  auto design = FullFactorial({2, 2, 2});
  auto terms = ParseModel("2fi", 3);
  ASSERT_TRUE(design.ok() && terms.ok());
  auto b = AssignBlocks(design->coded, *terms, 2);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->method, "confounding");
  EXPECT_EQ(b->generators, (std::vector<std::string>{"ABC"}));
  EXPECT_TRUE(b->orthogonal);
  // Each block is one sign of ABC: (1), ab, ac, bc against a, b, c, abc.
  for (int i = 0; i < 8; ++i) {
    const double abc = design->coded(i, 0) * design->coded(i, 1) * design->coded(i, 2);
    EXPECT_EQ(b->block[i], abc > 0 ? 1 : 2) << i;
  }
}

TEST(QbdBlocks, FourAndFiveFactorsInFourBlocksAsTheTextbookTable) {
  // 2^4 in 4 blocks: ABC, ACD (BD confounded): one 2FI and two 3FIs.
  auto d4 = FullFactorial({2, 2, 2, 2});
  ASSERT_TRUE(d4.ok());
  auto b4 = BlockTwoLevelFactorial(d4->coded, 4);
  ASSERT_TRUE(b4.ok()) << b4.status();
  EXPECT_EQ(Orders(*b4), (std::vector<int>{2, 3, 3}));
  // 2^5 in 4 blocks: ABC, CDE (ABDE): no 2FI.
  auto d5 = FullFactorial({2, 2, 2, 2, 2});
  ASSERT_TRUE(d5.ok());
  auto b5 = BlockTwoLevelFactorial(d5->coded, 4);
  ASSERT_TRUE(b5.ok()) << b5.status();
  EXPECT_EQ(Orders(*b5), (std::vector<int>{3, 3, 4}));
  // Equal block sizes.
  std::map<int, int> size;
  for (int g : b5->block) ++size[g];
  for (const auto& [g, n] : size) EXPECT_EQ(n, 8) << g;
  // 2^3 in 8 blocks of one run would confound main effects.
  auto d3 = FullFactorial({2, 2, 2});
  ASSERT_TRUE(d3.ok());
  EXPECT_EQ(BlockTwoLevelFactorial(d3->coded, 8).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(QbdBlocks, CentrePointsAreSharedAndKeepOrthogonality) {
  auto design = FullFactorial({2, 2, 2});
  ASSERT_TRUE(design.ok());
  const Design with_centres = AddCenterPoints(*design, 4);
  auto terms = ParseModel("linear", 3);
  ASSERT_TRUE(terms.ok());
  auto b = AssignBlocks(with_centres.coded, *terms, 2);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->method, "confounding");
  EXPECT_EQ(std::count(b->block.begin() + 8, b->block.end(), 1), 2);
  EXPECT_TRUE(b->orthogonal);
}

TEST(QbdBlocks, BoxBehnkenInThreeBlocksByExchange) {
  auto design = BoxBehnken(3, 3);
  auto terms = ParseModel("quadratic", 3);
  ASSERT_TRUE(design.ok() && terms.ok());
  auto b = AssignBlocks(design->coded, *terms, 3);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->method, "d-optimal");
  std::map<int, int> size;
  for (int g : b->block) ++size[g];
  EXPECT_EQ(size, (std::map<int, int>{{1, 5}, {2, 5}, {3, 5}}));
  // Deterministic, and no worse than the round-robin start.
  auto again = AssignBlocks(design->coded, *terms, 3);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(b->block, again->block);
  const Eigen::MatrixXd x = ModelMatrix(*terms, design->coded);
  auto logdet = [&](const std::vector<int>& block) {
    Eigen::MatrixXd xz(15, 12);
    xz << x, BlockColumns(block, 3);
    return std::log((xz.transpose() * xz).determinant());
  };
  std::vector<int> round_robin;
  for (int i = 0; i < 15; ++i) round_robin.push_back(i % 3 + 1);
  EXPECT_GE(logdet(b->block), logdet(round_robin) - 1e-9);
  EXPECT_EQ(BlockDOptimal(x, 8).status().message(),
            "--blocks must be in [2, 7] for 15 runs, got 8");
}

TEST(QbdBlockedFit, Table3DrugContentWithThreeBlocksAgainstR) {
  const auto table = testing::ReadStudyCsv("table3_box_behnken.csv");
  const Eigen::MatrixXd coded = testing::Table3Coded(table);
  const Eigen::VectorXd y = table.Column("drug_content_pct");
  std::vector<int> block;
  for (int i = 0; i < 15; ++i) block.push_back(i / 5 + 1);
  auto terms = ParseModel("x1,x2,x3,x1x2,x2x3", 3);
  ASSERT_TRUE(terms.ok());
  auto fit = FitBlockedResponseSurface(coded, y, block, *terms);
  ASSERT_TRUE(fit.ok()) << fit.status();
  // lm(drug_content_pct ~ x1 + x2 + x3 + x1:x2 + x2:x3 + block, contrasts = contr.sum).
  EXPECT_NEAR(fit->FindCoefficient("1")->estimate, 94.1093333333333106, 1e-10);
  EXPECT_NEAR(fit->FindCoefficient("x1")->estimate, -0.5365067650676579, 1e-10);
  EXPECT_NEAR(fit->FindCoefficient("x2")->estimate, -0.9321432964329583, 1e-10);
  EXPECT_NEAR(fit->FindCoefficient("x1x2")->estimate, -2.3232134071340615, 1e-10);
  EXPECT_NEAR(fit->FindCoefficient("x1x2")->standard_error, 0.1441031384140080, 1e-10);
  EXPECT_NEAR(fit->FindCoefficient("x2x3")->p_value, 1.71527901499799e-02, 1e-10);
  ASSERT_EQ(fit->block_effects.size(), 3u);
  EXPECT_NEAR(fit->block_effects[0], 0.1397539975399713, 1e-10);
  EXPECT_NEAR(fit->block_effects[1], -0.0473923739237347, 1e-10);
  EXPECT_NEAR(fit->block_effects[2], -0.1397539975399713 + 0.0473923739237347, 1e-10);
  // anova(lm(y ~ block + ...)): block first (sequential), the model after it.
  EXPECT_NEAR(fit->FindAnova("Block")->sum_of_squares, 1.234613333333, 1e-9);
  EXPECT_EQ(fit->FindAnova("Block")->df, 2);
  EXPECT_NEAR(fit->FindAnova("Model")->sum_of_squares, 35.7689245510453, 1e-9);
  EXPECT_NEAR(fit->FindAnova("Residual")->sum_of_squares, 0.517755448954496, 1e-10);
  EXPECT_EQ(fit->FindAnova("Residual")->df, 7);
  // x2x3 is last in the sequential table, so its Type III SS is R's 0.714025.
  EXPECT_NEAR(fit->FindAnova("x2x3")->sum_of_squares, 0.714025, 1e-9);
  EXPECT_NEAR(fit->r_squared, 0.985731528788126, 1e-12);
}

// Montgomery, "Design and Analysis of Experiments", Example 7.2: the filtration-rate 2^4 of
// Example 6.2 in two blocks with ABCD confounded, block 1 (ABCD = +1) 20 units lower. The
// published ANOVA: Blocks 1387.5625, A 1870.5625, C 390.0625, D 855.5625, AC 1314.0625,
// AD 1105.5625, Error 187.5625 on 9 df, Total 7110.9375. PRESS, predicted R^2, adequate
// precision and the average-block prediction from R's lm (reference/fit_kinds.R).
TEST(QbdBlockedFit, MontgomeryFiltrationInTwoBlocksConfoundingABCD) {
  auto design = FullFactorial({2, 2, 2, 2});
  ASSERT_TRUE(design.ok());
  const Eigen::MatrixXd& x = design->coded;  // standard order: (1), a, b, ab, c, ...
  const Eigen::VectorXd original =
      (Eigen::VectorXd(16) << 45, 71, 48, 65, 68, 60, 80, 65, 43, 100, 45, 104, 75, 86, 70, 96)
          .finished();
  Eigen::VectorXd y = original;
  std::vector<int> block;
  for (int i = 0; i < 16; ++i) {
    const bool first = x(i, 0) * x(i, 1) * x(i, 2) * x(i, 3) > 0;
    block.push_back(first ? 1 : 2);
    if (first) y(i) -= 20;
  }
  auto terms = ParseModel("x1,x3,x4,x1x3,x1x4", 4);
  ASSERT_TRUE(terms.ok());
  auto fit = FitBlockedResponseSurface(x, y, block, *terms);
  ASSERT_TRUE(fit.ok()) << fit.status();
  const std::pair<const char*, double> published[] = {
      {"Block", 1387.5625}, {"x1", 1870.5625},   {"x3", 390.0625},       {"x4", 855.5625},
      {"x1x3", 1314.0625},  {"x1x4", 1105.5625}, {"Residual", 187.5625}, {"Cor Total", 7110.9375}};
  for (const auto& [source, ss] : published) {
    ASSERT_NE(fit->FindAnova(source), nullptr) << source;
    EXPECT_NEAR(fit->FindAnova(source)->sum_of_squares, ss, 1e-9) << source;
  }
  EXPECT_EQ(fit->FindAnova("Residual")->df, 9);
  // The block effect is half the ABCD contrast: (ABCD effect 1.375 - 20) / 2.
  EXPECT_NEAR(fit->block_effects[0], (1.375 - 20) / 2, 1e-12);
  EXPECT_NEAR(fit->FindCoefficient("1")->estimate, original.mean() - 10, 1e-12);
  EXPECT_NEAR(fit->r_squared, 0.967228689366, 1e-11);
  EXPECT_NEAR(fit->adj_r_squared, 0.94902240568, 1e-10);
  EXPECT_NEAR(fit->press, 592.790123457, 1e-8);
  EXPECT_NEAR(fit->pred_r_squared, 0.896426475033, 1e-11);
  EXPECT_NEAR(fit->adequate_precision, 24.8382207778, 1e-9);
  const Prediction p = PredictBlocked(*fit, Eigen::Vector4d(1, 0, -1, 1));
  EXPECT_NEAR(p.mean, 90.625, 1e-10);
  EXPECT_NEAR(p.se_mean, 2.79555078056, 1e-10);
  EXPECT_NEAR(p.ci_low, 84.3010247778, 1e-9);
  EXPECT_NEAR(p.pi_high, 102.734490613, 1e-8);
  // The average block's surface predicts as the blocked fit does (R's values above), anywhere.
  const ResponseSurfaceFit average = AverageBlockSurface(*fit, 0.95);
  const Prediction q = Predict(average, Eigen::Vector4d(1, 0, -1, 1), 0.95);
  EXPECT_NEAR(q.mean, 90.625, 1e-10);
  EXPECT_NEAR(q.se_mean, 2.79555078056, 1e-10);
  EXPECT_NEAR(q.pi_high, 102.734490613, 1e-8);
  for (const Eigen::Vector4d& point :
       {Eigen::Vector4d(-0.3, 0.7, 0.2, -1), Eigen::Vector4d(1, 1, 1, 1)}) {
    const Prediction a = Predict(average, point, 0.9), b = PredictBlocked(*fit, point, 0.9);
    EXPECT_NEAR(a.mean, b.mean, 1e-12);
    EXPECT_NEAR(a.ci_low, b.ci_low, 1e-12);
    EXPECT_NEAR(a.pi_high, b.pi_high, 1e-12);
  }
  // Each block's surface gives its runs' fitted values of [X Z] and their standard errors
  // s sqrt(h_ii) (the hat matrix of the blocked fit), and is the average shifted by the effect.
  for (int g = 1; g <= 2; ++g) {
    auto surface = BlockSurface(*fit, g, 0.95);
    ASSERT_TRUE(surface.ok()) << surface.status();
    EXPECT_NEAR(surface->coefficients[0].estimate,
                fit->coefficients[0].estimate + fit->block_effects[g - 1], 1e-12);
    for (int i = 0; i < 16; ++i) {
      if (block[i] != g) continue;
      const Prediction r = Predict(*surface, x.row(i).transpose(), 0.95);
      EXPECT_NEAR(r.mean, fit->ols.fitted(i), 1e-10) << "run " << i + 1;
      EXPECT_NEAR(r.se_mean, fit->ols.residual_sd * std::sqrt(fit->ols.leverage(i)), 1e-10)
          << "run " << i + 1;
    }
  }
  EXPECT_FALSE(BlockSurface(*fit, 3).ok());
}

}  // namespace
}  // namespace blendsim::qbd
