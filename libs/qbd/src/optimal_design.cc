#include "blendsim/qbd/optimal_design.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/random.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A swap must improve the criterion by this relative amount to count (stops cycling on ties).
constexpr double kImprovement = 1e-10;

double ConstraintTolerance(const LinearConstraint& c, const std::vector<Factor>& factors) {
  double scale = std::abs(c.bound);
  for (size_t j = 0; j < factors.size(); ++j) {
    scale +=
        std::abs(c.coefficients[j]) * std::max(std::abs(factors[j].low), std::abs(factors[j].high));
  }
  return 1e-9 * (1.0 + scale);
}

absl::Status BadConstraint(absl::string_view text, absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat("--constraint '", text, "': ", why,
                   " (expected e.g. 1*x1+1*x2<=1.5: terms [number[*]]name joined by + or -, "
                   "then <= or >= and a number, in actual units)"));
}

// Lower-case name -> factor index, or -1.
int FactorIndex(const std::string& name, const std::vector<Factor>& factors) {
  for (size_t j = 0; j < factors.size(); ++j) {
    if (absl::AsciiStrToLower(factors[j].name) == name) return static_cast<int>(j);
  }
  if (name.size() > 1 && name[0] == 'x') {
    int number = 0;
    if (absl::SimpleAtoi(name.substr(1), &number) && number >= 1 &&
        number <= static_cast<int>(factors.size())) {
      return number - 1;
    }
  }
  return -1;
}

// Symmetric inverse of a positive definite matrix; false if not positive definite.
bool InverseSpd(const Eigen::MatrixXd& m, Eigen::MatrixXd* inverse, double* log_det) {
  Eigen::LLT<Eigen::MatrixXd> llt(m);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd diag = llt.matrixL().toDenseMatrix().diagonal();
  if ((diag.array() <= 0).any()) return false;
  *log_det = 2.0 * diag.array().log().sum();
  *inverse = llt.solve(Eigen::MatrixXd::Identity(m.rows(), m.cols()));
  return true;
}

Eigen::MatrixXd Information(const Eigen::MatrixXd& f, const std::vector<int>& rows) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(f.cols(), f.cols());
  for (int r : rows) m.noalias() += f.row(r).transpose() * f.row(r);
  return m;
}

// A random nonsingular start: candidates in a seeded random order, each kept when it raises
// the rank (Gram-Schmidt against those kept), until p are kept; then random candidates.
absl::StatusOr<std::vector<int>> RandomStart(const Eigen::MatrixXd& f, int runs, bool allow_repeats,
                                             Rng& rng) {
  const int c = static_cast<int>(f.rows());
  const int p = static_cast<int>(f.cols());
  std::vector<int> order(c);
  std::iota(order.begin(), order.end(), 0);
  for (int i = c - 1; i > 0; --i) {
    std::swap(order[i], order[UniformIndex(rng, static_cast<uint64_t>(i) + 1)]);
  }
  const double scale = std::max(1.0, f.cwiseAbs().maxCoeff());
  Eigen::MatrixXd basis(p, p);
  std::vector<int> start;
  std::vector<char> used(c, 0);
  for (int idx : order) {
    if (static_cast<int>(start.size()) == p) break;
    Eigen::VectorXd v = f.row(idx).transpose();
    const double norm0 = v.norm();
    for (size_t b = 0; b < start.size(); ++b) v -= basis.col(b).dot(v) * basis.col(b);
    if (v.norm() > 1e-8 * std::max(norm0, scale)) {
      basis.col(start.size()) = v / v.norm();
      start.push_back(idx);
      used[idx] = 1;
    }
  }
  if (static_cast<int>(start.size()) < p) {
    return absl::FailedPreconditionError(absl::StrCat(
        "the candidate set cannot estimate the model: its model matrix has rank ", start.size(),
        " of ", p, " terms; add candidates (more levels) or drop terms"));
  }
  std::vector<int> free_rows;
  for (int idx : order) {
    if (!used[idx]) free_rows.push_back(idx);
  }
  size_t next_free = 0;
  while (static_cast<int>(start.size()) < runs) {
    if (allow_repeats) {
      start.push_back(static_cast<int>(UniformIndex(rng, static_cast<uint64_t>(c))));
    } else {
      start.push_back(free_rows[next_free++]);
    }
  }
  return start;
}

struct SearchResult {
  std::vector<int> rows;
  double log_det = 0;
  double trace = 0;  // trace((X'X)^-1 B), kI only
  int passes = 0;
};

// Modified Fedorov exchange from `rows`: for each run in turn, the best candidate swap by the
// rank-one update formulas; A = (X'X)^-1 is refactorised after every swap.
SearchResult Exchange(const Eigen::MatrixXd& f, std::vector<int> rows,
                      const OptimalDesignOptions& o) {
  const int c = static_cast<int>(f.rows());
  const bool i_opt = o.criterion == OptimalityCriterion::kI;
  std::vector<int> count(c, 0);
  for (int r : rows) ++count[r];
  Eigen::MatrixXd a;
  double log_det = 0;
  SearchResult result;
  Eigen::MatrixXd u, w;    // U = F A, W = U B (C x p)
  Eigen::VectorXd d, ubu;  // d_j = f_j' A f_j, ubu_j = u_j' B u_j
  double trace = kNaN;     // trace(A B)
  auto refresh = [&]() {
    InverseSpd(Information(f, rows), &a, &log_det);
    u.noalias() = f * a;
    d = (u.array() * f.array()).rowwise().sum();
    if (i_opt) {
      w.noalias() = u * o.moments;
      ubu = (w.array() * u.array()).rowwise().sum();
      trace = (a.array() * o.moments.array()).sum();
    }
  };
  refresh();
  for (int pass = 1; pass <= o.max_passes; ++pass) {
    result.passes = pass;
    bool changed = false;
    for (size_t i = 0; i < rows.size(); ++i) {
      const int out = rows[i];
      const Eigen::VectorXd dij = f * u.row(out).transpose();  // f_j' A f_i for every j
      Eigen::VectorXd ubij;
      if (i_opt) ubij = u * w.row(out).transpose();  // u_j' B u_i
      const double di = d(out);
      int best = -1;
      double best_gain = 0;
      for (int j = 0; j < c; ++j) {
        if (j == out || (!o.allow_repeats && count[j] > 0)) continue;
        // det(M') / det(M) = (1 - d_i)(1 + d_j) + d_ij^2 (Fedorov 1972).
        const double ratio = (1.0 - di) * (1.0 + d(j)) + dij(j) * dij(j);
        if (!(ratio > 1e-12)) continue;
        double gain;
        if (i_opt) {
          // trace(M'^-1 B) - trace(M^-1 B): add f_j, then remove f_i (Sherman-Morrison twice).
          const double cj = dij(j) / (1.0 + d(j));
          const double vbv = ubu(out) - 2.0 * cj * ubij(j) + cj * cj * ubu(j);
          const double delta = -ubu(j) / (1.0 + d(j)) + vbv * (1.0 + d(j)) / ratio;
          gain = -delta;  // positive when the average variance falls
          if (gain <= kImprovement * std::abs(trace)) continue;
        } else {
          gain = std::log(ratio);
          if (gain <= kImprovement) continue;
        }
        if (gain > best_gain) {
          best_gain = gain;
          best = j;
        }
      }
      if (best >= 0) {
        --count[out];
        ++count[best];
        rows[i] = best;
        refresh();
        changed = true;
      }
    }
    if (!changed) break;
  }
  result.rows = std::move(rows);
  result.log_det = log_det;
  result.trace = trace;
  return result;
}

}  // namespace

absl::StatusOr<LinearConstraint> ParseLinearConstraint(absl::string_view text,
                                                       const std::vector<Factor>& factors) {
  std::string s;
  for (char ch : text) {
    if (!std::isspace(static_cast<unsigned char>(ch))) {
      s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
    }
  }
  size_t op = s.find("<=");
  bool greater = false;
  if (op == std::string::npos) {
    op = s.find(">=");
    greater = op != std::string::npos;
  }
  if (op == std::string::npos) return BadConstraint(text, "no <= or >=");
  const std::string lhs = s.substr(0, op);
  const std::string rhs = s.substr(op + 2);
  double bound = 0;
  if (!absl::SimpleAtod(rhs, &bound) || !std::isfinite(bound)) {
    return BadConstraint(text, absl::StrCat("right-hand side '", rhs, "' is not a number"));
  }
  LinearConstraint c;
  c.coefficients.assign(factors.size(), 0.0);
  c.text = std::string(text);
  if (lhs.empty()) return BadConstraint(text, "no terms before the comparison");
  size_t i = 0;
  bool any = false;
  while (i < lhs.size()) {
    double sign = 1;
    if (lhs[i] == '+' || lhs[i] == '-') {
      sign = lhs[i] == '-' ? -1 : 1;
      ++i;
    } else if (any) {
      return BadConstraint(text, absl::StrCat("expected + or - at '", lhs.substr(i), "'"));
    }
    size_t end = i;
    while (end < lhs.size() && lhs[end] != '+' && lhs[end] != '-') {
      // An exponent's sign (1e-3) belongs to the number.
      if ((lhs[end] == 'e') && end + 1 < lhs.size() && end > i &&
          std::isdigit(static_cast<unsigned char>(lhs[end - 1]))) {
        end += 2;
        continue;
      }
      ++end;
    }
    const std::string term = lhs.substr(i, end - i);
    if (term.empty()) return BadConstraint(text, "empty term");
    // [number[*]]name
    size_t name_at = 0;
    while (name_at < term.size() &&
           (std::isdigit(static_cast<unsigned char>(term[name_at])) || term[name_at] == '.' ||
            (term[name_at] == 'e' && name_at > 0 && name_at + 1 < term.size() &&
             (std::isdigit(static_cast<unsigned char>(term[name_at + 1])) ||
              term[name_at + 1] == '-' || term[name_at + 1] == '+')))) {
      name_at += term[name_at] == 'e' ? 2 : 1;
    }
    double coefficient = 1;
    if (name_at > 0 && !absl::SimpleAtod(term.substr(0, name_at), &coefficient)) {
      return BadConstraint(text, absl::StrCat("bad coefficient in '", term, "'"));
    }
    std::string name = term.substr(name_at);
    if (!name.empty() && name[0] == '*') name = name.substr(1);
    if (name.empty()) {
      return BadConstraint(text, absl::StrCat("term '", term, "' names no factor"));
    }
    const int j = FactorIndex(name, factors);
    if (j < 0) {
      std::string names;
      for (size_t k = 0; k < factors.size(); ++k) {
        const std::string number = absl::StrCat("x", k + 1);
        absl::StrAppend(&names, k ? ", " : "", factors[k].name,
                        factors[k].name == number ? "" : absl::StrCat(" (", number, ")"));
      }
      return BadConstraint(text, absl::StrCat("unknown factor '", name, "'; factors: ", names));
    }
    c.coefficients[j] += sign * coefficient;
    any = true;
    i = end;
  }
  c.bound = bound;
  if (greater) {
    for (double& a : c.coefficients) a = -a;
    c.bound = -c.bound;
  }
  if (std::all_of(c.coefficients.begin(), c.coefficients.end(), [](double a) { return a == 0; })) {
    return BadConstraint(text, "all coefficients are zero");
  }
  return c;
}

bool DesignRegion::Contains(const Eigen::VectorXd& coded) const {
  for (int j = 0; j < num_factors(); ++j) {
    if (std::abs(coded(j)) > 1.0 + 1e-9) return false;
  }
  for (const LinearConstraint& c : constraints) {
    double value = 0;
    for (int j = 0; j < num_factors(); ++j) {
      const double centre = (factors[j].low + factors[j].high) / 2;
      const double half = (factors[j].high - factors[j].low) / 2;
      value += c.coefficients[j] * (centre + half * coded(j));
    }
    if (value > c.bound + ConstraintTolerance(c, factors)) return false;
  }
  return true;
}

absl::Status ValidateRegion(const DesignRegion& region) {
  if (region.factors.empty()) return absl::InvalidArgumentError("design region has no factors");
  BLENDSIM_RETURN_IF_ERROR(ValidateFactors(region.factors));
  for (size_t i = 0; i < region.constraints.size(); ++i) {
    const LinearConstraint& c = region.constraints[i];
    if (c.coefficients.size() != region.factors.size()) {
      return absl::InvalidArgumentError(absl::StrCat("constraints[", i, "] has ",
                                                     c.coefficients.size(), " coefficients for ",
                                                     region.factors.size(), " factors"));
    }
    for (double a : c.coefficients) {
      if (!std::isfinite(a)) {
        return absl::InvalidArgumentError(
            absl::StrCat("constraints[", i, "] has a coefficient that is not finite"));
      }
    }
    if (!std::isfinite(c.bound)) {
      return absl::InvalidArgumentError(absl::StrCat("constraints[", i, "].bound is not finite"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<CandidateSet> FilterCandidates(const DesignRegion& region,
                                              const Eigen::MatrixXd& coded) {
  BLENDSIM_RETURN_IF_ERROR(ValidateRegion(region));
  if (coded.cols() != region.num_factors()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "candidates have ", coded.cols(), " columns for ", region.num_factors(), " factors"));
  }
  if (coded.rows() > kMaxCandidates) {
    return absl::InvalidArgumentError(
        absl::StrCat("candidates: ", coded.rows(), " rows, at most ", kMaxCandidates));
  }
  if (!coded.allFinite()) return absl::InvalidArgumentError("candidates: a value is not finite");
  CandidateSet set;
  std::vector<int> keep;
  for (Eigen::Index i = 0; i < coded.rows(); ++i) {
    if (region.Contains(coded.row(i).transpose())) {
      keep.push_back(static_cast<int>(i));
    } else {
      ++set.removed;
    }
  }
  if (keep.empty()) {
    return absl::InvalidArgumentError(
        "no candidate lies inside the factor box and every constraint");
  }
  set.coded.resize(static_cast<Eigen::Index>(keep.size()), coded.cols());
  for (size_t i = 0; i < keep.size(); ++i) set.coded.row(i) = coded.row(keep[i]);
  set.source_row = std::move(keep);
  return set;
}

absl::StatusOr<CandidateSet> GridCandidates(const DesignRegion& region, int levels) {
  const int k = region.num_factors();
  if (levels < 2 || levels > 21) {
    return absl::InvalidArgumentError(absl::StrCat("--levels must be in [2, 21], got ", levels));
  }
  if (std::pow(static_cast<double>(levels), k) > kMaxCandidates) {
    return absl::InvalidArgumentError(absl::StrCat("--levels ", levels, " with ", k,
                                                   " factors gives more than ", kMaxCandidates,
                                                   " candidates; use fewer levels"));
  }
  const std::vector<int> per_factor(k, levels);
  BLENDSIM_ASSIGN_OR_RETURN(Design grid, FullFactorial(per_factor));
  return FilterCandidates(region, grid.coded);
}

absl::StatusOr<Eigen::MatrixXd> RegionQuadraturePoints(const DesignRegion& region, int max_points) {
  BLENDSIM_RETURN_IF_ERROR(ValidateRegion(region));
  const int k = region.num_factors();
  int m = 2;
  while (std::pow(static_cast<double>(m + 1), k) <= max_points) ++m;
  if (std::pow(2.0, k) > max_points) {
    return absl::InvalidArgumentError(
        absl::StrCat("region quadrature: ", k, " factors need more than ", max_points, " points"));
  }
  const long total = std::lround(std::pow(static_cast<double>(m), k));
  std::vector<Eigen::VectorXd> inside;
  Eigen::VectorXd x(k);
  for (long index = 0; index < total; ++index) {
    long rest = index;
    for (int j = 0; j < k; ++j) {
      x(j) = -1.0 + (2.0 * static_cast<double>(rest % m) + 1.0) / m;
      rest /= m;
    }
    if (region.Contains(x)) inside.push_back(x);
  }
  if (inside.empty()) {
    return absl::InvalidArgumentError(
        "the constraints leave no part of the factor box (no quadrature point inside)");
  }
  Eigen::MatrixXd points(static_cast<Eigen::Index>(inside.size()), k);
  for (size_t i = 0; i < inside.size(); ++i) points.row(i) = inside[i].transpose();
  return points;
}

Eigen::MatrixXd BoxMoments(const std::vector<Term>& terms) {
  const size_t p = terms.size();
  Eigen::MatrixXd b(p, p);
  for (size_t r = 0; r < p; ++r) {
    for (size_t c = 0; c < p; ++c) {
      double v = 1;
      for (size_t j = 0; j < terms[r].powers.size(); ++j) {
        const int power = terms[r].powers[j] + terms[c].powers[j];
        v *= power % 2 == 0 ? 1.0 / (power + 1) : 0.0;
      }
      b(r, c) = v;
    }
  }
  return b;
}

Eigen::MatrixXd PointMoments(const Eigen::MatrixXd& model_rows) {
  return model_rows.transpose() * model_rows / static_cast<double>(model_rows.rows());
}

absl::StatusOr<Eigen::MatrixXd> RegionMoments(const std::vector<Term>& terms,
                                              const DesignRegion& region) {
  BLENDSIM_RETURN_IF_ERROR(ValidateRegion(region));
  for (const Term& t : terms) {
    if (static_cast<int>(t.powers.size()) != region.num_factors()) {
      return absl::InvalidArgumentError(absl::StrCat("model term ", TermName(t), " is for ",
                                                     t.powers.size(), " factors, region has ",
                                                     region.num_factors()));
    }
  }
  if (region.constraints.empty()) return BoxMoments(terms);
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd points, RegionQuadraturePoints(region));
  return PointMoments(ModelMatrix(terms, points));
}

absl::StatusOr<Eigen::MatrixXd> CategoricalRegionMoments(const CategoricalModel& model,
                                                         const DesignRegion& numeric_region) {
  const int p = static_cast<int>(model.columns.size());
  std::vector<Term> numeric;
  for (int c = 0; c < p; ++c) numeric.push_back(NumericPart(model, c));
  Eigen::MatrixXd b = Eigen::MatrixXd::Ones(p, p);
  if (model.coding.num_numeric > 0) {
    BLENDSIM_ASSIGN_OR_RETURN(b, RegionMoments(numeric, numeric_region));
  }
  BLENDSIM_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> combinations,
                            LevelCombinations(model.coding));
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(p, p);
  for (const std::vector<int>& levels : combinations) {
    Eigen::VectorXd part(p);
    for (int a = 0; a < p; ++a) part(a) = CategoricalPart(model, a, levels);
    c += part * part.transpose();
  }
  c /= static_cast<double>(combinations.size());
  return Eigen::MatrixXd(b.cwiseProduct(c));
}

const char* OptimalityCriterionName(OptimalityCriterion criterion) {
  return criterion == OptimalityCriterion::kD ? "D" : "I";
}

absl::StatusOr<OptimalDesign> SelectOptimalDesign(const Eigen::MatrixXd& candidate_rows,
                                                  const OptimalDesignOptions& options) {
  const int c = static_cast<int>(candidate_rows.rows());
  const int p = static_cast<int>(candidate_rows.cols());
  if (c == 0 || p == 0) return absl::InvalidArgumentError("optimal design: no candidates");
  if (!candidate_rows.allFinite()) {
    return absl::InvalidArgumentError("optimal design: a candidate's model row is not finite");
  }
  if (options.runs < p || options.runs > 10000) {
    return absl::InvalidArgumentError(absl::StrCat("--runs must be in [", p,
                                                   ", 10000] (at least the ", p,
                                                   " model terms), got ", options.runs));
  }
  if (options.starts < 1 || options.starts > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("--starts must be in [1, 1000], got ", options.starts));
  }
  if (options.max_passes < 1 || options.max_passes > 10000) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_passes must be in [1, 10000], got ", options.max_passes));
  }
  if (!options.allow_repeats && options.runs > c) {
    return absl::FailedPreconditionError(absl::StrCat(
        options.runs, " runs without repeats need as many candidates; the region has ", c));
  }
  const bool i_opt = options.criterion == OptimalityCriterion::kI;
  if (i_opt && (options.moments.rows() != p || options.moments.cols() != p ||
                !options.moments.allFinite())) {
    return absl::InvalidArgumentError(
        absl::StrCat("I criterion: the moments matrix must be ", p, " x ", p));
  }
  OptimalDesign best;
  bool have = false;
  double best_value = 0;
  for (int s = 0; s < options.starts; ++s) {
    Rng rng = MakeRng(options.seed, static_cast<uint64_t>(s));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<int> start, RandomStart(candidate_rows, options.runs,
                                                                  options.allow_repeats, rng));
    SearchResult r = Exchange(candidate_rows, std::move(start), options);
    const double value = i_opt ? -r.trace : r.log_det;
    if (!have || value > best_value + 1e-12 * std::max(1.0, std::abs(best_value))) {
      have = true;
      best_value = value;
      best.candidate = r.rows;
      best.log_det = r.log_det;
      best.i_criterion = i_opt ? options.runs * r.trace : kNaN;
      best.best_start = s;
      best.passes = r.passes;
    }
  }
  std::sort(best.candidate.begin(), best.candidate.end());
  return best;
}

absl::StatusOr<ApproximateDesign> ApproximateDOptimum(const Eigen::MatrixXd& candidate_rows,
                                                      int max_iterations, double tolerance) {
  const Eigen::Index c = candidate_rows.rows();
  const double p = static_cast<double>(candidate_rows.cols());
  if (c == 0) return absl::InvalidArgumentError("approximate design: no candidates");
  if (max_iterations < 1 || !(tolerance > 0)) {
    return absl::InvalidArgumentError("approximate design: max_iterations >= 1, tolerance > 0");
  }
  ApproximateDesign result;
  Eigen::VectorXd w = Eigen::VectorXd::Constant(c, 1.0 / static_cast<double>(c));
  Eigen::MatrixXd inverse;
  Eigen::VectorXd d;
  for (int it = 0; it <= max_iterations; ++it) {
    const Eigen::MatrixXd m = candidate_rows.transpose() * w.asDiagonal() * candidate_rows;
    if (!InverseSpd(m, &inverse, &result.log_det)) {
      return absl::FailedPreconditionError(
          "approximate design: the candidate set cannot estimate the model");
    }
    d = ((candidate_rows * inverse).array() * candidate_rows.array()).rowwise().sum();
    result.iterations = it;
    result.max_variance = d.maxCoeff();
    if (result.max_variance <= p * (1.0 + tolerance) || it == max_iterations) break;
    // w_i <- w_i d(x_i) / p keeps sum w = 1 (sum w_i d_i = trace(M^-1 M) = p).
    w = w.cwiseProduct(d) / p;
  }
  result.weights = w;
  return result;
}

}  // namespace blendsim::qbd
