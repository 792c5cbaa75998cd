//! Drives the CMake packaging and the C/C++ test suite from `cargo test`:
//!
//! 1. configures and builds the top-level CMake project with the `cmake`
//!    crate, then installs it into a staging prefix under `CARGO_TARGET_TMPDIR`.
//!    With `MESHSEQ_PREBUILT_LIB_DIR` set (the test command sets it to
//!    `target/release`, after `cargo build --release -p meshseq-capi`) CMake
//!    packages those libraries; otherwise it runs
//!    `cargo build --release --locked -p meshseq-capi` in its own target dir
//!    (`MESHSEQ_CARGO_TARGET_DIR` to choose it);
//! 2. configures and builds `cpp_tests/` against that prefix and runs ctest;
//!    then two more configurations of it in their own build dirs: the C++
//!    side under AddressSanitizer + UBSan (every test), and valgrind memcheck
//!    on short filters (`ctest -L memcheck`);
//! 3. moves the prefix elsewhere (the package must be relocatable) and builds
//!    and runs `examples/quickstart.c` through `find_package(meshseq)` (shared
//!    and static) and through plain `cc $(pkg-config ...)`.
//!
//! The same steps by hand are in `cpp_tests/README.md`.

use std::ffi::OsString;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Runs `cmd`, echoing its output (shown by the harness on failure or with
/// `--nocapture`). Returns stdout, or the failure with the whole output.
fn try_run(cmd: &mut Command, what: &str) -> Result<String, String> {
    println!("$ {cmd:?}");
    let out = cmd
        .output()
        .map_err(|e| format!("{what}: cannot start {cmd:?}: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    print!("{stdout}");
    if !stderr.is_empty() {
        println!("--- stderr ---\n{stderr}");
    }
    if out.status.success() {
        Ok(stdout)
    } else {
        Err(format!(
            "{what} failed ({}):\n{stdout}\n{stderr}",
            out.status
        ))
    }
}

/// [`try_run`] for steps the rest depends on: panics on failure.
fn run(cmd: &mut Command, what: &str) -> String {
    try_run(cmd, what).unwrap_or_else(|e| panic!("{e}"))
}

/// The compiler flags from the environment without `-w` (which would hide
/// the warnings the header tests turn into errors).
fn flags_without_w(var: &str) -> String {
    std::env::var(var)
        .unwrap_or_default()
        .split_whitespace()
        .filter(|f| *f != "-w")
        .collect::<Vec<_>>()
        .join(" ")
}

fn cmake_command() -> Command {
    let mut c = Command::new("cmake");
    c.env("CFLAGS", flags_without_w("CFLAGS"))
        .env("CXXFLAGS", flags_without_w("CXXFLAGS"));
    c
}

/// The host triple, as the `cmake` crate wants one outside build scripts.
fn host_triple() -> String {
    if let Ok(t) = std::env::var("TARGET") {
        return t;
    }
    let out = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .arg("-vV")
        .output()
        .expect("rustc -vV");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: ").map(str::to_owned))
        .expect("host triple in rustc -vV")
}

fn have_cmake() -> bool {
    Command::new("cmake")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

fn data_dir(root: &Path) -> PathBuf {
    std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/data"))
}

fn expected_quickstart_output() -> String {
    format!(
        "meshseq {} (ABI 1)\n\
         counts: V=4 F=4 K=2 E=6\n\
         bounding box: min (0, 0, 0) max (1.5, 1, 1)\n\
         one frame: error 20 (fewer than two frames): K=1: at least 2 frames are needed\n",
        env!("CARGO_PKG_VERSION")
    )
}

fn check_quickstart(exe: &Path, what: &str) -> Result<(), String> {
    let out = try_run(&mut Command::new(exe), what)?;
    if out == expected_quickstart_output() {
        Ok(())
    } else {
        Err(format!(
            "{what}: unexpected output:\n{out}\nexpected:\n{}",
            expected_quickstart_output()
        ))
    }
}

/// Prints how long a step took, as it finishes.
fn timed(what: &str, start: Instant) {
    eprintln!("cpp_suite: {what}: {:.1} s", start.elapsed().as_secs_f64());
}

#[test]
fn cmake_package_cpp_suite_and_examples() {
    if !have_cmake() {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true but cmake is not installed");
        }
        eprintln!("skipping: cmake not found");
        return;
    }
    // The repository root (this file is capi/tests/cpp_suite.rs).
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("capi/ is inside the repository")
        .to_path_buf();
    let work = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cpp_suite");
    let prefix = work.join("prefix");
    let moved = work.join("prefix-moved");
    fs::create_dir_all(&work).unwrap();
    // Failures of independent steps, reported together at the end (a failing
    // C++ test must not hide a broken example consumer).
    let mut failures: Vec<String> = Vec::new();

    // (a) The top-level project: cargo build in CMake, then install.
    let t = Instant::now();
    let triple = host_triple();
    let mut top = cmake::Config::new(&root);
    top.out_dir(work.join("top"))
        .target(&triple)
        .host(&triple)
        .profile("Release")
        .build_target("all")
        .define("CMAKE_INSTALL_PREFIX", &prefix);
    if let Some(dir) = std::env::var_os("MESHSEQ_PREBUILT_LIB_DIR") {
        // The libraries the test command already built (no second cargo build).
        top.define("MESHSEQ_PREBUILT_LIB_DIR", dir);
    } else if let Some(dir) = std::env::var_os("MESHSEQ_CARGO_TARGET_DIR") {
        top.define("MESHSEQ_CARGO_TARGET_DIR", dir);
    }
    let top_dir = top.build();
    timed(
        "top-level configure + build (or staging of the prebuilt libraries)",
        t,
    );
    let t = Instant::now();
    let _ = fs::remove_dir_all(&prefix);
    run(
        cmake_command().arg("--install").arg(top_dir.join("build")),
        "cmake --install",
    );
    timed("install", t);

    // (b) The C/C++ suite against the installed prefix.
    let t = Instant::now();
    let cpp_build = work.join("cpp_tests");
    let mut prefix_path = OsString::from("-DCMAKE_PREFIX_PATH=");
    prefix_path.push(&prefix);
    let mut data = OsString::from("-DMESHSEQ_DATA_DIR=");
    data.push(data_dir(&root));
    run(
        cmake_command()
            .arg("-S")
            .arg(root.join("cpp_tests"))
            .arg("-B")
            .arg(&cpp_build)
            .arg(&prefix_path)
            .arg(&data),
        "configure cpp_tests",
    );
    run(
        cmake_command()
            .arg("--build")
            .arg(&cpp_build)
            .args(["--parallel", "2"]),
        "build cpp_tests",
    );
    timed("cpp_tests configure + build", t);
    let t = Instant::now();
    if let Err(e) = try_run(
        Command::new("ctest")
            .arg("--test-dir")
            .arg(&cpp_build)
            .args(["--output-on-failure", "--parallel", "2"]),
        "ctest (cpp_tests)",
    ) {
        failures.push(e);
    }
    timed("ctest", t);

    // (b2) Extra configurations of the same suite, each in its own build dir:
    // AddressSanitizer + UBSan on the C++ side (every test), then valgrind
    // memcheck on short filters (`ctest -L memcheck`).
    for (dir, option, ctest_args, targets) in [
        (
            "cpp_tests_sanitize",
            "-DMESHSEQ_SANITIZE=ON",
            &["--parallel", "2"][..],
            &[][..],
        ),
        (
            "cpp_tests_memcheck",
            "-DMESHSEQ_MEMCHECK=ON",
            &["-L", "memcheck", "--parallel", "2"][..],
            &["--target", "meshseq_tests", "hostile_c"][..],
        ),
    ] {
        let t = Instant::now();
        let build = work.join(dir);
        // The reference library of the plain build is reused: only the test
        // translation units are compiled again (see cpp_tests/CMakeLists.txt).
        let mut reference = OsString::from("-DMESHSEQ_REF_LIBRARY=");
        reference.push(cpp_build.join("libmeshseq_ref.a"));
        let step = try_run(
            cmake_command()
                .arg("-S")
                .arg(root.join("cpp_tests"))
                .arg("-B")
                .arg(&build)
                .arg(&prefix_path)
                .arg(&data)
                .arg(&reference)
                .arg(option),
            &format!("configure cpp_tests ({option})"),
        )
        .and_then(|_| {
            try_run(
                cmake_command()
                    .arg("--build")
                    .arg(&build)
                    .args(["--parallel", "2"])
                    .args(targets),
                &format!("build cpp_tests ({option})"),
            )
        })
        .and_then(|_| {
            try_run(
                Command::new("ctest")
                    .arg("--test-dir")
                    .arg(&build)
                    .arg("--output-on-failure")
                    .args(ctest_args),
                &format!("ctest ({option})"),
            )
        });
        if let Err(e) = step {
            failures.push(e);
        }
        timed(&format!("cpp_tests {option}: configure + build + ctest"), t);
    }

    // (c) Consumers of a relocated prefix: nothing may point at the old one.
    let t = Instant::now();
    let _ = fs::remove_dir_all(&moved);
    fs::rename(&prefix, &moved).expect("move the prefix");
    let mut moved_path = OsString::from("-DCMAKE_PREFIX_PATH=");
    moved_path.push(&moved);
    let examples_build = work.join("examples");
    // A fresh configure: a cached meshseq_DIR would point at the old prefix.
    let _ = fs::remove_dir_all(&examples_build);
    run(
        cmake_command()
            .arg("-S")
            .arg(root.join("examples"))
            .arg("-B")
            .arg(&examples_build)
            .arg(&moved_path),
        "configure examples",
    );
    run(
        cmake_command()
            .arg("--build")
            .arg(&examples_build)
            .args(["--parallel", "2"]),
        "build examples",
    );
    failures.extend(
        check_quickstart(
            &examples_build.join("quickstart"),
            "quickstart (find_package, shared)",
        )
        .err(),
    );
    failures.extend(
        check_quickstart(
            &examples_build.join("quickstart_static"),
            "quickstart (find_package, static)",
        )
        .err(),
    );
    let pc_exe = work.join("quickstart-pkg-config");
    let _ = fs::remove_file(&pc_exe);
    match try_run(
        Command::new("sh")
            .arg(root.join("examples/build-with-pkg-config.sh"))
            .arg(&moved)
            .arg(&pc_exe),
        "cc $(pkg-config --cflags --libs meshseq)",
    ) {
        Ok(_) => failures.extend(check_quickstart(&pc_exe, "quickstart (pkg-config)").err()),
        Err(e) => failures.push(e),
    }
    timed("examples (CMake shared + static, pkg-config)", t);

    assert!(
        failures.is_empty(),
        "{} step(s) failed:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}
