#version 460
// Pass 1 of an evaluation, one workgroup: reads every weight, builds the list of active targets
// (|w| > threshold, at least one delta), the fixed-point units that keep the accumulator in range,
// and the indirect-dispatch arguments of the accumulate pass. The CPU does no per-target work.
//
// Reductions and scans run in a fixed order in shared memory, so the output is deterministic.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "morph_interface.h"

layout(local_size_x = SM_COMPACT_WG_SIZE) in;

layout(set = 0, binding = SM_BINDING_WEIGHTS, std430) readonly buffer Weights { float weights[]; };
layout(set = 0, binding = SM_BINDING_TARGETS, std430) readonly buffer Targets { TargetInfo targets[]; };
layout(set = 0, binding = SM_BINDING_ACTIVE, std430) writeonly buffer Active { ActiveTarget activeTargets[]; };
layout(set = 0, binding = SM_BINDING_STATE, std430) writeonly buffer State { MorphState state; };
layout(push_constant) uniform Push { CompactParams params; };

shared float sPosition[SM_COMPACT_WG_SIZE];
shared float sNormal[SM_COMPACT_WG_SIZE];
shared float sTangent[SM_COMPACT_WG_SIZE];
shared uint sCount[SM_COMPACT_WG_SIZE];
shared uint sWork[SM_COMPACT_WG_SIZE];

// Non-finite weights never activate a target (the host API refuses them; this guards raw writes).
bool activeWeight(uint t, out float w) {
  w = weights[t];
  return !isnan(w) && !isinf(w) && abs(w) > params.threshold && targets[t].deltaCount > 0u;
}

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint n = params.targetCount;

  // Phase 1: bounds of the accumulated sums, active count and active delta count.
  float boundPosition = 0.0;
  float boundNormal = 0.0;
  float boundTangent = 0.0;
  uint count = 0u;
  uint deltas = 0u;
  for (uint t = lid; t < n; t += SM_COMPACT_WG_SIZE) {
    float w;
    if (activeWeight(t, w)) {
      boundPosition += abs(w) * targets[t].positionBound;
      boundNormal += abs(w) * targets[t].normalBound;
      boundTangent += abs(w) * targets[t].tangentBound;
      count += 1u;
      deltas += targets[t].deltaCount;
    }
  }
  sPosition[lid] = boundPosition;
  sNormal[lid] = boundNormal;
  sTangent[lid] = boundTangent;
  sCount[lid] = count;
  sWork[lid] = deltas;
  barrier();
  for (uint stride = SM_COMPACT_WG_SIZE / 2; stride > 0u; stride >>= 1) {
    if (lid < stride) {
      sPosition[lid] += sPosition[lid + stride];
      sNormal[lid] += sNormal[lid + stride];
      sTangent[lid] += sTangent[lid + stride];
      sCount[lid] += sCount[lid + stride];
      sWork[lid] += sWork[lid + stride];
    }
    barrier();
  }
  const uint activeCount = sCount[0];
  const uint activeDeltas = sWork[0];
  // Each active target adds at most one rounded contribution (error <= 1 step, see the factor
  // computation) per vertex, so leave activeCount + 2 steps of head-room below 2^20.
  const float steps = float(SM_ACCUM_RANGE) - float(activeCount) - 2.0;
  const float positionUnit = sPosition[0] > 0.0 ? sPosition[0] / steps : 1.0;
  const float normalUnit = sNormal[0] > 0.0 ? sNormal[0] / steps : 1.0;
  const float tangentUnit = sTangent[0] > 0.0 ? sTangent[0] / steps : 1.0;
  barrier();

  // Phase 2: stream compaction in chunks of one workgroup, inclusive scans in shared memory.
  uint activeBase = 0u;
  uint workBase = 0u;
  for (uint chunk = 0u; chunk < n; chunk += SM_COMPACT_WG_SIZE) {
    const uint t = chunk + lid;
    float w = 0.0;
    const bool isActive = t < n && activeWeight(t, w);
    const uint groups = isActive ? (targets[t].deltaCount + SM_DELTAS_PER_WORKGROUP - 1u) / SM_DELTAS_PER_WORKGROUP : 0u;
    sCount[lid] = isActive ? 1u : 0u;
    sWork[lid] = groups;
    barrier();
    for (uint offset = 1u; offset < SM_COMPACT_WG_SIZE; offset <<= 1) {
      const uint c = lid >= offset ? sCount[lid - offset] : 0u;
      const uint g = lid >= offset ? sWork[lid - offset] : 0u;
      barrier();
      sCount[lid] += c;
      sWork[lid] += g;
      barrier();
    }
    if (isActive) {
      TargetInfo info = targets[t];
      ActiveTarget entry;
      entry.segment = info.segment;
      entry.firstDelta = info.firstDelta;
      entry.deltaCount = info.deltaCount;
      entry.firstWorkgroup = workBase + sWork[lid] - groups;
      entry.positionFactor = w * info.positionStep / positionUnit;
      entry.normalFactor = w * info.normalStep / normalUnit;
      entry.target = t;
      entry.tangentFactor = w * info.tangentStep / tangentUnit;
      activeTargets[activeBase + sCount[lid] - 1u] = entry;
    }
    activeBase += sCount[SM_COMPACT_WG_SIZE - 1];
    workBase += sWork[SM_COMPACT_WG_SIZE - 1];
    barrier();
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
