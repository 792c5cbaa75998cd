//! Small vector geometry on `[f64; 3]` points, and the degeneracy tests of
//! SPEC §1 (zero area at a frame, collapse between two frames).

/// A point or vector in R^3.
pub type Vec3 = [f64; 3];

/// `a - b`.
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `s * a`.
#[inline]
pub fn scale(s: f64, a: Vec3) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}

/// `(1 - lambda) a + lambda b`.
#[inline]
pub fn lerp(a: Vec3, b: Vec3, lambda: f64) -> Vec3 {
    [
        a[0] + lambda * (b[0] - a[0]),
        a[1] + lambda * (b[1] - a[1]),
        a[2] + lambda * (b[2] - a[2]),
    ]
}

/// Dot product.
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm (overflow-safe through `hypot`).
#[inline]
pub fn norm(a: Vec3) -> f64 {
    a[0].hypot(a[1]).hypot(a[2])
}

/// Area of the triangle `t`.
#[inline]
pub fn triangle_area(t: [Vec3; 3]) -> f64 {
    0.5 * norm(cross(sub(t[1], t[0]), sub(t[2], t[0])))
}

/// Axis-aligned bounding box `(min, max)` of `points` (`([0;3],[0;3])` if empty).
pub fn bounding_box(points: &[Vec3]) -> (Vec3, Vec3) {
    let Some(&first) = points.first() else {
        return ([0.0; 3], [0.0; 3]);
    };
    points.iter().fold((first, first), |(lo, hi), p| {
        (
            [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
            [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
        )
    })
}

/// Whether `t` has zero area: `|e1 x e2| <= tol * l_max^2`, i.e. its
/// smallest angle is below about `tol` radians.
pub fn is_degenerate(t: [Vec3; 3], tol: f64) -> bool {
    let (e1, e2, e3) = (sub(t[1], t[0]), sub(t[2], t[0]), sub(t[2], t[1]));
    let l2 = dot(e1, e1).max(dot(e2, e2)).max(dot(e3, e3));
    norm(cross(e1, e2)) <= tol * l2
}

/// Whether a triangle moving linearly from `a` to `b` collapses in between:
/// `min_lambda |n(lambda)| <= tol * max(|n(0)|, |n(1)|)` with `n` the
/// (quadratic) cross product of two moving edges (SPEC §1).
///
/// The minimiser is found from the derivative of the quartic `|n|^2`; the
/// norm is then evaluated from the interpolated edges themselves, which stays
/// accurate near a true collapse where the expanded quartic would cancel.
pub fn collapses_between(a: [Vec3; 3], b: [Vec3; 3], tol: f64) -> bool {
    let e1 = sub(a[1], a[0]);
    let e2 = sub(a[2], a[0]);
    let d1 = sub(sub(b[1], b[0]), e1);
    let d2 = sub(sub(b[2], b[0]), e2);
    let n0 = cross(e1, e2);
    let n1 = add(cross(e1, d2), cross(d1, e2));
    let n2 = cross(d1, d2);
    let n_at = |l: f64| norm(cross(add(e1, scale(l, d1)), add(e2, scale(l, d2))));
    let threshold = tol * n_at(0.0).max(n_at(1.0));
    normal_critical_points([n0, n1, n2])
        .into_iter()
        .flatten()
        .any(|l| n_at(l) <= threshold)
}

/// The critical points in `(0, 1)` of `|n(lambda)|^2` for the vector
/// polynomial `n = n[0] + lambda n[1] + lambda^2 n[2]` (at most three: the
/// roots of the cubic `(|n|^2)' / 2`), unordered.
pub(crate) fn normal_critical_points(n: [Vec3; 3]) -> [Option<f64>; 3] {
    let [n0, n1, n2] = n;
    // (|n|^2)'(l) / 2 = c0 + c1 l + c2 l^2 + c3 l^3.
    let c0 = dot(n0, n1);
    let c1 = dot(n1, n1) + 2.0 * dot(n0, n2);
    let c2 = 3.0 * dot(n1, n2);
    let c3 = 2.0 * dot(n2, n2);
    cubic_roots_in_unit_interval([c0, c1, c2, c3])
}

/// Real roots in (0, 1) of `c0 + c1 x + c2 x^2 + c3 x^3`, found by bisection
/// between the critical points of the cubic (robust for any coefficients).
fn cubic_roots_in_unit_interval(c: [f64; 4]) -> [Option<f64>; 3] {
    let p = |x: f64| c[0] + x * (c[1] + x * (c[2] + x * c[3]));
    // Critical points of the cubic: roots of c1 + 2 c2 x + 3 c3 x^2.
    let mut breaks = [0.0, 1.0, 1.0, 1.0];
    let mut nb = 1;
    for r in quadratic_roots(c[1], 2.0 * c[2], 3.0 * c[3])
        .into_iter()
        .flatten()
    {
        if r > 0.0 && r < 1.0 {
            breaks[nb] = r;
            nb += 1;
        }
    }
    breaks[nb] = 1.0;
    breaks[..=nb].sort_by(f64::total_cmp);
    let mut roots = [None; 3];
    for (slot, w) in roots.iter_mut().zip(breaks[..=nb].windows(2)) {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (plo, phi) = (p(lo), p(hi));
        if plo == 0.0 {
            *slot = Some(lo);
            continue;
        }
        if plo.signum() == phi.signum() {
            continue;
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if p(mid).signum() == plo.signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        *slot = Some(0.5 * (lo + hi));
    }
    roots
}

/// Real roots of `a + b x + c x^2` (numerically stable form).
fn quadratic_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 2] {
    if c == 0.0 {
        return [(b != 0.0).then(|| -a / b), None];
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return [None, None];
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return [Some(0.0), None];
    }
    [Some(q / c), Some(a / q)]
}

/// `x * 2^e`, exact unless the result leaves the normal range (`2^e` is
/// applied in two factors, so `e` may reach twice the exponent range).
pub(crate) fn times_power_of_two(x: f64, e: i32) -> f64 {
    let half = e / 2;
    x * 2f64.powi(half) * 2f64.powi(e - half)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collapse_through_a_line_is_found() {
        // The apex passes through the base edge at lambda = 0.5.
        let a = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, 1.0, 0.0]];
        let b = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, -1.0, 0.0]];
        assert!(collapses_between(a, b, 1e-12));
        // Moving the apex sideways keeps the area.
        let c = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.9, 1.0, 0.0]];
        assert!(!collapses_between(a, c, 1e-12));
        // Flipping through 3D space (rotation about the base) never collapses.
        let d = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, 0.0, 1.0]];
        assert!(!collapses_between(a, d, 1e-12));
    }

    #[test]
    fn near_collapse_is_not_a_collapse() {
        let a = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, 1.0, 0.0]];
        let b = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, -1.0, 1e-3]];
        assert!(!collapses_between(a, b, 1e-12));
    }

    #[test]
    fn degenerate_triangles() {
        assert!(is_degenerate(
            [[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            1e-12
        ));
        assert!(!is_degenerate(
            [[0.0; 3], [1.0, 0.0, 0.0], [2.0, 1e-6, 0.0]],
            1e-12
        ));
    }
}
