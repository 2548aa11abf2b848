// Wrote format_v2.h5 with the results library of commit bc95f7d, the last one writing
// format_version 2. Kept to show how the fixture was made; not part of the build. Made with
//   c++ -std=c++20 -I libs/results/include -I libs/common/include -I build/libs/common/include
//       -isystem /usr/include/hdf5/serial libs/results/tests/data/make_format_v2.cc
//       libs/results/src/results_file.cc libs/results/src/xdmf.cc
//       -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5 -labsl_... (the absl libraries that
//       absl::status, absl::statusor, absl::strings and absl::str_format link) -o make_v2
//   ./make_v2 libs/results/tests/data/format_v2.h5
// ResultsFile.ReadsAFileOfFormatVersion2 checks these values.
#include <cstdio>
#include <limits>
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
  VesselRecord& v = options.vessel;  // a tetrahedron
  v.name = "tetra";
  v.vertices_m = {0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1};
  v.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  v.axis_point_m = {0.025, 0.025, 0.025};
  v.axis_direction = {1, 0, 0};
  v.volume_m3 = 0.1 * 0.1 * 0.1 / 6;
  auto writer = ResultsWriter::Create(argv[1], options);
  if (!writer.ok()) return 1;
  ResultsWriter& w = **writer;
  RunMetadata m;
  m.name = "format v2 fixture";
  m.particle_count = 3;
  m.time_step_s = 2.5e-6;
  m.vessel_volume_m3 = 0.003;
  m.fill_mass_kg = 0.91;
  m.material_names = {"api", "excipient"};
  m.components = {{"api", 10.0, 1, 25.0, 33.3}, {"excipient", 10.0, 2, 75.0, 66.7}};
  m.warnings = {"bin x-y--top holds 1 particles (< 20): its content is not meaningful"};
  m.end_point = {true, 1, 2, 0.5, 1.0};
  m.spec_json = "{\"name\": \"format v2 fixture\", \"blending\": {\"duration_s\": 1}}";
  m.software = {"0.1.0 (bc95f7d)", "GNU 13.2.0", "RelWithDebInfo"};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 3; ++i) {
    SeriesRow r;
    r.index = i;
    r.time_s = 0.5 * i;
    r.bin_content_pct = {i == 0 ? nan : 100.0 + i, 99.0 - i};
    r.bin_particles = {i, 2};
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
  if (!w.AppendSnapshot({0.5, positions, radii, material, velocities}).ok()) return 1;
  if (!w.WriteRunMetadata(m).ok()) return 1;
  return w.Close().ok() ? 0 : 1;
}
