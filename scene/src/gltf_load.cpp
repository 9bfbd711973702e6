// tinygltf with the importer's own callbacks: file access served from bytes prepared in
// advance, images kept encoded. See gltf_load.h.
#include "gltf_load.h"

#include <limits>
#include <new>

namespace probekit::scene::detail {
namespace {

struct CallbackState {
  TinyGltfInput* input = nullptr;
  std::size_t next = 0;  // next entry of input->callback_buffers to serve
};

bool file_exists(const std::string&, void*) { return true; }

std::string expand_file_path(const std::string& path, void*) { return path; }

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string&, void* user) {
  auto* state = static_cast<CallbackState*>(user);
  if (state->next >= state->input->callback_buffers.size()) {
    // Cannot happen when the preflight counted the same buffers tinygltf reads.
    if (err != nullptr) *err = "internal error: tinygltf asked for more external buffers than were prepared";
    return false;
  }
  *out = std::move(state->input->callback_buffers[state->next++]);
  return true;
}

bool write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err != nullptr) *err = "writing is disabled";
  return false;
}

// Keeps the encoded bytes of data-URI images; images in buffer views are fetched later from the
// checked buffer view (their pointer is not even read here).
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->bufferView >= 0) return true;
  if (bytes != nullptr && size > 0) image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

std::string first_line(const std::string& text) {
  std::string out = text.substr(0, text.find('\n'));
  return out.size() > 300 ? out.substr(0, 300) + "..." : out;
}

}  // namespace

Result<tinygltf::Model> load_with_tinygltf(TinyGltfInput& input, const std::string& file) {
  if (input.bytes.size() > std::numeric_limits<unsigned int>::max()) {
    return Error{file, {}, "file is too large for tinygltf (4 GiB or more)", ErrorKind::limit};
  }
  CallbackState state{&input, 0};
  try {
    tinygltf::TinyGLTF loader;
    tinygltf::FsCallbacks fs{};
    fs.FileExists = &file_exists;
    fs.ExpandFilePath = &expand_file_path;
    fs.ReadWholeFile = &read_whole_file;
    fs.WriteWholeFile = &write_whole_file;
    fs.user_data = &state;
    loader.SetFsCallbacks(fs);
    loader.SetImageLoader(&keep_encoded_image, nullptr);
    tinygltf::Model model;
    std::string err;
    std::string warn;
    const auto size = static_cast<unsigned int>(input.bytes.size());
    const bool ok =
        input.binary
            ? loader.LoadBinaryFromMemory(&model, &err, &warn, input.bytes.data(), size, "", tinygltf::REQUIRE_VERSION)
            : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(input.bytes.data()), size,
                                         "", tinygltf::REQUIRE_VERSION);
    if (!ok) return Error{file, {}, "tinygltf could not load the file: " + first_line(err)};
    return model;
  } catch (const std::bad_alloc&) {
    return Error{file, {}, "out of memory while loading the file", ErrorKind::out_of_memory};
  } catch (const std::exception& e) {
    return Error{file, {}, std::string("tinygltf failed: ") + e.what()};
  }
}

}  // namespace probekit::scene::detail
