#include "figures.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/plot_plane.h"
#include "table_io.h"

namespace blendsim::qbd::cli {
namespace {

double ToActual(double coded, const Factor& f) {
  return coded * (f.high - f.low) / 2 + (f.high + f.low) / 2;
}

SliceGrid Fine(SliceGrid grid) {
  grid.nx = grid.ny = kFigureGrid;
  return grid;
}

// The design runs projected on the plane; on the slice where every other factor sits at the
// slice's value.
std::vector<plot::PlotPoint> DesignPoints(const Study& study, const Eigen::MatrixXd& coded,
                                          const SliceGrid& grid) {
  std::vector<plot::PlotPoint> points;
  for (Eigen::Index i = 0; i < coded.rows(); ++i) {
    bool on = true;
    for (Eigen::Index j = 0; j < coded.cols(); ++j) {
      if (j != grid.axis_x && j != grid.axis_y && std::abs(coded(i, j) - grid.fixed(j)) > 1e-6) {
        on = false;
      }
    }
    points.push_back({ToActual(coded(i, grid.axis_x), study.factors[grid.axis_x]),
                      ToActual(coded(i, grid.axis_y), study.factors[grid.axis_y]), on});
  }
  return points;
}

std::vector<plot::PlotPoint> SetPoints(const Study& study, const SliceGrid& grid,
                                       const std::vector<Eigen::VectorXd>& coded) {
  std::vector<plot::PlotPoint> points;
  for (const Eigen::VectorXd& p : coded) {
    points.push_back({ToActual(p(grid.axis_x), study.factors[grid.axis_x]),
                      ToActual(p(grid.axis_y), study.factors[grid.axis_y]), true});
  }
  return points;
}

Eigen::VectorXd ActualOf(const Eigen::VectorXd& coded, const Factor& f) {
  return (coded.array() * (f.high - f.low) / 2 + (f.high + f.low) / 2).matrix();
}

// "the mean predictions meet the specification limits drug content [%] in [95, 105] and ..."
std::string RegionRule(const std::vector<PlaneResponse>& responses, const PlaneFigure& figure) {
  std::vector<std::string> parts;
  for (const PlaneResponse& r : responses) {
    if (std::isfinite(r.lower) || std::isfinite(r.upper)) {
      parts.push_back(absl::StrCat(r.label, " ", LimitText(r.lower, r.upper)));
    }
  }
  const bool several = parts.size() > 1;
  std::string judged;
  switch (figure.bound.bound) {
    case SpaceBound::kMean:
      judged = several ? "the mean predictions meet" : "the mean prediction meets";
      break;
    case SpaceBound::kConfidence:
    case SpaceBound::kPrediction:
      judged = absl::StrFormat(
          "the two-sided %g %% %s interval%s within", 100 * figure.bound.confidence,
          figure.bound.bound == SpaceBound::kConfidence ? "confidence" : "prediction",
          several ? "s lie" : " lies");
      break;
  }
  return absl::StrCat(judged, " the ", figure.limit_kind, " ", absl::StrJoin(parts, " and "));
}

std::vector<ResponseLimit> Limits(const std::vector<PlaneResponse>& responses) {
  std::vector<ResponseLimit> limits;
  for (const PlaneResponse& r : responses) limits.push_back({r.label, r.fit, r.lower, r.upper});
  return limits;
}

}  // namespace

std::string FactorLabel(const Study& study, int j) {
  if (j < static_cast<int>(study.factor_labels.size()) && !study.factor_labels[j].empty()) {
    return study.factor_labels[j];
  }
  return plot::QuantityLabel(study.factors[j].name);
}

std::string ResponseLabel(const ResponseSpec& response) {
  return response.label.empty() ? plot::QuantityLabel(response.column) : response.label;
}

std::string SliceLabel(const Study& study, const SliceGrid& grid) {
  std::vector<std::string> fixed;
  for (int j = 0; j < static_cast<int>(study.factors.size()); ++j) {
    if (j == grid.axis_x || j == grid.axis_y) continue;
    fixed.push_back(absl::StrFormat("%s = %g", FactorLabel(study, j),
                                    ToActual(grid.fixed(j), study.factors[j])));
  }
  return fixed.empty() ? std::string() : absl::StrCat(" at ", absl::StrJoin(fixed, ", "));
}

std::string LimitText(double lower, double upper) {
  if (std::isfinite(lower) && std::isfinite(upper)) {
    return absl::StrFormat("in [%g, %g]", lower, upper);
  }
  if (std::isfinite(lower)) return absl::StrFormat(">= %g", lower);
  if (std::isfinite(upper)) return absl::StrFormat("<= %g", upper);
  return "unlimited";
}

absl::StatusOr<plot::FigureContents> DrawContour(const Study& study, const Eigen::MatrixXd& coded,
                                                 const PlaneResponse& response,
                                                 const SliceGrid& grid, const PlaneFigure& figure,
                                                 const std::string& path) {
  BLENDSIM_ASSIGN_OR_RETURN(plot::Plane plane,
                            plot::EvaluatePlane(Limits({response}), Fine(grid), figure.bound));
  plot::ContourPlot p;
  p.title = figure.title;
  p.x_label = FactorLabel(study, grid.axis_x);
  p.y_label = FactorLabel(study, grid.axis_y);
  p.z_label = response.label;
  p.x = ActualOf(plane.x, study.factors[grid.axis_x]);
  p.y = ActualOf(plane.y, study.factors[grid.axis_y]);
  p.z = plane.mean[0];
  if (std::isfinite(response.lower)) {
    p.limits.push_back(
        {absl::StrFormat("%s = %g (lower limit)", response.label, response.lower), response.lower});
  }
  if (std::isfinite(response.upper)) {
    p.limits.push_back(
        {absl::StrFormat("%s = %g (upper limit)", response.label, response.upper), response.upper});
  }
  p.region = plane.margin;
  if (p.region.size() != 0) p.region_rule = RegionRule({response}, figure);
  p.design_points = DesignPoints(study, coded, grid);
  p.set_points = SetPoints(study, grid, figure.set_points);
  return plot::ContourPng(p, path);
}

absl::StatusOr<plot::FigureContents> DrawOverlay(const Study& study, const Eigen::MatrixXd& coded,
                                                 const std::vector<PlaneResponse>& responses,
                                                 const SliceGrid& grid, const PlaneFigure& figure,
                                                 const std::string& path) {
  BLENDSIM_ASSIGN_OR_RETURN(plot::Plane plane,
                            plot::EvaluatePlane(Limits(responses), Fine(grid), figure.bound));
  plot::OverlayPlot p;
  p.title = figure.title;
  p.x_label = FactorLabel(study, grid.axis_x);
  p.y_label = FactorLabel(study, grid.axis_y);
  p.x = ActualOf(plane.x, study.factors[grid.axis_x]);
  p.y = ActualOf(plane.y, study.factors[grid.axis_y]);
  for (size_t i = 0; i < responses.size(); ++i) {
    p.responses.push_back(
        {responses[i].label, plane.mean[i], responses[i].lower, responses[i].upper});
  }
  p.region = plane.margin;
  if (p.region.size() != 0) p.region_rule = RegionRule(responses, figure);
  p.design_points = DesignPoints(study, coded, grid);
  p.set_points = SetPoints(study, grid, figure.set_points);
  return plot::OverlayPng(p, path);
}

absl::StatusOr<std::vector<plot::FigureContents>> DrawModelPlots(
    const Study& study, const ResponseSpec& response, const ResponseSurfaceFit& fit,
    const SliceGrid& grid, const std::string& title_prefix, const std::string& base) {
  plot::ModelPlot m;
  m.response_label = absl::StrCat(title_prefix, ResponseLabel(response));
  m.fit = &fit;
  m.factors = study.factors;
  for (size_t j = 0; j < study.factors.size(); ++j) {
    m.factor_labels.push_back(FactorLabel(study, static_cast<int>(j)));
  }
  m.reference = grid.fixed;
  m.axis_x = grid.axis_x;
  m.axis_y = grid.axis_y;
  std::vector<plot::FigureContents> out;
  m.title = absl::StrCat("Surface: ", m.response_label);
  BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents s, plot::SurfacePng(m, base + "-surface.png"));
  out.push_back(std::move(s));
  m.title = absl::StrCat("Perturbation: ", m.response_label);
  BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents p,
                            plot::PerturbationPng(m, base + "-perturbation.png"));
  out.push_back(std::move(p));
  m.title = absl::StrCat("Interaction: ", m.response_label);
  BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents i,
                            plot::InteractionPng(m, base + "-interaction.png"));
  out.push_back(std::move(i));
  return out;
}

absl::StatusOr<MixtureSlice> MakeMixtureSlice(const Study& study, const PseudoComponents& pc,
                                              const std::string& axes, const std::string& at) {
  const int q = static_cast<int>(study.components.size());
  const int r = static_cast<int>(study.factors.size());
  if (q < 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("a ternary contour needs 3 or more components, the study has ", q,
                     " (--plot and --plot-dir; --diagnostic-plots draws the residual plots)"));
  }
  MixtureSlice slice;
  if (!axes.empty() && axes != "1,2") {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> v, ParseNumberList(axes, "--axes"));
    if (v.size() != 3) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--axes '", axes, "': a mixture's ternary plot takes three components i,j,k in 1..", q));
    }
    for (int k = 0; k < 3; ++k) {
      const int a = static_cast<int>(v[k]);
      if (a != v[k] || a < 1 || a > q) {
        return absl::InvalidArgumentError(
            absl::StrCat("--axes '", axes, "': components are numbered 1..", q));
      }
      slice.axes[k] = a - 1;
    }
    if (slice.axes[0] == slice.axes[1] || slice.axes[0] == slice.axes[2] ||
        slice.axes[1] == slice.axes[2]) {
      return absl::InvalidArgumentError(
          absl::StrCat("--axes '", axes, "': three different components"));
    }
  }
  slice.point = Eigen::VectorXd::Zero(q + r);
  slice.point.head(q).setConstant(1.0 / q);
  if (!at.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> v, ParseNumberList(at, "--at"));
    if (static_cast<int>(v.size()) != q + r) {
      return absl::InvalidArgumentError(absl::StrCat("--at '", at, "': give ", q,
                                                     " component fractions and ", r,
                                                     " process factor values, comma-separated"));
    }
    const Eigen::RowVectorXd fractions = Eigen::Map<Eigen::RowVectorXd>(v.data(), q);
    slice.point.head(q) = ActualToPseudo(fractions, pc).row(0).transpose();
    if (r > 0) {
      slice.point.tail(r) =
          ActualToCoded(Eigen::Map<Eigen::RowVectorXd>(v.data() + q, r), study.factors)
              .row(0)
              .transpose();
    }
  }
  double held = 0;
  for (int i = 0; i < q; ++i) {
    if (std::find(slice.axes.begin(), slice.axes.end(), i) != slice.axes.end()) continue;
    if (slice.point(i) < -1e-12 || slice.point(i) > 1 + 1e-12) {
      return absl::InvalidArgumentError(
          absl::StrFormat("--at: %s is held outside its bounds [%g, %g]", study.components[i].name,
                          pc.lower[i], pc.upper[i]));
    }
    held += slice.point(i);
  }
  slice.share = 1 - held;
  if (!(slice.share > 1e-9)) {
    return absl::InvalidArgumentError(
        "--at: the held components leave nothing to the three plotted ones");
  }
  return slice;
}

absl::StatusOr<plot::FigureContents> DrawMixtureContour(
    const Study& study, const PseudoComponents& pc, const MixtureFit& fit,
    const ResponseSpec& response, const Eigen::MatrixXd& coordinates, const MixtureSlice& slice,
    const std::string& path) {
  const int q = static_cast<int>(study.components.size());
  const int r = static_cast<int>(study.factors.size());
  plot::TernaryPlot p;
  p.z_label = ResponseLabel(response);
  for (int k = 0; k < 3; ++k) p.corners[k] = study.components[slice.axes[k]].name;
  p.response = [&](const Eigen::Vector3d& b) {
    Eigen::VectorXd x = slice.point;
    for (int k = 0; k < 3; ++k) x(slice.axes[k]) = slice.share * b(k);
    return PredictMixture(fit, x);
  };
  const auto plotted = [&](int i) {
    return std::find(slice.axes.begin(), slice.axes.end(), i) != slice.axes.end();
  };
  int skipped = 0;
  for (Eigen::Index run = 0; run < coordinates.rows(); ++run) {
    bool on = true;
    for (int j = 0; j < q + r; ++j) {
      if (j < q && plotted(j)) continue;
      if (std::abs(coordinates(run, j) - slice.point(j)) > 1e-6) on = false;
    }
    Eigen::Vector3d b;
    for (int k = 0; k < 3; ++k) b(k) = coordinates(run, slice.axes[k]);
    if (!(b.sum() > 1e-12)) {  // none of the three: no point on this plane
      ++skipped;
      continue;
    }
    p.design_points.push_back({b / b.sum(), on});
  }
  std::vector<std::string> notes;
  if (pc.range > 1 - 1e-12) {
    notes.push_back("Axes: the component fractions (every lower bound is 0)");
  } else {
    notes.push_back(absl::StrFormat(
        "Axes: L-pseudocomponents x' = (fraction - L) / %.6g (Design-Expert's coding); a corner "
        "is the blend with that component at L + %.6g%s and the others at their lower bounds",
        pc.range, pc.range * slice.share, slice.share < 1 ? " (of the plotted share)" : ""));
  }
  std::vector<std::string> held;
  for (int i = 0; i < q; ++i) {
    if (plotted(i)) continue;
    held.push_back(absl::StrFormat("%s = %.4g (x'%d = %.4g)", study.components[i].name,
                                   pc.lower[i] + pc.range * slice.point(i), i + 1, slice.point(i)));
  }
  if (!held.empty()) {
    notes.push_back(absl::StrFormat(
        "A slice: %s held, the plotted three sharing %.4g of the pseudocomponents (each "
        "coordinate is its share of that)",
        absl::StrJoin(held, ", "), slice.share));
  }
  std::vector<std::string> process;
  for (int j = 0; j < r; ++j) {
    process.push_back(absl::StrFormat("%s = %g", FactorLabel(study, j),
                                      ToActual(slice.point(q + j), study.factors[j])));
  }
  if (!process.empty()) {
    notes.push_back(absl::StrCat("Process factors at ", absl::StrJoin(process, ", ")));
  }
  if (skipped > 0) {
    notes.push_back(absl::StrCat(skipped,
                                 skipped == 1 ? " run has none of the three components and is"
                                              : " runs have none of the three components and are",
                                 " not drawn"));
  }
  p.axes_note = absl::StrJoin(notes, ". ");
  p.title = p.z_label;
  if (!held.empty()) absl::StrAppend(&p.title, " at ", absl::StrJoin(held, ", "));
  if (!process.empty())
    absl::StrAppend(&p.title, held.empty() ? " at " : ", ", absl::StrJoin(process, ", "));
  return plot::TernaryContourPng(p, path);
}

void PrintFigure(std::ostream& out, const plot::FigureContents& figure) {
  out << "figure: " << figure.path << "\n";
  if (!figure.caption.empty()) out << "  " << figure.caption << "\n";
}

absl::Status MakePlotDir(const std::string& dir, const std::string& flag) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, ": cannot create the directory ", dir, " (", ec.message(), ")"));
  }
  return absl::OkStatus();
}

}  // namespace blendsim::qbd::cli
