// The track centreline: uniform-arc-length samples of a closed curve, the road frame between
// them, resampling and the checks for untrusted samples (track_centreline.h). The procedural
// curve itself is built in track.cpp.
#include "probekit/scene/track_centreline.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "probekit/runtime/core/assert.h"
#include "probekit/scene/volume_description.h"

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

TrackCentreline resample_centreline(const TrackCentreline& line, float target_spacing) {
  PROBEKIT_ASSERT(target_spacing > 0.0f && line.sample_count() >= 4, "resampling needs a centreline and a spacing");
  const double count = std::round(static_cast<double>(line.length()) / static_cast<double>(target_spacing));
  const auto n = static_cast<std::size_t>(std::clamp(count, 4.0, static_cast<double>(kMaxCentrelinePoints)));
  std::vector<Vec3> points(n);
  std::vector<float> banks(n);
  for (std::size_t i = 0; i < n; ++i) {
    // In double so that the sample positions do not drift with i on long laps.
    const auto s =
        static_cast<float>(static_cast<double>(line.length()) * static_cast<double>(i) / static_cast<double>(n));
    const TrackFrame f = line.frame(s);
    points[i] = f.position;
    banks[i] = f.bank;
  }
  return TrackCentreline(std::move(points), std::move(banks), line.length());
}

Status validate_centreline(std::span<const Vec3> points, std::span<const float> banks, float plan_length) {
  auto fail = [](std::string element, std::string message) {
    return Error{"", std::move(element), std::move(message), ErrorKind::malformed};
  };
  auto point = [](std::size_t i) { return "points[" + std::to_string(i) + "]"; };
  const std::size_t n = points.size();
  if (n < 4) return fail("points", "a centreline needs at least 4 points, found " + std::to_string(n));
  if (n > kMaxCentrelinePoints) {
    return Error{"", "points", "more than " + std::to_string(kMaxCentrelinePoints) + " points", ErrorKind::limit};
  }
  if (banks.size() != n) {
    return fail("banks", "has " + std::to_string(banks.size()) + " entries for " + std::to_string(n) + " points");
  }
  if (!(std::isfinite(plan_length) && plan_length > 0.0f && plan_length <= kMaxCentrelineLength)) {
    return fail("plan_length", "must be a finite number above 0 and at most " +
                                   std::to_string(static_cast<int>(kMaxCentrelineLength)) + " m");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_finite(points[i]) || !within_world_limit(points[i])) {
      return fail(point(i), "must be finite and within 1e6 m of the origin");
    }
    if (!(std::fabs(banks[i]) < kPi / 2.0f)) {
      return fail("banks[" + std::to_string(i) + "]", "a bank must be finite and between -pi/2 and pi/2 radians");
    }
  }
  // In double: the differences of coordinates near 1e6 m lose nothing that matters here.
  auto d = [](float v) { return static_cast<double>(v); };
  // The unit central difference at i (what the tangent becomes), or an error.
  struct Direction {
    double x = 0.0, y = 0.0, z = 0.0;
  };
  auto direction = [&](std::size_t i, Direction* out) -> Status {
    const Vec3& prev = points[(i + n - 1) % n];
    const Vec3& next = points[(i + 1) % n];
    const double dx = d(next.x) - d(prev.x), dy = d(next.y) - d(prev.y), dz = d(next.z) - d(prev.z);
    const double horizontal = std::sqrt(dx * dx + dz * dz);
    if (!(horizontal >= 1e-3) || std::fabs(dy) > horizontal) {
      return fail(point(i), "the centreline is steeper than 45 degrees here or turns back on itself");
    }
    const double len = std::sqrt(horizontal * horizontal + dy * dy);
    *out = {dx / len, dy / len, dz / len};
    return Ok{};
  };
  Direction first, previous;
  double perimeter = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Direction t;
    if (Status s = direction(i, &t); !s) return s;
    if (i == 0) first = t;
    // Interpolated tangents stay well away from zero only if neighbours turn by less than 90 degrees.
    if (i > 0 && !(previous.x * t.x + previous.y * t.y + previous.z * t.z > 0.0)) {
      return fail(point(i - 1), "the centreline turns by 90 degrees or more before the next point");
    }
    if (i + 1 == n && !(t.x * first.x + t.y * first.y + t.z * first.z > 0.0)) {
      return fail(point(i), "the centreline turns by 90 degrees or more before the next point");
    }
    previous = t;
    const Vec3& next = points[(i + 1) % n];
    const double sx = d(next.x) - d(points[i].x), sz = d(next.z) - d(points[i].z);
    perimeter += std::sqrt(sx * sx + sz * sz);
  }
  const auto length = static_cast<double>(plan_length);
  if (!(std::fabs(perimeter - length) <= 0.1 * length)) {
    return fail("plan_length", "is " + std::to_string(length) + " m but the points' plan perimeter is " +
                                   std::to_string(perimeter) + " m (they must be spaced by plan arc length)");
  }
  return Ok{};
}

}  // namespace probekit::scene
