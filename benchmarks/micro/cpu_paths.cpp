// Google Benchmark micro-benchmarks of the host-side paths that morphbench's frames include or
// that loading pays once: the cpu method's threaded accumulate, the reference evaluator, sparse
// and dense uploads. Run: build/benchmarks/micro_benchmarks. GPU work is
// morphbench's, not measured here.
#include <benchmark/benchmark.h>

#include <memory>

#include <sparsemorph/sparsemorph.h>

namespace {

namespace sm = sparsemorph;

// The face-50 workload of morphbench: 25k vertices, 50 targets, 8% density, 8 active.
const sm::MorphMesh& faceMesh() {
  static const sm::MorphMesh mesh = sm::makeProceduralMesh({.vertices = 25000, .targets = 50, .density = 0.08});
  return mesh;
}
const std::vector<float>& faceWeights() {
  static const std::vector<float> weights = sm::makeRandomWeights(50, 8, 2);
  return weights;
}
sm::Context& context() {
  static sm::Context c(sm::ContextOptions{.validation = sm::Validation::Off});
  return c;
}

void cpuMorph(benchmark::State& state) {
  sm::CpuMorphTargets cpu(context().device(), faceMesh(), static_cast<unsigned>(state.range(0)));
  for (auto _ : state) cpu.setWeights(faceWeights());
  state.SetItemsProcessed(state.iterations() * 16000);  // active deltas per evaluation
}
BENCHMARK(cpuMorph)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

void referenceEvaluate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(sm::evaluateReference(faceMesh(), faceWeights()));
  state.SetItemsProcessed(state.iterations() * 16000);
}
BENCHMARK(referenceEvaluate)->Unit(benchmark::kMicrosecond);

// Validation, quantization, segment packing, upload and pipelines: what a sparse mesh pays once.
void sparseUpload(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(std::make_unique<sm::MorphEvaluator>(context().device(), faceMesh()));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(faceMesh().totalDeltaCount()));
}
BENCHMARK(sparseUpload)->Unit(benchmark::kMillisecond);

// The dense records beside the shared base (uploaded once, as every method shares it).
void denseUpload(benchmark::State& state) {
  const sm::GpuMesh base(context().device(), faceMesh());
  for (auto _ : state) benchmark::DoNotOptimize(std::make_unique<sm::DenseMorphTargets>(base, faceMesh()));
}
BENCHMARK(denseUpload)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
