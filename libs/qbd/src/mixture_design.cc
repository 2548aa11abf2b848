#include "blendsim/qbd/mixture_design.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/random.h"
#include "blendsim/qbd/regression.h"

namespace blendsim::qbd {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxMixtureRuns = 100000;

std::string ComponentLabel(const std::vector<MixtureComponent>& c, size_t i) {
  return c[i].name.empty() ? absl::StrCat("components[", i, "]")
                           : absl::StrCat("components[", i, "] (", c[i].name, ")");
}

MixturePointType Classify(const Eigen::VectorXd& x) {
  const int q = static_cast<int>(x.size());
  int present = 0;
  for (int i = 0; i < q; ++i) present += x(i) > 1e-12 ? 1 : 0;
  if (present == 1) return MixturePointType::kVertex;
  if (present < q) return MixturePointType::kBlend;
  return (x.maxCoeff() - x.minCoeff()) < 1e-12 ? MixturePointType::kCentroid
                                               : MixturePointType::kInterior;
}

// Compositions of m into q parts, first part descending (lexicographic, largest first).
void Compositions(int q, int m, std::vector<int>* current, std::vector<std::vector<int>>* out) {
  const int i = static_cast<int>(current->size());
  if (i == q - 1) {
    current->push_back(m);
    out->push_back(*current);
    current->pop_back();
    return;
  }
  for (int v = m; v >= 0; --v) {
    current->push_back(v);
    Compositions(q, m - v, current, out);
    current->pop_back();
  }
}

struct Blends {
  std::vector<Eigen::VectorXd> points;
  std::vector<MixturePointType> types;
};

bool Contains(const Blends& b, const Eigen::VectorXd& x) {
  return std::any_of(b.points.begin(), b.points.end(), [&](const Eigen::VectorXd& y) {
    return (y - x).cwiseAbs().maxCoeff() < 1e-12;
  });
}

absl::StatusOr<MixtureDesign> Build(Blends blends, const MixtureOptions& o,
                                    const PseudoComponents& pc) {
  const int q = static_cast<int>(o.components.size());
  const Eigen::VectorXd centroid = Eigen::VectorXd::Constant(q, 1.0 / q);
  if (o.add_centroid && !Contains(blends, centroid)) {
    blends.points.push_back(centroid);
    blends.types.push_back(MixturePointType::kCentroid);
  }
  if (o.axial_check_points) {
    for (int i = 0; i < q; ++i) {
      Eigen::VectorXd x = Eigen::VectorXd::Constant(q, 1.0 / (2.0 * q));
      x(i) = (q + 1.0) / (2.0 * q);
      blends.points.push_back(x);
      blends.types.push_back(MixturePointType::kAxialCheck);
    }
  }
  const int r = o.process_factors;
  Eigen::MatrixXd process(1, 0);
  if (r > 0) {
    BLENDSIM_ASSIGN_OR_RETURN(Design f, FullFactorial(std::vector<int>(r, 2)));
    process = f.coded;
  }
  const long runs = static_cast<long>(blends.points.size()) * process.rows();
  if (runs > kMaxMixtureRuns) {
    return absl::InvalidArgumentError(
        absl::StrCat("mixture design: ", runs, " runs, at most ", kMaxMixtureRuns));
  }
  MixtureDesign d;
  d.pseudo.resize(runs, q);
  d.process.resize(runs, r);
  long row = 0;
  for (size_t b = 0; b < blends.points.size(); ++b) {
    for (Eigen::Index z = 0; z < process.rows(); ++z, ++row) {
      d.pseudo.row(row) = blends.points[b].transpose();
      if (r > 0) d.process.row(row) = process.row(z);
      d.point_type.push_back(blends.types[b]);
      d.mixture_point.push_back(static_cast<int>(b) + 1);
    }
  }
  d.actual = PseudoToActual(d.pseudo, pc);
  return d;
}

absl::Status ValidateMixtureOptions(const MixtureOptions& o) {
  const int q = static_cast<int>(o.components.size());
  if (q < 2 || q > 12) {
    return absl::InvalidArgumentError(absl::StrCat("a mixture needs 2..12 components, got ", q));
  }
  if (o.process_factors < 0 || o.process_factors > 5) {
    return absl::InvalidArgumentError(
        absl::StrCat("process factors must be in [0, 5], got ", o.process_factors));
  }
  return absl::OkStatus();
}

AnovaRow Test(std::string source, double ss, int df, double ms_error, int df_error) {
  AnovaRow row{std::move(source), ss, df, df > 0 ? ss / df : kNaN, kNaN, kNaN};
  if (df > 0 && df_error > 0 && ms_error > 0) {
    row.f_value = row.mean_square / ms_error;
    row.p_value = FisherFUpperP(row.f_value, df, df_error);
  }
  return row;
}

int ComponentOrder(const Term& t, int q) {
  return std::accumulate(t.powers.begin(), t.powers.begin() + q, 0);
}

// The process part of a term (its component powers zeroed).
Term ProcessPart(const Term& t, int q) {
  Term g = t;
  std::fill(g.powers.begin(), g.powers.begin() + q, 0);
  return g;
}

// Index of the single component of a linear blending term.
int LinearComponent(const Term& t, int q) {
  for (int i = 0; i < q; ++i) {
    if (t.powers[i] == 1) return i;
  }
  return -1;
}

double LogFactorial(int n) { return std::lgamma(n + 1.0); }

// E[prod x_i^a_i] for x uniform on the simplex with q components (Dirichlet(1, ..., 1)).
double SimplexMoment(const std::vector<int>& a, int q) {
  int total = 0;
  double log_m = LogFactorial(q - 1);
  for (int i = 0; i < q; ++i) {
    log_m += LogFactorial(a[i]);
    total += a[i];
  }
  return std::exp(log_m - LogFactorial(q - 1 + total));
}

}  // namespace

absl::StatusOr<PseudoComponents> ImpliedBounds(const std::vector<MixtureComponent>& components) {
  const size_t q = components.size();
  if (q < 2 || q > 12) {
    return absl::InvalidArgumentError(absl::StrCat("a mixture needs 2..12 components, got ", q));
  }
  double sum_lower = 0, sum_upper = 0;
  for (size_t i = 0; i < q; ++i) {
    const MixtureComponent& c = components[i];
    if (!(c.lower >= 0 && c.lower < 1)) {
      return absl::InvalidArgumentError(
          absl::StrCat(ComponentLabel(components, i), ".lower must be in [0, 1), got ", c.lower));
    }
    if (!(c.upper > c.lower && c.upper <= 1)) {
      return absl::InvalidArgumentError(absl::StrCat(
          ComponentLabel(components, i), ".upper must be in (", c.lower, ", 1], got ", c.upper));
    }
    sum_lower += c.lower;
    sum_upper += c.upper;
  }
  if (sum_lower >= 1 - 1e-12) {
    return absl::InvalidArgumentError(absl::StrCat("the lower bounds of the components sum to ",
                                                   sum_lower, "; they must sum to < 1"));
  }
  if (sum_upper < 1 - 1e-12) {
    return absl::InvalidArgumentError(absl::StrCat("the upper bounds of the components sum to ",
                                                   sum_upper, " < 1: no mixture meets them"));
  }
  PseudoComponents pc;
  for (size_t i = 0; i < q; ++i) {
    pc.lower.push_back(std::max(components[i].lower, 1.0 - (sum_upper - components[i].upper)));
  }
  const double implied_sum = std::accumulate(pc.lower.begin(), pc.lower.end(), 0.0);
  pc.range = 1.0 - implied_sum;
  if (!(pc.range > 1e-9)) {
    return absl::InvalidArgumentError(
        "the component bounds leave a single mixture (the implied lower bounds sum to 1)");
  }
  for (size_t i = 0; i < q; ++i) {
    pc.upper.push_back(std::min(components[i].upper, pc.lower[i] + pc.range));
  }
  return pc;
}

absl::StatusOr<PseudoComponents> LPseudoComponents(
    const std::vector<MixtureComponent>& components) {
  BLENDSIM_ASSIGN_OR_RETURN(PseudoComponents pc, ImpliedBounds(components));
  for (size_t i = 0; i < components.size(); ++i) {
    if (components[i].upper < pc.lower[i] + pc.range - 1e-12) {
      return absl::InvalidArgumentError(absl::StrCat(
          ComponentLabel(components, i), ".upper = ", components[i].upper,
          " cuts the L-pseudocomponent simplex (it is below L + 1 - sum L = ",
          pc.lower[i] + pc.range,
          "): the constrained region is not a simplex, which simplex designs need; widen the "
          "upper bound or raise the lower bounds"));
    }
  }
  return pc;
}

Eigen::MatrixXd PseudoToActual(const Eigen::MatrixXd& pseudo, const PseudoComponents& pc) {
  Eigen::MatrixXd actual = pseudo * pc.range;
  for (Eigen::Index j = 0; j < actual.cols(); ++j) actual.col(j).array() += pc.lower[j];
  return actual;
}

Eigen::MatrixXd ActualToPseudo(const Eigen::MatrixXd& actual, const PseudoComponents& pc) {
  Eigen::MatrixXd pseudo = actual;
  for (Eigen::Index j = 0; j < pseudo.cols(); ++j) pseudo.col(j).array() -= pc.lower[j];
  return pseudo / pc.range;
}

const char* MixturePointTypeName(MixturePointType type) {
  switch (type) {
    case MixturePointType::kVertex:
      return "vertex";
    case MixturePointType::kBlend:
      return "blend";
    case MixturePointType::kCentroid:
      return "centroid";
    case MixturePointType::kInterior:
      return "interior";
    case MixturePointType::kAxialCheck:
      return "check";
    case MixturePointType::kEdgeCentroid:
      return "edge";
    case MixturePointType::kFaceCentroid:
      return "face";
  }
  return "?";
}

Eigen::MatrixXd MixtureDesign::ModelCoordinates() const {
  Eigen::MatrixXd x(pseudo.rows(), pseudo.cols() + process.cols());
  x << pseudo, process;
  return x;
}

absl::StatusOr<MixtureDesign> SimplexLattice(int degree, const MixtureOptions& options) {
  BLENDSIM_RETURN_IF_ERROR(ValidateMixtureOptions(options));
  if (degree < 1 || degree > 10) {
    return absl::InvalidArgumentError(absl::StrCat("--degree must be in [1, 10], got ", degree));
  }
  BLENDSIM_ASSIGN_OR_RETURN(PseudoComponents pc, LPseudoComponents(options.components));
  const int q = static_cast<int>(options.components.size());
  // C(q + m - 1, m) points.
  double count = 1;
  for (int i = 1; i <= degree; ++i) count = count * (q - 1 + i) / i;
  if (count > kMaxMixtureRuns) {
    return absl::InvalidArgumentError(absl::StrCat("a {", q, ", ", degree, "} lattice has ", count,
                                                   " points, at most ", kMaxMixtureRuns));
  }
  std::vector<std::vector<int>> parts;
  std::vector<int> current;
  Compositions(q, degree, &current, &parts);
  Blends blends;
  for (const std::vector<int>& c : parts) {
    Eigen::VectorXd x(q);
    for (int i = 0; i < q; ++i) x(i) = static_cast<double>(c[i]) / degree;
    blends.points.push_back(x);
    blends.types.push_back(Classify(x));
  }
  return Build(std::move(blends), options, pc);
}

absl::StatusOr<MixtureDesign> SimplexCentroid(const MixtureOptions& options) {
  BLENDSIM_RETURN_IF_ERROR(ValidateMixtureOptions(options));
  BLENDSIM_ASSIGN_OR_RETURN(PseudoComponents pc, LPseudoComponents(options.components));
  const int q = static_cast<int>(options.components.size());
  // Subsets by size (vertices, binary blends, ...), each size in lexicographic order.
  Blends blends;
  for (int size = 1; size <= q; ++size) {
    std::vector<int> mask(q, 0);
    std::fill(mask.begin(), mask.begin() + size, 1);
    do {
      Eigen::VectorXd x(q);
      for (int i = 0; i < q; ++i) x(i) = mask[i] ? 1.0 / size : 0.0;
      blends.points.push_back(x);
      blends.types.push_back(Classify(x));
    } while (std::prev_permutation(mask.begin(), mask.end()));
  }
  return Build(std::move(blends), options, pc);
}

absl::StatusOr<MixtureDesign> ExtremeVertices(const MixtureOptions& options, bool edge_centroids,
                                              int max_face_dimension) {
  BLENDSIM_RETURN_IF_ERROR(ValidateMixtureOptions(options));
  const int num_components = static_cast<int>(options.components.size());
  if (max_face_dimension > 1 && max_face_dimension > num_components - 2) {
    return absl::InvalidArgumentError(absl::StrCat(
        "face centroids of dimension 2..", max_face_dimension, " need at least ",
        max_face_dimension + 2, " components, got ", num_components,
        " (the faces of a mixture region of q components have dimension <= q - 2 below the "
        "region itself; its centroid is --centroid)"));
  }
  if (options.axial_check_points) {
    return absl::InvalidArgumentError(
        "check blends are defined on a simplex; extreme vertices take edge centroids and the "
        "overall centroid instead");
  }
  BLENDSIM_ASSIGN_OR_RETURN(PseudoComponents pc, ImpliedBounds(options.components));
  const int q = static_cast<int>(options.components.size());
  constexpr double kTolerance = 1e-9;
  // McLean & Anderson (1966): component i free, every other one at its lower or upper bound
  // (the k-th other component at its upper bound when bit k of the mask is set), x_i = 1 - the
  // rest; kept when L_i <= x_i <= U_i and not found already.
  std::vector<Eigen::VectorXd> vertices;
  for (int i = 0; i < q; ++i) {
    for (int mask = 0; mask < (1 << (q - 1)); ++mask) {
      Eigen::VectorXd x(q);
      int k = 0;
      for (int j = 0; j < q; ++j) {
        if (j == i) continue;
        x(j) = (mask >> k++) & 1 ? pc.upper[j] : pc.lower[j];
      }
      x(i) = 0;
      const double free = 1.0 - x.sum();
      if (free < pc.lower[i] - kTolerance || free > pc.upper[i] + kTolerance) continue;
      x(i) = std::clamp(free, pc.lower[i], pc.upper[i]);
      const bool known = std::any_of(vertices.begin(), vertices.end(), [&](const auto& v) {
        return (v - x).cwiseAbs().maxCoeff() < kTolerance;
      });
      if (!known) vertices.push_back(x);
    }
  }
  Blends blends;
  auto add = [&](const Eigen::VectorXd& actual, MixturePointType type) {
    Eigen::VectorXd x = (actual - Eigen::Map<const Eigen::VectorXd>(pc.lower.data(), q)) / pc.range;
    if (Contains(blends, x)) return;
    blends.points.push_back(x);
    blends.types.push_back(type);
  };
  for (const Eigen::VectorXd& v : vertices) add(v, MixturePointType::kVertex);
  // Bit 2j: x_j at its lower bound, bit 2j + 1: at its upper bound.
  std::vector<uint32_t> active;
  for (const Eigen::VectorXd& v : vertices) {
    uint32_t bits = 0;
    for (int j = 0; j < q; ++j) {
      if (std::abs(v(j) - pc.lower[j]) < kTolerance) bits |= 1u << (2 * j);
      if (std::abs(v(j) - pc.upper[j]) < kTolerance) bits |= 1u << (2 * j + 1);
    }
    active.push_back(bits);
  }
  if (edge_centroids) {
    // The bounds of different components are independent of each other and of sum x = 1, so
    // the points meeting q - 2 of them form a face of dimension <= 1: two vertices sharing
    // q - 2 active bounds are the two ends of an edge, whatever the degeneracy.
    for (size_t a = 0; a < vertices.size(); ++a) {
      for (size_t b = a + 1; b < vertices.size(); ++b) {
        if (std::popcount(active[a] & active[b]) >= q - 2) {
          add((vertices[a] + vertices[b]) / 2, MixturePointType::kEdgeCentroid);
        }
      }
    }
  }
  // Faces of dimension d: q - 1 - d components at a bound each; the face is the hull of the
  // vertices with those bounds active, when its affine span has dimension d.
  std::vector<std::vector<size_t>> faces_seen;
  for (int d = 2; d <= max_face_dimension; ++d) {
    const int fixed = q - 1 - d;
    std::vector<int> mask(q, 0);
    std::fill(mask.begin(), mask.begin() + fixed, 1);
    do {
      std::vector<int> chosen;
      for (int j = 0; j < q; ++j) {
        if (mask[j]) chosen.push_back(j);
      }
      for (uint32_t side = 0; side < (1u << fixed); ++side) {
        uint32_t bounds = 0;
        for (int k = 0; k < fixed; ++k) bounds |= 1u << (2 * chosen[k] + ((side >> k) & 1));
        std::vector<size_t> members;
        for (size_t v = 0; v < vertices.size(); ++v) {
          if ((active[v] & bounds) == bounds) members.push_back(v);
        }
        if (static_cast<int>(members.size()) < d + 1) continue;
        Eigen::MatrixXd span(q, members.size() - 1);
        for (size_t m = 1; m < members.size(); ++m) {
          span.col(m - 1) = vertices[members[m]] - vertices[members[0]];
        }
        Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(span);
        qr.setThreshold(1e-9);
        if (qr.rank() != d) continue;
        if (std::find(faces_seen.begin(), faces_seen.end(), members) != faces_seen.end()) continue;
        faces_seen.push_back(members);
        Eigen::VectorXd centroid = Eigen::VectorXd::Zero(q);
        for (size_t v : members) centroid += vertices[v];
        add(centroid / static_cast<double>(members.size()), MixturePointType::kFaceCentroid);
      }
    } while (std::prev_permutation(mask.begin(), mask.end()));
  }
  if (options.add_centroid) {
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(q);
    for (const Eigen::VectorXd& v : vertices) mean += v;
    add(mean / static_cast<double>(vertices.size()), MixturePointType::kCentroid);
  }
  MixtureOptions build = options;
  build.add_centroid = false;
  return Build(std::move(blends), build, pc);
}

absl::StatusOr<ScheffeOrder> ParseScheffeOrder(absl::string_view name) {
  const std::string n = absl::AsciiStrToLower(name);
  if (n == "linear") return ScheffeOrder::kLinear;
  if (n == "quadratic") return ScheffeOrder::kQuadratic;
  if (n == "special-cubic" || n == "specialcubic" || n == "special_cubic") {
    return ScheffeOrder::kSpecialCubic;
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "--model for a mixture must be linear, quadratic or special-cubic, got '", name, "'"));
}

std::vector<Term> ScheffeModel(int num_components, ScheffeOrder order, int process_factors) {
  const int q = num_components;
  const int width = q + process_factors;
  std::vector<Term> base;
  auto term = [&](std::initializer_list<int> components) {
    Term t{std::vector<int>(width, 0)};
    for (int c : components) t.powers[c] = 1;
    base.push_back(t);
  };
  for (int i = 0; i < q; ++i) term({i});
  if (order != ScheffeOrder::kLinear) {
    for (int i = 0; i < q; ++i) {
      for (int j = i + 1; j < q; ++j) term({i, j});
    }
  }
  if (order == ScheffeOrder::kSpecialCubic) {
    for (int i = 0; i < q; ++i) {
      for (int j = i + 1; j < q; ++j) {
        for (int k = j + 1; k < q; ++k) term({i, j, k});
      }
    }
  }
  std::vector<Term> terms = base;
  for (int z = 0; z < process_factors; ++z) {
    for (Term t : base) {
      t.powers[q + z] = 1;
      terms.push_back(t);
    }
  }
  return terms;
}

std::string MixtureTermName(const Term& term, int num_components) {
  std::string name;
  for (size_t j = 0; j < term.powers.size(); ++j) {
    if (term.powers[j] == 0) continue;
    const bool component = static_cast<int>(j) < num_components;
    absl::StrAppend(&name, component ? "x" : "z", component ? j + 1 : j + 1 - num_components);
    if (term.powers[j] > 1) absl::StrAppend(&name, "^", term.powers[j]);
  }
  return name.empty() ? "1" : name;
}

const CoefficientRow* MixtureFit::FindCoefficient(absl::string_view term) const {
  for (const CoefficientRow& row : coefficients) {
    if (row.term == term) return &row;
  }
  return nullptr;
}

const AnovaRow* MixtureFit::FindAnova(absl::string_view source) const {
  for (const AnovaRow& row : anova) {
    if (row.source == source) return &row;
  }
  return nullptr;
}

absl::StatusOr<MixtureFit> FitMixture(const Eigen::MatrixXd& coordinates, const Eigen::VectorXd& y,
                                      std::vector<Term> terms, int num_components,
                                      const FitOptions& options) {
  const int q = num_components;
  const int width = static_cast<int>(coordinates.cols());
  if (q < 2 || q > width) {
    return absl::InvalidArgumentError(
        absl::StrCat("mixture fit: ", q, " components for ", width, " coordinate columns"));
  }
  if (terms.empty()) return absl::InvalidArgumentError("mixture fit: no model terms");
  // Linear blending terms grouped by their process part g: group[g][i] = index of x_i g.
  std::map<std::vector<int>, std::vector<int>> groups;
  for (size_t t = 0; t < terms.size(); ++t) {
    if (static_cast<int>(terms[t].powers.size()) != width) {
      return absl::InvalidArgumentError(absl::StrCat("model term ", MixtureTermName(terms[t], q),
                                                     " is for ", terms[t].powers.size(),
                                                     " coordinates, data have ", width));
    }
    const int order = ComponentOrder(terms[t], q);
    if (order == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("mixture model term ", MixtureTermName(terms[t], q),
                       " has no component: a Scheffé model has no intercept or pure process "
                       "terms (sum x_i = 1 carries them)"));
    }
    if (order == 1) {
      std::vector<int>& g = groups[ProcessPart(terms[t], q).powers];
      if (g.empty()) g.assign(q, -1);
      const int i = LinearComponent(terms[t], q);
      if (g[i] >= 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("model term ", MixtureTermName(terms[t], q), " listed twice"));
      }
      g[i] = static_cast<int>(t);
    }
  }
  const std::vector<int> no_process(width, 0);
  if (!groups.count(no_process)) {
    return absl::InvalidArgumentError("a Scheffé model needs the linear blending terms x1 .. xq");
  }
  for (const auto& [g, members] : groups) {
    for (int i = 0; i < q; ++i) {
      if (members[i] < 0) {
        Term missing{g};
        missing.powers[i] = 1;
        return absl::InvalidArgumentError(absl::StrCat(
            "a Scheffé model needs every linear blending term x1 .. xq",
            g == no_process ? "" : absl::StrCat(" times ", MixtureTermName(Term{g}, q)), "; ",
            MixtureTermName(missing, q), " is missing"));
      }
    }
  }
  // Intercept form: x_q g becomes g (the intercept for g = 1), put first.
  const int p = static_cast<int>(terms.size());
  std::vector<Term> form = terms;
  for (const auto& [g, members] : groups) form[members[q - 1]] = Term{g};
  std::vector<int> order(p);
  std::iota(order.begin(), order.end(), 0);
  const int intercept = groups.at(no_process)[q - 1];
  std::stable_partition(order.begin(), order.end(), [&](int t) { return t == intercept; });
  std::vector<Term> form_terms;
  std::vector<int> position(p);  // position[t]: column of term t in the intercept form
  for (int c = 0; c < p; ++c) {
    form_terms.push_back(form[order[c]]);
    position[order[c]] = c;
  }
  BLENDSIM_ASSIGN_OR_RETURN(ResponseSurfaceFit rs,
                            FitResponseSurface(coordinates, y, form_terms, options));

  // b = T a: b(x_i g) = a(g) + a(x_i g) for i < q, b(x_q g) = a(g), other terms unchanged.
  Eigen::MatrixXd t_map = Eigen::MatrixXd::Zero(p, p);
  for (int t = 0; t < p; ++t) t_map(t, position[t]) = 1;
  for (const auto& [g, members] : groups) {
    for (int i = 0; i < q - 1; ++i) t_map(members[i], position[members[q - 1]]) += 1;
  }
  const Eigen::VectorXd& a = rs.ols.coefficients;
  const Eigen::MatrixXd& c = rs.ols.unscaled_covariance;
  const Eigen::VectorXd b = t_map * a;
  MixtureFit fit;
  fit.num_components = q;
  fit.terms = terms;
  fit.unscaled_covariance = t_map * c * t_map.transpose();
  const double s2 = rs.ols.residual_ms;
  const int df_e = rs.ols.residual_df;
  const double t_crit = StudentTQuantile(0.5 + options.confidence / 2, df_e);
  for (int t = 0; t < p; ++t) {
    const double se = std::sqrt(s2 * fit.unscaled_covariance(t, t));
    const bool linear_blend =
        ComponentOrder(terms[t], q) == 1 && ProcessPart(terms[t], q).powers == no_process;
    const double tv = linear_blend ? kNaN : b(t) / se;
    fit.coefficients.push_back({MixtureTermName(terms[t], q), b(t), se, tv,
                                linear_blend ? kNaN : StudentTTwoSidedP(tv, df_e),
                                b(t) - t_crit * se, b(t) + t_crit * se, kNaN});
  }

  // Joint test of a set of intercept-form columns: SS = a_S' (C_SS)^-1 a_S.
  auto joint = [&](const std::vector<int>& columns) {
    const int m = static_cast<int>(columns.size());
    Eigen::VectorXd as(m);
    Eigen::MatrixXd cs(m, m);
    for (int r = 0; r < m; ++r) {
      as(r) = a(columns[r]);
      for (int k = 0; k < m; ++k) cs(r, k) = c(columns[r], columns[k]);
    }
    return as.dot(cs.ldlt().solve(as));
  };
  fit.anova.push_back(*rs.FindAnova("Model"));
  // "Linear Mixture" first: std::map orders the empty process part before the others.
  for (const auto& [g, members] : groups) {
    std::vector<int> columns;
    const bool plain = g == no_process;
    for (int i = 0; i < q - 1; ++i) columns.push_back(position[members[i]]);
    if (!plain) columns.push_back(position[members[q - 1]]);
    const std::string source =
        plain ? "Linear Mixture" : absl::StrCat("Linear Mixture x ", MixtureTermName(Term{g}, q));
    fit.anova.push_back(Test(source, joint(columns), static_cast<int>(columns.size()), s2, df_e));
  }
  for (int t = 0; t < p; ++t) {
    if (ComponentOrder(terms[t], q) == 1) continue;
    const int col = position[t];
    fit.anova.push_back(
        Test(MixtureTermName(terms[t], q), a(col) * a(col) / c(col, col), 1, s2, df_e));
  }
  for (const char* source : {"Residual", "Lack of Fit", "Pure Error", "Cor Total"}) {
    if (const AnovaRow* row = rs.FindAnova(source)) fit.anova.push_back(*row);
  }
  fit.mean = rs.mean;
  fit.std_dev = rs.std_dev;
  fit.r_squared = rs.r_squared;
  fit.adj_r_squared = rs.adj_r_squared;
  fit.press = rs.press;
  fit.pred_r_squared = rs.pred_r_squared;
  fit.adequate_precision = rs.adequate_precision;
  fit.intercept_form = std::move(rs);
  return fit;
}

double PredictMixture(const MixtureFit& fit, const Eigen::VectorXd& coordinates) {
  double y = 0;
  const Eigen::VectorXd row = ModelRow(fit.terms, coordinates);
  for (size_t t = 0; t < fit.coefficients.size(); ++t) y += row(t) * fit.coefficients[t].estimate;
  return y;
}

absl::StatusOr<MixtureRegion> MixtureEvaluationRegion(const std::vector<Term>& terms,
                                                      int num_components, int process_factors) {
  const int q = num_components;
  const int r = process_factors;
  if (q < 2 || q > 12 || r < 0 || r > 5) {
    return absl::InvalidArgumentError("mixture region: 2..12 components, 0..5 process factors");
  }
  for (const Term& t : terms) {
    if (static_cast<int>(t.powers.size()) != q + r) {
      return absl::InvalidArgumentError("mixture region: a term does not match q + r");
    }
  }
  MixtureOptions options;
  options.components.assign(q, MixtureComponent{});
  options.add_centroid = true;
  options.process_factors = 0;
  BLENDSIM_ASSIGN_OR_RETURN(MixtureDesign lattice, SimplexLattice(q <= 6 ? 4 : 2, options));
  Eigen::MatrixXd process_grid(1, 0);
  if (r > 0) {
    BLENDSIM_ASSIGN_OR_RETURN(Design g, FullFactorial(std::vector<int>(r, 3)));
    process_grid = g.coded;
  }
  auto cross = [&](const Eigen::MatrixXd& mix, const Eigen::MatrixXd& proc) {
    Eigen::MatrixXd out(mix.rows() * proc.rows(), q + r);
    Eigen::Index row = 0;
    for (Eigen::Index i = 0; i < mix.rows(); ++i) {
      for (Eigen::Index z = 0; z < proc.rows(); ++z, ++row) {
        out.row(row).head(q) = mix.row(i);
        if (r > 0) out.row(row).tail(r) = proc.row(z);
      }
    }
    return out;
  };
  MixtureRegion region;
  region.region = ModelMatrix(terms, cross(lattice.pseudo, process_grid));

  // Simplex quadrature: midpoints of an m^(q-1) grid on [0, 1]^(q-1) with sum < 1.
  int m = 2;
  while (m < 41 && std::pow(m + 1.0, q - 1) <= 20000) ++m;
  std::vector<Eigen::VectorXd> simplex;
  const long cells = std::lround(std::pow(static_cast<double>(m), q - 1));
  for (long index = 0; index < cells; ++index) {
    Eigen::VectorXd x(q);
    long rest = index;
    for (int j = 0; j < q - 1; ++j) {
      x(j) = (static_cast<double>(rest % m) + 0.5) / m;
      rest /= m;
    }
    const double used = x.head(q - 1).sum();
    if (used >= 1.0) continue;
    x(q - 1) = 1.0 - used;
    simplex.push_back(x);
  }
  Eigen::MatrixXd mix(static_cast<Eigen::Index>(simplex.size()), q);
  for (size_t i = 0; i < simplex.size(); ++i) mix.row(i) = simplex[i].transpose();
  Eigen::MatrixXd proc(1, r);
  if (r > 0) {
    int mz = 2;
    while (mz < 11 && std::pow(mz + 1.0, r) * mix.rows() <= 200000) ++mz;
    const long total = std::lround(std::pow(static_cast<double>(mz), r));
    proc.resize(total, r);
    for (long index = 0; index < total; ++index) {
      long rest = index;
      for (int j = 0; j < r; ++j) {
        proc(index, j) = -1.0 + (2.0 * static_cast<double>(rest % mz) + 1.0) / mz;
        rest /= mz;
      }
    }
  }
  region.quadrature = ModelMatrix(terms, cross(mix, proc));

  const size_t p = terms.size();
  region.moments.resize(p, p);
  for (size_t a = 0; a < p; ++a) {
    for (size_t b = 0; b < p; ++b) {
      std::vector<int> powers(q + r);
      for (int j = 0; j < q + r; ++j) powers[j] = terms[a].powers[j] + terms[b].powers[j];
      double v = SimplexMoment(std::vector<int>(powers.begin(), powers.begin() + q), q);
      for (int j = q; j < q + r; ++j) v *= powers[j] % 2 == 0 ? 1.0 / (powers[j] + 1) : 0.0;
      region.moments(a, b) = v;
    }
  }
  return region;
}

namespace {

// Sort key of ScheffeModel's order: process part (order, then z1 before z2), component order,
// then components lexicographic with x1 first.
bool MonomialBefore(const Term& a, const Term& b, int q) {
  const auto process_order = [q](const Term& t) {
    return std::accumulate(t.powers.begin() + q, t.powers.end(), 0);
  };
  if (process_order(a) != process_order(b)) return process_order(a) < process_order(b);
  const std::vector<int> pa(a.powers.begin() + q, a.powers.end());
  const std::vector<int> pb(b.powers.begin() + q, b.powers.end());
  if (pa != pb) return pa > pb;
  if (ComponentOrder(a, q) != ComponentOrder(b, q))
    return ComponentOrder(a, q) < ComponentOrder(b, q);
  return a.powers > b.powers;
}

double Binomial(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

}  // namespace

std::vector<MixtureMonomial> ActualComponentEquation(const std::vector<Term>& terms,
                                                     const Eigen::VectorXd& coefficients,
                                                     int num_components, const PseudoComponents& pc,
                                                     double total) {
  const int q = num_components;
  std::map<std::vector<int>, double> sum;
  for (size_t t = 0; t < terms.size(); ++t) {
    // prod_i ((x_i - L_i) / R)^p_i = prod_i sum_k C(p_i, k) x_i^k (-L_i)^(p_i - k) / R^p_i.
    std::map<std::vector<int>, double> expansion = {{terms[t].powers, coefficients(t)}};
    for (int i = 0; i < q; ++i) {
      const int p = terms[t].powers[i];
      if (p == 0) continue;
      std::map<std::vector<int>, double> next;
      for (const auto& [powers, c] : expansion) {
        for (int k = 0; k <= p; ++k) {
          std::vector<int> m = powers;
          m[i] = k;
          next[m] += c * Binomial(p, k) * std::pow(-pc.lower[i], p - k) / std::pow(pc.range, p);
        }
      }
      expansion = std::move(next);
    }
    for (const auto& [powers, c] : expansion) sum[powers] += c;
  }
  // Re-homogenise: c g (no component) = c g sum_j x_j.
  std::map<std::vector<int>, double> homogeneous;
  for (const auto& [powers, c] : sum) {
    if (std::accumulate(powers.begin(), powers.begin() + q, 0) > 0) {
      homogeneous[powers] += c;
      continue;
    }
    for (int j = 0; j < q; ++j) {
      std::vector<int> m = powers;
      m[j] = 1;
      homogeneous[m] += c;
    }
  }
  std::vector<MixtureMonomial> out;
  for (const auto& [powers, c] : homogeneous) {
    const int degree = std::accumulate(powers.begin(), powers.begin() + q, 0);
    out.push_back({Term{powers}, c / std::pow(total, degree)});
  }
  std::sort(out.begin(), out.end(), [q](const MixtureMonomial& a, const MixtureMonomial& b) {
    return MonomialBefore(a.term, b.term, q);
  });
  return out;
}

double EvaluateMonomials(const std::vector<MixtureMonomial>& monomials,
                         const Eigen::VectorXd& point) {
  double y = 0;
  for (const MixtureMonomial& m : monomials) {
    double v = m.coefficient;
    for (size_t j = 0; j < m.term.powers.size(); ++j) {
      if (m.term.powers[j] != 0)
        v *= std::pow(point(static_cast<Eigen::Index>(j)), m.term.powers[j]);
    }
    y += v;
  }
  return y;
}

absl::StatusOr<MixtureSample> SampleMixtureRegion(const std::vector<MixtureComponent>& components,
                                                  int draws, uint64_t seed) {
  if (draws < 100 || draws > 1000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("mixture region draws must be in [100, 1000000], got ", draws));
  }
  BLENDSIM_ASSIGN_OR_RETURN(PseudoComponents pc, ImpliedBounds(components));
  const int q = static_cast<int>(components.size());
  const Eigen::Map<const Eigen::VectorXd> lower(pc.lower.data(), q);
  const Eigen::Map<const Eigen::VectorXd> upper(pc.upper.data(), q);
  constexpr double kTolerance = 1e-12;
  auto inside = [&](const Eigen::VectorXd& x) {
    return ((x - lower).array() >= -kTolerance).all() && ((upper - x).array() >= -kTolerance).all();
  };
  Rng rng = MakeRng(seed, 0);
  MixtureSample sample;
  sample.fractions.resize(draws, q);
  const long budget = 100L * draws;
  int accepted = 0;
  Eigen::VectorXd x(q);
  long proposals = 0;
  while (accepted < draws && proposals < budget) {
    ++proposals;
    for (int i = 0; i < q; ++i) x(i) = -std::log(1.0 - UniformUnit(rng));
    x = lower + pc.range * x / x.sum();
    if (inside(x)) sample.fractions.row(accepted++) = x.transpose();
  }
  if (accepted == draws) {
    sample.method = "rejection from the L-simplex";
    sample.proposals = proposals;
    sample.acceptance = static_cast<double>(draws) / proposals;
    return sample;
  }
  // Hit-and-run from the mean of the extreme vertices (an interior point).
  std::vector<MixtureComponent> implied = components;
  for (int i = 0; i < q; ++i) {
    implied[i].lower = pc.lower[i];
    implied[i].upper = pc.upper[i];
  }
  MixtureOptions vertex_options;
  vertex_options.components = implied;
  BLENDSIM_ASSIGN_OR_RETURN(MixtureDesign vertices, ExtremeVertices(vertex_options));
  x = vertices.actual.colwise().mean().transpose();
  const int burn_in = 100 * q;
  const long steps = burn_in + static_cast<long>(q) * draws;
  int kept = 0;
  Eigen::VectorXd d(q);
  for (long step = 1; step <= steps; ++step) {
    for (int i = 0; i < q; ++i) d(i) = StandardNormal(rng);
    d.array() -= d.mean();
    const double norm = d.norm();
    if (norm > 0) {  // else (probability 0) the point stays for this step
      d /= norm;
      double t_low = -std::numeric_limits<double>::infinity(), t_high = -t_low;
      for (int i = 0; i < q; ++i) {
        if (std::abs(d(i)) < 1e-300) continue;
        const double a = (pc.lower[i] - x(i)) / d(i), b = (pc.upper[i] - x(i)) / d(i);
        t_low = std::max(t_low, std::min(a, b));
        t_high = std::min(t_high, std::max(a, b));
      }
      if (t_high > t_low) x += (t_low + (t_high - t_low) * UniformUnit(rng)) * d;
    }
    x = x.cwiseMax(lower).cwiseMin(upper);
    if (step > burn_in && (step - burn_in) % q == 0 && kept < draws) {
      sample.fractions.row(kept++) = x.transpose();
    }
  }
  sample.method = "hit-and-run";
  return sample;
}

absl::StatusOr<MixtureRegion> SampledMixtureRegion(const std::vector<Term>& terms,
                                                   const std::vector<MixtureComponent>& components,
                                                   int process_factors, int draws, uint64_t seed) {
  const int q = static_cast<int>(components.size());
  const int r = process_factors;
  if (q < 2 || q > 12 || r < 0 || r > 5) {
    return absl::InvalidArgumentError("mixture region: 2..12 components, 0..5 process factors");
  }
  for (const Term& t : terms) {
    if (static_cast<int>(t.powers.size()) != q + r) {
      return absl::InvalidArgumentError("mixture region: a term does not match q + r");
    }
  }
  BLENDSIM_ASSIGN_OR_RETURN(PseudoComponents pc, ImpliedBounds(components));
  BLENDSIM_ASSIGN_OR_RETURN(MixtureSample sample, SampleMixtureRegion(components, draws, seed));
  // The process part from its own stream, so the mixture draws stay those of the sampler.
  Rng rng = MakeRng(seed, 1);
  Eigen::MatrixXd points(draws, q + r);
  points.leftCols(q) = ActualToPseudo(sample.fractions, pc);
  for (int i = 0; i < draws; ++i) {
    for (int j = 0; j < r; ++j) points(i, q + j) = 2 * UniformUnit(rng) - 1;
  }
  MixtureRegion region;
  region.quadrature = ModelMatrix(terms, points);
  region.moments = region.quadrature.transpose() * region.quadrature / draws;
  MixtureOptions vertex_options;
  vertex_options.components = components;
  vertex_options.add_centroid = true;
  BLENDSIM_ASSIGN_OR_RETURN(
      MixtureDesign skeleton,
      ExtremeVertices(vertex_options, /*edge_centroids=*/true, q >= 4 ? 2 : 0));
  Eigen::MatrixXd process_grid(1, 0);
  if (r > 0) {
    BLENDSIM_ASSIGN_OR_RETURN(Design g, FullFactorial(std::vector<int>(r, 3)));
    process_grid = g.coded;
  }
  Eigen::MatrixXd all(skeleton.pseudo.rows() * process_grid.rows() + draws, q + r);
  Eigen::Index row = 0;
  for (Eigen::Index i = 0; i < skeleton.pseudo.rows(); ++i) {
    for (Eigen::Index z = 0; z < process_grid.rows(); ++z, ++row) {
      all.row(row).head(q) = skeleton.pseudo.row(i);
      if (r > 0) all.row(row).tail(r) = process_grid.row(z);
    }
  }
  all.bottomRows(draws) = points;
  region.region = ModelMatrix(terms, all);
  region.draws = draws;
  region.seed = seed;
  region.method = sample.method;
  region.acceptance = sample.acceptance;
  return region;
}

}  // namespace blendsim::qbd
