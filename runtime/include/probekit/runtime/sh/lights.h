// Analytic lights as L2 radiance SH: how direct light is packed into probes and how lighting
// overrides are added.
//
// Units: a RadianceSh holds the projection of radiance, so adding a light adds the SH of its
// radiance distribution L(w), in the radiance unit the probe uses (e.g. W m^-2 sr^-1 or
// cd m^-2). Directions point from the probe TOWARDS the light (the "l" of n.l), glTF frame.
// - Directional light (glTF KHR_lights_punctual "directional", intensity in lux): a delta
//   L(w) = E delta(w - d) whose integral is the irradiance E on a surface facing it; its
//   coefficients are E Y_i(d) (docs/conventions.md). For E = 1 its L2 irradiance is 1.0625
//   along d, 0.09375 at 90 degrees and 0.0625 opposite (ringing: about -0.04 near 122 degrees).
//   DirectXMath's XMSHEvalDirectionalLight differs: it returns Y_i(d) colour pi / 1.0625, the
//   D3DX normalisation in which the L2 irradiance along d is pi colour. To convert its output
//   to ours, multiply by 1.0625 / pi.
// - Spherical light: a disc of uniform radiance L covering the cap of half-angle a around d
//   (a sphere of radius r at distance D has sin a = r / D; solid angle 2 pi (1 - cos a)). Its
//   irradiance on a surface facing it is pi L sin^2 a. As a -> 0 with that irradiance fixed it
//   tends to the directional light.
// - Ambient: constant radiance L in every direction (c0 = 2 sqrt(pi) L, irradiance pi L).
// - Hemisphere light: radiance L_sky for directions with w.up > 0, L_ground below.
// Colours are linear RGB (Vec3, x = R). All functions are pure, allocate nothing, and take
// any finite input; a zero direction gives an undefined (but finite) orientation.
#pragma once

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"

namespace probekit {

// SH of a zonal (rotationally symmetric) function around the unit axis, given its zonal
// coefficients z_l (the projection onto Y_l0 when the axis is +Z):
// c_lm = sqrt(4 pi / (2l + 1)) z_l Y_lm(axis).
Sh9 sh_from_zonal(double z0, double z1, double z2, const Vec3& axis);

// Directional light of irradiance `irradiance` (per channel, e.g. lux) from direction d.
RadianceSh sh_directional_light(const Vec3& direction, const Vec3& irradiance);

// Spherical light of uniform radiance `radiance` subtending `solid_angle` steradians around
// direction d. solid_angle is clamped to [0, 4 pi]; 0 gives no light.
RadianceSh sh_spherical_light(const Vec3& direction, float solid_angle, const Vec3& radiance);
// The same light given by the irradiance it casts on a surface facing it (lux for glTF lights);
// radiance = irradiance / (pi sin^2 a). solid_angle must be in (0, 2 pi] (a hemisphere at most).
RadianceSh sh_spherical_light_from_irradiance(const Vec3& direction, float solid_angle, const Vec3& irradiance);

// Constant radiance in every direction.
RadianceSh sh_ambient_light(const Vec3& radiance);

// Sky radiance above the plane normal to `up` (the hemisphere around up), ground radiance below.
RadianceSh sh_hemisphere_light(const Vec3& up, const Vec3& sky_radiance, const Vec3& ground_radiance);

}  // namespace probekit
