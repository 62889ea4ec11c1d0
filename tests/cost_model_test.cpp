// The cost model behind `auto` (methods/cost_model.h): the formula, the choice, the cache file.
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/error.h>
#include <sparsemorph/methods/cost_model.h>
#include <sparsemorph/render/cost_calibration.h>
#include <sparsemorph/morph/procedural_mesh.h>

#include "methods/cost_fit.h"  // white box (sparsemorph_testing)

namespace sparsemorph {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

CostModel handModel() {
  CostModel m;
  m.device = "test device driver 1";
  m.attributeSlots = 14;
  m.methods["sparse"] = {0.2, 2e-5, 1e-5, 0.0};
  m.methods["dense-attribute"] = {0.0, 0.0, 0.0, 8e-6};
  m.methods["dense-compute"] = {0.2, 0.0, 3e-6, 8e-6};
  m.methods["cpu"] = {0.02, 3e-6, 7e-6, 0.0};
  return m;
}

TEST(CostModel, PredictsByTheFormulaWithEachMethodsSlots) {
  const CostModel m = handModel();
  const MeshLoad face{25000, 50, 8, 16000};
  const MeshLoad loads[] = {face};
  EXPECT_NEAR(predictCostMs(m, "sparse", loads), 0.2 + 2e-5 * 16000 + 1e-5 * 25000, 1e-12);
  // 50 targets do not fit 14 slots: the active 8 are bound, whatever the binding asked for.
  EXPECT_NEAR(predictCostMs(m, "dense-attribute", loads), 8e-6 * 25000 * 8, 1e-12);
  EXPECT_NEAR(predictCostMs(m, "dense-compute", loads), 0.2 + 3e-6 * 25000 + 8e-6 * 25000 * 8, 1e-12);
  // 14 targets fit: the classic binding binds all of them, the active binding only the active.
  const MeshLoad small[] = {{25000, 14, 4, 8000}};
  EXPECT_NEAR(predictCostMs(m, "dense-attribute", small), 8e-6 * 25000 * 14, 1e-12);
  EXPECT_NEAR(predictCostMs(m, "dense-attribute", small, {{"dense-attribute", {{"binding", "active"}}}}), 8e-6 * 25000 * 4, 1e-12);
  EXPECT_EQ(predictCostMs(m, "unknown", loads), std::numeric_limits<double>::infinity());
  // An idle sparse mesh records nothing; two meshes add up.
  const MeshLoad two[] = {face, {25000, 50, 0, 0}};
  EXPECT_NEAR(predictCostMs(m, "sparse", two), predictCostMs(m, "sparse", loads), 1e-12);
}

TEST(CostModel, ChoosesTheCheapestAndSaysWhy) {
  const CostModel m = handModel();
  const MeshLoad light[] = {{25000, 50, 1, 300}};
  const MethodChoice a = chooseMethod(m, light);
  EXPECT_EQ(a.method, "cpu");
  EXPECT_THAT(a.reason, StartsWith("cpu: predicted"));
  EXPECT_THAT(a.reason, HasSubstr("sparse"));
  EXPECT_THAT(a.reason, HasSubstr("dense-attribute"));
  EXPECT_THAT(a.reason, HasSubstr("cost model of test device"));
  CostModel gpu = m;
  gpu.methods["cpu"] = {5.0, 1e-4, 1e-4, 0.0};  // a device where uploads are dear
  const MeshLoad face[] = {{25000, 50, 8, 16000}};
  EXPECT_EQ(chooseMethod(gpu, face).method, "sparse");
  EXPECT_EQ(chooseMethod(gpu, light).method, "dense-attribute") << "one slot of 25k vertices beats the fixed part";
  const MeshLoad dense[] = {{3000, 4, 1, 3000}};
  gpu.methods["sparse"] = {0.2, 2e-4, 1e-5, 0.0};
  EXPECT_EQ(chooseMethod(gpu, dense).method, "dense-attribute");
}

TEST(CostModel, MeshLoadCountsActiveTargetsLikeTheCompactPass) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 1000, .targets = 4, .density = 0.1, .seed = 2});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const MeshLoad l = meshLoad(mesh, std::vector<float>{0.5f, 0.0f, nan, -0.05f}, 0.01f);
  EXPECT_EQ(l.vertices, 1000u);
  EXPECT_EQ(l.targets, 4u);
  EXPECT_EQ(l.activeTargets, 2u);
  EXPECT_EQ(l.activeDeltas, 200u);
}

TEST(CostModel, TheCacheFileRoundTripsAndBadFilesNameThemselves) {
  const CostModel m = handModel();
  const CostModel back = parseCostModel(serializeCostModel(m), "cache.txt");
  EXPECT_EQ(back.device, m.device);
  EXPECT_EQ(back.attributeSlots, 14u);
  ASSERT_EQ(back.methods.size(), 4u);
  EXPECT_DOUBLE_EQ(back.methods.at("sparse").perDeltaMs, 2e-5);
  EXPECT_DOUBLE_EQ(back.methods.at("dense-compute").perVertexSlotMs, 8e-6);
  for (const char* bad : {"", "sparsemorph cost model 1\n", "sparsemorph cost model 2\n",
                          "sparsemorph cost model 3\nmethod sparse 1 2\n", "sparsemorph cost model 3\nmethod sparse nan 0 0 0\n",
                          "sparsemorph cost model 3\nwhat\n", "sparsemorph cost model 3\ndevice x\n"}) {
    EXPECT_THROW(
        {
          try {
            parseCostModel(bad, "cache.txt");
          } catch (const Error& e) {
            EXPECT_THAT(e.what(), StartsWith("cache.txt: "));
            throw;
          }
        },
        Error)
        << bad;
  }
}

// Samples made from known terms, with the calibration's shape (small and large, sparse and
// dense): rows (1, deltas, vertices, vertices x 8) and their costs.
std::pair<std::vector<std::array<double, 4>>, std::vector<double>> samplesOf(const MethodCostTerms& truth) {
  std::vector<std::array<double, 4>> rows;
  std::vector<double> y;
  for (const auto& [vertices, deltas] : {std::pair{3000.0, 1200.0}, {30000.0, 6000.0}, {30000.0, 96000.0},
                                         {3000.0, 9600.0}, {15000.0, 11250.0}}) {
    rows.push_back({1.0, deltas, vertices, vertices * 8.0});
    y.push_back(truth.fixedMs + truth.perDeltaMs * deltas + truth.perVertexMs * vertices);
  }
  return {rows, y};
}

// Samples made from known terms give those terms back; unused terms stay zero; a term the data
// make negative is refitted as zero.
TEST(CostModel, TheFitRecoversKnownTermsAndNeverGoesNegative) {
  const MethodCostTerms truth{0.15, 2e-5, 4e-6, 0.0};
  const auto [rows, y] = samplesOf(truth);
  const MethodCostTerms sparse = fitCostTerms(rows, y, {true, true, true, false});
  EXPECT_NEAR(sparse.fixedMs, truth.fixedMs, 1e-9);
  EXPECT_NEAR(sparse.perDeltaMs, truth.perDeltaMs, 1e-12);
  EXPECT_NEAR(sparse.perVertexMs, truth.perVertexMs, 1e-12);
  EXPECT_EQ(sparse.perVertexSlotMs, 0.0);

  // Cost falling with size: the per-vertex term would be negative; it is dropped and the rest refitted.
  std::vector<double> falling;
  for (const auto& r : rows) falling.push_back(0.5 - 1e-5 * r[2]);
  const MethodCostTerms f = fitCostTerms(rows, falling, {true, false, true, false});
  EXPECT_EQ(f.perVertexMs, 0.0);
  EXPECT_GT(f.fixedMs, 0.0);
  double inverse = 0.0, inverseSquares = 0.0;
  for (double v : falling) inverse += 1.0 / v, inverseSquares += 1.0 / (v * v);
  EXPECT_NEAR(f.fixedMs, inverse / inverseSquares, 1e-9)
      << "with only the constant left, the fit of relative errors gives the mean weighted by 1 / y^2";
}

// One large sample 20% off (the noise of a shared machine) moves the prediction of a small mesh
// by little: the fit weighs relative errors, not absolute ones.
TEST(CostModel, NoiseOnALargeSampleDoesNotSwampTheSmallOnes) {
  const MethodCostTerms truth{0.005, 2e-5, 4e-6, 0.0};
  const auto [rows, y] = samplesOf(truth);
  const auto predict = [](const MethodCostTerms& t, double vertices, double deltas) {
    return t.fixedMs + t.perDeltaMs * deltas + t.perVertexMs * vertices;
  };
  std::vector<double> noisy = y;
  noisy[2] *= 1.2;
  const MethodCostTerms fit = fitCostTerms(rows, noisy, {true, true, true, false});
  EXPECT_NEAR(predict(fit, 3000.0, 1200.0) / predict(truth, 3000.0, 1200.0), 1.0, 0.1) << "the small mesh, predicted";

  // A small sample measured at about nothing (the noise of a frame difference) does not pull
  // every term to zero: the large meshes are still predicted within 20%.
  std::vector<double> zeroed = y;
  zeroed[0] = -0.004;
  const MethodCostTerms robust = fitCostTerms(rows, zeroed, {true, true, true, false});
  EXPECT_NEAR(predict(robust, 30000.0, 96000.0) / y[2], 1.0, 0.2);
  EXPECT_NEAR(predict(robust, 15000.0, 11250.0) / y[4], 1.0, 0.2);
}

}  // namespace
}  // namespace sparsemorph
