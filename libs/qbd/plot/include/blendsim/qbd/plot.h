// PNG figures of QbD results through PLplot (pngcairo driver): Pareto chart, contour plot of one
// response with its limits and the design space, overlay of every response's limits with the
// region meeting all of them, 3D surface, perturbation and interaction plots, failure-
// probability map, fitted-line plot (docs/qbd.md "Figures").
//
// Inputs are plain data in actual units (the model plots take the fit and the factor box);
// each call writes one PNG and, for the figures with a caption, the caption beside it
// (CaptionPath). Each returns what it drew (FigureContents) so that tests check the levels,
// the legend, the colour bar and the marked points rather than only that a file exists.
// PLplot keeps global state: do not call these functions from several threads at once.
#ifndef BLENDSIM_QBD_PLOT_H_
#define BLENDSIM_QBD_PLOT_H_

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/fmea.h"
#include "blendsim/qbd/response_surface.h"
#include "blendsim/qbd/validation.h"

namespace blendsim::qbd::plot {

// A rectangle in PNG pixels (x right, y down from the top-left corner).
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// What a figure function drew.
struct FigureContents {
  std::string path, caption_path;  // caption_path empty when no caption file was written
  std::string title, x_label, y_label;
  std::vector<double> levels;       // contour levels drawn and labelled
  std::vector<std::string> legend;  // legend entries, in order
  std::vector<std::string> labels;  // category labels as drawn (Pareto: truncated to fit)
  bool colour_bar = false;
  std::string colour_bar_label;
  int design_points = 0;       // marked design runs
  int set_points = 0;          // marked set points
  int series = 0;              // curves drawn (perturbation, interaction)
  bool region = false;         // a region (design space) was drawn
  double region_fraction = 0;  // fraction of the plane's evaluation grid inside the region
  PixelBox plot_box;           // the axes frame
  PixelBox colour_bar_box;     // the colour bar's body, when drawn
  std::string caption;         // what is shaded and which limits; true of the picture
};

// The PLplot driver a figure path asks for by its extension (any case): .png pngcairo, .svg
// svg (SVG 1.1, text as <text> elements), .pdf pdfcairo; nullptr for any other extension.
const char* DriverForPath(const std::string& path);
// Refuses a path whose extension no driver writes: InvalidArgument naming `flag`, the path and
// the allowed extensions (.png, .svg, .pdf).
absl::Status CheckPlotPath(const std::string& path, const std::string& flag);
// FILE.png -> FILE.txt (the caption beside the figure).
std::string CaptionPath(const std::string& png_path);

// Round contour levels: multiples of a 1-2-5 step (1, 2, 5 x 10^k, the smallest not below
// (hi - lo) / target) strictly inside (lo, hi). Empty unless lo < hi (both finite).
std::vector<double> RoundLevels(double lo, double hi, int target = 10);
// Decimals that print every multiple of `step` exactly (1 -> 0, 0.5 -> 1, 0.02 -> 2).
int StepDecimals(double step);
// An axis label from a column name: words split at '_', a unit suffix in brackets and a few
// acronyms upper-cased: "fill_level_pct" -> "fill level [%]", "speed_rpm" -> "speed [rpm]",
// "cu_pct" -> "CU [%]", "carr_index" -> "Carr index".
std::string QuantityLabel(const std::string& column);

// Bars of RPN (left axis), cumulative percent line (right axis), dashed threshold line. Labels
// longer than 28 characters are shortened ("..."), drawn vertically, with a bottom margin sized
// to the longest.
absl::StatusOr<FigureContents> ParetoPng(const ParetoChart& chart, const std::string& title,
                                         const std::string& path);

struct PlotPoint {
  double x = 0, y = 0;   // actual units
  bool on_slice = true;  // design run: the other factors sit at the slice's values
};

// A contour of z at a specification limit, drawn red and named in the legend.
struct LimitLine {
  std::string label;  // e.g. "drug content [%] = 95 (lower limit)"
  double value = 0;
};

struct ContourPlot {
  std::string title = {}, x_label = {}, y_label = {};
  std::string z_label = {};  // the response with its unit: the colour bar's label
  Eigen::VectorXd x = {};    // nx coordinates [actual units], increasing, evenly spaced
  Eigen::VectorXd y = {};    // ny
  Eigen::MatrixXd z = {};    // ny x nx response values (a fine evaluation of the model)
  std::vector<LimitLine> limits = {};
  // ny x nx, >= 0 inside the design space (e.g. Plane::margin); empty = no region. Its zero
  // contour, interpolated on this grid, is the drawn boundary.
  Eigen::MatrixXd region = {};
  std::string region_rule = {};  // caption text, "the mean prediction meets ..."
  std::vector<PlotPoint> design_points = {}, set_points = {};
  int levels = 10;  // target number of contour levels (RoundLevels)
};
// Filled contours with labelled round levels and a colour bar; the limits as red dashed
// contours; the design space hatched green inside a green boundary; design points (black
// circles, hollow when off the slice) and set points (blue diamonds); a legend below.
absl::StatusOr<FigureContents> ContourPng(const ContourPlot& plot, const std::string& path);

struct OverlayResponse {
  std::string label;  // response with its unit
  Eigen::MatrixXd z;  // ny x nx
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};
struct OverlayPlot {
  std::string title = {}, x_label = {}, y_label = {};
  Eigen::VectorXd x = {}, y = {};
  std::vector<OverlayResponse> responses = {};
  Eigen::MatrixXd region = {};  // ny x nx, >= 0 where every response meets its limits
  std::string region_rule = {};
  std::vector<PlotPoint> design_points = {}, set_points = {};
};
// Every finite limit of every response as a contour (one colour per response; solid lower,
// dashed upper), the region meeting all of them shaded yellow, points as in ContourPng.
absl::StatusOr<FigureContents> OverlayPng(const OverlayPlot& plot, const std::string& path);

// The model plots evaluate the fit themselves: factors give names (labels) and the box,
// `reference` is the coded point the sweeps pass through and the slice of the surface.
struct ModelPlot {
  std::string title = {}, response_label = {};
  const ResponseSurfaceFit* fit = nullptr;      // not owned
  std::vector<std::string> factor_labels = {};  // one per factor, with units
  std::vector<Factor> factors = {};
  Eigen::VectorXd reference = {};  // coded, one per factor
  int axis_x = 0, axis_y = 1;      // surface: the two factors; interaction: x and the other
};
// plsurf3d of the mean prediction over axis_x x axis_y (the others at the reference), coloured
// by height, with a colour bar.
absl::StatusOr<FigureContents> SurfacePng(const ModelPlot& plot, const std::string& path);
// One line per factor: the mean prediction as that factor moves from coded -1 to +1 through
// the reference point, the others held there.
absl::StatusOr<FigureContents> PerturbationPng(const ModelPlot& plot, const std::string& path);
// The mean prediction against factor axis_x (actual units) with factor axis_y at its low and
// at its high value, the others at the reference: two lines.
absl::StatusOr<FigureContents> InteractionPng(const ModelPlot& plot, const std::string& path);

struct ProbabilityMapPlot {
  std::string title = {}, x_label = {}, y_label = {};
  std::string scenario = {};  // the noise model, e.g. "coefficients t, residual noise"
  int draws = 0;              // Monte Carlo draws per grid point
  Eigen::VectorXd x = {}, y = {};
  Eigen::MatrixXd probability = {};  // ny x nx, in [0, 1]
  double limit = 0.01;               // the operating-space boundary is drawn at this level
};
// Cells coloured by failure probability with a colour bar 0..1; the black contour at `limit`;
// the title names the scenario and the draws.
absl::StatusOr<FigureContents> FailureMapPng(const ProbabilityMapPlot& plot,
                                             const std::string& path);

// Ternary (simplex) coordinates b = (b1, b2, b3), sum 1, on the plane of the unit-side triangle
// with corner 1 at (0, 0) bottom left, corner 2 at (1, 0) bottom right, corner 3 at
// (1/2, sqrt(3)/2) on top: (x, y) = (b2 + b3 / 2, b3 sqrt(3) / 2). Points outside the triangle
// have a negative coordinate.
Eigen::Vector2d TernaryToPlane(const Eigen::Vector3d& b);
Eigen::Vector3d PlaneToTernary(double x, double y);

struct TernaryPoint {
  Eigen::Vector3d shares = Eigen::Vector3d::Zero();  // ternary coordinates, sum 1
  bool on_slice = true;  // false: a run off the plotted slice, projected (hollow)
};
struct TernaryPlot {
  std::string title = {};
  std::array<std::string, 3> corners = {};  // corner 1 (bottom left), 2 (bottom right), 3 (top)
  std::string z_label = {};                 // the response with its unit: the colour bar's label
  std::string axes_note = {};  // caption: what the three coordinates are, the slice held
  // The response at ternary coordinates (called on a grid over the triangle's bounding box, so
  // also just outside the triangle, where it is drawn over in white).
  std::function<double(const Eigen::Vector3d&)> response = {};
  std::vector<TernaryPoint> design_points = {};
  int grid = 201;   // evaluation nodes along the base (and sqrt(3)/2 as many up), 21..1001
  int levels = 10;  // target number of contour levels (RoundLevels)
};
// Ternary contour plot: filled bands with labelled round levels (RoundLevels over the values
// inside the triangle) and a colour bar, grey dotted lines every 0.2 of each coordinate, the
// triangle outlined with the corner labels, nothing coloured outside it, the design runs
// marked (black circles, hollow when off the slice) and named in a legend. FigureContents:
// labels = the corners, plot_box = the triangle's bounding box in pixels (corner 1 at its
// bottom left; the frame has a margin round it).
absl::StatusOr<FigureContents> TernaryContourPng(const TernaryPlot& plot, const std::string& path);

// Fraction-of-design-space curve (Zahran, Anderson-Cook & Myers 2003): the SPV not exceeded
// on each fraction of the region, with the line SPV = p (p model terms: no design has a smaller
// maximum SPV, Kiefer-Wolfowitz) and the median and maximum of the curve named in the legend.
struct FdsPlot {
  std::string title;
  std::vector<double> fraction, spv;  // increasing fraction in [0, 1], at least 2 points
  int parameters = 0;                 // p
};
absl::StatusOr<FigureContents> FdsPng(const FdsPlot& plot, const std::string& path);

struct FittedLinePlot {
  std::string title, x_label, y_label;
  Eigen::VectorXd x, y;  // observations
  LineFit fit;
  std::vector<BandPoint> bands;  // increasing x
};
absl::Status FittedLinePng(const FittedLinePlot& plot, const std::string& path);

}  // namespace blendsim::qbd::plot

#endif  // BLENDSIM_QBD_PLOT_H_
