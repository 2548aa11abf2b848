#include "blendsim/qbd/design_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/non_central_f.hpp>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::VectorXd Spv(const Eigen::MatrixXd& rows, const Eigen::MatrixXd& inverse, double n) {
  return n * ((rows * inverse).array() * rows.array()).rowwise().sum();
}

// The region points of EvaluateDesign: five levels per factor while that stays within
// kMaxCandidates, else three, else two.
absl::StatusOr<CandidateSet> RegionGrid(const DesignRegion& region) {
  int levels = 5;
  while (levels > 2 && std::pow(static_cast<double>(levels), region.num_factors()) > kMaxCandidates)
    levels -= 2;
  if (levels < 2) levels = 2;
  return GridCandidates(region, levels);
}

}  // namespace

double TermTestPower(double noncentrality, int residual_df, double alpha) {
  if (residual_df < 1 || !(noncentrality >= 0) || !std::isfinite(noncentrality)) return kNaN;
  const double df2 = residual_df;
  const double critical = boost::math::quantile(
      boost::math::complement(boost::math::fisher_f_distribution<double>(1.0, df2), alpha));
  if (noncentrality == 0) return alpha;
  return boost::math::cdf(boost::math::complement(
      boost::math::non_central_f_distribution<double>(1.0, df2, noncentrality), critical));
}

absl::StatusOr<DesignEvaluation> EvaluateModelMatrix(
    const Eigen::MatrixXd& design_rows, const std::vector<std::string>& names, bool has_intercept,
    const Eigen::MatrixXd& region_rows, const Eigen::MatrixXd& quadrature_rows,
    const Eigen::MatrixXd& moments, const EvaluationOptions& options) {
  const int n = static_cast<int>(design_rows.rows());
  const int p = static_cast<int>(design_rows.cols());
  if (!(options.signal_to_noise > 0) || !std::isfinite(options.signal_to_noise)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--signal-to-noise must be > 0, got ", options.signal_to_noise));
  }
  if (!(options.alpha > 0 && options.alpha < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--alpha must be in (0, 1), got ", options.alpha));
  }
  if (options.fds_fractions < 2 || options.fds_fractions > 1001) {
    return absl::InvalidArgumentError(
        absl::StrCat("fds_fractions must be in [2, 1001], got ", options.fds_fractions));
  }
  if (static_cast<int>(names.size()) != p || region_rows.cols() != p ||
      quadrature_rows.cols() != p || moments.rows() != p || moments.cols() != p ||
      region_rows.rows() == 0 || quadrature_rows.rows() == 0) {
    return absl::InvalidArgumentError("design evaluation: matrix sizes do not match the model");
  }
  if (n < p) {
    return absl::FailedPreconditionError(absl::StrCat(
        "the design has ", n, " runs for ", p, " model terms: it cannot estimate the model"));
  }
  const Eigen::MatrixXd info = design_rows.transpose() * design_rows;
  Eigen::LLT<Eigen::MatrixXd> llt(info);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design_rows);
  if (llt.info() != Eigen::Success || qr.rank() < p) {
    return absl::FailedPreconditionError(
        absl::StrCat("the design cannot estimate the model: its model matrix has rank ", qr.rank(),
                     " of ", p, " terms"));
  }
  const Eigen::MatrixXd inverse = llt.solve(Eigen::MatrixXd::Identity(p, p));
  DesignEvaluation e;
  e.runs = n;
  e.parameters = p;
  e.residual_df = n - p;
  e.signal_to_noise = options.signal_to_noise;
  e.alpha = options.alpha;
  e.log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  e.d_efficiency = 100.0 * std::exp(e.log_det / p) / n;
  e.a_efficiency = 100.0 * p / (n * inverse.trace());
  e.i_criterion = n * (inverse.array() * moments.array()).sum();
  const Eigen::VectorXd region_spv = Spv(region_rows, inverse, n);
  e.max_spv = region_spv.maxCoeff();
  e.g_efficiency = 100.0 * p / e.max_spv;

  for (int j = 0; j < p; ++j) {
    TermEvaluation t;
    t.term = names[j];
    t.variance = inverse(j, j);
    const bool intercept = has_intercept && j == 0;
    t.vif = kNaN;
    if (has_intercept && !intercept) {
      t.vif =
          inverse(j, j) * (design_rows.col(j).array() - design_rows.col(j).mean()).square().sum();
    }
    t.range = region_rows.col(j).maxCoeff() - region_rows.col(j).minCoeff();
    t.noncentrality = kNaN;
    t.power = kNaN;
    if (!intercept && t.range > 1e-12) {
      const double b = options.signal_to_noise / t.range;  // in units of sigma
      t.noncentrality = b * b / t.variance;
      t.power = TermTestPower(t.noncentrality, e.residual_df, options.alpha);
    }
    e.terms.push_back(t);
  }

  Eigen::VectorXd spv = Spv(quadrature_rows, inverse, n);
  std::sort(spv.data(), spv.data() + spv.size());
  const int m = static_cast<int>(spv.size());
  for (int i = 0; i < options.fds_fractions; ++i) {
    const double fraction = static_cast<double>(i) / (options.fds_fractions - 1);
    // Linear interpolation between order statistics (R's quantile type 7).
    const double h = fraction * (m - 1);
    const int lo = static_cast<int>(std::floor(h));
    const int hi = std::min(lo + 1, m - 1);
    e.fds.push_back({fraction, spv(lo) + (h - lo) * (spv(hi) - spv(lo))});
  }
  return e;
}

absl::StatusOr<DesignEvaluation> EvaluateDesign(const Eigen::MatrixXd& coded,
                                                const std::vector<Term>& terms,
                                                const DesignRegion& region,
                                                const EvaluationOptions& options) {
  BLENDSIM_RETURN_IF_ERROR(ValidateRegion(region));
  if (coded.cols() != region.num_factors()) {
    return absl::InvalidArgumentError(
        absl::StrCat("design has ", coded.cols(), " factors, region ", region.num_factors()));
  }
  if (terms.empty() || terms[0].Order() != 0) {
    return absl::InvalidArgumentError("model: terms[0] must be the intercept");
  }
  const int k = region.num_factors();
  BLENDSIM_ASSIGN_OR_RETURN(CandidateSet grid, RegionGrid(region));
  Eigen::MatrixXd points(grid.coded.rows() + coded.rows(), k);
  points << grid.coded, coded;
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd quadrature, RegionQuadraturePoints(region));
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd moments, RegionMoments(terms, region));
  std::vector<std::string> names;
  for (const Term& t : terms) names.push_back(TermName(t));
  return EvaluateModelMatrix(ModelMatrix(terms, coded), names, /*has_intercept=*/true,
                             ModelMatrix(terms, points), ModelMatrix(terms, quadrature), moments,
                             options);
}

absl::StatusOr<DesignEvaluation> EvaluateCategoricalDesign(const CategoricalModel& model,
                                                           const Eigen::MatrixXd& points,
                                                           const DesignRegion& numeric_region,
                                                           const EvaluationOptions& options) {
  const FactorCoding& coding = model.coding;
  if (points.cols() != static_cast<Eigen::Index>(coding.factors.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("design has ", points.cols(), " factors, the model ", coding.factors.size()));
  }
  BLENDSIM_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> combinations,
                            LevelCombinations(coding));
  // The numeric region's grid and quadrature (one empty point without numeric factors).
  Eigen::MatrixXd grid(1, 0), quadrature(1, 0);
  if (coding.num_numeric > 0) {
    BLENDSIM_RETURN_IF_ERROR(ValidateRegion(numeric_region));
    BLENDSIM_ASSIGN_OR_RETURN(CandidateSet g, RegionGrid(numeric_region));
    grid = g.coded;
    const int max_points =
        std::max(1 << coding.num_numeric, kMaxCandidates / static_cast<int>(combinations.size()));
    BLENDSIM_ASSIGN_OR_RETURN(quadrature, RegionQuadraturePoints(numeric_region, max_points));
  }
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd crossed_grid, CrossWithLevels(coding, grid));
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd crossed_quadrature,
                            CrossWithLevels(coding, quadrature));
  Eigen::MatrixXd region_points(crossed_grid.rows() + points.rows(), points.cols());
  region_points << crossed_grid, points;
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd moments,
                            CategoricalRegionMoments(model, numeric_region));
  return EvaluateModelMatrix(CategoricalModelMatrix(model, points), model.column_names,
                             /*has_intercept=*/true, CategoricalModelMatrix(model, region_points),
                             CategoricalModelMatrix(model, crossed_quadrature), moments, options);
}

}  // namespace blendsim::qbd
