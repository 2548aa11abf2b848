// Text and JSON of a design evaluation (`qbd design --evaluate`): efficiencies, VIF, power per
// term and the fraction-of-design-space quantiles.
#ifndef BLENDSIM_QBD_CLI_DESIGN_EVALUATION_REPORT_H_
#define BLENDSIM_QBD_CLI_DESIGN_EVALUATION_REPORT_H_

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "blendsim/qbd/design_evaluation.h"
#include "json.h"

namespace blendsim::qbd::cli {

struct EvaluationReport {
  DesignEvaluation evaluation;
  std::string model;   // "1 + x1 + x2 + ..." as fitted
  std::string region;  // what the averages run over
  // D-efficiency relative to the approximate D-optimum on the candidate set, [0, 1].
  std::optional<double> relative_d_efficiency;
  // A sampled region (constrained mixtures): JSON "region_sample" {draws, seed, method,
  // acceptance}; absent for an exact or grid quadrature.
  struct Sample {
    int draws = 0;
    uint64_t seed = 0;
    std::string method = {};
    double acceptance = 0;  // rejection sampling's; 0 for hit-and-run
  };
  std::optional<Sample> sample = std::nullopt;
};

void PrintEvaluation(const EvaluationReport& report, std::ostream& out);
// Writes the "evaluation" object's value.
void EvaluationJson(const EvaluationReport& report, Json& j);

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_DESIGN_EVALUATION_REPORT_H_
