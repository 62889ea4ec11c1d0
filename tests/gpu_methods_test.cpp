// Every morph method against the CPU reference, through the library (gpu_methods_test) and
// through morphbench, whose JSON and CSV output is checked field by field. No timing assertions.
#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gpu_test_support.h"
#include "sample_files.h"
#include "morphbench_binary.h"
#include "run_command.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Weights that activate nothing: the sparse method records no pass and draws the base as
// `none` does; the instance knows it from setWeights, not after mappedWeights.
TEST_F(GpuTest, IdleWeightsSkipTheSparsePassesAndDrawTheBase) {
  MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 4, .density = 0.1, .seed = 3});
  mesh.targets[3].deltas.clear();
  MorphEvaluator evaluator(context().device(), mesh, {.weightThreshold = 0.01f});
  MorphInstance instance = evaluator.createInstance();
  EXPECT_TRUE(instance.idle());
  instance.setWeights(std::vector<float>{0.0f, 0.01f, -0.005f, 5.0f});  // at or below the threshold, or empty
  EXPECT_TRUE(instance.idle());
  instance.setWeights(std::vector<float>{0.0f, 0.0f, -0.02f, 0.0f});
  EXPECT_FALSE(instance.idle());
  instance.setWeights(std::vector<float>(4, 0.0f));
  instance.mappedWeights()[1] = 1.0f;
  EXPECT_FALSE(instance.idle()) << "written through the mapping: the host cannot know";

  const GpuMesh gpu(context().device(), mesh);
  const auto sparse = createMorph("sparse:threshold=0.01", {mesh, gpu});
  sparse->setWeights(std::vector<float>{0.0f, 0.01f, 0.0f, 5.0f});  // at the threshold, or on an empty target
  EXPECT_EQ(sparse->vertexInputs().kind, VertexInputs::Kind::Vertices);
  EXPECT_EQ(sparse->vertexInputs().vertices, gpu.baseVertexBuffer());
  const auto base = sparse->readBack();
  for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) ASSERT_EQ(glm::vec3(base[v].position[0], base[v].position[1], base[v].position[2]), mesh.positions[v]);
  sparse->setWeights(std::vector<float>{0.5f, 0.0f, 0.0f, 0.0f});
  EXPECT_EQ(sparse->vertexInputs().kind, VertexInputs::Kind::Program);  // the fused program: base plus accumulator
}

// auto is a method name every entry point takes: the cheapest candidate by the cost model for the
// setups' typical weights (createMorph, createMorphs, PosedScene alike); without a model, an Error
// saying what to give.
TEST_F(GpuTest, AutoIsResolvedByTheCostModelWhereverAMethodIsNamed) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.2, .seed = 5});
  const GpuMesh gpu(context().device(), mesh);
  EXPECT_THAT([&] { createMorph("auto", {mesh, gpu}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("MethodOptions::costModel")));
  CostModel model;
  model.device = "a test model";
  model.attributeSlots = 14;
  model.methods["sparse"] = {1.0, 0.0, 0.0, 0.0};
  model.methods["cpu"] = {0.5, 1e-3, 0.0, 0.0};  // cheaper than sparse below 500 active deltas
  model.methods["dense-compute"] = {2.0, 0.0, 0.0, 0.0};
  const MethodOptions options{.costModel = &model};
  const std::vector<float> one = {1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};  // 400 deltas
  const std::vector<float> all(6, 1.0f);                                 // 2,400 deltas
  const std::vector<float> idle(6, 0.0f);                                // sparse records nothing
  EXPECT_EQ(resolveMorphMethod("auto", std::vector<MethodSetup>{{mesh, gpu, options, one}}), "cpu");
  EXPECT_EQ(resolveMorphMethod("auto", std::vector<MethodSetup>{{mesh, gpu, options, idle}}), "sparse");
  EXPECT_EQ(resolveMorphMethod("auto", std::vector<MethodSetup>{{mesh, gpu, options}}), "sparse") << "empty: all at 1";
  EXPECT_EQ(createMorph("auto", {mesh, gpu, options, one})->name(), "cpu");
  const auto crowd = createMorphs("auto", std::vector<MethodSetup>(3, {mesh, gpu, options, all}));
  ASSERT_EQ(crowd.size(), 3u);
  EXPECT_EQ(crowd[0]->name(), "sparse");
  EXPECT_EQ(crowd[0]->passGroup(), crowd[2]->passGroup()) << "one batch, as for sparse by name";
  EXPECT_THAT([&] { resolveMorphMethod("magic", {}); }, ::testing::ThrowsMessage<Error>(HasSubstr("auto)")));

  MorphAsset asset;
  asset.source = "auto.test";
  AssetMesh assetMesh;
  AssetPrimitive prim;
  prim.geometry = mesh;
  for (const auto& t : mesh.targets) assetMesh.targetNames.push_back(t.name);
  assetMesh.defaultWeights.assign(6, 0.0f);
  assetMesh.primitives.push_back(std::move(prim));
  asset.meshes.push_back(std::move(assetMesh));
  const PosedScene posed(context().device(), asset,
                         {.method = "auto", .methodOptions = options, .typicalWeights = {one}});
  EXPECT_EQ(posed.method(), "cpu");
  EXPECT_EQ(posed.method(), chooseMethod(model, assetLoads(asset, {one})).method);
  const PosedScene named(context().device(), asset, {.method = "dense-compute"});
  EXPECT_EQ(named.method(), "dense-compute");
}

// The trial settles what the model shortlists on the caller's own meshes: here a model that
// wrongly ranks dense-compute first, on a mesh where it reads 128 dense targets per vertex and
// cpu adds 0.5% of them (frames 3x apart under the validation layer, the morphs 100x: the pick
// does not hang on noise). A shortlist of one, or an idle prediction, is taken as it is, with no
// frames drawn.
TEST_F(GpuTest, AutoByTrialPicksTheCheaperOfTheShortlistOnTheCallersMeshes) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 40000, .targets = 128, .density = 0.005, .seed = 6});
  const GpuMesh gpu(context().device(), mesh);
  CostModel model;
  model.device = "a test model";
  model.methods["dense-compute"] = {0.10, 0.0, 0.0, 0.0};
  model.methods["cpu"] = {0.12, 0.0, 0.0, 0.0};
  model.methods["sparse"] = {5.0, 0.0, 0.0, 0.0};  // past the shortlist (10x): never tried
  const std::vector<float> all(128, 1.0f);
  const std::vector<MethodSetup> setups = {{mesh, gpu, {}, all}};
  const MethodChoice choice = chooseMethodByTrial(context().device(), model, setups,
                                                  {.warmup = 2, .rounds = 7, .minRounds = 7, .maxRounds = 7});
  EXPECT_EQ(choice.method, "cpu") << choice.reason;
  EXPECT_DOUBLE_EQ(choice.predictedMs, 0.12);
  EXPECT_THAT(choice.reason, HasSubstr("trial: medians over 7 interleaved rounds"));
  const std::string tried = choice.reason.substr(0, choice.reason.find("; predicted "));
  EXPECT_THAT(tried, HasSubstr("dense-compute "));
  EXPECT_THAT(tried, Not(HasSubstr("sparse ")));
  EXPECT_THAT(choice.reason, HasSubstr("predicted dense-compute: predicted 0.100 ms"));
  ASSERT_EQ(choice.ranked.size(), 3u);
  EXPECT_EQ(choice.ranked[0].first, "dense-compute");
  EXPECT_THAT(choice.reason, Not(HasSubstr("not told apart")));

  // Where the rounds cannot tell the two cheapest apart (here: never, by the option), the model
  // decides between them, and says so.
  const MethodChoice tied = chooseMethodByTrial(context().device(), model, setups,
                                                {.warmup = 2, .rounds = 7, .minRounds = 7, .maxRounds = 7, .apartErrors = 1e9});
  EXPECT_EQ(tied.method, "dense-compute") << tied.reason;
  EXPECT_THAT(tied.reason, HasSubstr("the two cheapest not told apart"));

  model.methods["cpu"].fixedMs = 2.0;  // now past 10x the cheapest: nothing to try
  const MethodChoice alone = chooseMethodByTrial(context().device(), model, setups);
  EXPECT_EQ(alone.method, "dense-compute");
  EXPECT_THAT(alone.reason, Not(HasSubstr("trial")));
  model.methods["cpu"].fixedMs = 0.12;  // an idle pose: every method within noise of zero, as predicted
  const std::vector<float> idle(128, 0.0f);
  const std::vector<MethodSetup> resting = {{mesh, gpu, {}, idle}};
  EXPECT_THAT(chooseMethodByTrial(context().device(), model, resting).reason, Not(HasSubstr("trial")));
  EXPECT_THAT([&] { chooseMethodByTrial(context().device(), model, {}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no meshes")));
}

// Calibration measures every method on this device; the cache then gives the same model back.
TEST_F(GpuTest, TheCostModelIsCalibratedOnceAndCached) {
  TempDir cache;
  setenv("SPARSEMORPH_CACHE_DIR", cache.path().c_str(), 1);
  bool calibrated = false;
  const CostModel model = loadOrCalibrateCostModel(context().device(), &calibrated);
  EXPECT_TRUE(calibrated);
  EXPECT_TRUE(std::filesystem::exists(costModelCachePath(context().device())));
  EXPECT_THAT(model.device, HasSubstr(context().deviceName()));
  EXPECT_EQ(model.attributeSlots, denseAttributeSlots(context().device()));  // 14 of lavapipe's 32 attributes
  for (const MethodInfo& info : morphMethods()) {  // every candidate, by its traits
    if (info.cost.role != AutoRole::Candidate) continue;
    const std::string m(info.name);
    ASSERT_TRUE(model.methods.count(m)) << m;
    const MethodCostTerms& k = model.methods.at(m);
    for (double term : {k.fixedMs, k.perDeltaMs, k.perVertexMs, k.perVertexSlotMs}) {
      EXPECT_TRUE(std::isfinite(term) && term >= 0.0) << m;
    }
  }
  // Which terms come out nonzero depends on this machine's timings (a noisy one can fit a zero),
  // so only the structure is asserted here; the fit itself is tested on known data in cpu_tests.
  EXPECT_EQ(model.methods.at("sparse").perVertexSlotMs, 0.0) << "sparse has no per-slot term";
  EXPECT_EQ(model.methods.at("dense-attribute").perDeltaMs, 0.0) << "dense has no per-delta term";
  const CostModel again = loadOrCalibrateCostModel(context().device(), &calibrated);
  EXPECT_FALSE(calibrated);
  EXPECT_EQ(serializeCostModel(again), serializeCostModel(model));
  // A cache from before a method was added is measured again, so that auto knows the method.
  CostModel older = model;
  older.methods.erase("sparse-vertex");
  {
    std::ofstream out(costModelCachePath(context().device()));
    out << serializeCostModel(older);
  }
  EXPECT_EQ(loadOrCalibrateCostModel(context().device(), &calibrated).methods.count("sparse-vertex"), 1u);
  EXPECT_TRUE(calibrated);
  unsetenv("SPARSEMORPH_CACHE_DIR");
}

TEST_F(GpuTest, DenseComputeAndCpuMatchTheReference) {
  // 3001 vertices: the CPU split into 1, 2 and 3 threads leaves uneven ranges.
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3001, .targets = 12, .density = 0.2, .seed = 21});
  const std::vector<float> weights = makeRandomWeights(12, 7, 5, -1.5f, 2.0f);
  const GpuMesh gpu(context().device(), mesh);
  SKIP_IF_THE_PROFILE_REFUSES(DenseMorphTargets probe(gpu, mesh));
  DenseMorphTargets dense(gpu, mesh);
  dense.setWeights(weights);
  EXPECT_EQ(dense.activeCount(), 7u);
  context().submitAndWait([&](VkCommandBuffer cmd) { dense.recordCompute(cmd); });
  expectWithinBound(mesh, weights, dense.readOutput(), "dense-compute");
  for (unsigned threads : {1u, 2u, 3u}) {
    CpuMorphTargets cpu(context().device(), mesh, threads);
    EXPECT_EQ(cpu.threads(), threads);
    cpu.setWeights(weights);
    expectWithinBound(mesh, weights, cpu.readOutput(), "cpu");
    // Back to rest: exactly the base.
    cpu.setWeights(std::vector<float>(12, 0.0f));
    const auto rest = cpu.readOutput();
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) ASSERT_EQ(rest[v].position[0], mesh.positions[v].x);
  }
  CpuMorphTargets cpu(context().device(), mesh);
  EXPECT_THAT([&] { cpu.setWeights(std::vector<float>(11, 0.0f)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("setWeights")));
}

// Every record of morphbench --json (and every CSV column) has these.
const std::vector<std::string> kJsonFields = {
    "method", "workload", "vertices", "targets", "active", "deltas", "morph_ms_median", "morph_ms_min",
    "morph_ms_max", "draw_ms_median", "draw_ms_min", "draw_ms_max", "frame_ms_median", "frame_ms_min",
    "frame_ms_max", "wall_ms_median", "wall_ms_max", "first_frame_wall_ms", "morph_cost_ms", "wall_cost_ms", "costs_agree", "auto_method", "auto_vs_best", "morph_batched_ms",
    "bytes", "bytes_per_frame", "deltas_per_second", "max_position_error", "position_bound", "within_bound",
    "dropped_targets", "copy_shader_ms", "memcpy_ms", "device", "driver", "dense_targets", "sparse_targets",
    "dense_row_bytes", "sparse_record_bytes", "bytes_per_stored_delta", "stored_deltas"};

// dense-attribute binds every target where they fit the device's slots, else the active ones,
// else the largest |w| of them (and says how many did not fit).
void expectDenseAttributeBinding(const nlohmann::json& rec) {
  const int slots = int(denseAttributeSlots(gpuContext().device())), targets = rec.at("targets").get<int>();
  const int active = rec.at("active").get<int>();
  EXPECT_EQ(rec.at("dropped_targets").get<int>(), targets > slots ? std::max(active - slots, 0) : 0);
  EXPECT_EQ(rec.at("bound_targets").get<int>(), targets <= slots ? targets : std::min(active, slots));
}

TEST(Morphbench, EveryMethodAgreesWithTheReferenceAndTheJsonHasEveryField) {
  REQUIRE_MORPHBENCH();
  TempDir dir;
  const auto json = dir.path() / "out.json";
  const auto csv = dir.path() / "out.csv";
  // Two workloads: 10 targets (all fit dense-attribute's slots) and 20 with 16 active (2 do not).
  const auto r = runCommand("'" + kMorphbench +
                            "' --procedural vertices=3000,targets=10,density=0.1,active=4 --procedural "
                            "vertices=2000,targets=20,density=0.1,active=16 --frames 3 --warmup 1 --size 64x64 --quiet "
                            "--validation --json '" +
                            json.string() + "' --csv '" + csv.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::uint32_t slots = denseAttributeSlots(gpuContext().device());  // 14 on lavapipe
  EXPECT_THAT(r.output, HasSubstr("dense-attribute: bound the " + std::to_string(slots) + " largest-|w| targets, " +
                                  std::to_string(16 - std::min(16u, slots)) + " active ones did not fit"));
  if (slots >= 10) EXPECT_THAT(r.output, Not(HasSubstr("cannot bind all 10 targets")));
  EXPECT_THAT(r.output, AllOf(HasSubstr("first frame, wall ms"), HasSubstr("worst frame after warm-up")));
  const nlohmann::json root = readJson(json);
  EXPECT_THAT(root.at("device").get<std::string>(), HasSubstr(gpuContext().deviceName()));
  // What a later --compare needs: the machine, the build, and every measured round's cost.
  EXPECT_FALSE(root.at("machine").at("cpu").get<std::string>().empty());
  EXPECT_GE(root.at("machine").at("cores").get<int>(), 1);
  EXPECT_THAT(root.at("build").at("commit").get<std::string>(), ::testing::MatchesRegex("[0-9a-f]+(\\+dirty)?|unknown"));
  const auto& records = root.at("records");
  std::set<std::string> every;
  for (const MethodInfo& info : morphMethods()) every.emplace(info.name);
  ASSERT_EQ(records.size(), 2 * every.size());  // every method x 2 workloads
  const std::vector<std::string>& fields = kJsonFields;
  std::set<std::string> methods;
  for (const auto& rec : records) {
    for (const std::string& f : fields) ASSERT_TRUE(rec.contains(f)) << "missing " << f << " in " << rec.dump();
    const std::string method = rec.at("method");
    methods.insert(method);
    EXPECT_EQ(rec.at("skipped"), "") << method;
    EXPECT_GT(rec.at("frame_ms_median").get<double>(), 0.0) << method;
    EXPECT_LE(rec.at("frame_ms_min").get<double>(), rec.at("frame_ms_median").get<double>());
    EXPECT_LE(rec.at("frame_ms_median").get<double>(), rec.at("frame_ms_max").get<double>());
    EXPECT_GT(rec.at("first_frame_wall_ms").get<double>(), 0.0) << method;
    if (method != "none") {  // the floor's own cost is 0 by definition and not kept
      ASSERT_EQ(rec.at("wall_cost_samples_ms").size(), 3u) << method;  // --frames 3
      ASSERT_EQ(rec.at("cost_samples_ms").size(), 3u) << method;
      std::vector<double> wall = rec.at("wall_cost_samples_ms");
      std::sort(wall.begin(), wall.end());
      EXPECT_DOUBLE_EQ(wall[1], rec.at("wall_cost_ms").get<double>()) << method << ": the median of its samples";
    }
    EXPECT_LE(rec.at("wall_ms_median").get<double>(), rec.at("wall_ms_max").get<double>()) << method;
    const bool dropped = rec.at("dropped_targets").get<int>() > 0;
    if (method == "none") {
      EXPECT_GT(rec.at("max_position_error").get<double>(), rec.at("position_bound").get<double>());  // unmorphed
    } else if (!dropped) {
      EXPECT_TRUE(rec.at("within_bound").get<bool>()) << rec.dump();
      EXPECT_LE(rec.at("max_position_error").get<double>(), rec.at("position_bound").get<double>() * 1.001 + 1e-6);
      EXPECT_GT(rec.at("bytes").get<double>(), 0.0) << method;
    }
    if (method == "dense-attribute") expectDenseAttributeBinding(rec);
    if (method == "sparse") EXPECT_GT(rec.at("morph_batched_ms").get<double>(), 0.0);
    // The sparse methods say how they stored the targets (every one moves vertices here), and
    // the bytes per stored delta are their rows' and records' bytes over the workload's deltas.
    if (method == "sparse" || method == "sparse-vertex") {
      EXPECT_EQ(rec.at("dense_targets").get<int>() + rec.at("sparse_targets").get<int>(), rec.at("targets").get<int>()) << method;
      const double stored = rec.at("dense_row_bytes").get<double>() + rec.at("sparse_record_bytes").get<double>();
      EXPECT_GT(stored, 0.0) << method;
      EXPECT_NEAR(rec.at("bytes_per_stored_delta").get<double>() * rec.at("stored_deltas").get<double>(), stored, 1e-6 * stored)
          << method;
      EXPECT_GE(rec.at("stored_deltas").get<double>(), rec.at("deltas").get<double>()) << "the active deltas are some of them";
    } else {
      EXPECT_EQ(rec.at("dense_targets").get<int>() + rec.at("sparse_targets").get<int>(), 0) << method;
    }
  }
  EXPECT_EQ(methods, every);
  // The CSV holds the same records under the same names.
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  for (const std::string& f : fields) EXPECT_THAT(header, HasSubstr(f));
  int rows = 0;
  while (std::getline(in, line)) rows += !line.empty();
  EXPECT_EQ(rows, int(records.size()));
}

TEST(Morphbench, SweepsMakeOneWorkloadPerValueAndSummarizeThem) {
  REQUIRE_MORPHBENCH();
  TempDir dir;
  const auto json = dir.path() / "sweep.json";
  const auto r = runCommand("'" + kMorphbench +
                            "' --procedural vertices=2000,targets=8,active=8 --sweep "
                            "density=0.05,0.2 --methods none,sparse,dense-attribute --frames 3 --warmup 1 --size 32x32 "
                            "--quiet --json '" +
                            json.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("== sweep over density"));
  EXPECT_THAT(r.output, HasSubstr("crossover"));
  const auto records = readJson(json).at("records");
  ASSERT_EQ(records.size(), 6u);
  EXPECT_LT(records[1].at("deltas").get<double>(), records[4].at("deltas").get<double>());  // 5% then 20%
}

// --instances N: a crowd of N copies, each its own morph and pose, checked like one.
TEST(Morphbench, InstancesMakeACrowdOfIndependentlyPosedCopies) {
  REQUIRE_MORPHBENCH();
  TempDir dir;
  const auto json = dir.path() / "crowd.json";
  const auto r = runCommand("'" + kMorphbench +
                            "' --procedural vertices=2000,targets=6,density=0.1,active=2 --instances 3 --frames 2 "
                            "--warmup 1 --size 32x32 --methods none,sparse,cpu --no-auto --quiet --json '" +
                            json.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("3 instances"));
  const nlohmann::json root = readJson(json);
  for (const auto& rec : root.at("records")) {
    EXPECT_EQ(rec.at("vertices").get<int>(), 6000);
    EXPECT_EQ(rec.at("targets").get<int>(), 18);
    EXPECT_EQ(rec.at("active").get<int>(), 6);
    EXPECT_EQ(rec.at("deltas").get<int>(), 1200);
    if (rec.at("method") != "none") EXPECT_TRUE(rec.at("within_bound").get<bool>()) << rec.dump();
  }
  const auto bad = runCommand("'" + kMorphbench + "' --instances 0");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_THAT(bad.output, HasSubstr("--instances takes an integer from 1 to 4096"));
}

// --epsilon applies to the last --asset: fewer deltas, said in the workload's description, and
// every method still within the precision bound of the pruned mesh.
TEST(Morphbench, EpsilonPrunesTheAssetAndSaysSo) {
  REQUIRE_MORPHBENCH();
  TempDir dir;
  const auto json = dir.path() / "pruned.json";
  const std::string head = std::string(SPARSEMORPH_SOURCE_DIR) + "/assets/head/head.glb";
  const std::string common = " --active 6 --methods none,sparse,cpu --frames 2 --warmup 1 --size 32x32 --no-auto --quiet";
  const auto plain = runCommand("'" + kMorphbench + "' --asset '" + head + "'" + common);
  const auto r = runCommand("'" + kMorphbench + "' --asset '" + head + "' --epsilon 0.5%" + common + " --json '" +
                            json.string() + "'");
  ASSERT_EQ(plain.exitCode, 0) << plain.output;
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(0.5% of the diagonal): dropped "));
  EXPECT_THAT(plain.output, Not(HasSubstr("dropped")));
  const nlohmann::json root = readJson(json);  // kept alive for the loop
  for (const auto& rec : root.at("records")) {
    if (rec.at("method") != "none") EXPECT_TRUE(rec.at("within_bound").get<bool>()) << rec.dump();
  }
}

TEST(Morphbench, AnAssetPosedByActiveTargetsAtAGivenWeight) {
  REQUIRE_MORPHBENCH();
  TempDir dir;
  const auto json = dir.path() / "head.json";
  const std::string head = std::string(SPARSEMORPH_SOURCE_DIR) + "/assets/head/head.glb";
  const auto r = runCommand("'" + kMorphbench + "' --asset '" + head + "' --active 3 --active-weight 0.75 --methods "
                            "none,sparse,cpu --frames 2 --warmup 1 --size 32x32 --quiet --json '" + json.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("active=3 random targets (seed 1) at weight 0.75"));
  const auto records = readJson(json).at("records");
  ASSERT_EQ(records.size(), 3u);
  for (const auto& rec : records) {
    EXPECT_EQ(rec.at("vertices"), 25773);
    EXPECT_EQ(rec.at("active"), 3);
    if (rec.at("method") != "none") EXPECT_TRUE(rec.at("within_bound").get<bool>()) << rec.dump();
  }
}

// A skinned asset posed by --active keeps its skin: the joints are the file's rest pose (a Ready
// Player Me avatar failed here with "vertex 0 names joint 7 of 0"), and every method is checked
// against the reference, skinned.
TEST(Morphbench, ASkinnedAssetPosedByActiveTargetsIsSkinned) {
  REQUIRE_MORPHBENCH();
  REQUIRE_SAMPLES();
  TempDir dir;
  const auto json = dir.path() / "godette.json";
  const std::string vrm = (test::kSamples / "Godette_VRM/Godette_vrm_v4.vrm").string();
  const auto r = runCommand("'" + kMorphbench + "' --asset '" + vrm + "' --active 4 --methods "
                            "none,sparse,sparse-vertex,cpu --frames 2 --warmup 1 --size 32x32 --no-auto --quiet --json '" +
                            json.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto records = readJson(json).at("records");
  ASSERT_EQ(records.size(), 4u);
  for (const auto& rec : records) {
    EXPECT_TRUE(rec.at("skinned").get<bool>()) << rec.dump();
    if (rec.at("method") != "none") EXPECT_TRUE(rec.at("within_bound").get<bool>()) << rec.dump();
  }
}

TEST(Morphbench, BadArgumentsAndFilesGetClearErrors) {
  REQUIRE_MORPHBENCH();
  auto expectError = [](const std::string& args, const std::string& message, int code = 2) {
    const auto r = runCommand("'" + kMorphbench + "' " + args);
    EXPECT_EQ(r.exitCode, code) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << args;
  };
  expectError("--procedural vertices=abc", "vertices=abc is not a non-negative integer");
  expectError("--procedural colour=3", "unknown key 'colour' (vertices, targets, density, active, seed, weight, joints)");
  expectError("--procedural density=1.5", "density=1.5 is not in (0, 1]");
  expectError("--procedural density=0.6-0.2", "density=LO-HI needs LO < HI <= 1");
  expectError("--procedural targets=4,active=9", "active=9 is more than targets=4");
  expectError("--preset huge", "unknown --preset 'huge' (face-14, face-50, arkit, scan, crowd, large, character, all)");
  expectError("--methods sparse,magic", "unknown method 'magic'");
  expectError("--asset /nonexistent/x.glb --no-auto", "/nonexistent/x.glb: cannot open the file (no such file)", 1);
  expectError("--asset a.glb --sweep density=0.1", "needs a procedural workload");
  expectError("--preset arkit --active 3", "applies to an --asset");
  expectError("--frames 0", "--frames takes an integer from 1 to 100000, not '0'");
  expectError("--frames abc", "--frames takes an integer from 1 to 100000, not 'abc'");
  expectError("--asset a.glb --active 2 --active-weight 0", "--active-weight needs a finite, nonzero number");
  expectError("--procedural weight=0", "weight=0 must be nonzero");
  expectError("--device no-such-gpu --no-auto", "no Vulkan device's name contains 'no-such-gpu'");
  {  // Nothing to measure is refused, not measured: no targets; --animate without an animation.
    TempDir dir;
    const auto base = dir.write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    dir.write("set/up.obj", "v 0 0 1\nv 1 0 0\nv 0 1 0\n");
    expectError("--asset '" + base.string() + "' --no-auto --frames 1", "flat.obj: the asset has no morph targets: nothing to measure");
    expectError("--asset '" + base.string() + "' --targets '" + (dir.path() / "set").string() + "' --animate --no-auto --frames 1",
                "--animate: the asset has no animation");
  }
  // A target the file does not have is bad usage, as in morphrender; the pose options before any
  // workload pose the bundled head.
  expectError("--weight jawOpn=1 --no-auto --frames 1", "did you mean 'jawOpen'?");
  const std::string quick = " --methods none,cpu --no-auto --quiet --frames 2 --warmup 1 --size 32x32";
  const auto head = runCommand("'" + kMorphbench + "' --weight jawOpen=1" + quick);
  EXPECT_EQ(head.exitCode, 0) << head.output;
  EXPECT_THAT(head.output, HasSubstr("head: head.glb, weights from the file and --weight"));
  EXPECT_THAT(head.output, HasSubstr("1 active"));
  // The base spec's active count follows a smaller target count where none is given.
  const auto few = runCommand("'" + kMorphbench + "' --procedural vertices=1000,targets=4" + quick);
  EXPECT_EQ(few.exitCode, 0) << few.output;
  EXPECT_THAT(few.output, HasSubstr("4 targets (8.0% mean density), 4 active"));
}

}  // namespace
}  // namespace sparsemorph::test

namespace sparsemorph::test {
namespace {

// Each method's settings are its own: written after its name or given per method in
// MethodOptions::settings, checked by the method (an unknown key or a bad value is an Error
// naming the method and what it takes), and another method's settings do not reach it.
TEST_F(GpuTest, MethodSettingsAreTheMethodsOwnAndChecked) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 400, .targets = 4, .density = 0.3, .seed = 31});
  const GpuMesh gpu(context().device(), mesh);
  using ::testing::HasSubstr;
  using ::testing::ThrowsMessage;
  EXPECT_THAT([&] { createMorph("dense-attribute:bindng=active", {mesh, gpu}); },
              ThrowsMessage<Error>(HasSubstr("'dense-attribute' takes no setting 'bindng' (it takes binding=all|active, layout=classic|packed)")));
  EXPECT_THAT([&] { createMorph("dense-attribute:layout=wide", {mesh, gpu}); },
              ThrowsMessage<Error>(HasSubstr("layout takes classic|packed, not 'wide'")));
  EXPECT_THAT([&] { createMorph("cpu:threads=many", {mesh, gpu}); },
              ThrowsMessage<Error>(HasSubstr("threads takes a number from 0 to 1024, not 'many'")));
  EXPECT_THAT([&] { createMorph("dense-attribute:layout", {mesh, gpu}); },
              ThrowsMessage<Error>(HasSubstr("'layout' is not key=value")));
  EXPECT_THAT([&] { createMorph("none:x=1", {mesh, gpu}); }, ThrowsMessage<Error>(HasSubstr("(it takes no settings)")));
  EXPECT_TRUE(isMorphMethodName("dense-attribute:layout=packed"));
  EXPECT_FALSE(isMorphMethodName("magic:layout=packed"));

  const MethodSpec spec = parseMethodSpec("dense-attribute:binding=active,layout=packed");
  EXPECT_EQ(spec.name, "dense-attribute");
  EXPECT_EQ(spec.settings, (MethodSettings{{"binding", "active"}, {"layout", "packed"}}));

  // Per method through the options: the spec wins over them; another method's do not reach it.
  const std::vector<float> two = {1.0f, 0.5f, 0.0f, 0.0f};
  MethodOptions options;
  options.settings["dense-attribute"] = {{"binding", "all"}};
  options.settings["cpu"] = {{"threads", "2"}};
  const auto all = createMorph("dense-attribute", {mesh, gpu, options});
  const auto active = createMorph("dense-attribute:binding=active", {mesh, gpu, options});
  const auto sparse = createMorph("sparse", {mesh, gpu, options});
  for (MeshMorph* m : {all.get(), active.get(), sparse.get()}) m->setWeights(two);
  EXPECT_EQ(all->report().detail("bound targets"), 4.0);
  EXPECT_EQ(active->report().detail("bound targets"), 2.0);
  EXPECT_EQ(all->vertexInputs().program->attributes.size(), 8u);
}

}  // namespace
}  // namespace sparsemorph::test
