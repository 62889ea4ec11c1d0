#pragma once
// Command-line parsing shared by the tools (morphrender, morphbench, morphdemo): an argument
// cursor, number parsing, and the options every tool spells the same way.
//   --weight NAME=V  --weight-index I=V  --time T  --animation NAME   (a pose)
//   --size WxH  --camera YAW,PITCH[,DISTANCE[,FOV]]                   (a render)
//   --device NAME|INDEX  --validation                                (the Vulkan context)
//   --epsilon E|P%                                                   (deltas dropped at load)
// A bad value throws UsageError naming the option and what it takes; the tools exit 2 with it.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <sparsemorph/morph/delta_pruning.h>
#include <sparsemorph/render/offscreen_renderer.h>
#include <sparsemorph/scene/posed_scene.h>
#include <sparsemorph/vulkan/context.h>

namespace sparsemorph::cli {

// Every tool's exit code.
inline constexpr int kExitDone = 0;    // done, every check and comparison within its bound
inline constexpr int kExitFailed = 1;  // the work failed: a file unreadable or malformed, a result
                                       // outside its bound, a comparison that differs, a device error
inline constexpr int kExitUsage = 2;   // bad usage: an unknown option, a bad value, a target,
                                       // animation, index or --device the input or machine does
                                       // not have, nothing to measure

// A tool's main(): `parse`, then `run`'s exit code. Prints "<tool>: <message>" for what either
// throws: anything from `parse`, or a RequestError from `run`, exits kExitUsage; anything else
// from `run` kExitFailed.
int runTool(const char* tool, const std::function<void()>& parse, const std::function<int()>& run);

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A cursor over argv[1..].
class ArgumentList {
 public:
  ArgumentList(int argc, char** argv) : args_(argv + 1, argv + argc) {}
  bool empty() const { return next_ >= args_.size(); }
  std::string take() { return args_.at(next_++); }
  // The value after `option`; throws UsageError "<option> needs <what>" at the end.
  std::string value(const std::string& option, const char* what);
  // The arguments after `option` up to the next one starting with "--" (at least one).
  std::vector<std::string> values(const std::string& option, const char* what);

 private:
  std::vector<std::string> args_;
  std::size_t next_ = 0;
};

// Runs the library's check of an option's value (checkRenderSettings, checkCamera, shadingNamed):
// its Error becomes the UsageError "<option>: <the library's message>", so the rule is the
// library's and the exit code a usage error's.
void checkedAs(const std::string& option, const std::function<void()>& check);

// Whole-string numbers; UsageError "<option> takes <what>, not '<text>'" otherwise.
float parseFloat(const std::string& option, const std::string& text, const char* what = "a number");
std::uint32_t parseCount(const std::string& option, const std::string& text, const char* what = "a non-negative integer");

// Where the shared options go; a null target: the tool does not take those options.
struct SharedTargets {
  PoseRequest* pose = nullptr;
  RenderSettings* render = nullptr;
  ContextOptions* context = nullptr;
  DeltaEpsilon* epsilon = nullptr;
};

// Consumes `option` and its value when it is a shared option this tool takes; false otherwise.
bool parseSharedOption(const std::string& option, ArgumentList& args, const SharedTargets& into);

}  // namespace sparsemorph::cli
