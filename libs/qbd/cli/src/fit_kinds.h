// The fits `qbd fit` makes beside the response surface: a Scheffé mixture model (a study with
// components) and a response surface with a block effect (a study with a block column). Each
// prints coefficients, ANOVA, statistics, per-run diagnostics, warnings and predictions, as the
// response-surface fit does, in text or JSON.
#ifndef BLENDSIM_QBD_CLI_FIT_KINDS_H_
#define BLENDSIM_QBD_CLI_FIT_KINDS_H_

#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "blendsim/common/status_macros.h"
#include "fit_report.h"
#include "json.h"
#include "study.h"

namespace blendsim::qbd::cli {

// What the fit command passes on (its flags that apply to these fits).
struct FitOutputOptions {
  std::vector<std::string> predict;  // points, actual units
  int digits = 4;
  bool json = false;
  double confidence = 0.95;
  std::vector<std::string> physical;  // COLUMN:LOW:HIGH
  std::string diagnostic_plots;       // file prefix; empty = none
  std::string plot;                   // --plot FILE: the first response's contour; empty = none
  std::string plot_dir;               // --plot-dir DIR: every response's figures; empty = none
  std::string axes;                   // --axes: factors (blocked) or components (mixture)
  std::string at;                     // --at: the slice, actual units
  std::string block;                  // --block NAME: the blocked fit's figures of that block;
                                      // empty = the average block
};

// Prints each response's result, in text (a blank line between) or as {"fits": [...]}, then
// writes its diagnostic plots when asked.
template <typename Fit>
absl::Status EmitFitResults(const std::vector<ResponseSpec>& responses,
                            const std::vector<FitResult<Fit>>& results, const FitOutputOptions& o,
                            const std::function<void(Json&, size_t)>& json_result,
                            const std::function<void(size_t)>& print_result) {
  Json j;
  if (o.json) j.BeginObject().Key("fits").BeginArray();
  for (size_t i = 0; i < results.size(); ++i) {
    if (o.json) {
      json_result(j, i);
    } else {
      if (i > 0) std::cout << "\n";
      print_result(i);
    }
  }
  if (o.json) std::cout << j.EndArray().EndObject().str() << "\n";
  if (!o.diagnostic_plots.empty()) {
    for (size_t i = 0; i < results.size(); ++i) {
      BLENDSIM_RETURN_IF_ERROR(WriteDiagnosticPlots(o.diagnostic_plots, responses[i].column,
                                                    results.size() > 1, results[i].diagnostics,
                                                    nullptr, o.json));
    }
  }
  return absl::OkStatus();
}

// Scheffé model per response (text and JSON also give the equation in actual component
// fractions, ActualComponentEquation): `model` is linear, quadratic (default) or special-cubic, or
// a term list over components x1..xq and process factors z1..zr (x1,x2,x3,x1x2,x1z1). The
// components are fitted in L-pseudocomponents; a run whose fractions do not sum to 1 (1e-6) or
// leave a component's bounds is refused with its row. Figures: the ternary contour of the
// components --axes i,j,k (default 1,2,3; the others held at --at or the centroid, process
// factors at --at or their centre) and, with --plot-dir, the diagnostic plots.
absl::Status RunMixtureFit(const Study& study, const std::vector<ResponseSpec>& responses,
                           const FitOutputOptions& options);

// Response surface in coded units plus a block effect; the block column may hold any labels
// (numbered in order of first appearance). Figures: those of a response-surface fit (contour,
// surface, perturbation, interaction, diagnostics) of the average block's surface.
absl::Status RunBlockedFit(const Study& study, const std::vector<ResponseSpec>& responses,
                           const FitOutputOptions& options);

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_FIT_KINDS_H_
