// Mixture designs and Scheffé fits: lattice and centroid point counts, L-pseudocomponents
// with implied bounds, process-factor crossing, Cornell's yarn elongation example (published
// coefficients and standard errors; R^2 and sums of squares from base R's lm(),
// reference/optimal_designs.R), the simplex moments against their closed form, and extreme
// vertices (McLean & Anderson's flare, the unconstrained simplex) as D-optimal candidates.
#include "blendsim/qbd/mixture_design.h"

#include <cmath>
#include <vector>

#include "blendsim/qbd/optimal_design.h"
#include "blendsim/qbd/random.h"
#include "gtest/gtest.h"

namespace blendsim::qbd {
namespace {

MixtureOptions Components(int q) {
  MixtureOptions o;
  for (int i = 0; i < q; ++i) o.components.push_back({"c" + std::to_string(i + 1), 0, 1});
  return o;
}

TEST(QbdMixtureDesign, LatticeAndCentroidPointCounts) {
  auto lattice = SimplexLattice(2, Components(3));
  ASSERT_TRUE(lattice.ok()) << lattice.status();
  EXPECT_EQ(lattice->num_runs(), 6);  // C(3 + 2 - 1, 2): 3 vertices, 3 binary blends
  int vertices = 0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(lattice->pseudo.row(i).sum(), 1, 1e-15);
    if (lattice->point_type[i] == MixturePointType::kVertex) ++vertices;
  }
  EXPECT_EQ(vertices, 3);
  auto centroid = SimplexCentroid(Components(3));
  ASSERT_TRUE(centroid.ok());
  EXPECT_EQ(centroid->num_runs(), 7);  // 2^3 - 1
  EXPECT_EQ(centroid->point_type.back(), MixturePointType::kCentroid);
  EXPECT_NEAR(centroid->pseudo(6, 0), 1.0 / 3, 1e-15);
  EXPECT_EQ(SimplexCentroid(Components(4))->num_runs(), 15);
  EXPECT_EQ(SimplexLattice(3, Components(4))->num_runs(), 20);  // C(6, 3)

  MixtureOptions augmented = Components(3);
  augmented.add_centroid = true;
  augmented.axial_check_points = true;
  augmented.process_factors = 2;
  auto crossed = SimplexLattice(2, augmented);
  ASSERT_TRUE(crossed.ok());
  EXPECT_EQ(crossed->num_runs(), (6 + 1 + 3) * 4);
  // The check blend halfway between the centroid and vertex 1: (4/6, 1/6, 1/6).
  const int check = 7 * 4;
  EXPECT_EQ(crossed->point_type[check], MixturePointType::kAxialCheck);
  EXPECT_NEAR(crossed->pseudo(check, 0), 4.0 / 6, 1e-15);
  EXPECT_NEAR(crossed->pseudo(check, 1), 1.0 / 6, 1e-15);
  // Each blend at the four process settings, first process factor fastest.
  EXPECT_EQ(crossed->process.row(0), Eigen::RowVector2d(-1, -1));
  EXPECT_EQ(crossed->process.row(1), Eigen::RowVector2d(1, -1));
  EXPECT_EQ(crossed->process.row(3), Eigen::RowVector2d(1, 1));
  EXPECT_EQ(crossed->mixture_point[3], 1);
  EXPECT_EQ(crossed->mixture_point[4], 2);
}

TEST(QbdMixtureDesign, LowerBoundsGiveLPseudocomponents) {
  // Cornell sec. 4.2: x'_i = (x_i - L_i) / (1 - sum L); here 1 - sum L = 0.6.
  MixtureOptions o = Components(3);
  o.components[0].lower = 0.2;
  o.components[1].lower = 0.1;
  o.components[2].lower = 0.1;
  auto d = SimplexLattice(2, o);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->actual.row(0), Eigen::RowVector3d(0.8, 0.1, 0.1));  // vertex 1
  for (int i = 0; i < d->num_runs(); ++i) {
    EXPECT_NEAR(d->actual.row(i).sum(), 1, 1e-15);
    EXPECT_GE(d->actual(i, 0), 0.2 - 1e-15);
  }
  auto pc = LPseudoComponents(o.components);
  ASSERT_TRUE(pc.ok());
  EXPECT_NEAR(pc->range, 0.6, 1e-15);
  EXPECT_TRUE(ActualToPseudo(d->actual, *pc).isApprox(d->pseudo, 1e-14));

  // Upper bounds that meet the L-simplex exactly are implied, not cutting: L = (0, .3, .3),
  // U = (1, .7, .7) leave x1 <= 0.4.
  std::vector<MixtureComponent> tight = {{"a", 0, 1}, {"b", 0.3, 0.7}, {"c", 0.3, 0.7}};
  auto implied = LPseudoComponents(tight);
  ASSERT_TRUE(implied.ok()) << implied.status();
  EXPECT_NEAR(implied->upper[0], 0.4, 1e-15);
  EXPECT_NEAR(implied->range, 0.4, 1e-15);
  // An implied lower bound: U2 + U3 = 0.9 forces x1 >= 0.1.
  std::vector<MixtureComponent> raised = {{"a", 0, 1}, {"b", 0, 0.45}, {"c", 0, 0.45}};
  auto r = LPseudoComponents(raised);
  ASSERT_FALSE(r.ok());  // ... and then U2 = 0.45 < 0 + 0.9 cuts the simplex
  EXPECT_NE(r.status().message().find("components[1] (b).upper = 0.45 cuts the"), std::string::npos)
      << r.status();

  std::vector<MixtureComponent> bad = {{"a", 0.6, 1}, {"b", 0.5, 1}};
  EXPECT_EQ(LPseudoComponents(bad).status().message(),
            "the lower bounds of the components sum to 1.1; they must sum to < 1");
  std::vector<MixtureComponent> inverted = {{"a", 0.5, 0.2}, {"b", 0, 1}};
  EXPECT_EQ(LPseudoComponents(inverted).status().message(),
            "components[0] (a).upper must be in (0.5, 1], got 0.2");
}

TEST(QbdMixtureDesign, ScheffeModelTerms) {
  EXPECT_EQ(ScheffeModel(3, ScheffeOrder::kLinear).size(), 3u);
  EXPECT_EQ(ScheffeModel(3, ScheffeOrder::kQuadratic).size(), 6u);
  const std::vector<Term> cubic = ScheffeModel(3, ScheffeOrder::kSpecialCubic);
  ASSERT_EQ(cubic.size(), 7u);
  EXPECT_EQ(MixtureTermName(cubic.back(), 3), "x1x2x3");
  const std::vector<Term> crossed = ScheffeModel(3, ScheffeOrder::kQuadratic, 1);
  ASSERT_EQ(crossed.size(), 12u);
  EXPECT_EQ(MixtureTermName(crossed[6], 3), "x1z1");
  EXPECT_EQ(MixtureTermName(crossed[11], 3), "x2x3z1");
  EXPECT_FALSE(ParseScheffeOrder("cubic").ok());
  EXPECT_EQ(*ParseScheffeOrder("Special-Cubic"), ScheffeOrder::kSpecialCubic);
}

// Cornell (2002), "Experiments with Mixtures", 3rd ed., sec. 2.7: yarn elongation of
// polyethylene (x1), polystyrene (x2) and polypropylene (x3) blends on the {3, 2} lattice with
// replicates (data as printed in the R package mixexp's documentation, ModelEff example).
TEST(QbdMixtureFit, CornellYarnElongationReproducesThePublishedModel) {
  Eigen::MatrixXd x(15, 3);
  x << 1, 0, 0, 1, 0, 0, .5, .5, 0, .5, .5, 0, .5, .5, 0, 0, 1, 0, 0, 1, 0, 0, .5, .5, 0, .5, .5, 0,
      .5, .5, 0, 0, 1, 0, 0, 1, .5, 0, .5, .5, 0, .5, .5, 0, .5;
  Eigen::VectorXd y(15);
  y << 11, 12.4, 15, 14.8, 16.1, 8.8, 10, 10, 9.7, 11.8, 16.8, 16, 17.7, 16.4, 16.6;
  auto fit = FitMixture(x, y, ScheffeModel(3, ScheffeOrder::kQuadratic), 3);
  ASSERT_TRUE(fit.ok()) << fit.status();
  // Published: y = 11.7 x1 + 9.4 x2 + 16.4 x3 + 19.0 x1x2 + 11.4 x1x3 - 9.6 x2x3, standard
  // errors 0.60 (linear) and 2.61 (binary).
  const double published[] = {11.7, 9.4, 16.4, 19.0, 11.4, -9.6};
  const char* names[] = {"x1", "x2", "x3", "x1x2", "x1x3", "x2x3"};
  for (int t = 0; t < 6; ++t) {
    const CoefficientRow* c = fit->FindCoefficient(names[t]);
    ASSERT_NE(c, nullptr) << names[t];
    EXPECT_NEAR(c->estimate, published[t], 1e-10) << names[t];
    EXPECT_NEAR(c->standard_error, t < 3 ? 0.60 : 2.61, 0.005) << names[t];
    // lm(): 0.603692342542495 and 2.608249022421552.
    EXPECT_NEAR(c->standard_error, t < 3 ? 0.603692342542495 : 2.608249022421552, 1e-10);
    EXPECT_EQ(std::isnan(c->p_value), t < 3) << "no test of b_i = 0 for linear blending";
  }
  EXPECT_NEAR(fit->FindCoefficient("x2x3")->p_value, 5.07051215383310e-03, 1e-12);
  // R^2 on the corrected total (Cornell, Design-Expert): 1 - 6.56 / 134.856.
  EXPECT_NEAR(fit->r_squared, 0.951355519962033, 1e-12);
  EXPECT_NEAR(fit->adj_r_squared, 0.92433080882983, 1e-12);
  const AnovaRow* model = fit->FindAnova("Model");
  ASSERT_NE(model, nullptr);
  EXPECT_EQ(model->df, 5);
  EXPECT_NEAR(model->sum_of_squares, 134.856 - 6.56, 1e-10);
  const AnovaRow* linear = fit->FindAnova("Linear Mixture");
  ASSERT_NE(linear, nullptr);
  EXPECT_EQ(linear->df, 2);
  EXPECT_NEAR(linear->sum_of_squares, 50.92, 1e-9);
  EXPECT_NEAR(fit->FindAnova("x1x2")->sum_of_squares, 38.6785714285714, 1e-9);
  EXPECT_EQ(fit->FindAnova("Residual")->df, 9);
  EXPECT_NEAR(fit->FindAnova("Residual")->sum_of_squares, 6.56, 1e-10);
  EXPECT_NEAR(PredictMixture(*fit, Eigen::Vector3d(0.5, 0, 0.5)), 16.9, 1e-10);
}

TEST(QbdMixtureFit, ProcessFactorCrossingRecoversTheCoefficients) {
  MixtureOptions o = Components(3);
  o.add_centroid = true;
  o.axial_check_points = true;
  o.process_factors = 1;
  auto d = SimplexLattice(2, o);
  ASSERT_TRUE(d.ok());
  const std::vector<Term> terms = ScheffeModel(3, ScheffeOrder::kQuadratic, 1);
  Eigen::VectorXd b(12);
  b << 10, 12, 8, 5, -3, 2, 1, -1, 0.5, 2, 0, -1.5;
  const Eigen::MatrixXd coords = d->ModelCoordinates();
  Eigen::VectorXd y = ModelMatrix(terms, coords) * b;
  // A little deterministic noise so the residual is not exactly zero.
  for (int i = 0; i < y.size(); ++i) y(i) += 1e-3 * std::sin(1.0 + i);
  auto fit = FitMixture(coords, y, terms, 3);
  ASSERT_TRUE(fit.ok()) << fit.status();
  for (int t = 0; t < 12; ++t) EXPECT_NEAR(fit->coefficients[t].estimate, b(t), 5e-3) << t;
  ASSERT_NE(fit->FindAnova("Linear Mixture x z1"), nullptr);
  EXPECT_EQ(fit->FindAnova("Linear Mixture x z1")->df, 3);
  EXPECT_FALSE(std::isnan(fit->FindCoefficient("x1z1")->p_value));

  std::vector<Term> incomplete = terms;
  incomplete.erase(incomplete.begin() + 7);  // x2z1
  auto refused = FitMixture(coords, y, incomplete, 3);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("x2z1 is missing"), std::string::npos)
      << refused.status();
}

TEST(QbdMixtureDesign, SimplexMomentsMatchTheDirichletClosedForm) {
  auto region = MixtureEvaluationRegion(ScheffeModel(3, ScheffeOrder::kQuadratic), 3, 0);
  ASSERT_TRUE(region.ok()) << region.status();
  // x uniform on the simplex, q = 3: E[x1^2] = 2! 2! / 4! = 1/6, E[x1 x2] = 2! / 4! = 1/12,
  // E[x1^2 x2^2] = 2! 2! 2! / 6! = 1/90.
  EXPECT_NEAR(region->moments(0, 0), 1.0 / 6, 1e-14);
  EXPECT_NEAR(region->moments(0, 1), 1.0 / 12, 1e-14);
  EXPECT_NEAR(region->moments(3, 3), 1.0 / 90, 1e-14);
  // The quadrature approximates them.
  const Eigen::MatrixXd mean =
      region->quadrature.transpose() * region->quadrature / region->quadrature.rows();
  EXPECT_NEAR(mean(0, 1), 1.0 / 12, 2e-3);
}

// McLean & Anderson (1966)'s flare: magnesium 0.40-0.60, sodium nitrate 0.10-0.50, strontium
// nitrate 0.10-0.50, binder 0.03-0.08. By the rule, by hand: with Mg free the others sum to
// 0.23..1.08 at their bounds, never within [0.40, 0.60]; with the binder free, Mg + Na + Sr is
// one of 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, never within [0.92, 0.97]; with Na free, Mg + Sr + B
// must be in [0.50, 0.90], which Sr = 0.1 gives for each Mg and B: Na = 1 - Mg - 0.1 - B, and
// Sr free by symmetry. Eight vertices, the published count and values; their mean, the
// published overall centroid, is (0.5, 0.2225, 0.2225, 0.055).
MixtureOptions Flare() {
  MixtureOptions o;
  o.components = {{"magnesium", 0.40, 0.60},
                  {"sodium_nitrate", 0.10, 0.50},
                  {"strontium_nitrate", 0.10, 0.50},
                  {"binder", 0.03, 0.08}};
  return o;
}

bool HasRow(const Eigen::MatrixXd& m, const std::vector<double>& row) {
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if ((m.row(i).transpose() - Eigen::Map<const Eigen::VectorXd>(row.data(), row.size()))
            .cwiseAbs()
            .maxCoeff() < 1e-12) {
      return true;
    }
  }
  return false;
}

TEST(QbdExtremeVertices, FlareHasMcLeanAndAndersonsEightVertices) {
  auto d = ExtremeVertices(Flare());
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->num_runs(), 8);
  const std::vector<std::vector<double>> vertices = {
      {0.40, 0.47, 0.10, 0.03}, {0.40, 0.42, 0.10, 0.08}, {0.60, 0.27, 0.10, 0.03},
      {0.60, 0.22, 0.10, 0.08}, {0.40, 0.10, 0.47, 0.03}, {0.40, 0.10, 0.42, 0.08},
      {0.60, 0.10, 0.27, 0.03}, {0.60, 0.10, 0.22, 0.08}};
  for (const auto& v : vertices) EXPECT_TRUE(HasRow(d->actual, v)) << v[0] << " " << v[1];
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(d->point_type[i], MixturePointType::kVertex);
    EXPECT_NEAR(d->pseudo.row(i).sum(), 1, 1e-12);  // L-pseudocomponents, range 1 - 0.63
  }
}

// The region is a combinatorial cube (faces Mg = 0.4, Mg = 0.6, B = 0.03, B = 0.08, Na = 0.1,
// Sr = 0.1): each vertex has three neighbours sharing two active bounds, 12 edges.
TEST(QbdExtremeVertices, FlareEdgeCentroidsAndOverallCentroid) {
  MixtureOptions o = Flare();
  o.add_centroid = true;
  auto d = ExtremeVertices(o, /*edge_centroids=*/true);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->num_runs(), 8 + 12 + 1);
  for (int i = 8; i < 20; ++i) EXPECT_EQ(d->point_type[i], MixturePointType::kEdgeCentroid);
  EXPECT_TRUE(HasRow(d->actual, {0.40, 0.445, 0.10, 0.055}));   // Mg and Sr low
  EXPECT_TRUE(HasRow(d->actual, {0.50, 0.37, 0.10, 0.03}));     // Sr and binder low
  EXPECT_TRUE(HasRow(d->actual, {0.40, 0.285, 0.285, 0.03}));   // Mg and binder low
  EXPECT_FALSE(HasRow(d->actual, {0.50, 0.345, 0.10, 0.055}));  // a face diagonal
  EXPECT_EQ(d->point_type[20], MixturePointType::kCentroid);
  EXPECT_TRUE(HasRow(d->actual, {0.5, 0.2225, 0.2225, 0.055}));
}

// Bounds 0..1 leave the whole simplex: the vertices are the q pure blends, and with the edge
// centroids and the centroid, q = 3 gives the simplex-centroid design.
TEST(QbdExtremeVertices, UnconstrainedBoundsGiveThePureBlends) {
  for (int q : {2, 3, 4, 6}) {
    auto d = ExtremeVertices(Components(q));
    ASSERT_TRUE(d.ok()) << d.status();
    ASSERT_EQ(d->num_runs(), q);
    for (int i = 0; i < q; ++i) {
      std::vector<double> pure(q, 0.0);
      pure[i] = 1;
      EXPECT_TRUE(HasRow(d->actual, pure)) << "q = " << q << ", component " << i;
    }
  }
  MixtureOptions o = Components(3);
  o.add_centroid = true;
  auto d = ExtremeVertices(o, true);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->num_runs(), 7);
  auto centroid = SimplexCentroid(Components(3));
  for (int i = 0; i < 7; ++i) {
    const Eigen::VectorXd row = centroid->actual.row(i).transpose();
    EXPECT_TRUE(HasRow(d->actual, std::vector<double>(row.data(), row.data() + 3)));
  }
}

TEST(QbdExtremeVertices, InconsistentBoundsNameTheComponentAndBound) {
  MixtureOptions o = Flare();
  o.components[1].upper = 0.05;  // below its lower bound 0.10
  EXPECT_EQ(ExtremeVertices(o).status().message(),
            "components[1] (sodium_nitrate).upper must be in (0.1, 1], got 0.05");
  o = Flare();
  o.components[0].lower = 0.9;
  o.components[0].upper = 0.95;
  EXPECT_EQ(ExtremeVertices(o).status().message(),
            "the lower bounds of the components sum to 1.13; they must sum to < 1");
  o = Flare();
  o.components[1].upper = 0.15;  // 0.6 + 0.15 + 0.15 + 0.08 = 0.98 < 1
  o.components[2].upper = 0.15;
  EXPECT_EQ(ExtremeVertices(o).status().message(),
            "the upper bounds of the components sum to 0.98 < 1: no mixture meets them");
  // The flare's upper bounds cut the L-simplex: simplex designs refuse it, extreme vertices not.
  EXPECT_FALSE(SimplexCentroid(Flare()).ok());
}

// Extreme vertices as candidates of the D-optimal exchange, in L-pseudocomponents. Closed
// form: for the linear Scheffé model the D-optimal q runs on the simplex are the q vertices
// (|X'X| = |X|^2 and |X| <= 1 for rows in the simplex, = 1 only for the vertices).
TEST(QbdExtremeVertices, AreCandidatesForTheDOptimalExchange) {
  MixtureOptions o = Components(4);
  o.add_centroid = true;
  auto candidates = ExtremeVertices(o, true);
  ASSERT_TRUE(candidates.ok()) << candidates.status();
  ASSERT_EQ(candidates->num_runs(), 4 + 6 + 1);
  OptimalDesignOptions opt;
  opt.runs = 4;
  opt.allow_repeats = false;
  const auto linear = ScheffeModel(4, ScheffeOrder::kLinear);
  auto d = SelectOptimalDesign(ModelMatrix(linear, candidates->pseudo), opt);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->candidate, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_NEAR(d->log_det, 0, 1e-12);

  // The flare's 21 points for the quadratic Scheffé model (10 terms), 14 runs: nonsingular
  // and at least as good as the 8 vertices with the 6 first edge centroids.
  MixtureOptions flare = Flare();
  flare.add_centroid = true;
  auto points = ExtremeVertices(flare, true);
  ASSERT_TRUE(points.ok()) << points.status();
  const Eigen::MatrixXd f = ModelMatrix(ScheffeModel(4, ScheffeOrder::kQuadratic), points->pseudo);
  opt.runs = 14;
  auto q = SelectOptimalDesign(f, opt);
  ASSERT_TRUE(q.ok()) << q.status();
  const Eigen::MatrixXd first = f.topRows(14);
  const double first_log_det = std::log((first.transpose() * first).determinant());
  EXPECT_GE(q->log_det, first_log_det - 1e-9);
  EXPECT_TRUE(std::isfinite(q->log_det));
}

// Snee's face centroids of the flare region, a combinatorial cube: its six 2-faces are the
// squares Mg = 0.4, Mg = 0.6, Na = 0.1, Sr = 0.1, B = 0.03, B = 0.08 (Na and Sr never reach
// their upper bounds 0.5 at a vertex). Each centroid is the mean of its face's four vertices
// (the vertices above), by hand: Mg = 0.4: (0.4, (0.47 + 0.42 + 0.1 + 0.1) / 4, ..).
TEST(QbdExtremeVertices, FlareFaceCentroidsLieOnTheirFaceOnly) {
  auto d = ExtremeVertices(Flare(), /*edge_centroids=*/false, /*max_face_dimension=*/2);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->num_runs(), 8 + 6);
  const std::vector<std::vector<double>> faces = {
      {0.4, 0.2725, 0.2725, 0.055}, {0.6, 0.1725, 0.1725, 0.055}, {0.5, 0.1, 0.345, 0.055},
      {0.5, 0.345, 0.1, 0.055},     {0.5, 0.235, 0.235, 0.03},    {0.5, 0.21, 0.21, 0.08}};
  for (const auto& f : faces)
    EXPECT_TRUE(HasRow(d->actual.bottomRows(6), f)) << f[0] << " " << f[3];
  const std::vector<double> lower = {0.40, 0.10, 0.10, 0.03};
  const std::vector<double> upper = {0.60, 0.47, 0.47, 0.08};  // implied: 1 - 0.4 - 0.1 - 0.03
  for (int i = 8; i < 14; ++i) {
    EXPECT_EQ(d->point_type[i], MixturePointType::kFaceCentroid);
    EXPECT_STREQ(MixturePointTypeName(d->point_type[i]), "face");
    EXPECT_NEAR(d->actual.row(i).sum(), 1, 1e-12);
    int on_bounds = 0;
    for (int j = 0; j < 4; ++j) {
      EXPECT_GE(d->actual(i, j), lower[j] - 1e-12);
      EXPECT_LE(d->actual(i, j), upper[j] + 1e-12);
      on_bounds += std::abs(d->actual(i, j) - lower[j]) < 1e-12 ? 1 : 0;
      on_bounds += std::abs(d->actual(i, j) - upper[j]) < 1e-12 ? 1 : 0;
    }
    EXPECT_EQ(on_bounds, 1) << "a 2-face of a 3-dimensional region lies on one bound plane";
  }
  // With edges and the centroid: 8 + 12 + 6 + 1 points.
  MixtureOptions o = Flare();
  o.add_centroid = true;
  auto all = ExtremeVertices(o, true, 2);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->num_runs(), 27);
  EXPECT_EQ(all->point_type.back(), MixturePointType::kCentroid);
}

// On the whole simplex the d-faces are the C(q, d + 1) sub-simplices, centroids 1 / (d + 1) on
// d + 1 components: q = 5 has 10 triangles and 5 tetrahedra.
TEST(QbdExtremeVertices, SimplexFacesAreItsSubSimplices) {
  auto d = ExtremeVertices(Components(5), false, 3);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->num_runs(), 5 + 10 + 5);
  for (int i = 5; i < 15; ++i) EXPECT_NEAR(d->actual.row(i).maxCoeff(), 1.0 / 3, 1e-12);
  for (int i = 15; i < 20; ++i) {
    EXPECT_NEAR(d->actual.row(i).maxCoeff(), 0.25, 1e-12);
    EXPECT_NEAR(d->actual.row(i).minCoeff(), 0, 1e-12);
  }
  EXPECT_EQ(ExtremeVertices(Components(4), false, 2)->num_runs(), 4 + 4);
  const absl::Status too_high = ExtremeVertices(Components(4), false, 3).status();
  EXPECT_EQ(too_high.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_high.message().find("need at least 5 components, got 4"), std::string::npos);
}

// Hand expansion, L = (0.1, 0.2, 0.2), R = 0.5, x'_i = 2 (x_i - L_i):
// 10 x1' + 20 x2' + 30 x3' + 40 x1'x2' = 20 x1 + 40 x2 + 60 x3 - 22 + 160 x1x2 - 32 x1 - 16 x2
// + 3.2; the constant -18.8 times (x1 + x2 + x3): -30.8 x1 + 5.2 x2 + 41.2 x3 + 160 x1x2.
// 100 x1'x2'x3' = 800 (x1 - 0.1)(x2 - 0.2)(x3 - 0.2) = 800 x1x2x3 - 160 x1x2 - 160 x1x3
// - 80 x2x3 + 32 x1 + 16 x2 + 16 x3 - 3.2 -> 28.8 x1 + 12.8 x2 + 12.8 x3 + the products.
TEST(QbdMixtureEquation, ActualComponentsByHandWithLowerBounds) {
  MixtureOptions o;
  o.components = {{"a", 0.1, 1}, {"b", 0.2, 1}, {"c", 0.2, 1}};
  auto pc = LPseudoComponents(o.components);
  ASSERT_TRUE(pc.ok()) << pc.status();
  const std::vector<Term> quadratic = {Term{{1, 0, 0}}, Term{{0, 1, 0}}, Term{{0, 0, 1}},
                                       Term{{1, 1, 0}}};
  const auto eq = ActualComponentEquation(quadratic, Eigen::Vector4d(10, 20, 30, 40), 3, *pc);
  ASSERT_EQ(eq.size(), 4u);
  const std::vector<std::pair<std::vector<int>, double>> expected = {
      {{1, 0, 0}, -30.8}, {{0, 1, 0}, 5.2}, {{0, 0, 1}, 41.2}, {{1, 1, 0}, 160}};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(eq[i].term.powers, expected[i].first);
    EXPECT_NEAR(eq[i].coefficient, expected[i].second, 1e-12);
  }
  const auto cubic =
      ActualComponentEquation({Term{{1, 1, 1}}}, Eigen::VectorXd::Constant(1, 100), 3, *pc);
  const std::vector<std::pair<std::vector<int>, double>> cubic_expected = {
      {{1, 0, 0}, 28.8}, {{0, 1, 0}, 12.8}, {{0, 0, 1}, 12.8}, {{1, 1, 0}, -160},
      {{1, 0, 1}, -160}, {{0, 1, 1}, -80},  {{1, 1, 1}, 800}};
  ASSERT_EQ(cubic.size(), cubic_expected.size());
  for (size_t i = 0; i < cubic.size(); ++i) {
    EXPECT_EQ(cubic[i].term.powers, cubic_expected[i].first);
    EXPECT_NEAR(cubic[i].coefficient, cubic_expected[i].second, 1e-12);
  }
  // Amounts in grams of a 50 g batch: a_i = 50 x_i, a degree-m coefficient divided by 50^m.
  const auto grams =
      ActualComponentEquation(quadratic, Eigen::Vector4d(10, 20, 30, 40), 3, *pc, 50);
  EXPECT_NEAR(grams[0].coefficient, -30.8 / 50, 1e-14);
  EXPECT_NEAR(grams[3].coefficient, 160.0 / 2500, 1e-14);
}

// The pseudocomponent and actual-component forms predict alike at random points of the region
// (special cubic with two process factors crossed, random coefficients).
TEST(QbdMixtureEquation, PseudoAndActualFormsAgreeInsideTheRegion) {
  MixtureOptions o;
  o.components = {{"a", 0.05, 1}, {"b", 0.3, 1}, {"c", 0.0, 1}, {"d", 0.12, 1}};
  auto pc = LPseudoComponents(o.components);
  ASSERT_TRUE(pc.ok()) << pc.status();
  const std::vector<Term> terms = ScheffeModel(4, ScheffeOrder::kSpecialCubic, 2);
  Rng rng = MakeRng(11);
  Eigen::VectorXd b(terms.size());
  for (Eigen::Index t = 0; t < b.size(); ++t) b(t) = 20 * UniformUnit(rng) - 10;
  const auto actual = ActualComponentEquation(terms, b, 4, *pc);
  const auto grams = ActualComponentEquation(terms, b, 4, *pc, 250);
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd x(4);
    for (int i = 0; i < 4; ++i) x(i) = -std::log(1 - UniformUnit(rng));
    x /= x.sum();  // pseudocomponents, uniform on the simplex
    Eigen::VectorXd point(6), actual_point(6);
    point << x, 2 * UniformUnit(rng) - 1, 2 * UniformUnit(rng) - 1;
    actual_point = point;
    actual_point.head(4) = PseudoToActual(x.transpose(), *pc).row(0).transpose();
    const double y = ModelRow(terms, point).dot(b);
    EXPECT_NEAR(EvaluateMonomials(actual, actual_point), y, 1e-12 * std::max(1.0, std::abs(y)));
    actual_point.head(4) *= 250;
    EXPECT_NEAR(EvaluateMonomials(grams, actual_point), y, 1e-12 * std::max(1.0, std::abs(y)));
  }
  for (const MixtureMonomial& m : actual) {
    int order = 0;
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(m.term.powers[i], 1) << "a special cubic stays products of distinct components";
      order += m.term.powers[i];
    }
    EXPECT_GE(order, 1) << "no intercept";
  }
}

// Uniform draws on the whole simplex (bounds 0..1): every proposal accepted, and the moments
// of Dirichlet(1, 1, 1): E[x_i] = 1/3, E[x_i^2] = 2! 2! / 4! = 1/6, within 5 standard errors.
TEST(QbdMixtureRegionSample, WholeSimplexHasTheDirichletMoments) {
  auto s = SampleMixtureRegion(Components(3).components, 20000, 5);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->method, "rejection from the L-simplex");
  EXPECT_DOUBLE_EQ(s->acceptance, 1.0);
  const Eigen::VectorXd x1 = s->fractions.col(0);
  const double se = std::sqrt((1.0 / 6 - 1.0 / 9) / 20000);
  EXPECT_NEAR(x1.mean(), 1.0 / 3, 5 * se);
  EXPECT_NEAR(x1.array().square().mean(), 1.0 / 6, 5 * std::sqrt((1.0 / 15 - 1.0 / 36) / 20000));
  EXPECT_TRUE(((s->fractions.rowwise().sum().array() - 1).abs() < 1e-12).all());
}

// The flare: every draw inside the implied bounds and summing to 1; the acceptance is the
// region's share of the L-simplex, P(x'_Mg <= a, x'_B <= b) for Dirichlet(1, 1, 1, 1) with
// a = 0.2 / 0.37, b = 0.05 / 0.37 (the nitrates' bounds do not cut): 1 - (1 - a)^3 - (1 - b)^3
// + (1 - a - b)^3 = 0.29020.
TEST(QbdMixtureRegionSample, FlareDrawsMeetEveryBound) {
  auto s = SampleMixtureRegion(Flare().components, 20000, 1);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->method, "rejection from the L-simplex");
  const double a = 0.2 / 0.37, b = 0.05 / 0.37;
  EXPECT_NEAR(s->acceptance, 1 - std::pow(1 - a, 3) - std::pow(1 - b, 3) + std::pow(1 - a - b, 3),
              0.01);
  const std::vector<double> lower = {0.40, 0.10, 0.10, 0.03}, upper = {0.60, 0.47, 0.47, 0.08};
  for (Eigen::Index i = 0; i < s->fractions.rows(); ++i) {
    ASSERT_NEAR(s->fractions.row(i).sum(), 1, 1e-12);
    for (int j = 0; j < 4; ++j) {
      ASSERT_GE(s->fractions(i, j), lower[j] - 1e-12) << i;
      ASSERT_LE(s->fractions(i, j), upper[j] + 1e-12) << i;
    }
  }
  // The region is symmetric in the two nitrates: their means agree.
  EXPECT_NEAR(s->fractions.col(1).mean(), s->fractions.col(2).mean(), 0.003);
  auto again = SampleMixtureRegion(Flare().components, 20000, 1);
  EXPECT_EQ(again->fractions, s->fractions) << "a seed gives the same draws";
}

// Nine minor components in [0, 0.01] and the tenth in [0.91, 1]: the region is the cube
// [0, 0.01]^9 (x10 = 1 - the rest is always in its bounds), 9! / 9^9 = 0.09 % of the
// L-simplex, so rejection gives up and hit-and-run draws it: x_i uniform on [0, 0.01], mean
// 0.005, variance 1e-4 / 12, median 0.005.
TEST(QbdMixtureRegionSample, ThinRegionFallsBackToHitAndRun) {
  std::vector<MixtureComponent> c(9, MixtureComponent{"minor", 0, 0.01});
  c.push_back({"major", 0.91, 1});
  auto s = SampleMixtureRegion(c, 20000, 3);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->method, "hit-and-run");
  EXPECT_TRUE((s->fractions.array() >= -1e-15).all());
  EXPECT_TRUE((s->fractions.leftCols(9).array() <= 0.01 + 1e-15).all());
  EXPECT_TRUE(((s->fractions.rowwise().sum().array() - 1).abs() < 1e-12).all());
  for (int j = 0; j < 9; ++j) {
    const Eigen::VectorXd x = s->fractions.col(j);
    EXPECT_NEAR(x.mean(), 0.005, 2.5e-4) << j;
    EXPECT_NEAR((x.array() - x.mean()).square().mean(), 1e-4 / 12, 8e-7) << j;
    EXPECT_NEAR((x.array() < 0.005).cast<double>().mean(), 0.5, 0.05) << j;
  }
}

}  // namespace
}  // namespace blendsim::qbd
