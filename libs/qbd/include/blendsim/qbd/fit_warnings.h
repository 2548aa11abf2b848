// Warnings for a fitted response surface where its numbers would mislead a reader:
// - model p > alpha (0.05): no better than the mean;
// - predicted R^2 < 0, or more than 0.2 below adjusted R^2 (Design-Expert's rule of thumb);
// - adequate precision < 4 (signal to noise too low to navigate the design space);
// - an exact fit: residual SS zero to rounding (e.g. a factor used as the response), so F, p
//   and intervals mean nothing;
// - predictions outside the response's physical range (CU < 0 %): the extremes of the mean
//   prediction over the factor box are searched on a grid that includes the box's corners.
// Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_FIT_WARNINGS_H_
#define BLENDSIM_QBD_FIT_WARNINGS_H_

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

struct FitWarningOptions {
  double alpha = 0.05;      // model p above this warns
  double max_r2_gap = 0.2;  // adjusted - predicted R^2 above this warns
  double min_adequate_precision = 4;
  double exact_fit_ratio = 1e-20;  // residual SS <= ratio * corrected total SS: exact fit
};

// What the warnings judge, so that fits of other forms (blocked, mixture) are judged alike.
struct FitStatistics {
  double model_p = 0;      // NaN: no model test
  double residual_ss = 0;  // sum e_i^2
  double total_ss = 0;     // corrected total the R^2 use (block SS left out for a blocked fit)
  double adj_r_squared = 0;
  double pred_r_squared = 0;  // NaN where PRESS is undefined
  double adequate_precision = 0;
};
FitStatistics StatisticsOf(const ResponseSurfaceFit& fit);

// One sentence per warning, in the order of the list above.
std::vector<std::string> FitWarnings(const FitStatistics& fit,
                                     const FitWarningOptions& options = {});
std::vector<std::string> FitWarnings(const ResponseSurfaceFit& fit,
                                     const FitWarningOptions& options = {});

struct PredictionExtremes {
  Eigen::VectorXd coded_min, coded_max;  // where the mean prediction is lowest / highest
  double min = 0, max = 0;
};

// Extremes of the mean prediction over the coded box [lower, upper] (default [-1, 1]^k when
// empty) on a grid of `points` per axis (corners included), reduced so that the grid has at
// most ~200,000 points.
PredictionExtremes PredictionExtremesInBox(const ResponseSurfaceFit& fit, int points = 21,
                                           Eigen::VectorXd lower = {}, Eigen::VectorXd upper = {});
// The same for any mean prediction over k coded factors (a blocked fit's average block).
PredictionExtremes PredictionExtremesInBox(
    const std::function<double(const Eigen::VectorXd&)>& predict, int k, int points = 21,
    Eigen::VectorXd lower = {}, Eigen::VectorXd upper = {});

// The physical range of a response [response unit]; either side may be infinite.
struct PhysicalRange {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_FIT_WARNINGS_H_
