//! Sequence construction from arbitrary counts, indices, floats and times,
//! through the same C entry point hosts call. Anything may fail, nothing may
//! crash, and a failure must leave `out` untouched.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use meshseq_capi::sequence::*;
use meshseq_capi::status::*;

#[derive(Arbitrary, Debug)]
struct Input {
    n_vertices: u8,
    n_frames: u8,
    triangles: Vec<[u8; 3]>,
    coords: Vec<i8>,
    times: Option<Vec<i8>>,
    skip_degenerate: bool,
    f32_positions: bool,
}

fuzz_target!(|input: Input| {
    let v = input.n_vertices as usize % 12;
    let k = input.n_frames as usize % 5;
    let tris: Vec<u32> = input
        .triangles
        .iter()
        .take(24)
        .flatten()
        .map(|&i| (i % 16) as u32)
        .collect();
    let f = tris.len() / 3;
    // Small integer coordinates make zero areas, collapses and duplicates likely.
    let n = v * k * 3;
    let coords: Vec<f64> = (0..n)
        .map(|i| {
            let c = input
                .coords
                .get(i % input.coords.len().max(1))
                .copied()
                .unwrap_or(0);
            if c == i8::MIN {
                f64::NAN
            } else {
                f64::from(c) / 8.0
            }
        })
        .collect();
    let times: Option<Vec<f64>> = input
        .times
        .map(|t| (0..k).map(|i| f64::from(*t.get(i).unwrap_or(&0))).collect());
    let mut opts = meshseq_sequence_options {
        struct_size: 0,
        degenerate_policy: 0,
    };
    meshseq_sequence_options_default(&mut opts);
    opts.degenerate_policy = u32::from(input.skip_degenerate);
    let sentinel = 0x8 as *mut meshseq_sequence;
    let mut out = sentinel;
    let tp = times.as_ref().map_or(std::ptr::null(), |t| t.as_ptr());
    let status = if input.f32_positions {
        let c32: Vec<f32> = coords.iter().map(|&x| x as f32).collect();
        meshseq_sequence_new_f32(v, f, k, tris.as_ptr(), c32.as_ptr(), tp, &opts, &mut out)
    } else {
        meshseq_sequence_new_f64(v, f, k, tris.as_ptr(), coords.as_ptr(), tp, &opts, &mut out)
    };
    assert_ne!(status, MESHSEQ_ERR_INTERNAL);
    if status == MESHSEQ_OK {
        let mut e = 0;
        assert_eq!(
            meshseq_sequence_counts(
                out,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                &mut e
            ),
            MESHSEQ_OK
        );
        assert!(e <= 3 * f);
        meshseq_sequence_free(out);
    } else {
        assert_eq!(out, sentinel);
    }
});
