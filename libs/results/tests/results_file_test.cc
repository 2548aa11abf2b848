#include "blendsim/results/results_file.h"

#include <hdf5.h>

#include <unistd.h>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace blendsim::results {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

std::filesystem::path TempDir() {
  return std::filesystem::temp_directory_path() /
         ("blendsim_results_test_" + std::to_string(::getpid()));
}

std::string TempPath(const std::string& name) {
  std::filesystem::create_directories(TempDir());
  return (TempDir() / name).string();
}

// Each test runs in its own process (gtest_discover_tests); its files go with it.
class ResultsFile : public ::testing::Test {
 protected:
  void TearDown() override { std::filesystem::remove_all(TempDir()); }
};

SeriesRow Row(int i, double t, std::vector<double> content, std::vector<int32_t> counts) {
  SeriesRow r;
  r.index = i;
  r.time_s = t;
  r.bin_content_pct = std::move(content);
  r.bin_particles = std::move(counts);
  r.mean_content_pct = 100.0 + i;
  r.cu_pct = 10.0 / (i + 1);
  r.lacey_index = 0.1 * i;
  r.grid_rsd_pct = 7.25 - i;
  return r;
}

struct SnapshotData {
  double time_s;
  std::vector<double> positions, radii, velocities;
  std::vector<int32_t> material;
  SnapshotView View() const { return {time_s, positions, radii, material, velocities}; }
};

SnapshotData MakeSnapshot(double t, int n) {
  SnapshotData s{t, {}, {}, {}, {}};
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      s.positions.push_back(0.001 * i + 0.1 * k + t);
      s.velocities.push_back(-0.5 * i + k - t);
    }
    s.radii.push_back(1e-3 * (1 + i % 3));
    s.material.push_back(i % 4);
  }
  return s;
}

RunMetadata Metadata() {
  RunMetadata m;
  m.name = "lab-v demo";
  m.particle_count = 5;
  m.time_step_s = 2.5e-6;
  m.vessel_volume_m3 = 0.003;
  m.fill_mass_kg = 0.91;
  m.material_names = {"amlodipine_besylate", "smcc_90", "pvp_k25", "st_mg"};
  m.components = {{"amlodipine_besylate", 12.5, 300, 6.935, 6.94},
                  {"smcc_90", 12.5, 4000, 93.065, 93.06}};
  m.warnings = {"bin x-y+-top holds 12 particles (< 20)"};
  m.end_point = {true, 7, 9, 3.5, 4.5};
  m.spec_json = "{\n  \"name\": \"lab-v demo\",\n  \"blending\": {\"duration_s\": 2}\n}";
  m.software = {"0.1.0 (v0.1.0-3-gabc1234)", "GNU 13.2.0", "RelWithDebInfo"};
  return m;
}

// A tetrahedron standing in for a vessel mesh: 4 vertices, 4 outward triangles.
VesselRecord Tetrahedron() {
  VesselRecord v;
  v.name = "tetra";
  v.vertices_m = {0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1};
  v.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  v.axis_point_m = {0.025, 0.025, 0.025};
  v.axis_direction = {1, 0, 0};
  v.volume_m3 = 0.1 * 0.1 * 0.1 / 6;
  return v;
}

std::vector<BinCylinder> TwoBins() {
  return {{{0.01, 0.02, 0.03}, {0, 0, 1}, 0.005, 0.01}, {{-0.01, 0, 0}, {1, 1, 0}, 0.004, 0.02}};
}

// A file with every group this version writes: series, a snapshot, run metadata, vessel, bins.
void WriteFullFile(const std::string& path) {
  WriterOptions options;
  options.n_bins = 2;
  options.bin_names = {"x-y--top", "x-y--bottom"};
  options.bin_cylinders = TwoBins();
  options.vessel = Tetrahedron();
  auto w = ResultsWriter::Create(path, options);
  ASSERT_TRUE(w.ok()) << w.status();
  ASSERT_TRUE((*w)->AppendSeriesRow(Row(0, 0.0, {99, 101}, {30, 31})).ok());
  const SnapshotData s = MakeSnapshot(0.0, 4);
  ASSERT_TRUE((*w)->AppendSnapshot(s.View()).ok());
  ASSERT_TRUE((*w)->WriteRunMetadata(Metadata()).ok());
  const MeasurementRecord angle = {"angle", "deg", "an angle", 30, 1, {29, 31}, {0.5, 1.0}};
  ASSERT_TRUE((*w)->WriteMeasurements(std::span(&angle, 1)).ok());
  ASSERT_TRUE(
      (*w)->WriteNamedSeries(
              {"trace", "a trace", {{"time_s", "s", {0, 1}}, {"torque_n_m", "N.m", {2, 3}}}})
          .ok());
  ASSERT_TRUE((*w)->Close().ok());
}

TEST_F(ResultsFile, WritesAndReadsBackSeriesSnapshotsAndMetadataExactly) {
  const std::string path = TempPath("roundtrip.h5");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<SeriesRow> rows = {Row(0, 0.0, {50.0, 150.0, nan}, {10, 12, 0}),
                                 Row(1, 0.5, {99.5, 100.25, 101.0}, {11, 13, 9}),
                                 Row(2, 1.0, {1.0 / 3.0, 2e-300, 1e300}, {1, 2, 3})};
  const SnapshotData s0 = MakeSnapshot(0.0, 5);
  const SnapshotData s1 = MakeSnapshot(0.5, 7);
  {
    WriterOptions options;
    options.n_bins = 3;
    options.bin_names = {"a", "b", "c"};
    options.series_chunk_rows = 2;  // rows span several chunks
    absl::StatusOr<std::unique_ptr<ResultsWriter>> w = ResultsWriter::Create(path, options);
    ASSERT_TRUE(w.ok()) << w.status();
    ASSERT_TRUE((*w)->WriteRunMetadata(RunMetadata{}).ok());
    ASSERT_TRUE((*w)->WriteRunMetadata(Metadata()).ok());  // replaces the first
    for (const SeriesRow& r : rows) ASSERT_TRUE((*w)->AppendSeriesRow(r).ok());
    ASSERT_TRUE((*w)->AppendSnapshot(s0.View()).ok());
    ASSERT_TRUE((*w)->AppendSnapshot(s1.View()).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }

  absl::StatusOr<std::vector<SeriesRow>> read = ReadSeries(path);
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_EQ(read->size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const SeriesRow& a = rows[i];
    const SeriesRow& b = (*read)[i];
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.time_s, b.time_s);
    EXPECT_EQ(a.mean_content_pct, b.mean_content_pct);
    EXPECT_EQ(a.cu_pct, b.cu_pct);
    EXPECT_EQ(a.lacey_index, b.lacey_index);
    EXPECT_EQ(a.grid_rsd_pct, b.grid_rsd_pct);
    EXPECT_EQ(a.bin_particles, b.bin_particles);
    ASSERT_EQ(a.bin_content_pct.size(), b.bin_content_pct.size());
    for (size_t k = 0; k < a.bin_content_pct.size(); ++k) {
      if (std::isnan(a.bin_content_pct[k])) {
        EXPECT_TRUE(std::isnan(b.bin_content_pct[k]));
      } else {
        EXPECT_EQ(a.bin_content_pct[k], b.bin_content_pct[k]);
      }
    }
  }
  absl::StatusOr<std::vector<std::string>> names = ReadBinNames(path);
  ASSERT_TRUE(names.ok());
  EXPECT_THAT(*names, ElementsAre("a", "b", "c"));

  absl::StatusOr<RunMetadata> m = ReadRunMetadata(path);
  ASSERT_TRUE(m.ok()) << m.status();
  const RunMetadata want = Metadata();
  EXPECT_EQ(m->name, want.name);
  EXPECT_EQ(m->particle_count, want.particle_count);
  EXPECT_EQ(m->time_step_s, want.time_step_s);
  EXPECT_EQ(m->vessel_volume_m3, want.vessel_volume_m3);
  EXPECT_EQ(m->fill_mass_kg, want.fill_mass_kg);
  EXPECT_EQ(m->material_names, want.material_names);
  EXPECT_EQ(m->warnings, want.warnings);
  ASSERT_EQ(m->components.size(), 2u);
  EXPECT_EQ(m->components[1].material, "smcc_90");
  EXPECT_EQ(m->components[0].scale_factor, 12.5);
  EXPECT_EQ(m->components[1].particles, 4000);
  EXPECT_EQ(m->components[0].requested_mass_fraction_pct, 6.935);
  EXPECT_EQ(m->components[1].actual_mass_fraction_pct, 93.06);
  EXPECT_TRUE(m->end_point.reached);
  EXPECT_EQ(m->end_point.first_index, 7);
  EXPECT_EQ(m->end_point.stable_index, 9);
  EXPECT_EQ(m->end_point.stable_time_s, 4.5);
  EXPECT_EQ(m->spec_json, want.spec_json);
  EXPECT_EQ(m->software.version, want.software.version);
  EXPECT_EQ(m->software.compiler, want.software.compiler);
  EXPECT_EQ(m->software.build_type, want.software.build_type);

  absl::StatusOr<std::vector<SnapshotInfo>> list = ListSnapshots(path);
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[1].group, "/snapshots/000001");
  EXPECT_EQ((*list)[1].particles, 7);
  EXPECT_EQ((*list)[1].time_s, 0.5);
  for (const SnapshotData* want_s : {&s0, &s1}) {
    const int index = want_s == &s0 ? 0 : 1;
    absl::StatusOr<Snapshot> s = ReadSnapshot(path, index);
    ASSERT_TRUE(s.ok()) << s.status();
    EXPECT_EQ(s->index, index);
    EXPECT_EQ(s->time_s, want_s->time_s);
    EXPECT_EQ(s->positions_m, want_s->positions);
    EXPECT_EQ(s->radii_m, want_s->radii);
    EXPECT_EQ(s->material_index, want_s->material);
    EXPECT_EQ(s->velocities_m_s, want_s->velocities);
  }
  EXPECT_EQ(ReadSnapshot(path, 2).status().code(), absl::StatusCode::kNotFound);
}

// Every DataItem of results.xdmf names a dataset of the HDF5 file beside it whose shape is the
// DataItem's Dimensions; and each grid's Time is its snapshot's time.
TEST_F(ResultsFile, XdmfReferencesExistingDatasetsWithMatchingDimensions) {
  const std::string path = TempPath("results.h5");
  const SnapshotData s0 = MakeSnapshot(0.0, 4);
  const SnapshotData s1 = MakeSnapshot(0.25, 9);
  {
    WriterOptions options;
    options.n_bins = 2;
    options.bin_cylinders = TwoBins();
    options.vessel = Tetrahedron();
    options.deflate_level = 4;  // compressed snapshots are referenced the same way
    auto w = ResultsWriter::Create(path, options);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ((*w)->xdmf_path(), TempPath("results.xdmf"));
    ASSERT_TRUE((*w)->AppendSnapshot(s0.View()).ok());
    ASSERT_TRUE((*w)->AppendSnapshot(s1.View()).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  std::ifstream in(TempPath("results.xdmf"));
  ASSERT_TRUE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  const std::string xdmf = text.str();
  EXPECT_THAT(xdmf, HasSubstr("CollectionType=\"Temporal\""));
  EXPECT_THAT(xdmf, HasSubstr("TopologyType=\"Polyvertex\" NumberOfElements=\"9\""));
  EXPECT_THAT(xdmf, HasSubstr("<Time Value=\"0.25\"/>"));
  // The vessel and the bins in each snapshot's pose: temporal collections beside the particles.
  EXPECT_THAT(xdmf, HasSubstr("<Grid Name=\"vessel\" GridType=\"Collection\" "
                              "CollectionType=\"Temporal\">"));
  EXPECT_THAT(xdmf, HasSubstr("<Grid Name=\"vessel_1\" GridType=\"Uniform\">\n"
                              "      <Time Value=\"0.25\"/>"));
  EXPECT_THAT(xdmf, HasSubstr("results.h5:/snapshots/000001/vessel_vertices_m"));
  EXPECT_THAT(xdmf, HasSubstr("<Grid Name=\"bins_1\" GridType=\"Uniform\">\n"
                              "      <Time Value=\"0.25\"/>"));
  EXPECT_THAT(xdmf, HasSubstr("results.h5:/snapshots/000001/bin_surface_vertices_m"));
  EXPECT_THAT(xdmf, HasSubstr("TopologyType=\"Triangle\" NumberOfElements=\"4\""));
  // Two bins of 24 facets: 4 triangles per facet (side 2, caps 1 + 1).
  EXPECT_THAT(xdmf, HasSubstr("TopologyType=\"Triangle\" NumberOfElements=\"192\""));
  EXPECT_THAT(xdmf, HasSubstr("<Attribute Name=\"bin_index\" AttributeType=\"Scalar\" "
                              "Center=\"Cell\">"));

  const std::regex item(R"re(<DataItem Dimensions="([0-9 ]+)"[^>]*>([^<]+)</DataItem>)re");
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  int checked = 0;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), item); it != std::sregex_iterator();
       ++it) {
    const std::string dims_text = (*it)[1];
    const std::string ref = (*it)[2];
    const std::vector<std::string> parts = absl::StrSplit(ref, ':');
    ASSERT_EQ(parts.size(), 2u) << ref;
    EXPECT_EQ(parts[0], "results.h5");
    ASSERT_GT(H5Lexists(file, parts[1].c_str(), H5P_DEFAULT), 0) << parts[1];
    hid_t dset = H5Dopen2(file, parts[1].c_str(), H5P_DEFAULT);
    ASSERT_GE(dset, 0) << parts[1];
    hid_t space = H5Dget_space(dset);
    hsize_t dims[4] = {0, 0, 0, 0};
    const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
    std::vector<hsize_t> want;
    for (absl::string_view d : absl::StrSplit(dims_text, ' ', absl::SkipEmpty())) {
      uint64_t v = 0;
      ASSERT_TRUE(absl::SimpleAtoi(d, &v));
      want.push_back(v);
    }
    EXPECT_EQ(std::vector<hsize_t>(dims, dims + rank), want) << parts[1];
    H5Sclose(space);
    H5Dclose(dset);
    ++checked;
  }
  H5Fclose(file);
  // Per snapshot: positions, radii, material, velocities; the vessel's posed vertices, its
  // triangles and their parts; the bins' posed surface vertices, triangles and bin index.
  EXPECT_EQ(checked, 2 * (4 + 3 + 3));
}

TEST_F(ResultsFile, ReopenAppendsAndKeepFirstDropsLaterRowsAndSnapshots) {
  const std::string path = TempPath("resume.h5");
  {
    WriterOptions options;
    options.n_bins = 2;
    auto w = ResultsWriter::Create(path, options);
    ASSERT_TRUE(w.ok());
    for (int i = 0; i < 5; ++i) {
      ASSERT_TRUE((*w)->AppendSeriesRow(Row(i, 0.5 * i, {1, 2}, {3, 4})).ok());
      ASSERT_TRUE((*w)->AppendSnapshot(MakeSnapshot(0.5 * i, 3).View()).ok());
    }
    ASSERT_TRUE((*w)->Close().ok());
  }
  {
    auto w = ResultsWriter::Open(path);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ((*w)->n_bins(), 2);
    EXPECT_EQ((*w)->series_rows(), 5);
    ASSERT_TRUE((*w)->KeepFirst(3, 3).ok());  // keeps t = 0, 0.5, 1.0
    EXPECT_EQ((*w)->series_rows(), 3);
    EXPECT_EQ((*w)->snapshots().size(), 3u);
    EXPECT_EQ((*w)->KeepFirst(-1, 0).code(), absl::StatusCode::kInvalidArgument);
    ASSERT_TRUE((*w)->AppendSeriesRow(Row(3, 1.5, {5, 6}, {7, 8})).ok());
    ASSERT_TRUE((*w)->AppendSnapshot(MakeSnapshot(1.5, 2).View()).ok());
    EXPECT_FALSE((*w)->AppendSeriesRow(Row(4, 2.0, {5}, {7})).ok());  // wrong bin count
    ASSERT_TRUE((*w)->Close().ok());
    EXPECT_EQ((*w)->Close().code(), absl::StatusCode::kFailedPrecondition);
  }
  auto rows = ReadSeries(path);
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 4u);
  EXPECT_EQ(rows->back().time_s, 1.5);
  EXPECT_THAT(rows->back().bin_particles, ElementsAre(7, 8));
  auto list = ListSnapshots(path);
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 4u);
  EXPECT_EQ(list->back().index, 3);
  EXPECT_EQ(list->back().particles, 2);
  EXPECT_EQ(list->back().time_s, 1.5);
}

TEST_F(ResultsFile, RefusesMismatchedSnapshotSpansAndForeignFiles) {
  const std::string path = TempPath("refuse.h5");
  auto w = ResultsWriter::Create(path, WriterOptions{});
  ASSERT_TRUE(w.ok());
  SnapshotData s = MakeSnapshot(0, 3);
  s.velocities.pop_back();
  EXPECT_EQ((*w)->AppendSnapshot(s.View()).code(), absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE((*w)->Close().ok());

  const std::string foreign = TempPath("foreign.h5");
  hid_t f = H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(f);
  EXPECT_EQ(ReadSeries(foreign).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadSeries(TempPath("missing.h5")).status().code(), absl::StatusCode::kNotFound);
  WriterOptions bad;
  bad.n_bins = 2;
  bad.bin_names = {"only one"};
  EXPECT_EQ(ResultsWriter::Create(TempPath("bad.h5"), bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// What the file says of itself: every dataset has a `units` attribute, and every string in
// it but the root `format` (fixed-length in every version) is variable-length UTF-8.
struct Visited {
  std::vector<std::string> datasets;
  std::vector<std::string> problems;
  std::map<std::string, std::string> units;
};

void CheckStringType(hid_t type, const std::string& what, Visited& v) {
  if (H5Tget_class(type) != H5T_STRING) return;
  if (H5Tis_variable_str(type) <= 0) v.problems.push_back(what + " is a fixed-length string");
  if (H5Tget_cset(type) != H5T_CSET_UTF8) v.problems.push_back(what + " is not UTF-8");
}

herr_t VisitAttribute(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  Visited& v = *static_cast<Visited*>(data);
  hid_t attr = H5Aopen(loc, name, H5P_DEFAULT);
  hid_t type = H5Aget_type(attr);
  char path[256] = {0};
  H5Iget_name(loc, path, sizeof(path));
  const std::string what = std::string(path) + "@" + name;
  if (what != "/@format") CheckStringType(type, what, v);
  H5Tclose(type);
  H5Aclose(attr);
  return 0;
}

herr_t VisitObject(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  Visited& v = *static_cast<Visited*>(data);
  hid_t obj = H5Oopen(root, name, H5P_DEFAULT);
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, VisitAttribute, data);
  if (info->type == H5O_TYPE_DATASET) {
    const std::string path = std::string("/") + name;
    v.datasets.push_back(path);
    hid_t type = H5Dget_type(obj);
    CheckStringType(type, path, v);
    H5Tclose(type);
    if (H5Aexists(obj, "units") <= 0) {
      v.problems.push_back(path + " has no units");
    } else {
      hid_t attr = H5Aopen(obj, "units", H5P_DEFAULT);
      hid_t mem = H5Tcopy(H5T_C_S1);
      H5Tset_size(mem, H5T_VARIABLE);
      H5Tset_cset(mem, H5T_CSET_UTF8);
      char* units = nullptr;
      if (H5Aread(attr, mem, &units) >= 0 && units != nullptr) v.units[path] = units;
      H5free_memory(units);
      H5Tclose(mem);
      H5Aclose(attr);
    }
  }
  H5Oclose(obj);
  return 0;
}

TEST_F(ResultsFile, EveryDatasetHasUnitsAndEveryStringIsVariableLength) {
  const std::string path = TempPath("units.h5");
  WriteFullFile(path);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  Visited v;
  H5Aiterate2(file, H5_INDEX_NAME, H5_ITER_INC, nullptr, VisitAttribute, &v);
  ASSERT_GE(H5Ovisit(file, H5_INDEX_NAME, H5_ITER_INC, VisitObject, &v), 0);
  H5Fclose(file);
  EXPECT_THAT(v.problems, IsEmpty());
  EXPECT_EQ(v.datasets.size(), 44u);  // a layout change shows here first: update docs/results.md
  EXPECT_EQ(v.units["/series/time_s"], "s");
  EXPECT_EQ(v.units["/series/cu_pct"], "%");
  EXPECT_EQ(v.units["/series/bin_particles"], "1");
  EXPECT_EQ(v.units["/series/lacey_index"], "1");
  EXPECT_EQ(v.units["/snapshots/000000/positions_m"], "m");
  EXPECT_EQ(v.units["/snapshots/000000/velocities_m_s"], "m/s");
  EXPECT_EQ(v.units["/vessel/vertices_m"], "m");
  EXPECT_EQ(v.units["/bins/radius_m"], "m");
  EXPECT_EQ(v.units["/run/components/actual_mass_fraction_pct"], "%");
  EXPECT_EQ(v.units["/run/spec"], "");
  EXPECT_EQ(v.units["/series/bin_names"], "");
  EXPECT_EQ(v.units["/snapshots/000000/vessel_vertices_m"], "m");
  EXPECT_EQ(v.units["/snapshots/000000/vessel_angle_rad"], "rad");
  EXPECT_EQ(v.units["/snapshots/000000/vessel_rotation"], "1");
  EXPECT_EQ(v.units["/measurements/angle/samples"], "deg");
  EXPECT_EQ(v.units["/measurements/angle/sample_times_s"], "s");
  EXPECT_EQ(v.units["/kind_series/trace/torque_n_m"], "N.m");
}

TEST_F(ResultsFile, StoresTheVesselMeshAndTheBinsAsGiven) {
  const std::string path = TempPath("vessel.h5");
  WriteFullFile(path);
  auto vessel = ReadVessel(path);
  ASSERT_TRUE(vessel.ok()) << vessel.status();
  const VesselRecord want = Tetrahedron();
  EXPECT_EQ(vessel->name, want.name);
  EXPECT_EQ(vessel->vertices_m, want.vertices_m);
  EXPECT_EQ(vessel->triangles, want.triangles);
  EXPECT_EQ(vessel->axis_point_m, want.axis_point_m);
  EXPECT_EQ(vessel->axis_direction, want.axis_direction);
  EXPECT_EQ(vessel->volume_m3, want.volume_m3);
  auto bins = ReadBinCylinders(path);
  ASSERT_TRUE(bins.ok()) << bins.status();
  ASSERT_EQ(bins->size(), 2u);
  EXPECT_EQ((*bins)[1].center_m, TwoBins()[1].center_m);
  EXPECT_EQ((*bins)[1].axis_direction, TwoBins()[1].axis_direction);
  EXPECT_EQ((*bins)[0].radius_m, 0.005);
  EXPECT_EQ((*bins)[1].height_m, 0.02);
  auto names = ReadBinNames(path);
  ASSERT_TRUE(names.ok());
  EXPECT_THAT(*names, ElementsAre("x-y--top", "x-y--bottom"));

  // Reopened (a resumed run), the file keeps them and its XDMF still draws them.
  {
    auto w = ResultsWriter::Open(path);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ((*w)->vessel_triangles(), 4);
    EXPECT_EQ((*w)->bin_surface_triangles(), 2 * 4 * 24);
    ASSERT_TRUE((*w)->Close().ok());
  }
  std::ifstream in(TempPath("vessel.xdmf"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("vessel.h5:/vessel/triangles"));
  EXPECT_THAT(text.str(), HasSubstr("vessel.h5:/bins/surface_bin_index"));

  // Without a vessel or bins there is nothing to read.
  const std::string bare = TempPath("bare.h5");
  ASSERT_TRUE(ResultsWriter::Create(bare, WriterOptions{}).ok());
  EXPECT_EQ(ReadVessel(bare).status().code(), absl::StatusCode::kNotFound);
  auto none = ReadBinCylinders(bare);
  ASSERT_TRUE(none.ok());
  EXPECT_THAT(*none, IsEmpty());
}

// Each bin's surface is a closed, outward-oriented 24-gon prism: its signed volume (divergence
// theorem) is the prism's, (k / 2) r^2 sin(2 pi / k) h, and every vertex lies on the cylinder.
TEST_F(ResultsFile, BinSurfacesAreClosedOutwardPrismsOfTheBinsCylinders) {
  const std::vector<BinCylinder> bins = TwoBins();
  const int k = 24;
  const BinSurface s = TessellateBins(bins, k);
  ASSERT_EQ(s.triangles.size(), 3 * s.bin_index.size());
  ASSERT_EQ(s.bin_index.size(), 2u * 4 * k);
  ASSERT_EQ(s.vertices_m.size(), 3u * 2 * (2 * k + 2));
  auto vertex = [&](int32_t i) {
    return std::array<double, 3>{s.vertices_m[3 * i], s.vertices_m[3 * i + 1],
                                 s.vertices_m[3 * i + 2]};
  };
  for (size_t b = 0; b < bins.size(); ++b) {
    const BinCylinder& bin = bins[b];
    double volume = 0;
    for (size_t t = 0; t < s.bin_index.size(); ++t) {
      if (s.bin_index[t] != static_cast<int32_t>(b)) continue;
      // Relative to the bin's centre, so that the sum is the enclosed volume.
      std::array<std::array<double, 3>, 3> p;
      for (int c = 0; c < 3; ++c) {
        const auto q = vertex(s.triangles[3 * t + c]);
        for (int d = 0; d < 3; ++d) p[c][d] = q[d] - bin.center_m[d];
      }
      volume += (p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                 p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                 p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0])) /
                6;
    }
    const double want =
        0.5 * k * bin.radius_m * bin.radius_m * std::sin(2 * std::numbers::pi / k) * bin.height_m;
    EXPECT_NEAR(volume, want, 1e-12 * want) << "bin " << b;
    const double n =
        std::hypot(bin.axis_direction[0], bin.axis_direction[1], bin.axis_direction[2]);
    for (int i = 0; i < 2 * k + 2; ++i) {
      const auto q = vertex(static_cast<int32_t>(b) * (2 * k + 2) + i);
      std::array<double, 3> r;
      for (int d = 0; d < 3; ++d) r[d] = q[d] - bin.center_m[d];
      const double along = (r[0] * bin.axis_direction[0] + r[1] * bin.axis_direction[1] +
                            r[2] * bin.axis_direction[2]) /
                           n;
      std::array<double, 3> off;  // r less its part along the axis
      for (int d = 0; d < 3; ++d) off[d] = r[d] - along * bin.axis_direction[d] / n;
      const double radial = std::hypot(off[0], off[1], off[2]);
      EXPECT_NEAR(std::abs(along), 0.5 * bin.height_m, 1e-15);
      EXPECT_NEAR(radial, i < 2 * k ? bin.radius_m : 0.0, 1e-15);
    }
  }
}

TEST_F(ResultsFile, RefusesVesselIndicesOutsideItsVerticesAndBinsOfTheWrongCount) {
  WriterOptions bad_vessel;
  bad_vessel.vessel = Tetrahedron();
  bad_vessel.vessel.triangles[5] = 4;
  auto w = ResultsWriter::Create(TempPath("bad_vessel.h5"), bad_vessel);
  EXPECT_EQ(w.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(w.status().message(), HasSubstr("index 4 is outside [0, 4)"));
  WriterOptions bad_bins;
  bad_bins.n_bins = 3;
  bad_bins.bin_cylinders = TwoBins();
  EXPECT_EQ(ResultsWriter::Create(TempPath("bad_bins.h5"), bad_bins).status().code(),
            absl::StatusCode::kInvalidArgument);
  bad_bins.n_bins = 2;
  bad_bins.bin_cylinders[0].radius_m = 0;
  EXPECT_EQ(ResultsWriter::Create(TempPath("bad_bins.h5"), bad_bins).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// libs/results/tests/data/format_v1.h5 was written by the format-1 writer
// (data/make_format_v1.cc gives how and with which values); this reader still reads it all.
TEST_F(ResultsFile, ReadsAFileOfFormatVersion1) {
  const std::string fixture = std::string(BLENDSIM_RESULTS_TEST_DATA) + "/format_v1.h5";
  auto rows = ReadSeries(fixture);
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 3u);
  EXPECT_TRUE(std::isnan((*rows)[0].bin_content_pct[0]));
  EXPECT_EQ((*rows)[2].index, 2);
  EXPECT_EQ((*rows)[2].time_s, 1.0);
  EXPECT_THAT((*rows)[2].bin_content_pct, ElementsAre(102.0, 97.0));
  EXPECT_THAT((*rows)[1].bin_particles, ElementsAre(1, 2));
  EXPECT_EQ((*rows)[1].mean_content_pct, 100.25);
  EXPECT_EQ((*rows)[2].cu_pct, 3.0);
  EXPECT_DOUBLE_EQ((*rows)[2].lacey_index, 0.6);
  EXPECT_EQ((*rows)[1].grid_rsd_pct, 7.0);
  auto names = ReadBinNames(fixture);
  ASSERT_TRUE(names.ok()) << names.status();
  EXPECT_THAT(*names, ElementsAre("x-y--top", "x-y--bottom"));
  auto m = ReadRunMetadata(fixture);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->name, "format v1 fixture");
  EXPECT_EQ(m->particle_count, 3);
  EXPECT_EQ(m->time_step_s, 2.5e-6);
  EXPECT_THAT(m->material_names, ElementsAre("api", "excipient"));
  EXPECT_THAT(m->warnings,
              ElementsAre("bin x-y--top holds 1 particles (< 20): its content is not meaningful"));
  ASSERT_EQ(m->components.size(), 2u);
  EXPECT_EQ(m->components[1].material, "excipient");
  EXPECT_EQ(m->components[1].actual_mass_fraction_pct, 66.7);
  EXPECT_TRUE(m->end_point.reached);
  EXPECT_EQ(m->end_point.stable_index, 2);
  EXPECT_EQ(m->spec_json, "");  // not in format 1
  EXPECT_EQ(m->software.version, "");
  auto list = ListSnapshots(fixture);
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->size(), 1u);
  EXPECT_EQ((*list)[0].particles, 3);
  auto snap = ReadSnapshot(fixture, 0);
  ASSERT_TRUE(snap.ok()) << snap.status();
  EXPECT_EQ(snap->time_s, 0.5);
  EXPECT_THAT(snap->radii_m, ElementsAre(1e-3, 2e-3, 1.5e-3));
  EXPECT_THAT(snap->material_index, ElementsAre(0, 1, 1));
  EXPECT_EQ(snap->velocities_m_s[8], -1.0);
  EXPECT_EQ(ReadVessel(fixture).status().code(), absl::StatusCode::kNotFound);
  auto bins = ReadBinCylinders(fixture);
  ASSERT_TRUE(bins.ok()) << bins.status();
  EXPECT_THAT(*bins, IsEmpty());

  // Appending to it would mix two layouts: refused, so a resumed run rewrites the file.
  const std::string copy = TempPath("format_v1.h5");
  std::filesystem::copy_file(fixture, copy);
  EXPECT_EQ(ResultsWriter::Open(copy).status().code(), absl::StatusCode::kFailedPrecondition);
}

// Rotation by `angle` about the unit axis `a` (Rodrigues), row-major.
std::array<double, 9> AxisRotation(const std::array<double, 3>& a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), k = 1 - c;
  return {c + a[0] * a[0] * k,        a[0] * a[1] * k - a[2] * s, a[0] * a[2] * k + a[1] * s,
          a[1] * a[0] * k + a[2] * s, c + a[1] * a[1] * k,        a[1] * a[2] * k - a[0] * s,
          a[2] * a[0] * k - a[1] * s, a[2] * a[1] * k + a[0] * s, c + a[2] * a[2] * k};
}

// A pose turning about the line p + s a by `angle`: x -> R (x - p) + p.
VesselPose TurnAbout(const std::array<double, 3>& p, const std::array<double, 3>& a, double angle) {
  VesselPose pose;
  pose.rotation = AxisRotation(a, angle);
  for (int i = 0; i < 3; ++i) {
    pose.translation_m[i] = p[i];
    for (int j = 0; j < 3; ++j) pose.translation_m[i] -= pose.rotation[3 * i + j] * p[j];
  }
  pose.angle_rad = angle;
  return pose;
}

// The vessel's vertices of a snapshot are its rest vertices turned about its axis by the
// snapshot's angle: vertex (0.1, 0, 0) of the tetrahedron turned by 90 degrees about the x axis
// through (0.025, 0.025, 0.025) stays, (0, 0.1, 0) goes to (0, 0.05, 0.1); with two parts each
// moves with its own pose; a resumed file goes on posing them; ReadSnapshot gives them back.
TEST_F(ResultsFile, SnapshotVesselVerticesAreTheRestVerticesInTheSnapshotsPose) {
  const std::string path = TempPath("posed.h5");
  const VesselRecord rest = Tetrahedron();
  const double quarter = std::numbers::pi / 2;
  {
    WriterOptions options;
    options.n_bins = 2;
    options.bin_cylinders = TwoBins();
    options.vessel = rest;
    auto w = ResultsWriter::Create(path, options);
    ASSERT_TRUE(w.ok()) << w.status();
    const SnapshotData s = MakeSnapshot(0.0, 3);
    ASSERT_TRUE((*w)->AppendSnapshot(s.View()).ok());  // no poses: at rest
    SnapshotView turned = s.View();
    turned.time_s = 0.5;
    const VesselPose pose = TurnAbout(rest.axis_point_m, rest.axis_direction, quarter);
    turned.vessel_poses = std::span(&pose, 1);
    ASSERT_TRUE((*w)->AppendSnapshot(turned).ok());
    const VesselPose two[2] = {pose, pose};
    turned.vessel_poses = two;
    EXPECT_EQ((*w)->AppendSnapshot(turned).code(), absl::StatusCode::kInvalidArgument);
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto at_rest = ReadSnapshot(path, 0);
  ASSERT_TRUE(at_rest.ok()) << at_rest.status();
  EXPECT_EQ(at_rest->vessel_vertices_m, rest.vertices_m);
  ASSERT_EQ(at_rest->vessel_poses.size(), 1u);
  EXPECT_EQ(at_rest->vessel_poses[0].angle_rad, 0.0);
  auto turned = ReadSnapshot(path, 1);
  ASSERT_TRUE(turned.ok()) << turned.status();
  ASSERT_EQ(turned->vessel_vertices_m.size(), 12u);
  // (0, 0, 0), (0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1) turned:
  const std::vector<double> want = {0, 0.05, 0, 0.1, 0.05, 0, 0, 0.05, 0.1, 0, -0.05, 0};
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(turned->vessel_vertices_m[i], want[i], 1e-15) << i;
  }
  ASSERT_EQ(turned->vessel_poses.size(), 1u);
  EXPECT_EQ(turned->vessel_poses[0].angle_rad, quarter);
  EXPECT_EQ(turned->vessel_poses[0].rotation, AxisRotation(rest.axis_direction, quarter));

  // Reopened, the writer poses the vessel and the bins of the next snapshot the same way.
  {
    auto w = ResultsWriter::Open(path);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ((*w)->vessel_parts(), 1);
    SnapshotData s = MakeSnapshot(1.0, 2);
    SnapshotView view = s.View();
    const VesselPose pose = TurnAbout(rest.axis_point_m, rest.axis_direction, -quarter);
    view.vessel_poses = std::span(&pose, 1);
    ASSERT_TRUE((*w)->AppendSnapshot(view).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto back = ReadSnapshot(path, 2);
  ASSERT_TRUE(back.ok()) << back.status();
  // (0, 0.1, 0) turned by -90 degrees: (0, 0, -0.05).
  EXPECT_NEAR(back->vessel_vertices_m[7], 0.0, 1e-15);
  EXPECT_NEAR(back->vessel_vertices_m[8], -0.05, 1e-15);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  std::vector<double> bins(3 * (2 * (2 * 24 + 2)));
  hid_t d = H5Dopen2(file, "/snapshots/000002/bin_surface_vertices_m", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, bins.data()), 0);
  H5Dclose(d);
  H5Fclose(file);
  const BinSurface surface = TessellateBins(TwoBins(), 24);
  ASSERT_EQ(surface.vertices_m.size(), bins.size());
  for (size_t v = 0; 3 * v < bins.size(); ++v) {  // x stays, (y, z) -> (p + R (y - p, z - p))
    const double y = surface.vertices_m[3 * v + 1] - 0.025,
                 z = surface.vertices_m[3 * v + 2] - 0.025;
    EXPECT_NEAR(bins[3 * v], surface.vertices_m[3 * v], 1e-15);
    EXPECT_NEAR(bins[3 * v + 1], 0.025 + z, 1e-15);
    EXPECT_NEAR(bins[3 * v + 2], 0.025 - y, 1e-15);
  }
}

// Two parts (the mesh walls of a simulation job), each moved by its own pose; the XDMF colours
// the triangles by part. A vertex shared by two parts is refused.
TEST_F(ResultsFile, EachVesselPartMovesWithItsOwnPose) {
  const std::string path = TempPath("parts.h5");
  WriterOptions options;
  options.blend_series = false;
  options.vessel.name = "walls";
  options.vessel.vertices_m = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2, 1, 0, 2, 0, 1, 2};
  options.vessel.triangles = {0, 1, 2, 3, 4, 5};
  options.vessel.part_names = {"floor", "lid"};
  options.vessel.triangle_part = {0, 1};
  {
    auto w = ResultsWriter::Create(path, options);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ((*w)->vessel_parts(), 2);
    VesselPose poses[2];
    poses[1].translation_m = {0, 0, 0.5};
    const SnapshotData s = MakeSnapshot(0.1, 1);
    SnapshotView view = s.View();
    view.vessel_poses = poses;
    ASSERT_TRUE((*w)->AppendSnapshot(view).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto snap = ReadSnapshot(path, 0);
  ASSERT_TRUE(snap.ok()) << snap.status();
  EXPECT_THAT(snap->vessel_vertices_m,
              ElementsAre(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2.5, 1, 0, 2.5, 0, 1, 2.5));
  auto vessel = ReadVessel(path);
  ASSERT_TRUE(vessel.ok()) << vessel.status();
  EXPECT_THAT(vessel->part_names, ElementsAre("floor", "lid"));
  EXPECT_THAT(vessel->triangle_part, ElementsAre(0, 1));
  std::ifstream in(TempPath("parts.xdmf"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("<Attribute Name=\"part\" AttributeType=\"Scalar\" "
                                    "Center=\"Cell\">"));
  EXPECT_THAT(text.str(), HasSubstr("parts.h5:/snapshots/000000/vessel_vertices_m"));

  WriterOptions shared = options;
  shared.vessel.triangles = {0, 1, 2, 2, 4, 5};
  auto refused = ResultsWriter::Create(TempPath("shared.h5"), shared);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("vessel vertex 2 belongs to parts 0 and 1"));
}

// A bulk test's file: its measurements and named series in the order written, with units and
// descriptions, and no blend series.
TEST_F(ResultsFile, ABulkTestFileHoldsMeasurementsAndNamedSeriesAndNoBlendSeries) {
  const std::string path = TempPath("bulk.h5");
  const std::vector<MeasurementRecord> measurements = {
      {"static_angle_of_repose",
       "deg",
       "heap flank angle per sector",
       33.5,
       1.25,
       {32, 34, 35},
       {}},
      {"bulk_density", "kg/m3", "poured bed", 612.5, 0, {612.5}, {0.0}}};
  const NamedSeries sectors = {"heap_sectors",
                               "the heap's flank angle per azimuthal sector",
                               {{"start_deg", "deg", {0, 120, 240}},
                                {"end_deg", "deg", {120, 240, 360}},
                                {"angle_deg", "deg", {32, 34, 35}}}};
  {
    WriterOptions options;
    options.blend_series = false;
    auto w = ResultsWriter::Create(path, options);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ((*w)->AppendSeriesRow(Row(0, 0, {}, {})).code(),
              absl::StatusCode::kFailedPrecondition);
    ASSERT_TRUE((*w)->WriteMeasurements(measurements).ok());
    ASSERT_TRUE((*w)->WriteMeasurements(measurements).ok());  // replaces
    ASSERT_TRUE((*w)->WriteNamedSeries({"heap_sectors", "old", {}}).ok());
    ASSERT_TRUE((*w)->WriteNamedSeries(sectors).ok());  // replaces the one of that name
    ASSERT_TRUE((*w)->WriteNamedSeries({"z_first", "", {{"b", "1", {1}}, {"a", "1", {2}}}}).ok());
    EXPECT_EQ((*w)->WriteNamedSeries({"bad", "", {{"a", "1", {1}}, {"b", "1", {1, 2}}}}).code(),
              absl::StatusCode::kInvalidArgument);
    EXPECT_EQ((*w)->WriteNamedSeries({"a/b", "", {}}).code(), absl::StatusCode::kInvalidArgument);
    const MeasurementRecord bad = {"m", "1", "", 0, 0, {1, 2}, {0}};
    EXPECT_EQ((*w)->WriteMeasurements(std::span(&bad, 1)).code(),
              absl::StatusCode::kInvalidArgument);
    ASSERT_TRUE((*w)->Close().ok());
  }
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_EQ(H5Lexists(file, "/series", H5P_DEFAULT), 0);
  H5Fclose(file);
  auto rows = ReadSeries(path);
  ASSERT_TRUE(rows.ok()) << rows.status();
  EXPECT_THAT(*rows, IsEmpty());
  auto names = ReadBinNames(path);
  ASSERT_TRUE(names.ok()) << names.status();
  EXPECT_THAT(*names, IsEmpty());

  auto m = ReadMeasurements(path);
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->size(), 2u);
  EXPECT_EQ((*m)[0].name, "static_angle_of_repose");  // written first, listed first
  EXPECT_EQ((*m)[0].units, "deg");
  EXPECT_EQ((*m)[0].description, "heap flank angle per sector");
  EXPECT_EQ((*m)[0].mean, 33.5);
  EXPECT_EQ((*m)[0].sd, 1.25);
  EXPECT_THAT((*m)[0].samples, ElementsAre(32, 34, 35));
  EXPECT_THAT((*m)[0].sample_times_s, IsEmpty());
  EXPECT_EQ((*m)[1].name, "bulk_density");
  EXPECT_THAT((*m)[1].sample_times_s, ElementsAre(0.0));

  auto series = ReadNamedSeries(path);
  ASSERT_TRUE(series.ok()) << series.status();
  ASSERT_EQ(series->size(), 2u);
  EXPECT_EQ((*series)[0].name, "heap_sectors");
  EXPECT_EQ((*series)[0].description, sectors.description);
  ASSERT_EQ((*series)[0].columns.size(), 3u);
  EXPECT_EQ((*series)[0].columns[1].name, "end_deg");
  EXPECT_EQ((*series)[0].columns[2].units, "deg");
  EXPECT_THAT((*series)[0].columns[2].values, ElementsAre(32, 34, 35));
  ASSERT_EQ((*series)[1].columns.size(), 2u);
  EXPECT_EQ((*series)[1].columns[0].name, "b");  // creation order, not by name

  // Reopened (a resumed bulk test), still without a blend series.
  auto w = ResultsWriter::Open(path);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_FALSE((*w)->blend_series());
  ASSERT_TRUE((*w)->KeepFirst(0, 0).ok());
  ASSERT_TRUE((*w)->Close().ok());
}

// libs/results/tests/data/format_v2.h5 was written by the format-2 writer
// (data/make_format_v2.cc gives how and with which values); this reader still reads it all.
TEST_F(ResultsFile, ReadsAFileOfFormatVersion2) {
  const std::string fixture = std::string(BLENDSIM_RESULTS_TEST_DATA) + "/format_v2.h5";
  auto rows = ReadSeries(fixture);
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 3u);
  EXPECT_TRUE(std::isnan((*rows)[0].bin_content_pct[0]));
  EXPECT_THAT((*rows)[2].bin_content_pct, ElementsAre(102.0, 97.0));
  EXPECT_THAT((*rows)[1].bin_particles, ElementsAre(1, 2));
  EXPECT_EQ((*rows)[1].mean_content_pct, 100.25);
  EXPECT_EQ((*rows)[2].cu_pct, 3.0);
  EXPECT_DOUBLE_EQ((*rows)[2].lacey_index, 0.6);
  auto names = ReadBinNames(fixture);
  ASSERT_TRUE(names.ok()) << names.status();
  EXPECT_THAT(*names, ElementsAre("x-y--top", "x-y--bottom"));
  auto m = ReadRunMetadata(fixture);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->name, "format v2 fixture");
  EXPECT_EQ(m->spec_json, "{\"name\": \"format v2 fixture\", \"blending\": {\"duration_s\": 1}}");
  EXPECT_EQ(m->software.version, "0.1.0 (bc95f7d)");
  EXPECT_EQ(m->software.build_type, "RelWithDebInfo");
  EXPECT_THAT(m->material_names, ElementsAre("api", "excipient"));
  ASSERT_EQ(m->components.size(), 2u);
  EXPECT_EQ(m->components[1].actual_mass_fraction_pct, 66.7);
  EXPECT_EQ(m->end_point.stable_index, 2);
  auto snap = ReadSnapshot(fixture, 0);
  ASSERT_TRUE(snap.ok()) << snap.status();
  EXPECT_EQ(snap->time_s, 0.5);
  EXPECT_THAT(snap->radii_m, ElementsAre(1e-3, 2e-3, 1.5e-3));
  EXPECT_EQ(snap->velocities_m_s[8], -1.0);
  EXPECT_THAT(snap->vessel_poses, IsEmpty());  // not in format 2
  EXPECT_THAT(snap->vessel_vertices_m, IsEmpty());
  auto vessel = ReadVessel(fixture);
  ASSERT_TRUE(vessel.ok()) << vessel.status();
  EXPECT_EQ(vessel->name, "tetra");
  EXPECT_EQ(vessel->vertices_m, Tetrahedron().vertices_m);
  EXPECT_EQ(vessel->triangles, Tetrahedron().triangles);
  EXPECT_THAT(vessel->part_names, IsEmpty());
  auto bins = ReadBinCylinders(fixture);
  ASSERT_TRUE(bins.ok()) << bins.status();
  ASSERT_EQ(bins->size(), 2u);
  EXPECT_EQ((*bins)[1].height_m, 0.02);
  auto measurements = ReadMeasurements(fixture);
  ASSERT_TRUE(measurements.ok()) << measurements.status();
  EXPECT_THAT(*measurements, IsEmpty());
  auto series = ReadNamedSeries(fixture);
  ASSERT_TRUE(series.ok()) << series.status();
  EXPECT_THAT(*series, IsEmpty());

  const std::string copy = TempPath("format_v2.h5");
  std::filesystem::copy_file(fixture, copy);
  EXPECT_EQ(ResultsWriter::Open(copy).status().code(), absl::StatusCode::kFailedPrecondition);
}

// libs/results/tests/data/format_v3.h5 was written by the format-3 writer
// (data/make_format_v3.cc gives how and with which values).
TEST_F(ResultsFile, ReadsAFileOfFormatVersion3) {
  const std::string fixture = std::string(BLENDSIM_RESULTS_TEST_DATA) + "/format_v3.h5";
  auto rows = ReadSeries(fixture);
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[1].time_s, 0.5);
  EXPECT_THAT((*rows)[1].bin_content_pct, ElementsAre(101.0, 98.0));
  auto m = ReadRunMetadata(fixture);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->name, "format v3 fixture");
  EXPECT_EQ(m->software.version, "0.1.0 (1906a61)");
  auto list = ListSnapshots(fixture);
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->size(), 2u);
  EXPECT_FALSE((*list)[1].has_ids);
  auto snap = ReadSnapshot(fixture, 1);
  ASSERT_TRUE(snap.ok()) << snap.status();
  EXPECT_EQ(snap->time_s, 0.500025);  // format 3 stored the engine's time
  EXPECT_EQ(snap->engine_time_s, 0.500025);
  EXPECT_THAT(snap->ids, IsEmpty());
  EXPECT_THAT(snap->angular_velocities_rad_s, IsEmpty());
  ASSERT_EQ(snap->vessel_poses.size(), 2u);
  EXPECT_EQ(snap->vessel_poses[1].rotation[5], -1.0);
  ASSERT_EQ(snap->vessel_vertices_m.size(), 18u);
  EXPECT_EQ(snap->vessel_vertices_m[3 * 4 + 2], 0.1);  // (0.1, 0.1, 0) turned to (0.1, 0, 0.1)
  auto vessel = ReadVessel(fixture);
  ASSERT_TRUE(vessel.ok()) << vessel.status();
  EXPECT_THAT(vessel->part_names, ElementsAre("shell", "lid"));
  auto measurements = ReadMeasurements(fixture);
  ASSERT_TRUE(measurements.ok()) << measurements.status();
  ASSERT_EQ(measurements->size(), 1u);
  EXPECT_EQ((*measurements)[0].mean, 38.5);
  EXPECT_THAT((*measurements)[0].sample_times_s, ElementsAre(0.25, 0.5));
  auto series = ReadNamedSeries(fixture);
  ASSERT_TRUE(series.ok()) << series.status();
  ASSERT_EQ(series->size(), 1u);
  EXPECT_EQ((*series)[0].columns[1].units, "deg");
}

// A job running under the format-3 writer resumes under this one: Open() upgrades the file in
// place, the old snapshots keep their times, and the new ones carry ids and nominal times.
TEST_F(ResultsFile, OpenUpgradesAFileOfFormatVersion3) {
  const std::string copy = TempPath("format_v3.h5");
  std::filesystem::copy_file(std::string(BLENDSIM_RESULTS_TEST_DATA) + "/format_v3.h5", copy);
  {
    auto w = ResultsWriter::Open(copy);
    ASSERT_TRUE(w.ok()) << w.status();
    ASSERT_TRUE((*w)->KeepFirst(2, 2).ok());
    SnapshotData s = MakeSnapshot(1.0, 3);
    const std::vector<int64_t> ids = {7, 3, 11};
    const std::vector<double> omega = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    SnapshotView view = s.View();
    view.ids = ids;
    view.angular_velocities_rad_s = omega;
    view.engine_time_s = 1.0000125;
    view.vessel_poses = {};
    ASSERT_TRUE((*w)->AppendSnapshot(view).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  const hid_t file = H5Fopen(copy.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t attr = H5Aopen(file, "format_version", H5P_DEFAULT);
  int32_t version = 0;
  EXPECT_GE(H5Aread(attr, H5T_NATIVE_INT32, &version), 0);
  H5Aclose(attr);
  H5Fclose(file);
  EXPECT_EQ(version, kFormatVersion);
  auto old = ReadSnapshot(copy, 1);
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_EQ(old->time_s, 0.500025);
  EXPECT_EQ(old->engine_time_s, 0.500025);
  auto added = ReadSnapshot(copy, 2);
  ASSERT_TRUE(added.ok()) << added.status();
  EXPECT_EQ(added->time_s, 1.0);
  EXPECT_EQ(added->engine_time_s, 1.0000125);
  EXPECT_THAT(added->ids, ElementsAre(7, 3, 11));
  EXPECT_EQ(added->angular_velocities_rad_s[5], 6.0);
  auto measurements = ReadMeasurements(copy);
  ASSERT_TRUE(measurements.ok()) << measurements.status();
  EXPECT_EQ(measurements->size(), 1u);
}

TEST_F(ResultsFile, SnapshotIdsAndAngularVelocitiesRoundTripAndAreCheckedAndDrawn) {
  const std::string path = TempPath("ids.h5");
  auto w = ResultsWriter::Create(path, WriterOptions{});
  ASSERT_TRUE(w.ok());
  SnapshotData s = MakeSnapshot(0.25, 2);
  const std::vector<int64_t> ids = {5, 9};
  const std::vector<double> omega = {0.5, -1, 2, 3, 4, -5};
  SnapshotView view = s.View();
  view.ids = ids;
  EXPECT_EQ((*w)->AppendSnapshot(view).code(), absl::StatusCode::kInvalidArgument);  // no omega
  view.angular_velocities_rad_s = omega;
  ASSERT_TRUE((*w)->AppendSnapshot(view).ok());
  ASSERT_TRUE((*w)->AppendSnapshot(s.View()).ok());  // neither: allowed
  ASSERT_TRUE((*w)->Close().ok());
  auto first = ReadSnapshot(path, 0);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_THAT(first->ids, ElementsAre(5, 9));
  EXPECT_EQ(first->angular_velocities_rad_s, omega);
  EXPECT_EQ(first->engine_time_s, 0.25);  // unset: the nominal time
  auto second = ReadSnapshot(path, 1);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_THAT(second->ids, IsEmpty());
  std::ifstream xdmf(TempPath("ids.xdmf"));
  const std::string text((std::istreambuf_iterator<char>(xdmf)), std::istreambuf_iterator<char>());
  const size_t at = text.find("Name=\"angular_velocity_rad_s\"");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_EQ(text.find("Name=\"angular_velocity_rad_s\"", at + 1), std::string::npos);
  EXPECT_NE(text.find("ids.h5:/snapshots/000000/ids"), std::string::npos);
}

}  // namespace
}  // namespace blendsim::results
