/* Reproducers of a hostile C caller, run alone and under valgrind: a session
 * re-entered from its own progress callback (MESHSEQ_ERR_BUSY, the session
 * intact), handle targets of 1e100 (a prompt, finite result) and 1e200 (a
 * named error), and meshseq_set_num_threads(SIZE_MAX) (refused). Prints
 * "hostile_c: ok" when every check holds. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "meshseq.h"

static int failures = 0;

#define CHECK(cond, what)                                                        \
    do {                                                                         \
        if (!(cond)) {                                                           \
            fprintf(stderr, "hostile_c: %s failed (%s)\n", what,                 \
                    meshseq_last_error_message());                               \
            failures++;                                                          \
        }                                                                        \
    } while (0)

/* A 3x3 grid (8 triangles) over two frames, frame 1 lifted by 0.1. */
static meshseq_sequence *grid(void) {
    uint32_t tris[24];
    double pos[54];
    int t = 0, p = 0;
    for (uint32_t j = 0; j < 2; j++)
        for (uint32_t i = 0; i < 2; i++) {
            uint32_t a = 3 * j + i;
            uint32_t tri[6] = {a, a + 1, a + 4, a, a + 4, a + 3};
            memcpy(tris + t, tri, sizeof tri);
            t += 6;
        }
    for (int k = 0; k < 2; k++)
        for (int j = 0; j < 3; j++)
            for (int i = 0; i < 3; i++) {
                pos[p++] = i;
                pos[p++] = j;
                pos[p++] = 0.1 * k;
            }
    meshseq_sequence *seq = NULL;
    CHECK(meshseq_sequence_new_f64(9, 8, 2, tris, pos, NULL, NULL, &seq) == MESHSEQ_OK,
          "sequence");
    return seq;
}

struct reentry {
    meshseq_arap *session;
    meshseq_status roi, deform;
};

static int reenter(void *user, const meshseq_arap_progress *progress) {
    struct reentry *r = user;
    if (progress->iteration == 0) {
        const uint32_t roi[3] = {1, 4, 7};
        r->roi = meshseq_arap_set_region_of_interest(r->session, roi, 3);
        r->deform = meshseq_arap_deform(r->session, NULL, NULL, NULL);
    }
    return 0;
}

int main(void) {
    meshseq_sequence *seq = grid();
    meshseq_arap *session = NULL;
    CHECK(meshseq_arap_new(seq, NULL, &session) == MESHSEQ_OK, "session");
    const uint32_t handle = 4;
    const double target[3] = {1.0, 1.0, 0.6};
    CHECK(meshseq_arap_add_key_frame_handles(session, 1, &handle, target, 1) == MESHSEQ_OK,
          "key frame");
    struct reentry r = {session, -1, -1};
    meshseq_arap_stats stats;
    memset(&stats, 0, sizeof stats);
    stats.struct_size = sizeof stats;
    CHECK(meshseq_arap_deform(session, reenter, &r, &stats) == MESHSEQ_OK, "outer deform");
    CHECK(r.roi == MESHSEQ_ERR_BUSY, "re-entered set_region_of_interest is busy");
    CHECK(r.deform == MESHSEQ_ERR_BUSY, "re-entered deform is busy");
    CHECK(isfinite(stats.energy), "finite energy");
    double out[54];
    CHECK(meshseq_arap_positions_f64(session, out, 54) == MESHSEQ_OK, "positions");
    CHECK(fabs(out[(9 + 4) * 3 + 2] - 0.6) < 0.05, "the edit was done");
    meshseq_arap_free(session);

    /* Huge targets: a finite result (1e100) or a named error (1e200). */
    const uint32_t roi[3] = {1, 4, 7};
    double frame[27];
    double huge[3] = {1.0, 1.0, 1e100};
    CHECK(meshseq_arap_static_deform_f64(seq, 1, roi, 3, &handle, huge, 1, NULL, frame, 27,
                                         NULL) == MESHSEQ_OK,
          "static deform to 1e100");
    CHECK(isfinite(frame[14]), "finite static result");
    huge[2] = 1e200;
    CHECK(meshseq_arap_static_deform_f64(seq, 1, roi, 3, &handle, huge, 1, NULL, frame, 27,
                                         NULL) == MESHSEQ_ERR_NON_FINITE_RESULT,
          "static deform to 1e200 is a named error");

    CHECK(meshseq_set_num_threads(SIZE_MAX) == MESHSEQ_ERR_INVALID_ARGUMENT,
          "SIZE_MAX threads refused");
    meshseq_sequence_free(seq);
    if (failures == 0) printf("hostile_c: ok\n");
    return failures != 0;
}
