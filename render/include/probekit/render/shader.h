// GLSL programs from the embedded shader files.
//
// The files of shaders/ (GLSL 4.50, plus blocks.h, the header shared with C++) are compiled
// into the library at build time (cmake/ProbekitEmbed.cmake), so a program needs no shader
// folder at run time. A file may include another with `#include "name"` on a line of its own:
// the include is resolved here, once per program (a second include of the same file is
// skipped), and marked with `#line 1 <n>` so that the driver's log can be mapped back to files.
//
// Errors (kind malformed) name the file the first message points at (Error::file, e.g.
// "mesh.frag" or "blocks.h"), the stage (Error::element, "fragment shader", or "link" for a
// link failure) and give the driver's whole log with its source numbers replaced by file names.
// A missing file or include is an Error of kind invalid_argument naming it.
#pragma once

#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/render/gl_object.h"
#include "probekit/runtime/core/error.h"

namespace probekit::render {

// One embedded file: its path below shaders/ and its bytes (text; not zero-terminated in size).
struct EmbeddedFile {
  std::string_view name;
  std::string_view text;
};

// Every file of shaders/, sorted by name.
std::span<const EmbeddedFile> embedded_shader_files();

// Where shader text comes from: the embedded files, plus files a caller adds (tests, tools
// that load shaders from disk while editing them). An added file hides an embedded one.
class ShaderSources {
 public:
  static ShaderSources embedded();
  void add(std::string name, std::string text);
  const std::string_view* find(std::string_view name) const;

 private:
  std::map<std::string, std::string, std::less<>> added_;
  std::map<std::string, std::string_view, std::less<>> files_;
};

enum class ShaderStage { vertex, fragment, compute };
std::string_view to_string(ShaderStage stage);  // "vertex shader", ...

struct ShaderFile {
  ShaderStage stage;
  std::string name;  // a file of ShaderSources, e.g. "mesh.vert"
};

// A source with its includes resolved, and the file behind each GLSL source-string number.
struct ExpandedSource {
  std::string text;
  std::vector<std::string> files;  // files[n] is source-string number n
};
Result<ExpandedSource> expand_includes(std::string_view name, const ShaderSources& sources);

class ShaderProgram {
 public:
  ShaderProgram() = default;
  explicit ShaderProgram(GlObject program) : program_(std::move(program)) {}
  std::uint32_t id() const { return program_.get(); }

 private:
  GlObject program_;
};

// Compiles each file as its stage and links them.
Result<ShaderProgram> build_program(std::span<const ShaderFile> files,
                                    const ShaderSources& sources = ShaderSources::embedded());

}  // namespace probekit::render
