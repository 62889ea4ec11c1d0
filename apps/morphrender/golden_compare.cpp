#include "golden_compare.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

namespace {

using namespace sparsemorph;

// The report files' common name: the golden's path as given, without its extension, each folder
// joined by '_' ("faces/a/ah.png": faces_a_ah): goldens of one name in two folders never share a
// report file.
std::string reportName(const std::string& golden) {
  std::string name;
  for (const auto& part : std::filesystem::path(golden).replace_extension().relative_path()) {
    const std::string p = part.string();
    if (p.empty() || p == ".") continue;
    if (!name.empty()) name += '_';
    name += p == ".." ? "up" : p;
  }
  return name.empty() ? "golden" : name;
}

struct Outcome {
  int status = 0;
  CompareReportRow row;  // for the report page
  std::string failure;  // a failure's message ("" passed)
  std::string note;     // a warning or an accept, for the test case's output
  std::vector<std::string> files;  // the report's images
};

// One <testcase> named by the golden, in the form GitLab, Jenkins and GitHub's reporters read
// (the images as Jenkins' [[ATTACHMENT|path]] lines). Written beside and renamed.
void writeJunit(const GoldenCheck& check, const Outcome& o) {
  std::string out = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<testsuites tests=\"1\" failures=\"" +
                    std::to_string(o.failure.empty() ? 0 : 1) + "\" errors=\"0\">\n  <testsuite name=\"morphrender --compare\" tests=\"1\" failures=\"" +
                    std::to_string(o.failure.empty() ? 0 : 1) + "\" errors=\"0\" skipped=\"0\">\n    <testcase name=\"" +
                    escapeMarkup(check.golden) + "\" classname=\"morphrender." +
                    escapeMarkup(std::filesystem::path(check.asset).stem().string()) + "\" time=\"0\">\n";
  if (!o.failure.empty()) {
    out += "      <failure message=\"" + escapeMarkup(o.failure) + "\">" + escapeMarkup(o.failure) + "</failure>\n";
  }
  std::string lines;
  if (!o.note.empty()) lines = "WARNING: " + o.note;
  for (const std::string& f : o.files) {
    if (!lines.empty()) lines += '\n';
    lines += "[[ATTACHMENT|" + f + "]]";
  }
  if (!lines.empty()) out += "      <system-out>" + escapeMarkup(lines) + "</system-out>\n";
  out += "    </testcase>\n  </testsuite>\n</testsuites>\n";
  const std::string partial = check.junit + ".partial";
  std::ofstream(partial) << out;
  std::error_code ec;
  std::filesystem::rename(partial, check.junit, ec);
  if (ec) throw Error(check.junit + ": cannot write the JUnit file (" + ec.message() + ")");
}

// The report's images: actual, and with a golden expected and difference (when sizes agree).
void writeImages(const Image& image, const Image* expected, const GoldenCheck& check, Outcome& o) {
  const std::filesystem::path dir(check.reportDir);
  std::filesystem::create_directories(dir);
  const std::string stem = reportName(check.golden);
  const auto write = [&](const Image& what, const std::string& suffix, std::filesystem::path& shown) {
    shown = std::filesystem::absolute(dir / (stem + suffix));
    saveImage(what, shown);
    o.files.push_back(shown.string());
  };
  write(image, ".actual.png", o.row.actual);
  if (expected) write(*expected, ".expected.png", o.row.expected);
  if (expected && expected->width == image.width && expected->height == image.height) {
    write(diffImage(image, *expected, check.settings), ".diff.png", o.row.diff);
  }
  std::string wrote;
  for (const std::string& f : o.files) {
    if (!wrote.empty()) wrote += ", ";
    wrote += f;
  }
  std::printf("compare %s: wrote %s\n", check.golden.c_str(), wrote.c_str());
}

Outcome compared(const Image& image, const GoldenCheck& check) {
  const char* golden = check.golden.c_str();
  Outcome o;
  o.row.name = check.golden;
  o.row.asset = check.asset;
  o.row.pose = check.pose;
  o.row.method = check.method;
  o.row.threshold = check.settings.threshold;
  if (!std::filesystem::exists(check.golden)) {
    if (check.accept) {
      saveImage(image, check.golden);
      o.row.outcome = "accepted";
      o.note = o.row.summary = "ACCEPTED: there was no golden; wrote this render as it";
      std::printf("compare %s: %s\n", golden, o.note.c_str());
      return o;
    }
    o.failure = "MISSING: no golden at that path; create it from this render with --accept (or --out " + check.golden + ")";
    std::printf("compare %s: %s\n", golden, o.failure.c_str());
    o.status = 1;
    o.row.outcome = "missing";
    o.row.summary = o.failure;
    if (!check.reportDir.empty()) writeImages(image, nullptr, check, o);
    return o;
  }
  const Image expected = loadImage(check.golden);
  const CompareResult result = compareImages(image, expected, check.settings);
  std::printf("compare %s: %s\n", golden, result.summary.c_str());
  o.row.summary = result.summary;
  o.row.meanError = result.meanError;
  o.row.maxError = result.maxError;
  o.row.failingPixels = result.failingPixels;
  o.row.pixels = result.pixels;
  o.row.outcome = !result.pass ? "failed" : result.warning ? "warning" : "passed";
  o.row.thumbnail = check.golden;
  if (result.pass) {
    if (result.warning) o.note = result.summary;
    return o;
  }
  if (check.accept) {
    saveImage(image, check.golden);
    o.row.outcome = "accepted";
    o.note = "ACCEPTED: wrote this render over the golden (" + result.summary + ")";
    std::printf("compare %s: ACCEPTED: wrote this render over the golden\n", golden);
    return o;
  }
  o.status = 1;
  o.failure = result.summary;
  if (check.reportDir.empty()) {
    std::printf("compare %s: give --report DIR to keep the render and a difference image, --accept to take it\n", golden);
    return o;
  }
  writeImages(image, &expected, check, o);
  return o;
}

}  // namespace

int checkAgainstGolden(const Image& image, const GoldenCheck& check) {
  const Outcome o = compared(image, check);
  if (!check.junit.empty()) writeJunit(check, o);
  if (!check.reportDir.empty()) {  // the page, whatever the outcome: what --report DIR is looked at in
    const std::filesystem::path page =
        std::filesystem::path(check.reportDir) / (reportName(check.golden) + ".html");
    std::filesystem::create_directories(check.reportDir);
    const CompareReportRow rows[] = {o.row};
    writeCompareReport("morphrender --compare " + check.golden, rows, page);
    std::printf("compare %s: the report page is %s\n", check.golden.c_str(), page.c_str());
  }
  return o.status;
}
