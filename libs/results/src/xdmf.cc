// XDMF 3 text for the particle snapshots: one Uniform grid per snapshot (Polyvertex topology,
// XYZ geometry, node-centred attributes) in a temporal collection, and the vessel's and the
// sampling bins' surfaces as Triangle grids, in each snapshot's vessel pose (temporal
// collections) or at rest (static grids). Heavy data stays in HDF5. Also the tessellation of
// the bins' cylinders those surfaces are made of.
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>

#include "absl/strings/str_cat.h"
#include "blendsim/results/results_file.h"

namespace blendsim::results {
namespace {

std::string Shortest(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return ec == std::errc() ? std::string(buf, end) : std::string("0");
}

// XML attribute/text escaping for the file name (the only free text written).
std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string DataItem(const std::string& dims, const char* number_type, int precision,
                     const std::string& ref) {
  return absl::StrCat("          <DataItem Dimensions=\"", dims, "\" NumberType=\"", number_type,
                      "\" Precision=\"", precision, "\" Format=\"HDF\">", ref, "</DataItem>\n");
}

using Vec = std::array<double, 3>;

Vec Cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Vec Normalized(const Vec& a) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  return n > 0 ? Vec{a[0] / n, a[1] / n, a[2] / n} : Vec{0, 0, 1};
}

// A surface grid of triangles, open (the caller adds attributes and closes it): geometry from
// the dataset `vertices`, topology from `triangles`, a <Time> when time_s is given.
std::string TriangleGrid(const std::string& file, const std::string& name,
                         const std::string& vertices, const std::string& triangles,
                         int64_t n_vertices, int64_t n_triangles,
                         const std::string* time_s = nullptr) {
  return absl::StrCat("    <Grid Name=\"", name, "\" GridType=\"Uniform\">\n",
                      time_s ? absl::StrCat("      <Time Value=\"", *time_s, "\"/>\n") : "",
                      "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"", n_triangles,
                      "\">\n",
                      DataItem(absl::StrCat(n_triangles, " 3"), "Int", 4, file + ":" + triangles),
                      "      </Topology>\n", "      <Geometry GeometryType=\"XYZ\">\n",
                      DataItem(absl::StrCat(n_vertices, " 3"), "Float", 8, file + ":" + vertices),
                      "      </Geometry>\n");
}

std::string CellAttribute(const std::string& file, const char* name, int64_t cells,
                          const char* dataset) {
  return absl::StrCat(
      "      <Attribute Name=\"", name, "\" AttributeType=\"Scalar\" Center=\"Cell\">\n",
      DataItem(absl::StrCat(cells), "Int", 4, file + ":" + dataset), "      </Attribute>\n");
}

// The surface `name` at rest (a static grid) or, posed, a temporal collection of one grid per
// snapshot whose geometry is the snapshot's `posed_vertices` dataset.
std::string Surface(const std::string& file, const XdmfContents& contents, const char* name,
                    const char* rest_vertices, const char* posed_vertices, const char* triangles,
                    int64_t n_vertices, int64_t n_triangles, const std::string& attributes) {
  if (!contents.posed || contents.snapshots.empty()) {
    return absl::StrCat(TriangleGrid(file, name, rest_vertices, triangles, n_vertices, n_triangles),
                        attributes, "    </Grid>\n");
  }
  std::string out = absl::StrCat("    <Grid Name=\"", name,
                                 "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  for (const SnapshotInfo& s : contents.snapshots) {
    const std::string time = Shortest(s.time_s);
    absl::StrAppend(&out,
                    TriangleGrid(file, absl::StrCat(name, "_", s.index),
                                 absl::StrCat(s.group, "/", posed_vertices), triangles, n_vertices,
                                 n_triangles, &time),
                    attributes, "    </Grid>\n");
  }
  return out + "    </Grid>\n";
}

}  // namespace

BinSurface TessellateBins(std::span<const BinCylinder> bins, int segments) {
  BinSurface out;
  const int k = std::max(segments, 3);
  for (size_t b = 0; b < bins.size(); ++b) {
    const BinCylinder& bin = bins[b];
    const Vec a = Normalized(bin.axis_direction);
    // u, v: an orthonormal pair perpendicular to the axis, (u, v, a) right-handed.
    const Vec helper = std::abs(a[0]) < 0.9 ? Vec{1, 0, 0} : Vec{0, 1, 0};
    const Vec u = Normalized(Cross(helper, a));
    const Vec v = Cross(a, u);
    const int32_t first = static_cast<int32_t>(out.vertices_m.size() / 3);
    auto add_vertex = [&](double along, double angle, double radius) {
      for (int d = 0; d < 3; ++d) {
        out.vertices_m.push_back(bin.center_m[d] + along * a[d] +
                                 radius * (std::cos(angle) * u[d] + std::sin(angle) * v[d]));
      }
    };
    const double half = 0.5 * bin.height_m;
    for (int i = 0; i < k; ++i) {  // bottom ring first..first+k-1, top ring first+k..first+2k-1
      add_vertex(-half, 2 * std::numbers::pi * i / k, bin.radius_m);
    }
    for (int i = 0; i < k; ++i) add_vertex(half, 2 * std::numbers::pi * i / k, bin.radius_m);
    add_vertex(-half, 0, 0);  // bottom centre: first + 2k
    add_vertex(half, 0, 0);   // top centre: first + 2k + 1
    const int32_t bottom = first + 2 * k, top = bottom + 1;
    auto add_triangle = [&](int32_t p, int32_t q, int32_t r) {
      out.triangles.insert(out.triangles.end(), {p, q, r});
      out.bin_index.push_back(static_cast<int32_t>(b));
    };
    for (int i = 0; i < k; ++i) {
      const int32_t b0 = first + i, b1 = first + (i + 1) % k;
      const int32_t t0 = b0 + k, t1 = b1 + k;
      // Counter-clockwise seen from outside: the side, the top cap (+a), the bottom cap (-a).
      add_triangle(b0, b1, t1);
      add_triangle(b0, t1, t0);
      add_triangle(top, t0, t1);
      add_triangle(bottom, b1, b0);
    }
  }
  return out;
}

std::string BuildXdmf(const std::string& h5_file_name, const XdmfContents& contents) {
  const std::string file = XmlEscape(h5_file_name);
  std::string out =
      "<?xml version=\"1.0\" ?>\n"
      "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const SnapshotInfo& s : contents.snapshots) {
    const std::string n = absl::StrCat(s.particles);
    const std::string n3 = absl::StrCat(s.particles, " 3");
    const std::string base = absl::StrCat(file, ":", s.group, "/");
    absl::StrAppend(&out, "      <Grid Name=\"snapshot_", s.index, "\" GridType=\"Uniform\">\n",
                    "        <Time Value=\"", Shortest(s.time_s), "\"/>\n",
                    "        <Information Name=\"engine_time_s\" Value=\"",
                    Shortest(s.engine_time_s), "\"/>\n",
                    "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"", n,
                    "\" NodesPerElement=\"1\"/>\n", "        <Geometry GeometryType=\"XYZ\">\n",
                    DataItem(n3, "Float", 8, base + "positions_m"), "        </Geometry>\n");
    absl::StrAppend(&out,
                    "        <Attribute Name=\"radius_m\" AttributeType=\"Scalar\" "
                    "Center=\"Node\">\n",
                    DataItem(n, "Float", 8, base + "radii_m"), "        </Attribute>\n");
    absl::StrAppend(&out,
                    "        <Attribute Name=\"material_index\" AttributeType=\"Scalar\" "
                    "Center=\"Node\">\n",
                    DataItem(n, "Int", 4, base + "material_index"), "        </Attribute>\n");
    absl::StrAppend(&out,
                    "        <Attribute Name=\"velocity_m_s\" AttributeType=\"Vector\" "
                    "Center=\"Node\">\n",
                    DataItem(n3, "Float", 8, base + "velocities_m_s"), "        </Attribute>\n");
    if (s.has_ids) {
      absl::StrAppend(&out,
                      "        <Attribute Name=\"id\" AttributeType=\"Scalar\" "
                      "Center=\"Node\">\n",
                      DataItem(n, "Int", 8, base + "ids"), "        </Attribute>\n");
      absl::StrAppend(&out,
                      "        <Attribute Name=\"angular_velocity_rad_s\" "
                      "AttributeType=\"Vector\" Center=\"Node\">\n",
                      DataItem(n3, "Float", 8, base + "angular_velocities_rad_s"),
                      "        </Attribute>\n");
    }
    out += "      </Grid>\n";
  }
  out += "    </Grid>\n";
  if (contents.vessel_triangles > 0) {
    out += Surface(file, contents, "vessel", "/vessel/vertices_m", "vessel_vertices_m",
                   "/vessel/triangles", contents.vessel_vertices, contents.vessel_triangles,
                   contents.posed ? CellAttribute(file, "part", contents.vessel_triangles,
                                                  "/vessel/triangle_part")
                                  : "");
  }
  if (contents.bin_surface_triangles > 0) {
    // Posed with the vessel's part 0 only where the file has a vessel.
    XdmfContents bins = contents;
    bins.posed = contents.posed && contents.vessel_triangles > 0;
    out += Surface(file, bins, "bins", "/bins/surface_vertices_m", "bin_surface_vertices_m",
                   "/bins/surface_triangles", contents.bin_surface_vertices,
                   contents.bin_surface_triangles,
                   CellAttribute(file, "bin_index", contents.bin_surface_triangles,
                                 "/bins/surface_bin_index"));
  }
  out +=
      "  </Domain>\n"
      "</Xdmf>\n";
  return out;
}

}  // namespace blendsim::results
