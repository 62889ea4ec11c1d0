#version 460
// Pass 1 of an evaluation, one workgroup: reads every weight, builds the list of active targets
// (|w| > threshold, at least one delta), the fixed-point units that keep the accumulator in range,
// and the indirect-dispatch arguments of the accumulate pass. The CPU does no per-target work.
//
// The workgroup is one subgroup wide (SM_SPEC_COMPACT_WG_SIZE = the device's subgroup size, 8 on
// lavapipe): reductions and scans are subgroup operations in registers, with no workgroup
// barrier. lavapipe runs every barrier as a switch between the workgroup's 8-lane slices, and
// the 64-wide shared-memory version spent most of its time there. A device that splits the
// workgroup into several subgroups anyway combines them through shared memory (a uniform branch).
// The reductions run in a fixed order on a given device, so the output is deterministic.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#include "morph_interface.h"

layout(local_size_x_id = SM_SPEC_COMPACT_WG_SIZE) in;

layout(set = 0, binding = SM_BINDING_WEIGHTS, std430) readonly buffer Weights { float weights[]; };
layout(set = 0, binding = SM_BINDING_TARGETS, std430) readonly buffer Targets { TargetInfo targets[]; };
layout(set = 0, binding = SM_BINDING_ACTIVE, std430) writeonly buffer Active { ActiveTarget activeTargets[]; };
layout(set = 0, binding = SM_BINDING_STATE, std430) writeonly buffer State { MorphState state; };
layout(push_constant) uniform Push { CompactParams params; };

// Per-subgroup partial results, used only where the workgroup holds more than one subgroup.
shared vec4 sPartial[SM_COMPACT_MAX_WG_SIZE];
shared uvec2 sCounts[SM_COMPACT_MAX_WG_SIZE];

// Non-finite weights never activate a target (the host API refuses them; this guards raw writes).
bool activeWeight(uint t, out float w) {
  w = weights[t];
  return !isnan(w) && !isinf(w) && abs(w) > params.threshold && targets[t].deltaCount > 0u;
}

// Workgroup sums of (bounds xyz, unused) and (count, deltas).
void workgroupSums(inout vec4 bounds, inout uvec2 counts) {
  bounds = subgroupAdd(bounds);
  counts = subgroupAdd(counts);
  if (gl_NumSubgroups == 1u) return;
  if (subgroupElect()) {
    sPartial[gl_SubgroupID] = bounds;
    sCounts[gl_SubgroupID] = counts;
  }
  barrier();
  bounds = vec4(0.0);
  counts = uvec2(0u);
  for (uint s = 0u; s < gl_NumSubgroups; ++s) {
    bounds += sPartial[s];
    counts += sCounts[s];
  }
  barrier();
}

// Inclusive workgroup scan of (active, workgroups); `total` gets the workgroup's sums.
uvec2 workgroupInclusiveScan(uvec2 value, out uvec2 total) {
  uvec2 scan = subgroupInclusiveAdd(value);
  total = subgroupAdd(value);
  if (gl_NumSubgroups == 1u) return scan;
  if (subgroupElect()) sCounts[gl_SubgroupID] = total;
  barrier();
  uvec2 before = uvec2(0u);
  total = uvec2(0u);
  for (uint s = 0u; s < gl_NumSubgroups; ++s) {
    if (s < gl_SubgroupID) before += sCounts[s];
    total += sCounts[s];
  }
  barrier();
  return scan + before;
}

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint size = gl_WorkGroupSize.x;
  const uint n = params.targetCount;

  // Phase 1: bounds of the accumulated sums, active count and active delta count.
  vec4 bounds = vec4(0.0);
  uvec2 counts = uvec2(0u);  // active targets, active deltas
  for (uint t = lid; t < n; t += size) {
    float w;
    if (activeWeight(t, w)) {
      bounds.xyz += abs(w) * vec3(targets[t].positionBound, targets[t].normalBound, targets[t].tangentBound);
      counts += uvec2(1u, targets[t].deltaCount);
    }
  }
  workgroupSums(bounds, counts);
  const uint activeCount = counts.x;
  const uint activeDeltas = counts.y;
  // Each active target adds at most one rounded contribution (error <= 1 step, see the factor
  // computation) per vertex, so leave activeCount + 2 steps of head-room below 2^20.
  const float steps = float(SM_ACCUM_RANGE) - float(activeCount) - 2.0;
  const float positionUnit = bounds.x > 0.0 ? bounds.x / steps : 1.0;
  const float normalUnit = bounds.y > 0.0 ? bounds.y / steps : 1.0;
  const float tangentUnit = bounds.z > 0.0 ? bounds.z / steps : 1.0;

  // Phase 2: stream compaction in chunks of one workgroup.
  uint activeBase = 0u;
  uint workBase = 0u;
  for (uint chunk = 0u; chunk < n; chunk += size) {
    const uint t = chunk + lid;
    float w = 0.0;
    const bool isActive = t < n && activeWeight(t, w);
    const uint groups = isActive ? (targets[t].deltaCount + SM_DELTAS_PER_WORKGROUP - 1u) / SM_DELTAS_PER_WORKGROUP : 0u;
    uvec2 total;
    const uvec2 scan = workgroupInclusiveScan(uvec2(isActive ? 1u : 0u, groups), total);
    if (isActive) {
      TargetInfo info = targets[t];
      ActiveTarget entry;
      entry.segment = info.segment;
      entry.firstDelta = info.firstDelta;
      entry.deltaCount = info.deltaCount;
      entry.firstWorkgroup = workBase + scan.y - groups;
      entry.positionFactor = w * info.positionStep / positionUnit;
      entry.normalFactor = w * info.normalStep / normalUnit;
      entry.target = t;
      entry.tangentFactor = w * info.tangentStep / tangentUnit;
      activeTargets[activeBase + scan.x - 1u] = entry;
    }
    activeBase += total.x;
    workBase += total.y;
  }

  if (lid == 0u) {
    // Workgroups beyond maxComputeWorkGroupCount[0] spill into Y; accumulate skips the excess.
    const uint maxX = max(params.maxGroupsX, 1u);
    state.dispatchX = min(workBase, maxX);
    state.dispatchY = workBase == 0u ? 1u : (workBase + maxX - 1u) / maxX;
    state.dispatchZ = 1u;
    state.activeCount = activeCount;
    state.workgroupCount = workBase;
    state.positionUnit = positionUnit;
    state.normalUnit = normalUnit;
    state.activeDeltaCount = activeDeltas;
    state.tangentUnit = tangentUnit;
    state.pad0 = 0u;
    state.pad1 = 0u;
    state.pad2 = 0u;
  }
}
