//! Numerical extremes: every case gives finite results or a named error,
//! never NaN or infinity silently.

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::{ErrorKind, MeshSequence};
use meshseq::{Laplacian, LaplacianOptions};

fn all_finite(lap: &Laplacian) -> bool {
    [lap.stiffness(), lap.symmetric(), lap.unsymmetric()]
        .iter()
        .all(|m| m.values().iter().all(|x| x.is_finite()))
        && lap.mass().iter().all(|&m| m.is_finite() && m > 0.0)
}

fn finite_or_named(seq: &Arc<MeshSequence>, beta: f64) -> Result<(), ErrorKind> {
    let opts = LaplacianOptions {
        beta,
        ..LaplacianOptions::default()
    };
    match Laplacian::new(seq.clone(), &opts) {
        Ok(lap) => {
            assert!(
                all_finite(&lap),
                "beta = {beta:e}: non-finite values without an error"
            );
            Ok(())
        }
        Err(e) => {
            assert!(!e.message().is_empty());
            Err(e.kind())
        }
    }
}

#[test]
fn beta_over_the_useful_range_gives_finite_operators() {
    let bar = BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    };
    let moving = Arc::new(bar.bending_sequence(4, 1.0).unwrap());
    let still = Arc::new(bar.static_sequence(4).unwrap());
    for beta in [1e-12, 1e-6, 1.0, 1e6, 1e12] {
        assert_eq!(
            finite_or_named(&moving, beta),
            Ok(()),
            "moving, beta = {beta:e}"
        );
        assert_eq!(
            finite_or_named(&still, beta),
            Ok(()),
            "static, beta = {beta:e}"
        );
    }
}

#[test]
fn beta_beyond_the_representable_range_is_a_named_error() {
    // Found by fuzzing: a subnormal beta made L overflow to infinity.
    let bar = BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    };
    let still = Arc::new(bar.static_sequence(3).unwrap());
    for beta in [2.1219957905e-314, 1e-300, 1e300] {
        match finite_or_named(&still, beta) {
            Ok(()) => {}
            Err(kind) => assert_eq!(kind, ErrorKind::InvalidArgument, "beta = {beta:e}"),
        }
    }
}

// ---------------------------------------------------------------------------
// The factor and ARAP at extreme inputs, and geometric extremes.
// ---------------------------------------------------------------------------

mod common;

use meshseq::geometry::Vec3;
use meshseq::{ArapOptions, ArapSession, KeyFrame};
use meshseq::{DegeneratePolicy, SequenceOptions};
use meshseq::{Diagonal, Factor, FactorOptions, SystemSpec};

fn small_bar() -> BarShape {
    BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    }
}

fn sequence(
    v: usize,
    tris: &[[u32; 3]],
    positions: Vec<Vec3>,
    times: Option<Vec<f64>>,
    skip: bool,
) -> Arc<MeshSequence> {
    let options = SequenceOptions {
        degenerate: if skip {
            DegeneratePolicy::Skip
        } else {
            DegeneratePolicy::Fail
        },
    };
    Arc::new(MeshSequence::new(v, tris.to_vec(), positions, times, options).unwrap())
}

fn laplacian(seq: &Arc<MeshSequence>, beta: f64, skip: bool) -> Laplacian {
    let opts = LaplacianOptions {
        beta,
        degenerate: if skip {
            DegeneratePolicy::Skip
        } else {
            DegeneratePolicy::Fail
        },
        ..LaplacianOptions::default()
    };
    let lap = Laplacian::new(seq.clone(), &opts)
        .unwrap_or_else(|e| panic!("beta = {beta:e}: {e} ({:?})", e.kind()));
    assert!(
        [lap.stiffness(), lap.symmetric(), lap.unsymmetric()]
            .iter()
            .all(|m| m.values().iter().all(|x| x.is_finite()))
            && lap.mass().iter().all(|m| m.is_finite() && *m >= 0.0),
        "beta = {beta:e}: non-finite operator"
    );
    lap
}

fn spec<'a>(lap: &'a Laplacian, alpha: f64, diagonal: Diagonal<'a>) -> SystemSpec<'a> {
    SystemSpec {
        stiffness: lap.stiffness(),
        mass: lap.mass(),
        alpha,
        diagonal,
        free: None,
        n_vertices: Some(lap.sequence().n_vertices()),
    }
}

/// Factorises `alpha M - W` (alpha scaled to the mean diagonal of -W, so the
/// system is well posed at any beta) and checks a solve: finite, and small
/// residual `||A x - b|| / ||b||`.
fn factor_and_solve(lap: &Laplacian, label: &str) {
    let n = lap.n();
    let w = lap.stiffness();
    let diag_w: f64 = (0..n)
        .map(|i| -w.values()[w.pattern().position(i, i).unwrap()])
        .sum::<f64>()
        / n as f64;
    let mean_m = lap.mass().iter().sum::<f64>() / n as f64;
    let alpha = diag_w / mean_m;
    assert!(alpha.is_finite() && alpha > 0.0, "{label}: alpha {alpha}");
    let f = Factor::new(&spec(lap, alpha, Diagonal::None), &FactorOptions::default())
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
    let x = f.solve(&b, 1).unwrap();
    assert!(x.iter().all(|v| v.is_finite()), "{label}: non-finite solve");
    let mut wx = vec![0.0; n];
    w.mul_dense(&x, &mut wx, 1).unwrap();
    let r: f64 = (0..n)
        .map(|i| (alpha * lap.mass()[i] * x[i] - wx[i] - b[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(r <= 1e-6 * nb, "{label}: residual {:e}", r / nb);
}

/// A space-time ARAP edit (all vertices in the ROI, `handles` moved by
/// `shift` in x in the last frame): a finite result that moves the handles,
/// or a named error.
fn arap_edit(
    seq: &Arc<MeshSequence>,
    beta: f64,
    handle: u32,
    shift: f64,
) -> Result<Vec<Vec3>, meshseq::Error> {
    arap_edit_handles(seq, beta, &[handle], shift)
}

fn arap_edit_handles(
    seq: &Arc<MeshSequence>,
    beta: f64,
    handles: &[u32],
    shift: f64,
) -> Result<Vec<Vec3>, meshseq::Error> {
    let options = ArapOptions {
        beta,
        max_iterations: 10,
        ..ArapOptions::default()
    };
    let mut s = ArapSession::new(seq.clone(), options)?;
    let last = seq.n_frames() - 1;
    let targets: Vec<(u32, [f64; 3])> = handles
        .iter()
        .map(|&h| {
            let p = seq.frame(last)[h as usize];
            (h, [p[0] + shift, p[1], p[2]])
        })
        .collect();
    s.set_key_frames(vec![KeyFrame::Handles {
        frame: last,
        handles: targets.clone(),
        method: Default::default(),
    }])?;
    match s.deform(None) {
        Ok(stats) => {
            assert!(stats.energy.iter().all(|e| e.is_finite()));
            let out = s.positions().to_vec();
            assert!(
                out.iter().flatten().all(|x| x.is_finite()),
                "beta = {beta:e}: non-finite ARAP result"
            );
            for (h, t) in &targets {
                let moved = s.frame(last)[*h as usize];
                assert!(
                    (moved[0] - t[0]).abs() < 0.1 * shift.abs(),
                    "handle {h} not moved: {moved:?} vs {t:?}"
                );
            }
            Ok(out)
        }
        Err(e) => {
            assert_ne!(e.kind(), ErrorKind::Internal, "{e}");
            assert!(!e.message().is_empty());
            Err(e)
        }
    }
}

#[test]
fn factor_at_extreme_betas_is_finite() {
    let moving = Arc::new(small_bar().bending_sequence(4, 1.0).unwrap());
    let still = Arc::new(small_bar().static_sequence(4).unwrap());
    for beta in [1e-12, 1e-6, 1e6, 1e12] {
        factor_and_solve(
            &laplacian(&moving, beta, false),
            &format!("moving {beta:e}"),
        );
        factor_and_solve(&laplacian(&still, beta, false), &format!("static {beta:e}"));
    }
}

#[test]
fn arap_at_extreme_betas_is_finite() {
    let moving = Arc::new(small_bar().bending_sequence(3, 1.0).unwrap());
    let still = Arc::new(small_bar().static_sequence(3).unwrap());
    let top = (small_bar().n_vertices() - 1) as u32;
    for beta in [1e-12, 1e-6, 1e6, 1e12] {
        for (name, seq) in [("moving", &moving), ("static", &still)] {
            match arap_edit(seq, beta, top, 0.05) {
                Ok(_) => {}
                // At beta = 1e12 the moving bar's interior frame is held by
                // time couplings 1e-13 below its spatial ones: singular to
                // working precision, and said so, naming the frame.
                Err(e) if beta >= 1e12 => assert_interior_frame_singular(&e),
                Err(e) => panic!("{name}, beta = {beta:e}: {e}"),
            }
        }
    }
}

/// A NotPositiveDefinite error naming frame 1 (the only frame of a 3-frame
/// edit that neither the window ends nor the key frame anchor).
fn assert_interior_frame_singular(e: &meshseq::Error) {
    assert_eq!(e.kind(), ErrorKind::NotPositiveDefinite, "{e}");
    assert!(e.message().contains("(frame 1, vertex "), "{e}");
}

/// A flat strip of `n` quads, 1 wide and `h` high, each split into two
/// triangles whose smallest angle is `atan(h)`; frame k is lifted by
/// `0.1 k` in z and sheared a little, so it moves.
fn sliver_strip(n: usize, angle_deg: f64, k: usize) -> Arc<MeshSequence> {
    let h = angle_deg.to_radians().tan();
    let v = 2 * (n + 1);
    let mut tris = Vec::new();
    for i in 0..n as u32 {
        let (a0, a1, b0, b1) = (i, i + 1, n as u32 + 1 + i, n as u32 + 2 + i);
        tris.push([a0, a1, b0]);
        tris.push([a1, b1, b0]);
    }
    let positions = (0..k)
        .flat_map(|f| {
            let t = f as f64;
            (0..v).map(move |j| {
                let (x, y) = if j <= n {
                    (j as f64, 0.0)
                } else {
                    ((j - n - 1) as f64, h)
                };
                [x + 0.01 * t * y / h.max(1e-300), y, 0.1 * t + 0.01 * x * t]
            })
        })
        .collect();
    sequence(v, &tris, positions, None, false)
}

#[test]
fn slivers_down_to_a_hundredth_of_a_degree_give_finite_results() {
    for angle in [1.0, 0.1, 0.01] {
        let seq = sliver_strip(4, angle, 3);
        for beta in [1e-6, 1.0, 1e6] {
            let lap = laplacian(&seq, beta, false);
            factor_and_solve(&lap, &format!("sliver {angle} deg, beta {beta:e}"));
        }
        // The cotangent of the small angle is large but finite.
        let lap = laplacian(&seq, 1.0, false);
        let max_w = lap
            .stiffness()
            .values()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(
            max_w > 0.4 / angle.to_radians().tan() * 0.1,
            "{angle}: {max_w}"
        );
        let r = arap_edit(&seq, 1.0, 4, 0.1);
        assert!(r.is_ok(), "sliver {angle}: {r:?}");
    }
}

#[test]
fn coordinates_offset_by_a_million_give_the_same_operator() {
    let base = small_bar().bending_sequence(3, 1.0).unwrap();
    let offset: Vec<Vec3> = base
        .positions()
        .iter()
        .map(|p| [p[0] + 1e6, p[1] - 1e6, p[2] + 1e6])
        .collect();
    let tris = base.connectivity().triangles().to_vec();
    let base = Arc::new(base);
    let far = sequence(base.n_vertices(), &tris, offset, None, false);
    let (a, b) = (laplacian(&base, 1.0, false), laplacian(&far, 1.0, false));
    let scale = a
        .stiffness()
        .values()
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.stiffness().values().iter().zip(b.stiffness().values()) {
        assert!((x - y).abs() <= 1e-6 * scale, "{x} vs {y}");
    }
    for (x, y) in a.mass().iter().zip(b.mass()) {
        assert!((x - y).abs() <= 1e-6 * x.abs(), "mass {x} vs {y}");
    }
    factor_and_solve(&b, "offset 1e6");
    let top = (small_bar().n_vertices() - 1) as u32;
    let r = arap_edit(&far, 1.0, top, 0.05);
    assert!(r.is_ok(), "{r:?}");
}

#[test]
fn one_triangle_over_two_frames_works_end_to_end() {
    let tris = [[0, 1, 2]];
    let positions = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 0.5],
        [1.2, 0.0, 0.5],
        [0.0, 0.9, 0.5],
    ];
    let seq = sequence(3, &tris, positions, None, false);
    for beta in [1e-12, 1.0, 1e12] {
        let lap = laplacian(&seq, beta, false);
        assert_eq!(lap.n(), 6);
        factor_and_solve(&lap, &format!("one triangle, beta {beta:e}"));
        // alpha = 0 leaves the constants in the kernel: a named error.
        let err =
            Factor::new(&spec(&lap, 0.0, Diagonal::None), &FactorOptions::default()).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::NotPositiveDefinite, "{err}");
    }
    let r = arap_edit(&seq, 1.0, 1, 0.2);
    assert!(r.is_ok(), "{r:?}");
}

/// Two tetrahedra, one with vertices 0..4 and one with 4..8, over 3 frames.
fn two_tetrahedra() -> Arc<MeshSequence> {
    let t = [[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]];
    let tris: Vec<[u32; 3]> = t
        .iter()
        .copied()
        .chain(t.iter().map(|f| [f[0] + 4, f[1] + 4, f[2] + 4]))
        .collect();
    let tet = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let positions = (0..3)
        .flat_map(|k| {
            let s = 1.0 + 0.1 * k as f64;
            let a = tet.map(|p| [s * p[0], s * p[1], s * p[2]]);
            let b = tet.map(|p| [p[0] + 5.0, p[1], p[2] * s]);
            a.into_iter().chain(b)
        })
        .collect();
    sequence(8, &tris, positions, None, false)
}

#[test]
fn alpha_zero_on_several_components_names_the_unanchored_frame_and_vertex() {
    let seq = two_tetrahedra();
    let lap = laplacian(&seq, 1.0, false);
    // d anchors one unknown of the first component only (frame 1, vertex 2).
    let (idx, w) = ([8 + 2u32], [10.0]);
    let d = Diagonal::Sparse {
        indices: &idx,
        weights: &w,
    };
    let err = Factor::new(&spec(&lap, 0.0, d), &FactorOptions::default()).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::NotPositiveDefinite);
    let msg = err.message();
    let tail = &msg[msg.find("(frame ").expect("names a frame") + 7..];
    let (k, rest) = tail.split_once(", vertex ").expect("and a vertex");
    let (k, i): (usize, usize) = (
        k.parse().unwrap(),
        rest[..rest.find(')').unwrap()].parse().unwrap(),
    );
    assert!(
        k < 3 && (4..8).contains(&i),
        "named frame {k} vertex {i}: {msg}"
    );
    // Anchoring the second component as well makes it definite.
    let (idx, w) = ([8 + 2u32, 5], [10.0, 10.0]);
    let d = Diagonal::Sparse {
        indices: &idx,
        weights: &w,
    };
    let f = Factor::new(&spec(&lap, 0.0, d), &FactorOptions::default()).unwrap();
    let x = f.solve(&vec![1.0; lap.n()], 1).unwrap();
    assert!(x.iter().all(|v| v.is_finite()));
    // Through ARAP: the key frame's static edit needs a handle in each
    // component, else a named error naming the unanchored part...
    let err = arap_edit(&seq, 1.0, 3, 0.1).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Unanchored, "{err}");
    assert!(err.message().contains("vertex 4"), "{err}");
    // ... and with one, a finite edit (the window ends anchor the rest).
    let r = arap_edit_handles(&seq, 1.0, &[3, 7], 0.1);
    assert!(r.is_ok(), "{r:?}");
}

#[test]
fn a_mesh_with_boundary_gives_finite_results() {
    // The strip is all boundary; horse-gallop has two holes (shared data).
    let seq = sliver_strip(6, 30.0, 4);
    assert!(seq.connectivity().n_boundary_edges() > 0);
    let lap = laplacian(&seq, 1.0, false);
    factor_and_solve(&lap, "strip");
    assert!(arap_edit(&seq, 1.0, 3, 0.2).is_ok());
    let Some(horse) = common::load_frames("horse-gallop", 3) else {
        return;
    };
    assert!(horse.connectivity().n_boundary_edges() > 0);
    let lap = laplacian(&horse, 1.0, false);
    factor_and_solve(&lap, "horse-gallop");
}

#[test]
fn huge_and_tiny_time_steps_give_finite_results() {
    let bar = small_bar();
    let tris = bar.triangles();
    let positions: Vec<Vec3> = (0..3)
        .flat_map(|k| bar.bent_positions(0.3 * k as f64))
        .collect();
    for dt in [1e8, 1e-8] {
        let times = Some(vec![0.0, dt, 2.5 * dt]);
        let seq = sequence(bar.n_vertices(), &tris, positions.clone(), times, false);
        for beta in [1e-6, 1.0, 1e6] {
            let lap = laplacian(&seq, beta, false);
            factor_and_solve(&lap, &format!("dt {dt:e}, beta {beta:e}"));
        }
        match arap_edit(&seq, 1.0, (bar.n_vertices() - 1) as u32, 0.05) {
            Ok(_) => {}
            // A huge step decouples the frames below working precision (as beta = 1e12).
            Err(e) if dt > 1.0 => assert_interior_frame_singular(&e),
            Err(e) => panic!("dt {dt:e}: {e}"),
        }
    }
}

#[test]
fn vertices_that_never_move_at_small_beta() {
    // Half the bar moves, the other half (y < 0.5) never does.
    let bar = small_bar();
    let rest = bar.rest_positions();
    let positions: Vec<Vec3> = (0..4)
        .flat_map(|k| {
            let bent = bar.bent_positions(0.4 * k as f64);
            rest.iter()
                .zip(bent)
                .map(|(r, b)| if r[1] < 0.5 { *r } else { b })
                .collect::<Vec<_>>()
        })
        .collect();
    let seq = sequence(bar.n_vertices(), &bar.triangles(), positions, None, true);
    for beta in [1e-12, 1e-6] {
        let lap = laplacian(&seq, beta, true);
        factor_and_solve(&lap, &format!("half static, beta {beta:e}"));
        let r = arap_edit(&seq, beta, (bar.n_vertices() - 1) as u32, 0.05);
        assert!(r.is_ok(), "beta {beta:e}: {r:?}");
    }
}

#[test]
fn a_vertex_whose_triangles_are_all_skipped_has_zero_mass_and_a_named_factor_error() {
    // A square split into two triangles plus vertex 4 on the square's edge
    // 0-1 (its midpoint) with one triangle (0, 4, 1): zero area in every
    // frame, so under Skip vertex 4 gets no weight and no mass.
    let tris = [[0, 1, 2], [0, 2, 3], [0, 4, 1]];
    let square = |z: f64| {
        vec![
            [0.0, 0.0, z],
            [1.0, 0.0, z],
            [1.0, 1.0, z],
            [0.0, 1.0, z],
            [0.5, 0.0, z],
        ]
    };
    let positions: Vec<Vec3> = [0.0, 0.3, 0.7].iter().flat_map(|&z| square(z)).collect();
    let seq = sequence(5, &tris, positions, None, true);
    let lap = laplacian(&seq, 1.0, true);
    let v = 5;
    for k in 0..3 {
        assert_eq!(lap.mass()[k * v + 4], 0.0, "frame {k}");
    }
    // Its rows of L and Delta_u are zero, not NaN.
    let p = lap.pattern();
    for k in 0..3 {
        let r = k * v + 4;
        for q in p.indptr()[r]..p.indptr()[r + 1] {
            assert_eq!(lap.symmetric().values()[q], 0.0);
            assert_eq!(lap.unsymmetric().values()[q], 0.0);
        }
    }
    // The factorisation has nothing to hold vertex 4 with: named error...
    let err = Factor::new(&spec(&lap, 1.0, Diagonal::None), &FactorOptions::default()).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::NotPositiveDefinite);
    assert!(err.message().contains("vertex 4)"), "{}", err.message());
    // ... unless d holds it.
    let d: Vec<f64> = (0..lap.n())
        .map(|u| if u % v == 4 { 1.0 } else { 0.0 })
        .collect();
    let f = Factor::new(
        &spec(&lap, 1.0, Diagonal::Full(&d)),
        &FactorOptions::default(),
    )
    .unwrap();
    assert!(
        f.solve(&vec![1.0; lap.n()], 1)
            .unwrap()
            .iter()
            .all(|x| x.is_finite())
    );
    // ARAP on it: a result or a named error, never NaN.
    let _ = arap_edit(&seq, 1.0, 2, 0.1);
}

/// The moving bar with every coordinate times `s` (and `beta` times `s^2`:
/// the same space-time geometry, every length times `s`).
fn scaled_operator(s: f64, scale_beta: bool) -> meshseq::Result<Laplacian> {
    let clean = small_bar().bending_sequence(3, 0.8).unwrap();
    let p = clean.positions().iter().map(|q| q.map(|x| x * s)).collect();
    let seq = clean.with_positions(p, Default::default())?;
    let opts = LaplacianOptions {
        beta: if scale_beta { s * s } else { 1.0 },
        ..LaplacianOptions::default()
    };
    Laplacian::new(Arc::new(seq), &opts)
}

#[test]
fn models_scaled_by_1e100_and_1e_minus_100_get_the_scaled_operator() {
    let unit = scaled_operator(1.0, true).unwrap();
    // Powers of two: the same operator, every measure scaled exactly (the
    // weights as a length, the mass as a volume).
    for e in [-332, -80, 80, 332] {
        let s = 2f64.powi(e);
        let lap = scaled_operator(s, true).unwrap_or_else(|err| panic!("2^{e}: {err}"));
        let exact_w = unit.stiffness().values().iter().map(|w| w * s);
        assert!(
            lap.stiffness()
                .values()
                .iter()
                .zip(exact_w)
                .all(|(a, b)| *a == b),
            "2^{e}: W is not 2^{e} W"
        );
        assert!(
            lap.mass()
                .iter()
                .zip(unit.mass())
                .all(|(a, b)| *a == b * s * s * s),
            "2^{e}: M is not 2^{} M",
            3 * e
        );
    }
    // Not powers of two: the same up to rounding; with beta left at 1 (time
    // is then negligible or dominant): finite.
    for s in [1e-100, 1e100] {
        let lap = scaled_operator(s, true).unwrap_or_else(|err| panic!("{s:e}: {err}"));
        let worst = lap
            .stiffness()
            .values()
            .iter()
            .zip(unit.stiffness().values())
            .map(|(a, b)| (a / s - b).abs())
            .fold(0.0, f64::max);
        let scale = unit
            .stiffness()
            .values()
            .iter()
            .fold(0.0f64, |m, w| m.max(w.abs()));
        assert!(
            worst <= 1e-12 * scale,
            "{s:e}: W differs by {:e}",
            worst / scale
        );
        let lap = scaled_operator(s, false).unwrap_or_else(|err| panic!("{s:e}, beta 1: {err}"));
        assert!(all_finite(&lap), "{s:e}, beta 1: not finite");
    }
}
