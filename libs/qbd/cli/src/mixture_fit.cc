// `qbd fit` of a mixture study: Scheffé models in L-pseudocomponents (docs/qbd.md "Mixture
// designs").
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/diagnostics.h"
#include "blendsim/qbd/fit_warnings.h"
#include "blendsim/qbd/mixture_design.h"
#include "blendsim/qbd/plot.h"
#include "figures.h"
#include "fit_kinds.h"
#include "fit_report.h"
#include "json.h"
#include "table_io.h"

namespace blendsim::qbd::cli {
namespace {

// Data and coordinates of a mixture study: fractions, pseudocomponents, coded process factors.
struct MixtureData {
  PseudoComponents pc;
  Eigen::MatrixXd coordinates;  // runs x (q + r): pseudocomponents, then coded process factors
};

// Checks one point of component fractions: sum 1, inside the bounds. `where` names it.
absl::Status CheckBlend(const Eigen::RowVectorXd& fractions,
                        const std::vector<MixtureComponent>& components, const PseudoComponents& pc,
                        const std::string& where) {
  const double sum = fractions.sum();
  if (std::abs(sum - 1) > 1e-6) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: the components sum to %.8g, not 1 (give fractions of the mixture)", where, sum));
  }
  for (Eigen::Index i = 0; i < fractions.size(); ++i) {
    if (fractions(i) < pc.lower[i] - 1e-9 || fractions(i) > pc.upper[i] + 1e-9) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: %s = %g is outside its bounds [%g, %g] (implied by the components' bounds)", where,
          components[i].name, fractions(i), pc.lower[i], pc.upper[i]));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<MixtureData> ReadMixtureData(const Study& study) {
  MixtureData d;
  BLENDSIM_ASSIGN_OR_RETURN(d.pc, LPseudoComponents(study.components));
  const int q = static_cast<int>(study.components.size());
  const int r = static_cast<int>(study.factors.size());
  const Eigen::Index n = static_cast<Eigen::Index>(study.data.rows.size());
  Eigen::MatrixXd fractions(n, q);
  for (int i = 0; i < q; ++i) {
    BLENDSIM_ASSIGN_OR_RETURN(fractions.col(i), study.data.Numeric(study.components[i].name));
  }
  for (Eigen::Index row = 0; row < n; ++row) {
    BLENDSIM_RETURN_IF_ERROR(CheckBlend(fractions.row(row), study.components, d.pc,
                                        absl::StrCat(study.data.source, " row ", row + 1)));
  }
  d.coordinates.resize(n, q + r);
  d.coordinates.leftCols(q) = ActualToPseudo(fractions, d.pc);
  if (r > 0) {
    Eigen::MatrixXd process(n, r);
    for (int j = 0; j < r; ++j) {
      BLENDSIM_ASSIGN_OR_RETURN(process.col(j), study.data.Numeric(study.factors[j].name));
    }
    d.coordinates.rightCols(r) = ActualToCoded(process, study.factors);
  }
  return d;
}

// A Scheffé order name, or a term list over x1..xq and z1..zr (z_j becomes x_{q+j} for
// ParseModel, whose intercept is dropped).
absl::StatusOr<std::vector<Term>> ParseMixtureModel(const std::string& spec, int q, int r,
                                                    const std::string& path) {
  if (spec.find('x') == std::string::npos) {
    auto order = ParseScheffeOrder(spec);
    if (!order.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ": ", order.status().message(),
          "; or a Scheffé term list over components x1..xq and process factors z1..zr, e.g. "
          "x1,x2,x3,x1x2"));
    }
    return ScheffeModel(q, *order, r);
  }
  std::string converted;
  for (size_t c = 0; c < spec.size(); ++c) {
    if (spec[c] != 'z') {
      converted += spec[c];
      continue;
    }
    size_t end = c + 1;
    while (end < spec.size() && std::isdigit(static_cast<unsigned char>(spec[end]))) ++end;
    int j = 0;
    if (!absl::SimpleAtoi(spec.substr(c + 1, end - c - 1), &j) || j < 1 || j > r) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ": '", spec, "': process factors are z1..z", r, r == 0 ? " (there are none)" : ""));
    }
    absl::StrAppend(&converted, "x", q + j);
    c = end - 1;
  }
  auto terms = ParseModel(converted, q + r);
  if (!terms.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", terms.status().message()));
  }
  terms->erase(terms->begin());
  return *terms;
}

using MixtureResult = FitResult<MixtureFit>;

// "polyethylene = 0.5, polystyrene = 0, ..., speed_rpm = 25" at pseudocomponent coordinates.
std::string PointText(const Study& study, const PseudoComponents& pc, const Eigen::VectorXd& x) {
  const int q = static_cast<int>(study.components.size());
  std::vector<std::string> parts;
  const Eigen::MatrixXd fractions = PseudoToActual(x.head(q).transpose(), pc);
  for (int i = 0; i < q; ++i) {
    parts.push_back(absl::StrFormat("%s = %.4g", study.components[i].name, fractions(0, i)));
  }
  if (x.size() > q) {
    const Eigen::MatrixXd actual = CodedToActual(x.tail(x.size() - q).transpose(), study.factors);
    for (Eigen::Index j = 0; j < actual.cols(); ++j) {
      parts.push_back(absl::StrFormat("%s = %g", study.factors[j].name, actual(0, j)));
    }
  }
  return absl::StrJoin(parts, ", ");
}

// The fit's warnings and those of the extremes of the mean prediction over the region: the
// {q, 10} lattice (fewer divisions above 100,000 blends) with the centroid, at every corner of
// the process cube (the Scheffé model crossed with 1 + z_1 + ... + z_r is linear in each z_j).
absl::StatusOr<std::vector<std::string>> MixtureWarnings(const Study& study,
                                                         const ResponseSpec& response,
                                                         const MixtureFit& fit,
                                                         const PseudoComponents& pc,
                                                         const RangeChoice& range) {
  std::vector<std::string> w = FitWarnings(fit.intercept_form);
  const int q = static_cast<int>(study.components.size());
  const int r = static_cast<int>(study.factors.size());
  for (const MixtureComponent& c : study.components) {
    if (c.name == response.column) {
      w.push_back(absl::StrCat("the response ", response.column, " is also a component"));
    }
  }
  MixtureOptions lattice_options;
  lattice_options.components.assign(q, MixtureComponent{});
  lattice_options.add_centroid = true;
  int degree = 10;
  while (degree > 2 &&
         std::lgamma(q + degree) - std::lgamma(degree + 1) - std::lgamma(q) > std::log(100000.0)) {
    --degree;
  }
  BLENDSIM_ASSIGN_OR_RETURN(MixtureDesign lattice, SimplexLattice(degree, lattice_options));
  Eigen::MatrixXd corners(1, 0);
  if (r > 0) {
    BLENDSIM_ASSIGN_OR_RETURN(Design cube, FullFactorial(std::vector<int>(r, 2)));
    corners = cube.coded;
  }
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
  Eigen::VectorXd at_lowest, at_highest;
  Eigen::VectorXd x(q + r);
  for (Eigen::Index b = 0; b < lattice.pseudo.rows(); ++b) {
    for (Eigen::Index z = 0; z < corners.rows(); ++z) {
      x.head(q) = lattice.pseudo.row(b).transpose();
      if (r > 0) x.tail(r) = corners.row(z).transpose();
      const double y = PredictMixture(fit, x);
      if (y < lowest) {
        lowest = y;
        at_lowest = x;
      }
      if (y > highest) {
        highest = y;
        at_highest = x;
      }
    }
  }
  for (const auto& [value, point] : {std::pair{lowest, at_lowest}, {highest, at_highest}}) {
    const std::string v = RangeViolation(
        response.column, value, range,
        absl::StrCat("at ", PointText(study, pc, point), " inside the mixture region"));
    if (!v.empty()) w.push_back(v);
  }
  return w;
}

// --predict: q fractions then the r process factors' values (actual units).
absl::StatusOr<Eigen::VectorXd> PredictionPoint(const Study& study, const MixtureData& d,
                                                const std::string& text) {
  const int q = static_cast<int>(study.components.size());
  const int r = static_cast<int>(study.factors.size());
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> v, ParseNumberList(text, "--predict"));
  if (static_cast<int>(v.size()) != q + r) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--predict '", text, "': give ", q, " component fractions", r > 0 ? " and " : "",
        r > 0 ? absl::StrCat(r, " process factor values") : "", ", comma-separated"));
  }
  const Eigen::RowVectorXd fractions = Eigen::Map<Eigen::RowVectorXd>(v.data(), q);
  BLENDSIM_RETURN_IF_ERROR(
      CheckBlend(fractions, study.components, d.pc, absl::StrCat("--predict '", text, "'")));
  Eigen::VectorXd x(q + r);
  x.head(q) = ActualToPseudo(fractions, d.pc).row(0).transpose();
  if (r > 0) {
    const Eigen::RowVectorXd process = Eigen::Map<Eigen::RowVectorXd>(v.data() + q, r);
    x.tail(r) = ActualToCoded(process, study.factors).row(0).transpose();
  }
  return x;
}

// The fit in actual component fractions (ActualComponentEquation), terms named by the
// components: "-30.8 api + 160 api*filler"; with total > 0 in amounts a_i = total x_i (the
// study's original units). `powers` (when given) receives each row's term.
std::vector<CoefficientRow> ActualEquationRows(const Study& study, const PseudoComponents& pc,
                                               const MixtureFit& fit, double total = 1,
                                               std::vector<Term>* powers = nullptr) {
  const int q = fit.num_components;
  Eigen::VectorXd b(fit.coefficients.size());
  for (size_t t = 0; t < fit.coefficients.size(); ++t) b(t) = fit.coefficients[t].estimate;
  std::vector<CoefficientRow> rows;
  for (const MixtureMonomial& m : ActualComponentEquation(fit.terms, b, q, pc, total)) {
    if (powers != nullptr) powers->push_back(m.term);
    std::vector<std::string> names;
    for (size_t j = 0; j < m.term.powers.size(); ++j) {
      if (m.term.powers[j] == 0) continue;
      std::string name =
          static_cast<int>(j) < q ? study.components[j].name : absl::StrCat("z", j + 1 - q);
      if (m.term.powers[j] > 1) absl::StrAppend(&name, "^", m.term.powers[j]);
      names.push_back(name);
    }
    rows.push_back(CoefficientRow{.term = absl::StrJoin(names, "*"), .estimate = m.coefficient});
  }
  return rows;
}

void PrintMixtureFit(const Study& study, const ResponseSpec& response, const MixtureData& d,
                     const MixtureResult& m, const FitOutputOptions& o) {
  const MixtureFit& fit = m.fit;
  const int q = fit.num_components;
  std::vector<std::string> names;
  for (const CoefficientRow& c : fit.coefficients) names.push_back(c.term);
  std::cout << "Response " << response.column << ": Scheffé mixture model "
            << absl::StrJoin(names, " + ") << " (no intercept), "
            << fit.intercept_form.ols.num_observations << " runs\n";
  std::vector<std::string> parts;
  for (int i = 0; i < q; ++i) {
    parts.push_back(absl::StrFormat("x%d = %s [%g, %g]", i + 1, study.components[i].name,
                                    d.pc.lower[i], d.pc.upper[i]));
  }
  std::cout << absl::StrFormat(
      "components as L-pseudocomponents x_i = (fraction - L_i) / (1 - sum L), 1 - sum L = "
      "%.6g: %s\n",
      d.pc.range, absl::StrJoin(parts, ", "));
  if (!study.factors.empty()) {
    std::cout << "process factors coded z_j = (value - centre) / half-range:";
    for (size_t j = 0; j < study.factors.size(); ++j) {
      std::cout << absl::StrFormat(" z%d = %s [%g, %g]", j + 1, study.factors[j].name,
                                   study.factors[j].low, study.factors[j].high);
    }
    std::cout << "\n";
  }
  std::cout << "\nCoefficients (no t test of a linear blending coefficient: b_i = 0 is no "
               "hypothesis of a mixture)\n";
  PrintCoefficients(std::cout, fit.coefficients, fit.intercept_form.confidence, o.digits,
                    /*with_vif=*/false);
  std::cout << "\nEquation in L-pseudocomponents:\n  " << response.column << " = "
            << EquationText(fit.coefficients, o.digits) << "\n";
  if (d.pc.range < 1 - 1e-12) {
    std::cout << "\nEquation in actual component fractions (x'_i = (x_i - L_i) / "
              << absl::StrFormat("%.6g", d.pc.range)
              << " substituted, constants multiplied by sum x_i = 1"
              << (study.factors.empty() ? "" : "; process factors coded") << "):\n  "
              << response.column << " = "
              << EquationText(ActualEquationRows(study, d.pc, fit), o.digits) << "\n";
  }
  if (study.mixture_total > 0) {
    // A degree-m coefficient is divided by total^m: m log10(total) more decimals keep its
    // significant digits.
    int degree = 1;
    for (const Term& t : fit.terms) {
      int order = 0;
      for (int i = 0; i < q; ++i) order += t.powers[i];
      degree = std::max(degree, order);
    }
    const int extra = study.mixture_total > 1
                          ? degree * static_cast<int>(std::ceil(std::log10(study.mixture_total)))
                          : 0;
    std::cout << "\nEquation in original units (amounts a_i = "
              << absl::StrFormat("%g", study.mixture_total)
              << " x_i, the study's total; a degree-m coefficient divided by "
              << absl::StrFormat("%g", study.mixture_total) << "^m"
              << (study.factors.empty() ? "" : "; process factors coded") << "):\n  "
              << response.column << " = "
              << EquationText(ActualEquationRows(study, d.pc, fit, study.mixture_total),
                              std::min(o.digits + extra, 15))
              << "\n";
  }
  std::cout << "\nANOVA (Linear Mixture: b_1 = ... = b_q given the other terms; other terms "
               "Type III)\n";
  PrintAnova(std::cout, fit.anova, o.digits);
  std::cout << "\n";
  PrintFitResultTail(std::cout, m, RunLabels(study.data), o.predict, fit.intercept_form.confidence,
                     o.digits);
}

void JsonMixtureFit(Json& j, const Study& study, const ResponseSpec& response, const MixtureData& d,
                    const MixtureResult& m, const FitOutputOptions& o) {
  const MixtureFit& fit = m.fit;
  j.BeginObject().Key("response").String(response.column).Key("kind").String("mixture");
  std::vector<std::string> names;
  for (const CoefficientRow& c : fit.coefficients) names.push_back(c.term);
  j.Key("terms").Strings(names).Key("confidence").Number(fit.intercept_form.confidence);
  j.Key("components").BeginArray();
  for (size_t i = 0; i < study.components.size(); ++i) {
    j.BeginObject().Key("column").String(study.components[i].name);
    j.Key("lower").Number(d.pc.lower[i]).Key("upper").Number(d.pc.upper[i]).EndObject();
  }
  j.EndArray().Key("pseudocomponent_range").Number(d.pc.range);
  j.Key("actual_equation").BeginArray();
  for (const CoefficientRow& row : ActualEquationRows(study, d.pc, fit)) {
    j.BeginObject()
        .Key("term")
        .String(row.term)
        .Key("coefficient")
        .Number(row.estimate)
        .EndObject();
  }
  j.EndArray();
  if (study.mixture_total > 0) {
    std::vector<Term> powers;
    const std::vector<CoefficientRow> rows =
        ActualEquationRows(study, d.pc, fit, study.mixture_total, &powers);
    j.Key("total").Number(study.mixture_total).Key("original_units_equation").BeginArray();
    for (size_t t = 0; t < rows.size(); ++t) {
      j.BeginObject().Key("term").String(rows[t].term).Key("powers").BeginArray();
      for (int p : powers[t].powers) j.Int(p);
      j.EndArray().Key("coefficient").Number(rows[t].estimate).EndObject();
    }
    j.EndArray();
  }
  JsonFitResultTail(j, m, RunLabels(study.data), o.predict);
}

// --plot: the first response's ternary contour; --plot-dir: each response's contour and its
// diagnostic plots.
absl::Status WriteMixtureFigures(const Study& study, const std::vector<ResponseSpec>& responses,
                                 const MixtureData& d, const std::vector<MixtureResult>& results,
                                 const FitOutputOptions& o) {
  if (o.plot.empty() && o.plot_dir.empty()) return absl::OkStatus();
  BLENDSIM_ASSIGN_OR_RETURN(MixtureSlice slice, MakeMixtureSlice(study, d.pc, o.axes, o.at));
  std::vector<plot::FigureContents> figures;
  if (!o.plot.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents c,
                              DrawMixtureContour(study, d.pc, results[0].fit, responses[0],
                                                 d.coordinates, slice, o.plot));
    figures.push_back(std::move(c));
  }
  if (!o.plot_dir.empty()) {
    for (size_t i = 0; i < results.size(); ++i) {
      const std::string base = (std::filesystem::path(o.plot_dir) / responses[i].column).string();
      BLENDSIM_RETURN_IF_ERROR(WriteDiagnosticPlots(base, responses[i].column, false,
                                                    results[i].diagnostics, nullptr, o.json));
      BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents c,
                                DrawMixtureContour(study, d.pc, results[i].fit, responses[i],
                                                   d.coordinates, slice, base + "-contour.png"));
      figures.push_back(std::move(c));
    }
  }
  if (!o.json) {
    std::cout << "\n";
    for (const plot::FigureContents& c : figures) PrintFigure(std::cout, c);
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status RunMixtureFit(const Study& study, const std::vector<ResponseSpec>& responses,
                           const FitOutputOptions& o) {
  BLENDSIM_ASSIGN_OR_RETURN(MixtureData d, ReadMixtureData(study));
  const int q = static_cast<int>(study.components.size());
  const int r = static_cast<int>(study.factors.size());
  std::vector<Eigen::VectorXd> points;
  for (const std::string& p : o.predict) {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd x, PredictionPoint(study, d, p));
    points.push_back(x);
  }
  std::vector<MixtureResult> results;
  for (const ResponseSpec& response : responses) {
    const std::string path = absl::StrCat("response ", response.column, " model");
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<Term> terms,
                              ParseMixtureModel(response.model, q, r, path));
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd y, study.data.Numeric(response.column));
    auto fit = FitMixture(d.coordinates, y, terms, q, FitOptions{o.confidence});
    if (!fit.ok()) {
      return absl::Status(fit.status().code(),
                          absl::StrCat("response ", response.column, ": ", fit.status().message()));
    }
    MixtureResult m;
    m.fit = std::move(*fit);
    m.diagnostics = Diagnose(m.fit.intercept_form.ols);
    BLENDSIM_ASSIGN_OR_RETURN(RangeChoice range,
                              ResolvePhysicalRange(o.physical, response.column, y));
    BLENDSIM_ASSIGN_OR_RETURN(m.warnings, MixtureWarnings(study, response, m.fit, d.pc, range));
    const ResponseSurfaceFit& rs = m.fit.intercept_form;
    PredictAt(
        response.column, points, o.predict, range,
        [&rs, &o](const Eigen::VectorXd& x) { return Predict(rs, x, o.confidence); }, &m);
    results.push_back(std::move(m));
  }
  if (!o.plot.empty() || !o.plot_dir.empty()) {
    // Refused before any output: a study the ternary plot cannot draw.
    BLENDSIM_RETURN_IF_ERROR(MakeMixtureSlice(study, d.pc, o.axes, o.at).status());
  }
  BLENDSIM_RETURN_IF_ERROR(EmitFitResults<MixtureFit>(
      responses, results, o,
      [&](Json& j, size_t i) { JsonMixtureFit(j, study, responses[i], d, results[i], o); },
      [&](size_t i) { PrintMixtureFit(study, responses[i], d, results[i], o); }));
  return WriteMixtureFigures(study, responses, d, results, o);
}

}  // namespace blendsim::qbd::cli
