// morphbench --compare on two real runs of one binary (the statistics alone:
// morphbench_compare_test.cpp).
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "morphbench_binary.h"
#include "run_command.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;

// Two real runs of one binary compared, then the first with one method's rounds made 5 ms
// slower: the change is found, named and gates; runs of two devices and stray options are refused.
TEST(Morphbench, TwoRunsAreComparedAndASlowerMethodFailsTheGate) {
  REQUIRE_MORPHBENCH();
  TempDir dir;
  const std::string quick = "' --procedural vertices=2000,targets=8,density=0.2,active=3 --methods none,cpu,dense-attribute "
                            "--no-auto --quiet --frames 20 --warmup 2 --size 32x32 --json '";
  for (const char* name : {"a.json", "b.json"}) {
    const auto r = runCommand("'" + kMorphbench + quick + (dir.path() / name).string() + "'");
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  const std::string a = (dir.path() / "a.json").string(), b = (dir.path() / "b.json").string();
  const auto same = runCommand("'" + kMorphbench + "' --compare '" + a + "' '" + b + "' --compare-json '" +
                               (dir.path() / "ab.json").string() + "'");
  ASSERT_EQ(same.exitCode, 0) << same.output;
  EXPECT_THAT(same.output, HasSubstr("Mann-Whitney U two-sided p, alpha 0.05"));
  const nlohmann::json ab = readJson(dir.path() / "ab.json");
  ASSERT_EQ(ab.at("rows").size(), 2u);  // cpu and dense-attribute (the floor is what costs are measured from)
  for (const auto& row : ab.at("rows")) {
    EXPECT_EQ(row.at("base_rounds"), 20u);
    EXPECT_THAT(row.at("verdict").get<std::string>(), ::testing::AnyOf("no change", "faster", "slower", "free"));
  }
  // The base's own rounds 5 ms slower: past any round-to-round noise of a loaded machine (a
  // second run's rounds, doubled, once spread over the base's: p 0.11 under a parallel build).
  nlohmann::json slowed = readJson(a);
  for (auto& record : slowed.at("records")) {
    if (record.at("method") != "dense-attribute") continue;
    for (auto& v : record.at("wall_cost_samples_ms")) v = v.get<double>() + 5.0;
  }
  const auto c = dir.write("c.json", slowed.dump());
  const auto gate = runCommand("'" + kMorphbench + "' --compare '" + a + "' '" + c.string() + "' --fail-on-slower 50");
  EXPECT_EQ(gate.exitCode, 1) << gate.output;
  EXPECT_THAT(gate.output, ::testing::ContainsRegex("dense-attribute .* slower  \\(past --fail-on-slower\\)"));
  EXPECT_THAT(gate.output, HasSubstr("a method got slower than --fail-on-slower allows"));
  slowed["device"] = "another GPU";
  const auto other = dir.write("d.json", slowed.dump());
  const auto devices = runCommand("'" + kMorphbench + "' --compare '" + a + "' '" + other.string() + "'");
  EXPECT_EQ(devices.exitCode, 2) << devices.output;
  EXPECT_THAT(devices.output, HasSubstr("on 'another GPU': --allow-different-devices compares them anyway"));
  EXPECT_EQ(runCommand("'" + kMorphbench + "' --compare '" + a + "' '" + other.string() + "' --allow-different-devices --fail-on-slower 50").exitCode, 1);
  const auto stray = runCommand("'" + kMorphbench + "' --fail-on-slower 5");
  EXPECT_EQ(stray.exitCode, 2);
  EXPECT_THAT(stray.output, HasSubstr("go with --compare"));
  const auto both = runCommand("'" + kMorphbench + "' --compare '" + a + "' '" + b + "' --preset face-14");
  EXPECT_EQ(both.exitCode, 2);
  EXPECT_THAT(both.output, HasSubstr("runs nothing"));
}

}  // namespace
}  // namespace sparsemorph::test
