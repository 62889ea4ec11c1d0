// The recording renderer drawn into targets the caller made: MeshRenderer::record inside the
// test's own dynamic rendering gives the offscreen renderer's pixels, bit for bit.
#include <cstring>

#include <glm/gtc/packing.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/gpu_image.h"

namespace sparsemorph::test {
namespace {

constexpr std::uint32_t kWidth = 160;
constexpr std::uint32_t kHeight = 120;

// Draws `items` with `renderer` into colour and depth images created here, in a command buffer
// recorded here, and reads the colour back; prepare() first unless told not to.
Image renderIntoOwnTarget(const GpuDevice& device, MeshRenderer& renderer, std::span<const DrawItem> items,
                          const RenderSettings& settings, const Bounds& framing, bool prepareFirst = true) {
  const RenderTargetFormat format = renderer.options().target;
  vk::GpuImage color = vk::createImage(device, format.color,
                                       VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                       VK_SAMPLE_COUNT_1_BIT, kWidth, kHeight, VK_IMAGE_ASPECT_COLOR_BIT, "test colour");
  vk::GpuImage depth = vk::createImage(device, format.depth, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                       VK_SAMPLE_COUNT_1_BIT, kWidth, kHeight, VK_IMAGE_ASPECT_DEPTH_BIT, "test depth");
  vk::GpuBuffer readback(device, std::uint64_t(kWidth) * kHeight * 8, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                         vk::MemoryUse::ReadBack, "test read-back");
  DrawView view;
  view.camera = frameCamera(settings.camera, framing, float(kWidth) / float(kHeight));
  view.viewport = {0.0f, 0.0f, float(kWidth), float(kHeight), 0.0f, 1.0f};
  view.scissor = {{0, 0}, {kWidth, kHeight}};
  if (prepareFirst) renderer.prepare(items);
  vk::submitOneShot(device, [&](VkCommandBuffer cmd) {
    MeshRenderer::recordMorphs(cmd, items);
    vk::imageBarrier(cmd, color.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                     VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                     VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    vk::imageBarrier(cmd, depth.image.get(), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                     VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                     VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                     VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    VkRenderingAttachmentInfo colorAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colorAttachment.imageView = color.view.get();
    colorAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colorAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    colorAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    std::memcpy(colorAttachment.clearValue.color.float32, &settings.background, sizeof(float) * 4);
    VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depthAttachment.imageView = depth.view.get();
    depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depthAttachment.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {kWidth, kHeight}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &colorAttachment;
    rendering.pDepthAttachment = &depthAttachment;
    vkCmdBeginRendering(cmd, &rendering);
    renderer.record(cmd, items, view);
    vkCmdEndRendering(cmd);
    vk::imageBarrier(cmd, color.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                     VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {kWidth, kHeight, 1};
    vkCmdCopyImageToBuffer(cmd, color.image.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.get(), 1, &region);
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT,
                           VK_ACCESS_HOST_READ_BIT};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0,
                         nullptr);
  });
  Image image{kWidth, kHeight, std::vector<float>(std::size_t(kWidth) * kHeight * 4)};
  std::vector<std::uint16_t> halves(image.rgba.size());
  std::memcpy(halves.data(), readback.mapped(), halves.size() * sizeof(std::uint16_t));
  for (std::size_t i = 0; i < halves.size(); ++i) image.rgba[i] = glm::unpackHalf1x16(halves[i]);
  return image;
}

TEST_F(GpuTest, RecordingIntoTheCallersRenderingGivesTheOffscreenPixels) {
  const MorphAsset asset = loadGltf(std::filesystem::path(SPARSEMORPH_SOURCE_DIR) / "assets/head/head.glb");
  PoseRequest request;
  request.namedWeights = {{"jawOpen", 1.0f}, {"mouthSmileLeft", 0.7f}, {"eyeBlinkRight", 1.0f}};
  const auto weights = resolveMeshWeights(asset, request);
  RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  settings.wireframe = true;  // both pipelines of each item
  for (const char* method : {"sparse", "sparse-vertex", "dense-attribute", "cpu"}) {
    PosedScene scene(context().device(), asset, {method});
    scene.setWeights(weights);
    OffscreenRenderer offscreen(context().device(), settings);
    const Image expected = offscreen.render(scene.drawItems(), scene.bounds(weights));
    MeshRenderer renderer(context().device(), {.target = offscreenTargetFormat(context().device(), 1), .wireframe = true});
    const Image own = renderIntoOwnTarget(context().device(), renderer, scene.drawItems(), settings, scene.bounds(weights));
    EXPECT_EQ(own.rgba, expected.rgba) << method;
    // Not trivially equal: the pose is visible.
    PosedScene rest(context().device(), asset, {method});
    rest.setWeights(resolveMeshWeights(asset, {}));
    EXPECT_NE(renderIntoOwnTarget(context().device(), renderer, rest.drawItems(), settings, scene.bounds(weights)).rgba,
              own.rgba)
        << method;
  }
}

// prepare() makes every pipeline a morph can switch to (its vertexInputVariants and the plain
// one): an animation through idle, one-target, every-target and animated poses then creates none.
TEST_F(GpuTest, AfterPrepareNoFrameOfAnAnimationMakesAPipeline) {
  const MorphAsset asset = loadGltf(std::filesystem::path(SPARSEMORPH_SOURCE_DIR) / "assets/head/head.glb");
  std::vector<std::vector<std::vector<float>>> poses = {resolveMeshWeights(asset, {})};
  poses.push_back(resolveMeshWeights(asset, {.namedWeights = {{"jawOpen", 1.0f}}}));
  poses.push_back(poses[0]);
  for (float& w : poses.back()[0]) w = 1.0f;  // every target: sparse-vertex takes records in pairs
  for (float t = 0.0f; t < 4.0f; t += 0.5f) poses.push_back(resolveMeshWeights(asset, {.time = t}));
  poses.push_back(poses[0]);  // idle again
  RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  for (const char* method : {"sparse", "sparse-vertex", "dense-attribute", "dense-compute", "cpu"}) {
    SceneOptions options{method};
    options.methodOptions.settings["dense-attribute"]["binding"] = "active";  // slot counts vary
    PosedScene scene(context().device(), asset, options);
    scene.setWeights(poses[0]);
    MeshRenderer renderer(context().device(), {.target = offscreenTargetFormat(context().device(), 1), .wireframe = true});
    renderer.prepare(scene.drawItems());
    const std::size_t prepared = renderer.pipelineCount();
    EXPECT_GE(prepared, 2u) << method << ": fill and wireframe at least";
    for (std::size_t p = 0; p < poses.size(); ++p) {
      scene.setWeights(poses[p]);
      renderIntoOwnTarget(context().device(), renderer, scene.drawItems(), settings, scene.bounds(poses[p]), false);
      EXPECT_EQ(renderer.pipelineCount(), prepared) << method << ", pose " << p;
    }
  }
}

// sparse-vertex's dense rows: a fixed loop length per count of the frame's dense targets (and the
// loop to denseCount past the longest), with and without sparse ones active, host and mapped
// weights: prepare() makes every one, and no pose makes another.
TEST_F(GpuTest, AfterPrepareNoCountOfDenseTargetsMakesAPipeline) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 48, .density = 0.02, .densityMax = 0.6, .seed = 4});
  const GpuMesh gpu(context().device(), mesh);
  const auto morph = createMorph("sparse-vertex:dense-above=0.05", {mesh, gpu});
  ASSERT_GT(morph->report().encodings.denseTargets, 32u);
  ASSERT_GT(morph->report().encodings.sparseTargets, 0u);
  RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  MeshRenderer renderer(context().device(), {.target = offscreenTargetFormat(context().device(), 1)});
  const DrawItem item{morph.get()};
  morph->setWeights(std::vector<float>(mesh.targetCount(), 0.0f));
  renderer.prepare({&item, 1});
  const std::size_t prepared = renderer.pipelineCount();
  std::vector<float> all(mesh.targetCount(), 1.0f);
  const Bounds framing = conservativeBounds(mesh, all);
  for (const std::uint32_t active : {1u, 2u, 3u, 5u, 7u, 11u, 14u, 20u, 30u, 40u, 48u}) {
    morph->setWeights(makeRandomWeights(mesh.targetCount(), active, active));
    renderIntoOwnTarget(context().device(), renderer, {&item, 1}, settings, framing, false);
    EXPECT_EQ(renderer.pipelineCount(), prepared) << active << " active";
  }
  std::fill_n(morph->mappedWeights().begin(), mesh.targetCount(), 0.5f);
  renderIntoOwnTarget(context().device(), renderer, {&item, 1}, settings, framing, false);
  EXPECT_EQ(renderer.pipelineCount(), prepared) << "mapped weights";
}

TEST_F(GpuTest, RecordingRefusesAFrameIndexPastItsFramesInFlight) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 300, .targets = 2, .density = 0.5, .seed = 3});
  const GpuMesh gpu(context().device(), mesh);
  const auto morph = createMorph("sparse", {mesh, gpu});
  morph->setWeights(std::vector<float>{1.0f, 0.0f});
  MeshRenderer renderer(context().device(), {.target = offscreenTargetFormat(context().device(), 1), .framesInFlight = 2});
  const DrawItem item{morph.get()};
  EXPECT_THAT([&] { renderer.record(VK_NULL_HANDLE, {&item, 1}, DrawView{}, 2); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("frame index 2 with 2 frames in flight")));
}

}  // namespace
}  // namespace sparsemorph::test
