#pragma once
// The bundled head's 52 targets, named and ordered as Apple ARKit's face blend shapes
// (ARFaceAnchor.BlendShapeLocation, developer.apple.com/documentation/arkit/arfaceanchor/
// blendshapelocation), the set most face-capture tools stream and most face rigs ship.
#include <string>
#include <vector>

#include "head_model.h"

namespace sparsemorph::assets::head {

struct HeadTarget {
  std::string name;
  std::vector<dvec3> positions;  // every render vertex, the target's shape
};

std::vector<HeadTarget> arkitTargets(const HeadModel& model);

}  // namespace sparsemorph::assets::head
