// Text and JSON output of the parts of `qbd fit` beyond coefficients and ANOVA: per-run
// diagnostics, the actual-units equation, the fit summary, Box-Cox and warnings.
#ifndef BLENDSIM_QBD_CLI_FIT_REPORT_H_
#define BLENDSIM_QBD_CLI_FIT_REPORT_H_

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "blendsim/qbd/box_cox.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/diagnostics.h"
#include "blendsim/qbd/fit_summary.h"
#include "blendsim/qbd/fit_warnings.h"
#include "blendsim/qbd/response_surface.h"
#include "json.h"

namespace blendsim::qbd::cli {

// The coefficient table (term, estimate, std err, t, p, CI at `confidence`, and VIF where
// with_vif) and the ANOVA table, as every kind of fit prints them; a NaN prints blank.
void PrintCoefficients(std::ostream& out, const std::vector<CoefficientRow>& rows,
                       double confidence, int digits, bool with_vif);
void PrintAnova(std::ostream& out, const std::vector<AnovaRow>& rows, int digits);
void JsonCoefficients(Json& j, const std::vector<CoefficientRow>& rows);
void JsonAnova(Json& j, const std::vector<AnovaRow>& rows);
// "11.7000 x1 + 9.4000 x2 - 9.6000 x2x3" from the rows' terms ("1" is the constant).
std::string EquationText(const std::vector<CoefficientRow>& rows, int digits);
// Std. dev., mean, R^2, adjusted and predicted R^2, PRESS, adequate precision (C.V. where
// finite).
struct FitStatisticsRow {
  double std_dev = 0, mean = 0, r_squared = 0, adj_r_squared = 0, pred_r_squared = 0, press = 0,
         adequate_precision = 0;
};
void PrintStatistics(std::ostream& out, const FitStatisticsRow& s);
void JsonStatistics(Json& j, const FitStatisticsRow& s);
// The row of any fit that has these fields (ResponseSurfaceFit, BlockedFit, MixtureFit).
template <typename Fit>
FitStatisticsRow StatisticsRow(const Fit& fit) {
  return FitStatisticsRow{.std_dev = fit.std_dev,
                          .mean = fit.mean,
                          .r_squared = fit.r_squared,
                          .adj_r_squared = fit.adj_r_squared,
                          .pred_r_squared = fit.pred_r_squared,
                          .press = fit.press,
                          .adequate_precision = fit.adequate_precision};
}

// Predictions with their intervals, one row per point (`at` as the user wrote it); JSON adds
// the key "predictions".
void PrintPredictions(std::ostream& out, const std::vector<std::string>& at,
                      const std::vector<Prediction>& predictions, double confidence, int digits);
void JsonPredictions(Json& j, const std::vector<std::string>& at,
                     const std::vector<Prediction>& predictions);

// run_labels: one per run (the data's `run` column, else 1..n).
void PrintDiagnostics(std::ostream& out, const FitDiagnostics& d,
                      const std::vector<std::string>& run_labels, int digits);
void JsonDiagnostics(Json& j, const FitDiagnostics& d, const std::vector<std::string>& run_labels);

// The model in coded units (as the study prints Eq. 11 and 12) and in actual units.
void PrintEquations(std::ostream& out, const std::string& response, const ResponseSurfaceFit& fit,
                    const std::vector<Factor>& factors, int digits);
void JsonEquations(Json& j, const ResponseSurfaceFit& fit, const std::vector<Factor>& factors);

// A categorical study's fit at one combination of levels ("material = M1") as a polynomial in
// the numeric factors (LevelFit): Design-Expert's equation per level.
struct LevelEquation {
  std::string levels;
  const ResponseSurfaceFit* fit = nullptr;  // not owned
};
// Per level: the coded and the actual-units equation over the numeric factors.
void PrintLevelEquations(std::ostream& out, const std::string& response,
                         const std::vector<LevelEquation>& levels,
                         const std::vector<Factor>& numeric_factors, int digits);
// "level_equations": [{"levels", "coded": [{"term", "coefficient"}], "actual_equation"}].
void JsonLevelEquations(Json& j, const std::vector<LevelEquation>& levels,
                        const std::vector<Factor>& numeric_factors);

// Design-Expert's Fit Summary tables and the suggested order.
void PrintFitSummary(std::ostream& out, const std::string& response, const FitSummary& s,
                     const FitSummaryOptions& options, int digits);
void JsonFitSummary(Json& j, const FitSummary& s, const FitSummaryOptions& options);

// A response's physical range and where it came from.
struct RangeChoice {
  PhysicalRange range;
  bool assumed = false;  // [0, inf) taken because every observation is >= 0
};
// --physical COLUMN:LOW:HIGH for this column if given (either side may be empty), else
// [0, inf) when every observation is >= 0, else unbounded.
absl::StatusOr<RangeChoice> ResolvePhysicalRange(const std::vector<std::string>& flags,
                                                 const std::string& column,
                                                 const Eigen::VectorXd& y);
// "predicted ... below its physical lower limit" for a value outside the range, else empty.
std::string RangeViolation(const std::string& response, double value, const RangeChoice& range,
                           const std::string& where);

// FitWarnings, a factor used as the response, and the model's extremes over the factor box
// outside the physical range (located in actual units).
std::vector<std::string> CollectFitWarnings(const std::string& response,
                                            const ResponseSurfaceFit& fit,
                                            const std::vector<Factor>& factors,
                                            const RangeChoice& range,
                                            const ResponseTransform& transform);
// The same for a fit given by its statistics and its mean prediction at a coded point.
std::vector<std::string> CollectFitWarnings(
    const std::string& response, const FitStatistics& statistics,
    const std::function<double(const Eigen::VectorXd&)>& predict,
    const std::vector<Factor>& factors, const RangeChoice& range,
    const ResponseTransform& transform);
// The same for a categorical study: the statistics of the whole fit, a factor used as the
// response, and the physical-range check over the numeric factors' box at every level.
std::vector<std::string> CollectCategoricalFitWarnings(
    const std::string& response, const ResponseSurfaceFit& fit, const std::vector<Factor>& factors,
    const std::vector<LevelEquation>& levels, const std::vector<Factor>& numeric_factors,
    const RangeChoice& range, const ResponseTransform& transform);
void PrintWarnings(std::ostream& out, const std::vector<std::string>& warnings);

// One response's fit of a kind beside the response surface (blocked, mixture) with what is
// reported with it.
template <typename Fit>
struct FitResult {
  Fit fit = {};
  FitDiagnostics diagnostics = {};  // Diagnose of the fit's OLS
  std::vector<std::string> warnings = {};
  std::vector<Prediction> predictions = {};  // at the --predict points
  std::vector<std::string> prediction_warnings = {};
};

// Predicts at each coded point (`at[p]` as the user wrote it) into r->predictions and adds a
// RangeViolation to r->prediction_warnings for each mean outside the physical range.
template <typename Fit>
void PredictAt(const std::string& response, const std::vector<Eigen::VectorXd>& points,
               const std::vector<std::string>& at, const RangeChoice& range,
               const std::function<Prediction(const Eigen::VectorXd&)>& predict,
               FitResult<Fit>* r) {
  for (size_t p = 0; p < points.size(); ++p) {
    r->predictions.push_back(predict(points[p]));
    const std::string v =
        RangeViolation(response, r->predictions.back().mean, range, "at " + at[p]);
    if (!v.empty()) r->prediction_warnings.push_back(v);
  }
}

// What every FitResult reports after its ANOVA: statistics, per-run diagnostics, warnings,
// predictions and their warnings. The JSON form begins with coefficients and ANOVA and closes
// the response's object.
template <typename Fit>
void PrintFitResultTail(std::ostream& out, const FitResult<Fit>& r,
                        const std::vector<std::string>& run_labels,
                        const std::vector<std::string>& at, double confidence, int digits) {
  PrintStatistics(out, StatisticsRow(r.fit));
  PrintDiagnostics(out, r.diagnostics, run_labels, digits);
  if (!r.warnings.empty()) out << "\n";
  PrintWarnings(out, r.warnings);
  PrintPredictions(out, at, r.predictions, confidence, digits);
  PrintWarnings(out, r.prediction_warnings);
}
template <typename Fit>
void JsonFitResultTail(Json& j, const FitResult<Fit>& r, const std::vector<std::string>& run_labels,
                       const std::vector<std::string>& at) {
  JsonCoefficients(j, r.fit.coefficients);
  JsonAnova(j, r.fit.anova);
  JsonStatistics(j, StatisticsRow(r.fit));
  JsonDiagnostics(j, r.diagnostics, run_labels);
  j.Key("warnings").Strings(r.warnings);
  JsonPredictions(j, at, r.predictions);
  j.Key("prediction_warnings").Strings(r.prediction_warnings).EndObject();
}

void PrintBoxCox(std::ostream& out, const std::string& response, const BoxCoxResult& r);
void JsonBoxCox(Json& j, const BoxCoxResult& r);

// A prediction of the transformed response mapped back to the original scale: the centre is
// the back-transformed mean (the median of y when the transformed response is normal), the
// interval ends are mapped and reordered (a negative lambda reverses them).
struct BackTransformed {
  double centre = 0, ci_low = 0, ci_high = 0, pi_low = 0, pi_high = 0;
};
BackTransformed BackTransform(const Prediction& p, const ResponseTransform& t);

// PREFIX-normal.png, PREFIX-residuals-predicted.png, PREFIX-residuals-run.png,
// PREFIX-predicted-actual.png and, with a Box-Cox result, PREFIX-boxcox.png; with
// several responses PREFIX-COLUMN-... . Names the files written on stdout unless quiet.
absl::Status WriteDiagnosticPlots(const std::string& prefix, const std::string& response,
                                  bool name_response, const FitDiagnostics& d,
                                  const BoxCoxResult* box_cox, bool quiet);

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_FIT_REPORT_H_
