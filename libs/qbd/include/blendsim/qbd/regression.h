// Ordinary least squares on an explicit model matrix, by column-equilibrated, column-pivoted
// Householder QR (never the normal equations). The building block of the response-surface
// fits and the validation regression; checked against NIST StRD certified values.
// Pure functions, no state; thread-safe.
#ifndef BLENDSIM_QBD_REGRESSION_H_
#define BLENDSIM_QBD_REGRESSION_H_

#include <Eigen/Dense>

#include "absl/status/statusor.h"

namespace blendsim::qbd {

struct OlsFit {
  int num_observations = 0;   // n
  int num_parameters = 0;     // p, columns of the model matrix
  bool has_intercept = true;  // whether the corrected (about the mean) total SS is used

  Eigen::VectorXd coefficients;         // b, length p
  Eigen::VectorXd standard_errors;      // sqrt(diag(s^2 (X'X)^-1))
  Eigen::MatrixXd unscaled_covariance;  // (X'X)^-1, p x p; covariance of b = s^2 times this
  Eigen::VectorXd fitted;               // X b
  Eigen::VectorXd residuals;            // y - X b
  Eigen::VectorXd leverage;             // diagonal of the hat matrix X (X'X)^-1 X'

  double residual_ss = 0;    // sum of squared residuals
  int residual_df = 0;       // n - p
  double residual_ms = 0;    // s^2 = residual_ss / residual_df (NaN when residual_df == 0)
  double residual_sd = 0;    // s
  double total_ss = 0;       // sum (y - mean)^2 with an intercept, sum y^2 without
  double regression_ss = 0;  // total_ss - residual_ss
  int regression_df = 0;     // p - 1 with an intercept, p without
  double r_squared = 0;
  double adj_r_squared = 0;
  double f_value = 0;  // (regression_ss / regression_df) / s^2
  double p_value = 0;  // upper tail of F(regression_df, residual_df)
};

// Fits y = X b + e. `x` is n x p (include a column of ones for an intercept and say so with
// has_intercept; it only decides how total SS and R^2 are formed). Errors: InvalidArgument
// for mismatched sizes, n < p or non-finite data; FailedPrecondition when X is rank deficient.
absl::StatusOr<OlsFit> FitOls(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                              bool has_intercept = true);

// Variance inflation factors of a model whose column 0 of `x` is the intercept:
// VIF_j = [(X'X)^-1]_jj sum_i (x_ij - mean_j)^2, which equals 1 / (1 - R_j^2) with R_j^2 from
// regressing column j on the others (the lower block of (X'X)^-1 is the inverse of the
// centred cross-product matrix). NaN for column 0. `fit` is FitOls(x, ...).
Eigen::VectorXd VarianceInflation(const Eigen::MatrixXd& x, const OlsFit& fit);

// PRESS = sum_i (e_i / (1 - h_ii))^2, the leave-one-out prediction error sum of squares; NaN
// when a run has leverage 1 (1 - h < 1e-12).
double PredictedResidualSs(const OlsFit& fit);

// Quantiles and tails from Boost.Math (students_t, fisher_f, normal).
double StudentTQuantile(double probability, double df);
double StudentTTwoSidedP(double t, double df);
double FisherFUpperP(double f, double df1, double df2);
double NormalCdf(double z);

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_REGRESSION_H_
