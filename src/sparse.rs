//! Square sparse matrices in compressed sparse row (CSR) form over a shared,
//! immutable sparsity pattern.
//!
//! The space-time operators all share one pattern per connectivity (explicit
//! zeros are kept), so the pattern lives behind an `Arc` and matrices only own
//! their values. A symmetric matrix's CSR arrays are also its CSC arrays.

use std::sync::Arc;

use rayon::prelude::*;

use crate::error::{Error, ErrorKind, Result};

/// The structure of an `n x n` CSR matrix: row `i` holds column indices
/// `indices[indptr[i]..indptr[i+1]]`, strictly increasing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SparsityPattern {
    n: usize,
    indptr: Vec<usize>,
    indices: Vec<u32>,
}

impl SparsityPattern {
    /// Validates and wraps CSR structure arrays (`indptr`: `n+1` entries,
    /// `indices`: `indptr[n]` entries, sorted and in range in every row).
    pub fn new(n: usize, indptr: Vec<usize>, indices: Vec<u32>) -> Result<Self> {
        let bad = |m: String| Error::new(ErrorKind::InvalidArgument, m);
        if indptr.len() != n + 1 || indptr[0] != 0 || indptr[n] != indices.len() {
            return Err(bad(format!(
                "indptr of length {} does not describe {n} rows over {} entries",
                indptr.len(),
                indices.len()
            )));
        }
        // Rows checked in parallel blocks (the operator's pattern has millions
        // of entries); the first bad row in row order is reported.
        const BLOCK: usize = 4096;
        let decreases = |i: usize| indptr[i] > indptr[i + 1] || indptr[i + 1] > indices.len();
        let row_is_bad = |i: usize| {
            decreases(i) || {
                let row = &indices[indptr[i]..indptr[i + 1]];
                row.windows(2).any(|w| w[0] >= w[1]) || row.last().is_some_and(|&j| j as usize >= n)
            }
        };
        let first_bad = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .find_map_first(|b| (b * BLOCK..n.min((b + 1) * BLOCK)).find(|&i| row_is_bad(i)));
        if let Some(i) = first_bad {
            return Err(bad(if decreases(i) {
                format!(
                    "indptr decreases at row {i} (or passes the {} entries)",
                    indices.len()
                )
            } else {
                format!("row {i} has unsorted or out-of-range column indices")
            }));
        }
        Ok(SparsityPattern { n, indptr, indices })
    }

    /// Number of rows (= columns).
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.indices.len()
    }

    /// Row pointers, `n+1` entries.
    pub fn indptr(&self) -> &[usize] {
        &self.indptr
    }

    /// Column indices, `nnz` entries.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// The column indices of row `i`.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.indices[self.indptr[i]..self.indptr[i + 1]]
    }

    /// Storage position of entry `(i, j)`, if it is in the pattern.
    pub fn position(&self, i: usize, j: usize) -> Option<usize> {
        let row = self.row(i);
        row.binary_search(&(j as u32))
            .ok()
            .map(|p| self.indptr[i] + p)
    }

    /// Whether the pattern equals its transpose.
    pub fn is_symmetric(&self) -> bool {
        (0..self.n).all(|i| {
            self.row(i)
                .iter()
                .all(|&j| self.position(j as usize, i).is_some())
        })
    }
}

/// An `n x n` CSR matrix: a shared pattern and `nnz` values.
#[derive(Debug, Clone, PartialEq)]
pub struct CsrMatrix {
    pattern: Arc<SparsityPattern>,
    values: Vec<f64>,
}

impl CsrMatrix {
    /// A matrix on `pattern` with `values` (`pattern.nnz()` entries).
    pub fn new(pattern: Arc<SparsityPattern>, values: Vec<f64>) -> Result<Self> {
        if values.len() != pattern.nnz() {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!(
                    "{} values for a pattern with {} entries",
                    values.len(),
                    pattern.nnz()
                ),
            ));
        }
        Ok(CsrMatrix { pattern, values })
    }

    /// The shared pattern.
    pub fn pattern(&self) -> &Arc<SparsityPattern> {
        &self.pattern
    }

    /// Number of rows (= columns).
    pub fn n(&self) -> usize {
        self.pattern.n
    }

    /// Number of stored entries (explicit zeros included).
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// The values, in pattern order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Entry `(i, j)` (zero outside the pattern).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.pattern.position(i, j).map_or(0.0, |p| self.values[p])
    }

    /// `y = A x` for `nrhs` column-major columns of length `n`
    /// (`x`, `y`: `n * nrhs` entries). Rows are summed in storage order, so the
    /// result does not depend on the thread count.
    pub fn mul_dense(&self, x: &[f64], y: &mut [f64], nrhs: usize) -> Result<()> {
        let n = self.n();
        let want = n.checked_mul(nrhs).ok_or_else(|| {
            Error::new(
                ErrorKind::SizeOverflow,
                format!("n*nrhs: {n} * {nrhs} overflows"),
            )
        })?;
        if x.len() != want || y.len() != want {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!(
                    "expected x and y of {want} entries (n={n}, nrhs={nrhs}), got {} and {}",
                    x.len(),
                    y.len()
                ),
            ));
        }
        if n == 0 {
            return Ok(());
        }
        for (xc, yc) in x.chunks_exact(n).zip(y.chunks_exact_mut(n)) {
            yc.par_iter_mut().enumerate().for_each(|(i, yi)| {
                let range = self.pattern.indptr[i]..self.pattern.indptr[i + 1];
                *yi = self.pattern.indices[range.clone()]
                    .iter()
                    .zip(&self.values[range])
                    .map(|(&j, &a)| a * xc[j as usize])
                    .sum();
            });
        }
        Ok(())
    }

    /// The transpose, on the transposed pattern (the same `Arc` when the
    /// pattern is symmetric). Its CSR arrays are this matrix's CSC arrays.
    pub fn transpose(&self, pattern_is_symmetric: bool) -> CsrMatrix {
        let n = self.n();
        if pattern_is_symmetric {
            let values = (0..n)
                .into_par_iter()
                .flat_map_iter(|i| {
                    let p = &self.pattern;
                    p.row(i).iter().map(move |&j| {
                        self.values[p.position(j as usize, i).expect("symmetric pattern")]
                    })
                })
                .collect();
            return CsrMatrix {
                pattern: self.pattern.clone(),
                values,
            };
        }
        let mut counts = vec![0usize; n + 1];
        for &j in &self.pattern.indices {
            counts[j as usize + 1] += 1;
        }
        for i in 0..n {
            counts[i + 1] += counts[i];
        }
        let mut fill = counts.clone();
        let mut indices = vec![0u32; self.nnz()];
        let mut values = vec![0.0; self.nnz()];
        for i in 0..n {
            for p in self.pattern.indptr[i]..self.pattern.indptr[i + 1] {
                let j = self.pattern.indices[p] as usize;
                indices[fill[j]] = i as u32;
                values[fill[j]] = self.values[p];
                fill[j] += 1;
            }
        }
        let pattern = Arc::new(SparsityPattern {
            n,
            indptr: counts,
            indices,
        });
        CsrMatrix { pattern, values }
    }

    /// Dense copy, row-major `n x n` (for tests on small matrices).
    pub fn to_dense(&self) -> Vec<f64> {
        let n = self.n();
        let mut d = vec![0.0; n * n];
        for i in 0..n {
            for p in self.pattern.indptr[i]..self.pattern.indptr[i + 1] {
                d[i * n + self.pattern.indices[p] as usize] = self.values[p];
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> CsrMatrix {
        // [[2, 1, 0], [0, 3, 4], [5, 0, 6]]
        let p = SparsityPattern::new(3, vec![0, 2, 4, 6], vec![0, 1, 1, 2, 0, 2]).unwrap();
        CsrMatrix::new(Arc::new(p), vec![2.0, 1.0, 3.0, 4.0, 5.0, 6.0]).unwrap()
    }

    #[test]
    fn product_and_transpose() {
        let a = sample();
        let x = [1.0, 2.0, 3.0, 0.0, 1.0, 0.0];
        let mut y = [0.0; 6];
        a.mul_dense(&x, &mut y, 2).unwrap();
        assert_eq!(y, [4.0, 18.0, 23.0, 1.0, 3.0, 0.0]);
        let t = a.transpose(false);
        assert_eq!(
            t.to_dense(),
            vec![2.0, 0.0, 5.0, 1.0, 3.0, 0.0, 0.0, 4.0, 6.0]
        );
        assert!(a.mul_dense(&x[..5], &mut y, 2).is_err());
    }

    #[test]
    fn bad_patterns_are_rejected() {
        assert!(SparsityPattern::new(2, vec![0, 2, 3], vec![1, 0, 1]).is_err());
        assert!(SparsityPattern::new(2, vec![0, 1, 2], vec![0, 2]).is_err());
        // A row pointer past the entries is an error, not a panic.
        let e = SparsityPattern::new(2, vec![0, 5, 2], vec![0, 1]).unwrap_err();
        assert!(e.message().contains("row 0"), "{}", e.message());
        // The first bad row is named, whichever block finds one first.
        let n = 10_000;
        let mut indices: Vec<u32> = (0..n).flat_map(|_| [0, 1]).collect();
        indices.swap(2 * 9_000, 2 * 9_000 + 1);
        indices.swap(2 * 7_000, 2 * 7_000 + 1);
        let indptr: Vec<usize> = (0..=n).map(|r| 2 * r).collect();
        let e = SparsityPattern::new(n, indptr, indices).unwrap_err();
        assert!(e.message().contains("row 7000"), "{}", e.message());
    }
}
