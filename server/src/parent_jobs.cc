#include "parent_jobs.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "blendsim/common/file_read.h"
#include "blendsim/common/sha256.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/spec/spec_io.h"
#include "calibration_kind.h"
#include "scale_up_kind.h"
#include "sweep_kind.h"
#include "translate.h"
#include "virtual_doe_kind.h"

namespace blendsim::server {
namespace {

// The parent kinds, by the JobSpec oneof field they answer to.
const ParentKind* ParentKindFor(v1::JobSpec::KindCase kind) {
  static const SweepKind sweep;
  static const CalibrationKind calibration;
  static const ScaleUpKind scale_up;
  static const VirtualDoeKind virtual_doe;
  switch (kind) {
    case v1::JobSpec::kScaleUp:
      return &scale_up;
    case v1::JobSpec::kVirtualDoe:
      return &virtual_doe;
    case v1::JobSpec::kSweep:
      return &sweep;
    case v1::JobSpec::kCalibration:
      return &calibration;
    default:
      return nullptr;
  }
}

// A child's PNG result artifacts, read from the server's own artifact store; each at most
// kMaxFigureBytes, at most kMaxFigures of them.
constexpr int64_t kMaxFigureBytes = 8 << 20;
constexpr size_t kMaxFigures = 16;

absl::Status AddFigures(jobstore::JobStore& store, int64_t job_id,
                        std::vector<std::pair<std::string, std::string>>& figures) {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::Artifact> artifacts, store.ListArtifacts(job_id));
  for (const jobstore::Artifact& a : artifacts) {
    if (figures.size() >= kMaxFigures) break;
    if (a.kind != jobstore::ArtifactKind::kResult || !absl::EndsWith(a.name, ".png") ||
        a.size_bytes > kMaxFigureBytes) {
      continue;
    }
    absl::StatusOr<std::string> bytes = ReadBoundedFile(a.path, kMaxFigureBytes);
    if (bytes.ok()) figures.emplace_back(a.name, *std::move(bytes));  // a lost file: left out
  }
  return absl::OkStatus();
}

bool Failed(jobstore::JobState state) {
  return state == jobstore::JobState::kFailed || state == jobstore::JobState::kCancelled;
}

}  // namespace

const ParentKind* FindParentKind(const v1::JobSpec& spec) {
  return ParentKindFor(spec.kind_case());
}

void RunAnywhere(std::vector<v1::JobSpec>& children) {
  for (v1::JobSpec& child : children) {
    if (child.engine().chunks() == 0) child.mutable_engine()->set_thread_independent_chunks(true);
  }
}

absl::StatusOr<int> ParentCoordinator::AdvanceAll() {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<int64_t> parents, d_.store->ActiveParents());
  int finished = 0;
  for (int64_t id : parents) {
    BLENDSIM_ASSIGN_OR_RETURN(bool done, Advance(id));
    finished += done ? 1 : 0;
  }
  if (finished > 0) d_.notifier->Notify();
  return finished;
}

absl::StatusOr<std::vector<ChildResult>> ParentCoordinator::Results(
    std::vector<jobstore::Job> children, bool with_series, bool figures) {
  std::vector<ChildResult> results;
  for (jobstore::Job& child : children) {
    ChildResult result;
    if (child.state == jobstore::JobState::kSucceeded) {
      result.report.ParseFromString(child.report_blob);
      BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::SeriesPoint> series,
                                d_.store->GetSeries(child.job_id));
      if (!series.empty()) {
        v1::SeriesPoint point;
        if (point.ParseFromString(series.back().payload)) result.last_point = point;
      }
      for (size_t i = 0; with_series && i < series.size(); ++i) {
        v1::SeriesPoint point;
        if (point.ParseFromString(series[i].payload)) result.series.push_back(std::move(point));
      }
      if (figures) BLENDSIM_RETURN_IF_ERROR(AddFigures(*d_.store, child.job_id, result.figures));
    }
    result.job = std::move(child);
    results.push_back(std::move(result));
  }
  return results;
}

absl::StatusOr<bool> ParentCoordinator::Advance(int64_t parent_id) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job parent, d_.store->GetJob(parent_id));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::Job> children, d_.store->ListChildren(parent_id));
  v1::JobSpec spec;
  if (!spec.ParseFromString(parent.spec_blob)) {
    BLENDSIM_RETURN_IF_ERROR(d_.store->FinishParent(parent_id, jobstore::JobState::kFailed,
                                                    "the stored spec does not parse", ""));
    return true;
  }
  const ParentKind* kind = FindParentKind(spec);
  if (kind == nullptr) {
    BLENDSIM_RETURN_IF_ERROR(d_.store->FinishParent(parent_id, jobstore::JobState::kFailed,
                                                    "no parent kind for this spec", ""));
    return true;
  }
  int done = 0, failed = 0;
  bool started = false;
  for (const jobstore::Job& child : children) {
    done += jobstore::IsTerminal(child.state) ? 1 : 0;
    failed += Failed(child.state) ? 1 : 0;
    started = started || child.state != jobstore::JobState::kQueued || child.attempt > 0;
  }
  if (started) BLENDSIM_RETURN_IF_ERROR(d_.store->StartParent(parent_id));
  const bool all_done = done == static_cast<int>(children.size());
  // An adaptive kind looks at results on every pass; a fixed one only at the end.
  std::vector<ChildResult> results;
  if (kind->adaptive() || all_done) {
    const bool finishing = all_done && !kind->adaptive();
    BLENDSIM_ASSIGN_OR_RETURN(results, Results(children, finishing && kind->wants_child_series(),
                                               finishing && kind->wants_child_figures()));
  }
  v1::Progress progress;
  progress.set_phase("children");
  progress.set_children_planned(static_cast<int>(children.size()));
  progress.set_children_done(done);
  progress.set_children_failed(failed);
  progress.set_percent(children.empty() ? 0 : 100.0 * done / children.size());
  progress.set_eta_s(-1);
  if (kind->adaptive()) progress.set_headline(kind->Headline(spec, results));
  const std::string blob = progress.SerializeAsString();
  if (blob != parent.progress_blob) {
    BLENDSIM_RETURN_IF_ERROR(d_.store->SetParentProgress(parent_id, blob));
    d_.notifier->Notify();
  }
  if (kind->adaptive() && !parent.cancel_requested) {
    absl::StatusOr<std::vector<v1::JobSpec>> more = kind->MoreChildren(spec, results);
    if (more.ok()) RunAnywhere(*more);
    absl::Status valid = more.status();
    for (size_t i = 0; valid.ok() && i < more->size(); ++i) {
      valid = spec::ValidateJobSpec((*more)[i]);
    }
    if (!valid.ok()) {
      BLENDSIM_RETURN_IF_ERROR(d_.store->FinishParent(
          parent_id, jobstore::JobState::kFailed,
          absl::StrCat("deciding the next children: ", valid.message()), ""));
      return true;
    }
    if (!more->empty()) {
      std::vector<jobstore::NewJob> jobs;
      for (const v1::JobSpec& child : *more) {
        jobstore::NewJob job;
        job.name = child.name();
        job.kind = JobKindName(child);
        job.spec_blob = SerializeDeterministic(child);
        job.priority = parent.priority;
        job.max_attempts = parent.max_attempts;
        jobs.push_back(std::move(job));
      }
      absl::StatusOr<int> added =
          d_.store->AddChildren(parent_id, static_cast<int>(children.size()), std::move(jobs));
      if (!added.ok() && !absl::IsFailedPrecondition(added.status())) return added.status();
      if (added.ok() && *added > 0) d_.notifier->Notify();
      return false;
    }
  }
  if (!all_done) return false;

  ParentOutcome outcome = kind->Finish(spec, results);
  if (kind->adaptive() && !outcome.message.empty()) {  // the headline says how it ended
    progress.set_headline(outcome.message);
    BLENDSIM_RETURN_IF_ERROR(d_.store->SetParentProgress(parent_id, progress.SerializeAsString()));
  }
  // The result files first, then the state: a crash between them redoes this pass.
  for (const auto& [name, bytes] : outcome.files) {
    BLENDSIM_ASSIGN_OR_RETURN(std::unique_ptr<PendingArtifact> file,
                              d_.files->Begin(parent_id, 0, name));
    BLENDSIM_RETURN_IF_ERROR(file->Append(bytes));
    const std::string sha = Sha256Hex(bytes);
    BLENDSIM_ASSIGN_OR_RETURN(std::filesystem::path path,
                              file->Publish(static_cast<int64_t>(bytes.size()), sha));
    jobstore::Artifact artifact;
    artifact.job_id = parent_id;
    artifact.name = name;
    artifact.kind = jobstore::ArtifactKind::kResult;
    artifact.path = path.string();
    artifact.size_bytes = static_cast<int64_t>(bytes.size());
    artifact.sha256_hex = sha;
    BLENDSIM_ASSIGN_OR_RETURN(std::optional<jobstore::Artifact> replaced,
                              d_.store->RecordParentArtifact(artifact));
    if (replaced) d_.files->Remove(replaced->path);
  }
  BLENDSIM_RETURN_IF_ERROR(d_.store->FinishParent(parent_id, outcome.state, outcome.message, ""));
  return true;
}

}  // namespace blendsim::server
