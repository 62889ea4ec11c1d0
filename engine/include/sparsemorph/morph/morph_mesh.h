#pragma once
// The CPU data model: a base mesh and its morph targets, each a sparse list of deltas.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace sparsemorph {

// Hard limits. They keep every 32-bit size and index computation on the host and the GPU from
// overflowing; validate() refuses meshes past them with a message that names the limit.
struct MeshLimits {
  static constexpr std::uint32_t maxVertices = 1u << 24;       // 16 Mi vertices
  static constexpr std::uint32_t maxTargets = 1u << 18;        // 262,144 targets
  static constexpr std::uint64_t maxTotalDeltas = 1ull << 28;  // 16 bytes each: 4 GiB of records
  static constexpr float maxAbsValue = 1e15f;                  // positions, normals, deltas
  static constexpr float maxAbsWeight = 1e6f;
};

// One moved vertex of one target. Offsets, not absolute positions.
struct SparseDelta {
  std::uint32_t vertex = 0;
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f};
  glm::vec3 tangent{0.0f};  // used when the mesh has tangents (glTF tangent deltas are VEC3)
};

struct MorphTarget {
  std::string name;
  std::vector<SparseDelta> deltas;  // sorted by strictly increasing vertex index
};

struct MorphMesh {
  std::string name;                    // file path or label; every error message starts with it
  std::vector<glm::vec3> positions;    // the base mesh
  std::vector<glm::vec3> normals;      // one per position
  std::vector<glm::vec2> uvs;          // empty, or one per position
  std::vector<glm::vec4> tangents;  // empty, or one per position: xyz, w = handedness (+-1)
  std::vector<std::uint32_t> indices;  // empty (non-indexed), or triangles
  std::vector<MorphTarget> targets;

  std::uint32_t vertexCount() const { return static_cast<std::uint32_t>(positions.size()); }
  std::uint32_t targetCount() const { return static_cast<std::uint32_t>(targets.size()); }
  std::uint64_t totalDeltaCount() const;
};

// Throws sparsemorph::Error, naming the mesh, the target and the first problem found: attribute
// counts that differ from the position count, indices out of range, target deltas out of range,
// duplicated or unsorted, NaN/Inf or absurdly large values, counts past MeshLimits.
void validate(const MorphMesh& mesh);

// The count checks of validate() on their own, for loaders to call with the counts a file header
// claims before allocating anything: throws Error naming `source` and the limit exceeded.
void checkMeshCounts(std::string_view source, std::uint64_t vertices, std::uint64_t targets, std::uint64_t totalDeltas);

// ---- building targets from dense data -----------------------------------------------------------
struct SparseBuildOptions {
  // A vertex is kept when any component of its position or normal delta has |value| > threshold.
  // The default keeps every vertex that moves at all.
  float threshold = 0.0f;
  std::string source;  // file or mesh name for error messages (owned: callers often pass temporaries)
};

// From dense offsets: positionDeltas[v] (and normalDeltas[v] / tangentDeltas[v], or empty for
// none) for every vertex. Throws when a span's size differs from baseVertexCount (naming the
// target and both counts) or a value is NaN/Inf.
MorphTarget sparseTargetFromDeltas(std::string name, std::uint32_t baseVertexCount,
                                   std::span<const glm::vec3> positionDeltas, std::span<const glm::vec3> normalDeltas,
                                   const SparseBuildOptions& options = {},
                                   std::span<const glm::vec3> tangentDeltas = {});

// From an absolute target shape with the base's vertex count and order (targetNormals may be
// empty: the normal deltas are then zero).
MorphTarget sparseTargetFromShape(std::string name, const MorphMesh& base, std::span<const glm::vec3> targetPositions,
                                  std::span<const glm::vec3> targetNormals, const SparseBuildOptions& options = {});

}  // namespace sparsemorph
