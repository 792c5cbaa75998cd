//! Gives the shared library its SONAME (libmeshseq.so.<ABI version>), so that
//! installed copies are versioned like any system library.
fn main() {
    let target_os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target_os == "linux" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libmeshseq.so.1");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
