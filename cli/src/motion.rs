//! Per-frame displacement statistics for printing (presentation only: the
//! library has no such summary, and nothing numerical depends on these).

use meshseq::geometry::{Vec3, norm, sub};

/// Displacement between two frames of the same `V` vertices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Displacement {
    /// Mean over vertices of `|b_i - a_i|`.
    pub mean: f64,
    /// Largest `|b_i - a_i|`.
    pub max: f64,
    /// A vertex where the largest is reached (the first such).
    pub argmax: usize,
}

/// Displacement from `a` to `b` (same length, at least one point).
pub fn displacement(a: &[Vec3], b: &[Vec3]) -> Displacement {
    let mut d = Displacement {
        mean: 0.0,
        max: 0.0,
        argmax: 0,
    };
    // Sequential sum: the printed numbers are the same on every run.
    let mut sum = 0.0;
    for (i, (p, q)) in a.iter().zip(b).enumerate() {
        let l = norm(sub(*q, *p));
        sum += l;
        if l > d.max {
            d.max = l;
            d.argmax = i;
        }
    }
    d.mean = sum / a.len().max(1) as f64;
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn displacement_of_a_translation() {
        let a = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
        let b = [[0.0, 3.0, 4.0], [1.0, 0.0, 0.0]];
        let d = displacement(&a, &b);
        assert_eq!(d.mean, 2.5);
        assert_eq!(d.max, 5.0);
        assert_eq!(d.argmax, 0);
    }
}
