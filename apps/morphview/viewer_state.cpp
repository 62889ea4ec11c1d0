#include "viewer_state.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include <sparsemorph/error.h>

namespace morphview {

std::string mirroredName(const std::string& name) {
  // Suffixes in the spellings DCC tools and ARKit use; the first that ends the name wins.
  static const std::array<std::pair<const char*, const char*>, 8> kSides = {{{"_L", "_R"},
                                                                           {"_R", "_L"},
                                                                           {".L", ".R"},
                                                                           {".R", ".L"},
                                                                           {"Left", "Right"},
                                                                           {"Right", "Left"},
                                                                           {"_left", "_right"},
                                                                           {"_right", "_left"}}};
  for (const auto& [side, other] : kSides) {
    const std::string s = side;
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      return name.substr(0, name.size() - s.size()) + other;
    }
  }
  return "";
}

ViewerState::ViewerState(const sparsemorph::MorphAsset& asset) {
  for (const sparsemorph::AssetMesh& mesh : asset.meshes) {
    MeshControls& c = meshes_.emplace_back();
    c.mesh = mesh.name;
    for (std::size_t t = 0; t < mesh.targetNames.size(); ++t) {
      TargetControl& target = c.targets.emplace_back();
      target.name = mesh.targetNames[t];
      target.value = t < mesh.defaultWeights.size() ? mesh.defaultWeights[t] : 0.0f;
    }
    for (TargetControl& target : c.targets) {
      const std::string other = mirroredName(target.name);
      if (other.empty()) continue;
      const auto found = std::find_if(c.targets.begin(), c.targets.end(),
                                      [&](const TargetControl& x) { return x.name == other; });
      if (found != c.targets.end()) target.partner = static_cast<int>(found - c.targets.begin());
    }
  }
}

void ViewerState::set(std::size_t mesh, std::size_t target, float value) {
  if (!std::isfinite(value)) return;
  TargetControl& t = meshes_.at(mesh).targets.at(target);
  t.value = std::clamp(value, rangeMin, rangeMax);
  if (linkPairs && t.partner >= 0) meshes_[mesh].targets[static_cast<std::size_t>(t.partner)].value = t.value;
}

namespace {
template <typename F>
bool forEachNamed(std::vector<MeshControls>& meshes, const std::string& name, F&& f) {
  bool found = false;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    for (std::size_t t = 0; t < meshes[m].targets.size(); ++t) {
      if (meshes[m].targets[t].name != name) continue;
      f(m, t);
      found = true;
    }
  }
  return found;
}
}  // namespace

bool ViewerState::setByName(const std::string& name, float value) {
  return forEachNamed(meshes_, name, [&](std::size_t m, std::size_t t) { set(m, t, value); });
}
bool ViewerState::soloByName(const std::string& name, bool solo) {
  return forEachNamed(meshes_, name, [&](std::size_t m, std::size_t t) { meshes_[m].targets[t].solo = solo; });
}
bool ViewerState::muteByName(const std::string& name, bool muted) {
  return forEachNamed(meshes_, name, [&](std::size_t m, std::size_t t) { meshes_[m].targets[t].muted = muted; });
}

void ViewerState::resetAll() {
  for (MeshControls& m : meshes_) {
    for (TargetControl& t : m.targets) t = {t.name, 0.0f, false, false, t.partner, false};
  }
}

void ViewerState::follow(const std::vector<std::vector<float>>& animated) {
  for (std::size_t m = 0; m < meshes_.size() && m < animated.size(); ++m) {
    for (std::size_t t = 0; t < meshes_[m].targets.size() && t < animated[m].size(); ++t) {
      TargetControl& target = meshes_[m].targets[t];
      if (!target.held) target.value = animated[m][t];
    }
  }
}

std::vector<std::vector<float>> ViewerState::values() const {
  std::vector<std::vector<float>> out;
  for (const MeshControls& m : meshes_) {
    auto& w = out.emplace_back();
    for (const TargetControl& t : m.targets) w.push_back(t.value);
  }
  return out;
}

void ViewerState::savePose(const std::string& name) {
  auto found = std::find_if(poses_.begin(), poses_.end(), [&](const auto& p) { return p.first == name; });
  if (found == poses_.end()) {
    poses_.emplace_back(name, values());
  } else {
    found->second = values();
  }
}

bool ViewerState::recallPose(const std::string& name) {
  const auto found = std::find_if(poses_.begin(), poses_.end(), [&](const auto& p) { return p.first == name; });
  if (found == poses_.end()) return false;
  for (std::size_t m = 0; m < meshes_.size(); ++m) {
    for (std::size_t t = 0; t < meshes_[m].targets.size(); ++t) meshes_[m].targets[t].value = found->second[m][t];
  }
  return true;
}

std::vector<std::vector<float>> ViewerState::weights() const {
  bool anySolo = false;
  for (const MeshControls& m : meshes_) {
    for (const TargetControl& t : m.targets) anySolo = anySolo || t.solo;
  }
  std::vector<std::vector<float>> out;
  for (const MeshControls& m : meshes_) {
    auto& w = out.emplace_back();
    for (const TargetControl& t : m.targets) w.push_back(t.muted || (anySolo && !t.solo) ? 0.0f : t.value);
  }
  return out;
}

std::uint32_t ViewerState::activeCount() const {
  std::uint32_t n = 0;
  for (const auto& mesh : weights()) {
    n += static_cast<std::uint32_t>(std::count_if(mesh.begin(), mesh.end(), [](float w) { return w != 0.0f; }));
  }
  return n;
}

std::vector<ScriptAction> parseScript(const std::string& text, const std::string& source) {
  std::vector<ScriptAction> actions;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    ScriptAction a;
    a.line = number;
    if (!(words >> a.verb)) continue;
    const auto fail = [&](const std::string& what) {
      throw sparsemorph::Error(source + ":" + std::to_string(number) + ": " + what);
    };
    const std::string& v = a.verb;
    if (v == "set") {
      if (!(words >> a.name >> a.a) || !std::isfinite(a.a)) fail("set takes a target name and a finite weight");
    } else if (v == "solo" || v == "unsolo" || v == "mute" || v == "unmute" || v == "method" || v == "screenshot" ||
               v == "save" || v == "recall" || v == "export-obj" || v == "hover" || v == "open") {
      if (!(words >> a.name)) fail(v + " takes a name");
    } else if (v == "play") {
      words >> a.name;  // optional: the animation's name
    } else if (v == "time" || v == "speed") {
      if (!(words >> a.a) || !std::isfinite(a.a)) fail(v + " takes a finite number");
    } else if (v == "export-png") {
      long w = 0, h = 0;
      if (!(words >> a.name >> w >> h) || w < 1 || h < 1 || w > 16384 || h > 16384) {
        fail("export-png takes FILE W H (1 to 16384)");
      }
      a.a = static_cast<float>(w);
      a.b = static_cast<float>(h);
    } else if (v == "range") {
      if (!(words >> a.a >> a.b) || !(a.a < a.b) || !std::isfinite(a.a) || !std::isfinite(a.b)) {
        fail("range takes LO HI with LO < HI");
      }
    } else if (v == "frames") {
      long n = 0;
      if (!(words >> n) || n < 1 || n > 100000) fail("frames takes a count from 1 to 100000");
      a.count = static_cast<std::uint32_t>(n);
    } else if (v == "resize") {
      long w = 0, h = 0;
      if (!(words >> w >> h) || w < 1 || h < 1 || w > 8192 || h > 8192) fail("resize takes W H from 1 to 8192");
      a.a = static_cast<float>(w);
      a.b = static_cast<float>(h);
    } else if (v == "ui" || v == "heat" || v == "follow") {
      if (!(words >> a.name) || (a.name != "on" && a.name != "off")) fail(v + " takes on or off");
    } else if (v != "reset" && v != "pause") {
      fail("unknown action '" + v + "' (set, solo, unsolo, mute, unmute, reset, range, method, frames, resize, "
           "screenshot, ui, play, pause, time, speed, save, recall, export-obj, export-png, heat, hover, open, follow)");
    }
    std::string extra;
    if (words >> extra) fail("unexpected '" + extra + "' after " + v);
    actions.push_back(a);
  }
  return actions;
}

std::vector<ScriptAction> loadScript(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw sparsemorph::Error(file.string() + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parseScript(text.str(), file.string());
}

}  // namespace morphview

namespace morphview {

ViewArea freeViewArea(std::uint32_t windowWidth, float panelX0, float panelX1, bool panelShown) {
  const ViewArea whole{0, windowWidth};
  if (!panelShown || windowWidth == 0) return whole;
  const float w = static_cast<float>(windowWidth);
  const float left = std::clamp(panelX0, 0.0f, w), right = std::clamp(panelX1, left, w);
  const float leftFree = left, rightFree = w - right;
  if (std::max(leftFree, rightFree) < 0.25f * w) return whole;
  if (rightFree >= leftFree) {
    const auto x = static_cast<std::uint32_t>(std::ceil(right));
    return {x, windowWidth - x};
  }
  return {0, static_cast<std::uint32_t>(std::floor(left))};
}

}  // namespace morphview
