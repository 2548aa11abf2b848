#include "virtual_doe_kind.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/figures/charts.h"
#include "blendsim/qbd/fit_warnings.h"
#include "blendsim/qbd/response_surface.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/study.h"
#include "study_report.h"

namespace blendsim::server {
namespace {

bool TimeResolved(v1::DoeResponse::Quantity q) {
  return q == v1::DoeResponse::CONTENT || q == v1::DoeResponse::CU || q == v1::DoeResponse::LACEY;
}

std::string ColumnOf(v1::DoeResponse::Quantity q) {
  switch (q) {
    case v1::DoeResponse::CONTENT:
      return "content_pct";
    case v1::DoeResponse::CU:
      return "cu_pct";
    case v1::DoeResponse::LACEY:
      return "lacey_index";
    case v1::DoeResponse::FIRST_TIME:
      return "first_time_s";
    case v1::DoeResponse::STABLE_TIME:
      return "stable_time_s";
    default:
      return "response";
  }
}

double ValueOf(v1::DoeResponse::Quantity q, const v1::SeriesPoint& p) {
  switch (q) {
    case v1::DoeResponse::CONTENT:
      return p.mean_content_pct();
    case v1::DoeResponse::CU:
      return p.cu_pct();
    default:
      return p.lacey_index();
  }
}

double EndPointValue(v1::DoeResponse::Quantity q, const v1::EndPoint& end) {
  if (q == v1::DoeResponse::FIRST_TIME) {
    return end.reached() && end.first_index() >= 0 ? end.first_time_s() : std::nan("");
  }
  return end.stable_index() >= 0 ? end.stable_time_s() : std::nan("");
}

// The rows one response is fitted on: coded factors (time_s last, when it varies) and y.
struct ResponseData {
  std::vector<std::vector<double>> coded;
  std::vector<double> y;
  std::vector<std::string> where;  // "run 3, t = 120 s"
  std::vector<int> run;
};

struct Context {
  const v1::VirtualDoeSpec* doe;
  const spec::DoePlan* plan;
  const std::vector<ChildResult>* children;
  bool time_factor;  // more than one time: time_s is a factor of the time-resolved models
  double t_lo, t_hi;
  double spacing;  // series spacing, for reading a time
};

double CodeTime(const Context& c, double t) {
  return (t - 0.5 * (c.t_lo + c.t_hi)) / (0.5 * (c.t_hi - c.t_lo));
}

ResponseData Collect(const Context& c, v1::DoeResponse::Quantity q) {
  ResponseData data;
  for (int r = 0; r < c.plan->design.num_runs(); ++r) {
    if (static_cast<size_t>(r) >= c.children->size()) break;
    const ChildResult& child = (*c.children)[r];
    if (child.job.state != jobstore::JobState::kSucceeded) continue;
    std::vector<double> x(c.plan->design.coded.row(r).data(),
                          c.plan->design.coded.row(r).data() + c.plan->design.num_factors());
    if (!TimeResolved(q)) {
      const double v = EndPointValue(q, child.report.end_point());
      if (!std::isfinite(v)) continue;
      data.coded.push_back(x);
      data.y.push_back(v);
      data.where.push_back(absl::StrCat("run ", r + 1));
      data.run.push_back(r);
      continue;
    }
    for (double t : c.plan->times_s) {
      const v1::SeriesPoint* p = PointAt(child.series, t, 0.51 * c.spacing);
      if (p == nullptr || !std::isfinite(ValueOf(q, *p))) continue;
      std::vector<double> xt = x;
      if (c.time_factor) xt.push_back(CodeTime(c, t));
      data.coded.push_back(std::move(xt));
      data.y.push_back(ValueOf(q, *p));
      data.where.push_back(absl::StrCat("run ", r + 1, ", t = ", Num(t), " s"));
      data.run.push_back(r);
    }
  }
  return data;
}

Eigen::MatrixXd Matrix(const std::vector<std::vector<double>>& rows, int cols) {
  Eigen::MatrixXd m(static_cast<int>(rows.size()), cols);
  for (size_t i = 0; i < rows.size(); ++i) {
    for (int j = 0; j < cols; ++j) m(static_cast<int>(i), j) = rows[i][j];
  }
  return m;
}

}  // namespace

absl::StatusOr<std::vector<v1::JobSpec>> VirtualDoeKind::Children(const v1::JobSpec& spec) const {
  absl::StatusOr<spec::DoePlan> plan = spec::PlanVirtualDoe(spec);
  if (!plan.ok()) return plan.status();
  return std::move(plan->children);
}

ParentOutcome VirtualDoeKind::Finish(const v1::JobSpec& spec,
                                     const std::vector<ChildResult>& children) const {
  ParentOutcome outcome;
  const v1::VirtualDoeSpec& doe = spec.virtual_doe();
  absl::StatusOr<spec::DoePlan> planned = spec::PlanVirtualDoe(spec);
  if (!planned.ok()) {
    outcome.state = jobstore::JobState::kFailed;
    outcome.message = absl::StrCat("the design: ", planned.status().message());
    return outcome;
  }
  const spec::DoePlan& plan = *planned;
  const int k = plan.design.num_factors();
  Context c{.doe = &doe,
            .plan = &plan,
            .children = &children,
            .time_factor = plan.times_s.size() > 1,
            .t_lo = plan.times_s.front(),
            .t_hi = plan.times_s.back(),
            .spacing = 1e9};
  for (const ChildResult& child : children) {
    if (child.series.size() > 1) {
      c.spacing = child.series[1].time_s() - child.series[0].time_s();
      break;
    }
  }
  std::vector<std::string> factor_names;
  for (const v1::DoeFactor& f : doe.factors()) factor_names.push_back(f.name());

  StudyFiles files;
  std::vector<std::string> notes;
  report::Document doc;
  doc.title =
      absl::StrCat("Virtual design of experiments: ", spec.name().empty() ? "doe" : spec.name());
  doc.metadata = {
      {"study kind", "virtual DoE"},
      {"design", v1::VirtualDoeSpec::Design_Name(doe.design())},
      {"runs", std::to_string(plan.design.num_runs())},
      {"times read [s]", absl::StrJoin(plan.times_s, ", ", [](std::string* out, double t) {
         absl::StrAppend(out, Num(t));
       })}};

  // ---- the design and its runs ----
  report::Section design;
  design.id = "design";
  design.title = "Design";
  design.paragraphs.push_back(absl::StrCat(
      "Coded units x = (value - centre) / half-range over each factor's [low, high]; runs in "
      "randomised order (seed ",
      doe.seed(), "). ",
      c.time_factor ? absl::StrCat("Time-resolved responses add the factor time_s (x", k + 1,
                                   "), coded over [", Num(c.t_lo), ", ", Num(c.t_hi), "] s.")
                    : ""));
  report::Table runs;
  runs.id = "design_runs";
  runs.caption = "Design runs and their jobs";
  runs.columns = {"run", "job_id", "state", "point_type"};
  for (const v1::DoeFactor& f : doe.factors())
    runs.columns.push_back(f.name() + " (" + f.field() + ")");
  for (int j = 0; j < k; ++j) runs.columns.push_back(absl::StrCat("x", j + 1));
  report::Table factors;
  factors.id = "factors";
  factors.caption = "Factors";
  factors.columns = {"coded", "name", "spec field", "low", "high"};
  for (int j = 0; j < k; ++j) {
    factors.rows.push_back({absl::StrCat("x", j + 1), doe.factors(j).name(), doe.factors(j).field(),
                            Num(doe.factors(j).low()), Num(doe.factors(j).high())});
  }
  if (c.time_factor) {
    factors.rows.push_back({absl::StrCat("x", k + 1), spec::kDoeTimeFactor,
                            "series time (blending)", Num(c.t_lo), Num(c.t_hi)});
  }
  int succeeded = 0;
  for (int r = 0; r < plan.design.num_runs(); ++r) {
    const ChildResult* child = static_cast<size_t>(r) < children.size() ? &children[r] : nullptr;
    const bool ok = child != nullptr && child->job.state == jobstore::JobState::kSucceeded;
    succeeded += ok ? 1 : 0;
    std::vector<std::string> row = {
        std::to_string(r + 1), child ? std::to_string(child->job.job_id) : "",
        child ? std::string(jobstore::JobStateName(child->job.state)) : "missing",
        qbd::PointTypeName(plan.design.point_type[r])};
    for (int j = 0; j < k; ++j) row.push_back(Num(plan.actual(r, j)));
    for (int j = 0; j < k; ++j) row.push_back(Num(plan.design.coded(r, j)));
    runs.rows.push_back(std::move(row));
    if (child != nullptr && !ok) {
      design.warnings.push_back(absl::StrCat("run ", r + 1, " (job ", child->job.job_id, ") ",
                                             jobstore::JobStateName(child->job.state),
                                             ": left out of the fits. ", child->job.error_message));
    }
  }
  AddTable(files, design, std::move(factors));
  AddTable(files, design, std::move(runs));

  // ---- data for `blendsim qbd` ----
  report::Table data;
  data.id = "doe_data";
  data.caption = "Simulated responses at the times read (input of doe_study.yaml)";
  data.columns = {"run", "job_id"};
  for (const std::string& n : factor_names) data.columns.push_back(n);
  for (const char* col : {"time_s", "content_pct", "cu_pct", "lacey_index"}) {
    data.columns.emplace_back(col);
  }
  report::Table ends;
  ends.id = "doe_endpoints";
  ends.caption = "Blend end-point per run (empty: not reached within the simulated time)";
  ends.columns = {"run", "job_id"};
  for (const std::string& n : factor_names) ends.columns.push_back(n);
  ends.columns.insert(ends.columns.end(), {"first_T_i", "first_time_s", "stable_time_s"});
  for (int r = 0; r < plan.design.num_runs() && static_cast<size_t>(r) < children.size(); ++r) {
    const ChildResult& child = children[r];
    if (child.job.state != jobstore::JobState::kSucceeded) continue;
    std::vector<std::string> head = {std::to_string(r + 1), std::to_string(child.job.job_id)};
    for (int j = 0; j < k; ++j) head.push_back(Num(plan.actual(r, j)));
    for (double t : plan.times_s) {
      const v1::SeriesPoint* p = PointAt(child.series, t, 0.51 * c.spacing);
      if (p == nullptr) continue;
      std::vector<std::string> row = head;
      row.insert(row.end(),
                 {Num(t), Num(p->mean_content_pct()), Num(p->cu_pct()), Num(p->lacey_index())});
      data.rows.push_back(std::move(row));
    }
    const v1::EndPoint& end = child.report.end_point();
    std::vector<std::string> row = head;
    row.insert(row.end(),
               {end.reached() && end.first_index() >= 0 ? std::to_string(end.first_index()) : "",
                Num(EndPointValue(v1::DoeResponse::FIRST_TIME, end)),
                Num(EndPointValue(v1::DoeResponse::STABLE_TIME, end))});
    ends.rows.push_back(std::move(row));
  }
  AddTable(files, design, std::move(data));
  AddTable(files, design, std::move(ends));

  // ---- one fitted response surface per response ----
  const v1::EndPointTargets targets =
      spec::ResolvedEndPointTargets(doe.base().blending().targets());
  std::vector<report::Section> fits;
  std::string study_responses;
  for (int i = 0; i < doe.responses_size(); ++i) {
    const v1::DoeResponse& resp = doe.responses(i);
    const std::string column = ColumnOf(resp.quantity());
    const std::string id = absl::StrCat("fit-", i + 1, "-", Slug(column));
    report::Section section;
    section.id = id;
    section.title = absl::StrCat("Response ", i + 1, ": ", column);
    const ResponseData rd = Collect(c, resp.quantity());
    const int nf = k + (TimeResolved(resp.quantity()) && c.time_factor ? 1 : 0);
    const std::string model = resp.model().empty() ? "quadratic" : resp.model();
    absl::StatusOr<std::vector<qbd::Term>> terms = qbd::ParseModel(model, nf);
    if (!terms.ok()) {
      section.warnings.push_back(absl::StrCat("model '", model, "': ", terms.status().message()));
      fits.push_back(std::move(section));
      continue;
    }
    const Eigen::MatrixXd x = Matrix(rd.coded, nf);
    const Eigen::VectorXd y =
        Eigen::Map<const Eigen::VectorXd>(rd.y.data(), static_cast<int>(rd.y.size()));
    absl::StatusOr<qbd::ResponseSurfaceFit> fit = resp.reduce()
                                                      ? qbd::BackwardEliminate(x, y, *terms)
                                                      : qbd::FitResponseSurface(x, y, *terms);
    if (!fit.ok()) {
      section.warnings.push_back(
          absl::StrCat("no fit on ", rd.y.size(), " rows: ", fit.status().message()));
      notes.push_back(absl::StrCat(column, " not fitted"));
      fits.push_back(std::move(section));
      continue;
    }
    for (std::string& w : qbd::FitWarnings(*fit)) section.warnings.push_back(std::move(w));
    std::vector<std::string> names;
    for (const qbd::Term& t : fit->terms) names.push_back(qbd::TermName(t));
    section.paragraphs.push_back(absl::StrFormat(
        "%d rows, model %s%s: R2 = %.4g, adjusted R2 = %.4g, predicted R2 = %.4g, adequate "
        "precision = %.4g, S = %.4g.",
        static_cast<int>(rd.y.size()), absl::StrJoin(names, " + "),
        resp.reduce() ? " (reduced by backward elimination, p > 0.05, hierarchical)" : "",
        fit->r_squared, fit->adj_r_squared, fit->pred_r_squared, fit->adequate_precision,
        fit->std_dev));
    report::Table anova;
    anova.id = id + "-anova";
    anova.caption = absl::StrCat("ANOVA of ", column, " (Type III sums of squares)");
    anova.columns = {"source", "SS", "df", "MS", "F", "p"};
    for (const qbd::AnovaRow& a : fit->anova) {
      anova.rows.push_back({a.source, Num(a.sum_of_squares), std::to_string(a.df),
                            Num(a.mean_square), Num(a.f_value), Num(a.p_value)});
    }
    report::Table coef;
    coef.id = id + "-coefficients";
    coef.caption = absl::StrCat("Coefficients of ", column, " in coded units");
    coef.columns = {"term", "estimate", "se", "t", "p", "ci95_low", "ci95_high", "VIF"};
    for (const qbd::CoefficientRow& r : fit->coefficients) {
      coef.rows.push_back({r.term, Num(r.estimate), Num(r.standard_error), Num(r.t_value),
                           Num(r.p_value), Num(r.ci_low), Num(r.ci_high), Num(r.vif)});
    }
    report::Table pva;
    pva.id = id + "-predicted";
    pva.caption = absl::StrCat("Actual and predicted ", column);
    pva.columns = {"row", "actual", "predicted", "residual"};
    figures::Line points{.label = "rows"};
    points.line = false;
    for (size_t r = 0; r < rd.y.size(); ++r) {
      const Eigen::VectorXd at = x.row(static_cast<int>(r)).transpose();
      const double p = qbd::PredictMean(*fit, at);
      pva.rows.push_back({rd.where[r], Num(rd.y[r]), Num(p), Num(rd.y[r] - p)});
      points.x.push_back(rd.y[r]);
      points.y.push_back(p);
    }
    const double lo = std::min(y.minCoeff(), *std::min_element(points.y.begin(), points.y.end()));
    const double hi = std::max(y.maxCoeff(), *std::max_element(points.y.begin(), points.y.end()));
    figures::Line diagonal{.label = "predicted = actual",
                           .x = {lo, hi},
                           .y = {lo, hi},
                           .colour = figures::Colour::kGrey};
    diagonal.points = false;
    figures::LineChart chart;
    chart.title = absl::StrCat("Predicted against actual: ", column);
    chart.note = absl::StrFormat("R2 = %.3f, adj. R2 = %.3f, pred. R2 = %.3f", fit->r_squared,
                                 fit->adj_r_squared, fit->pred_r_squared);
    chart.x.label = absl::StrCat("simulated ", column);
    chart.y.label = absl::StrCat("model ", column);
    chart.lines = {diagonal, points};
    AddFigure(files, section, figures::RenderLineChart(chart),
              {.id = id + "-fig",
               .caption = chart.title + " (" + chart.note + ")",
               .alt = chart.title,
               .data_tables = {pva.id}});

    // The lab data beside the simulated model: where a measured value leaves its 95 % PI.
    if (resp.quantity() == v1::DoeResponse::CONTENT || resp.quantity() == v1::DoeResponse::CU) {
      report::Table lab;
      lab.id = id + "-lab";
      lab.caption = absl::StrCat("Lab data against the simulated model of ", column);
      lab.columns = {"point", "time_s", "measured", "model", "pi95_low", "pi95_high", "verdict"};
      int disagree = 0, compared = 0;
      for (int p = 0; p < doe.lab_data_size(); ++p) {
        const v1::ExperimentPoint& e = doe.lab_data(p);
        const bool content = resp.quantity() == v1::DoeResponse::CONTENT;
        if (content ? !e.has_content_pct() : !e.has_cu_pct()) continue;
        Eigen::VectorXd at(nf);
        bool inside = true;
        for (int j = 0; j < k; ++j) {
          const v1::DoeFactor& f = doe.factors(j);
          const double v = e.factors().at(f.name());
          at(j) = (v - 0.5 * (f.low() + f.high())) / (0.5 * (f.high() - f.low()));
          inside = inside && std::abs(at(j)) <= 1 + 1e-9;
        }
        if (nf > k) {
          at(k) = CodeTime(c, e.time_s());
          inside = inside && std::abs(at(k)) <= 1 + 1e-9;
        }
        const qbd::Prediction pr = qbd::Predict(*fit, at);
        const double measured = content ? e.content_pct() : e.cu_pct();
        const bool out = measured < pr.pi_low || measured > pr.pi_high;
        ++compared;
        disagree += out ? 1 : 0;
        lab.rows.push_back({std::to_string(p + 1), Num(e.time_s()), Num(measured), Num(pr.mean),
                            Num(pr.pi_low), Num(pr.pi_high),
                            absl::StrCat(out ? "disagrees" : "agrees",
                                         inside ? "" : " (outside the design: extrapolated)")});
      }
      if (compared > 0) {
        section.paragraphs.push_back(absl::StrCat(
            "Lab data: ", compared - disagree, " of ", compared,
            " measured points lie inside the simulated model's 95 % prediction interval."));
        if (disagree > 0) {
          section.warnings.push_back(absl::StrCat(
              disagree, " of ", compared, " lab points of ", column,
              " lie outside the simulated model's 95 % prediction interval: the simulated and "
              "measured surfaces disagree there (see the table ",
              lab.id, ")."));
        }
        AddTable(files, section, std::move(lab));
      }
    }
    AddTable(files, section, std::move(anova));
    AddTable(files, section, std::move(coef));
    AddTable(files, section, std::move(pva));
    fits.push_back(std::move(section));
    notes.push_back(absl::StrFormat("%s R2 %.3f", column, fit->r_squared));

    if (TimeResolved(resp.quantity())) {
      std::vector<std::string> coded_names;
      for (const std::string& n : names) {
        if (n != "1") coded_names.push_back(n);
      }
      absl::StrAppend(&study_responses, "  - column: ", column, "\n    model: \"",
                      absl::StrJoin(coded_names, ","), "\"\n");
      if (resp.quantity() == v1::DoeResponse::CONTENT) {
        absl::StrAppend(
            &study_responses, "    specification: {lower: ", Num(targets.content_min_pct()),
            ", upper: ", Num(targets.content_max_pct()), "}\n",
            "    desirability: {goal: maximize, lower: ", Num(targets.content_min_pct()),
            ", upper: ", Num(targets.content_max_pct()), "}\n");
      } else if (resp.quantity() == v1::DoeResponse::CU) {
        absl::StrAppend(&study_responses, "    specification: {upper: ", Num(targets.cu_max_pct()),
                        "}\n    desirability: {goal: minimize, lower: 0, upper: ",
                        Num(targets.cu_max_pct()), "}\n");
      }
    }
  }

  // A study file for `blendsim qbd optimize / space / par` on the simulated data.
  if (!study_responses.empty()) {
    std::string yaml = absl::StrCat(
        "# The virtual DoE's simulated responses as a blendsim QbD study file (docs/qbd.md):\n"
        "#   blendsim qbd optimize --study doe_study.yaml\n"
        "#   blendsim qbd space --study doe_study.yaml --monte-carlo\n"
        "# Download doe_data.csv beside it. Models are the ones fitted in report.html.\n"
        "data: doe_data.csv\nfactors:\n");
    for (const v1::DoeFactor& f : doe.factors()) {
      absl::StrAppend(&yaml, "  - {column: ", f.name(), ", low: ", Num(f.low()),
                      ", high: ", Num(f.high()), "}\n");
    }
    if (c.time_factor) {
      absl::StrAppend(&yaml, "  - {column: time_s, low: ", Num(c.t_lo), ", high: ", Num(c.t_hi),
                      "}\n");
    }
    absl::StrAppend(&yaml, "responses:\n", study_responses);
    outcome.files.emplace_back("doe_study.yaml", std::move(yaml));
  }

  report::Section inputs = InputsSection(spec, children, files);
  doc.sections.push_back(std::move(design));
  for (report::Section& s : fits) doc.sections.push_back(std::move(s));
  doc.sections.push_back(std::move(inputs));

  outcome.state = succeeded > 0 ? jobstore::JobState::kSucceeded : jobstore::JobState::kFailed;
  outcome.message = absl::StrCat(succeeded, " of ", plan.design.num_runs(), " runs succeeded",
                                 notes.empty() ? "" : "; ", absl::StrJoin(notes, "; "));
  outcome.message += WriteStudyFiles(std::move(files), std::move(doc), outcome);
  return outcome;
}

}  // namespace blendsim::server
