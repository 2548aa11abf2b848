#include "canvas.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/qbd/plot.h"

namespace blendsim::qbd::plot {

absl::Status CheckWritable(const std::string& path) {
  std::ofstream probe(path, std::ios::binary | std::ios::trunc);
  if (!probe) return absl::InvalidArgumentError(absl::StrCat("--plot: cannot write ", path));
  return absl::OkStatus();
}

std::unique_ptr<plstream> Open(const std::string& path, int width, int height) {
  auto pls = std::make_unique<plstream>();
  const char* driver = DriverForPath(path);
  pls->sdev(driver != nullptr ? driver : "pngcairo");
  pls->sfnam(path.c_str());
  pls->setopt("geometry", absl::StrFormat("%dx%d", width, height).c_str());
  pls->scolbg(255, 255, 255);
  pls->scmap0n(16);
  pls->init();
  pls->scol0(kBlack, 0, 0, 0);
  pls->scol0(kBar, 70, 130, 180);
  pls->scol0(kRed, 210, 30, 30);
  pls->scol0(kShade, 255, 230, 110);
  pls->scol0(kBlue, 31, 90, 180);
  pls->scol0(kGrey, 150, 150, 150);
  pls->scol0(kGreen, 0, 120, 0);
  pls->scol0(kPurple, 130, 80, 170);
  pls->scol0(kTeal, 0, 128, 128);
  pls->scol0(kOrange, 240, 120, 20);
  pls->scol0(kBrown, 140, 85, 50);
  pls->scol0(kWhite, 255, 255, 255);
  pls->col0(kBlack);
  return pls;
}

absl::Status Finish(std::unique_ptr<plstream> pls, const std::string& path) {
  pls.reset();  // plend1: flushes the file
  std::error_code ec;
  if (std::filesystem::file_size(path, ec) == 0 || ec) {
    return absl::InternalError(absl::StrCat("--plot: PLplot wrote nothing to ", path));
  }
  return absl::OkStatus();
}

absl::Status WriteCaption(FigureContents* contents) {
  const std::string path = CaptionPath(contents->path);
  std::ofstream out(path, std::ios::trunc);
  out << contents->caption << "\n";
  if (!out) return absl::InvalidArgumentError(absl::StrCat("--plot: cannot write ", path));
  contents->caption_path = path;
  return absl::OkStatus();
}

void Frame(plstream& pls, double xmin, double xmax, double ymin, double ymax) {
  pls.adv(0);
  pls.vpor(0.12, 0.92, 0.17, 0.85);
  pls.wind(xmin, xmax, ymin, ymax);
}

void Labels(plstream& pls, const std::string& x, const std::string& y, const std::string& title,
            const std::string& note, const std::string& legend) {
  pls.col0(kBlack);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls.mtex("b", 3.0, 0.5, 0.5, x.c_str());
  pls.mtex("l", 5.0, 0.5, 0.5, y.c_str());
  pls.mtex("t", 2.2, 0.5, 0.5, title.c_str());
  pls.schr(0, 0.75);
  if (!note.empty()) pls.mtex("t", 0.8, 0.5, 0.5, note.c_str());
  if (!legend.empty()) pls.mtex("b", 7.0, 0.5, 0.5, legend.c_str());
  pls.schr(0, 1.0);
}

PixelBox ViewportPixels(plstream& pls, int width, int height) {
  PLFLT x0, x1, y0, y1;
  pls.gvpd(x0, x1, y0, y1);  // normalised device coordinates, y up
  return {static_cast<int>(x0 * width), static_cast<int>((1 - y1) * height),
          static_cast<int>(x1 * width), static_cast<int>((1 - y0) * height)};
}

void ResponseColours(plstream& pls) {
  const PLFLT pos[4] = {0, 0.35, 0.7, 1};
  const PLFLT r[4] = {0.45, 0.60, 0.98, 0.94};
  const PLFLT g[4] = {0.60, 0.84, 0.93, 0.55};
  const PLFLT b[4] = {0.92, 0.62, 0.55, 0.35};
  pls.scmap1n(256);
  pls.scmap1l(true, 4, pos, r, g, b);
}

Field::Field(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const Eigen::MatrixXd& z)
    : rows(x.size(), std::vector<PLFLT>(y.size())),
      xg(x.data(), x.data() + x.size()),
      yg(y.data(), y.data() + y.size()) {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    for (Eigen::Index j = 0; j < y.size(); ++j) rows[i][j] = z(j, i);
    ptrs.push_back(rows[i].data());
  }
  grid.xg = xg.data();
  grid.yg = yg.data();
  grid.nx = static_cast<PLINT>(xg.size());
  grid.ny = static_cast<PLINT>(yg.size());
}

void Field::Contour(plstream& pls, const std::vector<PLFLT>& levels) {
  if (levels.empty()) return;
  pls.cont(ptrs.data(), grid.nx, grid.ny, 1, grid.nx, 1, grid.ny, levels.data(),
           static_cast<PLINT>(levels.size()), plcallback::tr1, &grid);
}

void Field::LabelledContours(plstream& pls, const std::vector<double>& levels, double zmin,
                             double zmax) {
  const double step = levels.size() > 1 ? levels[1] - levels[0] : 0;
  const int decimals = StepDecimals(step);
  const double largest = std::max(std::abs(zmin), std::abs(zmax));
  const int integer_digits =
      largest >= 1 ? static_cast<int>(std::floor(std::log10(largest))) + 1 : 1;
  pls.col0(kBlack);
  pls.setcontlabelformat(5, std::max(1, integer_digits + decimals));
  pls.setcontlabelparam(0.008, 0.7, 0.15, 1);
  Contour(pls, std::vector<PLFLT>(levels.begin(), levels.end()));
  pls.setcontlabelparam(0.008, 0.7, 0.15, 0);
}

void Field::Shades(plstream& pls, const std::vector<PLFLT>& edges) {
  pls.shades(ptrs.data(), grid.nx, grid.ny, nullptr, xg.front(), xg.back(), yg.front(), yg.back(),
             edges.data(), static_cast<PLINT>(edges.size()), 1, 0, 0, plcallback::fill, false,
             plcallback::tr1, &grid);
}

void Field::Shade(plstream& pls, double lo, double hi, int colour, int pattern) {
  pls.psty(pattern);
  pls.shade(ptrs.data(), grid.nx, grid.ny, nullptr, xg.front(), xg.back(), yg.front(), yg.back(),
            lo, hi, 0, colour, 1.5, 0, 0, 0, 0, plcallback::fill, false, plcallback::tr1, &grid);
  pls.psty(0);
}

absl::Status CheckGrid(const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                       const Eigen::MatrixXd& z) {
  if (x.size() < 2 || y.size() < 2 || z.rows() != y.size() || z.cols() != x.size()) {
    return absl::InvalidArgumentError("plot: grid sizes do not match the values");
  }
  return absl::OkStatus();
}

std::vector<std::string> Legend(plstream& pls, const std::vector<LegendEntry>& entries, int columns,
                                double below) {
  const int n = static_cast<int>(entries.size());
  std::vector<std::string> texts;
  if (n == 0) return texts;
  std::vector<PLINT> opt(n), text_colours(n, kBlack), box_colours(n), box_patterns(n),
      line_colours(n), line_styles(n), symbol_colours(n), symbol_numbers(n, 1);
  std::vector<PLFLT> box_scales(n, 0.8), box_widths(n, 1), line_widths(n), symbol_scales(n, 1.0);
  std::vector<const char*> text(n), symbols(n);
  for (int i = 0; i < n; ++i) {
    const LegendEntry& e = entries[i];
    texts.push_back(e.text);
    text[i] = e.text.c_str();
    symbols[i] = e.symbol.c_str();
    opt[i] = e.kind == LegendEntry::kLine  ? PL_LEGEND_LINE
             : e.kind == LegendEntry::kBox ? PL_LEGEND_COLOR_BOX
                                           : PL_LEGEND_SYMBOL;
    box_colours[i] = line_colours[i] = symbol_colours[i] = e.colour;
    box_patterns[i] = e.kind == LegendEntry::kBox ? e.style : 0;
    line_styles[i] = e.kind == LegendEntry::kLine ? e.style : 1;
    line_widths[i] = e.width;
  }
  const int rows = (n + columns - 1) / columns;
  PLFLT w, h;
  pls.schr(0, columns == 1 ? 0.85 : 0.8);
  pls.legend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX | PL_LEGEND_ROW_MAJOR,
             PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE, 0, below, 0.12, kWhite, kGrey, 1, rows,
             columns, n, opt.data(), 1.0, 0.8, 1.8, 0, text_colours.data(), text.data(),
             box_colours.data(), box_patterns.data(), box_scales.data(), box_widths.data(),
             line_colours.data(), line_styles.data(), line_widths.data(), symbol_colours.data(),
             symbol_scales.data(), symbol_numbers.data(), symbols.data());
  pls.schr(0, 1.0);
  return texts;
}

PixelBox ColourBar(plstream& pls, const std::string& label, const std::vector<PLFLT>& edges,
                   double lo, double hi) {
  const PixelBox vp = ViewportPixels(pls);
  PLINT label_opts[1] = {PL_COLORBAR_LABEL_RIGHT};
  const char* labels[1] = {label.c_str()};
  const char* axis_opts[1] = {"bcvtm"};
  PLFLT ticks[1] = {0};
  PLINT sub_ticks[1] = {0};
  std::vector<PLFLT> values = edges.empty() ? std::vector<PLFLT>{lo, hi} : edges;
  PLINT n_values[1] = {static_cast<PLINT>(values.size())};
  const PLFLT* value_rows[1] = {values.data()};
  constexpr double kOffset = 0.03, kLength = 0.04;  // of the viewport width
  PLFLT w, h;
  pls.schr(0, 0.8);
  pls.colorbar(&w, &h, edges.empty() ? PL_COLORBAR_GRADIENT : PL_COLORBAR_SHADE,
               PL_POSITION_RIGHT | PL_POSITION_OUTSIDE, kOffset, 0, kLength, 1.0, kWhite, kBlack, 1,
               0, 0, 0, 0, 1, label_opts, labels, 1, axis_opts, ticks, sub_ticks, n_values,
               value_rows);
  pls.schr(0, 1.0);
  const int vw = vp.x1 - vp.x0;
  return {vp.x1 + static_cast<int>(kOffset * vw), vp.y0,
          vp.x1 + static_cast<int>((kOffset + kLength) * vw), vp.y1};
}

void MarkPoints(plstream& pls, const std::vector<PlotPoint>& design,
                const std::vector<PlotPoint>& set_points, std::vector<LegendEntry>* legend) {
  bool on = false, off = false;
  pls.col0(kBlack);
  for (const PlotPoint& p : design) {
    pls.string(1, &p.x, &p.y, p.on_slice ? "●" : "○");
    (p.on_slice ? on : off) = true;
  }
  if (on) legend->push_back({"design runs on this slice", LegendEntry::kSymbol, kBlack, 1, 1, "●"});
  if (off) {
    legend->push_back(
        {"design runs off this slice (projected)", LegendEntry::kSymbol, kBlack, 1, 1, "○"});
  }
  pls.col0(kBlue);
  pls.schr(0, 1.6);
  for (const PlotPoint& p : set_points) pls.string(1, &p.x, &p.y, "◆");
  pls.schr(0, 1.0);
  pls.col0(kBlack);
  if (!set_points.empty()) {
    legend->push_back({set_points.size() == 1 ? "set point" : "set points", LegendEntry::kSymbol,
                       kBlue, 1, 1, "◆"});
  }
}

}  // namespace blendsim::qbd::plot
