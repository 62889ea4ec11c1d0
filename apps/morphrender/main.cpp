// morphrender: loads a glTF or OBJ target set, poses it on the GPU, and renders it to an image,
// compares the render with a golden image, exports the pose as OBJ, or prints what the asset holds.
//
//   morphrender ASSET [--targets DIR | --targets A.obj B.obj ...] [--weight NAME=VALUE]...
//               [--weight-index I=VALUE]... [--time T [--animation NAME]]
//               [--out IMAGE] [--compare GOLDEN] [--export-obj OUT.obj] [--info]
//
// Exit codes: 0 success, 1 bad input or failure (the message names the file), 2 bad arguments.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <sparsemorph/sparsemorph.h>

namespace {

struct Args {
  std::string asset;
  std::vector<std::filesystem::path> targets;
  sparsemorph::PoseRequest pose;
  std::string exportObj;
  bool info = false;
  std::string out;      // rendered image
  std::string compare;  // golden image
  std::string reportDir;
  std::string method = "sparse";
  std::string contactSheet;  // "-": render it for --compare without writing a file
  std::uint32_t columns = 0;
  sparsemorph::RenderSettings render;
  sparsemorph::CompareSettings compareSettings;
  sparsemorph::ContextOptions context;
};

void usage(FILE* to) {
  std::fputs(
      "usage: morphrender ASSET [--targets DIR | --targets A.obj B.obj ...]\n"
      "                   [--weight NAME=VALUE]... [--weight-index I=VALUE]...\n"
      "                   [--time T [--animation NAME]]\n"
      "                   [--out IMAGE] [--compare GOLDEN [--threshold T] [--fail-fraction F] [--report DIR]]\n"
      "                   [--export-obj OUT.obj] [--info] [--contact-sheet FILE|- [--columns N]]\n"
      "                   [--size WxH] [--samples N] [--camera YAW,PITCH[,DISTANCE[,FOV]]]\n"
      "                   [--shading lit|normals] [--wireframe] [--path fused|finalized] [--background R,G,B]\n"
      "                   [--method none|sparse|dense-compute|dense-attribute|cpu] [--device NAME|INDEX] [--validation]\n"
      "ASSET is .gltf, .glb, or a base .obj whose targets follow --targets. The image format follows the\n"
      "extension (.png, .exr keeps linear floats, .tif, .jpg). --compare exits 1 when the render differs\n"
      "from GOLDEN and writes <golden>.actual.png and <golden>.diff.png into --report (default: .).\n"
      "--contact-sheet renders one labelled tile per target at weight 1, plus the base; --size is the tile\n"
      "size, and --compare then compares the sheet.\n",
      to);
}

bool parseFloat(const std::string& text, float& out) {
  char* end = nullptr;
  out = std::strtof(text.c_str(), &end);
  return !text.empty() && end && *end == '\0';
}

// "NAME=VALUE" split at the last '='.
bool splitAssignment(const std::string& text, std::string& name, float& value) {
  const auto eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0) return false;
  name = text.substr(0, eq);
  return parseFloat(text.substr(eq + 1), value);
}

int parse(int argc, char** argv, Args& args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "morphrender: %s needs %s\n", a.c_str(), what);
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    } else if (a == "--targets") {
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) args.targets.emplace_back(argv[++i]);
      if (args.targets.empty()) {
        std::fprintf(stderr, "morphrender: --targets needs a directory or OBJ files\n");
        return 2;
      }
    } else if (a == "--weight") {
      const char* v = next("NAME=VALUE");
      std::string name;
      float value = 0.0f;
      if (!v || !splitAssignment(v, name, value)) {
        std::fprintf(stderr, "morphrender: --weight takes NAME=VALUE\n");
        return 2;
      }
      args.pose.namedWeights.emplace_back(name, value);
    } else if (a == "--weight-index") {
      const char* v = next("I=VALUE");
      std::string index;
      float value = 0.0f;
      char* end = nullptr;
      if (!v || !splitAssignment(v, index, value) || (std::strtoul(index.c_str(), &end, 10), *end != '\0')) {
        std::fprintf(stderr, "morphrender: --weight-index takes I=VALUE\n");
        return 2;
      }
      args.pose.indexedWeights.emplace_back(static_cast<std::uint32_t>(std::strtoul(index.c_str(), nullptr, 10)), value);
    } else if (a == "--time") {
      const char* v = next("seconds");
      float t = 0.0f;
      if (!v || !parseFloat(v, t)) {
        std::fprintf(stderr, "morphrender: --time takes seconds\n");
        return 2;
      }
      args.pose.time = t;
    } else if (a == "--animation") {
      const char* v = next("a name");
      if (!v) return 2;
      args.pose.animation = v;
    } else if (a == "--export-obj") {
      const char* v = next("a file");
      if (!v) return 2;
      args.exportObj = v;
    } else if (a == "--info") {
      args.info = true;
    } else if (a == "--out" || a == "--compare" || a == "--report" || a == "--method" || a == "--contact-sheet") {
      const char* v = next("a value");
      if (!v) return 2;
      (a == "--out" ? args.out : a == "--compare" ? args.compare : a == "--report" ? args.reportDir
       : a == "--method" ? args.method : args.contactSheet) = v;
    } else if (a == "--columns") {
      const char* v = next("a count");
      if (!v) return 2;
      args.columns = static_cast<std::uint32_t>(std::strtoul(v, nullptr, 10));
    } else if (a == "--wireframe") {
      args.render.wireframe = true;
    } else if (a == "--size") {
      const char* v = next("WxH");
      unsigned w = 0, h = 0;
      char tail = 0;
      if (!v || std::sscanf(v, "%ux%u%c", &w, &h, &tail) != 2) {
        std::fprintf(stderr, "morphrender: --size takes WxH, e.g. 512x512\n");
        return 2;
      }
      args.render.width = w;
      args.render.height = h;
    } else if (a == "--samples") {
      const char* v = next("a sample count");
      if (!v) return 2;
      args.render.samples = static_cast<std::uint32_t>(std::strtoul(v, nullptr, 10));
    } else if (a == "--camera") {
      const char* v = next("YAW,PITCH[,DISTANCE[,FOV]]");
      sparsemorph::Camera& c = args.render.camera;
      if (!v || std::sscanf(v, "%f,%f,%f,%f", &c.yawDegrees, &c.pitchDegrees, &c.distance, &c.fovDegrees) < 2) {
        std::fprintf(stderr, "morphrender: --camera takes YAW,PITCH[,DISTANCE[,FOV]] in degrees (distance 0: frame)\n");
        return 2;
      }
    } else if (a == "--background") {
      const char* v = next("R,G,B");
      glm::vec4& b = args.render.background;
      if (!v || std::sscanf(v, "%f,%f,%f", &b.r, &b.g, &b.b) != 3) {
        std::fprintf(stderr, "morphrender: --background takes R,G,B (linear, 0 to 1)\n");
        return 2;
      }
    } else if (a == "--shading" || a == "--path") {
      const char* v = next("a mode");
      if (!v) return 2;
      const std::string mode = v;
      if (a == "--shading" && (mode == "lit" || mode == "normals")) {
        args.render.shading = mode == "lit" ? sparsemorph::Shading::Lit : sparsemorph::Shading::Normals;
      } else if (a == "--path" && (mode == "fused" || mode == "finalized")) {
        args.render.fused = mode == "fused";
      } else {
        std::fprintf(stderr, "morphrender: %s does not know '%s'\n", a.c_str(), v);
        return 2;
      }
    } else if (a == "--threshold" || a == "--fail-fraction") {
      const char* v = next("a number");
      float x = 0.0f;
      if (!v || !parseFloat(v, x) || !(x >= 0.0f)) {
        std::fprintf(stderr, "morphrender: %s takes a number >= 0\n", a.c_str());
        return 2;
      }
      if (a == "--threshold") args.compareSettings.threshold = x; else args.compareSettings.failFraction = x;
    } else if (a == "--validation") {
      args.context.validation = sparsemorph::Validation::On;
    } else if (a == "--device") {
      const char* v = next("a name or index");
      if (!v) return 2;
      char* end = nullptr;
      const long index = std::strtol(v, &end, 10);
      if (*end == '\0') args.context.deviceIndex = static_cast<int>(index); else args.context.deviceName = v;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "morphrender: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (args.asset.empty()) {
      args.asset = a;
    } else {
      std::fprintf(stderr, "morphrender: more than one asset given ('%s')\n", a.c_str());
      return 2;
    }
  }
  if (!sparsemorph::parseMorphMethod(args.method)) {
    std::fprintf(stderr, "morphrender: unknown --method '%s' (none, sparse, dense-compute, dense-attribute, cpu)\n",
                 args.method.c_str());
    return 2;
  }
  if (args.asset.empty() ||
      (!args.info && args.exportObj.empty() && args.out.empty() && args.compare.empty() && args.contactSheet.empty())) {
    usage(stderr);
    return 2;
  }
  if (!args.pose.animation.empty() && !args.pose.time) {
    std::fprintf(stderr, "morphrender: --animation goes with --time\n");
    return 2;
  }
  return 0;
}

int run(const Args& args) {
  using namespace sparsemorph;
  const MorphAsset asset = loadAsset(args.asset, args.targets);
  if (args.info) std::fputs(describeAsset(asset).c_str(), stdout);
  if (args.exportObj.empty() && args.out.empty() && args.compare.empty() && args.contactSheet.empty()) return 0;
  const MorphMethod method = *parseMorphMethod(args.method);  // checked by parse()
  const auto weights = resolveMeshWeights(asset, args.pose);
  Context context(args.context);
  if (!args.exportObj.empty()) {
    const auto pose = evaluateAssetPose(context.device(), asset, weights);
    std::ofstream out(args.exportObj, std::ios::binary);
    if (!out) throw Error(args.exportObj + ": cannot be written");
    writePoseObj(asset, pose, out);
    out.close();
    if (!out) throw Error(args.exportObj + ": writing failed");
    std::fprintf(stderr, "morphrender: %zu primitive(s) posed on %s, written to %s\n", pose.size(),
                 context.deviceName().c_str(), args.exportObj.c_str());
  }
  int status = 0;
  if (!args.out.empty() || !args.compare.empty() || !args.contactSheet.empty()) {
    const bool sheet = !args.contactSheet.empty();
    std::uint32_t dropped = 0;
    const Image image = sheet ? renderContactSheet(context.device(), asset, args.render, args.columns)
                              : renderAssetPose(context.device(), asset, weights, args.render, method, &dropped);
    if (dropped > 0) {
      std::fprintf(stderr, "morphrender: dense-attribute binds %d targets; %u more active ones were left out (largest |w| kept)\n",
                   sparsemorph::kDenseAttributeSlots, dropped);
    }
    if (sheet && args.contactSheet != "-") {
      saveImage(image, args.contactSheet);
      std::fprintf(stderr, "morphrender: %ux%u contact sheet written to %s\n", image.width, image.height,
                   args.contactSheet.c_str());
    }
    if (!args.out.empty()) {
      saveImage(image, args.out);
      std::fprintf(stderr, "morphrender: %ux%u image written to %s\n", image.width, image.height, args.out.c_str());
    }
    if (!args.compare.empty()) {
      const Image golden = loadImage(args.compare);
      const CompareResult result = compareImages(image, golden, args.compareSettings);
      std::printf("compare %s: %s\n", args.compare.c_str(), result.summary.c_str());
      if (!result.pass) {
        const std::filesystem::path dir = args.reportDir.empty() ? std::filesystem::path(".") : std::filesystem::path(args.reportDir);
        std::filesystem::create_directories(dir);
        const std::string stem = std::filesystem::path(args.compare).stem().string();
        saveImage(image, dir / (stem + ".actual.png"));
        if (golden.width == image.width && golden.height == image.height) {
          saveImage(diffImage(image, golden, args.compareSettings), dir / (stem + ".diff.png"));
        }
        std::printf("compare %s: wrote %s and %s\n", args.compare.c_str(), (dir / (stem + ".actual.png")).string().c_str(),
                    (dir / (stem + ".diff.png")).string().c_str());
        status = 1;
      }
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
  Args args;
  if (const int rc = parse(argc, argv, args); rc != 0) return rc;
  try {
    return run(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "morphrender: %s\n", e.what());
    return 1;
  }
}
