// Bytes of untrusted files: the one checked-range helper and the little-endian loads and stores
// that every binary reader and writer in probekit uses (the .probes file, the shard part file,
// GLB chunks, glTF buffer views, accessors and sparse blocks).
//
// Why a helper: cgltf and DirectXTex both shipped overflow bugs in hand-written length checks
// (`count - 1` with count 0, `offset + length` wrapping around). Here all arithmetic is done in
// 64 bits with explicit overflow tests, and the functions never form an out-of-range pointer.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <type_traits>

namespace probekit {

// True when the byte range [offset, offset + length) lies inside [0, size). Never overflows.
constexpr bool range_fits(std::uint64_t offset, std::uint64_t length, std::uint64_t size) {
  return offset <= size && length <= size - offset;
}

// a * b + c, or nullopt when the result does not fit in 64 bits.
constexpr std::optional<std::uint64_t> checked_mul_add(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  if (a != 0 && b > kMax / a) return std::nullopt;
  const std::uint64_t product = a * b;
  if (c > kMax - product) return std::nullopt;
  return product + c;
}

// Number of bytes that `count` elements of `element_size` bytes, `stride` bytes apart, span:
// stride * (count - 1) + element_size. Zero for count 0 (no bytes are read). nullopt on overflow.
constexpr std::optional<std::uint64_t> strided_extent(std::uint64_t count, std::uint64_t stride,
                                                      std::uint64_t element_size) {
  if (count == 0) return std::uint64_t{0};
  return checked_mul_add(count - 1, stride, element_size);
}

// The sub-span [offset, offset + length) of bytes, or nullopt when it does not fit.
inline std::optional<std::span<const std::uint8_t>> checked_subspan(std::span<const std::uint8_t> bytes,
                                                                    std::uint64_t offset, std::uint64_t length) {
  if (!range_fits(offset, length, bytes.size())) return std::nullopt;
  return bytes.subspan(static_cast<std::size_t>(offset), static_cast<std::size_t>(length));
}

// Little-endian loads and stores of unsigned integers (and float32 through its bits) at p, which
// must point at sizeof(T) valid bytes: check the range first. Byte by byte, so any alignment and
// any host byte order work; compilers turn these into one load or store on little-endian targets.
template <class T>
constexpr T load_le(const std::uint8_t* p) {
  static_assert(std::is_unsigned_v<T>);
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v = static_cast<T>(v | static_cast<T>(T{p[i]} << (8 * i)));
  return v;
}
template <class T>
constexpr void store_le(std::uint8_t* p, T v) {
  static_assert(std::is_unsigned_v<T>);
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline float load_le_f32(const std::uint8_t* p) { return std::bit_cast<float>(load_le<std::uint32_t>(p)); }
inline void store_le_f32(std::uint8_t* p, float v) { store_le(p, std::bit_cast<std::uint32_t>(v)); }

}  // namespace probekit
