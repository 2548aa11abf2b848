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
  int runs = 0;  // 0: 10 for lhs, p + 5 for optimal designs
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
  int standard_order = 0;  // 0: none
  std::string point_type;  // empty: none
  int candidate = 0;       // 1-based candidate row, optimal designs
  int blend = 0;           // 1-based mixture blend, mixture designs
  int block = 0;           // 0: no blocks
  Eigen::VectorXd actual;  // one per named column
  Eigen::VectorXd coded;   // one per coded column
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

// Blocks and evaluation of a design in coded factor units over `region`.
absl::Status BlockAndEvaluate(const DesignFlags& f, const Eigen::MatrixXd& coded,
                              const DesignRegion& region, DesignOutput* out) {
  if (f.blocks == 1 && !f.evaluate) return absl::OkStatus();
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<Term> terms,
                            ParseModel(DefaultModel(f), region.num_factors()));
  std::vector<std::string> names;
  for (const Term& t : terms) names.push_back(TermName(t));
  out->model = ModelText(names);
  if (f.blocks > 1) {
    BLENDSIM_ASSIGN_OR_RETURN(Blocking b, AssignBlocks(coded, terms, f.blocks));
    for (size_t i = 0; i < out->rows.size(); ++i) out->rows[i].block = b.block[i];
    out->blocking = b;
  }
  if (f.evaluate) {
    BLENDSIM_ASSIGN_OR_RETURN(DesignEvaluation e,
                              EvaluateDesign(coded, terms, region, EvaluationFlags(f)));
    std::string where = "the coded factor box [-1, 1]^" + std::to_string(region.num_factors());
    for (const LinearConstraint& c : region.constraints) absl::StrAppend(&where, ", ", c.text);
    out->evaluation = EvaluationReport{e, out->model, where, std::nullopt};
  }
  return absl::OkStatus();
}

absl::StatusOr<DesignOutput> ClassicDesign(const DesignFlags& f) {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<Factor> factors, ParseFactors(f.factors));
  const bool named = !factors.empty();
  int k = factors.empty() ? f.num_factors : static_cast<int>(factors.size());
  if (f.type == "full" && !f.levels.empty() && factors.empty()) {
    k = static_cast<int>(f.levels.size());
  }
  if (k <= 0) {
    return absl::InvalidArgumentError("give --factor COLUMN:LOW:HIGH per factor or --factors N");
  }
  if (factors.empty()) {
    for (int j = 0; j < k; ++j) factors.push_back({absl::StrCat("x", j + 1), -1, 1});
  }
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
          absl::StrCat("--levels gives ", levels.size(), " values for ", k, " factors"));
    }
    design = FullFactorial(levels);
    if (design.ok() && f.center > 0) design = AddCenterPoints(*design, f.center);
  } else if (f.type == "fractional") {
    design = FractionalFactorial(k, f.generators);
    if (design.ok() && f.center > 0) design = AddCenterPoints(*design, f.center);
  } else {
    design = LatinHypercube(f.runs == 0 ? 10 : f.runs, k, f.seed);
  }
  if (!design.ok()) return design.status();
  const Design d = f.randomize ? Randomize(*design, f.seed) : *design;
  const Eigen::MatrixXd actual = CodedToActual(d.coded, factors);
  DesignOutput out;
  out.type = f.type;
  out.named = factors;
  out.print_actual = named;
  out.has_std = out.has_type = true;
  for (int j = 0; j < k; ++j) out.coded_names.push_back(absl::StrCat("x", j + 1));
  out.heading = absl::StrCat(f.type, " design: ", d.num_runs(), " runs, ", k, " factors");
  if (f.type == "ccd")
    absl::StrAppend(&out.heading, absl::StrFormat(", alpha = %.4f", CcdAlpha(k, ccd)));
  if (f.randomize) absl::StrAppend(&out.heading, ", randomised (seed ", f.seed, ")");
  for (int i = 0; i < d.num_runs(); ++i) {
    RunRow r;
    r.run = i + 1;
    r.standard_order = d.standard_order[i];
    r.point_type = PointTypeName(d.point_type[i]);
    r.actual = actual.row(i).transpose();
    r.coded = d.coded.row(i).transpose();
    out.rows.push_back(r);
  }
  DesignRegion region{factors, {}};
  BLENDSIM_RETURN_IF_ERROR(BlockAndEvaluate(f, d.coded, region, &out));
  return out;
}

absl::StatusOr<DesignOutput> OptimalDesignCommand(const DesignFlags& f) {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<Factor> factors, ParseFactors(f.factors));
  const bool named = !factors.empty();
  if (factors.empty()) {
    if (f.num_factors <= 0) {
      return absl::InvalidArgumentError("give --factor COLUMN:LOW:HIGH per factor or --factors N");
    }
    for (int j = 0; j < f.num_factors; ++j) {
      factors.push_back({absl::StrCat("x", j + 1), -1, 1});
    }
  }
  const int k = static_cast<int>(factors.size());
  DesignRegion region{factors, {}};
  for (const std::string& text : f.constraints) {
    BLENDSIM_ASSIGN_OR_RETURN(LinearConstraint c, ParseLinearConstraint(text, factors));
    region.constraints.push_back(c);
  }
  BLENDSIM_RETURN_IF_ERROR(CheckRange("--starts", f.starts, 1, 1000));
  const std::string model_spec = DefaultModel(f);
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<Term> terms, ParseModel(model_spec, k));
  OptimalInfo info;
  info.criterion = f.type == "d-optimal" ? "D" : "I";
  CandidateSet candidates;
  const bool from_file = !f.candidates.empty();
  if (from_file) {
    if (!f.levels.empty()) {
      return absl::InvalidArgumentError("give --candidates FILE or --levels L, not both");
    }
    BLENDSIM_ASSIGN_OR_RETURN(Table table, ReadCsv(f.candidates));
    Eigen::MatrixXd actual(table.rows.size(), k);
    for (int j = 0; j < k; ++j) {
      absl::StatusOr<Eigen::VectorXd> column = table.Numeric(factors[j].name);
      if (!column.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat("--candidates ", f.candidates, ": ", column.status().message()));
      }
      actual.col(j) = *column;
    }
    absl::StatusOr<CandidateSet> set = FilterCandidates(region, ActualToCoded(actual, factors));
    if (!set.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--candidates ", f.candidates, ": ", set.status().message()));
    }
    candidates = *std::move(set);
    info.candidates = f.candidates;
  } else {
    int max_power = 1;
    for (const Term& t : terms) {
      for (int power : t.powers) max_power = std::max(max_power, power);
    }
    if (f.levels.size() > 1) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--levels for ", f.type, " takes one value (levels per factor), got ", f.levels.size()));
    }
    const int levels = f.levels.empty() ? std::max(3, max_power + 1) : f.levels[0];
    BLENDSIM_ASSIGN_OR_RETURN(candidates, GridCandidates(region, levels));
    info.candidates = absl::StrCat(levels, "-level grid");
  }
  info.candidate_count = static_cast<int>(candidates.coded.rows());
  info.removed = candidates.removed;
  for (const LinearConstraint& c : region.constraints) info.constraints.push_back(c.text);

  const Eigen::MatrixXd f_rows = ModelMatrix(terms, candidates.coded);
  OptimalDesignOptions o;
  o.criterion = f.type == "d-optimal" ? OptimalityCriterion::kD : OptimalityCriterion::kI;
  o.runs = f.runs == 0 ? static_cast<int>(terms.size()) + 5 : f.runs;
  o.starts = f.starts;
  o.seed = f.seed;
  std::string region_text = absl::StrCat("the coded factor box [-1, 1]^", k);
  for (const LinearConstraint& c : region.constraints) absl::StrAppend(&region_text, ", ", c.text);
  if (from_file) {
    // A user's list is the region (as AlgDesign's optFederov averages over its candidates).
    o.moments = PointMoments(f_rows);
    region_text = absl::StrCat("the ", candidates.coded.rows(), " candidates of ", f.candidates);
  } else {
    BLENDSIM_ASSIGN_OR_RETURN(o.moments, RegionMoments(terms, region));
  }
  BLENDSIM_ASSIGN_OR_RETURN(OptimalDesign design, SelectOptimalDesign(f_rows, o));
  info.log_det = design.log_det;
  info.best_start = design.best_start + 1;

  Eigen::MatrixXd coded(o.runs, k);
  for (int i = 0; i < o.runs; ++i) coded.row(i) = candidates.coded.row(design.candidate[i]);
  Eigen::MatrixXd run_order = coded;
  std::vector<int> order(o.runs);
  for (int i = 0; i < o.runs; ++i) order[i] = i;
  if (f.randomize) {
    Design shuffled;
    shuffled.coded = coded;
    shuffled.standard_order = order;
    shuffled.point_type.assign(o.runs, PointType::kSample);
    shuffled = Randomize(std::move(shuffled), f.seed);
    order = shuffled.standard_order;
    run_order = shuffled.coded;
  }
  const Eigen::MatrixXd actual = CodedToActual(run_order, factors);
  DesignOutput out;
  out.type = f.type;
  out.named = factors;
  out.print_actual = named;
  out.has_candidate = true;
  for (int j = 0; j < k; ++j) out.coded_names.push_back(absl::StrCat("x", j + 1));
  out.heading = absl::StrCat(f.type, " design: ", o.runs, " runs, ", k, " factors, model ",
                             model_spec, " (", terms.size(), " terms), modified Fedorov exchange, ",
                             o.starts, " starts (seed ", f.seed, ")");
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
    RunRow r;
    r.run = i + 1;
    r.candidate = candidates.source_row[design.candidate[order[i]]] + 1;
    r.actual = actual.row(i).transpose();
    r.coded = run_order.row(i).transpose();
    out.rows.push_back(r);
  }
  out.optimal = info;
  BLENDSIM_RETURN_IF_ERROR(BlockAndEvaluate(f, run_order, region, &out));
  if (out.evaluation) {
    if (from_file) {
      // Averages over the user's candidates, as the search did.
      std::vector<std::string> names;
      for (const Term& t : terms) names.push_back(TermName(t));
      BLENDSIM_ASSIGN_OR_RETURN(out.evaluation->evaluation,
                                EvaluateModelMatrix(ModelMatrix(terms, run_order), names, true,
                                                    f_rows, f_rows, o.moments, EvaluationFlags(f)));
      out.evaluation->region = region_text;
    }
    absl::StatusOr<ApproximateDesign> approx = ApproximateDOptimum(f_rows, 2000, 1e-3);
    if (approx.ok() && approx->max_variance <= terms.size() * (1 + 1e-3)) {
      const double p = static_cast<double>(terms.size());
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
  header.insert(header.end(), out.coded_names.begin(), out.coded_names.end());
  TextTable t(header);
  for (const RunRow& r : out.rows) {
    std::vector<std::string> row = IdCells(out, r);
    if (out.print_actual) {
      for (Eigen::Index j = 0; j < r.actual.size(); ++j) {
        row.push_back(absl::StrFormat("%.4g", r.actual(j)));
      }
    }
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
  std::cout << absl::StrJoin(header, ",") << "\n";
  for (const RunRow& r : out.rows) {
    std::vector<std::string> row = IdCells(out, r);
    for (Eigen::Index j = 0; j < r.actual.size(); ++j) {
      row.push_back(absl::StrFormat("%.6g", r.actual(j)));
    }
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
    j.Key("coded").Numbers(r.coded).Key("actual").Numbers(r.actual).EndObject();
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
  cmd->add_option("--factor", f->factors, "NAME:LOW:HIGH, once per factor");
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
