// Stepwise selection of response-surface terms: forward, backward or both, by the p value of
// a term's t test (the 1-df partial F test) or by AICc. Every step is recorded with its reason.
//
// Conventions (docs/qbd.md "Stepwise selection"):
// - The scope is the candidate term list (terms[0] the intercept, always kept). Backward
//   starts from the whole scope, forward and both from the intercept alone.
// - p: a term enters when its p in the model with it added is the smallest of the eligible
//   candidates and below alpha_enter; a term leaves when its p in the current model is the
//   largest of the removable terms and above alpha_remove. Both (Efroymson): each step first
//   removes, else enters; alpha_enter <= alpha_remove is required so a term cannot cycle.
// - AICc = n ln(SSE / n) + 2k + 2k(k + 1) / (n - k - 1), k = the number of coefficients
//   (intercept included; sigma not counted, constants dropped), +inf where n - k - 1 <= 0.
//   Each step takes the eligible move (an entry, a removal, or for both either) that lowers
//   AICc most; it stops when no move lowers it.
// - Hierarchy (default on, Design-Expert's default): a term is not removed while a model term
//   containing it remains (x1 stays while x1x2 or x1^2 does), and a term does not enter before
//   every scope term it contains is in (x1x2 waits for x1 and x2).
// Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_STEPWISE_H_
#define BLENDSIM_QBD_STEPWISE_H_

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

enum class StepwiseDirection { kForward, kBackward, kBoth };
enum class StepwiseCriterion { kPValue, kAicc };

// forward | backward | both; p | aicc.
absl::StatusOr<StepwiseDirection> ParseStepwiseDirection(absl::string_view text);
absl::StatusOr<StepwiseCriterion> ParseStepwiseCriterion(absl::string_view text);
absl::string_view StepwiseDirectionName(StepwiseDirection d);
absl::string_view StepwiseCriterionName(StepwiseCriterion c);

struct StepwiseOptions {
  StepwiseDirection direction = StepwiseDirection::kBackward;
  StepwiseCriterion criterion = StepwiseCriterion::kPValue;
  double alpha_enter = 0.05;   // in (0, 1)
  double alpha_remove = 0.10;  // in (0, 1); >= alpha_enter for kBoth
  bool hierarchical = true;
  int max_steps = 200;
  FitOptions fit;
};

// AICc of a least-squares fit by the convention above.
double Aicc(const OlsFit& ols);

struct StepwiseStep {
  bool entered = false;  // true: the term entered; false: it was removed
  std::string term;
  double p_value = 0;  // the term's t-test p (entry: in the model with it; removal: before)
  double aicc_before = 0;
  double aicc_after = 0;
  std::string reason;  // e.g. "p = 0.6906 > alpha to remove 0.1, the largest removable"
};

struct StepwiseResult {
  ResponseSurfaceFit fit;  // the final model
  std::vector<StepwiseStep> steps;
  // Why the selection stopped, and terms that a criterion would have dropped but hierarchy
  // kept ("x2 (p = 0.6906) kept: contained in x2x3").
  std::string stop_reason;
  std::vector<std::string> held_by_hierarchy;
  std::vector<Term> terms = {};  // the final model's scope terms, intercept first
};

// Errors: InvalidArgument for bad options or a scope without the intercept first; fit errors
// of the starting model.
absl::StatusOr<StepwiseResult> Stepwise(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y,
                                        const std::vector<Term>& scope,
                                        const StepwiseOptions& options = {});

// With categorical factors: `coordinates` the effect-coded runs (DesignCoordinates), `scope`
// over coding's factors. Each scope term is one group: a categorical term's L - 1 columns
// enter and leave together, its p the F test of those columns as a whole (FitCategorical's
// Type III ANOVA row; the t test's p for a one-column term); hierarchy as above over factors
// (material x temperature keeps material and temperature). result.fit is FitCategorical's
// (over the coordinates) for ExpandModel(coding, result.terms).
absl::StatusOr<StepwiseResult> StepwiseCategorical(const Eigen::MatrixXd& coordinates,
                                                   const Eigen::VectorXd& y,
                                                   const FactorCoding& coding,
                                                   const std::vector<Term>& scope,
                                                   const StepwiseOptions& options = {});

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_STEPWISE_H_
