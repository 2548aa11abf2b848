#include "blendsim/qbd/fit_summary.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <functional>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Projection {
  int rank = 0;
  double residual_ss = 0;
  Eigen::VectorXd residuals, leverage;
};

// Least squares onto the column space of x, rank-revealing (column-pivoted QR of the
// column-equilibrated matrix); all-zero columns count as not estimable.
Projection Project(const Eigen::MatrixXd& x, const Eigen::VectorXd& y) {
  Eigen::VectorXd scale = x.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < scale.size(); ++j) {
    if (scale(j) == 0) scale(j) = 1;
  }
  const Eigen::MatrixXd xs = x * scale.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(xs);
  qr.setThreshold(1e-10);
  Projection p;
  p.rank = static_cast<int>(qr.rank());
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(x.rows(), p.rank);
  p.residuals = y - q * (q.transpose() * y);
  p.residual_ss = p.residuals.squaredNorm();
  p.leverage = q.rowwise().squaredNorm();
  return p;
}

std::vector<int> Powers(int k, std::initializer_list<std::pair<int, int>> factor_power) {
  std::vector<int> p(k, 0);
  for (auto [f, e] : factor_power) p[f] += e;
  return p;
}

}  // namespace

std::vector<Term> FullPolynomial(int k, int order) {
  std::vector<Term> terms{Term{std::vector<int>(k, 0)}};
  if (order >= 1) {
    for (int a = 0; a < k; ++a) terms.push_back({Powers(k, {{a, 1}})});
  }
  if (order >= 2) {
    for (int a = 0; a < k; ++a) {
      for (int b = a + 1; b < k; ++b) terms.push_back({Powers(k, {{a, 1}, {b, 1}})});
    }
    for (int a = 0; a < k; ++a) terms.push_back({Powers(k, {{a, 2}})});
  }
  if (order >= 3) {
    for (int a = 0; a < k; ++a) {
      for (int b = a + 1; b < k; ++b) {
        for (int c = b + 1; c < k; ++c) terms.push_back({Powers(k, {{a, 1}, {b, 1}, {c, 1}})});
      }
    }
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) {
        if (a != b) terms.push_back({Powers(k, {{a, 2}, {b, 1}})});
      }
    }
    for (int a = 0; a < k; ++a) terms.push_back({Powers(k, {{a, 3}})});
  }
  return terms;
}

namespace {

// The summary over the given orders (name, terms); `columns` gives an order's model matrix
// and its column count.
absl::StatusOr<FitSummary> Summarize(
    const Eigen::MatrixXd& coded, const Eigen::VectorXd& y, int k,
    const std::vector<std::pair<const char*, std::vector<Term>>>& models,
    const std::function<absl::StatusOr<Eigen::MatrixXd>(const std::vector<Term>&)>& columns,
    const FitSummaryOptions& options) {
  const int n = static_cast<int>(coded.rows());
  if (y.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("fit summary: ", n, " design rows but ", y.size(), " responses"));
  }
  if (n < 2 || k < 1) return absl::InvalidArgumentError("fit summary: need >= 2 runs, 1 factor");
  if (!coded.allFinite() || !y.allFinite()) {
    return absl::InvalidArgumentError("fit summary: data contain NaN or infinite values");
  }
  FitSummary s;
  s.num_runs = n;
  const double mean = y.mean();
  s.mean_vs_total_ss = n * mean * mean;
  s.total_ss = y.squaredNorm();
  s.corrected_total_ss = (y.array() - mean).square().sum();

  // Pure error: replicated design points (identical coded rows).
  std::vector<bool> done(n, false);
  for (int i = 0; i < n; ++i) {
    if (done[i]) continue;
    std::vector<int> group{i};
    for (int j = i + 1; j < n; ++j) {
      if (!done[j] && (coded.row(i) - coded.row(j)).cwiseAbs().maxCoeff() < 1e-9) {
        group.push_back(j);
        done[j] = true;
      }
    }
    double group_mean = 0;
    for (int g : group) group_mean += y(g) / group.size();
    for (int g : group) s.pure_error_ss += (y(g) - group_mean) * (y(g) - group_mean);
    s.pure_error_df += static_cast<int>(group.size()) - 1;
  }

  double previous_rss = s.corrected_total_ss;
  int previous_rank = 1;
  for (const auto& [name, terms] : models) {
    OrderSummary o;
    o.name = name;
    o.terms = terms;
    BLENDSIM_ASSIGN_OR_RETURN(const Eigen::MatrixXd x, columns(o.terms));
    const Projection p = Project(x, y);
    o.rank = p.rank;
    o.aliased = p.rank < static_cast<int>(x.cols());
    o.residual_ss = p.residual_ss;
    o.residual_df = n - p.rank;
    o.sequential_ss = std::max(0.0, previous_rss - p.residual_ss);
    o.sequential_df = p.rank - previous_rank;
    const double residual_ms = o.residual_df > 0 ? o.residual_ss / o.residual_df : kNaN;
    o.sequential_f = o.sequential_p = kNaN;
    if (o.residual_df > 0 && o.sequential_df > 0 && residual_ms > 0) {
      o.sequential_f = (o.sequential_ss / o.sequential_df) / residual_ms;
      o.sequential_p = FisherFUpperP(o.sequential_f, o.sequential_df, o.residual_df);
    }
    o.lack_of_fit_df = o.residual_df - s.pure_error_df;
    o.lack_of_fit_ss = std::max(0.0, o.residual_ss - s.pure_error_ss);
    o.lack_of_fit_f = o.lack_of_fit_p = kNaN;
    if (o.lack_of_fit_df > 0 && s.pure_error_df > 0 && s.pure_error_ss > 0) {
      o.lack_of_fit_f = (o.lack_of_fit_ss / o.lack_of_fit_df) / (s.pure_error_ss / s.pure_error_df);
      o.lack_of_fit_p = FisherFUpperP(o.lack_of_fit_f, o.lack_of_fit_df, s.pure_error_df);
    }
    o.std_dev = std::sqrt(residual_ms);
    o.r_squared = 1 - o.residual_ss / s.corrected_total_ss;
    o.adj_r_squared = 1 - residual_ms / (s.corrected_total_ss / (n - 1));
    o.press = 0;
    for (int i = 0; i < n; ++i) {
      const double one_minus_h = 1 - p.leverage(i);
      if (one_minus_h < 1e-10) {
        o.press = kNaN;
        break;
      }
      o.press += std::pow(p.residuals(i) / one_minus_h, 2);
    }
    o.pred_r_squared = 1 - o.press / s.corrected_total_ss;
    previous_rss = p.residual_ss;
    previous_rank = p.rank;
    s.orders.push_back(std::move(o));
  }
  for (int m = static_cast<int>(s.orders.size()) - 1; m >= 0; --m) {
    const OrderSummary& o = s.orders[m];
    const bool significant = o.sequential_p < options.alpha;
    const bool lof_ok = !(o.lack_of_fit_p < options.lack_of_fit_alpha);  // NaN: no test
    if (!o.aliased && significant && lof_ok) {
      s.suggested = m;
      break;
    }
  }
  return s;
}

// Linear, 2FI (order 2 without the squares), Quadratic, Cubic up to max_order, keeping the
// terms `keep` accepts and leaving out an order that adds no term to the one before it.
std::vector<std::pair<const char*, std::vector<Term>>> Orders(
    int k, int max_order, const std::function<bool(const Term&)>& keep) {
  auto kept = [&keep](std::vector<Term> terms) {
    std::erase_if(terms, [&keep](const Term& t) { return !keep(t); });
    return terms;
  };
  std::vector<std::pair<const char*, std::vector<Term>>> models = {
      {"Linear", kept(FullPolynomial(k, 1))}};
  auto add = [&models](const char* name, std::vector<Term> terms) {
    if (terms.size() > models.back().second.size()) models.emplace_back(name, std::move(terms));
  };
  if (max_order >= 2) {
    std::vector<Term> two_fi;
    for (const Term& t : FullPolynomial(k, 2)) {
      if (*std::max_element(t.powers.begin(), t.powers.end()) <= 1) two_fi.push_back(t);
    }
    add("2FI", kept(std::move(two_fi)));
    add("Quadratic", kept(FullPolynomial(k, 2)));
  }
  if (max_order >= 3) add("Cubic", kept(FullPolynomial(k, 3)));
  return models;
}

absl::Status CheckMaxOrder(const FitSummaryOptions& options) {
  if (options.max_order < 1 || options.max_order > 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("fit summary: max_order must be 1..3, got ", options.max_order));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<FitSummary> SummarizeFit(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y,
                                        const FitSummaryOptions& options) {
  BLENDSIM_RETURN_IF_ERROR(CheckMaxOrder(options));
  const int k = static_cast<int>(coded.cols());
  return Summarize(
      coded, y, k, Orders(k, options.max_order, [](const Term&) { return true; }),
      [&coded](const std::vector<Term>& terms) -> absl::StatusOr<Eigen::MatrixXd> {
        return ModelMatrix(terms, coded);
      },
      options);
}

absl::StatusOr<FitSummary> SummarizeCategoricalFit(const Eigen::MatrixXd& coordinates,
                                                   const Eigen::VectorXd& y,
                                                   const FactorCoding& coding,
                                                   const FitSummaryOptions& options) {
  BLENDSIM_RETURN_IF_ERROR(CheckMaxOrder(options));
  const int k = static_cast<int>(coding.factors.size());
  auto has_no_categorical_power = [&coding](const Term& t) {
    for (size_t j = 0; j < t.powers.size(); ++j) {
      if (coding.factors[j].IsCategorical() && t.powers[j] > 1) return false;
    }
    return true;
  };
  return Summarize(
      coordinates, y, k, Orders(k, options.max_order, has_no_categorical_power),
      [&coding, &coordinates](const std::vector<Term>& terms) -> absl::StatusOr<Eigen::MatrixXd> {
        BLENDSIM_ASSIGN_OR_RETURN(const CategoricalModel model, ExpandModel(coding, terms));
        return ModelMatrix(model.columns, coordinates);
      },
      options);
}

}  // namespace blendsim::qbd
