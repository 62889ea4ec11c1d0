#pragma once
// Where the head's features are (metres; see head_model.h for the axes). Shared by the surface,
// the targets and the texture so that, say, the lip colour sits exactly on the lips. Proportions
// follow the usual adult head canon: eyes halfway between crown and chin, about 63 mm apart,
// the nose base and the mouth line at a third and a half of the way from the eyes to the chin.
#include <glm/vec3.hpp>

namespace sparsemorph::assets::head::feature {

using glm::dvec3;

inline constexpr dvec3 kRayOrigin{0.0, -0.01, 0.0};

// Eyes: left eyeball centre (the right one mirrors x); the lids rest a little outside it.
inline constexpr dvec3 kEyeCentre{0.0315, 0.0, 0.0725};
inline constexpr double kEyeRadius = 0.0125;
inline constexpr double kLidThickness = 0.0015;
inline constexpr dvec3 kEyeInnerCorner{0.0185, 0.0, 0.080};
inline constexpr dvec3 kEyeOuterCorner{0.045, 0.0, 0.072};

// Lips: capsules from the left corner to the middle (mirrored); they meet along the mouth line.
inline constexpr dvec3 kUpperLipCorner{0.024, -0.0745, 0.081};
inline constexpr dvec3 kUpperLipMiddle{0.0, -0.0718, 0.0945};
inline constexpr double kUpperLipRadius = 0.0042;
inline constexpr dvec3 kLowerLipCorner{0.023, -0.0765, 0.081};
inline constexpr dvec3 kLowerLipMiddle{0.0, -0.0800, 0.0935};
inline constexpr double kLowerLipRadius = 0.005;
inline constexpr dvec3 kMouthCorner{0.0245, -0.0757, 0.084};
inline constexpr dvec3 kMouthMiddle{0.0, -0.0757, 0.097};

// The jaw turns about a left-right axis through the temporomandibular joints.
inline constexpr dvec3 kJawHinge{0.0, -0.012, -0.004};

}  // namespace sparsemorph::assets::head::feature
