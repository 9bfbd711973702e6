// A procedural low-poly car, so that a demo can drive cars around the track (track.h) without a
// downloaded asset. A user's own car .glb goes through the ordinary importer (gltf_import.h)
// instead; docs/car.md says how to make one fit the same frame.
//
// Frame (the car's local frame): glTF's, +Y up, metres, and the car faces -Z, as probekit's
// cameras look down -Z; +X is to the driver's right. So a car's rotation has the same columns as
// a camera's: right, up, back. The origin is on the ground (y = 0, where the tyres touch it)
// at the centre of the wheelbase, midway between the left and right wheels. On the track, a
// car at arc length s stands at frame(s).position with the rotation car_rotation_on_road.
//
// What is in it: 13 meshes, each with one material, flat shaded (every face has its own
// vertices and its face normal, so the facets read in any renderer), no UVs, no textures,
// 290 triangles in all:
//   <name>/body        the lower body, an extruded side profile (paint)
//   <name>/cabin       the greenhouse, narrower at the roof (paint)
//   <name>/glass       windscreen, rear window and side windows, 6 mm proud of the cabin (glass)
//   <name>/headlights  two quads on the nose (headlight: emissive)
//   <name>/taillights  two quads on the tail (taillight: emissive)
//   <name>/wheel_fl/tyre, .../wheel_fl/rim, and the same for wheel_fr, wheel_rl, wheel_rr:
//                      a 14-sided cylinder (tyre) and an 8-sided disc on its outer face (rim);
//                      front/rear, left/right as the driver sees them
// Materials, in this order (Scene::materials): paint (CarSettings::paint, metallic 0.6,
// roughness 0.35), glass (near black, metallic 0, roughness 0.05, opaque), tyre (dark rubber,
// metallic 0, roughness 0.9), rim (grey metal, metallic 0.9, roughness 0.3), headlight
// (emissive warm white, strength 3), taillight (emissive red, strength 2). Every material is
// single-sided and opaque; every mesh keeps scene.h's invariants (validate_scene passes).
//
// Deterministic: the same settings give the same Scene bit for bit. No lights, cameras, volumes,
// sky or track.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "probekit/runtime/core/math.h"
#include "probekit/scene/scene.h"
#include "probekit/scene/track_centreline.h"

namespace probekit::scene {

// The car's size and wheel layout, metres (the frame above).
inline constexpr float kCarLength = 4.2f;        // z from -2.1 (nose) to +2.1 (tail)
inline constexpr float kCarWidth = 1.8f;         // x from -0.9 to +0.9, over the wheels
inline constexpr float kCarHeight = 1.3f;        // y from 0 to the roof
inline constexpr float kCarWheelbase = 2.5f;     // front axle at z = -1.25, rear at +1.25
inline constexpr float kCarWheelRadius = 0.33f;  // axles at y = 0.33
inline constexpr float kCarWheelWidth = 0.22f;

// Body paint colours: 0 red, 1 blue, 2 yellow, 3 green, 4 orange, 5 white, then again from 0
// (i modulo kCarPaletteSize). Linear Rec.709, alpha 1; every pair differs clearly.
inline constexpr std::size_t kCarPaletteSize = 6;
Rgba car_palette_colour(std::size_t i);

struct CarSettings {
  std::string name = "car";            // prefix of the mesh names
  Rgba paint = car_palette_colour(0);  // linear base colour of the body; components in [0, 1]
};

// The car in its local frame (above); Scene::source is "procedural car". Asserts that the
// paint components are in [0, 1].
Scene make_car(const CarSettings& settings = {});

// `count` cars in the palette's colours (car i: car_palette_colour(i), named "car<i>"): the
// built-in cars of a race.
std::vector<Scene> make_palette_cars(std::size_t count);

// The wheel centres (on the axles, mid-tyre): front left, front right, rear left, rear right,
// the order of the wheel meshes. A renderer spins wheel meshes about +X through these.
std::array<Vec3, 4> car_wheel_centres();

// The rotation that stands a car on the road at a track frame: columns right, up and back
// (-tangent), so the car faces along the direction of travel and its wheels sit on the banked
// surface.
Mat3 car_rotation_on_road(const TrackFrame& frame);

// Moves an imported car asset into the car frame above: translates it so that the bottom
// centre of its bounds is the origin and, when it faces +Z (the front glTF 2.0 recommends for
// assets), turns it half way round about +Y so that it faces -Z. Mesh positions and normals,
// light positions and directions and cameras move with it; the bounds are recomputed. A
// scene without geometry is left as it is. Caller contract (asserted): the scene has no
// volumes and no track, which a car asset does not carry.
void move_into_car_frame(Scene& scene, bool faces_plus_z);

}  // namespace probekit::scene
