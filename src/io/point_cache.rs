//! Point caches: the fixed-topology vertex animation files that DCC hosts
//! exchange, holding `K` frames of `V` single-precision points.
//!
//! * **MDD** (big-endian): `i32 K`, `i32 V`, `K x f32` frame times, then
//!   `K x V x 3 f32` points, frame-major.
//! * **PC2** (little-endian): the 12 bytes `"POINTCACHE2\0"`, `i32` version
//!   (1), `i32 V`, `f32` start frame, `f32` sample rate (frames between
//!   samples), `i32 K`, then `K x V x 3 f32` points, frame-major.
//!
//! A cache holds no faces: a sequence is a rest mesh (an OBJ file, for the
//! triangles) plus a cache of its vertex positions
//! ([`read_cache_sequence`]).

use std::fs;
use std::path::Path;

use crate::error::{Error, ErrorKind, Result, checked_mul};
use crate::geometry::Vec3;
use crate::sequence::{MeshSequence, SequenceOptions};

const PC2_MAGIC: &[u8; 12] = b"POINTCACHE2\0";
const PC2_HEADER: usize = 32;

/// The two point cache formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CacheFormat {
    /// LightWave/NewTek MDD, big-endian.
    Mdd,
    /// Point Cache 2, little-endian.
    Pc2,
}

impl CacheFormat {
    /// The format named by `path`'s extension (`.mdd` or `.pc2`, any case).
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("mdd") => Ok(CacheFormat::Mdd),
            Some("pc2") => Ok(CacheFormat::Pc2),
            _ => Err(Error::invalid_argument(format!(
                "{}: not a point cache (the extension must be .mdd or .pc2)",
                path.display()
            ))),
        }
    }

    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            CacheFormat::Mdd => "mdd",
            CacheFormat::Pc2 => "pc2",
        }
    }
}

/// When the frames of a cache are, as stored in the file.
#[derive(Debug, Clone, PartialEq)]
pub enum CacheTiming {
    /// MDD: one time per frame (`K` values, usually seconds).
    Times(Vec<f32>),
    /// PC2: frame `k` is at `start + k * rate` (in frames).
    Samples {
        /// Time of the first sample, in frames.
        start: f32,
        /// Frames between two samples, > 0.
        rate: f32,
    },
}

/// A point cache: `K` frames of `V` points, frame-major.
#[derive(Debug, Clone, PartialEq)]
pub struct PointCache {
    n_points: usize,
    points: Vec<[f32; 3]>,
    timing: CacheTiming,
}

impl PointCache {
    /// A cache of `points` (`K*V` points, frame-major) with `timing`.
    ///
    /// Fails when `points` is not a whole number of frames of `n_points`,
    /// when an MDD timing has not `K` times, or when a value is not finite
    /// (naming the frame and point).
    pub fn new(n_points: usize, points: Vec<[f32; 3]>, timing: CacheTiming) -> Result<Self> {
        if n_points == 0 || points.len() % n_points != 0 {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!(
                    "{} points is not a whole number of frames of V={n_points}",
                    points.len()
                ),
            ));
        }
        let n_frames = points.len() / n_points;
        match &timing {
            CacheTiming::Times(t) => {
                if t.len() != n_frames {
                    return Err(Error::new(
                        ErrorKind::DimensionMismatch,
                        format!("{} frame times for {n_frames} frames", t.len()),
                    ));
                }
                if let Some(k) = t.iter().position(|x| !x.is_finite()) {
                    return Err(Error::new(
                        ErrorKind::NonFiniteTime,
                        format!("frame {k}: time {} is not finite", t[k]),
                    ));
                }
            }
            CacheTiming::Samples { start, rate } => {
                if !start.is_finite() {
                    return Err(Error::new(
                        ErrorKind::NonFiniteTime,
                        format!("start frame {start} is not finite"),
                    ));
                }
                if !(rate.is_finite() && *rate > 0.0) {
                    return Err(Error::new(
                        ErrorKind::TimesNotIncreasing,
                        format!("sample rate {rate} is not finite and > 0"),
                    ));
                }
            }
        }
        if let Some(j) = points.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
            return Err(Error::new(
                ErrorKind::NonFinitePosition,
                format!(
                    "frame {}, point {}: {:?} is not finite",
                    j / n_points,
                    j % n_points,
                    points[j]
                ),
            ));
        }
        Ok(PointCache {
            n_points,
            points,
            timing,
        })
    }

    /// A cache of `positions` (`K*V` points, frame-major, rounded to the
    /// nearest `f32`) with `timing` (e.g. that of the cache they were read from).
    pub fn from_positions(
        n_points: usize,
        positions: &[Vec3],
        timing: CacheTiming,
    ) -> Result<Self> {
        let points = positions
            .iter()
            .map(|p| p.map(|x| x as f32))
            .collect::<Vec<_>>();
        PointCache::new(n_points, points, timing)
    }

    /// `V`, the points per frame.
    pub fn n_points(&self) -> usize {
        self.n_points
    }

    /// `K`, the frames.
    pub fn n_frames(&self) -> usize {
        self.points.len() / self.n_points
    }

    /// The `K*V` points, frame-major.
    pub fn points(&self) -> &[[f32; 3]] {
        &self.points
    }

    /// The timing as stored.
    pub fn timing(&self) -> &CacheTiming {
        &self.timing
    }

    /// The `K` frame times: MDD's times, or PC2's `start + k * rate` (in `f64`).
    pub fn times(&self) -> Vec<f64> {
        match &self.timing {
            CacheTiming::Times(t) => t.iter().map(|&x| f64::from(x)).collect(),
            CacheTiming::Samples { start, rate } => (0..self.n_frames())
                .map(|k| f64::from(*start) + k as f64 * f64::from(*rate))
                .collect(),
        }
    }

    /// The points as `f64` positions (exact), frame-major.
    pub fn positions(&self) -> Vec<Vec3> {
        self.points.iter().map(|p| p.map(f64::from)).collect()
    }

    /// The file bytes in `format`. Writing PC2 from MDD times needs equally
    /// spaced times (start = first time, rate = the spacing) and writing MDD
    /// from PC2 samples stores `start + k * rate`.
    pub fn to_bytes(&self, format: CacheFormat) -> Result<Vec<u8>> {
        match format {
            CacheFormat::Mdd => self.mdd_bytes(),
            CacheFormat::Pc2 => self.pc2_bytes(),
        }
    }

    fn counts(&self) -> Result<(i32, i32)> {
        let k = i32::try_from(self.n_frames())
            .map_err(|_| Error::new(ErrorKind::SizeOverflow, "K does not fit an i32"))?;
        let v = i32::try_from(self.n_points)
            .map_err(|_| Error::new(ErrorKind::SizeOverflow, "V does not fit an i32"))?;
        Ok((k, v))
    }

    fn mdd_bytes(&self) -> Result<Vec<u8>> {
        let (k, v) = self.counts()?;
        let times: Vec<f32> = match &self.timing {
            CacheTiming::Times(t) => t.clone(),
            CacheTiming::Samples { .. } => self.times().iter().map(|&t| t as f32).collect(),
        };
        let mut out = Vec::with_capacity(8 + 4 * times.len() + 12 * self.points.len());
        out.extend_from_slice(&k.to_be_bytes());
        out.extend_from_slice(&v.to_be_bytes());
        for t in times {
            out.extend_from_slice(&t.to_be_bytes());
        }
        for p in &self.points {
            for x in p {
                out.extend_from_slice(&x.to_be_bytes());
            }
        }
        Ok(out)
    }

    fn pc2_bytes(&self) -> Result<Vec<u8>> {
        let (k, v) = self.counts()?;
        let (start, rate) = match &self.timing {
            CacheTiming::Samples { start, rate } => (*start, *rate),
            CacheTiming::Times(t) => equally_spaced(t)?,
        };
        let mut out = Vec::with_capacity(PC2_HEADER + 12 * self.points.len());
        out.extend_from_slice(PC2_MAGIC);
        out.extend_from_slice(&1i32.to_le_bytes());
        out.extend_from_slice(&v.to_le_bytes());
        out.extend_from_slice(&start.to_le_bytes());
        out.extend_from_slice(&rate.to_le_bytes());
        out.extend_from_slice(&k.to_le_bytes());
        for p in &self.points {
            for x in p {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        Ok(out)
    }
}

/// `(start, rate)` of equally spaced times (relative tolerance 1e-5 of the span).
fn equally_spaced(t: &[f32]) -> Result<(f32, f32)> {
    let (first, last) = match t {
        [] => return Ok((0.0, 1.0)),
        [one] => return Ok((*one, 1.0)),
        [first, .., last] => (*first, *last),
    };
    let rate = (f64::from(last) - f64::from(first)) / (t.len() - 1) as f64;
    let tolerance = 1e-5 * rate.abs().max(f64::from(f32::MIN_POSITIVE));
    for (k, &x) in t.iter().enumerate() {
        let expected = f64::from(first) + k as f64 * rate;
        if (f64::from(x) - expected).abs() > tolerance {
            return Err(Error::invalid_argument(format!(
                "frame {k}: time {x} is not on the even spacing {rate} from {first}; \
                 PC2 stores only a start and a sample rate"
            )));
        }
    }
    Ok((first, rate as f32))
}

fn parse_error(name: &str, message: impl std::fmt::Display) -> Error {
    Error::new(ErrorKind::Parse, format!("{name}: {message}"))
}

/// A count from a header: non-negative.
fn count(value: i32, what: &str, name: &str) -> Result<usize> {
    usize::try_from(value)
        .map_err(|_| parse_error(name, format!("{what} is {value}, must be >= 0")))
}

/// Checks that `bytes` holds exactly `expected` bytes.
fn check_length(bytes: &[u8], expected: usize, what: &str, name: &str) -> Result<()> {
    use std::cmp::Ordering::*;
    match bytes.len().cmp(&expected) {
        Equal => Ok(()),
        Less => Err(parse_error(
            name,
            format!(
                "truncated: {what} need {expected} bytes, the file has {}",
                bytes.len()
            ),
        )),
        Greater => Err(parse_error(
            name,
            format!(
                "{} bytes after the data ({what} need {expected} bytes): wrong counts in the header?",
                bytes.len() - expected
            ),
        )),
    }
}

/// Wraps a [`PointCache::new`] error with the file name.
fn named(e: Error, name: &str) -> Error {
    Error::new(e.kind(), format!("{name}: {}", e.message()))
}

fn f32_triples(data: &[u8], big_endian: bool) -> Vec<[f32; 3]> {
    let read = |b: &[u8]| {
        let b: [u8; 4] = [b[0], b[1], b[2], b[3]];
        if big_endian {
            f32::from_be_bytes(b)
        } else {
            f32::from_le_bytes(b)
        }
    };
    data.chunks_exact(12)
        .map(|c| [read(&c[0..4]), read(&c[4..8]), read(&c[8..12])])
        .collect()
}

fn i32_at(bytes: &[u8], at: usize, big_endian: bool) -> i32 {
    let b = [bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]];
    if big_endian {
        i32::from_be_bytes(b)
    } else {
        i32::from_le_bytes(b)
    }
}

fn f32_at(bytes: &[u8], at: usize, big_endian: bool) -> f32 {
    f32::from_bits(i32_at(bytes, at, big_endian) as u32)
}

/// Parses MDD bytes; `name` (a file name) is used in error messages.
pub fn parse_mdd(bytes: &[u8], name: &str) -> Result<PointCache> {
    if bytes.len() < 8 {
        return Err(parse_error(
            name,
            format!(
                "truncated: the MDD header needs 8 bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    let k = count(i32_at(bytes, 0, true), "the frame count", name)?;
    let v = count(i32_at(bytes, 4, true), "the point count", name)?;
    if v == 0 {
        return Err(parse_error(name, "the point count is 0"));
    }
    let point_bytes = checked_mul(checked_mul(k, v, "K*V")?, 12, "K*V*12")?;
    let expected = 8usize
        .checked_add(4 * k)
        .and_then(|x| x.checked_add(point_bytes))
        .ok_or_else(|| Error::new(ErrorKind::SizeOverflow, format!("{name}: K={k}, V={v}")))?;
    check_length(
        bytes,
        expected,
        &format!("K={k} frames of V={v} points"),
        name,
    )?;
    let times = (0..k).map(|j| f32_at(bytes, 8 + 4 * j, true)).collect();
    let points = f32_triples(&bytes[8 + 4 * k..], true);
    PointCache::new(v, points, CacheTiming::Times(times)).map_err(|e| named(e, name))
}

/// Parses PC2 bytes; `name` (a file name) is used in error messages.
pub fn parse_pc2(bytes: &[u8], name: &str) -> Result<PointCache> {
    if bytes.len() < PC2_HEADER {
        return Err(parse_error(
            name,
            format!(
                "truncated: the PC2 header needs {PC2_HEADER} bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    if &bytes[..12] != PC2_MAGIC {
        return Err(parse_error(
            name,
            "not a PC2 file (it does not start with \"POINTCACHE2\\0\")",
        ));
    }
    let version = i32_at(bytes, 12, false);
    if version != 1 {
        return Err(parse_error(
            name,
            format!("PC2 version {version}; only version 1 is known"),
        ));
    }
    let v = count(i32_at(bytes, 16, false), "the point count", name)?;
    let start = f32_at(bytes, 20, false);
    let rate = f32_at(bytes, 24, false);
    let k = count(i32_at(bytes, 28, false), "the sample count", name)?;
    if v == 0 {
        return Err(parse_error(name, "the point count is 0"));
    }
    let point_bytes = checked_mul(checked_mul(k, v, "K*V")?, 12, "K*V*12")?;
    let expected = PC2_HEADER
        .checked_add(point_bytes)
        .ok_or_else(|| Error::new(ErrorKind::SizeOverflow, format!("{name}: K={k}, V={v}")))?;
    check_length(
        bytes,
        expected,
        &format!("K={k} samples of V={v} points"),
        name,
    )?;
    let points = f32_triples(&bytes[PC2_HEADER..], false);
    PointCache::new(v, points, CacheTiming::Samples { start, rate }).map_err(|e| named(e, name))
}

/// Reads a point cache, its format given by the extension (`.mdd`, `.pc2`).
pub fn read_point_cache(path: &Path) -> Result<(CacheFormat, PointCache)> {
    let format = CacheFormat::from_path(path)?;
    let bytes = fs::read(path).map_err(|e| Error::io(path, e))?;
    let name = path.display().to_string();
    let cache = match format {
        CacheFormat::Mdd => parse_mdd(&bytes, &name)?,
        CacheFormat::Pc2 => parse_pc2(&bytes, &name)?,
    };
    Ok((format, cache))
}

/// Loads a sequence from a rest mesh (`rest_obj`, for the triangles; its
/// positions are not used) and a point cache of its vertices (`.mdd` or
/// `.pc2`), with the cache's frame times. Returns the sequence, the cache's
/// format and its timing (to write an edit back in the same form).
pub fn read_cache_sequence(
    rest_obj: &Path,
    cache_path: &Path,
    options: SequenceOptions,
) -> Result<(MeshSequence, CacheFormat, CacheTiming)> {
    let rest = super::read_obj(rest_obj)?;
    let (format, cache) = read_point_cache(cache_path)?;
    if cache.n_points() != rest.positions.len() {
        return Err(Error::new(
            ErrorKind::DimensionMismatch,
            format!(
                "{}: {} points per frame, but the rest mesh {} has {} vertices",
                cache_path.display(),
                cache.n_points(),
                rest_obj.display(),
                rest.positions.len()
            ),
        ));
    }
    let times = cache.times();
    let seq = MeshSequence::new(
        cache.n_points(),
        rest.triangles,
        cache.positions(),
        Some(times),
        options,
    )
    .map_err(|e| named(e, &cache_path.display().to_string()))?;
    Ok((seq, format, cache.timing.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: usize, v: usize) -> Vec<[f32; 3]> {
        (0..k * v)
            .map(|j| {
                let x = j as f32;
                [x * 0.1, -x / 3.0, 1.0e-30 * (x + 1.0)]
            })
            .collect()
    }

    #[test]
    fn both_formats_round_trip_bit_for_bit() {
        let points = sample(3, 4);
        let mdd = PointCache::new(
            4,
            points.clone(),
            CacheTiming::Times(vec![0.0, 1.0 / 24.0, 0.3]),
        )
        .unwrap();
        let bytes = mdd.to_bytes(CacheFormat::Mdd).unwrap();
        assert_eq!(bytes.len(), 8 + 3 * 4 + 3 * 4 * 12);
        assert_eq!(&bytes[..8], &[0, 0, 0, 3, 0, 0, 0, 4]);
        let back = parse_mdd(&bytes, "a.mdd").unwrap();
        assert_eq!(back, mdd);
        assert_eq!(back.to_bytes(CacheFormat::Mdd).unwrap(), bytes);

        let pc2 = PointCache::new(
            4,
            points,
            CacheTiming::Samples {
                start: 5.0,
                rate: 0.5,
            },
        )
        .unwrap();
        let bytes = pc2.to_bytes(CacheFormat::Pc2).unwrap();
        assert_eq!(&bytes[..12], b"POINTCACHE2\0");
        assert_eq!(&bytes[16..20], &[4, 0, 0, 0]);
        let back = parse_pc2(&bytes, "a.pc2").unwrap();
        assert_eq!(back, pc2);
        assert_eq!(back.times(), vec![5.0, 5.5, 6.0]);
        assert_eq!(back.to_bytes(CacheFormat::Pc2).unwrap(), bytes);
    }

    #[test]
    fn mdd_times_convert_to_pc2_only_when_equally_spaced() {
        let even = PointCache::new(2, sample(3, 2), CacheTiming::Times(vec![1.0, 1.5, 2.0]));
        let bytes = even.unwrap().to_bytes(CacheFormat::Pc2).unwrap();
        assert_eq!(parse_pc2(&bytes, "x").unwrap().times(), vec![1.0, 1.5, 2.0]);
        let uneven = PointCache::new(2, sample(3, 2), CacheTiming::Times(vec![1.0, 1.2, 2.0]));
        let e = uneven.unwrap().to_bytes(CacheFormat::Pc2).unwrap_err();
        assert!(e.message().contains("frame 1"), "{e}");
    }

    #[test]
    fn malformed_files_name_the_problem() {
        let cache = PointCache::new(4, sample(3, 4), CacheTiming::Times(vec![0.0, 1.0, 2.0]));
        let mdd = cache.unwrap().to_bytes(CacheFormat::Mdd).unwrap();
        let e = parse_mdd(&mdd[..mdd.len() - 1], "t.mdd").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parse);
        assert!(e.message().starts_with("t.mdd: truncated"), "{e}");
        let e = parse_mdd(&mdd[..5], "t.mdd").unwrap_err();
        assert!(e.message().contains("header needs 8 bytes"), "{e}");

        let mut wrong = mdd.clone();
        wrong[3] = 2; // K = 2 while the file holds 3 frames
        let e = parse_mdd(&wrong, "t.mdd").unwrap_err();
        assert!(e.message().contains("bytes after the data"), "{e}");
        wrong[0] = 0x80; // K < 0
        let e = parse_mdd(&wrong, "t.mdd").unwrap_err();
        assert!(e.message().contains("frame count is -"), "{e}");

        let mut nan = mdd.clone();
        let at = 8 + 12 + 12 * 6 + 4; // frame 1, point 2, y
        nan[at..at + 4].copy_from_slice(&f32::NAN.to_be_bytes());
        let e = parse_mdd(&nan, "t.mdd").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::NonFinitePosition);
        assert!(e.message().contains("frame 1, point 2"), "{e}");
        let mut nan_time = mdd;
        nan_time[12..16].copy_from_slice(&f32::INFINITY.to_be_bytes());
        let e = parse_mdd(&nan_time, "t.mdd").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::NonFiniteTime);
        assert!(e.message().contains("frame 1"), "{e}");

        let cache = PointCache::new(
            4,
            sample(3, 4),
            CacheTiming::Samples {
                start: 0.0,
                rate: 1.0,
            },
        );
        let pc2 = cache.unwrap().to_bytes(CacheFormat::Pc2).unwrap();
        let e = parse_pc2(&pc2[..40], "t.pc2").unwrap_err();
        assert!(e.message().starts_with("t.pc2: truncated"), "{e}");
        let mut magic = pc2.clone();
        magic[0] = b'X';
        let e = parse_pc2(&magic, "t.pc2").unwrap_err();
        assert!(e.message().contains("POINTCACHE2"), "{e}");
        let mut version = pc2.clone();
        version[12] = 2;
        let e = parse_pc2(&version, "t.pc2").unwrap_err();
        assert!(e.message().contains("version 2"), "{e}");
        let mut samples = pc2.clone();
        samples[28] = 4;
        let e = parse_pc2(&samples, "t.pc2").unwrap_err();
        assert!(e.message().contains("truncated: K=4 samples"), "{e}");
        let mut rate = pc2;
        rate[24..28].copy_from_slice(&0f32.to_le_bytes());
        let e = parse_pc2(&rate, "t.pc2").unwrap_err();
        assert!(e.message().contains("sample rate 0"), "{e}");
    }
}
