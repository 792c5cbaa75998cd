//! Space-time ARAP sessions through the C entry points on small sequences,
//! with arbitrary options, region of interest, window and key frames (handles
//! or whole frames), then deformations, history and results: every call
//! returns a named status (never an internal error) and every successful
//! deformation gives finite positions and statistics.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use meshseq_capi::arap::*;
use meshseq_capi::sequence::*;
use meshseq_capi::status::*;
use meshseq::BarShape;

#[derive(Arbitrary, Debug)]
enum Key {
    Handles {
        frame: u8,
        handles: Vec<(u8, [i8; 3])>,
    },
    Frame {
        frame: u8,
        scale: i8,
        f32: bool,
    },
}

#[derive(Arbitrary, Debug)]
enum Op {
    Roi(Option<Vec<u8>>),
    Window(u8, u8),
    Key(Key),
    ClearKeys,
    Reset,
    Options {
        kappa_exponent: Option<i8>,
        tolerance_exponent: Option<i8>,
        max_iterations: u8,
        anchor_roi_boundary: u8,
        anchor_window_ends: u8,
        time_mode: u8,
        beta_changes: bool,
    },
    Deform {
        cancel_after: Option<u8>,
    },
}

#[derive(Arbitrary, Debug)]
struct Input {
    mesh: u8,
    beta_exponent: i8,
    max_iterations: u8,
    ops: Vec<Op>,
}

fn mesh(which: u8) -> (usize, usize, Vec<u32>, Vec<f64>) {
    if which % 3 == 0 {
        let tris = vec![0, 1, 2, 0, 3, 1, 1, 3, 2, 0, 2, 3];
        let p0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let k = 2 + which as usize / 3 % 3;
        let pos = (0..k)
            .flat_map(|f| p0.iter().map(move |x| x * (1.0 + 0.2 * f as f64)))
            .collect();
        (4, k, tris, pos)
    } else {
        let bar = BarShape {
            n_around: 3 + (which as usize / 3) % 3,
            n_along: 2 + (which as usize / 9) % 3,
            ..BarShape::default()
        };
        let k = 2 + (which as usize / 27) % 3;
        let s = if which % 3 == 1 {
            bar.bending_sequence(k, 1.0).unwrap()
        } else {
            bar.static_sequence(k).unwrap()
        };
        let tris = s.connectivity().triangles().as_flattened().to_vec();
        (
            s.n_vertices(),
            k,
            tris,
            s.positions().as_flattened().to_vec(),
        )
    }
}

extern "C" fn progress(user: *mut std::ffi::c_void, p: *const meshseq_arap_progress) -> i32 {
    // SAFETY: `user` is the `&mut usize` countdown passed to deform, and
    // `p` points to a live progress struct for the call.
    let (left, p) = unsafe { (&mut *user.cast::<usize>(), &*p) };
    assert!(p.energy.is_finite() && p.objective.is_finite() && p.max_change.is_finite());
    if *left == 0 {
        return 1;
    }
    *left -= 1;
    0
}

fuzz_target!(|input: Input| {
    let (v, k, tris, rest) = mesh(input.mesh);
    let mut seq = std::ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        v,
        tris.len() / 3,
        k,
        tris.as_ptr(),
        rest.as_ptr(),
        std::ptr::null(),
        std::ptr::null(),
        &mut seq,
    );
    assert_eq!(s, MESHSEQ_OK);
    let mut opts = std::mem::MaybeUninit::<meshseq_arap_options>::uninit();
    meshseq_arap_options_default(opts.as_mut_ptr());
    // SAFETY: initialised by meshseq_arap_options_default.
    let mut opts = unsafe { opts.assume_init() };
    opts.beta = 10f64.powi(i32::from(input.beta_exponent % 13));
    opts.max_iterations = u32::from(input.max_iterations % 6);
    let mut session = std::ptr::null_mut();
    let s = meshseq_arap_new(seq, &opts, &mut session);
    meshseq_sequence_free(seq);
    assert_ne!(s, MESHSEQ_ERR_INTERNAL);
    if s != MESHSEQ_OK {
        return;
    }
    let mut out = vec![0.0; k * v * 3];
    for op in input.ops.iter().take(8) {
        let s = match op {
            Op::Roi(None) => meshseq_arap_set_region_of_interest(session, std::ptr::null(), 0),
            Op::Roi(Some(r)) => {
                let r: Vec<u32> = r
                    .iter()
                    .take(64)
                    .map(|&i| u32::from(i) % (v as u32 + 1))
                    .collect();
                meshseq_arap_set_region_of_interest(session, r.as_ptr(), r.len())
            }
            Op::Window(a, b) => {
                meshseq_arap_set_window(session, *a as usize % (k + 1), *b as usize % (k + 1))
            }
            Op::Key(Key::Handles { frame, handles }) => {
                let frame = *frame as usize % (k + 1);
                let ids: Vec<u32> = handles
                    .iter()
                    .take(16)
                    .map(|(i, _)| u32::from(*i) % (v as u32 + 1))
                    .collect();
                let f = frame.min(k - 1);
                let targets: Vec<f64> = handles
                    .iter()
                    .take(16)
                    .flat_map(|(i, d)| {
                        let i = *i as usize % v;
                        (0..3)
                            .map(|c| rest[(f * v + i) * 3 + c] + f64::from(d[c]) / 64.0)
                            .collect::<Vec<_>>()
                    })
                    .collect();
                meshseq_arap_add_key_frame_handles(
                    session,
                    frame,
                    ids.as_ptr(),
                    targets.as_ptr(),
                    ids.len(),
                )
            }
            Op::Key(Key::Frame { frame, scale, f32 }) => {
                let frame = *frame as usize % (k + 1);
                let f = frame.min(k - 1);
                let s = 1.0 + f64::from(*scale) / 256.0;
                let p: Vec<f64> = rest[f * v * 3..(f + 1) * v * 3]
                    .iter()
                    .map(|x| x * s)
                    .collect();
                if *f32 {
                    let p: Vec<f32> = p.iter().map(|&x| x as f32).collect();
                    meshseq_arap_add_key_frame_positions_f32(session, frame, p.as_ptr())
                } else {
                    meshseq_arap_add_key_frame_positions_f64(session, frame, p.as_ptr())
                }
            }
            Op::ClearKeys => meshseq_arap_clear_key_frames(session),
            Op::Reset => meshseq_arap_reset(session),
            Op::Options {
                kappa_exponent,
                tolerance_exponent,
                max_iterations,
                anchor_roi_boundary,
                anchor_window_ends,
                time_mode,
                beta_changes,
            } => {
                let mut o = opts;
                o.kappa = kappa_exponent.map_or(0.0, |e| 10f64.powi(i32::from(e % 20)));
                o.tolerance = tolerance_exponent.map_or(0.0, |e| 10f64.powi(i32::from(e % 20)));
                o.max_iterations = u32::from(max_iterations % 6);
                o.anchor_roi_boundary = u32::from(anchor_roi_boundary % 3);
                o.anchor_window_ends = u32::from(anchor_window_ends % 3);
                o.time_mode = u32::from(time_mode % 3);
                if *beta_changes {
                    o.beta *= 2.0;
                }
                meshseq_arap_set_options(session, &o)
            }
            Op::Deform { cancel_after } => {
                let mut stats = meshseq_arap_stats {
                    struct_size: std::mem::size_of::<meshseq_arap_stats>(),
                    ..Default::default()
                };
                let mut left = cancel_after.map_or(usize::MAX, usize::from);
                let s = meshseq_arap_deform(
                    session,
                    Some(progress),
                    (&raw mut left).cast(),
                    &mut stats,
                );
                if s == MESHSEQ_OK {
                    for x in [
                        stats.energy,
                        stats.objective,
                        stats.constraint_residual,
                        stats.max_time_drift,
                        stats.kappa,
                    ] {
                        assert!(x.is_finite(), "non-finite stats: {stats:?}");
                    }
                    let mut count = 0;
                    let mut e = vec![0.0; 16];
                    assert_eq!(
                        meshseq_arap_history(
                            session,
                            e.as_mut_ptr(),
                            std::ptr::null_mut(),
                            e.len(),
                            &mut count
                        ),
                        MESHSEQ_OK
                    );
                    assert!(e[..count].iter().all(|x| x.is_finite()));
                }
                s
            }
        };
        assert_ne!(s, MESHSEQ_ERR_INTERNAL, "{op:?}");
        assert_eq!(
            meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
            MESHSEQ_OK
        );
        assert!(
            out.iter().all(|x| x.is_finite()),
            "non-finite result after {op:?}"
        );
    }
    meshseq_arap_free(session);
});
