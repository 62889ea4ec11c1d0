#include "measure.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

namespace morphbench {

namespace sm = sparsemorph;
using sm::MorphMethod;

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// One method's objects for every part of the workload, and its samples.
struct MethodState {
  MorphMethod method = MorphMethod::None;
  std::string skipped;
  std::vector<sm::MorphInstance> instances;                   // sparse
  std::vector<std::unique_ptr<sm::DenseMorphTargets>> dense;  // dense-compute, dense-attribute
  std::vector<std::unique_ptr<sm::CpuMorphTargets>> cpu;      // cpu
  std::vector<sm::DrawItem> items;
  std::vector<double> morph, draw, frame, wall;
  std::vector<double> cost;  // frame - none's frame, per round
};

void setWeights(MethodState& m, const std::vector<std::vector<float>>& weights) {
  for (std::size_t p = 0; p < weights.size(); ++p) {
    switch (m.method) {
      case MorphMethod::None:
        break;
      case MorphMethod::Sparse:
        m.instances[p].setWeights(weights[p]);
        break;
      case MorphMethod::DenseCompute:
      case MorphMethod::DenseAttribute:
        m.dense[p]->setWeights(weights[p]);
        break;
      case MorphMethod::Cpu:
        m.cpu[p]->setWeights(weights[p]);
        break;
    }
  }
}

// The method's morphed vertices of every part for the weights last set, read back.
std::vector<std::vector<sm::MorphVertex>> morphedVertices(sm::Context& context, MethodState& m,
                                                          const Workload& workload,
                                                          const std::vector<std::vector<float>>& weights) {
  std::vector<std::vector<sm::MorphVertex>> out;
  for (std::size_t p = 0; p < workload.parts().size(); ++p) {
    const sm::MorphMesh& mesh = *workload.parts()[p].mesh;
    switch (m.method) {
      case MorphMethod::None: {
        std::vector<sm::MorphVertex> base(mesh.vertexCount());
        for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
          base[v] = {{mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z},
                     {mesh.normals[v].x, mesh.normals[v].y, mesh.normals[v].z}};
        }
        out.push_back(std::move(base));
        break;
      }
      case MorphMethod::Sparse:
        context.submitAndWait([&](VkCommandBuffer cmd) { m.instances[p].record(cmd, {.finalize = true}); });
        out.push_back(m.instances[p].readOutput());
        break;
      case MorphMethod::DenseCompute:
        context.submitAndWait([&](VkCommandBuffer cmd) { m.dense[p]->recordCompute(cmd); });
        out.push_back(m.dense[p]->readOutput());
        break;
      case MorphMethod::DenseAttribute: {
        // The vertex shader's sum is not stored anywhere. The same records, scales and order run
        // through the dense compute pass with only the bound targets' weights give what it drew.
        std::vector<float> bound(weights[p].size(), 0.0f);
        for (const sm::AttributeSlot& s : m.dense[p]->attributeSlots()) bound[s.target] = s.weight;
        m.dense[p]->setWeights(bound);
        context.submitAndWait([&](VkCommandBuffer cmd) { m.dense[p]->recordCompute(cmd); });
        out.push_back(m.dense[p]->readOutput());
        m.dense[p]->setWeights(weights[p]);
        break;
      }
      case MorphMethod::Cpu:
        out.push_back(m.cpu[p]->readOutput());
        break;
    }
  }
  return out;
}

std::uint64_t bytesPerFrame(MorphMethod method, std::uint64_t vertices, std::uint64_t deltas, std::uint64_t active,
                            std::uint64_t slots) {
  // What the morph reads and writes per frame (a model; RESULTS.md explains it).
  switch (method) {
    case MorphMethod::None:
      return 0;
    case MorphMethod::Sparse:
      return deltas * 48 + vertices * 16 * 2;  // records + atomics, clear + fused fetch
    case MorphMethod::DenseCompute:
      return vertices * (active * 16 + 48);
    case MorphMethod::DenseAttribute:
      return vertices * slots * 16;
    case MorphMethod::Cpu:
      return deltas * 76 + vertices * 96;
  }
  return 0;
}

}  // namespace

double batchedMs(sm::Context& context, const std::function<void(VkCommandBuffer)>& record, std::uint32_t batch,
                 std::uint32_t repeats) {
  std::vector<double> samples;
  for (std::uint32_t r = 0; r <= repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    context.submitAndWait([&](VkCommandBuffer cmd) {
      for (std::uint32_t i = 0; i < batch; ++i) record(cmd);
    });
    if (r > 0) samples.push_back(msSince(t0) / batch);
  }
  return statsOf(samples).median;
}

WorkloadResult runWorkload(sm::Context& context, const Workload& workload, const RunOptions& options) {
  const sm::GpuDevice& device = context.device();
  const auto& parts = workload.parts();
  const std::uint32_t total = options.warmup + options.frames;
  const auto started = std::chrono::steady_clock::now();
  auto progress = [&](const std::string& what) {
    if (options.progress)
      std::fprintf(stderr, "[morphbench %6.1f s] %s: %s\n", msSince(started) / 1000.0, workload.name().c_str(),
                   what.c_str());
  };

  WorkloadResult result;
  result.name = workload.name();
  result.description = workload.description();
  result.vertices = workload.vertices();
  result.targets = workload.targets();
  // An animated workload's active set changes per frame: its figures are the means over the
  // measured frames (rounded), which is what the throughput divides by.
  {
    std::uint64_t targets = 0, deltas = 0;
    for (std::uint32_t f = options.warmup; f < total; ++f) {
      targets += workload.activeTargets(f);
      deltas += workload.activeDeltas(f);
      if (!workload.animated()) break;
    }
    const std::uint64_t n = workload.animated() ? options.frames : 1;
    result.activeTargets = static_cast<std::uint32_t>((targets + n / 2) / n);
    result.activeDeltas = (deltas + n / 2) / n;
  }
  result.density = workload.density();

  progress("uploading");
  std::vector<sm::MorphEvaluator> evaluators;
  for (const Part& part : parts) evaluators.emplace_back(device, *part.mesh);

  std::vector<MethodState> states;
  for (MorphMethod method : options.methods) {
    MethodState& m = states.emplace_back();
    m.method = method;
    try {
      for (std::size_t p = 0; p < parts.size(); ++p) {
        const sm::MorphMesh& mesh = *parts[p].mesh;
        sm::DrawItem item{&evaluators[p], nullptr, parts[p].world, parts[p].baseColor, parts[p].texture, method};
        if (method == MorphMethod::Sparse) {
          m.instances.push_back(evaluators[p].createInstance());
        }
        if (method == MorphMethod::DenseCompute || method == MorphMethod::DenseAttribute) {
          m.dense.push_back(std::make_unique<sm::DenseMorphTargets>(device, mesh, sm::DenseOptions{options.binding}));
          item.dense = m.dense.back().get();
        }
        if (method == MorphMethod::Cpu) {
          m.cpu.push_back(std::make_unique<sm::CpuMorphTargets>(device, mesh, options.cpuThreads));
          item.cpu = m.cpu.back().get();
        }
        m.items.push_back(item);
      }
      for (std::size_t p = 0; p < m.instances.size(); ++p) m.items[p].instance = &m.instances[p];
    } catch (const sm::Error& e) {
      m.skipped = e.what();
      m.instances.clear();
      m.dense.clear();
      m.cpu.clear();
      m.items.clear();
      progress(std::string(sm::methodName(method)) + " skipped: " + e.what());
    }
  }

  sm::OffscreenRenderer renderer(device, options.render);
  sm::Bounds framing;
  {
    const auto w = workload.weightsAt(0);
    for (std::size_t p = 0; p < parts.size(); ++p) {
      framing.add(sm::conservativeBounds(*parts[p].mesh, w[p]).transformed(parts[p].world));
    }
  }
  auto lastReport = std::chrono::steady_clock::now();
  std::vector<std::vector<float>> weights;
  // Each round runs the methods in a new order (seeded, so runs repeat): a method never always
  // follows the same one, whose leftovers (caches, sleeping threads) would bias it.
  std::vector<std::size_t> order(states.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::mt19937 shuffle(12345);
  for (std::uint32_t f = 0; f < total; ++f) {
    weights = workload.weightsAt(f);
    std::shuffle(order.begin(), order.end(), shuffle);
    for (std::size_t index : order) {
      MethodState& m = states[index];
      if (!m.skipped.empty()) continue;
      const auto t0 = std::chrono::steady_clock::now();
      setWeights(m, weights);
      const double hostMs = msSince(t0);
      const sm::FrameTimings t = renderer.drawFrame(m.items, framing);
      if (f < options.warmup) continue;
      const double morphMs = m.method == MorphMethod::Cpu ? hostMs : t.morphMs;
      m.morph.push_back(morphMs);
      m.draw.push_back(t.drawMs);
      m.frame.push_back(morphMs + t.drawMs);
      m.wall.push_back(hostMs + t.wallMs);
    }
    if (f >= options.warmup) {
      const MethodState* none = nullptr;
      for (const MethodState& m : states) {
        if (m.method == MorphMethod::None && m.skipped.empty()) none = &m;
      }
      for (MethodState& m : states) {
        if (none && m.skipped.empty()) m.cost.push_back(m.frame.back() - none->frame.back());
      }
    }
    if (msSince(lastReport) > 2000.0) {
      lastReport = std::chrono::steady_clock::now();
      progress("frame " + std::to_string(f + 1) + " of " + std::to_string(total));
    }
  }

  progress("checking against the CPU reference");
  std::vector<sm::ReferencePose> reference;
  std::vector<sm::PrecisionBound> bounds;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    reference.push_back(sm::evaluateReference(*parts[p].mesh, weights[p]));
    bounds.push_back(sm::precisionBound(*parts[p].mesh, weights[p]));
  }
  for (MethodState& m : states) {
    MethodResult r;
    r.method = m.method;
    r.skipped = m.skipped;
    if (!m.skipped.empty()) {
      result.methods.push_back(r);
      continue;
    }
    r.morph = statsOf(m.morph);
    r.draw = statsOf(m.draw);
    r.frame = statsOf(m.frame);
    r.wall = statsOf(m.wall);
    r.morphOnHost = m.method == MorphMethod::Cpu;
    r.morphCostMs = statsOf(m.cost).median;
    if (m.method == MorphMethod::Sparse) {
      r.morphBatchedMs = batchedMs(
          context,
          [&](VkCommandBuffer cmd) {
            for (const sm::MorphInstance& instance : m.instances) instance.record(cmd, {.finalize = false});
          },
          20, 7);
    }
    if (m.method == MorphMethod::DenseCompute) {
      r.morphBatchedMs = batchedMs(
          context,
          [&](VkCommandBuffer cmd) {
            for (const auto& dense : m.dense) dense->recordCompute(cmd);
          },
          20, 7);
    }
    if (m.method == MorphMethod::Cpu) r.morphBatchedMs = r.morph.median;
    std::uint64_t slots = 0;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      if (m.method == MorphMethod::Sparse) {
        const sm::EvaluatorMemory mem = evaluators[p].memory();
        r.deviceBytes += mem.deltaBytes + mem.targetTableBytes + mem.instanceBytes;
      }
      if (!m.dense.empty()) {
        r.deviceBytes += m.method == MorphMethod::DenseCompute ? m.dense[p]->deviceBytes() : m.dense[p]->deltaBytes();
        r.boundTargets += static_cast<std::uint32_t>(m.dense[p]->attributeSlots().size());
        r.droppedTargets += m.dense[p]->droppedTargets();
        slots += m.dense[p]->attributeSlots().size() * parts[p].mesh->vertexCount();
      }
      if (!m.cpu.empty()) {
        r.deviceBytes += m.cpu[p]->deviceBytes();
        r.hostBytes += m.cpu[p]->hostBytes();
      }
    }
    const std::uint64_t v = workload.vertices();
    r.bytesPerFrame = bytesPerFrame(m.method, v, result.activeDeltas, result.activeTargets, v ? slots / v : 0);
    if (m.method == MorphMethod::DenseAttribute) r.bytesPerFrame = slots * 16;

    const auto vertices = morphedVertices(context, m, workload, weights);
    bool within = true;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const sm::ReferencePose& ref = reference[p];
      for (std::size_t i = 0; i < vertices[p].size(); ++i) {
        const sm::MorphVertex& gv = vertices[p][i];
        for (int c = 0; c < 3; ++c) {
          const double e = std::fabs(static_cast<double>(gv.position[c]) - ref.positions[i][c]);
          const double tolerance = bounds[p].position + std::ldexp(std::fabs(ref.positions[i][c]), -23);
          r.maxPositionError = std::max(r.maxPositionError, e);
          if (!(e <= tolerance)) within = false;
          r.maxNormalError =
              std::max(r.maxNormalError, std::fabs(static_cast<double>(gv.normal[c]) - ref.normals[i][c]));
        }
      }
      r.positionBound = std::max(r.positionBound, bounds[p].position);
    }
    r.withinBound = within;
    if (m.method == MorphMethod::DenseAttribute) {
      std::uint32_t unbindable = 0;  // parts with more targets than attribute slots
      const std::uint32_t slotLimit = m.dense.front()->attributeSlotLimit();
      for (const Part& part : parts) unbindable += part.mesh->targetCount() > slotLimit;
      if (r.droppedTargets > 0) {
        r.note = "bound the " + std::to_string(r.boundTargets) + " largest-|w| targets, " +
                 std::to_string(r.droppedTargets) + " active ones did not fit (error shown is of that subset)";
      } else if (unbindable > 0) {
        r.note = "cannot bind all " + std::to_string(workload.targets()) + " targets (" +
                 std::to_string(slotLimit) + " attribute slots on this device); bound the " +
                 std::to_string(r.boundTargets) + " active ones instead, largest |w| first";
      } else if (options.binding == sm::AttributeBinding::ActiveTargets) {
        r.note = "bound only the " + std::to_string(r.boundTargets) + " active targets (--dense-binding active)";
      }
    }
    if (m.method == MorphMethod::None) r.note = "the base, unmorphed (error = the whole morph)";
    result.methods.push_back(r);
  }
  progress("reference copy shader and memcpy");
  result.reference = measureReference(device, result.activeDeltas, 20);
  progress("done");
  return result;
}

}  // namespace morphbench
