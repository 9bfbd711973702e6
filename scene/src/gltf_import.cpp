// glTF 2.0 import, the orchestration: container (GLB or JSON), JSON parse with a depth limit,
// preflight checks, buffers prepared for tinygltf, tinygltf load, scene build. See
// gltf_import.h for the behaviour and gltf_preflight.h for why tinygltf is fenced in.
#include "probekit/scene/gltf_import.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <span>
#include <system_error>
#include <utility>
#include <vector>

#include "glb.h"
#include "gltf_load.h"
#include "gltf_preflight.h"
#include "json_util.h"
#include "meshopt_decode.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/scene/uri.h"
#include "scene_build.h"

namespace probekit::scene {
namespace {

using detail::Json;
using detail::JsonPath;

// Reads every buffer that tinygltf will ask its file callback for (in the order it asks) and
// checks every buffer's bytes against its byteLength, so that tinygltf's own checks cannot fail
// with a message that does not name the buffer.
//
// EXT_meshopt_compression fallback buffers are never read: tinygltf is served zeros of their
// byteLength under a placeholder name, which the compressed views are decoded into after the load
// (meshopt_decode.h).
//
// Data URIs are decoded here, and the buffer's URI in `doc` replaced by a short placeholder
// that tinygltf then asks the callback for like a file (embedded_buffers counts them). Left to
// tinygltf, a data URI was copied five times over (its JSON tree, the buffer's uri, a substring,
// the decoded string, the data): 8 bytes of memory for every byte of the file. Here the URI
// text is dropped from the tree as soon as it is decoded.
Status prepare_buffers(Json& doc, const std::string& file, const ResourceReader& resources,
                       const ImportOptions& options, bool is_glb, ImportReport& report, detail::TinyGltfInput& input,
                       std::size_t& embedded_buffers) {
  embedded_buffers = 0;
  Json* buffers = doc.is_object() && doc.contains("buffers") ? &doc["buffers"] : nullptr;
  if (buffers == nullptr) return Ok{};
  for (std::size_t i = 0; i < buffers->size(); ++i) {
    Json& b = (*buffers)[i];
    const std::string element = "buffers[" + std::to_string(i) + "]";
    const auto length = b["byteLength"].get<std::uint64_t>();
    if (detail::is_meshopt_fallback_buffer(doc, i, is_glb)) {
      // Never read: the compressed views decode into these zeros (counted by the preflight).
      input.callback_buffers.emplace_back(static_cast<std::size_t>(length), std::uint8_t{0});
      b["uri"] = "probekit-fallback-buffer-" + std::to_string(i) + ".bin";
      ++embedded_buffers;
      continue;
    }
    const Json* uri_value = detail::find_member(b, "uri");
    if (uri_value == nullptr) continue;  // the GLB BIN chunk, checked by the preflight
    const std::string& uri = uri_value->get_ref<const std::string&>();
    if (is_data_uri(uri)) {
      if (length > options.max_data_uri_bytes) {
        return Error{file, element,
                     "byteLength " + std::to_string(length) + " is over the limit of " +
                         std::to_string(options.max_data_uri_bytes) + " bytes for a data URI",
                     ErrorKind::limit};
      }
      auto size = data_uri_payload_size(uri);
      if (!size) return Error{file, element + ".uri", "invalid data URI: " + size.error().message};
      if (*size != length) {
        return Error{
            file, element + ".uri",
            "the data URI holds " + std::to_string(*size) + " bytes but byteLength is " + std::to_string(length)};
      }
      auto data = decode_data_uri(uri);
      if (!data) return Error{file, element + ".uri", "invalid data URI: " + data.error().message};
      input.callback_buffers.push_back(std::move(data->bytes));
      b["uri"] = "probekit-embedded-buffer-" + std::to_string(i) + ".bin";
      ++embedded_buffers;
      continue;
    }
    auto path = relative_uri_to_path(uri, options.allow_paths_outside_folder);
    if (!path) return Error{file, element + ".uri", path.error().message, path.error().kind};
    auto bytes = resources(*path);
    if (!bytes)
      return Error{file, element + ".uri", "cannot read '" + *path + "': " + bytes.error().message, bytes.error().kind};
    if (bytes->size() < length) {
      return Error{file, element,
                   "'" + *path + "' is " + std::to_string(bytes->size()) + " bytes, shorter than byteLength " +
                       std::to_string(length) + " (truncated?)"};
    }
    if (bytes->size() > length) {
      const std::string message = "'" + *path + "' is " + std::to_string(bytes->size()) +
                                  " bytes, longer than byteLength " + std::to_string(length);
      if (options.strict) return Error{file, element, message};
      report.warn(element, message + "; the rest is ignored (lenient mode)");
      bytes->resize(static_cast<std::size_t>(length));
    }
    input.callback_buffers.push_back(std::move(*bytes));
  }
  return Ok{};
}

// A GLB with only the JSON chunk and, when present and non-empty, the BIN chunk: the layout
// tinygltf reads (it would take an unknown second chunk for BIN).
std::vector<std::uint8_t> rebuild_glb(const detail::GlbChunks& chunks) {
  auto put32 = [](std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  };
  const bool bin = chunks.bin && chunks.bin->size() >= 4;
  const std::size_t total = 12 + 8 + chunks.json.size() + (bin ? 8 + chunks.bin->size() : 0);
  std::vector<std::uint8_t> out;
  out.reserve(total);
  put32(out, detail::kGlbMagic);
  put32(out, 2);
  put32(out, static_cast<std::uint32_t>(total));
  put32(out, static_cast<std::uint32_t>(chunks.json.size()));
  put32(out, detail::kGlbChunkJson);
  out.insert(out.end(), chunks.json.begin(), chunks.json.end());
  if (bin) {
    put32(out, static_cast<std::uint32_t>(chunks.bin->size()));
    put32(out, detail::kGlbChunkBin);
    out.insert(out.end(), chunks.bin->begin(), chunks.bin->end());
  }
  return out;
}

// tinygltf 2.7 refuses a primitive whose indices accessor has no bufferView, which is how a
// KHR_draco_mesh_compression primitive declares its indices (the triangles are in the Draco
// mesh). Such "indices" are taken out of the JSON that tinygltf reads, and put back for the
// scene build, which reads them from the JSON (scene_build.cpp). Returns what was taken out.
std::vector<std::pair<Json*, Json>> hide_draco_indices(Json& doc) {
  std::vector<std::pair<Json*, Json>> hidden;
  Json* meshes = doc.contains("meshes") ? &doc["meshes"] : nullptr;
  if (meshes == nullptr) return hidden;
  for (Json& mesh : *meshes) {
    for (Json& prim : mesh["primitives"]) {
      const Json* ext = detail::find_member(prim, "extensions");
      if (ext == nullptr || detail::find_member(*ext, "KHR_draco_mesh_compression") == nullptr) continue;
      if (!prim.contains("indices")) continue;
      hidden.emplace_back(&prim, std::move(prim["indices"]));
      prim.erase("indices");
    }
  }
  return hidden;
}

Result<Scene> import_checked(std::span<const std::uint8_t> bytes, const std::string& name,
                             const ResourceReader& resources, const ImportOptions& options) {
  if (bytes.size() > options.max_file_bytes) {
    return Error{name,
                 {},
                 "file is " + std::to_string(bytes.size()) + " bytes, over the limit of " +
                     std::to_string(options.max_file_bytes),
                 ErrorKind::limit};
  }
  if (bytes.empty()) return Error{name, {}, "file is empty"};
  Scene scene;
  scene.source = name;

  // Container.
  detail::TinyGltfInput input;
  std::span<const std::uint8_t> json_text = bytes;
  std::optional<detail::GlbChunks> glb;
  std::vector<std::uint8_t> rebuilt;
  if (detail::is_glb(bytes)) {
    auto chunks = detail::parse_glb(bytes, name);
    if (!chunks) return chunks.error();
    glb = *chunks;
    json_text = glb->json;
    input.binary = true;
    if (glb->tinygltf_layout) {
      input.bytes = bytes;
    } else {
      rebuilt = rebuild_glb(*glb);
      input.bytes = rebuilt;
    }
  } else {
    input.bytes = bytes;
  }

  // JSON and the checks tinygltf does not make.
  const JsonPath root{&name, {}};
  // Duplicate keys are left to nlohmann's rule (the last counts), as tinygltf reads them.
  auto doc = detail::parse_json(json_text, root, /*allow_duplicate_keys=*/true);
  if (!doc) {
    if (!glb && !bytes.empty() && bytes[0] != '{' && bytes[0] != ' ' && bytes[0] != '\n' && bytes[0] != '\r' &&
        bytes[0] != '\t' && bytes[0] != 0xEF) {
      return Error{name, {}, "neither a GLB file nor glTF JSON (" + doc.error().message + ")"};
    }
    return doc.error();
  }
  detail::PreflightContext context;
  context.file = &name;
  context.strict = options.strict;
  context.is_glb = glb.has_value();
  if (glb && glb->bin) context.glb_bin_size = glb->bin->size();
  context.report = &scene.report;
  context.max_data_uri_bytes = options.max_data_uri_bytes;
  context.max_decompressed_bytes = options.max_decompressed_bytes;
  if (auto s = detail::preflight_gltf(*doc, context); !s) return s.error();
  std::size_t embedded_buffers = 0;
  if (auto s = prepare_buffers(*doc, name, resources, options, glb.has_value(), scene.report, input, embedded_buffers);
      !s) {
    return s.error();
  }
  // Data-URI images go past tinygltf as placeholder file names (with TINYGLTF_NO_EXTERNAL_IMAGE it
  // only records those) and are put back into the model afterwards, where the scene build
  // decodes them once; tinygltf would have copied each four times over.
  std::vector<std::pair<std::size_t, std::string>> embedded_images;
  if (Json* images = doc->contains("images") ? &(*doc)["images"] : nullptr) {
    for (std::size_t i = 0; i < images->size(); ++i) {
      Json* uri = (*images)[i].contains("uri") ? &(*images)[i]["uri"] : nullptr;
      if (uri == nullptr || !is_data_uri(uri->get_ref<const std::string&>())) continue;
      embedded_images.emplace_back(i, std::move(uri->get_ref<std::string&>()));
      *uri = "probekit-embedded-image-" + std::to_string(i);
    }
  }
  auto hidden_indices = hide_draco_indices(*doc);
  // tinygltf reads the JSON without the data URIs (and without the Draco primitives' indices).
  std::vector<std::uint8_t> rewritten;
  if (embedded_buffers > 0 || !embedded_images.empty() || !hidden_indices.empty()) {
    std::string text = doc->dump();
    if (glb) {
      while (text.size() % 4 != 0) text += ' ';
      detail::GlbChunks chunks = *glb;
      chunks.json = {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
      rewritten = rebuild_glb(chunks);
    } else {
      rewritten.assign(text.begin(), text.end());
    }
    input.bytes = rewritten;
  }
  for (auto& [prim, indices] : hidden_indices) (*prim)["indices"] = std::move(indices);

  // tinygltf, then our checks of what it loaded.
  auto model = detail::load_with_tinygltf(input, name);
  if (!model) return model.error();
  if (model->buffers.size() != (doc->contains("buffers") ? (*doc)["buffers"].size() : 0)) {
    return Error{name, "buffers", "tinygltf loaded a different number of buffers than the file lists"};
  }
  for (auto& [index, uri] : embedded_images) {
    if (index >= model->images.size()) {
      return Error{name, "images", "tinygltf loaded fewer images than the file lists"};
    }
    model->images[index].uri = std::move(uri);
  }
  for (std::size_t i = 0; i < model->buffers.size(); ++i) {
    const auto length = (*doc)["buffers"][i]["byteLength"].get<std::uint64_t>();
    if (model->buffers[i].data.size() != length) {
      return Error{name, "buffers[" + std::to_string(i) + "]",
                   "loaded " + std::to_string(model->buffers[i].data.size()) + " bytes, byteLength says " +
                       std::to_string(length)};
    }
  }
  if (auto s = detail::decode_meshopt_views(*doc, *model, name); !s) return s.error();
  detail::BuildContext build;
  build.doc = &*doc;
  build.model = &*model;
  build.options = &options;
  build.resources = &resources;
  build.file = &name;
  if (auto s = detail::build_scene(build, scene); !s) return s.error();
  return scene;
}

}  // namespace

bool is_unsupported(const Error& error) { return error.kind == ErrorKind::unsupported; }

ResourceReader folder_resource_reader(const std::filesystem::path& folder, std::uint64_t max_bytes,
                                      bool allow_outside_folder) {
  return
      [folder, max_bytes, allow_outside_folder](const std::string& relative_path) -> Result<std::vector<std::uint8_t>> {
        std::filesystem::path path = folder / std::filesystem::path(relative_path);
        std::error_code ec;
        const auto status = std::filesystem::status(path, ec);
        if (ec || !std::filesystem::exists(status)) return Error{path.string(), {}, "no such file", ErrorKind::io};
        if (!std::filesystem::is_regular_file(status))
          return Error{path.string(), {}, "not a regular file", ErrorKind::io};
        if (!allow_outside_folder) {
          // The URI was already refused if it climbs out textually; a symbolic link inside the folder
          // can still lead out of it. Both sides are resolved, so a folder that is itself reached
          // through links (a symlinked checkout, /tmp on macOS) keeps working: what counts is where
          // the file lies against where the folder lies. The resolved path is the one read.
          const std::filesystem::path base = std::filesystem::canonical(folder.empty() ? "." : folder, ec);
          if (ec)
            return Error{folder.string(), {}, "cannot resolve the glTF file's folder: " + ec.message(), ErrorKind::io};
          const std::filesystem::path target = std::filesystem::canonical(path, ec);
          if (ec) return Error{path.string(), {}, "cannot resolve the path: " + ec.message(), ErrorKind::io};
          const auto [b, t] = std::mismatch(base.begin(), base.end(), target.begin(), target.end());
          if (b != base.end()) {
            return Error{path.string(),
                         {},
                         "leads through a symbolic link to '" + target.string() +
                             "', outside the glTF file's folder '" + base.string() + "'",
                         ErrorKind::malformed};
          }
          path = target;
        }
        const auto size = std::filesystem::file_size(path, ec);
        if (ec) return Error{path.string(), {}, "cannot get the file size: " + ec.message(), ErrorKind::io};
        if (size > max_bytes) {
          return Error{path.string(),
                       {},
                       "file is " + std::to_string(size) + " bytes, over the limit of " + std::to_string(max_bytes),
                       ErrorKind::limit};
        }
        auto bytes = read_file(path, static_cast<std::size_t>(max_bytes));
        if (!bytes) return Error{path.string(), {}, bytes.error().message, bytes.error().kind};
        return bytes;
      };
}

ResourceReader no_resource_reader() {
  return [](const std::string&) -> Result<std::vector<std::uint8_t>> {
    return Error{{},
                 {},
                 "no external files are available (the scene was given as bytes without a resource reader)",
                 ErrorKind::invalid_argument};
  };
}

Result<Scene> import_gltf_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const ResourceReader& resources, const ImportOptions& options) {
  try {
    return import_checked(bytes, name, resources, options);
  } catch (const std::bad_alloc&) {
    return Error{name, {}, "out of memory while importing", ErrorKind::out_of_memory};
  } catch (const std::exception& e) {
    return Error{name, {}, std::string("import failed: ") + e.what(), ErrorKind::internal};
  }
}

Result<Scene> import_gltf(const std::filesystem::path& path, const ImportOptions& options) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return Error{name, {}, "no such file", ErrorKind::io};
  if (std::filesystem::is_directory(status)) return Error{name, {}, "is a folder, not a glTF file", ErrorKind::io};
  if (!std::filesystem::is_regular_file(status)) return Error{name, {}, "not a regular file", ErrorKind::io};
  // A binary glTF starts with its magic, a .gltf with a JSON object: anything else is refused
  // from its first bytes, before a large wrong file is read whole.
  const auto check = [&](std::span<const std::uint8_t> head, std::uint64_t) -> Status {
    if (head.size() >= 4 && std::memcmp(head.data(), "glTF", 4) == 0) return Ok{};
    std::size_t i = head.size() >= 3 && head[0] == 0xEF && head[1] == 0xBB && head[2] == 0xBF ? 3 : 0;  // BOM
    while (i < head.size() && std::isspace(head[i]) != 0) ++i;
    if (i == head.size() || head[i] == '{') return Ok{};
    return Error{name, {}, "not a glTF file (neither a JSON object nor a binary glTF container)"};
  };
  auto bytes = read_file_checked(path, static_cast<std::size_t>(options.max_file_bytes), 64, check);
  if (!bytes) return Error{name, {}, bytes.error().message, bytes.error().kind};
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  return import_gltf_from_memory(
      *bytes, name, folder_resource_reader(folder, options.max_file_bytes, options.allow_paths_outside_folder),
      options);
}

}  // namespace probekit::scene
