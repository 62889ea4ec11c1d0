// Writes the bytes of one evaluation of the determinism workload to argv[1]; the determinism test
// runs it in separate processes and compares the files.
#include <cstdio>
#include <fstream>

#include "determinism_workload.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: determinism_helper OUT_FILE\n");
    return 2;
  }
  try {
    sparsemorph::ContextOptions options;
    options.validation = sparsemorph::Validation::On;
    sparsemorph::Context context(options);
    const auto bytes = sparsemorph::test::evaluationBytes(context, sparsemorph::test::determinismMesh(),
                                                          sparsemorph::test::determinismWeights());
    std::ofstream out(argv[1], std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw sparsemorph::Error(std::string("cannot write ") + argv[1]);
    if (context.validationErrors() + context.validationWarnings() != 0) {
      std::fprintf(stderr, "determinism_helper: validation reported messages\n");
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "determinism_helper: %s\n", e.what());
    return 1;
  }
  return 0;
}
