// meshseq.h as C++17, included twice, with warnings as errors; linked with
// the shared library (meshseq::meshseq).
#include <meshseq.h>
#include <meshseq.h>

#include <cstdio>
#include <string>

int main() {
  const std::string expected = std::to_string(MESHSEQ_VERSION_MAJOR) + "." +
                               std::to_string(MESHSEQ_VERSION_MINOR) + "." +
                               std::to_string(MESHSEQ_VERSION_PATCH);
  if (expected != meshseq_version() || meshseq_abi_version() != MESHSEQ_ABI_VERSION) {
    std::fprintf(stderr, "header %s but library %s\n", expected.c_str(), meshseq_version());
    return 1;
  }
  meshseq_sequence_options opts{};
  if (meshseq_sequence_options_default(&opts) != MESHSEQ_OK || opts.struct_size != sizeof opts) {
    return 1;
  }
  meshseq_sequence* seq = nullptr;
  meshseq_sequence_free(seq);
  std::puts("header_cxx17: ok");
  return 0;
}
