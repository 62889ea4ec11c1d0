// morphview's panels (App::drawUi), its script actions and its run loop.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "viewer_gpu.h"

namespace morphview {

namespace sm = sparsemorph;

namespace {

// Orbit (left drag), pan (right drag) and frame (F) where the UI does not take the mouse.
void cameraInput(App::Model& model) {
  const ImGuiIO& io = ImGui::GetIO();
  if (!io.WantCaptureMouse) {
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
      model.yaw -= io.MouseDelta.x * 0.4f;
      model.pitch = std::clamp(model.pitch + io.MouseDelta.y * 0.4f, -89.0f, 89.0f);
    }
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) && !model.framing.empty()) {
      const float scale = glm::length(model.framing.max - model.framing.min) * model.zoom * 0.002f;
      model.pan += glm::vec3(-io.MouseDelta.x * scale, io.MouseDelta.y * scale, 0.0f);
    }
  }
  if (!io.WantCaptureKeyboard && ImGui::IsKeyPressed(GLFW_KEY_F)  /* 1.86: keys by GLFW code */) model.frame();
}

// One row per target: mute, solo, the slider (linked pairs follow when linking is on).
void targetRows(ViewerState& state, std::size_t m, const char* filter, std::pair<int, int>& hovered) {
  MeshControls& mesh = state.meshes()[m];
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    TargetControl& target = mesh.targets[t];
    if (filter[0] && target.name.find(filter) == std::string::npos) continue;
    ImGui::PushID(static_cast<int>(t));
    ImGui::Checkbox("M", &target.muted);
    ImGui::SameLine();
    ImGui::Checkbox("S", &target.solo);
    ImGui::SameLine();
    float v = target.value;
    ImGui::SetNextItemWidth(-160.0f);  // room for the target's name
    if (ImGui::SliderFloat(target.name.c_str(), &v, state.rangeMin, state.rangeMax, "%.3f")) state.set(m, t, v);
    target.held = ImGui::IsItemActive();  // a dragged slider overrides the animation until released
    if (ImGui::IsItemHovered()) hovered = {static_cast<int>(m), static_cast<int>(t)};
    ImGui::PopID();
  }
}

// Play, pause, scrub, speed, loop; the sliders follow while it plays.
void animationPanel(App::Model& model) {
  if (model.asset.animations.empty()) {
    ImGui::TextDisabled("no animations");
    return;
  }
  const auto label = [&](int i) {
    const std::string& n = model.asset.animations[static_cast<std::size_t>(i)].name;
    return n.empty() ? "animation " + std::to_string(i) : n;
  };
  const int current = std::max(model.animation, 0);
  if (ImGui::BeginCombo("animation", label(current).c_str())) {
    for (int i = 0; i < static_cast<int>(model.asset.animations.size()); ++i) {
      if (ImGui::Selectable(label(i).c_str(), i == current)) model.animation = i;
    }
    ImGui::EndCombo();
  }
  if (ImGui::Button(model.playing ? "pause" : "play")) {
    if (model.playing) {
      model.playing = false;
    } else {
      model.play("");
    }
  }
  ImGui::SameLine();
  ImGui::Checkbox("loop", &model.loop);
  const sm::WeightAnimation& a = model.asset.animations[static_cast<std::size_t>(current)];
  if (ImGui::SliderFloat("time", &model.time, a.start, a.end, "%.2f s")) {
    model.animation = current;
    model.animate(0.0f, true);
  }
  ImGui::SliderFloat("speed", &model.speed, 0.1f, 4.0f, "%.2fx");
}

}  // namespace

void App::posesPanel() {
  ViewerState& state = model_->state;
  ImGui::InputText("name", poseName_, sizeof poseName_);
  ImGui::SameLine();
  if (ImGui::Button("save") && poseName_[0]) state.savePose(poseName_);
  for (const auto& [name, values] : state.poses()) {
    if (ImGui::Button(("recall " + name).c_str())) state.recallPose(name);
  }
  ImGui::InputText("file", exportPath_, sizeof exportPath_);
  ImGui::InputInt2("png size", exportSize_);
  try {
    if (ImGui::Button("export OBJ")) exportObj(exportPath_);
    ImGui::SameLine();
    if (ImGui::Button("export PNG")) exportPng(exportPath_, exportSize_[0], exportSize_[1]);
  } catch (const std::exception& e) {
    message_ = e.what();
  }
}

void App::exportObj(const std::filesystem::path& path) {
  const auto pose = sm::evaluateAssetPose(gpu_->device(), model_->asset, model_->state.weights());
  std::ofstream out(path, std::ios::binary);
  if (!out) throw sm::Error(path.string() + ": cannot be written");
  sm::writePoseObj(model_->asset, pose, out);
  out.close();
  if (!out) throw sm::Error(path.string() + ": writing failed");
  status_ = "written " + path.string();
}

// The offscreen renderer at any size, framed on the pose as morphrender frames it.
void App::exportPng(const std::filesystem::path& path, int width, int height) {
  sm::RenderSettings settings = options_.render;
  settings.width = static_cast<std::uint32_t>(std::max(width, 1));
  settings.height = static_cast<std::uint32_t>(std::max(height, 1));
  settings.camera.yawDegrees = model_->yaw;
  settings.camera.pitchDegrees = model_->pitch;
  settings.shading = gpu_->shading;
  settings.wireframe = gpu_->wireframe;
  sm::SceneOptions scene;
  scene.method = model_->scenes.front()->method();  // auto as resolved for the scenes on screen
  settings.camera = sm::facingFront(model_->asset, settings.camera);
  const sm::Bounds framing = model_->restFraming();  // as morphrender frames it
  sm::saveImage(sm::renderAssetPose(gpu_->device(), model_->asset, model_->state.weights(), settings, scene, nullptr,
                                    model_->nodeWorlds, nullptr, &framing),
                path);
  status_ = "written " + path.string();
}

// The method in use, switched live; frame time, its history, the morph's cost, active counts.
void App::methodPanel() {
  Model& model = *model_;
  if (ImGui::BeginCombo("method", model.method.c_str())) {
    std::vector<std::string> names;
    for (const sm::MethodInfo& m : sm::morphMethods()) names.emplace_back(m.name);
    names.emplace_back(sm::kAutoMethod);  // the cheapest for the current pose on this device
    for (const std::string& name : names) {
      if (ImGui::Selectable(name.c_str(), name == model.method)) {
        try {
          setMethod(name);
          message_.clear();
        } catch (const std::exception& e) {
          message_ = e.what();
        }
      }
    }
    ImGui::EndCombo();
  }
  if (model.method == sm::kAutoMethod) ImGui::Text("auto picked %s", model.scenes.front()->method().c_str());
  const float mean = frameMs_.empty() ? 0.0f : std::accumulate(frameMs_.begin(), frameMs_.end(), 0.0f) / static_cast<float>(frameMs_.size());
  ImGui::Text("frame %.2f ms (%.0f fps)", mean, mean > 0 ? 1000.0f / mean : 0.0f);
  if (gpu_->morphMs >= 0.0f) {
    // The compute passes; the dense-attribute method morphs while drawing and cpu on the host.
    ImGui::Text("morph %.3f ms GPU, %.3f ms host", gpu_->morphMs, gpu_->setWeightsMs);
  }
  ImGui::Text("%u active targets, %llu active deltas", model.state.activeCount(),
              static_cast<unsigned long long>(activeDeltas()));
  std::vector<float> history(frameMs_.begin(), frameMs_.end());
  ImGui::PlotLines("frame ms", history.data(), static_cast<int>(history.size()), 0, nullptr, 0.0f, FLT_MAX,
                   ImVec2(0, 50));
}

void App::drawUi() {
  Model& model = *model_;
  cameraInput(model);
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(380, 600), ImGuiCond_FirstUseEver);
  ImGui::Begin("morphview");
  ImGui::TextWrapped("%s", model.path.c_str());
  ImGui::Text("%s", gpu_->context->deviceName().c_str());
  if (!message_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.3f, 1.0f), "%s", message_.c_str());
  if (!status_.empty()) ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.5f, 1.0f), "%s", status_.c_str());

  if (ImGui::CollapsingHeader("Method", ImGuiTreeNodeFlags_DefaultOpen)) methodPanel();
  if (ImGui::CollapsingHeader("Animation")) animationPanel(model);
  if (ImGui::CollapsingHeader("Poses")) posesPanel();
  if (ImGui::CollapsingHeader("Display")) {
    bool normals = gpu_->shading == sm::Shading::Normals;
    bool heat = model.heat;
    const bool wire = ImGui::Checkbox("wireframe", &gpu_->wireframe);
    const bool heatChanged = ImGui::Checkbox("heat map of the hovered target", &heat);
    if (ImGui::Checkbox("normals", &normals) || wire || heatChanged) setShading(normals && !heatChanged, heat);
    if (ImGui::Checkbox("vsync", &gpu_->vsync)) gpu_->recreateSwapchain();
    if (ImGui::Button("frame (F)")) model.frame();
    ImGui::SameLine();
    ImGui::Checkbox("follow", &model.follow);
    ImGui::SameLine();
    if (ImGui::Button("reset camera")) {
      model.frame();
      model.yaw = options_.render.camera.yawDegrees;
      model.pitch = options_.render.camera.pitchDegrees;
    }
  }
  std::pair<int, int> hovered = scriptedHover_;
  if (ImGui::CollapsingHeader("Targets", ImGuiTreeNodeFlags_DefaultOpen)) {
    bool wide = model.state.rangeMin < 0.0f;
    if (ImGui::Checkbox("range -1..2", &wide)) {
      model.state.rangeMin = wide ? -1.0f : 0.0f;
      model.state.rangeMax = wide ? 2.0f : 1.0f;
    }
    ImGui::SameLine();
    ImGui::Checkbox("link L/R", &model.state.linkPairs);
    ImGui::SameLine();
    if (ImGui::Button("reset all")) model.state.resetAll();
    char filter[128];
    std::snprintf(filter, sizeof filter, "%s", filter_.c_str());
    if (ImGui::InputText("filter", filter, sizeof filter)) filter_ = filter;
    for (std::size_t m = 0; m < model.state.meshes().size(); ++m) {
      const MeshControls& mesh = model.state.meshes()[m];
      if (mesh.targets.empty()) continue;
      const std::string label = (mesh.mesh.empty() ? "mesh " + std::to_string(m) : mesh.mesh) + " (" +
                                std::to_string(mesh.targets.size()) + " targets)";
      if (ImGui::TreeNodeEx(label.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) {
        targetRows(model.state, m, filter, hovered);
        ImGui::TreePop();
      }
    }
  }
  model.hoveredMesh = hovered.first;
  model.hoveredTarget = hovered.second;
  const float scale = ImGui::GetIO().DisplayFramebufferScale.x;  // the view is framed beside the panel
  panelX0_ = ImGui::GetWindowPos().x * scale;
  panelX1_ = (ImGui::GetWindowPos().x + ImGui::GetWindowSize().x) * scale;
  panelShown_ = !ImGui::IsWindowCollapsed();
  ImGui::End();
}

void App::setShading(bool normals, bool heat) {
  model_->setHeat(gpu_->device(), heat);
  gpu_->shading = heat ? sm::Shading::Heat : normals ? sm::Shading::Normals : sm::Shading::Lit;
  gpu_->makeRenderer();
}

void App::applyAction(const ScriptAction& a) {
  ViewerState& state = model_->state;
  const auto need = [&](bool found) {
    if (!found) throw sm::Error(options_.script.string() + ":" + std::to_string(a.line) + ": no target '" + a.name + "'");
  };
  if (a.verb == "set") {
    need(state.setByName(a.name, a.a));
  } else if (a.verb == "solo" || a.verb == "unsolo") {
    need(state.soloByName(a.name, a.verb == "solo"));
  } else if (a.verb == "mute" || a.verb == "unmute") {
    need(state.muteByName(a.name, a.verb == "mute"));
  } else if (a.verb == "reset") {
    state.resetAll();
  } else if (a.verb == "range") {
    state.rangeMin = a.a;
    state.rangeMax = a.b;
  } else if (a.verb == "method") {
    setMethod(a.name);
  } else if (a.verb == "resize") {
    glfwSetWindowSize(gpu_->window, static_cast<int>(a.a), static_cast<int>(a.b));
  } else if (a.verb == "ui") {
    options_.showUi = a.name == "on";
  } else if (a.verb == "open") {
    dropped_ = a.name;  // as if dropped on the window: opened before the next frame
  } else if (a.verb == "heat") {
    setShading(false, a.name == "on");
  } else if (a.verb == "follow") {
    model_->follow = a.name == "on";
  } else if (a.verb == "hover") {
    scriptedHover_ = {-1, -1};
    for (std::size_t m = 0; m < state.meshes().size() && scriptedHover_.first < 0; ++m) {
      for (std::size_t t = 0; t < state.meshes()[m].targets.size(); ++t) {
        if (state.meshes()[m].targets[t].name == a.name) scriptedHover_ = {static_cast<int>(m), static_cast<int>(t)};
      }
    }
    need(scriptedHover_.first >= 0);
  } else if (a.verb == "play") {
    model_->play(a.name);
  } else if (a.verb == "pause") {
    model_->playing = false;
  } else if (a.verb == "time") {
    if (model_->animation < 0) model_->animation = 0;
    model_->time = a.a;
    model_->animate(0.0f, true);
  } else if (a.verb == "speed") {
    model_->speed = a.a;
  } else if (a.verb == "save") {
    state.savePose(a.name);
  } else if (a.verb == "recall") {
    if (!state.recallPose(a.name)) {
      throw sm::Error(options_.script.string() + ":" + std::to_string(a.line) + ": no saved pose '" + a.name + "'");
    }
  } else if (a.verb == "export-obj") {
    exportObj(a.name);
  } else if (a.verb == "export-png") {
    exportPng(a.name, static_cast<int>(a.a), static_cast<int>(a.b));
  }
}

int App::run() {
  const std::vector<ScriptAction> script = options_.script.empty() ? std::vector<ScriptAction>{} : loadScript(options_.script);
  std::size_t next = 0;
  std::uint32_t pending = 0;  // frames the script asked for
  std::uint32_t rendered = 0;
  std::filesystem::path shot;
  std::vector<float> all;
  for (;;) {
    while (pending == 0 && next < script.size()) {
      const ScriptAction& a = script[next++];
      if (a.verb == "frames") {
        pending = a.count;
      } else if (a.verb == "screenshot") {
        shot = a.name;
        pending = 1;
      } else {
        applyAction(a);
      }
    }
    const bool scripted = !script.empty() && next >= script.size() && pending == 0;
    if ((scripted && options_.frames == 0) || (options_.frames && rendered >= options_.frames)) break;
    const bool last = options_.frames && rendered + 1 == options_.frames;
    const std::filesystem::path* s = !shot.empty() ? &shot : (last && !options_.screenshot.empty() ? &options_.screenshot : nullptr);
    const auto start = std::chrono::steady_clock::now();
    if (!frame(s)) break;
    const float ms = std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - start).count();
    frameMs_.push_back(ms);
    if (frameMs_.size() > 120) frameMs_.pop_front();
    all.push_back(ms);
    shot.clear();
    ++rendered;
    if (pending) --pending;
  }
  // A script's screenshot of its end state (with --frames the last frame already was one).
  if (!options_.screenshot.empty() && options_.frames == 0) frame(&options_.screenshot);
  vkDeviceWaitIdle(gpu_->device().device);
  if (options_.reportFps && !all.empty()) {
    const std::vector<double> frameMs(all.begin(), all.end());
    const double median = sm::median(frameMs);
    std::printf("morphview: %u frames at %ux%u, median %.2f ms (%.1f fps), method %s, on %s\n", rendered,
                gpu_->swapchain->extent().width, gpu_->swapchain->extent().height, median, 1000.0f / median,
                model_->method.c_str(), gpu_->context->deviceName().c_str());
  }
  const sm::Context& c = *gpu_->context;
  if (c.validationEnabled() && c.validationErrors() + c.validationWarnings() > 0) {
    std::fprintf(stderr, "morphview: the validation layer reported %u errors and %u warnings\n", c.validationErrors(),
                 c.validationWarnings());
    return 1;
  }
  return 0;
}

}  // namespace morphview
