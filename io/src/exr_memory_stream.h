// OpenEXR streams over memory: every OpenEXR reader and writer in io works on byte buffers so
// that they can be fuzzed and truncation-tested; files are read and written around them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <ImfIO.h>

namespace probekit::io::detail {

// Imf::IStream over a caller's buffer, which must outlive the stream. Reads past the end throw
// Iex::InputExc, as OpenEXR's own streams do, and OpenEXR turns that into its "unexpected end of
// file" errors.
class ExrMemoryIStream final : public Imf::IStream {
 public:
  ExrMemoryIStream(std::span<const std::uint8_t> bytes, const std::string& name);

  bool read(char c[], int n) override;
  std::uint64_t tellg() override;
  // Seeking past the end is allowed (the next read fails), as with a file.
  void seekg(std::uint64_t pos) override;

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

// Imf::OStream into a growing byte vector. OpenEXR seeks back to fill in the offset tables when
// a file is closed, so writes may land inside what was already written.
class ExrMemoryOStream final : public Imf::OStream {
 public:
  ExrMemoryOStream();

  void write(const char c[], int n) override;
  std::uint64_t tellp() override;
  void seekp(std::uint64_t pos) override;

  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

}  // namespace probekit::io::detail
