#pragma once
// The one weight check, shared by the reference evaluator and MorphInstance::setWeights.
#include <cstddef>
#include <functional>
#include <span>
#include <string>

namespace sparsemorph::detail {

// Throws Error ("<where>: weight 3 ('smile') is nan; ...") unless there are exactly targetCount
// weights, all finite with |w| <= MeshLimits::maxAbsWeight.
void checkWeights(const std::string& where, std::size_t targetCount, std::span<const float> weights,
                  const std::function<std::string(std::size_t)>& targetName);

}  // namespace sparsemorph::detail
