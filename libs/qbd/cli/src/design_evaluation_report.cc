#include "design_evaluation_report.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "text_table.h"

namespace blendsim::qbd::cli {
namespace {

// The FDS points at fractions 0, 0.1, ..., 1 (the curve holds more for the figure).
std::vector<FdsPoint> TenthsOf(const std::vector<FdsPoint>& fds) {
  std::vector<FdsPoint> tenths;
  for (const FdsPoint& p : fds) {
    const double scaled = 10 * p.fraction;
    if (std::abs(scaled - std::round(scaled)) < 1e-9) tenths.push_back(p);
  }
  return tenths;
}

}  // namespace

void PrintEvaluation(const EvaluationReport& report, std::ostream& out) {
  const DesignEvaluation& e = report.evaluation;
  out << "\nDesign evaluation for " << report.model << "\n"
      << "  region: " << report.region << "\n"
      << absl::StrFormat("  %d runs, %d terms, %d residual df\n", e.runs, e.parameters,
                         e.residual_df)
      << absl::StrFormat(
             "  D-efficiency %.2f %% (100 |X'X|^(1/p) / N), A-efficiency %.2f %%, "
             "G-efficiency %.2f %% (100 p / max SPV)\n",
             e.d_efficiency, e.a_efficiency, e.g_efficiency);
  if (report.relative_d_efficiency) {
    out << absl::StrFormat(
        "  D-efficiency relative to the approximate D-optimum on the candidates: %.2f %%\n",
        100 * *report.relative_d_efficiency);
  }
  out << absl::StrFormat(
      "  I criterion (mean scaled prediction variance over the region) %.4f, max SPV %.4f\n",
      e.i_criterion, e.max_spv);
  TextTable t({"term", "VIF", "SE/sigma", "range", absl::StrFormat("power %%")});
  for (const TermEvaluation& term : e.terms) {
    t.Add({term.term, Fixed(term.vif, 4), Fixed(std::sqrt(term.variance), 4), Fixed(term.range, 4),
           Fixed(100 * term.power, 1)});
  }
  out << absl::StrFormat(
      "  power of each term's t test at delta / sigma = %g, alpha = %g (b = delta / range)\n",
      e.signal_to_noise, e.alpha);
  t.Print(out);
  out << "Fraction of design space (scaled prediction variance not exceeded on that fraction)\n";
  std::vector<std::string> header = {"fraction"}, values = {"SPV"};
  for (const FdsPoint& p : TenthsOf(e.fds)) {
    header.push_back(Fixed(p.fraction, 2));
    values.push_back(Fixed(p.spv, 3));
  }
  TextTable fds(header);
  fds.Add(values);
  fds.Print(out);
}

void EvaluationJson(const EvaluationReport& report, Json& j) {
  const DesignEvaluation& e = report.evaluation;
  j.BeginObject()
      .Key("model")
      .String(report.model)
      .Key("region")
      .String(report.region)
      .Key("runs")
      .Int(e.runs)
      .Key("terms_count")
      .Int(e.parameters)
      .Key("residual_df")
      .Int(e.residual_df)
      .Key("d_efficiency_pct")
      .Number(e.d_efficiency)
      .Key("a_efficiency_pct")
      .Number(e.a_efficiency)
      .Key("g_efficiency_pct")
      .Number(e.g_efficiency)
      .Key("relative_d_efficiency_pct");
  if (report.relative_d_efficiency) {
    j.Number(100 * *report.relative_d_efficiency);
  } else {
    j.Null();
  }
  if (report.sample) {
    j.Key("region_sample")
        .BeginObject()
        .Key("draws")
        .Int(report.sample->draws)
        .Key("seed")
        .Number(static_cast<double>(report.sample->seed))
        .Key("method")
        .String(report.sample->method)
        .Key("acceptance")
        .Number(report.sample->acceptance)
        .EndObject();
  }
  j.Key("i_criterion")
      .Number(e.i_criterion)
      .Key("max_spv")
      .Number(e.max_spv)
      .Key("signal_to_noise")
      .Number(e.signal_to_noise)
      .Key("alpha")
      .Number(e.alpha)
      .Key("terms")
      .BeginArray();
  for (const TermEvaluation& t : e.terms) {
    j.BeginObject()
        .Key("term")
        .String(t.term)
        .Key("vif")
        .Number(t.vif)
        .Key("variance")
        .Number(t.variance)
        .Key("range")
        .Number(t.range)
        .Key("noncentrality")
        .Number(t.noncentrality)
        .Key("power")
        .Number(t.power)
        .EndObject();
  }
  j.EndArray().Key("fds").BeginArray();
  for (const FdsPoint& p : TenthsOf(e.fds)) {
    j.BeginObject().Key("fraction").Number(p.fraction).Key("spv").Number(p.spv).EndObject();
  }
  j.EndArray().EndObject();
}

}  // namespace blendsim::qbd::cli
