// lavapipe and SwiftShader, two conformant drivers on every machine of ours (docs/devices.md): the
// bundled head posed by morphrender --export-obj on each gives the same vertices bit for bit (the
// sparse sums are integers, the units powers of two, and the 64-bit build on one is the 32-bit
// build on the other), and its renders agree within the one stated tolerance for another
// driver's raster edges. Skips where Chromium's SwiftShader is not installed.
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/assets/image_io.h>

#include "run_command.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

const std::string kMorphrender = SPARSEMORPH_MORPHRENDER;
const std::filesystem::path kRoot = SPARSEMORPH_SOURCE_DIR;
const std::string kSwiftShader = SPARSEMORPH_SWIFTSHADER_ICD;

// morphrender on one driver: lavapipe (the system's drivers) or SwiftShader (its ICD alone).
CommandResult onDriver(bool swiftshader, const std::string& args) {
  // lavapipe from the system's drivers, whatever this process was given (the suite also runs
  // with SwiftShader's ICD alone).
  const std::string env = swiftshader ? "VK_ICD_FILENAMES='" + kSwiftShader + "' SPARSEMORPH_DEVICE=swiftshader "
                                      : "env -u VK_ICD_FILENAMES -u VK_DRIVER_FILES SPARSEMORPH_DEVICE=llvmpipe ";
  return runCommand("cd '" + kRoot.string() + "' && " + env + "'" + kMorphrender + "' assets/head/head.glb " + args +
                    " --validation 2>&1");
}

std::string fileText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(TwoDrivers, PoseTheHeadBitForBitAndDrawItWithinTheEdgeTolerance) {
  if (!std::filesystem::exists(kSwiftShader)) GTEST_SKIP() << "no SwiftShader at " << kSwiftShader;
  TempDir dir;
  const std::string pose = "--weight jawOpen=0.7 --weight eyeBlinkLeft=1 --weight mouthLeft=-0.4 --weight cheekPuff=1.3";
  for (const bool swiftshader : {false, true}) {
    const std::string name = swiftshader ? "swiftshader" : "lavapipe";
    const CommandResult r = onDriver(swiftshader, pose + " --export-obj '" + (dir.path() / (name + ".obj")).string() +
                                                      "' --out '" + (dir.path() / (name + ".png")).string() + "'");
    if (r.exitCode == 2 && r.output.find("no Vulkan device's name contains") != std::string::npos) {
      GTEST_SKIP() << "no " << name << " here: " << r.output;
    }
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_THAT(r.output, ::testing::HasSubstr(swiftshader ? "SwiftShader" : "llvmpipe"));
  }
  // Every position and normal, written with the digits that give the float back.
  const std::string a = fileText(dir.path() / "lavapipe.obj"), b = fileText(dir.path() / "swiftshader.obj");
  ASSERT_GT(a.size(), 1000000u);
  EXPECT_TRUE(a == b) << "the posed vertices differ between the drivers";
  const Image lp = loadImage(dir.path() / "lavapipe.png"), ss = loadImage(dir.path() / "swiftshader.png");
  const CompareResult within = compareImages(ss, lp, {.edgePixels = kOtherDriverEdgePixels});
  EXPECT_TRUE(within.pass) << within.summary;
  EXPECT_GT(compareImages(ss, lp, {.threshold = 0.5f / 255.0f, .failFraction = 0.0}).failingPixels, 0u)
      << "the drivers' pixels are not identical (so the tolerance is what makes them agree)";
}

}  // namespace
}  // namespace sparsemorph::test
