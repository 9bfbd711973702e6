// The part file of a distributed bake (shard.h; the format is docs/shard-part-format.md). Every
// number is read and written through core/bytes.h, and every section is range-checked before it
// is read.
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <system_error>
#include <utility>

#include "probekit/bake/shard.h"
#include "probekit/runtime/core/bytes.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::bake {

namespace {

constexpr char kPartMagic[8] = {'P', 'K', 'B', 'A', 'K', 'E', 'P', 'T'};
constexpr std::uint32_t kPartVersion = 1;
constexpr std::size_t kPartHeaderBytes = 128;
constexpr std::uint32_t kFlagWritesGlobalMap = 1u;
constexpr std::uint64_t kMaxPartBytes = std::uint64_t{4} << 30;

// Byte offsets of the header fields (docs/shard-part-format.md).
namespace at {
constexpr std::size_t version = 8, header_size = 12, file_size = 16, shard_index = 24, shard_count = 28;
constexpr std::size_t world_volumes = 32, part_volumes = 36, fingerprint = 40, encoding = 72, flags = 76;
constexpr std::size_t table = 80, world = 88, world_size = 96, log = 104, log_size = 112;
constexpr std::size_t contents_crc = 120, header_crc = 124;
}  // namespace at

std::size_t align8(std::size_t n) { return (n + 7) & ~std::size_t{7}; }

void put_u32(std::vector<std::uint8_t>& b, std::size_t offset, std::uint32_t v) { store_le(b.data() + offset, v); }
void put_u64(std::vector<std::uint8_t>& b, std::size_t offset, std::uint64_t v) { store_le(b.data() + offset, v); }

Status check_part_shape(const ShardPart& p) {
  if (p.shard.count == 0 || p.shard.count > kMaxShards || p.shard.index >= p.shard.count) {
    return Error{"", "shard", "not a shard index and count", ErrorKind::invalid_argument};
  }
  if (p.world_volumes == 0 || p.world_volumes > kMaxVolumes || p.volumes.size() > p.world_volumes ||
      p.volumes.size() != p.world.volumes.size()) {
    return Error{"", "volumes", "the part's volume list does not match its world", ErrorKind::invalid_argument};
  }
  for (std::size_t k = 0; k < p.volumes.size(); ++k) {
    if (p.volumes[k] >= p.world_volumes || (k > 0 && p.volumes[k] <= p.volumes[k - 1])) {
      return Error{"", "volumes", "volume indices must be ascending and below the volume count",
                   ErrorKind::invalid_argument};
    }
  }
  return Ok{};
}

void put_header(std::vector<std::uint8_t>& b, const ShardPart& p, std::size_t world_at, std::size_t world_size,
                std::size_t log_at) {
  std::memcpy(b.data(), kPartMagic, 8);
  put_u32(b, at::version, kPartVersion);
  put_u32(b, at::header_size, static_cast<std::uint32_t>(kPartHeaderBytes));
  put_u64(b, at::file_size, b.size());
  put_u32(b, at::shard_index, p.shard.index);
  put_u32(b, at::shard_count, p.shard.count);
  put_u32(b, at::world_volumes, p.world_volumes);
  put_u32(b, at::part_volumes, static_cast<std::uint32_t>(p.volumes.size()));
  put_u64(b, at::fingerprint, p.fingerprint.scene);
  put_u64(b, at::fingerprint + 8, p.fingerprint.volumes);
  put_u64(b, at::fingerprint + 16, p.fingerprint.sky);
  put_u64(b, at::fingerprint + 24, p.fingerprint.settings);
  put_u32(b, at::encoding, static_cast<std::uint32_t>(p.encoding));
  put_u32(b, at::flags, p.writes_global_map ? kFlagWritesGlobalMap : 0);
  put_u64(b, at::table, kPartHeaderBytes);
  put_u64(b, at::world, world_at);
  put_u64(b, at::world_size, world_size);
  put_u64(b, at::log, log_at);
  put_u64(b, at::log_size, p.log_json.size());
}

// A reader over the validated-size bytes of one part, naming the part in its errors.
class PartReader {
 public:
  PartReader(std::span<const std::uint8_t> bytes, std::string name) : b_(bytes), name_(std::move(name)) {}

  Result<ShardPart> read() const;

 private:
  Error fail(const std::string& element, const std::string& message, ErrorKind kind = ErrorKind::malformed) const {
    return Error{name_, element, message, kind};
  }
  // Offsets below are checked first (the header by its size, the table against the world's offset).
  std::uint32_t u32(std::uint64_t offset) const { return load_le<std::uint32_t>(b_.data() + offset); }
  std::uint64_t u64(std::uint64_t offset) const { return load_le<std::uint64_t>(b_.data() + offset); }

  Status check_envelope() const;
  Status read_header(ShardPart& p) const;
  Status read_table(ShardPart& p) const;
  Status read_world(ShardPart& p) const;

  std::span<const std::uint8_t> b_;
  std::string name_;
};

// Magic, version, the CRCs and the file size: what tells a part from other bytes.
Status PartReader::check_envelope() const {
  if (b_.size() < kPartHeaderBytes) {
    return fail("header",
                "too short for a bake part (" + std::to_string(b_.size()) + " bytes; the header alone is 128)");
  }
  if (std::memcmp(b_.data(), kPartMagic, 8) != 0) {
    return fail("header", "not a probekit bake part (a file written by probekit bake --shard starts with PKBAKEPT)");
  }
  if (const std::uint32_t version = u32(at::version); version != kPartVersion) {
    return fail("header", "unsupported part version " + std::to_string(version) + " (this probekit reads version 1)",
                ErrorKind::unsupported);
  }
  if (u32(at::header_crc) != crc32(b_.first(at::header_crc))) return fail("header", "damaged (CRC mismatch)");
  if (u32(at::header_size) != kPartHeaderBytes) return fail("header", "header size must be 128");
  if (u64(at::file_size) != b_.size()) {
    return fail("header", "the file is " + std::to_string(b_.size()) + " bytes but its header says " +
                              std::to_string(u64(at::file_size)) + " (truncated or appended to)");
  }
  if (u32(at::contents_crc) != crc32(b_.subspan(kPartHeaderBytes))) return fail("contents", "damaged (CRC mismatch)");
  return Ok{};
}

Status PartReader::read_header(ShardPart& p) const {
  p.shard.index = u32(at::shard_index);
  p.shard.count = u32(at::shard_count);
  if (p.shard.count == 0 || p.shard.count > kMaxShards || p.shard.index >= p.shard.count) {
    return fail("header", "shard " + std::to_string(p.shard.index) + " of " + std::to_string(p.shard.count) +
                              " is not a shard (0 <= I < N <= " + std::to_string(kMaxShards) + ")");
  }
  p.world_volumes = u32(at::world_volumes);
  const std::uint32_t n = u32(at::part_volumes);
  if (p.world_volumes == 0 || p.world_volumes > kMaxVolumes || n > p.world_volumes) {
    return fail("header",
                "volume counts out of range (" + std::to_string(n) + " of " + std::to_string(p.world_volumes) + ")");
  }
  p.volumes.resize(n);
  p.fingerprint = {u64(at::fingerprint), u64(at::fingerprint + 8), u64(at::fingerprint + 16),
                   u64(at::fingerprint + 24)};
  const auto encoding = sh_encoding_from_code(u32(at::encoding));
  if (!encoding) return fail("header", "unknown probe encoding " + std::to_string(u32(at::encoding)));
  p.encoding = *encoding;
  const std::uint32_t flags = u32(at::flags);
  if ((flags & ~kFlagWritesGlobalMap) != 0) return fail("header", "unknown flags");
  p.writes_global_map = (flags & kFlagWritesGlobalMap) != 0;
  // The layout is fixed by the counts: table, world, log, back to back.
  const std::uint64_t world_at = u64(at::world), world_size = u64(at::world_size);
  const std::uint64_t log_at = u64(at::log), log_size = u64(at::log_size);
  if (u64(at::table) != kPartHeaderBytes || world_at != align8(kPartHeaderBytes + 4 * std::size_t{n}) ||
      !range_fits(world_at, world_size, b_.size()) || log_at != world_at + world_size ||
      !range_fits(log_at, log_size, b_.size()) || log_at + log_size != b_.size()) {
    return fail("header", "section offsets and sizes do not describe the file");
  }
  return Ok{};
}

Status PartReader::read_table(ShardPart& p) const {
  const std::uint64_t table_end = kPartHeaderBytes + 4 * std::uint64_t{p.volumes.size()};
  for (std::uint64_t i = table_end; i < u64(at::world); ++i) {
    if (b_[i] != 0) return fail("volume table", "padding must be zero");
  }
  for (std::size_t k = 0; k < p.volumes.size(); ++k) {
    p.volumes[k] = u32(kPartHeaderBytes + 4 * k);
    if (p.volumes[k] >= p.world_volumes || (k > 0 && p.volumes[k] <= p.volumes[k - 1])) {
      return fail("volume table", "volume indices must be ascending and below " + std::to_string(p.world_volumes));
    }
  }
  return Ok{};
}

Status PartReader::read_world(ShardPart& p) const {
  const auto section = checked_subspan(b_, u64(at::world), u64(at::world_size));
  if (!section) return fail("world", "outside the file");
  ProbesFileInfo info;
  auto world = read_probes(*section, name_ + " (world)", &info);
  if (!world.ok()) return world.error();
  if (world->volumes.size() != p.volumes.size()) {
    return fail("world", "holds " + std::to_string(world->volumes.size()) + " volumes but the table lists " +
                             std::to_string(p.volumes.size()));
  }
  for (const ShEncoding e : info.volume_encodings) {
    if (e != ShEncoding::float32) return fail("world", "a part stores its probes as float32");
  }
  p.world = std::move(*world);
  return Ok{};
}

Result<ShardPart> PartReader::read() const {
  if (Status s = check_envelope(); !s.ok()) return s.error();
  ShardPart p;
  if (Status s = read_header(p); !s.ok()) return s.error();
  if (Status s = read_table(p); !s.ok()) return s.error();
  if (Status s = read_world(p); !s.ok()) return s.error();
  const auto log = checked_subspan(b_, u64(at::log), u64(at::log_size));
  if (!log) return fail("log", "outside the file");
  p.log_json.assign(reinterpret_cast<const char*>(log->data()), log->size());
  return p;
}

}  // namespace

Result<std::vector<std::uint8_t>> encode_shard_part(const ShardPart& p) {
  if (Status s = check_part_shape(p); !s.ok()) return s.error();
  // The shard's world, lossless; the final encoding is applied by the merge.
  auto world = write_probes(p.world, ProbesWriteOptions{});
  if (!world.ok()) return world.error();
  const std::size_t world_at = align8(kPartHeaderBytes + 4 * p.volumes.size());
  const std::size_t log_at = world_at + world->size();
  std::vector<std::uint8_t> b(log_at + p.log_json.size(), 0);
  put_header(b, p, world_at, world->size(), log_at);
  for (std::size_t k = 0; k < p.volumes.size(); ++k) put_u32(b, kPartHeaderBytes + 4 * k, p.volumes[k]);
  std::memcpy(b.data() + world_at, world->data(), world->size());
  std::memcpy(b.data() + log_at, p.log_json.data(), p.log_json.size());
  put_u32(b, at::contents_crc, crc32(std::span<const std::uint8_t>(b).subspan(kPartHeaderBytes)));
  put_u32(b, at::header_crc, crc32(std::span<const std::uint8_t>(b).first(at::header_crc)));
  return b;
}

Status write_shard_part_file(const std::filesystem::path& path, const ShardPart& part) {
  auto bytes = encode_shard_part(part);
  if (!bytes.ok()) return Error{path.string(), bytes.error().element, bytes.error().message, bytes.error().kind};
  return write_file_atomic(path, *bytes);  // its errors name the path and carry their kind
}

Result<ShardPart> read_shard_part(std::span<const std::uint8_t> bytes, std::string_view name) {
  if (bytes.size() > kMaxPartBytes) {
    return Error{std::string(name), "", "larger than a part may be (" + std::to_string(kMaxPartBytes) + " bytes)",
                 ErrorKind::limit};
  }
  return PartReader(bytes, std::string(name)).read();
}

Result<ShardPart> read_shard_part_file(const std::filesystem::path& path) {
  // The size cap and the magic first, so a huge or wrong file is refused without reading it.
  const std::string name = path.string();
  const auto check = [&](std::span<const std::uint8_t> head, std::uint64_t size) -> Status {
    if (size > kMaxPartBytes) {
      return Error{name, "", "larger than a part may be (" + std::to_string(kMaxPartBytes) + " bytes)",
                   ErrorKind::limit};
    }
    // (A file too short for the magic is left to the reader, which says so.)
    if (head.size() == sizeof kPartMagic && std::memcmp(head.data(), kPartMagic, sizeof kPartMagic) != 0) {
      return Error{name, "header",
                   "not a probekit bake part (a file written by probekit bake --shard starts with PKBAKEPT)"};
    }
    return Ok{};
  };
  // read_file_checked names the path and says io or limit; the limit itself is the check's.
  auto bytes = read_file_checked(path, std::numeric_limits<std::size_t>::max(), sizeof kPartMagic, check);
  if (!bytes.ok()) return bytes.error();
  return read_shard_part(*bytes, name);
}

}  // namespace probekit::bake
