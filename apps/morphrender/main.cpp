// morphrender: loads a glTF or OBJ target set, poses it on the GPU, and renders it to an image,
// compares the render with a golden image, exports the pose as OBJ, or prints what the asset holds.
//
//   morphrender ASSET [--targets DIR | --targets A.obj B.obj ...] [--weight NAME=VALUE]...
//               [--weight-index I=VALUE]... [--time T [--animation NAME]]
//               [--out IMAGE] [--depth DEPTH.exr] [--mask MASK.png] [--compare GOLDEN]
//               [--export-obj OUT.obj] [--info]
//
// Exit codes: 0 success, 1 bad input or failure (the message names the file), 2 bad arguments.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sparsemorph/sparsemorph.h>

#include "cli_options.h"
#include "golden_compare.h"
#include "host_allocator.h"

namespace {

struct Args {
  std::string asset;
  std::vector<std::filesystem::path> targets;
  sparsemorph::PoseRequest pose;
  std::string exportObj;
  bool info = false;
  std::string out;      // rendered image
  std::string depth;    // its depth (float EXR or TIFF)
  std::string mask;     // where it drew (8-bit grey)
  std::string compare;  // golden image
  std::string reportDir;
  std::string junit;              // --junit FILE: the comparison as JUnit XML
  bool accept = false;            // --accept: the render becomes the golden where it fails or is missing
  bool compareOptionGiven = false;  // --threshold, --fail-fraction, --report or --accept: need --compare
  std::string method = std::string(sparsemorph::kDefaultMethod);  // the first exact method the device takes
  std::string contactSheet;  // "-": render it for --compare without writing a file
  std::uint32_t columns = 0;
  sparsemorph::RenderSettings render;
  sparsemorph::SceneOptions scene;
  sparsemorph::CompareSettings compareSettings;
  sparsemorph::ContextOptions context;
  sparsemorph::DeltaEpsilon epsilon;
  sparsemorph::Framing framing;  // --frame, --look-at
};

void usage(FILE* to) {
  std::fputs(
      "usage: morphrender ASSET [--targets DIR | --targets A.obj B.obj ...]\n"
      "                   [--weight NAME=VALUE]... [--weight-index I=VALUE]...\n"
      "                   [--time T [--animation NAME|INDEX]] [--epsilon E|P%]\n"
      "                   [--out IMAGE] [--depth DEPTH.exr] [--mask MASK.png]\n"
      "                   [--compare GOLDEN [--threshold T] [--fail-fraction F] [--warn-threshold W]\n"
      "                    [--warn-fraction G] [--edge-pixels N] [--report DIR] [--accept] [--junit FILE]]\n"
      "                   [--export-obj OUT.obj] [--info] [--contact-sheet FILE|- [--columns N]]\n"
      "                   [--size WxH] [--samples N] [--camera YAW,PITCH[,DISTANCE[,FOV]]]\n"
      "                   [--frame rest|pose] [--look-at NAME|X,Y,Z]\n"
      "                   [--shading lit|normals|heat] [--wireframe] [--path fused|finalized] [--background R,G,B]\n"
      "                   [--method METHOD] [--device NAME|INDEX] [--validation]\n"
      "ASSET is .gltf, .glb, or a base .obj whose targets follow --targets. The image format follows the\n"
      "extension (.png, .exr keeps linear floats, .tif, .jpg). --compare exits 1 when the render differs\n"
      "from GOLDEN (T per channel on the 0..1 scale, 2.5/255 by default; F the share of pixels allowed\n"
      "past it, 0.002; --fail-threshold is --threshold) or GOLDEN is missing; it passes with a WARNING\n"
      "where more than G (0) of the pixels are past W (0: none). With --report DIR it writes <golden>.actual.png,\n"
      "<golden>.expected.png and <golden>.diff.png there; --accept writes the render as GOLDEN instead;\n"
      "--junit FILE writes the comparison as JUnit XML (a testcase named by GOLDEN) for CI.\n"
      "--depth writes the distance along the view axis of each pixel's nearest surface (0 where nothing was\n"
      "drawn; one float channel, .exr or .tif); --mask writes 255 where something was drawn, 0 elsewhere.\n"
      "--contact-sheet renders one labelled tile per target at weight 1, plus the base; --size is the tile\n"
      "size, and --compare then compares the sheet. --epsilon drops deltas shorter than E (model units)\n"
      "or P% of the bounding-box diagonal at load; --info then reports how many and the worst error.\n"
      "The camera frames the asset at rest (with --time, its whole animation), so that only the mesh moves\n"
      "between poses; --frame pose frames each pose's own bounds. --look-at frames one node or mesh, or aims\n"
      "at a point (world space). Yaw 0 looks at the model's front (+Z in glTF, -Z for a VRM 0.x avatar).\n",
      to);
  std::fprintf(to,
               "METHOD: %s, default (the default: the first of sparse, sparse-vertex, dense-compute, cpu the device\n"
               "takes), or auto: the cheapest for the pose on this device, from a cost model measured once per\n"
               "device and cached (SPARSEMORPH_CACHE_DIR, else ~/.cache/sparsemorph)\n",
               sparsemorph::morphMethodNames(", ").c_str());
}

using sparsemorph::cli::ArgumentList;
using sparsemorph::cli::UsageError;

// The options only morphrender takes (the shared ones are in apps/common/cli_options.h).
bool parseOwnOption(const std::string& a, ArgumentList& list, Args& args) {
  if (a == "--targets") {
    for (const std::string& t : list.values(a, "a directory or OBJ files")) args.targets.emplace_back(t);
  } else if (a == "--export-obj") {
    args.exportObj = list.value(a, "a file");
  } else if (a == "--info") {
    args.info = true;
  } else if (a == "--junit") {
    args.junit = list.value(a, "a file");
    args.compareOptionGiven = true;
  } else if (a == "--out" || a == "--compare" || a == "--report" || a == "--method" || a == "--contact-sheet" ||
             a == "--depth" || a == "--mask") {
    (a == "--out" ? args.out : a == "--compare" ? args.compare : a == "--report" ? args.reportDir
     : a == "--method" ? args.method : a == "--depth" ? args.depth : a == "--mask" ? args.mask : args.contactSheet) =
        list.value(a, "a value");
  } else if (a == "--frame") {
    const std::string v = list.value(a, "rest or pose");
    const auto mode = sparsemorph::frameModeNamed(v);
    if (!mode) throw UsageError("--frame takes rest or pose, not '" + v + "'");
    args.framing.mode = *mode;
  } else if (a == "--look-at") {
    const std::string v = list.value(a, "a node or mesh name, or X,Y,Z");
    glm::vec3 p;
    char tail = 0;
    if (std::sscanf(v.c_str(), "%f,%f,%f%c", &p.x, &p.y, &p.z, &tail) == 3) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        throw UsageError("--look-at X,Y,Z takes finite numbers, not '" + v + "'");
      }
      args.framing.point = p;
    } else if (v.empty()) {
      throw UsageError("--look-at takes a node or mesh name, or X,Y,Z");
    } else {
      args.framing.lookAt = v;
    }
  } else if (a == "--columns") {
    args.columns = sparsemorph::cli::parseCount(a, list.value(a, "a count"));
  } else if (a == "--wireframe") {
    args.render.wireframe = true;
  } else if (a == "--samples") {
    args.render.samples = sparsemorph::cli::parseCount(a, list.value(a, "1, 2, 4 or 8"), "1, 2, 4 or 8");
    sparsemorph::cli::checkedAs(a, [&] { sparsemorph::checkRenderSettings(args.render); });
  } else if (a == "--background") {
    const std::string v = list.value(a, "R,G,B");
    glm::vec4& b = args.render.background;
    if (std::sscanf(v.c_str(), "%f,%f,%f", &b.r, &b.g, &b.b) != 3) throw UsageError("--background takes R,G,B (linear, 0 to 1)");
  } else if (a == "--shading") {
    const std::string mode = list.value(a, "lit, normals or heat");
    sparsemorph::cli::checkedAs(a, [&] { args.render.shading = sparsemorph::shadingNamed(mode); });
  } else if (a == "--path") {
    // Both sparse methods' `path` setting (sparse:path=...), checked here because the method
    // drawn may take none.
    const std::string mode = list.value(a, "fused or finalized");
    if (mode != "fused" && mode != "finalized") throw UsageError("--path takes fused or finalized, not '" + mode + "'");
    for (const char* method : {"sparse", "sparse-vertex"}) args.scene.methodOptions.settings[method]["path"] = mode;
  } else if (a == "--edge-pixels") {  // another driver's raster edges (image_io.h)
    args.compareSettings.edgePixels = sparsemorph::cli::parseCount(a, list.value(a, "0, 1 or 2"), "0, 1 or 2");
    sparsemorph::cli::checkedAs(a, [&] { sparsemorph::checkCompareSettings(args.compareSettings); });
    args.compareOptionGiven = true;
  } else if (a == "--threshold" || a == "--fail-threshold" || a == "--fail-fraction" || a == "--warn-threshold" ||
             a == "--warn-fraction") {
    const float x = sparsemorph::cli::parseFloat(a, list.value(a, "a number"), "a number from 0 to 1");
    sparsemorph::CompareSettings& c = args.compareSettings;
    if (a == "--threshold" || a == "--fail-threshold") c.threshold = x;
    if (a == "--fail-fraction") c.failFraction = x;
    if (a == "--warn-threshold") c.warnThreshold = x;
    if (a == "--warn-fraction") c.warnFraction = x;
    sparsemorph::cli::checkedAs(a, [&] { sparsemorph::checkCompareSettings(args.compareSettings); });
    args.compareOptionGiven = true;
  } else if (a == "--accept") {
    args.accept = args.compareOptionGiven = true;
  } else {
    return false;
  }
  return true;
}

bool renders(const Args& args) {
  return !args.out.empty() || !args.depth.empty() || !args.mask.empty() || !args.compare.empty() ||
         !args.contactSheet.empty();
}

// Throws UsageError for anything the tool cannot run.
void parse(int argc, char** argv, Args& args) {
  if (argc < 2) {
    usage(stderr);
    throw UsageError("no asset given");
  }
  ArgumentList list(argc, argv);
  const sparsemorph::cli::SharedTargets shared{&args.pose, &args.render, &args.context, &args.epsilon};
  while (!list.empty()) {
    const std::string a = list.take();
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    }
    if (sparsemorph::cli::parseSharedOption(a, list, shared) || parseOwnOption(a, list, args)) continue;
    if (!a.empty() && a[0] == '-') throw UsageError("unknown option '" + a + "'");
    if (!args.asset.empty()) throw UsageError("more than one asset given ('" + a + "')");
    args.asset = a;
  }
  if (!sparsemorph::isMorphMethodName(args.method)) {
    throw UsageError("unknown --method '" + args.method + "' (" + sparsemorph::morphMethodNames(", ", true) + ")");
  }
  args.scene.method = args.method;
  if (args.asset.empty() || (!args.info && args.exportObj.empty() && !renders(args))) {
    throw UsageError(args.asset.empty() ? "no asset given"
                                        : "nothing to do: name an output (--out, --depth, --mask, --compare, --export-obj, "
                                          "--contact-sheet or --info)");
  }
  if (!args.contactSheet.empty() && (!args.depth.empty() || !args.mask.empty())) {
    throw UsageError("--depth and --mask go with a pose's render, not with --contact-sheet");
  }
  if (!args.pose.animation.empty() && !args.pose.time) throw UsageError("--animation goes with --time");
  if ((args.compareOptionGiven || !args.reportDir.empty()) && args.compare.empty()) {
    throw UsageError("--threshold, --fail-fraction, --warn-threshold, --warn-fraction, --report, --accept and --junit go "
                     "with --compare GOLDEN");
  }
}

// What was drawn, for the report page: the weights and time asked for, and the camera.
std::string describePose(const Args& args) {
  std::ostringstream out;
  for (const auto& [name, w] : args.pose.namedWeights) out << name << "=" << w << " ";
  for (const auto& [index, w] : args.pose.indexedWeights) out << "#" << index << "=" << w << " ";
  if (args.pose.time) out << "time " << *args.pose.time << (args.pose.animation.empty() ? "" : " of " + args.pose.animation) << " ";
  const sparsemorph::Camera& c = args.render.camera;
  out << "camera " << c.yawDegrees << "," << c.pitchDegrees << "," << c.distance << "," << c.fovDegrees << " "
      << args.render.width << "x" << args.render.height;
  return out.str();
}

// The method `default` stands for with this device and asset, named once for every render and
// the export alike; said on stderr where a candidate before it was refused.
std::string defaultMethod(const sparsemorph::Context& context, const sparsemorph::MorphAsset& asset,
                          const sparsemorph::SceneOptions& scene) {
  const sparsemorph::PosedScene probe(context.device(), asset, scene);
  for (const std::string& why : probe.refusedMethods()) std::fprintf(stderr, "morphrender: refused: %s\n", why.c_str());
  if (!probe.refusedMethods().empty()) {
    std::fprintf(stderr, "morphrender: drawing with %s, the first method this device takes\n", probe.method().c_str());
  }
  return probe.method();
}

// --info: which build of the sparse passes this device runs (docs/format.md, "Three builds").
void printSparseBuild(const sparsemorph::ContextOptions& options) {
  using namespace sparsemorph;
  try {
    const Context probe(options);
    const SparseKernels k = defaultSparseKernels(probe.device());
    std::printf("sparse on '%s': its %s build%s\n", probe.deviceName().c_str(), sparseKernelsName(k),
                k == SparseKernels::Int64   ? " (64-bit atomics)"
                : k == SparseKernels::Int32 ? " (32-bit atomics: no shaderInt64 or 64-bit atomics)"
                                            : " (32-bit atomics, no subgroup arithmetic, plain records)");
  } catch (const Error& e) {
    std::printf("sparse: no device to name a build for (%s)\n", e.what());
  }
}

// Skinned primitives are written skinned, in world space (glTF ignores a skinned mesh's node
// transform); the others mesh-local, as they are stored.
void exportObj(const sparsemorph::Context& context, const sparsemorph::MorphAsset& asset,
               const std::vector<std::vector<float>>& weights, const sparsemorph::PoseRequest& request,
               const std::string& path, const std::string& method) {
  using namespace sparsemorph;
  auto pose = evaluateAssetPose(context.device(), asset, weights, method);
  skinAssetPose(asset, pose, resolveNodeWorlds(asset, request));
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path + ": cannot be written");
  writePoseObj(asset, pose, out);
  out.close();
  if (!out) throw Error(path + ": writing failed");
  std::fprintf(stderr, "morphrender: %zu primitive(s) posed on %s, written to %s\n", pose.size(),
               context.deviceName().c_str(), path.c_str());
}

int run(const Args& args) {
  using namespace sparsemorph;
  MorphAsset loaded = loadAsset(args.asset, args.targets);
  if (args.epsilon.value > 0.0) {
    const PruneReport pruned = pruneSmallDeltas(loaded, args.epsilon);
    if (args.info) std::printf("%s\n", describePrune(pruned).c_str());
  }
  const MorphAsset& asset = loaded;
  for (const std::string& warning : asset.warnings) std::fprintf(stderr, "morphrender: warning: %s\n", warning.c_str());
  if (args.info) std::fputs(describeAsset(asset).c_str(), stdout);
  if (args.info) printSparseBuild(args.context);
  if (args.exportObj.empty() && !renders(args)) return 0;
  const auto weights = resolveMeshWeights(asset, args.pose);
  Context context(args.context);
  SceneOptions scene = args.scene;
  if (scene.method == kAutoMethod) {  // the cheapest for this pose on this device (methods/cost_model.h)
    bool calibrated = false;
    const CostModel model = loadOrCalibrateCostModel(context.device(), &calibrated);
    const MethodChoice choice = chooseAssetMethod(context.device(), model, asset, weights, scene.methodOptions, args.render);
    std::fprintf(stderr, "morphrender: --method auto: %s%s\n", choice.reason.c_str(),
                 calibrated ? "; calibrated now and cached" : "");
    scene.method = choice.method;
  }
  if (scene.method == kDefaultMethod) scene.method = defaultMethod(context, asset, scene);
  if (!args.exportObj.empty()) exportObj(context, asset, weights, args.pose, args.exportObj, scene.method);
  int status = 0;
  if (renders(args)) {
    const bool sheet = !args.contactSheet.empty();
    std::uint32_t dropped = 0;
    std::vector<float> depth;
    const bool wantDepth = !args.depth.empty() || !args.mask.empty();
    RenderSettings render = args.render;
    render.camera = facingFront(asset, render.camera);
    const Bounds framing = sheet ? Bounds{} : framingBounds(asset, args.pose, args.framing);
    const Image image = sheet ? renderContactSheet(context.device(), asset, render, args.columns, scene)
                              : renderAssetPose(context.device(), asset, weights, render, scene, &dropped,
                                                resolveNodeWorlds(asset, args.pose), wantDepth ? &depth : nullptr,
                                                &framing);
    if (dropped > 0) {
      std::fprintf(stderr, "morphrender: %s left %u active targets out (largest |w| kept)\n", args.method.c_str(),
                   dropped);
    }
    if (sheet && args.contactSheet != "-") {
      saveImage(image, args.contactSheet);
      std::fprintf(stderr, "morphrender: %ux%u contact sheet written to %s\n", image.width, image.height,
                   args.contactSheet.c_str());
    }
    const auto wrote = [&](const char* what, const std::string& path) {
      std::fprintf(stderr, "morphrender: %ux%u %s written to %s\n", image.width, image.height, what, path.c_str());
    };
    if (!args.out.empty()) saveImage(image, args.out), wrote("image", args.out);
    if (!args.depth.empty()) saveDepthImage(depth, image.width, image.height, args.depth), wrote("depth", args.depth);
    if (!args.mask.empty()) saveMaskImage(depth, image.width, image.height, args.mask), wrote("mask", args.mask);
    if (!args.compare.empty()) {
      status = checkAgainstGolden(image, {args.compare, args.reportDir, args.junit, args.asset, describePose(args),
                                          args.method, args.accept, args.compareSettings});
    }
  }
  if (context.validationEnabled() && context.validationErrors() + context.validationWarnings() > 0) {
    std::fprintf(stderr, "morphrender: the validation layer reported %u errors and %u warnings\n",
                 context.validationErrors(), context.validationWarnings());
    return 1;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  sparsemorph::retainFreedHostMemory();  // lavapipe's per-draw buffers (host_allocator.h)
  Args args;
  return sparsemorph::cli::runTool("morphrender", [&] { parse(argc, argv, args); }, [&] { return run(args); });
}
