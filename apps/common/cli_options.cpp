#include "cli_options.h"

#include <sparsemorph/error.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sparsemorph::cli {

void checkedAs(const std::string& option, const std::function<void()>& check) {
  try {
    check();
  } catch (const Error& e) {
    throw UsageError(option + ": " + e.what());
  }
}

namespace {

// "NAME=VALUE", split at the last '='.
std::pair<std::string, float> assignment(const std::string& option, const std::string& text, const char* what) {
  const auto eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0) throw UsageError(option + " takes " + what + ", not '" + text + "'");
  return {text.substr(0, eq), parseFloat(option, text.substr(eq + 1), what)};
}

bool parsePoseOption(const std::string& option, ArgumentList& args, PoseRequest& pose) {
  if (option == "--weight") {
    pose.namedWeights.push_back(assignment(option, args.value(option, "NAME=VALUE"), "NAME=VALUE"));
  } else if (option == "--weight-index") {
    const auto [index, value] = assignment(option, args.value(option, "I=VALUE"), "I=VALUE");
    pose.indexedWeights.emplace_back(parseCount(option, index, "I=VALUE"), value);
  } else if (option == "--time") {
    pose.time = parseFloat(option, args.value(option, "seconds"), "seconds");
  } else if (option == "--animation") {
    pose.animation = args.value(option, "a name or an index");
  } else {
    return false;
  }
  return true;
}

bool parseRenderOption(const std::string& option, ArgumentList& args, RenderSettings& render) {
  if (option == "--size") {
    const std::string v = args.value(option, "WxH");
    unsigned w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(v.c_str(), "%ux%u%c", &w, &h, &tail) != 2) throw UsageError("--size takes WxH, not '" + v + "'");
    render.width = w;
    render.height = h;
    checkedAs(option, [&] { checkRenderSettings(render); });
  } else if (option == "--camera") {
    const std::string v = args.value(option, "YAW,PITCH[,DISTANCE[,FOV]]");
    Camera& c = render.camera;
    if (std::sscanf(v.c_str(), "%f,%f,%f,%f", &c.yawDegrees, &c.pitchDegrees, &c.distance, &c.fovDegrees) < 2) {
      throw UsageError("--camera takes YAW,PITCH[,DISTANCE[,FOV]] in degrees (distance 0: frame), not '" + v + "'");
    }
    checkedAs(option, [&] { checkCamera(c); });
  } else {
    return false;
  }
  return true;
}

}  // namespace

std::string ArgumentList::value(const std::string& option, const char* what) {
  if (empty()) throw UsageError(option + " needs " + what);
  return take();
}

std::vector<std::string> ArgumentList::values(const std::string& option, const char* what) {
  std::vector<std::string> out;
  while (!empty() && args_[next_].rfind("--", 0) != 0) out.push_back(take());
  if (out.empty()) throw UsageError(option + " needs " + what);
  return out;
}

float parseFloat(const std::string& option, const std::string& text, const char* what) {
  char* end = nullptr;
  const float v = std::strtof(text.c_str(), &end);
  if (text.empty() || !end || *end != '\0') throw UsageError(option + " takes " + what + ", not '" + text + "'");
  return v;
}

std::uint32_t parseCount(const std::string& option, const std::string& text, const char* what) {
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || v > 0xFFFFFFFFll) {
    throw UsageError(option + " takes " + what + ", not '" + text + "'");
  }
  return static_cast<std::uint32_t>(v);
}

int runTool(const char* tool, const std::function<void()>& parse, const std::function<int()>& run) {
  try {
    parse();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n%s: --help lists every option\n", tool, e.what(), tool);
    return kExitUsage;
  }
  try {
    return run();
  } catch (const RequestError& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return kExitFailed;
  }
}

bool parseSharedOption(const std::string& option, ArgumentList& args, const SharedTargets& into) {
  if (into.pose && parsePoseOption(option, args, *into.pose)) return true;
  if (into.render && parseRenderOption(option, args, *into.render)) return true;
  if (into.epsilon && option == "--epsilon") {
    const std::string v = args.value(option, "a distance or a percentage");
    try {
      *into.epsilon = parseDeltaEpsilon(option, v);
    } catch (const Error& e) {
      throw UsageError(e.what());
    }
    return true;
  }
  if (!into.context) return false;
  if (option == "--validation") {
    into.context->validation = Validation::On;
  } else if (option == "--device") {
    const std::string v = args.value(option, "a name or index");
    char* end = nullptr;
    const long index = std::strtol(v.c_str(), &end, 10);
    if (!v.empty() && *end == '\0' && index >= 0) {
      into.context->deviceIndex = static_cast<int>(index);
    } else {
      into.context->deviceName = v;
    }
  } else {
    return false;
  }
  return true;
}

}  // namespace sparsemorph::cli
