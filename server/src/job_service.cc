#include <algorithm>
#include <fstream>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "blendsim/common/field_errors.h"
#include "blendsim/common/sha256.h"
#include "blendsim/common/status_macros.h"
#include "blendsim/rpc/status.h"
#include "blendsim/spec/bulk_tests.h"
#include "blendsim/spec/defaults.h"
#include "blendsim/spec/plan.h"
#include "blendsim/spec/resources.h"
#include "blendsim/spec/spec_files.h"
#include "blendsim/spec/spec_io.h"
#include "parent_jobs.h"
#include "services.h"
#include "translate.h"

namespace blendsim::server {

// ---- shared helpers ----------------------------------------------------------------------

absl::Status CheckSpec(const v1::JobSpec& spec, const blendsim::spec::JobFiles& files,
                       const ServerConfig& config) {
  if (const ParentKind* kind = FindParentKind(spec)) {
    // A parent is valid when each of its children is (their files are the parent's).
    if (absl::Status s = blendsim::spec::ValidateJobSpec(spec); !s.ok()) return s;
    if (absl::Status s = blendsim::spec::CheckJobFiles(spec, files); !s.ok()) return s;
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<v1::JobSpec> children, kind->Children(spec));
    RunAnywhere(children);  // as queued
    std::vector<std::string> problems;
    for (size_t i = 0; i < children.size() && problems.size() < 20; ++i) {
      if (absl::Status s = CheckSpec(children[i], files, config); !s.ok()) {
        if (!absl::IsInvalidArgument(s)) return s;
        problems.push_back(absl::StrCat("child ", i, ": ", s.message()));
      }
    }
    if (problems.empty() && kind->wants_child_series()) {
      double points = 0;
      for (const v1::JobSpec& child : children) {
        absl::StatusOr<v1::RunReport> plan = blendsim::spec::PlanJob(child, files);
        if (plan.ok()) points += blendsim::spec::CostOf(child, *plan).series_points;
      }
      if (points > kMaxParentSeriesPoints) {
        problems.push_back(absl::StrCat(
            "the children would record ", absl::SixDigits(points),
            " series points, which the parent reads at once; at most ",
            absl::SixDigits(kMaxParentSeriesPoints),
            " (fewer children, a longer output.save_interval_s or a shorter duration)"));
      }
    }
    if (problems.empty()) return absl::OkStatus();
    return absl::InvalidArgumentError(absl::StrJoin(problems, "; "));
  }
  std::vector<std::string> problems;
  const absl::Status valid = blendsim::spec::ValidateJobSpec(spec);
  if (!valid.ok()) {
    if (!absl::IsInvalidArgument(valid)) return valid;
    problems.emplace_back(valid.message());
  }
  if (absl::Status s = blendsim::spec::CheckJobFiles(spec, files); !s.ok()) {
    problems.emplace_back(s.message());
  }
  FieldErrors limits;
  // The kind's particle budget and simulated time (libs/spec resources.h, one row per kind).
  if (const std::optional<blendsim::spec::RequestedResources> asked =
          blendsim::spec::RequestedBy(spec)) {
    if (asked->particles > config.max_particles) {
      limits.Add(asked->particles_field,
                 absl::StrCat("asks for ", asked->particles,
                              " particles; this server allows at most ", config.max_particles));
    }
    if (asked->simulated_s > config.max_simulated_time_s) {
      limits.Add(asked->time_field,
                 absl::StrCat("asks for ", asked->simulated_s,
                              " s of simulated time; this server allows at most ",
                              config.max_simulated_time_s, " s"));
    }
  }
  for (const std::string& e : limits.errors()) problems.push_back(e);
  if (!problems.empty()) return absl::InvalidArgumentError(absl::StrJoin(problems, "; "));
  // The run's size, from the plan the worker will use (the particles after coarse-graining and
  // the time step): a spec within the particle and time limits can still ask for 1e303 steps.
  absl::StatusOr<v1::RunReport> plan = blendsim::spec::PlanJob(spec, files);
  if (!plan.ok()) return plan.status();
  return CheckCost(blendsim::spec::CostOf(spec, *plan), config);
}

absl::Status CheckCost(const blendsim::spec::JobCost& cost, const ServerConfig& config) {
  std::vector<std::string> over;
  const auto limit = [&](const char* what, double value, double max, const char* unit) {
    if (!(value <= max)) {  // also refuses NaN
      over.push_back(absl::StrCat(what, " ", absl::SixDigits(value), unit,
                                  " is over this server's limit of ", absl::SixDigits(max), unit));
    }
  };
  limit("steps", cost.steps, config.max_steps, "");
  limit("particle-steps", cost.particle_steps, config.max_particle_steps, "");
  limit("series points", cost.series_points, config.max_series_points, "");
  limit("snapshot size", cost.snapshot_bytes, config.max_snapshot_bytes, " B");
  if (over.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("the job is too large: ", absl::StrJoin(over, "; "), " (", cost.particles,
                   " particles, time step ", absl::SixDigits(cost.time_step_s), " s, ",
                   absl::SixDigits(cost.simulated_s),
                   " s simulated; engine.time_step_s, the particle budget, "
                   "durations and output intervals set these)"));
}

absl::Status StreamFile(grpc::ServerContext& context, const jobstore::Artifact& artifact,
                        int64_t offset, int chunk_size,
                        grpc::ServerWriter<v1::ArtifactChunk>& writer) {
  if (offset < 0 || offset > artifact.size_bytes) {
    return absl::OutOfRangeError(absl::StrCat("offset_bytes ", offset, " is outside ",
                                              artifact.name, " (", artifact.size_bytes, " B)"));
  }
  std::ifstream in(artifact.path, std::ios::binary);
  if (!in) {
    return absl::DataLossError(
        absl::StrCat("artifact ", artifact.name, " of job ", artifact.job_id, " is missing"));
  }
  in.seekg(offset);
  std::string buffer(static_cast<size_t>(chunk_size), '\0');
  int64_t position = offset;
  do {
    in.read(buffer.data(), chunk_size);
    const std::streamsize got = in.gcount();
    if (got <= 0 && position < artifact.size_bytes) {
      return absl::DataLossError(
          absl::StrCat("artifact ", artifact.name, " is truncated at ", position, " B"));
    }
    v1::ArtifactChunk chunk;
    chunk.set_offset_bytes(position);
    chunk.set_data(buffer.data(), static_cast<size_t>(std::max<std::streamsize>(got, 0)));
    chunk.set_chunk_sha256_hex(Sha256Hex(chunk.data()));
    chunk.set_file_size_bytes(artifact.size_bytes);
    chunk.set_file_sha256_hex(artifact.sha256_hex);
    position += got;
    if (context.IsCancelled() || !writer.Write(chunk)) {
      return absl::CancelledError("the client went away");
    }
  } while (position < artifact.size_bytes);
  return absl::OkStatus();
}

// ---- JobService ----------------------------------------------------------------------------

absl::StatusOr<jobstore::Job> JobServiceImpl::VisibleJob(const jobstore::User& user,
                                                         const std::string& id) {
  BLENDSIM_ASSIGN_OR_RETURN(int64_t job_id, ParseJobId(id));
  absl::StatusOr<jobstore::Job> job = d_.store->GetJob(job_id);
  if (job.ok() && user.role != jobstore::Role::kAdmin && job->owner_id != user.user_id) {
    return absl::NotFoundError(absl::StrCat("job ", job_id, " not found"));
  }
  return job;
}

absl::Status JobServiceImpl::Submit(const grpc::ServerContext& context,
                                    const v1::SubmitJobRequest& request,
                                    v1::SubmitJobResponse& response) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::User user, d_.auth->Client(context));
  if (!request.has_spec()) return absl::InvalidArgumentError("spec is missing");
  FieldErrors request_errors;
  if (request.idempotency_key().empty()) {
    request_errors.Add("idempotency_key", "is required");
  }
  request_errors.RequireInRange("priority", request.priority(), -100, 100);
  request_errors.RequireInRange("max_attempts", request.max_attempts(), 0, 100);
  blendsim::spec::JobFiles files;
  for (const v1::JobFile& file : request.files()) {
    if (!files.emplace(file.sha256_hex(), file.data()).second) {
      request_errors.Add("files", "names a file twice");
    }
  }
  const absl::Status spec_status = CheckSpec(request.spec(), files, *d_.config);
  if (!spec_status.ok() && !absl::IsInvalidArgument(spec_status)) return spec_status;
  if (!request_errors.ok() || !spec_status.ok()) {
    std::vector<std::string> all = request_errors.errors();
    if (!spec_status.ok()) all.emplace_back(spec_status.message());
    return absl::InvalidArgumentError(absl::StrJoin(all, "; "));
  }
  // The bytes first: a crash between the two leaves an unreferenced file, never a job whose
  // file is missing.
  std::vector<jobstore::JobFileRef> file_refs;
  for (const auto& [sha, bytes] : files) {
    BLENDSIM_RETURN_IF_ERROR(d_.files->PutJobFile(sha, bytes));
    file_refs.push_back(jobstore::JobFileRef{sha, static_cast<int64_t>(bytes.size())});
  }
  const auto new_job = [&](const v1::JobSpec& spec) {
    jobstore::NewJob job;
    job.owner_id = user.user_id;
    job.idempotency_key = request.idempotency_key();
    job.name = spec.name();
    job.kind = JobKindName(spec);
    job.spec_blob = SerializeDeterministic(spec);
    job.priority = request.priority();
    job.max_attempts = request.max_attempts();
    if (const auto asked = blendsim::spec::RequestedBy(spec)) job.particles = asked->particles;
    job.files = file_refs;
    return job;
  };
  jobstore::NewJob job = new_job(request.spec());
  if (!request.parent_job_id().empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(job.parent_job_id,
                              ParseJobId(request.parent_job_id(), "parent_job_id"));
  }
  absl::StatusOr<jobstore::SubmitResult> stored;
  if (const ParentKind* kind = FindParentKind(request.spec())) {
    // A parent and every child in one transaction (CheckSpec has checked each child).
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<v1::JobSpec> specs, kind->Children(request.spec()));
    RunAnywhere(specs);
    std::vector<jobstore::NewJob> children;
    for (const v1::JobSpec& child : specs) children.push_back(new_job(child));
    job.files.clear();  // the children hold the files
    stored = d_.store->SubmitParent(job, std::move(children));
  } else {
    stored = d_.store->Submit(job);
  }
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::SubmitResult result, std::move(stored));
  if (result.created) d_.notifier->Notify();
  *response.mutable_job() = ToProto(result.job, false, {});
  response.set_created(result.created);
  return absl::OkStatus();
}

absl::Status JobServiceImpl::Get(const grpc::ServerContext& context,
                                 const v1::GetJobRequest& request, v1::Job& response) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::User user, d_.auth->Client(context));
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job job, VisibleJob(user, request.job_id()));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::Artifact> artifacts,
                            d_.store->ListArtifacts(job.job_id));
  response = ToProto(job, request.include_spec(), artifacts);
  return absl::OkStatus();
}

absl::Status JobServiceImpl::List(const grpc::ServerContext& context,
                                  const v1::ListJobsRequest& request,
                                  v1::ListJobsResponse& response) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::User user, d_.auth->Client(context));
  jobstore::ListFilter filter;
  const bool admin = user.role == jobstore::Role::kAdmin;
  if (request.owner().empty() || request.owner() == user.name) {
    filter.owner_id = user.user_id;
  } else if (!admin) {
    return absl::PermissionDeniedError("only admins may list other users' jobs");
  } else if (request.owner() != "*") {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::User> users, d_.store->ListUsers());
    auto it = std::find_if(users.begin(), users.end(),
                           [&](const jobstore::User& u) { return u.name == request.owner(); });
    if (it == users.end()) {
      return absl::NotFoundError(absl::StrCat("no user '", request.owner(), "'"));
    }
    filter.owner_id = it->user_id;
  }
  for (int s : request.states()) {
    BLENDSIM_ASSIGN_OR_RETURN(jobstore::JobState state, FromProto(static_cast<v1::JobState>(s)));
    filter.states.push_back(state);
  }
  filter.page_size = request.page_size() > 0 ? request.page_size() : 50;
  if (!request.page_token().empty() &&
      (!absl::SimpleAtoi(request.page_token(), &filter.before_job_id) ||
       filter.before_job_id <= 0)) {
    return absl::InvalidArgumentError("page_token is not one this server issued");
  }
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::JobPage page, d_.store->ListJobs(filter));
  for (const jobstore::Job& job : page.jobs) *response.add_jobs() = ToProto(job, false, {});
  if (page.next_before_job_id > 0)
    response.set_next_page_token(absl::StrCat(page.next_before_job_id));
  return absl::OkStatus();
}

absl::Status JobServiceImpl::Watch(grpc::ServerContext& context, const v1::WatchJobRequest& request,
                                   grpc::ServerWriter<v1::JobEvent>& writer) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::User user, d_.auth->Client(context));
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job job, VisibleJob(user, request.job_id()));
  int64_t sequence = std::max<int64_t>(request.after_sequence(), 0);
  constexpr int kBatch = 500;
  while (true) {
    const uint64_t generation = d_.notifier->generation();
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::Event> events,
                              d_.store->EventsAfter(job.job_id, sequence, kBatch));
    bool finished = false;
    for (const jobstore::Event& event : events) {
      if (!writer.Write(ToProto(event))) return absl::CancelledError("the client went away");
      sequence = event.sequence;
      finished = event.kind == jobstore::EventKind::kState && jobstore::IsTerminal(event.state);
    }
    if (finished) return absl::OkStatus();
    if (static_cast<int>(events.size()) == kBatch) continue;
    if (events.empty()) {
      // Resumed past the terminal event: nothing more will come.
      BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job now, d_.store->GetJob(job.job_id));
      if (jobstore::IsTerminal(now.state)) return absl::OkStatus();
    }
    if (context.IsCancelled()) return absl::CancelledError("the client went away");
    if (d_.notifier->shutting_down()) {
      return absl::UnavailableError(
          absl::StrCat("server shutting down; resume with after_sequence ", sequence));
    }
    d_.notifier->WaitFor(generation, absl::Seconds(1));
  }
}

absl::Status JobServiceImpl::Cancel(const grpc::ServerContext& context,
                                    const v1::CancelJobRequest& request,
                                    v1::CancelJobResponse& response) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::User user, d_.auth->Client(context));
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job job, VisibleJob(user, request.job_id()));
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job cancelled, d_.store->Cancel(job.job_id));
  d_.notifier->Notify();
  *response.mutable_job() = ToProto(cancelled, false, {});
  return absl::OkStatus();
}

absl::Status JobServiceImpl::Series(const grpc::ServerContext& context,
                                    const v1::GetSeriesRequest& request,
                                    v1::GetSeriesResponse& response) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::User user, d_.auth->Client(context));
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job job, VisibleJob(user, request.job_id()));
  const int from_index = std::max(request.from_index(), 0);
  if (!job.is_parent) return AppendSeries(job.job_id, from_index, *response.mutable_points());
  if (request.from_child() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("from_child must be >= 0, got ", request.from_child()));
  }
  if (request.max_children() < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_children must be >= 0 (0 = no count limit), got ", request.max_children()));
  }
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::Job> children,
                            d_.store->ListChildren(job.job_id));
  response.set_total_children(static_cast<int>(children.size()));
  // A page holds whole children, up to half the message limit (the rest is headroom for the
  // framing); a child larger than that alone is still sent, as a single job's series is.
  const std::size_t budget = static_cast<std::size_t>(d_.config->max_message_bytes) / 2;
  std::size_t used = 0;
  for (int c = request.from_child(); c < static_cast<int>(children.size()); ++c) {
    if (request.max_children() > 0 && response.children_size() == request.max_children()) {
      response.set_next_child(c);
      break;
    }
    v1::ChildSeries child;
    child.set_job_id(absl::StrCat(children[c].job_id));
    child.set_name(children[c].name);
    child.set_state(ToProto(children[c].state));
    BLENDSIM_RETURN_IF_ERROR(AppendSeries(children[c].job_id, from_index, *child.mutable_points()));
    const std::size_t size = child.ByteSizeLong();
    if (response.children_size() > 0 && used + size > budget) {
      response.set_next_child(c);
      break;
    }
    used += size;
    *response.add_children() = std::move(child);
  }
  return absl::OkStatus();
}

absl::Status JobServiceImpl::AppendSeries(
    int64_t job_id, int from_index, google::protobuf::RepeatedPtrField<v1::SeriesPoint>& out) {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<jobstore::SeriesPoint> points,
                            d_.store->GetSeries(job_id, from_index));
  for (const jobstore::SeriesPoint& point : points) {
    if (!out.Add()->ParseFromString(point.payload)) {
      return absl::DataLossError(
          absl::StrCat("series point ", point.index, " of job ", job_id, " is corrupt"));
    }
  }
  return absl::OkStatus();
}

absl::Status JobServiceImpl::Download(grpc::ServerContext& context,
                                      const v1::DownloadArtifactRequest& request,
                                      grpc::ServerWriter<v1::ArtifactChunk>& writer) {
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::User user, d_.auth->Client(context));
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Job job, VisibleJob(user, request.job_id()));
  const std::string name = request.name().empty() ? "results.h5" : request.name();
  BLENDSIM_ASSIGN_OR_RETURN(jobstore::Artifact artifact, d_.store->GetArtifact(job.job_id, name));
  const int max_chunk = std::max(4096, d_.config->max_message_bytes - 4096);
  const int chunk = request.chunk_size_bytes() > 0
                        ? std::clamp(request.chunk_size_bytes(), 4096, max_chunk)
                        : std::min(1 << 20, max_chunk);
  return StreamFile(context, artifact, request.offset_bytes(), chunk, writer);
}

// The handlers proper: translation of the outcome only.

grpc::Status JobServiceImpl::SubmitJob(grpc::ServerContext* context,
                                       const v1::SubmitJobRequest* request,
                                       v1::SubmitJobResponse* response) {
  return rpc::ToGrpcStatus(Submit(*context, *request, *response));
}

grpc::Status JobServiceImpl::GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                                    v1::Job* response) {
  return rpc::ToGrpcStatus(Get(*context, *request, *response));
}

grpc::Status JobServiceImpl::ListJobs(grpc::ServerContext* context,
                                      const v1::ListJobsRequest* request,
                                      v1::ListJobsResponse* response) {
  return rpc::ToGrpcStatus(List(*context, *request, *response));
}

grpc::Status JobServiceImpl::WatchJob(grpc::ServerContext* context,
                                      const v1::WatchJobRequest* request,
                                      grpc::ServerWriter<v1::JobEvent>* writer) {
  return rpc::ToGrpcStatus(Watch(*context, *request, *writer));
}

grpc::Status JobServiceImpl::CancelJob(grpc::ServerContext* context,
                                       const v1::CancelJobRequest* request,
                                       v1::CancelJobResponse* response) {
  return rpc::ToGrpcStatus(Cancel(*context, *request, *response));
}

grpc::Status JobServiceImpl::GetSeries(grpc::ServerContext* context,
                                       const v1::GetSeriesRequest* request,
                                       v1::GetSeriesResponse* response) {
  return rpc::ToGrpcStatus(Series(*context, *request, *response));
}

grpc::Status JobServiceImpl::DownloadArtifact(grpc::ServerContext* context,
                                              const v1::DownloadArtifactRequest* request,
                                              grpc::ServerWriter<v1::ArtifactChunk>* writer) {
  return rpc::ToGrpcStatus(Download(*context, *request, *writer));
}

}  // namespace blendsim::server
