#include "blendsim/qbd/response_surface.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "blendsim/common/status_macros.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Term Linear(int num_factors, int j) {
  Term t{std::vector<int>(num_factors, 0)};
  t.powers[j] = 1;
  return t;
}

absl::StatusOr<Term> ParseTerm(absl::string_view token, int num_factors) {
  Term term{std::vector<int>(num_factors, 0)};
  size_t i = 0;
  auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat("model term '", token, "': ", why,
                                                   " (expected e.g. x1, x1x2, x1^2 with factors "
                                                   "x1..x",
                                                   num_factors, ")"));
  };
  if (token.empty()) return bad("empty term");
  while (i < token.size()) {
    if (token[i] == '*') {
      ++i;
      continue;
    }
    if (token[i] != 'x') return bad(absl::StrCat("unexpected '", token.substr(i, 1), "'"));
    ++i;
    size_t start = i;
    while (i < token.size() && std::isdigit(static_cast<unsigned char>(token[i]))) ++i;
    if (i == start) return bad("missing factor number after 'x'");
    const int factor = std::stoi(std::string(token.substr(start, i - start)));
    if (factor < 1 || factor > num_factors) return bad("factor number out of range");
    int power = 1;
    if (i < token.size() && token[i] == '^') {
      ++i;
      start = i;
      while (i < token.size() && std::isdigit(static_cast<unsigned char>(token[i]))) ++i;
      if (i == start) return bad("missing exponent after '^'");
      power = std::stoi(std::string(token.substr(start, i - start)));
      if (power < 1 || power > 9) return bad("exponent must be in [1, 9]");
    }
    term.powers[factor - 1] += power;
  }
  return term;
}

// Groups identical design points; returns the group id of every row and the group count.
std::pair<std::vector<int>, int> GroupReplicates(const Eigen::MatrixXd& coded) {
  std::vector<int> group(coded.rows(), -1);
  int groups = 0;
  for (Eigen::Index i = 0; i < coded.rows(); ++i) {
    if (group[i] >= 0) continue;
    group[i] = groups;
    for (Eigen::Index k = i + 1; k < coded.rows(); ++k) {
      if (group[k] < 0 && (coded.row(i) - coded.row(k)).cwiseAbs().maxCoeff() < 1e-9) {
        group[k] = groups;
      }
    }
    ++groups;
  }
  return {group, groups};
}

bool Contains(const Term& higher, const Term& lower) {
  if (higher == lower) return false;
  for (size_t j = 0; j < lower.powers.size(); ++j) {
    if (lower.powers[j] > higher.powers[j]) return false;
  }
  return true;
}

AnovaRow TestRow(std::string source, double ss, int df, double error_ms, int error_df) {
  AnovaRow row{std::move(source), ss, df, df > 0 ? ss / df : kNaN, kNaN, kNaN};
  if (df > 0 && error_df > 0 && error_ms > 0) {
    row.f_value = row.mean_square / error_ms;
    row.p_value = FisherFUpperP(row.f_value, df, error_df);
  }
  return row;
}

}  // namespace

int Term::Order() const { return std::accumulate(powers.begin(), powers.end(), 0); }

std::string TermName(const Term& term) {
  std::string name;
  for (size_t j = 0; j < term.powers.size(); ++j) {
    if (term.powers[j] == 0) continue;
    absl::StrAppend(&name, "x", j + 1);
    if (term.powers[j] > 1) absl::StrAppend(&name, "^", term.powers[j]);
  }
  return name.empty() ? "1" : name;
}

absl::StatusOr<std::vector<Term>> ParseModel(absl::string_view spec, int num_factors) {
  if (num_factors < 1) return absl::InvalidArgumentError("model: need at least one factor");
  std::vector<Term> terms{Term{std::vector<int>(num_factors, 0)}};
  const std::string lower = absl::AsciiStrToLower(absl::StripAsciiWhitespace(spec));
  const bool linear = lower == "linear";
  const bool two_fi = lower == "2fi" || lower == "interaction";
  const bool quadratic = lower == "quadratic";
  if (linear || two_fi || quadratic) {
    for (int j = 0; j < num_factors; ++j) terms.push_back(Linear(num_factors, j));
    if (two_fi || quadratic) {
      for (int a = 0; a < num_factors; ++a) {
        for (int b = a + 1; b < num_factors; ++b) {
          Term t{std::vector<int>(num_factors, 0)};
          t.powers[a] = t.powers[b] = 1;
          terms.push_back(t);
        }
      }
    }
    if (quadratic) {
      for (int j = 0; j < num_factors; ++j) {
        Term t{std::vector<int>(num_factors, 0)};
        t.powers[j] = 2;
        terms.push_back(t);
      }
    }
    return terms;
  }
  if (lower.empty()) {
    return absl::InvalidArgumentError(
        "model: empty; use linear, 2fi, quadratic or a term list such as x1,x2,x1x2");
  }
  for (absl::string_view raw : absl::StrSplit(lower, ',')) {
    std::string token;
    for (char c : raw) {
      if (!std::isspace(static_cast<unsigned char>(c))) token.push_back(c);
    }
    if (token == "1" || token == "intercept") continue;
    BLENDSIM_ASSIGN_OR_RETURN(Term term, ParseTerm(token, num_factors));
    if (std::find(terms.begin(), terms.end(), term) != terms.end()) {
      return absl::InvalidArgumentError(absl::StrCat("model term '", token, "' listed twice"));
    }
    terms.push_back(std::move(term));
  }
  return terms;
}

Eigen::VectorXd ModelRow(const std::vector<Term>& terms, const Eigen::VectorXd& coded_point) {
  Eigen::VectorXd row(terms.size());
  for (size_t t = 0; t < terms.size(); ++t) {
    double v = 1.0;
    for (size_t j = 0; j < terms[t].powers.size(); ++j) {
      for (int e = 0; e < terms[t].powers[j]; ++e) v *= coded_point(j);
    }
    row(t) = v;
  }
  return row;
}

Eigen::MatrixXd ModelMatrix(const std::vector<Term>& terms, const Eigen::MatrixXd& coded) {
  Eigen::MatrixXd m(coded.rows(), terms.size());
  for (Eigen::Index i = 0; i < coded.rows(); ++i) {
    m.row(i) = ModelRow(terms, coded.row(i).transpose()).transpose();
  }
  return m;
}

const AnovaRow* ResponseSurfaceFit::FindAnova(absl::string_view source) const {
  for (const AnovaRow& row : anova) {
    if (row.source == source) return &row;
  }
  return nullptr;
}

const CoefficientRow* ResponseSurfaceFit::FindCoefficient(absl::string_view term) const {
  for (const CoefficientRow& row : coefficients) {
    if (row.term == term) return &row;
  }
  return nullptr;
}

absl::StatusOr<ResponseSurfaceFit> FitResponseSurface(const Eigen::MatrixXd& coded,
                                                      const Eigen::VectorXd& y,
                                                      std::vector<Term> terms,
                                                      const FitOptions& options) {
  if (!(options.confidence > 0 && options.confidence < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("confidence must be in (0, 1), got ", options.confidence));
  }
  const int k = static_cast<int>(coded.cols());
  if (terms.empty() || terms[0].Order() != 0) {
    return absl::InvalidArgumentError("model: terms[0] must be the intercept");
  }
  for (const Term& t : terms) {
    if (static_cast<int>(t.powers.size()) != k) {
      return absl::InvalidArgumentError(absl::StrCat("model term ", TermName(t), " is for ",
                                                     t.powers.size(), " factors, data have ", k));
    }
  }
  const Eigen::MatrixXd x = ModelMatrix(terms, coded);
  BLENDSIM_ASSIGN_OR_RETURN(OlsFit ols, FitOls(x, y, /*has_intercept=*/true));
  if (ols.residual_df < 1) {
    return absl::InvalidArgumentError(absl::StrCat("model has ", ols.num_parameters, " terms for ",
                                                   ols.num_observations,
                                                   " runs: no residual degrees of freedom left"));
  }

  ResponseSurfaceFit fit;
  fit.num_factors = k;
  fit.terms = std::move(terms);
  fit.confidence = options.confidence;
  const double s2 = ols.residual_ms;
  const int df_e = ols.residual_df;
  const double t_crit = StudentTQuantile(0.5 + options.confidence / 2, df_e);

  fit.anova.push_back(TestRow("Model", ols.regression_ss, ols.regression_df, s2, df_e));
  const Eigen::VectorXd vif = VarianceInflation(x, ols);
  for (size_t j = 0; j < fit.terms.size(); ++j) {
    const double b = ols.coefficients(j);
    const double se = ols.standard_errors(j);
    const double t = b / se;
    fit.coefficients.push_back({TermName(fit.terms[j]), b, se, t, StudentTTwoSidedP(t, df_e),
                                b - t_crit * se, b + t_crit * se, vif(j)});
    if (j == 0) continue;
    // Type III: the SS lost when this one column is dropped from the full model.
    const double ss = b * b / ols.unscaled_covariance(j, j);
    fit.anova.push_back(TestRow(TermName(fit.terms[j]), ss, 1, s2, df_e));
  }
  fit.anova.push_back(AnovaRow{"Residual", ols.residual_ss, df_e, s2, kNaN, kNaN});

  const auto [group, num_groups] = GroupReplicates(coded);
  const int n = ols.num_observations;
  const int pe_df = n - num_groups;
  const int lof_df = df_e - pe_df;
  if (pe_df > 0 && lof_df > 0) {
    std::vector<double> sum(num_groups, 0.0);
    std::vector<int> count(num_groups, 0);
    for (int i = 0; i < n; ++i) {
      sum[group[i]] += y(i);
      ++count[group[i]];
    }
    double pe_ss = 0;
    for (int i = 0; i < n; ++i) {
      const double d = y(i) - sum[group[i]] / count[group[i]];
      pe_ss += d * d;
    }
    const double pe_ms = pe_ss / pe_df;
    fit.lack_of_fit = TestRow("Lack of Fit", ols.residual_ss - pe_ss, lof_df, pe_ms, pe_df);
    fit.pure_error = AnovaRow{"Pure Error", pe_ss, pe_df, pe_ms, kNaN, kNaN};
    fit.anova.push_back(*fit.lack_of_fit);
    fit.anova.push_back(*fit.pure_error);
  }
  fit.anova.push_back(AnovaRow{"Cor Total", ols.total_ss, n - 1, kNaN, kNaN, kNaN});

  fit.mean = y.mean();
  fit.std_dev = ols.residual_sd;
  fit.cv_percent = 100.0 * fit.std_dev / fit.mean;
  fit.r_squared = ols.r_squared;
  fit.adj_r_squared = ols.adj_r_squared;
  fit.press = PredictedResidualSs(ols);
  fit.pred_r_squared = 1.0 - fit.press / ols.total_ss;
  const double mean_prediction_variance = ols.num_parameters * s2 / n;
  fit.adequate_precision =
      (ols.fitted.maxCoeff() - ols.fitted.minCoeff()) / std::sqrt(mean_prediction_variance);
  fit.ols = std::move(ols);
  return fit;
}

absl::StatusOr<ResponseSurfaceFit> BackwardEliminate(const Eigen::MatrixXd& coded,
                                                     const Eigen::VectorXd& y,
                                                     std::vector<Term> terms,
                                                     const EliminationOptions& options) {
  if (!(options.alpha_out > 0 && options.alpha_out < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("alpha_out must be in (0, 1), got ", options.alpha_out));
  }
  while (true) {
    BLENDSIM_ASSIGN_OR_RETURN(ResponseSurfaceFit fit,
                              FitResponseSurface(coded, y, terms, options.fit));
    int worst = -1;
    double worst_p = options.alpha_out;
    for (size_t j = 1; j < terms.size(); ++j) {
      if (options.hierarchical) {
        const bool needed = std::any_of(terms.begin(), terms.end(),
                                        [&](const Term& u) { return Contains(u, terms[j]); });
        if (needed) continue;
      }
      const double p = fit.coefficients[j].p_value;
      if (p > worst_p) {
        worst_p = p;
        worst = static_cast<int>(j);
      }
    }
    if (worst < 0 || terms.size() <= 1) return fit;
    terms.erase(terms.begin() + worst);
  }
}

double PredictMean(const ResponseSurfaceFit& fit, const Eigen::VectorXd& coded_point) {
  return ModelRow(fit.terms, coded_point).dot(fit.ols.coefficients);
}

Prediction Predict(const ResponseSurfaceFit& fit, const Eigen::VectorXd& coded_point,
                   double confidence) {
  const Eigen::VectorXd f = ModelRow(fit.terms, coded_point);
  Prediction p;
  p.mean = f.dot(fit.ols.coefficients);
  const double quad = f.dot(fit.ols.unscaled_covariance * f);
  const double s2 = fit.ols.residual_ms;
  p.se_mean = std::sqrt(s2 * quad);
  const double t = StudentTQuantile(0.5 + confidence / 2, fit.ols.residual_df);
  const double se_new = std::sqrt(s2 * (1.0 + quad));
  p.ci_low = p.mean - t * p.se_mean;
  p.ci_high = p.mean + t * p.se_mean;
  p.pi_low = p.mean - t * se_new;
  p.pi_high = p.mean + t * se_new;
  return p;
}

}  // namespace blendsim::qbd
