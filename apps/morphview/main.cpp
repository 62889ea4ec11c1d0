// morphview: open a rig, drag a slider per target, watch it change; scriptable for tests and
// screenshots. The window, frames and panels are in viewer_*.cpp; this file parses the options.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <cli_options.h>

#include "host_allocator.h"
#include "viewer_app.h"

namespace {

using sparsemorph::cli::ArgumentList;
using sparsemorph::cli::UsageError;

void usage(std::FILE* out) {
  std::fputs(
      "usage: morphview ASSET [options]     (.gltf, .glb, or an OBJ base with --targets DIR)\n"
      "  --targets DIR         OBJ target set: one OBJ per target beside the base\n"
      "  --method NAME         default (the first exact method the device takes), sparse, sparse-vertex,\n"
      "                        dense-compute, dense-attribute, cpu, none, or auto\n"
      "  --weight NAME=V --weight-index I=V --time T --animation NAME   the starting pose\n"
      "  --size WxH (1280x720)  --camera YAW,PITCH[,DISTANCE[,FOV]]  --no-vsync  --hide-ui\n"
      "  --frames N            run N frames, then exit (default: until the window closes)\n"
      "  --screenshot FILE     write the last frame (with its UI unless --hide-ui) as PNG/EXR\n"
      "  --ui-script FILE      run actions, one per line, then exit:\n"
      "                        set NAME V | solo NAME | unsolo NAME | mute NAME | unmute NAME | reset\n"
      "                        range LO HI | method NAME | frames N | resize W H | screenshot FILE | ui on|off\n"
      "  --report-fps          print the median frame time and frames per second at exit\n"
      "  --device NAME|INDEX --validation\n"
      "Mouse: left-drag orbits, right-drag pans, wheel zooms; F frames the pose. Files dropped on the\n"
      "window are opened; a bad one shows its error and keeps the current asset.\n",
      out);
}

bool parseOwn(const std::string& a, ArgumentList& list, morphview::ViewerOptions& o) {
  if (a == "--targets") {
    for (const std::string& t : list.values(a, "a directory or OBJ files")) o.targets.emplace_back(t);
  } else if (a == "--method") {
    o.method = list.value(a, "a method name");
  } else if (a == "--frames") {
    o.frames = sparsemorph::cli::parseCount(a, list.value(a, "a count"));
    if (o.frames == 0) throw UsageError("--frames must be at least 1");
  } else if (a == "--screenshot") {
    o.screenshot = list.value(a, "a file");
  } else if (a == "--ui-script") {
    o.script = list.value(a, "a file");
  } else if (a == "--no-vsync") {
    o.vsync = false;
  } else if (a == "--hide-ui") {
    o.showUi = false;
  } else if (a == "--report-fps") {
    o.reportFps = true;
  } else {
    return false;
  }
  return true;
}

void parse(int argc, char** argv, morphview::ViewerOptions& o) {
  ArgumentList list(argc, argv);
  o.render.width = 1280;
  o.render.height = 720;
  const sparsemorph::cli::SharedTargets shared{&o.pose, &o.render, &o.context, nullptr};
  while (!list.empty()) {
    const std::string a = list.take();
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    }
    if (sparsemorph::cli::parseSharedOption(a, list, shared) || parseOwn(a, list, o)) continue;
    if (!a.empty() && a[0] == '-') throw UsageError("unknown option '" + a + "'");
    if (!o.asset.empty()) throw UsageError("more than one asset given ('" + a + "')");
    o.asset = a;
  }
  if (!sparsemorph::isMorphMethodName(o.method)) {
    throw UsageError("unknown --method '" + o.method + "' (" + sparsemorph::morphMethodNames(", ", true) + ")");
  }
  if (o.asset.empty()) {
    if (argc < 2) usage(stderr);
    throw UsageError("no asset given");
  }
}

}  // namespace

int main(int argc, char** argv) {
  sparsemorph::retainFreedHostMemory();  // lavapipe's per-draw buffers (host_allocator.h)
  morphview::ViewerOptions options;
  return sparsemorph::cli::runTool("morphview", [&] { parse(argc, argv, options); }, [&] {
    morphview::App app(options);
    return app.run();
  });
}
