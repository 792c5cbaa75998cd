//! The default parameters of the ARAP editors (SPEC §6), and the errors
//! that name the penalty weight when it is the cause.

use crate::error::{Error, ErrorKind, Result};

/// Default penalty scale: `kappa = DEFAULT_KAPPA_SCALE x` the mean diagonal
/// entry of `-W+` over the solved unknowns (SPEC §6).
pub const DEFAULT_KAPPA_SCALE: f64 = 1e5;

/// Default tolerance, relative to the rest bounding-box diagonal: iterations
/// stop when no spatial coordinate changed by more than this (SPEC §6).
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1e-3;

/// Default weight `alpha` of SR-ARAP's rotation-smoothness term (relative
/// to the frame's surface area), CGAL's `SRE_ARAP` default.
pub const DEFAULT_SR_ALPHA: f64 = 0.02;

/// Default iteration limit. SPEC §6 leaves it open; the paper's Table 1
/// reports 10–157 iterations to its (absolute) 1e-3 stopping rule, most
/// edits under 40, and 10 iterations for its largest example.
pub const DEFAULT_MAX_ITERATIONS: usize = 50;

/// Default objective tolerance: iterations also stop when the penalised
/// objective decreased over an iteration by less than this fraction of its
/// value (chosen by measurement: docs/BENCHMARKS.md, "Stopping rule").
pub const DEFAULT_OBJECTIVE_TOLERANCE: f64 = 1e-5;

/// Default history of the Anderson acceleration of the local/global
/// iteration (Peng et al. 2018 use 5 and found little gain beyond).
pub const DEFAULT_ANDERSON_HISTORY: usize = 5;

/// Largest Anderson history accepted (each entry holds two copies of the
/// solved unknowns).
pub const MAX_ANDERSON_HISTORY: usize = 64;

/// Errors when the Anderson history is above [`MAX_ANDERSON_HISTORY`].
pub(crate) fn check_anderson(m: usize) -> Result<()> {
    if m > MAX_ANDERSON_HISTORY {
        return Err(Error::invalid_argument(format!(
            "anderson (the acceleration's history) is {m}; expected 0 (off) to \
             {MAX_ANDERSON_HISTORY}"
        )));
    }
    Ok(())
}

/// The default penalty weight from the mean diagonal of `-W+` over `what`;
/// an error naming the cause when it is not finite and `> 0` (the caller did
/// not set kappa, so a message about kappa alone would mislead).
pub(crate) fn default_kappa(mean_diagonal: f64, what: &str) -> Result<f64> {
    let kappa = DEFAULT_KAPPA_SCALE * mean_diagonal;
    if kappa.is_finite() && kappa > 0.0 {
        return Ok(kappa);
    }
    Err(Error::invalid_argument(format!(
        "the default kappa ({DEFAULT_KAPPA_SCALE:e} times the mean diagonal of -W+ over the \
         {what}) is {kappa}: the weights there are {} (degenerate triangles kept by \
         MESHSEQ_DEGENERATE_SKIP / DegeneratePolicy::Skip give infinite cotangents); set \
         kappa explicitly or choose another region",
        if mean_diagonal.is_nan() || mean_diagonal.is_infinite() {
            "not finite"
        } else {
            "all zero"
        }
    )))
}

/// Adds the penalty weight to a factorisation failure: with `A = L + kappa
/// diag(anchors)` the only thing making `A` definite is kappa.
pub(crate) fn name_kappa(e: Error, kappa: f64, default: bool) -> Error {
    if e.kind() != ErrorKind::NotPositiveDefinite {
        return e;
    }
    Error::new(
        e.kind(),
        format!(
            "the ARAP system L + kappa diag(anchors) is not positive definite with kappa = \
             {kappa:e} ({}): kappa is too small against the weights (or a part of the region \
             has no anchor); {}",
            if default { "the default" } else { "as set" },
            e.message()
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_default_kappa_that_is_not_finite_names_the_weights_not_kappa() {
        assert_eq!(
            default_kappa(2.0, "ROI").unwrap(),
            2.0 * DEFAULT_KAPPA_SCALE
        );
        for (mean, cause) in [
            (f64::INFINITY, "not finite"),
            (f64::NAN, "not finite"),
            (0.0, "all zero"),
        ] {
            let e = default_kappa(mean, "ROI x window").unwrap_err();
            assert_eq!(e.kind(), ErrorKind::InvalidArgument);
            let m = e.message();
            assert!(m.contains("the default kappa") && m.contains(cause), "{m}");
            assert!(
                m.contains("DEGENERATE_SKIP") && m.contains("ROI x window"),
                "{m}"
            );
        }
        let pd = Error::new(ErrorKind::NotPositiveDefinite, "pivot");
        let named = name_kappa(pd, 1e-300, false);
        assert!(
            named.message().contains("kappa = 1e-300 (as set)"),
            "{}",
            named.message()
        );
        let other = name_kappa(Error::invalid_argument("x"), 1.0, true);
        assert_eq!(other.message(), "x");
    }
}
