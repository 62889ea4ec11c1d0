#include "sparsemorph/assets/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "sparsemorph/error.h"

namespace sparsemorph {

namespace {

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool isLinearFormat(const std::string& ext) { return ext == ".exr" || ext == ".hdr"; }

// RGBA as an 8-bit file holds it: colour sRGB-encoded, alpha as is, each rounded to the nearest
// of 256 levels (NaN: 0), as an ImageBuf. A float render and the PNG written from it are the same
// image here, and so are Python's uint8 array and the file: every caller gets one set of figures.
float as8Bit(float encoded) { return encoded >= 0.0f ? std::round(std::min(encoded, 1.0f) * 255.0f) / 255.0f : 0.0f; }

OIIO::ImageBuf encodedBuffer(const Image& image) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(static_cast<int>(image.width), static_cast<int>(image.height), 4, OIIO::TypeDesc::FLOAT));
  std::vector<float> data(image.rgba.size());
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = as8Bit((i % 4 == 3) ? image.rgba[i] : encodeSrgb(image.rgba[i]));
  buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, data.data());
  return buf;
}

}  // namespace

void saveImage(const Image& image, const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string ext = lowerExtension(path);
  const bool linear = isLinearFormat(ext);
  const int channels = (ext == ".jpg" || ext == ".jpeg") ? 3 : 4;
  auto out = OIIO::ImageOutput::create(file);
  if (!out) throw Error(file + ": no image format for the extension '" + ext + "' (" + OIIO::geterror() + ")");
  OIIO::ImageSpec spec(static_cast<int>(image.width), static_cast<int>(image.height), channels,
                       linear ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", linear ? "Linear" : "sRGB");
  spec.attribute("Software", "sparsemorph");
  spec.attribute("oiio:UnassociatedAlpha", 1);  // our alpha is straight: keep colours as they are
  std::vector<float> data(std::size_t(image.width) * image.height * channels);
  for (std::size_t p = 0; p < std::size_t(image.width) * image.height; ++p) {
    for (int c = 0; c < channels; ++c) {
      const float v = image.rgba[p * 4 + c];
      data[p * channels + c] = (linear || c == 3) ? v : encodeSrgb(v);
    }
  }
  if (!out->open(file, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, data.data()) || !out->close()) {
    throw Error(file + ": cannot be written: " + out->geterror());
  }
}

namespace {

// One channel of `values` (width * height of them) written as `format`.
void saveChannel(std::span<const float> values, std::uint32_t width, std::uint32_t height,
                 const std::filesystem::path& path, OIIO::TypeDesc format, const char* channel) {
  const std::string file = path.string();
  if (values.size() != std::size_t(width) * height) {
    throw Error(file + ": " + std::to_string(values.size()) + " values for a " + std::to_string(width) + "x" +
                std::to_string(height) + " image");
  }
  auto out = OIIO::ImageOutput::create(file);
  if (!out) throw Error(file + ": no image format for the extension '" + lowerExtension(path) + "' (" + OIIO::geterror() + ")");
  OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height), 1, format);
  spec.channelnames = {channel};
  spec.attribute("Software", "sparsemorph");
  if (!out->open(file, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, values.data()) || !out->close()) {
    throw Error(file + ": cannot be written: " + out->geterror());
  }
}

}  // namespace

void saveDepthImage(std::span<const float> depth, std::uint32_t width, std::uint32_t height,
                    const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  if (ext != ".exr" && ext != ".tif" && ext != ".tiff") {
    throw Error(path.string() + ": depth is written as 32-bit floats: name an .exr or .tif file, not '" + ext + "'");
  }
  saveChannel(depth, width, height, path, OIIO::TypeDesc::FLOAT, "Z");
}

void saveMaskImage(std::span<const float> depth, std::uint32_t width, std::uint32_t height,
                   const std::filesystem::path& path) {
  std::vector<float> covered(depth.size());
  std::transform(depth.begin(), depth.end(), covered.begin(), [](float d) { return d > 0.0f ? 1.0f : 0.0f; });
  saveChannel(covered, width, height, path, OIIO::TypeDesc::UINT8, "Y");
}

Image loadImage(const std::filesystem::path& path) {
  const std::string file = path.string();
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // read colours as stored, not premultiplied
  auto in = OIIO::ImageInput::open(file, &config);
  if (!in) throw Error(file + ": cannot be read as an image (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) throw Error(file + ": empty image");
  std::vector<float> data(std::size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data())) {
    throw Error(file + ": reading failed: " + in->geterror());
  }
  const bool linear = spec.format.basetype == OIIO::TypeDesc::HALF || spec.format.basetype == OIIO::TypeDesc::FLOAT;
  Image image;
  image.width = static_cast<std::uint32_t>(spec.width);
  image.height = static_cast<std::uint32_t>(spec.height);
  image.rgba.resize(std::size_t(image.width) * image.height * 4);
  for (std::size_t p = 0; p < std::size_t(image.width) * image.height; ++p) {
    for (int c = 0; c < 4; ++c) {
      float v = 1.0f;
      if (c < spec.nchannels) v = data[p * spec.nchannels + c];
      else if (c < 3) v = data[p * spec.nchannels];  // grey images
      image.rgba[p * 4 + c] = (linear || c == 3) ? v : decodeSrgb(v);
    }
  }
  return image;
}

void checkCompareSettings(const CompareSettings& s) {
  if (!(s.threshold > 0.0f && s.threshold <= 1.0f)) {
    throw RequestError("the threshold is per channel on the 0..1 scale (2.5/255 = 0.0098 allows 2.5 of 255 levels), "
                       "more than 0 and at most 1, not " + std::to_string(s.threshold));
  }
  if (!(s.failFraction >= 0.0 && s.failFraction <= 1.0)) {
    throw RequestError("the fail fraction is the share of pixels allowed past the threshold, 0 to 1 (0.002 = 0.2%), not " +
                       std::to_string(s.failFraction));
  }
  if (!(s.warnThreshold >= 0.0f && s.warnThreshold <= s.threshold)) {
    throw RequestError("the warn threshold is 0 (no warnings) or on the threshold's 0..1 scale, at most the threshold (" +
                       std::to_string(s.threshold) + "), not " + std::to_string(s.warnThreshold));
  }
  if (s.edgePixels > 2) {
    throw RequestError("the edge tolerance is 0, 1 or 2 pixels, not " + std::to_string(s.edgePixels));
  }
  if (!(s.warnFraction >= 0.0 && s.warnFraction <= 1.0)) {
    throw RequestError("the warn fraction is the share of pixels allowed past the warn threshold, 0 to 1, not " +
                       std::to_string(s.warnFraction));
  }
}

namespace {
// Pixels of `a` outside, by more than `threshold` in some channel (sRGB-encoded), the range the
// golden spans within `radius` pixels of them: what fails once another driver may put an edge,
// of a triangle or of a texture's texels, up to `radius` pixels over (a value between the two
// sides of an edge lies in the range; a wrong colour in a flat region does not).
std::uint64_t failingBeyondEdges(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, float threshold, int radius) {
  const int w = a.spec().width, h = a.spec().height, channels = std::min(a.nchannels(), b.nchannels());
  std::vector<float> pa(std::size_t(w) * h * channels), pb(pa.size());
  a.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, channels), OIIO::TypeDesc::FLOAT, pa.data());
  b.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, channels), OIIO::TypeDesc::FLOAT, pb.data());
  std::uint64_t failing = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t p = std::size_t(y) * w + x;
      bool inside = true;
      for (int c = 0; c < channels && inside; ++c) {
        float lo = pb[p * channels + c], hi = lo;
        for (int ny = std::max(y - radius, 0); ny <= std::min(y + radius, h - 1); ++ny) {
          for (int nx = std::max(x - radius, 0); nx <= std::min(x + radius, w - 1); ++nx) {
            const float v = pb[(std::size_t(ny) * w + nx) * channels + c];
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
        }
        const float v = pa[p * channels + c];
        inside = v >= lo - threshold && v <= hi + threshold;
      }
      failing += inside ? 0 : 1;
    }
  }
  return failing;
}
}  // namespace

CompareResult compareImages(const Image& actual, const Image& golden, const CompareSettings& settings) {
  checkCompareSettings(settings);
  CompareResult r;
  r.pixels = std::uint64_t(golden.width) * golden.height;
  char line[256];
  if (actual.width != golden.width || actual.height != golden.height) {
    std::snprintf(line, sizeof line, "FAIL: size %ux%u, golden %ux%u", actual.width, actual.height, golden.width, golden.height);
    r.summary = line;
    return r;
  }
  const OIIO::ImageBuf a = encodedBuffer(actual);
  const OIIO::ImageBuf b = encodedBuffer(golden);
  const auto cmp = OIIO::ImageBufAlgo::compare(a, b, settings.threshold, settings.threshold);
  r.meanError = cmp.meanerror;
  r.maxError = cmp.maxerror;
  r.failingPixels = static_cast<std::uint64_t>(cmp.nfail);
  if (settings.edgePixels > 0 && r.failingPixels > 0) {
    r.failingPixels = failingBeyondEdges(a, b, settings.threshold, int(settings.edgePixels));
  }
  // (CompareResults::error is also set when pixels fail; the fraction decides here.)
  r.pass = static_cast<double>(r.failingPixels) <= settings.failFraction * static_cast<double>(r.pixels);
  const double pixels = std::max<double>(1.0, static_cast<double>(r.pixels));
  std::snprintf(line, sizeof line, "%s: mean error %.5f, max error %.5f, %llu of %llu pixels past %.4f%s (%.3f%%, allowed %.3f%%)",
                r.pass ? "PASS" : "FAIL", r.meanError, r.maxError, static_cast<unsigned long long>(r.failingPixels),
                static_cast<unsigned long long>(r.pixels), settings.threshold,
                settings.edgePixels ? (settings.edgePixels == 1 ? " beyond 1 pixel of edge" : " beyond 2 pixels of edge") : "",
                100.0 * static_cast<double>(r.failingPixels) / pixels, 100.0 * settings.failFraction);
  r.summary = line;
  if (settings.warnThreshold > 0.0f) {
    const auto warn = OIIO::ImageBufAlgo::compare(a, b, settings.warnThreshold, settings.warnThreshold);
    r.warningPixels = static_cast<std::uint64_t>(warn.nfail);
    r.warning = r.pass && static_cast<double>(r.warningPixels) > settings.warnFraction * static_cast<double>(r.pixels);
    if (r.warning) {
      std::snprintf(line, sizeof line, "; WARNING: %llu pixels past %.4f (%.3f%%, allowed %.3f%%)",
                    static_cast<unsigned long long>(r.warningPixels), settings.warnThreshold,
                    100.0 * static_cast<double>(r.warningPixels) / pixels, 100.0 * settings.warnFraction);
      r.summary = "PASS with a WARNING" + r.summary.substr(4) + line;
    }
  }
  return r;
}

Image diffImage(const Image& actual, const Image& golden, const CompareSettings& settings) {
  Image d;
  d.width = std::min(actual.width, golden.width);
  d.height = std::min(actual.height, golden.height);
  d.rgba.assign(std::size_t(d.width) * d.height * 4, 1.0f);
  const float scale = 0.5f / std::max(settings.threshold, 1e-6f);
  for (std::uint32_t y = 0; y < d.height; ++y) {
    for (std::uint32_t x = 0; x < d.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        // On the 8-bit values, as compareImages compares: a float render and its PNG differ by nothing.
        const float a = as8Bit(encodeSrgb(actual.rgba[(std::size_t(y) * actual.width + x) * 4 + c]));
        const float b = as8Bit(encodeSrgb(golden.rgba[(std::size_t(y) * golden.width + x) * 4 + c]));
        d.rgba[(std::size_t(y) * d.width + x) * 4 + c] = decodeSrgb(std::min(1.0f, std::fabs(a - b) * scale));
      }
    }
  }
  return d;
}

}  // namespace sparsemorph
