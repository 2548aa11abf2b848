// Evaluation of a design for a model before any run is made: efficiencies, VIFs, the power of
// each term's t test and the fraction-of-design-space (FDS) curve of the scaled prediction
// variance.
//
// Definitions (X the N x p model matrix of the design, d(x) = f(x)' (X'X)^-1 f(x);
// docs/qbd.md "Optimal and mixture designs"):
// - D-efficiency = 100 |X'X|^(1/p) / N (coded [-1, 1] factors; 100 % for an orthogonal design
//   with X'X = N I, e.g. the 2^k factorial for a first-order model).
// - A-efficiency = 100 p / trace(N (X'X)^-1).
// - Scaled prediction variance SPV(x) = N d(x); the I criterion is its mean over the region,
//   N trace((X'X)^-1 B) with the moments matrix B; G-efficiency = 100 p / max SPV over the
//   region's evaluation points (Atkinson, Donev & Tobias 2007, "Optimum Experimental Designs").
// - VIF_j = [(X'X)^-1]_jj sum_i (x_ij - mean_j)^2 (models with an intercept; NaN otherwise).
// - Power of term j at signal-to-noise ratio delta / sigma: the coefficient that moves the
//   response by delta over the term's range on the region (b_j = delta / range_j: delta / 2 for
//   x1 or x1x2 on [-1, 1], delta for x1^2), noncentrality lambda = (b_j / sigma)^2 / c_jj,
//   power = P(F'(1, N - p, lambda) > F(1 - alpha; 1, N - p)), the two-sided t test at alpha
//   (Boost.Math non_central_f). NaN when N = p (no residual df).
// - FDS: the SPV at the evaluation points of a uniform quadrature of the region, sorted; the
//   value at fraction f is the f-quantile (Zahran, Anderson-Cook & Myers 2003).
// Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_DESIGN_EVALUATION_H_
#define BLENDSIM_QBD_DESIGN_EVALUATION_H_

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/statusor.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/optimal_design.h"
#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

struct EvaluationOptions {
  double signal_to_noise = 2;  // delta / sigma, > 0 (Design-Expert's default 2)
  double alpha = 0.05;         // significance level of each term's test, in (0, 1)
  int fds_fractions = 21;      // FDS curve at fractions 0, 1/(n-1), ..., 1; 2..1001
};

struct TermEvaluation {
  std::string term;
  double variance = 0;       // c_jj = [(X'X)^-1]_jj, Var(b_j) / sigma^2
  double vif = 0;            // NaN for the intercept and for models without one
  double range = 0;          // max - min of the term's column over the region points
  double noncentrality = 0;  // lambda at options.signal_to_noise
  double power = 0;          // NaN for the intercept, a zero range or no residual df
};

struct FdsPoint {
  double fraction = 0;  // of the region
  double spv = 0;       // SPV not exceeded on that fraction
};

struct DesignEvaluation {
  int runs = 0;         // N
  int parameters = 0;   // p
  int residual_df = 0;  // N - p
  double log_det = 0;   // ln |X'X|
  double d_efficiency = 0;
  double a_efficiency = 0;
  double i_criterion = 0;  // mean SPV over the region
  double max_spv = 0;      // over the region points
  double g_efficiency = 0;
  double signal_to_noise = 0;
  double alpha = 0;
  std::vector<TermEvaluation> terms;
  std::vector<FdsPoint> fds;
};

// The general form: `design_rows` (N x p) the design's model matrix, `region_rows` the model
// rows at points spanning the region (the max SPV, G-efficiency and term ranges are taken over
// them), `quadrature_rows` at the points of a uniform quadrature of the region (FDS) and
// `moments` the region's B. `names` label the p columns; `has_intercept` says column 0 is the
// intercept. FailedPrecondition when the design cannot estimate the model.
absl::StatusOr<DesignEvaluation> EvaluateModelMatrix(
    const Eigen::MatrixXd& design_rows, const std::vector<std::string>& names, bool has_intercept,
    const Eigen::MatrixXd& region_rows, const Eigen::MatrixXd& quadrature_rows,
    const Eigen::MatrixXd& moments, const EvaluationOptions& options = {});

// A design in coded units over a box region: region points = the 5-level grid of the region
// (corners, edge midpoints and quarter points, those inside the constraints) and the design's
// own runs; quadrature = RegionQuadraturePoints; moments = RegionMoments.
absl::StatusOr<DesignEvaluation> EvaluateDesign(const Eigen::MatrixXd& coded,
                                                const std::vector<Term>& terms,
                                                const DesignRegion& region,
                                                const EvaluationOptions& options = {});

// A design with categorical factors over numeric_region x every level combination:
// `points` per factor (CrossWithLevels' form: coded value or level index); region points =
// EvaluateDesign's grid crossed with the levels, and the runs; quadrature =
// RegionQuadraturePoints crossed with the levels; moments = CategoricalRegionMoments.
absl::StatusOr<DesignEvaluation> EvaluateCategoricalDesign(const CategoricalModel& model,
                                                           const Eigen::MatrixXd& points,
                                                           const DesignRegion& numeric_region,
                                                           const EvaluationOptions& options = {});

// Power of a two-sided 1-df t test (as an F(1, df) test) with noncentrality lambda.
double TermTestPower(double noncentrality, int residual_df, double alpha);

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_DESIGN_EVALUATION_H_
