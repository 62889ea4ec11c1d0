#pragma once
// The parts of morphview's App that own Vulkan and window objects (viewer_app.cpp).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <vulkan/vulkan.h>

#include <sparsemorph/sparsemorph.h>

#include "swapchain.h"
#include "viewer_app.h"

struct GLFWwindow;

namespace morphview {

inline constexpr std::uint32_t kFramesInFlight = 2;

struct App::Gpu {
  GLFWwindow* window = nullptr;
  std::unique_ptr<sparsemorph::Context> context;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  std::unique_ptr<Swapchain> swapchain;
  VkCommandPool pool = VK_NULL_HANDLE;
  struct Frame {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence done = VK_NULL_HANDLE;
    VkSemaphore acquired = VK_NULL_HANDLE;
    VkQueryPool timestamps = VK_NULL_HANDLE;  // before and after the morph passes
    bool timed = false;                       // its last submit wrote them
  };
  float timestampPeriodNs = 0.0f;  // 0: the queue has no timestamps
  float morphMs = -1.0f;           // the morph passes of the last finished frame (GPU)
  float setWeightsMs = 0.0f;       // the host's setWeights of the last frame (the cpu method's morph)
  std::array<Frame, kFramesInFlight> frames{};
  std::uint64_t frameNumber = 0;
  VkDescriptorPool uiPool = VK_NULL_HANDLE;
  std::unique_ptr<sparsemorph::MeshRenderer> renderer;
  bool wireframe = false;
  sparsemorph::Shading shading = sparsemorph::Shading::Lit;
  bool vsync = true;

  explicit Gpu(const ViewerOptions& options);
  ~Gpu();
  const sparsemorph::GpuDevice& device() const { return context->device(); }
  void initUi();
  void makeRenderer();  // after a change of wireframe or shading
  void recreateSwapchain();
};

// The loaded asset and what the panels and the camera act on.
struct App::Model {
  sparsemorph::MorphAsset asset;
  ViewerState state;
  std::string method;
  // One scene per frame in flight: its morphs are that frame's, so the CPU never waits for the
  // GPU to finish with the previous frame's weights.
  std::vector<std::unique_ptr<sparsemorph::PosedScene>> scenes;
  sparsemorph::Bounds framing;
  float yaw = 20.0f, pitch = 8.0f;
  float zoom = 1.0f;          // the framing bounds scaled around their centre (wheel)
  glm::vec3 pan{0.0f};        // and moved (right-drag), in world units
  std::string path;
  // The weight animation the sliders follow while playing (-1: none chosen).
  int animation = -1;
  float time = 0.0f;
  std::vector<glm::mat4> nodeWorlds;  // the scene's node transforms at `time` (node channels, skins)
  float speed = 1.0f;
  bool playing = false;
  bool loop = true;
  bool follow = false;  // re-frame on the pose every frame (keeping zoom and pan): the camera moves with it

  Model(const sparsemorph::GpuDevice& device, sparsemorph::MorphAsset loaded, const std::string& methodName,
        const sparsemorph::PoseRequest& pose, std::string source);
  void frame();  // the framing of morphrender (F): the asset at rest, over the animation chosen
  sparsemorph::Bounds restFraming() const;
  // While playing: advances the animation by dt seconds (looping, or stopping at its end) and
  // moves the sliders that are not held. Paused, only a scrub (a new time) moves them.
  void animate(float dt, bool scrubbed = false);
  void play(const std::string& name);  // "" plays the chosen (or first) animation

  // The heat map: the vertices the hovered target moves, coloured by how far (Shading::Heat).
  // Its own sparse scenes: only the fused sparse path knows each vertex's move.
  bool heat = false;
  int hoveredMesh = -1, hoveredTarget = -1;  // the target slider under the mouse (or `hover`)
  std::vector<std::unique_ptr<sparsemorph::PosedScene>> heatScenes;
  void setHeat(const sparsemorph::GpuDevice& device, bool on);
  sparsemorph::PosedScene& drawn(std::uint32_t slot) { return *(heat ? heatScenes : scenes).at(slot); }
  // The weights drawn: the pose, or in the heat map the hovered target alone at weight 1.
  std::vector<std::vector<float>> drawnWeights() const;
  sparsemorph::Bounds view() const;
};

}  // namespace morphview
