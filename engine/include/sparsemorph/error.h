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

}  // namespace sparsemorph
