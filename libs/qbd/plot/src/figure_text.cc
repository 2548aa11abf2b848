// The text side of the figures: which paths are written, round contour levels, axis labels.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "blendsim/qbd/plot.h"

namespace blendsim::qbd::plot {
namespace {

double NiceStep(double range, int target) {
  const double raw = range / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw * (1 - 1e-9)) return m * magnitude;
  }
  return 10 * magnitude;
}

}  // namespace

const char* DriverForPath(const std::string& path) {
  const std::string ext = absl::AsciiStrToLower(std::filesystem::path(path).extension().string());
  if (ext == ".png") return "pngcairo";
  if (ext == ".svg") return "svg";
  if (ext == ".pdf") return "pdfcairo";
  return nullptr;
}

absl::Status CheckPlotPath(const std::string& path, const std::string& flag) {
  if (DriverForPath(path) == nullptr) {
    const std::string ext = std::filesystem::path(path).extension().string();
    return absl::InvalidArgumentError(
        absl::StrCat(flag, ": cannot write '", path,
                     "': ", ext.empty() ? "no extension" : "extension " + ext + " not supported",
                     "; allowed extensions: .png, .svg, .pdf"));
  }
  return absl::OkStatus();
}

std::string CaptionPath(const std::string& png_path) {
  return std::filesystem::path(png_path).replace_extension(".txt").string();
}

std::vector<double> RoundLevels(double lo, double hi, int target) {
  std::vector<double> levels;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return levels;
  const double step = NiceStep(hi - lo, target);
  const double first = std::floor(lo / step) + 1;
  for (double k = first; k * step < hi - 1e-9 * step; ++k) {
    const double v = k * step;
    if (v > lo + 1e-9 * step) levels.push_back(v == 0 ? 0.0 : v);  // no -0
  }
  return levels;
}

int StepDecimals(double step) {
  if (!(step > 0) || !std::isfinite(step)) return 0;
  int d = 0;
  while (d < 12 && std::abs(step * std::pow(10.0, d) - std::round(step * std::pow(10.0, d))) >
                       1e-6 * step * std::pow(10.0, d)) {
    ++d;
  }
  return d;
}

std::string QuantityLabel(const std::string& column) {
  static const std::map<std::string, std::string> kUnits = {
      {"pct", "%"},   {"rpm", "rpm"}, {"min", "min"},   {"s", "s"},   {"h", "h"}, {"mg", "mg"},
      {"g", "g"},     {"kg", "kg"},   {"um", "µm"},     {"mm", "mm"}, {"m", "m"}, {"pa", "Pa"},
      {"kpa", "kPa"}, {"n", "N"},     {"j", "J"},       {"ml", "mL"}, {"l", "L"}, {"degc", "°C"},
      {"k", "K"},     {"mj", "mJ"},   {"gcm3", "g/cm³"}};
  static const std::map<std::string, std::string> kWords = {
      {"cu", "CU"}, {"rsd", "RSD"},   {"api", "API"},         {"rpn", "RPN"},
      {"cv", "CV"}, {"carr", "Carr"}, {"hausner", "Hausner"}, {"ft4", "FT4"}};
  std::vector<std::string> words = absl::StrSplit(column, '_', absl::SkipEmpty());
  if (words.empty()) return column;
  std::string unit;
  if (words.size() > 1) {
    auto u = kUnits.find(absl::AsciiStrToLower(words.back()));
    if (u != kUnits.end()) {
      unit = u->second;
      words.pop_back();
    }
  }
  for (std::string& w : words) {
    auto it = kWords.find(absl::AsciiStrToLower(w));
    if (it != kWords.end()) w = it->second;
  }
  std::string label = absl::StrJoin(words, " ");
  return unit.empty() ? label : absl::StrCat(label, " [", unit, "]");
}

}  // namespace blendsim::qbd::plot
