// Probe capture: jittered cubemap rays, path-traced radiance, 16F storage, SH projection, and
// first-hit statistics for the invalid-probe test (capture.h).
#include "probekit/bake/capture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/runtime/sh/project.h"

namespace probekit::bake {

namespace {

constexpr float kHalfMax = 65504.0f;

// The power of two that brings the largest texel value to at most half the half range (1 when it
// is there already). A power of two scales floats exactly, so dividing it back out of the SH
// gives the SH of the unscaled cube; the headroom keeps rounding to half below infinity.
float pre_exposure(std::span<const float> texels) {
  float peak = 0.0f;
  for (const float v : texels) {
    if (std::isfinite(v)) peak = std::max(peak, std::fabs(v));
  }
  constexpr float kTarget = 0.5f * kHalfMax;
  if (!(peak > kTarget)) return 1.0f;
  int exponent = 0;
  std::frexp(peak / kTarget, &exponent);
  return std::ldexp(1.0f, -exponent);
}

// texels * exposure to half, saturating to the half range (infinities, and values beyond the
// range when the exposure is 1); returns how many values saturated. scaled is scratch.
std::uint32_t convert_to_half(std::span<const float> texels, float exposure, std::span<std::uint16_t> out,
                              std::vector<float>& scaled) {
  std::uint32_t saturated = 0;
  scaled.resize(texels.size());
  for (std::size_t i = 0; i < texels.size(); ++i) {
    float v = texels[i] * exposure;
    if (v > kHalfMax) {
      v = kHalfMax;
      ++saturated;
    } else if (v < -kHalfMax) {
      v = -kHalfMax;
      ++saturated;
    }
    scaled[i] = v;
  }
  float_to_half_batch(scaled, out);
  return saturated;
}

int stratum_side(int samples) {
  const int k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(samples))));
  return k * k == samples ? k : 0;
}

void add_first_hit(CaptureStats& stats, const PrimaryHit& ph, const Vec3& dir, float reach) {
  ++stats.rays;
  if (!ph.hit) return;
  ++stats.hits;
  if (ph.distance <= stats.enclosure) ++stats.near_hits;
  if (ph.back_face) {
    ++stats.back_hits;
    if (ph.distance < stats.nearest_back) {
      stats.nearest_back = ph.distance;
      stats.nearest_back_direction = dir;
    }
    return;
  }
  if (ph.distance <= reach) ++stats.front_hits_in_reach;
  if (ph.distance < stats.nearest_front) {
    stats.nearest_front = ph.distance;
    stats.nearest_front_direction = dir;
  }
}

// The multiple-importance combination of the directly seen emission (capture.h): removes from
// the projected cube the share (1 - w) of every camera ray's emitter hit, and adds emitter
// samples from p with their share. Sums in double, in the projection's own quadrature for the
// camera side (texel-centre basis times exact texel solid angle).
RadianceSh direct_emitter_correction(const PathTracer& tracer, const Vec3& p, int n, int spp, int samples,
                                     std::uint64_t key, CaptureWorkspace& ws, RayCounts& counts) {
  std::array<double, 27> sum{};
  const auto add = [&sum](const Vec3& value, const Sh9& y, double scale) {
    for (int i = 0; i < kShCoeffCount; ++i) {
      const double yi = static_cast<double>(y[i]) * scale;
      sum[static_cast<std::size_t>(i)] += static_cast<double>(value.x) * yi;
      sum[static_cast<std::size_t>(9 + i)] += static_cast<double>(value.y) * yi;
      sum[static_cast<std::size_t>(18 + i)] += static_cast<double>(value.z) * yi;
    }
  };
  const double k = samples;
  const double per_texel = spp;
  const std::span<const double> solid_angles = ws.texel_solid_angles(n);
  // The camera rays' density in solid angle inside a texel of solid angle omega: spp rays
  // spread uniformly over it.
  const auto camera_weight = [&](double omega, double pdf_light) {
    const double pc = per_texel / omega;
    const double pl = k * pdf_light;
    return pc * pc / (pc * pc + pl * pl);
  };

  // Camera side: take back (1 - w) of each emitter hit.
  const int texels_per_face = n * n;
  for (std::size_t r = 0; r < ws.primary.size(); ++r) {
    const PrimaryHit& ph = ws.primary[r];
    if (!(ph.emitter_pdf > 0.0f)) continue;
    const int t = static_cast<int>(r / static_cast<std::size_t>(spp));
    const int face = t / texels_per_face;
    const int y = (t % texels_per_face) / n;
    const int x = t % n;
    const double omega = solid_angles[static_cast<std::size_t>(y * n + x)];
    const double w = camera_weight(omega, static_cast<double>(ph.emitter_pdf));
    const Vec3 e = min(max(ph.emission, Vec3{-kHalfMax, -kHalfMax, -kHalfMax}), Vec3{kHalfMax, kHalfMax, kHalfMax});
    // What the projection counted for this ray: e / spp in its texel, times Y(centre) omega.
    add(e, sh_basis(cube_texel_direction(CubeLayout::gl, face, x, y, n)), -(1.0 - w) * omega / per_texel);
  }

  // Emitter side: points on the emissive triangles, visible from p.
  const LightSet& lights = tracer.lights();
  Rng rng(hash_key({key, 0x3E3177E5ull}));
  ws.emitter_rays.clear();
  ws.emitter_values.clear();
  for (int s = 0; s < samples; ++s) {
    const float u0 = rng.next_float();
    const float u1 = rng.next_float();
    const float u2 = rng.next_float();
    const EmitterSample es = lights.sample_emitter(u0, u1, u2);
    const Vec3 to = es.position - p;
    const float dist2 = dot(to, to);
    if (!(dist2 > 0.0f) || !(es.pdf_area > 0.0f)) continue;
    const float inv_dist = 1.0f / std::sqrt(dist2);
    const Vec3 wi = to * inv_dist;
    float cos_l = -dot(es.normal, wi);
    if (es.double_sided) cos_l = std::fabs(cos_l);
    if (!(cos_l > 0.0f) || !(es.emission.x > 0.0f || es.emission.y > 0.0f || es.emission.z > 0.0f)) continue;
    const double pdf = static_cast<double>(es.pdf_area) * static_cast<double>(dist2) / static_cast<double>(cos_l);
    const CubeTexel ct = cube_direction_to_texel(CubeLayout::gl, wi, n);
    const double w = 1.0 - camera_weight(solid_angles[static_cast<std::size_t>(ct.y * n + ct.x)], pdf);
    RTCRay& ray = ws.emitter_rays.emplace_back();
    set_ray(ray, p, wi, dist2 * inv_dist * (1.0f - 1e-4f));  // short of the emitter itself
    ws.emitter_values.push_back({es.emission, wi, static_cast<float>(w / (k * pdf))});
  }
  tracer.tracer().occluded(ws.emitter_rays, RayCoherence::incoherent);
  counts.occlusion += ws.emitter_rays.size();
  for (std::size_t i = 0; i < ws.emitter_rays.size(); ++i) {
    if (ws.emitter_rays[i].tfar == -kInfinity) continue;
    const auto& v = ws.emitter_values[i];
    add(v.emission, sh_basis(v.direction), static_cast<double>(v.scale));
  }
  RadianceSh out;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) out.at(c, i) = static_cast<float>(sum[static_cast<std::size_t>(9 * c + i)]);
  }
  return out;
}

}  // namespace

Vec3 cube_sample_direction(int face, float fx, float fy, int n) {
  const float inv = 2.0f / static_cast<float>(n);
  return normalize(cube_face_point(CubeLayout::gl, face, fx * inv - 1.0f, fy * inv - 1.0f));
}

void CaptureWorkspace::prepare_texel_tables(int n) {
  if (texel_table_size == n) return;
  const std::size_t count = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  solid_angles.resize(count);
  rectangles.clear();
  rectangles.reserve(count);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      solid_angles[static_cast<std::size_t>(y * n + x)] = cube_texel_solid_angle(x, y, n);
      rectangles.emplace_back(2.0 * x / n - 1.0, 2.0 * (x + 1) / n - 1.0, 2.0 * y / n - 1.0, 2.0 * (y + 1) / n - 1.0,
                              1.0);
    }
  }
  texel_table_size = n;
}

std::span<const double> CaptureWorkspace::texel_solid_angles(int n) {
  prepare_texel_tables(n);
  return solid_angles;
}

std::span<const SphericalRectangle> CaptureWorkspace::texel_rectangles(int n) {
  prepare_texel_tables(n);
  return rectangles;
}

std::size_t CaptureWorkspace::max_bytes(const CaptureSettings& settings) {
  const std::size_t texels = cubemap_value_count(settings.face_size) / 3;
  const std::size_t rays = texels * static_cast<std::size_t>(settings.samples_per_texel);
  const std::size_t emitter_samples =
      settings.emitter_samples < 0 ? texels : static_cast<std::size_t>(settings.emitter_samples);
  return PathWorkspace::max_bytes() + rays * (sizeof(CameraRay) + sizeof(Vec3) + sizeof(PrimaryHit)) +
         static_cast<std::size_t>(settings.face_size) * static_cast<std::size_t>(settings.face_size) *
             (sizeof(double) + sizeof(SphericalRectangle)) +
         texels * 3 * (2 * sizeof(float) + sizeof(std::uint16_t)) +
         emitter_samples * (sizeof(RTCRay) + sizeof(CaptureWorkspace::EmitterValue));
}

ProbeCapture capture_probe(const PathTracer& tracer, const Vec3& p, const CaptureSettings& settings, std::uint64_t key,
                           CaptureWorkspace& ws, std::span<std::uint16_t> cubemap) {
  const int n = settings.face_size;
  const int spp = settings.samples_per_texel;
  PROBEKIT_ASSERT(n >= 1 && n <= kMaxCaptureFaceSize && spp >= 1 && spp <= kMaxSamplesPerTexel,
                  "face size or samples per texel out of range");
  const std::size_t values = cubemap_value_count(n);
  PROBEKIT_ASSERT(cubemap.empty() || cubemap.size() == values, "cubemap is empty or holds every texel");
  const std::size_t texels = values / 3;
  const std::size_t ray_count = texels * static_cast<std::size_t>(spp);
  const int strata = stratum_side(spp);

  // Camera rays, texel by texel (face-major, rows top to bottom), the samples of a texel next
  // to each other: neighbouring rays start at one point with close directions, which is what
  // Embree's coherent streams exploit.
  ws.camera_rays.resize(ray_count);
  ws.radiance.resize(ray_count);
  ws.primary.resize(ray_count);
  const std::span<const SphericalRectangle> texel_rects = ws.texel_rectangles(n);
  std::size_t r = 0;
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const SphericalRectangle& rect = texel_rects[static_cast<std::size_t>(y * n + x)];
        for (int s = 0; s < spp; ++s, ++r) {
          // Path r's stream is sub-stream r of the probe's key; the ray's place inside the
          // texel comes from a second stream of that key (salted), so the two never correlate.
          const std::uint64_t path_key = substream_key(key, r);
          Rng jitter(path_key ^ 0xA5A5A5A55A5A5A5Aull);
          float jx = jitter.next_float();
          float jy = jitter.next_float();
          if (strata > 0) {
            jx = (static_cast<float>(s % strata) + jx) / static_cast<float>(strata);
            jy = (static_cast<float>(s / strata) + jy) / static_cast<float>(strata);
          }
          // Uniform in the texel's solid angle, so the mean of the samples is the texel's
          // mean radiance without weights (and exact for constant radiance).
          double fu = 0.0, fv = 0.0;
          rect.sample(jx, jy, fu, fv);
          CameraRay& cr = ws.camera_rays[r];
          cr.origin = p;
          cr.direction =
              normalize(cube_face_point(CubeLayout::gl, face, static_cast<float>(fu), static_cast<float>(fv)));
          cr.key = path_key;
        }
      }
    }
  }

  ProbeCapture out;
  out.stats.enclosure = settings.enclosure;
  tracer.trace(ws.camera_rays, ws.radiance, ws.primary, ws.paths, out.rays, RayCoherence::coherent);

  // Texel means, then half. The mean is summed in a fixed order, so it is reproducible.
  ws.texels.resize(values);
  const float inv_spp = 1.0f / static_cast<float>(spp);
  for (std::size_t t = 0; t < texels; ++t) {
    Vec3 sum{};
    for (int s = 0; s < spp; ++s) {
      const std::size_t i = t * static_cast<std::size_t>(spp) + static_cast<std::size_t>(s);
      sum += ws.radiance[i];
      add_first_hit(out.stats, ws.primary[i], ws.camera_rays[i].direction, settings.reach);
    }
    const Vec3 mean = sum * inv_spp;
    for (int c = 0; c < 3; ++c) ws.texels[3 * t + static_cast<std::size_t>(c)] = mean[c];
  }
  // The SH is projected from a pre-exposed half cube and the exposure divided back out.
  const float exposure = pre_exposure(ws.texels);
  ws.cube16.resize(values);
  out.stats.saturated_values = convert_to_half(ws.texels, exposure, ws.cube16, ws.scaled);

  CubeMapView view;
  view.layout = CubeLayout::gl;
  const std::size_t face_values = values / 6;
  for (int f = 0; f < 6; ++f) {
    view.faces[static_cast<std::size_t>(f)] =
        EnvImageView::rgb_f16(ws.cube16.data() + static_cast<std::size_t>(f) * face_values, n, n);
  }
  out.sh = project_cubemap(view);
  if (exposure != 1.0f) out.sh *= 1.0f / exposure;
  const int emitter_samples = settings.emitter_samples < 0 ? 6 * n * n : settings.emitter_samples;
  if (emitter_samples > 0 && tracer.settings().sample_emitters && tracer.lights().has_emitters()) {
    out.sh += direct_emitter_correction(tracer, p, n, spp, emitter_samples, key, ws, out.rays);
  }
  if (settings.include_direct) out.sh += tracer.punctual_direct_sh(p, out.rays);
  // The kept cube holds radiance itself (the atlas shows what the probe saw): values beyond the
  // half range saturate there, and only there.
  if (!cubemap.empty()) out.stats.saturated_values = convert_to_half(ws.texels, 1.0f, cubemap, ws.scaled);
  return out;
}

CaptureStats survey_probe(const Tracer& tracer, const Vec3& p, int n, float reach, std::uint64_t key, RayCounts& counts,
                          float enclosure) {
  PROBEKIT_ASSERT(n >= 1 && n <= kMaxCaptureFaceSize, "face size out of range");
  const scene::Scene& scene = tracer.scene();
  CaptureStats stats;
  stats.enclosure = enclosure;
  constexpr std::size_t kBatch = 256;
  RTCRayHit batch[kBatch];
  Vec3 dirs[kBatch];
  std::size_t count = 0;
  Rng rng(key);
  const auto flush = [&]() {
    tracer.intersect(std::span<RTCRayHit>(batch, count), RayCoherence::coherent);
    counts.intersect += count;
    for (std::size_t i = 0; i < count; ++i) {
      PrimaryHit ph;
      const RTCRayHit& rh = batch[i];
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        ph.hit = true;
        ph.distance = rh.ray.tfar;
        const scene::Mesh& mesh = scene.meshes[rh.hit.geomID];
        const bool front = dot(tracer.front_normal(rh.hit.geomID, rh.hit.primID), dirs[i]) < 0.0f;
        ph.back_face = !front && !scene.materials[mesh.material].double_sided;
      }
      add_first_hit(stats, ph, dirs[i], reach);
    }
    count = 0;
  };
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const float jx = rng.next_float();
        const float jy = rng.next_float();
        const Vec3 d = cube_sample_direction(face, static_cast<float>(x) + jx, static_cast<float>(y) + jy, n);
        RTCRayHit& rh = batch[count];
        set_ray_hit(rh, p, d);
        dirs[count] = d;
        if (++count == kBatch) flush();
      }
    }
  }
  if (count > 0) flush();
  return stats;
}

}  // namespace probekit::bake
