#include "head_texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "head_features.h"
#include "head_surface.h"

namespace sparsemorph::assets::head {
namespace {

using Colour = glm::dvec3;  // sRGB, 0..1

constexpr Colour kSkin{0.87, 0.68, 0.58};
constexpr Colour kBlush{0.84, 0.53, 0.49};
constexpr Colour kLips{0.70, 0.36, 0.37};
constexpr Colour kBrow{0.29, 0.19, 0.13};
constexpr Colour kHair{0.25, 0.16, 0.11};
constexpr Colour kLash{0.17, 0.11, 0.09};
constexpr Colour kLidRim{0.80, 0.55, 0.52};

Colour mix(const Colour& a, const Colour& b, double t) { return a + (b - a) * std::clamp(t, 0.0, 1.0); }

double hairline(const dvec3& p) {  // the height above which the scalp is hair, by depth
  const double temples = 0.02 * (1.0 - smoothstep(0.05, 0.075, std::fabs(p.x)));  // hair is lower over the ears
  return -0.045 + 0.125 * smoothstep(-0.07, 0.085, p.z) + temples * smoothstep(-0.03, 0.03, p.z);
}

// The vermilion: a band over and under the mouth line, full in the middle, tapering to the
// corners, with the upper lip's cupid's bow; or near the lip shapes themselves.
double lips(const dvec3& q, double line) {
  using namespace feature;
  const double corner = kMouthCorner.x + 0.0015;
  if (q.z < kMouthCorner.z - 0.006 || q.x >= corner) return 0.0;
  const double across = std::sqrt(1.0 - (q.x / corner) * (q.x / corner));
  const double bow = 1.0 - 0.2 * std::exp(-std::pow(q.x / 0.0025, 2.0)) + 0.12 * std::exp(-std::pow((q.x - 0.006) / 0.003, 2.0));
  const double up = 0.0009 + 0.0045 * across * bow, down = 0.0009 + 0.0068 * across;
  const double above = q.y - line;
  const double band = above > 0.0 ? 1.0 - smoothstep(0.75 * up, up, above) : 1.0 - smoothstep(0.75 * down, down, -above);
  return std::max(band, 1.0 - smoothstep(0.0004, 0.001, lipDistance(q)));
}

Colour skinColour(const dvec3& p, double mouthLine) {
  using namespace feature;
  const dvec3 q{std::fabs(p.x), p.y, p.z};
  Colour c = mix(kSkin, kBlush, 0.45 * bump(q, {0.045, -0.035, 0.066}, {0.03, 0.025, 0.03}) +
                                    0.25 * bump(q, {0.0, -0.036, 0.11}, dvec3(0.012)));
  c = mix(c, kLips, lips(q, mouthLine));
  if (q.z > 0.06 && q.x > 0.008 && q.x < 0.056) {  // brows: an arch over each eye, thinning outward
    const double s = std::clamp((q.x - 0.01) / 0.042, 0.0, 1.0);
    const double arch = 0.0235 + 0.0065 * std::sin(std::numbers::pi * std::min(1.0, s * 1.15)) - 0.004 * s;
    const double half = 0.0032 * (1.0 - s) + 0.0014 * s;
    c = mix(c, kBrow, 1.0 - smoothstep(0.5 * half, 1.1 * half, std::fabs(q.y - arch)));
  }
  const double lid = glm::length(q - kEyeCentre) - kEyeRadius;
  if (lid < 0.0014 && q.z > 0.06) c = q.y > kEyeCentre.y - 0.001 ? kLash : mix(c, kLidRim, 0.7);
  return mix(c, kHair, smoothstep(-0.002, 0.004, q.y - hairline(q)));
}

// The skin texel at (u, v): the rest surface between the grid vertices around it.
dvec3 skinPointAt(const HeadModel& m, double u, double v) {
  const double rowF = std::clamp(v / 0.875 * (m.rows + 1) - 1.0, 0.0, m.rows - 1.0);
  const double colF = std::clamp(u * m.columns, 0.0, static_cast<double>(m.columns));
  const int r0 = std::min(static_cast<int>(rowF), m.rows - 2);
  const int c0 = std::min(static_cast<int>(colF), m.columns - 1);
  const double fr = rowF - r0, fc = colF - c0;
  auto at = [&](int r, int c, bool lower) { return m.rest[m.skin(r, c, lower)]; };
  const dvec3 top = glm::mix(at(r0, c0, true), at(r0, c0 + 1, true), fc);
  const dvec3 bottom = glm::mix(at(r0 + 1, c0, false), at(r0 + 1, c0 + 1, false), fc);
  return glm::mix(top, bottom, fr);
}

Colour eyeColour(double x, double y) {  // planar eyeball coordinates, radius 1
  const double rho = std::sqrt(x * x + y * y);
  if (rho < 0.17) return {0.04, 0.04, 0.05};
  if (rho < 0.47) {
    const double streak = 1.0 + 0.12 * std::sin(37.0 * std::atan2(y, x)) - 0.35 * smoothstep(0.38, 0.47, rho);
    return Colour{0.36, 0.50, 0.62} * streak * (0.75 + 0.25 * smoothstep(0.17, 0.3, rho));
  }
  return mix({0.94, 0.92, 0.88}, {0.90, 0.78, 0.76}, smoothstep(0.75, 1.0, rho));
}

Colour smallPartColour(double u, double v) {
  if (u < 0.125) return eyeColour((u - 0.0625) / 0.058, -(v - 0.9375) / 0.058);
  if (u < 0.25) {  // the mouth cavity: darker deep inside
    const double k = std::clamp((v - 0.885) / 0.1, 0.0, 1.0);
    return mix({0.55, 0.24, 0.25}, {0.16, 0.04, 0.05}, std::sin(std::numbers::pi * k));
  }
  if (u < 0.375) {  // the tongue, with its middle groove
    const double groove = std::exp(-std::pow((u - 0.3125) / 0.006, 2.0));
    return mix({0.78, 0.42, 0.44}, {0.62, 0.30, 0.33}, groove);
  }
  return kSkin;
}

std::uint8_t byte(double c) { return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

std::array<std::uint32_t, 256> crcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

void appendBigEndian(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

void appendChunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  static const std::array<std::uint32_t, 256> table = crcTable();
  appendBigEndian(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = start; i < out.size(); ++i) crc = table[(crc ^ out[i]) & 0xFFu] ^ (crc >> 8);
  appendBigEndian(out, crc ^ 0xFFFFFFFFu);
}

}  // namespace

std::vector<std::uint8_t> pngFile(int width, int height, const std::vector<std::uint8_t>& rgb) {
  std::vector<std::uint8_t> raw;  // each row: filter type 0, then its bytes
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), rgb.begin() + static_cast<std::ptrdiff_t>(y) * width * 3,
               rgb.begin() + static_cast<std::ptrdiff_t>(y + 1) * width * 3);
  }
  std::vector<std::uint8_t> z = {0x78, 0x01};
  for (std::size_t at = 0; at < raw.size();) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    z.push_back(at + n == raw.size() ? 1 : 0);  // BFINAL, BTYPE 00 (stored)
    z.insert(z.end(), {static_cast<std::uint8_t>(n), static_cast<std::uint8_t>(n >> 8),
                       static_cast<std::uint8_t>(~n), static_cast<std::uint8_t>(~n >> 8)});
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(at), raw.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
  }
  std::uint32_t a = 1, b = 0;  // Adler-32 of the uncompressed bytes
  for (const std::uint8_t byte : raw) {
    a = (a + byte) % 65521u;
    b = (b + a) % 65521u;
  }
  appendBigEndian(z, (b << 16) | a);
  std::vector<std::uint8_t> header;
  appendBigEndian(header, static_cast<std::uint32_t>(width));
  appendBigEndian(header, static_cast<std::uint32_t>(height));
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8-bit, RGB, deflate, adaptive filters, no interlace
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  appendChunk(png, "IHDR", header);
  appendChunk(png, "IDAT", z);
  appendChunk(png, "IEND", {});
  return png;
}

std::vector<std::uint8_t> headTexturePng(const HeadModel& m) {
  const double mouthLine = m.rest[m.skin(m.mouthRow, m.columns / 2)].y;
  std::vector<std::uint8_t> rgb;
  rgb.reserve(std::size_t{kTextureSize} * kTextureSize * 3);
  for (int y = 0; y < kTextureSize; ++y) {
    for (int x = 0; x < kTextureSize; ++x) {
      const double u = (x + 0.5) / kTextureSize, v = (y + 0.5) / kTextureSize;
      const Colour c = v < 0.875 ? skinColour(skinPointAt(m, u, v), mouthLine) : smallPartColour(u, v);
      rgb.insert(rgb.end(), {byte(c.r), byte(c.g), byte(c.b)});
    }
  }
  return pngFile(kTextureSize, kTextureSize, rgb);
}

}  // namespace sparsemorph::assets::head
