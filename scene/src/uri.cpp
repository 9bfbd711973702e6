// Data URIs (RFC 2397, base64 per RFC 4648) and relative URI references (RFC 3986 section 4.2),
// reduced to what glTF files use; see uri.h for the policy.
#include "probekit/scene/uri.h"

namespace probekit::scene {
namespace {

Error uri_error(std::string message, ErrorKind kind = ErrorKind::malformed) {
  return Error{{}, {}, std::move(message), kind};
}

char ascii_lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool starts_with_ci(std::string_view text, std::string_view prefix) {
  if (text.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (ascii_lower(text[i]) != prefix[i]) return false;
  }
  return true;
}

bool ends_with_ci(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && starts_with_ci(text.substr(text.size() - suffix.size()), suffix);
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Base64 alphabet value of c, or -1.
int base64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// Decodes base64 into out (when non-null) and returns the decoded size. One pass: the same code
// validates for data_uri_payload_size and decodes for decode_data_uri.
Result<std::size_t> base64_decode(std::string_view text, std::vector<std::uint8_t>* out) {
  std::size_t length = text.size();
  std::size_t padding = 0;
  while (length > 0 && text[length - 1] == '=' && padding < 2) {
    --length;
    ++padding;
  }
  // After stripping padding the groups must be complete except for a final 2 or 3 characters,
  // and padding (when present) must complete the last group to 4.
  const std::size_t tail = length % 4;
  if (tail == 1) return uri_error("base64 payload has a dangling character (truncated?)");
  if (padding != 0 && (tail + padding) != 4) return uri_error("base64 payload has misplaced '=' padding");
  const std::size_t size = (length / 4) * 3 + (tail == 0 ? 0 : tail - 1);
  if (out != nullptr) out->reserve(size);

  std::uint32_t accumulator = 0;
  int bits = 0;
  for (std::size_t i = 0; i < length; ++i) {
    const int v = base64_value(text[i]);
    if (v < 0) {
      return uri_error("base64 payload has an invalid character at offset " + std::to_string(i));
    }
    accumulator = (accumulator << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      if (out != nullptr) out->push_back(static_cast<std::uint8_t>((accumulator >> bits) & 0xFFu));
    }
  }
  return size;
}

Result<std::size_t> percent_payload(std::string_view text, std::vector<std::uint8_t>* out) {
  std::size_t size = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    std::uint8_t byte = static_cast<std::uint8_t>(text[i]);
    if (text[i] == '%') {
      if (i + 2 >= text.size()) {
        return uri_error("truncated %-escape at offset " + std::to_string(i));
      }
      const int hi = hex_value(text[i + 1]);
      const int lo = hex_value(text[i + 2]);
      if (hi < 0 || lo < 0) return uri_error("invalid %-escape at offset " + std::to_string(i));
      byte = static_cast<std::uint8_t>(hi * 16 + lo);
      i += 2;
    }
    if (out != nullptr) out->push_back(byte);
    ++size;
  }
  return size;
}

struct DataUriParts {
  std::string_view media_type;
  std::string_view payload;
  bool base64 = false;
};

Result<DataUriParts> split_data_uri(std::string_view uri) {
  if (!is_data_uri(uri)) return uri_error("not a data URI");
  const std::size_t comma = uri.find(',');
  if (comma == std::string_view::npos) return uri_error("data URI has no ',' before its payload");
  std::string_view header = uri.substr(5, comma - 5);
  DataUriParts parts;
  parts.payload = uri.substr(comma + 1);
  if (ends_with_ci(header, ";base64")) {
    parts.base64 = true;
    header.remove_suffix(7);
  }
  // The media type ends at the first parameter (";charset=..."); parameters are not used.
  parts.media_type = header.substr(0, header.find(';'));
  return parts;
}

}  // namespace

bool is_data_uri(std::string_view uri) { return starts_with_ci(uri, "data:"); }

Result<DataUri> decode_data_uri(std::string_view uri) {
  auto parts = split_data_uri(uri);
  if (!parts) return parts.error();
  DataUri out;
  out.media_type = std::string(parts->media_type);
  auto size = parts->base64 ? base64_decode(parts->payload, &out.bytes) : percent_payload(parts->payload, &out.bytes);
  if (!size) return size.error();
  return out;
}

Result<std::size_t> data_uri_payload_size(std::string_view uri) {
  auto parts = split_data_uri(uri);
  if (!parts) return parts.error();
  return parts->base64 ? base64_decode(parts->payload, nullptr) : percent_payload(parts->payload, nullptr);
}

Result<std::string> percent_decode(std::string_view text) {
  std::vector<std::uint8_t> bytes;
  auto size = percent_payload(text, &bytes);
  if (!size) return size.error();
  std::string out(bytes.begin(), bytes.end());
  if (out.find('\0') != std::string::npos) return uri_error("URI contains an escaped NUL character");
  return out;
}

Result<std::string> relative_uri_to_path(std::string_view uri, bool allow_outside_folder) {
  if (uri.empty()) return uri_error("empty URI");
  if (uri.find('\0') != std::string_view::npos) return uri_error("URI contains a NUL character");
  if (uri.find('\\') != std::string_view::npos) {
    return uri_error("URI contains a backslash; URIs separate folders with '/'");
  }
  // A scheme is ALPHA *(ALPHA / DIGIT / "+" / "-" / ".") followed by ':' before any '/', '?', '#'.
  const std::size_t colon = uri.find(':');
  const std::size_t first_delimiter = uri.find_first_of("/?#");
  if (colon != std::string_view::npos && (first_delimiter == std::string_view::npos || colon < first_delimiter)) {
    return uri_error("unsupported: URI '" + std::string(uri) +
                         "' has a scheme; only data URIs and relative file references are supported",
                     ErrorKind::unsupported);
  }
  if (uri.front() == '/') {
    return uri_error("unsupported: URI '" + std::string(uri) +
                         "' is an absolute path; only references relative to the glTF file are supported",
                     ErrorKind::unsupported);
  }
  // The query and the fragment do not name a file.
  std::string_view path_part = uri.substr(0, uri.find_first_of("?#"));
  auto decoded = percent_decode(path_part);
  if (!decoded) return decoded.error();
  const std::string& text = *decoded;
  if (!text.empty() && text.front() == '/') {
    return uri_error("unsupported: URI '" + std::string(uri) + "' decodes to an absolute path", ErrorKind::unsupported);
  }

  std::vector<std::string> segments;
  std::size_t climbs = 0;  // leading ".." kept when allowed
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('/', start);
    if (end == std::string::npos) end = text.size();
    const std::string segment = text.substr(start, end - start);
    if (segment == "..") {
      if (!segments.empty()) {
        segments.pop_back();
      } else if (allow_outside_folder) {
        ++climbs;
      } else {
        return uri_error("URI '" + std::string(uri) + "' points outside the glTF file's folder");
      }
    } else if (!segment.empty() && segment != ".") {
      segments.push_back(segment);
    }
    start = end + 1;
  }
  if (segments.empty()) return uri_error("URI '" + std::string(uri) + "' names a folder, not a file");
  std::string path;
  for (std::size_t i = 0; i < climbs; ++i) path += "../";
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (i != 0) path += '/';
    path += segments[i];
  }
  return path;
}

}  // namespace probekit::scene
