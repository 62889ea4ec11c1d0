// morphview under Xvfb: it runs a UI script and exits 0 with the validation layer silent; its 3D
// view equals the offscreen renderer's image of the same pose; a slider changes the image and a
// reset restores it bit for bit; a resize recreates the swapchain; bad scripts fail clearly.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/assets/image_io.h>

#include "run_command.h"
#include "sample_files.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;

#ifdef SPARSEMORPH_MORPHVIEW
const std::string kMorphview = SPARSEMORPH_MORPHVIEW;
#else
const std::string kMorphview;
#endif
const std::string kHead = std::string(SPARSEMORPH_SOURCE_DIR) + "/assets/head/head.glb";
// The sanitizer pass preloads the validation layer and lavapipe into every test process (for the
// leak report's module names); GLFW then finds no Vulkan loader. The child needs neither: its
// leak checks are off (X11 and GLFW keep their allocations to exit), AddressSanitizer still
// checks every access.
const std::string kXvfb = "env -u LD_PRELOAD ASAN_OPTIONS=detect_leaks=0 bash " + std::string(SPARSEMORPH_SOURCE_DIR) +
                          "/tests/run_in_xvfb.sh";

class Morphview : public ::testing::Test {
 protected:
  void SetUp() override {
    if (kMorphview.empty()) GTEST_SKIP() << "morphview is not built (it needs libglfw3-dev and libimgui-dev)";
    if (runCommand("command -v Xvfb").exitCode != 0) GTEST_SKIP() << "Xvfb is missing (Debian package xvfb)";
  }
  // morphview in a virtual X display of its own, with validation on (exit 1 on any message).
  CommandResult view(const std::string& args) {
    return runCommand(kXvfb + " " + kMorphview + " " + kHead + " --validation " + args);
  }
  std::string script(const std::string& text) {
    const auto path = dir_.path() / ("script" + std::to_string(scripts_++) + ".txt");
    std::ofstream(path) << text;
    return path.string();
  }
  std::string file(const std::string& name) { return (dir_.path() / name).string(); }

 private:
  TempDir dir_;
  int scripts_ = 0;
};

// The largest difference between two images in 8-bit sRGB steps (what a PNG stores).
int maxStepDifference(const Image& a, const Image& b) {
  const auto encode = [](float linear) { return static_cast<int>(std::lround(encodeSrgb(linear) * 255.0f)); };
  int worst = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    worst = std::max(worst, std::abs(encode(a.rgba[i]) - encode(b.rgba[i])));
  }
  return worst;
}

TEST_F(Morphview, ItsViewOfAPoseEqualsTheOffscreenRender) {
  const std::string pose = "--weight jawOpen=0.8 --weight eyeBlinkLeft=1 --size 320x240";
  const CommandResult v = view(pose + " --hide-ui --frames 3 --screenshot " + file("view.png"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  const CommandResult r = runCommand(std::string(SPARSEMORPH_MORPHRENDER) + " " + kHead + " " + pose + " --out " + file("offscreen.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Image a = loadImage(file("view.png"));
  const Image b = loadImage(file("offscreen.png"));
  ASSERT_EQ(a.width, 320u);
  ASSERT_EQ(a.height, 240u);
  ASSERT_EQ(b.width, a.width);
  ASSERT_EQ(b.height, a.height);
  EXPECT_LE(maxStepDifference(a, b), 1) << "the same renderer code, so at most rounding apart";
}

TEST_F(Morphview, AScriptedSliderChangesTheViewAndResetRestoresItBitForBit) {
  const CommandResult v = view("--size 256x192 --ui-script " +
                               script("ui off\nframes 2\nscreenshot " + file("base.png") + "\nset jawOpen 1\nsolo jawOpen\n"
                                      "frames 2\nscreenshot " + file("open.png") + "\nreset\nmethod dense-attribute\n"
                                      "frames 2\nscreenshot " + file("again.png") + "\n"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  const Image base = loadImage(file("base.png"));
  const Image open = loadImage(file("open.png"));
  const Image again = loadImage(file("again.png"));
  EXPECT_NE(open.rgba, base.rgba);
  EXPECT_EQ(again.rgba, base.rgba) << "reset, on another method, draws the base again";
}

TEST_F(Morphview, AResizeRecreatesTheSwapchainWithTheUiDrawn) {
  const CommandResult v = view("--size 320x240 --ui-script " +
                               script("frames 2\nresize 400 300\nframes 3\nscreenshot " + file("resized.png") + "\n"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  EXPECT_THAT(v.output, ::testing::Not(HasSubstr("validation layer reported")));
  const Image shot = loadImage(file("resized.png"));
  EXPECT_EQ(shot.width, 400u);
  EXPECT_EQ(shot.height, 300u);
}

// The animation moves the sliders; a saved pose comes back after the sliders moved; the exports
// are what morphrender writes for the same pose (the same writer and offscreen renderer).
TEST_F(Morphview, AnimationAndPosesFollowTheScriptAndExportLikeMorphrender) {
  const CommandResult v = view(
      "--size 256x192 --ui-script " +
      script("ui off\nframes 1\nscreenshot " + file("rest.png") + "\nplay\nframes 12\nscreenshot " + file("playing.png") +
             "\npause\ntime 0.5\nsave half\nexport-obj " + file("half.obj") + "\nexport-png " + file("half.png") +
             " 200 150\nreset\nrecall half\nframes 1\nscreenshot " + file("recalled.png") + "\ntime 0.5\nframes 1\n"
             "screenshot " + file("timed.png") + "\n"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  EXPECT_NE(loadImage(file("playing.png")).rgba, loadImage(file("rest.png")).rgba) << "the animation moved the face";
  EXPECT_EQ(loadImage(file("recalled.png")).rgba, loadImage(file("timed.png")).rgba) << "the saved pose is time 0.5's";
  const std::string morphrender = std::string(SPARSEMORPH_MORPHRENDER) + " " + kHead + " --time 0.5";
  ASSERT_EQ(runCommand(morphrender + " --size 200x150 --out " + file("offscreen.png")).exitCode, 0);
  ASSERT_EQ(runCommand(morphrender + " --export-obj " + file("offscreen.obj")).exitCode, 0);
  EXPECT_EQ(loadImage(file("half.png")).rgba, loadImage(file("offscreen.png")).rgba);
  const auto slurp = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(slurp(file("half.obj")), slurp(file("offscreen.obj")));
  EXPECT_GT(slurp(file("half.obj")).size(), 1000u);
}

// The heat map of a hovered target: its vertices coloured, the rest grey (the heat map draws
// no texture); off, the textured frame as before.
TEST_F(Morphview, TheHeatMapColoursWhatTheHoveredTargetMoves) {
  const CommandResult v = view("--size 256x256 --method dense-attribute --ui-script " +
                               script("ui off\nframes 1\nscreenshot " + file("base.png") + "\nheat on\nhover jawOpen\nframes 2\nscreenshot " +
                                      file("heat.png") + "\nhover eyeBlinkLeft\nframes 2\nscreenshot " + file("blink.png") +
                                      "\nheat off\nframes 1\nscreenshot " + file("lit.png") + "\n"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  const auto coloured = [](const Image& image) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
      const float r = image.rgba[i], g = image.rgba[i + 1], b = image.rgba[i + 2];
      n += std::max({r, g, b}) - std::min({r, g, b}) > 0.08f;
    }
    return n;
  };
  const std::size_t jaw = coloured(loadImage(file("heat.png")));
  EXPECT_GT(jaw, 200u) << "whatever the method: the heat map draws sparse";
  EXPECT_GT(coloured(loadImage(file("blink.png"))), 0u);
  EXPECT_LT(coloured(loadImage(file("blink.png"))) * 2, jaw) << "a blink moves far less of the face than the jaw";
  EXPECT_EQ(loadImage(file("lit.png")).rgba, loadImage(file("base.png")).rgba);
}

// A file dropped on the window (the `open` action takes the same path): a bad one shows its
// error and the asset stays; a good one replaces it.
TEST_F(Morphview, ADroppedBadFileKeepsTheAssetAndAGoodOneReplacesIt) {
  std::ofstream(file("broken.glb")) << "glTF but not really";
  std::ofstream(file("tetra.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  const CommandResult v = view("--size 200x150 --ui-script " +
                               script("ui off\nframes 1\nscreenshot " + file("before.png") + "\nopen " + file("broken.glb") +
                                      "\nframes 2\nscreenshot " + file("after.png") + "\nopen " + file("tetra.obj") +
                                      "\nframes 2\nscreenshot " + file("tetra.png") + "\n"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  EXPECT_THAT(v.output, HasSubstr("broken.glb"));
  EXPECT_THAT(v.output, HasSubstr("keeping"));
  EXPECT_EQ(loadImage(file("after.png")).rgba, loadImage(file("before.png")).rgba);
  EXPECT_NE(loadImage(file("tetra.png")).rgba, loadImage(file("before.png")).rgba);
}

TEST_F(Morphview, BadScriptsAndFilesFailNamingThemselves) {
  const std::string bad = script("frames 1\nwiggle 3\n");
  CommandResult v = view("--frames 1 --ui-script " + bad);
  EXPECT_EQ(v.exitCode, 1);
  EXPECT_THAT(v.output, HasSubstr(bad + ":2: unknown action 'wiggle'"));
  const std::string unknown = script("set no_such_target 1\n");
  v = view("--ui-script " + unknown);
  EXPECT_EQ(v.exitCode, 1);
  EXPECT_THAT(v.output, HasSubstr(unknown + ":1: no target 'no_such_target'"));
  const CommandResult missing = runCommand(kXvfb + " " + kMorphview + " " + file("absent.glb") + " --frames 1");
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_THAT(missing.output, HasSubstr("absent.glb"));
  const CommandResult usage = runCommand("env -u LD_PRELOAD " + kMorphview + " --frames 0 x.glb");
  EXPECT_EQ(usage.exitCode, 2);
}

}  // namespace
// A skinned character plays its node animation: the skeleton moves the mesh, with the validation
// layer silent.
TEST_F(Morphview, ASkinnedCharacterWalks) {
  REQUIRE_SAMPLES();
  const std::string fox = (test::kSamples / "Fox/glTF-Binary/Fox.glb").string();
  const CommandResult v = view("--size 200x150 --ui-script " +
                               script("ui off\nopen " + fox + "\nframes 1\nscreenshot " + file("still.png") +
                                      "\nplay Walk\nframes 12\nscreenshot " + file("walking.png") + "\n"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  const Image still = loadImage(file("still.png")), walking = loadImage(file("walking.png"));
  std::size_t changed = 0;
  for (std::size_t i = 0; i < still.rgba.size(); i += 4) changed += std::fabs(still.rgba[i] - walking.rgba[i]) > 0.05f;
  EXPECT_GT(changed, 100u) << "the walk should move the fox";
}

// With its panel open the head is framed whole in the part of the window the panel leaves free
// (the panel covers columns 8 to 388 of 800); with the panel off, in the whole window.
TEST_F(Morphview, ThePanelLeavesTheHeadFramedInTheFreePartOfTheWindow) {
  const CommandResult v = view("--size 800x400 --ui-script " +
                               script("frames 2\nscreenshot " + file("panel.png") + "\nui off\nframes 2\nscreenshot " +
                                      file("bare.png") + "\n"));
  ASSERT_EQ(v.exitCode, 0) << v.output;
  // The head's columns: pixels unlike the background (the top-right corner), right of `from`.
  const auto columns = [](const Image& im, std::uint32_t from) {
    const float* corner = &im.rgba[(im.width - 1) * 4];
    std::uint32_t lo = im.width, hi = 0;
    double sum = 0.0, n = 0.0;
    for (std::uint32_t y = 0; y < im.height; ++y) {
      for (std::uint32_t x = from; x < im.width; ++x) {
        const float* p = &im.rgba[(std::size_t(y) * im.width + x) * 4];
        if (std::fabs(p[0] - corner[0]) + std::fabs(p[1] - corner[1]) + std::fabs(p[2] - corner[2]) < 0.02f) continue;
        lo = std::min(lo, x), hi = std::max(hi, x), sum += x, n += 1.0;
      }
    }
    return std::tuple<std::uint32_t, std::uint32_t, double>{lo, hi, n > 0 ? sum / n : -1.0};
  };
  const auto [lo, hi, centre] = columns(loadImage(file("panel.png")), 392);
  EXPECT_GT(lo, 400u) << "the head reaches the panel's edge";
  EXPECT_LT(hi, 790u);
  EXPECT_NEAR(centre, (388 + 800) / 2.0, 40.0);
  const auto [blo, bhi, bare] = columns(loadImage(file("bare.png")), 0);
  EXPECT_NEAR(bare, 400.0, 40.0);
  EXPECT_NEAR(double(bhi - blo), double(hi - lo), 4.0) << "framed by its height in both: the same size";
}

}  // namespace sparsemorph::test
