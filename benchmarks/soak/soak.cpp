// morphsoak: a long run of one evaluator with random weights, NaN and Inf among them (written
// straight into the mapped weights, which the compact pass treats as zero), each evaluation
// submitted and waited for; every --check-every evaluations the result is compared with the CPU
// reference (the non-finite weights as zero) within the stated precision, and the process's RSS
// and the device bytes held are sampled. Exits 1 when a check fails or memory grows.
//
//   morphsoak [--evaluations N] [--check-every K] [--vertices V] [--targets T]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <unistd.h>

#include <sparsemorph/sparsemorph.h>

namespace sm = sparsemorph;

namespace {

// Under AddressSanitizer freed memory sits in its quarantine and its allocator keeps what it
// took, so RSS grows with any churn of allocations: reported there, judged only without it.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kJudgeRss = false;
#else
constexpr bool kJudgeRss = true;
#endif

std::uint64_t rssBytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}

// The largest |gpu - reference| of the finalized positions over the tolerance the evaluator
// guarantees: <= 1 passes.
double worstRatio(const sm::MorphMesh& mesh, const sm::MorphInstance& instance, const std::vector<float>& weights) {
  const sm::ReferencePose ref = sm::evaluateReference(mesh, weights);
  const sm::PrecisionBound bound = sm::precisionBound(mesh, weights);
  const std::vector<sm::MorphVertex> out = instance.readOutput();
  double worst = 0.0;
  for (std::size_t v = 0; v < out.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const double tolerance = sm::precisionTolerance(bound.position, ref.positions[v][c]);
      const double error = std::fabs(double(out[v].position[c]) - ref.positions[v][c]);
      worst = std::max(worst, tolerance > 0 ? error / tolerance : (error > 0 ? INFINITY : 0.0));
      if (!std::isfinite(out[v].position[c])) return INFINITY;
    }
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t evaluations = 100000, checkEvery = 1000;
  std::uint32_t vertices = 20000, targets = 52;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const std::uint64_t v = std::strtoull(argv[i + 1], nullptr, 10);
    if (a == "--evaluations") evaluations = v;
    else if (a == "--check-every") checkEvery = std::max<std::uint64_t>(v, 1);
    else if (a == "--vertices") vertices = static_cast<std::uint32_t>(v);
    else if (a == "--targets") targets = static_cast<std::uint32_t>(v);
    else {
      std::fprintf(stderr, "morphsoak: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  try {
    sm::Context context(sm::ContextOptions{});
    sm::DeviceMemoryBudget budget(1ull << 40);
    sm::GpuDevice device = context.device();
    device.budget = &budget;
    const sm::MorphMesh mesh = sm::makeProceduralMesh({.vertices = vertices, .targets = targets, .density = 0.05, .seed = 7});
    sm::MorphEvaluator evaluator(device, mesh);
    sm::MorphInstance instance = evaluator.createInstance();
    std::mt19937 rng(2026);
    std::uniform_real_distribution<float> weight(-1.5f, 2.0f);
    std::uniform_int_distribution<int> pick(0, 99);
    std::vector<float> asZero(targets, 0.0f);
    const std::uint64_t deviceStart = budget.used();
    std::uint64_t rssFirst = 0, rssLast = 0, rssMax = 0, checks = 0, nonFinite = 0;
    double worst = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t e = 1; e <= evaluations; ++e) {
      std::span<float> mapped = instance.mappedWeights();
      for (std::uint32_t t = 0; t < targets; ++t) {
        const int p = pick(rng);
        float w = p < 85 ? 0.0f : weight(rng);  // a few active targets, as in a face
        if (p == 99) w = std::numeric_limits<float>::quiet_NaN();
        if (p == 98) w = (e & 1) ? INFINITY : -INFINITY;
        mapped[t] = w;
        asZero[t] = std::isfinite(w) ? w : 0.0f;
        nonFinite += !std::isfinite(w);
      }
      context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd); });
      if (e % checkEvery == 0 || e == evaluations) {
        ++checks;
        worst = std::max(worst, worstRatio(mesh, instance, asZero));
        rssLast = rssBytes();
        if (rssFirst == 0) rssFirst = rssLast;
        rssMax = std::max(rssMax, rssLast);
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long long rssGrowth = static_cast<long long>(rssLast) - static_cast<long long>(rssFirst);
    const bool deviceFlat = budget.used() == deviceStart;
    std::printf("morphsoak: %llu evaluations (%llu non-finite weights) in %.1f s, %llu checks against the reference\n",
                static_cast<unsigned long long>(evaluations), static_cast<unsigned long long>(nonFinite), seconds,
                static_cast<unsigned long long>(checks));
    std::printf("morphsoak: worst error / stated tolerance %.3f (<= 1 passes)\n", worst);
    const auto mib = [](auto bytes) { return static_cast<double>(bytes) / 1048576.0; };
    std::printf("morphsoak: RSS at the first check %.1f MiB, at the last %.1f MiB (growth %+.1f MiB, peak %.1f MiB)\n",
                mib(rssFirst), mib(rssLast), mib(rssGrowth), mib(rssMax));
    std::printf("morphsoak: device bytes %llu at the start, %llu at the end (%s)\n",
                static_cast<unsigned long long>(deviceStart), static_cast<unsigned long long>(budget.used()),
                deviceFlat ? "flat" : "GREW");
    if (!kJudgeRss) std::printf("morphsoak: built with AddressSanitizer: RSS growth reported, not judged\n");
    const bool ok = worst <= 1.0 && deviceFlat && (!kJudgeRss || rssGrowth < (16ll << 20));
    if (!ok) std::fprintf(stderr, "morphsoak: FAILED\n");
    return ok ? 0 : 1;
  } catch (const sm::Error& e) {
    std::fprintf(stderr, "morphsoak: %s\n", e.what());
    return 1;
  }
}
