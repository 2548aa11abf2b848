// Parent jobs (issue 16): a sweep's children are queued with it, run on any worker, and the
// server completes the parent with its table; real server, workers and clients on loopback.
#include <signal.h>

#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "harness.h"

namespace blendsim::testing {
namespace {

using ::testing::HasSubstr;

// The harness's tiny drum job as the base of a sweep over speed and filling seed.
std::string SweepSpec(double duration_s, const std::string& axes, int replicates) {
  std::string base = DrumBlendingSpec(duration_s, "child");
  std::string indented;
  for (absl::string_view line : absl::StrSplit(base, '\n')) {
    absl::StrAppend(&indented, "    ", line, "\n");
  }
  return absl::StrCat("name: speed-sweep\nsweep:\n  replicates: ", replicates, "\n  axes:\n", axes,
                      "  base:\n", indented);
}

constexpr char kSpeedAndSeed[] =
    "    - {field: blending.vessel.speed_rpm, values: [20, 30, 40]}\n"
    "    - {field: blending.filling.seed, values: [1, 2]}\n";

class ParentJobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    env_ = std::make_unique<ServiceEnv>(CurrentTestName());
    alice_ = env_->AddUser("alice");
    worker_token_ = env_->AddUser("node1", "worker");
    env_->StartServer();
  }

  std::vector<v1::Job> AllJobs() { return env_->ListJobs(alice_); }

  std::unique_ptr<ServiceEnv> env_;
  std::string alice_, worker_token_;
};

TEST_F(ParentJobsTest, ASweepRunsEachChildOnceThroughServerAndWorkerKills) {
  const auto spec = env_->WriteFile("sweep.yaml", SweepSpec(0.3, kSpeedAndSeed, 2));
  CommandResult submit = env_->Client({"submit", spec.string()}, alice_);
  ASSERT_EQ(submit.code, 0) << submit.err;
  const std::string parent(absl::StripAsciiWhitespace(submit.out));
  ASSERT_EQ(AllJobs().size(), 13u);  // the parent and 3 x 2 x 2 children, stored together
  for (int i = 0; i < 3; ++i) env_->StartWorker(worker_token_);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  env_->RestartServerAfterKill();
  env_->workers()[0]->Signal(SIGKILL);
  env_->StartWorker(worker_token_);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  env_->RestartServerAfterKill();
  const v1::Job done = env_->WaitUntilTerminal(alice_, parent, std::chrono::seconds(240));
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.error_message();
  EXPECT_EQ(done.progress().children_planned(), 12);
  EXPECT_EQ(done.progress().children_done(), 12);
  CommandResult status = env_->Client({"status", parent}, alice_);
  EXPECT_THAT(status.out, HasSubstr("children    12 planned, 12 done (0 failed or cancelled)"));
  // `list` shows the tree: the parent with 12/12, its children under it in creation order.
  CommandResult list = env_->Client({"list"}, alice_);
  ASSERT_EQ(list.code, 0) << list.err;
  std::vector<std::string> lines =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(list.out), '\n');
  ASSERT_EQ(lines.size(), 14u) << list.out;
  EXPECT_THAT(lines[1], HasSubstr("12/12"));
  EXPECT_THAT(lines[1], HasSubstr(" speed-sweep"));
  EXPECT_THAT(lines[2], HasSubstr("|- child"));
  EXPECT_THAT(lines[13], HasSubstr("`- child"));

  // Still 12 children, each succeeded once; no other job appeared.
  std::vector<v1::Job> jobs = AllJobs();
  ASSERT_EQ(jobs.size(), 13u);
  std::set<std::string> children;
  for (const v1::Job& job : jobs) {
    if (job.job_id() == parent) continue;
    EXPECT_EQ(job.parent_job_id(), parent);
    EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.job_id() << " " << job.error_message();
    children.insert(job.job_id());
  }
  EXPECT_EQ(children.size(), 12u);
  // The children run with chunks drawn from their particle count, not the worker's threads.
  for (const std::string& child : children) {
    v1::GetJobRequest request;
    request.set_job_id(child);
    request.set_include_spec(true);
    v1::Job job;
    ASSERT_TRUE(env_->JobStub()->GetJob(env_->Context(alice_).get(), request, &job).ok());
    EXPECT_TRUE(job.spec().engine().thread_independent_chunks()) << child;
  }

  // The parent's table: one row per child with its values and outputs.
  const auto table = env_->dir() / "sweep.csv";
  CommandResult download =
      env_->Client({"download", parent, "--name", "sweep.csv", "-o", table.string()}, alice_);
  ASSERT_EQ(download.code, 0) << download.err;
  std::ifstream in(table);
  std::string header;
  std::getline(in, header);
  EXPECT_THAT(header, HasSubstr("blending.vessel.speed_rpm,blending.filling.seed,replicate"));
  EXPECT_THAT(header, HasSubstr("cu_pct"));
  std::map<std::string, int> per_speed;
  std::set<std::string> job_ids;
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells = absl::StrSplit(line, ',');
    ASSERT_GE(cells.size(), 8u) << line;
    ++rows;
    job_ids.insert(cells[1]);
    ++per_speed[cells[2]];
    EXPECT_EQ(cells[5], "succeeded") << line;
    EXPECT_FALSE(cells[8].empty()) << "CU missing: " << line;  // cu_pct
  }
  EXPECT_EQ(rows, 12);
  EXPECT_EQ(job_ids, children);
  EXPECT_EQ(per_speed, (std::map<std::string, int>{{"20", 4}, {"30", 4}, {"40", 4}}));

  // `series` on the parent: every child's series, each child's rows exactly its own series.csv
  // after the child's id, name and state.
  CommandResult series = env_->Client({"series", parent, "--format", "csv"}, alice_);
  ASSERT_EQ(series.code, 0) << series.err;
  std::vector<std::string> series_lines =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(series.out), '\n');
  ASSERT_FALSE(series_lines.empty());
  EXPECT_THAT(series_lines[0], ::testing::StartsWith("child_job_id,child_name,child_state,index,"));
  std::map<std::string, std::string> rows_of;  // child id -> its rows without the prefix
  for (std::size_t k = 1; k < series_lines.size(); ++k) {
    std::vector<std::string> cells = absl::StrSplit(series_lines[k], absl::MaxSplits(',', 3));
    ASSERT_EQ(cells.size(), 4u) << series_lines[k];
    EXPECT_EQ(cells[2], "succeeded");
    rows_of[cells[0]] += cells[3] + "\n";
  }
  ASSERT_EQ(rows_of.size(), 12u);
  for (const std::string& child : children) {
    CommandResult own = env_->Client({"series", child, "--format", "csv"}, alice_);
    ASSERT_EQ(own.code, 0) << own.err;
    const std::size_t body = own.out.find('\n') + 1;
    EXPECT_EQ(rows_of[child], own.out.substr(body)) << child;
  }
  CommandResult json = env_->Client({"series", parent, "--format", "json"}, alice_);
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_THAT(json.out, HasSubstr("\"children\": [{\"job_id\": "));
  EXPECT_THAT(json.out, HasSubstr("\"series\": {\"bins\": ["));

  // GetSeries pages a parent's children: pages of at most five, in creation order, each child
  // once with its own points, next_child 0 on the last page.
  std::vector<std::string> paged;
  int from = 0, pages = 0;
  do {
    v1::GetSeriesRequest request;
    request.set_job_id(parent);
    request.set_from_child(from);
    request.set_max_children(5);
    v1::GetSeriesResponse page;
    const grpc::Status got =
        env_->JobStub()->GetSeries(env_->Context(alice_).get(), request, &page);
    ASSERT_TRUE(got.ok()) << got.error_message();
    ASSERT_EQ(page.total_children(), 12);
    ASSERT_EQ(page.children_size(), std::min(5, 12 - from)) << "page from " << from;
    for (const v1::ChildSeries& c : page.children()) {
      paged.push_back(c.job_id());
      EXPECT_EQ(c.points_size(), 4) << c.job_id();  // 0.3 s at 0.1 s: T_0 .. T_3
    }
    from = page.next_child();
    ++pages;
  } while (from > 0 && pages < 10);
  EXPECT_EQ(pages, 3);
  ASSERT_EQ(paged.size(), 12u);
  EXPECT_EQ(std::set<std::string>(paged.begin(), paged.end()), children);
  for (std::size_t k = 1; k < paged.size(); ++k) {
    EXPECT_LT(std::stoll(paged[k - 1]), std::stoll(paged[k])) << "creation order";
  }
  v1::GetSeriesRequest bad;
  bad.set_job_id(parent);
  bad.set_max_children(-1);
  v1::GetSeriesResponse unused;
  const grpc::Status refused =
      env_->JobStub()->GetSeries(env_->Context(alice_).get(), bad, &unused);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), HasSubstr("max_children must be >= 0"));
}

TEST_F(ParentJobsTest, CancellingASweepCancelsEveryChild) {
  const auto spec = env_->WriteFile("sweep.yaml", SweepSpec(5.0, kSpeedAndSeed, 1));
  CommandResult submit = env_->Client({"submit", spec.string()}, alice_);
  ASSERT_EQ(submit.code, 0) << submit.err;
  const std::string parent(absl::StripAsciiWhitespace(submit.out));
  env_->StartWorker(worker_token_, {"--test-step-delay-ms", "50"});
  env_->WaitForJob(alice_, parent,
                   [](const v1::Job& j) { return j.state() == v1::JOB_STATE_RUNNING; });
  CommandResult cancel = env_->Client({"cancel", parent}, alice_);
  EXPECT_EQ(cancel.code, 0) << cancel.err;
  EXPECT_EQ(env_->GetJob(alice_, parent).state(), v1::JOB_STATE_CANCELLED);
  for (const v1::Job& job : AllJobs()) {
    if (job.job_id() == parent) continue;
    const v1::Job final_state = env_->WaitForJob(
        alice_, job.job_id(), [](const v1::Job& j) { return IsTerminal(j.state()); });
    EXPECT_EQ(final_state.state(), v1::JOB_STATE_CANCELLED) << job.job_id();
  }
}

TEST_F(ParentJobsTest, ABadVariedFieldIsRefusedAtSubmitWithNothingStored) {
  const auto misspelt = env_->WriteFile(
      "misspelt.yaml",
      SweepSpec(0.3, "    - {field: blending.vessel.sped_rpm, values: [20, 30]}\n", 1));
  CommandResult refused = env_->Client({"submit", misspelt.string()}, alice_);
  EXPECT_NE(refused.code, 0);
  EXPECT_THAT(refused.err, HasSubstr("sweep.axes[0].values[0]"));
  EXPECT_THAT(refused.err, HasSubstr("no field 'sped_rpm'"));
  const auto too_fast = env_->WriteFile(
      "too-fast.yaml",
      SweepSpec(0.3, "    - {field: blending.vessel.speed_rpm, values: [20, 500]}\n", 1));
  refused = env_->Client({"submit", too_fast.string()}, alice_);
  EXPECT_NE(refused.code, 0);
  EXPECT_THAT(refused.err, HasSubstr("sweep child 1 (500)"));
  EXPECT_THAT(refused.err, HasSubstr("blending.vessel.speed_rpm"));
  EXPECT_TRUE(AllJobs().empty());
}

}  // namespace
}  // namespace blendsim::testing
