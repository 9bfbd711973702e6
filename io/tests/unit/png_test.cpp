// PNG writing: decoded back with stb_image, the bytes are deterministic, writes are atomic.
#include "probekit/io/png.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "probekit/testing/shared_data.h"

namespace probekit::io {
namespace {

ImageRgb8 gradient(int w, int h) {
  ImageRgb8 image(w, h);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<std::uint8_t>((i * 37) % 256);
  return image;
}

TEST(Png, DecodesBackToTheSamePixels) {
  const ImageRgb8 image = gradient(13, 7);
  Result<std::vector<std::uint8_t>> png = encode_png(image);
  ASSERT_TRUE(png.ok()) << png.error().to_string();
  ASSERT_GE(png->size(), 8u);
  EXPECT_EQ((*png)[1], 'P');
  int w = 0, h = 0, n = 0;
  stbi_uc* decoded = stbi_load_from_memory(png->data(), static_cast<int>(png->size()), &w, &h, &n, 3);
  ASSERT_NE(decoded, nullptr);
  EXPECT_EQ(w, 13);
  EXPECT_EQ(h, 7);
  EXPECT_EQ(n, 3);
  EXPECT_EQ(std::vector<std::uint8_t>(decoded, decoded + image.pixels.size()), image.pixels);
  stbi_image_free(decoded);
  EXPECT_EQ(*encode_png(image), *png) << "the same pixels must give the same bytes";
}

TEST(Png, RefusesEmptyOrInconsistentImages) {
  EXPECT_FALSE(encode_png(ImageRgb8{}).ok());
  ImageRgb8 bad(4, 4);
  bad.pixels.pop_back();
  EXPECT_FALSE(encode_png(bad).ok());
}

TEST(Png, WritesAtomicallyAndNamesThePathOnFailure) {
  probekit::testing::ScratchDir dir("probekit-png");
  ASSERT_TRUE(write_png(dir / "a.png", gradient(4, 4)).ok());
  ASSERT_TRUE(write_png(dir / "a.png", gradient(5, 5)).ok());
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
  int w = 0, h = 0, n = 0;
  ASSERT_EQ(stbi_info((dir / "a.png").c_str(), &w, &h, &n), 1);
  EXPECT_EQ(w, 5);
  const Status bad = write_png(dir / "missing" / "b.png", gradient(2, 2));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().file, (dir / "missing" / "b.png").string());
  EXPECT_EQ(bad.error().kind, ErrorKind::io);
}

}  // namespace
}  // namespace probekit::io
