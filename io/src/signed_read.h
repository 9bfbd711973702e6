// Whole-file reads for the image readers that know their format's signature: the first bytes are
// checked before the rest of the file is allocated and read, so a wrong file (a disk image, a
// renamed archive) is refused at once instead of after gigabytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit::io::detail {

enum class Signature { openexr, radiance_hdr, openexr_or_radiance_hdr };

// read_file_checked with the signature test; a file without it is malformed, named by path.
Result<std::vector<std::uint8_t>> read_signed_file(const std::filesystem::path& path, Signature signature,
                                                   std::size_t max_bytes);

}  // namespace probekit::io::detail
