// The SH coefficients JSON format (sh_json.h), through nlohmann-json.
#include "probekit/io/sh_json.h"

#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "probekit/io/json_parse.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::io {
namespace {

using nlohmann::json;

constexpr const char* kConvention =
    "radiance SH c_i = integral L(w) Y_i(w) dw, real orthonormal basis with the Condon-Shortley phase, "
    "index i = l(l+1)+m, L2 (9 coefficients per channel), directions in the glTF frame (+Y up, right-handed); "
    "sh_radiance_rgb lists the 9 coefficients in index order, each as [R, G, B]";

json source_to_json(const ShSourceInfo& s) {
  json j;
  j["file"] = s.file;
  j["format"] = s.format;
  j["layout"] = s.layout;
  j["source_layout"] = s.source_layout;
  j["width"] = s.width;
  j["height"] = s.height;
  if (s.face_size > 0) j["face_size"] = s.face_size;
  j["nan_channel_values"] = s.nan_channel_values;
  j["inf_channel_values"] = s.inf_channel_values;
  j["negative_channel_values"] = s.negative_channel_values;
  j["max_channel_value"] = s.max_channel_value;
  return j;
}

// Optional fields of the image object: present ones must have the right type.
template <class T>
bool read_optional(const json& object, const char* key, T& out) {
  const auto it = object.find(key);
  if (it == object.end()) return true;
  try {
    out = it->get<T>();
    return true;
  } catch (const json::exception&) {
    return false;
  }
}

}  // namespace

RadianceSh ShDocument::to_radiance_sh() const {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i)
      sh.at(c, i) = static_cast<float>(coefficients[static_cast<std::size_t>(c * 9 + i)]);
  }
  return sh;
}

std::string sh_document_to_json(const ShDocument& document) {
  // Written by hand so that the magic comes first and each coefficient is one line, as people
  // read and diff these files; nlohmann serialises every value (escaping, shortest round-trip
  // numbers).
  std::string out = "{\n";
  out += "  \"format\": " + json(kShJsonFormat).dump() + ",\n";
  out += "  \"version\": " + json(kShJsonVersion).dump() + ",\n";
  out += "  \"convention\": " + json(kConvention).dump() + ",\n";
  out += "  \"window\": " + json(document.window).dump() + ",\n";
  out += "  \"sh_radiance_rgb\": [\n";
  for (std::size_t i = 0; i < kShCoeffCount; ++i) {
    out += "    " +
           json::array({document.coefficients[i], document.coefficients[9 + i], document.coefficients[18 + i]}).dump();
    out += i + 1 < kShCoeffCount ? ",\n" : "\n";
  }
  out += "  ]";
  if (document.source) {
    std::string image = source_to_json(*document.source).dump(2, ' ', false, json::error_handler_t::replace);
    // Indent the nested object by one level.
    std::string indented;
    for (const char c : image) {
      indented += c;
      if (c == '\n') indented += "  ";
    }
    out += ",\n  \"image\": " + indented;
  }
  out += "\n}\n";
  return out;
}

Result<ShDocument> parse_sh_document(std::string_view text, const std::string& name) {
  json j;
  try {
    j = parse_json_unique_keys(text);
  } catch (const DuplicateJsonKey& e) {
    return Error{name, e.element(), e.what()};
  } catch (const json::exception& e) {
    return Error{name, "", std::string("not valid JSON: ") + e.what()};
  }
  if (!j.is_object()) return Error{name, "", "expected a JSON object"};
  if (const auto it = j.find("format"); it != j.end()) {
    if (!it->is_string() || it->get<std::string>() != kShJsonFormat) {
      return Error{name, "format", std::string("not a probekit SH file (format must be \"") + kShJsonFormat + "\")"};
    }
    const auto version = j.find("version");
    if (version == j.end() || !version->is_number_integer()) return Error{name, "version", "missing or not an integer"};
    if (version->get<long long>() < 1 || version->get<long long>() > kShJsonVersion) {
      return Error{name, "version", "unsupported version " + version->dump() + " (this build reads version 1)",
                   ErrorKind::unsupported};
    }
  }
  const auto coefficients = j.find("sh_radiance_rgb");
  if (coefficients == j.end()) return Error{name, "sh_radiance_rgb", "missing (expected 9 entries of [R, G, B])"};
  if (!coefficients->is_array() || coefficients->size() != kShCoeffCount) {
    return Error{name, "sh_radiance_rgb", "expected an array of 9 entries of [R, G, B]"};
  }
  ShDocument doc;
  for (std::size_t i = 0; i < kShCoeffCount; ++i) {
    const json& entry = (*coefficients)[i];
    const std::string element = "sh_radiance_rgb[" + std::to_string(i) + "]";
    if (!entry.is_array() || entry.size() != 3) return Error{name, element, "expected [R, G, B]"};
    for (std::size_t c = 0; c < 3; ++c) {
      if (!entry[c].is_number()) return Error{name, element, "not a number"};
      const double v = entry[c].get<double>();
      if (!std::isfinite(v) || std::abs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
        return Error{name, element, "not a finite float value"};
      }
      doc.coefficients[c * 9 + i] = v;
    }
  }
  if (const auto window = j.find("window"); window != j.end()) {
    if (!window->is_string()) return Error{name, "window", "not a string"};
    doc.window = window->get<std::string>();
  }
  if (const auto image = j.find("image"); image != j.end() && image->is_string()) {
    // The oracle files name their image with a plain path.
    ShSourceInfo s;
    s.file = image->get<std::string>();
    doc.source = s;
  } else if (image != j.end()) {
    if (!image->is_object()) return Error{name, "image", "neither an object nor a file name"};
    ShSourceInfo s;
    const bool ok = read_optional(*image, "file", s.file) && read_optional(*image, "format", s.format) &&
                    read_optional(*image, "layout", s.layout) &&
                    read_optional(*image, "source_layout", s.source_layout) &&
                    read_optional(*image, "width", s.width) && read_optional(*image, "height", s.height) &&
                    read_optional(*image, "face_size", s.face_size) &&
                    read_optional(*image, "nan_channel_values", s.nan_channel_values) &&
                    read_optional(*image, "inf_channel_values", s.inf_channel_values) &&
                    read_optional(*image, "negative_channel_values", s.negative_channel_values) &&
                    read_optional(*image, "max_channel_value", s.max_channel_value);
    if (!ok) return Error{name, "image", "a field has the wrong type"};
    doc.source = s;
  }
  return doc;
}

Result<ShDocument> read_sh_document(const std::filesystem::path& path) {
  Result<std::vector<std::uint8_t>> bytes = read_file(path, std::size_t{16} << 20);
  if (!bytes.ok()) return bytes.error();
  const std::string_view text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  return parse_sh_document(text, path.string());
}

Status write_sh_document(const std::filesystem::path& path, const ShDocument& document) {
  const std::string text = sh_document_to_json(document);
  return write_file_atomic(path, std::string_view(text));
}

}  // namespace probekit::io
