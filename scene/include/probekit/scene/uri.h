// URIs in glTF files: data URIs (RFC 2397) and relative references to files beside the asset.
//
// glTF 2.0 allows a buffer or an image to be stored inline (`data:[<media type>][;base64],...`)
// or in a file named by a URI reference relative to the glTF file. This header turns both into
// something the importer can use, and states the file policy of probekit:
//  - Only data URIs and relative references are accepted. A URI with a scheme (`http:`,
//    `file:`), an absolute path (`/x.bin`, `C:/x.bin`) or a network path (`//host/x`) is refused
//    as unsupported: a scene must not make the baker read arbitrary files or the network.
//  - Relative references are percent-decoded, stripped of any `?query` or `#fragment`, split on
//    `/`, and `.` and `..` segments are resolved. A reference that climbs above the glTF file's
//    folder (`../textures/a.png`) is refused unless the caller allows it explicitly.
//  - Backslashes and NUL characters are refused: they are not valid in URIs, and a backslash
//    would mean different files on Windows and elsewhere.
//
// Everything here is safe on untrusted input: failures are Errors naming the problem, nothing is
// allocated beyond the decoded size, and no function reads outside the string it is given.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit::scene {

// True when uri starts with the scheme "data:" (the scheme is case-insensitive).
bool is_data_uri(std::string_view uri);

struct DataUri {
  std::string media_type;           // as written, e.g. "image/png"; empty when absent
  std::vector<std::uint8_t> bytes;  // the decoded payload
};

// Decodes a data URI. The payload is base64 (strict RFC 4648 alphabet, `=` padding optional but
// never in the middle) when the header ends in ";base64", percent-encoded bytes otherwise.
// The Error's element is empty; the caller adds the glTF element.
Result<DataUri> decode_data_uri(std::string_view uri);

// The payload size decode_data_uri would return, checking the same rules, without allocating.
Result<std::size_t> data_uri_payload_size(std::string_view uri);

// Decodes %XX escapes. Fails on a truncated or non-hex escape and on an escaped NUL byte.
Result<std::string> percent_decode(std::string_view text);

// The relative path (segments joined with '/', no leading '/', no '.' segments) a relative URI
// reference names, per the policy above. With allow_outside_folder, leading ".." segments that
// climb above the base folder are kept; otherwise they are an Error. Fails for empty references
// and for references that name the folder itself ("", ".", "a/..").
Result<std::string> relative_uri_to_path(std::string_view uri, bool allow_outside_folder = false);

}  // namespace probekit::scene
