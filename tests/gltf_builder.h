#pragma once
// Small glTF files written by tests: buffers as base64 data URIs (RFC 4648), values appended
// little-endian.
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>
#include <vector>

namespace sparsemorph::test {

inline std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t(bytes[i]) << 16) | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[n & 63] : '=';
  }
  return out;
}

inline std::string dataUri(const std::vector<unsigned char>& bytes) {
  return "data:application/octet-stream;base64," + base64(bytes);
}

inline void appendFloats(std::vector<unsigned char>& buffer, std::initializer_list<float> values) {
  for (const float f : values) {
    unsigned char b[4];
    std::memcpy(b, &f, 4);
    buffer.insert(buffer.end(), b, b + 4);
  }
}

}  // namespace sparsemorph::test
