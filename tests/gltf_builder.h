#pragma once
// Small glTF files written by tests: buffers as base64 data URIs, values appended little-endian.
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>
#include <vector>

#include "util/base64.h"  // the library's own (internal headers: sparsemorph_testing)

namespace sparsemorph::test {

inline std::string base64(const std::vector<unsigned char>& bytes) {
  return util::toBase64(std::string(bytes.begin(), bytes.end()));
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
