#include "blendsim/qbd/regression.h"

#include <cmath>
#include <limits>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

absl::StatusOr<OlsFit> FitOls(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                              bool has_intercept) {
  const Eigen::Index n = x.rows();
  const Eigen::Index p = x.cols();
  if (y.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("regression: model matrix has ", n, " rows but response has ", y.size()));
  }
  if (p == 0) return absl::InvalidArgumentError("regression: model has no terms");
  if (n < p) {
    return absl::InvalidArgumentError(absl::StrCat("regression: ", n, " observations for ", p,
                                                   " parameters; need at least as many"));
  }
  if (!x.allFinite() || !y.allFinite()) {
    return absl::InvalidArgumentError("regression: data contain NaN or infinite values");
  }

  // Equilibrate columns to unit norm: the pivoted QR then sees the conditioning of the
  // problem, not of its units (Longley spans 1 .. 5e5).
  Eigen::VectorXd scale = x.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < p; ++j) {
    if (scale(j) == 0) {
      return absl::FailedPreconditionError(
          absl::StrCat("regression: column ", j + 1, " of the model matrix is all zero"));
    }
  }
  const Eigen::MatrixXd xs = x * scale.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(xs);
  if (qr.rank() < p) {
    return absl::FailedPreconditionError(
        absl::StrCat("regression: model matrix is rank deficient (rank ", qr.rank(), " of ", p,
                     "); the design cannot estimate every term"));
  }

  OlsFit fit;
  fit.num_observations = static_cast<int>(n);
  fit.num_parameters = static_cast<int>(p);
  fit.has_intercept = has_intercept;
  fit.coefficients = qr.solve(y).cwiseQuotient(scale);
  fit.fitted = x * fit.coefficients;
  fit.residuals = y - fit.fitted;

  // X_s P = Q R  =>  (X_s' X_s)^-1 = P R^-1 R^-T P'.
  const Eigen::MatrixXd r =
      qr.matrixR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
  const Eigen::MatrixXd r_inv =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd cov_scaled_perm = r_inv * r_inv.transpose();
  const Eigen::MatrixXd cov_scaled =
      qr.colsPermutation() * cov_scaled_perm * qr.colsPermutation().transpose();
  fit.unscaled_covariance =
      scale.cwiseInverse().asDiagonal() * cov_scaled * scale.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd q_thin = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
  fit.leverage = q_thin.rowwise().squaredNorm();

  fit.residual_ss = fit.residuals.squaredNorm();
  fit.residual_df = static_cast<int>(n - p);
  fit.residual_ms = fit.residual_df > 0 ? fit.residual_ss / fit.residual_df : kNaN;
  fit.residual_sd = std::sqrt(fit.residual_ms);
  fit.standard_errors = (fit.unscaled_covariance.diagonal() * fit.residual_ms).cwiseSqrt();

  if (has_intercept) {
    fit.total_ss = (y.array() - y.mean()).square().sum();
    fit.regression_df = static_cast<int>(p - 1);
  } else {
    fit.total_ss = y.squaredNorm();
    fit.regression_df = static_cast<int>(p);
  }
  fit.regression_ss = fit.total_ss - fit.residual_ss;
  fit.r_squared = fit.total_ss > 0 ? 1.0 - fit.residual_ss / fit.total_ss : kNaN;
  const double total_df = has_intercept ? static_cast<double>(n - 1) : static_cast<double>(n);
  fit.adj_r_squared = fit.residual_df > 0 && fit.total_ss > 0
                          ? 1.0 - fit.residual_ms / (fit.total_ss / total_df)
                          : kNaN;
  if (fit.regression_df > 0 && fit.residual_df > 0) {
    fit.f_value = (fit.regression_ss / fit.regression_df) / fit.residual_ms;
    fit.p_value = FisherFUpperP(fit.f_value, fit.regression_df, fit.residual_df);
  } else {
    fit.f_value = kNaN;
    fit.p_value = kNaN;
  }
  return fit;
}

Eigen::VectorXd VarianceInflation(const Eigen::MatrixXd& x, const OlsFit& fit) {
  Eigen::VectorXd vif(x.cols());
  vif(0) = kNaN;
  for (Eigen::Index j = 1; j < x.cols(); ++j) {
    const double centred_ss = (x.col(j).array() - x.col(j).mean()).square().sum();
    vif(j) = fit.unscaled_covariance(j, j) * centred_ss;
  }
  return vif;
}

double PredictedResidualSs(const OlsFit& fit) {
  double press = 0;
  for (int i = 0; i < fit.num_observations; ++i) {
    const double one_minus_h = 1.0 - fit.leverage(i);
    if (one_minus_h < 1e-12) return kNaN;
    const double e = fit.residuals(i) / one_minus_h;
    press += e * e;
  }
  return press;
}

double StudentTQuantile(double probability, double df) {
  if (!(df > 0) || !(probability > 0 && probability < 1)) return kNaN;
  return boost::math::quantile(boost::math::students_t(df), probability);
}

double StudentTTwoSidedP(double t, double df) {
  if (!(df > 0) || !std::isfinite(t)) return std::isinf(t) ? 0.0 : kNaN;
  return 2.0 * boost::math::cdf(boost::math::complement(boost::math::students_t(df), std::abs(t)));
}

double FisherFUpperP(double f, double df1, double df2) {
  if (!(df1 > 0 && df2 > 0) || std::isnan(f)) return kNaN;
  if (std::isinf(f)) return 0.0;
  if (f <= 0) return 1.0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f(df1, df2), f));
}

double NormalCdf(double z) {
  if (std::isnan(z)) return kNaN;
  if (std::isinf(z)) return z > 0 ? 1.0 : 0.0;
  return boost::math::cdf(boost::math::normal(0.0, 1.0), z);
}

}  // namespace blendsim::qbd
