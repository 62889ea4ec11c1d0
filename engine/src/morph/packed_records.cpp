#include "morph/packed_records.h"

#include <algorithm>
#include <array>
#include <string>

#include "morph_interface.h"
#include "sparsemorph/error.h"

namespace sparsemorph::detail {
namespace {

constexpr std::uint32_t kFields = 7;  // the index, then the six 16-bit values in record order

using Entry = std::array<std::int64_t, kFields>;

Entry entryAt(std::span<const std::uint32_t> records, std::size_t i) {
  const std::uint32_t* r = records.data() + 4 * i;
  return {r[0], gpu::sm_unpack_lo16(r[1]), gpu::sm_unpack_hi16(r[1]), gpu::sm_unpack_lo16(r[2]),
          gpu::sm_unpack_hi16(r[2]), gpu::sm_unpack_lo16(r[3]), gpu::sm_unpack_hi16(r[3])};
}

std::uint32_t bitsFor(std::uint64_t v) {
  std::uint32_t b = 0;
  for (; v > 0; v >>= 1) ++b;
  return b;
}

// Appends `width` bits of `value` at bit `at` of `words` (zero-filled, long enough).
void putBits(std::vector<std::uint32_t>& words, std::size_t base, std::uint64_t at, std::uint64_t value, std::uint32_t width) {
  for (std::uint32_t done = 0; done < width;) {
    const std::uint64_t bit = at + done;
    const std::uint32_t shift = bit % 32;
    const std::uint32_t take = std::min(width - done, 32 - shift);
    const std::uint64_t part = (value >> done) & ((std::uint64_t(1) << take) - 1);
    words[base + bit / 32] |= static_cast<std::uint32_t>(part << shift);
    done += take;
  }
}

std::uint64_t getBits(std::span<const std::uint32_t> words, std::size_t base, std::uint64_t at, std::uint32_t width) {
  std::uint64_t v = 0;
  for (std::uint32_t done = 0; done < width;) {
    const std::uint64_t bit = at + done;
    const std::uint32_t shift = bit % 32;
    const std::uint32_t take = std::min(width - done, 32 - shift);
    v |= std::uint64_t((words[base + bit / 32] >> shift) & ((std::uint64_t(1) << take) - 1)) << done;
    done += take;
  }
  return v;
}

// A field's difference from the entry before: an index steps by at least 1.
std::int64_t difference(const Entry& e, const Entry& before, std::uint32_t c) {
  return c == 0 ? e[0] - before[0] - 1 : e[c] - before[c];
}

}  // namespace

std::vector<std::uint32_t> packRecords(std::span<const std::uint32_t> records) {
  const std::size_t count = records.size() / 4;
  const std::size_t batches = (count + SM_PACKED_BATCH - 1) / SM_PACKED_BATCH;
  std::vector<std::uint32_t> out((batches + 3) / 4 * 4, 0u);
  for (std::size_t b = 0; b < batches; ++b) {
    const std::size_t first = b * SM_PACKED_BATCH;
    const std::size_t n = std::min<std::size_t>(SM_PACKED_BATCH, count - first);
    std::array<std::int64_t, kFields> lo{}, hi{};
    lo.fill(INT64_MAX);
    hi.fill(INT64_MIN);
    Entry before = entryAt(records, first);
    for (std::size_t i = 1; i < n; ++i) {
      const Entry e = entryAt(records, first + i);
      if (e[0] <= before[0]) {
        throw Error("packed records: index " + std::to_string(e[0]) + " of entry " + std::to_string(first + i) +
                    " does not increase (the one before is " + std::to_string(before[0]) + ")");
      }
      for (std::uint32_t c = 0; c < kFields; ++c) {
        lo[c] = std::min(lo[c], difference(e, before, c));
        hi[c] = std::max(hi[c], difference(e, before, c));
      }
      before = e;
    }
    std::array<std::uint32_t, kFields> width{};
    std::uint32_t entryBits = 0;
    for (std::uint32_t c = 0; c < kFields; ++c) {
      if (c == 0 || n == 1) lo[c] = 0;  // the index step has no minimum
      width[c] = n > 1 ? bitsFor(std::uint64_t(hi[c] - lo[c])) : 0;
      entryBits += width[c];
    }
    const std::size_t start = out.size();
    out[b] = static_cast<std::uint32_t>(start / 4);
    const std::uint64_t payloadBits = std::uint64_t(n - 1) * entryBits;
    out.resize(start + 4 * SM_PACKED_HEADER_TEXELS + (payloadBits + 127) / 128 * 4, 0u);
    std::copy_n(records.data() + 4 * first, 4, out.begin() + start);
    for (std::uint32_t c = 1; c < kFields; ++c) out[start + 3 + c] = static_cast<std::uint32_t>(std::int32_t(lo[c]));
    out[start + 10] = width[0] | width[1] << 8 | width[2] << 16 | width[3] << 24;
    out[start + 11] = width[4] | width[5] << 8 | width[6] << 16;
    const std::size_t payload = start + 4 * SM_PACKED_HEADER_TEXELS;
    std::uint64_t at = 0;
    before = entryAt(records, first);
    for (std::size_t i = 1; i < n; ++i) {
      const Entry e = entryAt(records, first + i);
      for (std::uint32_t c = 0; c < kFields; ++c) {
        putBits(out, payload, at, std::uint64_t(difference(e, before, c) - lo[c]), width[c]);
        at += width[c];
      }
      before = e;
    }
  }
  return out;
}

std::vector<std::uint32_t> unpackRecords(std::span<const std::uint32_t> stream, std::uint32_t count) {
  std::vector<std::uint32_t> out;
  out.reserve(std::size_t(count) * 4);
  for (std::uint32_t b = 0; std::size_t(b) * SM_PACKED_BATCH < count; ++b) {
    const std::size_t start = std::size_t(stream[b]) * 4;
    const std::uint32_t n = std::min<std::uint32_t>(SM_PACKED_BATCH, count - b * SM_PACKED_BATCH);
    const std::uint32_t* h = stream.data() + start;
    std::array<std::int64_t, kFields> lo{0, std::int32_t(h[4]), std::int32_t(h[5]), std::int32_t(h[6]),
                                         std::int32_t(h[7]), std::int32_t(h[8]), std::int32_t(h[9])};
    std::array<std::uint32_t, kFields> width{h[10] & 0xFF, h[10] >> 8 & 0xFF, h[10] >> 16 & 0xFF, h[10] >> 24,
                                             h[11] & 0xFF, h[11] >> 8 & 0xFF, h[11] >> 16 & 0xFF};
    Entry e = entryAt({h, 4}, 0);
    out.insert(out.end(), h, h + 4);
    std::uint64_t at = 0;
    for (std::uint32_t i = 1; i < n; ++i) {
      for (std::uint32_t c = 0; c < kFields; ++c) {
        const std::int64_t d = std::int64_t(getBits(stream, start + 4 * SM_PACKED_HEADER_TEXELS, at, width[c])) + lo[c];
        e[c] += c == 0 ? d + 1 : d;
        at += width[c];
      }
      const auto pack = [&](int c) { return (std::uint32_t(e[c]) & 0xFFFFu) | (std::uint32_t(e[c + 1]) << 16); };
      out.insert(out.end(), {std::uint32_t(e[0]), pack(1), pack(3), pack(5)});
    }
  }
  return out;
}

}  // namespace sparsemorph::detail
