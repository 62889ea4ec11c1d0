#pragma once
// The library's tools part (CMake target sparsemorph::tools, with the assets and the core): what
// the command-line tools and tests use beside the library proper.
#include "sparsemorph/assets.h"

#include "sparsemorph/tools/asset_summary.h"
#include "sparsemorph/tools/compare_report.h"
#include "sparsemorph/tools/contact_sheet.h"
