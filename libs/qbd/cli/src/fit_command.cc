// `qbd fit`: response-surface fit: coefficients, ANOVA, diagnostics, summary, Box-Cox, predictions.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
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
#include "blendsim/qbd/box_cox.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/design_space.h"
#include "blendsim/qbd/diagnostics.h"
#include "blendsim/qbd/fit_summary.h"
#include "blendsim/qbd/plot.h"
#include "blendsim/qbd/response_surface.h"
#include "blendsim/qbd/stepwise.h"
#include "commands.h"
#include "figures.h"
#include "fit_kinds.h"
#include "fit_report.h"
#include "json.h"
#include "study.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

struct FitFlags {
  StudyFlags study;
  std::string response;
  std::string model = "quadratic";
  FitChoice choice;
  std::vector<std::string> predict;
  std::string block;  // blocked fits' figures: this block (empty: the average block)
  std::string axes;   // empty: 1,2 (with categorical factors the first two numeric ones)
  std::string at;
  int digits = 4;
  bool json = false;
  bool summary = false;
  bool box_cox = false;
  std::string transform = "none";  // none | boxcox | log | sqrt | inverse | square | LAMBDA
  std::optional<double> lambda;
  std::vector<std::string> physical;
  std::string plot;
  std::string plot_dir;
  std::string diagnostic_plots;  // file prefix
};

// A categorical study's model and its equations per level (none for a numeric study).
struct CategoricalView {
  const CategoricalModel* model = nullptr;
  std::vector<LevelEquation> levels = {};
  std::vector<Factor> numeric_factors = {};
};

CategoricalView ViewOf(const std::optional<CategoricalModel>& model,
                       const std::vector<LevelSlice>& slices, size_t response) {
  CategoricalView v;
  if (!model) return v;
  v.model = &*model;
  for (const LevelSlice& s : slices) v.levels.push_back({s.text, &s.fits[response]});
  if (!slices.empty()) v.numeric_factors = slices[0].study.factors;
  return v;
}

void PrintFit(const Study& study, const ResponseSpec& response, const ResponseSurfaceFit& fit,
              const CategoricalView& cat, int digits, const std::vector<std::string>& warnings) {
  std::string model_text = ModelText(fit);
  if (cat.model != nullptr) {
    std::vector<std::string> names;
    for (const Term& t : cat.model->terms) names.push_back(TermName(t));
    model_text = absl::StrJoin(names, " + ");
  }
  std::cout << "Response " << response.column << ": " << model_text << " (coded units), "
            << fit.ols.num_observations << " runs\n";
  std::cout << "coded x_j = (value - centre) / half-range:";
  for (size_t j = 0; j < study.factors.size(); ++j) {
    if (!study.factor_levels[j].empty()) {
      std::cout << absl::StrFormat(" x%d = %s {%s}", j + 1, study.factors[j].name,
                                   absl::StrJoin(study.factor_levels[j], ", "));
      continue;
    }
    std::cout << absl::StrFormat(" x%d = %s [%g, %g]", j + 1, study.factors[j].name,
                                 study.factors[j].low, study.factors[j].high);
  }
  if (cat.model != nullptr) {
    std::cout << "\ncategorical factors in effect coding: level i of L is e_i, the last level -1 "
                 "in each of the L - 1 columns (coefficients sum to 0 over the levels)";
  }
  std::cout << "\n\nCoefficients\n";
  cli::PrintCoefficients(std::cout, fit.coefficients, fit.confidence, digits, /*with_vif=*/true);
  if (cat.model != nullptr) {
    cli::PrintLevelEquations(std::cout, response.column, cat.levels, cat.numeric_factors, digits);
  } else {
    cli::PrintEquations(std::cout, response.column, fit, study.factors, digits);
  }
  std::cout << "\nANOVA (Type III partial sums of squares"
            << (cat.model != nullptr ? "; a categorical term's columns tested together" : "")
            << ")\n";
  cli::PrintAnova(std::cout, fit.anova, digits);
  std::cout << "\n";
  cli::PrintStatistics(std::cout, cli::StatisticsRow(fit));
  cli::PrintDiagnostics(std::cout, Diagnose(fit.ols), RunLabels(study.data), digits);
  if (!warnings.empty()) std::cout << "\n";
  cli::PrintWarnings(std::cout, warnings);
}

void JsonFit(Json& j, const Study& study, const ResponseSpec& response,
             const ResponseSurfaceFit& fit, const CategoricalView& cat,
             const std::vector<std::string>& warnings) {
  j.BeginObject().Key("response").String(response.column);
  std::vector<std::string> terms;
  for (const Term& t : cat.model != nullptr ? cat.model->terms : fit.terms) {
    terms.push_back(TermName(t));
  }
  j.Key("terms").Strings(terms).Key("confidence").Number(fit.confidence);
  if (cat.model != nullptr) j.Key("coding").String("effect");
  cli::JsonCoefficients(j, fit.coefficients);
  if (cat.model != nullptr) {
    cli::JsonLevelEquations(j, cat.levels, cat.numeric_factors);
  } else {
    cli::JsonEquations(j, fit, study.factors);
  }
  cli::JsonAnova(j, fit.anova);
  cli::JsonStatistics(j, cli::StatisticsRow(fit));
  cli::JsonDiagnostics(j, Diagnose(fit.ols), RunLabels(study.data));
  j.Key("warnings").Strings(warnings);
}

void JsonStepwise(Json& j, const StepwiseResult& r) {
  j.Key("stepwise").BeginObject().Key("steps").BeginArray();
  for (const StepwiseStep& s : r.steps) {
    j.BeginObject().Key("action").String(s.entered ? "entered" : "removed");
    j.Key("term").String(s.term).Key("p").Number(s.p_value);
    j.Key("aicc_before").Number(s.aicc_before).Key("aicc_after").Number(s.aicc_after);
    j.Key("reason").String(s.reason).EndObject();
  }
  j.EndArray().Key("held_by_hierarchy").Strings(r.held_by_hierarchy);
  j.Key("stop_reason").String(r.stop_reason).Key("aicc").Number(Aicc(r.fit.ols)).EndObject();
}

// The contour of one response at the slice with its specification limits (on the original
// scale only: a transformed fit has none drawn) and the design space they give; `level` names
// the categorical levels of a per-level fit ("blender = B"; empty for a numeric study).
absl::StatusOr<plot::FigureContents> FitContour(const Study& study, const Eigen::MatrixXd& coded,
                                                const ResponseSpec& r,
                                                const ResponseSurfaceFit& fit,
                                                const ResponseTransform& transform,
                                                const SliceGrid& grid, const std::string& level,
                                                const std::string& path) {
  PlaneResponse response;
  response.fit = &fit;
  response.label =
      absl::StrCat(transform.IsNone() ? "" : TransformName(transform) + " of ", ResponseLabel(r));
  if (transform.IsNone()) {
    response.lower = r.spec_lower;
    response.upper = r.spec_upper;
  }
  PlaneFigure figure;
  figure.title = absl::StrCat(response.label, level.empty() ? "" : " (" + level + ")",
                              SliceLabel(study, grid));
  figure.limit_kind = "specification limits";
  return DrawContour(study, coded, response, grid, figure, path);
}

// What one set of a response's figures draws: the study's fit, or with categorical factors
// the fit at one level combination over the numeric factors (LevelSlice), its levels in the
// titles and, where several are drawn, in the file names (FILE-B.png, COLUMN-B-contour.png).
struct FigureModel {
  const Study* study = nullptr;
  const Eigen::MatrixXd* coded = nullptr;
  const ResponseSurfaceFit* fit = nullptr;
  SliceGrid grid = {};
  std::string level = {};   // "blender = B"
  std::string suffix = {};  // "-B"
};

absl::StatusOr<std::vector<FigureModel>> FigureModels(const FitFlags& f, const Study& study,
                                                      const Eigen::MatrixXd& coded,
                                                      const ResponseSurfaceFit& fit,
                                                      const std::vector<LevelSlice>& slices) {
  if (!HasCategorical(study)) {
    BLENDSIM_ASSIGN_OR_RETURN(SliceGrid grid,
                              MakeGrid(study, f.axes.empty() ? "1,2" : f.axes, f.at, 2));
    return std::vector<FigureModel>{{&study, &coded, &fit, std::move(grid)}};
  }
  BLENDSIM_ASSIGN_OR_RETURN(const LevelPlotChoice choice, ChooseLevelPlot(study, f.axes, f.at));
  std::vector<FigureModel> models;
  for (const LevelSlice& s : slices) {
    if (!LevelChosen(study, choice, s)) continue;
    if (s.study.factors.size() < 2) {
      return absl::InvalidArgumentError(
          absl::StrCat("--plot and --plot-dir draw a plane of two numeric factors; the study has ",
                       s.study.factors.size(),
                       " numeric (the categorical factors are drawn one level at a time)"));
    }
    BLENDSIM_ASSIGN_OR_RETURN(SliceGrid grid, MakeGrid(s.study, choice.axes, choice.at, 2));
    std::string suffix;
    size_t c = 0;
    for (size_t j = 0; j < study.factors.size(); ++j) {
      if (!study.factor_levels[j].empty()) {
        absl::StrAppend(&suffix, "-", study.factor_levels[j][s.levels[c++]]);
      }
    }
    models.push_back({&s.study, &s.coded, &s.fits[0], std::move(grid), s.text, suffix});
  }
  return models;
}

// FILE.png -> FILE-B.png.
std::string WithSuffix(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

absl::Status WriteFitFigures(const FitFlags& f, const Study& study, const Eigen::MatrixXd& coded,
                             const std::vector<ResponseSpec>& responses,
                             const std::vector<ResponseSurfaceFit>& fits,
                             const std::vector<ResponseTransform>& transforms,
                             const std::vector<std::optional<BoxCoxResult>>& box_cox,
                             const std::vector<std::vector<LevelSlice>>& slices) {
  if (f.plot.empty() && f.plot_dir.empty()) return absl::OkStatus();
  std::vector<plot::FigureContents> figures;
  if (!f.plot.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(const std::vector<FigureModel> models,
                              FigureModels(f, study, coded, fits[0], slices[0]));
    for (const FigureModel& m : models) {
      BLENDSIM_ASSIGN_OR_RETURN(
          plot::FigureContents c,
          FitContour(*m.study, *m.coded, responses[0], *m.fit, transforms[0], m.grid, m.level,
                     models.size() > 1 ? WithSuffix(f.plot, m.suffix) : f.plot));
      figures.push_back(std::move(c));
    }
  }
  if (!f.plot_dir.empty()) {
    for (size_t i = 0; i < fits.size(); ++i) {
      const std::string base = (std::filesystem::path(f.plot_dir) / responses[i].column).string();
      BLENDSIM_RETURN_IF_ERROR(
          cli::WriteDiagnosticPlots(base, responses[i].column, false, Diagnose(fits[i].ols),
                                    box_cox[i] ? &*box_cox[i] : nullptr, f.json));
      BLENDSIM_ASSIGN_OR_RETURN(const std::vector<FigureModel> models,
                                FigureModels(f, study, coded, fits[i], slices[i]));
      for (const FigureModel& m : models) {
        BLENDSIM_ASSIGN_OR_RETURN(
            plot::FigureContents c,
            FitContour(*m.study, *m.coded, responses[i], *m.fit, transforms[i], m.grid, m.level,
                       base + m.suffix + "-contour.png"));
        figures.push_back(std::move(c));
        const std::string prefix =
            absl::StrCat(m.level.empty() ? "" : m.level + ": ",
                         transforms[i].IsNone() ? "" : TransformName(transforms[i]) + " of ");
        BLENDSIM_ASSIGN_OR_RETURN(
            std::vector<plot::FigureContents> model,
            DrawModelPlots(*m.study, responses[i], *m.fit, m.grid, prefix, base + m.suffix));
        for (plot::FigureContents& p : model) figures.push_back(std::move(p));
      }
    }
  }
  if (!f.json) {
    if (!figures.empty()) std::cout << "\n";
    for (const plot::FigureContents& c : figures) PrintFigure(std::cout, c);
  }
  return absl::OkStatus();
}

// A mixture or blocked study: the flags those fits do not take are refused by name.
absl::Status RunOtherFit(const FitFlags& f, const Study& study,
                         const std::vector<ResponseSpec>& responses) {
  const std::string kind = study.components.empty() ? "a blocked" : "a mixture";
  const std::pair<bool, const char*> unsupported[] = {{!f.choice.stepwise.empty(), "--stepwise"},
                                                      {f.choice.eliminate > 0, "--eliminate"},
                                                      {f.summary, "--summary"},
                                                      {f.box_cox, "--boxcox"},
                                                      {f.transform != "none", "--transform"},
                                                      {f.lambda.has_value(), "--lambda"}};
  for (const auto& [given, flag] : unsupported) {
    if (given) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, " is not available for ", kind,
                       " fit (it takes --predict, --physical, --confidence, --digits, --json, "
                       "--diagnostic-plots, --plot, --plot-dir, --axes and --at)"));
    }
  }
  const FitOutputOptions o{.predict = f.predict,
                           .digits = f.digits,
                           .json = f.json,
                           .confidence = f.choice.confidence,
                           .physical = f.physical,
                           .diagnostic_plots = f.diagnostic_plots,
                           .plot = f.plot,
                           .plot_dir = f.plot_dir,
                           .axes = f.axes.empty() ? "1,2" : f.axes,
                           .at = f.at,
                           .block = f.block};
  if (!f.block.empty() && study.block_column.empty()) {
    return absl::InvalidArgumentError(
        "--block draws a blocked fit's block; this is a mixture fit, which has no blocks");
  }
  return study.components.empty() ? RunBlockedFit(study, responses, o)
                                  : RunMixtureFit(study, responses, o);
}

absl::Status RunFit(const FitFlags& f) {
  if (!f.plot.empty()) BLENDSIM_RETURN_IF_ERROR(plot::CheckPlotPath(f.plot, "--plot"));
  if (!f.plot_dir.empty()) BLENDSIM_RETURN_IF_ERROR(MakePlotDir(f.plot_dir, "--plot-dir"));
  BLENDSIM_ASSIGN_OR_RETURN(Study study, LoadStudy(f.study, ResponseFlagKind::kColumnOnly));
  std::vector<ResponseSpec> responses = study.responses;
  if (!f.response.empty()) {
    ResponseSpec r;
    r.column = f.response;
    r.model = f.model;
    for (const ResponseSpec& s : study.responses) {
      if (s.column == f.response) r = s;
    }
    responses = {r};
  }
  if (responses.empty()) {
    return absl::InvalidArgumentError("no response: give --response COLUMN (and --model)");
  }
  if (f.digits < 0 || f.digits > 12) {
    return absl::InvalidArgumentError(absl::StrCat("--digits must be in [0, 12], got ", f.digits));
  }
  if (!study.components.empty() || !study.block_column.empty()) {
    return RunOtherFit(f, study, responses);
  }
  if (!f.block.empty()) {
    return absl::InvalidArgumentError(
        "--block draws a blocked fit's block; the study has no blocks (give blocks.column or "
        "--block-column)");
  }
  const bool categorical = HasCategorical(study);
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd coded, StudyFitCoordinates(study));
  std::vector<Eigen::VectorXd> points;
  for (const std::string& p : f.predict) {
    if (categorical) {
      BLENDSIM_ASSIGN_OR_RETURN(FactorCoding coding, StudyCoding(study));
      BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd x, ActualPointToPoint(p, study, "--predict"));
      points.push_back(ToCoordinates(coding, x));
      continue;
    }
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd x, ActualPointToCoded(p, study.factors, "--predict"));
    points.push_back(x);
  }
  std::vector<ResponseSurfaceFit> fits;
  std::vector<FitSummary> summaries;
  std::vector<cli::RangeChoice> ranges;
  std::vector<std::vector<std::string>> warnings;
  std::vector<std::optional<BoxCoxResult>> box_cox;
  std::vector<ResponseTransform> transforms;
  std::vector<std::optional<StepwiseResult>> selections;
  std::vector<std::optional<CategoricalModel>> models;
  std::vector<std::vector<LevelSlice>> slices;
  for (const ResponseSpec& r : responses) {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd observed, study.data.Numeric(r.column));
    std::optional<BoxCoxResult> bc;
    if (f.box_cox || f.transform == "boxcox") {
      BLENDSIM_ASSIGN_OR_RETURN(auto terms,
                                ParseModel(r.model, static_cast<int>(study.factors.size())));
      if (categorical) {
        BLENDSIM_ASSIGN_OR_RETURN(FactorCoding coding, StudyCoding(study));
        auto model = ExpandModel(coding, terms);
        if (!model.ok()) {
          return absl::InvalidArgumentError(
              absl::StrCat("response ", r.column, ": ", model.status().message()));
        }
        terms = model->columns;
      }
      auto result = BoxCox(ModelMatrix(terms, coded), observed);
      if (!result.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat("response ", r.column, ": ", result.status().message()));
      }
      bc = *result;
    }
    ResponseTransform transform;
    if (f.lambda) {
      transform.lambda = *f.lambda;
    } else if (f.transform == "boxcox") {
      transform.lambda = bc->suggested_lambda;
    } else {
      auto t = ParseTransform(f.transform);
      if (!t.ok()) return absl::InvalidArgumentError(absl::StrCat("--", t.status().message()));
      transform = *t;
    }
    BLENDSIM_ASSIGN_OR_RETURN(FittedResponse fitted, FitOne(study, coded, r, f.choice, transform));
    BLENDSIM_ASSIGN_OR_RETURN(cli::RangeChoice range,
                              cli::ResolvePhysicalRange(f.physical, r.column, observed));
    if (categorical) {
      // Equations (and the range check) at every level; fixed levels do not restrict `fit`.
      Study every = study;
      for (FactorConstraint& c : every.constraints) c.level.reset();
      BLENDSIM_ASSIGN_OR_RETURN(std::vector<LevelSlice> s, LevelSlices(every, {fitted}));
      slices.push_back(std::move(s));
      const CategoricalView view = ViewOf(fitted.categorical, slices.back(), 0);
      warnings.push_back(cli::CollectCategoricalFitWarnings(r.column, fitted.fit, study.factors,
                                                            view.levels, view.numeric_factors,
                                                            range, transform));
    } else {
      slices.emplace_back();
      warnings.push_back(
          cli::CollectFitWarnings(r.column, fitted.fit, study.factors, range, transform));
    }
    ResponseSurfaceFit& fit = fitted.fit;
    selections.push_back(std::move(fitted.stepwise));
    models.push_back(std::move(fitted.categorical));
    ranges.push_back(range);
    box_cox.push_back(bc);
    transforms.push_back(transform);
    fits.push_back(std::move(fit));
    if (f.summary) {
      BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd y, study.data.Numeric(r.column));
      absl::StatusOr<FitSummary> s = SummarizeFit(coded, y);
      if (categorical) {
        BLENDSIM_ASSIGN_OR_RETURN(FactorCoding coding, StudyCoding(study));
        s = SummarizeCategoricalFit(coded, y, coding);
      }
      if (!s.ok()) return s.status();
      summaries.push_back(*std::move(s));
    }
  }
  Json j;
  if (f.json) j.BeginObject().Key("fits").BeginArray();
  for (size_t i = 0; i < fits.size(); ++i) {
    const ResponseSurfaceFit& fit = fits[i];
    const CategoricalView view = ViewOf(models[i], slices[i], 0);
    if (f.json) {
      JsonFit(j, study, responses[i], fit, view, warnings[i]);
      if (f.summary) cli::JsonFitSummary(j, summaries[i], {});
      if (selections[i]) JsonStepwise(j, *selections[i]);
      if (box_cox[i]) cli::JsonBoxCox(j, *box_cox[i]);
      j.Key("transform").BeginObject().Key("name").String(TransformName(transforms[i]));
      j.Key("lambda").Number(transforms[i].lambda).EndObject();
      j.Key("predictions").BeginArray();
    } else {
      if (i > 0) std::cout << "\n";
      if (f.summary) {
        cli::PrintFitSummary(std::cout, responses[i].column, summaries[i], {}, f.digits);
        std::cout << "\n";
      }
      if (box_cox[i]) cli::PrintBoxCox(std::cout, responses[i].column, *box_cox[i]);
      if (selections[i]) PrintStepwise(std::cout, responses[i].column, f.choice, *selections[i]);
      if (!transforms[i].IsNone()) {
        std::cout << "\nTransformed response: " << responses[i].column << "' = "
                  << (transforms[i].lambda == 0
                          ? absl::StrCat("ln(", responses[i].column, ")")
                          : absl::StrFormat("%s^%g", responses[i].column, transforms[i].lambda))
                  << " (" << TransformName(transforms[i])
                  << "); the tables below are on this scale\n\n";
      } else if (box_cox[i]) {
        std::cout << "\n";
      }
      PrintFit(study, responses[i], fit, view, f.digits, warnings[i]);
    }
    const ResponseTransform& tr = transforms[i];
    if (!points.empty() && !f.json) {
      std::cout << "\nPredictions (" << std::lround(100 * fit.confidence) << "% intervals"
                << (tr.IsNone() ? ""
                                : "; back-transformed to the original scale: the centre is the "
                                  "median, the interval ends map one to one")
                << ")\n";
    }
    TextTable t(tr.IsNone() ? std::vector<std::string>{"point", "mean", "se", "CI low", "CI high",
                                                       "PI low", "PI high"}
                            : std::vector<std::string>{"point", "transformed mean", "median",
                                                       "CI low", "CI high", "PI low", "PI high"});
    std::vector<std::string> prediction_warnings;
    for (size_t p = 0; p < points.size(); ++p) {
      const Prediction pr = Predict(fit, points[p], fit.confidence);
      const cli::BackTransformed bt = cli::BackTransform(pr, tr);
      const std::string v =
          cli::RangeViolation(responses[i].column, bt.centre, ranges[i], "at " + f.predict[p]);
      if (!v.empty()) prediction_warnings.push_back(v);
      if (f.json && !tr.IsNone()) {
        j.BeginObject().Key("at").String(f.predict[p]).Key("transformed_mean").Number(pr.mean);
        j.Key("transformed_se_mean").Number(pr.se_mean).Key("median").Number(bt.centre);
        j.Key("ci_low").Number(bt.ci_low).Key("ci_high").Number(bt.ci_high);
        j.Key("pi_low").Number(bt.pi_low).Key("pi_high").Number(bt.pi_high).EndObject();
      } else if (!f.json && !tr.IsNone()) {
        t.Add({f.predict[p], Fixed(pr.mean, f.digits), Fixed(bt.centre, f.digits),
               Fixed(bt.ci_low, f.digits), Fixed(bt.ci_high, f.digits), Fixed(bt.pi_low, f.digits),
               Fixed(bt.pi_high, f.digits)});
      } else if (f.json) {
        j.BeginObject()
            .Key("at")
            .String(f.predict[p])
            .Key("mean")
            .Number(pr.mean)
            .Key("se_mean")
            .Number(pr.se_mean)
            .Key("ci_low")
            .Number(pr.ci_low)
            .Key("ci_high")
            .Number(pr.ci_high)
            .Key("pi_low")
            .Number(pr.pi_low)
            .Key("pi_high")
            .Number(pr.pi_high)
            .EndObject();
      } else {
        t.Add({f.predict[p], Fixed(pr.mean, f.digits), Fixed(pr.se_mean, f.digits),
               Fixed(pr.ci_low, f.digits), Fixed(pr.ci_high, f.digits), Fixed(pr.pi_low, f.digits),
               Fixed(pr.pi_high, f.digits)});
      }
    }
    if (f.json) {
      j.EndArray().Key("prediction_warnings").Strings(prediction_warnings).EndObject();
    } else if (!points.empty()) {
      t.Print(std::cout);
      cli::PrintWarnings(std::cout, prediction_warnings);
    }
  }
  if (f.json) std::cout << j.EndArray().EndObject().str() << "\n";
  if (!f.diagnostic_plots.empty()) {
    for (size_t i = 0; i < fits.size(); ++i) {
      BLENDSIM_RETURN_IF_ERROR(cli::WriteDiagnosticPlots(
          f.diagnostic_plots, responses[i].column, fits.size() > 1, Diagnose(fits[i].ols),
          box_cox[i] ? &*box_cox[i] : nullptr, f.json));
    }
  }
  return WriteFitFigures(f, study, coded, responses, fits, transforms, box_cox, slices);
}

}  // namespace

void AddFitCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<FitFlags>();
  CLI::App* cmd = qbd->add_subcommand(
      "fit",
      "fit a response-surface model: coefficients, ANOVA, R2, predicted R2, adeq. "
      "precision, predictions");
  AddStudyFlags(cmd, &f->study, "");
  cmd->add_option("--response", f->response, "response column to fit");
  cmd->add_option("--component", f->study.components,
                  "mixture component COLUMN[:LOW:HIGH] (fractions summing to 1, default 0:1), "
                  "once per component: a Scheffé fit (--model linear | quadratic | special-cubic "
                  "| terms over x1..xq and process factors z1..zr); --factor then gives the "
                  "process factors");
  cmd->add_option("--block-column", f->study.block_column,
                  "data column naming each run's block: the fit gets a block effect");
  cmd->add_option("--model", f->model,
                  "linear | 2fi | quadratic | term list such as x1,x2,x3,x1x2,x2x3");
  AddFitChoice(cmd, &f->choice);
  cmd->add_option("--predict", f->predict,
                  "predict at v1,v2,... or NAME=VALUE,... (actual units; a categorical factor's "
                  "level by name); repeatable");
  cmd->add_option("--digits", f->digits, "decimals for estimates and sums of squares");
  cmd->add_option("--block", f->block,
                  "blocked fits: draw the figures of this block (its name in the block column; "
                  "default the average block, block effects 0)");
  cmd->add_option("--axes", f->axes,
                  "factors of the contour plot, e.g. 1,2 (default; with categorical factors the "
                  "first two numeric ones, drawn per level)");
  cmd->add_option("--at", f->at, "values of all factors for the plot slice (actual units)");
  cmd->add_option("--physical", f->physical,
                  "COLUMN:LOW:HIGH physical range of a response (a side may be empty); "
                  "default [0, inf) when every observation is >= 0; repeatable");
  cmd->add_flag("--boxcox", f->box_cox,
                "print the Box-Cox log-likelihood, best lambda, 95% interval and suggestion");
  cmd->add_option("--transform", f->transform,
                  "fit a transformed response: none | boxcox (the suggested lambda) | log | "
                  "sqrt | inverse | square | a lambda in [-3, 3]; predictions back-transformed")
      ->check(CLI::IsMember({"none", "boxcox", "log", "ln", "sqrt", "inverse", "square"}) |
              CLI::Range(-3.0, 3.0));
  cmd->add_option("--lambda", f->lambda, "fit y^LAMBDA (0: ln y); overrides --transform")
      ->check(CLI::Range(-3.0, 3.0));
  cmd->add_option("--diagnostic-plots", f->diagnostic_plots,
                  "write PREFIX-normal.png, -residuals-predicted, -residuals-run, "
                  "-predicted-actual (and -boxcox with --boxcox) PNG files");
  cmd->add_flag("--summary", f->summary,
                "first the fit summary: sequential SS, lack of fit and R2 of the linear, 2FI, "
                "quadratic and cubic models, and the suggested order");
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->add_option(
      "--plot", f->plot,
      "write FILE.png, .svg or .pdf: contour of the (first) response over --axes at --at with its "
      "specification limits and design space, the design runs marked; caption in "
      "FILE.txt");
  cmd->add_option("--plot-dir", f->plot_dir,
                  "write into DIR, per response COLUMN: the diagnostic plots (COLUMN-normal, "
                  "-residuals-predicted, -residuals-run, -predicted-actual, -boxcox with "
                  "--boxcox) and COLUMN-contour, -surface, -perturbation (through --at) and "
                  "-interaction (--axes x against y at its low and high) PNGs with captions");
  cmd->callback([f, exit_code] { Run("fit", exit_code, [f] { return RunFit(*f); }); });
}

}  // namespace blendsim::qbd::cli
