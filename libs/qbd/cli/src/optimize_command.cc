// `qbd optimize` (Derringer-Suich desirability optimisation over the search box, with fixed
// factors and narrowed ranges) and `qbd desirability` (d_i and D at a given point).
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
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/desirability.h"
#include "blendsim/qbd/plot.h"
#include "commands.h"
#include "figures.h"
#include "fit_report.h"
#include "json.h"
#include "study.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

struct OptimizeFlags {
  StudyFlags study;
  FitChoice choice;
  int starts = 30;
  uint64_t seed = 1;
  int show = 5;
  std::vector<std::string> physical;
  bool json = false;
  std::string plot;
  std::string axes = "1,2";
};

// The fitted responses and their desirability goals; with categorical factors the study at
// each level combination (whose fits the goals of that level use).
struct Goals {
  Study study;
  std::vector<ResponseSurfaceFit> fits;
  std::vector<ResponseGoal> goals;
  std::vector<DesirabilitySpec> specs;
  std::vector<LevelSlice> slices;  // categorical studies only
};

// The goals on one level's fits (slice.fits must outlive them).
std::vector<ResponseGoal> SliceGoals(const Goals& g, const LevelSlice& slice) {
  std::vector<ResponseGoal> goals;
  for (size_t i = 0; i < g.specs.size(); ++i) goals.push_back({&slice.fits[i], g.specs[i]});
  return goals;
}

absl::StatusOr<std::unique_ptr<Goals>> LoadGoals(const StudyFlags& flags, const FitChoice& choice) {
  auto g = std::make_unique<Goals>();
  BLENDSIM_ASSIGN_OR_RETURN(g->study, LoadStudy(flags, ResponseFlagKind::kDesirability));
  PrintDeprecations(g->study);
  const Study& study = g->study;
  if (study.responses.empty()) {
    return absl::InvalidArgumentError(
        "no response goals: give --response COLUMN:MODEL:GOAL:LOWER:UPPER or a --study file");
  }
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd coded, StudyFitCoordinates(study));
  std::vector<FittedResponse> all;
  for (const ResponseSpec& r : study.responses) {
    BLENDSIM_ASSIGN_OR_RETURN(FittedResponse fitted, FitOne(study, coded, r, choice));
    g->fits.push_back(fitted.fit);
    all.push_back(std::move(fitted));
  }
  if (HasCategorical(study)) {
    BLENDSIM_ASSIGN_OR_RETURN(g->slices, LevelSlices(study, all));
    if (g->slices[0].study.factors.empty()) {
      return absl::InvalidArgumentError(
          "factors: every factor is categorical; optimize and desirability need a numeric factor "
          "(qbd fit compares the levels)");
    }
  }
  for (size_t i = 0; i < g->fits.size(); ++i) {
    const ResponseSpec& r = study.responses[i];
    if (!r.goal || !r.has_desirability) {
      return absl::InvalidArgumentError(
          absl::StrCat("responses[", i, "].desirability.goal is missing (", r.column, ")"));
    }
    DesirabilitySpec spec{r.column, *r.goal,  r.desirability_lower, r.desirability_upper, r.target,
                          r.weight, r.weight, r.importance};
    g->specs.push_back(spec);
    if (g->slices.empty()) g->goals.push_back({&g->fits[i], spec});
  }
  return g;
}

// "yes" / "no" against the specification limits, "" where a response has none.
std::string WithinSpec(const Study& study, const std::vector<double>& ys) {
  bool any = false, ok = true;
  for (size_t r = 0; r < study.responses.size(); ++r) {
    const ResponseSpec& s = study.responses[r];
    if (!std::isfinite(s.spec_lower) && !std::isfinite(s.spec_upper)) continue;
    any = true;
    ok = ok && ys[r] >= s.spec_lower && ys[r] <= s.spec_upper;
  }
  return any ? (ok ? "yes" : "no") : "";
}

bool HasSpec(const Study& study) {
  for (const ResponseSpec& s : study.responses) {
    if (std::isfinite(s.spec_lower) || std::isfinite(s.spec_upper)) return true;
  }
  return false;
}

// What a response must meet on the overlay: its specification limits where the study gives
// any, else where its desirability is above 0 (maximise: y > L; minimise: y < U; target and
// range: L < y < U).
PlaneResponse OverlayLimits(const ResponseSpec& r, const ResponseSurfaceFit& fit, bool spec) {
  PlaneResponse p;
  p.fit = &fit;
  p.label = ResponseLabel(r);
  if (spec) {
    p.lower = r.spec_lower;
    p.upper = r.spec_upper;
  } else {
    if (r.goal != Goal::kMinimize) p.lower = r.desirability_lower;
    if (r.goal != Goal::kMaximize) p.upper = r.desirability_upper;
  }
  return p;
}

// The overlay through solution 1 (the other factors at its values) with the solutions shown
// marked as set points.
absl::StatusOr<plot::FigureContents> OptimizeOverlay(const OptimizeFlags& f, const Study& study,
                                                     const Eigen::MatrixXd& coded,
                                                     const std::vector<ResponseSurfaceFit>& fits,
                                                     const std::vector<Optimum>& optima, int shown,
                                                     const std::string& level) {
  BLENDSIM_ASSIGN_OR_RETURN(SliceGrid grid, MakeGrid(study, f.axes, "", 2));
  if (!optima.empty()) grid.fixed = optima[0].coded;
  const bool spec = HasSpec(study);
  std::vector<PlaneResponse> responses;
  for (size_t i = 0; i < fits.size(); ++i) {
    responses.push_back(OverlayLimits(study.responses[i], fits[i], spec));
  }
  PlaneFigure figure;
  figure.title = absl::StrCat("Overlay", SliceLabel(study, grid),
                              level.empty() ? "" : absl::StrCat(", ", level),
                              optima.empty() ? "" : " (solution 1)");
  figure.limit_kind = spec ? "specification limits" : "desirability bounds (d > 0)";
  for (int s = 0; s < shown; ++s) figure.set_points.push_back(optima[s].coded);
  return DrawOverlay(study, coded, responses, grid, figure, f.plot);
}

// A categorical study: the numeric factors optimised at every level combination (or the
// fixed ones); one row per level with its best solution, the best level first.
absl::Status RunCategoricalOptimize(const OptimizeFlags& f, const Goals& loaded) {
  const Study& study = loaded.study;
  struct LevelBest {
    const LevelSlice* slice = nullptr;
    Optimum best = {};
    int distinct = 0;
  };
  std::vector<LevelBest> levels;
  for (const LevelSlice& slice : loaded.slices) {
    OptimizeOptions o;
    o.starts = f.starts;
    o.seed = f.seed;
    SearchBox(slice.study, &o.lower, &o.upper);
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<Optimum> optima,
                              OptimizeDesirability(SliceGoals(loaded, slice), o));
    if (optima.empty()) continue;
    levels.push_back({&slice, optima[0], static_cast<int>(optima.size())});
  }
  std::stable_sort(levels.begin(), levels.end(), [](const LevelBest& a, const LevelBest& b) {
    return a.best.overall > b.best.overall;
  });
  const bool infeasible = levels.empty() || !(levels[0].best.overall > 0);
  std::vector<std::string> warnings;
  for (size_t r = 0; r < study.responses.size(); ++r) {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd observed,
                              study.data.Numeric(study.responses[r].column));
    BLENDSIM_ASSIGN_OR_RETURN(
        cli::RangeChoice range,
        cli::ResolvePhysicalRange(f.physical, study.responses[r].column, observed));
    for (const LevelBest& l : levels) {
      const std::string v = cli::RangeViolation(study.responses[r].column, l.best.responses[r],
                                                range, absl::StrCat("at ", l.slice->text));
      if (!v.empty()) warnings.push_back(v);
    }
  }
  const bool spec = HasSpec(study);
  const std::vector<Factor>& numeric = loaded.slices[0].study.factors;
  const std::string constraints = ConstraintText(study);
  if (f.json) {
    Json j;
    j.BeginObject().Key("levels").BeginArray();
    for (const LevelBest& l : levels) {
      j.BeginObject().Key("levels").String(l.slice->text);
      j.Key("factors").Strings([&] {
        std::vector<std::string> names;
        for (const Factor& fa : numeric) names.push_back(fa.name);
        return names;
      }());
      j.Key("coded").Numbers(l.best.coded);
      j.Key("actual").Numbers(CodedToActual(l.best.coded.transpose(), numeric).row(0).transpose());
      j.Key("responses")
          .Numbers(
              Eigen::Map<const Eigen::VectorXd>(l.best.responses.data(), l.best.responses.size()));
      j.Key("desirabilities")
          .Numbers(Eigen::Map<const Eigen::VectorXd>(l.best.desirabilities.data(),
                                                     l.best.desirabilities.size()));
      j.Key("desirability").Number(l.best.overall);
      if (spec) j.Key("within_spec").Bool(WithinSpec(study, l.best.responses) == "yes");
      j.EndObject();
    }
    j.EndArray().Key("best_levels").String(levels.empty() ? "" : levels[0].slice->text);
    j.Key("constraints").String(constraints).Key("feasible").Bool(!infeasible);
    j.Key("warnings").Strings(warnings);
    std::cout << j.EndObject().str() << "\n";
  } else {
    std::cout << "Derringer-Suich desirability, " << f.starts << " starts (seed " << f.seed
              << ") at each of " << loaded.slices.size()
              << " level combinations; the best solution per level, best first"
              << (infeasible ? ": NO SOLUTION, no setting meets every limit" : "") << "\n";
    if (!constraints.empty()) std::cout << "search box: " << constraints << "\n";
    std::vector<std::string> header = {"levels"};
    for (const Factor& fa : numeric) header.push_back(fa.name);
    for (const ResponseSpec& r : study.responses) header.push_back(r.column);
    header.push_back("desirability");
    if (spec) header.push_back("within spec");
    TextTable t(header);
    for (const LevelBest& l : levels) {
      const Eigen::MatrixXd actual = CodedToActual(l.best.coded.transpose(), numeric);
      std::vector<std::string> row = {l.slice->text};
      for (Eigen::Index c = 0; c < actual.cols(); ++c) row.push_back(Fixed(actual(0, c), 3));
      for (double y : l.best.responses) row.push_back(Fixed(y, 3));
      row.push_back(Fixed(l.best.overall, 4));
      if (spec) row.push_back(WithinSpec(study, l.best.responses));
      t.Add(row);
    }
    t.Print(std::cout);
    if (!infeasible) std::cout << "best levels: " << levels[0].slice->text << "\n";
    cli::PrintWarnings(std::cout, warnings);
  }
  if (!f.plot.empty() && !levels.empty()) {
    const LevelSlice& best = *levels[0].slice;
    BLENDSIM_ASSIGN_OR_RETURN(
        plot::FigureContents c,
        OptimizeOverlay(f, best.study, best.coded, best.fits, {levels[0].best}, 1, best.text));
    if (!f.json) {
      std::cout << "\n";
      PrintFigure(std::cout, c);
    }
  }
  if (infeasible) {
    return absl::OutOfRangeError(
        "no factor setting at any level meets every response's limits (best overall "
        "desirability 0); widen the limits or the factor ranges");
  }
  return absl::OkStatus();
}

absl::Status RunOptimize(const OptimizeFlags& f) {
  if (!f.plot.empty()) BLENDSIM_RETURN_IF_ERROR(plot::CheckPlotPath(f.plot, "--plot"));
  BLENDSIM_ASSIGN_OR_RETURN(std::unique_ptr<Goals> loaded, LoadGoals(f.study, f.choice));
  if (!loaded->slices.empty()) return RunCategoricalOptimize(f, *loaded);
  const Study& study = loaded->study;
  const std::vector<ResponseGoal>& goals = loaded->goals;
  OptimizeOptions o;
  o.starts = f.starts;
  o.seed = f.seed;
  SearchBox(study, &o.lower, &o.upper);
  const std::string constraints = ConstraintText(study);
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<Optimum> optima, OptimizeDesirability(goals, o));
  const int shown = std::min<int>(std::max(f.show, 1), static_cast<int>(optima.size()));
  // D = 0 everywhere: no setting meets every response's limits; what is shown is only the
  // point closest to meeting them, and the command fails.
  const bool infeasible = optima.empty() || !(optima[0].overall > 0);
  std::vector<std::string> warnings;
  for (size_t r = 0; r < study.responses.size(); ++r) {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd observed,
                              study.data.Numeric(study.responses[r].column));
    BLENDSIM_ASSIGN_OR_RETURN(
        cli::RangeChoice range,
        cli::ResolvePhysicalRange(f.physical, study.responses[r].column, observed));
    for (int s = 0; s < shown; ++s) {
      const std::string v = cli::RangeViolation(study.responses[r].column, optima[s].responses[r],
                                                range, absl::StrCat("at solution ", s + 1));
      if (!v.empty()) warnings.push_back(v);
    }
  }
  const absl::Status no_solution = absl::OutOfRangeError(
      "no factor setting in the search box meets every response's limits (best overall "
      "desirability 0); the settings printed come closest. Widen the limits or the factor "
      "ranges");
  if (f.json) {
    Json j;
    j.BeginObject().Key("solutions").BeginArray();
    for (int s = 0; s < shown; ++s) {
      const Optimum& opt = optima[s];
      j.BeginObject().Key("coded").Numbers(opt.coded).Key("actual").Numbers(
          CodedToActual(opt.coded.transpose(), study.factors).row(0).transpose());
      j.Key("responses")
          .Numbers(Eigen::Map<const Eigen::VectorXd>(opt.responses.data(), opt.responses.size()));
      j.Key("desirabilities")
          .Numbers(Eigen::Map<const Eigen::VectorXd>(opt.desirabilities.data(),
                                                     opt.desirabilities.size()));
      j.Key("desirability").Number(opt.overall);
      if (HasSpec(study)) j.Key("within_spec").Bool(WithinSpec(study, opt.responses) == "yes");
      j.EndObject();
    }
    j.EndArray()
        .Key("constraints")
        .String(constraints)
        .Key("feasible")
        .Bool(!infeasible)
        .Key("warnings")
        .Strings(warnings);
    std::cout << j.EndObject().str() << "\n";
    if (!f.plot.empty()) {
      BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd coded, StudyCoded(study));
      BLENDSIM_RETURN_IF_ERROR(
          OptimizeOverlay(f, study, coded, loaded->fits, optima, shown, "").status());
    }
    return infeasible ? no_solution : absl::OkStatus();
  }
  std::vector<std::string> header = {"#"};
  for (const Factor& fa : study.factors) header.push_back(fa.name);
  for (const ResponseSpec& r : study.responses) header.push_back(r.column);
  header.push_back("desirability");
  const bool spec = HasSpec(study);
  if (spec) header.push_back("within spec");
  TextTable t(header);
  for (int s = 0; s < shown; ++s) {
    const Optimum& opt = optima[s];
    const Eigen::MatrixXd actual = CodedToActual(opt.coded.transpose(), study.factors);
    std::vector<std::string> row = {absl::StrCat(s + 1)};
    for (Eigen::Index j = 0; j < actual.cols(); ++j) row.push_back(Fixed(actual(0, j), 3));
    for (double y : opt.responses) row.push_back(Fixed(y, 3));
    row.push_back(Fixed(opt.overall, 4));
    if (spec) row.push_back(WithinSpec(study, opt.responses));
    t.Add(row);
  }
  if (infeasible) {
    std::cout << "Derringer-Suich desirability, " << f.starts << " starts (seed " << f.seed
              << "): NO SOLUTION, no setting meets every limit; the settings closest to them:\n";
  } else {
    std::cout << "Derringer-Suich desirability, " << f.starts << " starts (seed " << f.seed
              << "), best " << shown << " of " << optima.size() << " distinct optima\n";
  }
  if (!constraints.empty()) std::cout << "search box: " << constraints << "\n";
  t.Print(std::cout);
  cli::PrintWarnings(std::cout, warnings);
  if (!f.plot.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd coded, StudyCoded(study));
    BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents c,
                              OptimizeOverlay(f, study, coded, loaded->fits, optima, shown, ""));
    std::cout << "\n";
    PrintFigure(std::cout, c);
  }
  return infeasible ? no_solution : absl::OkStatus();
}

struct DesirabilityFlags {
  StudyFlags study;
  FitChoice choice;
  std::vector<std::string> at;
  bool json = false;
};

absl::Status RunDesirability(const DesirabilityFlags& f) {
  BLENDSIM_ASSIGN_OR_RETURN(std::unique_ptr<Goals> loaded, LoadGoals(f.study, f.choice));
  const Study& study = loaded->study;
  if (f.at.empty()) {
    return absl::InvalidArgumentError("give --at NAME=VALUE,... (or v1,v2,...) in actual units");
  }
  Json j;
  if (f.json) j.BeginObject().Key("points").BeginArray();
  for (const std::string& at : f.at) {
    // With categorical factors: the slice at the point's levels and its numeric coordinates.
    const LevelSlice* slice = nullptr;
    std::vector<ResponseGoal> slice_goals;
    Eigen::VectorXd x;
    if (!loaded->slices.empty()) {
      BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd point, ActualPointToPoint(at, study, "--at"));
      std::vector<int> levels;
      std::vector<double> numeric;
      for (size_t k = 0; k < study.factors.size(); ++k) {
        if (study.factor_levels[k].empty()) {
          numeric.push_back(point(k));
        } else {
          levels.push_back(static_cast<int>(point(k)));
        }
      }
      for (const LevelSlice& s : loaded->slices) {
        if (s.levels == levels) slice = &s;
      }
      if (slice == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("--at '", at, "': a level that the study's fixed levels exclude"));
      }
      slice_goals = SliceGoals(*loaded, *slice);
      x = Eigen::Map<Eigen::VectorXd>(numeric.data(), static_cast<Eigen::Index>(numeric.size()));
    } else {
      BLENDSIM_ASSIGN_OR_RETURN(x, ActualPointToCoded(at, study.factors, "--at"));
    }
    const std::vector<Factor>& factors = slice ? slice->study.factors : study.factors;
    const std::vector<ResponseGoal>& goals = slice ? slice_goals : loaded->goals;
    const Eigen::VectorXd actual = CodedToActual(x.transpose(), factors).row(0).transpose();
    std::vector<std::string> outside;
    for (int k = 0; k < x.size(); ++k) {
      if (std::abs(x(k)) > 1 + 1e-9) outside.push_back(factors[k].name);
    }
    const Optimum d = DesirabilityAt(goals, x);
    if (f.json) {
      j.BeginObject().Key("at").String(at).Key("coded").Numbers(x).Key("actual").Numbers(actual);
      if (slice != nullptr) j.Key("levels").String(slice->text);
      j.Key("responses").BeginArray();
      for (size_t r = 0; r < d.responses.size(); ++r) {
        const ResponseSpec& s = study.responses[r];
        j.BeginObject().Key("response").String(s.column).Key("predicted").Number(d.responses[r]);
        j.Key("desirability").Number(d.desirabilities[r]).EndObject();
      }
      j.EndArray().Key("overall").Number(d.overall);
      if (HasSpec(study)) j.Key("within_spec").Bool(WithinSpec(study, d.responses) == "yes");
      j.Key("outside_design_box").Strings(outside).EndObject();
      continue;
    }
    std::vector<std::string> point;
    for (size_t k = 0; k < factors.size(); ++k) {
      point.push_back(absl::StrFormat("%s = %g", factors[k].name, actual(k)));
    }
    if (slice != nullptr) point.push_back(slice->text);
    std::cout << "Desirability at " << absl::StrJoin(point, ", ") << "\n";
    TextTable t({"response", "goal", "lower", "upper", "predicted", "d", "importance"});
    for (size_t r = 0; r < d.responses.size(); ++r) {
      const DesirabilitySpec& s = goals[r].spec;
      t.Add({s.name, std::string(GoalName(s.goal)), absl::StrFormat("%g", s.lower),
             absl::StrFormat("%g", s.upper), Fixed(d.responses[r], 4),
             Fixed(d.desirabilities[r], 4), absl::StrFormat("%g", s.importance)});
    }
    t.Print(std::cout);
    std::cout << absl::StrFormat("overall D = %.4f", d.overall);
    const std::string spec = WithinSpec(study, d.responses);
    if (!spec.empty()) std::cout << ", within specification: " << spec;
    std::cout << "\n";
    if (!outside.empty()) {
      std::cout << "WARNING: outside the design box (extrapolation): "
                << absl::StrJoin(outside, ", ") << "\n";
    }
  }
  if (f.json) std::cout << j.EndArray().EndObject().str() << "\n";
  return absl::OkStatus();
}

}  // namespace

void AddOptimizeCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<OptimizeFlags>();
  CLI::App* cmd =
      qbd->add_subcommand("optimize", "maximise Derringer-Suich desirability (multi-start)");
  AddStudyFlags(cmd, &f->study,
                "COLUMN:MODEL:GOAL:LOWER:UPPER[:TARGET[:WEIGHT[:IMPORTANCE]]], GOAL = "
                "max|min|target|range; repeatable");
  cmd->add_option("--spec", f->study.specs,
                  "COLUMN:LOWER:UPPER specification limits of a response (a side may be "
                  "empty): the table says whether each solution is within them; repeatable");
  AddConstraintFlags(cmd, &f->study);
  AddFitChoice(cmd, &f->choice);
  cmd->add_option("--starts", f->starts, "random starting points (default 30)");
  cmd->add_option("--seed", f->seed, "seed of the starting points");
  cmd->add_option("--show", f->show, "solutions to print (default 5)");
  cmd->add_option("--physical", f->physical,
                  "COLUMN:LOW:HIGH physical range of a response (a side may be empty); "
                  "default [0, inf) when every observation is >= 0; repeatable");
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->add_option(
      "--plot", f->plot,
      "write FILE.png, .svg or .pdf: overlay of every response's limits (specification limits "
      "where given, else the desirability bounds) over --axes through solution 1, "
      "the region meeting all shaded, the solutions and design runs marked; caption "
      "in FILE.txt");
  cmd->add_option("--axes", f->axes, "the two factors of the --plot overlay, e.g. 1,2");
  cmd->callback([f, exit_code] { Run("optimize", exit_code, [f] { return RunOptimize(*f); }); });
}

void AddDesirabilityCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<DesirabilityFlags>();
  CLI::App* cmd = qbd->add_subcommand(
      "desirability", "predictions, individual desirabilities d_i and overall D at given points");
  AddStudyFlags(cmd, &f->study,
                "COLUMN:MODEL:GOAL:LOWER:UPPER[:TARGET[:WEIGHT[:IMPORTANCE]]], GOAL = "
                "max|min|target|range; repeatable");
  cmd->add_option("--spec", f->study.specs,
                  "COLUMN:LOWER:UPPER specification limits of a response; repeatable");
  AddFitChoice(cmd, &f->choice);
  cmd->add_option("--at", f->at,
                  "the point: NAME=VALUE,... (a unique prefix of a column will do; unnamed "
                  "factors at their centre) or v1,v2,... in actual units; repeatable")
      ->required();
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->callback(
      [f, exit_code] { Run("desirability", exit_code, [f] { return RunDesirability(*f); }); });
}

}  // namespace blendsim::qbd::cli
