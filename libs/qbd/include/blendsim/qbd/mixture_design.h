// Mixture designs and Scheffé models (Cornell, "Experiments with Mixtures", 3rd ed., 2002).
//
// - Components are fractions of the mixture (sum 1) with bounds 0 <= L_i < U_i <= 1. Designs
//   are built in L-pseudocomponents x'_i = (x_i - L_i) / (1 - sum L) (Cornell sec. 4.2), which
//   span the whole simplex; actual fractions are x_i = L_i + (1 - sum L) x'_i. Bounds are first
//   tightened to the implied ones (L_i >= 1 - sum_{j != i} U_j, U_i <= 1 - sum_{j != i} L_j);
//   an upper bound that still cuts the L-simplex (U_i < L_i + 1 - sum L) makes the region
//   no simplex, and is refused (choose a D-optimal design on its candidates instead).
// - Simplex lattice {q, m}: every point with coordinates in {0, 1/m, ..., 1}, C(q + m - 1, m)
//   points; simplex centroid: the 2^q - 1 centroids of the non-empty component subsets.
//   Optional overall centroid and axial check blends halfway between the centroid and each
//   vertex, x_i = (q + 1) / (2q), x_j = 1 / (2q) (Design-Expert's check blends).
// - Process factors: each mixture point is run at every point of a full 2^r factorial in the
//   coded process factors (-1, +1), first process factor fastest.
// - Scheffé models have no intercept (sum x_i = 1 carries it). As Cornell and Design-Expert,
//   R^2 uses the corrected total sum of squares and the model has p - 1 df: the fit is done in
//   the equivalent intercept form (x_q replaced by 1) by FitResponseSurface, and the Scheffé
//   coefficients and their covariance are transformed back (mixexp's MixModel does the same).
// Pure functions; thread-safe.
#ifndef BLENDSIM_QBD_MIXTURE_DESIGN_H_
#define BLENDSIM_QBD_MIXTURE_DESIGN_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "blendsim/qbd/response_surface.h"

namespace blendsim::qbd {

struct MixtureComponent {
  std::string name;
  double lower = 0;  // fraction of the mixture, [0, 1)
  double upper = 1;  // fraction, (lower, 1]
};

// Implied bounds and the pseudocomponent scale of a set of components.
struct PseudoComponents {
  std::vector<double> lower;  // implied lower bounds L_i
  std::vector<double> upper;  // implied upper bounds U_i
  double range = 1;           // 1 - sum L_i, > 0
};

// The bounds checked and tightened to the implied ones (the region need not be a simplex):
// InvalidArgument naming components[i].lower/upper for a bound outside [0, 1] or lower >= upper,
// and for sum L >= 1 or sum U < 1.
absl::StatusOr<PseudoComponents> ImpliedBounds(const std::vector<MixtureComponent>& components);
// ImpliedBounds, and InvalidArgument naming components[i].upper for an upper bound that cuts
// the L-simplex (the region is then no simplex).
absl::StatusOr<PseudoComponents> LPseudoComponents(const std::vector<MixtureComponent>& components);
// x = L + range x' row by row, and back.
Eigen::MatrixXd PseudoToActual(const Eigen::MatrixXd& pseudo, const PseudoComponents& pc);
Eigen::MatrixXd ActualToPseudo(const Eigen::MatrixXd& actual, const PseudoComponents& pc);

enum class MixturePointType {
  kVertex,        // one pseudocomponent
  kBlend,         // 2 .. q - 1 pseudocomponents (edges, faces)
  kCentroid,      // every pseudocomponent equal (the overall centroid)
  kInterior,      // every pseudocomponent present, unequal (lattice points with m > q)
  kAxialCheck,    // check blend halfway between the centroid and a vertex
  kEdgeCentroid,  // midpoint of an edge of an extreme-vertices region
  kFaceCentroid,  // centroid of a 2- (or higher-) dimensional face of that region
};
const char* MixturePointTypeName(MixturePointType type);

struct MixtureDesign {
  Eigen::MatrixXd pseudo;   // runs x q, L-pseudocomponents, rows sum to 1
  Eigen::MatrixXd actual;   // runs x q, component fractions
  Eigen::MatrixXd process;  // runs x r, coded process factors; r may be 0
  std::vector<MixturePointType> point_type;
  std::vector<int> mixture_point;  // 1-based index of the mixture blend of each run
  int num_runs() const { return static_cast<int>(pseudo.rows()); }
  int num_components() const { return static_cast<int>(pseudo.cols()); }
  int num_process_factors() const { return static_cast<int>(process.cols()); }
  // [pseudo | process], the coordinates Scheffé model terms are evaluated on.
  Eigen::MatrixXd ModelCoordinates() const;
};

struct MixtureOptions {
  std::vector<MixtureComponent> components;  // q = 2..12
  bool add_centroid = false;                 // the overall centroid, if the design lacks it
  bool axial_check_points = false;           // q check blends
  int process_factors = 0;                   // r = 0..5
};

// {q, m} simplex lattice, m = 1..10, at most 100,000 runs. Points in lexicographic order of
// (x'_1, ..., x'_q) descending, then the centroid and check blends.
absl::StatusOr<MixtureDesign> SimplexLattice(int degree, const MixtureOptions& options);
// Simplex centroid: the q vertices, the C(q, 2) binary blends, ..., the overall centroid.
absl::StatusOr<MixtureDesign> SimplexCentroid(const MixtureOptions& options);

// Extreme vertices (McLean & Anderson, Technometrics 8 (1966) 447) of the region
// L_i <= x_i <= U_i, sum x = 1, which need not be a simplex. Bounds are checked and tightened as
// for LPseudoComponents (InvalidArgument naming components[i].lower/upper, or the sum of the
// lower or upper bounds), but an upper bound may cut the L-simplex. Vertices: for each
// component i in turn left free and every combination of the others at an implied lower or
// upper bound (the first other component fastest, lower first), x_i = 1 - the rest, kept when
// it lies in [L_i, U_i] and is new (1e-9). With `edge_centroids`, the midpoint of each pair of
// vertices sharing q - 2 active bounds (an edge), pairs in vertex order. With
// `max_face_dimension` m in [2, q - 2], the face centroids of Snee & Marquardt (Technometrics 16
// (1974) 399; Snee, Technometrics 21 (1979) 563): for each dimension d = 2..m, each face of
// dimension d is where q - 1 - d components sit at one of their bounds (components in
// lexicographic order, each lower before upper); its vertices are those with these bounds
// active, kept when their affine span has dimension d and the vertex set is new; the point is
// their mean. 0 or 1: none; m > q - 2 is InvalidArgument (the (q - 1)-face is the region, whose
// centroid options.add_centroid adds: the mean of the vertices, McLean & Anderson's overall
// centroid). pseudo holds L-pseudocomponents (they span only part of the simplex here); check
// blends are refused.
absl::StatusOr<MixtureDesign> ExtremeVertices(const MixtureOptions& options,
                                              bool edge_centroids = false,
                                              int max_face_dimension = 0);

enum class ScheffeOrder { kLinear, kQuadratic, kSpecialCubic };
// "linear", "quadratic" or "special-cubic" (also "specialcubic", "special_cubic"); the full
// cubic ("cubic") is not provided and is refused.
absl::StatusOr<ScheffeOrder> ParseScheffeOrder(absl::string_view name);

// Terms over q components followed by r process factors (powers of length q + r), no
// intercept: sum b_i x_i [+ sum b_ij x_i x_j [+ sum b_ijk x_i x_j x_k]], and with r > 0 every
// such term also crossed with each process factor (the Scheffé model times 1 + z_1 + ... +
// z_r; Cornell 2002 sec. 7, mixexp model 5 with a linear process part).
std::vector<Term> ScheffeModel(int num_components, ScheffeOrder order, int process_factors = 0);
// "x1", "x1x2", "x1x2x3", "x1z1" (components x1..xq, process factors z1..zr).
std::string MixtureTermName(const Term& term, int num_components);

struct MixtureFit {
  int num_components = 0;
  std::vector<Term> terms;                   // the Scheffé terms, as given
  std::vector<CoefficientRow> coefficients;  // one per term; t, p NaN for linear blending
  // Model (p - 1 df), Linear Mixture (q - 1 df: b_1 = ... = b_q), one row per process factor
  // crossed with the linear blending (q df), each other term (Type III, 1 df), Residual,
  // [Lack of Fit, Pure Error], Cor Total.
  std::vector<AnovaRow> anova;
  Eigen::MatrixXd unscaled_covariance;  // of the Scheffé coefficients
  ResponseSurfaceFit intercept_form;    // the fit that was computed
  double mean = 0, std_dev = 0, r_squared = 0, adj_r_squared = 0;
  double press = 0, pred_r_squared = 0, adequate_precision = 0;

  const CoefficientRow* FindCoefficient(absl::string_view term) const;
  const AnovaRow* FindAnova(absl::string_view source) const;
};

// Fits y on Scheffé `terms` at `coordinates` (runs x (q + r): pseudocomponents, then coded
// process factors). Every term has component order >= 1; for each process monomial g (1
// included) that multiplies a linear blending term x_i g, all of x_1 g .. x_q g are present, and
// the x_i alone are. InvalidArgument otherwise; FailedPrecondition when the design cannot
// estimate the model.
absl::StatusOr<MixtureFit> FitMixture(const Eigen::MatrixXd& coordinates, const Eigen::VectorXd& y,
                                      std::vector<Term> terms, int num_components,
                                      const FitOptions& options = {});

// Prediction at one point of [pseudo | process] coordinates.
double PredictMixture(const MixtureFit& fit, const Eigen::VectorXd& coordinates);

// One term of a mixture polynomial: powers over q components then r coded process factors.
struct MixtureMonomial {
  Term term = {};
  double coefficient = 0;
};
// The Scheffé polynomial sum_t b_t t(x', z) in L-pseudocomponents rewritten in the actual
// component fractions x (Design-Expert's "equation in terms of actual components"): each
// x'_i = (x_i - L_i) / R (R = 1 - sum L) is expanded binomially, like monomials are summed, and
// every monomial free of components (a constant c, or c g for a process monomial g) is multiplied
// by sum_i x_i = 1, so the result has no intercept again. A product of distinct components
// expands into products of subsets of them, so a linear, quadratic or special-cubic model stays
// one (a term the model lacks may appear, e.g. x1 from x1x2 alone). Both forms are the same
// function on the region. Process factors stay coded. With `total` > 0 the components are
// amounts a = total x (original units): a monomial of component degree m is divided by
// total^m. Order: by process part (order, then z1 before z2), then component order, then
// lexicographic with x1 first, as ScheffeModel.
std::vector<MixtureMonomial> ActualComponentEquation(const std::vector<Term>& terms,
                                                     const Eigen::VectorXd& coefficients,
                                                     int num_components, const PseudoComponents& pc,
                                                     double total = 1);
// sum c_t t(point) at a point of [components | coded process factors].
double EvaluateMonomials(const std::vector<MixtureMonomial>& monomials,
                         const Eigen::VectorXd& point);

// The mixture region for design evaluation (design_evaluation.h), in pseudocomponents and
// coded process factors: `region` the {q, 4} lattice with the centroid crossed with the 3^r
// process grid; `quadrature` cell midpoints of a grid on the simplex (first q - 1 coordinates,
// uniform) crossed with midpoints on [-1, 1]^r; `moments` the exact E[f f'] for x' uniform on
// the simplex (Dirichlet(1, ..., 1): E[prod x_i^a_i] = (q - 1)! prod a_i! / (q - 1 + sum a)!)
// and z uniform on the cube. SampledMixtureRegion fills the sampling fields.
struct MixtureRegion {
  Eigen::MatrixXd region;
  Eigen::MatrixXd quadrature;
  Eigen::MatrixXd moments;
  int draws = 0;          // uniform draws of the quadrature; 0 for the exact simplex region
  uint64_t seed = 0;      // their seed
  std::string method;     // how they were drawn (MixtureSample::method)
  double acceptance = 0;  // of the rejection sampler, in (0, 1]; 0 for hit-and-run
};
absl::StatusOr<MixtureRegion> MixtureEvaluationRegion(const std::vector<Term>& terms,
                                                      int num_components, int process_factors);

// Uniform draws on the constrained mixture region {x : L_i <= x_i <= U_i, sum x = 1} (the
// implied bounds of `components`, ImpliedBounds), in actual fractions. Rejection from the
// uniform distribution on the L-simplex (x' = E / sum E, E_i standard exponential: Dirichlet(1,
// ..., 1)), which given acceptance is uniform on the region; when fewer than `draws` are
// accepted within 100 `draws` proposals (acceptance below 1 %), hit-and-run instead (Smith,
// Operations Research 32 (1984) 1296): from the mean of the extreme vertices, a direction
// uniform in the plane sum d = 0 (projected normals) and a point uniform on the chord inside
// the bounds, each q-th step kept after 100 q burn-in steps (uniform in the limit; successive
// draws are correlated). Random stream (seed, 0) of MakeRng. draws in [100, 1,000,000].
struct MixtureSample {
  Eigen::MatrixXd fractions;  // draws x q
  std::string method;         // "rejection from the L-simplex" or "hit-and-run"
  long proposals = 0;         // rejection proposals made (0 for hit-and-run)
  double acceptance = 0;      // accepted / proposals (0 for hit-and-run)
};
absl::StatusOr<MixtureSample> SampleMixtureRegion(const std::vector<MixtureComponent>& components,
                                                  int draws, uint64_t seed);

// The evaluation region of the constrained mixture region (bounds that may cut the simplex,
// extreme-vertices designs), in L-pseudocomponents and coded process factors: `quadrature` the
// SampleMixtureRegion draws, each with z uniform on [-1, 1]^r from the same stream; `moments`
// the mean of f f' over them (Monte Carlo); `region` the extreme vertices, edge centroids,
// 2-face centroids and overall centroid crossed with the 3^r process grid, then the draws.
absl::StatusOr<MixtureRegion> SampledMixtureRegion(const std::vector<Term>& terms,
                                                   const std::vector<MixtureComponent>& components,
                                                   int process_factors, int draws, uint64_t seed);

}  // namespace blendsim::qbd

#endif  // BLENDSIM_QBD_MIXTURE_DESIGN_H_
