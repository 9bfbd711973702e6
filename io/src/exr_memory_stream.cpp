// The OpenEXR memory streams of exr_memory_stream.h.
#include "exr_memory_stream.h"

#include <cstring>
#include <limits>

#include <Iex.h>

namespace probekit::io::detail {

ExrMemoryIStream::ExrMemoryIStream(std::span<const std::uint8_t> bytes, const std::string& name)
    : Imf::IStream(name.c_str()), bytes_(bytes) {}

bool ExrMemoryIStream::read(char c[], int n) {
  if (n < 0) throw Iex::InputExc("negative read size");
  const auto count = static_cast<std::size_t>(n);
  if (pos_ > bytes_.size() || count > bytes_.size() - pos_) throw Iex::InputExc("unexpected end of file");
  if (count > 0) std::memcpy(c, bytes_.data() + pos_, count);
  pos_ += count;
  return pos_ < bytes_.size();
}

std::uint64_t ExrMemoryIStream::tellg() { return pos_; }

void ExrMemoryIStream::seekg(std::uint64_t pos) {
  pos_ = pos > std::numeric_limits<std::size_t>::max() ? std::numeric_limits<std::size_t>::max()
                                                       : static_cast<std::size_t>(pos);
}

ExrMemoryOStream::ExrMemoryOStream() : Imf::OStream("<memory>") {}

void ExrMemoryOStream::write(const char c[], int n) {
  if (n <= 0) return;
  const auto count = static_cast<std::size_t>(n);
  if (bytes_.size() < pos_ + count) bytes_.resize(pos_ + count);
  std::memcpy(bytes_.data() + pos_, c, count);
  pos_ += count;
}

std::uint64_t ExrMemoryOStream::tellp() { return pos_; }

void ExrMemoryOStream::seekp(std::uint64_t pos) { pos_ = static_cast<std::size_t>(pos); }

}  // namespace probekit::io::detail
