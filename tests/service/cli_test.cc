// What a new user meets at the command line (issue 18): one series format for the CLI and the
// job's files, JSON that scripts can read, the run's warnings on stderr, --version, a
// misspelt command, download defaults, the wall-time estimate of `run --check`, connection
// flags before or after the command, --token-file. One small blending job, run once for the whole
// suite.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "blendsim/common/sha256.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "harness.h"

namespace blendsim::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs `exe args...` in `cwd` with the client's environment; for what ServiceEnv::Client
// cannot choose (the working directory, another executable).
CommandResult RunIn(const std::filesystem::path& cwd, const std::string& exe,
                    const std::vector<std::string>& args,
                    const std::map<std::string, std::string>& env) {
  std::vector<std::string> argv = {"/bin/sh", "-c", "cd \"$0\" && exec \"$@\"", cwd.string(), exe};
  argv.insert(argv.end(), args.begin(), args.end());
  static std::atomic<int> calls{0};
  auto process = Process::Spawn(argv, env, cwd / absl::StrCat("run-", calls++));
  CommandResult result;
  result.code = process->Wait(std::chrono::seconds(120)).value_or(-1);
  result.out = process->Stdout();
  result.err = process->Stderr();
  return result;
}

google::protobuf::Value ParseJson(const std::string& text) {
  google::protobuf::Value value;
  const auto status = google::protobuf::util::JsonStringToMessage(text, &value);
  EXPECT_TRUE(status.ok()) << status.ToString() << "\n" << text;
  return value;
}

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    env_ = new ServiceEnv("cli");
    alice_ = new std::string(env_->AddUser("alice"));
    const std::string worker = env_->AddUser("worker", "worker");
    env_->StartServer();
    const auto spec = env_->WriteFile("drum.yaml", DrumBlendingSpec(0.3));
    CommandResult submit = env_->Client({"submit", spec.string()}, *alice_);
    ASSERT_EQ(submit.code, 0) << submit.err;
    job_ = new std::string(absl::StripAsciiWhitespace(submit.out));
    env_->StartWorker(worker);
    const v1::Job job =
        env_->WaitForJob(*alice_, *job_, [](const v1::Job& j) { return IsTerminal(j.state()); });
    ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.error_message();
  }
  static void TearDownTestSuite() {
    delete env_;
    delete alice_;
    delete job_;
  }

  CommandResult Client(const std::vector<std::string>& args) { return env_->Client(args, *alice_); }
  std::map<std::string, std::string> ClientEnv() const {
    return {{"HOME", env_->dir().string()},
            {"BLENDSIM_SERVER", env_->address()},
            {"BLENDSIM_TOKEN", *alice_}};
  }
  // A fresh, empty directory for one test's files.
  std::filesystem::path TestDir() {
    const auto dir = env_->dir() / CurrentTestName();
    std::filesystem::create_directories(dir);
    return dir;
  }
  // The job's artifact `name`, downloaded with `download --name NAME -o FILE`.
  std::string Artifact(const std::string& name) {
    const auto file = TestDir() / name;
    CommandResult download = Client({"download", *job_, "--name", name, "-o", file.string()});
    EXPECT_EQ(download.code, 0) << download.err;
    return ReadFile(file);
  }

  static ServiceEnv* env_;
  static std::string* alice_;
  static std::string* job_;
};

ServiceEnv* CliTest::env_ = nullptr;
std::string* CliTest::alice_ = nullptr;
std::string* CliTest::job_ = nullptr;

TEST_F(CliTest, SeriesCommandPrintsTheJobsSeriesCsvByteForByte) {
  const std::string artifact = Artifact("series.csv");
  CommandResult csv = Client({"series", *job_, "--format", "csv"});
  ASSERT_EQ(csv.code, 0) << csv.err;
  EXPECT_EQ(csv.out, artifact);
  // Bin names as columns, per-bin particle counts, no "nan".
  EXPECT_THAT(csv.out, HasSubstr(",content_pct[x-y--top],"));
  EXPECT_THAT(csv.out, HasSubstr(",particles[x+y+-bottom]\n"));
  EXPECT_THAT(csv.out, Not(HasSubstr("nan")));
  const std::vector<std::string> lines =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(csv.out), '\n');
  EXPECT_EQ(lines.size(), 5u);  // header + T_0..T_3
}

TEST_F(CliTest, SeriesCommandPrintsTheJobsSeriesJsonByteForByte) {
  const std::string artifact = Artifact("series.json");
  CommandResult json = Client({"series", *job_, "--format", "json"});
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_EQ(json.out, artifact);
  // Every point with its index and time; the end-point of the finished job.
  const google::protobuf::Value value = ParseJson(json.out);
  const auto& series = value.struct_value().fields().at("series").list_value();
  ASSERT_EQ(series.values_size(), 4);
  for (int i = 0; i < series.values_size(); ++i) {
    const auto& point = series.values(i).struct_value().fields();
    ASSERT_TRUE(point.contains("index") && point.contains("time_s")) << "T_" << i;
    EXPECT_EQ(point.at("index").number_value(), i);
  }
  EXPECT_TRUE(value.struct_value().fields().contains("end_point"));
}

TEST_F(CliTest, ListAndStatusJsonHaveNumbersAndTheTablesStateWords) {
  CommandResult status = Client({"status", *job_, "--format", "json"});
  ASSERT_EQ(status.code, 0) << status.err;
  const auto job = ParseJson(status.out).struct_value().fields();
  EXPECT_EQ(job.at("state").string_value(), "succeeded");
  EXPECT_EQ(job.at("particles").kind_case(), google::protobuf::Value::kNumberValue);
  EXPECT_GT(job.at("particles").number_value(), 0);
  EXPECT_EQ(job.at("create_time_unix_ms").kind_case(), google::protobuf::Value::kNumberValue);
  EXPECT_EQ(job.at("attempt").number_value(), 1);
  const auto& artifacts = job.at("artifacts").list_value();
  ASSERT_GT(artifacts.values_size(), 0);
  const auto& artifact = artifacts.values(0).struct_value().fields();
  EXPECT_EQ(artifact.at("size_bytes").kind_case(), google::protobuf::Value::kNumberValue);
  EXPECT_THAT(artifact.at("kind").string_value(), ::testing::AnyOf("result", "checkpoint"));
  // The spec comes back as spec files write it.
  const auto& spec = job.at("spec").struct_value().fields();
  EXPECT_EQ(spec.at("blending")
                .struct_value()
                .fields()
                .at("formulation")
                .struct_value()
                .fields()
                .at("particle_budget")
                .number_value(),
            500);

  CommandResult list = Client({"list", "--format", "json"});
  ASSERT_EQ(list.code, 0) << list.err;
  const auto jobs = ParseJson(list.out).struct_value().fields().at("jobs").list_value();
  ASSERT_EQ(jobs.values_size(), 1);
  const auto& listed = jobs.values(0).struct_value().fields();
  EXPECT_EQ(listed.at("state").string_value(), "succeeded");
  EXPECT_EQ(listed.at("job_id").string_value(), *job_);
  EXPECT_EQ(listed.at("progress").struct_value().fields().at("percent").number_value(), 100);

  // --format before the command is the command's own; "table" and "text" are one format; a
  // format the command does not take, or a command without formats, is a usage error.
  CommandResult before = Client({"--format", "json", "list"});
  ASSERT_EQ(before.code, 0) << before.err;
  EXPECT_EQ(before.out, list.out);
  CommandResult text = Client({"--format", "table", "status", *job_});
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_EQ(text.out, Client({"status", *job_}).out);
  CommandResult csv = Client({"--format", "csv", "list"});
  EXPECT_EQ(csv.code, 2);
  EXPECT_THAT(csv.err, HasSubstr("--format: 'csv' is not one of table, json for 'list'"));
  CommandResult cancel = Client({"--format", "json", "cancel", *job_});
  EXPECT_EQ(cancel.code, 2);
  EXPECT_THAT(cancel.err, HasSubstr("'cancel' has no --format option"));
}

TEST_F(CliTest, RunWarningsArePrintedOnStderrByStatusWatchAndRun) {
  const v1::Job job = env_->GetJob(*alice_, *job_);
  ASSERT_GT(job.report().warnings_size(), 0) << "the test job is meant to have warnings";
  std::string warnings;
  for (const std::string& w : job.report().warnings())
    absl::StrAppend(&warnings, "warning: ", w, "\n");

  CommandResult status = Client({"status", *job_});
  EXPECT_EQ(status.code, 0);
  EXPECT_THAT(status.err, HasSubstr(warnings));
  EXPECT_THAT(status.out, Not(HasSubstr("warning")));
  CommandResult json = Client({"status", *job_, "--format", "json"});
  EXPECT_THAT(json.err, HasSubstr(warnings));
  CommandResult watch = Client({"watch", *job_});
  EXPECT_EQ(watch.code, 0);
  EXPECT_THAT(watch.err, HasSubstr(warnings));

  // The same job locally: the same warning on stderr, not in the series table on stdout.
  const auto dir = TestDir();
  const auto spec = env_->WriteFile("drum-local.yaml", DrumBlendingSpec(0.3));
  CommandResult run = RunIn(dir, BLENDSIM_CLIENT_EXE,
                            {"run", spec.string(), "--out", (dir / "out").string(), "-q"}, {});
  ASSERT_EQ(run.code, 0) << run.err;
  for (const std::string& w : job.report().warnings()) {
    EXPECT_THAT(run.err, HasSubstr(absl::StrCat("warning: ", w, "\n")));
  }
  EXPECT_THAT(run.out, Not(HasSubstr("warning")));
}

// `run` writes only into an empty or new --out; a non-empty one needs --resume, or --overwrite
// when it holds an earlier run's output (and nothing else); what is there stays otherwise.
TEST_F(CliTest, RunRefusesANonEmptyOutUnlessToldToOverwriteAnEarlierRun) {
  const auto dir = TestDir();
  const auto spec = env_->WriteFile("drop.yaml", R"(
materials:
  - {name: grain, density_kg_m3: 1500, poisson_ratio: 0.25, shear_modulus_pa: 1.0e6,
     self: {restitution: 0.5, static_friction: 0.5, rolling_friction: 0.1}}
simulation:
  duration_s: 0.01
  particles: [{position_m: {z: 0.01}, radius_m: 0.002, material: grain}]
)");
  const std::string out = (dir / "out").string();
  CommandResult first =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"run", spec.string(), "--out", out, "-q"}, {});
  ASSERT_EQ(first.code, 0) << first.err;
  ASSERT_TRUE(std::filesystem::exists(dir / "out" / "results.h5"));

  CommandResult again =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"run", spec.string(), "--out", out, "-q"}, {});
  EXPECT_EQ(again.code, 7) << again.err;  // kExitConflict
  EXPECT_THAT(again.err, HasSubstr("is not empty"));
  EXPECT_THAT(again.err, HasSubstr("--overwrite"));
  EXPECT_THAT(again.err, HasSubstr("--resume"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "results.h5"));

  CommandResult replaced = RunIn(dir, BLENDSIM_CLIENT_EXE,
                                 {"run", spec.string(), "--out", out, "-q", "--overwrite"}, {});
  EXPECT_EQ(replaced.code, 0) << replaced.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "results.h5"));

  // A directory of other things is not replaced, with or without --overwrite.
  std::filesystem::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "keep me\n";
  CommandResult foreign =
      RunIn(dir, BLENDSIM_CLIENT_EXE,
            {"run", spec.string(), "--out", (dir / "mine").string(), "-q", "--overwrite"}, {});
  EXPECT_EQ(foreign.code, 7) << foreign.err;
  EXPECT_THAT(foreign.err, HasSubstr("no results.h5 or checkpoint.bin"));
  EXPECT_EQ(ReadFile(dir / "mine" / "notes.txt"), "keep me\n");

  // An earlier run's output with a directory in it is not replaced either.
  std::filesystem::create_directories(dir / "out" / "keep");
  CommandResult nested = RunIn(dir, BLENDSIM_CLIENT_EXE,
                               {"run", spec.string(), "--out", out, "-q", "--overwrite"}, {});
  EXPECT_EQ(nested.code, 7) << nested.err;
  EXPECT_THAT(nested.err, HasSubstr("keep is not a plain file"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "results.h5"));

  // --out naming a file.
  CommandResult file = RunIn(
      dir, BLENDSIM_CLIENT_EXE,
      {"run", spec.string(), "--out", (dir / "mine" / "notes.txt").string(), "-q", "--overwrite"},
      {});
  EXPECT_EQ(file.code, 7) << file.err;
  EXPECT_THAT(file.err, HasSubstr("exists and is not a directory"));
  EXPECT_EQ(ReadFile(dir / "mine" / "notes.txt"), "keep me\n");
}

TEST_F(CliTest, WorkersListsTheWorkerThatRanTheJob) {
  CommandResult workers = Client({"workers"});
  ASSERT_EQ(workers.code, 0) << workers.err;
  std::vector<std::string> lines =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(workers.out), '\n');
  ASSERT_EQ(lines.size(), 2u) << workers.out;
  EXPECT_THAT(lines[0], HasSubstr("WORKER"));
  EXPECT_THAT(lines[1], ::testing::StartsWith("worker"));  // the credential's name first
  EXPECT_THAT(lines[1], HasSubstr(" idle"));
  EXPECT_THAT(workers.err, HasSubstr("1 worker(s) seen in the last 300 s"));
  CommandResult json = Client({"workers", "--format", "json"});
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_THAT(json.out, HasSubstr("\"workers\""));
  EXPECT_THAT(json.out, HasSubstr("\"last_seen_unix_ms\""));
  EXPECT_NE(Client({"workers", "--seen-within", "-1"}).code, 0);
}

TEST_F(CliTest, VersionIsTheSameOnAllThreeExecutables) {
  std::vector<std::string> versions;
  for (const char* exe : {BLENDSIM_CLIENT_EXE, BLENDSIM_SERVER_EXE, BLENDSIM_WORKER_EXE}) {
    CommandResult result = RunIn(TestDir(), exe, {"--version"}, {});
    EXPECT_EQ(result.code, 0) << exe << ": " << result.err;
    const std::string program = std::filesystem::path(exe).filename().string();
    ASSERT_TRUE(absl::StartsWith(result.out, program + " ")) << result.out;
    versions.push_back(result.out.substr(program.size() + 1));
  }
  // "0.1.0 (<git describe>)\n", or "(unknown)" outside a git checkout.
  EXPECT_TRUE(absl::ascii_isdigit(versions[0][0]) && absl::EndsWith(versions[0], ")\n"))
      << versions[0];
  EXPECT_EQ(versions[1], versions[0]);
  EXPECT_EQ(versions[2], versions[0]);
}

TEST_F(CliTest, UnknownCommandIsNamedWithTheNearestSuggested) {
  CommandResult typo = Client({"sumbit", "spec.yaml"});
  EXPECT_EQ(typo.code, 2);
  EXPECT_EQ(typo.err, "blendsim: unknown command 'sumbit'; did you mean 'submit'?\n");
  EXPECT_EQ(typo.out, "");
  CommandResult far = Client({"frobnicate"});
  EXPECT_EQ(far.code, 2);
  EXPECT_THAT(far.err, HasSubstr("unknown command 'frobnicate'"));
  EXPECT_THAT(far.err, Not(HasSubstr("did you mean")));
  CommandResult option_first = Client({"--help"});
  EXPECT_EQ(option_first.code, 0);
}

TEST_F(CliTest, DownloadDefaultsToTheArtifactsNameAndDashWritesStdout) {
  const v1::Job job = env_->GetJob(*alice_, *job_);
  std::map<std::string, std::string> sha;
  for (const auto& a : job.artifacts()) sha[a.name()] = a.sha256_hex();
  const auto dir = TestDir();
  CommandResult plain = RunIn(dir, BLENDSIM_CLIENT_EXE, {"download", *job_}, ClientEnv());
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(*Sha256OfFile(dir / "results.h5"), sha["results.h5"]);
  CommandResult named =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"download", *job_, "--name", "series.csv"}, ClientEnv());
  ASSERT_EQ(named.code, 0) << named.err;
  EXPECT_EQ(*Sha256OfFile(dir / "series.csv"), sha["series.csv"]);

  CommandResult dash = RunIn(dir, BLENDSIM_CLIENT_EXE, {"download", *job_, "-o", "-"}, ClientEnv());
  ASSERT_EQ(dash.code, 0) << dash.err;
  EXPECT_EQ(Sha256Hex(dash.out), sha["results.h5"]);
  EXPECT_FALSE(std::filesystem::exists(dir / "-"));
  EXPECT_FALSE(std::filesystem::exists(dir / "-.part"));
}

TEST_F(CliTest, FailedDownloadLeavesNoPartFile) {
  const auto dir = TestDir();
  CommandResult missing =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"download", *job_, "--name", "nothing.h5"}, ClientEnv());
  EXPECT_EQ(missing.code, 4) << missing.err;
  CommandResult to_file =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"download", *job_, "--name", "nothing.h5", "-o", "x.h5"},
            ClientEnv());
  EXPECT_EQ(to_file.code, 4) << to_file.err;
  // A stale .part longer than the file is refused by the server and removed.
  std::ofstream(dir / "big.h5.part") << std::string(10'000'000, 'x');
  CommandResult stale =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"download", *job_, "--name", "series.csv", "-o", "big.h5"},
            ClientEnv());
  EXPECT_NE(stale.code, 0);
  // A .part of the right length but the wrong bytes fails the whole-file check.
  const v1::Job job = env_->GetJob(*alice_, *job_);
  int64_t size = 0;
  for (const auto& a : job.artifacts()) {
    if (a.name() == "series.csv") size = a.size_bytes();
  }
  std::ofstream(dir / "bad.csv.part") << std::string(static_cast<size_t>(size), 'x');
  CommandResult bad =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"download", *job_, "--name", "series.csv", "-o", "bad.csv"},
            ClientEnv());
  EXPECT_EQ(bad.code, 9) << bad.err;
  std::vector<std::string> left;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (!absl::StartsWith(name, "run-")) left.push_back(name);
  }
  EXPECT_THAT(left, ::testing::IsEmpty());
}

TEST_F(CliTest, StatusAndCancelTakeSeveralIds) {
  CommandResult text = Client({"status", *job_, *job_});
  EXPECT_EQ(text.code, 0) << text.err;
  const std::vector<std::string> blocks = absl::StrSplit(text.out, "job         ");
  EXPECT_EQ(blocks.size(), 3u) << text.out;
  CommandResult json = Client({"status", *job_, "999999", "--format", "json"});
  EXPECT_EQ(json.code, 4);  // the first failure's code; the other job is still shown
  const auto jobs = ParseJson(json.out).struct_value().fields().at("jobs").list_value();
  ASSERT_EQ(jobs.values_size(), 1);
  EXPECT_EQ(jobs.values(0).struct_value().fields().at("job_id").string_value(), *job_);
  // A finished job cannot be cancelled (7); a queued one given alongside still is.
  const auto spec = env_->WriteFile("queued.yaml", DrumBlendingSpec(0.3, "queued"));
  CommandResult submit = Client({"submit", spec.string(), "--priority", "-100"});
  ASSERT_EQ(submit.code, 0) << submit.err;
  const std::string queued(absl::StripAsciiWhitespace(submit.out));
  CommandResult cancel = Client({"cancel", *job_, queued});
  EXPECT_EQ(cancel.code, 7) << cancel.err;
  const v1::Job after = env_->WaitForJob(*alice_, queued, [](const v1::Job& j) {
    return IsTerminal(j.state()) || j.cancel_requested();
  });
  EXPECT_TRUE(after.state() == v1::JOB_STATE_CANCELLED || after.cancel_requested());
}

// `run --check` gives the wall time a run will take here, from a short measured probe of the
// engine on 1 thread and on all of them (issue 18); `--no-probe` leaves it out.
TEST_F(CliTest, RunCheckEstimatesTheWallTimeFromAProbe) {
  const auto dir = TestDir();
  const auto spec = env_->WriteFile("drum-check.yaml", DrumBlendingSpec(0.3));
  const auto start = std::chrono::steady_clock::now();
  CommandResult check = RunIn(dir, BLENDSIM_CLIENT_EXE, {"run", "--check", spec.string()}, {});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(check.code, 0) << check.err;
  const std::regex line(
      R"(estimated wall time on this machine: ([0-9.e+-]+) (s|min|h|days|years) on 1 thread)"
      R"((, ([0-9.e+-]+) (s|min|h|days|years) on all ([0-9]+) threads)?)"
      R"( \(an estimate from a probe of ([0-9]+) particles x ([0-9]+) steps: )");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(check.out, match, line)) << check.out;
  EXPECT_GT(std::stod(match[1]), 0);
  if (std::thread::hardware_concurrency() > 1) {
    ASSERT_TRUE(match[3].matched) << check.out;
    EXPECT_GT(std::stod(match[4]), 0);
    EXPECT_GT(std::stoi(match[6]), 1);
  }
  EXPECT_GT(std::stoi(match[7]), 0);
  EXPECT_GE(std::stoi(match[8]), 100);
  EXPECT_LT(seconds, 10.0);  // the probe takes 1-2 s

  CommandResult quick =
      RunIn(dir, BLENDSIM_CLIENT_EXE, {"run", "--check", "--no-probe", spec.string()}, {});
  ASSERT_EQ(quick.code, 0) << quick.err;
  EXPECT_THAT(quick.out, HasSubstr("particle-steps"));
  EXPECT_THAT(quick.out, Not(HasSubstr("estimated wall time")));
}

// --server and --token go before or after the command; the one after wins (issue 18).
TEST_F(CliTest, ConnectionFlagsGoBeforeOrAfterTheCommand) {
  const auto dir = TestDir();
  const std::map<std::string, std::string> no_env = {{"HOME", dir.string()}};
  const std::string server = env_->address();
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"status", *job_, "--server", server, "--token", *alice_},
           {"--server", server, "--token", *alice_, "status", *job_},
           {"--server", server, "status", *job_, "--token", *alice_},
           {"--token", "not-the-token", "status", *job_, "--server", server, "--token", *alice_}}) {
    CommandResult status = RunIn(dir, BLENDSIM_CLIENT_EXE, args, no_env);
    EXPECT_EQ(status.code, 0) << absl::StrJoin(args, " ") << ": " << status.err;
    EXPECT_THAT(status.out, HasSubstr(*job_));
  }
  CommandResult wrong =
      RunIn(dir, BLENDSIM_CLIENT_EXE,
            {"--token", *alice_, "--server", server, "status", *job_, "--token", "not-the-token"},
            no_env);
  EXPECT_EQ(wrong.code, 5) << wrong.err;  // the token after the command is the one sent
}

// --token-file (or BLENDSIM_TOKEN_FILE) keeps the token out of `ps`; like ssh with a private
// key, a file that group or others may read is refused (issue 18).
TEST_F(CliTest, TokenFileIsReadAndRefusedWhenOthersMayReadIt) {
  const auto dir = TestDir();
  const auto token_file = dir / "token";
  { std::ofstream(token_file) << *alice_ << "\n"; }
  std::filesystem::permissions(
      token_file, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  const std::map<std::string, std::string> no_env = {{"HOME", dir.string()},
                                                     {"BLENDSIM_SERVER", env_->address()}};
  CommandResult flag = RunIn(dir, BLENDSIM_CLIENT_EXE,
                             {"status", *job_, "--token-file", token_file.string()}, no_env);
  EXPECT_EQ(flag.code, 0) << flag.err;
  CommandResult before = RunIn(dir, BLENDSIM_CLIENT_EXE,
                               {"--token-file", token_file.string(), "status", *job_}, no_env);
  EXPECT_EQ(before.code, 0) << before.err;
  std::map<std::string, std::string> env = no_env;
  env["BLENDSIM_TOKEN_FILE"] = token_file.string();
  CommandResult from_env = RunIn(dir, BLENDSIM_CLIENT_EXE, {"status", *job_}, env);
  EXPECT_EQ(from_env.code, 0) << from_env.err;

  std::filesystem::permissions(token_file, std::filesystem::perms::group_read,
                               std::filesystem::perm_options::add);
  CommandResult open = RunIn(dir, BLENDSIM_CLIENT_EXE,
                             {"status", *job_, "--token-file", token_file.string()}, no_env);
  EXPECT_EQ(open.code, 2);
  EXPECT_THAT(open.err, HasSubstr(absl::StrCat("token file ", token_file.string(),
                                               ": permissions 0640 are too open")));
  EXPECT_THAT(open.err, HasSubstr("chmod 600"));
  EXPECT_THAT(open.err, Not(HasSubstr(*alice_)));
  EXPECT_EQ(RunIn(dir, BLENDSIM_CLIENT_EXE, {"status", *job_}, env).code, 2);

  CommandResult both =
      RunIn(dir, BLENDSIM_CLIENT_EXE,
            {"status", *job_, "--token", *alice_, "--token-file", token_file.string()}, no_env);
  EXPECT_EQ(both.code, 2);
  EXPECT_THAT(both.err, HasSubstr("--token or --token-file, not both"));
}

}  // namespace
}  // namespace blendsim::testing
