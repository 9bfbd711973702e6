// The corruption battery for the .probes reader: every truncation of a small world, 10,000
// copies with random bit flips, and forged headers, counts, offsets and sizes (with the CRCs
// recomputed so the forgery reaches the structural checks). Every case must end in an Error
// that names the file, and none may crash or read out of bounds (run it under the asan preset).
// Each damaged copy lives in its own exactly-sized allocation, so AddressSanitizer sees any
// read past its end.
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "format/probes_file_test_world.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit {
namespace {

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (std::size_t k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
}
void put_u64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (std::size_t k = 0; k < 8; ++k) b[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
}
std::uint32_t get_u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
std::uint64_t get_u64(const std::vector<std::uint8_t>& b, std::size_t at) {
  return get_u32(b, at) | (static_cast<std::uint64_t>(get_u32(b, at + 4)) << 32);
}

// Offsets of the sections, from a well-formed file's table.
std::size_t section_offset(const std::vector<std::uint8_t>& b, const char* tag) {
  const std::uint32_t n = get_u32(b, 24);
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::size_t e = 64 + 32 * k;
    if (std::memcmp(&b[e], tag, 4) == 0) return static_cast<std::size_t>(get_u64(b, e + 8));
  }
  ADD_FAILURE() << "no section " << tag;
  return 0;
}

// Recomputes every CRC so that a forged value passes them.
void fix_crcs(std::vector<std::uint8_t>& b) {
  const std::uint32_t n = get_u32(b, 24);
  for (std::uint32_t k = 0; k < n && 64 + 32 * (static_cast<std::size_t>(k) + 1) <= b.size(); ++k) {
    const std::size_t e = 64 + 32 * k;
    const std::uint64_t off = get_u64(b, e + 8), size = get_u64(b, e + 16);
    if (off <= b.size() && size <= b.size() - off) put_u32(b, e + 24, crc32(std::span(b).subspan(off, size)));
  }
  if (64 + 32 * static_cast<std::size_t>(n) <= b.size())
    put_u32(b, 40, crc32(std::span(b).subspan(64, 32 * std::size_t{n})));
  put_u32(b, 60, crc32(std::span(b).first(60)));
}

// Reads a copy placed in an allocation of exactly its size; returns the error (nullopt if ok).
std::optional<Error> read_copy(const std::vector<std::uint8_t>& bytes, std::size_t length, bool verify_crc = true) {
  std::unique_ptr<std::uint8_t[]> exact(new std::uint8_t[length == 0 ? 1 : length]);
  if (length > 0) std::memcpy(exact.get(), bytes.data(), length);
  ProbesReadOptions opt;
  opt.verify_crc = verify_crc;
  const Result<ProbeWorld> r = read_probes({exact.get(), length}, "damaged.probes", nullptr, opt);
  if (r.ok()) return std::nullopt;
  return r.error();
}

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

std::vector<std::uint8_t> small_file(ShEncoding enc = ShEncoding::float32, bool visibility = false) {
  ProbesWriteOptions opt;
  opt.encoding = enc;
  return *write_probes(visibility ? test::file_test_world_with_visibility() : test::file_test_world(), opt);
}

TEST(ProbesFileCorruption, EveryTruncationIsAnError) {
  for (const auto& [enc, visibility] : {std::pair{ShEncoding::float32, false}, std::pair{ShEncoding::compact32, false},
                                        std::pair{ShEncoding::float32, true}}) {
    const std::vector<std::uint8_t> file = small_file(enc, visibility);
    ASSERT_FALSE(read_copy(file, file.size()));
    for (std::size_t n = 0; n < file.size(); ++n) {
      const std::optional<Error> e = read_copy(file, n);
      ASSERT_TRUE(e) << "truncated to " << n << " bytes";
      ASSERT_EQ(e->file, "damaged.probes");
      ASSERT_EQ(e->kind, ErrorKind::malformed) << e->to_string();
    }
    // And the same without CRC checks: the structure alone must catch every truncation.
    for (std::size_t n = 0; n < file.size(); ++n) {
      const std::optional<Error> e = read_copy(file, n, false);
      ASSERT_TRUE(e) << n;
      ASSERT_EQ(e->kind, ErrorKind::malformed) << e->to_string();
    }
  }
}

TEST(ProbesFileCorruption, RandomBitFlipsAreAllCaught) {
  const std::vector<std::uint8_t> file = small_file();
  test::Rng rng(99);
  for (int copy = 0; copy < 10000; ++copy) {
    std::vector<std::uint8_t> damaged = file;
    const int flips = 1 + static_cast<int>(rng.next() % 4);
    for (int f = 0; f < flips; ++f) {
      const std::size_t at = rng.next() % damaged.size();
      damaged[at] = static_cast<std::uint8_t>(damaged[at] ^ (1u << (rng.next() % 8)));
    }
    if (damaged == file) continue;  // two flips cancelled
    ASSERT_TRUE(read_copy(damaged, damaged.size())) << "copy " << copy;
  }
}

TEST(ProbesFileCorruption, RandomBitFlipsWithoutCrcNeverCrash) {
  // With CRCs off, a flip in a probe may give a different but valid world; whatever the reader
  // returns must be an error or a world that passes validation.
  const std::vector<std::uint8_t> file = small_file(ShEncoding::half);
  test::Rng rng(7);
  int errors = 0;
  for (int copy = 0; copy < 3000; ++copy) {
    std::vector<std::uint8_t> damaged = file;
    for (int f = 0; f < 3; ++f) {
      const std::size_t at = rng.next() % damaged.size();
      damaged[at] = static_cast<std::uint8_t>(damaged[at] ^ (1u << (rng.next() % 8)));
    }
    ProbesReadOptions opt;
    opt.verify_crc = false;
    const Result<ProbeWorld> r = read_probes(damaged, "x", nullptr, opt);
    if (r.ok()) {
      ASSERT_TRUE(validate_world(*r).ok());
    } else {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100);
}

struct Forgery {
  const char* what;
  std::function<void(std::vector<std::uint8_t>&)> apply;
  ErrorKind kind;
  const char* element;  // what the error's element starts with
};

TEST(ProbesFileCorruption, ForgedCountsOffsetsAndSizes) {
  const std::vector<std::uint8_t> file = small_file();
  const std::size_t wrld = section_offset(file, "WRLD");
  const std::size_t vols = section_offset(file, "VOLS");
  const std::size_t envm = section_offset(file, "ENVM");
  const std::size_t ovrd = section_offset(file, "OVRD");
  const std::vector<Forgery> forgeries = {
      {"magic", [](auto& b) { b[0] = 'X'; }, ErrorKind::malformed, "header"},
      {"version", [](auto& b) { put_u32(b, 8, 7); }, ErrorKind::unsupported, "header"},
      {"file size", [](auto& b) { put_u64(b, 16, ~0ull); }, ErrorKind::malformed, "header"},
      {"section count", [](auto& b) { put_u32(b, 24, 0xffffffffu); }, ErrorKind::limit, "section table"},
      {"table offset", [](auto& b) { put_u64(b, 32, ~0ull - 7); }, ErrorKind::malformed, "section table"},
      {"section offset", [](auto& b) { put_u64(b, 64 + 8, ~0ull - 63); }, ErrorKind::malformed,
       "section table, entry 0 (WRLD)"},
      {"section size", [](auto& b) { put_u64(b, 64 + 32 * 2 + 16, ~0ull); }, ErrorKind::malformed,
       "section table, entry 2 (PRBS)"},
      {"unknown section", [](auto& b) { std::memcpy(&b[64 + 32 * 6], "ZZZZ", 4); }, ErrorKind::unsupported,
       "section table, entry 6 (ZZZZ)"},
      {"duplicate section", [](auto& b) { std::memcpy(&b[64 + 32 * 6], "WRLD", 4); }, ErrorKind::malformed,
       "section table, entry 6 (WRLD)"},
      {"volume count", [wrld](auto& b) { put_u32(b, wrld + 120, 0xffffffffu); }, ErrorKind::limit, "section WRLD"},
      {"volume count vs size", [wrld](auto& b) { put_u32(b, wrld + 120, 4); }, ErrorKind::malformed, "section VOLS"},
      {"env count", [wrld](auto& b) { put_u32(b, wrld + 124, 0x7fffffffu); }, ErrorKind::limit, "section WRLD"},
      {"override count", [wrld](auto& b) { put_u32(b, wrld + 128, 0xfffffff0u); }, ErrorKind::limit, "section WRLD"},
      {"probe count", [wrld](auto& b) { put_u64(b, wrld + 136, ~0ull); }, ErrorKind::limit, "section WRLD"},
      {"density", [vols](auto& b) { put_u32(b, vols + 52, 0xffffffffu); }, ErrorKind::limit, "section VOLS, volume 0"},
      {"density zero", [vols](auto& b) { put_u32(b, vols + 56, 0); }, ErrorKind::malformed, "section VOLS, volume 0"},
      {"too many probes",
       [vols](auto& b) {
         put_u32(b, vols + 52, 4096);
         put_u32(b, vols + 56, 4096);
         put_u32(b, vols + 60, 4096);
       },
       ErrorKind::limit, "section VOLS, volume 0"},
      {"encoding", [vols](auto& b) { put_u32(b, vols + 72, 9); }, ErrorKind::unsupported, "section VOLS, volume 0"},
      {"probe offset", [vols](auto& b) { put_u64(b, vols + 80, ~0ull - 15); }, ErrorKind::malformed,
       "section VOLS, volume 0"},
      {"probe offset alignment", [vols](auto& b) { put_u64(b, vols + 80, 4); }, ErrorKind::malformed,
       "section VOLS, volume 0"},
      {"overlapping probe blocks", [vols](auto& b) { put_u64(b, vols + 128 + 80, 0); }, ErrorKind::malformed,
       "section VOLS, volume "},
      {"validity offset", [vols](auto& b) { put_u64(b, vols + 88, ~0ull); }, ErrorKind::malformed,
       "section VOLS, volume 0"},
      {"override range", [vols](auto& b) { put_u32(b, vols + 96, 0xfffffff0u); }, ErrorKind::malformed,
       "section VOLS, volume 0"},
      {"name", [vols](auto& b) { put_u32(b, vols + 104, 0xfffffff0u); }, ErrorKind::malformed,
       "section VOLS, volume 0, name"},
      {"path length", [envm](auto& b) { put_u32(b, envm + 16, 0x7fffffff); }, ErrorKind::limit,
       "section ENVM, environment map 0, path"},
      {"override kind", [ovrd](auto& b) { put_u32(b, ovrd, 77); }, ErrorKind::unsupported, "section OVRD, light 0"},
      {"NaN in a box", [vols](auto& b) { put_u32(b, vols + 28, 0x7fc00000u); }, ErrorKind::malformed,
       "section VOLS, volumes[0].box.half_extents"},
      {"infinite probe",
       [file](auto& b) {
         const std::size_t prbs = section_offset(file, "PRBS");
         put_u32(b, prbs + 8, 0x7f800000u);
       },
       ErrorKind::malformed, "section PRBS, volumes["},
      {"rotation", [vols](auto& b) { put_u32(b, vols + 24, 0x40000000u); }, ErrorKind::malformed,
       "section VOLS, volumes[0].box.rotation"},
      {"fade", [vols](auto& b) { put_u32(b, vols + 40, 0); }, ErrorKind::malformed,
       "section VOLS, volumes[0].fade_distance"},
      {"env index", [vols](auto& b) { put_u32(b, vols + 68, 12); }, ErrorKind::malformed,
       "section VOLS, volumes[0].environment_map"},
      {"settings", [wrld](auto& b) { put_u32(b, wrld + 112, 0xbf800000u); }, ErrorKind::malformed,
       "section WRLD, settings.validity_fade"},
      {"reserved", [vols](auto& b) { b[vols + 120] = 1; }, ErrorKind::malformed, "section VOLS, volume 0"},
      {"padding", [](auto& b) { b[64 + 7 * 32 + 3] = 1; }, ErrorKind::malformed, "padding"},
  };
  for (const Forgery& f : forgeries) {
    std::vector<std::uint8_t> b = file;
    f.apply(b);
    fix_crcs(b);
    const std::optional<Error> e = read_copy(b, b.size());
    ASSERT_TRUE(e) << f.what;
    EXPECT_EQ(e->kind, f.kind) << f.what << ": " << e->to_string();
    EXPECT_TRUE(starts_with(e->element, f.element)) << f.what << ": " << e->to_string();
    EXPECT_EQ(e->file, "damaged.probes") << f.what;
    // Without the CRCs fixed, the damage is caught too.
    std::vector<std::uint8_t> raw = file;
    f.apply(raw);
    EXPECT_TRUE(read_copy(raw, raw.size())) << f.what;
  }
  // A CRC mismatch names the section.
  std::vector<std::uint8_t> b = file;
  b[vols + 1] ^= 0x10;
  const std::optional<Error> e = read_copy(b, b.size());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->element, "section VOLS");
  EXPECT_EQ(e->kind, ErrorKind::malformed);
}

TEST(ProbesFileCorruption, ForgedVisibilityDirectoriesAreRefused) {
  const std::vector<std::uint8_t> good = small_file(ShEncoding::float32, true);
  const std::size_t visb = section_offset(good, "VISB");
  const auto refused = [&](const std::function<void(std::vector<std::uint8_t>&)>& forge, const std::string& element) {
    std::vector<std::uint8_t> b = good;
    forge(b);
    fix_crcs(b);
    const std::optional<Error> e = read_copy(b, b.size());
    ASSERT_TRUE(e) << element;
    EXPECT_EQ(e->element, element) << e->to_string();
  };
  refused([&](auto& b) { put_u64(b, visb, 8); }, "section VISB, volume 0");         // inside the directory
  refused([&](auto& b) { put_u64(b, visb, 1u << 30); }, "section VISB, volume 0");  // past the end
  refused([&](auto& b) { put_u64(b, visb + 32, get_u64(b, visb) + 16); }, "section VISB, volume 2");  // overlaps
  refused([&](auto& b) { put_u32(b, visb + 16 + 8, 1); }, "section VISB, volume 1");                  // flags
  // A missing block is fine: that volume has no visibility.
  std::vector<std::uint8_t> b = good;
  put_u64(b, visb, ~std::uint64_t{0});
  fix_crcs(b);
  const Result<ProbeWorld> w = read_probes(b, "ok.probes");
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  EXPECT_TRUE(w->volumes[0].visibility.empty());
  EXPECT_FALSE(w->volumes[2].visibility.empty());
}

TEST(ProbesFileCorruption, OptionalUnknownSectionsAreSkipped) {
  // A newer writer may add a section marked optional; this reader must still read the file.
  // The writer's table of 7 entries ends at 288 and the first section starts at 320, so an 8th
  // entry fits in the padding: the other sections keep their offsets.
  std::vector<std::uint8_t> f = small_file();
  ASSERT_EQ(section_offset(f, "WRLD"), 320u);
  while (f.size() % 64 != 0) f.push_back(0);
  const std::uint64_t extra = f.size();
  for (int k = 0; k < 64; ++k) f.push_back(static_cast<std::uint8_t>(k + 1));
  const std::size_t e8 = 64 + 7 * 32;
  std::memcpy(&f[e8], "XTRA", 4);
  put_u32(f, e8 + 4, 1);  // optional
  put_u64(f, e8 + 8, extra);
  put_u64(f, e8 + 16, 64);
  put_u32(f, 24, 8);
  put_u64(f, 16, f.size());
  fix_crcs(f);
  EXPECT_FALSE(read_copy(f, f.size()));
  // Not marked optional: refused as unsupported.
  put_u32(f, e8 + 4, 0);
  fix_crcs(f);
  const std::optional<Error> e = read_copy(f, f.size());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, ErrorKind::unsupported);
  EXPECT_EQ(e->element, "section table, entry 7 (XTRA)");
}

}  // namespace
}  // namespace probekit
