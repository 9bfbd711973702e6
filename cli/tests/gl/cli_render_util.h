// Helpers of the tests that run `probekit render` and `probekit play`: a small track, a PNG's
// size and colours, and the skip when the machine has no OpenGL 4.5 core context.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "unit/cli_runner.h"

namespace probekit::cli::test {

// Every message of GlContext::create_headless (and of Window::open) for a machine without
// OpenGL 4.5 core ends with Mesa's install hint (render/context.h, kMesaInstallHint).
inline bool no_gl_45(const RunResult& r) {
  return r.exit_code == 1 && r.err.find("install Mesa's EGL and GL drivers") != std::string::npos;
}

// The program's error line (drivers may print warnings before it), or all of stderr.
inline std::string error_line(const RunResult& r) {
  const std::size_t at = r.err.find("probekit: error: ");
  return at == std::string::npos ? r.err : r.err.substr(at);
}

// Skips the test, quoting the program's message, when `probekit render` could not get a context.
#define PROBEKIT_SKIP_WITHOUT_GL(result)                                                           \
  do {                                                                                             \
    if (::probekit::cli::test::no_gl_45(result)) {                                                 \
      GTEST_SKIP() << "no OpenGL 4.5 core context: " << ::probekit::cli::test::error_line(result); \
    }                                                                                              \
  } while (0)

// `probekit track --length 400` into folder/track.glb (a second of work); the path.
inline std::string small_track(const std::filesystem::path& folder, const std::string& seed = "5") {
  const std::string glb = (folder / "track.glb").string();
  const RunResult r = run_probekit({"track", "--length", "400", "--seed", seed, "--export", glb});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return glb;
}

// The environment of every render child: llvmpipe's thread count fixed (pictures compared byte
// for byte are rendered under the same conditions).
inline const std::vector<std::string> kRenderEnv = {"LP_NUM_THREADS=2"};

// Runs probekit with the render environment, killed after `seconds`.
inline RunResult run_render(const std::vector<std::string>& args, int seconds = 120,
                            std::vector<std::string> env = kRenderEnv) {
  std::vector<std::string> argv = {PROBEKIT_CLI_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_program(argv, env, std::chrono::seconds(seconds));
}

struct Png {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // rows top to bottom
  std::size_t distinct_colours() const {
    std::set<unsigned> colours;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
      colours.insert(unsigned{rgb[i]} << 16 | unsigned{rgb[i + 1]} << 8 | unsigned{rgb[i + 2]});
    }
    return colours.size();
  }
};

// The picture, or width 0 when the file is not a PNG stb_image can read. The signature is
// checked first, so that another format stb also reads does not pass.
inline Png read_png(const std::filesystem::path& path) {
  Png png;
  const std::string bytes = slurp(path);
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return png;
  int n = 0;
  stbi_uc* pixels = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                          static_cast<int>(bytes.size()), &png.width, &png.height, &n, 3);
  if (pixels == nullptr) return Png{};
  png.rgb.assign(pixels, pixels + static_cast<std::size_t>(png.width) * static_cast<std::size_t>(png.height) * 3);
  stbi_image_free(pixels);
  return png;
}

}  // namespace probekit::cli::test
