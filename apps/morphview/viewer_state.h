#pragma once
// What the viewer's panels edit, apart from any window: one slider per target per mesh, mute and
// solo, linked left/right pairs, the slider range; and the --ui-script actions. Pure data, so the
// rules are tested without a display (tests/viewer_state_test.cpp).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <sparsemorph/scene/asset.h>

namespace morphview {

struct TargetControl {
  std::string name;
  float value = 0.0f;
  bool muted = false;
  bool solo = false;
  int partner = -1;  // the mirrored target of the same mesh (_L/_R, Left/Right, .L/.R), or -1
  bool held = false;  // its slider is being dragged: the animation does not move it
};

struct MeshControls {
  std::string mesh;
  std::vector<TargetControl> targets;
};

// The mirrored name of a left/right target ("blink_L" <-> "blink_R", "eyeBlinkLeft" <->
// "eyeBlinkRight", "brow.L" <-> "brow.R"), or "" when the name has no side.
std::string mirroredName(const std::string& name);

class ViewerState {
 public:
  explicit ViewerState(const sparsemorph::MorphAsset& asset);  // sliders at the meshes' default weights

  std::vector<MeshControls>& meshes() { return meshes_; }
  const std::vector<MeshControls>& meshes() const { return meshes_; }

  // Sets one slider (and its partner when pairs are linked), clamped to the slider range.
  void set(std::size_t mesh, std::size_t target, float value);
  // Every mesh's target of that name; false when none has it.
  bool setByName(const std::string& name, float value);
  bool soloByName(const std::string& name, bool solo);
  bool muteByName(const std::string& name, bool muted);
  void resetAll();  // every slider to 0, mute and solo off
  // Sliders follow an animation's weights (one array per mesh), except those being dragged.
  void follow(const std::vector<std::vector<float>>& animated);
  // Named poses: the slider values saved, and put back.
  void savePose(const std::string& name);
  bool recallPose(const std::string& name);
  const std::vector<std::pair<std::string, std::vector<std::vector<float>>>>& poses() const { return poses_; }
  std::vector<std::vector<float>> values() const;  // the sliders as they are (no mute or solo)

  // The weights drawn: muted targets count 0; while any target is solo, only solo targets count.
  std::vector<std::vector<float>> weights() const;
  std::uint32_t activeCount() const;  // nonzero drawn weights, all meshes

  bool linkPairs = true;
  float rangeMin = 0.0f;  // the slider range: 0..1 by default, -1..2 as an option
  float rangeMax = 1.0f;

 private:
  std::vector<MeshControls> meshes_;
  std::vector<std::pair<std::string, std::vector<std::vector<float>>>> poses_;
};

// The part of the window the 3D view is framed and orbits in: the panel, where shown, covers
// window columns [panelX0, panelX1) (pixels); the view takes the wider side it leaves free,
// unless that side is under a quarter of the window (then the whole window, under the panel).
struct ViewArea {
  std::uint32_t x = 0;
  std::uint32_t width = 0;
};
ViewArea freeViewArea(std::uint32_t windowWidth, float panelX0, float panelX1, bool panelShown);

// One line of a --ui-script file:
//   set NAME VALUE | solo NAME | unsolo NAME | mute NAME | unmute NAME | reset | range LO HI
//   method NAME | frames N | resize W H | screenshot FILE | ui on|off
//   play [ANIMATION] | pause | time T | speed S | save POSE | recall POSE
//   export-obj FILE | export-png FILE W H | heat on|off | hover NAME (as if the mouse were on its slider)
//   follow on|off (the view re-framed on the pose every frame: a walking character stays in view)
//   open FILE (as if dropped on the window)
// '#' starts a comment; blank lines are skipped.
struct ScriptAction {
  std::string verb;
  std::string name;  // target, method or file
  float a = 0.0f;
  float b = 0.0f;
  std::uint32_t count = 0;
  int line = 0;
};
// Throws sparsemorph::Error "FILE:LINE: ..." for an unknown verb or a bad argument.
std::vector<ScriptAction> parseScript(const std::string& text, const std::string& source);
std::vector<ScriptAction> loadScript(const std::filesystem::path& file);

}  // namespace morphview
