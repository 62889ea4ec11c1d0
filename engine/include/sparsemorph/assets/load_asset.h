#pragma once
// Loading assets with morph targets: glTF 2.0 (.gltf, .glb, .vrm) and OBJ target sets, into the
// data model of scene/asset.h (one MorphMesh per glTF primitive, with nodes, default weights and
// weight animations).
//
// Layer `assets/` owns reading files from strangers (every accessor bounds-checked), derived
// normals, image files and writing baked poses (pose_obj.h). It uses the scene part's data model
// and the core, in the library's assets part (tinygltf with Draco, meshoptimizer, OpenImageIO).
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "sparsemorph/scene/asset.h"

namespace sparsemorph {

// What one load may claim. hostBytes: the host memory of the files read and the data decoded from
// them (accessors as floats, textures as RGBA8), each charged before it is allocated; a file past
// it is refused with an Error naming the field and the budget. The default holds a character of
// a few million vertices with dozens of dense targets and 4K textures.
struct LoadOptions {
  std::uint64_t hostBytes = 4ull << 30;
};

// Loads .gltf or .glb (by content: binary glTF starts with "glTF"). Throws Error naming the file
// and the offending object, e.g. "f.gltf: accessor 12 (mesh 0 primitive 1 target 3 NORMAL): ...".
MorphAsset loadGltf(const std::filesystem::path& path, const LoadOptions& options = {});

// An OBJ target set: a base OBJ plus one OBJ per target (the target's name is its file stem).
// Every target must have exactly the base's `v` lines in the same order: anything else is an
// error naming the file, the expected and the found count. Faces may be polygons (fan-
// triangulated). Normals are computed (smooth, per `v`) for the base where it has none and for
// every target; the difference of the computed normals is the normal delta.
MorphAsset loadObjTargetSet(const std::filesystem::path& base, std::span<const std::filesystem::path> targets,
                            const LoadOptions& options = {});
// Every other .obj file in `directory`, in name order, is a target.
MorphAsset loadObjTargetSet(const std::filesystem::path& base, const std::filesystem::path& directory,
                            const LoadOptions& options = {});

// Picks the loader by extension: .gltf / .glb, or .obj (then `targets` are its OBJ targets, or a
// single directory of them).
MorphAsset loadAsset(const std::filesystem::path& path, std::span<const std::filesystem::path> objTargets = {},
                     const LoadOptions& options = {});

// Smooth area-weighted vertex normals. Vertices at bit-identical positions are welded for the
// average, so seams split for uvs stay smooth. Triangles come from `indices`, or from consecutive
// vertex triples when it is empty. Vertices on no triangle get (0, 0, 1).
std::vector<glm::vec3> computeSmoothNormals(std::span<const glm::vec3> positions,
                                            std::span<const std::uint32_t> indices);

}  // namespace sparsemorph
