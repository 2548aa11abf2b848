#include "scale_up_kind.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "blendsim/figures/charts.h"
#include "blendsim/qbd/validation.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/study.h"
#include "study_report.h"

namespace blendsim::server {
namespace {

constexpr int kMaxBars = 30;  // Figure 10 shows at most this many T_i; the CSV has them all

struct Stats {
  double mean = std::nan("");
  double sd = std::nan("");
  int n = 0;
};

Stats StatsOf(const std::vector<double>& values) {
  Stats s;
  double sum = 0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++s.n;
    }
  }
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  double ss = 0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  }
  s.sd = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : std::nan("");
  return s;
}

// One vessel's replicates and the per-T_i means over them.
struct VesselRuns {
  std::string name;
  std::vector<const ChildResult*> children;   // every replicate
  std::vector<const ChildResult*> succeeded;  // those with results
  double volume_m3 = std::nan("");
  struct Point {
    int index = 0;
    double time_s = 0;
    Stats content, cu, lacey;
  };
  std::vector<Point> points;
  Stats first_index, first_time, stable_time;
  int reached = 0;
};

bool Reached(const v1::EndPoint& end) { return end.reached() && end.first_index() >= 0; }

VesselRuns Aggregate(const std::string& name, std::vector<const ChildResult*> children) {
  VesselRuns v;
  v.name = name;
  v.children = std::move(children);
  size_t length = 0;
  for (const ChildResult* c : v.children) {
    if (c->job.state != jobstore::JobState::kSucceeded) continue;
    v.succeeded.push_back(c);
    length = std::max(length, c->series.size());
    if (!std::isfinite(v.volume_m3) && c->report.vessel_volume_m3() > 0) {
      v.volume_m3 = c->report.vessel_volume_m3();
    }
  }
  for (size_t i = 0; i < length; ++i) {
    std::vector<double> content, cu, lacey;
    VesselRuns::Point p;
    p.index = static_cast<int>(i);
    for (const ChildResult* c : v.succeeded) {
      if (i >= c->series.size()) continue;
      p.time_s = c->series[i].time_s();
      content.push_back(c->series[i].mean_content_pct());
      cu.push_back(c->series[i].cu_pct());
      lacey.push_back(c->series[i].lacey_index());
    }
    p.content = StatsOf(content);
    p.cu = StatsOf(cu);
    p.lacey = StatsOf(lacey);
    v.points.push_back(p);
  }
  std::vector<double> first_index, first_time, stable_time;
  for (const ChildResult* c : v.succeeded) {
    const v1::EndPoint& end = c->report.end_point();
    if (!Reached(end)) continue;
    ++v.reached;
    first_index.push_back(end.first_index());
    first_time.push_back(end.first_time_s());
    if (end.stable_index() >= 0) stable_time.push_back(end.stable_time_s());
  }
  v.first_index = StatsOf(first_index);
  v.first_time = StatsOf(first_time);
  v.stable_time = StatsOf(stable_time);
  return v;
}

// Figure 10 for one vessel: content bars and the CU line against T_i.
void AddContentCuFigure(const VesselRuns& v, const v1::EndPointTargets& targets,
                        const std::string& data_table, StudyFiles& files,
                        report::Section& section) {
  figures::BarChart chart;
  chart.title = absl::StrCat(v.name, ": drug content and CU against T_i");
  const size_t n = v.points.size();
  const size_t step = std::max<size_t>(1, (n + kMaxBars - 1) / kMaxBars);
  chart.note = absl::StrCat("mean over ", v.succeeded.size(), " replicate(s), error bars 1 SD",
                            step > 1 ? absl::StrCat("; every ", step, "th T_i shown") : "");
  chart.x_label = "T_i (save interval index)";
  chart.y.label = "drug content [% of nominal]";
  chart.y_right = figures::Axis{.label = "CU (RSD) [%]"};
  figures::BarGroup content{.label = "content", .colour = figures::Colour::kBlue};
  figures::Line cu{.label = "CU", .colour = figures::Colour::kRed};
  for (size_t i = 0; i < n; i += step) {
    const VesselRuns::Point& p = v.points[i];
    chart.categories.push_back(absl::StrCat("T", p.index));
    content.values.push_back(p.content.mean);
    content.errors.push_back(std::isfinite(p.content.sd) ? p.content.sd : 0);
    cu.x.push_back(static_cast<double>(chart.categories.size() - 1));
    cu.y.push_back(p.cu.mean);
    cu.y_low.push_back(p.cu.mean - (std::isfinite(p.cu.sd) ? p.cu.sd : 0));
    cu.y_high.push_back(p.cu.mean + (std::isfinite(p.cu.sd) ? p.cu.sd : 0));
  }
  chart.groups = {content};
  chart.right_lines = {cu};
  chart.bands = {{targets.content_min_pct(), targets.content_max_pct(), "content target"}};
  chart.right_bands = {{0, targets.cu_max_pct(), "CU target"}};
  AddFigure(files, section, figures::RenderBarChart(chart),
            {.id = absl::StrCat("fig10-", Slug(v.name)),
             .caption = absl::StrCat("Content and CU against T_i, as the study's Figure 10 (",
                                     v.name, "): ", chart.note),
             .alt = chart.title,
             .data_tables = {data_table}});
}

}  // namespace

absl::StatusOr<std::vector<v1::JobSpec>> ScaleUpKind::Children(const v1::JobSpec& spec) const {
  absl::StatusOr<std::vector<spec::ScaleUpChild>> children = spec::ExpandScaleUp(spec);
  if (!children.ok()) return children.status();
  std::vector<v1::JobSpec> specs;
  for (spec::ScaleUpChild& child : *children) specs.push_back(std::move(child.spec));
  return specs;
}

ParentOutcome ScaleUpKind::Finish(const v1::JobSpec& spec,
                                  const std::vector<ChildResult>& children) const {
  const v1::ScaleUpSpec& s = spec.scale_up();
  const int replicates = spec::ResolvedReplicates(s);
  const v1::EndPointTargets targets = spec::ResolvedEndPointTargets(s.base().blending().targets());
  std::vector<VesselRuns> vessels;
  for (int v = 0; v < s.vessels_size(); ++v) {
    std::vector<const ChildResult*> runs;
    for (int r = 0; r < replicates; ++r) {
      const size_t i = static_cast<size_t>(v * replicates + r);
      if (i < children.size()) runs.push_back(&children[i]);
    }
    vessels.push_back(Aggregate(s.vessels(v).name(), std::move(runs)));
  }

  StudyFiles files;
  report::Document doc;
  doc.title = absl::StrCat("Scale-up study: ", spec.name().empty() ? "scale-up" : spec.name());
  doc.metadata = {
      {"study kind", "scale-up comparison"},
      {"vessels", std::to_string(s.vessels_size())},
      {"replicates per vessel", std::to_string(replicates)},
      {"targets", absl::StrFormat("content %g-%g %%, CU <= %g %%", targets.content_min_pct(),
                                  targets.content_max_pct(), targets.cu_max_pct())}};

  // ---- summary: T_i to target per vessel (Figure 11) ----
  report::Section summary;
  summary.id = "summary";
  summary.title = "Time to target per vessel";
  summary.paragraphs.push_back(
      "T_i to target is the first save interval at which the mean drug content of the sampling "
      "bins is inside the content target and CU (their RSD) is at most its limit (the end-point "
      "of each blending job); the mean and sample standard deviation are over the replicates "
      "that reached it.");
  report::Table table11;
  table11.id = "time_to_target";
  table11.caption = "T_i and time to target per vessel";
  table11.columns = {
      "vessel",          "vessel_volume_l",    "replicates",      "succeeded",
      "reached",         "first_T_i_mean",     "first_T_i_sd",    "first_time_s_mean",
      "first_time_s_sd", "stable_time_s_mean", "stable_time_s_sd"};
  figures::BarChart fig11;
  fig11.title = "T_i to reach the targets per blender";
  fig11.note = "mean over replicates that reached the targets, error bars 1 SD";
  fig11.x_label = "blender";
  fig11.y.label = "first T_i meeting the targets";
  figures::BarGroup ti{.label = "T_i to target", .colour = figures::Colour::kGold};
  for (const VesselRuns& v : vessels) {
    table11.rows.push_back({v.name, Num(v.volume_m3 * 1e3), std::to_string(v.children.size()),
                            std::to_string(v.succeeded.size()), std::to_string(v.reached),
                            Num(v.first_index.mean), Num(v.first_index.sd), Num(v.first_time.mean),
                            Num(v.first_time.sd), Num(v.stable_time.mean), Num(v.stable_time.sd)});
    fig11.categories.push_back(v.name);
    ti.values.push_back(v.first_index.mean);
    ti.errors.push_back(std::isfinite(v.first_index.sd) ? v.first_index.sd : 0);
    if (v.succeeded.size() < v.children.size()) {
      summary.warnings.push_back(absl::StrCat(v.name, ": ", v.children.size() - v.succeeded.size(),
                                              " of ", v.children.size(),
                                              " replicates failed and are left out"));
    }
    if (!v.succeeded.empty() && v.reached < static_cast<int>(v.succeeded.size())) {
      summary.warnings.push_back(
          absl::StrCat(v.name, ": ", v.succeeded.size() - v.reached, " of ", v.succeeded.size(),
                       " replicates did not reach the targets within the simulated time"));
    }
  }
  fig11.groups = {ti};
  if (std::none_of(vessels.begin(), vessels.end(),
                   [](const VesselRuns& v) { return v.reached > 0; })) {
    fig11.note = "no replicate reached the targets within the simulated time";
  }
  AddFigure(files, summary, figures::RenderBarChart(fig11),
            {.id = "fig11-ti-to-target",
             .caption = "T_i to target per blender, as the study's Figure 11 (" + fig11.note + ")",
             .alt = fig11.title,
             .data_tables = {"time_to_target"}});
  AddTable(files, summary, std::move(table11));

  // ---- per T_i: content, CU, Lacey (Figure 10, Lacey against time) ----
  report::Section series;
  series.id = "series";
  series.title = "Drug content, CU and Lacey index against T_i";
  report::Table per_ti;
  per_ti.id = "series_means";
  per_ti.caption = "Per vessel and T_i: mean and SD over replicates";
  per_ti.columns = {"vessel",         "T_i",         "time_s",    "replicates", "content_mean_pct",
                    "content_sd_pct", "cu_mean_pct", "cu_sd_pct", "lacey_mean", "lacey_sd"};
  report::Table runs;
  runs.id = "series_runs";
  runs.caption = "Every child's series";
  runs.columns = {"vessel",           "replicate", "job_id",      "T_i",         "time_s",
                  "mean_content_pct", "cu_pct",    "lacey_index", "grid_rsd_pct"};
  figures::LineChart lacey;
  lacey.title = "Lacey mixing index against blending time";
  lacey.note = "mean over replicates; 0 = segregated, 1 = random mixture";
  lacey.x.label = "blending time [s]";
  lacey.y = {.label = "Lacey index", .min = 0.0, .max = 1.05};
  const figures::Colour palette[] = {figures::Colour::kBlue,   figures::Colour::kRed,
                                     figures::Colour::kGreen,  figures::Colour::kOrange,
                                     figures::Colour::kPurple, figures::Colour::kTeal,
                                     figures::Colour::kBrown,  figures::Colour::kGrey};
  for (size_t k = 0; k < vessels.size(); ++k) {
    const VesselRuns& v = vessels[k];
    figures::Line line{.label = v.name, .colour = palette[k % 8]};
    line.points = false;
    for (const VesselRuns::Point& p : v.points) {
      per_ti.rows.push_back({v.name, std::to_string(p.index), Num(p.time_s),
                             std::to_string(p.content.n), Num(p.content.mean), Num(p.content.sd),
                             Num(p.cu.mean), Num(p.cu.sd), Num(p.lacey.mean), Num(p.lacey.sd)});
      line.x.push_back(p.time_s);
      line.y.push_back(p.lacey.mean);
    }
    lacey.lines.push_back(std::move(line));
    for (size_t r = 0; r < v.children.size(); ++r) {
      for (const v1::SeriesPoint& p : v.children[r]->series) {
        runs.rows.push_back({v.name, std::to_string(r), std::to_string(v.children[r]->job.job_id),
                             std::to_string(p.index()), Num(p.time_s()), Num(p.mean_content_pct()),
                             Num(p.cu_pct()), Num(p.lacey_index()), Num(p.grid_rsd_pct())});
      }
    }
    if (v.points.empty()) continue;
    AddContentCuFigure(v, targets, "series_means", files, series);
  }
  AddFigure(files, series, figures::RenderLineChart(lacey),
            {.id = "lacey",
             .caption = lacey.title + " (" + lacey.note + ")",
             .alt = lacey.title,
             .data_tables = {"series_means"}});
  AddTable(files, series, std::move(per_ti));
  AddTable(files, series, std::move(runs));

  // ---- bed snapshots (the study's Table 8), from each vessel's first successful replicate ----
  report::Section beds;
  beds.id = "beds";
  beds.title = "Bed snapshots (API red, other material gold)";
  beds.paragraphs.push_back(
      "Rendered by each blending job from its particle positions at the T_i named; the first "
      "successful replicate of each vessel is shown.");
  for (const VesselRuns& v : vessels) {
    if (v.succeeded.empty()) continue;
    for (const auto& [name, png] : v.succeeded.front()->figures) {
      if (!absl::StartsWith(name, "bed_")) continue;
      const std::string stem = name.substr(0, name.size() - 4);
      AddFigure(files, beds, png,
                {.id = absl::StrCat("bed-", Slug(v.name), "-", Slug(stem)),
                 .caption = absl::StrCat(v.name, ", ", stem.substr(4), " (job ",
                                         v.succeeded.front()->job.job_id, ")"),
                 .alt = absl::StrCat(v.name, " bed at ", stem.substr(4))});
    }
  }

  // ---- validation against measured points ----
  std::vector<ValidationSet> sets;
  std::vector<std::string> unmatched;  // measured points with no simulated T_i near them
  for (const VesselRuns& v : vessels) {
    ValidationSet content{.id = absl::StrCat("validation-", Slug(v.name), "-content"),
                          .label = v.name + ": drug content",
                          .unit = "%"};
    ValidationSet cu{.id = absl::StrCat("validation-", Slug(v.name), "-cu"),
                     .label = v.name + ": CU",
                     .unit = "%"};
    const double spacing = v.points.size() > 1 ? v.points[1].time_s - v.points[0].time_s : 1e9;
    for (const v1::ExperimentPoint& x : s.experiment()) {
      if (x.vessel() != v.name) continue;
      const VesselRuns::Point* at = nullptr;
      for (const VesselRuns::Point& p : v.points) {
        if (std::abs(p.time_s - x.time_s()) <= 0.51 * spacing &&
            (at == nullptr ||
             std::abs(p.time_s - x.time_s()) < std::abs(at->time_s - x.time_s()))) {
          at = &p;
        }
      }
      if (at == nullptr) {
        unmatched.push_back(
            absl::StrCat(v.name, ": no simulated T_i near the measured time ", x.time_s(),
                         " s (within half a save interval); the point is left out"));
        continue;
      }
      const std::string where = absl::StrCat("t = ", Num(x.time_s()), " s (T", at->index, ")");
      if (x.has_content_pct()) {
        content.measured.push_back(x.content_pct());
        content.simulated.push_back(at->content.mean);
        content.where.push_back(where);
      }
      if (x.has_cu_pct()) {
        cu.measured.push_back(x.cu_pct());
        cu.simulated.push_back(at->cu.mean);
        cu.where.push_back(where);
      }
    }
    for (ValidationSet* set : {&content, &cu}) {
      if (!set->measured.empty()) sets.push_back(std::move(*set));
    }
  }
  report::Section validation = ValidationSection(sets, files);
  validation.warnings.insert(validation.warnings.end(), unmatched.begin(), unmatched.end());

  // ---- outlook: time to target against vessel volume, extrapolated ----
  report::Section outlook;
  outlook.id = "outlook";
  outlook.title = "Production-scale outlook (extrapolation)";
  if (s.production_volume_m3() > 0) {
    outlook.paragraphs.push_back(
        "Scale-up rule: the time to target (first T_i's time) is taken as linear in the "
        "logarithm of the nominal vessel volume, fitted by least squares over every replicate "
        "that reached the targets; the production value is that line's prediction with its 95 % "
        "prediction interval. It is an extrapolation beyond the vessels simulated and carries "
        "no information on a change of blender type or fill.");
    std::vector<double> x, y;
    for (const VesselRuns& v : vessels) {
      for (const ChildResult* c : v.succeeded) {
        if (!Reached(c->report.end_point()) || !(c->report.vessel_volume_m3() > 0)) continue;
        x.push_back(std::log(c->report.vessel_volume_m3() * 1e3));
        y.push_back(c->report.end_point().first_time_s());
      }
    }
    const Eigen::VectorXd ex = Eigen::Map<Eigen::VectorXd>(x.data(), static_cast<int>(x.size()));
    const Eigen::VectorXd ey = Eigen::Map<Eigen::VectorXd>(y.data(), static_cast<int>(y.size()));
    absl::StatusOr<qbd::LineFit> fit = qbd::FitLine(ex, ey);
    if (!fit.ok()) {
      outlook.warnings.push_back(absl::StrCat("no outlook: ", fit.status().message()));
    } else {
      const double xp = std::log(s.production_volume_m3() * 1e3);
      Eigen::VectorXd at(1);
      at(0) = xp;
      const qbd::BandPoint b = qbd::LineBands(*fit, at).front();
      report::Table t;
      t.id = "outlook_table";
      t.caption = "Time to target at the production volume (extrapolated)";
      t.columns = {"production_volume_l",
                   "time_to_target_s",
                   "pi95_low_s",
                   "pi95_high_s",
                   "slope_s_per_ln_l",
                   "n",
                   "R2_pct",
                   "p_value"};
      t.rows.push_back({Num(s.production_volume_m3() * 1e3), Num(b.fit), Num(b.pi_low),
                        Num(b.pi_high), Num(fit->slope), std::to_string(fit->n),
                        Num(100 * fit->r_squared), Num(fit->p_value)});
      figures::LineChart chart;
      chart.title = "Time to target against vessel volume (extrapolated to production)";
      chart.note = absl::StrFormat("production %.4g L: %.4g s, 95 %% PI [%.4g, %.4g] s",
                                   s.production_volume_m3() * 1e3, b.fit, b.pi_low, b.pi_high);
      chart.x.label = "ln(nominal volume / L)";
      chart.y.label = "time to target [s]";
      figures::Line data{.label = "replicates", .x = x, .y = y};
      data.line = false;
      Eigen::VectorXd grid(41);
      const double lo = std::min(ex.minCoeff(), xp), hi = std::max(ex.maxCoeff(), xp);
      for (int i = 0; i < grid.size(); ++i) grid(i) = lo + (hi - lo) * i / 40.0;
      figures::Line line{.label = "fit", .colour = figures::Colour::kBlack};
      figures::Line pl{.label = "95 % PI", .colour = figures::Colour::kGreen};
      figures::Line ph{.colour = figures::Colour::kGreen};
      for (figures::Line* l : {&line, &pl, &ph}) l->points = false;
      pl.dashed = ph.dashed = true;
      for (const qbd::BandPoint& p : qbd::LineBands(*fit, grid)) {
        for (figures::Line* l : {&line, &pl, &ph}) l->x.push_back(p.x);
        line.y.push_back(p.fit);
        pl.y.push_back(p.pi_low);
        ph.y.push_back(p.pi_high);
      }
      figures::Line prod{.label = "production (extrapolated)",
                         .x = {xp},
                         .y = {b.fit},
                         .y_low = {b.pi_low},
                         .y_high = {b.pi_high},
                         .colour = figures::Colour::kRed};
      prod.line = false;
      chart.lines = {data, line, pl, ph, prod};
      AddFigure(files, outlook, figures::RenderLineChart(chart),
                {.id = "outlook-fig",
                 .caption = chart.title + ": " + chart.note,
                 .alt = chart.title,
                 .data_tables = {"outlook_table"}});
      AddTable(files, outlook, std::move(t));
      outlook.warnings.push_back("Extrapolated beyond the simulated vessels.");
    }
  } else {
    outlook.paragraphs.push_back("No production volume was given (scale_up.production_volume_m3).");
  }

  report::Section inputs = InputsSection(spec, children, files);
  doc.sections = {summary, series, beds, validation, outlook, inputs};

  ParentOutcome outcome;
  int succeeded = 0;
  for (const ChildResult& c : children) {
    succeeded += c.job.state == jobstore::JobState::kSucceeded ? 1 : 0;
  }
  outcome.state = succeeded > 0 ? jobstore::JobState::kSucceeded : jobstore::JobState::kFailed;
  std::vector<std::string> per_vessel;
  for (const VesselRuns& v : vessels) {
    per_vessel.push_back(v.reached > 0 ? absl::StrFormat("%s T_i %.3g (%d of %d reached)", v.name,
                                                         v.first_index.mean, v.reached,
                                                         static_cast<int>(v.children.size()))
                                       : absl::StrCat(v.name, " not reached"));
  }
  outcome.message = absl::StrCat(succeeded, " of ", children.size(), " children succeeded; ",
                                 absl::StrJoin(per_vessel, "; "));
  outcome.message += WriteStudyFiles(std::move(files), std::move(doc), outcome);
  return outcome;
}

}  // namespace blendsim::server
