// Random sequential placement in rising slabs (docs/blend.md, "Filling"). Each lane (one, or
// two for API_SIDE) keeps a current slab; a particle tries `attempts_per_slab` random points in
// the lane's part of that slab, then in the slabs above. The lane's slab rises when 20
// particles in a row failed in it. When that loose packing (solid fraction 0.2-0.4) does not
// hold the charge, the particles go on the sites of a face-centred cubic lattice instead
// (denser, ~0.5 for similar sizes), in the same order and lanes.
#include "blendsim/blend/filling.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <unordered_map>

#include "absl/strings/str_format.h"

namespace blendsim::blend {
namespace {

constexpr int kSampleGrid = 24;          // cross-section samples per axis and slab
constexpr int kFailuresToRaise = 20;     // consecutive failures that close a slab
constexpr double kLatticeSpacing = 1.0;  // lattice site distance / largest contact distance

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  uint64_t Below(uint64_t n) { return engine_() % n; }  // bias < n / 2^64

 private:
  std::mt19937_64 engine_;
};

template <typename T>
void Shuffle(std::vector<T>& v, Rng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.Below(i)]);
}

// The vessel's cross-section at a slab's mid-height, sampled on a grid.
struct SlabInfo {
  bool empty = true;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // bounding box of the inside samples, padded
  std::vector<double> xs;                 // x of the inside samples, sorted
};

// Overlap queries of the random placement. Two grids, so that a wide size distribution (the
// study's coarse-grained mixes span 35:1 in radius) does not put hundreds of small particles in
// every cell of a grid sized for the largest one (the lab job's filling took 185 s, 95 % of it
// in that loop): particles up to r_split in cells of 2 r_split (1 + gap), larger ones in cells
// of 2 r_max (1 + gap). Each grid is searched as far as a particle of its largest radius can
// reach, so a query answers exactly what a test against every placed particle would.
class Placer {
 public:
  Placer(const MeshQuery& vessel, double r_split, double r_max, double gap_fraction)
      : vessel_(vessel),
        gap_(gap_fraction),
        split_(r_split),
        grids_{Grid(r_split, gap_fraction), Grid(r_max, gap_fraction)} {}

  bool Fits(const Vec3& p, double r) const {
    if (!vessel_.Contains(p)) return false;
    const double wall = r * (1 + gap_);
    if (vessel_.DistanceToSurface(p, wall) < wall) return false;
    for (const Grid& g : grids_) {
      if (!g.Clear(p, r, gap_, positions_, radii_)) return false;
    }
    return true;
  }

  void Add(const Vec3& p, double r) {
    grids_[r > split_ ? 1 : 0].Insert(p, static_cast<int>(positions_.size()));
    positions_.push_back(p);
    radii_.push_back(r);
  }

 private:
  class Grid {
   public:
    Grid(double r_top, double gap) : cell_(2 * r_top * (1 + gap)), r_top_(r_top) {}

    void Insert(const Vec3& p, int j) {
      cells_[Hash(Key(p.x()), Key(p.y()), Key(p.z()))].push_back(j);
    }

    // No particle of this grid closer to p than r + r_j + gap min(r, r_j).
    bool Clear(const Vec3& p, double r, double gap, const std::vector<Vec3>& positions,
               const std::vector<double>& radii) const {
      if (cells_.empty()) return true;
      const double reach = r + r_top_ + gap * std::min(r, r_top_);
      const int64_t x0 = Key(p.x() - reach), x1 = Key(p.x() + reach);
      const int64_t y0 = Key(p.y() - reach), y1 = Key(p.y() + reach);
      const int64_t z0 = Key(p.z() - reach), z1 = Key(p.z() + reach);
      for (int64_t cz = z0; cz <= z1; ++cz) {
        for (int64_t cy = y0; cy <= y1; ++cy) {
          for (int64_t cx = x0; cx <= x1; ++cx) {
            auto it = cells_.find(Hash(cx, cy, cz));
            if (it == cells_.end()) continue;
            for (int j : it->second) {
              const double rj = radii[static_cast<size_t>(j)];
              const double min_dist = r + rj + gap * std::min(r, rj);
              if ((positions[static_cast<size_t>(j)] - p).squaredNorm() < min_dist * min_dist) {
                return false;
              }
            }
          }
        }
      }
      return true;
    }

   private:
    int64_t Key(double x) const { return static_cast<int64_t>(std::floor(x / cell_)); }
    static uint64_t Hash(int64_t x, int64_t y, int64_t z) {
      return static_cast<uint64_t>(x) * 73856093ULL ^ static_cast<uint64_t>(y) * 19349663ULL ^
             static_cast<uint64_t>(z) * 83492791ULL;
    }

    double cell_, r_top_;
    std::unordered_map<uint64_t, std::vector<int>> cells_;
  };

  const MeshQuery& vessel_;
  double gap_;
  double split_;
  Grid grids_[2];
  std::vector<Vec3> positions_;
  std::vector<double> radii_;
};

// What to place, in placement order.
struct Charge {
  std::span<const double> radii;
  std::span<const uint8_t> is_api;
  std::vector<int> order;
  bool sided = false;  // API_SIDE: the API in a lane of its own
};

struct Placement {
  explicit Placement(size_t n, double z) : positions(n, Vec3::Zero()), top(z) {}
  std::vector<Vec3> positions;
  double top = 0, solid = 0;  // highest particle top, solid volume placed
  size_t placed = 0;

  void Put(size_t i, const Vec3& p, double r) {
    positions[i] = p;
    top = std::max(top, p.z() + r);
    solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    ++placed;
  }
};

enum class RandomPlacement { kDone, kFull, kStopped };

// Random sequential placement: kFull when a particle found no room, kStopped when
// options.progress asked to stop.
template <typename SlabFn>
RandomPlacement PlaceRandom(const MeshQuery& vessel, const Charge& c, double api_share,
                            const FillOptions& options, double slab, int n_slabs, SlabFn& info,
                            Rng& rng, Placement& out) {
  const bool sided = c.sided;
  // The grids' split: the 95th percentile of the radii (by count).
  std::vector<double> sorted(c.radii.begin(), c.radii.end());
  const auto p95 = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() * 95 / 100);
  std::nth_element(sorted.begin(), p95, sorted.end());
  const double r_split = *p95;
  const double r_max = *std::max_element(p95, sorted.end());
  Placer placer(vessel, r_split, r_max, options.gap_fraction);
  int level[2] = {0, 0}, failures[2] = {0, 0};
  const std::size_t total = c.order.size(), report_every = std::max<std::size_t>(1, total / 200);
  for (int i : c.order) {
    if (options.progress && out.placed % report_every == 0 && out.placed > 0 &&
        !options.progress(out.placed, total)) {
      return RandomPlacement::kStopped;
    }
    const double r = c.radii[static_cast<size_t>(i)];
    const int lane = sided && c.is_api[static_cast<size_t>(i)] ? 1 : 0;
    bool done = false;
    for (int k = level[lane]; k < n_slabs && !done; ++k) {
      const SlabInfo& s = info(k);
      double x0 = s.x0, x1 = s.x1;
      if (sided && !s.xs.empty()) {
        const size_t q = std::min(s.xs.size() - 1, static_cast<size_t>(api_share * s.xs.size()));
        const double split = s.xs[q];
        (lane == 1 ? x1 : x0) = split;
      }
      const double z0 = vessel.bounds().min.z() + k * slab;
      for (int a = 0; a < options.attempts_per_slab; ++a) {
        const Vec3 p(rng.Uniform(x0, x1), rng.Uniform(s.y0, s.y1), rng.Uniform(z0, z0 + slab));
        if (placer.Fits(p, r)) {
          placer.Add(p, r);
          out.Put(static_cast<size_t>(i), p, r);
          done = true;
          break;
        }
      }
      if (k == level[lane]) {
        if (done) {
          failures[lane] = 0;
        } else if (++failures[lane] >= kFailuresToRaise) {
          ++level[lane];
          failures[lane] = 0;
        }
      }
    }
    if (!done) return RandomPlacement::kFull;
  }
  if (options.progress && !options.progress(out.placed, total)) return RandomPlacement::kStopped;
  return RandomPlacement::kDone;
}

// Lattice placement: the sites of a face-centred cubic lattice whose nearest-neighbour distance
// is d = 2 r_max (1 + gap), at least d / 2 from the walls, taken layer by layer from the
// bottom (API_SIDE: in every layer the API lane gets the sites of smallest x, in proportion to
// the API's share of the particles). Each particle is jittered by at most
// (d / 2 - r (1 + gap)) / 2, which keeps every gap and wall clearance.
bool PlaceLattice(const MeshQuery& vessel, const Charge& c, double r_max,
                  const FillOptions& options, Rng& rng, Placement& out) {
  const double d = 2.0 * kLatticeSpacing * r_max * (1 + options.gap_fraction);
  const double h =
      d / std::numbers::sqrt2;  // half the cubic cell: sites at (i, j, k) h, i+j+k even
  const Box& box = vessel.bounds();
  size_t n_api = 0;
  for (int i : c.order) n_api += c.is_api[static_cast<size_t>(i)] ? 1 : 0;
  const double api_count_share = static_cast<double>(n_api) / static_cast<double>(c.order.size());
  std::vector<Vec3> lanes[2];
  const auto steps = [&](int axis) {
    return static_cast<int>(std::floor((box.max[axis] - box.min[axis]) / h)) + 1;
  };
  const int nx = steps(0), ny = steps(1), nz = steps(2);
  std::vector<Vec3> layer;
  for (int k = 0; k < nz; ++k) {
    layer.clear();
    for (int j = 0; j < ny; ++j) {
      for (int i = (j + k) % 2; i < nx; i += 2) {
        const Vec3 p = box.min + h * Vec3(i, j, k);
        if (vessel.Contains(p) && vessel.DistanceToSurface(p, 0.5 * d) >= 0.5 * d) {
          layer.push_back(p);
        }
      }
    }
    if (!c.sided) {
      lanes[0].insert(lanes[0].end(), layer.begin(), layer.end());
      continue;
    }
    std::stable_sort(layer.begin(), layer.end(),
                     [](const Vec3& a, const Vec3& b) { return a.x() < b.x(); });
    const size_t split = static_cast<size_t>(std::lround(api_count_share * layer.size()));
    lanes[1].insert(lanes[1].end(), layer.begin(), layer.begin() + split);
    lanes[0].insert(lanes[0].end(), layer.begin() + split, layer.end());
  }
  size_t next[2] = {0, 0};
  for (int i : c.order) {
    const size_t pi = static_cast<size_t>(i);
    const int lane = c.sided && c.is_api[pi] ? 1 : 0;
    if (next[lane] >= lanes[lane].size()) return false;
    const double r = c.radii[pi];
    const double jitter = 0.5 * (0.5 * d - r * (1 + options.gap_fraction)) / std::sqrt(3.0);
    const Vec3 p = lanes[lane][next[lane]++] +
                   jitter * Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    out.Put(pi, p, r);
  }
  return true;
}

}  // namespace

absl::StatusOr<FillResult> FillVessel(const MeshQuery& vessel, std::span<const double> radii_m,
                                      std::span<const uint8_t> is_api, const FillOptions& options) {
  const size_t n = radii_m.size();
  if (is_api.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrFormat("is_api has %d entries for %d particles", is_api.size(), n));
  }
  if (!(options.gap_fraction >= 0) || options.attempts_per_slab < 1) {
    return absl::InvalidArgumentError("fill options: gap_fraction >= 0, attempts_per_slab >= 1");
  }
  FillResult out;
  out.positions_m.assign(n, Vec3::Zero());
  if (n == 0) return out;
  double r_max = 0, api_volume = 0, total_volume = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(radii_m[i] > 0)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("radii_m[%d] must be > 0, got %g", i, radii_m[i]));
    }
    r_max = std::max(r_max, radii_m[i]);
    const double v = radii_m[i] * radii_m[i] * radii_m[i];
    total_volume += v;
    if (is_api[i]) api_volume += v;
  }
  const double api_share = api_volume / total_volume;
  const Box& box = vessel.bounds();
  const double slab = 2 * r_max * (1 + options.gap_fraction);
  const int n_slabs = std::max(1, static_cast<int>(std::ceil((box.max.z() - box.min.z()) / slab)));

  std::vector<SlabInfo> slabs(static_cast<size_t>(n_slabs));
  std::vector<bool> sampled(static_cast<size_t>(n_slabs), false);
  auto info = [&](int k) -> const SlabInfo& {
    SlabInfo& s = slabs[static_cast<size_t>(k)];
    if (sampled[static_cast<size_t>(k)]) return s;
    sampled[static_cast<size_t>(k)] = true;
    const double z = box.min.z() + (k + 0.5) * slab;
    const double dx = (box.max.x() - box.min.x()) / kSampleGrid;
    const double dy = (box.max.y() - box.min.y()) / kSampleGrid;
    for (int iy = 0; iy <= kSampleGrid; ++iy) {
      for (int ix = 0; ix <= kSampleGrid; ++ix) {
        const Vec3 p(box.min.x() + ix * dx, box.min.y() + iy * dy, z);
        if (!vessel.Contains(p)) continue;
        if (s.empty) {
          s.x0 = s.x1 = p.x();
          s.y0 = s.y1 = p.y();
          s.empty = false;
        }
        s.x0 = std::min(s.x0, p.x());
        s.x1 = std::max(s.x1, p.x());
        s.y0 = std::min(s.y0, p.y());
        s.y1 = std::max(s.y1, p.y());
        s.xs.push_back(p.x());
      }
    }
    if (s.empty) {  // narrower than the sample spacing: search the whole box
      s.x0 = box.min.x();
      s.x1 = box.max.x();
      s.y0 = box.min.y();
      s.y1 = box.max.y();
    } else {
      s.x0 = std::max(box.min.x(), s.x0 - dx);
      s.x1 = std::min(box.max.x(), s.x1 + dx);
      s.y0 = std::max(box.min.y(), s.y0 - dy);
      s.y1 = std::min(box.max.y(), s.y1 + dy);
      std::sort(s.xs.begin(), s.xs.end());
    }
    return s;
  };

  Rng rng(options.seed);
  std::vector<int> order;
  std::vector<int> api, other;
  for (size_t i = 0; i < n; ++i) (is_api[i] ? api : other).push_back(static_cast<int>(i));
  Shuffle(api, rng);
  Shuffle(other, rng);
  switch (options.pattern) {
    case LoadingPattern::kApiTop:
      order = other;
      order.insert(order.end(), api.begin(), api.end());
      break;
    case LoadingPattern::kApiBottom:
      order = api;
      order.insert(order.end(), other.begin(), other.end());
      break;
    case LoadingPattern::kApiSide:
    case LoadingPattern::kRandom:
      order = api;
      order.insert(order.end(), other.begin(), other.end());
      Shuffle(order, rng);
      break;
  }
  const Charge charge{radii_m, is_api, std::move(order),
                      options.pattern == LoadingPattern::kApiSide};
  Placement placement(n, box.min.z());
  const RandomPlacement random =
      PlaceRandom(vessel, charge, api_share, options, slab, n_slabs, info, rng, placement);
  if (random == RandomPlacement::kStopped) {
    return absl::CancelledError(absl::StrFormat(
        "the filling was stopped after %d of %d particles were placed", placement.placed, n));
  }
  if (random == RandomPlacement::kFull) {
    const size_t random_placed = placement.placed;
    placement = Placement(n, box.min.z());
    if (!PlaceLattice(vessel, charge, r_max, options, rng, placement)) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "filling: the vessel is full after %d of %d particles (random placement; %d on a "
          "lattice); the initial packing needs about 1.2-2 times the settled bed volume: lower "
          "the fill level or raise the scale factors",
          random_placed, n, placement.placed));
    }
    out.lattice = true;
  }
  out.positions_m = std::move(placement.positions);
  const double top = placement.top, solid = placement.solid;
  out.bed_top_z_m = top;
  // Vessel volume below the bed top, estimated on a grid.
  constexpr int kGrid = 40;
  const Vec3 ext = box.max - box.min;
  int inside = 0;
  for (int iz = 0; iz < kGrid; ++iz) {
    const double z = box.min.z() + (iz + 0.5) * ext.z() / kGrid;
    if (z > top) break;
    for (int iy = 0; iy < kGrid; ++iy) {
      for (int ix = 0; ix < kGrid; ++ix) {
        const Vec3 p(box.min.x() + (ix + 0.5) * ext.x() / kGrid,
                     box.min.y() + (iy + 0.5) * ext.y() / kGrid, z);
        if (vessel.Contains(p)) ++inside;
      }
    }
  }
  const double below = inside * ext.prod() / (kGrid * kGrid * kGrid);
  out.solid_fraction = below > 0 ? solid / below : 0;
  return out;
}

}  // namespace blendsim::blend
