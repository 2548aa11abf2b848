// `qbd space`: design space and Monte Carlo operating space over two factors.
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
#include "blendsim/qbd/design_space.h"
#include "blendsim/qbd/plot.h"
#include "commands.h"
#include "figures.h"
#include "json.h"
#include "study.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

struct SpaceFlags {
  StudyFlags study;
  FitChoice choice;
  std::string axes;  // default 1,2; with categorical factors the first two numeric ones
  std::string at;
  int grid = 41;
  std::string bound = "mean";
  double confidence = 0.95;
  bool monte_carlo = false;
  int draws = 10000;
  uint64_t seed = 1;
  std::string coefficients = "t";
  bool residual_noise = false;
  std::string factor_sd;
  double failure_limit = 0.01;
  bool json = false;
  std::string plot;
  std::vector<std::string> set_points;  // marked on the --plot figure
};

void PrintMap(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const Eigen::MatrixXi& mask,
              const Factor& fx, const Factor& fy) {
  // Top row = highest y; at most ~41 characters per axis.
  const int step_x = std::max<int>(1, static_cast<int>((x.size() + 40) / 41));
  const int step_y = std::max<int>(1, static_cast<int>((y.size() + 20) / 21));
  for (Eigen::Index iy = y.size() - 1; iy >= 0; iy -= step_y) {
    std::string line = absl::StrFormat("%10.4g |", ActualAxis(y.segment(iy, 1), fy)(0));
    for (Eigen::Index ix = 0; ix < x.size(); ix += step_x) line += mask(iy, ix) ? '#' : '.';
    std::cout << line << "\n";
  }
  const Eigen::VectorXd ax = ActualAxis(x, fx);
  std::cout << absl::StrFormat("%10s  %-.4g .. %.4g (%s); rows: %s\n", "", ax(0), ax(ax.size() - 1),
                               fx.name, fy.name);
}

// The noise model of the Monte Carlo draws in words, for the failure map's title.
std::string Scenario(const SpaceFlags& f, const MonteCarloOptions& mc) {
  std::vector<std::string> parts = {f.coefficients == "none"
                                        ? std::string("coefficients fixed")
                                        : absl::StrCat("coefficients ", f.coefficients)};
  if (mc.residual_noise) parts.push_back("residual noise");
  if (mc.factor_sd.size() != 0) parts.push_back("factor noise sd " + f.factor_sd);
  return absl::StrCat(absl::StrJoin(parts, ", "), ", seed ", mc.seed);
}

// The design-space figure: a contour of the response with its limits and region for one
// response, the overlay of every response's limits for several.
absl::StatusOr<plot::FigureContents> SpaceFigure(const SpaceFlags& f, const Study& study,
                                                 const Eigen::MatrixXd& coded,
                                                 const std::vector<ResponseSurfaceFit>& fits,
                                                 const SliceGrid& grid,
                                                 const DesignSpaceOptions& ds,
                                                 const std::string& level) {
  std::vector<PlaneResponse> responses;
  for (size_t i = 0; i < fits.size(); ++i) {
    const ResponseSpec& r = study.responses[i];
    responses.push_back({&fits[i], ResponseLabel(r), r.spec_lower, r.spec_upper});
  }
  PlaneFigure figure;
  figure.limit_kind = "specification limits";
  figure.bound = ds;
  for (const std::string& p : f.set_points) {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd x,
                              ActualPointToCoded(p, study.factors, "--set-point"));
    figure.set_points.push_back(x);
  }
  if (responses.size() == 1) {
    figure.title = absl::StrCat(responses[0].label, SliceLabel(study, grid),
                                level.empty() ? "" : ", " + level);
    return DrawContour(study, coded, responses[0], grid, figure, f.plot);
  }
  figure.title =
      absl::StrCat("Design space", SliceLabel(study, grid), level.empty() ? "" : ", " + level);
  return DrawOverlay(study, coded, responses, grid, figure, f.plot);
}

// The design space (and with --monte-carlo the operating space) of one study over its numeric
// factors: text on stdout, or one JSON object into *j. `level` names the categorical levels
// of the map ("material = M1"; empty for a study without categorical factors).
absl::Status MapSlice(const SpaceFlags& f, const Study& study, const Eigen::MatrixXd& coded,
                      const std::vector<ResponseSurfaceFit>& fits, const std::string& axes,
                      const std::string& at, const std::string& level, Json* out) {
  std::vector<ResponseLimit> limits;
  for (size_t i = 0; i < fits.size(); ++i) {
    limits.push_back({study.responses[i].column, &fits[i], study.responses[i].spec_lower,
                      study.responses[i].spec_upper});
  }
  BLENDSIM_ASSIGN_OR_RETURN(SliceGrid grid, MakeGrid(study, axes, at, f.grid));
  const Factor& fx = study.factors[grid.axis_x];
  const Factor& fy = study.factors[grid.axis_y];
  DesignSpaceOptions ds;
  if (f.bound == "mean") {
    ds.bound = SpaceBound::kMean;
  } else if (f.bound == "confidence" || f.bound == "ci") {
    ds.bound = SpaceBound::kConfidence;
  } else if (f.bound == "prediction" || f.bound == "pi") {
    ds.bound = SpaceBound::kPrediction;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("--bound must be mean, confidence or prediction, got '", f.bound, "'"));
  }
  ds.confidence = f.confidence;
  BLENDSIM_ASSIGN_OR_RETURN(DesignSpaceMap map, MapDesignSpace(limits, grid, ds));
  std::optional<FailureMap> failure;
  MonteCarloOptions mc;
  if (f.monte_carlo) {
    mc.draws = f.draws;
    mc.seed = f.seed;
    mc.residual_noise = f.residual_noise;
    mc.failure_limit = f.failure_limit;
    if (f.coefficients == "t") {
      mc.coefficients = CoefficientDraw::kStudentT;
    } else if (f.coefficients == "normal") {
      mc.coefficients = CoefficientDraw::kNormal;
    } else if (f.coefficients == "none") {
      mc.coefficients = CoefficientDraw::kNone;
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat("--coefficients must be t, normal or none, got '", f.coefficients, "'"));
    }
    if (!f.factor_sd.empty()) {
      BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> sd,
                                cli::ParseNumberList(f.factor_sd, "--factor-sd"));
      if (sd.size() != study.factors.size()) {
        return absl::InvalidArgumentError(absl::StrCat("--factor-sd: give ", study.factors.size(),
                                                       " SDs (actual units), got ", sd.size()));
      }
      mc.factor_sd.resize(sd.size());
      for (size_t j = 0; j < sd.size(); ++j) {
        mc.factor_sd(j) = sd[j] / ((study.factors[j].high - study.factors[j].low) / 2);
      }
    }
    BLENDSIM_ASSIGN_OR_RETURN(FailureMap fm, MapFailureProbability(limits, grid, mc));
    failure = std::move(fm);
  }
  const Eigen::VectorXd ax = ActualAxis(map.x, fx);
  const Eigen::VectorXd ay = ActualAxis(map.y, fy);
  if (f.json) {
    Json& j = *out;
    j.BeginObject();
    if (!level.empty()) j.Key("levels").String(level);
    j.Key("x_factor")
        .String(fx.name)
        .Key("y_factor")
        .String(fy.name)
        .Key("x")
        .Numbers(ax)
        .Key("y")
        .Numbers(ay)
        .Key("bound")
        .String(f.bound)
        .Key("interval")
        .Number(f.confidence)
        .Key("slice_coded")
        .Numbers(grid.fixed)
        .Key("constraints")
        .String(ConstraintText(study))
        .Key("design_space")
        .IntMatrix(map.pass)
        .Key("design_space_area_fraction")
        .Number(map.area_fraction);
    if (failure) {
      j.Key("seed")
          .Int(static_cast<long>(mc.seed))
          .Key("coefficients")
          .String(f.coefficients)
          .Key("residual_noise")
          .Bool(mc.residual_noise)
          .Key("factor_sd_coded")
          .Numbers(mc.factor_sd)
          .Key("draws")
          .Int(mc.draws)
          .Key("failure_limit")
          .Number(mc.failure_limit)
          .Key("failure_probability")
          .Matrix(failure->probability)
          .Key("operating_space")
          .IntMatrix(failure->below_limit)
          .Key("operating_space_area_fraction")
          .Number(failure->area_fraction);
    }
    j.Key("limits").BeginArray();
    for (const ResponseLimit& l : limits) {
      j.BeginObject().Key("response").String(l.name).Key("lower").Number(l.lower);
      j.Key("upper").Number(l.upper).EndObject();
    }
    j.EndArray().EndObject();
  } else {
    std::cout << "Design space over " << fx.name << " x " << fy.name
              << SliceTitle(study.factors, grid) << (level.empty() ? "" : " at " + level) << " ("
              << f.bound << " bound";
    if (ds.bound != SpaceBound::kMean) std::cout << ", " << f.confidence;
    std::cout << "), " << grid.nx << " x " << grid.ny << " grid\n";
    for (const ResponseLimit& l : limits) {
      std::cout << absl::StrFormat("  %s in [%g, %g]\n", l.name, l.lower, l.upper);
    }
    std::cout << absl::StrFormat("design space area fraction: %.4f\n", map.area_fraction);
    PrintMap(map.x, map.y, map.pass, fx, fy);
    if (failure) {
      std::cout << absl::StrFormat(
          "\nMonte Carlo operating space: %d draws per point (seed %d), failure probability < "
          "%g\noperating space area fraction: %.4f\n",
          mc.draws, mc.seed, mc.failure_limit, failure->area_fraction);
      PrintMap(failure->x, failure->y, failure->below_limit, fx, fy);
    }
  }
  if (!f.plot.empty()) {
    plot::FigureContents figure;
    if (failure) {
      plot::ProbabilityMapPlot pm;
      pm.title = absl::StrCat("Failure probability", SliceLabel(study, grid),
                              level.empty() ? "" : ", " + level);
      pm.scenario = Scenario(f, mc);
      pm.draws = mc.draws;
      pm.x_label = FactorLabel(study, grid.axis_x);
      pm.y_label = FactorLabel(study, grid.axis_y);
      pm.x = ax;
      pm.y = ay;
      pm.probability = failure->probability;
      pm.limit = mc.failure_limit;
      BLENDSIM_ASSIGN_OR_RETURN(figure, plot::FailureMapPng(pm, f.plot));
    } else {
      BLENDSIM_ASSIGN_OR_RETURN(figure, SpaceFigure(f, study, coded, fits, grid, ds, level));
    }
    if (!f.json) {
      std::cout << "\n";
      PrintFigure(std::cout, figure);
    }
  }
  return absl::OkStatus();
}

absl::Status RunSpace(const SpaceFlags& f) {
  if (!f.plot.empty()) BLENDSIM_RETURN_IF_ERROR(plot::CheckPlotPath(f.plot, "--plot"));
  BLENDSIM_ASSIGN_OR_RETURN(Study study, LoadStudy(f.study, ResponseFlagKind::kSpecification));
  PrintDeprecations(study);
  if (study.responses.empty()) {
    return absl::InvalidArgumentError(
        "no responses: give --response COLUMN:MODEL:LOWER:UPPER or a --study file");
  }
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd coded, StudyFitCoordinates(study));
  std::vector<FittedResponse> fitted;
  for (const ResponseSpec& r : study.responses) {
    BLENDSIM_ASSIGN_OR_RETURN(FittedResponse one, FitOne(study, coded, r, f.choice));
    fitted.push_back(std::move(one));
  }
  if (!HasCategorical(study)) {
    std::vector<ResponseSurfaceFit> fits;
    for (FittedResponse& r : fitted) fits.push_back(std::move(r.fit));
    Json j;
    BLENDSIM_RETURN_IF_ERROR(
        MapSlice(f, study, coded, fits, f.axes.empty() ? "1,2" : f.axes, f.at, "", &j));
    if (f.json) std::cout << j.str() << "\n";
    return absl::OkStatus();
  }
  // Categorical factors: one map per level combination (the --fix or --at level only).
  BLENDSIM_ASSIGN_OR_RETURN(const LevelPlotChoice choice, ChooseLevelPlot(study, f.axes, f.at));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<LevelSlice> slices,
                            LevelSlices(study, fitted, choice.only));
  if (!f.plot.empty() && slices.size() > 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--plot draws one level combination; the study maps ", slices.size(),
                     ": fix the categorical factors (--fix FACTOR=LEVEL or --at FACTOR=LEVEL)"));
  }
  Json j;
  if (f.json) j.BeginObject().Key("maps").BeginArray();
  for (size_t s = 0; s < slices.size(); ++s) {
    if (!f.json && s > 0) std::cout << "\n";
    BLENDSIM_RETURN_IF_ERROR(MapSlice(f, slices[s].study, slices[s].coded, slices[s].fits,
                                      choice.axes, choice.at, slices[s].text, &j));
  }
  if (f.json) std::cout << j.EndArray().EndObject().str() << "\n";
  return absl::OkStatus();
}

}  // namespace

void AddSpaceCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<SpaceFlags>();
  CLI::App* cmd = qbd->add_subcommand(
      "space", "design space over two factors and, with --monte-carlo, the operating space");
  AddStudyFlags(cmd, &f->study, "COLUMN:MODEL:LOWER:UPPER (either limit may be empty); repeatable");
  AddConstraintFlags(cmd, &f->study);
  AddFitChoice(cmd, &f->choice);
  cmd->add_option("--axes", f->axes,
                  "the two factors of the map, e.g. 1,2 (default: the first two numeric factors)");
  cmd->add_option("--at", f->at,
                  "values of all factors (actual units); default centre; a categorical factor's "
                  "level maps that level only");
  cmd->add_option("--grid", f->grid, "grid points per axis (default 41)");
  cmd->add_option("--bound", f->bound, "mean | confidence | prediction (default mean)");
  cmd->add_option("--interval", f->confidence, "level of the --bound interval (default 0.95)");
  cmd->add_flag("--monte-carlo", f->monte_carlo, "also compute the failure-probability map");
  cmd->add_option("--draws", f->draws, "Monte Carlo draws per grid point (default 10000)");
  cmd->add_option("--seed", f->seed, "Monte Carlo seed");
  cmd->add_option("--coefficients", f->coefficients, "coefficient draws: t | normal | none");
  cmd->add_flag("--residual-noise", f->residual_noise, "add residual noise to each draw");
  cmd->add_option("--factor-sd", f->factor_sd, "factor SDs sd1,sd2,... (actual units)");
  cmd->add_option("--failure-limit", f->failure_limit,
                  "operating space: failure probability below this (default 0.01)");
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->add_option(
      "--plot", f->plot,
      "write FILE.png, .svg or .pdf (caption in FILE.txt): with --monte-carlo the failure-"
      "probability map; else for one response its contour with the limits and the "
      "design space hatched, for several the overlay of their limits with the design "
      "space shaded");
  cmd->add_option("--set-point", f->set_points,
                  "mark a set point on the --plot figure: v1,v2,... or NAME=VALUE,... (actual "
                  "units); repeatable");
  cmd->callback([f, exit_code] { Run("space", exit_code, [f] { return RunSpace(*f); }); });
}

}  // namespace blendsim::qbd::cli
