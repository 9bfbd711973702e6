// Environment images from and to files: format sniffing and the layout rules of
// environment_io.h.
#include "probekit/io/environment_io.h"

#include <utility>
#include <vector>

#include "probekit/io/cube_layout.h"
#include "probekit/io/hdr.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "signed_read.h"

namespace probekit::io {
namespace {

bool is_cube_shape(const ImageRgb& image) {
  return !image.empty() && static_cast<long long>(image.height) == 6LL * image.width;
}

constexpr const char* kStripComment =
    "probekit cube strip: 6 faces of N x N stacked top to bottom in the order +X, -X, +Y, -Y, +Z, -Z, "
    "D3D/GL face orientation in the glTF frame (u = 2(x+0.5)/N-1, v = 2(y+0.5)/N-1, row 0 at the top: "
    "+X(1,-v,-u) -X(-1,-v,u) +Y(u,1,v) -Y(u,-1,-v) +Z(u,-v,1) -Z(-u,-v,-1)); no envmap attribute";

}  // namespace

const char* to_string(ImageFileFormat format) {
  return format == ImageFileFormat::openexr ? "OpenEXR" : "Radiance HDR";
}

const char* to_string(EnvironmentLayout layout) { return layout == EnvironmentLayout::cube ? "cube" : "latlong"; }

const char* to_string(SourceLayout layout) {
  switch (layout) {
    case SourceLayout::openexr_latlong: return "openexr_latlong";
    case SourceLayout::openexr_cube: return "openexr_cube";
    case SourceLayout::cube_strip: return "cube_strip";
    case SourceLayout::latlong: break;
  }
  return "latlong";
}

Result<EnvironmentFile> read_environment_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                                     const ImageLimits& limits) {
  if (bytes.empty()) return Error{name, "", "empty file"};
  EnvironmentFile out;
  ImageRgb image;
  ExrEnvmap envmap = ExrEnvmap::none;
  if (is_exr(bytes)) {
    Result<ExrImage> exr = read_exr_from_memory(bytes, name, limits);
    if (!exr.ok()) return exr.error();
    out.format = ImageFileFormat::openexr;
    envmap = exr->info.envmap;
    image = std::move(exr->image);
  } else if (is_radiance_hdr(bytes)) {
    Result<ImageRgb> hdr = read_hdr_from_memory(bytes, name, limits);
    if (!hdr.ok()) return hdr.error();
    out.format = ImageFileFormat::radiance_hdr;
    image = std::move(hdr).value();
  } else {
    return Error{name, "", "not an OpenEXR or Radiance HDR image (unrecognised file signature)",
                 ErrorKind::unsupported};
  }

  EnvironmentImage& env = out.environment;
  if (envmap == ExrEnvmap::cube) {
    if (!is_cube_shape(image)) {
      return Error{name, "envmap",
                   "the envmap attribute says cube, but the image is " + std::to_string(image.width) + " x " +
                       std::to_string(image.height) + " pixels, not N x 6N"};
    }
    env.layout = EnvironmentLayout::cube;
    env.image = cube_from_openexr_layout(image);
    out.source_layout = SourceLayout::openexr_cube;
  } else if (envmap == ExrEnvmap::latlong) {
    env.layout = EnvironmentLayout::latlong;
    env.image = std::move(image);
    out.source_layout = SourceLayout::openexr_latlong;
  } else if (is_cube_shape(image)) {
    env.layout = EnvironmentLayout::cube;
    env.image = std::move(image);
    out.source_layout = SourceLayout::cube_strip;
  } else {
    env.layout = EnvironmentLayout::latlong;
    env.image = std::move(image);
    out.source_layout = SourceLayout::latlong;
  }
  return out;
}

Result<EnvironmentFile> read_environment(const std::filesystem::path& path, const ImageLimits& limits) {
  // A file's size bounds what decoding can need only loosely (EXR compresses); the byte limit
  // here just stops a wrong path (a disk image, a device) from being read whole.
  Result<std::vector<std::uint8_t>> bytes =
      detail::read_signed_file(path, detail::Signature::openexr_or_radiance_hdr, std::size_t{1} << 31);
  if (!bytes.ok()) return bytes.error();
  return read_environment_from_memory(*bytes, path.string(), limits);
}

Status write_environment_exr(const std::filesystem::path& path, const EnvironmentImage& environment,
                             const EnvironmentWriteOptions& options) {
  if (!environment.valid()) {
    return Error{path.string(), "", "cannot write an empty environment, or a cube that is not N x 6N",
                 ErrorKind::invalid_argument};
  }
  ExrWriteOptions exr;
  exr.pixel_type = options.pixel_type;
  exr.compression = options.compression;
  if (environment.layout == EnvironmentLayout::latlong) {
    exr.envmap = ExrEnvmap::latlong;
    return write_exr(path, environment.image, exr);
  }
  if (options.cube_layout == CubeFileLayout::openexr_envmap) {
    exr.envmap = ExrEnvmap::cube;
    return write_exr(path, cube_to_openexr_layout(environment.image), exr);
  }
  exr.comments = kStripComment;
  return write_exr(path, environment.image, exr);
}

}  // namespace probekit::io
