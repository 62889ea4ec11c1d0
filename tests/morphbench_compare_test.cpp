// morphbench --compare's statistics and its comparison of two runs (benchmarks/morphbench/
// significance.h, compare_runs.h), on samples whose answers are known.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sparsemorph/error.h>

#include "compare_runs.h"
#include "significance.h"
#include "temp_dir.h"

namespace morphbench {
namespace {

using ::testing::HasSubstr;

TEST(Significance, MannWhitneyMatchesTheNormalApproximationsKnownValues) {
  // Fully separated samples of five: U = 0; scipy.stats.mannwhitneyu(a, b, method="asymptotic")
  // gives p = 0.012186 (continuity-corrected).
  const std::vector<double> low = {1, 2, 3, 4, 5}, high = {6, 7, 8, 9, 10};
  const RankTest t = mannWhitneyU(low, high);
  EXPECT_DOUBLE_EQ(t.u, 0.0);
  EXPECT_NEAR(t.z, -2.50672, 1e-5);
  EXPECT_NEAR(t.p, 0.012186, 1e-6);
  EXPECT_DOUBLE_EQ(mannWhitneyU(high, low).u, 25.0);  // U1 + U2 = n1 n2
  EXPECT_NEAR(mannWhitneyU(high, low).p, t.p, 1e-12);
  // Ties take the mean rank and shrink the variance: U = 2.5, p = 0.13666.
  const RankTest tied = mannWhitneyU(std::vector<double>{1, 2, 2, 3}, std::vector<double>{2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(tied.u, 2.5);
  EXPECT_NEAR(tied.p, 0.136658, 1e-6);
  // The same values (any order) differ in nothing; all values equal: no variance, p = 1.
  EXPECT_DOUBLE_EQ(mannWhitneyU(low, std::vector<double>{5, 4, 3, 2, 1}).p, 1.0);
  EXPECT_DOUBLE_EQ(mannWhitneyU(std::vector<double>{2, 2}, std::vector<double>{2, 2, 2}).p, 1.0);
  EXPECT_DOUBLE_EQ(mannWhitneyU({}, low).p, 1.0);
}

TEST(Significance, TheMedianChangesIntervalHoldsTheChange) {
  std::vector<double> base, slower;
  for (int i = 0; i < 40; ++i) {
    base.push_back(1.0 + 0.01 * ((i * 7) % 10));  // 1.00 .. 1.09, median 1.045
    slower.push_back(1.2 * base.back());
  }
  const MedianChange c = medianChange(base, slower);
  EXPECT_NEAR(c.percent, 20.0, 1e-9);
  EXPECT_GT(c.low, 10.0);  // the interval holds +20% and leaves 0 out
  EXPECT_LT(c.high, 30.0);
  EXPECT_LE(c.low, c.percent);
  EXPECT_GE(c.high, c.percent);
  const MedianChange again = medianChange(base, slower);
  EXPECT_EQ(again.low, c.low);  // a fixed seed: the same interval each time
  EXPECT_EQ(medianChange(base, base).percent, 0.0);
  EXPECT_THROW(medianChange(std::vector<double>{0.0, -1.0}, base), std::invalid_argument);
}

// A morphbench --json run of one workload: per method, its wall-cost samples.
nlohmann::json run(const std::string& device, const std::vector<std::pair<std::string, std::vector<double>>>& methods) {
  nlohmann::json root{{"tool", "morphbench"}, {"device", device}, {"records", nlohmann::json::array()}};
  root["records"].push_back({{"workload", "head"}, {"method", "none"}, {"skipped", ""}});
  for (const auto& [method, samples] : methods) {
    root["records"].push_back({{"workload", "head"}, {"method", method}, {"skipped", ""},
                               {"wall_cost_samples_ms", samples}, {"cost_samples_ms", samples}});
  }
  return root;
}

TEST(CompareRuns, SaysFasterSlowerNoChangeAndFreeAndGatesOnSlower) {
  std::vector<double> base, slower, shuffled, faster, free;
  for (int i = 0; i < 30; ++i) {
    base.push_back(1.0 + 0.01 * ((i * 7) % 10));
    slower.push_back(1.25 * base.back());
    faster.push_back(0.8 * base.back());
    free.push_back(0.01 + 0.001 * (i % 3));
  }
  shuffled.assign(base.rbegin(), base.rend());
  const auto a = run("llvmpipe", {{"sparse", base}, {"cpu", base}, {"dense-attribute", base}, {"none-like", free},
                                  {"only-base", base}});
  const auto b = run("llvmpipe", {{"sparse", slower}, {"cpu", shuffled}, {"dense-attribute", faster},
                                  {"none-like", free}});
  CompareOptions options;
  options.failOnSlowerPercent = 30.0;
  RunComparison c = compareRuns(a, "a.json", b, "b.json", options);
  ASSERT_EQ(c.rows.size(), 4u);
  std::map<std::string, const MethodChange*> by;
  for (const MethodChange& m : c.rows) by[m.method] = &m;
  EXPECT_EQ(by.at("sparse")->verdict, "slower");
  EXPECT_NEAR(by.at("sparse")->change->percent, 25.0, 1e-9);
  EXPECT_LT(by.at("sparse")->test.p, 1e-6);
  EXPECT_EQ(by.at("cpu")->verdict, "no change");
  EXPECT_EQ(by.at("dense-attribute")->verdict, "faster");
  EXPECT_EQ(by.at("none-like")->verdict, "free");
  EXPECT_THAT(c.unmatched, ::testing::ElementsAre("head / only-base"));
  // From a cost at or below 0 (a tiny workload under the floor's noise) there is no per cent, and
  // a significant slow-down from it fails any gate.
  std::vector<double> nothing, something;
  for (int i = 0; i < 30; ++i) {
    nothing.push_back(0.01 * ((i * 7) % 10) - 0.05);
    something.push_back(1.0 + 0.01 * (i % 5));
  }
  CompareOptions gate;
  gate.failOnSlowerPercent = 1000.0;
  const RunComparison fromNothing =
      compareRuns(run("llvmpipe", {{"sparse", nothing}}), "a", run("llvmpipe", {{"sparse", something}}), "b", gate);
  ASSERT_EQ(fromNothing.rows.size(), 1u);
  EXPECT_FALSE(fromNothing.rows[0].change.has_value());
  EXPECT_EQ(fromNothing.rows[0].verdict, "slower");
  EXPECT_TRUE(fromNothing.failsGate);
  EXPECT_FALSE(c.failsGate);  // +25% is within the 30% allowed
  options.failOnSlowerPercent = 20.0;
  c = compareRuns(a, "a.json", b, "b.json", options);
  EXPECT_TRUE(c.failsGate);
  EXPECT_TRUE(c.rows[0].method == "cpu" && !c.rows[0].failsGate);  // rows by workload, then method
  const nlohmann::json j = nlohmann::json::parse(comparisonJson(c, options));
  EXPECT_EQ(j.at("rows").size(), 4u);
  EXPECT_TRUE(j.at("fails_gate").get<bool>());
  // Runs of two devices are refused unless allowed.
  EXPECT_THAT([&] { compareRuns(a, "a.json", run("NVIDIA GeForce", {}), "c.json", {}); },
              ::testing::ThrowsMessage<sparsemorph::RequestError>(HasSubstr("a.json ran on 'llvmpipe', c.json on")));
  CompareOptions allowed;
  allowed.allowDifferentDevices = true;
  EXPECT_NO_THROW(compareRuns(a, "a.json", run("NVIDIA GeForce", {}), "c.json", allowed));
}

TEST(CompareRuns, RefusesFilesThatAreNotRunsWithSamples) {
  sparsemorph::test::TempDir dir;
  EXPECT_THAT([&] { readRun((dir.path() / "absent.json").string()); },
              ::testing::ThrowsMessage<sparsemorph::Error>(HasSubstr("absent.json: cannot open the file")));
  const auto notJson = dir.write("broken.json", "{ not json");
  EXPECT_THAT([&] { readRun(notJson.string()); },
              ::testing::ThrowsMessage<sparsemorph::Error>(HasSubstr("broken.json: not a morphbench --json file")));
  nlohmann::json old = run("llvmpipe", {{"sparse", {1.0}}});
  old["records"][1].erase("wall_cost_samples_ms");
  const auto oldFile = dir.write("old.json", old.dump());
  EXPECT_THAT([&] { readRun(oldFile.string()); },
              ::testing::ThrowsMessage<sparsemorph::Error>(HasSubstr("old.json: keeps no per-round samples")));
}

}  // namespace
}  // namespace morphbench
