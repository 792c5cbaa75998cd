//! Allocation failure through the C ABI: sizes that pass every size check
//! but cannot be allocated return `MESHSEQ_ERR_OUT_OF_MEMORY` (impossible
//! sizes `MESHSEQ_ERR_SIZE_OVERFLOW`) instead of aborting the host.
//!
//! How the failure is provoked, honestly: the caller's buffers are real
//! (allocated zeroed before the limit, so they are never touched and cost no
//! physical memory), then the process's address space is capped
//! (`RLIMIT_AS`) at its current size plus a headroom smaller than the
//! library's own copy or workspace. Every allocation the library makes past
//! the headroom then fails exactly as it would on a full machine, whatever
//! the kernel's overcommit setting, and without using the memory.
//!
//! The cap is process-wide, so the capped test runs in a process of its own:
//! the test harness runs itself again with only that (ignored) test.

use std::ptr;

use crate::arap::*;
use crate::factor::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;
use meshseq::BarShape;

/// New address space allowed after the cap, bytes. Each failing call below
/// needs several times this; everything else the test does needs far less.
const HEADROOM: u64 = 128 << 20;

fn last_message() -> String {
    // SAFETY: never NULL, valid until the next failing call on this thread.
    unsafe { std::ffi::CStr::from_ptr(crate::meshseq_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

/// The process's current virtual size (VmSize), bytes.
fn vm_size() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmSize:")).unwrap();
    let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kb * 1024
}

fn cap_address_space(bytes: u64) {
    let limit = libc::rlimit {
        rlim_cur: bytes,
        rlim_max: libc::RLIM_INFINITY,
    };
    // SAFETY: setrlimit reads the struct we pass; lowering the soft limit of
    // our own process has no other effect on memory safety.
    let rc = unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) };
    assert_eq!(rc, 0, "setrlimit failed");
}

fn bar_sequence(shape: BarShape, k: usize) -> (*mut meshseq_sequence, usize) {
    let tris: Vec<u32> = shape.triangles().as_flattened().to_vec();
    let rest = shape.rest_positions();
    let v = shape.n_vertices();
    let positions: Vec<f64> = (0..k)
        .flat_map(|_| rest.iter().flatten().copied())
        .collect();
    let mut seq = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        v,
        tris.len() / 3,
        k,
        tris.as_ptr(),
        positions.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut seq,
    );
    assert_eq!(s, MESHSEQ_OK);
    (seq, v * k)
}

fn assert_oom(status: meshseq_status, what: &str) {
    assert_eq!(
        status,
        MESHSEQ_ERR_OUT_OF_MEMORY,
        "{what}: {status} {}",
        last_message()
    );
    assert!(!last_message().is_empty());
}

#[test]
fn allocations_beyond_the_address_space_return_out_of_memory() {
    let name = "tests::oom::in_a_process_with_a_capped_address_space";
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            name,
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .output()
        .expect("the test harness runs itself");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(
        out.status.success() && stdout.contains("1 passed"),
        "{name} in its own process: {}\n{stdout}\n{stderr}",
        out.status
    );
}

#[test]
#[ignore = "caps the address space of its process: run by the test above in a process of its own"]
fn in_a_process_with_a_capped_address_space() {
    // --- Everything the calls need, made before the cap. ---
    let small = BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    };
    let (seq, n) = bar_sequence(small, 4);
    let mut lap = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(seq, ptr::null(), &mut lap),
        MESHSEQ_OK
    );
    let mut sys = meshseq_system::default();
    assert_eq!(meshseq_system_default(&mut sys), MESHSEQ_OK);
    sys.alpha = 1.0;
    // Hold the first ring, so held_rhs has a coupling to apply.
    let free: Vec<u32> = (0..n as u32).filter(|u| *u as usize % 32 >= 6).collect();
    sys.free = free.as_ptr();
    sys.n_free = free.len();
    let mut factor = ptr::null_mut();
    assert_eq!(
        meshseq_factor_new(lap, &sys, ptr::null(), &mut factor),
        MESHSEQ_OK
    );
    let n_free = free.len();
    // Warm the thread pool (its threads' stacks) and the solve path.
    let mut x1 = vec![0.0; n_free];
    assert_eq!(
        meshseq_factor_solve_into(factor, vec![1.0; n_free].as_ptr(), x1.as_mut_ptr(), 1),
        MESHSEQ_OK
    );

    // Right-hand sides of 20M doubles (160 MB each): valid caller buffers.
    let nrhs = (20_000_000 / n_free).max(1);
    let rhs = vec![0.0f64; n_free * nrhs];
    let mut out = vec![0.0f64; n_free * nrhs];
    let x_full = vec![0.0f64; n * nrhs];
    // A sequence input of 8M points (192 MB of positions) for one triangle.
    let (big_v, big_k) = (4_000_000usize, 2usize);
    let big_positions = vec![0.0f64; big_v * big_k * 3];
    let tri = [0u32, 1, 2];
    // A valid sequence of 4M unknowns (32 vertices, 125k frames): its
    // operator's pattern alone is 36 bytes per unknown.
    let (long_seq, _) = bar_sequence(small, 125_000);

    // --- The cap. ---
    cap_address_space(vm_size() + HEADROOM);

    // The sequence's own copy of the positions cannot be made.
    let mut s_out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        big_v,
        1,
        big_k,
        tri.as_ptr(),
        big_positions.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut s_out,
    );
    assert_oom(s, "meshseq_sequence_new_f64");
    assert!(s_out.is_null());

    // A solve's permuted workspace cannot be made; `out` is untouched.
    let s = meshseq_factor_solve_into(factor, rhs.as_ptr(), out.as_mut_ptr(), nrhs);
    assert_oom(s, "meshseq_factor_solve_into");

    // held_rhs's copy of the right-hand side cannot be made.
    let s = meshseq_factor_held_rhs(factor, x_full.as_ptr(), out.as_mut_ptr(), nrhs);
    assert_oom(s, "meshseq_factor_held_rhs");
    assert!(out[..n_free].iter().all(|&x| x == 0.0));

    // The operator of a sequence too long for the memory left.
    let mut l_out = ptr::null_mut();
    let s = meshseq_laplacian_new(long_seq, ptr::null(), &mut l_out);
    assert_oom(s, "meshseq_laplacian_new");
    assert!(l_out.is_null());

    // A session on it builds the same operator for its whole window, at
    // its first deform; a window of 4 frames needs the operator of 5 only.
    let mut a_out = ptr::null_mut();
    let s = meshseq_arap_new(long_seq, ptr::null(), &mut a_out);
    assert_eq!(s, MESHSEQ_OK, "meshseq_arap_new: {}", last_message());
    let held = [0.0f64, 0.0, 0.1];
    let s = meshseq_arap_add_key_frame_handles(a_out, 1, [0u32].as_ptr(), held.as_ptr(), 1);
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    let s = meshseq_arap_deform(a_out, None, ptr::null_mut(), ptr::null_mut());
    assert_oom(s, "meshseq_arap_deform");
    assert_eq!(meshseq_arap_set_window(a_out, 0, 3), MESHSEQ_OK);
    let s = meshseq_arap_deform(a_out, None, ptr::null_mut(), ptr::null_mut());
    assert_eq!(s, MESHSEQ_OK, "a 4-frame window: {}", last_message());
    meshseq_arap_free(a_out);

    // Impossible sizes are refused before any allocation.
    let s = meshseq_factor_solve_into(factor, rhs.as_ptr(), out.as_mut_ptr(), usize::MAX / 2);
    assert_eq!(s, MESHSEQ_ERR_SIZE_OVERFLOW, "{}", last_message());
    let s = meshseq_laplacian_apply(
        lap,
        MESHSEQ_MATRIX_STIFFNESS,
        rhs.as_ptr(),
        out.as_mut_ptr(),
        usize::MAX / 4,
    );
    assert_eq!(s, MESHSEQ_ERR_SIZE_OVERFLOW, "{}", last_message());
    let s = meshseq_sequence_new_f64(
        1 << 33,
        1,
        2,
        tri.as_ptr(),
        big_positions.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut s_out,
    );
    assert_eq!(s, MESHSEQ_ERR_SIZE_OVERFLOW, "{}", last_message());

    // Nothing was poisoned: after an allocation failure every handle works.
    let mut x2 = vec![0.0; n_free];
    assert_eq!(
        meshseq_factor_solve_into(factor, vec![1.0; n_free].as_ptr(), x2.as_mut_ptr(), 1),
        MESHSEQ_OK
    );
    assert!(x1 == x2);
    let mut counts = 0;
    let null = ptr::null_mut();
    assert_eq!(
        meshseq_sequence_counts(long_seq, &mut counts, null, null, null),
        MESHSEQ_OK
    );
    assert_eq!(counts, 32);

    meshseq_sequence_free(long_seq);
    meshseq_factor_free(factor);
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}
