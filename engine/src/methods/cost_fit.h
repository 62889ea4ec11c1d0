#pragma once
// The cost model's fit (cost_model.cpp), internal: the calibration uses it, the tests check it.
#include <array>
#include <vector>

#include "sparsemorph/methods/cost_model.h"

namespace sparsemorph {

// Least-squares fit of one method's terms to measured costs: rows are (1, deltas, vertices,
// vertices x slots) per sample, `use` says which terms the method has. No term comes out
// negative (a negative one is refitted as zero). calibrateCostModel() uses it; cost_model_test.cpp tests it.
MethodCostTerms fitCostTerms(const std::vector<std::array<double, 4>>& rows, const std::vector<double>& costMs,
                             std::array<bool, 4> use);

}  // namespace sparsemorph
