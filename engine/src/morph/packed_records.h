#pragma once
// Packed records (shaders/morph_interface.h, "packed records"): a target's 16-byte records in
// batches of SM_PACKED_BATCH, each field its difference from the entry before at the bits its
// group of SM_PACKED_GROUP entries needs, lossless. The GPU decodes them in the accumulate pass; this is the encoder and a
// CPU decoder that mirrors the shader's arithmetic (the tests compare both with the records).
// Pure CPU code, tested directly.
#include <cstdint>
#include <span>
#include <vector>

namespace sparsemorph::detail {

// `records`: 4 words per entry (morph_interface.h), indices strictly increasing. Returns the
// stream, a whole number of uvec4 (4 words each). Throws Error where an index does not increase.
std::vector<std::uint32_t> packRecords(std::span<const std::uint32_t> records);

// The `count` records a stream holds, 4 words each, exactly as packRecords was given them.
std::vector<std::uint32_t> unpackRecords(std::span<const std::uint32_t> stream, std::uint32_t count);

}  // namespace sparsemorph::detail
