// `qbd design`: design generation (Box-Behnken, CCD, factorials, Latin hypercube, D- and
// I-optimal designs from a candidate set, simplex-lattice, simplex-centroid and
// extreme-vertices mixture designs), blocks and the evaluation of the design for a model. The
// computation builds a DesignOutput; text, CSV and JSON are written from it.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/blocks.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/design_evaluation.h"
#include "blendsim/qbd/mixture_design.h"
#include "blendsim/qbd/optimal_design.h"
#include "blendsim/qbd/plot.h"
#include "blendsim/qbd/response_surface.h"
#include "commands.h"
#include "design_evaluation_report.h"
#include "figures.h"
#include "json.h"
#include "study.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

// Uniform draws of a constrained mixture region for --evaluate (SampledMixtureRegion).
constexpr int kRegionDraws = 20000;

const char* const kTypes =
    "bbd, ccd, full, fractional, lhs, d-optimal, i-optimal, simplex-lattice, "
    "simplex-centroid or extreme-vertices";

struct DesignFlags {
  std::string type = "bbd";
  std::vector<std::string> factors;
  int num_factors = 0;
  int center = -1;  // -1: the design's default
  std::string ccd_type = "circumscribed";
  double alpha = 0;  // 0: rotatable
  std::vector<std::string> generators;
  std::vector<int> levels;
  int runs = 0;        // 0: 10 for lhs, p + 5 for optimal designs
  int replicates = 1;  // bbd, ccd, full, fractional, lhs: copies of the whole design
  uint64_t seed = 1;
  bool randomize = false;
  bool json = false;
  bool csv = false;
  // Optimal designs.
  std::string model;  // empty: the type's default (DefaultModel)
  std::string candidates;
  std::vector<std::string> constraints;
  int starts = 20;
  // Mixture designs.
  std::vector<std::string> components;
  std::vector<std::string> process;
  int degree = 2;
  bool centroid = false;
  bool check_blends = false;
  bool edge_centroids = false;
  bool face_centroids = false;
  int max_face_dimension = 2;
  // Blocks and evaluation.
  int blocks = 1;
  bool evaluate = false;
  std::string plot;  // FDS figure
  double signal_to_noise = 2;
  double significance = 0.05;
};

bool IsOptimal(const std::string& type) { return type == "d-optimal" || type == "i-optimal"; }
bool IsMixture(const std::string& type) {
  return type == "simplex-lattice" || type == "simplex-centroid" || type == "extreme-vertices";
}

struct RunRow {
  int run = 0;
  int standard_order = 0;           // 0: none
  std::string point_type;           // empty: none
  int candidate = 0;                // 1-based candidate row, optimal designs
  int blend = 0;                    // 1-based mixture blend, mixture designs
  int block = 0;                    // 0: no blocks
  Eigen::VectorXd actual;           // one per named column
  Eigen::VectorXd coded;            // one per coded column
  std::vector<std::string> levels;  // one per categorical factor
};

struct OptimalInfo {
  std::string criterion;
  std::string candidates;  // where they came from
  int candidate_count = 0;
  int removed = 0;
  std::vector<std::string> constraints;
  double log_det = 0;
  int best_start = 0;
};

struct DesignOutput {
  std::string type;
  std::string heading;
  std::vector<std::string> notes;
  std::vector<Factor> named;             // named columns with their ranges
  std::vector<ModelFactor> categorical;  // categorical factors' columns, after the named ones
  std::vector<std::string> coded_names;  // x1.., or x1'.. z1.. for mixtures
  bool print_actual = true;              // text shows the named columns
  bool has_std = false, has_type = false, has_candidate = false, has_blend = false;
  std::string model;  // the model blocks and evaluation used
  std::vector<RunRow> rows;
  std::optional<OptimalInfo> optimal;
  std::optional<Blocking> blocking;
  std::optional<EvaluationReport> evaluation;
};

// The one place a type's default model is chosen.
std::string DefaultModel(const DesignFlags& f) {
  if (!f.model.empty()) return f.model;
  if (f.type == "full") {
    const bool two_level = f.levels.empty() || std::all_of(f.levels.begin(), f.levels.end(),
                                                           [](int l) { return l == 2; });
    return two_level ? "2fi" : "quadratic";
  }
  if (f.type == "fractional" || f.type == "lhs") return "linear";
  if (IsMixture(f.type))
    return f.type == "simplex-lattice" && f.degree == 1 ? "linear" : "quadratic";
  return "quadratic";
}

absl::StatusOr<std::vector<Factor>> ParseFactors(const std::vector<std::string>& flags) {
  std::vector<Factor> factors;
  for (const std::string& text : flags) {
    BLENDSIM_ASSIGN_OR_RETURN(Factor factor, ParseFactorFlag(text));
    factors.push_back(factor);
  }
  if (!factors.empty()) BLENDSIM_RETURN_IF_ERROR(ValidateFactors(factors));
  return factors;
}

// The factors of a classic or optimal design: numeric ones (NAME:LOW:HIGH, or x1.. of
// --factors N) and categorical ones (NAME=LEVEL1,LEVEL2,...), in flag order. A point is given
// per factor: the coded value of a numeric factor, the level index of a categorical one
// (without categorical factors, the coded point).
struct DesignFactors {
  std::vector<Factor> numeric;
  FactorCoding coding;
  bool named = false;  // from --factor, not --factors N
  bool HasCategorical() const { return coding.HasCategorical(); }
  int size() const { return static_cast<int>(coding.factors.size()); }
};

absl::StatusOr<DesignFactors> ParseDesignFactors(const DesignFlags& f, int unnamed) {
  DesignFactors d;
  std::vector<ModelFactor> factors;
  for (const std::string& text : f.factors) {
    std::vector<std::string> levels;
    BLENDSIM_ASSIGN_OR_RETURN(Factor factor, ParseFactorFlag(text, &levels));
    if (levels.empty()) d.numeric.push_back(factor);
    factors.push_back({factor.name, levels});
  }
  d.named = !factors.empty();
  if (!d.named) {
    if (unnamed <= 0) {
      return absl::InvalidArgumentError(
          "give --factor COLUMN:LOW:HIGH (or COLUMN=LEVEL1,LEVEL2,... for a categorical factor) "
          "per factor or --factors N");
    }
    for (int j = 0; j < unnamed; ++j) {
      d.numeric.push_back({absl::StrCat("x", j + 1), -1, 1});
      factors.push_back({d.numeric.back().name});
    }
  }
  if (!d.numeric.empty()) BLENDSIM_RETURN_IF_ERROR(ValidateFactors(d.numeric));
  BLENDSIM_ASSIGN_OR_RETURN(d.coding, MakeFactorCoding(std::move(factors)));
  return d;
}

// The named and coded columns of a classic or optimal design (coded ones x1.. by factor
// number, numeric factors only) and the run rows from per-factor points.
void SetColumns(const DesignFactors& d, DesignOutput* out) {
  out->named = d.numeric;
  out->print_actual = d.named;
  for (int j = 0; j < d.size(); ++j) {
    if (d.coding.factors[j].IsCategorical()) {
      out->categorical.push_back(d.coding.factors[j]);
    } else {
      out->coded_names.push_back(absl::StrCat("x", j + 1));
    }
  }
}

RunRow PointRow(const DesignFactors& d, const Eigen::VectorXd& point) {
  RunRow r;
  r.coded.resize(d.coding.num_numeric);
  for (int j = 0; j < d.size(); ++j) {
    const ModelFactor& factor = d.coding.factors[j];
    if (factor.IsCategorical()) {
      r.levels.push_back(factor.levels[static_cast<int>(std::lround(point(j)))]);
    } else {
      r.coded(d.coding.numeric_index[j]) = point(j);
    }
  }
  r.actual = CodedToActual(Eigen::MatrixXd(r.coded.transpose()), d.numeric).row(0).transpose();
  return r;
}

// A keyword model (linear, 2fi, quadratic, cubic) over categorical factors leaves out the powers
// of a categorical factor (it has none); a term list is taken as written (ExpandModel refuses
// such a power by name).
absl::StatusOr<CategoricalModel> DesignModel(const std::string& spec, const FactorCoding& coding) {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<Term> terms,
                            ParseModel(spec, static_cast<int>(coding.factors.size())));
  if (spec == "linear" || spec == "2fi" || spec == "quadratic" || spec == "cubic") {
    std::erase_if(terms, [&coding](const Term& t) {
      for (size_t j = 0; j < t.powers.size(); ++j) {
        if (coding.factors[j].IsCategorical() && t.powers[j] > 1) return true;
      }
      return false;
    });
  }
  return ExpandModel(coding, std::move(terms));
}

absl::Status CheckRange(const std::string& flag, int value, int low, int high) {
  if (value < low || value > high) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " must be in [", low, ", ", high, "], got ", value));
  }
  return absl::OkStatus();
}

EvaluationOptions EvaluationFlags(const DesignFlags& f) {
  EvaluationOptions o;
  o.signal_to_noise = f.signal_to_noise;
  o.alpha = f.significance;
  o.fds_fractions = 101;  // the figure's curve; the text and JSON show every tenth
  return o;
}

std::string ModelText(const std::vector<std::string>& names) { return absl::StrJoin(names, " + "); }

// Blocks and evaluation of a design over `region` (the numeric factors' box); `points` per
// factor (DesignFactors).
absl::Status BlockAndEvaluate(const DesignFlags& f, const DesignFactors& d,
                              const Eigen::MatrixXd& points, const DesignRegion& region,
                              DesignOutput* out) {
  if (f.blocks == 1 && !f.evaluate) return absl::OkStatus();
  BLENDSIM_ASSIGN_OR_RETURN(CategoricalModel model, DesignModel(DefaultModel(f), d.coding));
  out->model = ModelText(model.column_names);
  const Eigen::MatrixXd coordinates = DesignCoordinates(d.coding, points);
  if (f.blocks > 1) {
    BLENDSIM_ASSIGN_OR_RETURN(Blocking b, AssignBlocks(coordinates, model.columns, f.blocks));
    for (size_t i = 0; i < out->rows.size(); ++i) out->rows[i].block = b.block[i];
    out->blocking = b;
  }
  if (f.evaluate) {
    std::string where = "the coded factor box [-1, 1]^" + std::to_string(region.num_factors());
    for (const LinearConstraint& c : region.constraints) absl::StrAppend(&where, ", ", c.text);
    DesignEvaluation e;
    if (d.HasCategorical()) {
      BLENDSIM_ASSIGN_OR_RETURN(
          e, EvaluateCategoricalDesign(model, points, region, EvaluationFlags(f)));
      absl::StrAppend(&where, " x every level combination of ",
                      absl::StrJoin(out->categorical, ", ",
                                    [](std::string* o, const ModelFactor& c) {
                                      absl::StrAppend(o, c.name, " (", c.levels.size(), ")");
                                    }),
                      ", equally weighted");
    } else {
      BLENDSIM_ASSIGN_OR_RETURN(e,
                                EvaluateDesign(points, model.columns, region, EvaluationFlags(f)));
    }
    out->evaluation = EvaluationReport{e, out->model, where, std::nullopt};
  }
  return absl::OkStatus();
}

// `count` copies of the design, standard orders continued (replicate r numbers its runs
// r n + 1 .. (r + 1) n).
Design Replicate(const Design& d, int count) {
  Design r;
  const int n = d.num_runs();
  r.coded.resize(static_cast<Eigen::Index>(n) * count, d.coded.cols());
  for (int c = 0; c < count; ++c) {
    r.coded.middleRows(static_cast<Eigen::Index>(c) * n, n) = d.coded;
    for (int i = 0; i < n; ++i) {
      r.standard_order.push_back(c * n + d.standard_order[i]);
      r.point_type.push_back(d.point_type[i]);
    }
  }
  return r;
}

// The numeric design crossed with every level combination of the categorical factors (the
// numeric runs fastest); standard orders continued per combination as in Replicate.
absl::StatusOr<Design> CrossDesign(const DesignFactors& d, const Design& numeric) {
  if (!d.HasCategorical()) return numeric;
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd points, CrossWithLevels(d.coding, numeric.coded));
  Design crossed = Replicate(numeric, static_cast<int>(points.rows() / numeric.num_runs()));
  crossed.coded = std::move(points);
  return crossed;
}

absl::StatusOr<DesignOutput> ClassicDesign(const DesignFlags& f) {
  int unnamed = f.num_factors;
  if (f.type == "full" && !f.levels.empty() && f.factors.empty()) {
    unnamed = static_cast<int>(f.levels.size());
  }
  BLENDSIM_ASSIGN_OR_RETURN(const DesignFactors factors, ParseDesignFactors(f, unnamed));
  const int k = factors.coding.num_numeric;
  if (k == 0 && f.type != "full") {
    return absl::InvalidArgumentError(
        absl::StrCat("--type ", f.type,
                     " needs a numeric factor; categorical factors alone make a full "
                     "(general) factorial: --type full"));
  }
  BLENDSIM_RETURN_IF_ERROR(CheckRange("--replicates", f.replicates, 1, 100));
  absl::StatusOr<Design> design;
  CcdOptions ccd;
  if (f.type == "bbd") {
    design = BoxBehnken(k, f.center < 0 ? 3 : f.center);
  } else if (f.type == "ccd") {
    if (f.ccd_type == "circumscribed" || f.ccd_type == "ccc") {
      ccd.type = CcdType::kCircumscribed;
    } else if (f.ccd_type == "inscribed" || f.ccd_type == "cci") {
      ccd.type = CcdType::kInscribed;
    } else if (f.ccd_type == "face" || f.ccd_type == "face-centred" || f.ccd_type == "ccf") {
      ccd.type = CcdType::kFaceCentred;
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          "--ccd-type must be circumscribed, inscribed or face, got '", f.ccd_type, "'"));
    }
    ccd.center_points = f.center < 0 ? 6 : f.center;
    if (f.alpha > 0) ccd.alpha = f.alpha;
    ccd.generators = f.generators;
    design = CentralComposite(k, ccd);
  } else if (f.type == "full") {
    std::vector<int> levels = f.levels;
    if (levels.empty()) levels.assign(k, 2);
    if (static_cast<int>(levels.size()) != k) {
      return absl::InvalidArgumentError(
          absl::StrCat("--levels gives ", levels.size(), " values for ", k, " numeric factors",
                       factors.HasCategorical()
                           ? " (a categorical factor's levels are its --factor NAME=A,B,...)"
                           : ""));
    }
    if (k == 0) {
      design = Design{Eigen::MatrixXd(1, 0), {1}, {PointType::kFactorial}};
    } else {
      design = FullFactorial(levels);
    }
    if (design.ok() && f.center > 0) design = AddCenterPoints(*design, f.center);
  } else if (f.type == "fractional") {
    design = FractionalFactorial(k, f.generators);
    if (design.ok() && f.center > 0) design = AddCenterPoints(*design, f.center);
  } else {
    design = LatinHypercube(f.runs == 0 ? 10 : f.runs, k, f.seed);
  }
  if (!design.ok()) return design.status();
  BLENDSIM_ASSIGN_OR_RETURN(const Design crossed, CrossDesign(factors, *design));
  const Design replicated = Replicate(crossed, f.replicates);
  const Design d = f.randomize ? Randomize(replicated, f.seed) : replicated;
  DesignOutput out;
  out.type = f.type;
  SetColumns(factors, &out);
  out.has_std = out.has_type = true;
  out.heading =
      absl::StrCat(f.type, " design: ", d.num_runs(), " runs, ", factors.size(), " factors");
  if (factors.HasCategorical()) {
    absl::StrAppend(
        &out.heading, " (", k, " numeric x ", crossed.num_runs() / std::max(1, design->num_runs()),
        " level combinations of ",
        absl::StrJoin(out.categorical, ", ",
                      [](std::string* o, const ModelFactor& c) { absl::StrAppend(o, c.name); }),
        ")");
  }
  if (f.type == "ccd")
    absl::StrAppend(&out.heading, absl::StrFormat(", alpha = %.4f", CcdAlpha(k, ccd)));
  if (f.replicates > 1) absl::StrAppend(&out.heading, ", ", f.replicates, " replicates");
  if (f.randomize) absl::StrAppend(&out.heading, ", randomised (seed ", f.seed, ")");
  for (int i = 0; i < d.num_runs(); ++i) {
    RunRow r = PointRow(factors, d.coded.row(i).transpose());
    r.run = i + 1;
    r.standard_order = d.standard_order[i];
    r.point_type = PointTypeName(d.point_type[i]);
    out.rows.push_back(r);
  }
  DesignRegion region{factors.numeric, {}};
  BLENDSIM_RETURN_IF_ERROR(BlockAndEvaluate(f, factors, d.coded, region, &out));
  return out;
}

// The candidates of an optimal design as per-factor points (DesignFactors): a user's list
// (numeric columns in actual units, a categorical factor's column naming its levels) or the
// grid of the numeric region crossed with every level combination.
absl::StatusOr<CandidateSet> OptimalCandidates(const DesignFlags& f, const DesignFactors& d,
                                               const DesignRegion& region,
                                               const CategoricalModel& model, OptimalInfo* info) {
  if (!f.candidates.empty()) {
    if (!f.levels.empty()) {
      return absl::InvalidArgumentError("give --candidates FILE or --levels L, not both");
    }
    auto in_file = [&f](const absl::Status& s) {
      return absl::InvalidArgumentError(
          absl::StrCat("--candidates ", f.candidates, ": ", s.message()));
    };
    BLENDSIM_ASSIGN_OR_RETURN(Table table, ReadCsv(f.candidates));
    Eigen::MatrixXd actual(table.rows.size(), d.numeric.size());
    for (size_t j = 0; j < d.numeric.size(); ++j) {
      absl::StatusOr<Eigen::VectorXd> column = table.Numeric(d.numeric[j].name);
      if (!column.ok()) return in_file(column.status());
      actual.col(static_cast<Eigen::Index>(j)) = *column;
    }
    absl::StatusOr<CandidateSet> set = FilterCandidates(region, ActualToCoded(actual, d.numeric));
    if (!set.ok()) return in_file(set.status());
    info->candidates = f.candidates;
    if (!d.HasCategorical()) return set;
    CandidateSet points{Eigen::MatrixXd(set->coded.rows(), d.size()), set->source_row,
                        set->removed};
    for (int j = 0; j < d.size(); ++j) {
      const ModelFactor& factor = d.coding.factors[j];
      if (!factor.IsCategorical()) {
        points.coded.col(j) = set->coded.col(d.coding.numeric_index[j]);
        continue;
      }
      absl::StatusOr<std::vector<std::string>> column = table.Text(factor.name);
      if (!column.ok()) return in_file(column.status());
      for (Eigen::Index i = 0; i < points.coded.rows(); ++i) {
        const int row = set->source_row[i];
        absl::StatusOr<int> level =
            LevelIndex(factor, (*column)[row], absl::StrCat("row ", row + 1));
        if (!level.ok()) return in_file(level.status());
        points.coded(i, j) = *level;
      }
    }
    return points;
  }
  int max_power = 1;
  for (const Term& t : model.columns) {
    for (int power : t.powers) max_power = std::max(max_power, power);
  }
  if (f.levels.size() > 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--levels for ", f.type, " takes one value (levels per factor), got ", f.levels.size()));
  }
  const int levels = f.levels.empty() ? std::max(3, max_power + 1) : f.levels[0];
  info->candidates = absl::StrCat(levels, "-level grid");
  if (d.coding.num_numeric == 0) {
    return absl::InvalidArgumentError(
        "an optimal design needs a numeric factor; categorical factors alone make a full "
        "(general) factorial: --type full");
  }
  BLENDSIM_ASSIGN_OR_RETURN(CandidateSet grid, GridCandidates(region, levels));
  if (!d.HasCategorical()) return grid;
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd crossed, CrossWithLevels(d.coding, grid.coded));
  const int combinations = static_cast<int>(crossed.rows() / grid.coded.rows());
  // Candidate numbers: the grid's standard order, then per level combination.
  const int grid_size = static_cast<int>(std::lround(std::pow(levels, d.coding.num_numeric)));
  CandidateSet points{std::move(crossed), {}, grid.removed * combinations};
  for (int c = 0; c < combinations; ++c) {
    for (int row : grid.source_row) points.source_row.push_back(c * grid_size + row);
  }
  absl::StrAppend(&info->candidates, " x ", combinations, " level combinations");
  return points;
}

absl::StatusOr<DesignOutput> OptimalDesignCommand(const DesignFlags& f) {
  BLENDSIM_ASSIGN_OR_RETURN(const DesignFactors factors, ParseDesignFactors(f, f.num_factors));
  const int k = factors.coding.num_numeric;
  DesignRegion region{factors.numeric, {}};
  for (const std::string& text : f.constraints) {
    BLENDSIM_ASSIGN_OR_RETURN(LinearConstraint c, ParseLinearConstraint(text, factors.numeric));
    region.constraints.push_back(c);
  }
  BLENDSIM_RETURN_IF_ERROR(CheckRange("--starts", f.starts, 1, 1000));
  const std::string model_spec = DefaultModel(f);
  BLENDSIM_ASSIGN_OR_RETURN(const CategoricalModel model, DesignModel(model_spec, factors.coding));
  const int p = static_cast<int>(model.columns.size());
  OptimalInfo info;
  info.criterion = f.type == "d-optimal" ? "D" : "I";
  const bool from_file = !f.candidates.empty();
  BLENDSIM_ASSIGN_OR_RETURN(const CandidateSet candidates,
                            OptimalCandidates(f, factors, region, model, &info));
  info.candidate_count = static_cast<int>(candidates.coded.rows());
  info.removed = candidates.removed;
  for (const LinearConstraint& c : region.constraints) info.constraints.push_back(c.text);

  const Eigen::MatrixXd f_rows = CategoricalModelMatrix(model, candidates.coded);
  OptimalDesignOptions o;
  o.criterion = f.type == "d-optimal" ? OptimalityCriterion::kD : OptimalityCriterion::kI;
  o.runs = f.runs == 0 ? p + 5 : f.runs;
  o.starts = f.starts;
  o.seed = f.seed;
  std::string region_text = absl::StrCat("the coded factor box [-1, 1]^", k);
  for (const LinearConstraint& c : region.constraints) absl::StrAppend(&region_text, ", ", c.text);
  if (factors.HasCategorical()) absl::StrAppend(&region_text, " x every level combination");
  if (from_file) {
    // A user's list is the region (as AlgDesign's optFederov averages over its candidates).
    o.moments = PointMoments(f_rows);
    region_text = absl::StrCat("the ", candidates.coded.rows(), " candidates of ", f.candidates);
  } else {
    BLENDSIM_ASSIGN_OR_RETURN(o.moments, CategoricalRegionMoments(model, region));
  }
  BLENDSIM_ASSIGN_OR_RETURN(OptimalDesign design, SelectOptimalDesign(f_rows, o));
  info.log_det = design.log_det;
  info.best_start = design.best_start + 1;

  Eigen::MatrixXd points(o.runs, factors.size());
  for (int i = 0; i < o.runs; ++i) points.row(i) = candidates.coded.row(design.candidate[i]);
  Eigen::MatrixXd run_order = points;
  std::vector<int> order(o.runs);
  for (int i = 0; i < o.runs; ++i) order[i] = i;
  if (f.randomize) {
    Design shuffled;
    shuffled.coded = points;
    shuffled.standard_order = order;
    shuffled.point_type.assign(o.runs, PointType::kSample);
    shuffled = Randomize(std::move(shuffled), f.seed);
    order = shuffled.standard_order;
    run_order = shuffled.coded;
  }
  DesignOutput out;
  out.type = f.type;
  SetColumns(factors, &out);
  out.has_candidate = true;
  out.heading = absl::StrCat(
      f.type, " design: ", o.runs, " runs, ", factors.size(), " factors, model ", model_spec, " (",
      p, factors.HasCategorical() ? " columns, effect-coded" : " terms",
      "), modified Fedorov exchange, ", o.starts, " starts (seed ", f.seed, ")");
  if (f.randomize) absl::StrAppend(&out.heading, ", randomised");
  out.notes.push_back(absl::StrCat(
      "candidates: ", info.candidate_count, " from ", info.candidates,
      info.removed > 0 ? absl::StrCat(" (", info.removed, " outside the constraints removed)")
                       : ""));
  for (const LinearConstraint& c : region.constraints) {
    out.notes.push_back(absl::StrCat("constraint: ", c.text, " (actual units)"));
  }
  if (o.criterion == OptimalityCriterion::kI) {
    out.notes.push_back(absl::StrCat(
        "I criterion averaged over ", region_text,
        from_file ? ""
                  : (region.constraints.empty() ? " (exact moments)" : " (midpoint quadrature)")));
  }
  for (int i = 0; i < o.runs; ++i) {
    RunRow r = PointRow(factors, run_order.row(i).transpose());
    r.run = i + 1;
    r.candidate = candidates.source_row[design.candidate[order[i]]] + 1;
    out.rows.push_back(r);
  }
  out.optimal = info;
  BLENDSIM_RETURN_IF_ERROR(BlockAndEvaluate(f, factors, run_order, region, &out));
  if (out.evaluation) {
    if (from_file) {
      // Averages over the user's candidates, as the search did.
      BLENDSIM_ASSIGN_OR_RETURN(
          out.evaluation->evaluation,
          EvaluateModelMatrix(CategoricalModelMatrix(model, run_order), model.column_names, true,
                              f_rows, f_rows, o.moments, EvaluationFlags(f)));
      out.evaluation->region = region_text;
    }
    absl::StatusOr<ApproximateDesign> approx = ApproximateDOptimum(f_rows, 2000, 1e-3);
    if (approx.ok() && approx->max_variance <= p * (1 + 1e-3)) {
      const double ln_m = out.evaluation->evaluation.log_det - p * std::log(o.runs);
      out.evaluation->relative_d_efficiency = std::exp((ln_m - approx->log_det) / p);
    }
  }
  return out;
}

// " (8 vertices, 12 edge centroids, overall centroid)" for an extreme-vertices design, counting
// blends (each blend's runs are consecutive).
std::string PointCounts(const MixtureDesign& d) {
  std::vector<MixturePointType> types;
  for (int i = 0; i < d.num_runs(); ++i) {
    if (i == 0 || d.mixture_point[i] != d.mixture_point[i - 1]) types.push_back(d.point_type[i]);
  }
  const auto count = [&](MixturePointType t) { return std::count(types.begin(), types.end(), t); };
  std::string s = absl::StrCat(" (", count(MixturePointType::kVertex), " vertices");
  if (const auto edges = count(MixturePointType::kEdgeCentroid); edges > 0) {
    absl::StrAppend(&s, ", ", edges, " edge centroids");
  }
  if (const auto faces = count(MixturePointType::kFaceCentroid); faces > 0) {
    absl::StrAppend(&s, ", ", faces, " face centroids");
  }
  if (count(MixturePointType::kCentroid) > 0) absl::StrAppend(&s, ", overall centroid");
  return s + ")";
}

absl::StatusOr<DesignOutput> MixtureDesignCommand(const DesignFlags& f) {
  MixtureOptions o;
  for (const std::string& text : f.components) {
    if (text.find(':') == std::string::npos) {
      o.components.push_back({text, 0, 1});
      continue;
    }
    BLENDSIM_ASSIGN_OR_RETURN(Factor c, ParseFactorFlag(text));
    o.components.push_back({c.name, c.low, c.high});
  }
  if (o.components.empty()) {
    for (int j = 0; j < f.num_factors; ++j)
      o.components.push_back({absl::StrCat("x", j + 1), 0, 1});
  }
  if (o.components.size() < 2) {
    return absl::InvalidArgumentError(
        "give --component NAME[:LOW:HIGH] per component (fractions) or --factors N");
  }
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<Factor> process, ParseFactors(f.process));
  o.process_factors = static_cast<int>(process.size());
  o.add_centroid = f.centroid;
  o.axial_check_points = f.check_blends;
  const bool extreme = f.type == "extreme-vertices";
  absl::StatusOr<MixtureDesign> design =
      f.type == "simplex-lattice" ? SimplexLattice(f.degree, o)
      : extreme ? ExtremeVertices(o, f.edge_centroids, f.face_centroids ? f.max_face_dimension : 0)
                : SimplexCentroid(o);
  if (!design.ok()) {
    const absl::string_view m = design.status().message();
    const bool about_components =
        absl::StartsWith(m, "components[") || absl::StartsWith(m, "the lower") ||
        absl::StartsWith(m, "the upper") || absl::StartsWith(m, "the component");
    if (about_components) return absl::InvalidArgumentError(absl::StrCat("--component: ", m));
    return design.status();
  }
  BLENDSIM_ASSIGN_OR_RETURN(PseudoComponents pc, ImpliedBounds(o.components));
  const int q = design->num_components();
  const int r = design->num_process_factors();
  const Eigen::MatrixXd process_actual = CodedToActual(design->process, process);
  DesignOutput out;
  out.type = f.type;
  for (int j = 0; j < q; ++j) out.named.push_back({o.components[j].name, pc.lower[j], pc.upper[j]});
  for (const Factor& p : process) out.named.push_back(p);
  for (int j = 0; j < q; ++j) out.coded_names.push_back(absl::StrCat("x", j + 1, "'"));
  for (int j = 0; j < r; ++j) out.coded_names.push_back(absl::StrCat("z", j + 1));
  out.has_type = out.has_blend = true;
  out.heading = absl::StrCat(
      f.type, " design: ", design->num_runs(), " runs, ", q, " components",
      f.type == "simplex-lattice" ? absl::StrCat(" {", q, ", ", f.degree, "}") : std::string(),
      extreme ? PointCounts(*design) : std::string(),
      r > 0 ? absl::StrCat(", ", r, r == 1 ? " process factor" : " process factors", " (2^", r,
                           " settings per blend)")
            : std::string());
  out.notes.push_back(absl::StrFormat(
      "L-pseudocomponents x' = (x - L) / %.6g; implied bounds: %s", pc.range,
      absl::StrJoin(out.named.begin(), out.named.begin() + q, ", ",
                    [](std::string* s, const Factor& c) {
                      absl::StrAppend(s, c.name, " [", absl::StrFormat("%.6g", c.low), ", ",
                                      absl::StrFormat("%.6g", c.high), "]");
                    })));
  for (int i = 0; i < design->num_runs(); ++i) {
    RunRow row;
    row.run = i + 1;
    row.point_type = MixturePointTypeName(design->point_type[i]);
    row.blend = design->mixture_point[i];
    row.actual.resize(q + r);
    row.actual << design->actual.row(i).transpose(), process_actual.row(i).transpose();
    row.coded.resize(q + r);
    row.coded << design->pseudo.row(i).transpose(), design->process.row(i).transpose();
    out.rows.push_back(row);
  }
  if (f.blocks > 1 || f.evaluate) {
    BLENDSIM_ASSIGN_OR_RETURN(ScheffeOrder order, ParseScheffeOrder(DefaultModel(f)));
    const std::vector<Term> terms = ScheffeModel(q, order, r);
    std::vector<std::string> names;
    for (const Term& t : terms) names.push_back(MixtureTermName(t, q));
    out.model = ModelText(names) + " (Scheffé, L-pseudocomponents)";
    const Eigen::MatrixXd x = ModelMatrix(terms, design->ModelCoordinates());
    if (f.blocks > 1) {
      BLENDSIM_ASSIGN_OR_RETURN(Blocking b, BlockDOptimal(x, f.blocks));
      for (size_t i = 0; i < out.rows.size(); ++i) out.rows[i].block = b.block[i];
      out.blocking = b;
    }
    if (f.evaluate) {
      // A simplex design's region is the L-pseudocomponent simplex (exact moments); an
      // extreme-vertices region is no simplex and is sampled uniformly.
      const std::string process_cube =
          r > 0 ? absl::StrCat(" x the process cube [-1, 1]^", r) : std::string();
      absl::StatusOr<MixtureRegion> region =
          extreme ? SampledMixtureRegion(terms, o.components, r, kRegionDraws, f.seed)
                  : MixtureEvaluationRegion(terms, q, r);
      if (!region.ok()) return region.status();
      BLENDSIM_ASSIGN_OR_RETURN(
          DesignEvaluation e,
          EvaluateModelMatrix(x, names, false, region->region, region->quadrature, region->moments,
                              EvaluationFlags(f)));
      std::string where =
          absl::StrCat("the pseudocomponent simplex", process_cube,
                       " (D-efficiency's 100 % yardstick is for coded [-1, 1] factors)");
      if (extreme) {
        where = absl::StrCat(
            "the constrained mixture region (the implied bounds above, sum = 1)", process_cube,
            ", sampled uniformly: ", region->draws, " draws (seed ", region->seed, ") by ",
            region->method,
            region->acceptance > 0
                ? absl::StrFormat(" (acceptance %.1f %%)", 100 * region->acceptance)
                : std::string(),
            "; the I criterion and the FDS quantiles are Monte Carlo estimates, the maximum SPV "
            "is over the vertices, edge centroids, ",
            q >= 4 ? "2-face centroids, " : "",
            "the centroid and the draws "
            "(D-efficiency's 100 % yardstick is for coded [-1, 1] factors)");
      }
      out.evaluation = EvaluationReport{e, out.model, where, std::nullopt};
      if (extreme) {
        out.evaluation->sample = EvaluationReport::Sample{.draws = region->draws,
                                                          .seed = region->seed,
                                                          .method = region->method,
                                                          .acceptance = region->acceptance};
      }
    }
  }
  return out;
}

std::vector<std::string> IdHeader(const DesignOutput& out) {
  std::vector<std::string> h = {"run"};
  if (out.has_std) h.push_back("std");
  if (out.has_candidate) h.push_back("candidate");
  if (out.has_type) h.push_back("type");
  if (out.has_blend) h.push_back("blend");
  if (out.blocking) h.push_back("block");
  return h;
}

std::vector<std::string> IdCells(const DesignOutput& out, const RunRow& r) {
  std::vector<std::string> c = {absl::StrCat(r.run)};
  if (out.has_std) c.push_back(absl::StrCat(r.standard_order));
  if (out.has_candidate) c.push_back(absl::StrCat(r.candidate));
  if (out.has_type) c.push_back(r.point_type);
  if (out.has_blend) c.push_back(absl::StrCat(r.blend));
  if (out.blocking) c.push_back(absl::StrCat(r.block));
  return c;
}

void PrintBlocking(const Blocking& b, std::ostream& os) {
  os << "blocks: " << b.num_blocks << " by " << b.method;
  if (!b.generators.empty()) {
    os << " (generators " << absl::StrJoin(b.generators, ", ")
       << "; confounded with blocks: " << absl::StrJoin(b.confounded, ", ") << ")";
  }
  os << (b.orthogonal ? ", orthogonal to the model" : ", not orthogonal to the model") << "\n";
}

void PrintText(const DesignOutput& out) {
  std::vector<std::string> header = IdHeader(out);
  if (out.print_actual) {
    for (const Factor& fa : out.named) header.push_back(fa.name);
  }
  for (const ModelFactor& c : out.categorical) header.push_back(c.name);
  header.insert(header.end(), out.coded_names.begin(), out.coded_names.end());
  TextTable t(header);
  for (const RunRow& r : out.rows) {
    std::vector<std::string> row = IdCells(out, r);
    if (out.print_actual) {
      for (Eigen::Index j = 0; j < r.actual.size(); ++j) {
        row.push_back(absl::StrFormat("%.4g", r.actual(j)));
      }
    }
    row.insert(row.end(), r.levels.begin(), r.levels.end());
    for (Eigen::Index j = 0; j < r.coded.size(); ++j) row.push_back(Fixed(r.coded(j), 4));
    t.Add(row);
  }
  std::cout << out.heading << "\n";
  for (const std::string& note : out.notes) std::cout << note << "\n";
  if (out.blocking) PrintBlocking(*out.blocking, std::cout);
  t.Print(std::cout);
  if (out.evaluation) PrintEvaluation(*out.evaluation, std::cout);
}

void PrintCsv(const DesignOutput& out) {
  std::vector<std::string> header = IdHeader(out);
  for (const Factor& fa : out.named) header.push_back(fa.name);
  for (const ModelFactor& c : out.categorical) header.push_back(c.name);
  std::cout << absl::StrJoin(header, ",") << "\n";
  for (const RunRow& r : out.rows) {
    std::vector<std::string> row = IdCells(out, r);
    for (Eigen::Index j = 0; j < r.actual.size(); ++j) {
      row.push_back(absl::StrFormat("%.6g", r.actual(j)));
    }
    row.insert(row.end(), r.levels.begin(), r.levels.end());
    std::cout << absl::StrJoin(row, ",") << "\n";
  }
}

void PrintJson(const DesignOutput& out) {
  Json j;
  j.BeginObject().Key("type").String(out.type).Key("factors").BeginArray();
  for (const Factor& fa : out.named) {
    j.BeginObject()
        .Key("name")
        .String(fa.name)
        .Key("low")
        .Number(fa.low)
        .Key("high")
        .Number(fa.high)
        .EndObject();
  }
  for (const ModelFactor& c : out.categorical) {
    j.BeginObject().Key("name").String(c.name).Key("levels").Strings(c.levels).EndObject();
  }
  j.EndArray();
  if (!out.model.empty()) j.Key("model").String(out.model);
  if (out.optimal) {
    const OptimalInfo& o = *out.optimal;
    j.Key("optimal")
        .BeginObject()
        .Key("criterion")
        .String(o.criterion)
        .Key("algorithm")
        .String("modified Fedorov exchange")
        .Key("candidates")
        .String(o.candidates)
        .Key("candidate_count")
        .Int(o.candidate_count)
        .Key("removed_by_constraints")
        .Int(o.removed)
        .Key("constraints")
        .Strings(o.constraints)
        .Key("log_det")
        .Number(o.log_det)
        .Key("best_start")
        .Int(o.best_start)
        .EndObject();
  }
  if (out.blocking) {
    const Blocking& b = *out.blocking;
    j.Key("blocking")
        .BeginObject()
        .Key("blocks")
        .Int(b.num_blocks)
        .Key("method")
        .String(b.method)
        .Key("generators")
        .Strings(b.generators)
        .Key("confounded")
        .Strings(b.confounded)
        .Key("orthogonal")
        .Bool(b.orthogonal)
        .EndObject();
  }
  j.Key("coded_names").Strings(out.coded_names).Key("runs").BeginArray();
  for (const RunRow& r : out.rows) {
    j.BeginObject().Key("run").Int(r.run);
    if (out.has_std) j.Key("standard_order").Int(r.standard_order);
    if (out.has_candidate) j.Key("candidate").Int(r.candidate);
    if (out.has_type) j.Key("point_type").String(r.point_type);
    if (out.has_blend) j.Key("blend").Int(r.blend);
    if (out.blocking) j.Key("block").Int(r.block);
    j.Key("coded").Numbers(r.coded).Key("actual").Numbers(r.actual);
    if (!out.categorical.empty()) j.Key("levels").Strings(r.levels);
    j.EndObject();
  }
  j.EndArray();
  if (out.evaluation) {
    j.Key("evaluation");
    EvaluationJson(*out.evaluation, j);
  }
  j.EndObject();
  std::cout << j.str() << "\n";
}

absl::Status RunDesign(const DesignFlags& f) {
  const std::vector<std::string> types = {"bbd",
                                          "ccd",
                                          "full",
                                          "fractional",
                                          "lhs",
                                          "d-optimal",
                                          "i-optimal",
                                          "simplex-lattice",
                                          "simplex-centroid",
                                          "extreme-vertices"};
  if (std::find(types.begin(), types.end(), f.type) == types.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--type must be ", kTypes, ", got '", f.type, "'"));
  }
  BLENDSIM_RETURN_IF_ERROR(CheckRange("--blocks", f.blocks, 1, 64));
  if (!f.plot.empty()) {
    BLENDSIM_RETURN_IF_ERROR(plot::CheckPlotPath(f.plot, "--plot"));
    if (!f.evaluate) {
      return absl::InvalidArgumentError(
          "--plot draws the fraction-of-design-space curve of --evaluate: give --evaluate");
    }
  }
  if (f.runs < 0) return CheckRange("--runs", f.runs, 1, 10000);
  if (!IsOptimal(f.type) && (!f.candidates.empty() || !f.constraints.empty())) {
    return absl::InvalidArgumentError(
        "--candidates and --constraint apply to --type d-optimal and i-optimal");
  }
  if (!IsMixture(f.type) && (!f.components.empty() || !f.process.empty())) {
    return absl::InvalidArgumentError(
        "--component and --process apply to --type simplex-lattice, simplex-centroid and "
        "extreme-vertices");
  }
  if (f.replicates != 1 && (IsOptimal(f.type) || IsMixture(f.type))) {
    return absl::InvalidArgumentError(
        "--replicates applies to --type bbd, ccd, full, fractional and lhs (an optimal design "
        "repeats candidates itself; give --runs)");
  }
  if ((f.edge_centroids || f.face_centroids) && f.type != "extreme-vertices") {
    return absl::InvalidArgumentError(
        "--edge-centroids and --face-centroids apply to --type extreme-vertices");
  }
  absl::StatusOr<DesignOutput> out;
  if (IsOptimal(f.type)) {
    out = OptimalDesignCommand(f);
  } else if (IsMixture(f.type)) {
    out = MixtureDesignCommand(f);
  } else {
    out = ClassicDesign(f);
  }
  if (!out.ok()) return out.status();
  std::optional<plot::FigureContents> figure;
  if (!f.plot.empty()) {
    const DesignEvaluation& e = out->evaluation->evaluation;
    plot::FdsPlot fds;
    fds.title = absl::StrCat("Fraction of design space: ", f.type, ", ", e.runs, " runs, model ",
                             out->evaluation->model);
    for (const FdsPoint& p : e.fds) {
      fds.fraction.push_back(p.fraction);
      fds.spv.push_back(p.spv);
    }
    fds.parameters = e.parameters;
    BLENDSIM_ASSIGN_OR_RETURN(figure, plot::FdsPng(fds, f.plot));
  }
  if (f.json) {
    PrintJson(*out);
  } else if (f.csv) {
    PrintCsv(*out);
  } else {
    PrintText(*out);
    if (figure) {
      std::cout << "\n";
      PrintFigure(std::cout, *figure);
    }
  }
  return absl::OkStatus();
}

}  // namespace

void AddDesignCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<DesignFlags>();
  CLI::App* cmd = qbd->add_subcommand("design", "generate a design (coded and actual units)");
  cmd->add_option("--type", f->type, absl::StrCat(kTypes, " (default bbd)"));
  cmd->add_option("--factor", f->factors,
                  "NAME:LOW:HIGH, or NAME=LEVEL1,LEVEL2,... for a categorical factor (crossed "
                  "with the numeric design; optimal designs choose from the crossed candidates), "
                  "once per factor");
  cmd->add_option("--factors", f->num_factors,
                  "number of factors (coded units only) or of mixture components");
  cmd->add_option("--center", f->center,
                  "centre points (default 3 for bbd, 6 for ccd, 0 otherwise)");
  cmd->add_option("--ccd-type", f->ccd_type, "circumscribed | inscribed | face");
  cmd->add_option("--alpha", f->alpha, "CCD axial distance (default rotatable F^(1/4))");
  cmd->add_option("--generator", f->generators,
                  "fractional generator, e.g. D=ABC (repeat for each generated factor)");
  cmd->add_option("--levels", f->levels,
                  "levels per factor for --type full (default 2); for d-/i-optimal one value, "
                  "the candidate grid's levels per factor in [2, 21] (default 3, more for "
                  "cubic terms)")
      ->delimiter(',');
  cmd->add_option("--runs", f->runs,
                  "runs for lhs (default 10) and d-/i-optimal (default terms + 5)");
  cmd->add_option("--replicates", f->replicates,
                  "copies of the whole design for bbd, ccd, full, fractional and lhs, 1..100 "
                  "(default 1)");
  cmd->add_option("--seed", f->seed, "seed for --randomize, lhs and the optimal search");
  cmd->add_flag("--randomize", f->randomize, "randomise the run order (seeded)");
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->add_flag("--csv", f->csv, "print CSV (actual units)");
  cmd->add_option("--model", f->model,
                  "model for optimal designs, blocks and --evaluate: linear, 2fi, quadratic or "
                  "a term list (x1,x2,x1x2); for mixtures linear, quadratic or special-cubic "
                  "(Scheffé). Default quadratic (2fi for a two-level full factorial, linear for "
                  "fractional and lhs)");
  cmd->add_option("--candidates", f->candidates,
                  "CSV of candidate points for d-/i-optimal, one column per factor name "
                  "(actual units)");
  cmd->add_option("--constraint", f->constraints,
                  "linear constraint in actual units removing candidates, e.g. "
                  "\"1*x1+1*x2<=1.5\" (x1.. or factor names; repeatable)");
  cmd->add_option("--starts", f->starts, "random starts of the exchange, 1..1000 (default 20)");
  cmd->add_option("--component", f->components,
                  "mixture component NAME[:LOW:HIGH] (fractions, default 0:1), once per component");
  cmd->add_option("--process", f->process,
                  "process factor NAME:LOW:HIGH crossed with the mixture (2-level factorial)");
  cmd->add_option("--degree", f->degree, "simplex-lattice degree m, 1..10 (default 2)");
  cmd->add_flag("--centroid", f->centroid,
                "add the overall centroid to a simplex lattice or extreme vertices (the mean of "
                "the vertices)");
  cmd->add_flag("--edge-centroids", f->edge_centroids,
                "extreme-vertices: add the midpoint of each edge of the region");
  cmd->add_flag("--face-centroids", f->face_centroids,
                "extreme-vertices, 4 or more components: add the centroid of each 2-dimensional "
                "face of the region (Snee & Marquardt; up to --max-face-dimension)");
  cmd->add_option("--max-face-dimension", f->max_face_dimension,
                  "with --face-centroids: faces of dimension 2..D, D <= components - 2 "
                  "(default 2)");
  cmd->add_flag("--check-blends", f->check_blends,
                "add the axial check blends halfway between the centroid and each vertex");
  cmd->add_option("--blocks", f->blocks,
                  "number of blocks, 1..64 (confounding for two-level factorials, else a "
                  "D-optimal assignment)");
  cmd->add_flag("--evaluate", f->evaluate,
                "print efficiencies, VIF, power per term and the fraction-of-design-space "
                "quantiles for --model");
  cmd->add_option("--plot", f->plot,
                  "with --evaluate: write the fraction-of-design-space curve to FILE.png, .svg or "
                  ".pdf (caption in FILE.txt)");
  cmd->add_option("--signal-to-noise", f->signal_to_noise,
                  "delta / sigma for the power of --evaluate (default 2)");
  cmd->add_option("--significance", f->significance,
                  "alpha of each term's test for the power of --evaluate (default 0.05)");
  cmd->callback([f, exit_code] { Run("design", exit_code, [f] { return RunDesign(*f); }); });
}

}  // namespace blendsim::qbd::cli
