// Contour and overlay plots of fitted responses over a factor plane.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/plot.h"
#include "canvas.h"

namespace blendsim::qbd::plot {
namespace {

// The plot frame of the plane figures: room for the colour bar on the right and the legend
// below.
void PlaneFrame(plstream& pls, const Eigen::VectorXd& x, const Eigen::VectorXd& y, double right) {
  pls.adv(0);
  pls.vpor(0.10, right, 0.36, 0.91);
  pls.wind(x(0), x(x.size() - 1), y(0), y(y.size() - 1));
}

void PlaneLabels(plstream& pls, const std::string& x, const std::string& y,
                 const std::string& title) {
  pls.col0(kBlack);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls.mtex("b", 2.8, 0.5, 0.5, x.c_str());
  pls.mtex("l", 4.5, 0.5, 0.5, y.c_str());
  pls.mtex("t", 1.5, 0.5, 0.5, title.c_str());
}

absl::Status CheckRegion(const Eigen::MatrixXd& region, const Eigen::MatrixXd& z) {
  if (region.size() != 0 && (region.rows() != z.rows() || region.cols() != z.cols())) {
    return absl::InvalidArgumentError("plot: the region does not match the grid");
  }
  return absl::OkStatus();
}

double InsideFraction(const Eigen::MatrixXd& region) {
  return static_cast<double>((region.array() >= 0).count()) / region.size();
}

// Shades where the plane margin `region` (ny x nx over x, y) is >= 0, in `colour` with hatch
// `pattern` (0 = solid), and records its fraction in c; false when nothing is inside (or the
// figure has no region), so nothing was drawn.
bool ShadeRegion(plstream& pls, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                 const Eigen::MatrixXd& region, int colour, int pattern, FigureContents& c) {
  if (region.size() == 0) return false;
  c.region_fraction = InsideFraction(region);
  c.region = c.region_fraction > 0;
  if (!c.region) return false;
  Field(x, y, region).Shade(pls, 0, std::max(1.0, region.maxCoeff() + 1), colour, pattern);
  return true;
}

std::string Number(double v) { return absl::StrFormat("%g", v); }

// "drug content [%] = 95 (lower limit)", noting a limit the response never reaches here.
std::string LimitText(const std::string& label, double value, bool lower, double zmin,
                      double zmax) {
  const bool reached = value > zmin && value < zmax;
  return absl::StrCat(label, " = ", Number(value), " (", lower ? "lower" : "upper", " limit",
                      reached ? "" : "; not reached on this plane", ")");
}

std::string PointsCaption(const std::vector<PlotPoint>& design,
                          const std::vector<PlotPoint>& set_points) {
  std::vector<std::string> parts;
  if (!design.empty()) {
    parts.push_back(absl::StrCat("Black circles: the ", design.size(),
                                 " design runs (hollow: off this slice, projected)"));
  }
  if (!set_points.empty()) {
    std::vector<std::string> at;
    for (const PlotPoint& p : set_points) at.push_back(absl::StrFormat("(%g, %g)", p.x, p.y));
    parts.push_back(absl::StrCat(parts.empty() ? "Blue" : "blue", " diamonds: the set point",
                                 set_points.size() == 1 ? " " : "s ", absl::StrJoin(at, ", ")));
  }
  return parts.empty() ? "" : absl::StrCat(" ", absl::StrJoin(parts, "; "), ".");
}

}  // namespace

absl::StatusOr<FigureContents> ContourPng(const ContourPlot& plot, const std::string& path) {
  BLENDSIM_RETURN_IF_ERROR(CheckGrid(plot.x, plot.y, plot.z));
  BLENDSIM_RETURN_IF_ERROR(CheckRegion(plot.region, plot.z));
  BLENDSIM_RETURN_IF_ERROR(CheckWritable(path));
  FigureContents c;
  c.path = path;
  c.title = plot.title;
  c.x_label = plot.x_label;
  c.y_label = plot.y_label;
  const double zmin = plot.z.minCoeff(), zmax = plot.z.maxCoeff();
  c.levels = RoundLevels(zmin, zmax, plot.levels);
  auto pls = Open(path);
  ResponseColours(*pls);
  PlaneFrame(*pls, plot.x, plot.y, 0.78);
  c.plot_box = ViewportPixels(*pls);
  Field field(plot.x, plot.y, plot.z);
  std::vector<PLFLT> edges = {zmin};
  edges.insert(edges.end(), c.levels.begin(), c.levels.end());
  edges.push_back(zmax > zmin ? zmax : zmin + 1);
  field.Shades(*pls, edges);
  std::vector<LegendEntry> legend;
  if (ShadeRegion(*pls, plot.x, plot.y, plot.region, kGreen, 3, c)) {
    pls->col0(kGreen);
    pls->width(3);
    Field(plot.x, plot.y, plot.region).Contour(*pls, {0.0});
    pls->width(1);
    legend.push_back({"design space", LegendEntry::kBox, kGreen, 3, 1, ""});
  }
  field.LabelledContours(*pls, c.levels, zmin, zmax);
  const double step = c.levels.size() > 1 ? c.levels[1] - c.levels[0] : 0;
  const int decimals = StepDecimals(step);
  std::vector<std::string> limit_texts;
  for (const LimitLine& l : plot.limits) {
    pls->col0(kRed);
    pls->width(3);
    pls->lsty(2);
    field.Contour(*pls, {l.value});
    pls->lsty(1);
    pls->width(1);
    const bool reached = l.value > zmin && l.value < zmax;
    std::string text = l.label;
    if (!reached) {
      // "... (upper limit)" -> "... (upper limit; not reached on this plane)"
      const bool closes = !text.empty() && text.back() == ')';
      if (closes) text.pop_back();
      absl::StrAppend(&text, closes ? "; " : " (", "not reached on this plane)");
    }
    legend.push_back({text, LegendEntry::kLine, kRed, 2, 3, ""});
    limit_texts.push_back(text);
  }
  MarkPoints(*pls, plot.design_points, plot.set_points, &legend);
  c.design_points = static_cast<int>(plot.design_points.size());
  c.set_points = static_cast<int>(plot.set_points.size());
  PlaneLabels(*pls, plot.x_label, plot.y_label, plot.title);
  c.colour_bar_box = ColourBar(*pls, plot.z_label, edges, zmin, zmax);
  c.colour_bar = true;
  c.colour_bar_label = plot.z_label;
  c.legend = Legend(*pls, legend, 1, 0.17);
  BLENDSIM_RETURN_IF_ERROR(Finish(std::move(pls), path));

  std::string caption = absl::StrCat(
      "Colour and labelled contours: predicted ", plot.z_label, " over ", plot.x_label, " and ",
      plot.y_label, plot.title.empty() ? "" : absl::StrCat(" (", plot.title, ")"), "; contours ");
  if (c.levels.empty()) {
    absl::StrAppend(&caption, "none (the response is flat here).");
  } else {
    absl::StrAppend(&caption, "every ", absl::StrFormat("%.*f", decimals, step), " from ",
                    absl::StrFormat("%.*f", decimals, c.levels.front()), " to ",
                    absl::StrFormat("%.*f", decimals, c.levels.back()), ".");
  }
  if (plot.region.size() != 0) {
    if (c.region) {
      absl::StrAppend(&caption, " Hatched green inside the green line: the design space, where ",
                      plot.region_rule,
                      absl::StrFormat(" (%.1f %% of the plotted plane).", 100 * c.region_fraction));
    } else {
      absl::StrAppend(&caption, " Nothing is hatched: no point of this plane meets ",
                      plot.region_rule, ".");
    }
  }
  if (!limit_texts.empty()) {
    absl::StrAppend(&caption, " Red dashed: ", absl::StrJoin(limit_texts, "; "), ".");
  }
  absl::StrAppend(&caption, PointsCaption(plot.design_points, plot.set_points));
  c.caption = caption;
  BLENDSIM_RETURN_IF_ERROR(WriteCaption(&c));
  return c;
}

absl::StatusOr<FigureContents> OverlayPng(const OverlayPlot& plot, const std::string& path) {
  if (plot.responses.empty()) return absl::InvalidArgumentError("overlay: no responses");
  for (const OverlayResponse& r : plot.responses) {
    BLENDSIM_RETURN_IF_ERROR(CheckGrid(plot.x, plot.y, r.z));
  }
  BLENDSIM_RETURN_IF_ERROR(CheckRegion(plot.region, plot.responses[0].z));
  BLENDSIM_RETURN_IF_ERROR(CheckWritable(path));
  FigureContents c;
  c.path = path;
  c.title = plot.title;
  c.x_label = plot.x_label;
  c.y_label = plot.y_label;
  auto pls = Open(path);
  PlaneFrame(*pls, plot.x, plot.y, 0.92);
  c.plot_box = ViewportPixels(*pls);
  std::vector<LegendEntry> legend;
  if (ShadeRegion(*pls, plot.x, plot.y, plot.region, kShade, 0, c)) {
    legend.push_back({"every limit met", LegendEntry::kBox, kShade, 0, 1, ""});
  }
  std::vector<std::string> limit_texts;
  for (size_t i = 0; i < plot.responses.size(); ++i) {
    const OverlayResponse& r = plot.responses[i];
    const int colour = kSeries[i % kSeriesCount];
    const double zmin = r.z.minCoeff(), zmax = r.z.maxCoeff();
    Field field(plot.x, plot.y, r.z);
    for (const bool lower : {true, false}) {
      const double v = lower ? r.lower : r.upper;
      if (!std::isfinite(v)) continue;
      pls->col0(colour);
      pls->width(3);
      pls->lsty(lower ? 1 : 2);
      field.Contour(*pls, {v});
      pls->lsty(1);
      pls->width(1);
      const std::string text = LimitText(r.label, v, lower, zmin, zmax);
      legend.push_back({text, LegendEntry::kLine, colour, lower ? 1 : 2, 3, ""});
      limit_texts.push_back(text);
    }
  }
  MarkPoints(*pls, plot.design_points, plot.set_points, &legend);
  c.design_points = static_cast<int>(plot.design_points.size());
  c.set_points = static_cast<int>(plot.set_points.size());
  PlaneLabels(*pls, plot.x_label, plot.y_label, plot.title);
  c.legend = Legend(*pls, legend, 1, 0.17);
  BLENDSIM_RETURN_IF_ERROR(Finish(std::move(pls), path));

  std::string caption =
      absl::StrCat("Overlay of the limits over ", plot.x_label, " and ", plot.y_label,
                   plot.title.empty() ? "" : absl::StrCat(" (", plot.title, ")"), ".");
  if (plot.region.size() != 0) {
    if (c.region) {
      absl::StrAppend(&caption, " Shaded yellow: where ", plot.region_rule,
                      absl::StrFormat(" (%.1f %% of the plotted plane).", 100 * c.region_fraction));
    } else {
      absl::StrAppend(&caption, " Nothing is shaded: no point of this plane meets ",
                      plot.region_rule, ".");
    }
  }
  if (!limit_texts.empty()) {
    absl::StrAppend(&caption, " Lines (solid lower, dashed upper, one colour per response): ",
                    absl::StrJoin(limit_texts, "; "), ".");
  }
  absl::StrAppend(&caption, PointsCaption(plot.design_points, plot.set_points));
  c.caption = caption;
  BLENDSIM_RETURN_IF_ERROR(WriteCaption(&c));
  return c;
}

}  // namespace blendsim::qbd::plot
