// morphrender: loads a glTF or OBJ target set, poses it on the GPU and exports the pose as OBJ,
// or prints what the asset holds. Rendering to images arrives with issue 4.
//
//   morphrender ASSET [--targets DIR | --targets A.obj B.obj ...] [--weight NAME=VALUE]...
//               [--weight-index I=VALUE]... [--time T [--animation NAME]] --export-obj OUT.obj
//   morphrender ASSET [--targets ...] --info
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
  sparsemorph::ContextOptions context;
};

void usage(FILE* to) {
  std::fputs(
      "usage: morphrender ASSET [--targets DIR | --targets A.obj B.obj ...]\n"
      "                   [--weight NAME=VALUE]... [--weight-index I=VALUE]...\n"
      "                   [--time T [--animation NAME]] (--export-obj OUT.obj | --info)\n"
      "                   [--device NAME|INDEX] [--validation]\n"
      "ASSET is .gltf, .glb, or a base .obj whose targets follow --targets.\n",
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
  if (args.asset.empty() || (!args.info && args.exportObj.empty())) {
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
  if (args.info) {
    std::fputs(describeAsset(asset).c_str(), stdout);
    if (args.exportObj.empty()) return 0;
  }
  const auto weights = resolveMeshWeights(asset, args.pose);
  Context context(args.context);
  const auto pose = evaluateAssetPose(context.device(), asset, weights);
  std::ofstream out(args.exportObj, std::ios::binary);
  if (!out) throw Error(args.exportObj + ": cannot be written");
  writePoseObj(asset, pose, out);
  out.close();
  if (!out) throw Error(args.exportObj + ": writing failed");
  if (context.validationEnabled() && context.validationErrors() + context.validationWarnings() > 0) {
    std::fprintf(stderr, "morphrender: the validation layer reported %u errors and %u warnings\n",
                 context.validationErrors(), context.validationWarnings());
    return 1;
  }
  std::fprintf(stderr, "morphrender: %zu primitive(s) posed on %s, written to %s\n", pose.size(),
               context.deviceName().c_str(), args.exportObj.c_str());
  return 0;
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
