// Spectra + CHOLMOD baseline for `meshseq spectrum` (benches/run_spectrum_bench.sh):
// the k smallest pairs of -W phi = lambda M phi by Spectra 1.0's
// SymGEigsShiftSolver in shift-and-invert mode, (A - sigma M)^-1 applied by
// Eigen's CholmodSupernodalLLT (CHOLMOD's supernodal Cholesky), A = -W.
//
// Usage: spectra_bench W.mtx W.mass.mtx K SIGMA [TOL]
//   W.mtx: symmetric coordinate Matrix Market (the lower triangle, as
//   `meshseq laplacian` writes it); W.mass.mtx: the diagonal of M as an array.
//   TOL: Spectra's relative tolerance on the Ritz values (default 1e-10).
// Timed end to end from the matrices: the factorisation of A - sigma M
// (inside set_shift), init and compute. Prints one JSON object with the
// eigenvalues (ascending) and the true residuals measured the way meshseq
// measures its own: ||(A - lambda M) phi||_{M^-1} / lambda_bound with
// phi^T M phi = 1, lambda_bound = max_u sum_v |W_uv| / m_u.
#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using Sp = Eigen::SparseMatrix<double>;

static double now() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// Skips the header and comment lines; returns the size line.
static std::string size_line(std::ifstream &in, const char *kind) {
    std::string line;
    if (!std::getline(in, line) || line.find(kind) == std::string::npos) return "";
    while (std::getline(in, line) && !line.empty() && line[0] == '%') {}
    return line;
}

// The full symmetric matrix from its stored lower triangle.
static bool read_symmetric(const char *path, Sp &a) {
    std::ifstream in(path);
    std::string line = size_line(in, "coordinate real symmetric");
    if (line.empty()) return false;
    long n, m, nnz;
    std::istringstream(line) >> n >> m >> nnz;
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(2 * nnz);
    long i, j, read = 0;
    double v;
    while (in >> i >> j >> v) {
        t.emplace_back(i - 1, j - 1, v);
        if (i != j) t.emplace_back(j - 1, i - 1, v);
        read++;
    }
    a.resize(n, m);
    a.setFromTriplets(t.begin(), t.end());
    return read == nnz;
}

static bool read_array(const char *path, std::vector<double> &x) {
    std::ifstream in(path);
    std::string line = size_line(in, "array real general");
    if (line.empty()) return false;
    long rows, cols;
    std::istringstream(line) >> rows >> cols;
    double v;
    while (in >> v) x.push_back(v);
    return (long)x.size() == rows * cols;
}

// y = (A - sigma M)^-1 x through CHOLMOD's supernodal LL^T, in the form
// Spectra's shift-and-invert mode asks of its operation type.
class CholmodShiftInvert {
  public:
    using Scalar = double;
    CholmodShiftInvert(const Sp &a, const Sp &m) : a_(a), m_(m) {}
    Eigen::Index rows() const { return a_.rows(); }
    Eigen::Index cols() const { return a_.cols(); }
    void set_shift(const double &sigma) {
        const double t0 = now();
        Sp shifted = a_ - sigma * m_;
        llt_.compute(shifted);
        if (llt_.info() != Eigen::Success) {
            std::cerr << "CHOLMOD: A - sigma M is not positive definite\n";
            std::exit(1);
        }
        factor_seconds = now() - t0;
    }
    void perform_op(const double *x_in, double *y_out) const {
        const double t0 = now();
        Eigen::Map<const Eigen::VectorXd> x(x_in, a_.rows());
        Eigen::Map<Eigen::VectorXd> y(y_out, a_.rows());
        y = llt_.solve(x);
        solve_seconds += now() - t0;
        solves++;
    }
    double factor_seconds = 0.0;
    mutable double solve_seconds = 0.0;
    mutable long solves = 0;

  private:
    const Sp &a_;
    const Sp &m_;
    Eigen::CholmodSupernodalLLT<Sp, Eigen::Lower> llt_;
};

int main(int argc, char **argv) {
    if (argc < 5) {
        std::cerr << "usage: " << argv[0] << " W.mtx W.mass.mtx K SIGMA [TOL]\n";
        return 2;
    }
    Sp w;
    std::vector<double> mass;
    if (!read_symmetric(argv[1], w) || !read_array(argv[2], mass) ||
        (long)mass.size() != w.rows()) {
        std::cerr << "cannot read " << argv[1] << " and " << argv[2] << "\n";
        return 1;
    }
    const long n = w.rows();
    const long k = std::atol(argv[3]);
    const double sigma = std::atof(argv[4]);
    const double tol = argc > 5 ? std::atof(argv[5]) : 1e-10;
    Sp a = -w;
    Sp m(n, n);
    {
        std::vector<Eigen::Triplet<double>> t;
        for (long i = 0; i < n; i++) t.emplace_back(i, i, mass[i]);
        m.setFromTriplets(t.begin(), t.end());
    }
    double bound = 0.0;
    for (long c = 0; c < n; c++) {
        // W is symmetric: column sums are row sums.
        double s = 0.0;
        for (Sp::InnerIterator it(w, c); it; ++it) s += std::abs(it.value());
        bound = std::max(bound, s / mass[c]);
    }

    const double t0 = now();
    CholmodShiftInvert op(a, m);
    Spectra::SparseSymMatProd<double> bop(m);
    // ncv as ARPACK's default in SciPy's eigsh: max(2k + 1, 20), at most n.
    const long ncv = std::min(n, std::max(2 * k + 1, 20L));
    Spectra::SymGEigsShiftSolver<CholmodShiftInvert, Spectra::SparseSymMatProd<double>,
                                 Spectra::GEigsMode::ShiftInvert>
        solver(op, bop, k, ncv, sigma);
    solver.init();
    const long nconv = solver.compute(Spectra::SortRule::LargestMagn, 100000, tol,
                                      Spectra::SortRule::SmallestAlge);
    const double total = now() - t0;
    if (solver.info() != Spectra::CompInfo::Successful || nconv < k) {
        std::cerr << "Spectra did not converge: " << nconv << " of " << k << "\n";
        return 1;
    }
    Eigen::VectorXd values = solver.eigenvalues();
    Eigen::MatrixXd vectors = solver.eigenvectors();

    // Ascending order, M-normalised, true residuals.
    std::vector<long> order(k);
    for (long i = 0; i < k; i++) order[i] = i;
    std::sort(order.begin(), order.end(), [&](long p, long q) { return values[p] < values[q]; });
    Eigen::Map<const Eigen::VectorXd> mv(mass.data(), n);
    double max_residual = 0.0, orthonormality = 0.0;
    Eigen::MatrixXd phi(n, k);
    for (long j = 0; j < k; j++) {
        Eigen::VectorXd v = vectors.col(order[j]);
        v /= std::sqrt(v.dot(mv.cwiseProduct(v)));
        phi.col(j) = v;
        Eigen::VectorXd r = a * v - values[order[j]] * mv.cwiseProduct(v);
        const double res = std::sqrt(r.cwiseProduct(r).cwiseQuotient(mv).sum()) / bound;
        max_residual = std::max(max_residual, res);
    }
    Eigen::MatrixXd gram = phi.transpose() * mv.asDiagonal() * phi;
    orthonormality = (gram - Eigen::MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff();

    std::printf("{\"spectra\": \"%d.%d.%d\", \"n\": %ld, \"k\": %ld, \"ncv\": %ld, "
                "\"sigma\": %.17g, \"tol\": %g, \"seconds\": %.6f, \"factor_seconds\": %.6f, "
                "\"solve_seconds\": %.6f, \"solves\": %ld, \"iterations\": %ld, "
                "\"max_residual\": %.3e, \"orthonormality_error\": %.3e, \"eigenvalues\": [",
                SPECTRA_MAJOR_VERSION, SPECTRA_MINOR_VERSION, SPECTRA_PATCH_VERSION, n, k, ncv,
                sigma, tol, total, op.factor_seconds, op.solve_seconds, op.solves,
                (long)solver.num_iterations(), max_residual, orthonormality);
    for (long j = 0; j < k; j++) std::printf("%s%.17g", j ? ", " : "", values[order[j]]);
    std::printf("]}\n");
    return 0;
}
