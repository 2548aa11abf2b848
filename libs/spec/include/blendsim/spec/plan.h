// What a job will use and cost, known before the engine starts, in proto terms: the particles
// after coarse-graining, the time step and the composition (a RunReport), and the run's size
// (steps, particle-steps, series points, snapshot bytes). `blendsim run --check`, the runner and
// the server's limits all use it. The plan in engine types (the vessel, the particles) is
// blend_plan.h, for the runner.
#ifndef BLENDSIM_SPEC_PLAN_H_
#define BLENDSIM_SPEC_PLAN_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "blendsim/spec/spec_files.h"
#include "blendsim/v1/results.pb.h"
#include "blendsim/v1/spec.pb.h"

namespace blendsim::spec {

// The size of a run. Counts are doubles: a hostile spec can ask for 1e303 steps.
struct JobCost {
  int64_t particles = 0;
  double time_step_s = 0;
  double simulated_s = 0;     // settling (its upper bound) + blending, or the duration
  double steps = 0;           // simulated_s / time_step_s
  double particle_steps = 0;  // particles x steps
  double series_points = 0;   // save intervals T_i (blending jobs)
  double snapshots = 0;       // particle snapshots written
  double snapshot_bytes = 0;  // their size in results.h5 (60 B per particle and snapshot)
};

// Particles, time step and composition as the run will use them (validates the spec first;
// every error at once), the meshes read from `files` by the code the run uses.
absl::StatusOr<v1::RunReport> PlanJob(const v1::JobSpec& spec, const JobFiles& files);

// The cost of running `spec` with the plan `report` (from PlanJob).
JobCost CostOf(const v1::JobSpec& spec, const v1::RunReport& report);

// The end-point targets with the defaults of the zeros filled in (content 95-105 %, CU <= 5 %).
v1::EndPointTargets ResolvedEndPointTargets(const v1::EndPointTargets& targets);

// Series interval T_i [s]: output.save_interval_s, else one revolution (blending) or
// kSaveIntervalS.
double SaveIntervalS(const v1::JobSpec& spec);

}  // namespace blendsim::spec

#endif  // BLENDSIM_SPEC_PLAN_H_
