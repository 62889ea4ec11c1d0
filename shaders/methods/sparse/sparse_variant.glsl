// The sparse passes' three builds (shaders/CMakeLists.txt compiles each pass once per variant and
// the evaluator picks one by the device's features, morph_evaluator.cpp):
//   default          64-bit atomics on one uint64 a sum (three 21-bit fields, morph_interface.h)
//   SM_INT32         32-bit atomics on three 32-bit words a sum: no shaderInt64, no 64-bit atomics
//   SM_BASIC         SM_INT32, and no subgroup arithmetic: the reductions and scans of compact in
//                    shared memory, accumulate's shared entry read by every invocation, no packed
//                    records (their decoder is a subgroup scan)
// The integer sums are the same in every variant (integer addition is exact and order-free), so
// the three give the same vertices bit for bit. Include first, before any other #extension.
#ifndef SPARSEMORPH_SPARSE_VARIANT_GLSL
#define SPARSEMORPH_SPARSE_VARIANT_GLSL

#if defined(SM_BASIC) && !defined(SM_INT32)
#define SM_INT32 1
#endif

#ifndef SM_INT32
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#endif
#ifndef SM_BASIC
#extension GL_KHR_shader_subgroup_arithmetic : require
#endif
#extension GL_KHR_shader_subgroup_basic : require

#endif
