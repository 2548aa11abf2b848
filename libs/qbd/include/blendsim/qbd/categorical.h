// Categorical (qualitative) factors in a response-surface model, as Design-Expert and Minitab
// treat them.
//
// Conventions (docs/qbd.md "Categorical factors"):
// - Coding: a factor with L levels enters as L - 1 coordinates in effect ("sum to zero",
//   deviation) coding: level i < L - 1 (0-based) is the unit vector e_i, the last level is
//   (-1, ..., -1). Coefficient b_i is then level i's deviation from the mean over the levels
//   and the last level's deviation is -(b_1 + ... + b_{L-1}). This is Design-Expert's and
//   Minitab's coding; R's default (treatment / dummy coding) gives other coefficients for the
//   same fitted values. A numeric factor is one coordinate, coded -1..1 as everywhere.
// - Model terms are written over factors as for numeric factors (x1, x2, x1x2, x1^2x2). A
//   categorical factor appears with power 1 only (its square does not exist); a term
//   containing one stands for the products of its numeric part with every combination of the
//   categorical factors' coordinates: x1x2 with x2 of three levels A, B, C is the two columns
//   x1x2[A] and x1x2[B].
// - ANOVA: each term is tested as a whole, Type III (extra sum of squares): with C = (X'X)^-1
//   and G the term's columns, SS = b_G' (C_GG)^-1 b_G on |G| df, the increase of the residual
//   SS when those columns are dropped from the full model. For a one-column term this is the
//   b_j^2 / C_jj of FitResponseSurface.
// - At fixed levels of every categorical factor the model is a polynomial in the numeric
//   factors (LevelFit): Design-Expert's equation per level, and what optimisation and design
//   spaces work on.
// Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_CATEGORICAL_H_
#define BLENDSIM_QBD_CATEGORICAL_H_

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

inline constexpr int kMinCategoricalLevels = 2;
inline constexpr int kMaxCategoricalLevels = 10;
// Most level combinations LevelCombinations enumerates (the product of the level counts).
inline constexpr int kMaxLevelCombinations = 1000;

struct ModelFactor {
  std::string name;
  std::vector<std::string> levels = {};  // empty: numeric; else its level names, in code order
  bool IsCategorical() const { return !levels.empty(); }
};

// Where each factor's coordinates sit in the coordinate vector the fit sees.
struct FactorCoding {
  std::vector<ModelFactor> factors;
  std::vector<int> offset = {};         // first coordinate of factor j
  std::vector<int> numeric_index = {};  // index among the numeric factors; -1 for a categorical
  int num_coordinates = 0;
  int num_numeric = 0;
  bool HasCategorical() const { return num_numeric < static_cast<int>(factors.size()); }
};

// InvalidArgument naming factors[j].levels when a categorical factor has fewer than 2 or more
// than 10 levels, an empty or repeated level name.
absl::StatusOr<FactorCoding> MakeFactorCoding(std::vector<ModelFactor> factors);

// Effect code of 0-based `level` of a factor with `num_levels` levels (length num_levels - 1).
Eigen::VectorXd EffectCode(int num_levels, int level);

// 0-based index of `level` in factor's levels; InvalidArgument "<what>: level 'X' of <factor>
// is not one of A, B, C" otherwise.
absl::StatusOr<int> LevelIndex(const ModelFactor& factor, absl::string_view level,
                               absl::string_view what);

// A point per factor: the coded value of a numeric factor, the 0-based level index of a
// categorical one. Returns its coordinates (length num_coordinates).
Eigen::VectorXd ToCoordinates(const FactorCoding& coding, const Eigen::VectorXd& point);
// ToCoordinates of every row.
Eigen::MatrixXd DesignCoordinates(const FactorCoding& coding, const Eigen::MatrixXd& points);

// Every combination of the categorical factors' levels (one entry per categorical factor, in
// factor order; the first changes fastest). One empty combination without categoricals.
// InvalidArgument above kMaxLevelCombinations.
absl::StatusOr<std::vector<std::vector<int>>> LevelCombinations(const FactorCoding& coding);
// "material = A, supplier = P" (empty without categoricals).
std::string LevelCombinationText(const FactorCoding& coding, const std::vector<int>& levels);

// Crossed designs (docs/qbd.md "Categorical factors in designs"): `numeric` (runs x
// num_numeric, coded) crossed with every level combination, the numeric runs changing fastest:
// runs * combinations points per factor (the coded value of a numeric factor, the level index
// of a categorical one; ToCoordinates' input). Each level combination, hence each level of each
// factor, appears equally often. InvalidArgument for a column count other than num_numeric or
// more than kMaxLevelCombinations combinations.
absl::StatusOr<Eigen::MatrixXd> CrossWithLevels(const FactorCoding& coding,
                                                const Eigen::MatrixXd& numeric);

// A model over factors expanded into columns over coordinates.
struct CategoricalModel {
  FactorCoding coding;
  std::vector<Term> terms;                     // over factors; terms[0] the intercept
  std::vector<Term> columns = {};              // over coordinates; columns[0] the intercept
  std::vector<int> term_of_column = {};        // the index in `terms` of each column
  std::vector<std::string> column_names = {};  // "1", "x1", "x2[A]", "x1x2[A]", "x2x3[A][P]"
};

// InvalidArgument for a categorical factor with power > 1 (naming the term, the factor and
// its levels) or terms not over coding's factors.
absl::StatusOr<CategoricalModel> ExpandModel(const FactorCoding& coding, std::vector<Term> terms);

// The model matrix at points given per factor (rows: ToCoordinates' input).
Eigen::MatrixXd CategoricalModelMatrix(const CategoricalModel& model,
                                       const Eigen::MatrixXd& points);

// Column c's numeric monomial (powers over the num_numeric numeric factors) and its value's
// categorical factor at a level combination (the product of its categorical coordinates).
Term NumericPart(const CategoricalModel& model, int column);
double CategoricalPart(const CategoricalModel& model, int column, const std::vector<int>& levels);

// Least squares on the coordinates (rows: runs; ToCoordinates of the design). The result is a
// ResponseSurfaceFit over the coordinates (its `terms` are model.columns, so Predict and
// PredictMean take a coordinate point) whose coefficient rows are named by column_names and
// whose ANOVA has one row per model term with its columns' df (Type III, tested as a whole).
absl::StatusOr<ResponseSurfaceFit> FitCategorical(const CategoricalModel& model,
                                                  const Eigen::MatrixXd& coordinates,
                                                  const Eigen::VectorXd& y,
                                                  const FitOptions& options = {});

// The fit at fixed levels of every categorical factor (`levels`, one per categorical factor in
// factor order) as a polynomial in the numeric factors: with f(x) = A g(x), g the distinct
// numeric monomials of the model (intercept first, in the order the columns bring them), its
// terms are g over the coding's numeric factors (num_factors = num_numeric), its coefficients
// A'b and (X'X)^-1 becomes A'(X'X)^-1 A, so Predict and PredictMean at a numeric coded point
// give exactly the full fit's prediction at that point and levels; its coefficient rows are
// recomputed from these and named by the factors' numbers in the whole model (x2, not x1, for
// the second factor when the first is categorical; "1" the constant). Statistics, ANOVA, residuals
// and leverages stay the full fit's.
ResponseSurfaceFit LevelFit(const CategoricalModel& model, const ResponseSurfaceFit& fit,
                            const std::vector<int>& levels);

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_CATEGORICAL_H_
