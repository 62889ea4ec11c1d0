#include "gpu_test_support.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

namespace sparsemorph::test {
namespace {

// The GPU tests, and every tool they start, run on lavapipe unless told otherwise: the library's
// default is the fastest device present, and the goldens are lavapipe's pixels.
[[maybe_unused]] const bool kLavapipePinned = setenv("SPARSEMORPH_DEVICE", "llvmpipe", 0) == 0;

std::unique_ptr<Context>& contextSlot() {
  static std::unique_ptr<Context> context;
  return context;
}

// The shared Context goes when the tests end, before static destruction: the validation layer's
// GPU-assisted mode keeps state of its own that is gone by then (a crash at exit otherwise).
class SharedContextTeardown : public ::testing::Environment {
 public:
  void TearDown() override { contextSlot().reset(); }
};
[[maybe_unused]] ::testing::Environment* const kSharedContextTeardown =
    ::testing::AddGlobalTestEnvironment(new SharedContextTeardown);

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

}  // namespace

Context& gpuContext() {
  auto& slot = contextSlot();
  if (!slot) {
    ContextOptions options;
    options.validation = Validation::On;  // not optional in tests
    options.synchronizationValidation = true;
    slot = std::make_unique<Context>(options);
  }
  return *slot;
}

std::string missingOnThisDevice(const DeviceFeatures& needs, std::uint32_t storageBuffersPerStage) {
  std::string out;
  for (const std::string& m : missingFeatures(gpuContext().device(), needs)) out += (out.empty() ? "" : ", ") + m;
  // The dense baselines bind 10 storage buffers a stage; the spec's minimum (and the Android
  // baseline) is 4, which sparse fits (a mesh that needs more is refused by name when made).
  const std::uint32_t stage = describeDevice(gpuContext().device()).properties.limits.maxPerStageDescriptorStorageBuffers;
  if (stage < storageBuffersPerStage) {
    out += (out.empty() ? "" : ", ") + std::to_string(storageBuffersPerStage) +
           " storage buffers a stage (maxPerStageDescriptorStorageBuffers " + std::to_string(stage) + ")";
  }
  return out;
}

std::string deviceProfile() {
  const char* env = std::getenv("SPARSEMORPH_DEVICE_PROFILE");
  return env ? env : "";
}

bool isProfileRefusal(const std::string& message) {
  if (deviceProfile().empty()) return false;
  for (const char* mark : {"(the device does not support it)", "the device allows", "the device's"}) {
    if (message.find(mark) != std::string::npos) return true;
  }
  return false;
}

void GpuTest::SetUp() { context().clearValidationMessages(); }

void GpuTest::TearDown() {
  EXPECT_EQ(context().validationErrors(), 0u) << joined(context().validationMessages());
  EXPECT_EQ(context().validationWarnings(), 0u) << joined(context().validationMessages());
}

void GpuTest::evaluate(const MorphInstance& instance, const RecordOptions& options) {
  context().submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd, options); });
}

void expectWithinBound(const MorphMesh& mesh, std::span<const float> weights, const std::vector<MorphVertex>& got,
                       const char* what) {
  const ReferencePose ref = evaluateReference(mesh, weights);
  const PrecisionBound bound = precisionBound(mesh, weights);
  ASSERT_EQ(got.size(), mesh.vertexCount()) << what;
  double worst = 0.0;
  for (std::size_t v = 0; v < got.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const double e = std::fabs(double(got[v].position[c]) - ref.positions[v][c]);
      worst = std::max(worst, e);
      ASSERT_LE(e, precisionTolerance(bound.position, ref.positions[v][c])) << what << " vertex " << v;
      ASSERT_NEAR(got[v].normal[c], ref.normals[v][c], bound.normal * 4 + 1e-6) << what << " vertex " << v;
    }
  }
  EXPECT_GT(worst, 0.0) << what << ": every vertex exact is suspicious for a quantized method";
}

}  // namespace sparsemorph::test
