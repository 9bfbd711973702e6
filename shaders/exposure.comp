#version 450 core
// The log-average luminance of each view's rectangle of the HDR target (hdr/luminance.h's
// log_average: exp2(mean(log2(delta + max(Y, 0)))) over the finite pixels), one work group per
// view. Each invocation sums a strided subset in float, then the group sums the 256 partial
// sums as a tree; the result is in the target's units (pre-exposed, decoded from the target's
// encoding, PK_TARGET_FORMAT), what PreExposure wants.
#include "blocks.h"
#include "hdr_target.h"
#include "target_options.glsl"
#include "hdr_target.glsl"

layout(local_size_x = 256) in;
layout(binding = PK_UNIT_SOURCE) uniform sampler2D source;
layout(std430, binding = PK_STORAGE_EXPOSURE) writeonly buffer ExposureResults {
  vec4 exposure_results[];  // per view: x = log-average luminance, y = finite pixels, z = non-finite pixels
};
uniform ivec4 viewports[PK_MAX_VIEWS];  // x, y, width, height
uniform float delta;

shared float partial_sum[256];
shared uint partial_finite[256];

void main() {
  uint view = gl_WorkGroupID.x;
  ivec4 r = viewports[view];
  uint t = gl_LocalInvocationIndex;
  float sum = 0.0;
  uint finite = 0u;
  int n = r.z * r.w;
  for (int i = int(t); i < n; i += 256) {
    vec3 c = pk_decode_target(texelFetch(source, r.xy + ivec2(i % r.z, i / r.z), 0), PK_TARGET_FORMAT);
    float v = max(dot(c, vec3(0.2126, 0.7152, 0.0722)), 0.0) + delta;
    if (any(isnan(c)) || any(isinf(c)) || isinf(v)) continue;
    sum += log2(v);
    ++finite;
  }
  partial_sum[t] = sum;
  partial_finite[t] = finite;
  barrier();
  for (uint stride = 128u; stride > 0u; stride >>= 1) {
    if (t < stride) {
      partial_sum[t] += partial_sum[t + stride];
      partial_finite[t] += partial_finite[t + stride];
    }
    barrier();
  }
  if (t == 0u) {
    uint total = partial_finite[0];
    float average = total > 0u ? exp2(partial_sum[0] / float(total)) : 0.0;
    exposure_results[view] = vec4(average, float(total), float(uint(n) - total), 0.0);
  }
}
