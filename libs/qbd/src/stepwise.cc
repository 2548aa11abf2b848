#include "blendsim/qbd/stepwise.h"

#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"

namespace blendsim::qbd {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// `higher` contains `lower`: every exponent of lower is <= that of higher, and they differ.
bool Contains(const Term& higher, const Term& lower) {
  if (higher == lower) return false;
  for (size_t j = 0; j < lower.powers.size(); ++j) {
    if (lower.powers[j] > higher.powers[j]) return false;
  }
  return true;
}

std::string P(double p) { return absl::StrFormat("%.4g", p); }

class Selection {
 public:
  // coding: the categorical factors' coding (coded then holds the effect-coded coordinates),
  // or nullptr for numeric factors.
  Selection(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y, const FactorCoding* coding,
            const std::vector<Term>& scope, const StepwiseOptions& options)
      : coded_(coded),
        y_(y),
        coding_(coding),
        scope_(scope),
        options_(options),
        in_(scope.size(), false) {}

  std::vector<bool>& in() { return in_; }

  std::vector<Term> Terms(const std::vector<bool>& in) const {
    std::vector<Term> terms;
    for (size_t j = 0; j < scope_.size(); ++j) {
      if (in[j]) terms.push_back(scope_[j]);
    }
    return terms;
  }

  absl::StatusOr<ResponseSurfaceFit> Fit(const std::vector<bool>& in) const {
    if (coding_ == nullptr) return FitResponseSurface(coded_, y_, Terms(in), options_.fit);
    BLENDSIM_ASSIGN_OR_RETURN(CategoricalModel model, ExpandModel(*coding_, Terms(in)));
    return FitCategorical(model, coded_, y_, options_.fit);
  }

  // The p of scope term j (in the model `in` of `fit`): its coefficient's t test, or with
  // categorical factors the F test of the term's columns as a whole (its ANOVA row; the same p
  // for a one-column term).
  double PValue(const ResponseSurfaceFit& fit, const std::vector<bool>& in, size_t j) const {
    const int pos = Position(in, j);
    return coding_ == nullptr ? fit.coefficients[pos].p_value : fit.anova[pos].p_value;
  }

  // Index of scope term j among the model's coefficients.
  int Position(const std::vector<bool>& in, size_t j) const {
    int pos = 0;
    for (size_t i = 0; i < j; ++i) pos += in[i] ? 1 : 0;
    return pos;
  }

  // The model term that keeps scope term j in, or -1 (hierarchy off: always -1).
  int Holder(size_t j) const {
    if (!options_.hierarchical) return -1;
    for (size_t u = 1; u < scope_.size(); ++u) {
      if (in_[u] && Contains(scope_[u], scope_[j])) return static_cast<int>(u);
    }
    return -1;
  }

  bool Removable(size_t j) const { return j > 0 && in_[j] && Holder(j) < 0; }

  bool Eligible(size_t j) const {
    if (j == 0 || in_[j]) return false;
    if (!options_.hierarchical) return true;
    for (size_t t = 1; t < scope_.size(); ++t) {
      if (!in_[t] && Contains(scope_[j], scope_[t])) return false;
    }
    return true;
  }

  std::string Name(size_t j) const { return TermName(scope_[j]); }
  size_t size() const { return scope_.size(); }

 private:
  const Eigen::MatrixXd& coded_;
  const Eigen::VectorXd& y_;
  const FactorCoding* coding_;
  const std::vector<Term>& scope_;
  const StepwiseOptions& options_;
  std::vector<bool> in_;
};

struct Move {
  size_t term = 0;
  bool enter = false;
  double p = 0;
  double aicc = kInf;
  std::optional<ResponseSurfaceFit> fit;
};

}  // namespace

absl::StatusOr<StepwiseDirection> ParseStepwiseDirection(absl::string_view text) {
  if (text == "forward") return StepwiseDirection::kForward;
  if (text == "backward") return StepwiseDirection::kBackward;
  if (text == "both") return StepwiseDirection::kBoth;
  return absl::InvalidArgumentError(
      absl::StrCat("stepwise direction must be forward, backward or both, got '", text, "'"));
}

absl::StatusOr<StepwiseCriterion> ParseStepwiseCriterion(absl::string_view text) {
  if (text == "p") return StepwiseCriterion::kPValue;
  if (text == "aicc") return StepwiseCriterion::kAicc;
  return absl::InvalidArgumentError(
      absl::StrCat("stepwise criterion must be p or aicc, got '", text, "'"));
}

absl::string_view StepwiseDirectionName(StepwiseDirection d) {
  switch (d) {
    case StepwiseDirection::kForward:
      return "forward";
    case StepwiseDirection::kBackward:
      return "backward";
    case StepwiseDirection::kBoth:
      return "both";
  }
  return "?";
}

absl::string_view StepwiseCriterionName(StepwiseCriterion c) {
  return c == StepwiseCriterion::kPValue ? "p" : "aicc";
}

double Aicc(const OlsFit& ols) {
  const double n = ols.num_observations;
  const double k = ols.num_parameters;
  if (n - k - 1 <= 0 || !(ols.residual_ss > 0)) return kInf;
  return n * std::log(ols.residual_ss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1);
}

namespace {

absl::StatusOr<StepwiseResult> RunStepwise(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y,
                                           const FactorCoding* coding,
                                           const std::vector<Term>& scope,
                                           const StepwiseOptions& options) {
  if (scope.empty() || scope[0].Order() != 0) {
    return absl::InvalidArgumentError("stepwise: scope[0] must be the intercept");
  }
  for (const auto& [alpha, name] :
       {std::pair{options.alpha_enter, "alpha_enter"}, {options.alpha_remove, "alpha_remove"}}) {
    if (!(alpha > 0 && alpha < 1)) {
      return absl::InvalidArgumentError(absl::StrCat(name, " must be in (0, 1), got ", alpha));
    }
  }
  const bool forward = options.direction != StepwiseDirection::kBackward;
  const bool backward = options.direction != StepwiseDirection::kForward;
  const bool by_p = options.criterion == StepwiseCriterion::kPValue;
  if (by_p && options.direction == StepwiseDirection::kBoth &&
      options.alpha_enter > options.alpha_remove) {
    return absl::InvalidArgumentError(
        absl::StrCat("alpha_enter (", options.alpha_enter, ") must be <= alpha_remove (",
                     options.alpha_remove, ") for both directions, or a term could cycle"));
  }

  Selection sel(coded, y, coding, scope, options);
  std::vector<bool>& in = sel.in();
  in[0] = true;
  if (options.direction == StepwiseDirection::kBackward) in.assign(scope.size(), true);
  BLENDSIM_ASSIGN_OR_RETURN(ResponseSurfaceFit fit, sel.Fit(in));

  StepwiseResult result;
  while (true) {
    if (static_cast<int>(result.steps.size()) >= options.max_steps) {
      result.stop_reason = absl::StrCat("stopped after max_steps = ", options.max_steps);
      break;
    }
    const double aicc_now = Aicc(fit.ols);
    // Every allowed move, fitted: removals of removable terms, entries of eligible ones.
    std::vector<Move> removals, entries;
    if (backward) {
      for (size_t j = 1; j < sel.size(); ++j) {
        if (!sel.Removable(j)) continue;
        Move m{j, false, sel.PValue(fit, in, j), kInf, std::nullopt};
        if (!by_p) {
          std::vector<bool> without = in;
          without[j] = false;
          auto f = sel.Fit(without);
          if (!f.ok()) continue;
          m.aicc = Aicc(f->ols);
          m.fit = std::move(*f);
        }
        removals.push_back(std::move(m));
      }
    }
    if (forward) {
      for (size_t j = 1; j < sel.size(); ++j) {
        if (!sel.Eligible(j)) continue;
        std::vector<bool> with = in;
        with[j] = true;
        auto f = sel.Fit(with);
        if (!f.ok()) continue;  // no residual df left, or aliased with the model's terms
        Move m{j, true, sel.PValue(*f, with, j), Aicc(f->ols), std::nullopt};
        m.fit = std::move(*f);
        entries.push_back(std::move(m));
      }
    }
    std::optional<Move> chosen;
    std::string reason;
    if (by_p) {
      for (Move& m : removals) {
        if (m.p > options.alpha_remove && (!chosen || m.p > chosen->p)) chosen = std::move(m);
      }
      if (chosen) {
        reason = absl::StrCat("p = ", P(chosen->p), " > alpha to remove ", options.alpha_remove,
                              ", the largest of the removable terms");
      } else {
        for (Move& m : entries) {
          if (m.p < options.alpha_enter && (!chosen || m.p < chosen->p)) chosen = std::move(m);
        }
        if (chosen) {
          reason = absl::StrCat("p = ", P(chosen->p), " < alpha to enter ", options.alpha_enter,
                                ", the smallest of the eligible terms");
        }
      }
    } else {
      for (std::vector<Move>* moves : {&removals, &entries}) {
        for (Move& m : *moves) {
          if (m.aicc < aicc_now && (!chosen || m.aicc < chosen->aicc)) chosen = std::move(m);
        }
      }
      if (chosen) {
        reason = "the largest AICc decrease";
      }
    }
    if (!chosen) {
      if (by_p) {
        std::vector<std::string> why;
        if (backward) {
          why.push_back(absl::StrCat("no removable term has p > ", options.alpha_remove));
        }
        if (forward) {
          why.push_back(absl::StrCat("no eligible term has p < ", options.alpha_enter));
        }
        result.stop_reason = absl::StrJoin(why, " and ");
      } else {
        result.stop_reason = absl::StrFormat("no allowed move lowers AICc %.4f", aicc_now);
      }
      break;
    }
    in[chosen->term] = chosen->enter;
    if (chosen->fit) {
      fit = std::move(*chosen->fit);
    } else {
      BLENDSIM_ASSIGN_OR_RETURN(fit, sel.Fit(in));
    }
    result.steps.push_back({chosen->enter, sel.Name(chosen->term), chosen->p, aicc_now,
                            Aicc(fit.ols), std::move(reason)});
  }
  // Terms the criterion would drop that hierarchy keeps.
  if (options.hierarchical && backward) {
    const double aicc_now = Aicc(fit.ols);
    for (size_t j = 1; j < sel.size(); ++j) {
      const int holder = in[j] ? sel.Holder(j) : -1;
      if (holder < 0) continue;
      const double p = sel.PValue(fit, in, j);
      if (by_p) {
        if (!(p > options.alpha_remove)) continue;
        result.held_by_hierarchy.push_back(absl::StrCat(sel.Name(j), " (p = ", P(p), " > ",
                                                        options.alpha_remove,
                                                        ") kept: contained in ", sel.Name(holder)));
      } else {
        std::vector<bool> without = in;
        without[j] = false;
        auto f = sel.Fit(without);
        if (!f.ok() || !(Aicc(f->ols) < aicc_now)) continue;
        result.held_by_hierarchy.push_back(
            absl::StrFormat("%s (AICc without it %.4f < %.4f) kept: contained in %s", sel.Name(j),
                            Aicc(f->ols), aicc_now, sel.Name(holder)));
      }
    }
  }
  result.fit = std::move(fit);
  result.terms = sel.Terms(in);
  return result;
}

}  // namespace

absl::StatusOr<StepwiseResult> Stepwise(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y,
                                        const std::vector<Term>& scope,
                                        const StepwiseOptions& options) {
  return RunStepwise(coded, y, nullptr, scope, options);
}

absl::StatusOr<StepwiseResult> StepwiseCategorical(const Eigen::MatrixXd& coordinates,
                                                   const Eigen::VectorXd& y,
                                                   const FactorCoding& coding,
                                                   const std::vector<Term>& scope,
                                                   const StepwiseOptions& options) {
  return RunStepwise(coordinates, y, &coding, scope, options);
}

}  // namespace blendsim::qbd
