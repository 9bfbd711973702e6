// Include resolution, compilation and linking of the embedded GLSL files, with the driver's log
// mapped back to file names (Mesa writes "0:12(3): error: ...", NVIDIA "0(12) : error ...").
#include "probekit/render/shader.h"

#include <cctype>
#include <set>
#include <sstream>

#include <epoxy/gl.h>

namespace probekit::render {
namespace {

// The file named by a line `#include "name"` (leading blanks allowed), or empty.
std::string_view include_target(std::string_view line) {
  std::size_t i = line.find_first_not_of(" \t");
  if (i == std::string_view::npos || line.substr(i, 8) != "#include") return {};
  const std::size_t open = line.find('"', i + 8);
  if (open == std::string_view::npos) return {};
  const std::size_t close = line.find('"', open + 1);
  if (close == std::string_view::npos) return {};
  return line.substr(open + 1, close - open - 1);
}

struct Expander {
  const ShaderSources& sources;
  ExpandedSource out;
  std::set<std::string, std::less<>> seen;

  Status expand(std::string_view name, std::string_view including, int depth) {
    if (depth > 16)
      return Error{std::string(including), "", "includes nest deeper than 16", ErrorKind::invalid_argument};
    const std::string_view* text = sources.find(name);
    if (text == nullptr) {
      return Error{std::string(including.empty() ? name : including), "",
                   "no shader file named '" + std::string(name) + "'", ErrorKind::invalid_argument};
    }
    seen.insert(std::string(name));
    const std::size_t number = out.files.size();
    out.files.emplace_back(name);
    if (depth > 0) out.text += "#line 1 " + std::to_string(number) + "\n";
    std::size_t line_no = 0;
    std::string_view rest = *text;
    while (!rest.empty()) {
      const std::size_t end = rest.find('\n');
      const std::string_view line = rest.substr(0, end);
      rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
      ++line_no;
      const std::string_view target = include_target(line);
      if (target.empty()) {
        out.text.append(line);
        out.text += '\n';
        continue;
      }
      if (seen.find(target) == seen.end()) {
        if (Status s = expand(target, name, depth + 1); !s) return s;
      }
      // Back in this file: the next line is line_no + 1.
      out.text += "#line " + std::to_string(line_no + 1) + " " + std::to_string(number) + "\n";
    }
    return Ok{};
  }
};

GLenum gl_stage(ShaderStage stage) {
  switch (stage) {
    case ShaderStage::vertex: return GL_VERTEX_SHADER;
    case ShaderStage::fragment: return GL_FRAGMENT_SHADER;
    case ShaderStage::compute: return GL_COMPUTE_SHADER;
  }
  return GL_VERTEX_SHADER;
}

// A leading source-string number ("3:" or "3(") replaced by its file name; `first` gets the
// file of the first line that names one.
std::string map_log(const std::string& log, const std::vector<std::string>& files, std::string& first) {
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    std::size_t digits = 0;
    while (digits < line.size() && std::isdigit(static_cast<unsigned char>(line[digits])) != 0) ++digits;
    if (digits > 0 && digits < line.size() && (line[digits] == ':' || line[digits] == '(')) {
      const std::size_t n = std::stoul(line.substr(0, digits));
      if (n < files.size()) {
        if (first.empty()) first = files[n];
        line = files[n] + line.substr(digits);
      }
    }
    out += line + '\n';
  }
  return out;
}

std::string shader_log(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
  if (length > 0) glGetShaderInfoLog(shader, length, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

std::string program_log(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
  if (length > 0) glGetProgramInfoLog(program, length, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

Result<GlObject> compile(const ShaderFile& file, const ShaderSources& sources) {
  Result<ExpandedSource> source = expand_includes(file.name, sources);
  if (!source) return source.error();
  GlObject shader(GlObjectType::shader, glCreateShader(gl_stage(file.stage)));
  const char* text = source->text.c_str();
  glShaderSource(shader.get(), 1, &text, nullptr);
  glCompileShader(shader.get());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
  if (ok == GL_TRUE) return shader;
  std::string first;
  const std::string log = map_log(shader_log(shader.get()), source->files, first);
  return Error{first.empty() ? file.name : first, std::string(to_string(file.stage)),
               "GLSL compilation failed (" + file.name + "):\n" + log, ErrorKind::malformed};
}

}  // namespace

ShaderSources ShaderSources::embedded() {
  ShaderSources s;
  for (const EmbeddedFile& f : embedded_shader_files()) s.files_[std::string(f.name)] = f.text;
  return s;
}

void ShaderSources::add(std::string name, std::string text) {
  auto [it, inserted] = added_.insert_or_assign(std::move(name), std::move(text));
  files_[it->first] = it->second;
}

const std::string_view* ShaderSources::find(std::string_view name) const {
  auto it = files_.find(name);
  return it == files_.end() ? nullptr : &it->second;
}

std::string_view to_string(ShaderStage stage) {
  switch (stage) {
    case ShaderStage::vertex: return "vertex shader";
    case ShaderStage::fragment: return "fragment shader";
    case ShaderStage::compute: return "compute shader";
  }
  return "shader";
}

Result<ExpandedSource> expand_includes(std::string_view name, const ShaderSources& sources) {
  Expander e{sources, {}, {}};
  if (Status s = e.expand(name, "", 0); !s) return s.error();
  return std::move(e.out);
}

Result<ShaderProgram> build_program(std::span<const ShaderFile> files, const ShaderSources& sources) {
  std::vector<GlObject> shaders;
  std::string names;
  for (const ShaderFile& f : files) {
    Result<GlObject> shader = compile(f, sources);
    if (!shader) return shader.error();
    shaders.push_back(std::move(*shader));
    names += (names.empty() ? "" : " + ") + f.name;
  }
  GlObject program(GlObjectType::program, glCreateProgram());
  for (const GlObject& s : shaders) glAttachShader(program.get(), s.get());
  glLinkProgram(program.get());
  for (const GlObject& s : shaders) glDetachShader(program.get(), s.get());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    return Error{names, "link", "GLSL link failed:\n" + program_log(program.get()), ErrorKind::malformed};
  }
  return ShaderProgram(std::move(program));
}

}  // namespace probekit::render
