// Design-Expert's "Fit Summary": the full polynomial models linear, 2FI, quadratic and cubic
// compared in order, to choose the model order before reducing it.
//
// For each order (all terms of that order and below, in coded units):
// - sequential (Type I) SS = residual SS of the previous order - residual SS of this one, with
//   df = the rank added; F = (SS / df) / (residual MS of this order), the denominator of
//   Design-Expert and of R's anova(smaller, larger);
// - lack of fit against pure error (replicated points) where both have df > 0;
// - std. dev., R^2, adjusted R^2, PRESS and predicted R^2 of the order's model;
// - aliased when the design cannot estimate every term (rank < terms; a 3-level design's
//   cubic): its SS, df and statistics then use the estimable columns only (as R's lm does).
// Suggested model: the highest order that is not aliased, whose sequential p < alpha and
// whose lack of fit is not significant (p >= lack_of_fit_alpha, or no test); none (the mean)
// if no order qualifies. Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_FIT_SUMMARY_H_
#define BLENDSIM_QBD_FIT_SUMMARY_H_

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/statusor.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

struct OrderSummary {
  std::string name;         // "Linear", "2FI", "Quadratic", "Cubic"
  std::vector<Term> terms;  // intercept first
  int rank = 0;             // estimable columns
  bool aliased = false;     // rank < terms.size()
  double residual_ss = 0;
  int residual_df = 0;       // n - rank
  double sequential_ss = 0;  // vs the previous order (the mean for Linear)
  int sequential_df = 0;
  double sequential_f = 0, sequential_p = 0;  // NaN when residual_df == 0
  double lack_of_fit_ss = 0;
  int lack_of_fit_df = 0;
  double lack_of_fit_f = 0, lack_of_fit_p = 0;  // NaN when no test (df 0 or no replicates)
  double std_dev = 0, r_squared = 0, adj_r_squared = 0;
  double press = 0, pred_r_squared = 0;  // NaN when some leverage is 1
};

struct FitSummary {
  int num_runs = 0;
  double mean_vs_total_ss = 0;  // n ybar^2, 1 df
  double total_ss = 0;          // sum y^2, n df (uncorrected)
  double corrected_total_ss = 0;
  double pure_error_ss = 0;
  int pure_error_df = 0;
  std::vector<OrderSummary> orders;  // Linear, 2FI, Quadratic, Cubic (up to max_order)
  int suggested = -1;                // index into orders; -1: none qualifies (the mean)
};

struct FitSummaryOptions {
  int max_order = 3;                // 1..3: linear .. cubic
  double alpha = 0.05;              // sequential F test
  double lack_of_fit_alpha = 0.05;  // lack of fit is significant below this
};

// coded: n x k design in coded units; y: n responses. InvalidArgument for mismatched sizes,
// fewer runs than 2 or non-finite data.
absl::StatusOr<FitSummary> SummarizeFit(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y,
                                        const FitSummaryOptions& options = {});

// With categorical factors: `coordinates` the effect-coded runs, the orders over coding's
// factors without a categorical factor's powers (which do not exist), each term expanded into
// its columns (ExpandModel); an order that adds no term is left out (with every factor
// categorical the quadratic is the 2FI model). Aliased: rank < the order's columns.
absl::StatusOr<FitSummary> SummarizeCategoricalFit(const Eigen::MatrixXd& coordinates,
                                                   const Eigen::VectorXd& y,
                                                   const FactorCoding& coding,
                                                   const FitSummaryOptions& options = {});

// All terms of order <= `order` in k factors, intercept first, then by order as ParseModel
// lists them (x1.., x1x2.., x1^2..; cubic: x1x2x3.., x1^2x2.., x1^3..).
std::vector<Term> FullPolynomial(int num_factors, int order);

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_FIT_SUMMARY_H_
