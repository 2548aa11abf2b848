// JobSpec (proto) -> domain types of the DEM engine and the blending library. Engine-facing
// (target blendsim_spec_engine, used by the runner): blendsim_spec's own headers hold proto
// and plain types only, so the server, which links blendsim_spec, reaches no engine. The spec is
// assumed to have passed ValidateJobSpec; what validation cannot see (STL contents, engine-level
// consistency) comes back as a Status with the field path.
#ifndef BLENDSIM_SPEC_TRANSLATE_H_
#define BLENDSIM_SPEC_TRANSLATE_H_

#include <vector>

#include "absl/status/statusor.h"
#include "blendsim/blend/filling.h"
#include "blendsim/blend/formulation.h"
#include "blendsim/blend/mixing.h"
#include "blendsim/blend/vessel.h"
#include "blendsim/dem/simulation.h"
#include "blendsim/spec/spec_files.h"
#include "blendsim/v1/spec.pb.h"

namespace blendsim::spec {

dem::Vec3 ToDemVec(const v1::Vec3& v);
blend::Vec3 ToEigen(const v1::Vec3& v);
dem::Vec3 ToDemVec(const blend::Vec3& v);
blend::Vec3 ToEigen(const dem::Vec3& v);

// Materials and explicit pairs, in spec order (material index = position in spec.materials).
dem::MaterialTableConfig ToMaterialTableConfig(const v1::JobSpec& spec);

// Engine options from spec.engine; `threads_override` > 0 replaces spec.engine.threads.
dem::SimulationOptions ToSimulationOptions(const v1::EngineSettings& engine,
                                           int threads_override = 0);

dem::WallMotion ToWallMotion(const v1::Motion& motion);

// A spec wall; a mesh wall's STL comes from `files` (spec_files.h), never from a path. `path`
// names the wall in errors.
absl::StatusOr<dem::WallSpec> ToWallSpec(const v1::Wall& wall, const dem::MaterialTable& table,
                                         const std::string& path, const JobFiles& files);

// The whole engine config of an explicit `simulation` job.
absl::StatusOr<dem::SimulationConfig> ToSimulationConfig(const v1::JobSpec& spec,
                                                         const JobFiles& files,
                                                         int threads_override = 0);

// ---- blending ----
// The vessel mesh in its own frame (z up at filling, rotation axis through axis_point_m).
// An `stl` vessel's mesh comes from `files`.
absl::StatusOr<blend::Vessel> BuildVessel(const v1::Vessel& vessel, const JobFiles& files);
// Components with their material densities; marks the API component.
std::vector<blend::ComponentSpec> ToComponents(const v1::JobSpec& spec);
blend::FormulationSpec ToFormulationSpec(const v1::JobSpec& spec, double fill_mass_kg);
blend::LoadingPattern ToLoadingPattern(v1::Filling::Pattern pattern);
std::vector<blend::SamplingBin> ToSamplingBins(const v1::Sampling& sampling);
blend::EndPointTargets ToEndPointTargets(const v1::EndPointTargets& targets);
dem::TriangleMesh ToDemMesh(const blend::TriangleMesh& mesh);
// Welds the bit-identical vertices of an STL triangle soup into an indexed mesh.
blend::TriangleMesh WeldStlTriangles(const dem::TriangleMesh& soup);

}  // namespace blendsim::spec

#endif  // BLENDSIM_SPEC_TRANSLATE_H_
