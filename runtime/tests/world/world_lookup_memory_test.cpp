// Where a lookup's memory comes from (caller resources, nothing from the global heap), what its
// copies and moves keep, and the stack sample_batch needs (a 16 KiB job-thread stack).
#include <pthread.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <memory_resource>
#include <new>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/format/probes_view.h"
#include "probekit/runtime/world/batch_lighting.h"
#include "probekit/runtime/world/lookup.h"
#include "world/counting_new.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

static_assert(std::is_constructible_v<WorldLookup, const ProbeWorld&>);
static_assert(!std::is_constructible_v<WorldLookup, ProbeWorld&&>, "a temporary world would dangle");

// Overlapping volumes of three priorities with invalid probes, and a stack of 34 volumes of one
// priority at the origin (more than kMaxVolumesPerLayer blend there): every path of the lookup.
ProbeWorld busy_world(bool with_overrides) {
  test::Rng rng(11);
  ProbeWorld w;
  w.global_probe = test::constant_probe(0.3f);
  for (int k = 0; k < 40; ++k) {
    const OrientedBox box{rng.vec(-10.0f, 10.0f), rng.rotation(), rng.vec(1.0f, 4.0f)};
    ProbeVolume v = make_probe_volume(box, {4, 3, 5}, box.half_extents * 0.4f);
    for (RadianceSh& p : v.probes) p = test::plausible_probe(rng);
    for (std::uint8_t& valid : v.validity) valid = rng.uniform() < 0.2f ? 0 : 1;
    v.priority = k % 3;
    w.volumes.push_back(std::move(v));
  }
  for (int k = 0; k < 34; ++k) {
    ProbeVolume v = make_probe_volume(test::axis_box({0, 0, 0}, {2, 2, 2}), {2, 2, 2}, {1, 1, 1},
                                      test::plausible_probe(rng));
    v.priority = 5;
    w.volumes.push_back(std::move(v));
  }
  if (with_overrides) {
    w.volumes[0].overrides.spheres.push_back({w.volumes[0].box.centre, 0.5f, {4, 4, 4}});
    w.volumes[1].overrides.ambient.push_back({{0.1f, 0.1f, 0.1f}});
  }
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

std::vector<Vec3> points(std::size_t n) {
  test::Rng rng(12);
  std::vector<Vec3> out(n);
  for (Vec3& p : out) p = rng.vec(-13.0f, 13.0f);
  for (std::size_t k = 0; k < n / 8; ++k) out[k] = rng.vec(-1.5f, 1.5f);  // inside the stack
  return out;
}

void expect_same(const WorldLookup& a, const WorldLookup& b) {
  const std::vector<Vec3> p = points(2000);
  std::vector<RadianceSh> sa(p.size()), sb(p.size());
  std::vector<EnvBlend> ea(p.size()), eb(p.size());
  a.sample_batch(p, sa, ea);
  b.sample_batch(p, sb, eb);
  ASSERT_EQ(sa, sb);
  ASSERT_EQ(ea, eb);
  for (std::size_t k = 0; k < 200; ++k) ASSERT_EQ(a.sample(p[k]).sh, b.sample(p[k]).sh);
}

TEST(WorldLookupMemory, BuildsIntoCallerMemoryWithoutTouchingTheGlobalHeap) {
  const ProbeWorld w = busy_world(true);
  const WorldLookup reference(w);
  // Caller memory: one buffer for what the lookup keeps, one for its build's temporaries.
  std::vector<std::byte> keep(2 * reference.memory_bytes() + 4096), temp(std::size_t{4} << 20);
  std::pmr::monotonic_buffer_resource storage(keep.data(), keep.size(), std::pmr::null_memory_resource());
  std::pmr::monotonic_buffer_resource scratch(temp.data(), temp.size(), std::pmr::null_memory_resource());
  test::start_counting_new();
  const WorldLookup lookup(w, {}, KernelChoice::automatic, {&storage, &scratch});
  EXPECT_EQ(test::stop_counting_new(), 0u);
  expect_same(reference, lookup);
  EXPECT_EQ(lookup.memory_bytes(), reference.memory_bytes());
}

TEST(WorldLookupMemory, TheCountingHookSeesTheDefaultHeap) {
  // The check above must be able to fail: a default build does allocate with new.
  const ProbeWorld w = busy_world(false);
  test::start_counting_new();
  const WorldLookup lookup(w);
  EXPECT_GT(test::stop_counting_new(), 0u);
}

TEST(WorldLookupMemory, CallerScratchGivesTheSameBits) {
  const ProbeWorld w = busy_world(false);
  const WorldLookup lookup(w);
  const std::vector<Vec3> p = points(5000);
  std::vector<RadianceSh> on_stack(p.size()), with_scratch(p.size()), too_small(p.size());
  std::vector<EnvBlend> env_stack(p.size()), env_scratch(p.size());
  lookup.sample_batch(p, on_stack, env_stack);
  // Scratch at an odd address: the chunk arrays are aligned inside it.
  std::vector<std::byte> scratch(WorldLookup::kSampleBatchScratchBytes + 1);
  lookup.sample_batch(p, with_scratch, env_scratch, std::span(scratch).subspan(1));
  lookup.sample_batch(p, too_small, {}, std::span(scratch).first(1000));
  EXPECT_EQ(on_stack, with_scratch);
  EXPECT_EQ(env_stack, env_scratch);
  EXPECT_EQ(on_stack, too_small);
  for (std::size_t k = 0; k < p.size(); k += 7) ASSERT_EQ(with_scratch[k], lookup.sample(p[k]).sh);
}

// Frees through new/delete after overwriting the block with 0xff (NaN floats), so whatever still
// reads freed memory gives a different answer.
class PoisoningResource : public std::pmr::memory_resource {
  void* do_allocate(std::size_t bytes, std::size_t align) override {
    return std::pmr::new_delete_resource()->allocate(bytes, align);
  }
  void do_deallocate(void* p, std::size_t bytes, std::size_t align) override {
    std::memset(p, 0xff, bytes);
    std::pmr::new_delete_resource()->deallocate(p, bytes, align);
  }
  bool do_is_equal(const std::pmr::memory_resource& o) const noexcept override { return this == &o; }
};

TEST(WorldLookupMemory, CopiesAndMovesKeepNoPointerIntoTheOriginal) {
  // Half probes are decoded into the lookup's own memory, which copies must not share.
  const ProbeWorld w = busy_world(false);
  ProbesWriteOptions opt;
  opt.encoding = ShEncoding::half;
  const std::vector<std::uint8_t> bytes = *write_probes(w, opt);
  const Result<ProbesView> view = ProbesView::open(bytes);
  ASSERT_TRUE(view.ok());
  const WorldLookup reference(view->world());
  PoisoningResource poisoning;
  auto original = std::make_unique<WorldLookup>(view->world(), VolumeIndexSettings{}, KernelChoice::automatic,
                                                BuildMemory{&poisoning, &poisoning});
  WorldLookup copy(*original);  // on the same resource, in blocks of its own
  WorldLookup assigned(w);      // default heap
  assigned = *original;
  WorldLookup moved(w);  // default heap: a move from another resource copies the arrays
  moved = WorldLookup(*original);
  original.reset();
  expect_same(reference, copy);
  expect_same(reference, assigned);
  expect_same(reference, moved);
}

// The deepest stack sample_batch reaches over every path of busy_world, by painting a stack of
// our own before the call and finding the lowest byte that changed. glibc keeps the thread's
// descriptor and static TLS at the top of a stack it is given, so the figure includes them, as
// a real job thread's stack would.
struct StackRun {
  std::vector<const WorldLookup*> lookups;
  const std::vector<Vec3>* points;
  const std::vector<Vec3>* normals;
  std::vector<Vec3>* irradiance;
  bool finished = false;
};

void* sample_everything(void* arg) {
  auto* run = static_cast<StackRun*>(arg);
  std::vector<RadianceSh> sh(run->points->size());
  std::vector<EnvBlend> env(run->points->size());
  for (const WorldLookup* lookup : run->lookups) {
    lookup->sample_batch(*run->points, sh, env);
    lookup->sample_batch(*run->points, sh);
    for (std::size_t k = 0; k < 64; ++k) (void)lookup->sample((*run->points)[k]);
    light_vertices(*lookup, *run->points, *run->normals, *run->irradiance);
  }
  run->finished = true;
  return nullptr;
}

std::size_t deepest_stack(StackRun& run) {
  constexpr std::size_t kBytes = 256 * 1024;
  constexpr unsigned char kPaint = 0xcd;
  void* stack = std::aligned_alloc(4096, kBytes);
  std::memset(stack, kPaint, kBytes);
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstack(&attr, stack, kBytes);
  pthread_t thread;
  EXPECT_EQ(pthread_create(&thread, &attr, sample_everything, &run), 0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
  const auto* bytes = static_cast<const unsigned char*>(stack);
  std::size_t lowest = 0;
  while (lowest < kBytes && bytes[lowest] == kPaint) ++lowest;
  std::free(stack);
  return kBytes - lowest;
}

bool measured_build() {
#if defined(__SANITIZE_ADDRESS__) || !defined(__OPTIMIZE__)
  return false;  // sanitizer and unoptimised frames are several times larger than shipped ones
#else
  return true;
#endif
}

TEST(WorldLookupMemory, BatchesFitASixteenKibibyteJobStack) {
  if (!measured_build()) GTEST_SKIP() << "stack use is stated for optimised builds without sanitizers";
  const ProbeWorld plain = busy_world(false);
  const ProbeWorld lit = busy_world(true);
  const WorldLookup simd(plain, {}, KernelChoice::automatic);
  const WorldLookup portable(plain, {}, KernelChoice::portable);
  const WorldLookup general(lit, {}, KernelChoice::automatic);
  const std::vector<Vec3> p = points(5000);
  const std::vector<Vec3> normals(p.size(), Vec3{0, 1, 0});
  std::vector<Vec3> irradiance(p.size());
  StackRun idle{{}, &p, &normals, &irradiance};
  const std::size_t base = deepest_stack(idle);
  std::size_t used = 0;
  for (const WorldLookup* lookup : {&simd, &portable, &general}) {
    StackRun run{{lookup}, &p, &normals, &irradiance};
    const std::size_t n = deepest_stack(run);
    ASSERT_TRUE(run.finished);
    std::cout << "sample_batch and light_vertices: deepest stack " << n << " bytes (" << base
              << " of them the thread descriptor, TLS and this test's frame)\n";
    used = std::max(used, n);
  }
  EXPECT_LT(used, std::size_t{16} * 1024);

  // And on a real thread of the smallest stack glibc gives, with its guard page below.
  StackRun small{{&simd, &portable, &general}, &p, &normals, &irradiance};
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, 16 * 1024), 0);
  pthread_t thread;
  ASSERT_EQ(pthread_create(&thread, &attr, sample_everything, &small), 0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
  EXPECT_TRUE(small.finished);
}

}  // namespace
}  // namespace probekit
