// The per-device cost model behind `auto` (methods/cost_model.h): the prediction from each
// method's own traits (MethodInfo::cost), the choice, the fit and the cache file's text.
#include "sparsemorph/methods/cost_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "methods/cost_fit.h"
#include "sparsemorph/error.h"
#include "sparsemorph/statistics.h"
#include "sparsemorph/methods/morph_method.h"
#include "util/text_format.h"

namespace sparsemorph {

MeshLoad meshLoad(const MorphMesh& mesh, std::span<const float> weights, float threshold) {
  MeshLoad load{mesh.vertexCount(), mesh.targetCount(), 0, 0};
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    const float w = weights.empty() ? 1.0f : t < weights.size() ? weights[t] : 0.0f;
    if (std::isfinite(w) && std::fabs(w) > threshold && !mesh.targets[t].deltas.empty()) {
      ++load.activeTargets;
      load.activeDeltas += mesh.targets[t].deltas.size();
    }
  }
  return load;
}

double predictCostMs(const CostModel& model, std::string_view method, std::span<const MeshLoad> meshes,
                     const std::map<std::string, MethodSettings, std::less<>>& settings) {
  const auto it = model.methods.find(method);
  const MethodInfo* info = findMorphMethod(method);
  if (it == model.methods.end() || !info) return std::numeric_limits<double>::infinity();
  const MethodCostTerms& k = it->second;
  const MethodCostTraits& traits = info->cost;
  double ms = 0.0;
  for (const MeshLoad& m : meshes) {
    if (m.activeTargets == 0 && traits.idleIsFree) continue;
    const auto mine = settings.find(method);
    const double slots =
        traits.slotsPerVertex ? traits.slotsPerVertex(m, model.attributeSlots, mine != settings.end() ? mine->second : MethodSettings{})
                              : 0.0;
    ms += k.fixedMs + k.perDeltaMs * static_cast<double>(m.activeDeltas) + k.perVertexMs * m.vertices +
          k.perVertexSlotMs * m.vertices * slots;
  }
  return ms;
}

MethodChoice chooseMethod(const CostModel& model, std::span<const MeshLoad> meshes,
                          const std::map<std::string, MethodSettings, std::less<>>& settings) {
  std::vector<std::pair<double, std::string>> ranked;
  for (const MethodInfo& m : morphMethods()) {
    if (m.cost.role != AutoRole::Candidate || !model.methods.count(m.name)) continue;
    ranked.emplace_back(predictCostMs(model, m.name, meshes, settings), std::string(m.name));
  }
  if (ranked.empty()) throw Error("the cost model of " + model.device + " has no method to choose from");
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  MethodChoice choice{ranked[0].second, ranked[0].first, {}, {}};
  for (const auto& [ms, name] : ranked) choice.ranked.emplace_back(name, ms);
  choice.reason = ranked[0].second + util::formatNumbers(": predicted %.3f ms", ranked[0].first);
  for (std::size_t i = 1; i < ranked.size(); ++i) {
    choice.reason += (i == 1 ? "; " : ", ") + ranked[i].second + util::formatNumbers(" %.3f", ranked[i].first);
  }
  choice.reason += " (cost model of " + model.device + ")";
  return choice;
}

namespace {

// The cache file's first line. Its number goes up whenever the methods' costs change (a shader or
// a method's data layout): a model measured before is then measured again, not trusted.
// 2: sparse-vertex's shader variants and dense-attribute's packed layout (2026-12-17).
// 3: sparse's texel records (2026-12-17).
const std::string kHeader = "sparsemorph cost model 3";

// Least squares for y = X b (columns: 1, deltas, vertices, vertices x slots), by the normal
// equations with the columns a method does not use left out; a term that comes out negative is
// fixed at zero (the most negative first) and the rest refitted. `relative`: each sample weighted
// by 1 / y^2, so that the fit minimizes relative errors (below 0.02 ms a measured cost is noise,
// even negative: weighted as 0.02).
MethodCostTerms leastSquares(const std::vector<std::array<double, 4>>& rows, const std::vector<double>& y,
                             std::array<bool, 4> use, bool relative) {
  for (int pass = 0; pass <= 4; ++pass) {
    double a[4][5] = {};
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const double w = relative ? 1.0 / std::pow(std::max(y[r], 0.02), 2.0) : 1.0;
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) a[i][j] += use[i] && use[j] ? w * rows[r][i] * rows[r][j] : 0.0;
        a[i][4] += use[i] ? w * rows[r][i] * y[r] : 0.0;
      }
    }
    for (int i = 0; i < 4; ++i) {
      if (!use[i]) a[i][i] = 1.0;  // a fixed zero
    }
    for (int c = 0; c < 4; ++c) {  // Gauss-Jordan with partial pivoting
      int pivot = c;
      for (int r = c + 1; r < 4; ++r) {
        if (std::fabs(a[r][c]) > std::fabs(a[pivot][c])) pivot = r;
      }
      std::swap(a[c], a[pivot]);
      if (std::fabs(a[c][c]) < 1e-300) continue;
      for (int r = 0; r < 4; ++r) {
        if (r == c) continue;
        const double f = a[r][c] / a[c][c];
        for (int k = c; k < 5; ++k) a[r][k] -= f * a[c][k];
      }
    }
    double b[4];
    int worst = -1;
    for (int i = 0; i < 4; ++i) {
      b[i] = use[i] && std::fabs(a[i][i]) > 1e-300 ? a[i][4] / a[i][i] : 0.0;
      if (b[i] < 0.0 && (worst < 0 || b[i] < b[worst])) worst = i;
    }
    if (worst < 0) return {b[0], b[1], b[2], b[3]};
    use[worst] = false;
  }
  return {};
}

double predicted(const MethodCostTerms& t, const std::array<double, 4>& row) {
  return t.fixedMs * row[0] + t.perDeltaMs * row[1] + t.perVertexMs * row[2] + t.perVertexSlotMs * row[3];
}

// The median relative error of a fit over the samples (costs under 0.02 ms counted as 0.02): a
// sample that noise spoiled does not decide it.
double medianRelativeError(const MethodCostTerms& t, const std::vector<std::array<double, 4>>& rows,
                           const std::vector<double>& y) {
  std::vector<double> e;
  for (std::size_t r = 0; r < rows.size(); ++r) e.push_back(std::fabs(predicted(t, rows[r]) - y[r]) / std::max(y[r], 0.02));
  return median(e);
}

}  // namespace

// Two fits, of absolute and of relative errors, and the one whose median relative error is
// smaller. Plain least squares lets the large calibration meshes swamp the small ones (a 20% noise
// on a 2 ms sample made a 0.05 ms face predicted at 0.16 ms, and auto picked the wrong method for
// it); the relative fit alone let one noisy near-zero sample pull every term to zero.
MethodCostTerms fitCostTerms(const std::vector<std::array<double, 4>>& rows, const std::vector<double>& y,
                             std::array<bool, 4> use) {
  const MethodCostTerms relative = leastSquares(rows, y, use, true);
  const MethodCostTerms absolute = leastSquares(rows, y, use, false);
  return medianRelativeError(relative, rows, y) <= medianRelativeError(absolute, rows, y) ? relative : absolute;
}

std::string serializeCostModel(const CostModel& model) {
  std::ostringstream s;
  s.precision(9);
  s << kHeader << "\ndevice " << model.device << "\nslots " << model.attributeSlots << "\n";
  for (const auto& [name, k] : model.methods) {
    s << "method " << name << ' ' << k.fixedMs << ' ' << k.perDeltaMs << ' ' << k.perVertexMs << ' ' << k.perVertexSlotMs
      << "\n";
  }
  return s.str();
}

CostModel parseCostModel(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  CostModel model;
  if (!std::getline(in, line) || line != kHeader) throw Error(source + ": not a cost model (" + kHeader + ")");
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string key;
    l >> key;
    if (key == "device") {
      model.device = line.size() > 7 ? line.substr(7) : "";
    } else if (key == "slots") {
      l >> model.attributeSlots;
    } else if (key == "method") {
      std::string name;
      MethodCostTerms k;
      l >> name >> k.fixedMs >> k.perDeltaMs >> k.perVertexMs >> k.perVertexSlotMs;
      if (l.fail() || !std::isfinite(k.fixedMs + k.perDeltaMs + k.perVertexMs + k.perVertexSlotMs)) {
        throw Error(source + ": malformed line '" + line + "'");
      }
      model.methods[name] = k;
    } else if (!key.empty()) {
      throw Error(source + ": unknown line '" + line + "'");
    }
  }
  if (model.methods.empty()) throw Error(source + ": no methods");
  return model;
}

}  // namespace sparsemorph
