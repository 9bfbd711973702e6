// CRC-32 (IEEE 802.3, the zlib/PNG/gzip polynomial): reflected polynomial 0xEDB88320, initial
// value 0xFFFFFFFF, final XOR 0xFFFFFFFF. crc32("123456789") == 0xCBF43926.
//
// Used by the .probes file (one CRC per section) so another engine can check a file with its
// zlib's crc32(). Slice-by-8 table lookup, so checking a large world costs far less than
// reading it (docs/benchmarks.md). Safe on any bytes; nothing allocates.
#pragma once

#include <cstdint>
#include <span>

namespace probekit {

// CRC of bytes. To checksum data in pieces, pass the previous result as `crc`:
// crc32(b, crc32(a)) == crc32(a followed by b).
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

}  // namespace probekit
