#pragma once
// The host memory one asset's load may claim (LoadOptions::hostBytes): every file read, accessor
// decoded and texture decoded is charged before it is allocated, so a small file that declares
// huge data is refused naming the field, not after the allocation.
#include <cstdint>
#include <string>

#include "sparsemorph/error.h"
#include "util/text_format.h"

namespace sparsemorph {

class HostBudget {
 public:
  HostBudget(std::string file, std::uint64_t limit) : file_(std::move(file)), limit_(limit) {}

  // Throws Error "<file>: <what> needs N; the host budget ..." when `bytes` more would pass it.
  void charge(std::uint64_t bytes, const std::string& what) {
    if (bytes > limit_ || used_ > limit_ - bytes) {
      throw Error(file_ + ": " + what + " needs " + util::formatBytes(bytes) + "; the host budget of the asset is " +
                  util::formatBytes(limit_) + " (LoadOptions::hostBytes), " + util::formatBytes(used_) + " already used");
    }
    used_ += bytes;
  }
  std::uint64_t used() const { return used_; }

 private:
  std::string file_;
  std::uint64_t limit_;
  std::uint64_t used_ = 0;
};

}  // namespace sparsemorph
