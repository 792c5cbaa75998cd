// meshseq.hpp: a header-only C++17 wrapper over the meshseq C API.
//
// RAII, move-only handle classes; failures throw meshseq::Error carrying the
// status code and the library's detail message; inputs are passed as
// pointer + size views so sizes are checked against the counts. The first
// handle constructed checks that this header and the linked library agree
// on the ABI version and on the version string.
#ifndef MESHSEQ_HPP
#define MESHSEQ_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "meshseq.h"

namespace meshseq {

/// A failed call: the status code and the library's detail message.
class Error : public std::runtime_error {
public:
    Error(meshseq_status status, const std::string &message)
        : std::runtime_error(std::string(meshseq_status_str(status)) + ": " + message),
          status_(status), detail_(message) {}
    /// The MESHSEQ_ERR_* code.
    meshseq_status status() const noexcept { return status_; }
    /// Whether the handle was inside another call (MESHSEQ_ERR_BUSY): nothing was done.
    bool busy() const noexcept { return status_ == MESHSEQ_ERR_BUSY; }
    /// The detail message alone (which face, which frame, which argument).
    const std::string &detail() const noexcept { return detail_; }

private:
    meshseq_status status_;
    std::string detail_;
};

/// Throws Error for any status but MESHSEQ_OK.
inline void check(meshseq_status status) {
    if (status != MESHSEQ_OK) throw Error(status, meshseq_last_error_message());
}

/// A read-only view of `size` elements (std::span is C++20).
template <class T>
struct View {
    const T *data = nullptr;
    std::size_t size = 0;
    View() = default;
    View(const T *d, std::size_t n) : data(d), size(n) {}
    View(const std::vector<T> &v) : data(v.data()), size(v.size()) {}  // NOLINT: implicit on purpose
};

/// Throws std::logic_error when the header and the linked library disagree.
inline void check_version() {
    std::string header = std::to_string(MESHSEQ_VERSION_MAJOR) + "." +
                         std::to_string(MESHSEQ_VERSION_MINOR) + "." +
                         std::to_string(MESHSEQ_VERSION_PATCH);
    if (meshseq_abi_version() != MESHSEQ_ABI_VERSION || header != meshseq_version())
        throw std::logic_error("meshseq.hpp is version " + header + " (ABI " +
                               std::to_string(MESHSEQ_ABI_VERSION) + ") but the library is " +
                               meshseq_version() + " (ABI " +
                               std::to_string(meshseq_abi_version()) + ")");
}

namespace detail {
inline void ensure_version() {
    static const bool checked = (check_version(), true);
    (void)checked;
}

inline void require_size(const char *what, std::size_t got, std::size_t want) {
    if (got != want)
        throw std::invalid_argument(std::string(what) + " has " + std::to_string(got) +
                                    " elements, expected " + std::to_string(want));
}

/// Move-only owner of a C handle freed by `Free`.
template <class T, void (*Free)(T *)>
class Owner {
public:
    Owner() = default;
    explicit Owner(T *p) : p_(p) {}
    Owner(const Owner &) = delete;
    Owner &operator=(const Owner &) = delete;
    Owner(Owner &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Owner &operator=(Owner &&o) noexcept {
        if (this != &o) reset(std::exchange(o.p_, nullptr));
        return *this;
    }
    ~Owner() { reset(nullptr); }
    T *get() const noexcept { return p_; }
    explicit operator bool() const noexcept { return p_ != nullptr; }

private:
    void reset(T *p) noexcept {
        if (p_) Free(p_);
        p_ = p;
    }
    T *p_ = nullptr;
};
}  // namespace detail

/// Counts of a sequence.
struct SequenceCounts {
    std::size_t vertices = 0, triangles = 0, frames = 0, edges = 0;
};

/// A validated, immutable mesh sequence (wraps meshseq_sequence).
class Sequence {
public:
    /// Builds a sequence from #F*3 indices and #K*V*3 frame-major doubles;
    /// `times` is empty (0, 1, ..., K-1) or has K entries.
    static Sequence from_f64(std::size_t n_vertices, View<std::uint32_t> triangles,
                             std::size_t n_frames, View<double> positions,
                             View<double> times = {},
                             const meshseq_sequence_options *options = nullptr) {
        validate_sizes(n_vertices, triangles, n_frames, positions.size, times);
        meshseq_sequence *out = nullptr;
        check(meshseq_sequence_new_f64(n_vertices, triangles.size / 3, n_frames, triangles.data,
                                       positions.data, times.size ? times.data : nullptr, options,
                                       &out));
        return Sequence(out);
    }

    /// As from_f64(), from #K*V*3 frame-major floats.
    static Sequence from_f32(std::size_t n_vertices, View<std::uint32_t> triangles,
                             std::size_t n_frames, View<float> positions,
                             View<double> times = {},
                             const meshseq_sequence_options *options = nullptr) {
        validate_sizes(n_vertices, triangles, n_frames, positions.size, times);
        meshseq_sequence *out = nullptr;
        check(meshseq_sequence_new_f32(n_vertices, triangles.size / 3, n_frames, triangles.data,
                                       positions.data, times.size ? times.data : nullptr, options,
                                       &out));
        return Sequence(out);
    }

    /// Loads a folder of per-frame OBJ files (sorted by name).
    static Sequence read_obj_dir(const std::string &dir,
                                 const meshseq_sequence_options *options = nullptr) {
        detail::ensure_version();
        meshseq_sequence *out = nullptr;
        check(meshseq_sequence_read_obj_dir(dir.c_str(), nullptr, options, &out));
        return Sequence(out);
    }

    SequenceCounts counts() const {
        SequenceCounts c;
        check(meshseq_sequence_counts(get(), &c.vertices, &c.triangles, &c.frames, &c.edges));
        return c;
    }

    /// #E*2 vertex indices, pairs (i < j) sorted.
    std::vector<std::uint32_t> edges() const {
        std::vector<std::uint32_t> e(2 * counts().edges);
        check(meshseq_sequence_edges(get(), e.data(), e.size()));
        return e;
    }

    /// #F*3 vertex indices.
    std::vector<std::uint32_t> triangles() const {
        std::vector<std::uint32_t> t(3 * counts().triangles);
        check(meshseq_sequence_triangles(get(), t.data(), t.size()));
        return t;
    }

    /// #V*3 doubles of frame `k`.
    std::vector<double> frame_positions(std::size_t k) const {
        std::vector<double> p(3 * counts().vertices);
        check(meshseq_sequence_frame_positions_f64(get(), k, p.data(), p.size()));
        return p;
    }

    /// #K frame times.
    std::vector<double> times() const {
        std::vector<double> t(counts().frames);
        check(meshseq_sequence_times(get(), t.data(), t.size()));
        return t;
    }

    /// (min, max) corners of the bounding box of all frames.
    std::pair<std::array<double, 3>, std::array<double, 3>> bounding_box() const {
        std::array<double, 3> lo{}, hi{};
        check(meshseq_sequence_bounding_box(get(), lo.data(), hi.data()));
        return {lo, hi};
    }

    /// Options initialised by meshseq_smoothing_options_default().
    static meshseq_smoothing_options default_smoothing_options() {
        meshseq_smoothing_options o;
        check(meshseq_smoothing_options_default(&o));
        return o;
    }

    /// Space-time smoothing (meshseq_smooth()): a new sequence, with `held_vertices` (< V)
    /// held in every frame and `held_frames` (< K) held entirely; `progress` (may be null) is
    /// called with `user_data` before the first step and after each, and cancels when it
    /// returns nonzero (Error with MESHSEQ_ERR_CANCELLED).
    Sequence smoothed(const meshseq_smoothing_options &options = default_smoothing_options(),
                      View<std::uint32_t> held_vertices = {},
                      View<std::uint32_t> held_frames = {},
                      meshseq_smoothing_progress_fn progress = nullptr,
                      void *user_data = nullptr) const {
        meshseq_sequence *out = nullptr;
        check(meshseq_smooth(get(), &options, held_vertices.data, held_vertices.size,
                             held_frames.data, held_frames.size, progress, user_data, &out));
        return Sequence(out);
    }

    /// The C handle (borrowed; valid while this object lives).
    const meshseq_sequence *get() const noexcept { return h_.get(); }

private:
    explicit Sequence(meshseq_sequence *h) : h_(h) {}

    template <class P>
    static void validate_sizes(std::size_t v, View<std::uint32_t> tris, std::size_t k,
                               std::size_t n_coords, View<P> times) {
        detail::ensure_version();
        if (tris.size % 3 != 0)
            throw std::invalid_argument("triangles has " + std::to_string(tris.size) +
                                        " indices, not a multiple of 3");
        detail::require_size("positions", n_coords, v * k * 3);
        if (times.size) detail::require_size("times", times.size, k);
    }

    detail::Owner<meshseq_sequence, meshseq_sequence_free> h_;
};

/// A sparse matrix copied out of the library (CSR or CSC arrays).
struct SparseMatrix {
    std::size_t n = 0;
    std::vector<std::size_t> indptr;     ///< #n+1 offsets
    std::vector<std::uint32_t> indices;  ///< #nnz row or column indices
    std::vector<double> values;          ///< #nnz values
};

/// The 3D+t Laplace operator of a sequence (wraps meshseq_laplacian).
class Laplacian {
public:
    /// Options initialised by meshseq_laplacian_options_default().
    static meshseq_laplacian_options default_options() {
        meshseq_laplacian_options o;
        check(meshseq_laplacian_options_default(&o));
        return o;
    }

    explicit Laplacian(const Sequence &sequence, const meshseq_laplacian_options &options = default_options()) {
        detail::ensure_version();
        meshseq_laplacian *out = nullptr;
        check(meshseq_laplacian_new(sequence.get(), &options, &out));
        h_ = Owner(out);
    }

    /// Builds it reporting progress (meshseq_laplacian_new_with_progress); a cancel throws
    /// meshseq::Error with MESHSEQ_ERR_CANCELLED.
    Laplacian(const Sequence &sequence, const meshseq_laplacian_options &options,
              meshseq_laplacian_progress_fn progress, void *user_data = nullptr) {
        detail::ensure_version();
        meshseq_laplacian *out = nullptr;
        check(meshseq_laplacian_new_with_progress(sequence.get(), &options, progress, user_data,
                                                  &out));
        h_ = Owner(out);
    }

    /// V.
    std::size_t vertices() const { return dims()[0]; }
    /// K.
    std::size_t frames() const { return dims()[1]; }
    /// V*K.
    std::size_t n() const { return dims()[2]; }
    /// Stored entries of W, L and Delta_u.
    std::size_t nnz() const { return dims()[3]; }
    /// Stored entries of one spatial block L^(k).
    std::size_t block_nnz() const { return dims()[4]; }

    /// W, L or Delta_u (MESHSEQ_MATRIX_*) as CSR or CSC (MESHSEQ_FORMAT_*), copied.
    SparseMatrix matrix(std::uint32_t which, std::uint32_t format = MESHSEQ_FORMAT_CSR) const {
        SparseMatrix m;
        m.n = n();
        m.indptr.resize(m.n + 1);
        m.indices.resize(nnz());
        m.values.resize(nnz());
        check(meshseq_laplacian_export(get(), which, format, m.indptr.data(), m.indptr.size(),
                                       m.indices.data(), m.indices.size(), m.values.data(),
                                       m.values.size()));
        return m;
    }

    /// A borrowed view of W, L or Delta_u, valid while this object lives.
    meshseq_sparse_view view(std::uint32_t which, std::uint32_t format = MESHSEQ_FORMAT_CSR) const {
        meshseq_sparse_view v;
        check(meshseq_laplacian_view(get(), which, format, &v));
        return v;
    }

    /// The spatial block L^(k), CSR over local vertex indices.
    SparseMatrix spatial_block(std::size_t k) const {
        SparseMatrix m;
        m.n = vertices();
        m.indptr.resize(m.n + 1);
        m.indices.resize(block_nnz());
        m.values.resize(block_nnz());
        check(meshseq_laplacian_spatial_block(get(), k, m.indptr.data(), m.indptr.size(),
                                              m.indices.data(), m.indices.size(),
                                              m.values.data(), m.values.size()));
        return m;
    }

    /// D^(k), #V doubles (k < K-1).
    std::vector<double> temporal_block(std::size_t k) const {
        std::vector<double> d(vertices());
        check(meshseq_laplacian_temporal_block(get(), k, d.data(), d.size()));
        return d;
    }

    /// The effective temporal band radius R (1 unless the weighting is
    /// MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME).
    std::size_t band_radius() const { return band()[0]; }

    /// The block of L coupling frames k and k+d, #V doubles (1 <= d <= R, k+d < K).
    std::vector<double> temporal_band_block(std::size_t k, std::size_t d) const {
        std::vector<double> b(vertices());
        check(meshseq_laplacian_temporal_band_block(get(), k, d, b.data(), b.size()));
        return b;
    }

    /// The mass m, #V*K doubles.
    std::vector<double> mass() const {
        std::vector<double> m(n());
        check(meshseq_laplacian_mass(get(), m.data(), m.size()));
        return m;
    }

    /// Spatial weights w, #K*E doubles (edges as Sequence::edges()).
    std::vector<double> spatial_weights(std::size_t n_edges) const {
        std::vector<double> w(frames() * n_edges);
        check(meshseq_laplacian_spatial_weights(get(), w.data(), w.size()));
        return w;
    }

    /// Temporal weights wt over the band, offset-major: #(K-1)*V doubles for R = 1, then
    /// #(K-d)*V for each d = 2..R.
    std::vector<double> temporal_weights() const {
        std::vector<double> w(band()[1]);
        check(meshseq_laplacian_temporal_weights(get(), w.data(), w.size()));
        return w;
    }

    /// y = A x for `nrhs` column-major columns, A one of MESHSEQ_MATRIX_*.
    std::vector<double> apply(std::uint32_t which, View<double> x, std::size_t nrhs = 1) const {
        detail::require_size("x", x.size, n() * nrhs);
        std::vector<double> y(x.size);
        check(meshseq_laplacian_apply(get(), which, x.data, y.data(), nrhs));
        return y;
    }

    const meshseq_laplacian *get() const noexcept { return h_.get(); }

private:
    using Owner = detail::Owner<meshseq_laplacian, meshseq_laplacian_free>;

    /// {R, number of temporal weights}.
    std::array<std::size_t, 2> band() const {
        std::array<std::size_t, 2> b{};
        check(meshseq_laplacian_band(get(), &b[0], &b[1]));
        return b;
    }

    /// {V, K, V*K, nnz, block nnz}.
    std::array<std::size_t, 5> dims() const {
        std::array<std::size_t, 5> d{};
        check(meshseq_laplacian_dims(get(), &d[0], &d[1], &d[2], &d[3], &d[4]));
        return d;
    }

    Owner h_;
};

/// A sparse Cholesky factorisation of alpha M - W + diag(d) (wraps meshseq_factor).
class Factor {
public:
    /// A system initialised by meshseq_system_default() (alpha 0, d = 0, all free).
    static meshseq_system default_system() {
        meshseq_system s;
        check(meshseq_system_default(&s));
        return s;
    }

    Factor(const Laplacian &laplacian, const meshseq_system &system,
           const meshseq_factor_options *options = nullptr) {
        detail::ensure_version();
        meshseq_factor *out = nullptr;
        check(meshseq_factor_new(laplacian.get(), &system, options, &out));
        h_ = Owner(out);
    }

    /// Factorises reporting progress (meshseq_factor_new_with_progress); a cancel throws
    /// meshseq::Error with MESHSEQ_ERR_CANCELLED.
    Factor(const Laplacian &laplacian, const meshseq_system &system,
           const meshseq_factor_options *options, meshseq_factor_progress_fn progress,
           void *user_data = nullptr) {
        detail::ensure_version();
        meshseq_factor *out = nullptr;
        check(meshseq_factor_new_with_progress(laplacian.get(), &system, options, progress,
                                               user_data, &out));
        h_ = Owner(out);
    }

    /// Same pattern, new alpha and full d (empty: d = 0); only the numeric part is redone.
    Factor refactor(double alpha, View<double> diagonal = {}) const {
        if (diagonal.size) detail::require_size("diagonal", diagonal.size, n_total());
        meshseq_factor *out = nullptr;
        check(meshseq_factor_refactor(get(), alpha, diagonal.size ? diagonal.data : nullptr, &out));
        return Factor(out);
    }

    /// Number of free unknowns (the size of a solve).
    std::size_t n() const { return dims()[0]; }
    /// V*K.
    std::size_t n_total() const { return dims()[1]; }
    /// nnz of the Cholesky factor.
    std::size_t fill() const { return dims()[2]; }

    /// x = A^-1 b for `nrhs` column-major columns.
    std::vector<double> solve(View<double> b, std::size_t nrhs = 1) const {
        detail::require_size("b", b.size, n() * nrhs);
        std::vector<double> x(b.size);
        check(meshseq_factor_solve_into(get(), b.data, x.data(), nrhs));
        return x;
    }

    const meshseq_factor *get() const noexcept { return h_.get(); }

private:
    using Owner = detail::Owner<meshseq_factor, meshseq_factor_free>;
    explicit Factor(meshseq_factor *h) : h_(h) {}

    std::array<std::size_t, 3> dims() const {
        std::array<std::size_t, 3> d{};
        check(meshseq_factor_dims(get(), &d[0], &d[1], &d[2]));
        return d;
    }

    Owner h_;
};

/// The k smallest eigenpairs of -W phi = lambda M phi of a Laplacian (wraps meshseq_spectrum).
/// Immutable: any number of threads may use one.
class Spectrum {
public:
    /// Options initialised by meshseq_spectrum_options_default().
    static meshseq_spectrum_options default_options() {
        meshseq_spectrum_options o;
        check(meshseq_spectrum_options_default(&o));
        return o;
    }

    /// Computes the pairs (meshseq_spectrum_new); `stats`, when given, receives what it did.
    explicit Spectrum(const Laplacian &laplacian, const meshseq_spectrum_options *options = nullptr,
                      meshseq_spectrum_progress_fn progress = nullptr, void *user_data = nullptr,
                      meshseq_spectrum_stats *stats = nullptr) {
        detail::ensure_version();
        meshseq_spectrum_stats local;
        std::memset(&local, 0, sizeof local);
        local.struct_size = sizeof local;
        meshseq_spectrum *out = nullptr;
        check(meshseq_spectrum_new(laplacian.get(), options, progress, user_data,
                                   stats ? stats : &local, &out));
        h_ = Owner(out);
    }

    /// Number of unknowns V*K.
    std::size_t n() const { return dims()[0]; }
    /// Number of pairs.
    std::size_t k() const { return dims()[1]; }

    /// The eigenvalues, ascending (#k).
    std::vector<double> eigenvalues() const {
        std::vector<double> v(k());
        check(meshseq_spectrum_eigenvalues(get(), v.data(), v.size()));
        return v;
    }
    /// All eigenvectors, #n*k column-major, M-orthonormal.
    std::vector<double> eigenvectors() const {
        std::vector<double> v(n() * k());
        check(meshseq_spectrum_eigenvectors(get(), v.data(), v.size()));
        return v;
    }
    /// Eigenvector `index` (#n).
    std::vector<double> eigenvector(std::size_t index) const {
        std::vector<double> v(n());
        check(meshseq_spectrum_eigenvector(get(), index, v.data(), v.size()));
        return v;
    }
    /// Coefficients Phi^T M X (#k*ncols) of `ncols` column-major signals (#n*ncols).
    std::vector<double> coefficients(View<double> x, std::size_t ncols = 1) const {
        detail::require_size("x", x.size, n() * ncols);
        std::vector<double> c(k() * ncols);
        check(meshseq_spectrum_coefficients(get(), x.data, ncols, c.data()));
        return c;
    }
    /// Reconstruction Phi C (#n*ncols) from coefficients (#k*ncols).
    std::vector<double> reconstruct(View<double> c, std::size_t ncols = 1) const {
        detail::require_size("coefficients", c.size, k() * ncols);
        std::vector<double> x(n() * ncols);
        check(meshseq_spectrum_reconstruct(get(), c.data, ncols, x.data()));
        return x;
    }
    /// sum_i gain[i] phi_i phi_i^T M X (#n*ncols) with #k gains.
    std::vector<double> filter(View<double> x, View<double> gain, std::size_t ncols = 1) const {
        detail::require_size("x", x.size, n() * ncols);
        detail::require_size("gain", gain.size, k());
        std::vector<double> y(x.size);
        check(meshseq_spectrum_filter(get(), x.data, ncols, gain.data, y.data()));
        return y;
    }
    /// Heat-kernel signature, #n*times.size() column-major (one column per time).
    std::vector<double> heat_kernel_signature(View<double> times) const {
        std::vector<double> h(n() * times.size);
        check(meshseq_spectrum_heat_kernel_signature(get(), times.data, times.size, h.data()));
        return h;
    }

    const meshseq_spectrum *get() const noexcept { return h_.get(); }

private:
    using Owner = detail::Owner<meshseq_spectrum, meshseq_spectrum_free>;

    std::array<std::size_t, 2> dims() const {
        std::array<std::size_t, 2> d{};
        check(meshseq_spectrum_dims(get(), &d[0], &d[1]));
        return d;
    }

    Owner h_;
};

/// Results of an ARAP run (meshseq_arap_stats with struct_size set).
inline meshseq_arap_stats make_arap_stats() {
    meshseq_arap_stats s;
    std::memset(&s, 0, sizeof s);
    s.struct_size = sizeof s;
    return s;
}

/// Key-frame options initialised by meshseq_key_frame_options_default() (ARAP);
/// set `method = MESHSEQ_KEY_FRAME_SR_ARAP` (and `sr_alpha`) for SR-ARAP.
inline meshseq_key_frame_options default_key_frame_options() {
    meshseq_key_frame_options o;
    check(meshseq_key_frame_options_default(&o));
    return o;
}

/// A space-time ARAP editing session (wraps meshseq_arap). One thread at a time.
/// Its operator is assembled at the first deform(), for the frames the window
/// touches only (see meshseq_arap_new()).
class Arap {
public:
    /// Options initialised by meshseq_arap_options_default().
    static meshseq_arap_options default_options() {
        meshseq_arap_options o;
        check(meshseq_arap_options_default(&o));
        return o;
    }

    explicit Arap(const Sequence &sequence, const meshseq_arap_options &options = default_options())
        : n_values_(0) {
        detail::ensure_version();
        const SequenceCounts c = sequence.counts();
        n_vertices_ = c.vertices;
        n_values_ = c.vertices * c.frames * 3;
        meshseq_arap *out = nullptr;
        check(meshseq_arap_new(sequence.get(), &options, &out));
        h_ = Owner(out);
    }

    void set_options(const meshseq_arap_options &options) {
        check(meshseq_arap_set_options(get(), &options));
    }
    /// The vertices that may move; an empty view means all vertices.
    void set_region_of_interest(View<std::uint32_t> vertices) {
        check(meshseq_arap_set_region_of_interest(get(), vertices.size ? vertices.data : nullptr,
                                                  vertices.size));
    }
    void set_window(std::size_t k0, std::size_t k1) { check(meshseq_arap_set_window(get(), k0, k1)); }
    /// Key frame `frame` as handles: #n vertices and #n*3 target coordinates.
    void add_key_frame_handles(std::size_t frame, View<std::uint32_t> vertices, View<double> targets) {
        detail::require_size("targets", targets.size, 3 * vertices.size);
        check(meshseq_arap_add_key_frame_handles(get(), frame, vertices.data, targets.data,
                                                 vertices.size));
    }
    /// As above, edited by the method of `key_options` (ARAP or SR-ARAP).
    void add_key_frame_handles(std::size_t frame, View<std::uint32_t> vertices, View<double> targets,
                               const meshseq_key_frame_options &key_options) {
        detail::require_size("targets", targets.size, 3 * vertices.size);
        check(meshseq_arap_add_key_frame_handles_ex(get(), frame, vertices.data, targets.data,
                                                    vertices.size, &key_options));
    }
    /// Moves the targets of key frame `frame`'s handles (same vertices, in their order):
    /// #n_handles*3 doubles. Reuses that key frame's factorisation at the next deform.
    void set_key_frame_targets(std::size_t frame, View<double> targets) {
        if (targets.size % 3 != 0)
            throw std::invalid_argument("targets has " + std::to_string(targets.size) +
                                        " elements, not a multiple of 3");
        check(meshseq_arap_set_key_frame_targets(get(), frame, targets.data, targets.size / 3));
    }
    /// Key frame `frame` as a whole edited frame, #V*3 doubles.
    void add_key_frame_positions(std::size_t frame, View<double> positions) {
        detail::require_size("positions", positions.size, 3 * n_vertices_);
        check(meshseq_arap_add_key_frame_positions_f64(get(), frame, positions.data));
    }
    void clear_key_frames() { check(meshseq_arap_clear_key_frames(get())); }
    void reset() { check(meshseq_arap_reset(get())); }

    /// Runs the edit (the callback must not throw). Calls on this session from the callback, or
    /// from another thread meanwhile, throw Error with status() == MESHSEQ_ERR_BUSY and change
    /// nothing.
    meshseq_arap_stats deform(meshseq_progress_fn progress = nullptr, void *user_data = nullptr) {
        meshseq_arap_stats stats = make_arap_stats();
        check(meshseq_arap_deform(get(), progress, user_data, &stats));
        return stats;
    }

    /// deform(), also reporting the set-up it does (the window's operator, the factorisations)
    /// to `setup_progress` (see meshseq_arap_deform_with_setup()); both callbacks get `user_data`.
    meshseq_arap_stats deform_with_setup(meshseq_progress_fn progress,
                                         meshseq_setup_progress_fn setup_progress,
                                         void *user_data = nullptr) {
        meshseq_arap_stats stats = make_arap_stats();
        check(meshseq_arap_deform_with_setup(get(), progress, setup_progress, user_data, &stats));
        return stats;
    }

    /// The current result, #K*V*3 doubles, frame-major.
    std::vector<double> positions() const {
        std::vector<double> p(n_values_);
        check(meshseq_arap_positions_f64(get(), p.data(), p.size()));
        return p;
    }

    /// (energy, objective) after each global step of the last deformation.
    std::pair<std::vector<double>, std::vector<double>> history() const {
        std::size_t count = 0;
        check(meshseq_arap_history(get(), nullptr, nullptr, 0, &count));
        std::vector<double> e(count), o(count);
        if (count) check(meshseq_arap_history(get(), e.data(), o.data(), count, &count));
        return {e, o};
    }

    meshseq_arap *get() const noexcept { return h_.get(); }

private:
    using Owner = detail::Owner<meshseq_arap, meshseq_arap_free>;
    std::size_t n_vertices_ = 0;
    std::size_t n_values_;
    Owner h_;
};

/// Static ARAP, or SR-ARAP by `key_options`, on frame `frame` of `sequence`
/// (meshseq_arap_static_deform_ex_f64): an empty `roi` means all vertices;
/// returns the edited frame, #V*3 doubles.
inline std::vector<double> static_deform(const Sequence &sequence, std::size_t frame,
                                         View<std::uint32_t> roi, View<std::uint32_t> handles,
                                         View<double> targets,
                                         const meshseq_arap_options *options = nullptr,
                                         meshseq_arap_stats *stats = nullptr,
                                         const meshseq_key_frame_options *key_options = nullptr) {
    detail::require_size("targets", targets.size, 3 * handles.size);
    std::vector<double> out(3 * sequence.counts().vertices);
    check(meshseq_arap_static_deform_ex_f64(sequence.get(), frame, roi.size ? roi.data : nullptr,
                                            roi.size, handles.data, targets.data, handles.size,
                                            options, key_options, out.data(), out.size(), stats));
    return out;
}

}  // namespace meshseq

#endif  // MESHSEQ_HPP
