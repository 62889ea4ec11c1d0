#pragma once
// Host allocator settings for drivers that run on the CPU.
//
// lavapipe (Mesa's Vulkan on the CPU) allocates each draw's vertex and binning buffers with
// malloc: about 345 blocks, 28 MiB, for a 25k-vertex mesh. With glibc's default thresholds the
// blocks above 128 KiB are mmap'ed and unmapped again every frame, and their page faults cost
// more than the draw (measured: 2,771 faults a frame, a 4.6 ms draw taking 7.6 ms; 40 ms instead
// of 9 in a bigger case). Process-wide, so it is the tools' choice, made in their main(), never
// the library's; embedders that render on lavapipe can do the same, or set
// MALLOC_MMAP_THRESHOLD_/MALLOC_TRIM_THRESHOLD_ in the environment (docs/embedding.md).
namespace sparsemorph {

// Keeps freed heap memory in the process (glibc mallopt: mmap threshold 1 GiB, no trimming,
// 64 MiB top pad) so that per-frame allocations reuse mapped pages. Process-wide; call it
// before the first frame, from the thread that owns start-up. No effect outside glibc.
void retainFreedHostMemory();

}  // namespace sparsemorph
