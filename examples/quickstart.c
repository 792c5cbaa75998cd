/* meshseq quickstart: a two-frame tetrahedron through the C API.
 *
 * Build against an installed meshseq with CMake (see CMakeLists.txt here) or
 *   cc quickstart.c $(pkg-config --cflags --libs meshseq) -o quickstart
 */
#include <meshseq.h>

#include <stdio.h>

/* Prints the failure of `call` and returns 1 when status is not MESHSEQ_OK. */
static int check(meshseq_status status, const char *call) {
  if (status == MESHSEQ_OK) {
    return 0;
  }
  fprintf(stderr, "%s failed: %s (%s)\n", call, meshseq_status_str(status),
          meshseq_last_error_message());
  return 1;
}

int main(void) {
  /* A tetrahedron: 4 vertices, 4 triangles; frame 1 moves it by +0.5 in x. */
  enum { V = 4, F = 4, K = 2 };
  const uint32_t triangles[3 * F] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  double positions[K * V * 3] = {
      0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, /* frame 0 */
  };
  const double times[K] = {0.0, 0.04}; /* seconds, 25 fps */
  meshseq_sequence *seq = NULL;
  size_t n_vertices = 0, n_triangles = 0, n_frames = 0, n_edges = 0;
  double lo[3], hi[3];
  meshseq_status status;
  int i;

  for (i = 0; i < V * 3; ++i) {
    positions[V * 3 + i] = positions[i] + (i % 3 == 0 ? 0.5 : 0.0);
  }

  printf("meshseq %s (ABI %u)\n", meshseq_version(), (unsigned)meshseq_abi_version());
  if (meshseq_abi_version() != MESHSEQ_ABI_VERSION) {
    fprintf(stderr, "library ABI %u, header ABI %d\n", (unsigned)meshseq_abi_version(),
            MESHSEQ_ABI_VERSION);
    return 1;
  }

  if (check(meshseq_sequence_new_f64(V, F, K, triangles, positions, times, NULL, &seq),
            "meshseq_sequence_new_f64") ||
      check(meshseq_sequence_counts(seq, &n_vertices, &n_triangles, &n_frames, &n_edges),
            "meshseq_sequence_counts") ||
      check(meshseq_sequence_bounding_box(seq, lo, hi), "meshseq_sequence_bounding_box")) {
    meshseq_sequence_free(seq);
    return 1;
  }
  printf("counts: V=%zu F=%zu K=%zu E=%zu\n", n_vertices, n_triangles, n_frames, n_edges);
  printf("bounding box: min (%g, %g, %g) max (%g, %g, %g)\n", lo[0], lo[1], lo[2], hi[0], hi[1],
         hi[2]);
  meshseq_sequence_free(seq);

  /* Error handling: a status code, and the detail of this thread's last failure. */
  seq = NULL;
  status = meshseq_sequence_new_f64(V, F, 1, triangles, positions, NULL, NULL, &seq);
  if (status == MESHSEQ_OK || seq != NULL) {
    fprintf(stderr, "a single frame was accepted\n");
    return 1;
  }
  printf("one frame: error %d (%s): %s\n", (int)status, meshseq_status_str(status),
         meshseq_last_error_message());
  return 0;
}
