// Box downscaling by an integer factor, fed with the source image's rows top to bottom in bands
// of any size, so that a picture of a large image never needs a second full-size copy of it
// (hdr_report.cpp). Each block sums in double in source order (rows, then columns), so the result
// is the same whatever the band size, and the same as filtering the whole image at once.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <vector>

namespace probekit::io::detail {

// The blocks: max(1, size / factor) per axis; block (bx, by) covers source columns
// [bx f, min(w, (bx + 1) f)) and likewise rows. Source pixels past the last whole block are left
// out (at most factor - 1 columns and rows), unless the image is smaller than one block.
struct BlockGrid {
  int width = 0, height = 0, factor = 1;
  int out_width = 0, out_height = 0;

  BlockGrid(int w, int h, int f)
      : width(w), height(h), factor(f), out_width(std::max(1, w / f)), out_height(std::max(1, h / f)) {}

  // The smallest factor that fits w x h into max_w x max_h.
  static int factor_to_fit(int w, int h, int max_w, int max_h) {
    const int fw = (w + std::max(max_w, 1) - 1) / std::max(max_w, 1);
    const int fh = (h + std::max(max_h, 1) - 1) / std::max(max_h, 1);
    return std::max({1, fw, fh});
  }

  int columns() const { return std::min(width, out_width * factor); }  // source columns in a block
  int block_pixels(int bx, int by) const {
    return (std::min(width, (bx + 1) * factor) - bx * factor) * (std::min(height, (by + 1) * factor) - by * factor);
  }
};

// Calls add(block column, pixel index in the band) for every pixel of the band's rows that lies
// in a block, and finish(block row) after the last source row of each block row. The band is
// `rows` whole rows starting at source row y0.
template <class Add, class Finish>
void walk_blocks(const BlockGrid& g, int y0, int rows, Add&& add, Finish&& finish) {
  const int columns = g.columns();
  for (int r = 0; r < rows; ++r) {
    const int y = y0 + r;
    const int by = y / g.factor;
    if (by >= g.out_height) return;
    const std::size_t row_start = static_cast<std::size_t>(r) * static_cast<std::size_t>(g.width);
    for (int x = 0; x < columns; ++x) add(x / g.factor, row_start + static_cast<std::size_t>(x));
    if (y + 1 == std::min(g.height, (by + 1) * g.factor)) finish(by);
  }
}

// Mean RGB of each block, one block row at a time: add_rows hands each finished row of the
// result (out_width RGB floats) to sink(block row, row).
class BoxDownscale {
 public:
  explicit BoxDownscale(const BlockGrid& grid)
      : grid_(grid), sums_(static_cast<std::size_t>(grid.out_width) * 3, 0.0),
        row_(static_cast<std::size_t>(grid.out_width) * 3) {}

  const BlockGrid& grid() const { return grid_; }

  // rgb: the band's rows, 3 floats a pixel.
  template <class Sink>
  void add_rows(int y0, std::span<const float> rgb, Sink&& sink) {
    const int rows = static_cast<int>(rgb.size() / (static_cast<std::size_t>(grid_.width) * 3));
    walk_blocks(
        grid_, y0, rows,
        [&](int bx, std::size_t i) {
          double* s = &sums_[static_cast<std::size_t>(bx) * 3];
          for (std::size_t c = 0; c < 3; ++c) s[c] += static_cast<double>(rgb[3 * i + c]);
        },
        [&](int by) {
          for (int bx = 0; bx < grid_.out_width; ++bx) {
            const int n = grid_.block_pixels(bx, by);
            for (std::size_t c = 0; c < 3; ++c) {
              const std::size_t k = static_cast<std::size_t>(bx) * 3 + c;
              row_[k] = static_cast<float>(sums_[k] / n);
            }
          }
          sink(by, std::span<const float>(row_));
          std::fill(sums_.begin(), sums_.end(), 0.0);
        });
  }

 private:
  BlockGrid grid_;
  std::vector<double> sums_;  // the block row being summed
  std::vector<float> row_;
};

// A sink for BoxDownscale::add_rows that appends the rows to pixels (the whole downscaled image).
inline auto append_rows_to(std::vector<float>& pixels) {
  return [&pixels](int, std::span<const float> row) { pixels.insert(pixels.end(), row.begin(), row.end()); };
}

}  // namespace probekit::io::detail
