// Every figure type rendered from the study's models (Eq. 11 drug content, Eq. 12 CU, Table 3)
// and checked twice: through the FigureContents it reports (levels, legend, colour bar, marked
// points, caption) and through the decoded pixels of the PNG it wrote (libpng): the limit
// line's red and the design space's green are there, the colour bar is not blank, the overlay's
// yellow covers the fraction of the plot the caption states.
#include <png.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/qbd/categorical.h"
#include "blendsim/qbd/design.h"
#include "blendsim/qbd/design_space.h"
#include "blendsim/qbd/fmea.h"
#include "blendsim/qbd/plot.h"
#include "blendsim/qbd/plot_plane.h"
#include "blendsim/qbd/response_surface.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "study_data.h"

namespace blendsim::qbd::plot {
namespace {

using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Pointwise;

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
  const uint8_t* at(int x, int y) const { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
  // Pixels inside the box for which pred holds.
  template <typename Pred>
  int64_t Count(const PixelBox& b, Pred pred) const {
    int64_t n = 0;
    for (int y = std::max(b.y0, 0); y < std::min(b.y1, height); ++y) {
      for (int x = std::max(b.x0, 0); x < std::min(b.x1, width); ++x) n += pred(at(x, y));
    }
    return n;
  }
};

Image Decode(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Image out;
  if (png_image_begin_read_from_file(&image, path.c_str()) == 0) {
    ADD_FAILURE() << path << ": " << image.message;
    return out;
  }
  image.format = PNG_FORMAT_RGBA;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.rgba.resize(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, out.rgba.data(), 0, nullptr) == 0) {
    ADD_FAILURE() << path << ": " << image.message;
  }
  return out;
}

bool IsRed(const uint8_t* p) { return p[0] > 170 && p[1] < 80 && p[2] < 80; }
bool IsGreen(const uint8_t* p) { return p[0] < 60 && p[1] > 90 && p[1] < 160 && p[2] < 60; }
bool IsYellow(const uint8_t* p) { return p[0] > 245 && p[1] > 220 && p[1] < 240 && p[2] < 130; }
bool IsBlue(const uint8_t* p) { return p[0] < 70 && p[1] > 60 && p[1] < 120 && p[2] > 150; }
bool IsWhite(const uint8_t* p) { return p[0] > 250 && p[1] > 250 && p[2] > 250; }
bool IsInk(const uint8_t* p) { return !IsWhite(p); }
bool IsColour(const uint8_t* p) {  // neither white, grey nor black
  return std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 30;
}

std::string Temp(const std::string& name, const std::string& extension = ".png") {
  return (std::filesystem::temp_directory_path() / ("blendsim_qbd_fig_" + name + extension))
      .string();
}

// The figure and its caption file, removed when the test ends.
void Remove(const FigureContents& c) {
  std::filesystem::remove(c.path);
  if (!c.caption_path.empty()) std::filesystem::remove(c.caption_path);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The study's fits in coded units.
struct Study {
  testing::CsvTable table = testing::ReadStudyCsv("table3_box_behnken.csv");
  Eigen::MatrixXd coded = testing::Table3Coded(table);
  std::vector<Factor> factors = testing::StudyFactors();
  ResponseSurfaceFit drug = Fit("drug_content_pct", "x1,x2,x3,x1x2,x2x3");  // Eq. 11
  ResponseSurfaceFit cu = Fit("cu_pct", "x1,x2,x3,x1x3,x2x3");              // Eq. 12
  ResponseSurfaceFit Fit(const std::string& column, const std::string& model) {
    auto fit = FitResponseSurface(coded, table.Column(column), *ParseModel(model, 3));
    EXPECT_TRUE(fit.ok()) << fit.status();
    return *fit;
  }
};

// Fill level x speed at time 24 min (coded +1), the study file's slice.
SliceGrid Slice(int n) {
  SliceGrid g;
  g.fixed = Eigen::Vector3d(0, 0, 1);
  g.nx = g.ny = n;
  return g;
}

Eigen::VectorXd Actual(const Eigen::VectorXd& coded, const Factor& f) {
  return (coded.array() * (f.high - f.low) / 2 + (f.high + f.low) / 2).matrix();
}

std::vector<PlotPoint> DesignPoints(const Study& s) {
  std::vector<PlotPoint> points;
  for (Eigen::Index i = 0; i < s.coded.rows(); ++i) {
    points.push_back({Actual(s.coded.row(i).segment(0, 1).transpose(), s.factors[0])(0),
                      Actual(s.coded.row(i).segment(1, 1).transpose(), s.factors[1])(0),
                      std::abs(s.coded(i, 2) - 1) < 1e-9});
  }
  return points;
}

TEST(QbdFigureText, RoundLevelsAreOneTwoFiveStepsInsideTheRange) {
  // Hand values: range 6.73 / 10 = 0.673 -> step 1; 10.49 / 8 = 1.31 -> 2; 0.0058 / 5 -> 0.002.
  EXPECT_THAT(RoundLevels(90.04, 96.77, 10), ElementsAre(91, 92, 93, 94, 95, 96));
  EXPECT_THAT(RoundLevels(-0.79, 9.7, 8), ElementsAre(0, 2, 4, 6, 8));
  EXPECT_THAT(RoundLevels(0.0013, 0.0071, 5),
              Pointwise(DoubleNear(1e-15), std::vector<double>{0.002, 0.004, 0.006}));
  EXPECT_THAT(RoundLevels(0, 1, 10),
              Pointwise(DoubleNear(1e-12),
                        std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}));
  EXPECT_THAT(RoundLevels(-3, 3, 3), ElementsAre(-2, 0, 2));  // 6 / 3 = 2 exactly; no -0
  EXPECT_FALSE(std::signbit(RoundLevels(-3, 3, 3)[1]));
  EXPECT_TRUE(RoundLevels(1, 1, 10).empty());
  EXPECT_TRUE(RoundLevels(0, NAN, 10).empty());
  EXPECT_EQ(StepDecimals(1), 0);
  EXPECT_EQ(StepDecimals(0.5), 1);
  EXPECT_EQ(StepDecimals(0.02), 2);
  EXPECT_EQ(StepDecimals(20), 0);
}

TEST(QbdFigureText, AxisLabelsFromColumnNamesCarryTheUnit) {
  EXPECT_EQ(QuantityLabel("fill_level_pct"), "fill level [%]");
  EXPECT_EQ(QuantityLabel("speed_rpm"), "speed [rpm]");
  EXPECT_EQ(QuantityLabel("time_min"), "time [min]");
  EXPECT_EQ(QuantityLabel("cu_pct"), "CU [%]");
  EXPECT_EQ(QuantityLabel("carr_index"), "Carr index");
  EXPECT_EQ(QuantityLabel("d50_um"), "d50 [µm]");
  EXPECT_EQ(QuantityLabel("lubricant"), "lubricant");
}

TEST(QbdFigureText, PlotPathMustBePngSvgOrPdf) {
  EXPECT_TRUE(CheckPlotPath("out/fig.png", "--plot").ok());
  EXPECT_TRUE(CheckPlotPath("FIG.PNG", "--plot").ok());
  EXPECT_TRUE(CheckPlotPath("fig.svg", "--plot").ok());
  EXPECT_TRUE(CheckPlotPath("fig.Pdf", "--plot").ok());
  EXPECT_STREQ(DriverForPath("a.png"), "pngcairo");
  EXPECT_STREQ(DriverForPath("a.SVG"), "svg");
  EXPECT_STREQ(DriverForPath("a.pdf"), "pdfcairo");
  const absl::Status jpg = CheckPlotPath("fig.jpg", "--plot");
  EXPECT_EQ(jpg.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(jpg.message(), HasSubstr("--plot: cannot write 'fig.jpg'"));
  EXPECT_THAT(jpg.message(), HasSubstr("allowed extensions: .png, .svg, .pdf"));
  EXPECT_FALSE(CheckPlotPath("fig", "--plot").ok());
  EXPECT_EQ(CaptionPath("/tmp/a/fig.png"), "/tmp/a/fig.txt");
}

TEST(QbdPlotPlane, MarginSignIsTheDesignSpaceMapsPassMask) {
  const Study s;
  for (const SpaceBound bound : {SpaceBound::kMean, SpaceBound::kConfidence}) {
    const std::vector<ResponseLimit> limits = {{"drug", &s.drug, 95, 105},
                                               {"cu", &s.cu, -INFINITY, 5}};
    DesignSpaceOptions o;
    o.bound = bound;
    auto map = MapDesignSpace(limits, Slice(21), o);
    auto plane = EvaluatePlane(limits, Slice(21), o);
    ASSERT_TRUE(map.ok() && plane.ok());
    EXPECT_TRUE(((plane->margin.array() >= 0).cast<int>() == map->pass.array()).all());
    EXPECT_DOUBLE_EQ(plane->area_fraction, map->area_fraction);
    EXPECT_TRUE(plane->mean[0].isApprox(map->mean[0]));
  }
}

ContourPlot Eq11Contour(const Study& s) {
  const std::vector<ResponseLimit> limits = {{"drug", &s.drug, 95, 105}};
  auto plane = EvaluatePlane(limits, Slice(201));
  EXPECT_TRUE(plane.ok()) << plane.status();
  ContourPlot p;
  p.title = "drug content at time [min] = 24";
  p.x_label = "fill level [%]";
  p.y_label = "speed [rpm]";
  p.z_label = "drug content [%]";
  p.x = Actual(plane->x, s.factors[0]);
  p.y = Actual(plane->y, s.factors[1]);
  p.z = plane->mean[0];
  p.limits = {{"drug content [%] = 95 (lower limit)", 95},
              {"drug content [%] = 105 (upper limit)", 105}};
  p.region = plane->margin;
  p.region_rule = "the mean prediction meets drug content [%] in [95, 105]";
  p.design_points = DesignPoints(s);
  return p;
}

// Well-formed XML as far as a figure needs: after the prolog, every element closed in order
// (comments, processing instructions and CDATA skipped); returns the root element's name.
std::string WellFormedXmlRoot(const std::string& text) {
  std::vector<std::string> open;
  std::string root;
  size_t i = 0;
  while ((i = text.find('<', i)) != std::string::npos) {
    auto skip = [&](const char* start, const char* end) {
      if (text.compare(i, std::strlen(start), start) != 0) return false;
      const size_t e = text.find(end, i);
      i = e == std::string::npos ? text.size() : e + std::strlen(end);
      return true;
    };
    if (skip("<!--", "-->") || skip("<?", "?>") || skip("<![CDATA[", "]]>") || skip("<!", ">")) {
      continue;
    }
    const size_t end = text.find('>', i);
    if (end == std::string::npos) return "";
    const std::string tag = text.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty()) return "";
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1, tag.find_first_of(" \t\n", 1) - 1)) {
        return "";
      }
      open.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (open.empty()) {
      if (!root.empty()) return "";  // a second root
      root = name;
    }
    if (tag.back() != '/') open.push_back(name);
  }
  return open.empty() ? root : "";
}

// A PDF whose header, trailer and cross-reference pointer hold: "%PDF-1.", "%%EOF" at the end,
// and the offset after "startxref" pointing at an xref table or an xref stream object.
bool PdfStructureHolds(const std::string& pdf) {
  if (pdf.rfind("%PDF-1.", 0) != 0) return false;
  const size_t eof = pdf.rfind("%%EOF");
  if (eof == std::string::npos || pdf.find_first_not_of("\r\n ", eof + 5) != std::string::npos) {
    return false;
  }
  const size_t sx = pdf.rfind("startxref");
  if (sx == std::string::npos) return false;
  const long offset = std::strtol(pdf.c_str() + sx + 9, nullptr, 10);
  if (offset <= 0 || offset >= static_cast<long>(sx)) return false;
  const std::string at = pdf.substr(offset, 24);
  return at.rfind("xref", 0) == 0 || at.find(" 0 obj") != std::string::npos;
}

TEST(QbdFigures, ContourOfEq11ShowsLevelsLimitsDesignSpaceAndPoints) {
  const Study s;
  const std::vector<ResponseLimit> limits = {{"drug", &s.drug, 95, 105}};
  auto plane = EvaluatePlane(limits, Slice(201));
  ASSERT_TRUE(plane.ok());
  ContourPlot p;
  p.title = "drug content at time [min] = 24";
  p.x_label = "fill level [%]";
  p.y_label = "speed [rpm]";
  p.z_label = "drug content [%]";
  p.x = Actual(plane->x, s.factors[0]);
  p.y = Actual(plane->y, s.factors[1]);
  p.z = plane->mean[0];
  p.limits = {{"drug content [%] = 95 (lower limit)", 95},
              {"drug content [%] = 105 (upper limit)", 105}};
  p.region = plane->margin;
  p.region_rule = "the mean prediction meets drug content [%] in [95, 105]";
  p.design_points = DesignPoints(s);
  p.set_points = {{32, 24, true}};
  const std::string path = Temp("contour");
  auto c = ContourPng(p, path);
  ASSERT_TRUE(c.ok()) << c.status();
  // Eq. 11 at time +1: 94.91 - 0.50 x1 - 0.49 x2 - 2.37 x1x2, 91.55 .. 97.29 at the corners:
  // (97.29 - 91.55) / 10 = 0.57 -> step 1, levels 92 .. 97.
  EXPECT_THAT(c->levels, ElementsAre(92, 93, 94, 95, 96, 97));
  EXPECT_TRUE(c->colour_bar);
  EXPECT_EQ(c->colour_bar_label, "drug content [%]");
  EXPECT_EQ(c->design_points, 15);
  EXPECT_EQ(c->set_points, 1);
  EXPECT_TRUE(c->region);
  EXPECT_NEAR(c->region_fraction, plane->area_fraction, 1e-12);
  EXPECT_THAT(c->legend, ::testing::Contains("design space"));
  EXPECT_THAT(c->legend, ::testing::Contains("drug content [%] = 95 (lower limit)"));
  EXPECT_THAT(c->legend, ::testing::Contains(
                             "drug content [%] = 105 (upper limit; not reached on this plane)"));
  EXPECT_THAT(c->legend, ::testing::Contains("set point"));
  EXPECT_THAT(c->caption, HasSubstr("Hatched green inside the green line: the design space, where "
                                    "the mean prediction meets drug content [%] in [95, 105]"));
  EXPECT_THAT(c->caption, HasSubstr("contours every 1 from 92 to 97."));
  EXPECT_THAT(c->caption, HasSubstr(absl::StrFormat("(%.1f %% of the plotted plane)",
                                                    100 * plane->area_fraction)));
  EXPECT_EQ(ReadText(c->caption_path), c->caption + "\n");
  const Image img = Decode(path);
  EXPECT_EQ(img.width, 1000);
  EXPECT_EQ(img.height, 760);
  EXPECT_GT(img.Count(c->plot_box, IsRed), 300);     // the 95 % limit line
  EXPECT_GT(img.Count(c->plot_box, IsGreen), 1000);  // hatch and boundary
  EXPECT_GT(img.Count(c->plot_box, IsBlue), 30);     // the set point
  // The colour bar's body: its middle column is coloured from top to bottom.
  const PixelBox bar = c->colour_bar_box;
  const int mid = (bar.x0 + bar.x1) / 2;
  const int h = bar.y1 - bar.y0;
  const PixelBox column{mid - 1, bar.y0 + h / 10, mid + 2, bar.y1 - h / 10};
  EXPECT_GT(img.Count(column, IsInk), 0.9 * (column.y1 - column.y0) * 3);
  Remove(*c);
}

// A categorical fit drawn per level (what `qbd fit --plot` does with categorical factors): the
// two_blenders.yaml fixture, a 3^2 factorial with a duplicated centre in blenders A and B,
// y = 50 + 5a + 3b - 2ab + 4a^2 in A and 45 + 2a + 6b + ab - 3b^2 in B plus 0.3 ((7 i mod 5) - 2),
// fitted with every term crossed with the blender; each level's contour (LevelFit) shows its own
// surface: A's levels reach higher (its maximum about 60, B's about 51), both have a design space
// for 44 <= y <= 52 and a limit line crossing the plane, each marks its level's 10 runs.
TEST(QbdFigures, CategoricalFitContourPerLevel) {
  auto coding = MakeFactorCoding({{"fill"}, {"speed"}, {"blender", {"A", "B"}}});
  ASSERT_TRUE(coding.ok());
  auto terms = ParseModel("x1,x2,x1x2,x1^2,x2^2,x3,x1x3,x2x3,x1x2x3,x1^2x3,x2^2x3", 3);
  ASSERT_TRUE(terms.ok());
  auto model = ExpandModel(*coding, *terms);
  ASSERT_TRUE(model.ok()) << model.status();
  auto grid = FullFactorial({3, 3});
  ASSERT_TRUE(grid.ok());
  Eigen::MatrixXd points(20, 3);
  Eigen::VectorXd y(20);
  for (int i = 0; i < 20; ++i) {
    const int level = i / 10, r = i % 10;
    const double a = r < 9 ? grid->coded(r, 0) : 0, b = r < 9 ? grid->coded(r, 1) : 0;
    points.row(i) << a, b, level;
    y(i) = (level == 0 ? 50 + 5 * a + 3 * b - 2 * a * b + 4 * a * a
                       : 45 + 2 * a + 6 * b + a * b - 3 * b * b) +
           0.3 * ((7 * (i + 1)) % 5 - 2);
  }
  auto fit = FitCategorical(*model, DesignCoordinates(*coding, points), y);
  ASSERT_TRUE(fit.ok()) << fit.status();
  std::vector<FigureContents> drawn;
  for (int level = 0; level < 2; ++level) {
    const ResponseSurfaceFit level_fit = LevelFit(*model, *fit, {level});
    SliceGrid slice;
    slice.fixed = Eigen::Vector2d::Zero();
    slice.nx = slice.ny = 101;
    auto plane = EvaluatePlane({{"y", &level_fit, 44, 52}}, slice);
    ASSERT_TRUE(plane.ok()) << plane.status();
    ContourPlot p;
    p.title = level == 0 ? "y (blender = A)" : "y (blender = B)";
    p.x_label = "fill [%]";
    p.y_label = "speed [rpm]";
    p.z_label = "y";
    p.x = plane->x;
    p.y = plane->y;
    p.z = plane->mean[0];
    p.limits = {{"y = 44 (lower limit)", 44}, {"y = 52 (upper limit)", 52}};
    p.region = plane->margin;
    p.region_rule = "the mean prediction meets y in [44, 52]";
    for (int i = 10 * level; i < 10 * level + 10; ++i) {
      p.design_points.push_back({points(i, 0), points(i, 1), true});
    }
    const std::string path = Temp(level == 0 ? "level_a" : "level_b");
    auto c = ContourPng(p, path);
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->design_points, 10);
    EXPECT_TRUE(c->region);
    EXPECT_GT(c->region_fraction, 0.4);
    EXPECT_GE(c->levels.front(), plane->mean[0].minCoeff());
    EXPECT_LE(c->levels.back(), plane->mean[0].maxCoeff());
    const Image img = Decode(path);
    EXPECT_GT(img.Count(c->plot_box, IsRed), 300) << p.title;     // a limit line crosses
    EXPECT_GT(img.Count(c->plot_box, IsGreen), 1000) << p.title;  // its design space
    drawn.push_back(*c);
    Remove(*c);
  }
  EXPECT_GT(drawn[0].levels.back(), drawn[1].levels.back() + 4);
  EXPECT_GT(drawn[0].levels.front(), drawn[1].levels.front());
}

TEST(QbdFigures, OverlayShadesTheFractionItsCaptionStates) {
  const Study s;
  const std::vector<ResponseLimit> limits = {{"drug", &s.drug, 95, 105},
                                             {"cu", &s.cu, -INFINITY, 5}};
  auto plane = EvaluatePlane(limits, Slice(201));
  ASSERT_TRUE(plane.ok());
  OverlayPlot p;
  p.title = "time [min] = 24";
  p.x_label = "fill level [%]";
  p.y_label = "speed [rpm]";
  p.x = Actual(plane->x, s.factors[0]);
  p.y = Actual(plane->y, s.factors[1]);
  p.responses = {{"drug content [%]", plane->mean[0], 95, 105},
                 {"CU [%]", plane->mean[1], -INFINITY, 5}};
  p.region = plane->margin;
  p.region_rule = "the mean predictions meet drug content [%] in [95, 105] and CU [%] <= 5";
  const std::string path = Temp("overlay");
  auto c = OverlayPng(p, path);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_THAT(c->legend, ElementsAre("every limit met", "drug content [%] = 95 (lower limit)",
                                     "drug content [%] = 105 (upper limit; not reached on this "
                                     "plane)",
                                     "CU [%] = 5 (upper limit)"));
  EXPECT_FALSE(c->colour_bar);
  // The study file's space: 0.2727 of an 11 x 11 grid; finer grids converge near it.
  EXPECT_NEAR(c->region_fraction, 0.27, 0.03);
  EXPECT_THAT(c->caption, HasSubstr("Shaded yellow: where the mean predictions meet"));
  const Image img = Decode(path);
  const PixelBox b = c->plot_box;
  const double area = static_cast<double>(b.x1 - b.x0) * (b.y1 - b.y0);
  EXPECT_NEAR(img.Count(b, IsYellow) / area, c->region_fraction, 0.03);
  EXPECT_GT(img.Count(b, IsRed), 300);   // drug content's 95 line
  EXPECT_GT(img.Count(b, IsBlue), 300);  // CU's 5 line
  Remove(*c);
}

TEST(QbdFigures, NoDesignSpaceIsSaidNotShaded) {
  const Study s;
  const std::vector<ResponseLimit> limits = {{"drug", &s.drug, 99.5, 105}};
  auto plane = EvaluatePlane(limits, Slice(101));
  ASSERT_TRUE(plane.ok());
  OverlayPlot p;
  p.x = Actual(plane->x, s.factors[0]);
  p.y = Actual(plane->y, s.factors[1]);
  p.responses = {{"drug content [%]", plane->mean[0], 99.5, 105}};
  p.region = plane->margin;
  p.region_rule = "the mean prediction meets drug content [%] in [99.5, 105]";
  const std::string path = Temp("overlay_empty");
  auto c = OverlayPng(p, path);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FALSE(c->region);
  EXPECT_THAT(c->caption, HasSubstr("Nothing is shaded: no point of this plane meets"));
  const Image img = Decode(path);
  EXPECT_EQ(img.Count(c->plot_box, IsYellow), 0);
  Remove(*c);
}

ModelPlot Model(const Study& s, const ResponseSurfaceFit& fit, const std::string& label) {
  ModelPlot m;
  m.title = label;
  m.response_label = label;
  m.fit = &fit;
  m.factors = s.factors;
  m.factor_labels = {"fill level [%]", "speed [rpm]", "time [min]"};
  m.reference = Eigen::Vector3d::Zero();
  return m;
}

TEST(QbdFigures, SurfacePerturbationAndInteractionOfEq11) {
  const Study s;
  ModelPlot m = Model(s, s.drug, "drug content [%]");
  auto surface = SurfacePng(m, Temp("surface"));
  ASSERT_TRUE(surface.ok()) << surface.status();
  EXPECT_TRUE(surface->colour_bar);
  EXPECT_FALSE(surface->levels.empty());
  EXPECT_THAT(surface->caption, HasSubstr("with time [min] = 16.5"));
  const Image si = Decode(surface->path);
  const PixelBox bar = surface->colour_bar_box;
  EXPECT_GT(
      si.Count({(bar.x0 + bar.x1) / 2, bar.y0 + 20, (bar.x0 + bar.x1) / 2 + 1, bar.y1 - 20}, IsInk),
      0.9 * (bar.y1 - bar.y0 - 40));
  EXPECT_GT(si.Count({0, 0, si.width, si.height}, IsColour), 20000);  // the coloured surface

  auto pert = PerturbationPng(m, Temp("perturbation"));
  ASSERT_TRUE(pert.ok()) << pert.status();
  EXPECT_EQ(pert->series, 3);
  EXPECT_THAT(pert->legend, ElementsAre("A: fill level [%]", "B: speed [rpm]", "C: time [min]"));
  EXPECT_THAT(
      pert->caption,
      HasSubstr("reference point (fill level [%] = 50, speed [rpm] = 20, time [min] = 16.5)"));
  const Image pi = Decode(pert->path);
  EXPECT_GT(pi.Count(pert->plot_box, IsRed), 300);   // A
  EXPECT_GT(pi.Count(pert->plot_box, IsBlue), 300);  // B

  // x1x2 = -2.37 (Eq. 11): drug content falls with fill level at high speed, rises at low.
  m.axis_x = 0;
  m.axis_y = 1;
  auto inter = InteractionPng(m, Temp("interaction"));
  ASSERT_TRUE(inter.ok()) << inter.status();
  EXPECT_EQ(inter->series, 2);
  EXPECT_THAT(inter->legend, ElementsAre("speed [rpm] = 15 (low)", "speed [rpm] = 25 (high)",
                                         "95 % confidence interval of the mean"));
  const Image ii = Decode(inter->path);
  EXPECT_GT(ii.Count(inter->plot_box, IsRed), 300);
  EXPECT_GT(ii.Count(inter->plot_box, IsBlue), 300);
  for (const FigureContents* f : {&*surface, &*pert, &*inter}) Remove(*f);
}

TEST(QbdFigures, FailureMapHasAColourBarAndNamesScenarioAndDraws) {
  const Study s;
  const std::vector<ResponseLimit> limits = {{"drug", &s.drug, 95, 105},
                                             {"cu", &s.cu, -INFINITY, 5}};
  MonteCarloOptions mc;
  mc.draws = 500;
  auto fm = MapFailureProbability(limits, Slice(11), mc);
  ASSERT_TRUE(fm.ok()) << fm.status();
  ProbabilityMapPlot p;
  p.title = "Failure probability at time [min] = 24";
  p.scenario = "coefficients t";
  p.draws = mc.draws;
  p.x_label = "fill level [%]";
  p.y_label = "speed [rpm]";
  p.x = Actual(fm->x, s.factors[0]);
  p.y = Actual(fm->y, s.factors[1]);
  p.probability = fm->probability;
  auto c = FailureMapPng(p, Temp("failure"));
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->title,
            "Failure probability at time [min] = 24: coefficients t, 500 draws per point");
  EXPECT_TRUE(c->colour_bar);
  EXPECT_EQ(c->colour_bar_label, "failure probability");
  EXPECT_NEAR(c->region_fraction, fm->area_fraction, 1e-12);
  const Image img = Decode(c->path);
  const PixelBox bar = c->colour_bar_box;
  const int mid = (bar.x0 + bar.x1) / 2;
  // Green at the bottom (p = 0), red at the top (p = 1).
  const uint8_t* top = img.at(mid, bar.y0 + 5);
  const uint8_t* bottom = img.at(mid, bar.y1 - 5);
  EXPECT_GT(top[0], 150);
  EXPECT_LT(top[1], 80);
  EXPECT_LT(bottom[0], 80);
  EXPECT_GT(bottom[1], 140);
  Remove(*c);
}

TEST(QbdFigures, ParetoLabelsFitTheImage) {
  ParetoChart chart;
  chart.threshold = 72.9;
  for (int i = 0; i < 12; ++i) {
    chart.bars.push_back({absl::StrCat("a_very_long_parameter_name_", i, " / drug_content"), "", "",
                          343 - 20 * i, 0, 10.0 * i, false});
  }
  auto c = ParetoPng(chart, "RPN Pareto", Temp("pareto"));
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->labels.size(), 12u);
  EXPECT_EQ(c->labels[0], "a_very_long_parameter_nam...");
  for (const std::string& l : c->labels) EXPECT_LE(l.size(), 28u);
  const Image img = Decode(c->path);
  // Text sits below the axes (the labels), and the last rows of the image stay white.
  EXPECT_GT(img.Count({c->plot_box.x0, c->plot_box.y1 + 5, c->plot_box.x1, img.height},
                      [](const uint8_t* q) { return q[0] < 100 && q[1] < 100 && q[2] < 100; }),
            500);
  EXPECT_EQ(img.Count({0, img.height - 4, img.width, img.height}, IsInk), 0);
  Remove(*c);
}

// The same figures through the svg and pdfcairo drivers: the extension picks the driver, and
// the files are well-formed SVG and structurally sound PDF holding what the PNG shows.
TEST(QbdFigures, ContourParetoAndSurfaceAsSvgAndPdf) {
  const Study s;
  const std::string svg_path = Temp("contour", ".svg");
  auto svg = ContourPng(Eq11Contour(s), svg_path);
  ASSERT_TRUE(svg.ok()) << svg.status();
  const std::string text = ReadText(svg_path);
  EXPECT_EQ(WellFormedXmlRoot(text), "svg");
  // Searched with find, not HasSubstr: a failure would print the whole (megabytes) file.
  EXPECT_NE(text.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  // The svg driver writes text as <text> with character references: the axis and legend text
  // stays searchable.
  std::string drug;
  for (char c : std::string("drug content [%] = 95 (lower limit)")) {
    drug += absl::StrFormat("&#x%x;", c);
  }
  EXPECT_NE(text.find(drug), std::string::npos) << "the lower limit's legend entry";
  EXPECT_NE(text.find("stroke=\"#D21E1E\""), std::string::npos) << "the red limit line";
  EXPECT_EQ(svg->caption_path, Temp("contour", ".txt"));
  EXPECT_TRUE(svg->colour_bar);
  Remove(*svg);

  const std::string pdf_path = Temp("contour", ".pdf");
  auto pdf = ContourPng(Eq11Contour(s), pdf_path);
  ASSERT_TRUE(pdf.ok()) << pdf.status();
  EXPECT_TRUE(PdfStructureHolds(ReadText(pdf_path)));
  Remove(*pdf);

  ParetoChart chart;
  chart.threshold = 72.9;
  chart.bars.push_back({"fill level / CU", "", "", 343, 0, 100, true});
  auto pareto = ParetoPng(chart, "RPN Pareto", Temp("pareto", ".svg"));
  ASSERT_TRUE(pareto.ok()) << pareto.status();
  EXPECT_EQ(WellFormedXmlRoot(ReadText(pareto->path)), "svg");
  Remove(*pareto);

  auto surface = SurfacePng(Model(s, s.drug, "drug content [%]"), Temp("surface", ".pdf"));
  ASSERT_TRUE(surface.ok()) << surface.status();
  EXPECT_TRUE(PdfStructureHolds(ReadText(surface->path)));
  Remove(*surface);
}

// The 2^3 factorial for the first-order model: SPV(x) = 1 + |x|^2 on the cube, so the curve
// runs from 1 at the centre to 4 at the corners and the line SPV = p = 4 touches its end.
TEST(QbdFigures, FractionOfDesignSpaceCurveAndTheLineSpvEqualsP) {
  FdsPlot plot;
  plot.title = "FDS of the 2^3 factorial";
  for (int i = 0; i <= 100; ++i) {
    plot.fraction.push_back(i / 100.0);
    plot.spv.push_back(1 + 3 * std::pow(i / 100.0, 2.0 / 3));  // an increasing curve 1..4
  }
  plot.parameters = 4;
  auto c = FdsPng(plot, Temp("fds"));
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->legend.size(), 2u);
  EXPECT_THAT(c->legend[0], HasSubstr("median 2.89"));  // 1 + 3 * 0.5^(2/3) = 2.890
  EXPECT_EQ(c->legend[1], "SPV = p = 4");
  EXPECT_EQ(c->x_label, "fraction of design space");
  EXPECT_THAT(c->caption, HasSubstr("SPV = p = 4"));
  const Image img = Decode(c->path);
  // The blue curve and the red reference line inside the frame.
  const PixelBox& b = c->plot_box;
  EXPECT_GT(img.Count({b.x0, b.y0, b.x1, b.y1},
                      [](const uint8_t* q) { return q[2] > 150 && q[0] < 80 && q[1] < 130; }),
            300);
  EXPECT_GT(img.Count({b.x0, b.y0, b.x1, b.y1},
                      [](const uint8_t* q) { return q[0] > 180 && q[1] < 60 && q[2] < 60; }),
            200);
  Remove(*c);
  plot.spv.pop_back();
  EXPECT_FALSE(FdsPng(plot, Temp("fds")).ok());
}

// Cornell's yarn elongation model (Experiments with Mixtures, sec. 2.7; the published
// coefficients): y = 11.7 x1 + 9.4 x2 + 16.4 x3 + 19.0 x1x2 + 11.4 x1x3 - 9.6 x2x3 on the
// {3, 2} lattice. By hand its range on the simplex is set by two edges: x2x3 has its minimum
// 9.224 at x3 = 0.135, x1x3 its maximum 17.385 at x3 = 0.706 (the interior stationary point is
// a saddle): (17.39 - 9.22) / 10 = 0.82 -> step 1, levels 10 .. 17.
double Yarn(const Eigen::Vector3d& x) {
  return 11.7 * x(0) + 9.4 * x(1) + 16.4 * x(2) + 19.0 * x(0) * x(1) + 11.4 * x(0) * x(2) -
         9.6 * x(1) * x(2);
}

TEST(QbdFigures, TernaryContourOfCornellsYarnColoursOnlyTheTriangle) {
  EXPECT_TRUE(
      TernaryToPlane(Eigen::Vector3d(0, 0, 1)).isApprox(Eigen::Vector2d(0.5, 0.866025), 1e-6));
  EXPECT_TRUE(PlaneToTernary(0.25, 0.2).isApprox(
      PlaneToTernary(TernaryToPlane(PlaneToTernary(0.25, 0.2)).x(),
                     TernaryToPlane(PlaneToTernary(0.25, 0.2)).y())));
  TernaryPlot p;
  p.title = "elongation";
  p.corners = {"polyethylene", "polystyrene", "polypropylene"};
  p.z_label = "elongation";
  p.axes_note = "Axes: component fractions";
  p.response = Yarn;
  for (const Eigen::Vector3d& b :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1),
        Eigen::Vector3d(0.5, 0.5, 0), Eigen::Vector3d(0.5, 0, 0.5), Eigen::Vector3d(0, 0.5, 0.5)}) {
    p.design_points.push_back({b, true});
  }
  p.design_points.push_back({Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3), false});
  const std::string path = Temp("ternary");
  auto c = TernaryContourPng(p, path);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_THAT(c->levels, ElementsAre(10, 11, 12, 13, 14, 15, 16, 17));
  EXPECT_TRUE(c->colour_bar);
  EXPECT_EQ(c->colour_bar_label, "elongation");
  EXPECT_EQ(c->design_points, 7);
  EXPECT_THAT(c->labels, ElementsAre("polyethylene", "polystyrene", "polypropylene"));
  EXPECT_THAT(c->legend,
              ElementsAre("design runs on this slice", "design runs off this slice (projected)"));
  EXPECT_THAT(c->caption, HasSubstr("contours every 1 from 10 to 17."));
  EXPECT_THAT(c->caption, HasSubstr("polyethylene (bottom left), polystyrene (bottom right) and "
                                    "polypropylene (top)"));
  EXPECT_THAT(c->caption, HasSubstr("Axes: component fractions."));
  EXPECT_EQ(ReadText(c->caption_path), c->caption + "\n");
  const Image img = Decode(path);
  EXPECT_EQ(img.width, 1000);
  EXPECT_EQ(img.height, 760);
  // The triangle in pixels: corner 1 at the box's bottom left, 2 bottom right, 3 top middle.
  const PixelBox b = c->plot_box;
  const double w = b.x1 - b.x0, h = b.y1 - b.y0;
  EXPECT_NEAR(h / w, std::sqrt(3.0) / 2, 0.01) << "an equilateral triangle";
  int64_t inside = 0, inside_colour = 0, outside_colour = 0;
  for (int py = b.y0; py < b.y1; ++py) {
    for (int px = b.x0; px < b.x1; ++px) {
      const Eigen::Vector3d t =
          PlaneToTernary((px + 0.5 - b.x0) / w, (b.y1 - py - 0.5) / h * std::sqrt(3.0) / 2);
      const double margin = t.minCoeff() * h;  // ~ pixels from the nearest edge
      if (margin > 4) {
        ++inside;
        inside_colour += IsColour(img.at(px, py));
      } else if (margin < -4) {
        outside_colour += IsColour(img.at(px, py));
      }
    }
  }
  EXPECT_EQ(outside_colour, 0) << "nothing coloured outside the triangle";
  EXPECT_GT(inside_colour, 0.85 * inside) << "the bands fill the triangle";
  const PixelBox bar = c->colour_bar_box;
  const int mid = (bar.x0 + bar.x1) / 2;
  const PixelBox column{mid - 1, bar.y0 + (bar.y1 - bar.y0) / 10, mid + 2,
                        bar.y1 - (bar.y1 - bar.y0) / 10};
  EXPECT_GT(img.Count(column, IsInk), 0.9 * (column.y1 - column.y0) * 3);
  Remove(*c);
  p.response = nullptr;
  EXPECT_FALSE(TernaryContourPng(p, path).ok());
}

}  // namespace
}  // namespace blendsim::qbd::plot
