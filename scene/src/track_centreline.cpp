// The track centreline: uniform-arc-length samples of a closed curve and the road frame between
// them (track.h). The curve itself is built in track.cpp.
#include <algorithm>
#include <cmath>

#include "probekit/runtime/core/assert.h"
#include "probekit/scene/track.h"

namespace probekit::scene {

TrackCentreline::TrackCentreline(std::vector<Vec3> points, std::vector<float> banks, float plan_length)
    : points_(std::move(points)), banks_(std::move(banks)), length_(plan_length) {
  PROBEKIT_ASSERT(points_.size() >= 4 && banks_.size() == points_.size() && plan_length > 0.0f,
                  "a centreline needs four points, one bank per point and a positive length");
  spacing_ = length_ / static_cast<float>(points_.size());
  const std::size_t n = points_.size();
  tangents_.resize(n);
  // Central differences: second-order accurate and symmetric, so the frame does not lag.
  for (std::size_t i = 0; i < n; ++i) {
    tangents_[i] = normalize(points_[(i + 1) % n] - points_[(i + n - 1) % n]);
  }
}

float TrackCentreline::wrap(float s) const {
  if (!(length_ > 0.0f) || !std::isfinite(s)) return 0.0f;
  float w = std::fmod(s, length_);
  if (w < 0.0f) w += length_;
  return w >= length_ ? 0.0f : w;
}

TrackFrame TrackCentreline::frame(float s) const {
  TrackFrame f;
  f.s = wrap(s);
  const std::size_t n = points_.size();
  const float u = f.s / spacing_;
  std::size_t i = static_cast<std::size_t>(u);
  if (i >= n) i = n - 1;
  const float t = std::clamp(u - static_cast<float>(i), 0.0f, 1.0f);
  const std::size_t j = (i + 1) % n;
  f.position = points_[i] * (1.0f - t) + points_[j] * t;
  f.tangent = normalize(tangents_[i] * (1.0f - t) + tangents_[j] * t);
  f.bank = banks_[i] * (1.0f - t) + banks_[j] * t;
  const Vec3 world_up{0.0f, 1.0f, 0.0f};
  f.flat_right = normalize(cross(f.tangent, world_up));
  const Vec3 up_flat = cross(f.flat_right, f.tangent);
  f.right = normalize(f.flat_right * std::cos(f.bank) + up_flat * std::sin(f.bank));
  f.up = normalize(cross(f.right, f.tangent));
  return f;
}

Vec3 TrackCentreline::surface_point(float s, float lateral) const {
  const TrackFrame f = frame(s);
  return f.position + f.right * lateral;
}

float TrackCentreline::length_3d() const {
  double total = 0.0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    total += static_cast<double>(probekit::length(points_[(i + 1) % points_.size()] - points_[i]));
  }
  return static_cast<float>(total);
}

}  // namespace probekit::scene
