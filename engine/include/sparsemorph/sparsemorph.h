#pragma once
// Umbrella header: the whole public API of sparsemorph, every part (docs/ARCHITECTURE.md). Link
// sparsemorph::sparsemorph with it; a consumer of one part includes core.h, scene.h or assets.h instead.
#include "sparsemorph/tools.h"
