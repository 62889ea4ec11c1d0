#pragma once
// The fuzz targets' bodies, shared by the libFuzzer executables (fuzz_main.cpp, built with
// -DSPARSEMORPH_FUZZ=ON) and the regression test that replays every kept input in the normal
// suites (fuzz_regression_test.cpp). Each takes any bytes, must never crash, hang or read out of
// bounds, and returns false when an invariant breaks: a file the loader accepted whose meshes
// validate() refuses, a result that is not finite. Errors (sparsemorph::Error) are expected.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace sparsemorph::fuzz {

using Bytes = std::span<const std::uint8_t>;

bool gltf(Bytes input);       // a .gltf (JSON, buffers as data URIs) or .glb file
bool objSet(Bytes input);     // an OBJ base and targets, split at lines "#target"
bool sparse(Bytes input);     // a MorphMesh built from the bytes: validate, encode, evaluate
bool animation(Bytes input);  // weight and node tracks: checkTrack, then sampling

// By name ("gltf", "glb", "obj", "sparse", "animation"); nullptr for another name.
using Entry = bool (*)(Bytes);
Entry entryNamed(std::string_view name);

}  // namespace sparsemorph::fuzz
