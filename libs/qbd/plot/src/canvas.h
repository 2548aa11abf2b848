// Shared PLplot set-up of the qbd charts: colours, opening a stream (pngcairo, svg or pdfcairo
// by the file's extension), the axes frame and labels, legends and colour bars, the pixel box of
// the viewport, the caption file and the check that a file was written. Internal to
// blendsim_qbd_plot.
#ifndef BLENDSIM_QBD_PLOT_CANVAS_H_
#define BLENDSIM_QBD_PLOT_CANVAS_H_

#include <plplot/plstream.h>

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/status.h"
#include "blendsim/qbd/plot.h"

namespace blendsim::qbd::plot {

// Colour map 0 indices set up by Open() (RGB in canvas.cc; docs/qbd.md "Figures").
constexpr int kBlack = 1;
constexpr int kBar = 2;
constexpr int kRed = 3;
constexpr int kShade = 4;  // the overlay's region: yellow (255, 230, 110)
constexpr int kBlue = 5;
constexpr int kGrey = 6;
constexpr int kGreen = 7;  // the design space: hatch and boundary (0, 120, 0)
constexpr int kPurple = 8;
constexpr int kTeal = 9;
constexpr int kOrange = 10;
constexpr int kBrown = 11;
constexpr int kWhite = 12;
// Line colours of the overlay's responses and the perturbation plot's factors, in order.
inline constexpr int kSeries[] = {kRed, kBlue, kPurple, kTeal, kOrange, kBrown, kBlack};
inline constexpr int kSeriesCount = sizeof(kSeries) / sizeof(kSeries[0]);

constexpr int kWidth = 1000, kHeight = 760;

absl::Status CheckWritable(const std::string& path);
std::unique_ptr<plstream> Open(const std::string& path, int width = kWidth, int height = kHeight);
absl::Status Finish(std::unique_ptr<plstream> pls, const std::string& path);
// Writes contents->caption to CaptionPath(path) and records it.
absl::Status WriteCaption(FigureContents* contents);

// Axes box with room for a title, a note line above and a legend line below.
void Frame(plstream& pls, double xmin, double xmax, double ymin, double ymax);
void Labels(plstream& pls, const std::string& x, const std::string& y, const std::string& title,
            const std::string& note, const std::string& legend);
// The current viewport in pixels of a width x height page.
PixelBox ViewportPixels(plstream& pls, int width = kWidth, int height = kHeight);

// cmap1 of the response colour maps: blue (low) through green and pale yellow to orange (high).
void ResponseColours(plstream& pls);

// f[ix][iy] as PLplot wants it, with the grid for pltr1.
struct Field {
  std::vector<std::vector<PLFLT>> rows;
  std::vector<const PLFLT*> ptrs;
  std::vector<PLFLT> xg, yg;
  PLcGrid grid{};
  Field(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const Eigen::MatrixXd& z);
  void Contour(plstream& pls, const std::vector<PLFLT>& levels);
  // Black contours at `levels` (equally spaced), each labelled with as many decimals as the
  // spacing needs and room for the largest |z| in [zmin, zmax].
  void LabelledContours(plstream& pls, const std::vector<double>& levels, double zmin, double zmax);
  // Filled bands between consecutive edges in cmap1 (plshades).
  void Shades(plstream& pls, const std::vector<PLFLT>& edges);
  // One band [lo, hi] in cmap0 colour `colour`, fill pattern `pattern` (0 solid; plpsty).
  void Shade(plstream& pls, double lo, double hi, int colour, int pattern);
};

absl::Status CheckGrid(const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                       const Eigen::MatrixXd& z);

// One legend entry: a line, a filled box, or a symbol.
struct LegendEntry {
  std::string text;
  enum Kind { kLine, kBox, kSymbol } kind = kLine;
  int colour = kBlack;
  int style = 1;       // line style (pllsty) or box pattern (plpsty)
  double width = 1;    // line width
  std::string symbol;  // for kSymbol, e.g. "#(728)"
};
// The legend below the viewport in `columns` columns; returns the texts.
std::vector<std::string> Legend(plstream& pls, const std::vector<LegendEntry>& entries, int columns,
                                double below);
// A cmap1 colour bar right of the viewport for values [lo, hi] with `edges` as its shade
// edges (empty: a gradient); returns its body in pixels.
PixelBox ColourBar(plstream& pls, const std::string& label, const std::vector<PLFLT>& edges,
                   double lo, double hi);

// Design points (black circles; hollow when off the slice) and set points (blue diamonds).
void MarkPoints(plstream& pls, const std::vector<PlotPoint>& design,
                const std::vector<PlotPoint>& set_points, std::vector<LegendEntry>* legend);

}  // namespace blendsim::qbd::plot

#endif  // BLENDSIM_QBD_PLOT_CANVAS_H_
