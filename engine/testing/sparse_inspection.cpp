#include "sparse_inspection.h"

#include "morph_interface.h"

namespace sparsemorph {

glm::dvec3 decodeAccumulated(std::uint64_t packed, float unit) {
  return glm::dvec3(static_cast<double>(gpu::sm_accum_field(packed, 0)),
                    static_cast<double>(gpu::sm_accum_field(packed, 1)),
                    static_cast<double>(gpu::sm_accum_field(packed, 2))) *
         static_cast<double>(unit);
}

}  // namespace sparsemorph
