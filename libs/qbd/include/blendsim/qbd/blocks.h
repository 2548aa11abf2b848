// Blocks: assigning a design's runs to b blocks, and a response-surface fit with a block
// effect (a categorical term).
//
// - A full two-level factorial (every point of {-1, +1}^k equally often, centre points allowed)
//   in b = 2^r blocks is blocked by confounding: r generator words are chosen so that every
//   effect confounded with blocks (the 2^r - 1 products of the generators) has the highest
//   possible order, and among those the fewest of the lowest order (2 blocks: the k-factor
//   interaction; 2^4 in 4 blocks: ABC, ABD -> CD; 2^6 in 8 blocks: ABCD, ABEF, ACE, the
//   arrangements of Montgomery's table of blocking arrangements up to relabelling). The search
//   over generator sets is exhaustive for small k and stops after 2,000,000 sets. A run's
//   block is given by the signs of the generator words; centre points go to the blocks in
//   turn.
// - Any other design: blocks of equal size (sizes differ by at most 1), runs exchanged in pairs
//   between blocks while det([X Z]'[X Z]) grows (X the model matrix, Z the block columns), from
//   the start "run i in block (i mod b) + 1": a D-optimal assignment for the given model
//   (Atkinson, Donev & Tobias 2007, ch. 15), deterministic.
// - The fit: block columns in sum-to-zero coding (block j: +1 in column j, block b: -1 in every
//   column). The block SS is sequential, the model is adjusted for blocks and each term's SS is
//   Type III in the full model; R^2 leaves the block SS out of the total,
//   R^2 = SS_model / (SS_model + SS_residual), as Design-Expert. Blocks get no F test.
//   PRESS uses the leverages of [X Z] and predicted R^2 = 1 - PRESS / (SS_model +
//   SS_residual), the same block-free total; adequate precision is the range of the fitted
//   values of [X Z] over sqrt(p' s^2 / n), p' = p + b - 1 columns (the mean of s^2 h_ii).
// Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_BLOCKS_H_
#define BLENDSIM_QBD_BLOCKS_H_

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/statusor.h"
#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

struct Blocking {
  int num_blocks = 1;
  std::vector<int> block;               // 1-based block of each run
  std::string method;                   // "confounding" or "d-optimal"
  std::vector<std::string> generators;  // confounding: e.g. {"ABC", "BCD"} (factors A, B, ...)
  std::vector<std::string> confounded;  // every effect confounded with blocks
  // Every model column is orthogonal to the block contrasts (Z' (X - mean X) = 0), so the
  // block effect leaves the model's estimates unchanged. Set by AssignBlocks.
  bool orthogonal = false;
};

// Confounding for a full 2^k factorial (with optional centre points); b = 2, 4, 8 or 16 and
// below 2^k. FailedPrecondition when the design is no full two-level factorial or every
// choice of generators confounds a main effect.
absl::StatusOr<Blocking> BlockTwoLevelFactorial(const Eigen::MatrixXd& coded, int num_blocks);

// The D-optimal exchange for any model matrix (N <= 512 runs; 2 <= b <= N / 2).
absl::StatusOr<Blocking> BlockDOptimal(const Eigen::MatrixXd& model_rows, int num_blocks);

// Confounding when the design is a full two-level factorial and b a power of two it allows,
// else the D-optimal exchange for `terms`; sets `orthogonal`.
absl::StatusOr<Blocking> AssignBlocks(const Eigen::MatrixXd& coded, const std::vector<Term>& terms,
                                      int num_blocks);

// N x (b - 1) sum-to-zero block columns.
Eigen::MatrixXd BlockColumns(const std::vector<int>& block, int num_blocks);

struct BlockedFit {
  std::vector<Term> terms;                   // terms[0] is the intercept
  std::vector<CoefficientRow> coefficients;  // one per term
  std::vector<double> block_effects;         // b of them, summing to 0
  // Block (sequential, b - 1 df, no test), Model (adjusted for blocks, p - 1 df), each
  // non-intercept term (Type III), Residual, Cor Total.
  std::vector<AnovaRow> anova;
  OlsFit ols;  // of [X Z]
  double mean = 0, std_dev = 0, r_squared = 0, adj_r_squared = 0;
  double press = 0, pred_r_squared = 0, adequate_precision = 0;  // press NaN where some h_ii = 1

  const AnovaRow* FindAnova(absl::string_view source) const;
  const CoefficientRow* FindCoefficient(absl::string_view term) const;
};

// y on `terms` at the coded points plus a block effect; blocks 1..b, each used.
absl::StatusOr<BlockedFit> FitBlockedResponseSurface(const Eigen::MatrixXd& coded,
                                                     const Eigen::VectorXd& y,
                                                     const std::vector<int>& block,
                                                     std::vector<Term> terms,
                                                     const FitOptions& options = {});

// Prediction at a coded point for the average block (every block column 0 in sum-to-zero
// coding, Design-Expert's prediction of a blocked design), intervals from t(residual df).
Prediction PredictBlocked(const BlockedFit& fit, const Eigen::VectorXd& coded_point,
                          double confidence = 0.95);

// The fitted surface of the average block as a ResponseSurfaceFit for the code that takes one
// (contour, surface and design-space figures): the model terms with their coefficients and the
// model block of the covariance of [X Z], the residual MS and df of the blocked fit, so that
// Predict(AverageBlockSurface(fit, c), x, c) is PredictBlocked(fit, x, c). The ANOVA, R^2 and
// per-run fields (fitted, residuals, leverage) are left empty: they belong to the blocked fit.
ResponseSurfaceFit AverageBlockSurface(const BlockedFit& fit, double confidence = 0.95);
// The fitted surface of block `block` (1-based, as FitBlockedResponseSurface numbers them): the
// average block's with the intercept shifted by the block's effect, b0 + z_g'c (z_g the block's
// sum-to-zero code row), and the covariance A C A' of the coefficients A theta (A = [I | e_0 z_g'],
// C that of [X Z]), so Predict gives the mean and intervals of a run in that block.
// InvalidArgument outside 1..b.
absl::StatusOr<ResponseSurfaceFit> BlockSurface(const BlockedFit& fit, int block,
                                                double confidence = 0.95);

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_BLOCKS_H_
