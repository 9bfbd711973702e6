// ProbesView: the world described where it lies in a .probes file's bytes. A lookup on the view
// must sample exactly like a lookup on the world read_probes copies out of the same bytes, read
// float32 probes in place, and decode what it cannot read in place.
#include "probekit/runtime/format/probes_view.h"

#include <cstring>
#include <memory_resource>
#include <vector>

#include <gtest/gtest.h>

#include "format/probes_file_test_world.h"
#include "probekit/runtime/world/lookup.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

std::vector<std::uint8_t> file_of(const ProbeWorld& w, ShEncoding enc) {
  ProbesWriteOptions opt;
  opt.encoding = enc;
  Result<std::vector<std::uint8_t>> bytes = write_probes(w, opt);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? std::move(bytes).value() : std::vector<std::uint8_t>{};
}

// Points over the test world's volumes, their fades and the space around them.
std::vector<Vec3> points_around(std::size_t n) {
  test::Rng rng(7);
  std::vector<Vec3> out(n);
  for (Vec3& p : out) p = {rng.uniform(-8.0f, 12.0f), rng.uniform(-3.0f, 4.0f), rng.uniform(-4.0f, 4.0f)};
  return out;
}

void expect_same_samples(const WorldLookup& a, const WorldLookup& b, std::span<const Vec3> points) {
  for (const Vec3& p : points) {
    const LightingSample x = a.sample(p), y = b.sample(p);
    ASSERT_EQ(x.sh, y.sh) << p.x << " " << p.y << " " << p.z;
    ASSERT_EQ(x.environment, y.environment);
  }
  std::vector<RadianceSh> sa(points.size()), sb(points.size());
  std::vector<EnvBlend> ea(points.size()), eb(points.size());
  a.sample_batch(points, sa, ea);
  b.sample_batch(points, sb, eb);
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(ea, eb);
}

TEST(ProbesView, SamplesLikeTheWorldReadFromTheSameBytesInEveryEncoding) {
  for (const bool visibility : {false, true}) {
    const ProbeWorld w = visibility ? test::file_test_world_with_visibility() : test::file_test_world();
    const std::vector<Vec3> points = points_around(3000);
    for (const ShEncoding enc : {ShEncoding::float32, ShEncoding::half, ShEncoding::compact32}) {
      const std::vector<std::uint8_t> bytes = file_of(w, enc);
      const Result<ProbeWorld> read = read_probes(bytes, "t.probes");
      ASSERT_TRUE(read.ok()) << read.error().to_string();
      const Result<ProbesView> view = ProbesView::open(bytes, "t.probes");
      ASSERT_TRUE(view.ok()) << view.error().to_string();
      for (const KernelChoice k : {KernelChoice::portable, KernelChoice::automatic}) {
        const WorldLookup from_world(*read, {}, k);
        const WorldLookup from_view(view->world(), {}, k);
        expect_same_samples(from_world, from_view, points);
      }
      // The view holds what the reader copies out.
      test::expect_worlds_equal(*read, to_probe_world(view->world()));
    }
  }
}

TEST(ProbesView, PointsIntoTheFileAndNamesItsStrings) {
  const ProbeWorld w = test::file_test_world();
  const std::vector<std::uint8_t> bytes = file_of(w, ShEncoding::float32);
  ProbesFileInfo info;
  Result<ProbesView> view = ProbesView::open(bytes, "t.probes", &info);
  ASSERT_TRUE(view.ok());
  const WorldView& v = view->world();
  ASSERT_EQ(v.volumes.size(), w.volumes.size());
  const std::uint8_t* begin = bytes.data();
  const std::uint8_t* end = bytes.data() + bytes.size();
  for (const VolumeView& vol : v.volumes) {
    EXPECT_TRUE(vol.probes >= begin && vol.probes + vol.probe_bytes() <= end);
    EXPECT_TRUE(vol.validity >= begin && vol.validity < end);
    EXPECT_TRUE(vol.validity_bits);
  }
  EXPECT_EQ(v.volumes[0].name, "pit lane");
  EXPECT_TRUE(v.volumes[0].name.data() >= reinterpret_cast<const char*>(begin) &&
              v.volumes[0].name.data() < reinterpret_cast<const char*>(end));
  EXPECT_FALSE(v.volumes[0].is_valid(4));
  EXPECT_TRUE(v.volumes[0].is_valid(3));
  ASSERT_EQ(v.environment_maps.size(), 2u);
  EXPECT_EQ(v.environment_maps[1].path, "env/sky.exr");
  EXPECT_EQ(info.sections.size(), 7u);
  // A move keeps the arrays the view (and any lookup) points at.
  const ProbesView moved(std::move(*view));
  EXPECT_EQ(moved.world().volumes.data(), v.volumes.data());
  EXPECT_EQ(moved.world().volumes[0].name, "pit lane");
}

// A world large enough that a copy of its probes would dwarf everything else the lookup keeps.
ProbeWorld big_world() {
  test::Rng rng(3);
  ProbeWorld w;
  w.global_probe = test::constant_probe(0.2f);
  ProbeVolume v = make_probe_volume(test::axis_box({0, 0, 0}, {20, 5, 20}), {24, 8, 24}, {2, 1, 2});
  for (RadianceSh& p : v.probes) p = test::plausible_probe(rng);
  w.volumes.push_back(std::move(v));
  return w;
}

TEST(ProbesView, Float32ProbesAreReadInPlaceAndOthersDecodedIntoTheLookup) {
  const ProbeWorld w = big_world();
  const std::size_t probe_bytes = w.probe_count() * sizeof(RadianceSh);  // 498 KB
  const std::vector<std::uint8_t> f32 = file_of(w, ShEncoding::float32);
  const std::vector<std::uint8_t> half = file_of(w, ShEncoding::half);
  const Result<ProbesView> vf = ProbesView::open(f32);
  const Result<ProbesView> vh = ProbesView::open(half);
  ASSERT_TRUE(vf.ok() && vh.ok());
  const WorldLookup in_place(vf->world());
  const WorldLookup decoded(vh->world());
  EXPECT_LT(in_place.memory_bytes(), probe_bytes / 8);
  EXPECT_GE(decoded.memory_bytes(), probe_bytes);
  EXPECT_LT(vf->memory_bytes(), 1024u);  // one volume record: nothing per probe
  // Bytes that do not start on a float boundary are decoded, not read misaligned.
  std::vector<std::uint8_t> shifted(f32.size() + 1);
  std::memcpy(shifted.data() + 1, f32.data(), f32.size());
  const Result<ProbesView> vs = ProbesView::open(std::span(shifted).subspan(1));
  ASSERT_TRUE(vs.ok()) << vs.error().to_string();
  const WorldLookup misaligned(vs->world());
  EXPECT_GE(misaligned.memory_bytes(), probe_bytes);
  std::vector<Vec3> points(2000);
  test::Rng rng(5);
  for (Vec3& p : points) p = {rng.uniform(-21.0f, 21.0f), rng.uniform(-6.0f, 6.0f), rng.uniform(-21.0f, 21.0f)};
  expect_same_samples(in_place, misaligned, points);
}

TEST(ProbesView, ReportsTheSameErrorsAsTheReader) {
  std::vector<std::uint8_t> bytes = file_of(test::file_test_world(), ShEncoding::float32);
  bytes[bytes.size() / 2] ^= 0x40u;
  const Result<ProbesView> view = ProbesView::open(bytes, "bad.probes");
  const Result<ProbeWorld> read = read_probes(bytes, "bad.probes");
  ASSERT_FALSE(view.ok());
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(view.error().kind, read.error().kind);
  EXPECT_EQ(view.error().element, read.error().element);
  EXPECT_EQ(view.error().file, "bad.probes");
}

// Counts what passes through it, so a test can see every allocation went where it was told.
class CountingResource : public std::pmr::memory_resource {
 public:
  std::size_t live = 0, total = 0, calls = 0;

 private:
  void* do_allocate(std::size_t bytes, std::size_t align) override {
    live += bytes;
    total += bytes;
    ++calls;
    return std::pmr::new_delete_resource()->allocate(bytes, align);
  }
  void do_deallocate(void* p, std::size_t bytes, std::size_t align) override {
    live -= bytes;
    std::pmr::new_delete_resource()->deallocate(p, bytes, align);
  }
  bool do_is_equal(const std::pmr::memory_resource& o) const noexcept override { return this == &o; }
};

TEST(ProbesView, AllocatesFromTheResourceItIsGiven) {
  const std::vector<std::uint8_t> bytes = file_of(test::file_test_world(), ShEncoding::float32);
  CountingResource counting;
  {
    const Result<ProbesView> view = ProbesView::open(bytes, "t.probes", nullptr, {}, &counting);
    ASSERT_TRUE(view.ok());
    EXPECT_GT(counting.calls, 0u);
    // Everything but the decoded override lights' own arrays (std::vectors, default heap).
    EXPECT_GE(counting.live, view->world().volumes.size() * sizeof(VolumeView));
    EXPECT_LE(counting.live, view->memory_bytes());
  }
  EXPECT_EQ(counting.live, 0u);
}

}  // namespace
}  // namespace probekit
