// EXT_meshopt_compression: buffer views whose bytes are stored compressed with meshoptimizer's
// codecs (Khronos glTF extension EXT_meshopt_compression; bitstream decoded by Debian's
// libmeshoptimizer 0.18).
//
// A compressed view names, in its extension object, the buffer range holding the compressed
// bytes and how to decode them: mode ATTRIBUTES (meshopt_decodeVertexBuffer, then the filter
// OCTAHEDRAL, QUATERNION or EXPONENTIAL if any), TRIANGLES (meshopt_decodeIndexBuffer) or
// INDICES (meshopt_decodeIndexSequence), with `count` elements of `byteStride` bytes. The view
// itself keeps its usual buffer, offset and length: that is where the decoded bytes go, so that
// accessors and images read them as from any other view. Its buffer is either an ordinary one
// (holding an uncompressed copy that the decoded bytes replace) or a fallback buffer: one marked
// "fallback": true, or one without a uri outside the GLB's BIN chunk. A fallback buffer is never
// read; the importer serves tinygltf a zero-filled block of its byteLength (counted against
// ImportOptions::max_decompressed_bytes first) and decodes into it.
//
// The preflight (gltf_preflight.cpp) checks every property against the extension's rules
// before anything is allocated: byteStride 4..256 and a multiple of 4 for ATTRIBUTES, 2 or 4
// for TRIANGLES and INDICES, count a multiple of 3 for TRIANGLES, the filter's stride, the
// view's byteLength equal to count x byteStride, the compressed range inside its buffer, and
// only compressed views in fallback buffers. Decoding checks the decoder's return code: a
// corrupt or truncated stream is an Error naming the view.
#pragma once

#include <cstddef>
#include <string>

#include "json_util.h"
#include "probekit/runtime/core/error.h"
#include "tinygltf_config.h"

namespace probekit::scene::detail {

inline constexpr const char* kMeshoptExtension = "EXT_meshopt_compression";

// True when buffers[index] of `doc` is a fallback buffer whose bytes are never read (see
// above). The GLB's BIN chunk (the first buffer of a .glb, without a uri) is never one.
bool is_meshopt_fallback_buffer(const Json& doc, std::size_t index, bool is_glb);

// Decodes every compressed view of the checked document into model.buffers. Bad data is an
// Error naming "bufferViews[i].extensions.EXT_meshopt_compression".
Status decode_meshopt_views(const Json& doc, tinygltf::Model& model, const std::string& file);

}  // namespace probekit::scene::detail
