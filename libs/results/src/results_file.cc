#include "blendsim/results/results_file.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "blendsim/common/status_macros.h"

namespace blendsim::results {
namespace {

constexpr char kFormatName[] = "blendsim-results";
constexpr int kBinSurfaceSegments = 24;  // facets around each bin's cylinder in /bins/surface_*
constexpr hsize_t kUnlimited = H5S_UNLIMITED;

// Owns one HDF5 identifier; the close function matches its kind.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Hid(Hid&& other) noexcept : id_(std::exchange(other.id_, -1)), closer_(other.closer_) {}
  Hid& operator=(Hid&& other) noexcept {
    if (this != &other) {
      Reset();
      id_ = std::exchange(other.id_, -1);
      closer_ = other.closer_;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() { Reset(); }
  void Reset() {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

absl::Status H5Error(absl::string_view what, absl::string_view path) {
  return absl::InternalError(absl::StrCat("HDF5: ", what, " failed for '", path, "'"));
}

absl::StatusOr<Hid> OpenGroup(hid_t loc, const std::string& path) {
  if (H5Lexists(loc, path.c_str(), H5P_DEFAULT) <= 0) {
    return absl::NotFoundError(absl::StrCat("HDF5: no group '", path, "'"));
  }
  Hid g(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) return H5Error("H5Gopen", path);
  return g;
}

absl::StatusOr<Hid> CreateGroup(hid_t loc, const std::string& path) {
  Hid g(H5Gcreate2(loc, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.ok()) return H5Error("H5Gcreate", path);
  return g;
}

// A group whose links keep their creation order (h5py and the readers list them in it).
absl::StatusOr<Hid> CreateOrderedGroup(hid_t loc, const std::string& path) {
  Hid gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  Hid g(H5Gcreate2(loc, path.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) return H5Error("H5Gcreate", path);
  return g;
}

// The names of a group's links: in creation order where the group keeps it, else by name.
absl::StatusOr<std::vector<std::string>> LinkNames(hid_t group, const std::string& path) {
  Hid gcpl(H5Gget_create_plist(group), H5Pclose);
  unsigned order = 0;
  if (!gcpl.ok() || H5Pget_link_creation_order(gcpl.get(), &order) < 0) {
    return H5Error("H5Pget_link_creation_order", path);
  }
  const H5_index_t index = (order & H5P_CRT_ORDER_INDEXED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) return H5Error("H5Gget_info", path);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size =
        H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) return H5Error("H5Lget_name_by_idx", path);
    std::vector<char> name(static_cast<size_t>(size) + 1, '\0');
    H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    names.emplace_back(name.data());
  }
  return names;
}

bool Exists(hid_t loc, const std::string& path) {
  return H5Lexists(loc, path.c_str(), H5P_DEFAULT) > 0;
}

absl::Status DeleteIfExists(hid_t loc, const std::string& path) {
  if (Exists(loc, path) && H5Ldelete(loc, path.c_str(), H5P_DEFAULT) < 0) {
    return H5Error("H5Ldelete", path);
  }
  return absl::OkStatus();
}

// A name usable as one HDF5 link: not empty, no '/', not "." or "..".
absl::Status CheckLinkName(const std::string& name, absl::string_view what) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " name '", name, "' must be non-empty without '/'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<Hid> OpenDataset(hid_t loc, const std::string& path) {
  if (H5Lexists(loc, path.c_str(), H5P_DEFAULT) <= 0) {
    return absl::NotFoundError(absl::StrCat("HDF5: no dataset '", path, "'"));
  }
  Hid d(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.ok()) return H5Error("H5Dopen", path);
  return d;
}

absl::StatusOr<std::vector<hsize_t>> DatasetDims(hid_t dset) {
  Hid space(H5Dget_space(dset), H5Sclose);
  if (!space.ok()) return absl::InternalError("HDF5: H5Dget_space failed");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) return absl::InternalError("HDF5: H5Sget_simple_extent_ndims failed");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

// ---- attributes ----

template <typename T>
hid_t NativeType();
template <>
hid_t NativeType<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t NativeType<int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t NativeType<int64_t>() {
  return H5T_NATIVE_INT64;
}

template <typename T>
absl::Status WriteScalarAttr(hid_t loc, const char* name, T value) {
  if (H5Aexists(loc, name) > 0) H5Adelete(loc, name);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(loc, name, NativeType<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), NativeType<T>(), &value) < 0) {
    return H5Error("write attribute", name);
  }
  return absl::OkStatus();
}

template <typename T>
absl::StatusOr<T> ReadScalarAttr(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) <= 0) {
    return absl::NotFoundError(absl::StrCat("HDF5: no attribute '", name, "'"));
  }
  Hid attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  T value{};
  if (!attr.ok() || H5Aread(attr.get(), NativeType<T>(), &value) < 0) {
    return H5Error("read attribute", name);
  }
  return value;
}

// Fixed-length, NUL-terminated string type of `size` bytes (size >= 1).
Hid StringType(size_t size) {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<size_t>(size, 1));
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

// Variable-length UTF-8 string type (what h5py reads as str).
Hid VlenStringType() {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

// The memory type to read strings of `file_type` into: HDF5 converts no string between
// character sets, so it takes the file's (a file written elsewhere may say ASCII).
Hid MemoryStringType(hid_t file_type) {
  Hid type =
      H5Tis_variable_str(file_type) > 0 ? VlenStringType() : StringType(H5Tget_size(file_type));
  H5Tset_cset(type.get(), H5Tget_cset(file_type));
  return type;
}

// The root attribute `format` stays fixed-length in every version, so that a reader of any
// version recognises the file before it looks at format_version.
absl::Status WriteFixedStringAttr(hid_t loc, const char* name, const std::string& value) {
  if (H5Aexists(loc, name) > 0) H5Adelete(loc, name);
  Hid type = StringType(value.size() + 1);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), type.get(), value.c_str()) < 0) {
    return H5Error("write attribute", name);
  }
  return absl::OkStatus();
}

absl::Status WriteStringAttr(hid_t loc, const char* name, const std::string& value) {
  if (H5Aexists(loc, name) > 0) H5Adelete(loc, name);
  Hid type = VlenStringType();
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* data = value.c_str();
  if (!attr.ok() || H5Awrite(attr.get(), type.get(), &data) < 0) {
    return H5Error("write attribute", name);
  }
  return absl::OkStatus();
}

// Reads a scalar string attribute, fixed-length (format 1) or variable-length.
absl::StatusOr<std::string> ReadStringAttr(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) <= 0) {
    return absl::NotFoundError(absl::StrCat("HDF5: no attribute '", name, "'"));
  }
  Hid attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  if (!type.ok() || H5Tget_class(type.get()) != H5T_STRING) {
    return absl::DataLossError(absl::StrCat("HDF5: attribute '", name, "' is not a string"));
  }
  Hid mem = MemoryStringType(type.get());
  if (H5Tis_variable_str(type.get()) > 0) {
    char* data = nullptr;
    if (H5Aread(attr.get(), mem.get(), &data) < 0) return H5Error("read attribute", name);
    std::string out = data != nullptr ? std::string(data) : std::string();
    H5free_memory(data);
    return out;
  }
  const size_t size = H5Tget_size(type.get());
  std::string buffer(size, '\0');
  if (H5Aread(attr.get(), mem.get(), buffer.data()) < 0) return H5Error("read attribute", name);
  buffer.resize(std::strlen(buffer.c_str()));
  return buffer;
}

// ---- datasets ----

// Every dataset carries its unit (header comment: UDUNITS spelling, "" for text).
absl::Status WriteUnits(hid_t dset, const std::string& path, const char* units) {
  absl::Status status = WriteStringAttr(dset, "units", units);
  if (!status.ok()) return H5Error("write units of", path);
  return absl::OkStatus();
}

// A 1-D dataset of variable-length strings (units "").
absl::Status WriteStringDataset(hid_t loc, const std::string& path,
                                const std::vector<std::string>& values) {
  std::vector<const char*> data;
  for (const std::string& v : values) data.push_back(v.c_str());
  Hid type = VlenStringType();
  const hsize_t dims[1] = {values.size()};
  Hid space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  Hid dset(
      H5Dcreate2(loc, path.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!dset.ok()) return H5Error("H5Dcreate", path);
  if (!values.empty() &&
      H5Dwrite(dset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0) {
    return H5Error("H5Dwrite", path);
  }
  return WriteUnits(dset.get(), path, "");
}

// A scalar dataset holding one variable-length string (units "").
absl::Status WriteTextDataset(hid_t loc, const std::string& path, const std::string& text) {
  Hid type = VlenStringType();
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid dset(
      H5Dcreate2(loc, path.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!dset.ok()) return H5Error("H5Dcreate", path);
  const char* data = text.c_str();
  if (H5Dwrite(dset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &data) < 0) {
    return H5Error("H5Dwrite", path);
  }
  return WriteUnits(dset.get(), path, "");
}

absl::StatusOr<std::string> ReadTextDataset(hid_t loc, const std::string& path) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid dset, OpenDataset(loc, path));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<hsize_t> dims, DatasetDims(dset.get()));
  Hid type(H5Dget_type(dset.get()), H5Tclose);
  if (!dims.empty() || H5Tget_class(type.get()) != H5T_STRING ||
      H5Tis_variable_str(type.get()) <= 0) {
    return absl::DataLossError(
        absl::StrCat("HDF5: '", path, "' is not a scalar variable-length string"));
  }
  Hid mem = MemoryStringType(type.get());
  char* data = nullptr;
  if (H5Dread(dset.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &data) < 0) {
    return H5Error("H5Dread", path);
  }
  std::string out = data != nullptr ? std::string(data) : std::string();
  H5free_memory(data);
  return out;
}

// A 1-D string dataset, fixed-length (format 1) or variable-length.
absl::StatusOr<std::vector<std::string>> ReadStringDataset(hid_t loc, const std::string& path) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid dset, OpenDataset(loc, path));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<hsize_t> dims, DatasetDims(dset.get()));
  if (dims.size() != 1) return absl::DataLossError(absl::StrCat("HDF5: '", path, "' not 1-D"));
  Hid type(H5Dget_type(dset.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) {
    return absl::DataLossError(absl::StrCat("HDF5: '", path, "' is not a string dataset"));
  }
  std::vector<std::string> out(dims[0]);
  if (dims[0] == 0) return out;
  Hid mem = MemoryStringType(type.get());
  if (H5Tis_variable_str(type.get()) > 0) {
    std::vector<char*> data(dims[0], nullptr);
    if (H5Dread(dset.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0) {
      return H5Error("H5Dread", path);
    }
    for (size_t i = 0; i < dims[0]; ++i) {
      if (data[i] != nullptr) out[i] = data[i];
      H5free_memory(data[i]);
    }
    return out;
  }
  const size_t width = H5Tget_size(type.get());
  std::string buffer(dims[0] * width + 1, '\0');
  if (H5Dread(dset.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0) {
    return H5Error("H5Dread", path);
  }
  for (size_t i = 0; i < dims[0]; ++i) {
    const char* str = buffer.data() + i * width;
    out[i] = std::string(str, strnlen(str, width));
  }
  return out;
}

// A fixed-size dataset written in one go. dims.size() is the rank.
template <typename T>
absl::Status WriteDataset(hid_t loc, const std::string& path, const char* units,
                          std::vector<hsize_t> dims, std::span<const T> values, int deflate_level) {
  Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (deflate_level > 0 && !dims.empty() && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = std::min<hsize_t>(dims[0], 65536);
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(dcpl.get());
    H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate_level));
  }
  Hid dset(H5Dcreate2(loc, path.c_str(), NativeType<T>(), space.get(), H5P_DEFAULT, dcpl.get(),
                      H5P_DEFAULT),
           H5Dclose);
  if (!dset.ok()) return H5Error("H5Dcreate", path);
  if (!values.empty() &&
      H5Dwrite(dset.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    return H5Error("H5Dwrite", path);
  }
  return WriteUnits(dset.get(), path, units);
}

// Reads a whole dataset as T; `expected_rank` checked, dims returned through `dims`.
template <typename T>
absl::StatusOr<std::vector<T>> ReadDataset(hid_t loc, const std::string& path, int expected_rank,
                                           std::vector<hsize_t>* dims_out = nullptr) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid dset, OpenDataset(loc, path));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<hsize_t> dims, DatasetDims(dset.get()));
  if (static_cast<int>(dims.size()) != expected_rank) {
    return absl::DataLossError(
        absl::StrCat("HDF5: '", path, "' has rank ", dims.size(), ", expected ", expected_rank));
  }
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> values(n);
  if (n > 0 &&
      H5Dread(dset.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    return H5Error("H5Dread", path);
  }
  if (dims_out != nullptr) *dims_out = dims;
  return values;
}

// An extendible series dataset: [0] or [0, width], chunked along rows.
absl::Status CreateSeriesDataset(hid_t loc, const std::string& path, const char* units, hid_t type,
                                 int width, int chunk_rows) {
  const bool two_d = width >= 0;
  const int rank = two_d ? 2 : 1;
  hsize_t dims[2] = {0, two_d ? static_cast<hsize_t>(width) : 0};
  hsize_t maxdims[2] = {kUnlimited, kUnlimited};
  hsize_t chunk[2] = {static_cast<hsize_t>(chunk_rows),
                      two_d ? std::max<hsize_t>(static_cast<hsize_t>(width), 1) : 1};
  Hid space(H5Screate_simple(rank, dims, maxdims), H5Sclose);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(dcpl.get(), rank, chunk);
  Hid dset(H5Dcreate2(loc, path.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           H5Dclose);
  if (!dset.ok()) return H5Error("H5Dcreate", path);
  return WriteUnits(dset.get(), path, units);
}

// Writes `values` (width entries; width 0 = a 1-D dataset with one value) as row `row`,
// growing the dataset to row + 1 rows.
template <typename T>
absl::Status WriteSeriesRow(hid_t loc, const std::string& path, hsize_t row,
                            std::span<const T> values, bool two_d) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid dset, OpenDataset(loc, path));
  const int rank = two_d ? 2 : 1;
  hsize_t new_dims[2] = {row + 1, two_d ? values.size() : 0};
  if (H5Dset_extent(dset.get(), new_dims) < 0) return H5Error("H5Dset_extent", path);
  if (values.empty()) return absl::OkStatus();
  Hid file_space(H5Dget_space(dset.get()), H5Sclose);
  hsize_t start[2] = {row, 0};
  hsize_t count[2] = {1, two_d ? values.size() : 0};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Hid mem_space(H5Screate_simple(rank, count, nullptr), H5Sclose);
  if (H5Dwrite(dset.get(), NativeType<T>(), mem_space.get(), file_space.get(), H5P_DEFAULT,
               values.data()) < 0) {
    return H5Error("H5Dwrite", path);
  }
  return absl::OkStatus();
}

absl::Status ResizeRows(hid_t loc, const std::string& path, hsize_t rows) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid dset, OpenDataset(loc, path));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<hsize_t> dims, DatasetDims(dset.get()));
  dims[0] = rows;
  if (H5Dset_extent(dset.get(), dims.data()) < 0) return H5Error("H5Dset_extent", path);
  return absl::OkStatus();
}

constexpr const char* kScalarSeries[] = {"/series/time_s", "/series/mean_content_pct",
                                         "/series/cu_pct", "/series/lacey_index",
                                         "/series/grid_rsd_pct"};
constexpr const char* kScalarSeriesUnits[] = {"s", "%", "%", "1", "%"};

std::string SnapshotGroup(int32_t index) { return absl::StrFormat("/snapshots/%06d", index); }

absl::StatusOr<std::vector<SnapshotInfo>> ListSnapshotsIn(hid_t file) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, OpenGroup(file, "/snapshots"));
  H5G_info_t info;
  if (H5Gget_info(group.get(), &info) < 0) return H5Error("H5Gget_info", "/snapshots");
  std::vector<SnapshotInfo> out;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[64] = {0};
    if (H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof(name),
                           H5P_DEFAULT) < 0) {
      return H5Error("H5Lget_name_by_idx", "/snapshots");
    }
    SnapshotInfo s;
    s.group = absl::StrCat("/snapshots/", name);
    BLENDSIM_ASSIGN_OR_RETURN(Hid g, OpenGroup(file, s.group));
    BLENDSIM_ASSIGN_OR_RETURN(s.time_s, ReadScalarAttr<double>(g.get(), "time_s"));
    BLENDSIM_ASSIGN_OR_RETURN(s.index, ReadScalarAttr<int32_t>(g.get(), "index"));
    BLENDSIM_ASSIGN_OR_RETURN(Hid radii, OpenDataset(g.get(), "radii_m"));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<hsize_t> dims, DatasetDims(radii.get()));
    s.particles = dims.empty() ? 0 : static_cast<int64_t>(dims[0]);
    s.has_ids = Exists(g.get(), "ids");
    s.engine_time_s = s.time_s;
    if (H5Aexists(g.get(), "engine_time_s") > 0) {
      BLENDSIM_ASSIGN_OR_RETURN(s.engine_time_s, ReadScalarAttr<double>(g.get(), "engine_time_s"));
    }
    out.push_back(std::move(s));
  }
  std::sort(out.begin(), out.end(),
            [](const SnapshotInfo& a, const SnapshotInfo& b) { return a.index < b.index; });
  return out;
}

// The file's format_version, checked to be one this build reads.
absl::StatusOr<int32_t> CheckFormat(hid_t file, const std::string& path) {
  absl::StatusOr<std::string> format = ReadStringAttr(file, "format");
  if (!format.ok() || *format != kFormatName) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", path, "' is not a blendsim results file (root attribute format)"));
  }
  BLENDSIM_ASSIGN_OR_RETURN(int32_t version, ReadScalarAttr<int32_t>(file, "format_version"));
  if (version > kFormatVersion) {
    return absl::FailedPreconditionError(absl::StrCat("'", path, "' has format_version ", version,
                                                      "; this build reads up to ", kFormatVersion));
  }
  return version;
}

struct ReadOnlyFile {
  Hid file;
  int32_t version = 0;
  hid_t get() const { return file.get(); }
};

absl::StatusOr<ReadOnlyFile> OpenReadOnly(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    return absl::NotFoundError(absl::StrCat("results file '", path, "' does not exist"));
  }
  ReadOnlyFile f;
  f.file = Hid(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.file.ok()) return H5Error("H5Fopen", path);
  BLENDSIM_ASSIGN_OR_RETURN(f.version, CheckFormat(f.file.get(), path));
  return f;
}

// Rows of a 2-D dataset (0 when it does not exist).
absl::StatusOr<int64_t> RowsOf(hid_t file, const std::string& path) {
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) return 0;
  BLENDSIM_ASSIGN_OR_RETURN(Hid dset, OpenDataset(file, path));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<hsize_t> dims, DatasetDims(dset.get()));
  return dims.empty() ? 0 : static_cast<int64_t>(dims[0]);
}

absl::StatusOr<std::array<double, 3>> ReadVec3(hid_t loc, const std::string& path) {
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> v, ReadDataset<double>(loc, path, 1));
  if (v.size() != 3) return absl::DataLossError(absl::StrCat("HDF5: '", path, "' is not 3 long"));
  return std::array<double, 3>{v[0], v[1], v[2]};
}

// `rest` (3V, row-major) moved by the pose of each vertex's part (part_of_vertex: V entries,
// or empty for part 0 throughout): R x + t.
std::vector<double> Posed(std::span<const double> rest, std::span<const int32_t> part_of_vertex,
                          std::span<const VesselPose> poses) {
  std::vector<double> out(rest.size());
  for (size_t v = 0; 3 * v < rest.size(); ++v) {
    const VesselPose& p = poses[part_of_vertex.empty() ? 0 : part_of_vertex[v]];
    for (int i = 0; i < 3; ++i) {
      out[3 * v + i] = p.rotation[3 * i] * rest[3 * v] + p.rotation[3 * i + 1] * rest[3 * v + 1] +
                       p.rotation[3 * i + 2] * rest[3 * v + 2] + p.translation_m[i];
    }
  }
  return out;
}

// Each vertex's part from the triangles using it (a vertex no triangle uses: part 0).
absl::StatusOr<std::vector<int32_t>> PartOfVertex(size_t vertices,
                                                  std::span<const int32_t> triangles,
                                                  std::span<const int32_t> triangle_part) {
  std::vector<int32_t> part(vertices, -1);
  for (size_t t = 0; t < triangle_part.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      int32_t& p = part[triangles[3 * t + c]];
      if (p >= 0 && p != triangle_part[t]) {
        return absl::InvalidArgumentError(absl::StrCat("vessel vertex ", triangles[3 * t + c],
                                                       " belongs to parts ", p, " and ",
                                                       triangle_part[t]));
      }
      p = triangle_part[t];
    }
  }
  for (int32_t& p : part) p = std::max(p, 0);
  return part;
}

std::string XdmfPathFor(const std::string& h5_path) {
  std::filesystem::path p(h5_path);
  p.replace_extension(".xdmf");
  return p.string();
}

}  // namespace

// ---- ResultsWriter ----

absl::StatusOr<std::unique_ptr<ResultsWriter>> ResultsWriter::Create(const std::string& h5_path,
                                                                     const WriterOptions& options) {
  if (options.n_bins < 0) {
    return absl::InvalidArgumentError(absl::StrCat("n_bins must be >= 0, got ", options.n_bins));
  }
  if (!options.bin_names.empty() && static_cast<int>(options.bin_names.size()) != options.n_bins) {
    return absl::InvalidArgumentError(absl::StrCat("bin_names has ", options.bin_names.size(),
                                                   " names for ", options.n_bins, " bins"));
  }
  if (!options.bin_cylinders.empty() &&
      static_cast<int>(options.bin_cylinders.size()) != options.n_bins) {
    return absl::InvalidArgumentError(absl::StrCat("bin_cylinders has ",
                                                   options.bin_cylinders.size(), " cylinders for ",
                                                   options.n_bins, " bins"));
  }
  for (size_t b = 0; b < options.bin_cylinders.size(); ++b) {
    const BinCylinder& c = options.bin_cylinders[b];
    if (!(c.radius_m > 0) || !(c.height_m > 0)) {
      return absl::InvalidArgumentError(absl::StrCat("bin_cylinders[", b,
                                                     "] needs radius_m and height_m > 0, got ",
                                                     c.radius_m, " and ", c.height_m));
    }
  }
  const VesselRecord& vessel = options.vessel;
  if (vessel.vertices_m.size() % 3 != 0 || vessel.triangles.size() % 3 != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("vessel has ", vessel.vertices_m.size(), " vertex coordinates and ",
                     vessel.triangles.size(), " triangle indices; both must be multiples of 3"));
  }
  const int64_t vertices = static_cast<int64_t>(vessel.vertices_m.size() / 3);
  for (int32_t v : vessel.triangles) {
    if (v < 0 || v >= vertices) {
      return absl::InvalidArgumentError(
          absl::StrCat("vessel triangle index ", v, " is outside [0, ", vertices, ")"));
    }
  }
  const size_t parts = vessel.part_names.size();
  if (parts == 0 ? !vessel.triangle_part.empty()
                 : vessel.triangle_part.size() != vessel.triangles.size() / 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("vessel triangle_part has ", vessel.triangle_part.size(), " entries for ",
                     vessel.triangles.size() / 3, " triangles and ", parts, " part names"));
  }
  for (int32_t p : vessel.triangle_part) {
    if (p < 0 || static_cast<size_t>(p) >= parts) {
      return absl::InvalidArgumentError(
          absl::StrCat("vessel triangle_part ", p, " is outside [0, ", parts, ")"));
    }
  }
  BLENDSIM_RETURN_IF_ERROR(
      PartOfVertex(static_cast<size_t>(vertices), vessel.triangles, vessel.triangle_part).status());
  if (options.series_chunk_rows < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("series_chunk_rows must be >= 1, got ", options.series_chunk_rows));
  }
  if (options.deflate_level < 0 || options.deflate_level > 9) {
    return absl::InvalidArgumentError(
        absl::StrCat("deflate_level must be in [0, 9], got ", options.deflate_level));
  }
  if (options.deflate_level > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) {
    return absl::UnimplementedError("HDF5 library was built without the deflate filter");
  }
  std::unique_ptr<ResultsWriter> writer(new ResultsWriter());
  writer->h5_path_ = h5_path;
  writer->xdmf_path_ = XdmfPathFor(h5_path);
  writer->file_ = H5Fcreate(h5_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (writer->file_ < 0) return H5Error("H5Fcreate", h5_path);
  writer->blend_series_ = options.blend_series;
  writer->n_bins_ = options.n_bins;
  writer->deflate_level_ = options.deflate_level;
  BLENDSIM_RETURN_IF_ERROR(writer->CreateLayout(options));
  BLENDSIM_RETURN_IF_ERROR(writer->Flush());
  return writer;
}

absl::StatusOr<std::unique_ptr<ResultsWriter>> ResultsWriter::Open(const std::string& h5_path) {
  if (!std::filesystem::exists(h5_path)) {
    return absl::NotFoundError(absl::StrCat("results file '", h5_path, "' does not exist"));
  }
  std::unique_ptr<ResultsWriter> writer(new ResultsWriter());
  writer->h5_path_ = h5_path;
  writer->xdmf_path_ = XdmfPathFor(h5_path);
  writer->file_ = H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (writer->file_ < 0) return H5Error("H5Fopen", h5_path);
  BLENDSIM_ASSIGN_OR_RETURN(const int32_t version, CheckFormat(writer->file_, h5_path));
  if (version == 3) BLENDSIM_RETURN_IF_ERROR(writer->UpgradeFromVersion3());
  if (version != 3 && version != kFormatVersion) {
    // Appending would mix two layouts in one file.
    return absl::FailedPreconditionError(absl::StrCat("'", h5_path, "' has format_version ",
                                                      version, "; only ", kFormatVersion,
                                                      " files (and version 3, upgraded) are "
                                                      "appended to"));
  }
  BLENDSIM_RETURN_IF_ERROR(writer->LoadLayout());
  return writer;
}

// Version 4 adds to version 3 only what a snapshot may carry: engine_time_s (a version-3
// snapshot's time_s was the engine's time, so it is copied), and the optional ids and angular
// velocities (left absent). The snapshots keep their time_s.
absl::Status ResultsWriter::UpgradeFromVersion3() {
  BLENDSIM_ASSIGN_OR_RETURN(const std::vector<SnapshotInfo> snapshots, ListSnapshotsIn(file_));
  for (const SnapshotInfo& info : snapshots) {
    BLENDSIM_ASSIGN_OR_RETURN(Hid g, OpenGroup(file_, info.group));
    BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g.get(), "engine_time_s", info.time_s));
  }
  return WriteScalarAttr<int32_t>(file_, "format_version", kFormatVersion);
}

ResultsWriter::~ResultsWriter() {
  if (file_ >= 0) (void)Close();
}

absl::Status ResultsWriter::CreateLayout(const WriterOptions& options) {
  const hid_t f = file_;
  BLENDSIM_RETURN_IF_ERROR(WriteFixedStringAttr(f, "format", kFormatName));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<int32_t>(f, "format_version", kFormatVersion));
  BLENDSIM_ASSIGN_OR_RETURN(Hid snapshots, CreateGroup(f, "/snapshots"));
  std::vector<std::string> names = options.bin_names;
  if (names.empty()) {
    for (int i = 0; i < n_bins_; ++i) names.push_back(absl::StrCat("bin", i));
  }
  if (blend_series_) {
    {
      BLENDSIM_ASSIGN_OR_RETURN(Hid series, CreateGroup(f, "/series"));
      BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<int32_t>(series.get(), "n_bins", n_bins_));
    }
    BLENDSIM_RETURN_IF_ERROR(WriteStringDataset(f, "/series/bin_names", names));
    const int chunk = options.series_chunk_rows;
    BLENDSIM_RETURN_IF_ERROR(
        CreateSeriesDataset(f, "/series/index", "1", H5T_NATIVE_INT32, -1, chunk));
    for (int k = 0; k < 5; ++k) {
      BLENDSIM_RETURN_IF_ERROR(CreateSeriesDataset(f, kScalarSeries[k], kScalarSeriesUnits[k],
                                                   H5T_NATIVE_DOUBLE, -1, chunk));
    }
    BLENDSIM_RETURN_IF_ERROR(
        CreateSeriesDataset(f, "/series/bin_content_pct", "%", H5T_NATIVE_DOUBLE, n_bins_, chunk));
    BLENDSIM_RETURN_IF_ERROR(
        CreateSeriesDataset(f, "/series/bin_particles", "1", H5T_NATIVE_INT32, n_bins_, chunk));
  }
  if (!options.vessel.triangles.empty()) BLENDSIM_RETURN_IF_ERROR(WriteVessel(options.vessel));
  if (!options.bin_cylinders.empty()) {
    BLENDSIM_RETURN_IF_ERROR(WriteBins(names, options.bin_cylinders));
  }
  return WriteRunMetadata(RunMetadata{});
}

absl::Status ResultsWriter::WriteVessel(const VesselRecord& v) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, CreateGroup(file_, "/vessel"));
  const hid_t g = group.get();
  const size_t n_vertices = v.vertices_m.size() / 3;
  const size_t n_triangles = v.triangles.size() / 3;
  BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g, "name", v.name));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g, "volume_m3", v.volume_m3));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(g, "vertices_m", "m", {n_vertices, 3}, v.vertices_m, 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<int32_t>(g, "triangles", "1", {n_triangles, 3}, v.triangles, 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(g, "axis_point_m", "m", {3}, std::span(v.axis_point_m), 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(g, "axis_direction", "1", {3}, std::span(v.axis_direction), 0));
  const std::vector<std::string> parts =
      v.part_names.empty() ? std::vector<std::string>{v.name} : v.part_names;
  const std::vector<int32_t> triangle_part =
      v.triangle_part.empty() ? std::vector<int32_t>(n_triangles, 0) : v.triangle_part;
  BLENDSIM_RETURN_IF_ERROR(WriteStringDataset(g, "part_names", parts));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<int32_t>(g, "triangle_part", "1", {n_triangles}, triangle_part, 0));
  return SetVesselGeometry(v.vertices_m, v.triangles, triangle_part,
                           static_cast<int>(parts.size()));
}

absl::Status ResultsWriter::SetVesselGeometry(std::vector<double> vertices_m,
                                              const std::vector<int32_t>& triangles,
                                              std::vector<int32_t> triangle_part, int parts) {
  vessel_vertices_ = static_cast<int64_t>(vertices_m.size() / 3);
  vessel_triangles_ = static_cast<int64_t>(triangles.size() / 3);
  BLENDSIM_ASSIGN_OR_RETURN(vessel_part_of_vertex_,
                            PartOfVertex(vertices_m.size() / 3, triangles, triangle_part));
  vessel_rest_vertices_m_ = std::move(vertices_m);
  vessel_part_of_triangle_ = std::move(triangle_part);
  vessel_parts_ = parts;
  return absl::OkStatus();
}

absl::Status ResultsWriter::WriteBins(const std::vector<std::string>& names,
                                      const std::vector<BinCylinder>& bins) {
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, CreateGroup(file_, "/bins"));
  const hid_t g = group.get();
  const size_t n = bins.size();
  std::vector<double> centers, axes, radii, heights;
  for (const BinCylinder& b : bins) {
    centers.insert(centers.end(), b.center_m.begin(), b.center_m.end());
    axes.insert(axes.end(), b.axis_direction.begin(), b.axis_direction.end());
    radii.push_back(b.radius_m);
    heights.push_back(b.height_m);
  }
  BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g, "shape", "cylinder"));
  BLENDSIM_RETURN_IF_ERROR(WriteStringDataset(g, "name", names));
  BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g, "center_m", "m", {n, 3}, centers, 0));
  BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g, "axis_direction", "1", {n, 3}, axes, 0));
  BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g, "radius_m", "m", {n}, radii, 0));
  BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g, "height_m", "m", {n}, heights, 0));
  const BinSurface surface = TessellateBins(bins, kBinSurfaceSegments);
  const size_t n_vertices = surface.vertices_m.size() / 3;
  const size_t n_triangles = surface.triangles.size() / 3;
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(g, "surface_vertices_m", "m", {n_vertices, 3}, surface.vertices_m, 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<int32_t>(g, "surface_triangles", "1", {n_triangles, 3}, surface.triangles, 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<int32_t>(g, "surface_bin_index", "1", {n_triangles}, surface.bin_index, 0));
  bin_surface_vertices_ = static_cast<int64_t>(n_vertices);
  bin_surface_triangles_ = static_cast<int64_t>(n_triangles);
  bin_surface_rest_vertices_m_ = surface.vertices_m;
  return absl::OkStatus();
}

absl::Status ResultsWriter::LoadLayout() {
  blend_series_ = Exists(file_, "/series");
  if (blend_series_) {
    {
      BLENDSIM_ASSIGN_OR_RETURN(Hid series, OpenGroup(file_, "/series"));
      BLENDSIM_ASSIGN_OR_RETURN(n_bins_, ReadScalarAttr<int32_t>(series.get(), "n_bins"));
    }
    BLENDSIM_ASSIGN_OR_RETURN(Hid time, OpenDataset(file_, "/series/time_s"));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<hsize_t> dims, DatasetDims(time.get()));
    series_rows_ = static_cast<int64_t>(dims.at(0));
  }
  if (Exists(file_, "/vessel")) {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> vertices,
                              ReadDataset<double>(file_, "/vessel/vertices_m", 2));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<int32_t> triangles,
                              ReadDataset<int32_t>(file_, "/vessel/triangles", 2));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<int32_t> triangle_part,
                              ReadDataset<int32_t>(file_, "/vessel/triangle_part", 1));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::string> parts,
                              ReadStringDataset(file_, "/vessel/part_names"));
    if (triangle_part.size() != triangles.size() / 3) {
      return absl::DataLossError("HDF5: /vessel/triangle_part length differs from triangles");
    }
    BLENDSIM_RETURN_IF_ERROR(SetVesselGeometry(
        std::move(vertices), triangles, std::move(triangle_part), static_cast<int>(parts.size())));
  }
  if (Exists(file_, "/bins/surface_vertices_m")) {
    BLENDSIM_ASSIGN_OR_RETURN(bin_surface_rest_vertices_m_,
                              ReadDataset<double>(file_, "/bins/surface_vertices_m", 2));
  }
  bin_surface_vertices_ = static_cast<int64_t>(bin_surface_rest_vertices_m_.size() / 3);
  BLENDSIM_ASSIGN_OR_RETURN(bin_surface_triangles_, RowsOf(file_, "/bins/surface_triangles"));
  BLENDSIM_ASSIGN_OR_RETURN(snapshots_, ListSnapshotsIn(file_));
  // Snapshots keep the deflate setting of the first one, if any.
  deflate_level_ = 0;
  if (!snapshots_.empty()) {
    BLENDSIM_ASSIGN_OR_RETURN(Hid d, OpenDataset(file_, snapshots_.front().group + "/radii_m"));
    Hid dcpl(H5Dget_create_plist(d.get()), H5Pclose);
    for (int i = 0; i < H5Pget_nfilters(dcpl.get()); ++i) {
      unsigned flags = 0;
      size_t n_values = 1;
      unsigned values[1] = {0};
      if (H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &n_values, values, 0,
                         nullptr, nullptr) == H5Z_FILTER_DEFLATE) {
        deflate_level_ = static_cast<int>(values[0]);
      }
    }
  }
  return absl::OkStatus();
}

absl::Status ResultsWriter::WriteRunMetadata(const RunMetadata& m) {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  if (H5Lexists(file_, "/run", H5P_DEFAULT) > 0 && H5Ldelete(file_, "/run", H5P_DEFAULT) < 0) {
    return H5Error("H5Ldelete", "/run");
  }
  BLENDSIM_ASSIGN_OR_RETURN(Hid run, CreateGroup(file_, "/run"));
  const hid_t g = run.get();
  BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g, "name", m.name));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<int64_t>(g, "particle_count", m.particle_count));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g, "time_step_s", m.time_step_s));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g, "vessel_volume_m3", m.vessel_volume_m3));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g, "fill_mass_kg", m.fill_mass_kg));
  BLENDSIM_RETURN_IF_ERROR(
      WriteScalarAttr<int32_t>(g, "end_point_reached", m.end_point.reached ? 1 : 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteScalarAttr<int32_t>(g, "end_point_first_index", m.end_point.first_index));
  BLENDSIM_RETURN_IF_ERROR(
      WriteScalarAttr<int32_t>(g, "end_point_stable_index", m.end_point.stable_index));
  BLENDSIM_RETURN_IF_ERROR(
      WriteScalarAttr<double>(g, "end_point_first_time_s", m.end_point.first_time_s));
  BLENDSIM_RETURN_IF_ERROR(
      WriteScalarAttr<double>(g, "end_point_stable_time_s", m.end_point.stable_time_s));
  BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g, "software_version", m.software.version));
  BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g, "software_compiler", m.software.compiler));
  BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g, "software_build_type", m.software.build_type));
  BLENDSIM_RETURN_IF_ERROR(WriteStringDataset(g, "material_names", m.material_names));
  BLENDSIM_RETURN_IF_ERROR(WriteStringDataset(g, "warnings", m.warnings));
  BLENDSIM_RETURN_IF_ERROR(WriteTextDataset(g, "spec", m.spec_json));

  BLENDSIM_ASSIGN_OR_RETURN(Hid comp, CreateGroup(g, "components"));
  const size_t n = m.components.size();
  std::vector<std::string> material(n);
  std::vector<double> scale(n), requested(n), actual(n);
  std::vector<int64_t> particles(n);
  for (size_t i = 0; i < n; ++i) {
    const ComponentRecord& c = m.components[i];
    material[i] = c.material;
    scale[i] = c.scale_factor;
    particles[i] = c.particles;
    requested[i] = c.requested_mass_fraction_pct;
    actual[i] = c.actual_mass_fraction_pct;
  }
  const hid_t cg = comp.get();
  BLENDSIM_RETURN_IF_ERROR(WriteStringDataset(cg, "material", material));
  BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(cg, "scale_factor", "1", {n}, scale, 0));
  BLENDSIM_RETURN_IF_ERROR(WriteDataset<int64_t>(cg, "particles", "1", {n}, particles, 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(cg, "requested_mass_fraction_pct", "%", {n}, requested, 0));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(cg, "actual_mass_fraction_pct", "%", {n}, actual, 0));
  return absl::OkStatus();
}

absl::Status ResultsWriter::AppendSeriesRow(const SeriesRow& row) {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  if (!blend_series_) return absl::FailedPreconditionError("the results file has no blend series");
  if (static_cast<int>(row.bin_content_pct.size()) != n_bins_ ||
      static_cast<int>(row.bin_particles.size()) != n_bins_) {
    return absl::InvalidArgumentError(absl::StrCat(
        "series row ", row.index, " has ", row.bin_content_pct.size(), " contents and ",
        row.bin_particles.size(), " counts; the file has ", n_bins_, " bins"));
  }
  const hsize_t r = static_cast<hsize_t>(series_rows_);
  const int32_t index[1] = {row.index};
  BLENDSIM_RETURN_IF_ERROR(
      WriteSeriesRow<int32_t>(file_, "/series/index", r, std::span(index), false));
  const double scalars[5] = {row.time_s, row.mean_content_pct, row.cu_pct, row.lacey_index,
                             row.grid_rsd_pct};
  for (int k = 0; k < 5; ++k) {
    BLENDSIM_RETURN_IF_ERROR(
        WriteSeriesRow<double>(file_, kScalarSeries[k], r, std::span(&scalars[k], 1), false));
  }
  BLENDSIM_RETURN_IF_ERROR(WriteSeriesRow<double>(file_, "/series/bin_content_pct", r,
                                                  std::span(row.bin_content_pct), true));
  BLENDSIM_RETURN_IF_ERROR(WriteSeriesRow<int32_t>(file_, "/series/bin_particles", r,
                                                   std::span(row.bin_particles), true));
  if (n_bins_ == 0) {
    // Zero-width rows: the row count still has to grow.
    BLENDSIM_RETURN_IF_ERROR(ResizeRows(file_, "/series/bin_content_pct", r + 1));
    BLENDSIM_RETURN_IF_ERROR(ResizeRows(file_, "/series/bin_particles", r + 1));
  }
  ++series_rows_;
  return absl::OkStatus();
}

absl::Status ResultsWriter::AppendSnapshot(const SnapshotView& s) {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  const size_t n = s.radii_m.size();
  if (s.positions_m.size() != 3 * n || s.material_index.size() != n ||
      s.velocities_m_s.size() != 3 * n) {
    return absl::InvalidArgumentError(
        absl::StrCat("snapshot spans disagree: positions ", s.positions_m.size(), ", radii ", n,
                     ", material_index ", s.material_index.size(), ", velocities ",
                     s.velocities_m_s.size(), " (expected 3N, N, N, 3N)"));
  }
  const bool ids = !s.ids.empty();
  if ((ids && s.ids.size() != n) ||
      s.angular_velocities_rad_s.size() != (ids ? 3 * n : size_t{0})) {
    return absl::InvalidArgumentError(absl::StrCat(
        "snapshot ids ", s.ids.size(), " and angular velocities ",
        s.angular_velocities_rad_s.size(), ": expected N and 3N (N = ", n, "), or both empty"));
  }
  const size_t parts = static_cast<size_t>(vessel_parts_);
  if (!s.vessel_poses.empty() && s.vessel_poses.size() != parts) {
    return absl::InvalidArgumentError(absl::StrCat("snapshot has ", s.vessel_poses.size(),
                                                   " vessel poses; the file's vessel has ", parts,
                                                   " parts"));
  }
  SnapshotInfo info;
  info.index = snapshots_.empty() ? 0 : snapshots_.back().index + 1;
  info.time_s = s.time_s;
  info.particles = static_cast<int64_t>(n);
  info.group = SnapshotGroup(info.index);
  info.has_ids = ids;
  info.engine_time_s = s.engine_time_s.value_or(s.time_s);
  BLENDSIM_ASSIGN_OR_RETURN(Hid g, CreateGroup(file_, info.group));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g.get(), "time_s", s.time_s));
  BLENDSIM_RETURN_IF_ERROR(
      WriteScalarAttr<double>(g.get(), "engine_time_s", s.engine_time_s.value_or(s.time_s)));
  BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<int32_t>(g.get(), "index", info.index));
  const int z = deflate_level_;
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(g.get(), "positions_m", "m", {n, 3}, s.positions_m, z));
  BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g.get(), "radii_m", "m", {n}, s.radii_m, z));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<int32_t>(g.get(), "material_index", "1", {n}, s.material_index, z));
  BLENDSIM_RETURN_IF_ERROR(
      WriteDataset<double>(g.get(), "velocities_m_s", "m/s", {n, 3}, s.velocities_m_s, z));
  if (ids) {
    BLENDSIM_RETURN_IF_ERROR(WriteDataset<int64_t>(g.get(), "ids", "1", {n}, s.ids, z));
    BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g.get(), "angular_velocities_rad_s", "rad/s",
                                                  {n, 3}, s.angular_velocities_rad_s, z));
  }
  if (parts > 0) {
    const std::vector<VesselPose> poses =
        s.vessel_poses.empty()
            ? std::vector<VesselPose>(parts)
            : std::vector<VesselPose>(s.vessel_poses.begin(), s.vessel_poses.end());
    std::vector<double> rotation, translation, angle;
    for (const VesselPose& p : poses) {
      rotation.insert(rotation.end(), p.rotation.begin(), p.rotation.end());
      translation.insert(translation.end(), p.translation_m.begin(), p.translation_m.end());
      angle.push_back(p.angle_rad);
    }
    BLENDSIM_RETURN_IF_ERROR(
        WriteDataset<double>(g.get(), "vessel_rotation", "1", {parts, 3, 3}, rotation, 0));
    BLENDSIM_RETURN_IF_ERROR(
        WriteDataset<double>(g.get(), "vessel_translation_m", "m", {parts, 3}, translation, 0));
    BLENDSIM_RETURN_IF_ERROR(
        WriteDataset<double>(g.get(), "vessel_angle_rad", "rad", {parts}, angle, 0));
    const std::vector<double> vertices =
        Posed(vessel_rest_vertices_m_, vessel_part_of_vertex_, poses);
    BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g.get(), "vessel_vertices_m", "m",
                                                  {vertices.size() / 3, 3}, vertices, 0));
    if (!bin_surface_rest_vertices_m_.empty()) {  // fixed in part 0's frame
      const std::vector<double> bins = Posed(bin_surface_rest_vertices_m_, {}, poses);
      BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g.get(), "bin_surface_vertices_m", "m",
                                                    {bins.size() / 3, 3}, bins, 0));
    }
  }
  snapshots_.push_back(std::move(info));
  return absl::OkStatus();
}

absl::Status ResultsWriter::WriteMeasurements(std::span<const MeasurementRecord> measurements) {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  for (size_t i = 0; i < measurements.size(); ++i) {
    const MeasurementRecord& m = measurements[i];
    BLENDSIM_RETURN_IF_ERROR(CheckLinkName(m.name, "measurement"));
    for (size_t j = 0; j < i; ++j) {
      if (measurements[j].name == m.name) {
        return absl::InvalidArgumentError(absl::StrCat("measurement '", m.name, "' given twice"));
      }
    }
    if (!m.sample_times_s.empty() && m.sample_times_s.size() != m.samples.size()) {
      return absl::InvalidArgumentError(absl::StrCat("measurement '", m.name, "' has ",
                                                     m.samples.size(), " samples and ",
                                                     m.sample_times_s.size(), " sample times"));
    }
  }
  BLENDSIM_RETURN_IF_ERROR(DeleteIfExists(file_, "/measurements"));
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, CreateOrderedGroup(file_, "/measurements"));
  for (const MeasurementRecord& m : measurements) {
    BLENDSIM_ASSIGN_OR_RETURN(Hid g, CreateOrderedGroup(group.get(), m.name));
    BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g.get(), "units", m.units));
    BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g.get(), "description", m.description));
    BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g.get(), "mean", m.mean));
    BLENDSIM_RETURN_IF_ERROR(WriteScalarAttr<double>(g.get(), "sd", m.sd));
    BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g.get(), "samples", m.units.c_str(),
                                                  {m.samples.size()}, m.samples, 0));
    BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g.get(), "sample_times_s", "s",
                                                  {m.sample_times_s.size()}, m.sample_times_s, 0));
  }
  return absl::OkStatus();
}

absl::Status ResultsWriter::WriteNamedSeries(const NamedSeries& series) {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  BLENDSIM_RETURN_IF_ERROR(CheckLinkName(series.name, "series"));
  for (size_t c = 0; c < series.columns.size(); ++c) {
    const SeriesColumn& column = series.columns[c];
    BLENDSIM_RETURN_IF_ERROR(
        CheckLinkName(column.name, absl::StrCat("series '", series.name, "' column")));
    for (size_t d = 0; d < c; ++d) {
      if (series.columns[d].name == column.name) {
        return absl::InvalidArgumentError(
            absl::StrCat("series '", series.name, "' has column '", column.name, "' twice"));
      }
    }
    if (column.values.size() != series.columns[0].values.size()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "series '", series.name, "' column '", column.name, "' has ", column.values.size(),
          " values, column '", series.columns[0].name, "' has ", series.columns[0].values.size()));
    }
  }
  if (!Exists(file_, "/kind_series")) {
    BLENDSIM_RETURN_IF_ERROR(CreateOrderedGroup(file_, "/kind_series").status());
  }
  const std::string path = "/kind_series/" + series.name;
  BLENDSIM_RETURN_IF_ERROR(DeleteIfExists(file_, path));
  BLENDSIM_ASSIGN_OR_RETURN(Hid g, CreateOrderedGroup(file_, path));
  BLENDSIM_RETURN_IF_ERROR(WriteStringAttr(g.get(), "description", series.description));
  for (const SeriesColumn& column : series.columns) {
    BLENDSIM_RETURN_IF_ERROR(WriteDataset<double>(g.get(), column.name, column.units.c_str(),
                                                  {column.values.size()}, column.values, 0));
  }
  return absl::OkStatus();
}

absl::Status ResultsWriter::KeepFirst(int64_t series_rows, int32_t snapshots) {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  if (series_rows < 0 || snapshots < 0) {
    return absl::InvalidArgumentError("KeepFirst: counts must be >= 0");
  }
  if (blend_series_ && series_rows < series_rows_) {
    const hsize_t keep = static_cast<hsize_t>(series_rows);
    BLENDSIM_RETURN_IF_ERROR(ResizeRows(file_, "/series/index", keep));
    for (const char* path : kScalarSeries) {
      BLENDSIM_RETURN_IF_ERROR(ResizeRows(file_, path, keep));
    }
    BLENDSIM_RETURN_IF_ERROR(ResizeRows(file_, "/series/bin_content_pct", keep));
    BLENDSIM_RETURN_IF_ERROR(ResizeRows(file_, "/series/bin_particles", keep));
    series_rows_ = series_rows;
  }
  std::vector<SnapshotInfo> kept;
  for (SnapshotInfo& s : snapshots_) {  // sorted by index
    if (static_cast<int32_t>(kept.size()) >= snapshots) {
      if (H5Ldelete(file_, s.group.c_str(), H5P_DEFAULT) < 0) return H5Error("H5Ldelete", s.group);
    } else {
      kept.push_back(std::move(s));
    }
  }
  snapshots_ = std::move(kept);
  return absl::OkStatus();
}

absl::Status ResultsWriter::Flush() {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) return H5Error("H5Fflush", h5_path_);
  XdmfContents contents;
  contents.snapshots = snapshots_;
  contents.vessel_vertices = vessel_vertices_;
  contents.vessel_triangles = vessel_triangles_;
  contents.bin_surface_vertices = bin_surface_vertices_;
  contents.bin_surface_triangles = bin_surface_triangles_;
  contents.posed = vessel_parts_ > 0;
  const std::string text = BuildXdmf(std::filesystem::path(h5_path_).filename().string(), contents);
  const std::string tmp = xdmf_path_ + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) return absl::InternalError(absl::StrCat("cannot write '", tmp, "'"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, xdmf_path_, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cannot rename '", tmp, "' to '", xdmf_path_, "': ", ec.message()));
  }
  return absl::OkStatus();
}

absl::Status ResultsWriter::Close() {
  if (file_ < 0) return absl::FailedPreconditionError("results file is closed");
  absl::Status status = Flush();
  if (H5Fclose(file_) < 0 && status.ok()) status = H5Error("H5Fclose", h5_path_);
  file_ = -1;
  return status;
}

// ---- readers ----

absl::StatusOr<RunMetadata> ReadRunMetadata(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  BLENDSIM_ASSIGN_OR_RETURN(Hid run, OpenGroup(file.get(), "/run"));
  const hid_t g = run.get();
  RunMetadata m;
  BLENDSIM_ASSIGN_OR_RETURN(m.name, ReadStringAttr(g, "name"));
  BLENDSIM_ASSIGN_OR_RETURN(m.particle_count, ReadScalarAttr<int64_t>(g, "particle_count"));
  BLENDSIM_ASSIGN_OR_RETURN(m.time_step_s, ReadScalarAttr<double>(g, "time_step_s"));
  BLENDSIM_ASSIGN_OR_RETURN(m.vessel_volume_m3, ReadScalarAttr<double>(g, "vessel_volume_m3"));
  BLENDSIM_ASSIGN_OR_RETURN(m.fill_mass_kg, ReadScalarAttr<double>(g, "fill_mass_kg"));
  BLENDSIM_ASSIGN_OR_RETURN(int32_t reached, ReadScalarAttr<int32_t>(g, "end_point_reached"));
  m.end_point.reached = reached != 0;
  BLENDSIM_ASSIGN_OR_RETURN(m.end_point.first_index,
                            ReadScalarAttr<int32_t>(g, "end_point_first_index"));
  BLENDSIM_ASSIGN_OR_RETURN(m.end_point.stable_index,
                            ReadScalarAttr<int32_t>(g, "end_point_stable_index"));
  BLENDSIM_ASSIGN_OR_RETURN(m.end_point.first_time_s,
                            ReadScalarAttr<double>(g, "end_point_first_time_s"));
  BLENDSIM_ASSIGN_OR_RETURN(m.end_point.stable_time_s,
                            ReadScalarAttr<double>(g, "end_point_stable_time_s"));
  BLENDSIM_ASSIGN_OR_RETURN(m.material_names, ReadStringDataset(g, "material_names"));
  BLENDSIM_ASSIGN_OR_RETURN(m.warnings, ReadStringDataset(g, "warnings"));
  if (file.version >= 2) {
    BLENDSIM_ASSIGN_OR_RETURN(m.spec_json, ReadTextDataset(g, "spec"));
    BLENDSIM_ASSIGN_OR_RETURN(m.software.version, ReadStringAttr(g, "software_version"));
    BLENDSIM_ASSIGN_OR_RETURN(m.software.compiler, ReadStringAttr(g, "software_compiler"));
    BLENDSIM_ASSIGN_OR_RETURN(m.software.build_type, ReadStringAttr(g, "software_build_type"));
  }
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::string> material,
                            ReadStringDataset(g, "components/material"));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> scale,
                            ReadDataset<double>(g, "components/scale_factor", 1));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<int64_t> particles,
                            ReadDataset<int64_t>(g, "components/particles", 1));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> requested,
                            ReadDataset<double>(g, "components/requested_mass_fraction_pct", 1));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> actual,
                            ReadDataset<double>(g, "components/actual_mass_fraction_pct", 1));
  const size_t n = material.size();
  if (scale.size() != n || particles.size() != n || requested.size() != n || actual.size() != n) {
    return absl::DataLossError("HDF5: /run/components datasets differ in length");
  }
  for (size_t i = 0; i < n; ++i) {
    m.components.push_back({material[i], scale[i], particles[i], requested[i], actual[i]});
  }
  return m;
}

absl::StatusOr<std::vector<std::string>> ReadBinNames(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  if (!Exists(file.get(), "/series")) return std::vector<std::string>{};
  return ReadStringDataset(file.get(), "/series/bin_names");
}

absl::StatusOr<std::vector<SeriesRow>> ReadSeries(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  const hid_t f = file.get();
  if (!Exists(f, "/series")) return std::vector<SeriesRow>{};
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<int32_t> index,
                            ReadDataset<int32_t>(f, "/series/index", 1));
  std::vector<std::vector<double>> scalars;
  for (const char* path : kScalarSeries) {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> v, ReadDataset<double>(f, path, 1));
    if (v.size() != index.size()) {
      return absl::DataLossError(absl::StrCat("HDF5: ", path, " length differs from index"));
    }
    scalars.push_back(std::move(v));
  }
  std::vector<hsize_t> dims_c, dims_p;
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> content,
                            ReadDataset<double>(f, "/series/bin_content_pct", 2, &dims_c));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<int32_t> counts,
                            ReadDataset<int32_t>(f, "/series/bin_particles", 2, &dims_p));
  if (dims_c[0] != index.size() || dims_p != dims_c) {
    return absl::DataLossError("HDF5: per-bin series datasets differ in shape");
  }
  const size_t n_bins = dims_c[1];
  std::vector<SeriesRow> rows(index.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    SeriesRow& r = rows[i];
    r.index = index[i];
    r.time_s = scalars[0][i];
    r.mean_content_pct = scalars[1][i];
    r.cu_pct = scalars[2][i];
    r.lacey_index = scalars[3][i];
    r.grid_rsd_pct = scalars[4][i];
    r.bin_content_pct.assign(content.begin() + i * n_bins, content.begin() + (i + 1) * n_bins);
    r.bin_particles.assign(counts.begin() + i * n_bins, counts.begin() + (i + 1) * n_bins);
  }
  return rows;
}

absl::StatusOr<std::vector<MeasurementRecord>> ReadMeasurements(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  std::vector<MeasurementRecord> out;
  if (!Exists(file.get(), "/measurements")) return out;
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, OpenGroup(file.get(), "/measurements"));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::string> names,
                            LinkNames(group.get(), "/measurements"));
  for (const std::string& name : names) {
    BLENDSIM_ASSIGN_OR_RETURN(Hid g, OpenGroup(group.get(), name));
    MeasurementRecord m;
    m.name = name;
    BLENDSIM_ASSIGN_OR_RETURN(m.units, ReadStringAttr(g.get(), "units"));
    BLENDSIM_ASSIGN_OR_RETURN(m.description, ReadStringAttr(g.get(), "description"));
    BLENDSIM_ASSIGN_OR_RETURN(m.mean, ReadScalarAttr<double>(g.get(), "mean"));
    BLENDSIM_ASSIGN_OR_RETURN(m.sd, ReadScalarAttr<double>(g.get(), "sd"));
    BLENDSIM_ASSIGN_OR_RETURN(m.samples, ReadDataset<double>(g.get(), "samples", 1));
    BLENDSIM_ASSIGN_OR_RETURN(m.sample_times_s, ReadDataset<double>(g.get(), "sample_times_s", 1));
    out.push_back(std::move(m));
  }
  return out;
}

absl::StatusOr<std::vector<NamedSeries>> ReadNamedSeries(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  std::vector<NamedSeries> out;
  if (!Exists(file.get(), "/kind_series")) return out;
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, OpenGroup(file.get(), "/kind_series"));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::string> names, LinkNames(group.get(), "/kind_series"));
  for (const std::string& name : names) {
    BLENDSIM_ASSIGN_OR_RETURN(Hid g, OpenGroup(group.get(), name));
    NamedSeries series;
    series.name = name;
    BLENDSIM_ASSIGN_OR_RETURN(series.description, ReadStringAttr(g.get(), "description"));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<std::string> columns, LinkNames(g.get(), name));
    for (const std::string& column : columns) {
      SeriesColumn c;
      c.name = column;
      BLENDSIM_ASSIGN_OR_RETURN(Hid d, OpenDataset(g.get(), column));
      BLENDSIM_ASSIGN_OR_RETURN(c.units, ReadStringAttr(d.get(), "units"));
      BLENDSIM_ASSIGN_OR_RETURN(c.values, ReadDataset<double>(g.get(), column, 1));
      series.columns.push_back(std::move(c));
    }
    out.push_back(std::move(series));
  }
  return out;
}

absl::StatusOr<std::vector<SnapshotInfo>> ListSnapshots(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  return ListSnapshotsIn(file.get());
}

absl::StatusOr<Snapshot> ReadSnapshot(const std::string& h5_path, int32_t index) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  const std::string group = SnapshotGroup(index);
  if (H5Lexists(file.get(), group.c_str(), H5P_DEFAULT) <= 0) {
    return absl::NotFoundError(absl::StrCat("no snapshot ", index, " in '", h5_path, "'"));
  }
  BLENDSIM_ASSIGN_OR_RETURN(Hid g, OpenGroup(file.get(), group));
  Snapshot s;
  BLENDSIM_ASSIGN_OR_RETURN(s.index, ReadScalarAttr<int32_t>(g.get(), "index"));
  BLENDSIM_ASSIGN_OR_RETURN(s.time_s, ReadScalarAttr<double>(g.get(), "time_s"));
  BLENDSIM_ASSIGN_OR_RETURN(s.positions_m, ReadDataset<double>(g.get(), "positions_m", 2));
  BLENDSIM_ASSIGN_OR_RETURN(s.radii_m, ReadDataset<double>(g.get(), "radii_m", 1));
  BLENDSIM_ASSIGN_OR_RETURN(s.material_index, ReadDataset<int32_t>(g.get(), "material_index", 1));
  BLENDSIM_ASSIGN_OR_RETURN(s.velocities_m_s, ReadDataset<double>(g.get(), "velocities_m_s", 2));
  s.engine_time_s = s.time_s;  // before format 4 time_s was the engine's time
  if (H5Aexists(g.get(), "engine_time_s") > 0) {
    BLENDSIM_ASSIGN_OR_RETURN(s.engine_time_s, ReadScalarAttr<double>(g.get(), "engine_time_s"));
  }
  if (Exists(g.get(), "ids")) {
    BLENDSIM_ASSIGN_OR_RETURN(s.ids, ReadDataset<int64_t>(g.get(), "ids", 1));
    BLENDSIM_ASSIGN_OR_RETURN(s.angular_velocities_rad_s,
                              ReadDataset<double>(g.get(), "angular_velocities_rad_s", 2));
  }
  if (Exists(g.get(), "vessel_rotation")) {
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> rotation,
                              ReadDataset<double>(g.get(), "vessel_rotation", 3));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> translation,
                              ReadDataset<double>(g.get(), "vessel_translation_m", 2));
    BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> angle,
                              ReadDataset<double>(g.get(), "vessel_angle_rad", 1));
    if (rotation.size() != 9 * angle.size() || translation.size() != 3 * angle.size()) {
      return absl::DataLossError(absl::StrCat("HDF5: snapshot ", group, " poses disagree"));
    }
    s.vessel_poses.resize(angle.size());
    for (size_t p = 0; p < angle.size(); ++p) {
      std::copy_n(rotation.begin() + 9 * p, 9, s.vessel_poses[p].rotation.begin());
      std::copy_n(translation.begin() + 3 * p, 3, s.vessel_poses[p].translation_m.begin());
      s.vessel_poses[p].angle_rad = angle[p];
    }
    BLENDSIM_ASSIGN_OR_RETURN(s.vessel_vertices_m,
                              ReadDataset<double>(g.get(), "vessel_vertices_m", 2));
  }
  const size_t n = s.radii_m.size();
  if (s.positions_m.size() != 3 * n || s.material_index.size() != n ||
      s.velocities_m_s.size() != 3 * n || (!s.ids.empty() && s.ids.size() != n) ||
      s.angular_velocities_rad_s.size() != (s.ids.empty() ? size_t{0} : 3 * n)) {
    return absl::DataLossError(absl::StrCat("HDF5: snapshot ", group, " datasets disagree"));
  }
  return s;
}

absl::StatusOr<VesselRecord> ReadVessel(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  if (H5Lexists(file.get(), "/vessel", H5P_DEFAULT) <= 0) {
    return absl::NotFoundError(absl::StrCat("'", h5_path, "' holds no vessel"));
  }
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, OpenGroup(file.get(), "/vessel"));
  const hid_t g = group.get();
  VesselRecord v;
  BLENDSIM_ASSIGN_OR_RETURN(v.name, ReadStringAttr(g, "name"));
  BLENDSIM_ASSIGN_OR_RETURN(v.volume_m3, ReadScalarAttr<double>(g, "volume_m3"));
  BLENDSIM_ASSIGN_OR_RETURN(v.vertices_m, ReadDataset<double>(g, "vertices_m", 2));
  BLENDSIM_ASSIGN_OR_RETURN(v.triangles, ReadDataset<int32_t>(g, "triangles", 2));
  BLENDSIM_ASSIGN_OR_RETURN(v.axis_point_m, ReadVec3(g, "axis_point_m"));
  BLENDSIM_ASSIGN_OR_RETURN(v.axis_direction, ReadVec3(g, "axis_direction"));
  if (file.version >= 3) {
    BLENDSIM_ASSIGN_OR_RETURN(v.part_names, ReadStringDataset(g, "part_names"));
    BLENDSIM_ASSIGN_OR_RETURN(v.triangle_part, ReadDataset<int32_t>(g, "triangle_part", 1));
  }
  return v;
}

absl::StatusOr<std::vector<BinCylinder>> ReadBinCylinders(const std::string& h5_path) {
  BLENDSIM_ASSIGN_OR_RETURN(ReadOnlyFile file, OpenReadOnly(h5_path));
  if (H5Lexists(file.get(), "/bins", H5P_DEFAULT) <= 0) return std::vector<BinCylinder>{};
  BLENDSIM_ASSIGN_OR_RETURN(Hid group, OpenGroup(file.get(), "/bins"));
  const hid_t g = group.get();
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> centers, ReadDataset<double>(g, "center_m", 2));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> axes, ReadDataset<double>(g, "axis_direction", 2));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> radii, ReadDataset<double>(g, "radius_m", 1));
  BLENDSIM_ASSIGN_OR_RETURN(std::vector<double> heights, ReadDataset<double>(g, "height_m", 1));
  const size_t n = radii.size();
  if (centers.size() != 3 * n || axes.size() != 3 * n || heights.size() != n) {
    return absl::DataLossError("HDF5: /bins datasets differ in length");
  }
  std::vector<BinCylinder> bins(n);
  for (size_t b = 0; b < n; ++b) {
    bins[b].center_m = {centers[3 * b], centers[3 * b + 1], centers[3 * b + 2]};
    bins[b].axis_direction = {axes[3 * b], axes[3 * b + 1], axes[3 * b + 2]};
    bins[b].radius_m = radii[b];
    bins[b].height_m = heights[b];
  }
  return bins;
}

}  // namespace blendsim::results
