#pragma once
// The one median of the library's measurements and of its tools': morphbench's figures, the cost
// model's calibration and fit, auto's trial, the viewer's and the demo's timings.
#include <span>

namespace sparsemorph {

// The median of the samples: the middle one, the mean of the middle two for an even count, 0 for
// none. NaNs are not expected (measurements are finite).
double median(std::span<const double> samples);

struct SampleStats {
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};
SampleStats sampleStats(std::span<const double> samples);  // all 0 for none

}  // namespace sparsemorph
