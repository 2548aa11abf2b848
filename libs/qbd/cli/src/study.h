// What the fit, optimize, desirability, space and par commands share: the study (data,
// factors with their fixed values or narrowed ranges, responses with desirability bounds and
// specification limits) from flags or a YAML study file, the fit of one response, points and
// grids in actual units, and the mapping of a Status to an exit code.
#ifndef BLENDSIM_QBD_CLI_STUDY_H_
#define BLENDSIM_QBD_CLI_STUDY_H_

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "blendsim/qbd/box_cox.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/design_space.h"
#include "blendsim/qbd/desirability.h"
#include "blendsim/qbd/mixture_design.h"
#include "blendsim/qbd/response_surface.h"
#include "blendsim/qbd/stepwise.h"
#include "table_io.h"

namespace blendsim::qbd::cli {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// The main CLI's exit codes (client/exit_codes.h, which this library cannot include): 3 the
// request was rejected or cannot be met (bad input, a rank-deficient model, limits that no
// setting meets), 4 a file is missing, 1 anything else; 2 stays the bad command line's.
int ExitFor(const absl::Status& s);
// Runs a command body; maps its Status to the exit code and one line on stderr.
void Run(const std::string& command, int* exit_code, const std::function<absl::Status()>& body);

// A response's two kinds of limits, which are different things:
// - desirability bounds L, U (with goal, target, weights, importance) shape d(y) for optimize
//   and desirability; for `minimize cu_pct` L is where d reaches 1, not an acceptance limit;
// - specification limits are the acceptance limits of the design space, the operating space
//   and the proven acceptable ranges (a response outside them fails).
struct ResponseSpec {
  std::string column;
  std::string label;  // figures' label with unit ("drug content [%]"); empty = from the column
  std::string model = "quadratic";
  std::optional<Goal> goal;
  double desirability_lower = -kInf;
  double desirability_upper = kInf;
  double target = std::nan("");
  double weight = 1;
  double importance = 3;
  double spec_lower = -kInf;
  double spec_upper = kInf;
  bool has_desirability = false;  // bounds given (flag or study file)
};

// A factor held at one value or searched over part of its coded box, in actual units; a
// categorical factor held at one of its levels.
struct FactorConstraint {
  std::optional<double> fixed = std::nullopt;
  std::optional<std::pair<double, double>> range = std::nullopt;
  std::optional<std::string> level = std::nullopt;
};

struct Study {
  Table data;
  std::vector<Factor> factors;
  std::vector<FactorConstraint> constraints;  // one per factor
  std::vector<std::string> factor_labels;     // one per factor; empty = from the column name
  // One per factor: empty for a numeric factor; a categorical factor's levels (its Factor is
  // then {column, -1, 1}, a placeholder no coding uses).
  std::vector<std::vector<std::string>> factor_levels;
  std::vector<ResponseSpec> responses;
  std::vector<std::string> deprecations;  // warnings for old study-file fields
  // A mixture study (`qbd fit` only): the component columns, fractions of the mixture that sum
  // to 1 in every run, with their bounds; `factors` are then its process factors (maybe none).
  std::vector<MixtureComponent> components;
  // The mixture total in original units (`total:`; e.g. 100 for percent, a batch's grams):
  // with it the equation is also given in amounts a_i = total x_i. 0: not given.
  double mixture_total = 0;
  // A blocked study (`qbd fit` only): the data column naming each run's block.
  std::string block_column;
};

template <typename T>
absl::StatusOr<T> YamlAs(const YAML::Node& node, const std::string& path) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", e.msg));
  }
}
absl::StatusOr<YAML::Node> LoadYaml(const std::string& path);

// How --response is read: with a goal (desirability bounds) or as specification limits.
enum class ResponseFlagKind { kColumnOnly, kDesirability, kSpecification };

struct StudyFlags {
  std::string data;
  std::string study_yaml;
  std::vector<std::string> factors;
  std::vector<std::string> responses;
  std::vector<std::string> specs;       // COLUMN:LOWER:UPPER (optimize, desirability)
  std::vector<std::string> fixes;       // COLUMN=VALUE
  std::vector<std::string> ranges;      // COLUMN=LOW:HIGH
  std::vector<std::string> components;  // NAME[:LOW:HIGH] (fit)
  std::string block_column;             // (fit)
};

// COLUMN:LOW:HIGH (numeric) or COLUMN=LEVEL1,LEVEL2,... (categorical; *levels set).
absl::StatusOr<Factor> ParseFactorFlag(const std::string& text,
                                       std::vector<std::string>* levels = nullptr);
// NAME or NAME:LOW:HIGH (fractions; default 0:1).
absl::StatusOr<MixtureComponent> ParseComponentFlag(const std::string& text);
absl::StatusOr<Study> LoadStudy(const StudyFlags& flags, ResponseFlagKind kind);
// The coded design (runs x factors); InvalidArgument naming the factor for a categorical one
// (par and the mixture and blocked fits take numeric factors only).
absl::StatusOr<Eigen::MatrixXd> StudyCoded(const Study& study);

// Categorical factors (docs/qbd.md "Categorical factors").
bool HasCategorical(const Study& study);
absl::StatusOr<FactorCoding> StudyCoding(const Study& study);
// What the fit sees: StudyCoded for a numeric study, else the effect-coded coordinates
// (DesignCoordinates) of each run; a data value that is no level is refused with its row.
absl::StatusOr<Eigen::MatrixXd> StudyFitCoordinates(const Study& study);
// Per run and factor: the coded value, or the 0-based level index of a categorical factor.
absl::StatusOr<Eigen::MatrixXd> StudyPoints(const Study& study);
// Prints the study's deprecation warnings on stderr.
void PrintDeprecations(const Study& study);

// The search box in coded units: [-1, 1] per factor, narrowed by a range, a point where fixed.
void SearchBox(const Study& study, Eigen::VectorXd* lower, Eigen::VectorXd* upper);
// "time_min = 24, speed_rpm in [18, 22]" (empty without constraints).
std::string ConstraintText(const Study& study);

struct FitChoice {
  double eliminate = 0;  // alpha to remove of backward elimination; 0 = off
  std::string stepwise;  // "", forward, backward, both
  std::string criterion = "p";
  double alpha_enter = 0.05;
  double alpha_remove = 0.10;
  bool no_hierarchy = false;
  double confidence = 0.95;
};

struct FittedResponse {
  ResponseSurfaceFit fit;
  std::optional<StepwiseResult> stepwise;  // when terms were selected
  // With categorical factors: the model over the coordinates (fit is then over them).
  std::optional<CategoricalModel> categorical = std::nullopt;
};

// The study at one combination of levels of its categorical factors: what optimize,
// desirability and space work on (the numeric factors and the per-level fits).
struct LevelSlice {
  std::vector<int> levels = {};  // one per categorical factor, 0-based
  std::string text = {};         // "material = M1" (empty without categoricals)
  Study study = {};              // numeric factors only, with their constraints and labels
  Eigen::MatrixXd coded = {};    // the numeric coded points of the runs at these levels
  std::vector<ResponseSurfaceFit> fits = {};  // LevelFit of each response (the fit itself
                                              // without categoricals)
};
// One slice per level combination (one without categoricals; with no numeric factor each
// slice has no factors and a constant fit), skipping the levels other than
// a factor's fixed level (constraints[j].level) or `only[j]` where given (one entry per
// factor; a level index for a categorical factor).
absl::StatusOr<std::vector<LevelSlice>> LevelSlices(
    const Study& study, const std::vector<FittedResponse>& fitted,
    const std::vector<std::optional<int>>& only = {});
// A point given per factor (ActualPointToPoint) restricted to the numeric factors' text
// "NAME=VALUE,..." in actual units, for a slice's MakeGrid; empty for an empty text.
std::string NumericPointText(const Study& study, const Eigen::VectorXd& point,
                             const std::vector<bool>& named);
// What a per-level map or figure draws with categorical factors: the level combinations that
// --at's levels (`only`, one entry per factor) and fixed levels leave, --at's numeric values
// (NumericPointText) and --axes (factor numbers x1..xk of the whole study; a categorical factor
// is refused) renumbered over the numeric factors of a LevelSlice's study (default "1,2").
struct LevelPlotChoice {
  std::vector<std::optional<int>> only = {};
  std::string at = {};
  std::string axes = "1,2";
};
absl::StatusOr<LevelPlotChoice> ChooseLevelPlot(const Study& study, const std::string& axes,
                                                const std::string& at);
// The slice is one of the combinations `only` leaves.
bool LevelChosen(const Study& study, const LevelPlotChoice& choice, const LevelSlice& slice);

// The refusal of a command's option that does not take categorical factors.
absl::Status RefuseCategorical(const Study& study, const std::string& what);

// Fits the response (transformed first by `transform`: y' = y^lambda or ln y), with
// stepwise selection where the choice asks for it.
absl::StatusOr<FittedResponse> FitOne(const Study& study, const Eigen::MatrixXd& coded,
                                      const ResponseSpec& response, const FitChoice& choice,
                                      const ResponseTransform& transform = {});
// The selection steps, for the text output.
void PrintStepwise(std::ostream& out, const std::string& response, const FitChoice& choice,
                   const StepwiseResult& r);

// "50,20,24" or "fill=50,speed=20,time=24" (a name is a column or a unique prefix of one;
// a factor not named takes its centre) -> coded point.
absl::StatusOr<Eigen::VectorXd> ActualPointToCoded(const std::string& text,
                                                   const std::vector<Factor>& factors,
                                                   const std::string& flag);
// The same with categorical factors: their value is a level name (refused naming the levels
// when unknown; required in the NAME=VALUE form). Returns per factor the coded value or the
// level index; `named` (when given) says which factors the text named.
absl::StatusOr<Eigen::VectorXd> ActualPointToPoint(const std::string& text, const Study& study,
                                                   const std::string& flag,
                                                   std::vector<bool>* named = nullptr);
// Index of a factor by column name or unique prefix.
absl::StatusOr<int> FindFactor(const std::vector<Factor>& factors, const std::string& name,
                               const std::string& flag);
std::string ModelText(const ResponseSurfaceFit& fit);
// The data's `run` column where it has one, else 1..n.
std::vector<std::string> RunLabels(const Table& data);

absl::StatusOr<std::pair<int, int>> ParseAxes(const std::string& text, int k);
// The map's grid: axes from --axes, the other factors at --at (default: their fixed value,
// else the centre), the axes over their search range.
absl::StatusOr<SliceGrid> MakeGrid(const Study& study, const std::string& axes,
                                   const std::string& at, int points);
Eigen::VectorXd ActualAxis(const Eigen::VectorXd& coded, const Factor& f);
std::string SliceTitle(const std::vector<Factor>& factors, const SliceGrid& grid);

void AddStudyFlags(CLI::App* cmd, StudyFlags* s, const std::string& response_help);
// --fix and --range.
void AddConstraintFlags(CLI::App* cmd, StudyFlags* s);
void AddFitChoice(CLI::App* cmd, FitChoice* c);

}  // namespace blendsim::qbd::cli

#endif  // BLENDSIM_QBD_CLI_STUDY_H_
