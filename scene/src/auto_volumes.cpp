// Automatic volume placement for any scene (auto_volumes.h): boxes over the floors of a
// heightfield (auto_volumes_heightfield.h), a ground quadtree without hints, oriented pieces
// along followed meshes and along paths, and the coverage of the target surface.
#include "probekit/scene/auto_volumes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <queue>

#include "auto_volumes_heightfield.h"
#include "json_util.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/volume_placement.h"
#include "transform.h"

namespace probekit::scene {
namespace {

using detail::Floor;
using detail::Heightfield;

constexpr Vec3 kUp{0.0f, 1.0f, 0.0f};
constexpr float kFlatRange = 1.0f;          // a ground tile flatter than this may stay whole (metres)
constexpr int kQuadLevels = 3;              // largest ground tile: 2^3 times the smallest
constexpr float kMaxBudgetSpacing = 50.0f;  // the budget stops growing spacings here
constexpr double kMaxCoverageSamples = 2.0e6;

// Fits an oriented box to points in the frame (ax, ay, az): the inner box is their bounding box
// in that frame, the volume adds the fades.
class BoxFit {
 public:
  BoxFit(const Vec3& origin, const Vec3& ax, const Vec3& ay, const Vec3& az)
      : origin_(origin), rot_(Mat3::from_columns(ax, ay, az)) {}
  void add(const Vec3& p) {
    const Vec3 l = transpose(rot_) * (p - origin_);
    lo_ = min(lo_, l);
    hi_ = max(hi_, l);
  }
  bool empty() const { return !(lo_.x <= hi_.x); }
  OrientedBox inner() const {
    OrientedBox b;
    b.centre = origin_ + rot_ * ((lo_ + hi_) * 0.5f);
    b.rotation = detail::quat_from_rotation(rot_);
    b.half_extents = max((hi_ - lo_) * 0.5f, Vec3{0.05f, 0.05f, 0.05f});
    return b;
  }

 private:
  Vec3 origin_;
  Mat3 rot_;
  Vec3 lo_{1e30f, 1e30f, 1e30f};
  Vec3 hi_{-1e30f, -1e30f, -1e30f};
};

std::uint32_t axis_density(float half_extent, float spacing) {
  const std::uint32_t n = density_for_spacing(half_extent, spacing);
  return n == 0 ? kMaxDensityPerAxis : n;
}

// A placed floor with the cell it lies in.
struct CellFloor {
  int ix, iz;
  const Floor* floor;
};

// --- follow -----------------------------------------------------------------------------------

// The followed, accepted floors as a graph over neighbouring cells (8 neighbours, the edge
// lengths in cells: 1 or sqrt 2).
struct FloorGraph {
  struct Edge {
    std::uint32_t to;
    float length;
  };
  std::vector<std::uint32_t> index;  // heightfield floor index of each node
  std::vector<int> ix, iz;
  std::vector<std::vector<Edge>> next;
};

FloorGraph followed_graph(const Heightfield& hf, float step) {
  FloorGraph g;
  std::vector<std::int64_t> node_of(hf.floors.size(), -1);
  for (int iz = 0; iz < hf.nz; ++iz) {
    for (int ix = 0; ix < hf.nx; ++ix) {
      const std::size_t c = hf.cell_index(ix, iz);
      for (std::uint32_t i = hf.first[c]; i < hf.first[c + 1]; ++i) {
        if (!hf.floors[i].accepted || !hf.floors[i].followed) continue;
        node_of[i] = static_cast<std::int64_t>(g.index.size());
        g.index.push_back(i);
        g.ix.push_back(ix);
        g.iz.push_back(iz);
      }
    }
  }
  g.next.resize(g.index.size());
  constexpr int kOffsets[4][2] = {{1, 0}, {0, 1}, {1, 1}, {-1, 1}};
  for (std::size_t n = 0; n < g.index.size(); ++n) {
    const Floor& f = hf.floors[g.index[n]];
    for (const auto& offset : kOffsets) {
      const int jx = g.ix[n] + offset[0], jz = g.iz[n] + offset[1];
      if (jx < 0 || jx >= hf.nx || jz >= hf.nz) continue;
      const float len = offset[0] != 0 && offset[1] != 0 ? 1.41421356f : 1.0f;
      const std::size_t c = hf.cell_index(jx, jz);
      for (std::uint32_t j = hf.first[c]; j < hf.first[c + 1]; ++j) {
        if (node_of[j] < 0 || std::fabs(hf.floors[j].y - f.y) > step) continue;
        const auto m = static_cast<std::uint32_t>(node_of[j]);
        g.next[n].push_back({m, len});
        g.next[m].push_back({static_cast<std::uint32_t>(n), len});
      }
    }
  }
  return g;
}

// Walking distances (in cells) from `from` over the graph (Dijkstra); the nodes reached are
// appended to `reached`. dist holds -1 for nodes not reached yet.
void distances_from(const FloorGraph& g, std::uint32_t from, std::vector<float>& dist,
                    std::vector<std::uint32_t>& reached) {
  using Item = std::pair<float, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[from] = 0.0f;
  queue.push({0.0f, from});
  while (!queue.empty()) {
    const auto [d, n] = queue.top();
    queue.pop();
    if (d > dist[n]) continue;
    reached.push_back(n);
    for (const FloorGraph::Edge& e : g.next[n]) {
      if (dist[e.to] >= 0.0f && dist[e.to] <= d + e.length) continue;
      dist[e.to] = d + e.length;
      queue.push({dist[e.to], e.to});
    }
  }
}

// The connected nodes around `from` that share its key.
void collect_chunk(const FloorGraph& g, std::uint32_t from, const std::vector<std::int64_t>& keys,
                   std::vector<bool>& seen, std::vector<std::uint32_t>& chunk) {
  std::deque<std::uint32_t> queue{from};
  seen[from] = true;
  while (!queue.empty()) {
    const std::uint32_t n = queue.front();
    queue.pop_front();
    chunk.push_back(n);
    for (const FloorGraph::Edge& e : g.next[n]) {
      if (seen[e.to] || keys[e.to] != keys[from]) continue;
      seen[e.to] = true;
      queue.push_back(e.to);
    }
  }
}

// The direction in x-z in which the walking distance grows over a chunk (a least-squares
// gradient), or the chunk's principal direction where that is undefined.
Vec3 walking_direction(const std::vector<Vec3>& points, const std::vector<float>& dist) {
  Vec3 mean{};
  double mean_d = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    mean += points[i];
    mean_d += static_cast<double>(dist[i]);
  }
  mean = mean * (1.0f / static_cast<float>(points.size()));
  mean_d /= static_cast<double>(points.size());
  double sxx = 0, sxz = 0, szz = 0, sxd = 0, szd = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double dx = points[i].x - mean.x, dz = points[i].z - mean.z, dd = static_cast<double>(dist[i]) - mean_d;
    sxx += dx * dx;
    sxz += dx * dz;
    szz += dz * dz;
    sxd += dx * dd;
    szd += dz * dd;
  }
  // An elongated chunk (a piece of road) lies along its principal axis; the gradient of a grid
  // distance is off by up to 22.5 degrees, so it only decides for short and wide chunks.
  const double angle = 0.5 * std::atan2(2.0 * sxz, sxx - szz);
  const double mid = 0.5 * (sxx + szz), spread = std::sqrt(0.25 * (sxx - szz) * (sxx - szz) + sxz * sxz);
  const Vec3 principal{static_cast<float>(std::cos(angle)), 0.0f, static_cast<float>(std::sin(angle))};
  if (mid + spread > 4.0 * (mid - spread)) return principal;
  const double det = sxx * szz - sxz * sxz;
  if (det > 1e-9 * (sxx + szz) * (sxx + szz)) {
    const double gx = (szz * sxd - sxz * szd) / det, gz = (sxx * szd - sxz * sxd) / det;
    const double len = std::sqrt(gx * gx + gz * gz);
    if (len > 1e-9) return {static_cast<float>(gx / len), 0.0f, static_cast<float>(gz / len)};
  }
  return principal;
}

// The horizontal direction a tilted by the points' mean slope along it.
Vec3 tilted(const Vec3& a, const std::vector<Vec3>& points, float max_slope_deg) {
  Vec3 mean{};
  for (const Vec3& p : points) mean += p;
  mean = mean * (1.0f / static_cast<float>(points.size()));
  double sty = 0, stt = 0;
  for (const Vec3& p : points) {
    const double t = dot(p - mean, a);
    sty += t * static_cast<double>(p.y - mean.y);
    stt += t * t;
  }
  const float limit = std::tan(std::min(max_slope_deg, 80.0f) * kPi / 180.0f);
  const float grade = stt > 0.0 ? std::clamp(static_cast<float>(sty / stt), -limit, limit) : 0.0f;
  return normalize(a + kUp * grade);
}

// Vertical slack for the slope inside one cell: a floor's height is its cell centre's, and a
// surface at the walkable limit rises this much towards the cell's corners.
float slope_slack(float cell, float max_slope_deg) {
  return std::min(2.0f, 0.71f * cell * std::tan(std::min(max_slope_deg, 80.0f) * kPi / 180.0f));
}

// Places the boxes at one spacing scale; a new Placer for each scale the budget tries.
class Placer {
 public:
  Placer(const Heightfield& hf, const AutoVolumeSettings& st, float scale)
      : hf_(hf), st_(st), scale_(scale), slack_y_(slope_slack(hf.cell, st.max_slope_deg)) {}

  AutoVolumePlacement take() { return std::move(out_); }

  // The top of a floor's layer: band_high_m above it, capped under a roof.
  float layer_top(const Floor& f) const {
    float top = f.y + st_.band_high_m;
    if (f.roofed(st_.roof_reach_m)) top = std::min(top, f.ceiling - st_.ceiling_margin_m);
    return std::max(top, f.y + st_.band_low_m + 0.2f);
  }

  void add(const OrientedBox& inner, AutoVolumeKind kind, const Vec3& spacing) {
    VolumeDescription v;
    char name[48];
    std::snprintf(name, sizeof name, "auto-%s-%04zu", to_string(kind), numbers_[static_cast<int>(kind)]++);
    v.name = name;
    v.source = "auto volumes";
    v.box = inner;
    v.fade_distance = {st_.fade_m, st_.fade_up_m, st_.fade_m};
    v.box.half_extents = inner.half_extents + v.fade_distance;
    v.spacing = spacing;
    v.density = {axis_density(v.box.half_extents.x, spacing.x), axis_density(v.box.half_extents.y, spacing.y),
                 axis_density(v.box.half_extents.z, spacing.z)};
    if (kind == AutoVolumeKind::interior || kind == AutoVolumeKind::tunnel) v.priority = st_.interior_priority;
    v.environment_capture_point = v.box.centre;
    out_.volumes.push_back(std::move(v));
    out_.kinds.push_back(kind);
  }

  // --- ground: the quadtree of tiles.
  void place_ground() {
    const int tile = std::max(1, static_cast<int>(std::lround(st_.tile_m / hf_.cell)));
    const int top = tile << kQuadLevels;
    for (int z0 = 0; z0 < hf_.nz; z0 += top) {
      for (int x0 = 0; x0 < hf_.nx; x0 += top) place_node(x0, z0, top, tile);
    }
  }

  // --- follow: pieces of walking distance along the followed floors.
  void place_followed();
  void place_chunk(const FloorGraph& g, const std::vector<std::uint32_t>& chunk, const std::vector<float>& dist);

  // --- path: pieces of the polyline.
  void place_path(const std::vector<Vec3>& path);

 private:
  std::vector<CellFloor> floors_in(int x0, int z0, int size) const {
    std::vector<CellFloor> out;
    for (int iz = z0; iz < std::min(z0 + size, hf_.nz); ++iz) {
      for (int ix = x0; ix < std::min(x0 + size, hf_.nx); ++ix) {
        const std::size_t c = hf_.cell_index(ix, iz);
        for (std::uint32_t i = hf_.first[c]; i < hf_.first[c + 1]; ++i) {
          if (hf_.floors[i].accepted) out.push_back({ix, iz, &hf_.floors[i]});
        }
      }
    }
    return out;
  }

  // Open, flat and fully floored: one box of coarse spacing is enough.
  bool uniform(const std::vector<CellFloor>& floors, int x0, int z0, int size) const {
    const std::size_t cells = static_cast<std::size_t>(std::min(z0 + size, hf_.nz) - z0) *
                              static_cast<std::size_t>(std::min(x0 + size, hf_.nx) - x0);
    if (floors.size() != cells) return false;
    float lo = 1e30f, hi = -1e30f;
    for (const CellFloor& f : floors) {
      if (f.floor->roofed(st_.roof_reach_m)) return false;
      lo = std::min(lo, f.floor->y);
      hi = std::max(hi, f.floor->y);
    }
    std::vector<std::uint8_t> seen(cells, 0);
    for (const CellFloor& f : floors) {
      std::uint8_t& s =
          seen[static_cast<std::size_t>(f.iz - z0) * static_cast<std::size_t>(std::min(x0 + size, hf_.nx) - x0) +
               static_cast<std::size_t>(f.ix - x0)];
      if (s++ != 0) return false;
    }
    return hi - lo <= kFlatRange;
  }

  void place_node(int x0, int z0, int size, int tile) {
    std::vector<CellFloor> floors = floors_in(x0, z0, size);
    if (floors.empty()) return;
    const bool whole = uniform(floors, x0, z0, size);
    if (!whole && size > tile) {
      const int half = size / 2;
      for (const int dz : {0, half}) {
        for (const int dx : {0, half}) place_node(x0 + dx, z0 + dz, half, tile);
      }
      return;
    }
    // Open flat ground: the spacing grows with the tile kept whole (light varies slowly there).
    const float open =
        whole ? st_.open_spacing_factor * std::sqrt(static_cast<float>(size) / static_cast<float>(tile)) : 1.0f;
    place_leaf(std::move(floors), open);
  }

  // Groups a leaf's floors by roofed/open and by height gaps, one box stack per group.
  void place_leaf(std::vector<CellFloor> floors, float open_factor) {
    std::stable_sort(floors.begin(), floors.end(),
                     [](const CellFloor& a, const CellFloor& b) { return a.floor->y < b.floor->y; });
    for (const bool roofed : {false, true}) {
      std::vector<CellFloor> group;
      float last = -1e30f;
      for (const CellFloor& f : floors) {
        if (f.floor->roofed(st_.roof_reach_m) != roofed) continue;
        if (!group.empty() && f.floor->y - last > st_.agent_height_m) {
          place_group(group, roofed, open_factor);
          group.clear();
        }
        group.push_back(f);
        last = f.floor->y;
      }
      if (!group.empty()) place_group(group, roofed, open_factor);
    }
  }

  void place_group(const std::vector<CellFloor>& group, bool roofed, float open_factor) {
    int x0 = hf_.nx, x1 = -1, z0 = hf_.nz, z1 = -1;
    float y_lo = 1e30f, y_hi = -1e30f, top = -1e30f, cap = 1e30f;
    std::vector<float> clearance;
    for (const CellFloor& f : group) {
      x0 = std::min(x0, f.ix);
      x1 = std::max(x1, f.ix);
      z0 = std::min(z0, f.iz);
      z1 = std::max(z1, f.iz);
      y_lo = std::min(y_lo, f.floor->y);
      y_hi = std::max(y_hi, f.floor->y);
      top = std::max(top, layer_top(*f.floor));
      cap = std::min(cap, f.floor->ceiling - st_.ceiling_margin_m);
      clearance.push_back(f.floor->ceiling - f.floor->y);
    }
    const float wx0 = hf_.min_x + static_cast<float>(x0) * hf_.cell - 0.01f;
    const float wx1 = hf_.min_x + static_cast<float>(x1 + 1) * hf_.cell + 0.01f;
    const float wz0 = hf_.min_z + static_cast<float>(z0) * hf_.cell - 0.01f;
    const float wz1 = hf_.min_z + static_cast<float>(z1 + 1) * hf_.cell + 0.01f;
    const float bottom = y_lo + st_.band_low_m - slack_y_;
    // The slope slack never lifts a roofed box into its ceiling.
    top = roofed ? std::min(top + slack_y_, std::max(cap, top)) : top + slack_y_;
    if (roofed) {
      std::nth_element(clearance.begin(), clearance.begin() + static_cast<std::ptrdiff_t>(clearance.size() / 2),
                       clearance.end());
      const float s = std::clamp(clearance[clearance.size() / 2] / 3.0f, 0.5f, st_.spacing_m) * scale_;
      add_aligned(wx0, wx1, wz0, wz1, bottom, top, AutoVolumeKind::interior, {s, s, s});
      return;
    }
    const float s = st_.spacing_m * scale_ * open_factor;
    const float up = st_.spacing_up_m * scale_;
    const float near_top = y_hi + st_.near_height_m + slack_y_;
    if (top > near_top + 2.0f * st_.fade_up_m) {
      add_aligned(wx0, wx1, wz0, wz1, bottom, near_top, AutoVolumeKind::ground, {s, up, s});
      add_aligned(wx0, wx1, wz0, wz1, near_top, top, AutoVolumeKind::ground, {2.0f * s, 2.0f * up, 2.0f * s});
    } else {
      add_aligned(wx0, wx1, wz0, wz1, bottom, top, AutoVolumeKind::ground, {s, up, s});
    }
  }

  void add_aligned(float x0, float x1, float z0, float z1, float y0, float y1, AutoVolumeKind kind,
                   const Vec3& spacing) {
    OrientedBox b;
    b.centre = {0.5f * (x0 + x1), 0.5f * (y0 + y1), 0.5f * (z0 + z1)};
    b.rotation = Quat{};
    b.half_extents = {0.5f * (x1 - x0), 0.5f * (y1 - y0), 0.5f * (z1 - z0)};
    add(b, kind, spacing);
  }

  const Heightfield& hf_;
  const AutoVolumeSettings& st_;
  float scale_ = 1.0f;
  float slack_y_ = 0.0f;
  AutoVolumePlacement out_;
  std::size_t numbers_[5] = {};  // per kind, for the names
};

void Placer::place_followed() {
  const FloorGraph g = followed_graph(hf_, st_.step_height_m);
  const std::size_t n = g.index.size();
  std::vector<float> dist(n, -1.0f);
  std::vector<std::int64_t> keys(n, -1);
  // Per connected piece: the walking distance from its far end, cut into segment_length_m.
  for (std::uint32_t start = 0; start < n; ++start) {
    if (keys[start] >= 0) continue;
    std::vector<std::uint32_t> piece;
    distances_from(g, start, dist, piece);
    const std::uint32_t end = *std::max_element(piece.begin(), piece.end(),
                                                [&](std::uint32_t a, std::uint32_t b) { return dist[a] < dist[b]; });
    for (const std::uint32_t m : piece) dist[m] = -1.0f;
    piece.clear();
    distances_from(g, end, dist, piece);
    // Equal pieces of about segment_length_m, so that no sliver is left at the far end.
    const float longest = dist[piece.back()];  // Dijkstra reaches the nodes in order of distance
    const float count = std::max(1.0f, std::round(longest * hf_.cell / st_.segment_length_m));
    for (const std::uint32_t m : piece) {
      keys[m] =
          longest > 0.0f ? static_cast<std::int64_t>(std::min(count - 1.0f, std::floor(dist[m] / longest * count))) : 0;
    }
  }
  std::vector<bool> seen(n, false);
  for (std::uint32_t start = 0; start < n; ++start) {
    if (seen[start]) continue;
    std::vector<std::uint32_t> chunk;
    collect_chunk(g, start, keys, seen, chunk);
    place_chunk(g, chunk, dist);
  }
}

void Placer::place_chunk(const FloorGraph& g, const std::vector<std::uint32_t>& chunk, const std::vector<float>& dist) {
  std::vector<Vec3> centres;
  std::vector<float> walked;
  std::size_t roofed = 0;
  for (const std::uint32_t n : chunk) {
    const Floor& f = hf_.floors[g.index[n]];
    centres.push_back(hf_.cell_centre(g.ix[n], g.iz[n], f.y));
    walked.push_back(dist[n]);
    roofed += f.roofed(st_.roof_reach_m) ? 1u : 0u;
  }
  const Vec3 az = tilted(walking_direction(centres, walked), centres, st_.max_slope_deg);
  const Vec3 ax = normalize(cross(kUp, az));
  const Vec3 ay = cross(az, ax);
  BoxFit fit(centres.front(), ax, ay, az);
  const float h = 0.5f * hf_.cell;
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    const Floor& f = hf_.floors[g.index[chunk[i]]];
    const float bottom = f.y + st_.band_low_m - slack_y_;
    float top = layer_top(f) + slack_y_;
    if (f.roofed(st_.roof_reach_m)) top = std::min(top, std::max(layer_top(f), f.ceiling - st_.ceiling_margin_m));
    for (const float dx : {-h, h}) {
      for (const float dz : {-h, h}) {
        fit.add({centres[i].x + dx, bottom, centres[i].z + dz});
        fit.add({centres[i].x + dx, top, centres[i].z + dz});
      }
    }
  }
  const bool tunnel = 2 * roofed > chunk.size();
  const float s = st_.spacing_m * scale_, up = st_.spacing_up_m * scale_;
  add(fit.inner(), tunnel ? AutoVolumeKind::tunnel : AutoVolumeKind::road, {s, up, s});
}

// Arc lengths of a polyline and points along it.
class Polyline {
 public:
  explicit Polyline(const std::vector<Vec3>& points) : points_(points), s_(points.size(), 0.0f) {
    for (std::size_t i = 1; i < points.size(); ++i) s_[i] = s_[i - 1] + length(points[i] - points[i - 1]);
  }
  float length_m() const { return s_.back(); }
  Vec3 at(float s) const {
    const auto it = std::upper_bound(s_.begin(), s_.end(), s);
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - s_.begin(), 1)),
                                                points_.size() - 1);
    const float span = s_[i] - s_[i - 1];
    const float t = span > 0.0f ? std::clamp((s - s_[i - 1]) / span, 0.0f, 1.0f) : 0.0f;
    return points_[i - 1] + (points_[i] - points_[i - 1]) * t;
  }

 private:
  const std::vector<Vec3>& points_;
  std::vector<float> s_;
};

bool in_region(const std::optional<Aabb>& region, const Vec3& p) {
  return !region || (p.x >= region->min.x && p.x <= region->max.x && p.y >= region->min.y && p.y <= region->max.y &&
                     p.z >= region->min.z && p.z <= region->max.z);
}

// The surface under a path point and the ceiling above it (the point itself without one).
void path_ground(const Heightfield& hf, const Vec3& q, float& ground, float& ceiling) {
  int ix = 0, iz = 0;
  ground = q.y;
  ceiling = detail::kNoCeiling;
  if (hf.cell_of(q.x, q.z, ix, iz) && !hf.ground_under(ix, iz, q.y, 0.5f, ground, ceiling)) {
    ground = q.y;
    float unused = 0.0f;
    hf.ground_under(ix, iz, -1e30f, 0.0f, unused, ceiling);  // the lowest surface above
    if (ceiling <= q.y) ceiling = detail::kNoCeiling;
  }
}

void Placer::place_path(const std::vector<Vec3>& path) {
  const Polyline line(path);
  if (!(line.length_m() > 0.0f)) return;
  const auto pieces = static_cast<int>(std::max(1L, std::lround(line.length_m() / st_.segment_length_m)));
  const float step = std::min(1.0f, hf_.cell);
  for (int k = 0; k < pieces; ++k) {
    const float s0 = line.length_m() * static_cast<float>(k) / static_cast<float>(pieces);
    const float s1 = line.length_m() * static_cast<float>(k + 1) / static_cast<float>(pieces);
    const Vec3 chord = line.at(s1) - line.at(s0);
    const Vec3 az = length(chord) > 1e-4f ? normalize(chord) : Vec3{0.0f, 0.0f, 1.0f};  // a piece that comes back
    Vec3 ax = cross(kUp, az);
    ax = length(ax) > 1e-3f ? normalize(ax) : Vec3{1.0f, 0.0f, 0.0f};
    const Vec3 ay = cross(az, ax);
    BoxFit fit(line.at(s0), ax, ay, az);
    std::size_t samples = 0, roofed = 0;
    const auto steps = static_cast<int>(std::ceil((s1 - s0) / step));
    for (int i = 0; i <= steps; ++i) {
      const Vec3 q = line.at(s0 + (s1 - s0) * static_cast<float>(i) / static_cast<float>(steps));
      if (!in_region(st_.region, q)) continue;
      float ground = 0.0f, ceiling = 0.0f;
      path_ground(hf_, q, ground, ceiling);
      Floor f;
      f.y = ground;
      f.ceiling = ceiling;
      ++samples;
      roofed += f.roofed(st_.roof_reach_m) ? 1u : 0u;
      for (const float side : {-st_.path_half_width_m, st_.path_half_width_m}) {
        const Vec3 p = q + ax * side;
        fit.add({p.x, f.y + st_.band_low_m, p.z});
        fit.add({p.x, layer_top(f), p.z});
      }
    }
    if (samples == 0) continue;
    const float s = st_.spacing_m * scale_, up = st_.spacing_up_m * scale_;
    add(fit.inner(), AutoVolumeKind::path, {s, up, s});
    if (2 * roofed > samples) out_.volumes.back().priority = st_.interior_priority;
  }
}

// Volumes by the x-z buckets their inner boxes overlap, for point-in-inner-box queries.
class InnerBoxIndex {
 public:
  InnerBoxIndex(const std::vector<VolumeDescription>& volumes, const Aabb& bounds) : volumes_(volumes) {
    const float extent = std::max(bounds.max.x - bounds.min.x, bounds.max.z - bounds.min.z);
    bucket_ = std::max(8.0f, extent / 256.0f);
    min_x_ = bounds.min.x;
    min_z_ = bounds.min.z;
    nx_ = static_cast<int>((bounds.max.x - bounds.min.x) / bucket_) + 1;
    nz_ = static_cast<int>((bounds.max.z - bounds.min.z) / bucket_) + 1;
    buckets_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(nz_));
    for (std::uint32_t v = 0; v < volumes.size(); ++v) {
      OrientedBox inner = volumes[v].box;
      inner.half_extents = inner.half_extents - volumes[v].fade_distance;
      const Aabb a = world_aabb(inner);
      for (int iz = clamp_z(a.min.z); iz <= clamp_z(a.max.z); ++iz) {
        for (int ix = clamp_x(a.min.x); ix <= clamp_x(a.max.x); ++ix) buckets_[index(ix, iz)].push_back(v);
      }
    }
  }
  bool covered(const Vec3& p) const {
    for (const std::uint32_t v : buckets_[index(clamp_x(p.x), clamp_z(p.z))]) {
      if (inside_inner_box(volumes_[v], p, 1e-3f)) return true;
    }
    return false;
  }

 private:
  int clamp_x(float x) const { return std::clamp(static_cast<int>(std::floor((x - min_x_) / bucket_)), 0, nx_ - 1); }
  int clamp_z(float z) const { return std::clamp(static_cast<int>(std::floor((z - min_z_) / bucket_)), 0, nz_ - 1); }
  std::size_t index(int ix, int iz) const {
    return static_cast<std::size_t>(iz) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(ix);
  }
  const std::vector<VolumeDescription>& volumes_;
  float bucket_ = 8.0f, min_x_ = 0.0f, min_z_ = 0.0f;
  int nx_ = 1, nz_ = 1;
  std::vector<std::vector<std::uint32_t>> buckets_;
};

bool target_triangle(const Vec3& n, bool double_sided, bool followed, bool follow, float cos_slope) {
  return (!follow || followed) && detail::walkable_normal(n, double_sided, cos_slope);
}

double target_area(const Scene& scene, const std::vector<bool>& followed, bool follow, float cos_slope) {
  double area = 0.0;
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const Vec3 n = cross(mesh.positions[mesh.indices[3 * t + 1]] - mesh.positions[mesh.indices[3 * t]],
                           mesh.positions[mesh.indices[3 * t + 2]] - mesh.positions[mesh.indices[3 * t]]);
      const float len = length(n);
      if (len > 0.0f && target_triangle(n * (1.0f / len), scene.materials[mesh.material].double_sided, followed[m],
                                        follow, cos_slope)) {
        area += 0.5 * static_cast<double>(len);
      }
    }
  }
  return area;
}

// The accepted floor at p's height in its cell, else in a neighbouring cell (a surface's edge
// that covers no cell centre belongs to the floor beside it).
const Floor* accepted_floor_near(const Heightfield& hf, const Vec3& p, float tolerance) {
  int ix = 0, iz = 0;
  if (!hf.cell_of(p.x, p.z, ix, iz)) return nullptr;
  const Floor* own = hf.floor_near(ix, iz, p.y, tolerance);
  if (own != nullptr) return own->accepted ? own : nullptr;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int jx = ix + dx, jz = iz + dz;
      if (jx < 0 || jz < 0 || jx >= hf.nx || jz >= hf.nz) continue;
      const Floor* f = hf.floor_near(jx, jz, p.y, tolerance);
      if (f != nullptr && f->accepted) return f;
    }
  }
  return nullptr;
}

// Samples the target surface: counts each point as kept (an accepted floor at its height) and
// covered (inside an inner box), or dropped.
void measure_surface(const Scene& scene, const Heightfield& hf, const AutoVolumeSettings& st,
                     const std::vector<bool>& followed, float slack_y, const InnerBoxIndex& index,
                     AutoVolumeReport& report) {
  const bool follow = !st.follow.empty();
  const float cos_slope = std::cos(st.max_slope_deg * kPi / 180.0f);
  const double total = target_area(scene, followed, follow, cos_slope);
  const double q = std::max(static_cast<double>(hf.cell), std::sqrt(total / kMaxCoverageSamples));
  const float tolerance = st.step_height_m + slack_y;
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const Vec3& a = mesh.positions[mesh.indices[3 * t]];
      const Vec3 e1 = mesh.positions[mesh.indices[3 * t + 1]] - a, e2 = mesh.positions[mesh.indices[3 * t + 2]] - a;
      const Vec3 n = cross(e1, e2);
      const float len = length(n);
      if (!(len > 0.0f) || !target_triangle(n * (1.0f / len), scene.materials[mesh.material].double_sided, followed[m],
                                            follow, cos_slope))
        continue;
      const double area = 0.5 * static_cast<double>(len);
      const int k = static_cast<int>(std::clamp(std::ceil(std::sqrt(2.0 * area) / q), 1.0, 256.0));
      const double weight = area / (0.5 * k * (k + 1));
      for (int i = 0; i < k; ++i) {
        for (int j = 0; j < k - i; ++j) {
          const float u = (static_cast<float>(i) + 1.0f / 3.0f) / static_cast<float>(k);
          const float v = (static_cast<float>(j) + 1.0f / 3.0f) / static_cast<float>(k);
          const Vec3 p = a + e1 * u + e2 * v;
          const Floor* f = accepted_floor_near(hf, p, tolerance);
          if (f == nullptr || !in_region(st.region, p)) {
            report.dropped_area_m2 += weight;
            continue;
          }
          report.target_area_m2 += weight;
          if (index.covered(p)) report.covered_area_m2 += weight;
        }
      }
    }
  }
}

// The path's share inside inner boxes, sampled every 0.25 m at the surface under it.
void measure_path(const Heightfield& hf, const AutoVolumeSettings& st, const InnerBoxIndex& index,
                  AutoVolumeReport& report) {
  const Polyline line(st.path);
  const auto n = static_cast<int>(std::ceil(line.length_m() / 0.25f));
  const double piece = static_cast<double>(line.length_m()) / n;
  for (int i = 0; i < n; ++i) {
    const Vec3 q = line.at(line.length_m() * (static_cast<float>(i) + 0.5f) / static_cast<float>(n));
    if (!in_region(st.region, q)) continue;
    float ground = 0.0f, ceiling = 0.0f;
    path_ground(hf, q, ground, ceiling);
    report.target_area_m2 += piece;
    if (index.covered({q.x, ground, q.z})) report.covered_area_m2 += piece;
  }
}

Aabb volumes_bounds(const std::vector<VolumeDescription>& volumes) {
  Aabb b{{1e30f, 1e30f, 1e30f}, {-1e30f, -1e30f, -1e30f}};
  for (const VolumeDescription& v : volumes) {
    const Aabb a = world_aabb(v.box);
    b.min = min(b.min, a.min);
    b.max = max(b.max, a.max);
  }
  return b;
}

std::string some_names(const Scene& scene) {
  std::string meshes, materials;
  for (std::size_t i = 0; i < std::min<std::size_t>(scene.meshes.size(), 8); ++i) {
    meshes += (i ? ", '" : "'") + scene.meshes[i].name + "'";
  }
  for (std::size_t i = 0; i < std::min<std::size_t>(scene.materials.size(), 8); ++i) {
    materials += (i ? ", '" : "'") + scene.materials[i].name + "'";
  }
  return "meshes: " + meshes + (scene.meshes.size() > 8 ? ", ..." : "") + "; materials: " + materials +
         (scene.materials.size() > 8 ? ", ..." : "");
}

Status check_range(float v, float lo, float hi, const char* name) {
  if (std::isfinite(v) && v >= lo && v <= hi) return Ok{};
  return Error{"", name, "must be a finite number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
               ErrorKind::invalid_argument};
}

}  // namespace

Status validate_auto_volume_settings(const AutoVolumeSettings& s) {
  for (const Status& st :
       {check_range(s.max_slope_deg, 0.0f, 89.0f, "max_slope_deg"),
        check_range(s.agent_height_m, 0.1f, 50.0f, "agent_height_m"),
        check_range(s.step_height_m, 0.01f, 10.0f, "step_height_m"),
        check_range(s.min_island_m2, 0.0f, 1e9f, "min_island_m2"),
        check_range(s.roof_reach_m, 0.0f, 1000.0f, "roof_reach_m"), check_range(s.cell_m, 0.0f, 100.0f, "cell_m"),
        check_range(s.band_low_m, -50.0f, 50.0f, "band_low_m"),
        check_range(s.band_high_m, s.band_low_m + 0.2f, 200.0f, "band_high_m"),
        check_range(s.ceiling_margin_m, 0.0f, 5.0f, "ceiling_margin_m"),
        check_range(s.near_height_m, 0.2f, 200.0f, "near_height_m"),
        check_range(s.spacing_m, 0.25f, 100.0f, "spacing_m"),
        check_range(s.spacing_up_m, 0.25f, 100.0f, "spacing_up_m"),
        check_range(s.open_spacing_factor, 1.0f, 16.0f, "open_spacing_factor"),
        check_range(s.tile_m, 2.0f, 1000.0f, "tile_m"),
        check_range(s.segment_length_m, 2.0f, 1000.0f, "segment_length_m"),
        check_range(s.path_half_width_m, 0.1f, 1000.0f, "path_half_width_m"),
        check_range(s.fade_m, 0.05f, 50.0f, "fade_m"), check_range(s.fade_up_m, 0.05f, 50.0f, "fade_up_m")}) {
    if (!st.ok()) return st;
  }
  if (s.cell_m > 0.0f && s.cell_m < 0.05f)
    return Error{"", "cell_m", "must be 0 (automatic) or at least 0.05", ErrorKind::invalid_argument};
  if (s.region) {
    if (!within_world_limit(s.region->min) || !within_world_limit(s.region->max) ||
        !(s.region->min.x < s.region->max.x && s.region->min.y < s.region->max.y && s.region->min.z < s.region->max.z))
      return Error{"", "region", "must have min < max on every axis, within 1e6 m of the origin",
                   ErrorKind::invalid_argument};
  }
  if (s.path.size() == 1) return Error{"", "path", "needs at least 2 points", ErrorKind::invalid_argument};
  for (std::size_t i = 0; i < s.path.size(); ++i) {
    if (!within_world_limit(s.path[i]))
      return Error{"", "path[" + std::to_string(i) + "]", "must be within 1e6 m of the origin",
                   ErrorKind::invalid_argument};
  }
  for (const std::string& name : s.follow) {
    if (name.empty()) return Error{"", "follow", "names must not be empty", ErrorKind::invalid_argument};
  }
  return Ok{};
}

const char* to_string(AutoVolumeKind kind) {
  switch (kind) {
    case AutoVolumeKind::ground: return "ground";
    case AutoVolumeKind::interior: return "interior";
    case AutoVolumeKind::road: return "road";
    case AutoVolumeKind::tunnel: return "tunnel";
    case AutoVolumeKind::path: return "path";
  }
  return "?";
}

std::uint64_t AutoVolumePlacement::probe_count() const {
  std::uint64_t n = 0;
  for (const VolumeDescription& v : volumes) n += v.density.count();
  return n;
}

std::size_t AutoVolumePlacement::count(AutoVolumeKind kind) const {
  return static_cast<std::size_t>(std::count(kinds.begin(), kinds.end(), kind));
}

namespace {

AutoVolumePlacement place_at_scale(const Heightfield& hf, const AutoVolumeSettings& st, float scale) {
  Placer placer(hf, st, scale);
  if (!st.path.empty()) placer.place_path(st.path);
  if (!st.follow.empty()) placer.place_followed();
  if (st.path.empty() && st.follow.empty()) placer.place_ground();
  return placer.take();
}

}  // namespace

Result<AutoVolumePlacement> auto_place_volumes(const Scene& scene, const AutoVolumeSettings& st) {
  if (Status s = validate_auto_volume_settings(st); !s.ok()) {
    Error e = s.error();
    e.file = "auto volume settings";
    return e;
  }
  auto fail = [&](const std::string& message, ErrorKind kind) { return Error{scene.source, "", message, kind}; };
  if (Status s = validate_scene(scene); !s.ok()) {
    Error e = s.error();
    e.file = scene.source;
    return e;
  }
  const std::vector<bool> followed = detail::followed_meshes(scene, st.follow);
  const auto followed_count = static_cast<std::size_t>(std::count(followed.begin(), followed.end(), true));
  if (!st.follow.empty() && followed_count == 0) {
    std::string names;
    for (const std::string& n : st.follow) names += (names.empty() ? "'" : ", '") + n + "'";
    return fail("no mesh or material name contains " + names + " (" + some_names(scene) + ")",
                ErrorKind::invalid_argument);
  }
  if (!scene.has_geometry()) return fail("the scene has no geometry to place volumes over", ErrorKind::malformed);
  const float cell = detail::choose_cell_size(detail::placement_extent(scene, st, followed), st);
  const Heightfield hf = detail::build_heightfield(scene, st, followed, !st.follow.empty(), cell);
  float scale = 1.0f;
  AutoVolumePlacement placed = place_at_scale(hf, st, scale);
  while (st.probe_budget > 0 && placed.probe_count() > st.probe_budget) {
    if (st.spacing_m * scale >= kMaxBudgetSpacing) {
      return fail("a budget of " + std::to_string(st.probe_budget) +
                      " probes cannot be met: " + std::to_string(placed.probe_count()) +
                      " probes at 50 m spacing (give a region or a larger budget)",
                  ErrorKind::limit);
    }
    const double excess = static_cast<double>(placed.probe_count()) / static_cast<double>(st.probe_budget);
    scale = std::min(kMaxBudgetSpacing / st.spacing_m,
                     scale * static_cast<float>(std::clamp(std::sqrt(excess), 1.05, 2.0)));
    placed = place_at_scale(hf, st, scale);
  }
  if (placed.volumes.empty()) {
    return fail(
        st.follow.empty() && st.path.empty()
            ? "no walkable surface to place volumes over (none faces up within the slope with the agent "
              "height free above it, or all lie outside the region or in islands too small)"
            : "no volume placed: the followed surface or the path lies outside the region or has no room above it",
        ErrorKind::malformed);
  }
  if (placed.volumes.size() > kMaxVolumes) {
    return fail(std::to_string(placed.volumes.size()) + " volumes, more than the limit of " +
                    std::to_string(kMaxVolumes) + ": give a region, or larger tiles or pieces",
                ErrorKind::limit);
  }
  for (const VolumeDescription& v : placed.volumes) {
    if (v.density.count() > kMaxProbesPerVolume) {
      return fail(v.name + " would hold " + std::to_string(v.density.count()) + " probes, more than the limit of " +
                      std::to_string(kMaxProbesPerVolume) + " a volume: raise the spacing or shorten the pieces",
                  ErrorKind::limit);
    }
  }
  AutoVolumeReport& report = placed.report;
  report.cell_m = cell;
  report.spacing_scale = scale;
  report.followed_meshes = followed_count;
  for (const Floor& f : hf.floors) report.floors += f.accepted ? 1 : 0;
  const InnerBoxIndex index(placed.volumes, volumes_bounds(placed.volumes));
  if (st.path.empty()) {
    measure_surface(scene, hf, st, followed, slope_slack(hf.cell, st.max_slope_deg), index, report);
  } else {
    measure_path(hf, st, index, report);
  }
  return placed;
}

Result<std::vector<Vec3>> read_path_json_from_memory(std::span<const std::uint8_t> bytes, const std::string& name) {
  const detail::JsonPath root{&name, ""};
  Result<detail::Json> doc = detail::parse_json(bytes, root);
  if (!doc.ok()) return doc.error();
  const detail::Json* list = &*doc;
  detail::JsonPath where = root;
  if (doc->is_object()) {
    for (const auto& [key, value] : doc->items()) {
      if (key != "points") return root.member(key).error("unknown field (a path file has \"points\" only)");
    }
    list = detail::find_member(*doc, "points");
    where = root.member("points");
    if (list == nullptr) return root.error("no \"points\": expected {\"points\": [[x, y, z], ...]}");
  }
  if (!list->is_array()) return where.error("expected an array of points, found " + detail::describe_kind(*list));
  if (list->size() < 2) return where.error("a path needs at least 2 points");
  if (list->size() > (1u << 20)) return where.error("more than 1048576 points", ErrorKind::limit);
  std::vector<Vec3> points;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const detail::JsonPath at = where.index(i);
    const detail::Json& p = (*list)[i];
    if (!p.is_array() || p.size() != 3) return at.error("expected [x, y, z], found " + detail::describe_kind(p));
    Vec3 v;
    for (int k = 0; k < 3; ++k) {
      Result<float> c = detail::read_float(p[static_cast<std::size_t>(k)], at);
      if (!c.ok()) return c.error();
      v[k] = *c;
    }
    if (!within_world_limit(v)) return at.error("must be within 1e6 m of the origin", ErrorKind::limit);
    points.push_back(v);
  }
  return points;
}

Result<std::vector<Vec3>> read_path_json(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{name, {}, "is a folder, not a path file", ErrorKind::io};
  auto bytes = read_file(name, std::size_t{64} << 20);
  if (!bytes) return Error{name, {}, bytes.error().message, bytes.error().kind};
  return read_path_json_from_memory(*bytes, name);
}

Result<std::vector<Vec3>> camera_path(const Scene& scene) {
  std::vector<Vec3> points;
  for (const Camera& c : scene.cameras) points.push_back(c.position);
  if (points.size() < 2) {
    return Error{scene.source, "cameras",
                 "a camera path needs at least 2 cameras, the scene has " + std::to_string(points.size()),
                 ErrorKind::invalid_argument};
  }
  return points;
}

}  // namespace probekit::scene
