// morphrender --compare as a CI user meets it: a failure's report (actual, expected, difference),
// a missing golden and --accept, warn and fail thresholds checked in their units.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/sparsemorph.h>

#include "run_command.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kRoot = SPARSEMORPH_SOURCE_DIR;
const std::string kMorphrender = SPARSEMORPH_MORPHRENDER;

std::string readText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int run(const std::string& command, std::string* output = nullptr) {
  const CommandResult r = runCommand(command);
  if (output) *output = r.output;
  return r.exitCode;
}

TEST(Morphrender, CompareFailureWritesActualAndDiffAndExitsOne) {
  TempDir report;
  std::string output;
  const std::string command = "cd '" + kRoot.string() + "' && '" + kMorphrender +
                              "' assets/head/head.glb --weight jawOpen=1 --size 256x256 --compare tests/golden/head_base.png"
                              " --report '" + report.path().string() + "'";
  EXPECT_EQ(run(command, &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("FAIL"));
  EXPECT_TRUE(std::filesystem::exists(report.path() / "tests_golden_head_base.actual.png"));
  EXPECT_TRUE(std::filesystem::exists(report.path() / "tests_golden_head_base.diff.png"));
  // The expected image beside them, as the golden's pixels.
  ASSERT_TRUE(std::filesystem::exists(report.path() / "tests_golden_head_base.expected.png"));
  EXPECT_TRUE(compareImages(loadImage(report.path() / "tests_golden_head_base.expected.png"), loadImage(kRoot / "tests/golden/head_base.png"),
                            {.threshold = 1e-6f, .failFraction = 0.0}).pass);
  // Without --report nothing is written: not into the current directory, nor anywhere else.
  TempDir cwd;
  const std::string bare = "cd '" + cwd.path().string() + "' && '" + kMorphrender + "' '" +
                           (kRoot / "assets/head/head.glb").string() + "' --weight jawOpen=1 --size 256x256 --compare '" +
                           (kRoot / "tests/golden/head_base.png").string() + "'";
  EXPECT_EQ(run(bare, &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("give --report DIR"));
  EXPECT_TRUE(std::filesystem::is_empty(cwd.path()));
}

// A missing golden is its own outcome that says how to make it; --accept makes it (or replaces a
// failing one) and the rerun passes with every figure 0: the render and the PNG written from it
// are one image to the comparison. Thresholds are checked against their range, in their units.
TEST(Morphrender, AMissingGoldenSaysHowToMakeItAndAcceptMakesIt) {
  TempDir dir;
  const std::string golden = (dir.path() / "faces" / "ah.png").string();
  std::filesystem::create_directories(dir.path() / "faces");
  const std::string head = "'" + kMorphrender + "' '" + (kRoot / "assets/head/head.glb").string() + "' --size 64x64 ";
  std::string output;
  EXPECT_EQ(run(head + "--weight jawOpen=1 --compare '" + golden + "'", &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("MISSING: no golden at that path; create it from this render with --accept"));
  EXPECT_FALSE(std::filesystem::exists(golden));
  EXPECT_EQ(run(head + "--weight jawOpen=1 --compare '" + golden + "' --accept", &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("ACCEPTED: there was no golden"));
  EXPECT_EQ(run(head + "--weight jawOpen=1 --compare '" + golden + "'", &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("PASS: mean error 0.00000, max error 0.00000, 0 of 4096 pixels"));
  EXPECT_EQ(run(head + "--compare '" + golden + "'", &output), 1) << output;  // the base is not the jaw
  // Within a loose failure but past a tight warning: a pass (exit 0) that says so.
  const std::string junit = (dir.path() / "junit.xml").string();
  EXPECT_EQ(run(head + "--compare '" + golden + "' --fail-threshold 1 --warn-threshold 0.01 --junit '" + junit + "'", &output), 0)
      << output;
  EXPECT_THAT(output, HasSubstr("PASS with a WARNING"));
  std::string xml = readText(junit);
  EXPECT_THAT(xml, HasSubstr("<testsuites tests=\"1\" failures=\"0\""));
  EXPECT_THAT(xml, HasSubstr("<testcase name=\"" + golden + "\" classname=\"morphrender.head\""));
  EXPECT_THAT(xml, HasSubstr("<system-out>WARNING: PASS with a WARNING"));
  // A failure: its message with the figures, and the report's images attached.
  const std::string reportDir = (dir.path() / "report").string();
  EXPECT_EQ(run(head + "--compare '" + golden + "' --report '" + reportDir + "' --junit '" + junit + "'", &output), 1) << output;
  xml = readText(junit);
  EXPECT_THAT(xml, HasSubstr("failures=\"1\""));
  EXPECT_THAT(xml, HasSubstr("<failure message=\"FAIL: mean error"));
  EXPECT_THAT(xml, ::testing::ContainsRegex("\\[\\[ATTACHMENT\\|" + reportDir + "/[^]]*_faces_ah.diff.png\\]\\]"));
  // Named by the golden's path: another folder's ah.png has report files of its own.
  std::filesystem::create_directories(dir.path() / "other");
  std::filesystem::copy_file(golden, dir.path() / "other" / "ah.png");
  EXPECT_EQ(run("cd '" + dir.path().string() + "' && " + head + "--compare other/ah.png --report '" +
                reportDir + "'", &output), 1) << output;
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(reportDir) / "other_ah.diff.png"));
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(reportDir) / "other_ah.html"));
  EXPECT_EQ(run(head + "--compare '" + golden + "' --accept", &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("ACCEPTED: wrote this render over the golden"));
  EXPECT_EQ(run(head + "--compare '" + golden + "'", &output), 0) << output;
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--compare g.png --threshold 2.5", "--threshold: the threshold is per channel on the 0..1 scale"},
           {"--compare g.png --threshold 0", "more than 0 and at most 1, not 0"},
           {"--compare g.png --fail-fraction 5", "--fail-fraction: the fail fraction is the share of pixels"},
           {"--out x.png --report out", "--report, --accept and --junit go with --compare GOLDEN"},
           {"--out x.png --accept", "go with --compare GOLDEN"},
           {"--out x.png --junit j.xml", "go with --compare GOLDEN"},
           {"--out x.png --threshold 0.01", "go with --compare GOLDEN"},
           {"--compare g.png --warn-threshold 0.5", "--warn-threshold: the warn threshold is 0 (no warnings)"},
           {"--compare g.png --warn-fraction -1", "--warn-fraction: the warn fraction is the share"}}) {
    EXPECT_EQ(run(head + args, &output), 2) << args << "\n" << output;
    EXPECT_THAT(output, HasSubstr(message)) << args;
  }
  EXPECT_THAT([] { checkCompareSettings({.threshold = 0.01f, .failFraction = -0.1}); },
              ::testing::ThrowsMessage<RequestError>(HasSubstr("0 to 1 (0.002 = 0.2%)")));
}

}  // namespace
}  // namespace sparsemorph::test
