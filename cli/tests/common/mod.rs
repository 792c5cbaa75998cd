//! Shared helpers of the CLI tests: running the binary, locating the shared
//! data (as the library's tests do), small sequences, PNG decoding.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use meshseq::MeshSequence;

/// The folder with the shared mesh sequences: `$MESHSEQ_DATA_DIR`, else
/// `../shared/data` beside the repository. `None` (with a message on stderr)
/// when it is missing outside CI; a panic when it is missing under `CI=true`,
/// so CI can never pass by skipping.
pub fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    if dir.join("elastic-cow").is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!(
            "CI=true but the shared data is missing at {}",
            dir.display()
        );
    }
    eprintln!(
        "skipping: shared data not found at {} (set MESHSEQ_DATA_DIR)",
        dir.display()
    );
    None
}

/// Runs `meshseq args...` with stderr not a terminal (no progress bar).
pub fn meshseq(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshseq"))
        .args(args)
        .output()
        .expect("the meshseq binary runs")
}

/// `meshseq` that must succeed; returns its stdout.
pub fn meshseq_ok(args: &[&str]) -> String {
    let out = meshseq(args);
    assert!(
        out.status.success(),
        "meshseq {args:?} failed ({:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 stdout")
}

/// `path` as `&str` for command lines.
/// Runs `meshseq edit SEQ_DIR --edit EDIT --out OUT extra...` (it must
/// succeed) and returns the report it wrote.
pub fn run_edit(seq_dir: &Path, edit: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["edit", arg(seq_dir), "--edit", arg(edit), "--out", arg(out)];
    args.extend(extra);
    meshseq_ok(&args);
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

pub fn arg(path: &Path) -> &str {
    path.to_str().expect("UTF-8 temp path")
}

/// Writes `seq` as `dir/frame-NNN.obj` with the library's OBJ writer.
pub fn write_sequence(seq: &MeshSequence, dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    for k in 0..seq.n_frames() {
        let text = meshseq::io::obj_text(seq.frame(k), seq.connectivity().triangles());
        std::fs::write(dir.join(format!("frame-{k:03}.obj")), text).unwrap();
    }
}

/// A small bending bar written to `dir` (5 frames, 8 x 6 rings).
pub fn small_bar(dir: &Path) -> MeshSequence {
    let shape = meshseq::BarShape {
        n_around: 8,
        n_along: 6,
        ..Default::default()
    };
    let seq = shape.bending_sequence(5, 1.0).unwrap();
    write_sequence(&seq, dir);
    seq
}

/// Every file below `dir`, relative, sorted.
pub fn files_below(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    out.sort();
    out
}

/// A decoded RGB8 PNG.
pub struct Picture {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

impl Picture {
    pub fn read(path: &Path) -> Picture {
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        Picture {
            width: info.width as usize,
            height: info.height as usize,
            rgb: buf,
        }
    }

    pub fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.width + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// The tiles, found by their background colour: maximal runs of pixel
    /// columns (and rows) that contain it. Returns `(x, width)` runs and
    /// `(y, height)` runs.
    pub fn tile_grid(&self, tile_background: [u8; 3]) -> (Vec<Run>, Vec<Run>) {
        let cols: Vec<bool> = (0..self.width)
            .map(|x| (0..self.height).any(|y| self.pixel(x, y) == tile_background))
            .collect();
        let rows: Vec<bool> = (0..self.height)
            .map(|y| (0..self.width).any(|x| self.pixel(x, y) == tile_background))
            .collect();
        (runs(&cols), runs(&rows))
    }

    /// The pixels of one tile, row-major.
    pub fn tile(&self, (x, w): (usize, usize), (y, h): (usize, usize)) -> Vec<[u8; 3]> {
        (y..y + h)
            .flat_map(|yy| (x..x + w).map(move |xx| (xx, yy)))
            .map(|(xx, yy)| self.pixel(xx, yy))
            .collect()
    }
}

/// `(start, length)` of a run of pixels.
pub type Run = (usize, usize);

fn runs(flags: &[bool]) -> Vec<Run> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &f) in flags.iter().chain([false].iter()).enumerate() {
        match (f, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i - s));
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Tile background and handle colours of the tool's pictures.
pub const TILE_BACKGROUND: [u8; 3] = [232, 235, 240];
pub const HANDLE: [u8; 3] = [220, 40, 30];
