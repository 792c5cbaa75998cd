/* CHOLMOD (supernodal) reference for benches/factor.rs.
 *
 * Usage: cholmod_bench matrix.mtx [runs]
 * Reads a symmetric Matrix Market matrix, then times (median of `runs`)
 * cholmod_analyze (default ordering strategy: AMD, and METIS when AMD's fill
 * is high; the better one is kept), cholmod_factorize (numeric only, on the
 * kept analysis) and a 4-column cholmod_solve. Prints one line
 *   symbolic <s> numeric <s> solve <s> fill <nnz(L)> residual <max rel. residual>
 * and an "info" line (ordering used, stored entries, BLAS threads). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <math.h>
#include <suitesparse/cholmod.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *t, int n) {
    qsort(t, n, sizeof *t, cmp);
    return t[n / 2];
}

static const char *ordering_name(int o) {
    switch (o) {
    case CHOLMOD_NATURAL: return "natural";
    case CHOLMOD_GIVEN: return "given";
    case CHOLMOD_AMD: return "AMD";
    case CHOLMOD_METIS: return "METIS";
    case CHOLMOD_NESDIS: return "NESDIS";
    default: return "other";
    }
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s matrix.mtx [runs]\n", argv[0]);
        return 2;
    }
    int runs = argc > 2 ? atoi(argv[2]) : 5;
    if (runs < 1) runs = 1;
    FILE *f = fopen(argv[1], "r");
    if (!f) { perror(argv[1]); return 1; }
    cholmod_common c;
    cholmod_start(&c);
    c.supernodal = CHOLMOD_SUPERNODAL;
    cholmod_sparse *A = cholmod_read_sparse(f, &c);
    fclose(f);
    if (!A || A->stype == 0) { fprintf(stderr, "not a symmetric matrix\n"); return 1; }
    size_t n = A->nrow, nrhs = 4;

    /* The right-hand side of benches/factor.rs: 1 + ((i * (col+1)) % 7). */
    cholmod_dense *B = cholmod_zeros(n, nrhs, CHOLMOD_REAL, &c);
    double *b = B->x;
    for (size_t j = 0; j < nrhs; j++)
        for (size_t i = 0; i < n; i++) b[j * n + i] = 1.0 + (double)((i * (j + 1)) % 7);

    double *ts = malloc(runs * sizeof *ts), *tn = malloc(runs * sizeof *tn),
           *tx = malloc(runs * sizeof *tx);
    cholmod_factor *L = NULL;
    for (int r = 0; r < runs; r++) {
        if (L) cholmod_free_factor(&L, &c);
        double t0 = now();
        L = cholmod_analyze(A, &c);
        ts[r] = now() - t0;
    }
    double lnz = c.lnz;
    for (int r = 0; r < runs; r++) {
        double t0 = now();
        cholmod_factorize(A, L, &c);
        tn[r] = now() - t0;
        if (c.status != CHOLMOD_OK || L->minor != n) {
            fprintf(stderr, "factorisation failed (status %d, minor %zu)\n", c.status, (size_t)L->minor);
            return 1;
        }
    }
    cholmod_dense *X = NULL;
    for (int r = 0; r < runs; r++) {
        if (X) cholmod_free_dense(&X, &c);
        double t0 = now();
        X = cholmod_solve(CHOLMOD_A, L, B, &c);
        tx[r] = now() - t0;
    }
    /* R = B - A X, column by column. */
    cholmod_dense *R = cholmod_copy_dense(B, &c);
    double minus_one[2] = {-1, 0}, one[2] = {1, 0};
    cholmod_sdmult(A, 0, minus_one, one, X, R, &c);
    double worst = 0;
    for (size_t j = 0; j < nrhs; j++) {
        double r2 = 0, b2 = 0;
        for (size_t i = 0; i < n; i++) {
            double ri = ((double *)R->x)[j * n + i], bi = b[j * n + i];
            r2 += ri * ri;
            b2 += bi * bi;
        }
        if (sqrt(r2 / b2) > worst) worst = sqrt(r2 / b2);
    }
    printf("info ordering %s, supernodal %d, stored %zu, nsuper %zu\n", ordering_name(L->ordering),
           L->is_super, (size_t)L->xsize, (size_t)L->nsuper);
    printf("symbolic %.6f numeric %.6f solve %.6f fill %.0f residual %.3e\n", median(ts, runs),
           median(tn, runs), median(tx, runs), lnz, worst);
    cholmod_free_dense(&R, &c);
    cholmod_free_dense(&X, &c);
    cholmod_free_dense(&B, &c);
    cholmod_free_factor(&L, &c);
    cholmod_free_sparse(&A, &c);
    cholmod_finish(&c);
    free(ts); free(tn); free(tx);
    return 0;
}
