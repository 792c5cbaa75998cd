// Eigen SimplicialLLT (AMD ordering) reference for benches/factor.rs.
//
// Usage: eigen_bench matrix.mtx [runs]
// Reads a symmetric Matrix Market matrix (lower triangle), then times
// (median of `runs`) analyzePattern, factorize and a 4-column solve. Prints
//   symbolic <s> numeric <s> solve <s> fill <nnz(L)> residual <max rel. residual>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cstdio>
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

static double median(std::vector<double> t) {
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

// Symmetric coordinate Matrix Market, stored entries kept as given (lower).
static bool read_market(const char *path, Sp &a) {
    std::ifstream in(path);
    std::string line;
    if (!std::getline(in, line) || line.find("symmetric") == std::string::npos) return false;
    while (std::getline(in, line) && line[0] == '%') {}
    long n, m, nnz;
    std::istringstream(line) >> n >> m >> nnz;
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(nnz);
    long i, j;
    double v;
    while (in >> i >> j >> v) t.emplace_back(i - 1, j - 1, v);
    a.resize(n, m);
    a.setFromTriplets(t.begin(), t.end());
    return (long)t.size() == nnz;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        std::cerr << "usage: " << argv[0] << " matrix.mtx [runs]\n";
        return 2;
    }
    int runs = std::max(1, argc > 2 ? std::atoi(argv[2]) : 5);
    Sp a;
    if (!read_market(argv[1], a)) {
        std::cerr << "cannot read " << argv[1] << "\n";
        return 1;
    }
    const long n = a.rows(), nrhs = 4;
    Eigen::MatrixXd b(n, nrhs);
    for (long j = 0; j < nrhs; j++)
        for (long i = 0; i < n; i++) b(i, j) = 1.0 + double((i * (j + 1)) % 7);

    Eigen::SimplicialLLT<Sp, Eigen::Lower> llt;
    std::vector<double> ts, tn, tx;
    for (int r = 0; r < runs; r++) {
        double t0 = now();
        llt.analyzePattern(a);
        ts.push_back(now() - t0);
    }
    for (int r = 0; r < runs; r++) {
        double t0 = now();
        llt.factorize(a);
        tn.push_back(now() - t0);
        if (llt.info() != Eigen::Success) {
            std::cerr << "factorisation failed\n";
            return 1;
        }
    }
    Eigen::MatrixXd x;
    for (int r = 0; r < runs; r++) {
        double t0 = now();
        x = llt.solve(b);
        tx.push_back(now() - t0);
    }
    Sp full = a.selfadjointView<Eigen::Lower>();
    Eigen::MatrixXd res = b - full * x;
    double worst = 0;
    for (long j = 0; j < nrhs; j++) worst = std::max(worst, res.col(j).norm() / b.col(j).norm());
    long fill = llt.matrixL().nestedExpression().nonZeros();
    std::printf("symbolic %.6f numeric %.6f solve %.6f fill %ld residual %.3e\n", median(ts), median(tn),
                median(tx), fill, worst);
    return 0;
}
