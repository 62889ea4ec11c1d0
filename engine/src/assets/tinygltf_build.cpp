// tinygltf's implementation, compiled here (from Debian's libtinygltf-dev header) rather than
// linked from its shared library, so that it decodes KHR_draco_mesh_compression primitives
// through Debian's libdraco-dev: Debian's build has no Draco. Images are decoded by
// OpenImageIO (gltf_loader.cpp sets the loader), so tinygltf's stb paths are left out
// (TINYGLTF_NO_STB_IMAGE and _WRITE, set for the whole library in engine/CMakeLists.txt).
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_ENABLE_DRACO
#include <tiny_gltf.h>
