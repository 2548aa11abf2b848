#include "blendsim/qbd/fit_warnings.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_format.h"

namespace blendsim::qbd {

FitStatistics StatisticsOf(const ResponseSurfaceFit& fit) {
  const AnovaRow* model = fit.FindAnova("Model");
  return FitStatistics{
      .model_p = model != nullptr ? model->p_value : std::numeric_limits<double>::quiet_NaN(),
      .residual_ss = fit.ols.residual_ss,
      .total_ss = fit.ols.total_ss,
      .adj_r_squared = fit.adj_r_squared,
      .pred_r_squared = fit.pred_r_squared,
      .adequate_precision = fit.adequate_precision};
}

std::vector<std::string> FitWarnings(const ResponseSurfaceFit& fit,
                                     const FitWarningOptions& options) {
  return FitWarnings(StatisticsOf(fit), options);
}

std::vector<std::string> FitWarnings(const FitStatistics& fit, const FitWarningOptions& options) {
  std::vector<std::string> w;
  const double residual_ss = fit.residual_ss;
  const bool exact = residual_ss <= options.exact_fit_ratio * fit.total_ss;
  if (!exact && fit.model_p > options.alpha) {
    w.push_back(absl::StrFormat(
        "model p = %.4f > %g: the model explains the response no better than its mean", fit.model_p,
        options.alpha));
  }
  if (!exact && std::isfinite(fit.pred_r_squared)) {
    if (fit.pred_r_squared < 0) {
      w.push_back(absl::StrFormat(
          "predicted R-squared %.4f is negative: the overall mean predicts new runs better than "
          "this model",
          fit.pred_r_squared));
    } else if (fit.adj_r_squared - fit.pred_r_squared > options.max_r2_gap) {
      w.push_back(absl::StrFormat(
          "predicted R-squared %.4f is %.4f below adjusted R-squared %.4f (more than %g): look "
          "for influential runs (diagnostics) or reduce the model",
          fit.pred_r_squared, fit.adj_r_squared - fit.pred_r_squared, fit.adj_r_squared,
          options.max_r2_gap));
    }
  }
  if (!exact && fit.adequate_precision < options.min_adequate_precision) {
    w.push_back(absl::StrFormat(
        "adequate precision %.3f < %g: the signal is too weak against the noise to navigate the "
        "design space with this model",
        fit.adequate_precision, options.min_adequate_precision));
  }
  if (exact) {
    w.push_back(absl::StrFormat(
        "exact fit: the residuals are zero to rounding (residual SS %.3g), so F, p values and "
        "intervals mean nothing; is the response a function of the factors (a factor used as "
        "the response)?",
        residual_ss));
  }
  return w;
}

PredictionExtremes PredictionExtremesInBox(const ResponseSurfaceFit& fit, int points,
                                           Eigen::VectorXd lower, Eigen::VectorXd upper) {
  return PredictionExtremesInBox([&fit](const Eigen::VectorXd& x) { return PredictMean(fit, x); },
                                 fit.num_factors, points, std::move(lower), std::move(upper));
}

PredictionExtremes PredictionExtremesInBox(
    const std::function<double(const Eigen::VectorXd&)>& predict, int k, int points,
    Eigen::VectorXd lower, Eigen::VectorXd upper) {
  if (lower.size() != k) lower = Eigen::VectorXd::Constant(k, -1.0);
  if (upper.size() != k) upper = Eigen::VectorXd::Constant(k, 1.0);
  points = std::max(points, 2);
  while (points > 2 && std::pow(static_cast<double>(points), k) > 2e5) --points;
  PredictionExtremes e;
  e.min = std::numeric_limits<double>::infinity();
  e.max = -e.min;
  std::vector<int> index(k, 0);
  Eigen::VectorXd x(k);
  while (true) {
    for (int j = 0; j < k; ++j) {
      x(j) = lower(j) + (upper(j) - lower(j)) * index[j] / (points - 1);
    }
    const double y = predict(x);
    if (y < e.min) {
      e.min = y;
      e.coded_min = x;
    }
    if (y > e.max) {
      e.max = y;
      e.coded_max = x;
    }
    int j = 0;
    while (j < k && ++index[j] == points) index[j++] = 0;
    if (j == k) break;
  }
  return e;
}

}  // namespace blendsim::qbd
