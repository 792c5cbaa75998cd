//! Structure of the operator (SPEC §4, §4.1 items 4–5, §7): pattern and nnz,
//! symmetry, `W 1 = 0`, positive mass, blocks, rigid-motion invariance,
//! thread-count independence, options and degenerate-triangle policies, and
//! the moving-sequence measures against an independent computation.

mod common;
mod operator_support;

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::geometry::{Vec3, add, cross, dot, norm, sub};
use meshseq::{
    DegeneratePolicy, ErrorKind, Laplacian, LaplacianOptions, MeshSequence, Quadrature,
    SequenceOptions, SpatialDual,
};
use operator_support::{Rng, rel_err, with_frames};

fn duals() -> [SpatialDual; 2] {
    [SpatialDual::Cotangent, SpatialDual::Barycentric]
}

fn opts(beta: f64, dual: SpatialDual) -> LaplacianOptions {
    LaplacianOptions {
        beta,
        spatial_dual: dual,
        ..Default::default()
    }
}

/// Shared checks of item 4 (symmetry, W 1 = 0, m > 0) and of the layout.
fn check_structure(lap: &Laplacian, name: &str) {
    let seq = lap.sequence();
    let (v, nf, e) = (
        seq.n_vertices(),
        seq.n_frames(),
        seq.connectivity().n_edges(),
    );
    let n = v * nf;
    let w = lap.stiffness();
    // nnz = VK + 2EK + 2V(K-1), one pattern for W, L and Delta_u.
    assert_eq!(w.nnz(), v * nf + 2 * e * nf + 2 * v * (nf - 1), "{name}");
    assert!(Arc::ptr_eq(w.pattern(), lap.symmetric().pattern()));
    assert!(Arc::ptr_eq(w.pattern(), lap.unsymmetric().pattern()));
    assert!(w.pattern().is_symmetric());
    // Exact symmetry of W and L.
    for m in [w, lap.symmetric()] {
        let t = m.transpose(true);
        assert!(
            m.values()
                .iter()
                .zip(t.values())
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name}: not symmetric"
        );
    }
    // W 1 = 0 to rounding of the row sums.
    let ones = vec![1.0; n];
    let mut y = vec![0.0; n];
    w.mul_dense(&ones, &mut y, 1).unwrap();
    let p = w.pattern();
    for (r, yr) in y.iter().enumerate() {
        let row = &w.values()[p.indptr()[r]..p.indptr()[r + 1]];
        let abs: f64 = row.iter().map(|x| x.abs()).sum();
        assert!(
            yr.abs() <= 4.0 * f64::EPSILON * abs,
            "{name}: (W1)[{r}] = {yr:e} of {abs:e}"
        );
    }
    // m > 0, diagonal of W <= 0; the off-diagonal entries are the weights.
    assert!(
        lap.mass().iter().all(|&m| m > 0.0 && m.is_finite()),
        "{name}: mass"
    );
    let (sw, tw) = (lap.spatial_weights(), lap.temporal_weights());
    assert_eq!(
        (sw.len(), tw.len(), lap.mass().len()),
        (nf * e, (nf - 1) * v, n)
    );
    let edges = seq.connectivity().edges();
    for k in 0..nf {
        let block = lap.spatial_block(k);
        assert_eq!(block.n(), v);
        for (ei, &[i, j]) in edges.iter().enumerate() {
            let (gi, gj) = (k * v + i as usize, k * v + j as usize);
            assert_eq!(w.get(gi, gj), sw[k * e + ei]);
            assert_eq!(
                block.get(i as usize, j as usize),
                lap.symmetric().get(gi, gj)
            );
            let want = sw[k * e + ei] / (lap.mass()[gi].sqrt() * lap.mass()[gj].sqrt());
            assert!((lap.symmetric().get(gi, gj) - want).abs() <= 1e-15 * want.abs());
            let want = sw[k * e + ei] / lap.mass()[gi];
            assert!(
                (lap.unsymmetric().get(gi, gj) - want).abs() <= 2.0 * f64::EPSILON * want.abs()
            );
        }
        for i in 0..v {
            assert_eq!(block.get(i, i), lap.symmetric().get(k * v + i, k * v + i));
        }
        if k + 1 < nf {
            let d = lap.temporal_block(k);
            for i in 0..v {
                let (a, b) = (k * v + i, (k + 1) * v + i);
                assert_eq!(w.get(a, b), tw[k * v + i]);
                let want = tw[k * v + i] / (lap.mass()[a] * lap.mass()[b]).sqrt();
                assert!(
                    (d[i] - want).abs() <= 4.0 * f64::EPSILON * want,
                    "{name}: D"
                );
            }
        }
    }
}

#[test]
fn structure_on_bar_and_shared_data() {
    let bar = Arc::new(BarShape::default().bending_sequence(6, 1.5).unwrap());
    for dual in duals() {
        for beta in [1e-4, 1.0, 1e4] {
            check_structure(
                &Laplacian::new(bar.clone(), &opts(beta, dual)).unwrap(),
                "bar",
            );
        }
    }
    for name in common::SEQUENCES {
        let Some(seq) = common::load(name) else {
            return;
        };
        for dual in duals() {
            let lap = Laplacian::new(seq.clone(), &opts(1.0, dual)).unwrap();
            check_structure(&lap, name);
            let s = lap.quadrature_stats();
            eprintln!(
                "{name} {dual:?}: {} integrations, {} bisected ({:.2}%), max depth {}",
                s.integrations,
                s.bisected,
                100.0 * s.bisected as f64 / s.integrations as f64,
                s.max_depth
            );
        }
    }
}

#[test]
fn pattern_is_reused_across_options() {
    let bar = Arc::new(BarShape::default().bending_sequence(4, 1.0).unwrap());
    let a = Laplacian::new(bar.clone(), &LaplacianOptions::default()).unwrap();
    let b = a
        .with_options(&opts(10.0, SpatialDual::Barycentric))
        .unwrap();
    assert!(Arc::ptr_eq(a.pattern(), b.pattern()));
    let c = Laplacian::new(bar, &opts(10.0, SpatialDual::Barycentric)).unwrap();
    assert_eq!(b.stiffness(), c.stiffness());
    assert_eq!(
        **a.pattern(),
        *meshseq::space_time_pattern(a.sequence().connectivity(), 4, 1).unwrap()
    );
}

fn bits(lap: &Laplacian) -> Vec<u64> {
    [
        lap.stiffness().values(),
        lap.symmetric().values(),
        lap.unsymmetric().values(),
        lap.mass(),
    ]
    .iter()
    .flat_map(|s| s.iter().map(|x| x.to_bits()))
    .collect()
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let mut seqs = vec![(
        "bar",
        Arc::new(BarShape::default().bending_sequence(5, 2.0).unwrap()),
    )];
    if let Some(s) = common::load_frames("samba", 6) {
        seqs.push(("samba", s));
    }
    if let Some(s) = common::load_frames("horse-gallop", 6) {
        seqs.push(("horse-gallop", s));
    }
    for (name, seq) in seqs {
        for dual in duals() {
            let o = opts(0.5, dual);
            let one = in_pool(1, || Laplacian::new(seq.clone(), &o).unwrap());
            let two = in_pool(2, || Laplacian::new(seq.clone(), &o).unwrap());
            let three = in_pool(3, || Laplacian::new(seq.clone(), &o).unwrap());
            assert!(
                bits(&one) == bits(&two) && bits(&one) == bits(&three),
                "{name} {dual:?}"
            );
        }
    }
}

/// A rotation matrix about a random axis.
fn rotation(rng: &mut Rng) -> [Vec3; 3] {
    let a = rng.vec3();
    let axis = {
        let n = norm(a);
        [a[0] / n, a[1] / n, a[2] / n]
    };
    let (s, c) = (2.1f64).sin_cos();
    let [x, y, z] = axis;
    [
        [
            c + x * x * (1.0 - c),
            x * y * (1.0 - c) - z * s,
            x * z * (1.0 - c) + y * s,
        ],
        [
            y * x * (1.0 - c) + z * s,
            c + y * y * (1.0 - c),
            y * z * (1.0 - c) - x * s,
        ],
        [
            z * x * (1.0 - c) - y * s,
            z * y * (1.0 - c) + x * s,
            c + z * z * (1.0 - c),
        ],
    ]
}

#[test]
fn rigid_motion_changes_no_coefficient() {
    // "Beyond rounding" (SPEC measured <= 5e-12): error = max|x - ref| / max|ref|.
    const TOL: f64 = 1e-11;
    let mut rng = Rng::new(7);
    let r = rotation(&mut rng);
    let shift = [3.0, -1.5, 0.25];
    let mut seqs = vec![(
        "bar",
        Arc::new(BarShape::default().bending_sequence(5, 2.0).unwrap()),
    )];
    for name in common::SEQUENCES {
        match common::load(name) {
            Some(s) => seqs.push((name, s)),
            None => break,
        }
    }
    for (name, seq) in seqs {
        let moved: Vec<Vec3> = seq
            .positions()
            .iter()
            .map(|&p| add([dot(r[0], p), dot(r[1], p), dot(r[2], p)], shift))
            .collect();
        let moved = Arc::new(
            seq.with_positions(moved, SequenceOptions::default())
                .unwrap(),
        );
        for dual in duals() {
            let o = opts(1.0, dual);
            let a = Laplacian::new(seq.clone(), &o).unwrap();
            let b = Laplacian::new(moved.clone(), &o).unwrap();
            let errs = [
                rel_err(b.spatial_weights(), a.spatial_weights()),
                rel_err(b.temporal_weights(), a.temporal_weights()),
                rel_err(b.mass(), a.mass()),
                rel_err(b.symmetric().values(), a.symmetric().values()),
            ];
            eprintln!(
                "rigid motion {name} {dual:?}: w {:.1e}, wt {:.1e}, m {:.1e}, L {:.1e}",
                errs[0], errs[1], errs[2], errs[3]
            );
            assert!(errs.iter().all(|&e| e <= TOL), "{name} {dual:?}: {errs:?}");
        }
    }
}

#[test]
fn invalid_options_are_named() {
    let bar = Arc::new(BarShape::default().bending_sequence(3, 1.0).unwrap());
    for beta in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = Laplacian::new(bar.clone(), &opts(beta, SpatialDual::Cotangent)).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains(&format!("{beta}")), "{e}");
    }
    for nodes in [0, 17] {
        let o = LaplacianOptions {
            quadrature: Quadrature::Fixed { nodes },
            ..Default::default()
        };
        let e = Laplacian::new(bar.clone(), &o).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains(&format!("{nodes}")), "{e}");
    }
    let o = LaplacianOptions {
        quadrature: Quadrature::Fixed { nodes: 16 },
        ..Default::default()
    };
    assert!(Laplacian::new(bar, &o).is_ok());
}

fn skip_sequence(positions: Vec<Vec3>, tris: Vec<[u32; 3]>, v: usize) -> Arc<MeshSequence> {
    let o = SequenceOptions {
        degenerate: DegeneratePolicy::Skip,
    };
    Arc::new(MeshSequence::new(v, tris, positions, None, o).unwrap())
}

fn skip_opts() -> LaplacianOptions {
    LaplacianOptions {
        degenerate: DegeneratePolicy::Skip,
        ..Default::default()
    }
}

#[test]
fn zero_area_frame_fails_or_gets_zero_weight() {
    // Quad 0-1-2-3 split along 0-2; at frame 1 vertex 3 lies on the line 0-2.
    let tris = vec![[0, 1, 2], [0, 2, 3]];
    let f0 = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let mut f1 = f0.clone();
    f1[3] = [0.5, 0.5, 0.0];
    let f2 = f0.clone();
    let seq = skip_sequence([f0, f1, f2].concat(), tris, 4);
    assert!(seq.is_zero_area(1, 1));
    let e = Laplacian::new(seq.clone(), &LaplacianOptions::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ZeroAreaTriangle);
    assert!(
        e.message().contains("triangle 1") && e.message().contains("frame 1"),
        "{e}"
    );
    for dual in duals() {
        let lap = Laplacian::new(
            seq.clone(),
            &LaplacianOptions {
                spatial_dual: dual,
                ..skip_opts()
            },
        )
        .unwrap();
        // Vertex 3 belongs only to triangle 1: no mass at frame 1, zero rows in L.
        assert_eq!(lap.mass()[4 + 3], 0.0);
        assert!(
            lap.mass()
                .iter()
                .enumerate()
                .all(|(g, &m)| g == 7 || m > 0.0)
        );
        let conn = seq.connectivity();
        let e23 = conn.edge_index(2, 3).unwrap();
        assert_eq!(lap.spatial_weights()[conn.n_edges() + e23], 0.0);
        assert!(lap.symmetric().values().iter().all(|x| x.is_finite()));
        assert_eq!(lap.symmetric().get(7, 8 + 3), 0.0);
        // Frames 0 and 2 keep the triangle's half intervals that do not touch frame 1.
        assert!(lap.spatial_weights()[e23] > 0.0 || dual == SpatialDual::Cotangent);
        assert!(lap.mass()[3] > 0.0);
    }
}

#[test]
fn collapsing_interval_fails_or_gets_zero_weight() {
    // Triangle 1's apex (vertex 3) passes through the line 0-2 between frames 0 and 1.
    let tris = vec![[0, 1, 2], [0, 2, 3]];
    let f0 = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let mut f1 = f0.clone();
    f1[3] = [1.0, 0.0, 0.0];
    f1[1] = [1.0, -1.0, 0.0];
    let seq = skip_sequence([f0, f1].concat(), tris, 4);
    assert!(seq.is_collapsing(0, 1));
    let e = Laplacian::new(seq.clone(), &LaplacianOptions::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::CollapsingTriangle);
    assert!(
        e.message().contains("triangle 1") && e.message().contains("frames 0 and 1"),
        "{e}"
    );
    let lap = Laplacian::new(seq.clone(), &skip_opts()).unwrap();
    // Vertex 3 is only in triangle 1: no dual at mid-interval, no mass.
    assert_eq!(lap.temporal_weights()[3], 0.0);
    assert_eq!(lap.mass()[3], 0.0);
    assert!(lap.mass()[1] > 0.0 && lap.temporal_weights()[1] > 0.0);
}

#[test]
fn a_near_collapse_converges_and_an_unreachable_tolerance_is_a_named_error_or_zero_weight() {
    // The apex passes within ~1e-11 of the base line at lambda = 1/4: not a
    // collapse by SPEC §1 (ratio 1e-11 > 1e-12). The cotangent spike is
    // narrower than 30 bisections resolve; the integral is taken in the
    // variable centred on the dip.
    let z = 1.2e-10;
    let f0 = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]];
    let f1 = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, -3.0, z]];
    let seq = Arc::new(
        MeshSequence::new(
            3,
            vec![[0, 1, 2]],
            [f0, f1].concat(),
            None,
            SequenceOptions::default(),
        )
        .unwrap(),
    );
    let lap = Laplacian::new(seq.clone(), &LaplacianOptions::default()).unwrap();
    assert!(lap.stiffness().values().iter().all(|x| x.is_finite()));
    // A tolerance below rounding is not reached on either half interval: a
    // named error, or zero weight for the half intervals under `Skip`.
    let unreachable = |degenerate| LaplacianOptions {
        quadrature: Quadrature::Adaptive { tol: 1e-20 },
        degenerate,
        ..Default::default()
    };
    let e = Laplacian::new(seq.clone(), &unreachable(DegeneratePolicy::Fail)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::QuadratureNotConverged);
    assert!(e.message().starts_with("triangle 0, interval 0"), "{e}");
    assert!(e.message().contains("lambda in [0, 0.5]"), "{e}");
    let skipped = Laplacian::new(seq.clone(), &unreachable(DegeneratePolicy::Skip)).unwrap();
    assert!(
        skipped.mass().iter().all(|&m| m == 0.0),
        "{:?}",
        skipped.mass()
    );
    // The fixed-node mode does not notice (it is approximate by design).
    let fixed = LaplacianOptions {
        quadrature: Quadrature::Fixed { nodes: 4 },
        ..Default::default()
    };
    assert!(Laplacian::new(seq, &fixed).is_ok());
}

/// Composite Simpson with `n` panels of `f` on `[a, b]`.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for p in 1..n {
        s += f(a + p as f64 * h) * if p % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// SPEC §3 measures of a moving sequence, computed directly from the
/// definitions: cotangents by the law of cosines and Simpson's rule.
struct Reference {
    mass: Vec<f64>,
    cot_weights: Vec<f64>,
    bary_weights: Vec<f64>,
    temporal_weights: Vec<f64>,
}

fn reference(seq: &MeshSequence, beta: f64) -> Reference {
    let (v, nf) = (seq.n_vertices(), seq.n_frames());
    let conn = seq.connectivity();
    let ne = conn.n_edges();
    let t = seq.times();
    let lerp = |k: usize, i: usize, l: f64| {
        let (a, b) = (seq.frame(k)[i], seq.frame(k + 1)[i]);
        [0, 1, 2].map(|c| (1.0 - l) * a[c] + l * b[c])
    };
    let h = |k: usize, i: usize| {
        (beta * (t[k + 1] - t[k]).powi(2)
            + dot(
                sub(seq.frame(k + 1)[i], seq.frame(k)[i]),
                sub(seq.frame(k + 1)[i], seq.frame(k)[i]),
            ))
        .sqrt()
    };
    let mut r = Reference {
        mass: vec![0.0; v * nf],
        cot_weights: vec![0.0; ne * nf],
        bary_weights: vec![0.0; ne * nf],
        temporal_weights: vec![0.0; v * (nf - 1)],
    };
    let mut dual_t = vec![0.0; v * (nf - 1)];
    for k in 0..nf - 1 {
        for (f, tri) in conn.triangles().iter().enumerate() {
            let tri = tri.map(|x| x as usize);
            let big_h = (h(k, tri[0]) + h(k, tri[1]) + h(k, tri[2])) / 3.0;
            let pts = |l: f64| tri.map(|i| lerp(k, i, l));
            let area = |l: f64| {
                let p = pts(l);
                0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0])))
            };
            for (half, frame, (l0, l1)) in [(0, k, (0.0, 0.5)), (1, k + 1, (0.5, 1.0))] {
                let _ = half;
                let a_int = simpson(area, l0, l1, 2000);
                for &i in &tri {
                    r.mass[frame * v + i] += big_h * a_int / 3.0;
                }
                for c in 0..3 {
                    let e = conn.triangle_edges()[f][c] as usize;
                    let cot = |l: f64| {
                        let p = pts(l);
                        let sq = |x: usize, y: usize| dot(sub(p[x], p[y]), sub(p[x], p[y]));
                        let (opp, s1, s2) = (
                            sq((c + 1) % 3, (c + 2) % 3),
                            sq(c, (c + 1) % 3),
                            sq(c, (c + 2) % 3),
                        );
                        (s1 + s2 - opp) / (4.0 * area(l))
                    };
                    r.cot_weights[frame * ne + e] +=
                        big_h * simpson(|l| cot(l) / 2.0, l0, l1, 2000);
                    let seg = |l: f64| {
                        let p = pts(l);
                        let mid = [0, 1, 2].map(|x| (p[(c + 1) % 3][x] + p[(c + 2) % 3][x]) / 2.0);
                        let g = [0, 1, 2].map(|x| (p[0][x] + p[1][x] + p[2][x]) / 3.0);
                        norm(sub(g, mid))
                    };
                    r.bary_weights[frame * ne + e] += big_h * simpson(seg, l0, l1, 2000);
                }
            }
            for &i in &tri {
                dual_t[k * v + i] += area(0.5) / 3.0;
            }
        }
    }
    for k in 0..nf {
        for (e, &[i, j]) in conn.edges().iter().enumerate() {
            r.bary_weights[k * ne + e] /=
                norm(sub(seq.frame(k)[i as usize], seq.frame(k)[j as usize]));
        }
    }
    for k in 0..nf - 1 {
        for i in 0..v {
            r.temporal_weights[k * v + i] = dual_t[k * v + i] / h(k, i);
        }
    }
    r
}

#[test]
fn moving_measures_match_their_definitions() {
    // A small bar bending and stretching fast, plus a random moving grid.
    let shape = BarShape {
        n_around: 6,
        n_along: 5,
        radius: 0.2,
        length: 1.0,
        ..BarShape::default()
    };
    let bar = shape.bending_sequence(4, 2.5).unwrap();
    let stretched: Vec<Vec3> = bar
        .positions()
        .iter()
        .enumerate()
        .map(|(g, p)| {
            let k = (g / shape.n_vertices()) as f64;
            [p[0] * (1.0 + 0.3 * k), p[1], p[2] + 0.1 * k * p[0]]
        })
        .collect();
    let bar = Arc::new(
        bar.with_positions(stretched, SequenceOptions::default())
            .unwrap(),
    );
    let mut rng = Rng::new(11);
    let n = 4;
    let tris = operator_support::grid_triangles(n);
    let rest: Vec<Vec3> = (0..(n + 1) * (n + 1))
        .map(|g| [(g % (n + 1)) as f64, (g / (n + 1)) as f64, 0.0])
        .collect();
    let frames: Vec<Vec<Vec3>> = (0..3)
        .map(|_| {
            rest.iter()
                .map(|&p| {
                    add(
                        p,
                        [0.25 * rng.signed(), 0.25 * rng.signed(), 0.5 * rng.signed()],
                    )
                })
                .collect()
        })
        .collect();
    let grid_base = MeshSequence::new(
        rest.len(),
        tris,
        [rest.clone(), rest].concat(),
        None,
        SequenceOptions::default(),
    )
    .unwrap();
    let grid = with_frames(&grid_base, &frames, Some(vec![0.0, 0.5, 2.0]));
    for (name, seq) in [("bar", bar), ("grid", grid)] {
        for beta in [0.01, 1.0, 100.0] {
            let r = reference(&seq, beta);
            let cot = Laplacian::new(seq.clone(), &opts(beta, SpatialDual::Cotangent)).unwrap();
            let bary = Laplacian::new(seq.clone(), &opts(beta, SpatialDual::Barycentric)).unwrap();
            let errs = [
                rel_err(cot.mass(), &r.mass),
                rel_err(cot.spatial_weights(), &r.cot_weights),
                rel_err(bary.spatial_weights(), &r.bary_weights),
                rel_err(cot.temporal_weights(), &r.temporal_weights),
                rel_err(bary.mass(), cot.mass()),
            ];
            eprintln!(
                "{name} beta={beta}: m {:.1e}, w cot {:.1e}, w bary {:.1e}, wt {:.1e}",
                errs[0], errs[1], errs[2], errs[3]
            );
            // Simpson with 2000 panels on these smooth integrands is good to ~1e-14.
            assert!(
                errs.iter().all(|&e| e <= 1e-12),
                "{name} beta={beta}: {errs:?}"
            );
        }
    }
}
