// Compilation and linking of the embedded shaders, errors that name their file, and the
// shared blocks' layout as the driver sees it against the C++ structs of shaders/blocks.h.
#include "probekit/render/shader.h"

#include <cstddef>
#include <set>
#include <string>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "blocks.h"
#include "gl/gl_test_util.h"
#include "probekit/render/scene_pass.h"

namespace probekit::render {
namespace {

const ShaderFile kMesh[] = {{ShaderStage::vertex, "mesh.vert"}, {ShaderStage::fragment, "mesh.frag"}};
const ShaderFile kTonemap[] = {{ShaderStage::vertex, "fullscreen.vert"}, {ShaderStage::fragment, "tonemap.frag"}};

TEST(Shader, EveryVariantOfTheMeshProgramLinks) {
  PROBEKIT_REQUIRE_GL();
  for (unsigned bits = 0; bits < 32; ++bits) {
    const MeshVariant v{static_cast<LightingMode>(bits & 3), (bits & 4) != 0, (bits & 8) != 0, (bits & 16) != 0};
    EXPECT_EQ(v.key() & 31u, bits);
    Result<ShaderProgram> p = build_mesh_program(v);
    EXPECT_TRUE(p.ok()) << to_string(v.lighting) << " " << bits << ": " << (p.ok() ? "" : p.error().to_string());
  }
  std::set<unsigned> keys;
  for (const HdrTarget& t : hdr_targets()) {
    const MeshVariant v{LightingMode::pixel, true, true, true, t.format};
    keys.insert(v.key());
    Result<ShaderProgram> p = build_mesh_program(v);
    EXPECT_TRUE(p.ok()) << t.name << ": " << (p.ok() ? "" : p.error().to_string());
  }
  EXPECT_EQ(keys.size(), hdr_targets().size());  // one program per target encoding
}

TEST(Shader, EveryEmbeddedProgramLinks) {
  PROBEKIT_REQUIRE_GL();
  for (auto files : {std::span<const ShaderFile>(kMesh), std::span<const ShaderFile>(kTonemap)}) {
    Result<ShaderProgram> p = build_program(files);
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().to_string());
  }
}

TEST(Shader, SyntaxErrorNamesTheFileAndLine) {
  PROBEKIT_REQUIRE_GL();
  ShaderSources sources = ShaderSources::embedded();
  sources.add("broken.frag", "#version 450 core\nout vec4 c;\nvoid main() { c = vec4(1.0) this is not glsl; }\n");
  const ShaderFile files[] = {{ShaderStage::vertex, "fullscreen.vert"}, {ShaderStage::fragment, "broken.frag"}};
  Result<ShaderProgram> p = build_program(files, sources);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().file, "broken.frag");
  EXPECT_EQ(p.error().element, "fragment shader");
  EXPECT_EQ(p.error().kind, ErrorKind::malformed);
  // The driver's log, with the source number mapped to the file: Mesa "broken.frag:3(..)".
  EXPECT_NE(p.error().message.find("broken.frag:3"), std::string::npos) << p.error().message;
}

TEST(Shader, ErrorInAnIncludedFileNamesThatFile) {
  PROBEKIT_REQUIRE_GL();
  ShaderSources sources = ShaderSources::embedded();
  sources.add("helper.glsl", "float helper() {\n  return 1.0 +;\n}\n");
  sources.add("user.frag",
              "#version 450 core\n#include \"blocks.h\"\n#include \"helper.glsl\"\nout vec4 c;\n"
              "void main() { c = vec4(helper()); }\n");
  const ShaderFile files[] = {{ShaderStage::vertex, "fullscreen.vert"}, {ShaderStage::fragment, "user.frag"}};
  Result<ShaderProgram> p = build_program(files, sources);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().file, "helper.glsl") << p.error().message;
  EXPECT_NE(p.error().message.find("helper.glsl:2"), std::string::npos) << p.error().message;
}

TEST(Shader, LinkErrorNamesTheStages) {
  PROBEKIT_REQUIRE_GL();
  ShaderSources sources = ShaderSources::embedded();
  sources.add("needs_input.frag",
              "#version 450 core\nin vec3 v_missing;\nout vec4 c;\nvoid main() { c = vec4(v_missing, 1.0); }\n");
  const ShaderFile files[] = {{ShaderStage::vertex, "fullscreen.vert"}, {ShaderStage::fragment, "needs_input.frag"}};
  Result<ShaderProgram> p = build_program(files, sources);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().element, "link");
  EXPECT_EQ(p.error().file, "fullscreen.vert + needs_input.frag");
}

// The driver's offsets and sizes of a block's members, compared with the C++ struct.
void expect_member(GLuint program, const std::string& name, std::size_t offset) {
  const GLuint index = glGetProgramResourceIndex(program, GL_UNIFORM, name.c_str());
  ASSERT_NE(index, GL_INVALID_INDEX) << name;
  const GLenum property = GL_OFFSET;
  GLint value = -1;
  glGetProgramResourceiv(program, GL_UNIFORM, index, 1, &property, 1, nullptr, &value);
  EXPECT_EQ(static_cast<std::size_t>(value), offset) << name;
}

// A storage buffer variable: its offset and, for arrays of structures, the top-level stride.
void expect_buffer_variable(GLuint program, const std::string& name, std::size_t offset, std::size_t stride) {
  const GLuint index = glGetProgramResourceIndex(program, GL_BUFFER_VARIABLE, name.c_str());
  ASSERT_NE(index, GL_INVALID_INDEX) << name;
  const GLenum properties[] = {GL_OFFSET, GL_TOP_LEVEL_ARRAY_STRIDE};
  GLint values[2] = {-1, -1};
  glGetProgramResourceiv(program, GL_BUFFER_VARIABLE, index, 2, properties, 2, nullptr, values);
  EXPECT_EQ(static_cast<std::size_t>(values[0]), offset) << name;
  EXPECT_EQ(static_cast<std::size_t>(values[1]), stride) << name;
}

void expect_block(GLuint program, const char* block, std::size_t size, GLint binding) {
  const GLuint index = glGetProgramResourceIndex(program, GL_UNIFORM_BLOCK, block);
  ASSERT_NE(index, GL_INVALID_INDEX) << block;
  const GLenum properties[] = {GL_BUFFER_DATA_SIZE, GL_BUFFER_BINDING};
  GLint values[2] = {-1, -1};
  glGetProgramResourceiv(program, GL_UNIFORM_BLOCK, index, 2, properties, 2, nullptr, values);
  EXPECT_EQ(static_cast<std::size_t>(values[0]), size) << block;
  EXPECT_EQ(values[1], binding) << block;
}

TEST(SharedBlocks, DriverLayoutMatchesTheCppStructs) {
  PROBEKIT_REQUIRE_GL();
  // The per-pixel variant declares every block the others do, and the probe world's.
  Result<ShaderProgram> mesh = build_mesh_program({LightingMode::pixel, true, true, true});
  Result<ShaderProgram> tone = build_program(kTonemap);
  ASSERT_TRUE(mesh.ok() && tone.ok());
  const GLuint m = mesh->id(), t = tone->id();
  using gpu::FrameConstants, gpu::MaterialConstants, gpu::TonemapConstants;
  expect_block(m, "FrameConstants", sizeof(FrameConstants), PK_BINDING_FRAME);
  expect_member(m, "FrameConstants.clip_from_world", offsetof(FrameConstants, clip_from_world));
  expect_member(m, "FrameConstants.camera_position", offsetof(FrameConstants, camera_position));
  expect_member(m, "FrameConstants.environment_sh[0]", offsetof(FrameConstants, environment_sh));
  expect_member(m, "FrameConstants.light_direction[0]", offsetof(FrameConstants, light_direction));
  expect_member(m, "FrameConstants.light_illuminance[0]", offsetof(FrameConstants, light_illuminance));
  expect_member(m, "FrameConstants.counts", offsetof(FrameConstants, counts));
  expect_block(m, "MaterialConstants", sizeof(MaterialConstants), PK_BINDING_MATERIAL);
  expect_member(m, "MaterialConstants.base_color_factor", offsetof(MaterialConstants, base_color_factor));
  expect_member(m, "MaterialConstants.emission", offsetof(MaterialConstants, emission));
  expect_member(m, "MaterialConstants.flags", offsetof(MaterialConstants, flags));
  expect_member(m, "MaterialConstants.alpha", offsetof(MaterialConstants, alpha));
  using gpu::ObjectConstants, gpu::ProbeAtlasConstants, gpu::ProbeVolume;
  expect_block(m, "ObjectConstants", sizeof(ObjectConstants), PK_BINDING_OBJECT);
  expect_member(m, "ObjectConstants.world_from_object", offsetof(ObjectConstants, world_from_object));
  expect_member(m, "ObjectConstants.sh[0]", offsetof(ObjectConstants, sh));
  expect_member(m, "ObjectConstants.mode", offsetof(ObjectConstants, mode));
  expect_block(m, "ProbeAtlasConstants", sizeof(ProbeAtlasConstants), PK_BINDING_PROBE_ATLAS);
  expect_member(m, "ProbeAtlasConstants.inv_size", offsetof(ProbeAtlasConstants, inv_size));
  expect_member(m, "ProbeAtlasConstants.params", offsetof(ProbeAtlasConstants, params));
  expect_member(m, "ProbeAtlasConstants.counts", offsetof(ProbeAtlasConstants, counts));
  expect_member(m, "ProbeAtlasConstants.global_sh[0]", offsetof(ProbeAtlasConstants, global_sh));
  const std::size_t stride = sizeof(ProbeVolume);
  expect_buffer_variable(m, "pk_probe_volumes[0].world_to_unit[0]", offsetof(ProbeVolume, world_to_unit), stride);
  expect_buffer_variable(m, "pk_probe_volumes[0].fade_scale", offsetof(ProbeVolume, fade_scale), stride);
  expect_buffer_variable(m, "pk_probe_volumes[0].grid_scale", offsetof(ProbeVolume, grid_scale), stride);
  expect_buffer_variable(m, "pk_probe_volumes[0].atlas_origin", offsetof(ProbeVolume, atlas_origin), stride);
  expect_buffer_variable(m, "pk_probe_volumes[0].info", offsetof(ProbeVolume, info), stride);
  expect_buffer_variable(m, "pk_probe_volumes[0].override_sh[0]", offsetof(ProbeVolume, override_sh), stride);
  expect_block(t, "TonemapConstants", sizeof(TonemapConstants), PK_BINDING_TONEMAP);
  expect_member(t, "TonemapConstants.exposure", offsetof(TonemapConstants, exposure));
  expect_member(t, "TonemapConstants.tone_operator", offsetof(TonemapConstants, tone_operator));
  expect_member(t, "TonemapConstants.hable_abcd", offsetof(TonemapConstants, hable_abcd));
  expect_member(t, "TonemapConstants.hable_efw", offsetof(TonemapConstants, hable_efw));
}

}  // namespace
}  // namespace probekit::render
