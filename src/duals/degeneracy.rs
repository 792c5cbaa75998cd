//! Degenerate triangles under [`DegeneratePolicy::Fail`]: the first one the
//! sequence flagged is the error.
//!
//! [`DegeneratePolicy::Fail`]: crate::sequence::DegeneratePolicy::Fail

use crate::error::{Error, ErrorKind, Result};
use crate::sequence::MeshSequence;

/// The first zero-area triangle (naming triangle and frame), else the first
/// collapsing one (naming triangle and interval); frames are numbered from
/// `first_frame` (see [`super::DualOptions::first_frame`]).
pub(super) fn reject_degeneracies(seq: &MeshSequence, first_frame: usize) -> Result<()> {
    let d = seq.degeneracies();
    let first = first_frame as u32;
    if let Some(&(k, f)) = d.zero_area.first() {
        let k = k + first;
        return Err(Error::new(
            ErrorKind::ZeroAreaTriangle,
            format!("triangle {f} has zero area in frame {k} (degenerate policy: fail)"),
        ));
    }
    if let Some(&(k, f)) = d.collapsing.first() {
        let k = k + first;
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
