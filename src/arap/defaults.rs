//! The default parameters of the ARAP editors (SPEC §6).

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
