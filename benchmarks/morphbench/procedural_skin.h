#pragma once
// The skeleton of the `character` workload: a spine of joints up a procedural mesh, bending over
// time, so that a procedural face-sized mesh is skinned, morphed and animated at once.
#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>
#include <sparsemorph/sparsemorph.h>

namespace morphbench {

// Each vertex on the two joints nearest its height (weights by distance), padded to the usual 4
// influences per vertex with zero weights.
sparsemorph::SkinWeights makeSpineSkin(const sparsemorph::MorphMesh& mesh, std::uint32_t joints);

// The spine's joint matrices (world space) at time t in seconds: each joint turns about z by up
// to 0.25 rad, out of phase with its neighbours, every 2 s.
std::vector<glm::mat4> spineJoints(const sparsemorph::MorphMesh& mesh, std::uint32_t joints, float t);

}  // namespace morphbench
