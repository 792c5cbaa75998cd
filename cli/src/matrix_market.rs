//! Matrix Market text (NIST's exchange format, read by SciPy, MATLAB, Julia):
//! coordinate format for the sparse operators, array format for the mass.
//!
//! Values are printed with Rust's shortest round-trip formatting (`{:?}`), so
//! they parse back to the same `f64`. Indices are 1-based global `k*V + i + 1`.

use std::io::{self, Write};

use meshseq::CsrMatrix;

/// Which triangle of a matrix goes in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// Every stored entry (`general`).
    General,
    /// Entries with row >= column only (`symmetric`); the matrix must be symmetric.
    LowerSymmetric,
}

/// Number of entries [`write_coordinate`] writes.
pub fn entry_count(m: &CsrMatrix, storage: Storage) -> usize {
    match storage {
        Storage::General => m.nnz(),
        Storage::LowerSymmetric => rows(m).filter(|&(r, c, _)| c <= r).count(),
    }
}

/// Writes `m` in coordinate format, every structurally stored entry
/// (explicit zeros included, so the file shows the operator's fixed pattern).
pub fn write_coordinate(
    w: &mut dyn Write,
    m: &CsrMatrix,
    storage: Storage,
    comment: &str,
) -> io::Result<()> {
    let symmetry = match storage {
        Storage::General => "general",
        Storage::LowerSymmetric => "symmetric",
    };
    writeln!(w, "%%MatrixMarket matrix coordinate real {symmetry}")?;
    write_comment(w, comment)?;
    writeln!(w, "{} {} {}", m.n(), m.n(), entry_count(m, storage))?;
    for (r, c, v) in rows(m) {
        if storage == Storage::General || c <= r {
            writeln!(w, "{} {} {v:?}", r + 1, c + 1)?;
        }
    }
    Ok(())
}

/// Writes `values` as an `n x 1` dense array.
pub fn write_array(w: &mut dyn Write, values: &[f64], comment: &str) -> io::Result<()> {
    writeln!(w, "%%MatrixMarket matrix array real general")?;
    write_comment(w, comment)?;
    writeln!(w, "{} 1", values.len())?;
    for v in values {
        writeln!(w, "{v:?}")?;
    }
    Ok(())
}

/// Writes a dense `rows x cols` matrix (`values` column-major, as the
/// format stores it).
pub fn write_dense(
    w: &mut dyn Write,
    rows: usize,
    cols: usize,
    values: &[f64],
    comment: &str,
) -> io::Result<()> {
    writeln!(w, "%%MatrixMarket matrix array real general")?;
    write_comment(w, comment)?;
    writeln!(w, "{rows} {cols}")?;
    for v in &values[..rows * cols] {
        writeln!(w, "{v:?}")?;
    }
    Ok(())
}

fn write_comment(w: &mut dyn Write, comment: &str) -> io::Result<()> {
    for line in comment.lines() {
        writeln!(w, "% {line}")?;
    }
    Ok(())
}

/// `(row, column, value)` of every stored entry, row by row.
fn rows(m: &CsrMatrix) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
    let p = m.pattern();
    let (indptr, indices, values) = (p.indptr(), p.indices(), m.values());
    (0..m.n()).flat_map(move |r| {
        (indptr[r]..indptr[r + 1]).map(move |e| (r, indices[e] as usize, values[e]))
    })
}
