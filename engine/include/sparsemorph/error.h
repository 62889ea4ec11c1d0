#pragma once
// Every recoverable problem (bad input, unsupported device, out of memory) is thrown as
// sparsemorph::Error with a message that names the source (file or mesh name) and what is wrong.
#include <stdexcept>
#include <string>

namespace sparsemorph {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// The caller asked for what the input does not have: a target, an animation or an index that is
// not there, a weight that is not finite. The input itself may be fine; the tools exit 2 (bad
// usage) on it, where any other Error exits 1.
class RequestError : public Error {
 public:
  using Error::Error;
};

}  // namespace sparsemorph
