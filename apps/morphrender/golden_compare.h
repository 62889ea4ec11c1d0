#pragma once
// morphrender --compare: the render against a golden image, and what a CI run keeps of it (the
// report's images, --accept, JUnit XML).
#include <string>

#include <sparsemorph/sparsemorph.h>

struct GoldenCheck {
  std::string golden;     // the golden image's path
  std::string reportDir;  // --report: where a failure's images go ("" none)
  std::string junit;      // --junit: where the JUnit XML goes ("" none)
  std::string asset;      // for the test case's class name and the report page
  std::string pose;       // what was drawn, for the report page
  std::string method;
  bool accept = false;    // --accept: a missing or failing golden becomes the render
  sparsemorph::CompareSettings settings;
};

// Prints the outcome (PASS, PASS with a WARNING, FAIL, MISSING, ACCEPTED) and returns the exit
// code: 0 for a pass (a warning too) or an accept, 1 for a failure or a missing golden.
int checkAgainstGolden(const sparsemorph::Image& image, const GoldenCheck& check);
