// Pareto chart, failure-probability map and fitted-line plot.
#include "blendsim/qbd/plot.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/common/status_macros.h"
#include "canvas.h"

namespace blendsim::qbd::plot {
namespace {

constexpr size_t kMaxLabel = 28;

void Rect(plstream& pls, double x0, double x1, double y0, double y1) {
  const PLFLT xs[4] = {x0, x1, x1, x0};
  const PLFLT ys[4] = {y0, y0, y1, y1};
  pls.fill(4, xs, ys);
}

// UTF-8 aware shortening to at most `max` characters, ending in "...".
std::string Shorten(const std::string& s, size_t max) {
  size_t chars = 0;
  for (unsigned char ch : s) chars += (ch & 0xC0) != 0x80;
  if (chars <= max) return s;
  std::string out;
  size_t kept = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char ch = static_cast<unsigned char>(s[i]);
    if ((ch & 0xC0) != 0x80 && kept++ == max - 3) break;
    out += s[i];
  }
  return out + "...";
}

}  // namespace

absl::StatusOr<FigureContents> ParetoPng(const ParetoChart& chart, const std::string& title,
                                         const std::string& path) {
  if (chart.bars.empty()) return absl::InvalidArgumentError("pareto: no bars to plot");
  BLENDSIM_RETURN_IF_ERROR(CheckWritable(path));
  FigureContents c;
  c.path = path;
  c.title = title;
  c.y_label = "RPN";
  const int n = static_cast<int>(chart.bars.size());
  size_t longest = 0;
  for (const ParetoBar& b : chart.bars) {
    c.labels.push_back(Shorten(b.label, kMaxLabel));
    size_t chars = 0;
    for (unsigned char ch : c.labels.back()) chars += (ch & 0xC0) != 0x80;
    longest = std::max(longest, chars);
  }
  int max_rpn = 0;
  for (const ParetoBar& b : chart.bars) max_rpn = std::max(max_rpn, b.rpn);
  const double ymax = std::max<double>(max_rpn, chart.threshold) * 1.15;
  auto pls = Open(path);
  // Label size: smaller as bars get narrower; the bottom margin fits the longest label drawn
  // vertically (a character is about half its height wide).
  const double scale = std::clamp(24.0 / n, 0.45, 0.8);
  PLFLT default_mm, char_mm;
  pls->schr(0, scale);
  pls->gchr(default_mm, char_mm);
  PLFLT sx0, sx1, sy0, sy1;
  pls->gspa(sx0, sx1, sy0, sy1);  // the page in mm
  const double label_fraction = (0.5 * char_mm * longest + 2 * char_mm) / (sy1 - sy0);
  const double bottom = std::min(0.06 + label_fraction, 0.6);
  pls->schr(0, 1.0);
  pls->adv(0);
  pls->vpor(0.10, 0.90, bottom, 0.92);
  c.plot_box = ViewportPixels(*pls);
  pls->wind(0, n, 0, ymax);
  pls->col0(kBar);
  for (int i = 0; i < n; ++i) Rect(*pls, i + 0.15, i + 0.85, 0, chart.bars[i].rpn);
  pls->col0(kBlack);
  pls->box("bc", 0, 0, "bnstv", 0, 0);
  pls->schr(0, scale);
  for (int i = 0; i < n; ++i) {
    pls->mtex("bv", 0.5, (i + 0.5) / n, 1.0, c.labels[i].c_str());
    pls->ptex(i + 0.5, chart.bars[i].rpn + ymax * 0.01, 1, 0, 0.5,
              absl::StrCat(chart.bars[i].rpn).c_str());
  }
  pls->schr(0, 1.0);
  pls->col0(kRed);
  pls->lsty(2);
  pls->join(0, chart.threshold, n, chart.threshold);
  pls->lsty(1);
  pls->ptex(n - 0.05, chart.threshold + ymax * 0.015, 1, 0, 1,
            absl::StrFormat("threshold %.1f", chart.threshold).c_str());
  pls->col0(kBlack);
  pls->mtex("l", 5.0, 0.5, 0.5, "RPN");
  pls->mtex("t", 1.5, 0.5, 0.5, title.c_str());
  // Cumulative percent on the right axis.
  pls->wind(0, n, 0, 105);
  std::vector<PLFLT> cx, cy;
  for (int i = 0; i < n; ++i) {
    cx.push_back(i + 0.5);
    cy.push_back(chart.bars[i].cumulative_percent);
  }
  pls->col0(kBlue);
  pls->line(n, cx.data(), cy.data());
  pls->poin(n, cx.data(), cy.data(), 17);
  pls->col0(kBlack);
  pls->box("", 0, 0, "cmstv", 0, 0);
  pls->mtex("r", 4.0, 0.5, 0.5, "Cumulative %");
  c.legend = {"RPN bars", "cumulative %", absl::StrFormat("threshold %.1f", chart.threshold)};
  BLENDSIM_RETURN_IF_ERROR(Finish(std::move(pls), path));
  return c;
}

absl::StatusOr<FigureContents> FailureMapPng(const ProbabilityMapPlot& plot,
                                             const std::string& path) {
  BLENDSIM_RETURN_IF_ERROR(CheckGrid(plot.x, plot.y, plot.probability));
  BLENDSIM_RETURN_IF_ERROR(CheckWritable(path));
  FigureContents c;
  c.path = path;
  c.title = plot.title;
  if (!plot.scenario.empty() || plot.draws > 0) {
    c.title = absl::StrCat(plot.title, plot.title.empty() ? "" : ": ", plot.scenario,
                           plot.scenario.empty() ? "" : ", ", plot.draws, " draws per point");
  }
  c.x_label = plot.x_label;
  c.y_label = plot.y_label;
  auto pls = Open(path);
  // cmap1: green (p = 0) through yellow to red (p = 1).
  const PLFLT pos[3] = {0, 0.5, 1};
  const PLFLT r[3] = {0.1, 1.0, 0.85};
  const PLFLT g[3] = {0.7, 0.9, 0.1};
  const PLFLT b[3] = {0.2, 0.2, 0.1};
  pls->scmap1n(256);
  pls->scmap1l(true, 3, pos, r, g, b);
  const Eigen::VectorXd& x = plot.x;
  const Eigen::VectorXd& y = plot.y;
  pls->adv(0);
  pls->vpor(0.10, 0.78, 0.22, 0.88);
  pls->wind(x(0), x(x.size() - 1), y(0), y(y.size() - 1));
  c.plot_box = ViewportPixels(*pls);
  const double dx = (x(x.size() - 1) - x(0)) / (x.size() - 1);
  const double dy = (y(y.size() - 1) - y(0)) / (y.size() - 1);
  for (Eigen::Index j = 0; j < y.size(); ++j) {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      pls->col1(std::clamp(plot.probability(j, i), 0.0, 1.0));
      Rect(*pls, std::max(x(0), x(i) - dx / 2), std::min(x(x.size() - 1), x(i) + dx / 2),
           std::max(y(0), y(j) - dy / 2), std::min(y(y.size() - 1), y(j) + dy / 2));
    }
  }
  Field field(x, y, plot.probability);
  pls->col0(kBlack);
  pls->width(2.5);
  field.Contour(*pls, {plot.limit});
  pls->width(1);
  pls->col0(kBlack);
  pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls->mtex("b", 2.8, 0.5, 0.5, plot.x_label.c_str());
  pls->mtex("l", 4.5, 0.5, 0.5, plot.y_label.c_str());
  pls->schr(0, 0.85);
  pls->mtex("t", 1.5, 0.5, 0.5, c.title.c_str());
  pls->schr(0, 1.0);
  c.colour_bar_label = "failure probability";
  c.colour_bar_box = ColourBar(*pls, c.colour_bar_label, {}, 0, 1);
  c.colour_bar = true;
  c.legend = {absl::StrFormat("P = %g: operating-space boundary", plot.limit)};
  pls->schr(0, 0.8);
  pls->mtex("b", 5.0, 0.5, 0.5,
            absl::StrFormat("black line: failure probability = %g (operating space on the green "
                            "side)",
                            plot.limit)
                .c_str());
  pls->schr(0, 1.0);
  BLENDSIM_RETURN_IF_ERROR(Finish(std::move(pls), path));
  const double inside = static_cast<double>((plot.probability.array() < plot.limit).count()) /
                        plot.probability.size();
  c.region_fraction = inside;
  c.caption = absl::StrFormat(
      "Failure probability (colour bar, 0 green to 1 red) over %s and %s, %s; each cell is one "
      "grid point's Monte Carlo estimate. Black line: P = %g; the operating space (P < %g) is "
      "%.1f %% of the grid points.",
      plot.x_label, plot.y_label, c.title, plot.limit, plot.limit, 100 * inside);
  BLENDSIM_RETURN_IF_ERROR(WriteCaption(&c));
  return c;
}

absl::Status FittedLinePng(const FittedLinePlot& plot, const std::string& path) {
  if (plot.x.size() != plot.y.size() || plot.x.size() < 2 || plot.bands.size() < 2) {
    return absl::InvalidArgumentError("plot: fitted line needs points and bands");
  }
  if (absl::Status s = CheckWritable(path); !s.ok()) return s;
  auto pls = Open(path);
  double xmin = plot.bands.front().x, xmax = plot.bands.back().x;
  double ymin = plot.y.minCoeff(), ymax = plot.y.maxCoeff();
  for (const BandPoint& p : plot.bands) {
    ymin = std::min(ymin, p.pi_low);
    ymax = std::max(ymax, p.pi_high);
  }
  const double pad = 0.05 * (ymax - ymin);
  Frame(*pls, xmin, xmax, ymin - pad, ymax + pad);
  const int n = static_cast<int>(plot.bands.size());
  std::vector<PLFLT> bx, fit, cl, ch, pl, ph;
  for (const BandPoint& p : plot.bands) {
    bx.push_back(p.x);
    fit.push_back(p.fit);
    cl.push_back(p.ci_low);
    ch.push_back(p.ci_high);
    pl.push_back(p.pi_low);
    ph.push_back(p.pi_high);
  }
  pls->col0(kBlue);
  pls->width(2);
  pls->line(n, bx.data(), fit.data());
  pls->width(1);
  pls->col0(kRed);
  pls->lsty(2);
  pls->line(n, bx.data(), cl.data());
  pls->line(n, bx.data(), ch.data());
  pls->col0(kGrey);
  pls->lsty(3);
  pls->line(n, bx.data(), pl.data());
  pls->line(n, bx.data(), ph.data());
  pls->lsty(1);
  pls->col0(kBlack);
  std::vector<PLFLT> px(plot.x.data(), plot.x.data() + plot.x.size());
  std::vector<PLFLT> py(plot.y.data(), plot.y.data() + plot.y.size());
  pls->poin(static_cast<PLINT>(px.size()), px.data(), py.data(), 17);
  Labels(*pls, plot.x_label, plot.y_label, plot.title,
         absl::StrFormat("y = %.4g + %.4g x   S = %.4g   R-sq = %.1f%%   R-sq(adj) = %.1f%%   "
                         "p = %.4g",
                         plot.fit.intercept, plot.fit.slope, plot.fit.s, 100 * plot.fit.r_squared,
                         100 * plot.fit.adj_r_squared, plot.fit.p_value),
         "blue: fit; red dashed: confidence band; grey dotted: prediction band");
  return Finish(std::move(pls), path);
}

absl::StatusOr<FigureContents> FdsPng(const FdsPlot& plot, const std::string& path) {
  const size_t n = plot.fraction.size();
  if (n < 2 || plot.spv.size() != n || plot.parameters < 1) {
    return absl::InvalidArgumentError("plot: the FDS curve needs 2 or more points and p >= 1");
  }
  BLENDSIM_RETURN_IF_ERROR(CheckWritable(path));
  FigureContents c;
  c.path = path;
  c.title = plot.title;
  const double p = plot.parameters;
  const double top = *std::max_element(plot.spv.begin(), plot.spv.end());
  const double low = std::min(*std::min_element(plot.spv.begin(), plot.spv.end()), p);
  const double pad = 0.05 * std::max(top - low, 1e-6);
  auto pls = Open(path);
  Frame(*pls, 0, 1, std::max(0.0, low - pad), std::max(top, p) + pad);
  c.plot_box = ViewportPixels(*pls);
  std::vector<PLFLT> fx(plot.fraction.begin(), plot.fraction.end());
  std::vector<PLFLT> fy(plot.spv.begin(), plot.spv.end());
  pls->col0(kBlue);
  pls->width(3);
  pls->line(static_cast<PLINT>(n), fx.data(), fy.data());
  pls->width(2);
  pls->col0(kRed);
  pls->lsty(2);
  PLFLT rx[2] = {0, 1}, ry[2] = {p, p};
  pls->line(2, rx, ry);
  pls->lsty(1);
  pls->width(1);
  pls->col0(kBlack);
  // The median by linear interpolation on the curve.
  double median = plot.spv.back();
  for (size_t i = 1; i < n; ++i) {
    if (plot.fraction[i] >= 0.5) {
      const double t = (0.5 - plot.fraction[i - 1]) / (plot.fraction[i] - plot.fraction[i - 1]);
      median = plot.spv[i - 1] + t * (plot.spv[i] - plot.spv[i - 1]);
      break;
    }
  }
  c.x_label = "fraction of design space";
  c.y_label = "scaled prediction variance N f'(X'X)^-1 f";
  Labels(*pls, c.x_label, c.y_label, plot.title, "", "");
  c.legend = Legend(
      *pls,
      {{absl::StrFormat("SPV (median %.3g, %.3g at fraction 1)", median, plot.spv.back()),
        LegendEntry::kLine, kBlue, 1, 3, ""},
       {absl::StrFormat("SPV = p = %d", plot.parameters), LegendEntry::kLine, kRed, 2, 2, ""}},
      2, 0.17);
  c.series = 1;
  c.caption = absl::StrFormat(
      "Fraction of design space: the scaled prediction variance N f(x)'(X'X)^-1 f(x) not "
      "exceeded on each fraction of the region (blue; median %.4g, %.4g at fraction 1 of the "
      "quadrature); red dashed: SPV = p = %d, below which no design's maximum can lie. A flatter, "
      "lower curve is the better design.",
      median, plot.spv.back(), plot.parameters);
  BLENDSIM_RETURN_IF_ERROR(Finish(std::move(pls), path));
  BLENDSIM_RETURN_IF_ERROR(WriteCaption(&c));
  return c;
}

}  // namespace blendsim::qbd::plot
