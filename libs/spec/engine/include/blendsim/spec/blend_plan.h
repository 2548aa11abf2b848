// The plan of a blending job in engine types: the vessel and the coarse-grained particles.
// Engine-facing (target blendsim_spec_engine, used by the runner), like translate.h; plan.h
// gives the same plan in proto terms.
#ifndef BLENDSIM_SPEC_BLEND_PLAN_H_
#define BLENDSIM_SPEC_BLEND_PLAN_H_

#include <vector>

#include "absl/status/statusor.h"
#include "blendsim/blend/formulation.h"
#include "blendsim/blend/vessel.h"
#include "blendsim/spec/spec_files.h"
#include "blendsim/v1/results.pb.h"
#include "blendsim/v1/spec.pb.h"

namespace blendsim::spec {

// The vessel and the coarse-grained particles of a blending job.
struct BlendPlan {
  blend::Vessel vessel;
  std::vector<blend::ComponentSpec> components;
  blend::FormulationResult particles;
};

// A blending spec's plan; meshes come from `files`. Errors name the spec field.
absl::StatusOr<BlendPlan> PlanBlend(const v1::JobSpec& spec, const JobFiles& files);

// The composition after coarse-graining, the fill mass and the formulation's warnings.
void AddComponentReports(const blend::FormulationResult& particles, v1::RunReport* report);

}  // namespace blendsim::spec

#endif  // BLENDSIM_SPEC_BLEND_PLAN_H_
