// Top-down diagram of a probe world (world_picture.h): a vertical-line / box slab test per pixel
// and volume, the fade weight sampled along the line, outlines from coverage masks.
#include "probekit/io/world_picture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "probekit/runtime/core/assert.h"

namespace probekit::io {

namespace {

constexpr Vec3 kBackground{0.07f, 0.07f, 0.08f};
constexpr Vec3 kGrid{0.13f, 0.13f, 0.15f};
constexpr Vec3 kValid{0.25f, 0.95f, 0.35f};
constexpr Vec3 kInvalid{1.0f, 0.15f, 0.15f};
constexpr Vec3 kMixed{1.0f, 0.7f, 0.1f};  // a column with valid and invalid probes
constexpr int kLineSamples = 9;
// The drawing of the volumes costs a column test per pixel of every volume's pixel box: pixels x
// (volumes over a pixel). Volumes stacked on one spot made that pixels x volumes (4096 of them
// took five minutes at 1024 pixels). Past this many column tests, and past kMaxMeanOverlap per
// pixel of the picture, the picture is drawn smaller until it fits (WorldPicture::reduced).
constexpr std::uint64_t kCoverageBudget = std::uint64_t{1} << 24;
constexpr std::uint64_t kMaxMeanOverlap = 8;

Vec3 lerp3(const Vec3& a, const Vec3& b, float t) { return a + (b - a) * t; }

Vec3 hsv(float h, float s, float v) {
  const float i = std::floor(h * 6.0f);
  const float f = h * 6.0f - i;
  const float p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (static_cast<int>(i) % 6) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

// Where the vertical line through (x, z) meets the box: parameters along local space, or false.
struct Column {
  Vec3 origin;  // local point at world y = 0
  Vec3 dir;     // local direction of world +Y
  float t0, t1;
};

bool column_hit(const ProbeVolume& v, float x, float z, Column& c) {
  c.origin = world_to_local(v.box, {x, 0.0f, z});
  c.dir = transpose(to_mat3(v.box.rotation)) * Vec3{0, 1, 0};
  c.t0 = -INFINITY;
  c.t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    const float h = v.box.half_extents[a];
    if (std::fabs(c.dir[a]) < 1e-7f) {
      if (std::fabs(c.origin[a]) >= h) return false;
      continue;
    }
    float ta = (-h - c.origin[a]) / c.dir[a], tb = (h - c.origin[a]) / c.dir[a];
    if (ta > tb) std::swap(ta, tb);
    c.t0 = std::max(c.t0, ta);
    c.t1 = std::min(c.t1, tb);
  }
  return c.t0 < c.t1;
}

float column_weight(const ProbeVolume& v, const Column& c) {
  float best = 0.0f;
  for (int k = 0; k < kLineSamples; ++k) {
    const float t = c.t0 + (c.t1 - c.t0) * (static_cast<float>(k) + 0.5f) / kLineSamples;
    best = std::max(best, volume_fade_weight(c.origin + c.dir * t, v.box.half_extents, v.fade_distance));
  }
  return best;
}

float nice_spacing(float extent) {
  const float raw = extent / 10.0f;
  const float p = std::pow(10.0f, std::floor(std::log10(raw)));
  for (const float m : {1.0f, 2.0f, 5.0f}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0f * p;
}

// The picture's frame: the region (the volumes' bounds unless given), its scale and origin,
// max_size pixels along the longer side.
WorldPicture frame_picture(const ProbeWorld& world, const WorldPictureSettings& settings, int max_size) {
  WorldPicture pic;
  Aabb bounds{{-5, 0, -5}, {5, 0, 5}};
  for (std::size_t v = 0; v < world.volumes.size(); ++v) {
    const Aabb a = world_aabb(world.volumes[v].box);
    bounds = v == 0 ? a : Aabb{min(bounds.min, a.min), max(bounds.max, a.max)};
  }
  if (settings.region) bounds = *settings.region;
  const float ex = std::max(bounds.max.x - bounds.min.x, 1e-3f), ez = std::max(bounds.max.z - bounds.min.z, 1e-3f);
  const float larger = std::max(ex, ez);
  const float margin = std::clamp(settings.margin, 0.0f, 1.0f) * larger;
  pic.metres_per_pixel = (larger + 2 * margin) / static_cast<float>(max_size);
  const int width = std::max(16, static_cast<int>(std::ceil((ex + 2 * margin) / pic.metres_per_pixel)));
  const int height = std::max(16, static_cast<int>(std::ceil((ez + 2 * margin) / pic.metres_per_pixel)));
  pic.min_x = 0.5f * (bounds.min.x + bounds.max.x) - 0.5f * static_cast<float>(width) * pic.metres_per_pixel;
  pic.min_z = 0.5f * (bounds.min.z + bounds.max.z) - 0.5f * static_cast<float>(height) * pic.metres_per_pixel;
  pic.grid_spacing = nice_spacing(larger + 2 * margin);
  pic.image = ImageRgb(width, height);
  return pic;
}

// Background and grid: a pixel is on a grid line when a multiple of the spacing falls inside it.
void draw_grid(WorldPicture& pic) {
  const float mpp = pic.metres_per_pixel;
  for (int y = 0; y < pic.image.height; ++y) {
    const float z0 = pic.min_z + static_cast<float>(y) * mpp;
    const bool row_line = std::floor(z0 / pic.grid_spacing) != std::floor((z0 + mpp) / pic.grid_spacing);
    for (int x = 0; x < pic.image.width; ++x) {
      const float x0 = pic.min_x + static_cast<float>(x) * mpp;
      const bool col_line = std::floor(x0 / pic.grid_spacing) != std::floor((x0 + mpp) / pic.grid_spacing);
      pic.image.set(x, y, row_line || col_line ? kGrid : kBackground);
    }
  }
}

// The pixels a volume's footprint can touch, with a one-pixel border for its outline, clamped
// to the picture (inclusive bounds).
struct PixelBox {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  std::uint64_t area() const {
    return static_cast<std::uint64_t>(x1 - x0 + 1) * static_cast<std::uint64_t>(y1 - y0 + 1);
  }
};

PixelBox pixel_box(const WorldPicture& pic, const OrientedBox& box) {
  const float mpp = pic.metres_per_pixel;
  const int width = pic.image.width, height = pic.image.height;
  const Aabb a = world_aabb(box);
  PixelBox b;
  b.x0 = std::clamp(static_cast<int>(std::floor((a.min.x - pic.min_x) / mpp)) - 1, 0, width - 1);
  b.x1 = std::clamp(static_cast<int>(std::ceil((a.max.x - pic.min_x) / mpp)) + 1, 0, width - 1);
  b.y0 = std::clamp(static_cast<int>(std::floor((a.min.z - pic.min_z) / mpp)) - 1, 0, height - 1);
  b.y1 = std::clamp(static_cast<int>(std::ceil((a.max.z - pic.min_z) / mpp)) + 1, 0, height - 1);
  return b;
}

// The column tests drawing every volume takes.
std::uint64_t coverage_work(const WorldPicture& pic, const ProbeWorld& world) {
  std::uint64_t work = 0;
  for (const ProbeVolume& v : world.volumes) work += pixel_box(pic, v.box).area();
  return work;
}

// Per pixel of one volume's pixel box: -1 where the volume does not cover the pixel, else the
// largest fade weight on the pixel's vertical line.
class CoverageMap {
 public:
  CoverageMap(const WorldPicture& pic, const ProbeVolume& v) {
    const float mpp = pic.metres_per_pixel;
    const PixelBox b = pixel_box(pic, v.box);
    x0_ = b.x0;
    x1_ = b.x1;
    y0_ = b.y0;
    y1_ = b.y1;
    weight_.resize(static_cast<std::size_t>(x1_ - x0_ + 1) * static_cast<std::size_t>(y1_ - y0_ + 1));
    for (int y = y0_; y <= y1_; ++y) {
      for (int x = x0_; x <= x1_; ++x) {
        const float wx = pic.min_x + (static_cast<float>(x) + 0.5f) * mpp;
        const float wz = pic.min_z + (static_cast<float>(y) + 0.5f) * mpp;
        Column c;
        weight_[index(x, y)] = column_hit(v, wx, wz, c) ? column_weight(v, c) : -1.0f;
      }
    }
  }
  int x0() const { return x0_; }
  int x1() const { return x1_; }
  int y0() const { return y0_; }
  int y1() const { return y1_; }
  float weight(int x, int y) const { return weight_[index(x, y)]; }
  // Inside the pixel box with a weight of at least threshold.
  bool covered(int x, int y, float threshold) const {
    return x >= x0_ && x <= x1_ && y >= y0_ && y <= y1_ && weight(x, y) >= threshold;
  }
  bool on_edge(int x, int y, float threshold) const {
    return !covered(x - 1, y, threshold) || !covered(x + 1, y, threshold) || !covered(x, y - 1, threshold) ||
           !covered(x, y + 1, threshold);
  }

 private:
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y - y0_) * static_cast<std::size_t>(x1_ - x0_ + 1) +
           static_cast<std::size_t>(x - x0_);
  }
  int x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0;
  std::vector<float> weight_;
};

// One volume: its outer outline, its inner (fade-free) outline and the fade as a tint.
void draw_volume(WorldPicture& pic, const ProbeVolume& v, const Vec3& colour) {
  const CoverageMap map(pic, v);
  for (int y = map.y0(); y <= map.y1(); ++y) {
    for (int x = map.x0(); x <= map.x1(); ++x) {
      const float w = map.weight(x, y);
      if (w < 0.0f) continue;
      const bool outer_edge = map.on_edge(x, y, 0.0f);
      const bool inner_edge = w >= 0.999f && map.on_edge(x, y, 0.999f);
      Vec3 p = pic.image.at(x, y);
      if (outer_edge) {
        p = colour;
      } else if (inner_edge) {
        p = lerp3(colour, Vec3{1, 1, 1}, 0.6f);
      } else {
        // The fade shows as the tint's strength: a faint wash at the outer box, full in the inner box.
        p = lerp3(p, colour * 0.55f, 0.15f + 0.7f * w);
      }
      pic.image.set(x, y, p);
    }
  }
}

// Volumes in drawing order: by priority, so higher priorities draw over lower ones.
std::vector<std::size_t> draw_order(const ProbeWorld& world) {
  std::vector<std::size_t> order(world.volumes.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return world.volumes[a].priority < world.volumes[b].priority; });
  return order;
}

// The smallest horizontal distance between neighbouring probes, in pixels.
float probe_spacing_pixels(const ProbeWorld& world, float mpp) {
  float spacing_px = INFINITY;
  for (const ProbeVolume& v : world.volumes) {
    const Mat3 r = to_mat3(v.box.rotation);
    for (int a = 0; a < 3; ++a) {
      if (v.density[a] < 2) continue;
      const Vec3 step = r.column(a) * (2 * v.box.half_extents[a] / static_cast<float>(v.density[a] - 1));
      const float horizontal = std::sqrt(step.x * step.x + step.z * step.z);
      // A mostly vertical axis stacks its probes in one column: it does not crowd the picture.
      if (horizontal < 0.5f * length(step)) continue;
      if (horizontal > 1e-3f * mpp) spacing_px = std::min(spacing_px, horizontal / mpp);
    }
  }
  return spacing_px;
}

// Per pixel: bit 0 set when a valid probe covers it, bit 1 when an invalid one does.
std::vector<std::uint8_t> probe_marks(const WorldPicture& pic, const ProbeWorld& world, int radius) {
  const int width = pic.image.width, height = pic.image.height;
  const float mpp = pic.metres_per_pixel;
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  for (const ProbeVolume& v : world.volumes) {
    for (std::uint32_t k = 0; k < v.density.z; ++k) {
      for (std::uint32_t j = 0; j < v.density.y; ++j) {
        for (std::uint32_t i = 0; i < v.density.x; ++i) {
          const bool valid = v.is_valid(v.probe_index(i, j, k));
          const Vec3 p = v.probe_position(i, j, k);
          const int px = static_cast<int>(std::floor((p.x - pic.min_x) / mpp));
          const int py = static_cast<int>(std::floor((p.z - pic.min_z) / mpp));
          for (int dy = -radius; dy <= radius; ++dy) {
            for (int dx = -radius; dx <= radius; ++dx) {
              if (px + dx >= 0 && px + dx < width && py + dy >= 0 && py + dy < height) {
                const std::size_t cell = static_cast<std::size_t>(py + dy) * static_cast<std::size_t>(width) +
                                         static_cast<std::size_t>(px + dx);
                seen[cell] = static_cast<std::uint8_t>(seen[cell] | (valid ? 1u : 2u));
              }
            }
          }
        }
      }
    }
  }
  return seen;
}

// Probes, when they are far enough apart to tell apart. A pixel shows every probe in its
// vertical column: green when all of them are valid, red when all are invalid, amber when the
// column holds both (a road volume whose bottom layer lies under the asphalt).
void draw_probes(WorldPicture& pic, const ProbeWorld& world) {
  const float spacing_px = probe_spacing_pixels(world, pic.metres_per_pixel);
  pic.probes_drawn = spacing_px >= 3.0f;
  if (!pic.probes_drawn) return;
  const int radius = spacing_px >= 16.0f ? 2 : (spacing_px >= 8.0f ? 1 : 0);
  const std::vector<std::uint8_t> seen = probe_marks(pic, world, radius);
  const int width = pic.image.width;
  for (int y = 0; y < pic.image.height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t cell =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      if (seen[cell] == 0) continue;
      pic.image.set(x, y, seen[cell] == 1 ? kValid : (seen[cell] == 2 ? kInvalid : kMixed));
    }
  }
}

// The frame at the size asked for, or smaller when overlapping volumes would make the drawing
// cost more than the budget (kCoverageBudget): the cost falls with the pixel count, so each step
// scales the size by the square root of budget / cost. At 16 pixels the cost is at most 256
// column tests a volume.
WorldPicture fitted_frame(const ProbeWorld& world, const WorldPictureSettings& settings) {
  const int asked = std::clamp(settings.max_size, 16, 8192);
  int size = asked;
  WorldPicture pic = frame_picture(world, settings, size);
  for (;;) {
    const std::uint64_t pixels = pic.image.pixels.size() / 3;
    const std::uint64_t budget = std::max(kCoverageBudget, kMaxMeanOverlap * pixels);
    const std::uint64_t work = coverage_work(pic, world);
    if (work <= budget || size == 16) break;
    const double scale = 0.9 * std::sqrt(static_cast<double>(budget) / static_cast<double>(work));
    size = std::max(16, std::min(size - 1, static_cast<int>(static_cast<double>(size) * scale)));
    pic = frame_picture(world, settings, size);
  }
  pic.reduced = size < asked;
  return pic;
}

}  // namespace

Vec3 volume_colour(std::size_t index) {
  const double h = std::fmod(0.11 + 0.6180339887498949 * static_cast<double>(index), 1.0);
  return hsv(static_cast<float>(h), 0.65f, 0.95f);
}

WorldPicture render_world_top_down(const ProbeWorld& world, const WorldPictureSettings& settings) {
  PROBEKIT_ASSERT(validate_world(world).ok(), "the world must pass validate_world");
  WorldPicture pic = fitted_frame(world, settings);
  draw_grid(pic);
  pic.volume_colours.resize(world.volumes.size());
  for (std::size_t v = 0; v < world.volumes.size(); ++v) pic.volume_colours[v] = volume_colour(v);
  for (const std::size_t v : draw_order(world)) draw_volume(pic, world.volumes[v], pic.volume_colours[v]);
  if (settings.draw_probes) draw_probes(pic, world);
  return pic;
}

ImageRgb8 to_rgb8(const ImageRgb& image) {
  ImageRgb8 out(image.width, image.height);
  for (std::size_t k = 0; k < image.pixels.size(); ++k) {
    const float v = std::clamp(image.pixels[k], 0.0f, 1.0f);
    out.pixels[k] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
  }
  return out;
}

}  // namespace probekit::io
