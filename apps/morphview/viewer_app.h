#pragma once
// morphview's window, device, swapchain, scenes and UI: one App per run.
//
// A frame: recordMorphs for the frame's own scene (each frame in flight has its own morphs, so
// setting weights never waits for the GPU), the 3D view with dynamic rendering into the
// swapchain image, then the UI pass (a VkRenderPass, as Dear ImGui 1.86 needs), present.
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

#include <sparsemorph/sparsemorph.h>

#include "viewer_state.h"

struct GLFWwindow;

namespace sparsemorph {
class HostBuffer;
}

namespace morphview {


struct ViewerOptions {
  std::filesystem::path asset;
  std::vector<std::filesystem::path> targets;  // OBJ targets or their directory (--targets)
  sparsemorph::PoseRequest pose;
  sparsemorph::RenderSettings render;  // width/height: the window's; camera, shading
  sparsemorph::ContextOptions context;
  std::string method = std::string(sparsemorph::kDefaultMethod);  // the first exact method the device takes
  bool vsync = true;
  bool showUi = true;
  std::uint32_t frames = 0;  // 0: until the window closes (or the script ends)
  std::filesystem::path screenshot;  // the last frame
  std::filesystem::path script;
  bool reportFps = false;
};

class App {
 public:
  explicit App(const ViewerOptions& options);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;
  // Runs until the window closes, the frame count is reached or the script ends; returns the
  // exit status (1 when the validation layer reported anything).
  int run();

  struct Gpu;  // window, device, swapchain, frames (viewer_app.cpp)
  struct Model;  // the loaded asset, its controls and scenes

 private:
  bool frame(const std::filesystem::path* screenshot);
  void openDropped();
  void submitAndPresent(VkCommandBuffer cmd, VkSemaphore acquired, VkFence fence, std::uint32_t image);
  void recordFrame(VkCommandBuffer cmd, std::uint32_t image, std::uint32_t slot, const sparsemorph::HostBuffer* shot);
  void drawUi();
  void posesPanel();
  void methodPanel();
  void exportObj(const std::filesystem::path& path);
  void exportPng(const std::filesystem::path& path, int width, int height);
  std::uint64_t activeDeltas() const;  // stored deltas of the targets drawn with nonzero weight
  void applyAction(const ScriptAction& action);
  void load(const std::filesystem::path& asset, const std::vector<std::filesystem::path>& targets);
  void install(sparsemorph::MorphAsset loaded, const std::string& source);  // its scenes replace the current
  void setMethod(const std::string& method);
  void setShading(bool normals, bool heat);

  ViewerOptions options_;
  std::unique_ptr<Gpu> gpu_;
  std::unique_ptr<Model> model_;
  std::string message_;  // the last error (a bad dropped file, a method that cannot hold the asset)
  std::string status_;   // the last export
  std::deque<float> frameMs_;
  std::optional<std::filesystem::path> dropped_;
  std::string filter_;
  std::pair<int, int> scriptedHover_{-1, -1};
  float panelX0_ = 0.0f, panelX1_ = 0.0f;  // the panel's columns in framebuffer pixels, this frame
  bool panelShown_ = false;                 // open, not collapsed to its title bar  // the `hover NAME` action's target (mesh, target)
  std::chrono::steady_clock::time_point lastFrame_ = std::chrono::steady_clock::now();
  char poseName_[64] = "pose";
  char exportPath_[256] = "pose.obj";
  int exportSize_[2] = {1024, 1024};
};

}  // namespace morphview
