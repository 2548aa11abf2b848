#include "fit_report.h"

#include <cmath>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "blendsim/qbd/diagnostic_plots.h"
#include "blendsim/qbd/equation.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

std::string FlagList(const RunDiagnostic& r) {
  std::vector<std::string> names;
  for (DiagnosticFlag f : r.flags) names.push_back(DiagnosticFlagName(f));
  return absl::StrJoin(names, ", ");
}

// The usual limits; Cook's D > 4/n and DFFITS are the softer screens.
bool BeyondLimits(const RunDiagnostic& r) {
  for (DiagnosticFlag f : r.flags) {
    if (f != DiagnosticFlag::kCookAboveFourOverN && f != DiagnosticFlag::kDffits) return true;
  }
  return false;
}

}  // namespace

void PrintCoefficients(std::ostream& out, const std::vector<CoefficientRow>& rows,
                       double confidence, int digits, bool with_vif) {
  const int ci = static_cast<int>(std::lround(100 * confidence));
  std::vector<std::string> header = {"term",
                                     "estimate",
                                     "std err",
                                     "t",
                                     "p",
                                     absl::StrCat(ci, "% CI low"),
                                     absl::StrCat(ci, "% CI high")};
  if (with_vif) header.push_back("VIF");
  TextTable c(header);
  for (const CoefficientRow& r : rows) {
    std::vector<std::string> row = {r.term == "1" ? "intercept" : r.term,
                                    Fixed(r.estimate, digits),
                                    Fixed(r.standard_error, digits),
                                    Fixed(r.t_value, 2),
                                    PValue(r.p_value),
                                    Fixed(r.ci_low, digits),
                                    Fixed(r.ci_high, digits)};
    if (with_vif) row.push_back(Fixed(r.vif, 2));
    c.Add(row);
  }
  c.Print(out);
}

void PrintAnova(std::ostream& out, const std::vector<AnovaRow>& rows, int digits) {
  TextTable a({"source", "SS", "df", "MS", "F", "p"});
  for (const AnovaRow& r : rows) {
    a.Add({r.source, Fixed(r.sum_of_squares, digits), absl::StrCat(r.df),
           Fixed(r.mean_square, digits), Fixed(r.f_value, 2), PValue(r.p_value)});
  }
  a.Print(out);
}

void JsonCoefficients(Json& j, const std::vector<CoefficientRow>& rows) {
  j.Key("coefficients").BeginArray();
  for (const CoefficientRow& r : rows) {
    j.BeginObject().Key("term").String(r.term).Key("estimate").Number(r.estimate);
    j.Key("std_error").Number(r.standard_error).Key("t").Number(r.t_value);
    j.Key("p").Number(r.p_value).Key("ci_low").Number(r.ci_low);
    j.Key("ci_high").Number(r.ci_high).Key("vif").Number(r.vif).EndObject();
  }
  j.EndArray();
}

void JsonAnova(Json& j, const std::vector<AnovaRow>& rows) {
  j.Key("anova").BeginArray();
  for (const AnovaRow& r : rows) {
    j.BeginObject().Key("source").String(r.source).Key("ss").Number(r.sum_of_squares);
    j.Key("df").Int(r.df).Key("ms").Number(r.mean_square).Key("f").Number(r.f_value);
    j.Key("p").Number(r.p_value).EndObject();
  }
  j.EndArray();
}

std::string EquationText(const std::vector<CoefficientRow>& rows, int digits) {
  std::string text;
  for (const CoefficientRow& r : rows) {
    const std::string value = absl::StrFormat("%.*f", digits, std::abs(r.estimate));
    const std::string term = r.term == "1" ? value : absl::StrCat(value, " ", r.term);
    if (text.empty()) {
      text = r.estimate < 0 ? "-" + term : term;
    } else {
      absl::StrAppend(&text, r.estimate < 0 ? " - " : " + ", term);
    }
  }
  return text;
}

void PrintPredictions(std::ostream& out, const std::vector<std::string>& at,
                      const std::vector<Prediction>& predictions, double confidence, int digits) {
  if (predictions.empty()) return;
  out << "\nPredictions (" << std::lround(100 * confidence) << "% intervals)\n";
  TextTable t({"point", "mean", "se", "CI low", "CI high", "PI low", "PI high"});
  for (size_t p = 0; p < predictions.size(); ++p) {
    const Prediction& pr = predictions[p];
    t.Add({at[p], Fixed(pr.mean, digits), Fixed(pr.se_mean, digits), Fixed(pr.ci_low, digits),
           Fixed(pr.ci_high, digits), Fixed(pr.pi_low, digits), Fixed(pr.pi_high, digits)});
  }
  t.Print(out);
}

void JsonPredictions(Json& j, const std::vector<std::string>& at,
                     const std::vector<Prediction>& predictions) {
  j.Key("predictions").BeginArray();
  for (size_t p = 0; p < predictions.size(); ++p) {
    const Prediction& pr = predictions[p];
    j.BeginObject().Key("at").String(at[p]).Key("mean").Number(pr.mean);
    j.Key("se_mean").Number(pr.se_mean).Key("ci_low").Number(pr.ci_low);
    j.Key("ci_high").Number(pr.ci_high).Key("pi_low").Number(pr.pi_low);
    j.Key("pi_high").Number(pr.pi_high).EndObject();
  }
  j.EndArray();
}

void PrintStatistics(std::ostream& out, const FitStatisticsRow& s) {
  TextTable t({"statistic", "value"});
  t.Add({"Std. dev.", Fixed(s.std_dev, 4)});
  t.Add({"Mean", Fixed(s.mean, 4)});
  t.Add({"C.V. %", Fixed(100 * s.std_dev / s.mean, 2)});
  t.Add({"R-squared", Fixed(s.r_squared, 4)});
  t.Add({"Adj R-squared", Fixed(s.adj_r_squared, 4)});
  t.Add({"Pred R-squared", Fixed(s.pred_r_squared, 4)});
  t.Add({"PRESS", Fixed(s.press, 4)});
  t.Add({"Adeq precision", Fixed(s.adequate_precision, 3)});
  t.Print(out);
}

void JsonStatistics(Json& j, const FitStatisticsRow& s) {
  j.Key("std_dev").Number(s.std_dev).Key("mean").Number(s.mean);
  j.Key("cv_percent").Number(100 * s.std_dev / s.mean).Key("r_squared").Number(s.r_squared);
  j.Key("adj_r_squared").Number(s.adj_r_squared).Key("pred_r_squared").Number(s.pred_r_squared);
  j.Key("press").Number(s.press).Key("adequate_precision").Number(s.adequate_precision);
}

void PrintDiagnostics(std::ostream& out, const FitDiagnostics& d,
                      const std::vector<std::string>& run_labels, int digits) {
  out << "\nDiagnostics per run (studentized residuals: internal r = e / (s sqrt(1 - h)), "
         "external t = with run left out)\n";
  TextTable t({"run", "actual", "predicted", "residual", "leverage", "int. stud.", "ext. stud.",
               "Cook's D", "DFFITS", "flags"});
  for (const RunDiagnostic& r : d.runs) {
    t.Add({run_labels[r.index], Fixed(r.actual, digits), Fixed(r.predicted, digits),
           Fixed(r.residual, digits), Fixed(r.leverage, 3), Fixed(r.internally_studentized, 3),
           Fixed(r.externally_studentized, 3), Fixed(r.cooks_distance, 3), Fixed(r.dffits, 3),
           FlagList(r)});
  }
  t.LeftAlignLast();
  t.Print(out);
  const DiagnosticLimits& l = d.limits;
  out << absl::StrFormat(
      "limits: |t| > %s (Bonferroni outlier t, alpha 0.05) and |t| > 3; Cook's D > 1 (and > 4/n "
      "= %.4f); leverage > 2p/n = %.4f; |DFFITS| > 2 sqrt(p/n) = %.4f\n",
      Fixed(l.outlier_t, 4), l.cooks_soft, l.leverage, l.dffits);
  std::vector<std::string> softer;
  bool any = false;
  for (int i : d.flagged) {
    const RunDiagnostic& r = d.runs[i];
    if (!BeyondLimits(r)) {
      softer.push_back(run_labels[i]);
      continue;
    }
    if (!any) out << "runs beyond the limits:\n";
    any = true;
    out << absl::StrFormat("  run %s: %s (t = %.3f, Cook's D = %.3f, leverage = %.3f)\n",
                           run_labels[i], FlagList(r), r.externally_studentized, r.cooks_distance,
                           r.leverage);
  }
  if (!any) out << "runs beyond the limits: none\n";
  if (!softer.empty()) {
    out << "softer flags only (Cook's D > 4/n or |DFFITS| > 2 sqrt(p/n)): runs "
        << absl::StrJoin(softer, ", ") << "\n";
  }
}

void JsonDiagnostics(Json& j, const FitDiagnostics& d, const std::vector<std::string>& run_labels) {
  j.Key("diagnostics").BeginObject().Key("limits").BeginObject();
  j.Key("outlier_t").Number(d.limits.outlier_t).Key("studentized").Number(d.limits.studentized);
  j.Key("cooks").Number(d.limits.cooks).Key("cooks_soft").Number(d.limits.cooks_soft);
  j.Key("leverage").Number(d.limits.leverage).Key("dffits").Number(d.limits.dffits).EndObject();
  j.Key("runs").BeginArray();
  for (const RunDiagnostic& r : d.runs) {
    std::vector<std::string> flags;
    for (DiagnosticFlag f : r.flags) flags.push_back(DiagnosticFlagName(f));
    j.BeginObject().Key("run").String(run_labels[r.index]);
    j.Key("actual").Number(r.actual).Key("predicted").Number(r.predicted);
    j.Key("residual").Number(r.residual).Key("leverage").Number(r.leverage);
    j.Key("internally_studentized").Number(r.internally_studentized);
    j.Key("externally_studentized").Number(r.externally_studentized);
    j.Key("cooks_distance").Number(r.cooks_distance).Key("dffits").Number(r.dffits);
    j.Key("flags").Strings(flags).EndObject();
  }
  j.EndArray().Key("flagged_runs").BeginArray();
  for (int i : d.flagged) j.String(run_labels[i]);
  j.EndArray().EndObject();
}

void PrintEquations(std::ostream& out, const std::string& response, const ResponseSurfaceFit& fit,
                    const std::vector<Factor>& factors, int digits) {
  out << "\nEquation in coded units (x_j in [-1, 1]):\n  " << response << " = "
      << CodedEquationText(fit, digits) << "\n";
  out << "Equation in actual units (factor values as in the data):\n  " << response << " = "
      << ActualEquationText(ActualUnitsEquation(fit, factors), factors, 6) << "\n";
}

void JsonEquations(Json& j, const ResponseSurfaceFit& fit, const std::vector<Factor>& factors) {
  j.Key("actual_equation").BeginArray();
  for (const EquationTerm& e : ActualUnitsEquation(fit, factors)) {
    std::vector<std::string> names;
    for (size_t f = 0; f < e.term.powers.size(); ++f) {
      for (int k = 0; k < e.term.powers[f]; ++k) names.push_back(factors[f].name);
    }
    j.BeginObject().Key("factors").Strings(names).Key("coefficient").Number(e.coefficient);
    j.EndObject();
  }
  j.EndArray();
}

void PrintFitSummary(std::ostream& out, const std::string& response, const FitSummary& s,
                     const FitSummaryOptions& options, int digits) {
  out << "Fit summary of " << response << ": full polynomial models in coded units, " << s.num_runs
      << " runs\n\nSequential model sums of squares (Type I; F against the "
         "residual of the larger model)\n";
  TextTable seq({"source", "SS", "df", "MS", "F", "p", ""});
  seq.Add({"Mean vs Total", Fixed(s.mean_vs_total_ss, digits), "1",
           Fixed(s.mean_vs_total_ss, digits), "", "", ""});
  for (size_t m = 0; m < s.orders.size(); ++m) {
    const OrderSummary& o = s.orders[m];
    const std::string previous = m == 0 ? "Mean" : s.orders[m - 1].name;
    const double ms = o.sequential_df > 0 ? o.sequential_ss / o.sequential_df : std::nan("");
    seq.Add({o.name + " vs " + previous, Fixed(o.sequential_ss, digits),
             absl::StrCat(o.sequential_df), Fixed(ms, digits), Fixed(o.sequential_f, 2),
             PValue(o.sequential_p),
             o.aliased                            ? "aliased"
             : static_cast<int>(m) == s.suggested ? "suggested"
                                                  : ""});
  }
  const OrderSummary& last = s.orders.back();
  seq.Add({"Residual", Fixed(last.residual_ss, digits), absl::StrCat(last.residual_df),
           Fixed(last.residual_df > 0 ? last.residual_ss / last.residual_df : std::nan(""), digits),
           "", "", ""});
  seq.Add({"Total", Fixed(s.total_ss, digits), absl::StrCat(s.num_runs), "", "", "", ""});
  seq.LeftAlignLast();
  seq.Print(out);

  out << "\nLack of fit (against pure error of the replicated runs)\n";
  TextTable lof({"source", "SS", "df", "MS", "F", "p", ""});
  for (size_t m = 0; m < s.orders.size(); ++m) {
    const OrderSummary& o = s.orders[m];
    const double ms = o.lack_of_fit_df > 0 ? o.lack_of_fit_ss / o.lack_of_fit_df : std::nan("");
    lof.Add({o.name, Fixed(o.lack_of_fit_ss, digits), absl::StrCat(o.lack_of_fit_df),
             Fixed(ms, digits), Fixed(o.lack_of_fit_f, 2), PValue(o.lack_of_fit_p),
             o.aliased                            ? "aliased"
             : static_cast<int>(m) == s.suggested ? "suggested"
                                                  : ""});
  }
  lof.Add({"Pure Error", Fixed(s.pure_error_ss, digits), absl::StrCat(s.pure_error_df),
           Fixed(s.pure_error_df > 0 ? s.pure_error_ss / s.pure_error_df : std::nan(""), digits),
           "", "", ""});
  lof.LeftAlignLast();
  lof.Print(out);

  out << "\nModel summary statistics\n";
  TextTable stats(
      {"source", "Std. dev.", "R-squared", "Adj R-squared", "Pred R-squared", "PRESS", ""});
  for (size_t m = 0; m < s.orders.size(); ++m) {
    const OrderSummary& o = s.orders[m];
    stats.Add({o.name, Fixed(o.std_dev, 4), Fixed(o.r_squared, 4), Fixed(o.adj_r_squared, 4),
               Fixed(o.pred_r_squared, 4), Fixed(o.press, digits),
               o.aliased                            ? "aliased"
               : static_cast<int>(m) == s.suggested ? "suggested"
                                                    : ""});
  }
  stats.LeftAlignLast();
  stats.Print(out);
  out << absl::StrFormat(
      "\nsuggested model: %s (rule: the highest order that is not aliased, with sequential p < "
      "%g and lack-of-fit p >= %g)\n",
      s.suggested >= 0 ? s.orders[s.suggested].name : std::string("none (no order qualifies)"),
      options.alpha, options.lack_of_fit_alpha);
}

void JsonFitSummary(Json& j, const FitSummary& s, const FitSummaryOptions& options) {
  j.Key("fit_summary").BeginObject();
  j.Key("mean_vs_total_ss").Number(s.mean_vs_total_ss).Key("total_ss").Number(s.total_ss);
  j.Key("pure_error_ss").Number(s.pure_error_ss).Key("pure_error_df").Int(s.pure_error_df);
  j.Key("alpha").Number(options.alpha).Key("lack_of_fit_alpha").Number(options.lack_of_fit_alpha);
  j.Key("orders").BeginArray();
  for (const OrderSummary& o : s.orders) {
    j.BeginObject().Key("order").String(o.name).Key("aliased").Bool(o.aliased);
    j.Key("rank").Int(o.rank).Key("sequential_ss").Number(o.sequential_ss);
    j.Key("sequential_df").Int(o.sequential_df).Key("sequential_f").Number(o.sequential_f);
    j.Key("sequential_p").Number(o.sequential_p).Key("residual_ss").Number(o.residual_ss);
    j.Key("residual_df").Int(o.residual_df).Key("lack_of_fit_ss").Number(o.lack_of_fit_ss);
    j.Key("lack_of_fit_df").Int(o.lack_of_fit_df).Key("lack_of_fit_f").Number(o.lack_of_fit_f);
    j.Key("lack_of_fit_p").Number(o.lack_of_fit_p).Key("std_dev").Number(o.std_dev);
    j.Key("r_squared").Number(o.r_squared).Key("adj_r_squared").Number(o.adj_r_squared);
    j.Key("press").Number(o.press).Key("pred_r_squared").Number(o.pred_r_squared).EndObject();
  }
  j.EndArray().Key("suggested");
  if (s.suggested >= 0) {
    j.String(s.orders[s.suggested].name);
  } else {
    j.Null();
  }
  j.EndObject();
}

absl::StatusOr<RangeChoice> ResolvePhysicalRange(const std::vector<std::string>& flags,
                                                 const std::string& column,
                                                 const Eigen::VectorXd& y) {
  RangeChoice choice;
  for (const std::string& flag : flags) {
    const std::vector<std::string> p = absl::StrSplit(flag, ':');
    if (p.size() != 3 || p[0].empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--physical '", flag,
                       "': expected COLUMN:LOW:HIGH (a side may be empty), e.g. cu_pct:0:"));
    }
    if (p[0] != column) continue;
    const std::string what = "--physical " + column;
    if (!p[1].empty()) {
      auto v = ParseNumber(p[1], what + " low");
      if (!v.ok()) return v.status();
      choice.range.lower = *v;
    }
    if (!p[2].empty()) {
      auto v = ParseNumber(p[2], what + " high");
      if (!v.ok()) return v.status();
      choice.range.upper = *v;
    }
    if (!(choice.range.lower < choice.range.upper)) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": low must be < high"));
    }
    return choice;
  }
  if (y.size() > 0 && y.minCoeff() >= 0) {
    choice.range.lower = 0;
    choice.assumed = true;
  }
  return choice;
}

std::string RangeViolation(const std::string& response, double value, const RangeChoice& range,
                           const std::string& where) {
  const bool below = value < range.range.lower;
  if (!below && !(value > range.range.upper)) return "";
  return absl::StrFormat(
      "%s predicted %.4g %s, %s its physical %s limit %g%s", response, value, where,
      below ? "below" : "above", below ? "lower" : "upper",
      below ? range.range.lower : range.range.upper,
      range.assumed ? " (assumed: every observation is >= 0; --physical COLUMN:LOW:HIGH sets it)"
                    : "");
}

std::vector<std::string> CollectFitWarnings(const std::string& response,
                                            const ResponseSurfaceFit& fit,
                                            const std::vector<Factor>& factors,
                                            const RangeChoice& range,
                                            const ResponseTransform& transform) {
  return CollectFitWarnings(
      response, StatisticsOf(fit), [&fit](const Eigen::VectorXd& x) { return PredictMean(fit, x); },
      factors, range, transform);
}

namespace {

// The mean prediction's extremes over the factor box outside the physical range (or where no
// response maps to them), located in actual units followed by `where`.
void RangeWarnings(const std::string& response,
                   const std::function<double(const Eigen::VectorXd&)>& predict,
                   const std::vector<Factor>& factors, const RangeChoice& range,
                   const ResponseTransform& transform, const std::string& where,
                   std::vector<std::string>* w) {
  const PredictionExtremes e = PredictionExtremesInBox(predict, static_cast<int>(factors.size()));
  auto at = [&](const Eigen::VectorXd& coded) {
    std::vector<std::string> v;
    const Eigen::MatrixXd actual = CodedToActual(coded.transpose(), factors);
    for (Eigen::Index j = 0; j < actual.cols(); ++j)
      v.push_back(absl::StrFormat("%g", actual(0, j)));
    return absl::StrCat("at ", absl::StrJoin(v, ","), where, " inside the factor box");
  };
  for (const auto& [value, coded] : {std::pair{e.min, e.coded_min}, {e.max, e.coded_max}}) {
    const double y = transform.Inverse(value);
    if (std::isnan(y)) {
      w->push_back(absl::StrFormat("transformed %s predicted %.4g %s, which no %s maps to",
                                   response, value, at(coded), response));
      continue;
    }
    const std::string v = RangeViolation(response, y, range, at(coded));
    if (!v.empty()) w->push_back(v);
  }
}

void FactorIsResponse(const std::string& response, const std::vector<Factor>& factors,
                      std::vector<std::string>* w) {
  for (size_t j = 0; j < factors.size(); ++j) {
    if (factors[j].name == response) {
      w->push_back(absl::StrCat("the response ", response, " is also factor x", j + 1));
    }
  }
}

}  // namespace

std::vector<std::string> CollectFitWarnings(
    const std::string& response, const FitStatistics& statistics,
    const std::function<double(const Eigen::VectorXd&)>& predict,
    const std::vector<Factor>& factors, const RangeChoice& range,
    const ResponseTransform& transform) {
  std::vector<std::string> w = FitWarnings(statistics);
  FactorIsResponse(response, factors, &w);
  RangeWarnings(response, predict, factors, range, transform, "", &w);
  return w;
}

std::vector<std::string> CollectCategoricalFitWarnings(
    const std::string& response, const ResponseSurfaceFit& fit, const std::vector<Factor>& factors,
    const std::vector<LevelEquation>& levels, const std::vector<Factor>& numeric_factors,
    const RangeChoice& range, const ResponseTransform& transform) {
  std::vector<std::string> w = FitWarnings(StatisticsOf(fit));
  FactorIsResponse(response, factors, &w);
  for (const LevelEquation& l : levels) {
    const ResponseSurfaceFit* level = l.fit;
    if (numeric_factors.empty()) {  // a constant per level
      const double y = transform.Inverse(level->ols.coefficients(0));
      const std::string v = RangeViolation(response, y, range, "at " + l.levels);
      if (!v.empty()) w.push_back(v);
      continue;
    }
    RangeWarnings(
        response, [level](const Eigen::VectorXd& x) { return PredictMean(*level, x); },
        numeric_factors, range, transform, absl::StrCat(" (", l.levels, ")"), &w);
  }
  return w;
}

void PrintLevelEquations(std::ostream& out, const std::string& response,
                         const std::vector<LevelEquation>& levels,
                         const std::vector<Factor>& numeric_factors, int digits) {
  out << "\nEquations per level (effect coding: a categorical factor's coefficients are its "
         "levels' deviations from their mean)\n";
  for (const LevelEquation& l : levels) {
    out << "at " << l.levels << ":\n  coded:  " << response << " = "
        << EquationText(l.fit->coefficients, digits) << "\n  actual: " << response << " = "
        << ActualEquationText(ActualUnitsEquation(*l.fit, numeric_factors), numeric_factors, 6)
        << "\n";
  }
}

void JsonLevelEquations(Json& j, const std::vector<LevelEquation>& levels,
                        const std::vector<Factor>& numeric_factors) {
  j.Key("level_equations").BeginArray();
  for (const LevelEquation& l : levels) {
    j.BeginObject().Key("levels").String(l.levels).Key("coded").BeginArray();
    for (const CoefficientRow& c : l.fit->coefficients) {
      j.BeginObject().Key("term").String(c.term).Key("coefficient").Number(c.estimate).EndObject();
    }
    j.EndArray();
    JsonEquations(j, *l.fit, numeric_factors);
    j.EndObject();
  }
  j.EndArray();
}

void PrintBoxCox(std::ostream& out, const std::string& response, const BoxCoxResult& r) {
  out << absl::StrFormat(
      "\nBox-Cox of %s (log-likelihood over lambda, this model)\n  best lambda %.4f, "
      "log-likelihood %.4f; %s%% interval [%s%.4f, %.4f%s] (L >= %.4f, chi-square 1 df)\n"
      "  suggested transform: %s (lambda %g); max/min of the response %.3f%s\n",
      response, r.best_lambda, r.max_log_likelihood, "95", r.ci_low_open ? "<=" : "", r.ci_low,
      r.ci_high, r.ci_high_open ? " or above" : "", r.threshold,
      TransformName({r.suggested_lambda}), r.suggested_lambda, r.max_over_min,
      r.max_over_min < 3 ? " (below 3: a power transform changes little)" : "");
}

void JsonBoxCox(Json& j, const BoxCoxResult& r) {
  j.Key("box_cox").BeginObject().Key("best_lambda").Number(r.best_lambda);
  j.Key("max_log_likelihood").Number(r.max_log_likelihood).Key("threshold").Number(r.threshold);
  j.Key("ci_low").Number(r.ci_low).Key("ci_high").Number(r.ci_high);
  j.Key("ci_low_open").Bool(r.ci_low_open).Key("ci_high_open").Bool(r.ci_high_open);
  j.Key("suggested_lambda").Number(r.suggested_lambda);
  j.Key("suggested_transform").String(TransformName({r.suggested_lambda}));
  j.Key("max_over_min").Number(r.max_over_min);
  j.Key("lambda").Numbers(Eigen::Map<const Eigen::VectorXd>(r.lambda.data(), r.lambda.size()));
  j.Key("log_likelihood")
      .Numbers(Eigen::Map<const Eigen::VectorXd>(r.log_likelihood.data(), r.log_likelihood.size()));
  j.EndObject();
}

BackTransformed BackTransform(const Prediction& p, const ResponseTransform& t) {
  BackTransformed b{t.Inverse(p.mean), t.Inverse(p.ci_low), t.Inverse(p.ci_high),
                    t.Inverse(p.pi_low), t.Inverse(p.pi_high)};
  if (t.lambda < 0) {
    std::swap(b.ci_low, b.ci_high);
    std::swap(b.pi_low, b.pi_high);
  }
  return b;
}

void PrintWarnings(std::ostream& out, const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) out << "WARNING: " << w << "\n";
}

absl::Status WriteDiagnosticPlots(const std::string& prefix, const std::string& response,
                                  bool name_response, const FitDiagnostics& d,
                                  const BoxCoxResult* box_cox, bool quiet) {
  const std::string base = name_response ? absl::StrCat(prefix, "-", response) : prefix;
  using Render = absl::StatusOr<plot::PlotReport> (*)(const FitDiagnostics&, const std::string&,
                                                      const std::string&);
  const std::pair<const char*, Render> plots[] = {
      {"normal", &plot::NormalProbabilityPng},
      {"residuals-predicted", &plot::ResidualsVsPredictedPng},
      {"residuals-run", &plot::ResidualsVsRunPng},
      {"predicted-actual", &plot::PredictedVsActualPng}};
  std::vector<std::string> written;
  for (const auto& [name, render] : plots) {
    const std::string path = absl::StrCat(base, "-", name, ".png");
    auto report = render(d, response, path);
    if (!report.ok()) return report.status();
    written.push_back(path);
  }
  if (box_cox != nullptr) {
    const std::string path = absl::StrCat(base, "-boxcox.png");
    auto report = plot::BoxCoxPng(*box_cox, "Box-Cox of " + response, path);
    if (!report.ok()) return report.status();
    written.push_back(path);
  }
  if (!quiet) std::cout << "\ndiagnostic plots: " << absl::StrJoin(written, ", ") << "\n";
  return absl::OkStatus();
}

}  // namespace blendsim::qbd::cli
