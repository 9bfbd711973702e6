// The C++ side of shaders/blocks.h: including it compiles its static_asserts (sizes and
// offsets); these checks repeat the documented layout so a change to the header has to change
// this test too. The GL test SharedBlocks.DriverLayoutMatchesTheCppStructs compares the same
// numbers with what the driver reports for the linked programs.
#include <cstddef>
#include <type_traits>

#include <gtest/gtest.h>

#include "blocks.h"

namespace probekit::render::gpu {
namespace {

static_assert(std::is_trivially_copyable_v<FrameConstants> && std::is_standard_layout_v<FrameConstants>);
static_assert(std::is_trivially_copyable_v<MaterialConstants> && std::is_standard_layout_v<MaterialConstants>);
static_assert(std::is_trivially_copyable_v<TonemapConstants> && std::is_standard_layout_v<TonemapConstants>);
static_assert(std::is_trivially_copyable_v<ObjectConstants> && std::is_standard_layout_v<ObjectConstants>);
static_assert(std::is_trivially_copyable_v<ProbeVolume> && std::is_standard_layout_v<ProbeVolume>);

TEST(SharedBlocks, Std140LayoutOfEveryBlock) {
  EXPECT_EQ(sizeof(FrameConstants), 352u);
  EXPECT_EQ(offsetof(FrameConstants, exposure), 336u);
  EXPECT_EQ(offsetof(FrameConstants, environment_sh), 80u);
  EXPECT_EQ(sizeof(FrameConstants::environment_sh), 7u * 16u);  // 27 floats, 4 to a vec4
  EXPECT_EQ(offsetof(FrameConstants, counts), 320u);
  EXPECT_EQ(sizeof(MaterialConstants), 64u);
  EXPECT_EQ(sizeof(TonemapConstants), 64u);
  EXPECT_EQ(sizeof(ObjectConstants), 192u);
  EXPECT_EQ(offsetof(ObjectConstants, mode), 176u);
  EXPECT_EQ(sizeof(ProbeAtlasConstants), 160u);
  EXPECT_EQ(sizeof(ProbeVolume), 256u);
  EXPECT_EQ(PK_MAX_DIRECTIONAL_LIGHTS, 4);
}

}  // namespace
}  // namespace probekit::render::gpu
