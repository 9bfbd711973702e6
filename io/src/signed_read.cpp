// Signature-checked whole-file reads (signed_read.h).
#include "signed_read.h"

#include <span>
#include <string>

#include "probekit/io/exr.h"
#include "probekit/io/hdr.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::io::detail {
namespace {

// Enough for every signature tested here ("#?RADIANCE" is the longest).
constexpr std::size_t kHeadBytes = 16;

const char* expected(Signature s) {
  switch (s) {
    case Signature::openexr: return "not an OpenEXR file (no OpenEXR magic number)";
    case Signature::radiance_hdr: return "not a Radiance HDR file (no #?RADIANCE or #?RGBE signature)";
    case Signature::openexr_or_radiance_hdr: break;
  }
  return "not an OpenEXR or Radiance HDR file";
}

bool matches(Signature s, std::span<const std::uint8_t> head) {
  switch (s) {
    case Signature::openexr: return is_exr(head);
    case Signature::radiance_hdr: return is_radiance_hdr(head);
    case Signature::openexr_or_radiance_hdr: break;
  }
  return is_exr(head) || is_radiance_hdr(head);
}

}  // namespace

Result<std::vector<std::uint8_t>> read_signed_file(const std::filesystem::path& path, Signature signature,
                                                   std::size_t max_bytes) {
  const std::string name = path.string();
  return read_file_checked(path, max_bytes, kHeadBytes,
                           [&](std::span<const std::uint8_t> head, std::uint64_t size) -> Status {
                             if (size == 0) return Error{name, "", "empty file"};
                             if (!matches(signature, head)) return Error{name, "", expected(signature)};
                             return Ok{};
                           });
}

}  // namespace probekit::io::detail
