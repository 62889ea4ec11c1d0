// Sampling glTF weight animations: STEP, LINEAR and CUBICSPLINE (glTF 2.0 specification,
// "Animations" and Appendix C "Interpolation"), clamped outside the keyframe range.
#include <algorithm>
#include <cmath>

#include "sparsemorph/scene/asset.h"
#include "sparsemorph/error.h"

namespace sparsemorph {
namespace {

void checkKeys(const std::vector<float>& times, const std::vector<float>& values, std::uint64_t perKey,
               const std::string& where) {
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k])) throw Error(where + ": keyframe time " + std::to_string(k) + " is not finite");
    if (k > 0 && !(times[k] > times[k - 1])) {
      throw Error(where + ": keyframe times must strictly increase (time " + std::to_string(k) + ")");
    }
  }
  if (values.size() != perKey * times.size()) {
    throw Error(where + ": " + std::to_string(values.size()) + " values; " + std::to_string(times.size()) +
                " keyframes x " + std::to_string(perKey) + " expected");
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) throw Error(where + ": value " + std::to_string(i) + " is not finite");
  }
}

std::uint64_t cubicFactor(Interpolation i) { return i == Interpolation::CubicSpline ? 3 : 1; }

}  // namespace

void checkTrack(const WeightTrack& track, const std::string& where) {
  checkKeys(track.times, track.values, std::uint64_t(track.targetCount) * cubicFactor(track.interpolation), where);
}

void checkTrack(const NodeTrack& track, const std::string& where) {
  const std::uint64_t components = track.path == NodePath::Rotation ? 4 : 3;
  checkKeys(track.times, track.values, components * cubicFactor(track.interpolation), where);
}

std::vector<float> sampleWeights(const WeightTrack& track, float time) {
  const std::size_t n = track.targetCount;
  const std::size_t keys = track.times.size();
  std::vector<float> out(n, 0.0f);
  if (keys == 0 || n == 0) return out;
  const bool cubic = track.interpolation == Interpolation::CubicSpline;
  if (track.values.size() != std::uint64_t(n) * keys * (cubic ? 3 : 1)) {
    throw Error("sampleWeights: " + std::to_string(track.values.size()) + " values for " + std::to_string(keys) +
                " keyframes of " + std::to_string(n) + " targets");
  }
  // CUBICSPLINE stores per keyframe: n in-tangents, n values, n out-tangents.
  auto value = [&](std::size_t key, std::size_t i) { return track.values[(cubic ? 3 * key + 1 : key) * n + i]; };
  auto inTangent = [&](std::size_t key, std::size_t i) { return track.values[(3 * key) * n + i]; };
  auto outTangent = [&](std::size_t key, std::size_t i) { return track.values[(3 * key + 2) * n + i]; };

  if (!(time > track.times.front())) {  // also NaN
    for (std::size_t i = 0; i < n; ++i) out[i] = value(0, i);
    return out;
  }
  if (time >= track.times.back()) {
    for (std::size_t i = 0; i < n; ++i) out[i] = value(keys - 1, i);
    return out;
  }
  // The last key k with times[k] <= time.
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(track.times.begin(), track.times.end(), time) - track.times.begin()) - 1;
  const double t0 = track.times[k];
  const double td = double(track.times[k + 1]) - t0;
  const double s = (double(time) - t0) / td;
  for (std::size_t i = 0; i < n; ++i) {
    switch (track.interpolation) {
      case Interpolation::Step: out[i] = value(k, i); break;
      case Interpolation::Linear: out[i] = static_cast<float>(value(k, i) + s * (double(value(k + 1, i)) - value(k, i))); break;
      case Interpolation::CubicSpline: {
        const double s2 = s * s;
        const double s3 = s2 * s;
        const double p = (2 * s3 - 3 * s2 + 1) * value(k, i) + td * (s3 - 2 * s2 + s) * outTangent(k, i) +
                         (-2 * s3 + 3 * s2) * value(k + 1, i) + td * (s3 - s2) * inTangent(k + 1, i);
        out[i] = static_cast<float>(p);
        break;
      }
    }
  }
  return out;
}

std::vector<std::vector<float>> sampleAnimation(const MorphAsset& asset, std::size_t animation, float time) {
  std::vector<std::vector<float>> weights;
  weights.reserve(asset.nodes.size());
  for (const AssetNode& node : asset.nodes) weights.push_back(node.weights);
  if (animation >= asset.animations.size()) return weights;
  for (const WeightTrack& track : asset.animations[animation].tracks) {
    for (std::size_t i = 0; i < asset.nodes.size(); ++i) {
      if (asset.nodes[i].node == track.node) weights[i] = sampleWeights(track, time);
    }
  }
  return weights;
}

}  // namespace sparsemorph
