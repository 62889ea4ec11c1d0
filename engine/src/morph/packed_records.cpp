#include "morph/packed_records.h"

#include <algorithm>
#include <array>
#include <string>
#include <utility>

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

// A field's difference from the entry before, as stored: the index step - 1, the 16-bit values'
// differences zigzagged (0, -1, 1, -2, ... as 0, 1, 2, 3, ...).
std::uint64_t coded(const Entry& e, const Entry& before, std::uint32_t c) {
  if (c == 0) return std::uint64_t(e[0] - before[0] - 1);
  const std::int64_t d = e[c] - before[c];
  return d >= 0 ? std::uint64_t(2 * d) : std::uint64_t(-2 * d - 1);
}

std::int64_t decoded(std::uint64_t u, std::uint32_t c) {
  if (c == 0) return std::int64_t(u) + 1;
  return (u & 1) ? -std::int64_t(u >> 1) - 1 : std::int64_t(u >> 1);
}

// A group's widths word (morph_interface.h): field 0's code in 5 bits, the others' in 4.
constexpr std::uint32_t kTopCode[kFields] = {31, 15, 15, 15, 15, 15, 15};
constexpr std::uint32_t kTopWidth[kFields] = {32, 17, 17, 17, 17, 17, 17};

std::uint32_t codeShift(std::uint32_t c) { return c == 0 ? 0 : 5 + 4 * (c - 1); }

std::uint32_t widthOf(std::uint32_t word, std::uint32_t c) {
  const std::uint32_t code = (word >> codeShift(c)) & kTopCode[c];
  return code == kTopCode[c] ? kTopWidth[c] : code;
}

// The entries of group g of a batch of n that the payload holds: [first, end).
std::pair<std::size_t, std::size_t> groupEntries(std::size_t g, std::size_t n) {
  return {std::max<std::size_t>(g * SM_PACKED_GROUP, 1), std::min<std::size_t>((g + 1) * SM_PACKED_GROUP, n)};
}

constexpr std::size_t kGroups = SM_PACKED_BATCH / SM_PACKED_GROUP;

// The widths words of a batch's groups, from the entries' largest stored differences.
std::array<std::uint32_t, kGroups> groupWidths(std::span<const std::uint32_t> records, std::size_t first, std::size_t n) {
  std::array<std::uint32_t, kGroups> words{};
  for (std::size_t g = 0; g < kGroups; ++g) {
    const auto [begin, end] = groupEntries(g, n);
    std::array<std::uint64_t, kFields> top{};
    for (std::size_t i = begin; i < end; ++i) {
      const Entry e = entryAt(records, first + i), before = entryAt(records, first + i - 1);
      if (e[0] <= before[0]) {
        throw Error("packed records: index " + std::to_string(e[0]) + " of entry " + std::to_string(first + i) +
                    " does not increase (the one before is " + std::to_string(before[0]) + ")");
      }
      for (std::uint32_t c = 0; c < kFields; ++c) top[c] = std::max(top[c], coded(e, before, c));
    }
    for (std::uint32_t c = 0; c < kFields; ++c) {
      const std::uint32_t bits = bitsFor(top[c]);
      words[g] |= std::min(bits, kTopCode[c]) << codeShift(c);  // below the top code, a code is its width
    }
  }
  return words;
}

std::uint32_t entryBits(std::uint32_t word) {
  std::uint32_t bits = 0;
  for (std::uint32_t c = 0; c < kFields; ++c) bits += widthOf(word, c);
  return bits;
}

}  // namespace

std::vector<std::uint32_t> packRecords(std::span<const std::uint32_t> records) {
  const std::size_t count = records.size() / 4;
  const std::size_t batches = (count + SM_PACKED_BATCH - 1) / SM_PACKED_BATCH;
  std::vector<std::uint32_t> out((batches + 3) / 4 * 4, 0u);
  for (std::size_t b = 0; b < batches; ++b) {
    const std::size_t first = b * SM_PACKED_BATCH;
    const std::size_t n = std::min<std::size_t>(SM_PACKED_BATCH, count - first);
    const std::array<std::uint32_t, kGroups> words = groupWidths(records, first, n);
    std::uint64_t payloadBits = 0;
    for (std::size_t g = 0; g < kGroups; ++g) {
      const auto [begin, end] = groupEntries(g, n);
      if (end > begin) payloadBits += std::uint64_t(end - begin) * entryBits(words[g]);
    }
    const std::size_t start = out.size();
    out[b] = static_cast<std::uint32_t>(start / 4);
    out.resize(start + 4 * SM_PACKED_HEADER_TEXELS + (payloadBits + 127) / 128 * 4, 0u);
    std::copy_n(records.data() + 4 * first, 4, out.begin() + start);
    std::copy(words.begin(), words.end(), out.begin() + start + 4);
    const std::size_t payload = start + 4 * SM_PACKED_HEADER_TEXELS;
    std::uint64_t at = 0;
    for (std::size_t i = 1; i < n; ++i) {
      const Entry e = entryAt(records, first + i), before = entryAt(records, first + i - 1);
      const std::uint32_t word = words[i / SM_PACKED_GROUP];
      for (std::uint32_t c = 0; c < kFields; ++c) {
        putBits(out, payload, at, coded(e, before, c), widthOf(word, c));
        at += widthOf(word, c);
      }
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
    Entry e = entryAt({h, 4}, 0);
    out.insert(out.end(), h, h + 4);
    std::uint64_t at = 0;
    for (std::uint32_t i = 1; i < n; ++i) {
      const std::uint32_t word = h[4 + i / SM_PACKED_GROUP];
      for (std::uint32_t c = 0; c < kFields; ++c) {
        e[c] += decoded(getBits(stream, start + 4 * SM_PACKED_HEADER_TEXELS, at, widthOf(word, c)), c);
        at += widthOf(word, c);
      }
      const auto pack = [&](int c) { return (std::uint32_t(e[c]) & 0xFFFFu) | (std::uint32_t(e[c + 1]) << 16); };
      out.insert(out.end(), {std::uint32_t(e[0]), pack(1), pack(3), pack(5)});
    }
  }
  return out;
}

}  // namespace sparsemorph::detail
