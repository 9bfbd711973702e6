// The .probes file: round trips for every encoding, the layout facts another engine relies on,
// determinism, atomic writes, and the CRC-32 it uses.
#include "probekit/runtime/format/probes_file.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "format/probes_file_test_world.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/testing/peak_memory.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::max_abs;
using test::max_abs_diff;

std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
std::uint64_t u64_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  return u32_at(b, at) | (static_cast<std::uint64_t>(u32_at(b, at + 4)) << 32);
}

TEST(ProbesFile, Crc32MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  EXPECT_EQ(crc32(b), 0xCBF43926u);
  EXPECT_EQ(crc32(b.subspan(4), crc32(b.first(4))), 0xCBF43926u);  // in pieces
  EXPECT_EQ(crc32({}), 0u);
  // Long input (the slice-by-8 path) against the bytewise definition.
  std::vector<std::uint8_t> data(1000);
  for (std::size_t k = 0; k < data.size(); ++k) data[k] = static_cast<std::uint8_t>(k * 131 + 7);
  std::uint32_t c = 0xffffffffu;
  for (const std::uint8_t byte : data) {
    c ^= byte;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  EXPECT_EQ(crc32(data), ~c);
}

TEST(ProbesFile, Float32RoundTripIsExact) {
  const ProbeWorld w = test::file_test_world();
  const auto bytes = write_probes(w);
  ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
  ProbesFileInfo info;
  const Result<ProbeWorld> back = read_probes(*bytes, "test.probes", &info);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  test::expect_worlds_equal(w, *back);
  EXPECT_EQ(info.version, kProbesFileVersion);
  EXPECT_EQ(info.file_size, bytes->size());
  EXPECT_EQ(info.sections.size(), 7u);
  ASSERT_EQ(info.volume_encodings.size(), w.volumes.size());
  for (const ShEncoding e : info.volume_encodings) EXPECT_EQ(e, ShEncoding::float32);
}

TEST(ProbesFile, VisibilityRoundTripsInAnOptionalSection) {
  const ProbeWorld w = test::file_test_world_with_visibility();
  const auto bytes = write_probes(w);
  ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
  ProbesFileInfo info;
  const Result<ProbeWorld> back = read_probes(*bytes, "test.probes", &info);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  test::expect_worlds_equal(w, *back);
  ASSERT_EQ(info.sections.size(), 8u);
  EXPECT_EQ(info.sections.back().tag, "VISB");
  EXPECT_EQ(info.sections.back().flags, 1u);  // optional: older readers skip it
  // A world without visibility is written exactly as before: the seven sections alone.
  const auto plain = write_probes(test::file_test_world());
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(u32_at(*plain, 24), 7u);
  EXPECT_TRUE(read_probes(*plain, "plain.probes")->volumes[0].visibility.empty());
}

TEST(ProbesFile, EveryEncodingRoundTripsWithinItsError) {
  const ProbeWorld w = test::file_test_world();
  for (const ShEncoding enc : {ShEncoding::float32, ShEncoding::half, ShEncoding::compact32}) {
    ProbesWriteOptions opt;
    opt.encoding = enc;
    const auto bytes = write_probes(w, opt);
    ASSERT_TRUE(bytes.ok());
    ProbesFileInfo info;
    const Result<ProbeWorld> back = read_probes(*bytes, "x", &info);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    ASSERT_EQ(back->volumes.size(), w.volumes.size());
    for (std::size_t v = 0; v < w.volumes.size(); ++v) {
      EXPECT_EQ(info.volume_encodings[v], enc);
      for (std::size_t p = 0; p < w.volumes[v].probes.size(); ++p) {
        const RadianceSh& a = w.volumes[v].probes[p];
        const RadianceSh& b = back->volumes[v].probes[p];
        // The encodings' stated bounds (sh/storage.h): exact, 2^-11 relative, range/254 of c0.
        const float tol = enc == ShEncoding::float32 ? 0.0f : (enc == ShEncoding::half ? 1e-3f : 0.02f) * max_abs(a);
        EXPECT_LE(max_abs_diff(a, b), tol) << to_string(enc) << " volume " << v << " probe " << p;
      }
      // Everything but the probes is exact in every encoding.
      EXPECT_EQ(back->volumes[v].validity, w.volumes[v].validity);
      EXPECT_EQ(back->volumes[v].box, w.volumes[v].box);
      EXPECT_EQ(back->volumes[v].overrides, w.volumes[v].overrides);
    }
    EXPECT_EQ(back->global_probe, w.global_probe);  // always float32
  }
  // Mixed encodings per volume; file sizes shrink with the encoding.
  ProbesWriteOptions mixed;
  mixed.per_volume_encoding = {ShEncoding::compact32, ShEncoding::half, ShEncoding::float32};
  ProbesFileInfo info;
  const auto bytes = write_probes(w, mixed);
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(read_probes(*bytes, "x", &info).ok());
  EXPECT_EQ(info.volume_encodings, mixed.per_volume_encoding);
  mixed.per_volume_encoding.pop_back();
  const auto refused = write_probes(w, mixed);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().kind, ErrorKind::invalid_argument);
}

TEST(ProbesFile, LayoutMatchesTheSpecification) {
  const ProbeWorld w = test::file_test_world();
  const auto bytes = *write_probes(w);
  EXPECT_EQ(std::memcmp(bytes.data(), "PKPROBES", 8), 0);
  EXPECT_EQ(u32_at(bytes, 8), 1u);
  EXPECT_EQ(u32_at(bytes, 12), 64u);
  EXPECT_EQ(u64_at(bytes, 16), bytes.size());
  EXPECT_EQ(u32_at(bytes, 24), 7u);
  EXPECT_EQ(u64_at(bytes, 32), 64u);
  EXPECT_EQ(u32_at(bytes, 60), crc32(std::span(bytes).first(60)));
  EXPECT_EQ(u32_at(bytes, 40), crc32(std::span(bytes).subspan(64, 7 * 32)));
  const char* tags[] = {"WRLD", "VOLS", "PRBS", "VALD", "ENVM", "OVRD", "STRS"};
  for (std::size_t k = 0; k < 7; ++k) {
    const std::size_t e = 64 + 32 * k;
    EXPECT_EQ(std::memcmp(&bytes[e], tags[k], 4), 0);
    const std::uint64_t off = u64_at(bytes, e + 8), size = u64_at(bytes, e + 16);
    EXPECT_EQ(off % 64, 0u);
    EXPECT_EQ(u32_at(bytes, e + 24), crc32(std::span(bytes).subspan(off, size)));
  }
  // The global probe is the first 108 bytes of WRLD, float32 channel-major.
  const std::uint64_t wrld = u64_at(bytes, 64 + 8);
  float c0;
  std::memcpy(&c0, &bytes[wrld], 4);  // the test host is little-endian like the file
  EXPECT_EQ(c0, w.global_probe.at(0, 0));
  // Volume 1's record: density at 52, encoding at 72; its first probe at PRBS + offset.
  const std::uint64_t vols = u64_at(bytes, 64 + 32 + 8), prbs = u64_at(bytes, 64 + 64 + 8);
  const std::size_t rec = vols + 128;
  EXPECT_EQ(u32_at(bytes, rec + 52), w.volumes[1].density.x);
  EXPECT_EQ(u32_at(bytes, rec + 72), 0u);
  float first;
  std::memcpy(&first, &bytes[prbs + u64_at(bytes, rec + 80)], 4);
  EXPECT_EQ(first, w.volumes[1].probes[0].at(0, 0));
  EXPECT_EQ((prbs + u64_at(bytes, rec + 80)) % 16, 0u);
}

TEST(ProbesFile, WritingIsDeterministic) {
  const ProbeWorld w = test::file_test_world();
  EXPECT_EQ(*write_probes(w), *write_probes(w));
  ProbesWriteOptions c;
  c.encoding = ShEncoding::compact32;
  EXPECT_EQ(*write_probes(w, c), *write_probes(w, c));
}

TEST(ProbesFile, RefusesToWriteAnInvalidWorld) {
  ProbeWorld w = test::file_test_world();
  w.volumes[0].fade_distance.x = 0;
  const auto r = write_probes(w);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "volumes[0].fade_distance");
  EXPECT_EQ(r.error().kind, ErrorKind::malformed);
}

TEST(ProbesFile, FileRoundTripAndAtomicReplace) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "probekit_probes_file_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "track.probes";
  const ProbeWorld w = test::file_test_world();
  ASSERT_TRUE(write_probes_file(path, w).ok());
  const Result<ProbeWorld> back = read_probes_file(path);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  test::expect_worlds_equal(w, *back);
  // A failed write (invalid world) leaves the good file in place, and no temporary behind.
  ProbeWorld bad = w;
  bad.settings.validity_fade = 2;
  const Status st = write_probes_file(path, bad);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().file, path.string());
  EXPECT_EQ(st.error().element, "settings.validity_fade");
  EXPECT_TRUE(read_probes_file(path).ok());
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  // Errors from the file reader name the file.
  const Result<ProbeWorld> missing = read_probes_file(dir / "missing.probes");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().file, (dir / "missing.probes").string());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
  std::filesystem::remove_all(dir);
}

TEST(ProbesFile, FileFailuresAreIoAndTheSizeCapIsALimit) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "probekit_file_io_kinds_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "eight.bin";
  const std::vector<std::uint8_t> eight(8, 1);
  ASSERT_TRUE(write_file_atomic(path, eight).ok());
  ASSERT_TRUE(read_file(path, 8).ok());
  const auto too_big = read_file(path, 7);
  ASSERT_FALSE(too_big.ok());
  EXPECT_EQ(too_big.error().kind, ErrorKind::limit);
  EXPECT_EQ(too_big.error().file, path.string());
  const auto missing = read_file(dir / "missing.bin");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
  const auto folder = read_file(dir);
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().kind, ErrorKind::io);
  const Status no_folder = write_file_atomic(dir / "no" / "such" / "folder.bin", eight);
  ASSERT_FALSE(no_folder.ok());
  EXPECT_EQ(no_folder.error().kind, ErrorKind::io);
  std::filesystem::remove_all(dir);
}

using ::probekit::testing::peak_rss_bytes;

TEST(ProbesFile, AWrongOrMisSizedFileIsRefusedFromItsHeaderBeforeItIsRead) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "probekit_probes_head_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::vector<std::uint8_t> good = *write_probes(test::file_test_world());
  // 1 GiB, sparse: a good header whose declared size is the original's, and a file of zeros.
  const std::filesystem::path grown = dir / "grown.probes", zeros = dir / "zeros.probes";
  ASSERT_TRUE(write_file_atomic(grown, good).ok());
  std::filesystem::resize_file(grown, std::uint64_t{1} << 30);
  ASSERT_TRUE(write_file_atomic(zeros, std::vector<std::uint8_t>(64, 0)).ok());
  std::filesystem::resize_file(zeros, std::uint64_t{1} << 30);
  const std::uint64_t before = peak_rss_bytes();
  const Result<ProbeWorld> a = read_probes_file(grown.string());
  const Result<ProbeWorld> b = read_probes_file(zeros.string());
  ASSERT_FALSE(a.ok());
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(a.error().kind, ErrorKind::malformed);
  EXPECT_EQ(a.error().file, grown.string());
  EXPECT_NE(a.error().message.find("after its declared end"), std::string::npos) << a.error().to_string();
  EXPECT_EQ(b.error().kind, ErrorKind::malformed);
  EXPECT_NE(b.error().message.find("not a .probes file"), std::string::npos) << b.error().to_string();
  EXPECT_LT(peak_rss_bytes() - before, std::uint64_t{256} << 20);  // neither gigabyte was read
  std::filesystem::resize_file(grown, good.size());
  EXPECT_TRUE(read_probes_file(grown.string()).ok());
  std::filesystem::remove_all(dir);
}

TEST(ProbesFile, ReadWorldSamplesLikeTheOriginal) {
  const ProbeWorld w = test::file_test_world();
  const Result<ProbeWorld> back = read_probes(*write_probes(w));
  ASSERT_TRUE(back.ok());
  const WorldLookup a(w), b(*back);
  test::Rng rng(1);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 p = rng.vec(-10, 10);
    EXPECT_EQ(a.sample(p).sh, b.sample(p).sh);
  }
}

TEST(ProbesFile, EmptyWorld) {
  ProbeWorld w;
  w.global_probe = test::constant_probe(1);
  const auto bytes = write_probes(w);
  ASSERT_TRUE(bytes.ok());
  const Result<ProbeWorld> back = read_probes(*bytes);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_TRUE(back->volumes.empty());
  EXPECT_EQ(back->global_probe, w.global_probe);
}

}  // namespace
}  // namespace probekit
