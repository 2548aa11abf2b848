#include "blendsim/qbd/blocks.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/regression.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Word(unsigned mask) {
  std::string w;
  for (int j = 0; j < 26; ++j) {
    if (mask & (1u << j)) w.push_back(static_cast<char>('A' + j));
  }
  return w;
}

// The 2^r - 1 non-zero products of the generators (XOR of their masks).
std::vector<unsigned> Group(const std::vector<unsigned>& generators) {
  std::vector<unsigned> words;
  const unsigned r = static_cast<unsigned>(generators.size());
  for (unsigned s = 1; s < (1u << r); ++s) {
    unsigned w = 0;
    for (unsigned l = 0; l < r; ++l) {
      if (s & (1u << l)) w ^= generators[l];
    }
    words.push_back(w);
  }
  return words;
}

double LogDetInformation(const Eigen::MatrixXd& x) {
  Eigen::LLT<Eigen::MatrixXd> llt(x.transpose() * x);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd diag = llt.matrixL().toDenseMatrix().diagonal();
  if ((diag.array() <= 0).any()) return -std::numeric_limits<double>::infinity();
  return 2.0 * diag.array().log().sum();
}

bool Orthogonal(const Eigen::MatrixXd& x, const Eigen::MatrixXd& z) {
  const Eigen::MatrixXd xc = x.rowwise() - x.colwise().mean();
  const Eigen::MatrixXd zc = z.rowwise() - z.colwise().mean();
  const double scale = std::max(1.0, xc.cwiseAbs().maxCoeff() * zc.cwiseAbs().maxCoeff()) *
                       static_cast<double>(x.rows());
  return (zc.transpose() * xc).cwiseAbs().maxCoeff() <= 1e-9 * scale;
}

}  // namespace

Eigen::MatrixXd BlockColumns(const std::vector<int>& block, int num_blocks) {
  Eigen::MatrixXd z =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(block.size()), std::max(0, num_blocks - 1));
  for (size_t i = 0; i < block.size(); ++i) {
    if (block[i] == num_blocks) {
      z.row(i).setConstant(-1.0);
    } else {
      z(i, block[i] - 1) = 1.0;
    }
  }
  return z;
}

absl::StatusOr<Blocking> BlockTwoLevelFactorial(const Eigen::MatrixXd& coded, int num_blocks) {
  const int k = static_cast<int>(coded.cols());
  const int n = static_cast<int>(coded.rows());
  if (k < 2 || k > 12) {
    return absl::FailedPreconditionError("confounded blocks need a 2^k factorial, k in [2, 12]");
  }
  int r = 0;
  while ((1 << r) < num_blocks) ++r;
  if (num_blocks < 2 || (1 << r) != num_blocks || r > 4 || r >= k) {
    return absl::FailedPreconditionError(absl::StrCat(
        "confounded blocks: --blocks must be 2, 4, 8 or 16 and below 2^", k, ", got ", num_blocks));
  }
  // A full factorial: every sign pattern equally often; other rows must be centre points.
  std::vector<int> pattern_count(1u << k, 0);
  std::vector<int> pattern(n, -1);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd x = coded.row(i).transpose();
    if (x.cwiseAbs().maxCoeff() < 1e-12) continue;
    unsigned mask = 0;
    for (int j = 0; j < k; ++j) {
      if (std::abs(std::abs(x(j)) - 1.0) > 1e-12) {
        return absl::FailedPreconditionError(
            "confounded blocks need a two-level factorial (coded -1, +1, centre points 0)");
      }
      if (x(j) > 0) mask |= 1u << j;
    }
    pattern[i] = static_cast<int>(mask);
    ++pattern_count[mask];
  }
  const int replicates = pattern_count[0];
  if (replicates == 0 || std::any_of(pattern_count.begin(), pattern_count.end(),
                                     [&](int c) { return c != replicates; })) {
    return absl::FailedPreconditionError(
        "confounded blocks need a full 2^k factorial (every point equally often)");
  }
  // Candidate words (interactions), highest order first; generator sets in that order, the
  // first strictly better set kept: max min order, then fewest words of that order.
  std::vector<unsigned> words;
  for (unsigned w = 1; w < (1u << k); ++w) {
    if (std::popcount(w) >= 2) words.push_back(w);
  }
  std::stable_sort(words.begin(), words.end(),
                   [](unsigned a, unsigned b) { return std::popcount(a) > std::popcount(b); });
  std::vector<unsigned> best;
  int best_min = 0, best_count = 0;
  long budget = 2000000;  // generator sets examined at most (large k)
  std::vector<size_t> index(r);
  std::function<void(size_t, size_t)> search = [&](size_t depth, size_t from) {
    if (budget <= 0) return;
    if (depth == static_cast<size_t>(r)) {
      --budget;
      std::vector<unsigned> gens;
      for (size_t i : index) gens.push_back(words[i]);
      const std::vector<unsigned> group = Group(gens);
      int min_order = k + 1, count = 0;
      for (unsigned w : group) {
        const int o = std::popcount(w);
        if (w == 0 || o < 2) return;  // dependent generators or a main effect confounded
        if (o < min_order) {
          min_order = o;
          count = 1;
        } else if (o == min_order) {
          ++count;
        }
      }
      if (min_order > best_min || (min_order == best_min && count < best_count)) {
        best = gens;
        best_min = min_order;
        best_count = count;
      }
      return;
    }
    for (size_t i = from; i < words.size(); ++i) {
      index[depth] = i;
      search(depth + 1, i + 1);
    }
  };
  search(0, 0);
  if (best.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("every arrangement of the 2^", k, " factorial in ", num_blocks,
                     " blocks confounds a main effect; use fewer blocks"));
  }
  Blocking b;
  b.num_blocks = num_blocks;
  b.method = "confounding";
  for (unsigned g : best) b.generators.push_back(Word(g));
  std::vector<unsigned> group = Group(best);
  std::sort(group.begin(), group.end(), [](unsigned a, unsigned c) {
    return std::popcount(a) != std::popcount(c) ? std::popcount(a) < std::popcount(c) : a < c;
  });
  for (unsigned w : group) b.confounded.push_back(Word(w));
  int centre = 0;
  for (int i = 0; i < n; ++i) {
    if (pattern[i] < 0) {
      b.block.push_back(centre++ % num_blocks + 1);
      continue;
    }
    int id = 0;
    for (int l = 0; l < r; ++l) {
      // The word's sign: -1 when an odd number of its factors are at -1.
      const unsigned low = best[l] & ~static_cast<unsigned>(pattern[i]);
      if (std::popcount(low) % 2 == 1) id |= 1 << l;
    }
    b.block.push_back(id + 1);
  }
  return b;
}

absl::StatusOr<Blocking> BlockDOptimal(const Eigen::MatrixXd& model_rows, int num_blocks) {
  const int n = static_cast<int>(model_rows.rows());
  if (n > 512) {
    return absl::InvalidArgumentError(
        absl::StrCat("blocks by exchange: at most 512 runs, got ", n));
  }
  if (num_blocks < 2 || num_blocks > n / 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("--blocks must be in [2, ", n / 2, "] for ", n, " runs, got ", num_blocks));
  }
  Blocking b;
  b.num_blocks = num_blocks;
  b.method = "d-optimal";
  for (int i = 0; i < n; ++i) b.block.push_back(i % num_blocks + 1);
  auto criterion = [&](const std::vector<int>& block) {
    Eigen::MatrixXd xz(n, model_rows.cols() + num_blocks - 1);
    xz << model_rows, BlockColumns(block, num_blocks);
    return LogDetInformation(xz);
  };
  double current = criterion(b.block);
  for (int pass = 0; pass < 100; ++pass) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best_j = -1;
      double best_value = current;
      for (int j = i + 1; j < n; ++j) {
        if (b.block[i] == b.block[j]) continue;
        std::swap(b.block[i], b.block[j]);
        const double v = criterion(b.block);
        std::swap(b.block[i], b.block[j]);
        if (v > best_value + 1e-10 * std::max(1.0, std::abs(best_value))) {
          best_value = v;
          best_j = j;
        }
      }
      if (best_j >= 0) {
        std::swap(b.block[i], b.block[best_j]);
        current = best_value;
        changed = true;
      }
    }
    if (!changed) break;
  }
  if (!std::isfinite(current)) {
    return absl::FailedPreconditionError(
        "the design cannot estimate the model and the block effects together; use fewer "
        "blocks or more runs");
  }
  return b;
}

absl::StatusOr<Blocking> AssignBlocks(const Eigen::MatrixXd& coded, const std::vector<Term>& terms,
                                      int num_blocks) {
  absl::StatusOr<Blocking> b = BlockTwoLevelFactorial(coded, num_blocks);
  const Eigen::MatrixXd x = ModelMatrix(terms, coded);
  if (!b.ok()) b = BlockDOptimal(x, num_blocks);
  if (!b.ok()) return b.status();
  b->orthogonal = Orthogonal(x.rightCols(x.cols() - 1), BlockColumns(b->block, num_blocks));
  return b;
}

const AnovaRow* BlockedFit::FindAnova(absl::string_view source) const {
  for (const AnovaRow& row : anova) {
    if (row.source == source) return &row;
  }
  return nullptr;
}

const CoefficientRow* BlockedFit::FindCoefficient(absl::string_view term) const {
  for (const CoefficientRow& row : coefficients) {
    if (row.term == term) return &row;
  }
  return nullptr;
}

absl::StatusOr<BlockedFit> FitBlockedResponseSurface(const Eigen::MatrixXd& coded,
                                                     const Eigen::VectorXd& y,
                                                     const std::vector<int>& block,
                                                     std::vector<Term> terms,
                                                     const FitOptions& options) {
  const int n = static_cast<int>(coded.rows());
  if (static_cast<int>(block.size()) != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("blocks: ", block.size(), " block numbers for ", n, " runs"));
  }
  if (terms.empty() || terms[0].Order() != 0) {
    return absl::InvalidArgumentError("model: terms[0] must be the intercept");
  }
  if (!(options.confidence > 0 && options.confidence < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("confidence must be in (0, 1), got ", options.confidence));
  }
  const int num_blocks = n == 0 ? 0 : *std::max_element(block.begin(), block.end());
  std::vector<int> size(std::max(num_blocks, 0) + 1, 0);
  for (int i = 0; i < n; ++i) {
    if (block[i] < 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("blocks[", i, "] must be >= 1, got ", block[i]));
    }
    ++size[block[i]];
  }
  for (int g = 1; g <= num_blocks; ++g) {
    if (size[g] == 0) {
      return absl::InvalidArgumentError(absl::StrCat("block ", g, " has no run"));
    }
  }
  if (num_blocks < 2) return absl::InvalidArgumentError("blocks: need at least 2 blocks");
  const Eigen::MatrixXd x = ModelMatrix(terms, coded);
  const int p = static_cast<int>(x.cols());
  Eigen::MatrixXd xz(n, p + num_blocks - 1);
  xz << x, BlockColumns(block, num_blocks);
  BLENDSIM_ASSIGN_OR_RETURN(OlsFit ols, FitOls(xz, y, /*has_intercept=*/true));
  if (ols.residual_df < 1) {
    return absl::InvalidArgumentError(absl::StrCat("model and blocks have ", ols.num_parameters,
                                                   " columns for ", n,
                                                   " runs: no residual degrees of freedom left"));
  }
  BlockedFit fit;
  fit.terms = std::move(terms);
  const double ybar = y.mean();
  std::vector<double> block_sum(num_blocks + 1, 0.0);
  for (int i = 0; i < n; ++i) block_sum[block[i]] += y(i);
  double block_ss = 0;
  for (int g = 1; g <= num_blocks; ++g) {
    const double mean = block_sum[g] / size[g];
    block_ss += size[g] * (mean - ybar) * (mean - ybar);
  }
  const double s2 = ols.residual_ms;
  const int df_e = ols.residual_df;
  const double model_ss = ols.total_ss - block_ss - ols.residual_ss;
  auto test = [&](std::string source, double ss, int df) {
    AnovaRow row{std::move(source), ss, df, ss / df, kNaN, kNaN};
    row.f_value = row.mean_square / s2;
    row.p_value = FisherFUpperP(row.f_value, df, df_e);
    return row;
  };
  fit.anova.push_back(
      AnovaRow{"Block", block_ss, num_blocks - 1, block_ss / (num_blocks - 1), kNaN, kNaN});
  fit.anova.push_back(test("Model", model_ss, p - 1));
  const Eigen::VectorXd vif = VarianceInflation(xz, ols);
  const double t_crit = StudentTQuantile(0.5 + options.confidence / 2, df_e);
  for (int j = 0; j < p; ++j) {
    const double b = ols.coefficients(j);
    const double se = ols.standard_errors(j);
    const double t = b / se;
    fit.coefficients.push_back({TermName(fit.terms[j]), b, se, t, StudentTTwoSidedP(t, df_e),
                                b - t_crit * se, b + t_crit * se, vif(j)});
    if (j > 0) {
      fit.anova.push_back(test(TermName(fit.terms[j]), b * b / ols.unscaled_covariance(j, j), 1));
    }
  }
  double last = 0;
  for (int g = 0; g < num_blocks - 1; ++g) {
    fit.block_effects.push_back(ols.coefficients(p + g));
    last -= ols.coefficients(p + g);
  }
  fit.block_effects.push_back(last);
  fit.anova.push_back(AnovaRow{"Residual", ols.residual_ss, df_e, s2, kNaN, kNaN});
  fit.anova.push_back(AnovaRow{"Cor Total", ols.total_ss, n - 1, kNaN, kNaN, kNaN});
  const double block_free_total = model_ss + ols.residual_ss;
  fit.mean = ybar;
  fit.std_dev = ols.residual_sd;
  fit.r_squared = model_ss / block_free_total;
  fit.adj_r_squared = 1.0 - s2 / (block_free_total / static_cast<double>(p - 1 + df_e));
  fit.press = PredictedResidualSs(ols);
  fit.pred_r_squared = 1.0 - fit.press / block_free_total;
  fit.adequate_precision = (ols.fitted.maxCoeff() - ols.fitted.minCoeff()) /
                           std::sqrt(ols.num_parameters * s2 / static_cast<double>(n));
  fit.ols = std::move(ols);
  return fit;
}

Prediction PredictBlocked(const BlockedFit& fit, const Eigen::VectorXd& coded_point,
                          double confidence) {
  const Eigen::VectorXd model_row = ModelRow(fit.terms, coded_point);
  Eigen::VectorXd row = Eigen::VectorXd::Zero(fit.ols.num_parameters);
  row.head(model_row.size()) = model_row;
  Prediction p;
  p.mean = row.dot(fit.ols.coefficients);
  const double q = row.dot(fit.ols.unscaled_covariance * row);
  const double s = fit.ols.residual_sd;
  const double t = StudentTQuantile(0.5 + confidence / 2, fit.ols.residual_df);
  p.se_mean = s * std::sqrt(q);
  p.ci_low = p.mean - t * p.se_mean;
  p.ci_high = p.mean + t * p.se_mean;
  p.pi_low = p.mean - t * s * std::sqrt(1 + q);
  p.pi_high = p.mean + t * s * std::sqrt(1 + q);
  return p;
}

absl::StatusOr<ResponseSurfaceFit> BlockSurface(const BlockedFit& fit, int block,
                                                double confidence) {
  const int b = static_cast<int>(fit.block_effects.size());
  if (block < 1 || block > b) {
    return absl::InvalidArgumentError(absl::StrCat("block must be in [1, ", b, "], got ", block));
  }
  const Eigen::Index p = static_cast<Eigen::Index>(fit.terms.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(p, fit.ols.num_parameters);
  a.leftCols(p).setIdentity();
  a.block(0, p, 1, b - 1) = BlockColumns({block}, b);
  ResponseSurfaceFit s = AverageBlockSurface(fit, confidence);
  s.ols.coefficients = a * fit.ols.coefficients;
  s.ols.unscaled_covariance = a * fit.ols.unscaled_covariance * a.transpose();
  s.ols.standard_errors = (s.ols.unscaled_covariance.diagonal() * fit.ols.residual_ms).cwiseSqrt();
  CoefficientRow& intercept = s.coefficients[0];
  const double t_crit = StudentTQuantile(0.5 + confidence / 2, fit.ols.residual_df);
  intercept.estimate = s.ols.coefficients(0);
  intercept.standard_error = s.ols.standard_errors(0);
  intercept.t_value = intercept.estimate / intercept.standard_error;
  intercept.p_value = StudentTTwoSidedP(intercept.t_value, fit.ols.residual_df);
  intercept.ci_low = intercept.estimate - t_crit * intercept.standard_error;
  intercept.ci_high = intercept.estimate + t_crit * intercept.standard_error;
  return s;
}

ResponseSurfaceFit AverageBlockSurface(const BlockedFit& fit, double confidence) {
  const Eigen::Index p = static_cast<Eigen::Index>(fit.terms.size());
  ResponseSurfaceFit s;
  s.num_factors = fit.terms.empty() ? 0 : static_cast<int>(fit.terms[0].powers.size());
  s.terms = fit.terms;
  s.confidence = confidence;
  s.coefficients = fit.coefficients;
  s.ols.num_observations = fit.ols.num_observations;
  s.ols.num_parameters = static_cast<int>(p);
  s.ols.coefficients = fit.ols.coefficients.head(p);
  s.ols.standard_errors = fit.ols.standard_errors.head(p);
  s.ols.unscaled_covariance = fit.ols.unscaled_covariance.topLeftCorner(p, p);
  s.ols.residual_ss = fit.ols.residual_ss;
  s.ols.residual_df = fit.ols.residual_df;
  s.ols.residual_ms = fit.ols.residual_ms;
  s.ols.residual_sd = fit.ols.residual_sd;
  s.mean = fit.mean;
  s.std_dev = fit.std_dev;
  return s;
}

}  // namespace blendsim::qbd
