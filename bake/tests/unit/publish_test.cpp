// Publishing a bake's outputs (publish.h): nothing appears before commit, everything appears at
// commit, maps go in before the world, a failure midway puts the previous files back, and a
// cancelled or abandoned publication leaves no file behind.
#include "probekit/bake/publish.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/testing/dead_pid.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) { return ::probekit::testing::read_file_text(p); }

void write(const fs::path& p, const std::string& text) { ASSERT_TRUE(write_file_atomic(p, text).ok()) << p; }

// Every name in the folder (hidden ones too).
std::set<std::string> names_in(const fs::path& folder) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(folder)) out.insert(e.path().filename().string());
  return out;
}

TEST(Publish, NothingAppearsBeforeCommitAndEverythingAtCommit) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  fs::create_directories(dir / "atlases");
  write(dir / "w.probes", "old world");
  {
    Publication p("w");
    ASSERT_TRUE(p.stage_text(dir / "w.probes", "new world").ok());
    ASSERT_TRUE(p.stage_text(dir / "w.bake.json", "new log").ok());
    ASSERT_TRUE(p.stage_text(dir / "atlases" / "w.0.atlas.exr", "new atlas").ok());
    EXPECT_EQ(slurp(dir / "w.probes"), "old world");
    EXPECT_FALSE(fs::exists(dir / "w.bake.json"));
    EXPECT_FALSE(fs::exists(dir / "atlases" / "w.0.atlas.exr"));
    const Status s = p.commit();
    ASSERT_TRUE(s.ok()) << s.error().to_string();
  }
  EXPECT_EQ(slurp(dir / "w.probes"), "new world");
  EXPECT_EQ(slurp(dir / "w.bake.json"), "new log");
  EXPECT_EQ(slurp(dir / "atlases" / "w.0.atlas.exr"), "new atlas");
  // The staging folders (one per target folder) are gone.
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"w.probes", "w.bake.json", "atlases"}));
  EXPECT_EQ(names_in(dir / "atlases"), (std::set<std::string>{"w.0.atlas.exr"}));
}

TEST(Publish, AnAbandonedPublicationLeavesNothing) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  write(dir / "w.probes", "old world");
  {
    Publication p("w");
    ASSERT_TRUE(p.stage_text(dir / "w.probes", "new world").ok());
    ASSERT_TRUE(p.stage_text(dir / "w.bake.json", "new log").ok());
  }  // destroyed without commit: a bake that failed after staging
  EXPECT_EQ(slurp(dir / "w.probes"), "old world");
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"w.probes"}));
}

TEST(Publish, MapsGoInBeforeTheWorldWhateverTheStagingOrder) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  Publication p("w");
  ASSERT_TRUE(p.stage_text(dir / "w.probes", "world").ok());
  // Maps written by someone else (bake_shard) into the staging folder.
  auto folder = p.staging_folder(dir.path());
  ASSERT_TRUE(folder.ok()) << folder.error().to_string();
  EnvMapBakeReport maps;
  for (const char* name : {"w.env0.exr", "w.env1.exr"}) {
    write(*folder / name, name);
    EnvMapRecord r;
    r.reference = name;
    r.file = *folder / name;
    maps.maps.push_back(r);
  }
  p.stage_maps(maps, dir.path());
  EXPECT_EQ(maps.maps[0].file, dir / "w.env0.exr");  // the records name the final files
  const std::vector<fs::path> order = p.targets();
  ASSERT_EQ(order.size(), 3u);
  EXPECT_EQ(order[0], dir / "w.env0.exr");
  EXPECT_EQ(order[1], dir / "w.env1.exr");
  EXPECT_EQ(order[2], dir / "w.probes");
  ASSERT_TRUE(p.commit().ok());
  EXPECT_EQ(slurp(dir / "w.env1.exr"), "w.env1.exr");
  EXPECT_EQ(slurp(dir / "w.probes"), "world");
}

TEST(Publish, AFailureMidwayPutsThePreviousOutputsBack) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  write(dir / "w.probes", "old world");
  write(dir / "w.bake.json", "old log");
  // The third target cannot be replaced: a folder with a file in it is where it should go.
  fs::create_directories(dir / "w.extra" / "in-the-way");
  Publication p("w");
  ASSERT_TRUE(p.stage_text(dir / "w.probes", "new world").ok());
  ASSERT_TRUE(p.stage_text(dir / "w.bake.json", "new log").ok());
  ASSERT_TRUE(p.stage_text(dir / "w.extra", "new extra").ok());
  ASSERT_TRUE(p.stage_text(dir / "w.more", "new more").ok());
  const Status s = p.commit();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().kind, ErrorKind::io);
  EXPECT_EQ(s.error().file, (dir / "w.extra").string());
  // The two files replaced before the failure hold their previous bytes again, the one after it
  // never appeared, and nothing is left staged.
  EXPECT_EQ(slurp(dir / "w.probes"), "old world");
  EXPECT_EQ(slurp(dir / "w.bake.json"), "old log");
  EXPECT_FALSE(fs::exists(dir / "w.more"));
  EXPECT_TRUE(fs::is_directory(dir / "w.extra" / "in-the-way"));
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"w.probes", "w.bake.json", "w.extra"}));
}

TEST(Publish, ATargetStagedTwiceIsPublishedOnceWithTheLaterBytes) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  Publication p("w");
  ASSERT_TRUE(p.stage_text(dir / "w.bake.json", "first").ok());
  ASSERT_TRUE(p.stage_text(dir / "w.bake.json", "second").ok());
  EXPECT_EQ(p.targets().size(), 1u);
  const Status s = p.commit();
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  EXPECT_EQ(slurp(dir / "w.bake.json"), "second");
}

TEST(Publish, AFailedWriteNamesTheTargetAndStagesNothing) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  Publication p("w");
  const Status s = p.stage(dir / "w.probes", [](const fs::path& staged) -> Status {
    return Error{staged.string(), "volumes", "cannot encode", ErrorKind::limit};
  });
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().file, (dir / "w.probes").string());
  EXPECT_EQ(s.error().kind, ErrorKind::limit);
  EXPECT_TRUE(p.targets().empty());
  ASSERT_TRUE(p.commit().ok());
  EXPECT_FALSE(fs::exists(dir / "w.probes"));
}

TEST(Publish, CancelledMapsLeaveNothingHalfWritten) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  scene::Scene s;
  const auto m = testing::add_material(s, {0.5f, 0.5f, 0.5f}, {1.0f, 1.0f, 1.0f});
  testing::add_box(s, m, {-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}, /*inward=*/true);
  testing::finish(s);
  auto traced = TracedScene::create(s, Sky{}, PathSettings{});
  ASSERT_TRUE(traced.ok()) << traced.error().to_string();
  std::vector<scene::VolumeDescription> volumes{testing::single_probe_volume({0.0f, 0.0f, 0.0f}, "room")};
  volumes[0].environment_map = true;
  ProbeWorld world;
  world.volumes.push_back(scene::to_probe_volume(volumes[0]));
  EnvMapBakeSettings settings;
  settings.map.face_size = 4;
  settings.map.samples_per_texel = 1;
  settings.map.prefilter.samples = 8;
  write(dir / "w.env0.exr", "old map");

  {  // Cancelled before the first map: the Error says so by its kind.
    Publication p("w");
    std::atomic<bool> cancel{true};
    auto maps = p.capture_environment_maps((*traced)->paths(), volumes, world, dir / "w.probes", settings, &cancel);
    ASSERT_FALSE(maps.ok());
    EXPECT_EQ(maps.error().kind, ErrorKind::cancelled);
    EXPECT_TRUE(world.environment_maps.empty());
  }
  EXPECT_EQ(slurp(dir / "w.env0.exr"), "old map");
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"w.env0.exr"}));

  {  // Captured, then abandoned (the bake was cancelled after the maps): still nothing.
    Publication p("w");
    auto maps = p.capture_environment_maps((*traced)->paths(), volumes, world, dir / "w.probes", settings);
    ASSERT_TRUE(maps.ok()) << maps.error().to_string();
    ASSERT_EQ(maps->maps.size(), 2u);  // the volume's and the global (sky) map
    EXPECT_EQ(maps->maps[0].file, dir / "w.env0.exr");
    EXPECT_EQ(world.environment_maps[0].path, "w.env0.exr");
  }
  EXPECT_EQ(slurp(dir / "w.env0.exr"), "old map");
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"w.env0.exr"}));
}

// A bake killed outright leaves its staging folder; the next publication of that stem in the
// folder removes it, and leaves those of live processes (other shards) alone.
TEST(Publish, StagingFoldersOfKilledRunsAreRemovedByTheNext) {
  ::probekit::testing::ScratchDir dir("probekit-publish");
  const fs::path dead = dir / (".w.staging-" + process_mark(::probekit::testing::dead_pid()) + "-1f");
  const fs::path live = dir / (".w.staging-" + process_mark() + "-2f");
  fs::create_directories(dead / "new");
  write(dead / "new" / "w.env0.exr", "half a map");
  fs::create_directories(live / "new");
  Publication p("w");
  ASSERT_TRUE(p.stage_text(dir / "w.probes", "world").ok());
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  ASSERT_TRUE(p.commit().ok());
  fs::remove_all(live);
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"w.probes"}));
}

// Once a world is published, the maps of its stem that it does not name are the previous
// bakes'; nothing else beside it is touched.
TEST(Publish, MapsNoWorldNamesAreRemovedAfterIt) {
  EXPECT_TRUE(is_environment_map_file_name("w.env0.exr", "w"));
  EXPECT_TRUE(is_environment_map_file_name("w.env12.0badc0de.exr", "w"));
  EXPECT_EQ(environment_map_file_name("dir/w.probes", 3, "0badc0de"), "w.env3.0badc0de.exr");
  for (const char* other : {"w.env.exr", "w.envx.exr", "w.env1.exr.bak", "w.env1..exr", "x.env1.exr", "w.env1.tag!.exr",
                            "w.probes", "w2.env1.exr"}) {
    EXPECT_FALSE(is_environment_map_file_name(other, "w")) << other;
  }
  ::probekit::testing::ScratchDir dir("probekit-publish");
  for (const char* name : {"w.env0.exr", "w.env0.11111111.exr", "w.env1.22222222.exr", "w.env0.22222222.exr",
                           "w2.env0.exr", "notes.txt", "w.probes"}) {
    write(dir / name, name);
  }
  ProbeWorld world;
  world.environment_maps = {{"w.env0.22222222.exr", {}}, {"w.env1.22222222.exr", {}}};
  remove_unreferenced_maps(dir / "w.probes", world);
  EXPECT_EQ(names_in(dir.path()), (std::set<std::string>{"w.env0.22222222.exr", "w.env1.22222222.exr", "w2.env0.exr",
                                                          "notes.txt", "w.probes"}));
}

}  // namespace
}  // namespace probekit::bake
