//! `meshseq laplacian SEQ_DIR|--rest R --cache C --beta B --out FILE.mtx`: the space-time
//! operator in Matrix Market format, and the mass vector beside it.

use std::path::{Path, PathBuf};

use meshseq::{Laplacian, LaplacianOptions, SpatialDual};

use crate::cli::{DualArg, LaplacianArgs, MatrixArg};
use crate::error::CliResult;
use crate::matrix_market::{self, Storage};
use crate::output::StagedOutput;
use crate::sequence_io;
use crate::weighting::describe;

pub fn run(args: &LaplacianArgs) -> CliResult<()> {
    let weighting = args.weighting.weighting()?;
    let degenerate = args.degenerate.policy();
    let (seq, source) = sequence_io::load_input(&args.input, degenerate)?;
    let spatial_dual = match args.dual {
        DualArg::Cotangent => SpatialDual::Cotangent,
        DualArg::Barycentric => SpatialDual::Barycentric,
    };
    let options = LaplacianOptions {
        beta: args.beta,
        spatial_dual,
        weighting,
        degenerate,
        ..LaplacianOptions::default()
    };
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    let lap = Laplacian::new(seq, &options)?;
    // W and L are symmetric: only their lower triangle is written.
    let (matrix, storage, what) = match args.matrix {
        MatrixArg::W => (lap.stiffness(), Storage::LowerSymmetric, "W, the stiffness"),
        MatrixArg::L => (
            lap.symmetric(),
            Storage::LowerSymmetric,
            "L = M^-1/2 W M^-1/2, the symmetric Laplacian",
        ),
        MatrixArg::Lu => (
            lap.unsymmetric(),
            Storage::General,
            "Lu = M^-1 W, the unsymmetrised Laplacian",
        ),
    };
    let comment = format!(
        "meshseq space-time operator: {what}\nsequence {}: V = {v}, K = {k}; beta = {:?}, spatial dual = {:?}, \
         weighting = {}\nrow/column of vertex i at frame k = k*V + i + 1",
        source.path().display(),
        args.beta,
        args.dual,
        describe(&weighting)
    );
    let mass_path = mass_path(&args.out);
    let mut out = StagedOutput::new();
    out.write_with(&args.out, |w| {
        matrix_market::write_coordinate(w, matrix, storage, &comment)
    })?;
    let mass_comment = format!(
        "meshseq space-time mass (diagonal of M), {v} x {k} entries, entry k*V + i + 1\nsequence {}; beta = {:?}, spatial dual = {:?}, weighting = {}",
        source.path().display(),
        args.beta,
        args.dual,
        describe(&weighting)
    );
    out.write_with(&mass_path, |w| {
        matrix_market::write_array(w, lap.mass(), &mass_comment)
    })?;
    out.commit()?;
    say!(
        "wrote {} ({} x {}, {} entries{}) to {}",
        what.split(',').next().unwrap_or(what),
        matrix.n(),
        matrix.n(),
        matrix_market::entry_count(matrix, storage),
        if storage == Storage::LowerSymmetric {
            ", lower triangle"
        } else {
            ""
        },
        args.out.display()
    );
    say!(
        "wrote the mass vector ({} entries) to {}",
        lap.mass().len(),
        mass_path.display()
    );
    Ok(())
}

/// `FILE.mtx` -> `FILE.mass.mtx`; other names get `.mass.mtx` appended.
fn mass_path(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = name.strip_suffix(".mtx").unwrap_or(&name);
    out.with_file_name(format!("{stem}.mass.mtx"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_file_sits_beside() {
        assert_eq!(
            mass_path(Path::new("a/w.mtx")),
            PathBuf::from("a/w.mass.mtx")
        );
        assert_eq!(mass_path(Path::new("w")), PathBuf::from("w.mass.mtx"));
    }
}
