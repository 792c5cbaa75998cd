//! Gauss–Legendre quadrature and the adaptive rule of SPEC §3.4 for the time
//! integrals of areas, cotangents and dual lengths.
//!
//! The adaptive rule integrates several components at once over one set of
//! nodes, but decides acceptance per component: a component leaves the
//! recursion at the first piece where its own criterion holds. The result of
//! each component is therefore exactly what a separate one-component run of
//! the rule would give (same pieces, same summation order).

use std::sync::OnceLock;

use crate::error::{Error, ErrorKind, Result};

/// Largest node count of a tabulated Gauss–Legendre rule.
pub const MAX_NODES: usize = 16;

/// Deepest bisection level of the adaptive rule (the starting interval is level 0).
pub const MAX_DEPTH: u32 = 30;

/// How the time integrals over each half interval are computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quadrature {
    /// The adaptive Gauss–Legendre rule of SPEC §3.4 rev 3 (default, `tol = 1e-10`):
    /// a piece `[a,b]` is accepted when
    /// `|Q8 - Q4| <= tol * max((b-a)/(1/2) * S, E[a,b])`.
    Adaptive {
        /// Relative tolerance `tol > 0`.
        tol: f64,
    },
    /// `nodes`-point Gauss–Legendre on each half interval (`1..=16`);
    /// approximate where a triangle nearly collapses.
    Fixed {
        /// Number of nodes per half interval.
        nodes: usize,
    },
}

impl Default for Quadrature {
    fn default() -> Self {
        Quadrature::Adaptive {
            tol: Quadrature::DEFAULT_TOLERANCE,
        }
    }
}

impl Quadrature {
    /// Default tolerance of [`Quadrature::Adaptive`].
    pub const DEFAULT_TOLERANCE: f64 = 1e-10;

    /// Checks the parameters: a finite `tol > 0`, or `1 <= nodes <= 16`.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Quadrature::Adaptive { tol } if !(tol.is_finite() && tol > 0.0) => {
                Err(Error::invalid_argument(format!(
                    "quadrature tolerance must be finite and > 0, got {tol}"
                )))
            }
            Quadrature::Fixed { nodes } if !(1..=MAX_NODES).contains(&nodes) => {
                Err(Error::invalid_argument(format!(
                    "fixed quadrature needs 1..={MAX_NODES} nodes, got {nodes}"
                )))
            }
            _ => Ok(()),
        }
    }
}

/// An `n`-point Gauss–Legendre rule on `[-1, 1]`: `nodes()[q]`, `weights()[q]`
/// for `q < n`, nodes increasing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussLegendre {
    n: usize,
    nodes: [f64; MAX_NODES],
    weights: [f64; MAX_NODES],
}

impl GaussLegendre {
    /// The `n` nodes in `(-1, 1)`, increasing.
    #[cfg(test)]
    pub fn nodes(&self) -> &[f64] {
        &self.nodes[..self.n]
    }

    /// The `n` positive weights (summing to 2).
    #[cfg(test)]
    pub fn weights(&self) -> &[f64] {
        &self.weights[..self.n]
    }

    /// `sum_q w_q f(x_q)` for `N` components on `[a, b]`.
    #[inline]
    pub fn integrate<const N: usize>(
        &self,
        f: &impl Fn(f64) -> [f64; N],
        a: f64,
        b: f64,
    ) -> [f64; N] {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let mut sum = [0.0; N];
        for q in 0..self.n {
            let v = f(mid + half * self.nodes[q]);
            for c in 0..N {
                sum[c] += self.weights[q] * v[c];
            }
        }
        sum.map(|s| s * half)
    }

    fn computed(n: usize) -> Self {
        let mut rule = GaussLegendre {
            n,
            nodes: [0.0; MAX_NODES],
            weights: [0.0; MAX_NODES],
        };
        // Positive roots by Newton from the Tricomi estimate; the negative ones mirror
        // them, so the rule is exactly symmetric.
        for i in 0..n.div_ceil(2) {
            let theta = std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5);
            let mut x = theta.cos();
            for _ in 0..100 {
                let (p, dp) = legendre(n, x);
                let step = p / dp;
                x -= step;
                if step.abs() <= 1e-17 {
                    break;
                }
            }
            let (_, dp) = legendre(n, x);
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            let (hi, lo) = (n - 1 - i, i);
            rule.nodes[hi] = x;
            rule.nodes[lo] = -x;
            rule.weights[hi] = w;
            rule.weights[lo] = w;
        }
        if n % 2 == 1 {
            rule.nodes[n / 2] = 0.0;
        }
        rule
    }
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

/// The `n`-point rule, `1 <= n <= 16` (computed once, then shared).
///
/// # Panics
/// If `n` is outside `1..=16`.
pub fn gauss_legendre(n: usize) -> &'static GaussLegendre {
    static RULES: OnceLock<Vec<GaussLegendre>> = OnceLock::new();
    assert!(
        (1..=MAX_NODES).contains(&n),
        "Gauss-Legendre rules have 1..={MAX_NODES} nodes, asked for {n}"
    );
    &RULES.get_or_init(|| (1..=MAX_NODES).map(GaussLegendre::computed).collect())[n - 1]
}

/// One evaluation of `N` integrands: their `value`s and, per component, an
/// `envelope` whose 8-node integral over the whole interval is the scale `S`
/// of the acceptance test, and over a piece its own envelope `E` (SPEC §3.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    /// Integrand values.
    pub value: [f64; N],
    /// Envelope values (for an area: the area itself).
    pub envelope: [f64; N],
}

/// Result of [`adaptive`]: `N` integrals and the deepest level used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integral<const N: usize> {
    /// The integrals.
    pub value: [f64; N],
    /// Deepest bisection level at which a piece was accepted (0: no bisection).
    pub depth: u32,
}

/// An integral that did not converge within [`MAX_DEPTH`] bisections:
/// `component` failed on the piece `[a, b]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotConverged {
    /// Index of the failing component.
    pub component: usize,
    /// Start of the last piece tried.
    pub a: f64,
    /// End of the last piece tried.
    pub b: f64,
}

impl NotConverged {
    /// The library error for it, `what` naming the integral (triangle, interval).
    pub fn into_error(self, what: &str) -> Error {
        Error::new(
            ErrorKind::QuadratureNotConverged,
            format!(
                "{what}: no convergence within {MAX_DEPTH} bisections (component {}, piece [{:e}, {:e}])",
                self.component, self.a, self.b
            ),
        )
    }
}

/// An integrand of `N` components for [`adaptive_integrand`]: values
/// everywhere, envelopes only where the scale `S` is computed.
pub trait Integrand<const N: usize> {
    /// The `N` integrand values at `x`.
    fn value(&self, x: f64) -> [f64; N];
    /// Values and envelopes at `x`.
    fn sample(&self, x: f64) -> Sample<N>;
    /// `sum_q w_q f(x_q)` over `M` points, summed in point order (override to
    /// evaluate the points side by side).
    fn weighted_sum<const M: usize>(&self, xs: &[f64; M], ws: &[f64; M]) -> [f64; N] {
        let mut sum = [0.0; N];
        for (&x, &w) in xs.iter().zip(ws) {
            let v = self.value(x);
            for c in 0..N {
                sum[c] += w * v[c];
            }
        }
        sum
    }
    /// `sum_q w_q envelope(x_q)` over `M` points, in point order (called at
    /// the 8 nodes of a piece, only when [`scale_lower_bound`](Self::scale_lower_bound)
    /// does not settle the test there).
    fn envelope_sum<const M: usize>(&self, xs: &[f64; M], ws: &[f64; M]) -> [f64; N] {
        let mut sum = [0.0; N];
        for (&x, &w) in xs.iter().zip(ws) {
            let e = self.sample(x).envelope;
            for c in 0..N {
                sum[c] += w * e[c];
            }
        }
        sum
    }
    /// A lower bound of the 8-node envelope integral of each component on a
    /// piece of width `width` with 8-node values `q8`, from these alone
    /// (`None`: no cheap bound). On the whole interval that integral is the
    /// scale `S`, on a piece its own envelope `E`: when the test already
    /// passes with the bound, the envelopes need not be evaluated (they cost
    /// more than the values).
    fn scale_lower_bound(&self, _q8: &[f64; N], _width: f64) -> Option<[f64; N]> {
        None
    }
}

/// Relative margin on a lower bound of the scale `S`: the bound is trusted only
/// when it stays below `S` evaluated in floating point, which is within a few
/// ulps of the exact `S`.
const BOUND_MARGIN: f64 = 1.0 - 1e-12;

/// The `M`-point rule mapped to `[a, b]`: nodes and weights.
#[inline]
fn mapped<const M: usize>(a: f64, b: f64) -> ([f64; M], [f64; M]) {
    let g = gauss_legendre(M);
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    (
        std::array::from_fn(|q| mid + half * g.nodes[q]),
        std::array::from_fn(|q| half * g.weights[q]),
    )
}

/// `sum_q w_q f(x_q)` of the `M`-point rule on `[a, b]`.
#[inline]
fn rule<const M: usize, const N: usize>(f: &impl Integrand<N>, a: f64, b: f64) -> [f64; N] {
    let (x, w) = mapped::<M>(a, b);
    f.weighted_sum(&x, &w)
}

/// A closure returning [`Sample`]s as an [`Integrand`].
#[cfg(test)]
struct SampleFn<'a, F>(&'a F);

#[cfg(test)]
impl<F: Fn(f64) -> Sample<N>, const N: usize> Integrand<N> for SampleFn<'_, F> {
    fn value(&self, x: f64) -> [f64; N] {
        (self.0)(x).value
    }
    fn sample(&self, x: f64) -> Sample<N> {
        (self.0)(x)
    }
}

/// Adaptive Gauss–Legendre of SPEC §3.4 on `[a, b]` for `N` components at once,
/// `f` giving values and envelopes together (see [`adaptive_integrand`]).
#[cfg(test)]
pub fn adaptive<const N: usize>(
    f: &impl Fn(f64) -> Sample<N>,
    a: f64,
    b: f64,
    tol: f64,
) -> Result<Integral<N>, NotConverged> {
    adaptive_integrand(&SampleFn(f), a, b, tol)
}

/// Adaptive Gauss–Legendre of SPEC §3.4 on `[a, b]` for `N` components at once.
///
/// Scale `S[c]` = 8-node integral of `envelope[c]` over `[a, b]`, `E[c]` the
/// same over the piece. A piece `[x, y]` is accepted for component `c` when
/// `|Q8[c] - Q4[c]| <= tol * max((y - x)/(b - a) * S[c], E[c])` (rev 3; with
/// `b - a = 1/2`, the SPEC's `(y-x)/(1/2)`), contributing `Q8[c]`; otherwise it
/// is bisected, at most down to level [`MAX_DEPTH`]. On the whole interval
/// `E = S`; on a piece, `E` is evaluated only when neither the width share of
/// `S` nor the cheap lower bound of `E` ([`Integrand::scale_lower_bound`])
/// settles the test, which does not change the result: the bound is below `E`.
pub fn adaptive_integrand<const N: usize>(
    f: &impl Integrand<N>,
    a: f64,
    b: f64,
    tol: f64,
) -> Result<Integral<N>, NotConverged> {
    let (x8, w8) = mapped::<8>(a, b);
    let q8 = f.weighted_sum(&x8, &w8);
    let q4 = rule::<4, N>(f, a, b);
    let passes = |c: usize, scale: f64| (q8[c] - q4[c]).abs() <= tol * scale;
    if let Some(low) = f.scale_lower_bound(&q8, b - a) {
        // Every component passes with a scale below the true one: it passes
        // with the true scale too, and the result is this Q8.
        if (0..N).all(|c| passes(c, BOUND_MARGIN * low[c])) {
            return Ok(Integral {
                value: q8,
                depth: 0,
            });
        }
    }
    // The envelope shares the 8 nodes of the first Q8.
    let scale = f.envelope_sum(&x8, &w8).map(f64::abs);
    let mut state = Adaptive {
        f,
        tol,
        // tol * (y-x)/(b-a) * S = (y-x) * bound_per_width
        bound_per_width: scale.map(|s| tol * s / (b - a)),
        sum: [0.0; N],
        depth: 0,
    };
    let all = (1u32 << N) - 1;
    state.accept_or_split(a, b, 0, all, q4, q8)?;
    Ok(Integral {
        value: state.sum,
        depth: state.depth,
    })
}

struct Adaptive<'a, F, const N: usize> {
    f: &'a F,
    tol: f64,
    bound_per_width: [f64; N],
    sum: [f64; N],
    depth: u32,
}

impl<F: Integrand<N>, const N: usize> Adaptive<'_, F, N> {
    /// Adds an accepted piece's `q8` of component `c`.
    #[inline]
    fn accept(&mut self, c: usize, q8: f64, level: u32) {
        self.sum[c] += q8;
        self.depth = self.depth.max(level);
    }

    /// Accepts the components of `active` (bit mask) that pass on `[a, b]`,
    /// recursing left then right for the others.
    fn accept_or_split(
        &mut self,
        a: f64,
        b: f64,
        level: u32,
        active: u32,
        q4: [f64; N],
        q8: [f64; N],
    ) -> Result<(), NotConverged> {
        // First term of the rule: the piece's width share of S.
        let mut rest = 0u32;
        for c in 0..N {
            if active & (1 << c) == 0 {
                continue;
            }
            if (q8[c] - q4[c]).abs() <= (b - a) * self.bound_per_width[c] {
                self.accept(c, q8[c], level);
            } else {
                rest |= 1 << c;
            }
        }
        // Second term, the piece's own envelope E (at the top level E = S, so
        // the first term has decided): first its cheap lower bound, then E.
        if rest != 0 && level > 0 {
            let tol = self.tol;
            let passes = |c: usize, envelope: f64| (q8[c] - q4[c]).abs() <= tol * envelope;
            if let Some(low) = self.f.scale_lower_bound(&q8, b - a) {
                for c in 0..N {
                    if rest & (1 << c) != 0 && passes(c, BOUND_MARGIN * low[c]) {
                        rest &= !(1 << c);
                        self.accept(c, q8[c], level);
                    }
                }
            }
            if rest != 0 {
                let (x8, w8) = mapped::<8>(a, b);
                let envelope = self.f.envelope_sum(&x8, &w8).map(f64::abs);
                for c in 0..N {
                    if rest & (1 << c) != 0 && passes(c, envelope[c]) {
                        rest &= !(1 << c);
                        self.accept(c, q8[c], level);
                    }
                }
            }
        }
        if rest == 0 {
            return Ok(());
        }
        if level == MAX_DEPTH {
            return Err(NotConverged {
                component: rest.trailing_zeros() as usize,
                a,
                b,
            });
        }
        let m = 0.5 * (a + b);
        for (x, y) in [(a, m), (m, b)] {
            let q4 = rule::<4, N>(self.f, x, y);
            let q8 = rule::<8, N>(self.f, x, y);
            self.accept_or_split(x, y, level + 1, rest, q4, q8)?;
        }
        Ok(())
    }
}

/// `nodes`-point Gauss–Legendre of `f` on `[a, b]` (`1..=16` nodes).
pub fn fixed<const N: usize>(
    f: &impl Fn(f64) -> [f64; N],
    a: f64,
    b: f64,
    nodes: usize,
) -> [f64; N] {
    gauss_legendre(nodes).integrate(f, a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_integrate_polynomials_of_degree_2n_minus_1_exactly() {
        for n in 1..=MAX_NODES {
            let g = gauss_legendre(n);
            assert!(g.nodes().windows(2).all(|w| w[0] < w[1]));
            assert!(g.weights().iter().all(|&w| w > 0.0));
            for deg in 0..2 * n {
                let exact = if deg % 2 == 1 {
                    0.0
                } else {
                    2.0 / (deg as f64 + 1.0)
                };
                let q = g.integrate(&|x: f64| [x.powi(deg as i32)], -1.0, 1.0)[0];
                assert!(
                    (q - exact).abs() < 4e-16 * n as f64,
                    "n={n} deg={deg}: {q} vs {exact}"
                );
            }
            // Degree 2n has the textbook error 2^(2n+1) (n!)^4 / ((2n+1) ((2n)!)^2).
            let deg = 2 * n as i32;
            let q = g.integrate(&|x: f64| [x.powi(deg)], -1.0, 1.0)[0];
            let fact = |m: usize| (1..=m).map(|x| x as f64).product::<f64>();
            let predicted =
                2f64.powi(deg + 1) * fact(n).powi(4) / ((deg as f64 + 1.0) * fact(2 * n).powi(2));
            let error = 2.0 / (deg as f64 + 1.0) - q;
            assert!(
                ((error - predicted) / predicted).abs() < 1e-5,
                "n={n}: {error} vs {predicted}"
            );
        }
        assert!((gauss_legendre(2).nodes()[1] - 1.0 / 3f64.sqrt()).abs() <= f64::EPSILON);
    }

    fn sample1(f: impl Fn(f64) -> f64, env: impl Fn(f64) -> f64) -> impl Fn(f64) -> Sample<1> {
        move |x| Sample {
            value: [f(x)],
            envelope: [env(x)],
        }
    }

    #[test]
    fn adaptive_resolves_a_peak_and_meets_its_criterion() {
        // Lorentzian peak of width 1e-4 at 0.2: int_0^0.5 = (atan((0.5-0.2)/e) + atan(0.2/e))/e.
        let e = 1e-4;
        let f = |x: f64| 1.0 / ((x - 0.2).powi(2) + e * e);
        let exact = ((0.3f64 / e).atan() + (0.2f64 / e).atan()) / e;
        let r = adaptive(&sample1(f, f), 0.0, 0.5, 1e-10).unwrap();
        assert!(r.depth > 5, "the peak needs bisection, depth {}", r.depth);
        assert!(
            ((r.value[0] - exact) / exact).abs() < 1e-9,
            "{} vs {exact}",
            r.value[0]
        );
        // A smooth integrand is accepted at once.
        let r = adaptive(&sample1(|x| x.cos(), |x| x.cos()), 0.0, 0.5, 1e-10).unwrap();
        assert_eq!(r.depth, 0);
        assert!((r.value[0] - 0.5f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn a_spike_far_above_the_scale_converges_to_its_own_envelope() {
        // A Lorentzian of width 1e-8 at 0.2: at the pieces that resolve it the
        // width share of S asks for an absolute accuracy of ~1e-9, below the
        // rounding of Q8 (~1e8 eps = 2e-8); its own envelope E asks for
        // ~1e-10 * 1e8. Rev 3 converges, rev 2 (E left out) would not.
        let e = 1e-8;
        let f = |x: f64| 1.0 / ((x - 0.2).powi(2) + e * e);
        let exact = ((0.3f64 / e).atan() + (0.2f64 / e).atan()) / e;
        let r = adaptive(&sample1(f, f), 0.0, 0.5, 1e-10).unwrap();
        assert!(r.depth > 20 && r.depth < MAX_DEPTH, "depth {}", r.depth);
        assert!(
            ((r.value[0] - exact) / exact).abs() < 1e-9,
            "{} vs {exact}",
            r.value[0]
        );
    }

    #[test]
    fn components_are_independent() {
        let e = 1e-3;
        let peak = move |x: f64| 1.0 / ((x - 0.3).powi(2) + e * e);
        let joint = |x: f64| Sample {
            value: [x.exp(), peak(x)],
            envelope: [x.exp(), peak(x)],
        };
        let both = adaptive(&joint, 0.0, 0.5, 1e-10).unwrap();
        let smooth = adaptive(&sample1(|x| x.exp(), |x| x.exp()), 0.0, 0.5, 1e-10).unwrap();
        let spike = adaptive(&sample1(peak, peak), 0.0, 0.5, 1e-10).unwrap();
        assert_eq!(both.value[0].to_bits(), smooth.value[0].to_bits());
        assert_eq!(both.value[1].to_bits(), spike.value[0].to_bits());
    }

    #[test]
    fn a_singularity_does_not_converge() {
        let f = |x: f64| 1.0 / (x - 0.1).abs().sqrt();
        let err = adaptive(&sample1(f, f), 0.0, 0.5, 1e-10).unwrap_err();
        assert_eq!(err.component, 0);
        // It fails at the deepest level, next to the singularity.
        assert!(
            (err.a - 0.1).abs() < 1e-6 && err.b - err.a < 1e-9,
            "{err:?}"
        );
        let e = err.into_error("triangle 3, interval 0");
        assert_eq!(e.kind(), ErrorKind::QuadratureNotConverged);
        assert!(e.message().starts_with("triangle 3, interval 0"));
    }

    #[test]
    fn options_are_validated() {
        assert!(Quadrature::default().validate().is_ok());
        assert!(Quadrature::Fixed { nodes: 16 }.validate().is_ok());
        for bad in [
            Quadrature::Fixed { nodes: 0 },
            Quadrature::Fixed { nodes: 17 },
            Quadrature::Adaptive { tol: 0.0 },
            Quadrature::Adaptive { tol: f64::NAN },
        ] {
            assert_eq!(
                bad.validate().unwrap_err().kind(),
                ErrorKind::InvalidArgument
            );
        }
    }
}
