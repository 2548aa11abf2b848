// Wrote format_v3.h5 with the results library of commit 1906a61, the last one writing
// format_version 3 (snapshot time_s = the engine's time; no particle ids or angular
// velocities). Kept to show how the fixture was made; not part of the build. Made with
//   c++ -std=c++20 -I libs/results/include -I libs/common/include -I build/libs/common/include
//       -isystem /usr/include/hdf5/serial libs/results/tests/data/make_format_v3.cc
//       build/libs/results/libblendsim_results.a (and the libraries results_test links)
//       -o make_v3
//   ./make_v3 libs/results/tests/data/format_v3.h5
// ResultsFile.ReadsAFileOfFormatVersion3 and ResultsFile.OpenUpgradesAFileOfFormatVersion3
// check these values.
#include <cstdio>
#include <vector>

#include "blendsim/results/results_file.h"

int main(int argc, char** argv) {
  using namespace blendsim::results;
  if (argc != 2) return 2;
  WriterOptions options;
  options.n_bins = 2;
  options.bin_names = {"x-y--top", "x-y--bottom"};
  options.bin_cylinders = {{{0.01, 0.02, 0.03}, {0, 0, 1}, 0.005, 0.01},
                           {{-0.01, 0, 0}, {0, 1, 0}, 0.004, 0.02}};
  VesselRecord& v = options.vessel;  // two triangles, one per part
  v.name = "two-part";
  v.vertices_m = {0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0.1, 0.1, 0, 0.1, 0, 0.1};
  v.triangles = {0, 2, 1, 3, 4, 5};
  v.axis_point_m = {0.025, 0.025, 0.025};
  v.axis_direction = {1, 0, 0};
  v.volume_m3 = 0.0;
  v.part_names = {"shell", "lid"};
  v.triangle_part = {0, 1};
  auto writer = ResultsWriter::Create(argv[1], options);
  if (!writer.ok()) return 1;
  ResultsWriter& w = **writer;
  RunMetadata m;
  m.name = "format v3 fixture";
  m.particle_count = 3;
  m.time_step_s = 2.5e-5;
  m.material_names = {"api", "excipient"};
  m.spec_json = "{\"name\": \"format v3 fixture\", \"blending\": {\"duration_s\": 1}}";
  m.software = {"0.1.0 (1906a61)", "GNU 12.2.0", "RelWithDebInfo"};
  for (int i = 0; i < 2; ++i) {
    SeriesRow r;
    r.index = i;
    r.time_s = 0.5 * i;
    r.bin_content_pct = {100.0 + i, 99.0 - i};
    r.bin_particles = {1, 2};
    r.mean_content_pct = 100.0 + 0.25 * i;
    r.cu_pct = 5.0 - i;
    r.lacey_index = 0.3 * i;
    r.grid_rsd_pct = 8.0 - i;
    if (!w.AppendSeriesRow(r).ok()) return 1;
  }
  const std::vector<double> positions = {0.01, 0.02, 0.03, -0.01, -0.02, -0.03, 0.0, 0.0, 0.1};
  const std::vector<double> radii = {1e-3, 2e-3, 1.5e-3};
  const std::vector<int32_t> material = {0, 1, 1};
  const std::vector<double> velocities = {0.1, 0.0, -0.1, 0.2, 0.0, -0.2, 0.0, 0.0, -1.0};
  VesselPose turned;  // part 1 turned by 90 degrees about x
  turned.rotation = {1, 0, 0, 0, 0, -1, 0, 1, 0};
  turned.angle_rad = 1.5707963267948966;
  const std::vector<VesselPose> rest = {VesselPose{}, VesselPose{}};
  const std::vector<VesselPose> posed = {VesselPose{}, turned};
  // Engine times one step after the nominal 0 and 0.5 s, as format 3 stored them.
  if (!w.AppendSnapshot({0.0, positions, radii, material, velocities, rest}).ok()) return 1;
  if (!w.AppendSnapshot({0.500025, positions, radii, material, velocities, posed}).ok()) return 1;
  const std::vector<MeasurementRecord> measurements = {{"dynamic_angle_of_repose",
                                                        "deg",
                                                        "free-surface angle",
                                                        38.5,
                                                        1.5,
                                                        {37.0, 40.0},
                                                        {0.25, 0.5}}};
  if (!w.WriteMeasurements(measurements).ok()) return 1;
  NamedSeries series;
  series.name = "drum_angle";
  series.description = "angle per sample";
  series.columns = {{"time_s", "s", {0.25, 0.5}}, {"angle_deg", "deg", {37.0, 40.0}}};
  if (!w.WriteNamedSeries(series).ok()) return 1;
  if (!w.WriteRunMetadata(m).ok()) return 1;
  return w.Close().ok() ? 0 : 1;
}
