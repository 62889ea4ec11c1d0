// The viewer's panel rules without a window (apps/morphview/viewer_state.h): left/right pairs,
// linked sliders, mute and solo, the slider range, and the --ui-script parser's errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/error.h>

#include "viewer_state.h"

namespace morphview {
namespace {

using ::testing::HasSubstr;

sparsemorph::MorphAsset twoMeshes() {
  sparsemorph::MorphAsset asset;
  sparsemorph::AssetMesh face;
  face.name = "face";
  face.targetNames = {"blink_L", "blink_R", "jawOpen", "eyeBlinkLeft", "eyeBlinkRight", "brow.L"};
  face.defaultWeights = {0.0f, 0.0f, 0.25f, 0.0f, 0.0f, 0.0f};
  sparsemorph::AssetMesh teeth;
  teeth.name = "teeth";
  teeth.targetNames = {"jawOpen"};
  asset.meshes = {face, teeth};
  return asset;
}

TEST(ViewerState, MirroredNamesPairLeftAndRightTargets) {
  EXPECT_EQ(mirroredName("blink_L"), "blink_R");
  EXPECT_EQ(mirroredName("eyeBlinkRight"), "eyeBlinkLeft");
  EXPECT_EQ(mirroredName("brow.L"), "brow.R");
  EXPECT_EQ(mirroredName("mouth_left"), "mouth_right");
  EXPECT_EQ(mirroredName("jawOpen"), "");
  EXPECT_EQ(mirroredName("L"), "") << "a side alone is not a pair";
  const ViewerState state(twoMeshes());
  const auto& face = state.meshes()[0].targets;
  EXPECT_EQ(face[0].partner, 1);
  EXPECT_EQ(face[4].partner, 3);
  EXPECT_EQ(face[5].partner, -1) << "brow.R does not exist";
  EXPECT_EQ(face[2].value, 0.25f) << "sliders start at the mesh's default weights";
}

TEST(ViewerState, LinkedPairsMoveTogetherAndTheRangeClamps) {
  ViewerState state(twoMeshes());
  state.set(0, 0, 0.6f);
  EXPECT_EQ(state.meshes()[0].targets[1].value, 0.6f);
  state.linkPairs = false;
  state.set(0, 1, 0.1f);
  EXPECT_EQ(state.meshes()[0].targets[0].value, 0.6f);
  state.set(0, 1, 5.0f);
  EXPECT_EQ(state.meshes()[0].targets[1].value, 1.0f) << "0..1 by default";
  state.rangeMin = -1.0f;
  state.rangeMax = 2.0f;
  state.set(0, 1, -0.5f);
  EXPECT_EQ(state.meshes()[0].targets[1].value, -0.5f);
  EXPECT_TRUE(state.setByName("jawOpen", 0.7f));
  EXPECT_EQ(state.weights()[1][0], 0.7f) << "every mesh with the name";
  EXPECT_FALSE(state.setByName("nothing", 1.0f));
}

TEST(ViewerState, MuteAndSoloDecideTheDrawnWeightsAndResetClearsAll) {
  ViewerState state(twoMeshes());
  state.set(0, 0, 1.0f);  // and blink_R with it
  EXPECT_EQ(state.activeCount(), 3u);  // blinks and the default jawOpen
  state.muteByName("blink_R", true);
  EXPECT_EQ(state.weights()[0][1], 0.0f);
  EXPECT_EQ(state.meshes()[0].targets[1].value, 1.0f) << "muting keeps the slider";
  EXPECT_TRUE(state.soloByName("jawOpen", true));
  EXPECT_EQ(state.weights()[0], (std::vector<float>{0, 0, 0.25f, 0, 0, 0}));
  EXPECT_EQ(state.weights()[1], (std::vector<float>{0.0f}));
  state.resetAll();
  EXPECT_EQ(state.activeCount(), 0u);
  EXPECT_FALSE(state.meshes()[0].targets[2].solo);
  EXPECT_EQ(state.meshes()[0].targets[0].partner, 1) << "pairs survive a reset";
}

TEST(ViewerState, AnimationMovesFreeSlidersAndPosesComeBack) {
  ViewerState state(twoMeshes());
  state.meshes()[0].targets[2].held = true;  // jawOpen is being dragged
  state.follow({{0.1f, 0.2f, 0.9f, 0.4f, 0.5f, 0.6f}, {0.7f}});
  EXPECT_EQ(state.meshes()[0].targets[0].value, 0.1f);
  EXPECT_EQ(state.meshes()[0].targets[2].value, 0.25f) << "a held slider overrides the animation";
  EXPECT_EQ(state.meshes()[1].targets[0].value, 0.7f);
  state.savePose("a");
  state.resetAll();
  EXPECT_FALSE(state.recallPose("b"));
  ASSERT_TRUE(state.recallPose("a"));
  EXPECT_EQ(state.values()[0], (std::vector<float>{0.1f, 0.2f, 0.25f, 0.4f, 0.5f, 0.6f}));
  state.set(0, 0, 1.0f);
  state.savePose("a");  // the same name replaces it
  ASSERT_EQ(state.poses().size(), 1u);
  EXPECT_EQ(state.poses()[0].second[0][0], 1.0f);
}

TEST(ViewerState, ScriptsParseAndBadLinesNameFileAndLine) {
  const auto actions = parseScript("# comment\nset jaw 0.5\n\nframes 10  # ten\nresize 640 480\nui off\nreset\n", "s.txt");
  ASSERT_EQ(actions.size(), 5u);
  EXPECT_EQ(actions[0].name, "jaw");
  EXPECT_EQ(actions[0].a, 0.5f);
  EXPECT_EQ(actions[1].count, 10u);
  EXPECT_EQ(actions[1].line, 4);
  EXPECT_EQ(actions[2].a, 640.0f);
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"jump 1", "s.txt:1: unknown action 'jump'"},
           {"\nset jaw", "s.txt:2: set takes a target name and a finite weight"},
           {"set jaw nan", "finite weight"},
           {"frames 0", "frames takes a count"},
           {"resize 10", "resize takes W H"},
           {"range 1 0", "LO < HI"},
           {"ui maybe", "ui takes on or off"},
           {"reset now", "unexpected 'now' after reset"},
           {"time soon", "time takes a finite number"},
           {"export-png a.png 0 10", "export-png takes FILE W H"},
           {"recall", "recall takes a name"}}) {
    EXPECT_THAT([&] { parseScript(text, "s.txt"); }, ::testing::ThrowsMessage<sparsemorph::Error>(HasSubstr(message)))
        << text;
  }
  EXPECT_THAT([] { loadScript("/nonexistent/script.txt"); },
              ::testing::ThrowsMessage<sparsemorph::Error>(HasSubstr("/nonexistent/script.txt: cannot be read")));
}

// The view beside the panel: the wider free side, the whole window where the panel is hidden,
// collapsed, or leaves less than a quarter of the window on either side.
TEST(ViewerState, TheViewTakesThePartOfTheWindowThePanelLeavesFree) {
  const auto area = [](std::uint32_t w, float x0, float x1, bool shown) {
    const ViewArea a = freeViewArea(w, x0, x1, shown);
    return std::pair<std::uint32_t, std::uint32_t>{a.x, a.width};
  };
  using P = std::pair<std::uint32_t, std::uint32_t>;
  EXPECT_EQ(area(1280, 8, 388, true), P(388, 892));      // the default panel, on the left
  EXPECT_EQ(area(1280, 8, 388, false), P(0, 1280));      // hidden or collapsed
  EXPECT_EQ(area(1280, 900, 1270.5f, true), P(0, 900));  // dragged to the right
  EXPECT_EQ(area(800, 8, 388.4f, true), P(389, 411));    // a fractional edge: the view starts past it
  EXPECT_EQ(area(400, 8, 388, true), P(0, 400));         // wider than 3/4 of the window: under it
  EXPECT_EQ(area(640, -50, 2000, true), P(0, 640));      // past both edges
  EXPECT_EQ(area(0, 8, 388, true), P(0, 0));
  const auto follow = parseScript("follow on\nfollow off\n", "s.txt");
  ASSERT_EQ(follow.size(), 2u);
  EXPECT_EQ(follow[0].name, "on");
  EXPECT_THAT([] { parseScript("follow maybe", "s.txt"); },
              ::testing::ThrowsMessage<sparsemorph::Error>(HasSubstr("follow takes on or off")));
}

}  // namespace
}  // namespace morphview
