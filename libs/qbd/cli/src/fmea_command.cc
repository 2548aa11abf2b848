// `qbd fmea`: FMEA risk assessment: RPNs, risk levels, Pareto charts.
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
#include "blendsim/qbd/fmea.h"
#include "blendsim/qbd/plot.h"
#include "commands.h"
#include "json.h"
#include "study.h"
#include "table_io.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

struct FmeaFlags {
  std::string file;
  double confidence = 0.9;
  int medium_from = 82;
  int high_from = 246;
  std::string plot_iqa;  // empty = overall
  bool json = false;
  std::string plot;
};

absl::StatusOr<std::vector<FmeaEntry>> ReadFmea(const std::string& path) {
  std::vector<FmeaEntry> entries;
  if (cli::EndsWithYaml(path)) {
    BLENDSIM_ASSIGN_OR_RETURN(YAML::Node root, LoadYaml(path));
    const YAML::Node list = root["entries"] ? root["entries"] : root;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string p = absl::StrCat("entries[", i, "]");
      FmeaEntry e;
      BLENDSIM_ASSIGN_OR_RETURN(e.parameter,
                                YamlAs<std::string>(list[i]["parameter"], p + ".parameter"));
      BLENDSIM_ASSIGN_OR_RETURN(e.iqa, YamlAs<std::string>(list[i]["iqa"], p + ".iqa"));
      BLENDSIM_ASSIGN_OR_RETURN(e.severity, YamlAs<int>(list[i]["severity"], p + ".severity"));
      BLENDSIM_ASSIGN_OR_RETURN(e.probability,
                                YamlAs<int>(list[i]["probability"], p + ".probability"));
      BLENDSIM_ASSIGN_OR_RETURN(e.detectability,
                                YamlAs<int>(list[i]["detectability"], p + ".detectability"));
      entries.push_back(e);
    }
    return entries;
  }
  BLENDSIM_ASSIGN_OR_RETURN(Table t, cli::ReadCsv(path));
  BLENDSIM_ASSIGN_OR_RETURN(auto parameter, t.Text("parameter"));
  BLENDSIM_ASSIGN_OR_RETURN(auto iqa, t.Text("iqa"));
  BLENDSIM_ASSIGN_OR_RETURN(auto s, t.Integers("severity"));
  BLENDSIM_ASSIGN_OR_RETURN(auto p, t.Integers("probability"));
  BLENDSIM_ASSIGN_OR_RETURN(auto d, t.Integers("detectability"));
  for (size_t i = 0; i < parameter.size(); ++i) {
    entries.push_back({parameter[i], iqa[i], s[i], p[i], d[i]});
  }
  return entries;
}

absl::Status RunFmea(const FmeaFlags& f) {
  if (!f.plot.empty()) BLENDSIM_RETURN_IF_ERROR(plot::CheckPlotPath(f.plot, "--plot"));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<FmeaEntry> entries, ReadFmea(f.file));
  BLENDSIM_ASSIGN_OR_RETURN(auto scores, ScoreFmea(entries, {f.medium_from, f.high_from}));
  BLENDSIM_ASSIGN_OR_RETURN(auto charts, BuildPareto(scores, f.confidence));
  const std::vector<std::string> critical = CriticalParameters(scores, f.confidence);
  if (f.json) {
    Json j;
    j.BeginObject().Key("threshold").Number(ParetoThreshold(f.confidence));
    j.Key("scores").BeginArray();
    for (const FmeaScore& s : scores) {
      j.BeginObject()
          .Key("parameter")
          .String(s.entry.parameter)
          .Key("iqa")
          .String(s.entry.iqa)
          .Key("severity")
          .Int(s.entry.severity)
          .Key("probability")
          .Int(s.entry.probability)
          .Key("detectability")
          .Int(s.entry.detectability)
          .Key("rpn")
          .Int(s.rpn)
          .Key("risk")
          .String(std::string(RiskLevelName(s.level)))
          .EndObject();
    }
    j.EndArray().Key("pareto").BeginArray();
    for (const ParetoChart& c : charts) {
      j.BeginObject().Key("iqa").String(c.iqa.empty() ? "overall" : c.iqa).Key("bars").BeginArray();
      for (const ParetoBar& b : c.bars) {
        j.BeginObject()
            .Key("label")
            .String(b.label)
            .Key("rpn")
            .Int(b.rpn)
            .Key("percent")
            .Number(b.percent)
            .Key("cumulative_percent")
            .Number(b.cumulative_percent)
            .Key("above_threshold")
            .Bool(b.above_threshold)
            .EndObject();
      }
      j.EndArray().EndObject();
    }
    j.EndArray().Key("critical_parameters").Strings(critical).EndObject();
    std::cout << j.str() << "\n";
  } else {
    TextTable t({"parameter", "iqa", "S", "P", "D", "RPN", "risk"});
    for (const FmeaScore& s : scores) {
      t.Add({s.entry.parameter, s.entry.iqa, absl::StrCat(s.entry.severity),
             absl::StrCat(s.entry.probability), absl::StrCat(s.entry.detectability),
             absl::StrCat(s.rpn), std::string(RiskLevelName(s.level))});
    }
    t.Print(std::cout);
    std::cout << absl::StrFormat("\nPareto threshold = 729 x (1 - %g) = %.1f\n", f.confidence,
                                 ParetoThreshold(f.confidence));
    for (const ParetoChart& c : charts) {
      std::cout << "\nPareto: " << (c.iqa.empty() ? "overall" : c.iqa) << "\n";
      TextTable p({"", "RPN", "%", "cum %", "above"});
      for (const ParetoBar& b : c.bars) {
        p.Add({b.label, absl::StrCat(b.rpn), Fixed(b.percent, 1), Fixed(b.cumulative_percent, 1),
               b.above_threshold ? "yes" : "no"});
      }
      p.Print(std::cout);
    }
    std::cout << "\ncritical process parameters: " << absl::StrJoin(critical, ", ") << "\n";
  }
  if (!f.plot.empty()) {
    const ParetoChart* chart = &charts.back();
    if (!f.plot_iqa.empty() && f.plot_iqa != "overall") {
      chart = nullptr;
      for (const ParetoChart& c : charts) {
        if (c.iqa == f.plot_iqa) chart = &c;
      }
      if (chart == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("--iqa '", f.plot_iqa, "' is not an IQA of ", f.file));
      }
    }
    const std::string title =
        absl::StrCat("RPN Pareto chart: ", chart->iqa.empty() ? "all IQAs" : chart->iqa);
    BLENDSIM_RETURN_IF_ERROR(plot::ParetoPng(*chart, title, f.plot).status());
  }
  return absl::OkStatus();
}

}  // namespace

void AddFmeaCommand(CLI::App* qbd, int* exit_code) {
  auto f = std::make_shared<FmeaFlags>();
  CLI::App* cmd = qbd->add_subcommand(
      "fmea",
      "FMEA risk assessment: RPN = S x P x D, risk levels, Pareto charts (CSV or YAML "
      "with parameter, iqa, severity, probability, detectability)");
  cmd->add_option("file", f->file, "FMEA table (.csv, or .yaml with a list 'entries')")->required();
  cmd->add_option("--confidence", f->confidence, "Pareto threshold = 729 x (1 - confidence)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--medium-from", f->medium_from, "lowest medium-risk RPN (default 82)");
  cmd->add_option("--high-from", f->high_from, "lowest high-risk RPN (default 246)");
  cmd->add_option("--iqa", f->plot_iqa, "IQA to plot (default: overall chart)");
  cmd->add_flag("--json", f->json, "print JSON");
  cmd->add_option("--plot", f->plot, "write the Pareto chart to FILE.png, .svg or .pdf");
  cmd->callback([f, exit_code] { Run("fmea", exit_code, [f] { return RunFmea(*f); }); });
}

}  // namespace blendsim::qbd::cli
