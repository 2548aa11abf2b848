// Categorical factors against Montgomery's battery-life experiment (Design and Analysis of
// Experiments, Example 5.1, Table 5.1: three plate materials x temperatures 15, 70, 125 F,
// four batteries per cell; ANOVA Table 5.5: materials SS 10683.72 on 2 df, temperature
// 39118.72 on 2, interaction 9613.78 on 4, error 18230.75 on 27, total 77646.97 on 35;
// F 7.91, 28.97, 3.56; P 0.0020, < 0.0001, 0.0186) and independent least squares (Eigen on
// one material's runs, and refits without a term's columns).
#include "blendsim/qbd/categorical.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "blendsim/qbd/design.h"
#include "blendsim/qbd/design_evaluation.h"
#include "blendsim/qbd/optimal_design.h"
#include "blendsim/qbd/regression.h"
#include "blendsim/qbd/response_surface.h"
#include "blendsim/qbd/stepwise.h"
#include "coded_box.h"

namespace blendsim::qbd {
namespace {

// Table 5.1: life [h] per material (rows) and temperature 15, 70, 125 F (4 each).
constexpr double kLife[3][3][4] = {{{130, 155, 74, 180}, {34, 40, 80, 75}, {20, 70, 82, 58}},
                                   {{150, 188, 159, 126}, {136, 122, 106, 115}, {25, 70, 58, 45}},
                                   {{138, 110, 168, 160}, {174, 120, 150, 139}, {96, 104, 82, 60}}};
// Table 5.2's cell averages (the published totals / 4).
constexpr double kCellMean[3][3] = {
    {134.75, 57.25, 57.50}, {155.75, 119.75, 49.50}, {144.00, 145.75, 85.50}};

struct Battery {
  Eigen::MatrixXd points;  // per run: material level index, temperature (coded or level index)
  Eigen::VectorXd life;
};

// temperature_coded: the numeric coding -1, 0, 1 of 15, 70, 125 F; else the level index.
Battery BatteryData(bool temperature_coded) {
  Battery b{Eigen::MatrixXd(36, 2), Eigen::VectorXd(36)};
  int i = 0;
  for (int m = 0; m < 3; ++m) {
    for (int t = 0; t < 3; ++t) {
      for (int r = 0; r < 4; ++r, ++i) {
        b.points(i, 0) = m;
        b.points(i, 1) = temperature_coded ? t - 1.0 : t;
        b.life(i) = kLife[m][t][r];
      }
    }
  }
  return b;
}

const ModelFactor kMaterial{"material", {"M1", "M2", "M3"}};

FactorCoding Coding(const std::vector<ModelFactor>& factors) {
  auto c = MakeFactorCoding(factors);
  EXPECT_TRUE(c.ok()) << c.status();
  return *c;
}

CategoricalModel Model(const FactorCoding& coding, const std::string& spec) {
  auto terms = ParseModel(spec, static_cast<int>(coding.factors.size()));
  EXPECT_TRUE(terms.ok()) << terms.status();
  auto model = ExpandModel(coding, *terms);
  EXPECT_TRUE(model.ok()) << model.status();
  return *model;
}

TEST(QbdCategorical, EffectCodesOfTheLevelsSumToZero) {
  for (int l = 2; l <= kMaxCategoricalLevels; ++l) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(l - 1);
    for (int i = 0; i < l; ++i) sum += EffectCode(l, i);
    EXPECT_EQ(sum.cwiseAbs().maxCoeff(), 0.0) << l << " levels";
  }
  EXPECT_EQ(EffectCode(3, 0), Eigen::Vector2d(1, 0));
  EXPECT_EQ(EffectCode(3, 1), Eigen::Vector2d(0, 1));
  EXPECT_EQ(EffectCode(3, 2), Eigen::Vector2d(-1, -1));
}

TEST(QbdCategorical, BatteryLifeBothFactorsCategoricalGivesMontgomerysTable5_5) {
  const FactorCoding coding =
      Coding({kMaterial, ModelFactor{"temperature_f", {"15", "70", "125"}}});
  EXPECT_EQ(coding.num_coordinates, 4);
  const CategoricalModel model = Model(coding, "x1,x2,x1x2");
  ASSERT_EQ(model.columns.size(), 9u);  // 1 + 2 + 2 + 4
  EXPECT_EQ(model.column_names[1], "x1[M1]");
  EXPECT_EQ(model.column_names[4], "x2[70]");
  EXPECT_EQ(model.column_names[5], "x1x2[M1][15]");
  EXPECT_EQ(model.column_names[8], "x1x2[M2][70]");
  const Battery b = BatteryData(false);
  auto fit = FitCategorical(model, DesignCoordinates(coding, b.points), b.life);
  ASSERT_TRUE(fit.ok()) << fit.status();
  struct Row {
    const char* source;
    double ss;
    int df;
    double f;
    double p;
  };
  // p to the published digits (Table 5.5 prints 0.0020 and < 0.0001; 0.0186 for AB).
  for (const Row& want : {Row{"x1", 10683.72, 2, 7.91, 0.0020}, Row{"x2", 39118.72, 2, 28.97, 0},
                          Row{"x1x2", 9613.78, 4, 3.56, 0.0186}}) {
    const AnovaRow* row = fit->FindAnova(want.source);
    ASSERT_NE(row, nullptr) << want.source;
    EXPECT_NEAR(row->sum_of_squares, want.ss, 0.005) << want.source;
    EXPECT_EQ(row->df, want.df) << want.source;
    EXPECT_NEAR(row->f_value, want.f, 0.005) << want.source;
    EXPECT_NEAR(row->p_value, want.p, want.p == 0 ? 1e-4 : 5e-5) << want.source;
  }
  EXPECT_NEAR(fit->FindAnova("Residual")->sum_of_squares, 18230.75, 0.005);
  EXPECT_EQ(fit->FindAnova("Residual")->df, 27);
  EXPECT_NEAR(fit->FindAnova("Cor Total")->sum_of_squares, 77646.97, 0.005);
  EXPECT_EQ(fit->FindAnova("Cor Total")->df, 35);
  // A saturated cell-means model: each cell is predicted by its published average.
  for (int m = 0; m < 3; ++m) {
    for (int t = 0; t < 3; ++t) {
      EXPECT_NEAR(PredictMean(*fit, ToCoordinates(coding, Eigen::Vector2d(m, t))), kCellMean[m][t],
                  1e-9);
    }
  }
}

// Stepwise over term groups: every term of Table 5.5 is significant at 0.05, so forward
// selection enters all three (each categorical term's columns at once, its p the F test of the
// whole term: the interaction's 0.0186 on 4 df enters last, once both main effects are in) and
// backward elimination removes nothing.
TEST(QbdCategorical, StepwiseOnBatteryLifeKeepsMaterialTemperatureAndTheirInteraction) {
  const FactorCoding coding =
      Coding({kMaterial, ModelFactor{"temperature_f", {"15", "70", "125"}}});
  const Battery b = BatteryData(false);
  const Eigen::MatrixXd coordinates = DesignCoordinates(coding, b.points);
  auto scope = ParseModel("x1,x2,x1x2", 2);
  ASSERT_TRUE(scope.ok());
  StepwiseOptions forward;
  forward.direction = StepwiseDirection::kForward;
  auto f = StepwiseCategorical(coordinates, b.life, coding, *scope, forward);
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->steps.size(), 3u);
  EXPECT_EQ(f->steps[0].term, "x2");
  EXPECT_EQ(f->steps[1].term, "x1");
  EXPECT_EQ(f->steps[2].term, "x1x2");
  EXPECT_NEAR(f->steps[2].p_value, 0.0186, 5e-5);
  ASSERT_EQ(f->terms.size(), 4u);
  EXPECT_EQ(f->fit.terms.size(), 9u);  // the interaction's four columns entered together
  EXPECT_NEAR(f->fit.FindAnova("x1")->p_value, 0.0020, 5e-5);
  EXPECT_NEAR(f->fit.FindAnova("Residual")->sum_of_squares, 18230.75, 0.005);

  StepwiseOptions backward;
  backward.alpha_remove = 0.05;
  auto r = StepwiseCategorical(coordinates, b.life, coding, *scope, backward);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->steps.empty());
  EXPECT_EQ(r->terms.size(), 4u);
  // At alpha to remove 0.01 the interaction (p 0.0186) leaves as one group of four columns,
  // and the main effects (p 0.0020 and < 0.0001 without it) stay.
  backward.alpha_remove = 0.01;
  auto strict = StepwiseCategorical(coordinates, b.life, coding, *scope, backward);
  ASSERT_TRUE(strict.ok()) << strict.status();
  ASSERT_EQ(strict->steps.size(), 1u);
  EXPECT_EQ(strict->steps[0].term, "x1x2");
  EXPECT_EQ(strict->fit.terms.size(), 5u);
}

TEST(QbdCategorical, BatteryLifeNumericQuadraticTemperature) {
  const FactorCoding coding = Coding({kMaterial, ModelFactor{"temperature_f"}});
  const CategoricalModel model = Model(coding, "x1,x2,x1x2,x2^2,x1x2^2");
  const Battery b = BatteryData(true);
  const Eigen::MatrixXd coordinates = DesignCoordinates(coding, b.points);
  auto fit = FitCategorical(model, coordinates, b.life);
  ASSERT_TRUE(fit.ok()) << fit.status();
  auto ss = [&](const char* source) { return fit->FindAnova(source)->sum_of_squares; };
  // Three temperatures: linear + quadratic span what the 2-df categorical term spans, and on
  // this balanced design x2 and x2^2 (its Type III part, x2^2 - 2/3) are orthogonal contrasts.
  EXPECT_NEAR(ss("x2") + ss("x2^2"), 39118.72, 0.005);
  EXPECT_NEAR(ss("x1x2") + ss("x1x2^2"), 9613.78, 0.005);
  EXPECT_EQ(fit->FindAnova("x1x2")->df, 2);
  EXPECT_EQ(fit->FindAnova("x1x2^2")->df, 2);
  EXPECT_NEAR(fit->FindAnova("Model")->sum_of_squares, 10683.72 + 39118.72 + 9613.78, 0.01);
  EXPECT_NEAR(fit->FindAnova("Residual")->sum_of_squares, 18230.75, 0.005);
  EXPECT_EQ(fit->FindAnova("Residual")->df, 27);

  // Type III of a categorical main effect beside a numeric square tests the levels at the
  // numeric factors' centre (coded 0, 70 F): the one-way SS of the 70 F cells, n = 4 each.
  double centre_mean = 0;
  for (int m = 0; m < 3; ++m) centre_mean += kCellMean[m][1] / 3;
  double centre_ss = 0;
  for (int m = 0; m < 3; ++m) centre_ss += 4 * std::pow(kCellMean[m][1] - centre_mean, 2);
  EXPECT_NEAR(ss("x1"), centre_ss, 1e-8 * centre_ss);
  // Effect coding: the intercept is the mean over materials at 70 F, x1[M1] M1's deviation.
  EXPECT_NEAR(fit->FindCoefficient("1")->estimate, centre_mean, 1e-9);
  EXPECT_NEAR(fit->FindCoefficient("x1[M1]")->estimate, kCellMean[0][1] - centre_mean, 1e-9);
  EXPECT_NEAR(fit->FindCoefficient("x1[M2]")->estimate, kCellMean[1][1] - centre_mean, 1e-9);

  // Every grouped SS is the extra SS of refitting without the term's columns.
  for (size_t t = 1; t < model.terms.size(); ++t) {
    std::vector<Eigen::Index> keep;
    for (size_t c = 0; c < model.columns.size(); ++c) {
      if (model.term_of_column[c] != static_cast<int>(t)) keep.push_back(c);
    }
    const Eigen::MatrixXd full = ModelMatrix(model.columns, coordinates);
    Eigen::MatrixXd reduced(full.rows(), keep.size());
    for (size_t c = 0; c < keep.size(); ++c) reduced.col(c) = full.col(keep[c]);
    auto without = FitOls(reduced, b.life);
    ASSERT_TRUE(without.ok());
    const std::string name = TermName(model.terms[t]);
    EXPECT_NEAR(ss(name.c_str()), without->residual_ss - fit->ols.residual_ss, 1e-7) << name;
  }

  // The equation per material is the quadratic fitted to that material's 12 runs alone (the
  // full model is saturated in the cell means).
  for (int m = 0; m < 3; ++m) {
    const ResponseSurfaceFit level = LevelFit(model, *fit, {m});
    ASSERT_EQ(level.num_factors, 1);
    ASSERT_EQ(level.terms.size(), 3u);
    EXPECT_EQ(TermName(level.terms[1]), "x1");
    EXPECT_EQ(level.coefficients[1].term, "x2");
    EXPECT_EQ(level.coefficients[2].term, "x2^2");
    EXPECT_EQ(TermName(level.terms[2]), "x1^2");
    Eigen::MatrixXd x(12, 3);
    Eigen::VectorXd y(12);
    for (int i = 0; i < 12; ++i) {
      const double temp = i / 4 - 1.0;
      x.row(i) << 1, temp, temp * temp;
      y(i) = kLife[m][i / 4][i % 4];
    }
    const Eigen::Vector3d own = x.colPivHouseholderQr().solve(y);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(level.ols.coefficients(j), own(j), 1e-9) << "material " << m << " term " << j;
    }
    // Predictions and intervals at the level equal the full fit's at the same coordinates.
    for (double temp : {-1.0, -0.3, 0.0, 0.8}) {
      const Prediction a = Predict(level, Eigen::VectorXd::Constant(1, temp));
      const Prediction c = Predict(*fit, ToCoordinates(coding, Eigen::Vector2d(m, temp)));
      EXPECT_NEAR(a.mean, c.mean, 1e-9);
      EXPECT_NEAR(a.se_mean, c.se_mean, 1e-9);
      EXPECT_NEAR(a.pi_high, c.pi_high, 1e-9);
    }
    for (int t = 0; t < 3; ++t) {
      EXPECT_NEAR(PredictMean(level, Eigen::VectorXd::Constant(1, t - 1.0)), kCellMean[m][t], 1e-9);
    }
  }
}

TEST(QbdCategorical, SquareOfACategoricalFactorIsRefusedByName) {
  const FactorCoding coding = Coding({kMaterial, ModelFactor{"temperature_f"}});
  auto terms = ParseModel("x1,x2,x1^2", 2);
  ASSERT_TRUE(terms.ok());
  auto model = ExpandModel(coding, *terms);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().message(),
            "model term 'x1^2': x1 (material) is categorical (levels M1, M2, M3); a categorical "
            "factor has no square or higher power, only x1 and its products with other factors");
}

TEST(QbdCategorical, UnknownLevelIsRefusedNamingTheLevels) {
  auto i = LevelIndex(kMaterial, "M4", "--predict");
  ASSERT_FALSE(i.ok());
  EXPECT_EQ(i.status().message(), "--predict: level 'M4' of material is not one of M1, M2, M3");
  EXPECT_EQ(*LevelIndex(kMaterial, "M3", "--predict"), 2);
}

TEST(QbdCategorical, LevelListsAreCheckedByFieldPath) {
  auto one = MakeFactorCoding({ModelFactor{"a"}, ModelFactor{"b", {"x"}}});
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.status().message(), "factors[1] (b).levels must list 2 to 10 levels, got 1");
  auto twice = MakeFactorCoding({ModelFactor{"b", {"x", "y", "x"}}});
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.status().message(), "factors[0] (b).levels must be unique: 'x' is listed twice");
}

TEST(QbdCategorical, LevelCombinationsEnumerateEveryLevelFirstFactorFastest) {
  const FactorCoding coding =
      Coding({kMaterial, ModelFactor{"t"}, ModelFactor{"supplier", {"P", "Q"}}});
  auto all = LevelCombinations(coding);
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 6u);
  EXPECT_EQ((*all)[1], (std::vector<int>{1, 0}));
  EXPECT_EQ((*all)[3], (std::vector<int>{0, 1}));
  EXPECT_EQ(LevelCombinationText(coding, (*all)[5]), "material = M3, supplier = Q");
}

// Designs with categorical factors (x1, x2 numeric, x3 categorical): a numeric design crossed with
// every level combination, its evaluation and D-optimal choice from a crossed candidate set.
// Reference values are closed forms: for a Kronecker-product information matrix |A (x) B| = |A|^pb
// |B|^pa, so the D-efficiency 100 |X'X|^(1/p) / N of a crossed design with the full product model
// is D(categorical part) * D(numeric part) / 100; one replicate of an L-level factor in effect
// coding has X'X = diag(L, I + J), |X'X| = L^2 and D = 100 L^(2/L - 1) (69.336 % for L = 3).
TEST(QbdCategoricalDesign, CrossedFactorialHasEveryLevelEquallyOften) {
  const FactorCoding coding = Coding({{"fill"}, {"speed"}, {"blender", {"A", "B", "C"}}});
  auto factorial = FullFactorial({2, 2});
  ASSERT_TRUE(factorial.ok());
  auto crossed = CrossWithLevels(coding, factorial->coded);
  ASSERT_TRUE(crossed.ok()) << crossed.status();
  ASSERT_EQ(crossed->rows(), 12);
  for (int level = 0; level < 3; ++level) {
    EXPECT_EQ((crossed->col(2).array() == level).count(), 4) << "level " << level;
    // Within each level the numeric runs are the whole factorial.
    EXPECT_EQ(crossed->block(4 * level, 0, 4, 2), factorial->coded);
  }
}

TEST(QbdCategoricalDesign, CrossedDesignDEfficiencyIsTheProductOfItsParts) {
  const FactorCoding coding = Coding({{"fill"}, {"speed"}, {"blender", {"A", "B", "C"}}});
  auto factorial = FullFactorial({2, 2});
  ASSERT_TRUE(factorial.ok());
  auto crossed = CrossWithLevels(coding, factorial->coded);
  ASSERT_TRUE(crossed.ok());
  // The 2FI model in fill and speed, every term crossed with the blender.
  const CategoricalModel model = Model(coding, "x1,x2,x3,x1x2,x1x3,x2x3,x1x2x3");
  ASSERT_EQ(model.columns.size(), 12u);
  auto e = EvaluateCategoricalDesign(model, *crossed, testing::CodedBox(2));
  ASSERT_TRUE(e.ok()) << e.status();
  const double numeric = 100;  // the 2^2 factorial for its 2FI model: X'X = 4 I
  const double categorical = 100 * std::pow(3.0, 2.0 / 3 - 1);
  EXPECT_NEAR(categorical, 69.336127, 1e-6);
  EXPECT_NEAR(e->d_efficiency, numeric * categorical / 100, 1e-9);
  EXPECT_EQ(e->runs, 12);
  EXPECT_EQ(e->residual_df, 0);
}

TEST(QbdCategoricalDesign, MomentsAverageOverTheBoxAndTheLevels) {
  // Columns 1, x1, x2[A], x2[B] (x2 of levels A, B, C coded (1,0), (0,1), (-1,-1)).
  const CategoricalModel model = Model(Coding({{"fill"}, {"blender", {"A", "B", "C"}}}), "x1,x2");
  auto b = CategoricalRegionMoments(model, testing::CodedBox(1));
  ASSERT_TRUE(b.ok()) << b.status();
  Eigen::MatrixXd expected(4, 4);
  expected << 1, 0, 0, 0, 0, 1.0 / 3, 0, 0, 0, 0, 2.0 / 3, 1.0 / 3, 0, 0, 1.0 / 3, 2.0 / 3;
  EXPECT_LT((*b - expected).cwiseAbs().maxCoeff(), 1e-15) << *b;
}

TEST(QbdCategoricalDesign, DOptimalFromCrossedCandidatesEstimatesTheModel) {
  const FactorCoding coding = Coding({{"fill"}, {"speed"}, {"blender", {"A", "B", "C"}}});
  auto grid = GridCandidates(testing::CodedBox(2), 3);
  ASSERT_TRUE(grid.ok());
  auto candidates = CrossWithLevels(coding, grid->coded);
  ASSERT_TRUE(candidates.ok());
  ASSERT_EQ(candidates->rows(), 27);
  // Quadratic in fill and speed plus the blender and its interactions with the main effects.
  const CategoricalModel model = Model(coding, "x1,x2,x3,x1x2,x1^2,x2^2,x1x3,x2x3");
  ASSERT_EQ(model.columns.size(), 12u);
  OptimalDesignOptions o;
  o.runs = 16;
  auto design = SelectOptimalDesign(CategoricalModelMatrix(model, *candidates), o);
  ASSERT_TRUE(design.ok()) << design.status();
  Eigen::MatrixXd points(o.runs, 3);
  for (int i = 0; i < o.runs; ++i) points.row(i) = candidates->row(design->candidate[i]);
  const Eigen::MatrixXd x = CategoricalModelMatrix(model, points);
  EXPECT_EQ(Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(x).rank(), 12);
  for (int level = 0; level < 3; ++level) {
    EXPECT_GE((points.col(2).array() == level).count(), 4) << "level " << level;
  }
}

}  // namespace
}  // namespace blendsim::qbd
