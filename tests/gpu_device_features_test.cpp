// What each method needs of the device, checked against what the VkDevice was created with: a
// device made without 64-bit atomics runs every method (checked against the reference), the
// sparse one through its 32-bit build, and refuses the 64-bit build by name when it is asked for;
// a device without dynamic rendering refuses the renderer. The devices are lavapipe, created with those features left out, validation on.
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/sparsemorph.h>

namespace sparsemorph::test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// What the tests' device supports (SPARSEMORPH_DEVICE: lavapipe, SwiftShader, ...).
DeviceFeatures supportedHere() {
  static const DeviceFeatures supported = [] {
    const Context probe;
    return supportedFeatures(probe.device().physicalDevice);
  }();
  return supported;
}

// Every feature the library uses that the device has, but `left`.
ContextOptions without(bool DeviceFeatures::*left) {
  ContextOptions options;
  options.validation = Validation::On;
  DeviceFeatures f = libraryFeatures();
  f.fillModeNonSolid = true;
  const DeviceFeatures s = supportedHere();
  for (bool DeviceFeatures::*g : {&DeviceFeatures::shaderInt64, &DeviceFeatures::storageBufferArrayDynamicIndexing,
                                  &DeviceFeatures::shaderBufferInt64Atomics, &DeviceFeatures::dynamicRendering,
                                  &DeviceFeatures::fillModeNonSolid, &DeviceFeatures::subgroupSizeControl,
                                  &DeviceFeatures::computeFullSubgroups}) {
    f.*g = f.*g && s.*g;
  }
  f.subgroupArithmetic = false;  // a property, not enabled
  f.*left = false;
  options.features = f;
  return options;
}
#define SKIP_UNLESS_SUPPORTED(feature) \
  if (!supportedHere().feature) GTEST_SKIP() << "the device has no " #feature " to leave out"

void expectNoValidationMessages(const Context& context) {
  EXPECT_EQ(context.validationErrors(), 0u) << joined(context.validationMessages());
  EXPECT_EQ(context.validationWarnings(), 0u) << joined(context.validationMessages());
}

TEST(DeviceFeatures, EnabledFeaturesAreReadFromTheCreateInfo) {
  SKIP_UNLESS_SUPPORTED(shaderBufferInt64Atomics);
  Context context(without(&DeviceFeatures::shaderBufferInt64Atomics));
  ASSERT_TRUE(context.device().enabled.has_value());
  const DeviceFeatures& on = *context.device().enabled;
  EXPECT_FALSE(on.shaderBufferInt64Atomics);
  EXPECT_TRUE(on.shaderInt64);
  EXPECT_TRUE(on.dynamicRendering);
  EXPECT_TRUE(supportedFeatures(context.device().physicalDevice).shaderBufferInt64Atomics) << "lavapipe has them";
  EXPECT_TRUE(missingFeatures(context.device(), evaluatorFeatures()).empty()) << "the basic build needs neither";
  EXPECT_EQ(missingFeatures(context.device(), evaluatorFeatures(SparseKernels::Int64)),
            std::vector<std::string>{"shaderBufferInt64Atomics (not enabled on the VkDevice)"});
  EXPECT_EQ(defaultSparseKernels(context.device()), SparseKernels::Int32);
  EXPECT_TRUE(missingFeatures(context.device(), denseFeatures()).empty());
}

TEST(DeviceFeatures, WithoutInt64AtomicsEveryMethodRunsAndTheInt64BuildIsRefusedByName) {
  SKIP_UNLESS_SUPPORTED(shaderBufferInt64Atomics);
  Context context(without(&DeviceFeatures::shaderBufferInt64Atomics));
  const MorphMesh mesh = makeProceduralMesh({.vertices = 1500, .targets = 6, .density = 0.2, .seed = 4});
  const std::vector<float> weights = makeRandomWeights(6, 3, 9, -1.0f, 2.0f);
  const GpuMesh gpu(context.device(), mesh);  // the base needs no atomics
  const ReferencePose ref = evaluateReference(mesh, weights);
  const PrecisionBound bound = precisionBound(mesh, weights);
  RenderSettings settings;
  settings.width = settings.height = 64;
  OffscreenRenderer renderer(context.device(), settings);
  for (const char* method : {"none", "sparse", "sparse:path=finalized", "sparse-vertex", "dense-compute",
                             "dense-attribute", "cpu"}) {
    SCOPED_TRACE(method);
    const auto morph = createMorph(method, {mesh, gpu});
    morph->setWeights(weights);
    const std::vector<MorphVertex> got = morph->readBack();
    ASSERT_EQ(got.size(), mesh.vertexCount());
    if (std::string(method) != "none") {
      for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        for (int c = 0; c < 3; ++c) {
          ASSERT_NEAR(got[v].position[c], ref.positions[v][c], bound.position * 2 + 1e-6) << "vertex " << v;
        }
      }
    }
    const DrawItem item{morph.get()};
    const Image image = renderer.render(std::span<const DrawItem>(&item, 1), conservativeBounds(mesh, weights));
    EXPECT_EQ(image.width, 64u);
  }
  EXPECT_EQ(MorphEvaluator(context.device(), mesh).memory().kernels, SparseKernels::Int32);
  const auto refused = AllOf(HasSubstr("the sparse evaluator's int64 build needs shaderBufferInt64Atomics (not "
                                       "enabled on the VkDevice)"),
                             HasSubstr(context.deviceName()));
  EXPECT_THAT([&] { createMorph("sparse:kernels=int64", {mesh, gpu}); }, ::testing::ThrowsMessage<Error>(refused));
  EXPECT_THAT([&] { MorphEvaluator(context.device(), mesh, {.kernels = SparseKernels::Int64}); },
              ::testing::ThrowsMessage<Error>(refused));
  expectNoValidationMessages(context);
}

TEST(DeviceFeatures, WithoutDynamicRenderingTheRendererIsRefusedBeforeAnyPipeline) {
  Context context(without(&DeviceFeatures::dynamicRendering));
  EXPECT_THAT([&] { MeshRenderer(context.device(), {}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("the renderer needs dynamicRendering (not enabled on the VkDevice)")));
  // The evaluator needs no renderer.
  const MorphMesh mesh = makeProceduralMesh({.vertices = 500, .targets = 2, .density = 0.5, .seed = 2});
  MorphEvaluator evaluator(context.device(), mesh);
  expectNoValidationMessages(context);
}

// The sparse passes ask for the subgroup size their scans and the packed decoder's runs are
// specialized for, in whole subgroups, where the device lets them (Vulkan 1.3 requires it).
TEST(DeviceFeatures, TheSparsePassesAskForTheStatedSubgroupSize) {
  const Context context;
  const GpuDevice& device = context.device();
  if (!supportedFeatures(device.physicalDevice).subgroupSizeControl) GTEST_SKIP() << "no subgroupSizeControl";
  const std::uint32_t stated = describeDevice(device).subgroup.subgroupSize;
  const ComputeSubgroupSize whole = computeSubgroupSize(device, 64);
  EXPECT_EQ(whole.required, stated);
  EXPECT_EQ(whole.full, supportedFeatures(device.physicalDevice).computeFullSubgroups);
  EXPECT_FALSE(computeSubgroupSize(device, stated + 1).full) << "a workgroup that is no multiple of it";
  GpuDevice without = device;
  without.enabled = libraryFeatures();
  without.enabled->subgroupSizeControl = false;
  EXPECT_EQ(computeSubgroupSize(without, 64).required, 0u) << "not enabled: the driver's choice";
}

TEST(DeviceFeatures, AFeatureTheDeviceLacksIsRefusedWhenAsked) {
  const Context context;
  GpuDevice device = context.device();
  device.enabled = DeviceFeatures{};
  // A feature every device the library takes has (essentialFeatures), left off the VkDevice.
  EXPECT_THAT(missingFeatures(device, {.storageBufferArrayDynamicIndexing = true}),
              ::testing::ElementsAre("shaderStorageBufferArrayDynamicIndexing (not enabled on the VkDevice)"));
  EXPECT_THAT([&] { requireFeatures(device, {.storageBufferArrayDynamicIndexing = true}, "the test"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("the test needs shaderStorageBufferArrayDynamicIndexing")));
  device.enabled.reset();  // unknown: what the device supports
  EXPECT_TRUE(missingFeatures(device, essentialFeatures()).empty());
}

}  // namespace
}  // namespace sparsemorph::test
