#pragma once
// Base64 (RFC 4648), for glTF data URIs: the buffers the loader rewrites and the files tests write.
#include <string>

namespace sparsemorph::util {

std::string toBase64(const std::string& bytes);
// Skips what is not a base64 digit (padding, whitespace).
std::string fromBase64(const std::string& text);

}  // namespace sparsemorph::util
