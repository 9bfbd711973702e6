// glTF 2.0 import: .gltf (JSON) and .glb files to the flattened Scene of scene.h.
//
// What is imported
//  - The default scene ("scene"); without one, scenes[0] (with a warning); without any scene,
//    every root node. Node hierarchies with TRS or matrix transforms are flattened into world
//    space; normals go through the inverse transpose, and mirrored transforms (negative
//    determinant) flip the triangle winding so that front faces stay front faces.
//  - Mesh primitives of mode TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN, with or without
//    indices (strips and fans become triangle lists, keeping glTF's winding rules). POINTS and
//    LINES primitives are skipped with a warning. Attributes: POSITION (required), NORMAL,
//    TEXCOORD_0/1, COLOR_0; any component type KHR_mesh_quantization allows. Morph targets and
//    skins are ignored (base positions, bind pose) with a warning.
//  - EXT_mesh_gpu_instancing: every instance (TRANSLATION, ROTATION, SCALE; node transform
//    times instance transform) becomes its own Mesh.
//  - Materials: base colour factor and texture (sRGB), emissive factor and texture (sRGB) with
//    KHR_materials_emissive_strength, metallic and roughness factors, alpha mode and cutoff,
//    double-sided. Textures are decoded from PNG, JPEG and (EXT_texture_webp, whose source is
//    preferred to a texture's core source) WebP (image_decode.h) with their sampler's wrap modes
//    and magnification filter. KHR_texture_transform is ignored with a warning. A material
//    without pbrMetallicRoughness but with KHR_materials_pbrSpecularGlossiness takes its diffuse
//    factor and texture as base colour, metallic 0 and roughness 1 - glossiness (a warning per
//    material says so; the specular colour is dropped). Primitives without a material get the
//    glTF default material (Material::is_default).
//  - KHR_lights_punctual lights, placed by their node; the node's extras (or those of its
//    nearest ancestor that has the key) may say "probekit_light": "realtime" or "baked"
//    (default baked). Cameras, placed by their node.
//  - Compressed geometry: EXT_meshopt_compression buffer views (all three codecs and the
//    OCTAHEDRAL, QUATERNION and EXPONENTIAL filters; fallback buffers without data), decoded
//    before anything reads them (meshopt_decode.h in src/), and KHR_draco_mesh_compression
//    primitives (positions, normals, texture coordinates, colours and triangles from the Draco
//    mesh; draco_decode.h in src/). Both are checked as untrusted input: every count, stride,
//    offset and length from the file before use, the decoded size against
//    max_decompressed_bytes before allocation, the decoders' results after; a corrupt stream is
//    an Error naming "bufferViews[3].extensions.EXT_meshopt_compression" or
//    "meshes[0].primitives[1].extensions.KHR_draco_mesh_compression".
//  - Probe volumes: nodes whose extras hold a probekit volume (volume_description.h). Their own
//    meshes are not imported as geometry.
//  - The imported scene's extras: probekit_sky (Scene::sky) and probekit_track (Scene::track,
//    the format in gltf_export.h), each checked as untrusted input: wrong types, numbers that
//    do not fit a float, a centreline that fails validate_centreline (track_centreline.h) or
//    tunnels outside the lap are Errors naming "scenes[0].extras.probekit_track.points[3][1]"
//    and the like. Without the key the member stays empty.
//
// Buffers and images
//  - Embedded (data URIs, any media type, base64 or percent-encoded), in the GLB BIN chunk,
//    in buffer views, or in external files read through a ResourceReader (uri.h gives the path
//    policy: relative references only, none that escape the file's folder unless allowed).
//  - import_gltf reads external files from the .gltf's folder; import_gltf_from_memory asks the
//    reader the caller gives (fuzzers and tests use an in-memory map).
//  - Only the images materials use as base colour or emissive textures are read and decoded.
//
// Errors and repairs
// Nothing here throws or crashes on bad input. Failures are Errors naming the file, the element
// ("meshes[2].primitives[0].indices") and the reason; an Error of kind unsupported (its message
// starts with "unsupported:") means the file may be valid glTF but uses something this importer
// does not implement (an extension in extensionsRequired, a URI scheme, an image format); limit
// means over a size cap, io a file that cannot be read; every other Error means the file is
// malformed or inconsistent. Documented repairs, each a warning in
// Scene::report (and counted there):
//  - triangles with zero area or a repeated vertex are dropped;
//  - triangles with a NaN or infinite vertex position are dropped;
//  - zero-length or non-finite normals are replaced by the area-weighted normal of the
//    triangles around the vertex (or the mesh loses its normals when none can be found);
//  - non-finite texture coordinates become 0 and non-finite colours 1;
//  - vertices no triangle uses are removed.
// In lenient mode (strict = false) these spec violations are repaired too, instead of failing:
// factors outside [0, 1] (clamped), non-unit node rotations (normalised), a node with both a
// matrix and TRS (the matrix wins), a required extension missing from extensionsUsed, invalid
// bufferView targets, normalized on FLOAT accessors, an image bufferView without mimeType,
// external buffer files longer than byteLength (the rest is ignored), a GLB BIN chunk longer
// than its buffer, indices past the vertex count (the triangle is dropped), a TRIANGLES index
// count that is not a multiple of 3 (the rest is dropped), missing POSITION (the primitive is
// skipped), a material using a TEXCOORD set the primitive lacks (zeros), and image files that
// cannot be read or decoded (the material keeps its factors). A data URI that is not valid
// base64 is an error in both modes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "probekit/io/image.h"
#include "probekit/runtime/core/error.h"
#include "probekit/scene/scene.h"

namespace probekit::scene {

struct ImportOptions {
  // Strict (the default) fails on every specification violation; lenient repairs the ones
  // listed above and warns.
  bool strict = true;
  // Let external references climb out of the glTF file's folder ("../textures/a.png"), by their
  // text or through a symbolic link inside the folder.
  bool allow_paths_outside_folder = false;
  // Decode base-colour and emissive textures. Off: materials keep their factors only.
  bool decode_textures = true;
  // Largest .gltf/.glb and largest external buffer or image file, bytes.
  std::uint64_t max_file_bytes = std::uint64_t{2} << 30;
  // Largest decoded data URI (a buffer's byteLength, an image's payload), bytes: checked before
  // it is decoded. Embedding is meant for small assets; the import holds about three times the
  // URI's size while it decodes one (the file, the parsed text, the bytes).
  std::uint64_t max_data_uri_bytes = std::uint64_t{512} << 20;
  // Most bytes of decompressed geometry: the EXT_meshopt_compression fallback buffers without
  // data together (each is allocated at its byteLength and the compressed views decoded into
  // it), and each KHR_draco_mesh_compression mesh's decoded vertices and indices (counted from
  // the accessors before decoding). Checked before allocation; a small file can otherwise
  // declare gigabytes.
  std::uint64_t max_decompressed_bytes = std::uint64_t{2} << 30;
  // Largest texture accepted (checked from the image header before decoding).
  io::ImageLimits texture_limits{};
  // Most bytes the decoded textures may hold together, 0 for no limit (the bake's
  // --memory-limit): each image's width x height x 4 is read from its header and added before
  // it is decoded, counting twice the one being decoded (the decoder's buffer and the copy kept).
  // Over it the import fails with a limit error naming the image, in lenient mode too.
  std::uint64_t max_texture_bytes = 0;
  // Most triangles the flattened scene may have (after instancing), so that a small file with
  // a huge instance count cannot exhaust memory.
  std::uint64_t max_triangles = std::uint64_t{1} << 27;
};

// Reads an external file named by a relative path (already resolved by uri.h's policy, '/'
// separators). Returns the bytes or an Error with a reason (no file, too large, ...).
using ResourceReader = std::function<Result<std::vector<std::uint8_t>>(const std::string& relative_path)>;

// A reader for files below `folder`, refusing anything that is not a regular file and files
// larger than max_bytes. Symbolic links are followed, but unless allow_outside_folder the file
// they lead to must lie inside the folder, both resolved (std::filesystem::canonical): a link
// out of the folder is refused (malformed), while a folder that is itself reached through a
// link reads as usual. The resolved path is the one opened.
ResourceReader folder_resource_reader(const std::filesystem::path& folder, std::uint64_t max_bytes,
                                      bool allow_outside_folder = false);

// A reader that has no files: every external reference fails with a clear message.
ResourceReader no_resource_reader();

// Imports a .gltf or .glb held in memory (recognised by the GLB magic, not by name). `name` is
// used as Error::file and Scene::source. Safe on any bytes.
Result<Scene> import_gltf_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const ResourceReader& resources, const ImportOptions& options = {});

// Reads the file (refusing folders and files over max_file_bytes) and imports it, with external
// files read from its folder.
Result<Scene> import_gltf(const std::filesystem::path& path, const ImportOptions& options = {});

// True when an import Error means "valid but not implemented" rather than "malformed" (its kind).
bool is_unsupported(const Error& error);

}  // namespace probekit::scene
