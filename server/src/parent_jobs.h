// Parent jobs: a job of jobs that the server runs. At submit a parent kind turns the spec into
// child specs, which are queued with the parent in one transaction (so a restarted server
// never creates a child twice); workers run the children as ordinary jobs; the coordinator
// (ParentCoordinator::AdvanceAll, on the reaper's thread) keeps each parent's state and
// progress and, once every child is terminal, asks the kind for the parent's outcome and its
// result files. All of a parent's state is in the job store, so it survives kill -9.
//
// To add a parent kind: a JobSpec oneof field in spec.proto, one file pair with a ParentKind,
// and one row in ParentKindFor() (parent_jobs.cc).
#ifndef BLENDSIM_SERVER_SRC_PARENT_JOBS_H_
#define BLENDSIM_SERVER_SRC_PARENT_JOBS_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "blendsim/jobstore/job_store.h"
#include "blendsim/v1/results.pb.h"
#include "blendsim/v1/spec.pb.h"
#include "services.h"

namespace blendsim::server {

// What the coordinator knows of a finished child.
struct ChildResult {
  jobstore::Job job;
  v1::RunReport report;                       // empty unless succeeded
  std::optional<v1::SeriesPoint> last_point;  // the child's last T_i, if it has series
  std::vector<v1::SeriesPoint> series;        // every T_i, at Finish, for wants_child_series()
  // The child's PNG artifacts (name, bytes), at Finish, for a kind with wants_child_figures().
  std::vector<std::pair<std::string, std::string>> figures;
};

struct ParentOutcome {
  jobstore::JobState state = jobstore::JobState::kSucceeded;  // succeeded or failed
  std::string message;
  std::vector<std::pair<std::string, std::string>> files;  // artifact name, bytes
};

class ParentKind {
 public:
  virtual ~ParentKind() = default;
  // The children of `spec`, each validated by the caller; InvalidArgument names the child.
  virtual absl::StatusOr<std::vector<v1::JobSpec>> Children(const v1::JobSpec& spec) const = 0;
  // Called once every child is terminal (children in creation order) and MoreChildren has no
  // more. Also states the failure policy of the kind: whether a failed child fails the parent.
  virtual ParentOutcome Finish(const v1::JobSpec& spec,
                               const std::vector<ChildResult>& children) const = 0;

  // An adaptive kind (calibration) decides its next children from the results so far: on
  // every coordinator pass while the parent is active, MoreChildren gets the children so far
  // (creation order, terminal ones with their results) and returns the children to add now
  // (none: wait, or finish once every child is terminal). It must be a function of its
  // arguments only, so that a pass repeated after a crash decides the same; the store adds a
  // batch once (JobStore::AddChildren). An error fails the parent with its message.
  virtual bool adaptive() const { return false; }
  virtual absl::StatusOr<std::vector<v1::JobSpec>> MoreChildren(
      const v1::JobSpec& spec, const std::vector<ChildResult>& children) const {
    return std::vector<v1::JobSpec>();
  }
  // The parent's one-line state for `status` and `watch` (Progress.headline), e.g. the best
  // bias so far; empty: none.
  virtual std::string Headline(const v1::JobSpec& spec,
                               const std::vector<ChildResult>& children) const {
    return "";
  }
  // Whether Finish needs every child's whole series (a study's tables and figures) and their
  // PNG figures (a study's report embeds them). A kind that reads series is refused at submit
  // when its children would record more than kMaxParentSeriesPoints in all, since Finish holds
  // them in memory at once.
  virtual bool wants_child_series() const { return false; }
  virtual bool wants_child_figures() const { return false; }
};

inline constexpr double kMaxParentSeriesPoints = 2e6;  // about 250 MB of points at most

// The kind of a parent spec, or nullptr for an ordinary job.
const ParentKind* FindParentKind(const v1::JobSpec& spec);

// Makes children give the same bits on whichever worker claims them, with any `--threads`:
// each child that leaves `engine.chunks` at 0 gets `engine.thread_independent_chunks`, so that
// a calibration's trials, a sweep's points and a study's replicates compare like with like,
// and a retried child resumed on another host continues bit for bit. Applied to every child
// the server queues (at submit and for an adaptive kind's later batches).
void RunAnywhere(std::vector<v1::JobSpec>& children);

class ParentCoordinator {
 public:
  explicit ParentCoordinator(ServiceDeps deps) : d_(deps) {}
  // One pass over every parent that is not terminal; returns how many it finished.
  absl::StatusOr<int> AdvanceAll();

 private:
  absl::StatusOr<bool> Advance(int64_t parent_id);
  // The children's results; with `series` every series point, with `figures` the children's
  // PNG artifacts.
  absl::StatusOr<std::vector<ChildResult>> Results(std::vector<jobstore::Job> children, bool series,
                                                   bool figures);
  ServiceDeps d_;
};

}  // namespace blendsim::server

#endif  // BLENDSIM_SERVER_SRC_PARENT_JOBS_H_
