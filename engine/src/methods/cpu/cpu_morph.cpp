#include "sparsemorph/methods/cpu/cpu_morph.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "vulkan/gpu_buffer.h"
#include "sparsemorph/error.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"
#include "morph/weights_check.h"

namespace sparsemorph {

namespace {

// Persistent workers: a frame's evaluation must not pay for thread start-up. run() hands every
// worker the same job with its own index and returns when all are done (the caller is worker 0).
class WorkerPool {
 public:
  explicit WorkerPool(unsigned count) {
    for (unsigned i = 1; i < count; ++i) threads_.emplace_back([this, i] { work(i); });
  }
  ~WorkerPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  unsigned size() const { return static_cast<unsigned>(threads_.size()) + 1; }

  void run(const std::function<void(unsigned)>& job) {
    {
      std::lock_guard lock(mutex_);
      job_ = &job;
      pending_ = static_cast<unsigned>(threads_.size());
      ++generation_;
    }
    wake_.notify_all();
    job(0);
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return pending_ == 0; });
    job_ = nullptr;
  }

 private:
  void work(unsigned index) {
    std::uint64_t seen = 0;
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      const std::function<void(unsigned)>* job = job_;
      lock.unlock();
      (*job)(index);
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(unsigned)>* job_ = nullptr;
  unsigned pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
};

struct HostTarget {
  std::vector<std::uint32_t> vertices;  // strictly increasing (validate() checks)
  std::vector<float> deltas;            // 6 per vertex: position xyz, normal xyz
};

}  // namespace

struct CpuMorphTargets::Impl {
  std::string name;
  std::vector<std::string> targetNames;
  std::uint32_t vertexCount = 0;
  std::vector<MorphVertex> base;
  std::vector<HostTarget> targets;
  std::vector<std::pair<std::uint32_t, float>> active;
  std::vector<float> sums;  // 6 per vertex, each worker clears and fills its own range
  vk::GpuBuffer output;
  WorkerPool pool;

  explicit Impl(unsigned threads) : pool(threads) {}

  void evaluateRange(std::uint32_t begin, std::uint32_t end) {
    float* sum = sums.data();
    std::fill(sum + std::size_t(begin) * 6, sum + std::size_t(end) * 6, 0.0f);
    for (const auto& [t, w] : active) {
      const HostTarget& target = targets[t];
      const auto first = std::lower_bound(target.vertices.begin(), target.vertices.end(), begin);
      for (auto it = first; it != target.vertices.end() && *it < end; ++it) {
        const float* d = &target.deltas[std::size_t(it - target.vertices.begin()) * 6];
        float* s = sum + std::size_t(*it) * 6;
        for (int c = 0; c < 6; ++c) s[c] += w * d[c];
      }
    }
    auto* out = static_cast<MorphVertex*>(output.mapped());
    for (std::uint32_t v = begin; v < end; ++v) {
      const float* s = sum + std::size_t(v) * 6;
      MorphVertex m = base[v];
      for (int c = 0; c < 3; ++c) m.position[c] += s[c];
      if (s[3] != 0.0f || s[4] != 0.0f || s[5] != 0.0f) {
        const float n[3] = {m.normal[0] + s[3], m.normal[1] + s[4], m.normal[2] + s[5]};
        const float len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        if (len2 > 0.0f) {
          const float inv = 1.0f / std::sqrt(len2);
          for (int c = 0; c < 3; ++c) m.normal[c] = n[c] * inv;
        }
      }
      out[v] = m;  // sequential writes into the mapped vertex buffer: the upload
    }
  }
};

CpuMorphTargets::CpuMorphTargets(const GpuDevice& device, const MorphMesh& mesh, unsigned threads) {
  validate(mesh);
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, 256u);
  impl_ = std::make_unique<Impl>(threads);
  Impl& d = *impl_;
  d.name = mesh.name.empty() ? std::string("mesh") : mesh.name;
  d.vertexCount = mesh.vertexCount();
  d.base.resize(d.vertexCount);
  for (std::uint32_t v = 0; v < d.vertexCount; ++v) {
    std::memcpy(d.base[v].position, &mesh.positions[v], 12);
    std::memcpy(d.base[v].normal, &mesh.normals[v], 12);
  }
  for (const MorphTarget& t : mesh.targets) {
    d.targetNames.push_back(t.name);
    HostTarget& h = d.targets.emplace_back();
    h.vertices.reserve(t.deltas.size());
    h.deltas.reserve(t.deltas.size() * 6);
    for (const SparseDelta& delta : t.deltas) {
      h.vertices.push_back(delta.vertex);
      h.deltas.insert(h.deltas.end(), {delta.position.x, delta.position.y, delta.position.z, delta.normal.x,
                                       delta.normal.y, delta.normal.z});
    }
  }
  d.sums.resize(std::size_t(d.vertexCount) * 6);
  d.output = vk::GpuBuffer(device, std::max<std::uint64_t>(d.vertexCount, 1) * sizeof(MorphVertex),
                           VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                           vk::MemoryUse::PerFrame, d.name + " CPU-morphed vertices");
  setWeights(std::vector<float>(mesh.targets.size(), 0.0f));
}

CpuMorphTargets::~CpuMorphTargets() = default;

void CpuMorphTargets::setWeights(std::span<const float> weights) {
  Impl& d = *impl_;
  detail::checkWeights(d.name + ": setWeights", d.targetNames.size(), weights,
                       [&](std::size_t i) { return d.targetNames[i]; });
  d.active.clear();
  for (std::uint32_t t = 0; t < weights.size(); ++t) {
    if (weights[t] != 0.0f && !d.targets[t].vertices.empty()) d.active.emplace_back(t, weights[t]);
  }
  const unsigned workers = d.pool.size();
  const std::function<void(unsigned)> job = [&](unsigned index) {
    const std::uint64_t v = d.vertexCount;
    d.evaluateRange(static_cast<std::uint32_t>(v * index / workers),
                    static_cast<std::uint32_t>(v * (index + 1) / workers));
  };
  d.pool.run(job);
}

VkBuffer CpuMorphTargets::outputVertexBuffer() const { return impl_->output.get(); }
std::vector<MorphVertex> CpuMorphTargets::readOutput() const {
  const auto* mapped = static_cast<const MorphVertex*>(impl_->output.mapped());
  return std::vector<MorphVertex>(mapped, mapped + impl_->vertexCount);
}
std::uint32_t CpuMorphTargets::vertexCount() const { return impl_->vertexCount; }
unsigned CpuMorphTargets::threads() const { return impl_->pool.size(); }
std::uint64_t CpuMorphTargets::hostBytes() const {
  std::uint64_t bytes = 0;
  for (const HostTarget& t : impl_->targets) bytes += t.vertices.size() * 4 + t.deltas.size() * 4;
  return bytes;
}
std::uint64_t CpuMorphTargets::deviceBytes() const { return impl_->output.size(); }

}  // namespace sparsemorph
