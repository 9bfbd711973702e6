// The shader files embedded at build time are the files of shaders/, byte for byte, and
// includes expand with #line markers that map back to files (no GL needed).
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "probekit/render/shader.h"
#include "probekit/testing/shared_data.h"

namespace probekit::render {
namespace {

TEST(EmbeddedShaders, AreTheFilesOfTheShadersFolder) {
  const std::filesystem::path folder = probekit::testing::source_dir() / "shaders";
  std::size_t on_disk = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.is_regular_file()) ++on_disk;
  }
  EXPECT_EQ(embedded_shader_files().size(), on_disk);
  for (const EmbeddedFile& f : embedded_shader_files()) {
    const auto bytes = probekit::testing::read_file_bytes(folder / std::string(f.name));
    EXPECT_EQ(std::string(f.text), std::string(bytes.begin(), bytes.end())) << f.name;
    EXPECT_EQ(f.text.data()[f.text.size()], '\0') << f.name;  // zero-terminated beyond its size
  }
  const ShaderSources sources = ShaderSources::embedded();
  for (const char* name : {"blocks.h", "mesh.vert", "mesh.frag", "fullscreen.vert", "tonemap.frag", "tonemap.glsl",
                           "sh.glsl", "hdr_target.glsl", "hdr_target.h"}) {
    EXPECT_NE(sources.find(name), nullptr) << name;
  }
}

TEST(ExpandIncludes, MarksEachFileAndReturnsToTheIncludingLine) {
  ShaderSources sources;
  sources.add("a.frag", "#version 450 core\n#include \"b.glsl\"\nvoid main() {}\n");
  sources.add("b.glsl", "#include \"c.glsl\"\nfloat b;\n#include \"c.glsl\"\n");
  sources.add("c.glsl", "float c;\n");
  Result<ExpandedSource> e = expand_includes("a.frag", sources);
  ASSERT_TRUE(e.ok()) << e.error().to_string();
  EXPECT_EQ(e->files, (std::vector<std::string>{"a.frag", "b.glsl", "c.glsl"}));
  EXPECT_EQ(e->text,
            "#version 450 core\n#line 1 1\n#line 1 2\nfloat c;\n#line 2 1\nfloat b;\n#line 4 1\n#line 3 0\n"
            "void main() {}\n");
}

TEST(ExpandIncludes, AMissingFileIsAnErrorNamingIt) {
  ShaderSources sources;
  sources.add("a.frag", "#version 450 core\n#include \"nope.glsl\"\n");
  Result<ExpandedSource> e = expand_includes("a.frag", sources);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().kind, ErrorKind::invalid_argument);
  EXPECT_EQ(e.error().file, "a.frag");
  EXPECT_NE(e.error().message.find("nope.glsl"), std::string::npos);
  EXPECT_FALSE(expand_includes("absent.frag", sources).ok());
}

}  // namespace
}  // namespace probekit::render
