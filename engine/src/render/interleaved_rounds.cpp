#include "sparsemorph/render/interleaved_rounds.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

namespace sparsemorph {

std::vector<CandidateSamples> measureInterleavedRounds(OffscreenRenderer& renderer, std::span<RoundCandidate> candidates,
                                                       const Bounds& framing, const RoundsOptions& options) {
  std::vector<CandidateSamples> out(candidates.size());
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937 shuffle(options.seed);
  std::uint32_t measured = 0;
  for (std::uint32_t round = 0; measured < options.rounds; ++round) {
    if (options.beforeRound) options.beforeRound(round);
    std::shuffle(order.begin(), order.end(), shuffle);
    for (const std::size_t k : order) {
      RoundCandidate& c = candidates[k];
      RoundSample sample;
      const auto start = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < c.morphs.size(); ++i) c.morphs[i]->setWeights(options.weights(round, i));
      sample.hostMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      sample.timings = renderer.drawFrame(c.items, framing);
      sample.morphOnHost = !c.morphs.empty() && c.morphs.front()->stage() == MorphStage::Host;
      if (round == 0) out[k].first = sample;
      if (round >= options.warmup) out[k].rounds.push_back(sample);
    }
    if (round < options.warmup) continue;
    ++measured;
    if (options.done && options.done(out)) break;
  }
  return out;
}

}  // namespace sparsemorph
