// Ternary contour plots of a response over three mixture components.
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

const double kTriangleHeight = std::sqrt(3.0) / 2;

void Segment(plstream& pls, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector2d p = TernaryToPlane(a), q = TernaryToPlane(b);
  PLFLT x[2] = {p.x(), q.x()}, y[2] = {p.y(), q.y()};
  pls.line(2, x, y);
}

}  // namespace

Eigen::Vector2d TernaryToPlane(const Eigen::Vector3d& b) {
  return Eigen::Vector2d(b(1) + b(2) / 2, b(2) * kTriangleHeight);
}

Eigen::Vector3d PlaneToTernary(double x, double y) {
  const double b3 = y / kTriangleHeight;
  const double b2 = x - b3 / 2;
  return Eigen::Vector3d(1 - b2 - b3, b2, b3);
}

absl::StatusOr<FigureContents> TernaryContourPng(const TernaryPlot& plot, const std::string& path) {
  if (!plot.response) return absl::InvalidArgumentError("plot: no response to draw");
  if (plot.grid < 21 || plot.grid > 1001) {
    return absl::InvalidArgumentError(
        absl::StrCat("plot: the ternary grid must be in [21, 1001], got ", plot.grid));
  }
  BLENDSIM_RETURN_IF_ERROR(CheckWritable(path));
  const int nx = plot.grid;
  const int ny = std::max(2, static_cast<int>(std::lround((nx - 1) * kTriangleHeight)) + 1);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(nx, 0, 1);
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(ny, 0, kTriangleHeight);
  Eigen::MatrixXd z(ny, nx);
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector3d b = PlaneToTernary(x(i), y(j));
      z(j, i) = plot.response(b);
      if (b.minCoeff() >= -1e-9 && std::isfinite(z(j, i))) {
        zmin = std::min(zmin, z(j, i));
        zmax = std::max(zmax, z(j, i));
      }
    }
  }
  if (!std::isfinite(zmin)) return absl::InvalidArgumentError("plot: the response is not finite");
  FigureContents c;
  c.path = path;
  c.title = plot.title;
  c.labels.assign(plot.corners.begin(), plot.corners.end());
  c.levels = RoundLevels(zmin, zmax, plot.levels);
  auto pls = Open(path);
  ResponseColours(*pls);
  pls->adv(0);
  // The window has a margin round the triangle so that the marks at its corners and edges are
  // not clipped; plot_box is the triangle's bounding box in pixels.
  constexpr double kMargin = 0.04;
  pls->vpas(0.10, 0.78, 0.28, 0.88, (kTriangleHeight + 2 * kMargin) / (1 + 2 * kMargin));
  pls->wind(-kMargin, 1 + kMargin, -kMargin, kTriangleHeight + kMargin);
  {
    const PixelBox vp = ViewportPixels(*pls);
    const double sx = (vp.x1 - vp.x0) / (1 + 2 * kMargin);
    const double sy = (vp.y1 - vp.y0) / (kTriangleHeight + 2 * kMargin);
    c.plot_box = {vp.x0 + static_cast<int>(std::lround(kMargin * sx)),
                  vp.y0 + static_cast<int>(std::lround(kMargin * sy)),
                  vp.x1 - static_cast<int>(std::lround(kMargin * sx)),
                  vp.y1 - static_cast<int>(std::lround(kMargin * sy))};
  }
  Field field(x, y, z);
  std::vector<PLFLT> edges = {zmin};
  edges.insert(edges.end(), c.levels.begin(), c.levels.end());
  edges.push_back(zmax > zmin ? zmax : zmin + 1);
  field.Shades(*pls, edges);
  pls->col0(kGrey);
  pls->lsty(3);
  for (int k = 0; k < 3; ++k) {
    for (int step = 1; step <= 4; ++step) {
      const double v = 0.2 * step;
      Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
      a(k) = b(k) = v;
      a((k + 1) % 3) = 1 - v;
      b((k + 2) % 3) = 1 - v;
      Segment(*pls, a, b);
    }
  }
  pls->lsty(1);
  field.LabelledContours(*pls, c.levels, zmin, zmax);
  const double step = c.levels.size() > 1 ? c.levels[1] - c.levels[0] : 0;
  const int decimals = StepDecimals(step);
  // Outside the triangle: white, past the grid's edges so no antialiased seam is left.
  pls->col0(kWhite);
  const double m = kMargin, top = kTriangleHeight + kMargin;
  PLFLT left_x[5] = {-m, 0, 0.5, 0.5, -m}, left_y[5] = {0, 0, kTriangleHeight, top, top};
  PLFLT right_x[5] = {1 + m, 1, 0.5, 0.5, 1 + m}, right_y[5] = {0, 0, kTriangleHeight, top, top};
  pls->fill(5, left_x, left_y);
  pls->fill(5, right_x, right_y);
  pls->col0(kBlack);
  pls->width(2);
  const Eigen::Matrix3d corner = Eigen::Matrix3d::Identity();
  for (int k = 0; k < 3; ++k) Segment(*pls, corner.col(k), corner.col((k + 1) % 3));
  pls->width(1);
  std::vector<PlotPoint> marks;
  for (const TernaryPoint& p : plot.design_points) {
    const Eigen::Vector2d xy = TernaryToPlane(p.shares);
    marks.push_back({xy.x(), xy.y(), p.on_slice});
  }
  std::vector<LegendEntry> legend;
  MarkPoints(*pls, marks, {}, &legend);
  c.design_points = static_cast<int>(marks.size());
  pls->col0(kBlack);
  pls->mtex("b", 1.6, 0.0, 0.5, plot.corners[0].c_str());
  pls->mtex("b", 1.6, 1.0, 0.5, plot.corners[1].c_str());
  pls->mtex("t", 0.8, 0.5, 0.5, plot.corners[2].c_str());
  pls->mtex("t", 3.0, 0.5, 0.5, plot.title.c_str());
  c.colour_bar_box = ColourBar(*pls, plot.z_label, edges, zmin, zmax);
  c.colour_bar = true;
  c.colour_bar_label = plot.z_label;
  if (!legend.empty()) c.legend = Legend(*pls, legend, 1, 0.12);
  BLENDSIM_RETURN_IF_ERROR(Finish(std::move(pls), path));

  std::string caption = absl::StrCat(
      "Colour and labelled contours: predicted ", plot.z_label, " over the ternary plane of ",
      plot.corners[0], " (bottom left), ", plot.corners[1], " (bottom right) and ", plot.corners[2],
      " (top)",
      plot.title.empty() || plot.title == plot.z_label ? "" : absl::StrCat(" (", plot.title, ")"),
      "; contours ");
  if (c.levels.empty()) {
    absl::StrAppend(&caption, "none (the response is flat here).");
  } else {
    absl::StrAppend(&caption, "every ", absl::StrFormat("%.*f", decimals, step), " from ",
                    absl::StrFormat("%.*f", decimals, c.levels.front()), " to ",
                    absl::StrFormat("%.*f", decimals, c.levels.back()), ".");
  }
  if (!plot.axes_note.empty()) absl::StrAppend(&caption, " ", plot.axes_note, ".");
  absl::StrAppend(&caption,
                  " Grey dotted lines: every 0.2 of each coordinate (0 on the opposite edge, 1 at "
                  "the corner).");
  if (!marks.empty()) {
    absl::StrAppend(&caption, " Black circles: the ", marks.size(),
                    " design runs (hollow: off this slice, projected).");
  }
  c.caption = caption;
  BLENDSIM_RETURN_IF_ERROR(WriteCaption(&c));
  return c;
}

}  // namespace blendsim::qbd::plot
