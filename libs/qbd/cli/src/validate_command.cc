// `qbd validate`: validation regression (fitted line with bands).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/plot.h"
#include "blendsim/qbd/validation.h"
#include "commands.h"
#include "json.h"
#include "study.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

struct ValidateFlags {
  std::string file;
  std::string x = "measured";
  std::string y = "simulated";
  double confidence = 0.95;
  bool json = false;
  std::string plot;
};

absl::Status RunValidate(const ValidateFlags& f) {
  if (!f.plot.empty()) BLENDSIM_RETURN_IF_ERROR(plot::CheckPlotPath(f.plot, "--plot"));
  Eigen::VectorXd x, y;
  if (cli::EndsWithYaml(f.file)) {
    BLENDSIM_ASSIGN_OR_RETURN(YAML::Node root, LoadYaml(f.file));
    BLENDSIM_ASSIGN_OR_RETURN(auto xs, YamlAs<std::vector<double>>(root[f.x], f.x));
    BLENDSIM_ASSIGN_OR_RETURN(auto ys, YamlAs<std::vector<double>>(root[f.y], f.y));
    x = Eigen::Map<Eigen::VectorXd>(xs.data(), xs.size());
    y = Eigen::Map<Eigen::VectorXd>(ys.data(), ys.size());
  } else {
    BLENDSIM_ASSIGN_OR_RETURN(Table t, cli::ReadCsv(f.file));
    BLENDSIM_ASSIGN_OR_RETURN(x, t.Numeric(f.x));
    BLENDSIM_ASSIGN_OR_RETURN(y, t.Numeric(f.y));
  }
  if (!(f.confidence > 0.5 && f.confidence < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--confidence must be in (0.5, 1), got ", f.confidence));
  }
  BLENDSIM_ASSIGN_OR_RETURN(LineFit fit, FitLine(x, y));
  const std::vector<BandPoint> at_points = LineBands(fit, x, f.confidence);
  if (f.json) {
    Json j;
    j.BeginObject()
        .Key("n")
        .Int(fit.n)
        .Key("intercept")
        .Number(fit.intercept)
        .Key("slope")
        .Number(fit.slope)
        .Key("se_intercept")
        .Number(fit.se_intercept)
        .Key("se_slope")
        .Number(fit.se_slope)
        .Key("s")
        .Number(fit.s)
        .Key("r_squared")
        .Number(fit.r_squared)
        .Key("adj_r_squared")
        .Number(fit.adj_r_squared)
        .Key("p_value")
        .Number(fit.p_value)
        .Key("bands")
        .BeginArray();
    for (const BandPoint& b : at_points) {
      j.BeginObject()
          .Key("x")
          .Number(b.x)
          .Key("fit")
          .Number(b.fit)
          .Key("ci_low")
          .Number(b.ci_low)
          .Key("ci_high")
          .Number(b.ci_high)
          .Key("pi_low")
          .Number(b.pi_low)
          .Key("pi_high")
          .Number(b.pi_high)
          .EndObject();
    }
    std::cout << j.EndArray().EndObject().str() << "\n";
  } else {
    std::cout << absl::StrFormat("%s = %.4f + %.4f %s   (n = %d)\n", f.y, fit.intercept, fit.slope,
                                 f.x, fit.n);
    TextTable s({"statistic", "value"});
    s.Add({"S", Fixed(fit.s, 4)});
    s.Add({"R-sq", absl::StrFormat("%.2f%%", 100 * fit.r_squared)});
    s.Add({"R-sq(adj)", absl::StrFormat("%.2f%%", 100 * fit.adj_r_squared)});
    s.Add({"p (slope)", PValue(fit.p_value)});
    s.Add({"SE intercept", Fixed(fit.se_intercept, 4)});
    s.Add({"SE slope", Fixed(fit.se_slope, 4)});
    s.Print(std::cout);
    const int c = static_cast<int>(std::lround(100 * f.confidence));
    std::cout << "\n" << c << "% bands\n";
    TextTable t({f.x, "fit", "CI low", "CI high", "PI low", "PI high"});
    for (const BandPoint& b : at_points) {
      t.Add({Fixed(b.x, 3), Fixed(b.fit, 3), Fixed(b.ci_low, 3), Fixed(b.ci_high, 3),
             Fixed(b.pi_low, 3), Fixed(b.pi_high, 3)});
    }
    t.Print(std::cout);
  }
  if (!f.plot.empty()) {
    const double lo = x.minCoeff(), hi = x.maxCoeff(), pad = 0.05 * (hi - lo);
    plot::FittedLinePlot p;
    p.title = absl::StrCat("Fitted line plot: ", f.y, " vs ", f.x);
    p.x_label = f.x;
    p.y_label = f.y;
    p.x = x;
    p.y = y;
    p.fit = fit;
    p.bands = LineBands(fit, Eigen::VectorXd::LinSpaced(101, lo - pad, hi + pad), f.confidence);
    BLENDSIM_RETURN_IF_ERROR(plot::FittedLinePng(p, f.plot));
  }
  return absl::OkStatus();
}

}  // namespace

void AddValidateCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<ValidateFlags>();
  CLI::App* cmd = qbd->add_subcommand(
      "validate", "validation regression (fitted line) with confidence and prediction bands");
  cmd->add_option("file", f->file, "CSV with the two columns (or YAML with two lists)")->required();
  cmd->add_option("--x", f->x, "x column (default measured)");
  cmd->add_option("--y", f->y, "y column (default simulated)");
  cmd->add_option("--confidence", f->confidence, "band level (default 0.95)");
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->add_option("--plot", f->plot, "write the fitted-line plot to FILE.png, .svg or .pdf");
  cmd->callback([f, exit_code] { Run("validate", exit_code, [f] { return RunValidate(*f); }); });
}

}  // namespace blendsim::qbd::cli
