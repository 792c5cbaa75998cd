//! Degenerate triangles under [`DegeneratePolicy::Fail`]: the first one the
//! sequence flagged is the error.
//!
//! [`DegeneratePolicy::Fail`]: crate::sequence::DegeneratePolicy::Fail

use crate::error::{Error, ErrorKind, Result};
use crate::sequence::MeshSequence;

/// The first zero-area triangle (naming triangle and frame), else the first
/// collapsing one (naming triangle and interval).
pub(super) fn reject_degeneracies(seq: &MeshSequence) -> Result<()> {
    let d = seq.degeneracies();
    if let Some(&(k, f)) = d.zero_area.first() {
        return Err(Error::new(
            ErrorKind::ZeroAreaTriangle,
            format!("triangle {f} has zero area in frame {k} (degenerate policy: fail)"),
        ));
    }
    if let Some(&(k, f)) = d.collapsing.first() {
        return Err(Error::new(
            ErrorKind::CollapsingTriangle,
            format!(
                "triangle {f} collapses between frames {k} and {} (degenerate policy: fail)",
                k + 1
            ),
        ));
    }
    Ok(())
}
