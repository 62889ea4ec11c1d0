#pragma once
// The page a regression run is looked at in: one self-contained HTML file (images inline as data
// URIs, no script, font or style from outside; opens from file:// offline), the run's counts
// first, then every failing row with golden, actual and difference side by side and a toggle
// between golden and actual, then the passing rows compactly with thumbnails. Written by
// `python3 -m sparsemorph.regress --html` and `morphrender --compare --report DIR`.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace sparsemorph {

struct CompareReportRow {
  std::string name;     // the golden, as the run names it
  std::string asset;
  std::string pose;     // nonzero weights, time, camera: what was drawn, as text
  std::string method;
  // "passed", "warning" (passed with one), "failed", "missing", "accepted" or "error".
  std::string outcome;
  std::string summary;  // the comparison's line, or the error
  double meanError = 0.0, maxError = 0.0;
  std::uint64_t failingPixels = 0, pixels = 0;
  float threshold = 0.0f;
  // PNG files shown (empty: none): a failure's actual, expected and difference; a pass's thumbnail.
  std::filesystem::path actual, expected, diff, thumbnail;
};

// Text made safe inside HTML and XML, in content and in quoted attributes: & < > " escaped.
std::string escapeMarkup(const std::string& text);

// Writes the page (beside and renamed); Error naming the file when it cannot, or when an image
// named cannot be read.
void writeCompareReport(const std::string& title, std::span<const CompareReportRow> rows,
                        const std::filesystem::path& file);

}  // namespace sparsemorph
