// Checked accessor reads (glTF 2.0 sections 3.6.2 and 3.6.2.3: strides, sparse accessors,
// normalized integers); see accessor_read.h.
#include "accessor_read.h"

#include <algorithm>
#include <cstring>
#include <optional>
#include <span>

#include "probekit/runtime/core/bytes.h"

namespace probekit::scene::detail {
namespace {

std::size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

const char* component_name(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
    default: return "an unknown component type";
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;  // matrices: never read as attributes
  }
}

const char* type_name(int components) {
  switch (components) {
    case 1: return "SCALAR";
    case 2: return "VEC2";
    case 3: return "VEC3";
    case 4: return "VEC4";
    default: return "a matrix type";
  }
}

// One component at p as float.
float decode_component(const std::uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? static_cast<float>(*p) / 255.0f : static_cast<float>(*p);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(static_cast<float>(v) / 127.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? static_cast<float>(v) / 65535.0f : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(static_cast<float>(v) / 32767.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return static_cast<float>(v);
    }
    default: return 0.0f;
  }
}

std::uint32_t decode_index(const std::uint8_t* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// The bytes of buffer view `view_index`, checked against its buffer's real size.
Result<std::span<const std::uint8_t>> view_bytes(const AccessorContext& ctx, int view_index, const std::string& element,
                                                 int accessor_index) {
  const tinygltf::Model& m = *ctx.model;
  if (view_index < 0 || static_cast<std::size_t>(view_index) >= m.bufferViews.size()) {
    return Error{*ctx.file, element, "accessor " + std::to_string(accessor_index) + " refers to a missing bufferView"};
  }
  const tinygltf::BufferView& view = m.bufferViews[static_cast<std::size_t>(view_index)];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= m.buffers.size()) {
    return Error{*ctx.file, element, "bufferView " + std::to_string(view_index) + " refers to a missing buffer"};
  }
  const auto& data = m.buffers[static_cast<std::size_t>(view.buffer)].data;
  auto bytes = checked_subspan(data, view.byteOffset, view.byteLength);
  if (!bytes) {
    return Error{
        *ctx.file, element,
        "bufferView " + std::to_string(view_index) + " runs past the end of buffer " + std::to_string(view.buffer)};
  }
  return *bytes;
}

// Where each element of a strided block starts, after checking the whole block fits.
struct Strided {
  std::span<const std::uint8_t> bytes;
  std::size_t stride = 0;
};

Result<Strided> strided_block(const AccessorContext& ctx, int view_index, std::uint64_t offset, std::uint64_t count,
                              std::size_t element_size, bool use_view_stride, const std::string& element,
                              int accessor_index, const char* what) {
  auto view = view_bytes(ctx, view_index, element, accessor_index);
  if (!view) return view.error();
  const tinygltf::BufferView& bv = ctx.model->bufferViews[static_cast<std::size_t>(view_index)];
  const std::size_t stride = (use_view_stride && bv.byteStride != 0) ? bv.byteStride : element_size;
  if (stride < element_size) {
    return Error{*ctx.file, element,
                 "accessor " + std::to_string(accessor_index) + ": bufferView " + std::to_string(view_index) +
                     " has byteStride " + std::to_string(stride) + ", smaller than one element (" +
                     std::to_string(element_size) + " bytes)"};
  }
  const auto extent = strided_extent(count, stride, element_size);
  if (!extent || !range_fits(offset, *extent, view->size())) {
    return Error{*ctx.file, element,
                 "accessor " + std::to_string(accessor_index) + std::string(what) +
                     " reads past the end of bufferView " + std::to_string(view_index)};
  }
  return Strided{view->subspan(static_cast<std::size_t>(offset)), stride};
}

// Reads the raw elements (count * element_size bytes, tightly packed) of an accessor with its
// sparse substitutions applied.
Status gather(const AccessorContext& ctx, int index, std::size_t element_size, const std::string& element,
              std::vector<std::uint8_t>& packed) {
  const tinygltf::Accessor& a = ctx.model->accessors[static_cast<std::size_t>(index)];
  const std::uint64_t count = a.count;
  // An accessor with a buffer view is bounded by the bytes it reads (checked first, so a forged
  // count fails before anything is allocated); one without (all zeros plus sparse values) by a
  // fixed limit.
  constexpr std::uint64_t kMaxZeroAccessorBytes = std::uint64_t{1} << 30;
  std::optional<Strided> block;
  if (a.bufferView >= 0) {
    auto b = strided_block(ctx, a.bufferView, a.byteOffset, count, element_size, true, element, index, "");
    if (!b) return b.error();
    block = *b;
  }
  const auto total = checked_mul_add(count, element_size, 0);
  if (!total || (!block && *total > kMaxZeroAccessorBytes)) {
    return Error{*ctx.file, element,
                 "accessor " + std::to_string(index) + " without a bufferView is too large (" + std::to_string(count) +
                     " elements)",
                 ErrorKind::limit};
  }
  packed.assign(static_cast<std::size_t>(*total), 0);
  if (block) {
    for (std::size_t i = 0; i < count; ++i) {
      std::memcpy(packed.data() + i * element_size, block->bytes.data() + i * block->stride, element_size);
    }
  }
  if (!a.sparse.isSparse) return Ok{};

  const std::uint64_t sparse_count = static_cast<std::uint64_t>(std::max(a.sparse.count, 0));
  const int index_type = a.sparse.indices.componentType;
  const std::size_t index_size = component_size(index_type);
  if (index_size == 0 || index_type == TINYGLTF_COMPONENT_TYPE_BYTE || index_type == TINYGLTF_COMPONENT_TYPE_SHORT) {
    return Error{*ctx.file, element,
                 "accessor " + std::to_string(index) + ": sparse indices have an invalid component type"};
  }
  auto indices = strided_block(ctx, a.sparse.indices.bufferView,
                               static_cast<std::uint64_t>(std::max(a.sparse.indices.byteOffset, 0)), sparse_count,
                               index_size, false, element, index, " (sparse indices)");
  if (!indices) return indices.error();
  auto values = strided_block(ctx, a.sparse.values.bufferView,
                              static_cast<std::uint64_t>(std::max(a.sparse.values.byteOffset, 0)), sparse_count,
                              element_size, false, element, index, " (sparse values)");
  if (!values) return values.error();
  std::uint64_t previous = 0;
  for (std::size_t k = 0; k < sparse_count; ++k) {
    const std::uint32_t target = decode_index(indices->bytes.data() + k * index_size, index_type);
    if (target >= count || (k > 0 && target <= previous)) {
      return Error{*ctx.file, element,
                   "accessor " + std::to_string(index) + ": sparse index " + std::to_string(target) + " at position " +
                       std::to_string(k) + (target >= count ? " is out of range" : " is not increasing")};
    }
    previous = target;
    std::memcpy(packed.data() + target * element_size, values->bytes.data() + k * element_size, element_size);
  }
  return Ok{};
}

}  // namespace

std::size_t accessor_count(const AccessorContext& context, int index) {
  return context.model->accessors[static_cast<std::size_t>(index)].count;
}

Status read_accessor_floats(const AccessorContext& context, int index, int components,
                            std::initializer_list<int> allowed_component_types, const std::string& element,
                            std::vector<float>& out) {
  const tinygltf::Model& m = *context.model;
  if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size()) {
    return Error{*context.file, element, "refers to a missing accessor " + std::to_string(index)};
  }
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  if (type_components(a.type) != components) {
    return Error{*context.file, element, "accessor " + std::to_string(index) + " must be " + type_name(components)};
  }
  if (std::find(allowed_component_types.begin(), allowed_component_types.end(), a.componentType) ==
      allowed_component_types.end()) {
    return Error{*context.file, element,
                 "accessor " + std::to_string(index) + " has component type " + component_name(a.componentType) +
                     ", which is not allowed here"};
  }
  const std::size_t csize = component_size(a.componentType);
  const std::size_t element_size = csize * static_cast<std::size_t>(components);
  std::vector<std::uint8_t> packed;
  if (auto s = gather(context, index, element_size, element, packed); !s) return s;
  const std::size_t values = a.count * static_cast<std::size_t>(components);
  out.resize(values);
  // FLOAT and UNSIGNED_INT are never normalized (the preflight rejects or ignores the flag).
  const bool normalized = a.normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT &&
                          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
    std::memcpy(out.data(), packed.data(), values * 4);
  } else {
    for (std::size_t i = 0; i < values; ++i)
      out[i] = decode_component(packed.data() + i * csize, a.componentType, normalized);
  }
  return Ok{};
}

Status read_accessor_indices(const AccessorContext& context, int index, const std::string& element,
                             std::vector<std::uint32_t>& out) {
  const tinygltf::Model& m = *context.model;
  if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size()) {
    return Error{*context.file, element, "refers to a missing accessor " + std::to_string(index)};
  }
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  if (a.type != TINYGLTF_TYPE_SCALAR) {
    return Error{*context.file, element, "accessor " + std::to_string(index) + " must be SCALAR"};
  }
  const int type = a.componentType;
  if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    return Error{*context.file, element,
                 "accessor " + std::to_string(index) + " has component type " + component_name(type) +
                     "; indices must be unsigned integers"};
  }
  const std::size_t size = component_size(type);
  std::vector<std::uint8_t> packed;
  if (auto s = gather(context, index, size, element, packed); !s) return s;
  out.resize(a.count);
  for (std::size_t i = 0; i < a.count; ++i) out[i] = decode_index(packed.data() + i * size, type);
  return Ok{};
}

}  // namespace probekit::scene::detail
