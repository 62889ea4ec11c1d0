// Size and offset checks of the structs shared with GLSL (std430 layout, scalars only).
#include <cstddef>

#include "morph_interface.h"
#include "skin_interface.h"

namespace sparsemorph::gpu {

static_assert(sizeof(TargetInfo) == 48 && offsetof(TargetInfo, positionStep) == 16 &&
              offsetof(TargetInfo, normalBound) == 28 && offsetof(TargetInfo, tangentBound) == 36);
static_assert(sizeof(ActiveTarget) == 32 && offsetof(ActiveTarget, firstWorkgroup) == 12 &&
              offsetof(ActiveTarget, positionFactor) == 16 && offsetof(ActiveTarget, target) == 24 &&
              offsetof(ActiveTarget, tangentFactor) == 28);
// dispatchX..Z first: the state buffer doubles as the VkDispatchIndirectCommand.
static_assert(sizeof(MorphState) == 48 && offsetof(MorphState, dispatchX) == 0 &&
              offsetof(MorphState, dispatchZ) == 8 && offsetof(MorphState, positionUnit) == 20 &&
              offsetof(MorphState, tangentUnit) == 32);
static_assert(sizeof(BatchMember) == 32 && offsetof(BatchMember, threshold) == 24);
static_assert(sizeof(WorkRange) == 32 && SM_RANGES_HEADER_BYTES % 8 == 0 && SM_RANGES_HEADER_BYTES >= 8);
static_assert(SM_PACKED_BATCH == SM_ACCUMULATE_WG_SIZE, "a packed batch is one accumulate iteration: one entry per invocation");
static_assert(SM_PACKED_BATCH == 4 * SM_PACKED_GROUP, "a batch's group widths are one uvec4 (packed_records.glsl)");
static_assert(sizeof(MorphStateSlot) == SM_STATE_SLOT_BYTES);
static_assert(sizeof(CompactParams) == 16 && sizeof(FinalizeParams) == 16);
static_assert(sizeof(SkinHeader) == 16);  // the joint matrices follow it at a 16-byte offset
static_assert(SM_RECORD_BYTES == 16 && SM_TANGENT_RECORD_BYTES == 2 * SM_RECORD_BYTES);
static_assert(SM_DELTAS_PER_WORKGROUP % SM_ACCUMULATE_WG_SIZE == 0);
static_assert(SM_COMPACT_MAX_WG_SIZE >= 4, "compact runs at least 4 invocations wide");

// The packing helpers behave as the shaders rely on.
static_assert(sm_accum_field(sm_pack_accum(-5, 7, -9) + sm_pack_accum(2, -3, 4), 0) == -3);
static_assert(sm_accum_field(sm_pack_accum(-5, 7, -9) + sm_pack_accum(2, -3, 4), 1) == 4);
static_assert(sm_accum_field(sm_pack_accum(-5, 7, -9) + sm_pack_accum(2, -3, 4), 2) == -5);
static_assert(sm_unpack_lo16(0x8001FFFFu) == -1 && sm_unpack_hi16(0x8001FFFFu) == -32767);

}  // namespace sparsemorph::gpu
