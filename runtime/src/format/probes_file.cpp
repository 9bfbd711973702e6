// The .probes reader and writer (layout in docs/probes-file-format.md).
//
// The reader goes through one checked-range helper for every access, so no count, offset or
// size from the file can lead to an out-of-bounds read, an overflow in a length check, or an
// allocation that the file's own size does not justify.
#include "probekit/runtime/format/probes_file.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <string>

#include "probekit/runtime/core/bytes.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/probes_view.h"

namespace probekit {

namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {'P', 'K', 'P', 'R', 'O', 'B', 'E', 'S'};

constexpr std::uint32_t make_tag(const char (&s)[5]) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(s[0])) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[1])) << 8) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[2])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[3])) << 24);
}

constexpr std::uint32_t kTagWorld = make_tag("WRLD");
constexpr std::uint32_t kTagVolumes = make_tag("VOLS");
constexpr std::uint32_t kTagProbes = make_tag("PRBS");
constexpr std::uint32_t kTagValidity = make_tag("VALD");
constexpr std::uint32_t kTagEnvMaps = make_tag("ENVM");
constexpr std::uint32_t kTagOverrides = make_tag("OVRD");
constexpr std::uint32_t kTagStrings = make_tag("STRS");
// Optional: probe visibility (world/visibility.h), written only when a volume has it.
constexpr std::uint32_t kTagVisibility = make_tag("VISB");
constexpr std::uint64_t kNoVisibility = ~std::uint64_t{0};  // a VISB directory entry's offset for none
constexpr std::uint64_t kVisibilityEntryBytes = 16;
// The order the writer emits them in (readers accept any order).
constexpr std::array<std::uint32_t, 7> kRequiredTags = {kTagWorld,   kTagVolumes,   kTagProbes, kTagValidity,
                                                        kTagEnvMaps, kTagOverrides, kTagStrings};

constexpr std::uint32_t kSectionOptional = 1u;   // section flag: readers that do not know the tag skip it
constexpr std::uint32_t kOverrideTwoSided = 1u;  // override flag (rectangles)
constexpr std::size_t kProbeBlockAlignment = 16;

enum class OverrideKind : std::uint32_t { directional = 0, ambient = 1, sphere = 2, rectangle = 3 };

std::string tag_name(std::uint32_t tag) {
  std::string s(4, '?');
  for (std::size_t k = 0; k < 4; ++k) {
    const auto c = static_cast<char>((tag >> (8 * k)) & 0xffu);
    s[k] = (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return s;
}

std::uint64_t align_up(std::uint64_t v, std::uint64_t a) { return (v + a - 1) / a * a; }

constexpr const char* kNotProbesFile = "not a .probes file (the magic number is not PKPROBES)";

bool has_magic(std::span<const std::uint8_t> first8) {
  return first8.size() >= kMagic.size() && std::memcmp(first8.data(), kMagic.data(), kMagic.size()) == 0;
}

std::string size_mismatch(std::uint64_t declared, std::uint64_t size) {
  return declared > size ? "file is truncated: the header says " + std::to_string(declared) + " bytes, the file has " +
                               std::to_string(size)
                         : "the file has " + std::to_string(size - declared) + " bytes after its declared end";
}

// What read_probes_file can tell from a file's first 24 bytes before reading the rest: the magic
// and the size the header declares (so a wrong or truncated multi-gigabyte file is refused
// without being read). Shorter files are left to the reader, which says why.
Status check_head(std::span<const std::uint8_t> head, std::uint64_t size, std::string_view path) {
  if (head.size() < 24) return Ok{};
  if (!has_magic(head)) return Error{std::string(path), "header", kNotProbesFile, ErrorKind::malformed};
  const std::uint64_t declared = load_le<std::uint64_t>(head.data() + 16);
  if (declared != size) return Error{std::string(path), "header", size_mismatch(declared, size), ErrorKind::malformed};
  return Ok{};
}

// ---------------------------------------------------------------------------------------------
// Writing

class ByteWriter {
 public:
  std::vector<std::uint8_t> bytes;

  void u8(std::uint8_t v) { bytes.push_back(v); }
  void u32(std::uint32_t v) { store_le(grow(4), v); }
  void u64(std::uint64_t v) { store_le(grow(8), v); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) { store_le_f32(grow(4), v); }
  void vec3(const Vec3& v) {
    f32(v.x);
    f32(v.y);
    f32(v.z);
  }
  void zeros(std::size_t n) { bytes.insert(bytes.end(), n, 0); }
  void pad_to(std::size_t alignment) {
    zeros(static_cast<std::size_t>(align_up(bytes.size(), alignment) - bytes.size()));
  }
  void append(std::span<const std::uint8_t> b) { bytes.insert(bytes.end(), b.begin(), b.end()); }
  void put_u32(std::size_t at, std::uint32_t v) { store_le(bytes.data() + at, v); }
  void put_u64(std::size_t at, std::uint64_t v) { store_le(bytes.data() + at, v); }

 private:
  // n new bytes at the end, to be stored into.
  std::uint8_t* grow(std::size_t n) {
    bytes.resize(bytes.size() + n);
    return bytes.data() + bytes.size() - n;
  }
};

struct StringPool {
  ByteWriter w;
  // Returns the offset of the string in the pool.
  std::uint32_t add(const std::string& s) {
    const auto at = static_cast<std::uint32_t>(w.bytes.size());
    w.append({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
    return at;
  }
};

void write_override(ByteWriter& w, OverrideKind kind, std::uint32_t flags, const Vec3& colour, const Vec3& a,
                    const Vec3& b, const Vec3& c) {
  w.u32(static_cast<std::uint32_t>(kind));
  w.u32(flags);
  w.vec3(colour);
  w.vec3(a);
  w.vec3(b);
  w.vec3(c);
  w.zeros(8);
}

// ---------------------------------------------------------------------------------------------
// Reading

// A read-only view of the file. Every accessor takes an offset that the caller has checked with
// has() (range_fits, which cannot overflow).
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> b) : b_(b) {}
  std::uint64_t size() const { return b_.size(); }
  bool has(std::uint64_t offset, std::uint64_t length) const { return range_fits(offset, length, b_.size()); }
  std::span<const std::uint8_t> span(std::uint64_t offset, std::uint64_t length) const {
    return b_.subspan(static_cast<std::size_t>(offset), static_cast<std::size_t>(length));
  }
  std::uint32_t u32(std::uint64_t at) const { return load_le<std::uint32_t>(at_ptr(at)); }
  std::uint64_t u64(std::uint64_t at) const { return load_le<std::uint64_t>(at_ptr(at)); }
  std::int32_t i32(std::uint64_t at) const { return static_cast<std::int32_t>(u32(at)); }
  float f32(std::uint64_t at) const { return load_le_f32(at_ptr(at)); }
  Vec3 vec3(std::uint64_t at) const { return {f32(at), f32(at + 4), f32(at + 8)}; }
  bool zero(std::uint64_t at, std::uint64_t length) const {
    const auto bytes = span(at, length);
    return std::all_of(bytes.begin(), bytes.end(), [](std::uint8_t b) { return b == 0; });
  }

 private:
  const std::uint8_t* at_ptr(std::uint64_t at) const { return b_.data() + static_cast<std::size_t>(at); }

  std::span<const std::uint8_t> b_;
};

struct Section {
  std::uint32_t tag = 0;
  std::uint32_t flags = 0;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint32_t crc = 0;
};

// A byte range [begin, end) of one section and the volume whose data it holds.
struct Block {
  std::uint64_t begin, end;
  std::uint32_t volume;
};

}  // namespace

namespace detail {

// Checks a file and describes it in a ProbesView; read_probes copies that view into a ProbeWorld.
class ProbesReader {
 public:
  ProbesReader(std::span<const std::uint8_t> bytes, std::string_view name, const ProbesReadOptions& options)
      : r_(bytes), name_(name), options_(options) {}

  // Describes the file in `view`; with `world`, also copies it out, and checks the copy (one
  // decode of the probes instead of two).
  Status read(ProbesView& view, ProbesFileInfo* info, ProbeWorld* world = nullptr);
  static ProbesView empty_view(std::span<const std::uint8_t> bytes, std::pmr::memory_resource* memory) {
    return ProbesView(bytes, memory);
  }

 private:
  Error fail(std::string element, std::string message, ErrorKind kind = ErrorKind::malformed) const {
    return Error{std::string(name_), std::move(element), std::move(message), kind};
  }
  static std::string sec(std::uint32_t tag) { return "section " + tag_name(tag); }
  const Section* find(std::uint32_t tag) const {
    for (const Section& s : sections_) {
      if (s.tag == tag) return &s;
    }
    return nullptr;
  }

  Status read_header();
  Status read_section_table();
  Status read_world_record(WorldView& world);
  Status read_strings_and_env_maps(ProbesView& view);
  Status read_volumes(ProbesView& view, ProbesFileInfo* info);
  Status check_volume_record(std::uint32_t v, std::uint64_t& total, ShEncoding& encoding, Block& probes,
                             Block& validity);
  Status fill_volume(std::uint32_t v, ShEncoding encoding, ProbesView& view, VolumeView& vol);
  Status read_visibility(ProbesView& view);
  Status read_overrides(std::uint32_t volume, std::uint32_t first, std::uint32_t count, LightingOverrides& out);
  Result<std::string_view> string_at(std::uint32_t offset, std::uint32_t length, const std::string& element) const;

  ByteReader r_;
  std::string_view name_;
  ProbesReadOptions options_;
  std::vector<Section> sections_;
  std::uint32_t version_ = 0;
  std::uint32_t volume_count_ = 0;
  std::uint32_t env_count_ = 0;
  std::uint32_t override_count_ = 0;
  std::uint64_t declared_probes_ = 0;
};

}  // namespace detail

namespace {

// Blocks of one section must not overlap: the memory a reader allocates then stays bounded by
// the file's size.
const Block* first_overlap(std::vector<Block>& blocks) {
  std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return a.begin < b.begin; });
  for (std::size_t k = 1; k < blocks.size(); ++k) {
    if (blocks[k].begin < blocks[k - 1].end) return &blocks[k];
  }
  return nullptr;
}

// validate_world names elements of the data model ("volumes[3].probes[7]"); say which section
// of the file holds them.
std::string section_of(const std::string& element) {
  if (element.rfind("settings", 0) == 0 || element.rfind("global_probe", 0) == 0) return "section WRLD";
  if (element.rfind("environment_maps", 0) == 0) return "section ENVM";
  if (element.find(".probes") != std::string::npos) return "section PRBS";
  if (element.find(".validity") != std::string::npos) return "section VALD";
  if (element.find(".overrides") != std::string::npos) return "section OVRD";
  if (element.find(".name") != std::string::npos) return "section STRS";
  return "section VOLS";
}

}  // namespace

using detail::ProbesReader;

Status ProbesReader::read_header() {
  if (r_.size() < kProbesHeaderBytes) {
    return fail("header", "file is too short for a .probes header (" + std::to_string(r_.size()) + " bytes, need 64)");
  }
  if (!has_magic(r_.span(0, 8))) return fail("header", kNotProbesFile);
  version_ = r_.u32(8);
  if (version_ != kProbesFileVersion) {
    return fail("header",
                "unsupported version " + std::to_string(version_) + " (this reader reads version " +
                    std::to_string(kProbesFileVersion) + ")",
                ErrorKind::unsupported);
  }
  if (options_.verify_crc && crc32(r_.span(0, 60)) != r_.u32(60))
    return fail("header", "CRC mismatch (damaged header)");
  if (r_.u32(12) != kProbesHeaderBytes) return fail("header", "header size is not 64");
  const std::uint64_t declared = r_.u64(16);
  if (declared != r_.size()) {
    return fail("header", size_mismatch(declared, r_.size()));
  }
  if (r_.u32(28) != 0) return fail("header", "unknown header flags");
  if (!r_.zero(44, 16)) return fail("header", "reserved bytes are not zero");
  return Ok{};
}

Status ProbesReader::read_section_table() {
  const std::uint32_t count = r_.u32(24);
  const std::uint64_t table = r_.u64(32);
  if (count == 0 || count > kProbesMaxSections) {
    return fail("section table", "section count " + std::to_string(count) + " is not in [1, 64]",
                count == 0 ? ErrorKind::malformed : ErrorKind::limit);
  }
  const std::uint64_t table_bytes = std::uint64_t{count} * kProbesSectionEntryBytes;
  if (table < kProbesHeaderBytes || table % 8 != 0 || !r_.has(table, table_bytes)) {
    return fail("section table", "the table (offset " + std::to_string(table) + ", " + std::to_string(count) +
                                     " entries) does not lie inside the file after the header");
  }
  if (options_.verify_crc && crc32(r_.span(table, table_bytes)) != r_.u32(40)) {
    return fail("section table", "CRC mismatch (damaged section table)");
  }
  const std::uint64_t data_start = table + table_bytes;
  std::vector<Section> all;  // every entry, including skipped optional ones
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::uint64_t e = table + std::uint64_t{k} * kProbesSectionEntryBytes;
    Section s{r_.u32(e), r_.u32(e + 4), r_.u64(e + 8), r_.u64(e + 16), r_.u32(e + 24)};
    const std::string element = "section table, entry " + std::to_string(k) + " (" + tag_name(s.tag) + ")";
    if (r_.u32(e + 28) != 0) return fail(element, "reserved field is not zero");
    if ((s.flags & ~kSectionOptional) != 0) return fail(element, "unknown section flags");
    if (s.offset % kProbesSectionAlignment != 0) return fail(element, "offset is not a multiple of 64");
    if (s.offset < data_start || !r_.has(s.offset, s.size)) {
      return fail(element, "the section (offset " + std::to_string(s.offset) + ", " + std::to_string(s.size) +
                               " bytes) does not lie inside the file after the section table");
    }
    all.push_back(s);
    const bool known =
        std::find(kRequiredTags.begin(), kRequiredTags.end(), s.tag) != kRequiredTags.end() || s.tag == kTagVisibility;
    if (!known) {
      if ((s.flags & kSectionOptional) != 0) continue;  // a newer writer's extra data: skip it
      return fail(element, "unsupported section (not marked optional)", ErrorKind::unsupported);
    }
    if (find(s.tag) != nullptr) return fail(element, "the section appears twice");
    sections_.push_back(s);
  }
  // Sections may not overlap (otherwise one block of bytes could be counted twice).
  std::vector<Section> sorted = all;
  std::sort(sorted.begin(), sorted.end(), [](const Section& a, const Section& b) { return a.offset < b.offset; });
  for (std::size_t k = 1; k < sorted.size(); ++k) {
    if (sorted[k].offset < sorted[k - 1].offset + sorted[k - 1].size) {
      return fail("section table",
                  "sections " + tag_name(sorted[k - 1].tag) + " and " + tag_name(sorted[k].tag) + " overlap");
    }
  }
  for (const std::uint32_t tag : kRequiredTags) {
    if (find(tag) == nullptr) return fail(sec(tag), "required section is missing");
  }
  // Every byte outside the header, the table and the sections is padding and must be zero, so
  // that no byte of the file escapes a check.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> covered = {{0, kProbesHeaderBytes}, {table, data_start}};
  for (const Section& s : all) covered.emplace_back(s.offset, s.offset + s.size);
  std::sort(covered.begin(), covered.end());
  std::uint64_t cursor = 0;
  for (const auto& [begin, end] : covered) {
    if (begin > cursor && !r_.zero(cursor, begin - cursor)) {
      return fail("padding", "non-zero bytes between sections at offset " + std::to_string(cursor));
    }
    cursor = std::max(cursor, end);
  }
  if (cursor < r_.size() && !r_.zero(cursor, r_.size() - cursor)) {
    return fail("padding", "non-zero bytes after the last section at offset " + std::to_string(cursor));
  }
  if (options_.verify_crc) {
    for (const Section& s : sections_) {
      if (crc32(r_.span(s.offset, s.size)) != s.crc) return fail(sec(s.tag), "CRC mismatch (damaged data)");
    }
  }
  return Ok{};
}

Status ProbesReader::read_world_record(WorldView& world) {
  const Section& s = *find(kTagWorld);
  if (s.size != kProbesWorldRecordBytes) {
    return fail(sec(s.tag), "size " + std::to_string(s.size) + " is not " + std::to_string(kProbesWorldRecordBytes));
  }
  const std::uint64_t o = s.offset;
  world.global_probe = decode_sh(ShEncoding::float32, r_.span(o, kShFloat32Bytes));
  world.settings.time_averaging_half_life = r_.f32(o + 108);
  world.settings.validity_fade = r_.f32(o + 112);
  world.settings.global_environment_map = r_.i32(o + 116);
  volume_count_ = r_.u32(o + 120);
  env_count_ = r_.u32(o + 124);
  override_count_ = r_.u32(o + 128);
  declared_probes_ = r_.u64(o + 136);
  if (r_.u32(o + 132) != 0 || !r_.zero(o + 144, 16)) return fail(sec(s.tag), "reserved bytes are not zero");
  if (volume_count_ > kMaxVolumes) {
    return fail(sec(s.tag), "volume count " + std::to_string(volume_count_) + " exceeds 65536", ErrorKind::limit);
  }
  if (env_count_ > kMaxEnvironmentMaps) {
    return fail(sec(s.tag), "environment-map count " + std::to_string(env_count_) + " exceeds 65536", ErrorKind::limit);
  }
  if (std::uint64_t{override_count_} > std::uint64_t{volume_count_} * kMaxOverridesPerVolume) {
    return fail(sec(s.tag), "override count " + std::to_string(override_count_) + " exceeds 4096 per volume",
                ErrorKind::limit);
  }
  if (declared_probes_ > kMaxWorldProbes) return fail(sec(s.tag), "probe count exceeds 2^28", ErrorKind::limit);
  return Ok{};
}

Result<std::string_view> ProbesReader::string_at(std::uint32_t offset, std::uint32_t length,
                                                 const std::string& element) const {
  const Section& s = *find(kTagStrings);
  if (length > kMaxPathBytes) return fail(element, "string longer than 4096 bytes", ErrorKind::limit);
  if (!range_fits(offset, length, s.size)) {
    return fail(element, "string (offset " + std::to_string(offset) + ", " + std::to_string(length) +
                             " bytes) lies outside section STRS");
  }
  const auto bytes = r_.span(s.offset + offset, length);
  return std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

Status ProbesReader::read_strings_and_env_maps(ProbesView& view) {
  const Section& s = *find(kTagEnvMaps);
  if (s.size != std::uint64_t{env_count_} * kProbesEnvRecordBytes) {
    return fail(sec(s.tag), "size " + std::to_string(s.size) + " does not match " + std::to_string(env_count_) +
                                " records of 32 bytes (count from section WRLD)");
  }
  view.maps_.resize(env_count_);
  for (std::uint32_t k = 0; k < env_count_; ++k) {
    const std::uint64_t o = s.offset + std::uint64_t{k} * kProbesEnvRecordBytes;
    const std::string element = sec(s.tag) + ", environment map " + std::to_string(k);
    if (!r_.zero(o + 20, 12)) return fail(element, "reserved bytes are not zero");
    EnvironmentMapView& m = view.maps_[k];
    m.capture_position = r_.vec3(o);
    Result<std::string_view> path = string_at(r_.u32(o + 12), r_.u32(o + 16), element + ", path");
    if (!path) return path.error();
    m.path = *path;
  }
  return Ok{};
}

Status ProbesReader::read_overrides(std::uint32_t volume, std::uint32_t first, std::uint32_t count,
                                    LightingOverrides& out) {
  const Section& s = *find(kTagOverrides);
  const std::string vol = sec(kTagVolumes) + ", volume " + std::to_string(volume);
  if (count > kMaxOverridesPerVolume) return fail(vol, "more than 4096 override lights", ErrorKind::limit);
  if (!range_fits(first, count, override_count_)) {
    return fail(vol, "override lights [" + std::to_string(first) + ", +" + std::to_string(count) +
                         ") lie outside the " + std::to_string(override_count_) + " in section OVRD");
  }
  for (std::uint32_t k = first; k < first + count; ++k) {
    const std::uint64_t o = s.offset + std::uint64_t{k} * kProbesOverrideRecordBytes;
    const std::string element = sec(s.tag) + ", light " + std::to_string(k);
    const std::uint32_t kind = r_.u32(o);
    const std::uint32_t flags = r_.u32(o + 4);
    const Vec3 colour = r_.vec3(o + 8), a = r_.vec3(o + 20), b = r_.vec3(o + 32), c = r_.vec3(o + 44);
    if (!r_.zero(o + 56, 8)) return fail(element, "reserved bytes are not zero");
    const bool is_rect = kind == static_cast<std::uint32_t>(OverrideKind::rectangle);
    if ((flags & ~(is_rect ? kOverrideTwoSided : 0u)) != 0) return fail(element, "unknown flags");
    switch (kind) {
      case static_cast<std::uint32_t>(OverrideKind::directional): out.directional.push_back({a, colour}); break;
      case static_cast<std::uint32_t>(OverrideKind::ambient): out.ambient.push_back({colour}); break;
      case static_cast<std::uint32_t>(OverrideKind::sphere): out.spheres.push_back({a, b.x, colour}); break;
      case static_cast<std::uint32_t>(OverrideKind::rectangle):
        out.rectangles.push_back({a, b, c, colour, (flags & kOverrideTwoSided) != 0});
        break;
      default: return fail(element, "unknown light kind " + std::to_string(kind), ErrorKind::unsupported);
    }
  }
  return Ok{};
}

// Pass 1 of read_volumes for one record: its sizes and ranges, before anything is allocated.
Status ProbesReader::check_volume_record(std::uint32_t v, std::uint64_t& total, ShEncoding& encoding, Block& probes,
                                         Block& validity) {
  const Section& vs = *find(kTagVolumes);
  const Section& ps = *find(kTagProbes);
  const Section& ds = *find(kTagValidity);
  const std::uint64_t o = vs.offset + std::uint64_t{v} * kProbesVolumeRecordBytes;
  const std::string element = sec(vs.tag) + ", volume " + std::to_string(v);
  const std::uint32_t nx = r_.u32(o + 52), ny = r_.u32(o + 56), nz = r_.u32(o + 60);
  for (const std::uint32_t n : {nx, ny, nz}) {
    if (n < 1 || n > kMaxDensityPerAxis) {
      return fail(element, "density " + std::to_string(n) + " is not in [1, 4096]",
                  n < 1 ? ErrorKind::malformed : ErrorKind::limit);
    }
  }
  const std::uint64_t count = std::uint64_t{nx} * ny * nz;
  if (count > kMaxProbesPerVolume) return fail(element, "more than 2^24 probes", ErrorKind::limit);
  total += count;
  if (total > kMaxWorldProbes) return fail(element, "the world has more than 2^28 probes", ErrorKind::limit);
  const std::optional<ShEncoding> enc = sh_encoding_from_code(r_.u32(o + 72));
  if (!enc) return fail(element, "unknown probe encoding " + std::to_string(r_.u32(o + 72)), ErrorKind::unsupported);
  encoding = *enc;
  if (r_.u32(o + 76) != 0) return fail(element, "unknown volume flags");
  if (!r_.zero(o + 112, 16)) return fail(element, "reserved bytes are not zero");
  const std::uint64_t po = r_.u64(o + 80), pbytes = count * sh_encoded_size(*enc);
  if (po % kProbeBlockAlignment != 0) return fail(element, "probe block offset is not a multiple of 16");
  if (!range_fits(po, pbytes, ps.size)) {
    return fail(element, "probe block (offset " + std::to_string(po) + ", " + std::to_string(pbytes) +
                             " bytes) lies outside section PRBS (" + std::to_string(ps.size) + " bytes)");
  }
  const std::uint64_t vo = r_.u64(o + 88), vbytes = (count + 7) / 8;
  if (!range_fits(vo, vbytes, ds.size)) {
    return fail(element, "validity bits (offset " + std::to_string(vo) + ", " + std::to_string(vbytes) +
                             " bytes) lie outside section VALD (" + std::to_string(ds.size) + " bytes)");
  }
  probes = {po, po + pbytes, v};
  validity = {vo, vo + vbytes, v};
  return Ok{};
}

// Pass 2 of read_volumes for one volume, whose record pass 1 has checked.
Status ProbesReader::fill_volume(std::uint32_t v, ShEncoding encoding, ProbesView& view, VolumeView& vol) {
  const Section& vs = *find(kTagVolumes);
  const Section& ps = *find(kTagProbes);
  const Section& ds = *find(kTagValidity);
  const std::uint64_t o = vs.offset + std::uint64_t{v} * kProbesVolumeRecordBytes;
  const std::string element = sec(vs.tag) + ", volume " + std::to_string(v);
  vol.box.centre = r_.vec3(o);
  vol.box.rotation = {r_.f32(o + 12), r_.f32(o + 16), r_.f32(o + 20), r_.f32(o + 24)};
  vol.box.half_extents = r_.vec3(o + 28);
  vol.fade_distance = r_.vec3(o + 40);
  vol.density = {r_.u32(o + 52), r_.u32(o + 56), r_.u32(o + 60)};
  vol.priority = r_.i32(o + 64);
  vol.environment_map = r_.i32(o + 68);
  const auto count = static_cast<std::size_t>(vol.density.count());
  vol.encoding = encoding;
  vol.probes = r_.span(ps.offset + r_.u64(o + 80), count * sh_encoded_size(encoding)).data();
  const std::uint64_t vo = ds.offset + r_.u64(o + 88);
  vol.validity = r_.span(vo, (count + 7) / 8).data();
  vol.validity_bits = true;
  if (count % 8 != 0 && (static_cast<unsigned>(r_.span(vo + count / 8, 1)[0]) >> (count % 8)) != 0) {
    return fail(sec(kTagValidity) + ", volume " + std::to_string(v), "padding bits after the last probe are not zero");
  }
  LightingOverrides overrides;
  if (Status st = read_overrides(v, r_.u32(o + 96), r_.u32(o + 100), overrides); !st) return st;
  if (!overrides.empty()) vol.overrides = &view.overrides_.emplace_back(std::move(overrides));
  const std::uint32_t name_length = r_.u32(o + 108);
  if (name_length > 0) {
    Result<std::string_view> name = string_at(r_.u32(o + 104), name_length, element + ", name");
    if (!name) return name.error();
    vol.name = *name;
  } else if (r_.u32(o + 104) != 0) {
    return fail(element, "empty name with a non-zero offset");
  }
  return Ok{};
}

Status ProbesReader::read_volumes(ProbesView& view, ProbesFileInfo* info) {
  const Section& vs = *find(kTagVolumes);
  const Section& os = *find(kTagOverrides);
  if (vs.size != std::uint64_t{volume_count_} * kProbesVolumeRecordBytes) {
    return fail(sec(vs.tag), "size " + std::to_string(vs.size) + " does not match " + std::to_string(volume_count_) +
                                 " records of 128 bytes (count from section WRLD)");
  }
  if (os.size != std::uint64_t{override_count_} * kProbesOverrideRecordBytes) {
    return fail(sec(os.tag), "size " + std::to_string(os.size) + " does not match " + std::to_string(override_count_) +
                                 " records of 64 bytes (count from section WRLD)");
  }
  // Pass 1: check every record's sizes and ranges before allocating anything.
  std::vector<Block> probe_blocks, valid_blocks;
  std::vector<ShEncoding> encodings(volume_count_);
  std::uint64_t total = 0;
  for (std::uint32_t v = 0; v < volume_count_; ++v) {
    Block probes{}, validity{};
    if (Status st = check_volume_record(v, total, encodings[v], probes, validity); !st) return st;
    probe_blocks.push_back(probes);
    valid_blocks.push_back(validity);
  }
  if (total != declared_probes_) {
    return fail(sec(kTagWorld), "probe count " + std::to_string(declared_probes_) + " does not match the volumes' " +
                                    std::to_string(total));
  }
  if (const Block* b = first_overlap(probe_blocks)) {
    return fail(sec(vs.tag) + ", volume " + std::to_string(b->volume), "probe block overlaps another volume's");
  }
  if (const Block* b = first_overlap(valid_blocks)) {
    return fail(sec(vs.tag) + ", volume " + std::to_string(b->volume), "validity bits overlap another volume's");
  }

  // Pass 2: describe the volumes where they lie.
  view.volumes_.resize(volume_count_);
  view.overrides_.reserve(volume_count_);  // VolumeView::overrides points into it: no reallocation
  for (std::uint32_t v = 0; v < volume_count_; ++v) {
    if (Status st = fill_volume(v, encodings[v], view, view.volumes_[v]); !st) return st;
  }
  if (info != nullptr) info->volume_encodings = std::move(encodings);
  return Ok{};
}

// Section VISB: a directory of one 16-byte entry a volume (u64 offset of its words in the
// section, or all ones for none; u32 flags 0; u32 reserved 0), then the blocks of 8 u32 words a
// probe, each at a multiple of 16 after the directory, not overlapping.
Status ProbesReader::read_visibility(ProbesView& view) {
  const Section* s = find(kTagVisibility);
  if (s == nullptr) return Ok{};
  const std::string element = sec(kTagVisibility);
  const std::uint64_t directory = std::uint64_t{volume_count_} * kVisibilityEntryBytes;
  if (s->size < directory) {
    return fail(element, "size " + std::to_string(s->size) + " is smaller than its directory (" +
                             std::to_string(volume_count_) + " entries of 16 bytes)");
  }
  std::vector<Block> blocks;
  for (std::uint32_t v = 0; v < volume_count_; ++v) {
    const std::uint64_t e = s->offset + std::uint64_t{v} * kVisibilityEntryBytes;
    const std::string entry = element + ", volume " + std::to_string(v);
    if (r_.u32(e + 8) != 0 || r_.u32(e + 12) != 0) return fail(entry, "flags or reserved field is not zero");
    const std::uint64_t at = r_.u64(e);
    if (at == kNoVisibility) continue;
    VolumeView& vol = view.volumes_[v];
    const std::uint64_t bytes = vol.density.count() * kOctantsPerProbe * 4;
    if (at < directory || at % 16 != 0 || !range_fits(at, bytes, s->size)) {
      return fail(entry, "visibility block (offset " + std::to_string(at) + ", " + std::to_string(bytes) +
                             " bytes) does not lie in the section after its directory at a multiple of 16");
    }
    blocks.push_back({at, at + bytes, v});
    vol.visibility = r_.span(s->offset + at, bytes).data();
  }
  if (const Block* b = first_overlap(blocks)) {
    return fail(element + ", volume " + std::to_string(b->volume), "visibility block overlaps another volume's");
  }
  return Ok{};
}

Status ProbesReader::read(ProbesView& view, ProbesFileInfo* info, ProbeWorld* world) {
  if (Status st = read_header(); !st) return st.error();
  if (Status st = read_section_table(); !st) return st.error();
  if (Status st = read_world_record(view.view_); !st) return st.error();
  if (Status st = read_strings_and_env_maps(view); !st) return st.error();
  if (Status st = read_volumes(view, info); !st) return st.error();
  if (Status st = read_visibility(view); !st) return st.error();
  view.view_.volumes = view.volumes_;
  view.view_.environment_maps = view.maps_;
  // (The structure is checked: every block lies in the file, so the copy reads only the file.)
  if (world != nullptr) *world = to_probe_world(view.view_);
  if (Status st = world != nullptr ? validate_world(*world, name_) : validate_world(view.view_, name_); !st) {
    Error e = st.error();
    e.element = section_of(e.element) + ", " + e.element;
    return e;
  }
  if (info != nullptr) {
    info->version = version_;
    info->file_size = r_.size();
    info->sections.clear();
    for (const Section& s : sections_) info->sections.push_back({tag_name(s.tag), s.flags, s.offset, s.size, s.crc});
  }
  return Ok{};
}

ProbesView::ProbesView(std::span<const std::uint8_t> bytes, std::pmr::memory_resource* memory)
    : bytes_(bytes),
      volumes_(memory != nullptr ? memory : std::pmr::get_default_resource()),
      maps_(volumes_.get_allocator()),
      overrides_(volumes_.get_allocator()) {}

Result<ProbesView> ProbesView::open(std::span<const std::uint8_t> bytes, std::string_view name, ProbesFileInfo* info,
                                    const ProbesReadOptions& options, std::pmr::memory_resource* memory) {
  ProbesView view = ProbesReader::empty_view(bytes, memory);
  if (Status st = ProbesReader(bytes, name, options).read(view, info); !st) return st.error();
  return view;
}

std::size_t ProbesView::memory_bytes() const {
  std::size_t n = volumes_.capacity() * sizeof(VolumeView) + maps_.capacity() * sizeof(EnvironmentMapView) +
                  overrides_.capacity() * sizeof(LightingOverrides);
  for (const LightingOverrides& o : overrides_) {
    n += o.directional.capacity() * sizeof(DirectionalOverride) + o.ambient.capacity() * sizeof(AmbientOverride) +
         o.spheres.capacity() * sizeof(SphereLightOverride) + o.rectangles.capacity() * sizeof(RectLightOverride);
  }
  return n;
}

namespace {

// The sections write_probes fills, in the file's order (kRequiredTags).
struct SectionWriters {
  ByteWriter world, volumes, probes, validity, environment, overrides, visibility;
  StringPool strings;
  std::uint32_t override_count = 0;
  std::uint64_t probe_count = 0;
};

void write_environment_maps(const ProbeWorld& world, SectionWriters& w) {
  for (const EnvironmentMap& m : world.environment_maps) {
    w.environment.vec3(m.capture_position);
    w.environment.u32(w.strings.add(m.path));
    w.environment.u32(static_cast<std::uint32_t>(m.path.size()));
    w.environment.zeros(12);
  }
}

// The validity flags of a volume, 8 to a byte, least significant bit first.
void write_validity_bits(const ProbeVolume& vol, ByteWriter& valid) {
  for (std::size_t p = 0; p < vol.validity.size(); p += 8) {
    std::uint8_t byte = 0;
    for (std::size_t b = 0; b < 8 && p + b < vol.validity.size(); ++b) {
      byte = static_cast<std::uint8_t>(byte | ((vol.validity[p + b] != 0 ? 1u : 0u) << b));
    }
    valid.u8(byte);
  }
}

void write_volume_overrides(const LightingOverrides& o, ByteWriter& ovr) {
  for (const auto& d : o.directional)
    write_override(ovr, OverrideKind::directional, 0, d.illuminance, d.direction, {}, {});
  for (const auto& a : o.ambient) write_override(ovr, OverrideKind::ambient, 0, a.radiance, {}, {}, {});
  for (const auto& s : o.spheres)
    write_override(ovr, OverrideKind::sphere, 0, s.radiance, s.centre, {s.radius, 0, 0}, {});
  for (const auto& r : o.rectangles) {
    write_override(ovr, OverrideKind::rectangle, r.two_sided ? kOverrideTwoSided : 0u, r.radiance, r.centre, r.half_u,
                   r.half_v);
  }
}

// One volume: its probes, validity bits and overrides into their sections, then its record.
void write_volume(const ProbeVolume& vol, ShEncoding enc, SectionWriters& w, std::vector<std::uint8_t>& encoded) {
  w.probes.pad_to(kProbeBlockAlignment);
  const std::uint64_t probe_offset = w.probes.bytes.size();
  encoded.assign(vol.probes.size() * sh_encoded_size(enc), 0);
  encode_sh_array(vol.probes, enc, encoded);
  w.probes.append(encoded);
  const std::uint64_t valid_offset = w.validity.bytes.size();
  write_validity_bits(vol, w.validity);
  const std::uint32_t first_override = w.override_count;
  write_volume_overrides(vol.overrides, w.overrides);
  w.override_count += static_cast<std::uint32_t>(vol.overrides.size());

  ByteWriter& r = w.volumes;
  r.vec3(vol.box.centre);
  r.f32(vol.box.rotation.x);
  r.f32(vol.box.rotation.y);
  r.f32(vol.box.rotation.z);
  r.f32(vol.box.rotation.w);
  r.vec3(vol.box.half_extents);
  r.vec3(vol.fade_distance);
  r.u32(vol.density.x);
  r.u32(vol.density.y);
  r.u32(vol.density.z);
  r.i32(vol.priority);
  r.i32(vol.environment_map);
  r.u32(static_cast<std::uint32_t>(enc));
  r.u32(0);
  r.u64(probe_offset);
  r.u64(valid_offset);
  r.u32(first_override);
  r.u32(static_cast<std::uint32_t>(vol.overrides.size()));
  r.u32(vol.name.empty() ? 0u : w.strings.add(vol.name));
  r.u32(static_cast<std::uint32_t>(vol.name.size()));
  r.zeros(16);
  w.probe_count += vol.probes.size();
}

void write_world_record(const ProbeWorld& world, SectionWriters& w) {
  ByteWriter& r = w.world;
  r.append(encode_sh_float32(world.global_probe));
  r.f32(world.settings.time_averaging_half_life);
  r.f32(world.settings.validity_fade);
  r.i32(world.settings.global_environment_map);
  r.u32(static_cast<std::uint32_t>(world.volumes.size()));
  r.u32(static_cast<std::uint32_t>(world.environment_maps.size()));
  r.u32(w.override_count);
  r.u32(0);
  r.u64(w.probe_count);
  r.zeros(16);
}

// Section VISB (ProbesReader::read_visibility) for the volumes that have visibility.
void write_visibility(const ProbeWorld& world, ByteWriter& out) {
  std::uint64_t at = world.volumes.size() * kVisibilityEntryBytes;
  for (const ProbeVolume& vol : world.volumes) {
    out.u64(vol.visibility.empty() ? kNoVisibility : at);
    out.zeros(8);
    at += vol.visibility.size() * 4;
  }
  for (const ProbeVolume& vol : world.volumes) {
    for (const std::uint32_t word : vol.visibility) out.u32(word);
  }
}

bool any_visibility(const ProbeWorld& world) {
  return std::any_of(world.volumes.begin(), world.volumes.end(),
                     [](const ProbeVolume& v) { return !v.visibility.empty(); });
}

// Header, section table and the sections, each aligned and checksummed.
std::vector<std::uint8_t> assemble_file(const SectionWriters& w) {
  struct Body {
    std::uint32_t tag;
    std::uint32_t flags;
    const ByteWriter* bytes;
  };
  std::vector<Body> bodies = {{kTagWorld, 0, &w.world},         {kTagVolumes, 0, &w.volumes},
                              {kTagProbes, 0, &w.probes},       {kTagValidity, 0, &w.validity},
                              {kTagEnvMaps, 0, &w.environment}, {kTagOverrides, 0, &w.overrides},
                              {kTagStrings, 0, &w.strings.w}};
  if (!w.visibility.bytes.empty()) bodies.push_back({kTagVisibility, kSectionOptional, &w.visibility});
  ByteWriter file;
  file.zeros(kProbesHeaderBytes);
  const std::size_t table = file.bytes.size();
  file.zeros(bodies.size() * kProbesSectionEntryBytes);
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    file.pad_to(kProbesSectionAlignment);
    const std::size_t offset = file.bytes.size();
    file.append(bodies[k].bytes->bytes);
    const std::size_t e = table + k * kProbesSectionEntryBytes;
    file.put_u32(e, bodies[k].tag);
    file.put_u32(e + 4, bodies[k].flags);
    file.put_u64(e + 8, offset);
    file.put_u64(e + 16, bodies[k].bytes->bytes.size());
    file.put_u32(e + 24, crc32(bodies[k].bytes->bytes));
  }
  std::copy(kMagic.begin(), kMagic.end(), file.bytes.begin());
  file.put_u32(8, kProbesFileVersion);
  file.put_u32(12, kProbesHeaderBytes);
  file.put_u64(16, file.bytes.size());
  file.put_u32(24, static_cast<std::uint32_t>(bodies.size()));
  file.put_u32(28, 0);
  file.put_u64(32, table);
  file.put_u32(
      40, crc32(std::span<const std::uint8_t>(file.bytes).subspan(table, bodies.size() * kProbesSectionEntryBytes)));
  file.put_u32(60, crc32(std::span<const std::uint8_t>(file.bytes).first(60)));
  return std::move(file.bytes);
}

}  // namespace

Result<std::vector<std::uint8_t>> write_probes(const ProbeWorld& world, const ProbesWriteOptions& options) {
  if (Status st = validate_world(world); !st) return st.error();
  if (!options.per_volume_encoding.empty() && options.per_volume_encoding.size() != world.volumes.size()) {
    return Error{"", "per_volume_encoding", "needs one encoding per volume", ErrorKind::invalid_argument};
  }
  SectionWriters w;
  write_environment_maps(world, w);
  std::vector<std::uint8_t> encoded;
  for (std::size_t v = 0; v < world.volumes.size(); ++v) {
    const ShEncoding enc = options.per_volume_encoding.empty() ? options.encoding : options.per_volume_encoding[v];
    write_volume(world.volumes[v], enc, w, encoded);
  }
  write_world_record(world, w);
  if (any_visibility(world)) write_visibility(world, w.visibility);
  return assemble_file(w);
}

Status write_probes_file(std::string_view path, const ProbeWorld& world, const ProbesWriteOptions& options) {
  Result<std::vector<std::uint8_t>> bytes = write_probes(world, options);
  if (!bytes) {
    Error e = bytes.error();
    e.file = std::string(path);
    return e;
  }
  return write_file_atomic(path, *bytes);
}

Result<ProbeWorld> read_probes(std::span<const std::uint8_t> bytes, std::string_view name, ProbesFileInfo* info,
                               const ProbesReadOptions& options) {
  ProbesView view = ProbesReader::empty_view(bytes, nullptr);
  ProbeWorld world;
  if (Status st = ProbesReader(bytes, name, options).read(view, info, &world); !st) return st.error();
  return world;
}

Result<ProbeWorld> read_probes_file(std::string_view path, ProbesFileInfo* info, const ProbesReadOptions& options) {
  Result<std::vector<std::uint8_t>> bytes = read_file_checked(
      path, kMaxReadFileBytes, 24,
      [&](std::span<const std::uint8_t> head, std::uint64_t size) { return check_head(head, size, path); });
  if (!bytes) return bytes.error();
  return read_probes(*bytes, path, info, options);
}

}  // namespace probekit
