// A top-down picture of a probe world's volumes, so a person can see the layout: each volume's
// footprint in its own colour, shaded by its fade weight (full colour in the inner box, fading
// out to the outer box), outer and inner box outlines, and the probes as dots: a dot stands for
// every probe in its vertical column, green when all are valid, red when all are invalid, amber
// when the column holds both. Drawn by `probekit volumes render` and the demo's maps.
//
// View: looking down -Y (glTF's up axis) with -Z at the top of the picture, so +X is to the
// right and +Z is down. A pixel shows the whole vertical column above and below it: a volume
// covers the pixel when the vertical line through the pixel centre passes through its box, and
// the shading uses the largest fade weight on that line. Volumes are drawn lowest priority
// first, so higher ones lie on top. Grid lines every `grid_spacing` metres (1, 2 or 5 times a
// power of ten, about ten across the picture).
//
// The image holds display values in [0, 1] (sRGB-encoded, ready to quantise: to_rgb8), not
// linear radiance: it is a diagram. Deterministic. The cost is about
// pixels * (volumes over a pixel) * 9 fade evaluations: a second or less for 1024 pixels across.
// When volumes overlap so much that this would exceed about 2^24 column tests (and 8 per pixel
// of the picture), the picture is drawn smaller than max_size until it fits, down to 16 pixels
// (WorldPicture::reduced): the cost stays linear in the number of volumes.
#pragma once

#include <optional>
#include <vector>

#include "probekit/io/image.h"
#include "probekit/io/png.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit::io {

struct WorldPictureSettings {
  int max_size = 1024;   // pixels along the longer side, 16..8192
  float margin = 0.05f;  // empty border, as a fraction of the world's larger extent
  bool draw_probes = true;
  // The part of the world to show (its x and z ranges; y is ignored): a zoomed view. Empty:
  // the bounds of all volumes.
  std::optional<Aabb> region;
};

struct WorldPicture {
  ImageRgb image;
  float min_x = 0.0f;  // world x at the left edge of the picture
  float min_z = 0.0f;  // world z at the top edge
  float metres_per_pixel = 1.0f;
  float grid_spacing = 1.0f;         // metres between grid lines
  bool probes_drawn = false;         // false when probes would be closer than 3 pixels apart (or off)
  std::vector<Vec3> volume_colours;  // the colour of each volume (display values)
  bool reduced = false;              // drawn smaller than max_size: the volumes overlap too much
};

// The colour of volume i (golden-ratio hues, the same in every picture).
Vec3 volume_colour(std::size_t index);

// Renders the picture. The world must pass validate_world (asserted).
WorldPicture render_world_top_down(const ProbeWorld& world, const WorldPictureSettings& settings = {});

// Display values in [0, 1] to 8-bit (clamped, rounded).
ImageRgb8 to_rgb8(const ImageRgb& image);

}  // namespace probekit::io
