// `qbd fit` of a blocked study: the response surface with a block effect (docs/qbd.md
// "Optimal and mixture designs", blocks).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/qbd/blocks.h"
#include "blendsim/qbd/diagnostics.h"
#include "blendsim/qbd/fit_warnings.h"
#include "blendsim/qbd/plot.h"
#include "figures.h"
#include "fit_kinds.h"
#include "fit_report.h"
#include "json.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

struct BlockLabels {
  std::vector<int> block;          // 1-based, per run
  std::vector<std::string> names;  // per block, in order of first appearance
  std::vector<int> runs;           // per block
};

absl::StatusOr<BlockLabels> ReadBlocks(const Study& study) {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::string> text, study.data.Text(study.block_column));
  BlockLabels b;
  std::map<std::string, int> index;
  for (const std::string& label : text) {
    auto [it, inserted] = index.emplace(label, static_cast<int>(b.names.size()) + 1);
    if (inserted) {
      b.names.push_back(label);
      b.runs.push_back(0);
    }
    b.block.push_back(it->second);
    ++b.runs[it->second - 1];
  }
  if (b.names.size() < 2) {
    return absl::InvalidArgumentError(absl::StrCat("blocks.column ", study.block_column,
                                                   ": needs at least 2 distinct blocks, got ",
                                                   b.names.size()));
  }
  return b;
}

using BlockedResult = FitResult<BlockedFit>;

FitStatistics WarningStatistics(const BlockedFit& fit) {
  const AnovaRow* model = fit.FindAnova("Model");
  return FitStatistics{.model_p = model->p_value,
                       .residual_ss = fit.ols.residual_ss,
                       .total_ss = model->sum_of_squares + fit.ols.residual_ss,
                       .adj_r_squared = fit.adj_r_squared,
                       .pred_r_squared = fit.pred_r_squared,
                       .adequate_precision = fit.adequate_precision};
}

void PrintBlockedFit(const Study& study, const ResponseSpec& response, const BlockLabels& blocks,
                     const BlockedResult& b, const FitOutputOptions& o) {
  const BlockedFit& fit = b.fit;
  std::vector<std::string> names;
  for (const CoefficientRow& c : fit.coefficients) names.push_back(c.term);
  std::cout << "Response " << response.column << ": " << absl::StrJoin(names, " + ")
            << " (coded units) + block, " << fit.ols.num_observations << " runs in "
            << blocks.names.size() << " blocks (column " << study.block_column << ")\n";
  std::cout << "coded x_j = (value - centre) / half-range:";
  for (size_t j = 0; j < study.factors.size(); ++j) {
    std::cout << absl::StrFormat(" x%d = %s [%g, %g]", j + 1, study.factors[j].name,
                                 study.factors[j].low, study.factors[j].high);
  }
  std::cout << "\n\nCoefficients\n";
  PrintCoefficients(std::cout, fit.coefficients, o.confidence, o.digits, /*with_vif=*/true);
  std::cout << "\nBlock effects (sum-to-zero: each block's shift from the average block)\n";
  TextTable t({"block", "runs", "effect"});
  for (size_t g = 0; g < blocks.names.size(); ++g) {
    t.Add({blocks.names[g], absl::StrCat(blocks.runs[g]), Fixed(fit.block_effects[g], o.digits)});
  }
  t.Print(std::cout);
  std::cout << "\nEquation in coded units (x_j in [-1, 1]; the average block):\n  "
            << response.column << " = " << EquationText(fit.coefficients, o.digits) << "\n";
  std::cout << "\nANOVA (Block sequential, not tested; Model adjusted for blocks; terms Type III "
               "partial)\n";
  PrintAnova(std::cout, fit.anova, o.digits);
  std::cout << "\nR-squared and its kin leave the block SS out of the total\n";
  PrintFitResultTail(std::cout, b, RunLabels(study.data), o.predict, o.confidence, o.digits);
}

void JsonBlockedFit(Json& j, const Study& study, const ResponseSpec& response,
                    const BlockLabels& blocks, const BlockedResult& b, const FitOutputOptions& o) {
  const BlockedFit& fit = b.fit;
  j.BeginObject().Key("response").String(response.column).Key("kind").String("blocked");
  std::vector<std::string> names;
  for (const CoefficientRow& c : fit.coefficients) names.push_back(c.term);
  j.Key("terms").Strings(names).Key("confidence").Number(o.confidence);
  j.Key("block_column").String(study.block_column).Key("blocks").BeginArray();
  for (size_t g = 0; g < blocks.names.size(); ++g) {
    j.BeginObject().Key("block").String(blocks.names[g]).Key("runs").Int(blocks.runs[g]);
    j.Key("effect").Number(fit.block_effects[g]).EndObject();
  }
  j.EndArray();
  JsonFitResultTail(j, b, RunLabels(study.data), o.predict);
}

// The figures of a response-surface fit drawn from the average block's surface (block effects
// 0, as the predictions) or with --block from that block's (BlockSurface), the caption naming
// which: --plot the first response's contour; --plot-dir each response's contour, surface,
// perturbation, interaction and diagnostic plots.
// --block: the 1-based block the figures draw, 0 for the average block.
absl::StatusOr<int> ChosenBlock(const Study& study, const BlockLabels& blocks,
                                const FitOutputOptions& o) {
  if (o.block.empty()) return 0;
  if (o.plot.empty() && o.plot_dir.empty()) {
    return absl::InvalidArgumentError(
        "--block chooses the block the figures draw: give --plot or --plot-dir");
  }
  const auto it = std::find(blocks.names.begin(), blocks.names.end(), o.block);
  if (it == blocks.names.end()) {
    return absl::InvalidArgumentError(absl::StrCat("--block '", o.block, "' is not a block of ",
                                                   study.block_column, " (blocks ",
                                                   absl::StrJoin(blocks.names, ", "), ")"));
  }
  return static_cast<int>(it - blocks.names.begin()) + 1;
}

absl::Status WriteBlockedFigures(const Study& study, const Eigen::MatrixXd& coded,
                                 const BlockLabels& blocks, int block,
                                 const std::vector<ResponseSpec>& responses,
                                 const std::vector<BlockedResult>& results,
                                 const FitOutputOptions& o) {
  if (o.plot.empty() && o.plot_dir.empty()) return absl::OkStatus();
  BLENDSIM_ASSIGN_OR_RETURN(SliceGrid grid, MakeGrid(study, o.axes, o.at, 2));
  std::vector<plot::FigureContents> figures;
  for (size_t i = 0; i < results.size(); ++i) {
    if (o.plot_dir.empty() && i > 0) break;
    const BlockedFit& fit = results[i].fit;
    ResponseSurfaceFit surface = AverageBlockSurface(fit, o.confidence);
    std::string which = "average block (block effects 0)";
    if (block > 0) {
      BLENDSIM_ASSIGN_OR_RETURN(surface, BlockSurface(fit, block, o.confidence));
      which = absl::StrFormat("block %s (block effect %+.4f added)", blocks.names[block - 1],
                              fit.block_effects[block - 1]);
    }
    auto contour = [&](const std::string& path) -> absl::StatusOr<plot::FigureContents> {
      PlaneResponse response;
      response.fit = &surface;
      response.label = ResponseLabel(responses[i]);
      response.lower = responses[i].spec_lower;
      response.upper = responses[i].spec_upper;
      PlaneFigure figure;
      figure.title = absl::StrCat(response.label, ", ", which, SliceLabel(study, grid));
      figure.limit_kind = "specification limits";
      return DrawContour(study, coded, response, grid, figure, path);
    };
    if (i == 0 && !o.plot.empty()) {
      BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents c, contour(o.plot));
      figures.push_back(std::move(c));
    }
    if (o.plot_dir.empty()) continue;
    const std::string base = (std::filesystem::path(o.plot_dir) / responses[i].column).string();
    BLENDSIM_RETURN_IF_ERROR(WriteDiagnosticPlots(base, responses[i].column, false,
                                                  results[i].diagnostics, nullptr, o.json));
    BLENDSIM_ASSIGN_OR_RETURN(plot::FigureContents c, contour(base + "-contour.png"));
    figures.push_back(std::move(c));
    ResponseSpec labelled = responses[i];
    labelled.label =
        absl::StrCat(ResponseLabel(responses[i]), " (",
                     block > 0 ? "block " + blocks.names[block - 1] : "average block", ")");
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<plot::FigureContents> model,
                              DrawModelPlots(study, labelled, surface, grid, "", base));
    for (plot::FigureContents& m : model) figures.push_back(std::move(m));
  }
  if (!o.json) {
    std::cout << "\n";
    for (const plot::FigureContents& c : figures) PrintFigure(std::cout, c);
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status RunBlockedFit(const Study& study, const std::vector<ResponseSpec>& responses,
                           const FitOutputOptions& o) {
  BLENDSIM_ASSIGN_OR_RETURN(BlockLabels blocks, ReadBlocks(study));
  BLENDSIM_ASSIGN_OR_RETURN(Eigen::MatrixXd coded, StudyCoded(study));
  std::vector<Eigen::VectorXd> points;
  for (const std::string& p : o.predict) {
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd x, ActualPointToCoded(p, study.factors, "--predict"));
    points.push_back(x);
  }
  const int k = static_cast<int>(study.factors.size());
  std::vector<BlockedResult> results;
  for (const ResponseSpec& response : responses) {
    auto terms = ParseModel(response.model, k);
    if (!terms.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("response ", response.column, ": ", terms.status().message()));
    }
    BLENDSIM_ASSIGN_OR_RETURN(Eigen::VectorXd y, study.data.Numeric(response.column));
    auto fit = FitBlockedResponseSurface(coded, y, blocks.block, *terms, FitOptions{o.confidence});
    if (!fit.ok()) {
      return absl::Status(fit.status().code(),
                          absl::StrCat("response ", response.column, ": ", fit.status().message()));
    }
    BlockedResult b;
    b.fit = std::move(*fit);
    b.diagnostics = Diagnose(b.fit.ols);
    BLENDSIM_ASSIGN_OR_RETURN(RangeChoice range,
                              ResolvePhysicalRange(o.physical, response.column, y));
    const BlockedFit& bf = b.fit;
    b.warnings = CollectFitWarnings(
        response.column, WarningStatistics(bf),
        [&bf](const Eigen::VectorXd& x) { return PredictBlocked(bf, x).mean; }, study.factors,
        range, ResponseTransform{});
    PredictAt(
        response.column, points, o.predict, range,
        [&bf, &o](const Eigen::VectorXd& x) { return PredictBlocked(bf, x, o.confidence); }, &b);
    results.push_back(std::move(b));
  }
  if (!o.plot.empty() || !o.plot_dir.empty()) {
    BLENDSIM_RETURN_IF_ERROR(MakeGrid(study, o.axes, o.at, 2).status());  // before any output
  }
  BLENDSIM_ASSIGN_OR_RETURN(const int block, ChosenBlock(study, blocks, o));
  BLENDSIM_RETURN_IF_ERROR(EmitFitResults<BlockedFit>(
      responses, results, o,
      [&](Json& j, size_t i) { JsonBlockedFit(j, study, responses[i], blocks, results[i], o); },
      [&](size_t i) { PrintBlockedFit(study, responses[i], blocks, results[i], o); }));
  return WriteBlockedFigures(study, coded, blocks, block, responses, results, o);
}

}  // namespace blendsim::qbd::cli
