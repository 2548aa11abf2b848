// D- and I-optimal designs chosen from a candidate set, for a model given as a Term list
// (response_surface.h), by the modified Fedorov exchange (Cook & Nachtsheim 1980).
//
// Conventions (docs/qbd.md "Optimal and mixture designs" gives the formulas):
// - Factors are in coded units; the design region is the coded box [-1, 1]^k cut by linear
//   constraints written in actual units (sum_j a_j A_j <= b). A candidate outside a constraint
//   is removed before the search, so no run of the result violates one.
// - D criterion: maximise ln |X'X|. I criterion: minimise the average prediction variance over
//   the region, trace((X'X)^-1 B) with the moments matrix B = E_region[f(x) f(x)'] (exact on the
//   unconstrained box, a cell-midpoint quadrature on a constrained one, or the mean over the
//   candidate list; RegionMoments / PointMoments).
// - The search: seeded random nonsingular starts; each pass offers every run the exchange with
//   the candidate that improves the criterion most (rank-one update formulas), until a pass
//   changes nothing. The same seed gives the same design on every platform.
// Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_OPTIMAL_DESIGN_H_
#define BLENDSIM_QBD_OPTIMAL_DESIGN_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

// sum_j coefficients[j] * A_j <= bound, A_j the actual value of factor j (a ">=" constraint is
// stored negated).
struct LinearConstraint {
  std::vector<double> coefficients;  // one per factor [1 / factor unit]
  double bound = 0;
  std::string text;  // as the user wrote it, for messages
};

// Parses "1*x1+1*x2<=1.5", "x1 + 2 x3 >= 0.2" or "fill_level_pct - 0.5*speed_rpm <= 40": a
// sum of [number[*]]name terms, "<=" or ">=", a number. A name is a factor's name or x1..xk
// (factor number, still in actual units). InvalidArgument names the offending part.
absl::StatusOr<LinearConstraint> ParseLinearConstraint(absl::string_view text,
                                                       const std::vector<Factor>& factors);

// The coded box [-1, 1]^k of `factors`, cut by `constraints`.
struct DesignRegion {
  std::vector<Factor> factors;
  std::vector<LinearConstraint> constraints;

  int num_factors() const { return static_cast<int>(factors.size()); }
  // True when the coded point lies in the box and meets every constraint (within 1e-9
  // relative to the constraint's scale).
  bool Contains(const Eigen::VectorXd& coded) const;
};

// Factors valid (ValidateFactors), each constraint with one coefficient per factor, finite.
absl::Status ValidateRegion(const DesignRegion& region);

// A candidate set in coded units; source_row[i] is the row of the generated grid (standard
// order, first factor fastest) or of the user's list that row i came from.
struct CandidateSet {
  Eigen::MatrixXd coded;        // candidates x factors
  std::vector<int> source_row;  // 0-based
  int removed = 0;              // rows outside the region
};

inline constexpr int kMaxCandidates = 100000;

// The full factorial grid of `levels` evenly spaced coded levels per factor (2..21), less the
// points outside the region. InvalidArgument when levels^k > kMaxCandidates or nothing is left.
absl::StatusOr<CandidateSet> GridCandidates(const DesignRegion& region, int levels);
// A user's candidate list (coded units, one row per point), less the rows outside the region.
absl::StatusOr<CandidateSet> FilterCandidates(const DesignRegion& region,
                                              const Eigen::MatrixXd& coded);

// Cell midpoints of a grid of m^k cells over the box (m >= 2 the largest with
// m^k <= max_points: 316 per axis for 2 factors, 46 for 3, 17 for 4, 10 for 5), those inside
// the region: a uniform quadrature of the region, whose error at a constraint's edge is
// O(1 / m). InvalidArgument when none is inside or 2^k > max_points.
absl::StatusOr<Eigen::MatrixXd> RegionQuadraturePoints(const DesignRegion& region,
                                                       int max_points = 100000);

// B = E[f f'] for x uniform on [-1, 1]^k, exact: E[x^p] = 1 / (p + 1) for even p, else 0.
Eigen::MatrixXd BoxMoments(const std::vector<Term>& terms);
// B = (1 / m) sum_i f(x_i) f(x_i)' over the rows of `model_rows` (m x p).
Eigen::MatrixXd PointMoments(const Eigen::MatrixXd& model_rows);
// BoxMoments when the region has no constraint, else PointMoments over RegionQuadraturePoints.
absl::StatusOr<Eigen::MatrixXd> RegionMoments(const std::vector<Term>& terms,
                                              const DesignRegion& region);

// B of a model with categorical factors (CategoricalModel's columns): the numeric factors
// uniform on `numeric_region` (RegionMoments of the columns' numeric parts), each level
// combination equally likely and independent of them, so B_ab = E[g_a g_b] * mean over the
// combinations of c_a c_b (NumericPart g, CategoricalPart c). Without numeric factors the
// region is ignored (E[g_a g_b] = 1).
absl::StatusOr<Eigen::MatrixXd> CategoricalRegionMoments(const CategoricalModel& model,
                                                         const DesignRegion& numeric_region);

enum class OptimalityCriterion { kD, kI };
const char* OptimalityCriterionName(OptimalityCriterion criterion);  // "D", "I"

struct OptimalDesignOptions {
  OptimalityCriterion criterion = OptimalityCriterion::kD;
  int runs = 0;               // N, >= number of model columns p
  int starts = 20;            // random starts, 1..1000
  uint64_t seed = 1;          // start s uses the stream (seed, s) of MakeRng
  int max_passes = 200;       // per start, 1..10000
  bool allow_repeats = true;  // a candidate may be chosen more than once (replicates)
  // For kI: the p x p moments matrix B (RegionMoments, PointMoments). Ignored for kD.
  Eigen::MatrixXd moments;
};

struct OptimalDesign {
  std::vector<int> candidate;  // chosen candidate row of each run, ascending
  double log_det = 0;          // ln |X'X|
  double i_criterion = 0;      // N trace((X'X)^-1 B); NaN for kD without moments
  int best_start = 0;          // 0-based start that gave the design
  int passes = 0;              // exchange passes of that start
};

// Chooses options.runs rows of `candidate_rows` (the model matrix of the candidates, C x p).
// InvalidArgument for bad options; FailedPrecondition when the candidates cannot estimate the
// model (rank < p) or too few distinct candidates remain without repeats.
absl::StatusOr<OptimalDesign> SelectOptimalDesign(const Eigen::MatrixXd& candidate_rows,
                                                  const OptimalDesignOptions& options);

// Approximate (continuous) D-optimum on the candidate set by the multiplicative algorithm
// (Silvey, Titterington & Torsney 1978), stopped when max_x d(x) <= p (1 + tolerance) (the
// Kiefer-Wolfowitz equivalence theorem) or after max_iterations. Weights sum to 1.
struct ApproximateDesign {
  Eigen::VectorXd weights;  // one per candidate
  double log_det = 0;       // ln |M(w)|, M(w) = sum_i w_i f_i f_i'
  double max_variance = 0;  // max_i f_i' M(w)^-1 f_i, p at the optimum
  int iterations = 0;
};
absl::StatusOr<ApproximateDesign> ApproximateDOptimum(const Eigen::MatrixXd& candidate_rows,
                                                      int max_iterations = 20000,
                                                      double tolerance = 1e-6);

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_OPTIMAL_DESIGN_H_
