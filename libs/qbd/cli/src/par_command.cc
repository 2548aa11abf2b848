// `qbd par`: proven acceptable ranges (the largest factor box inside the operating space)
// around a set point, or the robust set point whose box is largest.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/proven_ranges.h"
#include "commands.h"
#include "json.h"
#include "study.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

struct ParFlags {
  StudyFlags study;
  FitChoice choice;
  std::string at;  // empty: robust set point
  int draws = 10000;
  uint64_t seed = 1;
  std::string coefficients = "t";
  bool residual_noise = false;
  std::string factor_sd;
  double failure_limit = 0.01;
  int points = 3;
  int candidates = 5;
  double tolerance = 1e-3;
  bool json = false;
};

absl::Status RunPar(const ParFlags& f) {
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
  // With categorical factors the ranges are those of the numeric factors at one level
  // combination (the per-level fits), which --fix or --at must name.
  std::string at = f.at;
  std::string level;
  if (HasCategorical(study)) {
    BLENDSIM_ASSIGN_OR_RETURN(const LevelPlotChoice choice, ChooseLevelPlot(study, "", f.at));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<LevelSlice> slices,
                              LevelSlices(study, fitted, choice.only));
    if (slices.size() != 1) {
      std::vector<std::string> open;
      for (size_t j = 0; j < study.factors.size(); ++j) {
        if (study.factor_levels[j].empty() || study.constraints[j].level || choice.only[j]) {
          continue;
        }
        open.push_back(absl::StrCat("factors[", j, "] (", study.factors[j].name,
                                    ") is categorical (levels ",
                                    absl::StrJoin(study.factor_levels[j], ", "), ")"));
      }
      return absl::InvalidArgumentError(absl::StrCat(
          absl::StrJoin(open, "; "),
          ": proven acceptable ranges are ranges of numeric factors at one level; give "
          "--fix FACTOR=LEVEL or --at FACTOR=LEVEL,..."));
    }
    if (slices[0].study.factors.empty()) {
      return absl::InvalidArgumentError(
          "factors: every factor is categorical; proven acceptable ranges need a numeric factor");
    }
    level = slices[0].text;
    at = f.at.empty() ? "" : choice.at;
    study = slices[0].study;
    coded = slices[0].coded;
    fitted.clear();
    for (ResponseSurfaceFit& fit : slices[0].fits) fitted.push_back({std::move(fit), std::nullopt});
  }
  std::vector<ResponseSurfaceFit> fits;
  fits.reserve(fitted.size());
  for (FittedResponse& r : fitted) fits.push_back(std::move(r.fit));
  std::vector<ResponseLimit> limits;
  for (size_t i = 0; i < fits.size(); ++i) {
    const ResponseSpec& r = study.responses[i];
    if (!std::isfinite(r.spec_lower) && !std::isfinite(r.spec_upper)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "responses[", i, "] (", r.column, ") has no specification limit: nothing can fail"));
    }
    limits.push_back({r.column, &fits[i], r.spec_lower, r.spec_upper});
  }
  ParOptions o;
  MonteCarloOptions& mc = o.monte_carlo;
  mc.draws = f.draws;
  mc.seed = f.seed;
  mc.residual_noise = f.residual_noise;
  mc.failure_limit = f.failure_limit;
  mc.coefficients = f.coefficients == "t"        ? CoefficientDraw::kStudentT
                    : f.coefficients == "normal" ? CoefficientDraw::kNormal
                                                 : CoefficientDraw::kNone;
  if (!f.factor_sd.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> sd, ParseNumberList(f.factor_sd, "--factor-sd"));
    if (sd.size() != study.factors.size()) {
      return absl::InvalidArgumentError(absl::StrCat("--factor-sd: give ", study.factors.size(),
                                                     " SDs (actual units), got ", sd.size()));
    }
    mc.factor_sd.resize(sd.size());
    for (size_t j = 0; j < sd.size(); ++j) {
      mc.factor_sd(j) = sd[j] / ((study.factors[j].high - study.factors[j].low) / 2);
    }
  }
  o.points_per_axis = f.points;
  o.candidates_per_axis = f.candidates;
  o.tolerance = f.tolerance;
  SearchBox(study, &o.lower, &o.upper);
  const bool robust = at.empty();
  absl::StatusOr<ProvenRanges> par;
  if (robust) {
    par = RobustSetPoint(limits, o);
  } else {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd x0, ActualPointToCoded(at, study.factors, "--at"));
    par = ProvenAcceptableRanges(limits, x0, o);
  }
  if (!par.ok()) return par.status();
  const int k = static_cast<int>(study.factors.size());
  std::vector<double> set(k), low(k), high(k);
  for (int j = 0; j < k; ++j) {
    const Factor& fa = study.factors[j];
    const double c = (fa.high + fa.low) / 2, h = (fa.high - fa.low) / 2;
    set[j] = c + h * par->set_point(j);
    low[j] = c + h * (par->set_point(j) - par->half_width(j));
    high[j] = c + h * (par->set_point(j) + par->half_width(j));
  }
  const std::string constraints = ConstraintText(study);
  if (f.json) {
    Json j;
    j.BeginObject().Key("robust_set_point").Bool(robust);
    if (!level.empty()) j.Key("levels").String(level);
    j.Key("factors").BeginArray();
    for (int i = 0; i < k; ++i) {
      j.BeginObject().Key("factor").String(study.factors[i].name).Key("set_point").Number(set[i]);
      j.Key("par_low").Number(low[i]).Key("par_high").Number(high[i]);
      j.Key("half_width_coded").Number(par->half_width(i)).EndObject();
    }
    j.EndArray().Key("limits").BeginArray();
    for (const ResponseLimit& l : limits) {
      j.BeginObject().Key("response").String(l.name).Key("lower").Number(l.lower);
      j.Key("upper").Number(l.upper).EndObject();
    }
    j.EndArray()
        .Key("constraints")
        .String(constraints)
        .Key("failure_limit")
        .Number(mc.failure_limit)
        .Key("coefficients")
        .String(f.coefficients)
        .Key("residual_noise")
        .Bool(mc.residual_noise)
        .Key("factor_sd_coded")
        .Numbers(mc.factor_sd)
        .Key("draws")
        .Int(mc.draws)
        .Key("seed")
        .Int(static_cast<long>(mc.seed))
        .Key("points_per_axis")
        .Int(o.points_per_axis)
        .Key("exact")
        .Bool(par->exact)
        .Key("common_half_width_coded")
        .Number(par->common_half_width)
        .Key("set_point_failure")
        .Number(par->set_point_failure)
        .Key("worst_failure")
        .Number(par->worst_failure)
        .Key("monte_carlo_worst_failure")
        .Number(par->monte_carlo_worst_failure);
    std::cout << j.EndObject().str() << "\n";
    return absl::OkStatus();
  }
  std::cout << "Proven acceptable ranges: the largest box "
            << (robust ? "around the robust set point" : "around the set point")
            << " inside the operating space (failure probability < " << mc.failure_limit
            << ";\n  coefficients " << f.coefficients
            << (mc.residual_noise ? ", residual noise" : ", no residual noise")
            << (par->exact
                    ? "; exact tail probabilities"
                    : absl::StrCat("; Monte Carlo, ", mc.draws, " draws (seed ", mc.seed, ")"))
            << "; box checked on " << o.points_per_axis
            << " points per factor, corners included)\n";
  if (!level.empty()) std::cout << "at " << level << " (the level's fit)\n";
  for (const ResponseLimit& l : limits) {
    std::cout << absl::StrFormat("  %s in [%g, %g]\n", l.name, l.lower, l.upper);
  }
  if (!constraints.empty()) std::cout << "search box: " << constraints << "\n";
  TextTable t({"factor", "set point", "PAR low", "PAR high", "half-width (coded)"});
  for (int i = 0; i < k; ++i) {
    t.Add({study.factors[i].name, Fixed(set[i], 3), Fixed(low[i], 3), Fixed(high[i], 3),
           Fixed(par->half_width(i), 4)});
  }
  t.Print(std::cout);
  std::cout << absl::StrFormat(
      "failure probability: %.4g at the set point, at most %.4g in the box (Monte Carlo, %d "
      "draws per point: %.4g)\n",
      par->set_point_failure, par->worst_failure, mc.draws, par->monte_carlo_worst_failure);
  return absl::OkStatus();
}

}  // namespace

void AddParCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<ParFlags>();
  CLI::App* cmd = qbd->add_subcommand(
      "par",
      "proven acceptable ranges: the largest factor box around a set point (--at) inside the "
      "operating space, or the robust set point (no --at) whose box is largest");
  AddStudyFlags(cmd, &f->study,
                "COLUMN:MODEL:LOWER:UPPER specification limits (either may be empty); "
                "repeatable");
  AddConstraintFlags(cmd, &f->study);
  AddFitChoice(cmd, &f->choice);
  cmd->add_option("--at", f->at,
                  "set point NAME=VALUE,... or v1,v2,... (actual units; a categorical factor's "
                  "level by name, which with --fix FACTOR=LEVEL chooses the level's fit); "
                  "default: find the robust set point");
  cmd->add_option("--draws", f->draws, "Monte Carlo draws per point (default 10000)");
  cmd->add_option("--seed", f->seed, "Monte Carlo seed");
  cmd->add_option("--coefficients", f->coefficients, "coefficient draws: t | normal | none")
      ->check(CLI::IsMember({"t", "normal", "none"}));
  cmd->add_flag("--residual-noise", f->residual_noise, "add residual noise to each draw");
  cmd->add_option("--factor-sd", f->factor_sd,
                  "factor SDs sd1,sd2,... (actual units); Monte Carlo throughout");
  cmd->add_option("--failure-limit", f->failure_limit,
                  "operating space: failure probability below this (default 0.01)");
  cmd->add_option("--points", f->points, "box check points per factor, 2..11 (default 3)");
  cmd->add_option("--candidates", f->candidates,
                  "robust set point: starting grid per factor, 2..21 (default 5)");
  cmd->add_option("--tolerance", f->tolerance, "half-width tolerance, coded (default 0.001)");
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->callback([f, exit_code] { Run("par", exit_code, [f] { return RunPar(*f); }); });
}

}  // namespace blendsim::qbd::cli
