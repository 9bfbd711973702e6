// The SH coefficients file: JSON written by `probekit sh project --json` and read by
// `probekit sh render` (and by anything else that wants radiance SH as text).
//
//   {
//     "format": "probekit.sh", "version": 1,
//     "convention": "...",                      // the basis, frame and meaning, in words
//     "sh_radiance_rgb": [[R, G, B], ... 9 entries in index order i = l(l+1)+m],
//     "window": "none" | "hann" | "lanczos" | "dering",
//     "image": { "file", "format", "layout", "source_layout", "width", "height", "face_size",
//                "nan_channel_values", "inf_channel_values", "negative_channel_values",
//                "max_channel_value" }           // what the coefficients were projected from
//   }
//
// sh_radiance_rgb is the layout of the oracle files in ../shared/oracles/sh, so reading accepts
// those too: a document needs only sh_radiance_rgb (9 entries of 3 finite numbers); when it has
// "format", that must be "probekit.sh" with a version this code knows (1), and "image" may be
// the object above or, as in the oracles, just a file name. Values are radiance
// coefficients c_i = integral L(w) Y_i(w) dw in the glTF frame (docs/conventions.md).
//
// Parsing is safe on untrusted text: malformed JSON, wrong shapes, non-numbers and non-finite
// or out-of-float-range values are Errors naming the file and the field.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/types.h"

namespace probekit::io {

inline constexpr const char* kShJsonFormat = "probekit.sh";
inline constexpr int kShJsonVersion = 1;

// What the coefficients were projected from (the "image" object). Optional in a file.
struct ShSourceInfo {
  std::string file;
  std::string format;         // "OpenEXR", "Radiance HDR"
  std::string layout;         // "latlong" or "cube"
  std::string source_layout;  // to_string(SourceLayout)
  int width = 0;              // of the file
  int height = 0;
  int face_size = 0;  // cubes only, else 0
  std::size_t nan_channel_values = 0;
  std::size_t inf_channel_values = 0;
  std::size_t negative_channel_values = 0;
  double max_channel_value = 0.0;
};

struct ShDocument {
  // Channel-major like RadianceSh (c * 9 + i), in double so that a projection's double sums
  // survive the text round trip; to_radiance_sh() gives the float probe.
  std::array<double, 27> coefficients{};
  std::string window = "none";
  std::optional<ShSourceInfo> source;

  RadianceSh to_radiance_sh() const;
};

// The JSON text (pretty-printed, newline at the end). Numbers are written with the shortest
// representation that reads back to the same double.
std::string sh_document_to_json(const ShDocument& document);

// Parses JSON text. name is used in error messages only.
Result<ShDocument> parse_sh_document(std::string_view text, const std::string& name);

// Reads and parses a file (at most 16 MiB: a coefficients file is about 2 KiB).
Result<ShDocument> read_sh_document(const std::filesystem::path& path);

// Writes through a temporary file and a rename.
Status write_sh_document(const std::filesystem::path& path, const ShDocument& document);

}  // namespace probekit::io
