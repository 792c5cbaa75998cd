//! The space-time Laplace operator (SPEC §4): stiffness `W`, mass `M`, the
//! symmetric Laplacian `L = M^-1/2 W M^-1/2` and the unsymmetrised
//! `Delta_u = M^-1 W`, all `VK x VK` on one shared sparsity pattern.
//!
//! Global index of vertex `i` of frame `k` is `k*V + i`. With a temporal band
//! of radius `R` ([`TemporalBand`]; `R = 1` except for
//! [`Weighting::UniformGaussianTime`]), row `(k, i)` stores, in increasing
//! column order: `(k-d, i)` for `d = R..1` with `k-d >= 0`, then `(k, j)` for
//! `j` in `{i} ∪ neighbours(i)` sorted, then `(k+d, i)` for `d = 1..R` with
//! `k+d < K`.

use std::sync::Arc;

use rayon::prelude::*;

use crate::connectivity::Connectivity;
use crate::duals::{DualMeasures, QuadratureStats, SpatialDual};
use crate::error::{Error, ErrorKind, Result, checked_mul, try_vec};
use crate::quadrature::Quadrature;
use crate::sequence::{DegeneratePolicy, MeshSequence};
use crate::sparse::{CsrMatrix, SparsityPattern};
use crate::weighting::{TemporalBand, UniformWeights, Weighting};

/// Options of [`Laplacian::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaplacianOptions {
    /// Time scale of the metric `diag(beta, 1, 1, 1)`: finite, `> 0` (default 1).
    pub beta: f64,
    /// Spatial edge dual (default [`SpatialDual::Cotangent`]).
    pub spatial_dual: SpatialDual,
    /// Time quadrature (default adaptive, `tol = 1e-10`).
    pub quadrature: Quadrature,
    /// Degenerate triangles flagged in the sequence: fail (default) or give them zero weight.
    pub degenerate: DegeneratePolicy,
    /// Weighting scheme (default [`Weighting::Dec`], SPEC §2–4). Under the
    /// uniform schemes `beta`, `spatial_dual`, `quadrature` and `degenerate`
    /// do not enter the weights or the mass (they are still validated).
    pub weighting: Weighting,
}

impl Default for LaplacianOptions {
    fn default() -> Self {
        LaplacianOptions {
            beta: 1.0,
            spatial_dual: SpatialDual::default(),
            quadrature: Quadrature::default(),
            degenerate: DegeneratePolicy::default(),
            weighting: Weighting::default(),
        }
    }
}

impl LaplacianOptions {
    /// Checks `beta` (finite, `> 0`), the quadrature parameters and the
    /// weighting's `sigma` and `radius`; errors are
    /// [`ErrorKind::InvalidArgument`] naming the offending value.
    pub fn validate(&self) -> Result<()> {
        if !(self.beta.is_finite() && self.beta > 0.0) {
            return Err(Error::invalid_argument(format!(
                "beta must be finite and > 0, got {}",
                self.beta
            )));
        }
        self.quadrature.validate()?;
        self.weighting.validate()
    }
}

/// Row layout shared by every frame: for vertex `i`, the sorted spatial
/// columns `{i} ∪ neighbours(i)` with the edge index of each (`DIAGONAL` for `i`).
#[derive(Debug, Clone, PartialEq)]
struct RowTemplate {
    offsets: Vec<usize>,
    columns: Vec<u32>,
    edges: Vec<u32>,
}

const DIAGONAL: u32 = u32::MAX;

impl RowTemplate {
    fn new(conn: &Connectivity) -> Self {
        let v = conn.n_vertices();
        let mut offsets = vec![0usize; v + 1];
        for &[i, j] in conn.edges() {
            offsets[i as usize + 1] += 1;
            offsets[j as usize + 1] += 1;
        }
        for i in 0..v {
            offsets[i + 1] += offsets[i] + 1;
        }
        // Edges are sorted by (i, j), i < j: appending in edge order gives each
        // vertex its smaller neighbours ascending, then its larger ones ascending.
        let mut lower: Vec<Vec<(u32, u32)>> = vec![Vec::new(); v];
        let mut upper: Vec<Vec<(u32, u32)>> = vec![Vec::new(); v];
        for (e, &[i, j]) in conn.edges().iter().enumerate() {
            upper[i as usize].push((j, e as u32));
            lower[j as usize].push((i, e as u32));
        }
        let n = offsets[v];
        let (mut columns, mut edges) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..v {
            let row = lower[i]
                .iter()
                .copied()
                .chain([(i as u32, DIAGONAL)])
                .chain(upper[i].iter().copied());
            for (c, e) in row {
                columns.push(c);
                edges.push(e);
            }
        }
        RowTemplate {
            offsets,
            columns,
            edges,
        }
    }

    fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// The `V x V` pattern of one spatial block.
    fn spatial_pattern(&self) -> Result<SparsityPattern> {
        SparsityPattern::new(
            self.offsets.len() - 1,
            self.offsets.clone(),
            self.columns.clone(),
        )
    }
}

/// The `VK x VK` space-time pattern for `conn`, `n_frames` frames and a
/// temporal band of requested radius `radius` (`>= 1`; 1 for the DEC and
/// uniform weightings, see [`Weighting::radius`]): diagonal, spatial edges in
/// every frame and temporal edges `(k, i) - (k+d, i)` for `d = 1..R`,
/// `R = min(radius, K-1)`, explicit zeros kept, so
/// `nnz = VK + 2EK + 2V sum_{d=1..R} (K-d)` (`VK + 2EK + 2V(K-1)` for `R = 1`).
/// It depends only on the connectivity, `K` and `R`.
pub fn space_time_pattern(
    conn: &Connectivity,
    n_frames: usize,
    radius: usize,
) -> Result<Arc<SparsityPattern>> {
    let band = TemporalBand::new(n_frames, conn.n_vertices(), radius)?;
    space_time_pattern_from(&RowTemplate::new(conn), &band)
}

fn space_time_pattern_from(t: &RowTemplate, band: &TemporalBand) -> Result<Arc<SparsityPattern>> {
    let v = t.offsets.len() - 1;
    let n_frames = band.n_frames();
    let n = checked_mul(v, n_frames, "V*K")?;
    if n > u32::MAX as usize {
        return Err(Error::new(
            ErrorKind::SizeOverflow,
            format!("V*K = {n} does not fit 32-bit column indices"),
        ));
    }
    // The pattern, the values and their scaled copies are the operator's
    // largest arrays (nnz ~ 9VK entries each): allocated fallibly, so a
    // sequence too long for the memory left is OUT_OF_MEMORY, not an abort.
    let indptr = row_pointers(t, band)?;
    let mut indices = try_vec(indptr[n], 0u32)?;
    for_each_frame_mut(&mut indices, &indptr, v, |k, out| {
        let (before, after) = (band.n_before(k), band.n_after(k));
        let mut p = 0;
        for i in 0..v {
            let mut push = |c: usize| {
                out[p] = c as u32;
                p += 1;
            };
            for d in (1..=before).rev() {
                push((k - d) * v + i);
            }
            for &j in &t.columns[t.row(i)] {
                push(k * v + j as usize);
            }
            for d in 1..=after {
                push((k + d) * v + i);
            }
        }
    });
    Ok(Arc::new(SparsityPattern::new(n, indptr, indices)?))
}

fn row_pointers(t: &RowTemplate, band: &TemporalBand) -> Result<Vec<usize>> {
    let v = t.offsets.len() - 1;
    let n_frames = band.n_frames();
    let mut indptr = Vec::new();
    indptr.try_reserve_exact(v * n_frames + 1)?;
    indptr.push(0);
    let mut total = 0usize;
    for k in 0..n_frames {
        let temporal = band.n_before(k) + band.n_after(k);
        for i in 0..v {
            total = total
                .checked_add(t.offsets[i + 1] - t.offsets[i] + temporal)
                .ok_or_else(|| Error::new(ErrorKind::SizeOverflow, "nnz overflows"))?;
            indptr.push(total);
        }
    }
    Ok(indptr)
}

/// Runs `fill(k, entries of frame k's rows)` for every frame in parallel.
fn for_each_frame_mut<T: Send>(
    data: &mut [T],
    indptr: &[usize],
    v: usize,
    fill: impl Fn(usize, &mut [T]) + Sync,
) {
    frame_blocks(data, indptr, v)
        .into_par_iter()
        .enumerate()
        .for_each(|(k, block)| fill(k, block));
}

/// `data` (one entry per stored entry) split into the entries of each frame's rows.
fn frame_blocks<'a, T>(mut data: &'a mut [T], indptr: &[usize], v: usize) -> Vec<&'a mut [T]> {
    let n_frames = (indptr.len() - 1) / v;
    let mut blocks = Vec::with_capacity(n_frames);
    for k in 0..n_frames {
        let len = indptr[(k + 1) * v] - indptr[k * v];
        let (block, tail) = data.split_at_mut(len);
        blocks.push(block);
        data = tail;
    }
    blocks
}

/// Refuses non-finite values: with valid input they arise only when `beta`
/// is so extreme that `sqrt(beta)` or its inverse leaves the range of `f64`
/// (e.g. a subnormal beta makes `L` overflow).
fn check_finite(
    name: &str,
    values: &[f64],
    pattern: &SparsityPattern,
    n_vertices: usize,
    beta: f64,
) -> Result<()> {
    // A plain scan per chunk: rayon's `position_first` costs ~10x more per
    // element, and this check runs on every array of the operator.
    const CHUNK: usize = 1 << 14;
    let first_bad = |(c, chunk): (usize, &[f64])| {
        let i = chunk.iter().position(|x| !x.is_finite())?;
        Some(c * CHUNK + i)
    };
    let Some(p) = values
        .par_chunks(CHUNK)
        .enumerate()
        .find_map_first(first_bad)
    else {
        return Ok(());
    };
    // `values` is either per unknown (the mass) or per stored entry.
    let row = if values.len() == pattern.n() {
        p
    } else {
        pattern.indptr().partition_point(|&start| start <= p) - 1
    };
    Err(Error::invalid_argument(format!(
        "beta = {beta:e} is outside the range the operator can represent: {name} is not finite \
         at frame {} vertex {}",
        row / n_vertices,
        row % n_vertices
    )))
}

/// Where the weights and the mass come from.
#[derive(Debug, Clone)]
enum Weights {
    /// The dual-cell measures (SPEC §3).
    Dec(DualMeasures),
    /// A geometry-free scheme.
    Uniform(UniformWeights),
}

impl Weights {
    fn mass(&self) -> &[f64] {
        match self {
            Weights::Dec(m) => m.mass(),
            Weights::Uniform(u) => u.mass(),
        }
    }

    fn spatial_weights(&self) -> &[f64] {
        match self {
            Weights::Dec(m) => m.spatial_weights(),
            Weights::Uniform(u) => u.spatial_weights(),
        }
    }

    fn temporal_weights(&self) -> &[f64] {
        match self {
            Weights::Dec(m) => m.temporal_weights(),
            Weights::Uniform(u) => u.temporal_weights(),
        }
    }
}

/// The space-time Laplacian of one sequence (SPEC §4).
///
/// Shapes: `n = V*K`; [`stiffness`](Self::stiffness), [`symmetric`](Self::symmetric)
/// and [`unsymmetric`](Self::unsymmetric) are `n x n` CSR matrices on one shared
/// [`pattern`](Self::pattern); [`mass`](Self::mass) has `n` entries. `W` is
/// symmetric negative semi-definite (off-diagonal entries are the weights,
/// each diagonal entry minus its row's off-diagonal sum, as libigl's `cotmatrix`).
/// Temporal edges form a band of radius `R` ([`band`](Self::band)): `R = 1`
/// (consecutive frames) except under [`Weighting::UniformGaussianTime`].
#[derive(Debug, Clone)]
pub struct Laplacian {
    sequence: Arc<MeshSequence>,
    options: LaplacianOptions,
    weights: Weights,
    band: TemporalBand,
    template: RowTemplate,
    spatial_pattern: Arc<SparsityPattern>,
    stiffness: CsrMatrix,
    symmetric: CsrMatrix,
    unsymmetric: CsrMatrix,
}

impl Laplacian {
    /// Assembles the operator of `seq` with `opts` (computing the pattern).
    ///
    /// Errors: invalid options ([`ErrorKind::InvalidArgument`]); under
    /// [`DegeneratePolicy::Fail`] a degenerate triangle flagged in `seq`
    /// ([`ErrorKind::ZeroAreaTriangle`], [`ErrorKind::CollapsingTriangle`]); an
    /// adaptive integral that does not converge
    /// ([`ErrorKind::QuadratureNotConverged`], zero weight under `Skip`).
    /// A vertex whose every triangle is skipped has zero mass; its rows of `L`
    /// and `Delta_u` are then zero. The uniform weightings compute no
    /// geometric measure, so none of these geometric errors arises for them.
    pub fn new(seq: Arc<MeshSequence>, opts: &LaplacianOptions) -> Result<Laplacian> {
        opts.validate()?;
        let template = RowTemplate::new(seq.connectivity());
        let band = TemporalBand::new(seq.n_frames(), seq.n_vertices(), opts.weighting.radius())?;
        let pattern = space_time_pattern_from(&template, &band)?;
        Self::assemble(seq, opts, template, band, pattern)
    }

    /// The operator of the same sequence with other options, reusing this
    /// operator's pattern when the temporal band has the same radius (the
    /// pattern depends only on connectivity, `K` and the band radius).
    pub fn with_options(&self, opts: &LaplacianOptions) -> Result<Laplacian> {
        opts.validate()?;
        let seq = &self.sequence;
        let band = TemporalBand::new(seq.n_frames(), seq.n_vertices(), opts.weighting.radius())?;
        let pattern = if band == self.band {
            self.pattern().clone()
        } else {
            space_time_pattern_from(&self.template, &band)?
        };
        Self::assemble(seq.clone(), opts, self.template.clone(), band, pattern)
    }

    fn assemble(
        seq: Arc<MeshSequence>,
        opts: &LaplacianOptions,
        template: RowTemplate,
        band: TemporalBand,
        pattern: Arc<SparsityPattern>,
    ) -> Result<Laplacian> {
        let weights = match opts.weighting {
            Weighting::Dec => Weights::Dec(DualMeasures::new(&seq, opts)?),
            uniform => Weights::Uniform(UniformWeights::new(
                &uniform,
                &band,
                seq.connectivity().n_edges(),
            )?),
        };
        let stiffness = stiffness_values(&seq, &template, &band, &pattern, &weights)?;
        // Scale factors 1/sqrt(m) and 1/m (0 for a vertex without mass).
        let inverse = |x: f64| if x == 0.0 { 0.0 } else { 1.0 / x };
        let mass = weights.mass();
        let (mut inv_root, mut inv_mass) = (try_vec(mass.len(), 0.0)?, try_vec(mass.len(), 0.0)?);
        inv_root
            .par_iter_mut()
            .zip(&mut inv_mass)
            .zip(mass)
            .for_each(|((r, i), &m)| {
                *r = inverse(m.sqrt());
                *i = inverse(m);
            });
        let n_vertices = seq.n_vertices();
        let (symmetric, unsymmetric) =
            scaled(&pattern, &stiffness, n_vertices, &inv_root, &inv_mass)?;
        for (name, values) in [
            ("the mass", weights.mass()),
            ("W", &stiffness[..]),
            ("L", &symmetric[..]),
            ("Delta_u", &unsymmetric[..]),
        ] {
            check_finite(name, values, &pattern, n_vertices, opts.beta)?;
        }
        let spatial_pattern = Arc::new(template.spatial_pattern()?);
        Ok(Laplacian {
            sequence: seq,
            options: *opts,
            weights,
            band,
            template,
            spatial_pattern,
            stiffness: CsrMatrix::new(pattern.clone(), stiffness)?,
            symmetric: CsrMatrix::new(pattern.clone(), symmetric)?,
            unsymmetric: CsrMatrix::new(pattern, unsymmetric)?,
        })
    }

    /// The sequence it was built on.
    pub fn sequence(&self) -> &Arc<MeshSequence> {
        &self.sequence
    }

    /// The options it was built with.
    pub fn options(&self) -> &LaplacianOptions {
        &self.options
    }

    /// The weighting scheme it was built with.
    pub fn weighting(&self) -> Weighting {
        self.options.weighting
    }

    /// The temporal band of its pattern (effective radius `R`, layout of
    /// [`temporal_weights`](Self::temporal_weights)).
    pub fn band(&self) -> &TemporalBand {
        &self.band
    }

    /// `n = V*K`, the number of rows.
    pub fn n(&self) -> usize {
        self.stiffness.n()
    }

    /// The shared `n x n` pattern of `W`, `L` and `Delta_u`.
    pub fn pattern(&self) -> &Arc<SparsityPattern> {
        self.stiffness.pattern()
    }

    /// Stiffness `W`, `n x n`, symmetric negative semi-definite.
    pub fn stiffness(&self) -> &CsrMatrix {
        &self.stiffness
    }

    /// Mass `m[k*V + i]`, `n` entries (the diagonal of `M`; all 1 under the
    /// uniform weightings).
    pub fn mass(&self) -> &[f64] {
        self.weights.mass()
    }

    /// Symmetric Laplacian `L = M^-1/2 W M^-1/2`, `n x n`.
    pub fn symmetric(&self) -> &CsrMatrix {
        &self.symmetric
    }

    /// Unsymmetrised Laplacian `Delta_u = M^-1 W`, `n x n` (same pattern).
    pub fn unsymmetric(&self) -> &CsrMatrix {
        &self.unsymmetric
    }

    /// Spatial weights `w[k*E + e]`, `K x E` (edge order of the connectivity).
    pub fn spatial_weights(&self) -> &[f64] {
        self.weights.spatial_weights()
    }

    /// All temporal weights, [`band().len()`](TemporalBand::len) entries in the
    /// band's offset-major layout: `(K-1) x V` (`wt[k*V + i]`, the edge from
    /// frame `k` to `k+1`) when the band radius `R` is 1, as for
    /// [`Weighting::Dec`] and [`Weighting::Uniform`]; otherwise the offset-1
    /// block followed by the `(K-d) x V` blocks of `d = 2..R`
    /// ([`temporal_weights_at`](Self::temporal_weights_at)).
    pub fn temporal_weights(&self) -> &[f64] {
        self.weights.temporal_weights()
    }

    /// Temporal weights of offset `d`, `(K-d) x V`: entry `k*V + i` joins
    /// vertex `i` of frames `k` and `k+d`.
    ///
    /// # Panics
    /// If `d` is 0 or larger than the band radius `R`.
    pub fn temporal_weights_at(&self, d: usize) -> &[f64] {
        &self.temporal_weights()[self.band.offset_range(d)]
    }

    /// All measures of SPEC §2–3 (temporal and prism lengths, duals, weights);
    /// `None` under the uniform weightings, which measure nothing.
    pub fn measures(&self) -> Option<&DualMeasures> {
        match &self.weights {
            Weights::Dec(m) => Some(m),
            Weights::Uniform(_) => None,
        }
    }

    /// What the adaptive quadrature did (all zero under the uniform weightings).
    pub fn quadrature_stats(&self) -> QuadratureStats {
        self.measures()
            .map_or_else(QuadratureStats::default, DualMeasures::quadrature_stats)
    }

    /// The spatial block `L^(k)` of `L`, `V x V` (`k < K`), on a pattern shared
    /// by all frames.
    ///
    /// # Panics
    /// If `k >= K`.
    pub fn spatial_block(&self, k: usize) -> CsrMatrix {
        let (v, nf) = (self.sequence.n_vertices(), self.sequence.n_frames());
        assert!(k < nf, "frame {k} out of range (K={nf})");
        let indptr = self.pattern().indptr();
        let vals = self.symmetric.values();
        // Row (k, i) starts with its temporal neighbours at earlier frames.
        let skip_first = self.band.n_before(k);
        let mut out = Vec::with_capacity(self.spatial_pattern.nnz());
        for i in 0..v {
            let start = indptr[k * v + i] + skip_first;
            out.extend_from_slice(&vals[start..start + self.template.row(i).len()]);
        }
        CsrMatrix::new(self.spatial_pattern.clone(), out).expect("block fits its pattern")
    }

    /// The temporal block `D^(k)` of `L` coupling frames `k` and `k+1`
    /// (`k < K-1`): `V` entries `L[(k,i),(k+1,i)] = wt[k][i] / sqrt(m[k][i] m[k+1][i])`.
    /// The same as [`temporal_block_at(k, 1)`](Self::temporal_block_at), for any band radius.
    ///
    /// # Panics
    /// If `k >= K-1`.
    pub fn temporal_block(&self, k: usize) -> Vec<f64> {
        self.temporal_block_at(k, 1)
    }

    /// The diagonal block of `L` coupling frames `k` and `k+d`: `V` entries
    /// `L[(k,i),(k+d,i)]` (`1 <= d <= R`, `k+d < K`).
    ///
    /// # Panics
    /// If `d` is 0 or beyond the band radius `R`, or `k + d >= K`.
    pub fn temporal_block_at(&self, k: usize, d: usize) -> Vec<f64> {
        let (v, nf) = (self.sequence.n_vertices(), self.sequence.n_frames());
        assert!(
            (1..=self.band.radius()).contains(&d),
            "temporal offset {d} is outside the band 1..={}",
            self.band.radius()
        );
        assert!(k + d < nf, "frames {k} and {k}+{d} out of range (K={nf})");
        let indptr = self.pattern().indptr();
        // Row (k, i): earlier temporal neighbours, the spatial row, then
        // (k+1, i), ..., (k+R', i).
        let before = self.band.n_before(k);
        (0..v)
            .map(|i| {
                let at = indptr[k * v + i] + before + self.template.row(i).len() + d - 1;
                self.symmetric.values()[at]
            })
            .collect()
    }
}

/// Values of `W` on the pattern: off-diagonal entries are the weights, each
/// diagonal entry minus the sum of its row's off-diagonal entries in storage order.
fn stiffness_values(
    seq: &MeshSequence,
    template: &RowTemplate,
    band: &TemporalBand,
    pattern: &SparsityPattern,
    weights: &Weights,
) -> Result<Vec<f64>> {
    let v = seq.n_vertices();
    let n_edges = seq.connectivity().n_edges();
    let (w, wt) = (weights.spatial_weights(), weights.temporal_weights());
    let offsets: Vec<usize> = (1..=band.radius())
        .map(|d| band.offset_range(d).start)
        .collect();
    // Weight of the edge from (k, i) to (k+d, i).
    let temporal = |d: usize, k: usize, i: usize| wt[offsets[d - 1] + k * v + i];
    let mut values = try_vec(pattern.nnz(), 0.0)?;
    for_each_frame_mut(&mut values, pattern.indptr(), v, |k, out| {
        let wk = &w[k * n_edges..(k + 1) * n_edges];
        let (before, after) = (band.n_before(k), band.n_after(k));
        let mut p = 0;
        for i in 0..v {
            let start = p;
            let mut diagonal_at = 0;
            for d in (1..=before).rev() {
                out[p] = temporal(d, k - d, i);
                p += 1;
            }
            for &e in &template.edges[template.row(i)] {
                if e == DIAGONAL {
                    diagonal_at = p;
                } else {
                    out[p] = wk[e as usize];
                }
                p += 1;
            }
            for d in 1..=after {
                out[p] = temporal(d, k, i);
                p += 1;
            }
            // The diagonal slot is still 0 here, so it does not enter the sum.
            let off_sum: f64 = out[start..p].iter().sum();
            out[diagonal_at] = -off_sum;
        }
    });
    Ok(values)
}

/// `L = W[r][c] * (s[r] * s[c])` and `Delta_u = W[r][c] * inv_mass[r]` on the
/// pattern, in one pass frame by frame (`s = 1/sqrt(m)`; `s[r] * s[c]` is
/// commutative, so `L` stays exactly symmetric).
fn scaled(
    pattern: &SparsityPattern,
    stiffness: &[f64],
    n_vertices: usize,
    inv_root: &[f64],
    inv_mass: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    let (indptr, indices) = (pattern.indptr(), pattern.indices());
    let (mut symmetric, mut unsymmetric) = (
        try_vec(stiffness.len(), 0.0)?,
        try_vec(stiffness.len(), 0.0)?,
    );
    let blocks = frame_blocks(&mut symmetric, indptr, n_vertices)
        .into_par_iter()
        .zip(frame_blocks(&mut unsymmetric, indptr, n_vertices));
    blocks.enumerate().for_each(|(k, (l, u))| {
        let rows = k * n_vertices..(k + 1) * n_vertices;
        let base = indptr[rows.start];
        for r in rows {
            for p in indptr[r]..indptr[r + 1] {
                let w = stiffness[p];
                l[p - base] = w * (inv_root[r] * inv_root[indices[p] as usize]);
                u[p - base] = w * inv_mass[r];
            }
        }
    });
    Ok((symmetric, unsymmetric))
}
