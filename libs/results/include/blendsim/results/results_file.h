// The HDF5 results file of a job (layout: docs/results.md). The writer knows the file
// layout, not DEM: it takes spans and plain structs. One file per job; an XDMF file beside it
// (same stem, `.xdmf`) lets ParaView open the particle snapshots.
//
// Units: SI throughout, the unit in every dataset name (`time_s`, `positions_m`) and in each
// dataset's `units` attribute (UDUNITS spelling: "m", "m/s", "%", "1" for a dimensionless
// number or a count, "" for text).
// Thread safety: a ResultsWriter is not thread-safe; the HDF5 library used is the serial one,
// so callers must not use two writers/readers from different threads at the same time.
#ifndef BLENDSIM_RESULTS_RESULTS_FILE_H_
#define BLENDSIM_RESULTS_RESULTS_FILE_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace blendsim::results {

// Format version written to the root attribute `format_version`; readers refuse newer files
// and read every older one (version 1: no units, spec, software, vessel or bins; fixed-length
// strings; version 2: no measurements, named series, vessel parts or vessel poses, and an
// empty blend series in every file; version 3: a snapshot's time_s is the engine's time, and
// it has no engine_time_s, particle ids or angular velocities). docs/results.md gives the
// layout of each version. Open() upgrades a version-3 file to version 4 in place.
inline constexpr int kFormatVersion = 4;

// Composition the job actually used after coarse-graining (one row per component).
struct ComponentRecord {
  std::string material;
  double scale_factor = 1.0;
  int64_t particles = 0;
  double requested_mass_fraction_pct = 0.0;
  double actual_mass_fraction_pct = 0.0;
};

// Blend end-point as found by the analysis (indices are series indices, -1 = none).
struct EndPointRecord {
  bool reached = false;
  int32_t first_index = -1;
  int32_t stable_index = -1;
  double first_time_s = 0.0;
  double stable_time_s = 0.0;
};

// The software that wrote a file; empty strings in a format-1 file.
struct SoftwareRecord {
  std::string version;     // "0.1.0 (v0.1.0-12-g12a43d6)": project version and git describe
  std::string compiler;    // "GNU 13.2.0"
  std::string build_type;  // CMake build type, "RelWithDebInfo"
};

// Run metadata, stored under /run. May be written more than once (e.g. again at the end with
// the end-point and warnings); each write replaces the previous one.
struct RunMetadata {
  std::string name;
  int64_t particle_count = 0;
  double time_step_s = 0.0;
  double vessel_volume_m3 = 0.0;
  double fill_mass_kg = 0.0;
  std::vector<std::string> material_names;  // index = snapshot `material_index`
  std::vector<ComponentRecord> components;
  std::vector<std::string> warnings;
  EndPointRecord end_point;
  std::string spec_json;  // the job spec as submitted, JSON text; empty in a format-1 file
  SoftwareRecord software;
};

// The vessel the particles move in, in its own frame (the world frame while it is at rest).
// It has one or more parts (a simulation job's mesh walls), each a rigid body with its own pose
// per snapshot (VesselPose); the bins are fixed in part 0's frame.
struct VesselRecord {
  std::string name;                // preset or kind name
  std::vector<double> vertices_m;  // V x 3, row-major
  std::vector<int32_t> triangles;  // T x 3 indices into the vertices, outward oriented
  std::array<double, 3> axis_point_m = {};
  std::array<double, 3> axis_direction = {};  // unit vector of the rotation axis
  double volume_m3 = 0.0;
  // Empty: one part, named `name`. Else the parts' names, and per triangle its part's index
  // (triangle_part, T entries). A format-1/2 file reads back as one part.
  std::vector<std::string> part_names = {};
  std::vector<int32_t> triangle_part = {};
};

// Rigid pose of a vessel part at a snapshot: world = rotation * body + translation_m.
struct VesselPose {
  std::array<double, 9> rotation = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  std::array<double, 3> translation_m = {};
  // The rotation's angle about the part's rotation axis (right-hand rule), in (-pi, pi] [rad].
  double angle_rad = 0.0;
};

// A measured quantity of a job (RunReport.measurements of a bulk test), /measurements/<name>.
struct MeasurementRecord {
  std::string name;   // "dynamic_angle_of_repose"
  std::string units;  // "deg"
  std::string description;
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation of the samples
  std::vector<double> samples = {};
  std::vector<double> sample_times_s = {};  // empty, or when each sample was taken [s]
};

// A kind-specific series (the drum angle per sample, the FT4 trace), /kind_series/<name>: a
// table of columns of equal length, each with its unit, in the order given.
struct SeriesColumn {
  std::string name;   // "time_s"
  std::string units;  // "s"
  std::vector<double> values = {};
};
struct NamedSeries {
  std::string name;  // "drum_angle"
  std::string description;
  std::vector<SeriesColumn> columns = {};
};

// A sampling bin: a cylinder fixed in the vessel frame; a particle whose centre lies in it
// belongs to the bin.
struct BinCylinder {
  std::array<double, 3> center_m = {};
  std::array<double, 3> axis_direction = {};  // unit vector
  double radius_m = 0.0;
  double height_m = 0.0;
};

// One save interval T_i of the content/CU series. bin_content_pct and bin_particles have
// exactly n_bins entries (n_bins fixed when the file is created). Non-finite values (an empty
// bin's content) are stored as NaN.
struct SeriesRow {
  int32_t index = 0;    // i of T_i, from 0 at rotation start
  double time_s = 0.0;  // blending time since rotation start [s]
  std::vector<double> bin_content_pct;
  std::vector<int32_t> bin_particles;
  double mean_content_pct = 0.0;
  double cu_pct = 0.0;        // RSD of bin contents [%]
  double lacey_index = 0.0;   // whole bed, 0 segregated .. 1 random
  double grid_rsd_pct = 0.0;  // RSD of API fraction over occupied grid cells [%]
};

// Non-owning view of one particle snapshot. positions_m, velocities_m_s and
// angular_velocities_rad_s are N x 3, row-major (x0 y0 z0 x1 ...): size 3N; radii_m,
// material_index and ids size N. ids and angular_velocities_rad_s may be empty (not stored).
// vessel_poses: empty (every part at rest) or one pose per vessel part, in a file with a
// vessel. time_s is the snapshot's nominal time (the k-th snapshot interval, the time of the
// series row it belongs to); engine_time_s the engine's time of the state, less than a time
// step after it (unset: equal to time_s).
struct SnapshotView {
  double time_s = 0.0;
  std::span<const double> positions_m;
  std::span<const double> radii_m;
  std::span<const int32_t> material_index;
  std::span<const double> velocities_m_s;
  std::span<const VesselPose> vessel_poses = {};
  std::span<const int64_t> ids = {};  // stable for a particle's lifetime (engine id)
  std::span<const double> angular_velocities_rad_s = {};
  std::optional<double> engine_time_s = {};
};

// An owning snapshot as read back.
struct Snapshot {
  int32_t index = 0;           // NNNNNN in /snapshots/NNNNNN
  double time_s = 0.0;         // nominal (format 4); the engine's time in a format-1..3 snapshot
  double engine_time_s = 0.0;  // the engine's time of the state; = time_s before format 4
  std::vector<double> positions_m;  // 3N, row-major
  std::vector<double> radii_m;
  std::vector<int32_t> material_index;
  std::vector<double> velocities_m_s;  // 3N, row-major
  // Format 4, when the writer gave them; empty otherwise.
  std::vector<int64_t> ids;
  std::vector<double> angular_velocities_rad_s;  // 3N, row-major
  // In a format-3 file with a vessel: each part's pose, and the vessel's vertices in those
  // poses (3V, row-major, world frame); empty otherwise.
  std::vector<VesselPose> vessel_poses;
  std::vector<double> vessel_vertices_m;
};

// What the XDMF writer needs to know about a snapshot.
struct SnapshotInfo {
  int32_t index = 0;
  double time_s = 0.0;
  int64_t particles = 0;
  std::string group;           // HDF5 path, "/snapshots/000003"
  bool has_ids = false;        // the group holds `ids` and `angular_velocities_rad_s`
  double engine_time_s = 0.0;  // = time_s before format 4
};

struct WriterOptions {
  // Whether the file has the blend series /series (a blending job); false: none, and
  // AppendSeriesRow refuses.
  bool blend_series = true;
  // Bin count of every series row, >= 0 (0: a job without sampling bins).
  int n_bins = 0;
  std::vector<std::string> bin_names = {};  // empty or n_bins names, stored in /series/bin_names
  // Empty or n_bins cylinders in the order of bin_names, stored in /bins (and drawn in XDMF).
  std::vector<BinCylinder> bin_cylinders = {};
  // Stored in /vessel (and drawn in XDMF) unless it has no triangles.
  VesselRecord vessel = {};
  // Rows per chunk of the extendible series datasets, >= 1.
  int series_chunk_rows = 64;
  // gzip level 0..9 for snapshot datasets; 0 = uncompressed (fastest, ParaView reads both).
  int deflate_level = 0;
};

// Writes one results file. Create() truncates; Open() appends to an existing file written by
// this class (e.g. after resuming from a checkpoint): of format 4, or of format 3, which it
// upgrades to 4 in place; older formats are refused (FailedPrecondition). Every mutating call
// leaves the file in a readable state after Flush(); the XDMF file is rewritten by Flush() and
// Close().
class ResultsWriter {
 public:
  static absl::StatusOr<std::unique_ptr<ResultsWriter>> Create(const std::string& h5_path,
                                                               const WriterOptions& options);
  static absl::StatusOr<std::unique_ptr<ResultsWriter>> Open(const std::string& h5_path);

  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;
  // Closes the file if Close() was not called (errors are then lost: call Close()).
  ~ResultsWriter();

  absl::Status WriteRunMetadata(const RunMetadata& metadata);

  // Appends one row. InvalidArgument when the per-bin vectors do not have n_bins entries.
  absl::Status AppendSeriesRow(const SeriesRow& row);

  // Appends /snapshots/NNNNNN with NNNNNN = the number of snapshots already in the file, with
  // the vessel's and the bins' vertices in the snapshot's vessel poses when the file has them.
  // InvalidArgument when the span sizes disagree (3N, N, N, 3N; 0 or one pose per part; ids
  // 0 or N; angular velocities 0 or 3N, given with the ids).
  absl::Status AppendSnapshot(const SnapshotView& snapshot);

  // Replaces /measurements with these, in this order. InvalidArgument for an empty or repeated
  // name, or sample_times_s neither empty nor one per sample.
  absl::Status WriteMeasurements(std::span<const MeasurementRecord> measurements);
  // Writes /kind_series/<series.name>, replacing one of that name. InvalidArgument for an
  // empty or repeated name, or columns of different lengths.
  absl::Status WriteNamedSeries(const NamedSeries& series);

  // Keeps the first `series_rows` series rows and the first `snapshots` snapshots (by index)
  // and drops the rest: resuming from a checkpoint that had written that many. Counts, not
  // times, because a snapshot's nominal time can precede the checkpoint it was written after.
  absl::Status KeepFirst(int64_t series_rows, int32_t snapshots);

  // Flushes HDF5 buffers and rewrites the XDMF file.
  absl::Status Flush();
  // Flush() and close. Further calls return FailedPrecondition.
  absl::Status Close();

  const std::string& h5_path() const { return h5_path_; }
  // `<h5 path without extension>.xdmf`.
  const std::string& xdmf_path() const { return xdmf_path_; }
  int n_bins() const { return n_bins_; }
  // What BuildXdmf draws besides the snapshots.
  int64_t vessel_vertices() const { return vessel_vertices_; }
  int64_t vessel_triangles() const { return vessel_triangles_; }
  int64_t bin_surface_vertices() const { return bin_surface_vertices_; }
  int64_t bin_surface_triangles() const { return bin_surface_triangles_; }
  int vessel_parts() const { return vessel_parts_; }  // 0: no vessel
  bool blend_series() const { return blend_series_; }
  int64_t series_rows() const { return series_rows_; }
  const std::vector<SnapshotInfo>& snapshots() const { return snapshots_; }

 private:
  ResultsWriter() = default;
  absl::Status CreateLayout(const WriterOptions& options);
  absl::Status WriteVessel(const VesselRecord& vessel);
  // Keeps the vessel's rest geometry for the snapshots' posed vertices.
  absl::Status SetVesselGeometry(std::vector<double> vertices_m,
                                 const std::vector<int32_t>& triangles,
                                 std::vector<int32_t> triangle_part, int parts);
  absl::Status WriteBins(const std::vector<std::string>& names,
                         const std::vector<BinCylinder>& bins);
  absl::Status LoadLayout();
  absl::Status UpgradeFromVersion3();

  std::string h5_path_;
  std::string xdmf_path_;
  int64_t file_ = -1;  // hid_t, kept as int64_t to keep HDF5 headers out of this one
  bool blend_series_ = true;
  int n_bins_ = 0;
  int deflate_level_ = 0;
  int vessel_parts_ = 0;
  // Rest geometry the snapshots' posed vertices are made of.
  std::vector<double> vessel_rest_vertices_m_;
  std::vector<int32_t> vessel_part_of_triangle_;
  std::vector<int32_t> vessel_part_of_vertex_;
  std::vector<double> bin_surface_rest_vertices_m_;
  int64_t series_rows_ = 0;
  int64_t vessel_vertices_ = 0;
  int64_t vessel_triangles_ = 0;
  int64_t bin_surface_vertices_ = 0;
  int64_t bin_surface_triangles_ = 0;
  std::vector<SnapshotInfo> snapshots_;
};

// Readers: each opens the file read-only, reads, and closes it.
absl::StatusOr<RunMetadata> ReadRunMetadata(const std::string& h5_path);
// Both empty for a file without a blend series (a bulk-test or simulation job, format 3).
absl::StatusOr<std::vector<std::string>> ReadBinNames(const std::string& h5_path);
absl::StatusOr<std::vector<SeriesRow>> ReadSeries(const std::string& h5_path);
// In the order written; empty for a file without them (a blending job, format 1 or 2).
absl::StatusOr<std::vector<MeasurementRecord>> ReadMeasurements(const std::string& h5_path);
absl::StatusOr<std::vector<NamedSeries>> ReadNamedSeries(const std::string& h5_path);
absl::StatusOr<std::vector<SnapshotInfo>> ListSnapshots(const std::string& h5_path);
// NotFound when /snapshots/NNNNNN does not exist.
absl::StatusOr<Snapshot> ReadSnapshot(const std::string& h5_path, int32_t index);
// NotFound when the file holds no vessel (a job without one, or a format-1 file).
absl::StatusOr<VesselRecord> ReadVessel(const std::string& h5_path);
// The bins' cylinders in the order of ReadBinNames; empty when the file holds none (a job
// without bins, or a format-1 file).
absl::StatusOr<std::vector<BinCylinder>> ReadBinCylinders(const std::string& h5_path);
// `segments` facets around each bin's cylinder (>= 3), closed by flat caps: vertices (3 per
// vertex, row-major), outward-oriented triangles and, per triangle, its bin's index. The
// surface drawn for the bins in XDMF (/bins/surface_*).
struct BinSurface {
  std::vector<double> vertices_m;
  std::vector<int32_t> triangles;
  std::vector<int32_t> bin_index;
};
BinSurface TessellateBins(std::span<const BinCylinder> bins, int segments);

// What the XDMF file draws: the snapshots, and the vessel's and the bins' surfaces when the
// counts are > 0.
struct XdmfContents {
  std::span<const SnapshotInfo> snapshots = {};
  int64_t vessel_vertices = 0;
  int64_t vessel_triangles = 0;
  int64_t bin_surface_vertices = 0;
  int64_t bin_surface_triangles = 0;
  // The snapshots hold the vessel's and the bins' posed vertices (format 3), and the vessel
  // has /vessel/triangle_part.
  bool posed = false;
};

// The XDMF 3 text: a temporal collection "particles" of Polyvertex grids whose DataItems
// reference `h5_file_name:/snapshots/NNNNNN/<dataset>`, and the Triangle grids "vessel"
// (/vessel, cell attribute part) and "bins" (/bins/surface_*, cell attribute bin_index): with
// `posed` and snapshots, temporal collections with each snapshot's posed vertices
// (/snapshots/NNNNNN/vessel_vertices_m, bin_surface_vertices_m); else static, at rest.
// h5_file_name as written, normally the bare file name, since the XDMF file lies beside the
// HDF5 file.
std::string BuildXdmf(const std::string& h5_file_name, const XdmfContents& contents);

}  // namespace blendsim::results

#endif  // BLENDSIM_RESULTS_RESULTS_FILE_H_
