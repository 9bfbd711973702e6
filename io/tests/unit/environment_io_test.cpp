// Environment files: format sniffing, the layout rules of environment_io.h, and the round trips
// of write_environment_exr.
#include "probekit/io/environment_io.h"

#include <filesystem>
#include <fstream>

#include <ImfEnvmapAttribute.h>
#include <ImfStandardAttributes.h>
#include <gtest/gtest.h>

#include "io_test_files.h"
#include "probekit/io/cube_layout.h"

namespace probekit::io {
namespace {

using test::Bytes;

ImageRgb numbered(int w, int h) {
  ImageRgb image(w, h);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<float>(i) * 0.5f;
  return image;
}

Bytes exr_bytes(const ImageRgb& image, ExrEnvmap envmap) {
  ExrWriteOptions options;
  options.pixel_type = ExrPixelType::float32;
  options.envmap = envmap;
  Result<std::vector<std::uint8_t>> bytes = encode_exr(image, options);
  EXPECT_TRUE(bytes.ok());
  return bytes.ok() ? *bytes : Bytes{};
}

TEST(EnvironmentIo, OpenExrCubeAttributeIsConvertedToOurFaces) {
  const ImageRgb exr_layout = numbered(3, 18);
  Result<EnvironmentFile> file = read_environment_from_memory(exr_bytes(exr_layout, ExrEnvmap::cube), "cube.exr");
  ASSERT_TRUE(file.ok()) << file.error().to_string();
  EXPECT_EQ(file->format, ImageFileFormat::openexr);
  EXPECT_EQ(file->source_layout, SourceLayout::openexr_cube);
  EXPECT_EQ(file->environment.layout, EnvironmentLayout::cube);
  EXPECT_EQ(file->environment.face_size(), 3);
  EXPECT_EQ(file->environment.image.pixels, cube_from_openexr_layout(exr_layout).pixels);
  EXPECT_NE(file->environment.image.pixels, exr_layout.pixels);
}

TEST(EnvironmentIo, CubeAttributeOnANonCubeShapeIsAnError) {
  // encode_exr refuses to tag this shape as a cube, so OpenEXR writes the file directly.
  const Bytes bytes = test::bytes_written_by([](const std::string& path) {
    Imf::Header header(4, 20);
    header.channels().insert("R", Imf::Channel(Imf::FLOAT));
    Imf::addEnvmap(header, Imf::ENVMAP_CUBE);
    std::vector<float> r(80, 1.0f);
    Imf::OutputFile out(path.c_str(), header);
    Imf::FrameBuffer frame;
    frame.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.data()), sizeof(float), 4 * sizeof(float)));
    out.setFrameBuffer(frame);
    out.writePixels(20);
  });
  Result<EnvironmentFile> file = read_environment_from_memory(bytes, "bad-cube.exr");
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error().file, "bad-cube.exr");
  EXPECT_EQ(file.error().element, "envmap");
  EXPECT_EQ(file.error().kind, ErrorKind::malformed);
}

TEST(EnvironmentIo, LayoutRules) {
  struct Case {
    int w, h;
    ExrEnvmap envmap;
    EnvironmentLayout layout;
    SourceLayout source;
  };
  const Case cases[] = {
      {8, 4, ExrEnvmap::none, EnvironmentLayout::latlong, SourceLayout::latlong},
      {8, 4, ExrEnvmap::latlong, EnvironmentLayout::latlong, SourceLayout::openexr_latlong},
      {5, 7, ExrEnvmap::none, EnvironmentLayout::latlong, SourceLayout::latlong},   // any aspect
      {4, 24, ExrEnvmap::none, EnvironmentLayout::cube, SourceLayout::cube_strip},  // N x 6N
      {4, 24, ExrEnvmap::latlong, EnvironmentLayout::latlong, SourceLayout::openexr_latlong},
      {24, 4, ExrEnvmap::none, EnvironmentLayout::latlong, SourceLayout::latlong},  // not a strip
  };
  for (const Case& c : cases) {
    const ImageRgb image = numbered(c.w, c.h);
    Result<EnvironmentFile> file = read_environment_from_memory(exr_bytes(image, c.envmap), "x.exr");
    ASSERT_TRUE(file.ok()) << file.error().to_string();
    EXPECT_EQ(file->environment.layout, c.layout) << c.w << "x" << c.h;
    EXPECT_EQ(file->source_layout, c.source) << c.w << "x" << c.h;
    EXPECT_EQ(file->environment.image.pixels, image.pixels) << "only the OpenEXR cube layout is re-laid out";
    EXPECT_TRUE(file->environment.valid());
  }
}

TEST(EnvironmentIo, RadianceFilesAreSniffedByContent) {
  std::vector<test::Rgbe> texels(8 * 48, test::Rgbe{128, 64, 32, 129});
  Result<EnvironmentFile> strip = read_environment_from_memory(test::make_rgbe_file(8, 48, texels, true), "named.exr");
  ASSERT_TRUE(strip.ok()) << strip.error().to_string();
  EXPECT_EQ(strip->format, ImageFileFormat::radiance_hdr);
  EXPECT_EQ(strip->source_layout, SourceLayout::cube_strip);
  texels.resize(16 * 8);
  Result<EnvironmentFile> map = read_environment_from_memory(test::make_rgbe_file(16, 8, texels, true), "map.hdr");
  ASSERT_TRUE(map.ok());
  EXPECT_EQ(map->environment.layout, EnvironmentLayout::latlong);
  EXPECT_EQ(map->environment.image.at(3, 2),
            (Vec3{test::rgbe_to_float(128, 129), test::rgbe_to_float(64, 129), test::rgbe_to_float(32, 129)}));
}

TEST(EnvironmentIo, UnknownEmptyMissingAndDirectoryInputsAreErrors) {
  const std::string text = "P6\n2 2\n255\n";
  Result<EnvironmentFile> ppm = read_environment_from_memory(Bytes(text.begin(), text.end()), "picture.hdr");
  ASSERT_FALSE(ppm.ok());
  EXPECT_EQ(ppm.error().file, "picture.hdr");
  EXPECT_EQ(ppm.error().kind, ErrorKind::unsupported);

  Result<EnvironmentFile> empty = read_environment_from_memory(Bytes{}, "empty.exr");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().kind, ErrorKind::malformed);

  probekit::testing::ScratchDir dir("probekit-env");
  Result<EnvironmentFile> missing = read_environment(dir / "nope.exr");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().file, (dir / "nope.exr").string());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
  Result<EnvironmentFile> directory = read_environment(dir.path());
  ASSERT_FALSE(directory.ok());
  EXPECT_EQ(directory.error().kind, ErrorKind::io);
  { std::ofstream(dir / "zero.exr"); }
  Result<EnvironmentFile> zero = read_environment(dir / "zero.exr");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message, "empty file");
}

TEST(EnvironmentIo, WriteReadRoundTrips) {
  probekit::testing::ScratchDir dir("probekit-env");
  EnvironmentWriteOptions exact;
  exact.pixel_type = ExrPixelType::float32;

  EnvironmentImage latlong{EnvironmentLayout::latlong, numbered(4, 24)};  // N x 6N but lat-long
  ASSERT_TRUE(write_environment_exr(dir / "ll.exr", latlong, exact).ok());
  Result<EnvironmentFile> ll = read_environment(dir / "ll.exr");
  ASSERT_TRUE(ll.ok());
  EXPECT_EQ(ll->environment.layout, EnvironmentLayout::latlong);
  EXPECT_EQ(ll->environment.image.pixels, latlong.image.pixels);

  EnvironmentImage cube{EnvironmentLayout::cube, numbered(4, 24)};
  for (const CubeFileLayout layout : {CubeFileLayout::strip, CubeFileLayout::openexr_envmap}) {
    EnvironmentWriteOptions options = exact;
    options.cube_layout = layout;
    ASSERT_TRUE(write_environment_exr(dir / "cube.exr", cube, options).ok());
    Result<EnvironmentFile> back = read_environment(dir / "cube.exr");
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->environment.layout, EnvironmentLayout::cube);
    EXPECT_EQ(back->environment.image.pixels, cube.image.pixels);
    Result<ExrImage> raw = read_exr(dir / "cube.exr");
    ASSERT_TRUE(raw.ok());
    if (layout == CubeFileLayout::strip) {
      EXPECT_EQ(back->source_layout, SourceLayout::cube_strip);
      EXPECT_EQ(raw->info.envmap, ExrEnvmap::none);
      EXPECT_NE(raw->info.comments.find("+X(1,-v,-u)"), std::string::npos);
      EXPECT_EQ(raw->image.pixels, cube.image.pixels);
    } else {
      EXPECT_EQ(back->source_layout, SourceLayout::openexr_cube);
      EXPECT_EQ(raw->info.envmap, ExrEnvmap::cube);
      EXPECT_EQ(raw->image.pixels, cube_to_openexr_layout(cube.image).pixels);
    }
  }

  EnvironmentImage not_a_cube{EnvironmentLayout::cube, numbered(4, 20)};
  EXPECT_FALSE(write_environment_exr(dir / "bad.exr", not_a_cube).ok());
  EXPECT_FALSE(write_environment_exr(dir / "empty.exr", EnvironmentImage{}).ok());
}

TEST(EnvironmentImage, FacesAreConsecutiveBlocks) {
  EnvironmentImage cube{EnvironmentLayout::cube, numbered(2, 12)};
  ASSERT_EQ(cube.face(0).size(), 12u);
  EXPECT_EQ(cube.face(3)[0], cube.image.pixels[3 * 12]);
  EXPECT_EQ(cube.face(5).data() + 12, cube.image.pixels.data() + cube.image.pixels.size());
  EXPECT_EQ(EnvironmentImage{}.face_size(), 0);
}

TEST(EnvironmentIo, NamesForReports) {
  EXPECT_STREQ(to_string(ImageFileFormat::openexr), "OpenEXR");
  EXPECT_STREQ(to_string(ImageFileFormat::radiance_hdr), "Radiance HDR");
  EXPECT_STREQ(to_string(SourceLayout::openexr_cube), "openexr_cube");
  EXPECT_STREQ(to_string(SourceLayout::latlong), "latlong");
  EXPECT_STREQ(to_string(EnvironmentLayout::cube), "cube");
  EXPECT_STREQ(to_string(EnvironmentLayout::latlong), "latlong");
}

}  // namespace
}  // namespace probekit::io
