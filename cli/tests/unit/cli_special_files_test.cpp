// Inputs and outputs that are not ordinary files, through the real program. A FIFO given as an
// input used to block forever (inspect, convert, sh project, hdr report, merge, bake
// --volumes); now every reader refuses it at once with an i/o error naming it. An output that
// exists and is not a regular file (a FIFO, a folder; a device node such as /dev/null as root)
// is refused, not replaced; and an output that is one of the command's own inputs, or another
// of its outputs, is a usage error. Every run has a time limit, so a regression fails instead of
// hanging the suite.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "cli_runner.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

constexpr int kUsage = 2, kIo = 3;
constexpr std::chrono::milliseconds kLimit{30000};  // far more than any of these needs

// One black quad far below and a one-probe volume node: a scene that bakes in a moment.
constexpr const char* kSceneGltf =
    R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],"nodes":[{"name":"floor","mesh":0},)"
    R"({"name":"probes","extras":{"probekit_volume":true,"probekit_density":1}}],)"
    R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":0}]}],)"
    R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0,0,0,1]}}],)"
    R"("buffers":[{"byteLength":60,"uri":"data:application/octet-stream;base64,AAAAvwAASMIAAAC/AAAAvwAASMIAAAA/AAAAPwAASMIAAAA/AAAAPwAASMIAAAC/AAABAAIAAAACAAMA"}],)"
    R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48,"target":34962},{"buffer":0,"byteOffset":48,"byteLength":12,"target":34963}],)"
    R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-0.5,-50,-0.5],"max":[0.5,-50,0.5]},)"
    R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}]})";

class CliSpecialFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ofstream(scene_) << kSceneGltf;
    ASSERT_EQ(mkfifo(fifo_.c_str(), 0600), 0);
  }

  // A FIFO with a name a command accepts (world commands want .probes or .json).
  std::string fifo(const std::string& name) const {
    const std::string path = (dir_ / name).string();
    if (!fs::exists(path)) {
      EXPECT_EQ(mkfifo(path.c_str(), 0600), 0) << path;
    }
    return path;
  }

  std::vector<std::string> bake(const std::string& out, std::vector<std::string> extra = {}) const {
    std::vector<std::string> a = {
        "bake",      scene_, "-o",         out,    "--face-size",   "2", "--samples",        "1",
        "--bounces", "0",    "--progress", "none", "--envmap-size", "1", "--envmap-samples", "1"};
    a.insert(a.end(), extra.begin(), extra.end());
    // The scene has no light of its own: a bake needs a sky.
    if (std::find(extra.begin(), extra.end(), "--sky") == extra.end()) a.insert(a.end(), {"--sky", "analytic"});
    return a;
  }

  probekit::testing::ScratchDir dir_{"probekit-cli-special"};
  std::string scene_ = (dir_ / "scene.gltf").string();
  std::string fifo_ = (dir_ / "pipe").string();
};

// The run ended in time with an i/o error whose message names `file`.
void expect_io_error_naming(const RunResult& r, const std::string& file) {
  ASSERT_FALSE(r.timed_out) << "blocked (killed after the time limit)";
  EXPECT_EQ(r.exit_code, kIo) << r.err;
  EXPECT_NE(r.err.find("probekit: error: " + file), std::string::npos) << r.err;
}

TEST_F(CliSpecialFiles, AFifoAsAnInputIsRefusedAtOnce) {
  const std::string out = (dir_ / "out.probes").string();
  const std::string probes = fifo("pipe.probes"), json = fifo("pipe.json"), exr = fifo("pipe.exr");
  const std::string part = fifo("pipe.part"), gltf = fifo("pipe.gltf");
  const std::vector<std::pair<std::vector<std::string>, std::string>> commands = {
      {{"inspect", probes}, probes},
      {{"inspect", json}, json},
      {{"convert", json, out}, json},
      {{"sample", probes, "0", "0", "0"}, probes},
      {{"sh", "project", exr}, exr},
      {{"sh", "render", exr, "-o", (dir_ / "r.png").string()}, exr},
      {{"hdr", "report", exr, "-o", (dir_ / "report").string()}, exr},
      {{"merge", part, "-o", out}, part},
      {{"bake", gltf, "-o", out}, gltf},
      {bake(out, {"--volumes", json}), json},
      {bake(out, {"--sky", exr}), exr},
      {bake(out, {"--global", "rig:" + json}), json},
  };
  for (const auto& [args, named] : commands) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    expect_io_error_naming(run_probekit_within(args, kLimit), named);
  }
  EXPECT_FALSE(fs::exists(out));
  for (const std::string& f : {probes, json, exr, part, gltf}) EXPECT_TRUE(fs::is_fifo(f)) << f;
}

// A large file that is not what the command reads (a disk image, a wrong path) is refused by
// its first bytes: it is not read whole first. The file is sparse (no disk space); the program's
// peak memory shows whether it was read.
TEST_F(CliSpecialFiles, AWrongLargeFileIsRefusedByItsFirstBytes) {
  const fs::path big = dir_ / "disk.img";
  { std::ofstream(big, std::ios::binary) << "NOT A KNOWN FORMAT"; }
  fs::resize_file(big, std::uintmax_t{1} << 30);  // 1 GiB, under every reader's size cap
  const std::vector<std::vector<std::string>> commands = {
      {"sh", "project", big.string()},
      {"sh", "render", big.string(), "-o", (dir_ / "r.png").string()},
      {"hdr", "report", big.string(), "-o", (dir_ / "report").string()},
      {"merge", big.string(), "-o", (dir_ / "m.probes").string()},
      bake((dir_ / "b.probes").string(), {"--sky", big.string()}),
      {"bake", big.string(), "-o", (dir_ / "b.probes").string()},
  };
  for (const auto& args : commands) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    const RunResult r = run_probekit_within(args, kLimit);
    ASSERT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("probekit: error: " + big.string()), std::string::npos) << r.err;
    EXPECT_LT(r.max_rss_kib, 256 * 1024) << "the file was read whole";
  }
}

// An OpenEXR header (R, G, B half, uncompressed) declaring side x side pixels, then an all-zero
// offset table: 93 KB for 11585 x 11585.
std::string forged_exr(std::int32_t side) {
  std::string out("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
  const auto i32 = [](std::int32_t v) {
    std::string b(4, '\0');
    for (int k = 0; k < 4; ++k)
      b[static_cast<std::size_t>(k)] = static_cast<char>((static_cast<std::uint32_t>(v) >> (8 * k)) & 0xffu);
    return b;
  };
  const auto attribute = [&](const std::string& name, const std::string& type, const std::string& value) {
    out += name + '\0' + type + '\0' + i32(static_cast<std::int32_t>(value.size())) + value;
  };
  std::string channels;
  for (const char* c : {"B", "G", "R"})
    channels += std::string(c) + '\0' + i32(1) + std::string(4, '\0') + i32(1) + i32(1);
  channels += '\0';
  const std::string window = i32(0) + i32(0) + i32(side - 1) + i32(side - 1);
  const std::string one("\x00\x00\x80\x3f", 4);  // 1.0f
  attribute("channels", "chlist", channels);
  attribute("compression", "compression", std::string(1, '\0'));
  attribute("dataWindow", "box2i", window);
  attribute("displayWindow", "box2i", window);
  attribute("lineOrder", "lineOrder", std::string(1, '\0'));
  attribute("pixelAspectRatio", "float", one);
  attribute("screenWindowCenter", "v2f", std::string(8, '\0'));
  attribute("screenWindowWidth", "float", one);
  out += '\0';
  out += std::string(8 * static_cast<std::size_t>(side), '\0');
  return out;
}

// Small files whose headers declare images of 2^27 pixels (1.5 GiB as float RGB, inside the
// pixel limit) that their data cannot hold: refused from the header, the program staying small
// (the EXR cost 1.5 GB before).
TEST_F(CliSpecialFiles, SmallImagesDeclaringLargeOnesAreRefusedBeforeAllocation) {
  const fs::path exr = dir_ / "forged.exr";
  { std::ofstream(exr, std::ios::binary) << forged_exr(11585); }
  const fs::path hdr = dir_ / "forged.hdr";
  {
    std::ofstream out(hdr, std::ios::binary);
    out << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8192 +X 16384\n";
    for (int row = 0; row < 2; ++row) {  // two run-length rows of the 8192 declared
      out << std::string("\x02\x02\x40\x00", 4);
      for (int c = 0; c < 4; ++c) {
        for (int x = 0; x < 16384; x += 127) out << static_cast<char>(128 + std::min(127, 16384 - x)) << 'a';
      }
    }
  }
  for (const fs::path& image : {exr, hdr}) {
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"sh", "project", image.string()}, {"hdr", "report", image.string(), "-o", (dir_ / "report").string()}}) {
      SCOPED_TRACE(args[0] + " " + args[1] + " " + image.filename().string());
      const RunResult r = run_probekit_within(args, kLimit);
      ASSERT_FALSE(r.timed_out);
      EXPECT_EQ(r.exit_code, 1) << r.err;
      EXPECT_NE(r.err.find("probekit: error: " + image.string() + ": pixels: the header declares"), std::string::npos)
          << r.err;
      EXPECT_LT(r.max_rss_kib, 256 * 1024) << "the declared image was allocated";
    }
  }
}

TEST_F(CliSpecialFiles, AnOutputThatIsNotARegularFileIsNotReplaced) {
  fs::create_directories(dir_ / "folder.json");
  const std::string world = (dir_ / "w.probes").string();
  ASSERT_EQ(run_probekit_within(bake(world, {"--no-log"}), kLimit).exit_code, 0);
  const std::string fifo_world = fifo("pipe.probes");
  const std::vector<std::vector<std::string>> commands = {
      bake(fifo_),
      bake(fifo_world),
      bake((dir_ / "w2.probes").string(), {"--log", fifo_}),
      {"convert", world, fifo_world},
      {"verify", scene_, world, "--points", "1", "--normals", "1", "--samples", "1", "--floor-face-size", "1",
       "--floor-samples", "1", "--json-file", fifo_},
      {"verify", scene_, world, "--points", "1", "--normals", "1", "--samples", "1", "--floor-face-size", "1",
       "--floor-samples", "1", "--json-file", (dir_ / "folder.json").string()},
      {"envmap", scene_, "--at", "0,0,0", "-o", fifo_, "--face-size", "1", "--samples", "1"},
      {"track", "--length", "200", "--export", (dir_ / "t.glb").string(), "--volumes-json", fifo_},
  };
  for (const auto& args : commands) {
    SCOPED_TRACE(args[0] + " " + args.back());
    const RunResult r = run_probekit_within(args, kLimit);
    ASSERT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, kIo) << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(fs::is_fifo(fifo_));
  EXPECT_TRUE(fs::is_fifo(fifo_world));
  EXPECT_TRUE(fs::is_directory(dir_ / "folder.json"));
  EXPECT_FALSE(fs::exists(dir_ / "w2.probes"));
}

TEST_F(CliSpecialFiles, AnOutputThatIsAnInputIsAUsageError) {
  const std::string world = (dir_ / "w.probes").string();
  ASSERT_EQ(run_probekit_within(bake(world, {"--no-log"}), kLimit).exit_code, 0);
  const std::string scene_bytes = slurp(scene_);
  const std::string world_bytes = slurp(world);
  fs::create_symlink(scene_, dir_ / "link.gltf");
  std::ofstream(dir_ / "v.json") << R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "density": 1}]})";
  const std::string log = (dir_ / "x.bake.json").string();
  const std::vector<std::vector<std::string>> commands = {
      bake(scene_),                                                                 // bake t.gltf -o t.gltf
      bake((dir_ / "link.gltf").string()),                                          // the same file by another name
      bake((dir_ / "x.probes").string(), {"--log", scene_}),                        // the log over the scene
      bake((dir_ / "x.probes").string(), {"--log", (dir_ / "x.probes").string()}),  // --log equal to -o
      bake((dir_ / "v.json").string(), {"--volumes", (dir_ / "v.json").string()}),
      {"verify", scene_, world, "--json-file", world},
      {"verify", scene_, world, "--json-file", (dir_ / "." / "w.probes").string()},
      {"preview", scene_, world, "-o", (dir_ / "p.png").string(), "--sky", (dir_ / "p.png").string()},
      {"envmap", scene_, "--at", "0,0,0", "-o", scene_},
      {"merge", world, "-o", world},
      {"merge", world, "-o", (dir_ / "m.probes").string(), "--log", world},
      {"track", "--length", "200", "--export", (dir_ / "t.glb").string(), "--volumes-json", (dir_ / "t.glb").string()},
  };
  for (const auto& args : commands) {
    SCOPED_TRACE(args[0] + " ... " + args.back());
    const RunResult r = run_probekit_within(args, kLimit);
    ASSERT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, kUsage) << r.err;
    EXPECT_NE(r.err.find("the same file as"), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(scene_), scene_bytes);
  EXPECT_EQ(slurp(world), world_bytes);
  EXPECT_FALSE(fs::exists(dir_ / "x.probes"));
  EXPECT_FALSE(fs::exists(dir_ / "t.glb"));
}

}  // namespace
}  // namespace probekit::cli::test
