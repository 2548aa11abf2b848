#include "blendsim/qbd/categorical.h"

#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string FactorText(const FactorCoding& coding, size_t j) {
  return absl::StrCat("x", j + 1, " (", coding.factors[j].name, ")");
}

// The categorical factors' indices, in factor order.
std::vector<int> CategoricalFactors(const FactorCoding& coding) {
  std::vector<int> c;
  for (size_t j = 0; j < coding.factors.size(); ++j) {
    if (coding.factors[j].IsCategorical()) c.push_back(static_cast<int>(j));
  }
  return c;
}

}  // namespace

absl::StatusOr<FactorCoding> MakeFactorCoding(std::vector<ModelFactor> factors) {
  FactorCoding coding;
  for (size_t j = 0; j < factors.size(); ++j) {
    const ModelFactor& f = factors[j];
    coding.offset.push_back(coding.num_coordinates);
    if (!f.IsCategorical()) {
      coding.numeric_index.push_back(coding.num_numeric++);
      ++coding.num_coordinates;
      continue;
    }
    const std::string path = absl::StrCat("factors[", j, "] (", f.name, ").levels");
    const int l = static_cast<int>(f.levels.size());
    if (l < kMinCategoricalLevels || l > kMaxCategoricalLevels) {
      return absl::InvalidArgumentError(absl::StrCat(path, " must list ", kMinCategoricalLevels,
                                                     " to ", kMaxCategoricalLevels, " levels, got ",
                                                     l));
    }
    std::set<std::string> seen;
    for (const std::string& level : f.levels) {
      if (level.empty()) return absl::InvalidArgumentError(path + " has an empty level name");
      if (!seen.insert(level).second) {
        return absl::InvalidArgumentError(
            absl::StrCat(path, " must be unique: '", level, "' is listed twice"));
      }
    }
    coding.numeric_index.push_back(-1);
    coding.num_coordinates += l - 1;
  }
  coding.factors = std::move(factors);
  return coding;
}

Eigen::VectorXd EffectCode(int num_levels, int level) {
  if (level == num_levels - 1) return Eigen::VectorXd::Constant(num_levels - 1, -1.0);
  Eigen::VectorXd code = Eigen::VectorXd::Zero(num_levels - 1);
  code(level) = 1.0;
  return code;
}

absl::StatusOr<int> LevelIndex(const ModelFactor& factor, absl::string_view level,
                               absl::string_view what) {
  for (size_t i = 0; i < factor.levels.size(); ++i) {
    if (factor.levels[i] == level) return static_cast<int>(i);
  }
  return absl::InvalidArgumentError(absl::StrCat(what, ": level '", level, "' of ", factor.name,
                                                 " is not one of ",
                                                 absl::StrJoin(factor.levels, ", ")));
}

Eigen::VectorXd ToCoordinates(const FactorCoding& coding, const Eigen::VectorXd& point) {
  Eigen::VectorXd c(coding.num_coordinates);
  for (size_t j = 0; j < coding.factors.size(); ++j) {
    const ModelFactor& f = coding.factors[j];
    if (!f.IsCategorical()) {
      c(coding.offset[j]) = point(j);
      continue;
    }
    const int l = static_cast<int>(f.levels.size());
    c.segment(coding.offset[j], l - 1) = EffectCode(l, static_cast<int>(std::lround(point(j))));
  }
  return c;
}

Eigen::MatrixXd DesignCoordinates(const FactorCoding& coding, const Eigen::MatrixXd& points) {
  Eigen::MatrixXd c(points.rows(), coding.num_coordinates);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    c.row(i) = ToCoordinates(coding, Eigen::VectorXd(points.row(i).transpose())).transpose();
  }
  return c;
}

absl::StatusOr<std::vector<std::vector<int>>> LevelCombinations(const FactorCoding& coding) {
  const std::vector<int> cat = CategoricalFactors(coding);
  long count = 1;
  for (int j : cat) count *= static_cast<long>(coding.factors[j].levels.size());
  if (count > kMaxLevelCombinations) {
    return absl::InvalidArgumentError(
        absl::StrCat("the categorical factors have ", count, " level combinations; at most ",
                     kMaxLevelCombinations, " are enumerated (fix some with --fix)"));
  }
  std::vector<std::vector<int>> all;
  std::vector<int> levels(cat.size(), 0);
  for (long n = 0; n < count; ++n) {
    all.push_back(levels);
    for (size_t c = 0; c < cat.size(); ++c) {
      if (++levels[c] < static_cast<int>(coding.factors[cat[c]].levels.size())) break;
      levels[c] = 0;
    }
  }
  return all;
}

std::string LevelCombinationText(const FactorCoding& coding, const std::vector<int>& levels) {
  std::vector<std::string> parts;
  const std::vector<int> cat = CategoricalFactors(coding);
  for (size_t c = 0; c < cat.size() && c < levels.size(); ++c) {
    const ModelFactor& f = coding.factors[cat[c]];
    parts.push_back(absl::StrCat(f.name, " = ", f.levels[levels[c]]));
  }
  return absl::StrJoin(parts, ", ");
}

absl::StatusOr<CategoricalModel> ExpandModel(const FactorCoding& coding, std::vector<Term> terms) {
  const size_t k = coding.factors.size();
  if (terms.empty() || terms[0].Order() != 0) {
    return absl::InvalidArgumentError("model: terms[0] must be the intercept");
  }
  CategoricalModel model{.coding = coding, .terms = std::move(terms)};
  for (size_t t = 0; t < model.terms.size(); ++t) {
    const Term& term = model.terms[t];
    if (term.powers.size() != k) {
      return absl::InvalidArgumentError(absl::StrCat("model term ", TermName(term), " is for ",
                                                     term.powers.size(), " factors, the study has ",
                                                     k));
    }
    // The term's numeric part, and one choice of coordinate per categorical factor in it.
    Term numeric{std::vector<int>(coding.num_coordinates, 0)};
    std::vector<int> cat;
    for (size_t j = 0; j < k; ++j) {
      if (term.powers[j] == 0) continue;
      const ModelFactor& f = coding.factors[j];
      if (!f.IsCategorical()) {
        numeric.powers[coding.offset[j]] = term.powers[j];
        continue;
      }
      if (term.powers[j] > 1) {
        return absl::InvalidArgumentError(
            absl::StrCat("model term '", TermName(term), "': ", FactorText(coding, j),
                         " is categorical (levels ", absl::StrJoin(f.levels, ", "),
                         "); a categorical factor has no square or higher power, only x", j + 1,
                         " and its products with other factors"));
      }
      cat.push_back(static_cast<int>(j));
    }
    std::vector<int> choice(cat.size(), 0);
    while (true) {
      Term column = numeric;
      std::string suffix;
      for (size_t c = 0; c < cat.size(); ++c) {
        column.powers[coding.offset[cat[c]] + choice[c]] = 1;
        absl::StrAppend(&suffix, "[", coding.factors[cat[c]].levels[choice[c]], "]");
      }
      model.columns.push_back(std::move(column));
      model.term_of_column.push_back(static_cast<int>(t));
      model.column_names.push_back(absl::StrCat(TermName(term), suffix));
      size_t c = 0;
      for (; c < cat.size(); ++c) {
        if (++choice[c] < static_cast<int>(coding.factors[cat[c]].levels.size()) - 1) break;
        choice[c] = 0;
      }
      if (c == cat.size()) break;
    }
  }
  return model;
}

absl::StatusOr<Eigen::MatrixXd> CrossWithLevels(const FactorCoding& coding,
                                                const Eigen::MatrixXd& numeric) {
  if (numeric.cols() != coding.num_numeric) {
    return absl::InvalidArgumentError(absl::StrCat("crossed design: ", numeric.cols(),
                                                   " numeric columns for ", coding.num_numeric,
                                                   " numeric factors"));
  }
  BLENDSIM_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> combinations,
                            LevelCombinations(coding));
  const std::vector<int> cat = CategoricalFactors(coding);
  const Eigen::Index runs = numeric.rows();
  Eigen::MatrixXd points(runs * static_cast<Eigen::Index>(combinations.size()),
                         static_cast<Eigen::Index>(coding.factors.size()));
  Eigen::Index row = 0;
  for (const std::vector<int>& levels : combinations) {
    for (Eigen::Index i = 0; i < runs; ++i, ++row) {
      for (size_t j = 0; j < coding.factors.size(); ++j) {
        if (coding.numeric_index[j] >= 0) points(row, j) = numeric(i, coding.numeric_index[j]);
      }
      for (size_t c = 0; c < cat.size(); ++c) points(row, cat[c]) = levels[c];
    }
  }
  return points;
}

Eigen::MatrixXd CategoricalModelMatrix(const CategoricalModel& model,
                                       const Eigen::MatrixXd& points) {
  return ModelMatrix(model.columns, DesignCoordinates(model.coding, points));
}

Term NumericPart(const CategoricalModel& model, int column) {
  const FactorCoding& coding = model.coding;
  Term g{std::vector<int>(coding.num_numeric, 0)};
  for (size_t j = 0; j < coding.factors.size(); ++j) {
    if (coding.numeric_index[j] >= 0) {
      g.powers[coding.numeric_index[j]] = model.columns[column].powers[coding.offset[j]];
    }
  }
  return g;
}

double CategoricalPart(const CategoricalModel& model, int column, const std::vector<int>& levels) {
  const FactorCoding& coding = model.coding;
  const std::vector<int> cat = CategoricalFactors(coding);
  double value = 1;
  for (size_t c = 0; c < cat.size(); ++c) {
    const int l = static_cast<int>(coding.factors[cat[c]].levels.size());
    const int o = coding.offset[cat[c]];
    const Eigen::VectorXd code = EffectCode(l, levels[c]);
    for (int i = 0; i < l - 1; ++i) {
      const int power = model.columns[column].powers[o + i];
      if (power > 0) value *= std::pow(code(i), power);
    }
  }
  return value;
}

absl::StatusOr<ResponseSurfaceFit> FitCategorical(const CategoricalModel& model,
                                                  const Eigen::MatrixXd& coordinates,
                                                  const Eigen::VectorXd& y,
                                                  const FitOptions& options) {
  if (coordinates.cols() != model.coding.num_coordinates) {
    return absl::InvalidArgumentError(absl::StrCat("categorical fit: ", coordinates.cols(),
                                                   " coordinates for a coding of ",
                                                   model.coding.num_coordinates));
  }
  BLENDSIM_ASSIGN_OR_RETURN(ResponseSurfaceFit fit,
                            FitResponseSurface(coordinates, y, model.columns, options));
  const size_t p = model.columns.size();
  for (size_t c = 0; c < p; ++c) fit.coefficients[c].term = model.column_names[c];
  // fit.anova is Model, one row per column 1..p-1, then Residual, [Lack of Fit, Pure Error],
  // Cor Total: replace the column rows by one row per term.
  std::vector<AnovaRow> anova = {fit.anova[0]};
  const double s2 = fit.ols.residual_ms;
  const int df_e = fit.ols.residual_df;
  for (size_t t = 1; t < model.terms.size(); ++t) {
    std::vector<int> g;
    for (size_t c = 0; c < p; ++c) {
      if (model.term_of_column[c] == static_cast<int>(t)) g.push_back(static_cast<int>(c));
    }
    const int df = static_cast<int>(g.size());
    Eigen::VectorXd b(df);
    Eigen::MatrixXd cov(df, df);
    for (int a = 0; a < df; ++a) {
      b(a) = fit.ols.coefficients(g[a]);
      for (int e = 0; e < df; ++e) cov(a, e) = fit.ols.unscaled_covariance(g[a], g[e]);
    }
    const double ss = b.dot(cov.ldlt().solve(b));
    AnovaRow row{TermName(model.terms[t]), ss, df, ss / df, kNaN, kNaN};
    if (df_e > 0 && s2 > 0) {
      row.f_value = row.mean_square / s2;
      row.p_value = FisherFUpperP(row.f_value, df, df_e);
    }
    anova.push_back(std::move(row));
  }
  for (size_t r = p; r < fit.anova.size(); ++r) anova.push_back(fit.anova[r]);
  fit.anova = std::move(anova);
  return fit;
}

ResponseSurfaceFit LevelFit(const CategoricalModel& model, const ResponseSurfaceFit& fit,
                            const std::vector<int>& levels) {
  const FactorCoding& coding = model.coding;
  std::vector<Term> monomials;
  std::vector<std::pair<int, double>> row_of_column;  // (monomial, constant factor)
  for (size_t c = 0; c < model.columns.size(); ++c) {
    const Term g = NumericPart(model, static_cast<int>(c));
    size_t m = 0;
    while (m < monomials.size() && !(monomials[m] == g)) ++m;
    if (m == monomials.size()) monomials.push_back(g);
    row_of_column.emplace_back(static_cast<int>(m),
                               CategoricalPart(model, static_cast<int>(c), levels));
  }
  const Eigen::Index p = static_cast<Eigen::Index>(model.columns.size());
  const Eigen::Index q = static_cast<Eigen::Index>(monomials.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(p, q);
  for (Eigen::Index c = 0; c < p; ++c) a(c, row_of_column[c].first) = row_of_column[c].second;

  ResponseSurfaceFit level = fit;
  level.num_factors = coding.num_numeric;
  level.terms = monomials;
  level.ols.num_parameters = static_cast<int>(q);
  level.ols.coefficients = a.transpose() * fit.ols.coefficients;
  level.ols.unscaled_covariance = a.transpose() * fit.ols.unscaled_covariance * a;
  level.ols.standard_errors =
      (level.ols.unscaled_covariance.diagonal() * fit.ols.residual_ms).cwiseSqrt();
  const int df_e = fit.ols.residual_df;
  const double t_crit = StudentTQuantile(0.5 + fit.confidence / 2, df_e);
  level.coefficients.clear();
  for (Eigen::Index j = 0; j < q; ++j) {
    const double b = level.ols.coefficients(j);
    const double se = level.ols.standard_errors(j);
    const double t = b / se;
    // Named by the factors' numbers in the whole model (x2 stays x2).
    Term named{std::vector<int>(coding.factors.size(), 0)};
    for (size_t f = 0; f < coding.factors.size(); ++f) {
      if (coding.numeric_index[f] >= 0)
        named.powers[f] = monomials[j].powers[coding.numeric_index[f]];
    }
    level.coefficients.push_back({TermName(named), b, se, t, StudentTTwoSidedP(t, df_e),
                                  b - t_crit * se, b + t_crit * se, kNaN});
  }
  return level;
}

}  // namespace blendsim::qbd
