#pragma once
// Saving, loading and comparing rendered images through OpenImageIO.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "sparsemorph/render/image.h"

namespace sparsemorph {

// encodeSrgb / decodeSrgb: render/image.h.

// The extension picks the format (.png, .exr, .tif/.tiff, .jpg/.jpeg, ...). EXR keeps linear half
// floats; 8-bit formats get the sRGB transfer function; JPEG drops alpha. Throws Error naming the
// file on an unknown extension or a failed write.
void saveImage(const Image& image, const std::filesystem::path& path);

// A depth image (RenderedFrame::depth: distances along the view axis, 0 where nothing was drawn)
// as one 32-bit float channel named Z, in a float format (.exr, .tif/.tiff); anything else is an
// Error naming the file. saveMaskImage writes where something was drawn (depth > 0) as an 8-bit
// grey image, 255 there and 0 elsewhere, in any 8-bit format (.png, .tif, ...).
void saveDepthImage(std::span<const float> depth, std::uint32_t width, std::uint32_t height,
                    const std::filesystem::path& path);
void saveMaskImage(std::span<const float> depth, std::uint32_t width, std::uint32_t height,
                   const std::filesystem::path& path);

// Any format OpenImageIO reads, as linear RGBA (8/16-bit files are decoded from sRGB).
Image loadImage(const std::filesystem::path& path);

// A failure and, as OpenImageIO's idiff has them, a warning: an image fails when more than
// failFraction of its pixels differ by more than threshold in a channel, and passes with a
// warning when more than warnFraction differ by more than warnThreshold (0: no warnings).
struct CompareSettings {
  float threshold = 2.5f / 255.0f;  // per channel, on sRGB-encoded values in [0, 1]
  double failFraction = 0.002;      // share of pixels allowed past the threshold
  float warnThreshold = 0.0f;       // 0: off; else at most threshold
  double warnFraction = 0.0;        // share of pixels allowed past warnThreshold without a warning
  // Another driver's raster edges: a pixel past the threshold still passes where it lies, within
  // the threshold, in the range of the golden's values within this many pixels (an edge of a
  // triangle or of a texture's texels one pixel over, as SwiftShader draws lavapipe's goldens;
  // a wrong colour in a flat region still fails). 0: pixel for pixel; at most 2.
  std::uint32_t edgePixels = 0;
};

// The one tolerance for a golden made on another driver (lavapipe's goldens on SwiftShader or a
// GPU): its raster edges one pixel over, the threshold and fraction as they are.
inline constexpr std::uint32_t kOtherDriverEdgePixels = 1;

struct CompareResult {
  bool pass = false;
  bool warning = false;    // passed, with more than warnFraction of the pixels past warnThreshold
  double meanError = 0.0;  // on sRGB-encoded values
  double maxError = 0.0;
  std::uint64_t failingPixels = 0;
  std::uint64_t warningPixels = 0;  // past warnThreshold (0 without warnings)
  std::uint64_t pixels = 0;
  std::string summary;  // one line, for reports
};

// The one rule of CompareSettings (the tools' --threshold, --fail-fraction, --warn-threshold and
// --warn-fraction, Python's compare): threshold in (0, 1] on the 0..1 scale, failFraction in
// [0, 1], warnThreshold 0 or in (0, threshold], warnFraction in [0, 1]. RequestError naming the units.
void checkCompareSettings(const CompareSettings& settings);

// Compares the images as an 8-bit file holds them (sRGB-encoded colour, 256 levels: what a
// reviewer sees), with ImageBufAlgo::compare; checkCompareSettings first.
CompareResult compareImages(const Image& actual, const Image& golden, const CompareSettings& settings = {});

// |actual - golden| scaled so that the threshold is mid-grey, for reports.
Image diffImage(const Image& actual, const Image& golden, const CompareSettings& settings = {});

}  // namespace sparsemorph
