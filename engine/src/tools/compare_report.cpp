// The regression report page (compare_report.h). Plain HTML and CSS; an inline script only notes
// each image's natural size and follows the address's #show=actual, so a browser test (and a
// reader's bookmark) can see both states of the toggle.
#include "sparsemorph/tools/compare_report.h"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <fstream>
#include <map>
#include <sstream>

#include "sparsemorph/error.h"
#include "util/base64.h"

namespace sparsemorph {
namespace {

struct Png {
  std::string dataUri;
  std::uint32_t width = 0, height = 0;
};

// The file as a data URI, and its size from the IHDR chunk (bytes 16..23, big-endian).
Png inlinePng(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open the image the report shows");
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (bytes.size() < 24 || bytes.compare(1, 3, "PNG") != 0) throw Error(path.string() + ": not a PNG file");
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {"data:image/png;base64," + util::toBase64(bytes), be32(16), be32(20)};
}

std::string image(const std::filesystem::path& path, const char* role, std::uint32_t width = 0) {
  const Png png = inlinePng(path);
  const std::uint32_t shown = width ? width : png.width;
  return "<img class=\"" + std::string(role) + "\" src=\"" + png.dataUri + "\" width=\"" + std::to_string(shown) +
         "\" data-width=\"" + std::to_string(png.width) + "\" data-height=\"" + std::to_string(png.height) +
         "\" alt=\"" + role + "\">";
}

constexpr const char* kStyle = R"(
body { font: 14px/1.4 sans-serif; margin: 1.5em; color: #222; }
#counts span { margin-right: 1.2em; font-weight: bold; }
span.failed, span.missing, span.error { color: #b00020; } span.warning, span.accepted { color: #9a6700; }
span.passed { color: #116329; }
article { border-top: 1px solid #ccc; padding: 0.8em 0; }
article h2 { font-size: 15px; margin: 0 0 0.3em; }
dl { display: grid; grid-template-columns: max-content auto; gap: 0 1em; margin: 0.3em 0; }
dt { color: #666; } dd { margin: 0; font-family: monospace; }
.images { display: flex; gap: 1em; flex-wrap: wrap; align-items: flex-start; }
figure { margin: 0; } figcaption { color: #666; font-size: 12px; }
img { image-rendering: pixelated; background: #888; display: block; }
.flip input { margin: 0 0.3em 0 0; }
.flip .shows-actual { display: none; }
.flip input:checked ~ .stack .shows-actual { display: block; }
.flip input:checked ~ .stack .shows-expected { display: none; }
#passing li { list-style: none; display: flex; gap: 0.6em; align-items: center; margin: 0.2em 0; }
#passing img { width: 48px; }
)";

constexpr const char* kScript = R"(
for (const img of document.images) {
  const note = () => { img.dataset.naturalWidth = img.naturalWidth; img.dataset.naturalHeight = img.naturalHeight; };
  img.complete ? note() : img.addEventListener('load', note);
}
function showing() {
  for (const stack of document.querySelectorAll('.stack')) {
    const shown = [...stack.querySelectorAll('img')].filter(i => getComputedStyle(i).display !== 'none');
    stack.dataset.showing = shown.map(i => i.className.replace('shows-', '')).join(' ');
  }
}
for (const box of document.querySelectorAll('.flip input')) box.addEventListener('change', showing);
if (location.hash === '#show=actual') for (const box of document.querySelectorAll('.flip input')) box.checked = true;
showing();
)";

void writeFailing(std::ostream& out, const CompareReportRow& r, std::size_t index) {
  out << "<article class=\"row " << escapeMarkup(r.outcome) << "\" data-outcome=\"" << escapeMarkup(r.outcome) << "\">\n<h2>"
      << escapeMarkup(r.name) << " <span class=\"" << escapeMarkup(r.outcome) << "\">" << escapeMarkup(r.outcome) << "</span></h2>\n<dl>";
  const auto item = [&](const char* key, const std::string& value) {
    if (!value.empty()) out << "<dt>" << key << "</dt><dd>" << escapeMarkup(value) << "</dd>";
  };
  item("asset", r.asset);
  item("pose", r.pose);
  item("method", r.method);
  item("result", r.summary);
  if (!r.diff.empty()) {  // figures of a comparison that ran (sizes agreed)
    char figures[200];
    std::snprintf(figures, sizeof figures, "mean error %.5f, max error %.5f, %llu of %llu pixels past %.4f", r.meanError,
                  r.maxError, static_cast<unsigned long long>(r.failingPixels), static_cast<unsigned long long>(r.pixels),
                  r.threshold);
    item("figures", figures);
  }
  out << "</dl>\n<div class=\"images\">\n";
  const std::uint32_t width = r.actual.empty() ? 0 : std::max<std::uint32_t>(inlinePng(r.actual).width, 128);
  const auto figure = [&](const std::filesystem::path& p, const char* caption, const char* role) {
    if (!p.empty()) out << "<figure><figcaption>" << caption << "</figcaption>" << image(p, role, width) << "</figure>\n";
  };
  figure(r.expected, "golden", "expected");
  figure(r.actual, "actual", "actual");
  figure(r.diff, "difference", "diff");
  if (!r.expected.empty() && !r.actual.empty()) {
    // The checkbox comes before the stack, its sibling, so that CSS alone flips what shows.
    const std::string id = "flip" + std::to_string(index);
    out << "<figure class=\"flip\"><input type=\"checkbox\" id=\"" << id << "\"><label for=\"" << id
        << "\">golden / actual: click to flip</label>\n<div class=\"stack\">" << image(r.expected, "shows-expected", width)
        << image(r.actual, "shows-actual", width) << "</div></figure>\n";
  }
  out << "</div>\n</article>\n";
}

}  // namespace

std::string escapeMarkup(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void writeCompareReport(const std::string& title, std::span<const CompareReportRow> rows,
                        const std::filesystem::path& file) {
  std::map<std::string, std::size_t> counts;
  for (const CompareReportRow& r : rows) ++counts[r.outcome];
  std::ostringstream out;
  out << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escapeMarkup(title)
      << "</title>\n<style>" << kStyle << "</style></head>\n<body>\n<h1>" << escapeMarkup(title) << "</h1>\n<p id=\"counts\"";
  for (const char* k : {"passed", "warning", "failed", "missing", "accepted", "error"}) {
    out << " data-" << k << "=\"" << (counts.count(k) ? counts[k] : 0) << "\"";
  }
  out << ">";
  for (const char* k : {"passed", "warning", "failed", "missing", "accepted", "error"}) {
    if (counts.count(k)) out << "<span class=\"" << k << "\">" << counts[k] << " " << k << "</span>";
  }
  out << "<span>of " << rows.size() << (rows.size() == 1 ? " row" : " rows") << "</span></p>\n<section id=\"failing\">\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].outcome != "passed" && rows[i].outcome != "warning") writeFailing(out, rows[i], i);
  }
  out << "</section>\n<section id=\"passing\"><h2>Passing</h2><ul>\n";
  for (const CompareReportRow& r : rows) {
    if (r.outcome != "passed" && r.outcome != "warning") continue;
    out << "<li class=\"" << r.outcome << "\">" << (r.thumbnail.empty() ? "" : image(r.thumbnail, "thumb", 48)) << "<span>"
        << escapeMarkup(r.name) << "</span> <span class=\"" << r.outcome << "\">" << escapeMarkup(r.summary) << "</span></li>\n";
  }
  out << "</ul></section>\n<script>" << kScript << "</script>\n</body></html>\n";
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream f(partial, std::ios::binary);
    f << out.str();
    if (!f) throw Error(file.string() + ": cannot write the report");
  }
  std::error_code ec;
  std::filesystem::rename(partial, file, ec);
  if (ec) throw Error(file.string() + ": cannot write the report (" + ec.message() + ")");
}

}  // namespace sparsemorph
