#pragma once
// The one measuring loop: candidates (each a set of morphs and the items that draw them) drawn
// offscreen in interleaved rounds, every candidate once per round in a fresh seeded order, so
// that drift in a shared machine's speed hits them alike and no candidate always follows the same
// one (whose leftovers, caches and sleeping threads, would bias it). morphbench's frames, the cost
// model's calibration and auto's trial are this loop with their own weights and stopping rules.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/render/offscreen_renderer.h"

namespace sparsemorph {

struct RoundCandidate {
  std::vector<MeshMorph*> morphs;  // their weights set each round (host time measured)
  std::vector<DrawItem> items;     // drawn each round, one frame
};

// One candidate's frame in one round.
struct RoundSample {
  double hostMs = 0.0;  // setting the weights (the whole morph for methods that morph on the host)
  FrameTimings timings;
  bool morphOnHost = false;  // the candidate's morphs run in setWeights() (MorphStage::Host)

  double morphMs() const { return morphOnHost ? hostMs : timings.morphMs; }  // GPU timestamps, else host
  double frameMs() const { return morphMs() + timings.drawMs; }              // by GPU timestamps
  double wallMs() const { return hostMs + timings.wallMs; }                  // by the host's clock
};

struct RoundsOptions {
  std::uint32_t warmup = 0;  // rounds drawn and not kept
  std::uint32_t rounds = 1;  // measured rounds, at most
  std::uint32_t seed = 12345;  // the candidates' order, shuffled each round: the same run twice draws alike
  // Per round (warm-up included) and item index (within a candidate): the weights. Required.
  std::function<std::span<const float>(std::uint32_t round, std::size_t item)> weights;
  // Optional, before each round: what changes for every candidate alike (node transforms, joints
  // in the candidates' items: the loop reads them after it).
  std::function<void(std::uint32_t round)> beforeRound;
  // Optional, after each measured round, with every candidate's samples so far: true stops the
  // loop (auto's trial: the two cheapest told apart, or past its time budget).
  std::function<bool(std::span<const struct CandidateSamples> soFar)> done;
};

struct CandidateSamples {
  RoundSample first;                // round 0 (warm-up or not): what the first frame creates included
  std::vector<RoundSample> rounds;  // the measured rounds, in order
};

// One CandidateSamples per candidate, in order. The renderer's settings (size, shading, batch)
// are the frames'. Throws what setWeights and drawing throw.
std::vector<CandidateSamples> measureInterleavedRounds(OffscreenRenderer& renderer, std::span<RoundCandidate> candidates,
                                                       const Bounds& framing, const RoundsOptions& options);

}  // namespace sparsemorph
