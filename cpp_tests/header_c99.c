/* meshseq.h as C99, included twice, with warnings as errors; linked with the
 * static library (meshseq::meshseq_static). */
#include <meshseq.h>
#include <meshseq.h>

#include <stdio.h>
#include <string.h>

int main(void) {
  char expected[32];
  struct meshseq_sequence_options opts;
  meshseq_sequence *seq = NULL;
  snprintf(expected, sizeof expected, "%d.%d.%d", MESHSEQ_VERSION_MAJOR, MESHSEQ_VERSION_MINOR,
           MESHSEQ_VERSION_PATCH);
  if (strcmp(meshseq_version(), expected) != 0 || meshseq_abi_version() != MESHSEQ_ABI_VERSION) {
    fprintf(stderr, "header %s (ABI %d) but library %s (ABI %u)\n", expected, MESHSEQ_ABI_VERSION,
            meshseq_version(), (unsigned)meshseq_abi_version());
    return 1;
  }
  if (meshseq_sequence_options_default(&opts) != MESHSEQ_OK || opts.struct_size != sizeof opts) {
    return 1;
  }
  meshseq_sequence_free(seq);
  puts("header_c99: ok");
  return 0;
}
