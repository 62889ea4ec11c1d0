// Headless rendering and image regression, on lavapipe under validation: the golden images in
// tests/golden (through morphrender, as asset pipelines use it), the fused and finalized paths,
// reproducibility, a pose against its baked OBJ export, MSAA, image files and the compare step.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "run_command.h"
#include "sample_files.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::filesystem::path kRoot = SPARSEMORPH_SOURCE_DIR;
const std::string kMorphrender = SPARSEMORPH_MORPHRENDER;

struct Golden {
  std::string name;
  std::string asset;
  std::string args;
};

void PrintTo(const Golden& g, std::ostream* os) { *os << g.name; }

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  const auto b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<Golden> readManifest() {
  std::vector<Golden> out;
  std::ifstream in(kRoot / "tests/golden/goldens.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    std::istringstream s(line);
    std::string name, asset, args;
    std::getline(s, name, '|');
    std::getline(s, asset, '|');
    std::getline(s, args);
    out.push_back({trim(name), trim(asset), trim(args)});
  }
  return out;
}

int run(const std::string& command, std::string* output = nullptr) {
  const CommandResult r = runCommand(command);
  if (output) *output = r.output;
  return r.exitCode;
}

class GoldenImage : public ::testing::TestWithParam<Golden> {};

// The goldens are lavapipe's pixels: another driver (SwiftShader, a GPU) compares with the one
// stated tolerance for its raster edges (kOtherDriverEdgePixels), lavapipe pixel for pixel.
std::string otherDriverTolerance() {
  if (gpuContext().deviceName().find("llvmpipe") != std::string::npos) return "";
  return " --edge-pixels " + std::to_string(kOtherDriverEdgePixels);
}

TEST_P(GoldenImage, RenderMatchesTheGolden) {
  const Golden& g = GetParam();
  std::string asset = g.asset;
  if (asset.rfind("samples:", 0) == 0) {
    REQUIRE_SAMPLES();
    asset = (kSamples / asset.substr(8)).string();
  } else {
    asset = (kRoot / asset).string();
  }
  TempDir report;
  std::string output;
  const std::string command = "cd '" + kRoot.string() + "' && '" + kMorphrender + "' '" + asset + "' --size 256x256 " +
                              g.args + " --validation --compare 'tests/golden/" + g.name + ".png' --report '" +
                              report.path().string() + "'" + otherDriverTolerance();
  int status = run(command, &output);
  // Under a device profile the golden's method may be refused by name (a feature the profile's
  // device lacks): the golden must then render with what auto picks there, which is never a
  // refused method. A renderer feature the device lacks (the wireframe's) skips, saying so.
  const auto refusedBy = [&](const char* who) {
    return status != 0 && !deviceProfile().empty() && output.find("(the device does not support it)") != std::string::npos &&
           output.find(who) != std::string::npos;
  };
  if (refusedBy("the method '")) {
    ASSERT_EQ(g.args.find("--method"), std::string::npos) << output;
    status = run(command + " --method auto", &output);
    if (status == 0) EXPECT_THAT(output, HasSubstr("--method auto: ")) << output;
  }
  if (refusedBy(" needs ") && output.find("the method '") == std::string::npos) {
    GTEST_SKIP() << "refused on this device: " << output;
  }
  EXPECT_EQ(status, 0) << command << "\n" << output;
  EXPECT_THAT(output, HasSubstr("PASS"));
}

INSTANTIATE_TEST_SUITE_P(Goldens, GoldenImage, ::testing::ValuesIn(readManifest()),
                         [](const auto& info) { return info.param.name; });

struct HeadScene {
  MorphAsset asset = loadGltf(kRoot / "assets/head/head.glb");
  const MorphMesh& mesh() const { return asset.meshes[0].primitives[0].geometry; }
  std::vector<float> pose() const {
    std::vector<float> w(mesh().targetCount(), 0.0f);
    w[17] = 1.0f;   // jawOpen
    w[23] = 0.7f;   // mouthSmileLeft
    w[41] = -0.5f;  // browDownLeft, negative
    return w;
  }
};

Image renderMesh(Context& context, const MorphMesh& mesh, const std::vector<float>& weights, RenderSettings settings,
                 const Bounds* framing = nullptr, MethodOptions options = {}) {
  const GpuMesh gpu(context.device(), mesh);
  const auto morph = createMorph("sparse", {mesh, gpu, options});
  morph->setWeights(weights);
  OffscreenRenderer renderer(context.device(), settings);
  const DrawItem item{morph.get(), glm::mat4(1.0f), glm::vec4(0.8f, 0.78f, 0.75f, 1.0f)};
  return renderer.render(std::span<const DrawItem>(&item, 1), framing ? *framing : conservativeBounds(mesh, weights));
}

// A unit quad in z = 0 that winds counter-clockwise seen from +z, with one target.
MorphMesh facingQuad() {
  MorphMesh mesh;
  mesh.name = "quad";
  mesh.positions = {{-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}, {-0.5f, 0.5f, 0.0f}};
  mesh.normals.assign(4, glm::vec3(0.0f, 0.0f, 1.0f));
  mesh.indices = {0, 1, 2, 0, 2, 3};
  mesh.targets.push_back({"lift", {{2, {0.0f, 0.2f, 0.0f}, {0.0f, 0.0f, 0.0f}}}});
  return mesh;
}

// Pixels that differ from the background.
std::size_t coveredPixels(const Image& image, const glm::vec4& background) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    if (std::abs(image.rgba[i] - background.r) > 1e-3f || std::abs(image.rgba[i + 1] - background.g) > 1e-3f) ++n;
  }
  return n;
}

// glTF 2.0 "Meshes": single-sided unless doubleSided, front faces counter-clockwise, and a
// transform with negative determinant flips the winding.
TEST_F(GpuTest, SingleSidedFacesAreCulledFromBehindUnlessDoubleSided) {
  const MorphMesh mesh = facingQuad();
  const GpuMesh gpu(context().device(), mesh);
  const auto morph = createMorph("sparse", {mesh, gpu});
  morph->setWeights(std::vector<float>{1.0f});
  RenderSettings settings;
  settings.width = settings.height = 64;
  settings.camera.yawDegrees = 0.0f;  // looking at the +z side
  settings.camera.pitchDegrees = 0.0f;
  OffscreenRenderer renderer(context().device(), settings);
  const Bounds framing = conservativeBounds(mesh, std::vector<float>{1.0f});
  const auto covered = [&](const glm::mat4& model, bool doubleSided) {
    const DrawItem item{morph.get(), model, glm::vec4(0.8f), nullptr, doubleSided};
    return coveredPixels(renderer.render(std::span<const DrawItem>(&item, 1), framing), settings.background);
  };
  const glm::mat4 turned = glm::rotate(glm::mat4(1.0f), glm::pi<float>(), glm::vec3(0.0f, 1.0f, 0.0f));
  const glm::mat4 mirrored = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
  const std::size_t front = covered(glm::mat4(1.0f), false);
  EXPECT_GT(front, 64u * 64u / 8u);
  EXPECT_EQ(covered(turned, false), 0u) << "the back of a single-sided quad is culled";
  EXPECT_EQ(covered(turned, true), front) << "a double-sided quad shows its back";
  EXPECT_EQ(covered(mirrored, false), front) << "a mirroring transform keeps the front face visible";
  EXPECT_EQ(covered(mirrored * turned, false), 0u);
}

TEST_F(GpuTest, FusedAndFinalizedPathsGiveTheSameImage) {
  const HeadScene scene;
  RenderSettings settings;
  settings.width = settings.height = 192;
  const Image fused = renderMesh(context(), scene.mesh(), scene.pose(), settings);
  const Image finalized = renderMesh(context(), scene.mesh(), scene.pose(), settings, nullptr,
                                     {.settings = {{"sparse", {{"path", "finalized"}}}}});
  // The vertex shader and the finalize pass share one decode (shaders/morph_decode.glsl).
  EXPECT_EQ(fused.rgba, finalized.rgba);
  const Image rest = renderMesh(context(), scene.mesh(), std::vector<float>(scene.mesh().targetCount(), 0.0f), settings);
  EXPECT_NE(rest.rgba, fused.rgba);  // and the pose is visible at all
}

TEST_F(GpuTest, SameInputsGiveTheSamePixels) {
  const HeadScene scene;
  RenderSettings settings;
  settings.width = 160;
  settings.height = 120;
  settings.samples = 4;
  EXPECT_EQ(renderMesh(context(), scene.mesh(), scene.pose(), settings).rgba,
            renderMesh(context(), scene.mesh(), scene.pose(), settings).rgba);
}

TEST_F(GpuTest, PoseRenderMatchesTheRenderOfItsBakedObj) {
  const HeadScene scene;
  PoseRequest request;
  request.namedWeights = {{"jawOpen", 1.0f}, {"mouthSmileLeft", 0.7f}, {"browDownLeft", -0.5f}};
  const auto weights = resolveMeshWeights(scene.asset, request);
  std::ostringstream obj;
  writePoseObj(scene.asset, evaluateAssetPose(context().device(), scene.asset, weights), obj);
  TempDir dir;
  const auto baked = dir.write("baked.obj", obj.str());
  const MorphAsset bakedAsset = loadObjTargetSet(baked, std::vector<std::filesystem::path>{});
  RenderSettings settings;
  settings.width = settings.height = 192;
  const Bounds framing = conservativeBounds(scene.mesh(), weights[0]);  // one camera for both
  const Image posed = renderMesh(context(), scene.mesh(), weights[0], settings, &framing);
  const Image bakedImage = renderMesh(context(), bakedAsset.meshes[0].primitives[0].geometry, {}, settings, &framing);
  const CompareResult r = compareImages(bakedImage, posed, {.threshold = 3.0f / 255.0f, .failFraction = 0.002});
  EXPECT_TRUE(r.pass) << r.summary;
}

TEST_F(GpuTest, MultisamplingSmoothsEdgesOnly) {
  const HeadScene scene;
  RenderSettings settings;
  settings.width = settings.height = 128;
  const Image single = renderMesh(context(), scene.mesh(), scene.pose(), settings);
  settings.samples = 4;
  const Image msaa = renderMesh(context(), scene.mesh(), scene.pose(), settings);
  EXPECT_NE(single.rgba, msaa.rgba);
  const CompareResult r = compareImages(msaa, single, {.threshold = 2.0f / 255.0f, .failFraction = 0.08});
  EXPECT_TRUE(r.pass) << r.summary;  // differences stay on silhouettes
}

TEST_F(GpuTest, ContactSheetHasALabelledTilePerTargetPlusTheBase) {
  TempDir dir;
  const auto base = dir.write("rig/base.obj",
                              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  dir.write("rig/lift.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.8\nv 0 1 0\n");
  dir.write("rig/push.obj", "v 0 0 0\nv 1.5 0 0\nv 1 1 0\nv 0 1 0\n");
  const MorphAsset rig = loadObjTargetSet(base, dir.path() / "rig");
  RenderSettings tile;
  tile.width = 120;
  tile.height = 90;
  const Image sheet = renderContactSheet(context().device(), rig, tile);
  ASSERT_EQ(sheet.width, 240u);   // 3 tiles: 2 columns, 2 rows
  ASSERT_EQ(sheet.height, 180u);
  auto pixel = [&](std::uint32_t x, std::uint32_t y, int c) { return sheet.rgba[(std::size_t(y) * sheet.width + x) * 4 + c]; };
  auto tileDiffers = [&](std::uint32_t a, std::uint32_t b) {
    for (std::uint32_t y = 20; y < tile.height; ++y) {  // below the labels
      for (std::uint32_t x = 0; x < tile.width; ++x) {
        if (pixel((a % 2) * tile.width + x, (a / 2) * tile.height + y, 0) != pixel((b % 2) * tile.width + x, (b / 2) * tile.height + y, 0)) return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(tileDiffers(0, 1));  // base vs lift
  EXPECT_TRUE(tileDiffers(1, 2));  // lift vs push
  // Each tile (drawn in one batch of the asset renderer) is the pose drawn alone, framed on the
  // bounds of every tile: below its label, the same pixels.
  const std::vector<std::vector<std::vector<float>>> poses = {{{0.0f, 0.0f}}, {{1.0f, 0.0f}}, {{0.0f, 1.0f}}};
  PosedScene scene(context().device(), rig);
  Bounds framing;
  for (const auto& pose : poses) framing.add(scene.bounds(pose));
  for (std::uint32_t t = 0; t < 3; ++t) {
    const std::vector<std::vector<float>>& weights = poses[t];
    const Image alone = renderAssetPose(context().device(), rig, weights, tile, {}, nullptr, {}, nullptr, &framing);
    std::size_t differ = 0;
    for (std::uint32_t y = 20; y < tile.height; ++y) {
      for (std::uint32_t x = 0; x < tile.width; ++x) {
        for (int c = 0; c < 4; ++c) differ += pixel((t % 2) * tile.width + x, (t / 2) * tile.height + y, c) != alone.rgba[(std::size_t(y) * tile.width + x) * 4 + c];
      }
    }
    EXPECT_EQ(differ, 0u) << "tile " << t;
  }
  // Each used tile carries a white label in its top-left corner; the unused fourth tile is empty.
  for (std::uint32_t t = 0; t < 4; ++t) {
    bool white = false;
    for (std::uint32_t y = 0; y < 16; ++y) {
      for (std::uint32_t x = 0; x < 60; ++x) white = white || pixel((t % 2) * tile.width + x, (t / 2) * tile.height + y, 1) > 0.9f;
    }
    EXPECT_EQ(white, t < 3) << "tile " << t;
  }
}

TEST_F(GpuTest, WireframeOverlayDrawsDarkEdges) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 400, .targets = 2, .density = 0.3, .seed = 2});
  const auto w = makeRandomWeights(2, 2, 1);
  RenderSettings settings;
  settings.width = settings.height = 128;
  const Image plain = renderMesh(context(), mesh, w, settings);
  settings.wireframe = true;
  const Image wire = renderMesh(context(), mesh, w, settings);
  std::size_t dark = 0;
  std::size_t darkBefore = 0;
  for (std::size_t p = 0; p < wire.rgba.size(); p += 4) {
    dark += wire.rgba[p] < 0.05f && wire.rgba[p + 1] < 0.05f;
    darkBefore += plain.rgba[p] < 0.05f && plain.rgba[p + 1] < 0.05f;
  }
  EXPECT_GT(dark, darkBefore + 200);
}

TEST_F(GpuTest, BaseColourTextureIsSampledAndAMissingOneIsAClearError) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 900, .targets = 1, .density = 0.5, .seed = 5});
  const GpuMesh gpu(context().device(), mesh);
  const auto morph = createMorph("sparse", {mesh, gpu});
  morph->setWeights(std::vector<float>{1.0f});
  TextureImage checker;
  checker.source = "checker";
  checker.width = checker.height = 8;
  for (std::uint32_t i = 0; i < 64; ++i) {
    const std::uint8_t v = ((i % 8) + (i / 8)) % 2 ? 255 : 20;
    checker.rgba.insert(checker.rgba.end(), {v, v, v, 255});
  }
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  DrawItem item{morph.get(), glm::mat4(1.0f), glm::vec4(1.0f), nullptr};
  const Bounds framing = conservativeBounds(mesh, std::vector<float>{1.0f});
  const Image plain = renderer.render(std::span<const DrawItem>(&item, 1), framing);
  item.baseColorTexture = &checker;
  const Image textured = renderer.render(std::span<const DrawItem>(&item, 1), framing);
  EXPECT_NE(plain.rgba, textured.rgba);
  TextureImage broken;
  broken.error = "head.glb: texture 3 (image 1) cannot be read";
  item.baseColorTexture = &broken;
  EXPECT_THAT([&] { renderer.render(std::span<const DrawItem>(&item, 1), framing); },
              ::testing::ThrowsMessage<Error>(HasSubstr("texture 3 (image 1) cannot be read")));
}

TEST_F(GpuTest, SparseAndDenseMethodsRenderTheSamePose) {
  const HeadScene scene;
  PoseRequest request;
  request.namedWeights = {{"jawOpen", 1.0f}, {"mouthSmileLeft", 0.7f}, {"browDownLeft", -0.5f}, {"cheekPuff", 1.3f}};
  const auto weights = resolveMeshWeights(scene.asset, request);
  RenderSettings settings;
  settings.width = settings.height = 192;
  std::uint32_t dropped = 99;
  const Image sparse = renderAssetPose(context().device(), scene.asset, weights, settings, {"sparse"});
  const Image denseCompute = renderAssetPose(context().device(), scene.asset, weights, settings, {"dense-compute"});
  const Image denseAttribute =
      renderAssetPose(context().device(), scene.asset, weights, settings, {"dense-attribute"}, &dropped);
  EXPECT_EQ(dropped, 0u);
  // Every method quantizes alike, but sums in its own order and precision: a few pixels at most.
  const CompareSettings tight{.threshold = 1.0f / 255.0f, .failFraction = 0.001};
  const CompareResult a = compareImages(denseCompute, sparse, tight);
  const CompareResult b = compareImages(denseAttribute, sparse, tight);
  EXPECT_TRUE(a.pass) << "dense-compute: " << a.summary;
  EXPECT_TRUE(b.pass) << "dense-attribute: " << b.summary;
  const Image cpu = renderAssetPose(context().device(), scene.asset, weights, settings, {"cpu"});
  const CompareResult c = compareImages(cpu, sparse, tight);
  EXPECT_TRUE(c.pass) << "cpu: " << c.summary;
  EXPECT_FALSE(compareImages(renderAssetPose(context().device(), scene.asset, weights, settings, {"none"}),
                             sparse, tight)
                   .pass);
  EXPECT_NE(sparse.rgba, renderAssetPose(context().device(), scene.asset, resolveMeshWeights(scene.asset, {}), settings).rgba);
}

TEST_F(GpuTest, NoneDrawsTheBaseWhateverTheWeights) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 3, .density = 0.3, .seed = 4});
  const GpuMesh gpu(context().device(), mesh);
  const auto rest = createMorph("sparse", {mesh, gpu});
  rest->setWeights(std::vector<float>(3, 0.0f));
  const auto posed = createMorph("sparse", {mesh, gpu});
  posed->setWeights(std::vector<float>{1.0f, -0.5f, 0.8f});
  const auto none = createMorph("none", {mesh, gpu});
  none->setWeights(std::vector<float>{1.0f, -0.5f, 0.8f});
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  const Bounds framing = conservativeBounds(mesh, std::vector<float>{1.0f, -0.5f, 0.8f});
  DrawItem item{rest.get()};
  const Image atRest = renderer.render(std::span<const DrawItem>(&item, 1), framing);
  item.morph = posed.get();
  const Image morphed = renderer.render(std::span<const DrawItem>(&item, 1), framing);
  item.morph = none.get();
  const Image base = renderer.render(std::span<const DrawItem>(&item, 1), framing);
  EXPECT_EQ(base.rgba, atRest.rgba);
  EXPECT_NE(base.rgba, morphed.rgba);
  const FrameTimings t = renderer.drawFrame(std::span<const DrawItem>(&item, 1), framing);
  EXPECT_TRUE(t.gpuTimestamps);  // lavapipe's queue has timestamps
  EXPECT_GT(t.drawMs, 0.0);
  EXPECT_GE(t.wallMs, t.drawMs);
}

TEST(ImageFiles, PngRoundTripsWithinQuantizationAndExrKeepsLinearFloats) {
  Image image;
  image.width = 3;
  image.height = 2;
  image.rgba = {0.0f, 0.5f, 1.0f, 1.0f, 0.25f, 0.002f, 0.75f, 1.0f, 0.1f, 0.2f, 0.3f, 0.5f,
                2.5f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.9f, 0.8f, 0.7f, 1.0f};
  TempDir dir;
  saveImage(image, dir.path() / "a.png");
  saveImage(image, dir.path() / "a.exr");
  saveImage(image, dir.path() / "a.tif");
  saveImage(image, dir.path() / "a.jpg");
  const Image png = loadImage(dir.path() / "a.png");
  ASSERT_EQ(png.width, 3u);
  ASSERT_EQ(png.height, 2u);
  EXPECT_TRUE(compareImages(png, image, {.threshold = 1.0f / 255.0f, .failFraction = 0.0}).pass);
  const Image exr = loadImage(dir.path() / "a.exr");
  EXPECT_NEAR(exr.rgba[12], 2.5f, 2e-3f);  // beyond 1: only a float format keeps it
  EXPECT_NEAR(exr.rgba[5], 0.002f, 1e-5f);
  EXPECT_TRUE(compareImages(loadImage(dir.path() / "a.tif"), image, {.threshold = 1.0f / 255.0f, .failFraction = 0.0}).pass);
  EXPECT_EQ(loadImage(dir.path() / "a.jpg").width, 3u);
  EXPECT_THAT([&] { saveImage(image, dir.path() / "a.nope"); }, ::testing::ThrowsMessage<Error>(HasSubstr("a.nope")));
  EXPECT_THAT([&] { loadImage(dir.path() / "missing.png"); }, ::testing::ThrowsMessage<Error>(HasSubstr("missing.png")));
}

// Another driver's edges (CompareSettings::edgePixels): an edge drawn one pixel over passes, a
// wrong colour where the golden is flat does not, nor an edge three pixels over.
TEST(ImageCompare, AnotherDriversEdgesOnePixelOverPassAndWrongColoursFail) {
  const auto stripes = [](std::uint32_t edge, float right) {
    Image im;
    im.width = im.height = 16;
    im.rgba.assign(16 * 16 * 4, 1.0f);
    for (std::uint32_t y = 0; y < 16; ++y) {
      for (std::uint32_t x = 0; x < 16; ++x) {
        for (int c = 0; c < 3; ++c) im.rgba[(y * 16 + x) * 4 + c] = x < edge ? 0.1f : right;
      }
    }
    return im;
  };
  const Image golden = stripes(8, 0.8f);
  const CompareSettings pixelwise{.failFraction = 0.0}, edges{.failFraction = 0.0, .edgePixels = kOtherDriverEdgePixels};
  EXPECT_FALSE(compareImages(stripes(9, 0.8f), golden, pixelwise).pass) << "16 pixels moved";
  const CompareResult moved = compareImages(stripes(9, 0.8f), golden, edges);
  EXPECT_TRUE(moved.pass) << moved.summary;
  EXPECT_THAT(moved.summary, HasSubstr("beyond 1 pixel of edge"));
  EXPECT_FALSE(compareImages(stripes(11, 0.8f), golden, edges).pass) << "three pixels over";
  const CompareResult wrong = compareImages(stripes(8, 0.7f), golden, edges);
  EXPECT_FALSE(wrong.pass);
  EXPECT_EQ(wrong.failingPixels, 16u * 7u) << "every pixel right of the edge but the column beside it";
  EXPECT_THAT([&] { compareImages(golden, golden, {.edgePixels = 3}); },
              ::testing::ThrowsMessage<RequestError>(HasSubstr("edge tolerance is 0, 1 or 2 pixels")));
}

TEST(ImageCompare, CatchesChangesAndSizeMismatches) {
  Image a;
  a.width = a.height = 10;
  a.rgba.assign(400, 0.5f);
  Image b = a;
  EXPECT_TRUE(compareImages(a, b).pass);
  b.rgba[4 * 42] = 0.9f;  // one pixel of 100 changes
  const CompareResult one = compareImages(a, b, {.threshold = 0.01f, .failFraction = 0.0});
  EXPECT_FALSE(one.pass);
  EXPECT_EQ(one.failingPixels, 1u);
  EXPECT_TRUE(compareImages(a, b, {.threshold = 0.01f, .failFraction = 0.02}).pass);
  // Warn and fail thresholds, as idiff's: past the warn threshold but within the failure's, the
  // image passes with a warning unless the warn fraction allows that many pixels.
  const CompareResult warned = compareImages(a, b, {.threshold = 1.0f, .failFraction = 0.0, .warnThreshold = 0.01f});
  EXPECT_TRUE(warned.pass);
  EXPECT_TRUE(warned.warning);
  EXPECT_EQ(warned.warningPixels, 1u);
  EXPECT_THAT(warned.summary, HasSubstr("PASS with a WARNING: mean error"));
  EXPECT_THAT(warned.summary, HasSubstr("WARNING: 1 pixels past 0.0100"));
  EXPECT_FALSE(compareImages(a, b, {.threshold = 1.0f, .failFraction = 0.0, .warnThreshold = 0.01f, .warnFraction = 0.02}).warning);
  EXPECT_FALSE(compareImages(a, b, {.threshold = 1.0f}).warning);  // warnThreshold 0: no warnings
  EXPECT_FALSE(compareImages(a, b, {.threshold = 0.01f, .failFraction = 0.0, .warnThreshold = 0.005f}).warning)
      << "a failure is not also a warning";
  EXPECT_THAT([&] { compareImages(a, b, {.threshold = 0.01f, .failFraction = 0.0, .warnThreshold = 0.02f}); },
              ::testing::ThrowsMessage<RequestError>(HasSubstr("at most the threshold")));
  Image c = a;
  c.width = 5;
  c.rgba.resize(200);
  const CompareResult size = compareImages(c, a);
  EXPECT_FALSE(size.pass);
  EXPECT_THAT(size.summary, HasSubstr("size 5x10, golden 10x10"));
}

TEST(Morphrender, RenderErrorsAreClear) {
  std::string output;
  // A size out of range is a bad argument (exit 2); the library refuses it too, naming it.
  EXPECT_EQ(run("'" + kMorphrender + "' '" + (kRoot / "assets/head/head.glb").string() + "' --size 0x10 --out /tmp/x.png", &output), 2);
  EXPECT_THAT(output, HasSubstr("--size: render size 0x10: each side 1 or more"));  // the library's rule
  EXPECT_THAT([&] { OffscreenRenderer(gpuContext().device(), RenderSettings{.width = 0, .height = 10}); },
              ::testing::ThrowsMessage<RequestError>(HasSubstr("render size 0x10: each side 1 or more")));
  // Past the device's own limit: the constructor's, naming it.
  EXPECT_THAT([&] { OffscreenRenderer(gpuContext().device(), RenderSettings{.width = 1u << 30, .height = 10}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("maxImageDimension2D")));
  TempDir dir;
  const std::string out = (dir.path() / "dense.png").string();
  EXPECT_EQ(run("'" + kMorphrender + "' '" + (kRoot / "assets/head/head.glb").string() +
                "' --time 1 --size 64x64 --method dense-attribute --validation --out '" + out + "'", &output), 0) << output;
  EXPECT_TRUE(std::filesystem::exists(out));
  EXPECT_EQ(run("'" + kMorphrender + "' '" + (kRoot / "assets/head/head.glb").string() + "' --method magic --out /tmp/x.png", &output), 2);
}

}  // namespace
}  // namespace sparsemorph::test
