//! A small software renderer for contact sheets: orthographic projection
//! along a coordinate axis, fitted to a bounding box; triangles rasterised
//! with edge functions and a z-buffer; two-sided Lambert shading of the flat
//! face normal. Everything is sequential f64 arithmetic, so a picture is the
//! same bytes on every run.

pub mod font;
pub mod sheet;

use meshseq::geometry::{Vec3, cross, dot, norm, sub};

use crate::cli::ViewAxis;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// An RGB8 picture, row-major, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<Rgb>,
}

impl Image {
    /// A picture filled with `background`.
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        Image {
            width,
            height,
            pixels: vec![background; width * height],
        }
    }

    /// Sets a pixel; coordinates outside the picture are ignored.
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// The pixel at `(x, y)` (inside the picture).
    pub fn get(&self, x: usize, y: usize) -> Rgb {
        self.pixels[y * self.width + x]
    }

    /// Fills the rectangle `[x, x+w) x [y, y+h)` (clipped).
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.set(xx, yy, c);
            }
        }
    }

    /// Copies `other` with its top-left corner at `(x, y)`.
    pub fn blit(&mut self, other: &Image, x: usize, y: usize) {
        for r in 0..other.height {
            for c in 0..other.width {
                self.set((x + c) as i64, (y + r) as i64, other.get(c, r));
            }
        }
    }

    /// Draws `text` with the 5x7 font, each font pixel `scale` x `scale`,
    /// its top-left corner at `(x, y)`.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: i64, c: Rgb) {
        let advance = (font::GLYPH_W as i64 + 1) * scale;
        for (n, ch) in text.chars().enumerate() {
            let Some(rows) = font::glyph(ch) else {
                continue;
            };
            let gx = x + n as i64 * advance;
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..font::GLYPH_W {
                    if bits >> (font::GLYPH_W - 1 - col) & 1 == 1 {
                        let (px, py) = (gx + col as i64 * scale, y + r as i64 * scale);
                        self.fill_rect(px, py, scale, scale, c);
                    }
                }
            }
        }
    }

    /// The picture as PNG bytes (RGB8, default compression: deterministic).
    pub fn to_png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
            // Writing into a Vec cannot fail except on a size the format
            // does not allow, which the tiles we compose never reach.
            let mut writer = encoder.write_header().expect("PNG header");
            writer.write_image_data(&data).expect("PNG data");
        }
        bytes
    }
}

/// An orthographic view along a coordinate axis, looking from its positive
/// side, with the screen fitted to a box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Screen right, screen up and toward-the-viewer directions (unit axes).
    basis: [Vec3; 3],
    /// Screen-space centre of the fitted box.
    centre: [f64; 2],
    /// Pixels per unit length.
    scale: f64,
    /// Picture size.
    width: usize,
    height: usize,
}

impl View {
    /// The view along `axis` that fits the box `[lo, hi]` into a
    /// `width x height` picture with a margin of 6% of its smaller side.
    pub fn fit(axis: ViewAxis, bbox: (Vec3, Vec3), width: usize, height: usize) -> View {
        let basis = basis(axis);
        let [umin, umax, vmin, vmax] = screen_extent(&basis, bbox);
        let margin = 0.06 * width.min(height) as f64;
        let span = |a: f64, b: f64| (b - a).max(1e-300);
        let scale = ((width as f64 - 2.0 * margin) / span(umin, umax))
            .min((height as f64 - 2.0 * margin) / span(vmin, vmax));
        View {
            basis,
            centre: [0.5 * (umin + umax), 0.5 * (vmin + vmax)],
            scale,
            width,
            height,
        }
    }

    /// Screen position (pixels, y down) and depth (larger = nearer) of `p`.
    pub fn project(&self, p: Vec3) -> [f64; 3] {
        let (u, v, d) = (
            dot(p, self.basis[0]),
            dot(p, self.basis[1]),
            dot(p, self.basis[2]),
        );
        [
            0.5 * self.width as f64 + (u - self.centre[0]) * self.scale,
            0.5 * self.height as f64 - (v - self.centre[1]) * self.scale,
            d,
        ]
    }
}

/// Screen right, screen up and toward-the-viewer directions of a view from
/// the positive side of `axis`. Right-handed (right x up = toward the
/// viewer); Y is up except when looking down the Y axis.
fn basis(axis: ViewAxis) -> [Vec3; 3] {
    match axis {
        ViewAxis::Z => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        ViewAxis::X => [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        ViewAxis::Y => [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
    }
}

/// `[umin, umax, vmin, vmax]`: the screen-plane extent of a box.
fn screen_extent(basis: &[Vec3; 3], (lo, hi): (Vec3, Vec3)) -> [f64; 4] {
    let mut e = [f64::MAX, f64::MIN, f64::MAX, f64::MIN];
    for corner in 0..8 {
        let p = [
            if corner & 1 == 0 { lo[0] } else { hi[0] },
            if corner & 2 == 0 { lo[1] } else { hi[1] },
            if corner & 4 == 0 { lo[2] } else { hi[2] },
        ];
        let (u, v) = (dot(p, basis[0]), dot(p, basis[1]));
        e = [e[0].min(u), e[1].max(u), e[2].min(v), e[3].max(v)];
    }
    e
}

/// Width over height of a box seen along `axis` (for sizing tiles).
pub fn aspect_ratio(axis: ViewAxis, bbox: (Vec3, Vec3)) -> f64 {
    let [umin, umax, vmin, vmax] = screen_extent(&basis(axis), bbox);
    (umax - umin).max(1e-300) / (vmax - vmin).max(1e-300)
}

/// Light direction (unit): from the upper left, in front (view coordinates:
/// right, up, toward the viewer).
const LIGHT: [f64; 3] = [-0.38, 0.55, 0.74];

/// Renders `triangles` over `positions` into a `view`-sized picture on
/// `background`, shading `colour` by the light.
pub fn render_mesh(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    view: &View,
    colour: Rgb,
    background: Rgb,
) -> Image {
    render_mesh_with(positions, triangles, view, |_| colour, background)
}

/// As [`render_mesh`] with its own colour for each triangle:
/// `colour(t)` for triangle `t` (its index in `triangles`).
pub fn render_mesh_with(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    view: &View,
    colour: impl Fn(usize) -> Rgb,
    background: Rgb,
) -> Image {
    let mut image = Image::new(view.width, view.height, background);
    let mut depth = vec![f64::NEG_INFINITY; view.width * view.height];
    let screen: Vec<[f64; 3]> = positions.iter().map(|&p| view.project(p)).collect();
    let light = [
        LIGHT[0] * view.basis[0][0] + LIGHT[1] * view.basis[1][0] + LIGHT[2] * view.basis[2][0],
        LIGHT[0] * view.basis[0][1] + LIGHT[1] * view.basis[1][1] + LIGHT[2] * view.basis[2][1],
        LIGHT[0] * view.basis[0][2] + LIGHT[1] * view.basis[1][2] + LIGHT[2] * view.basis[2][2],
    ];
    for (index, t) in triangles.iter().enumerate() {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let len = norm(n);
        if len == 0.0 {
            continue;
        }
        // Two-sided: the input's orientation need not be consistent.
        let lambert = (dot(n, light) / len).abs();
        let shade = 0.22 + 0.78 * lambert;
        let rgb = colour(index).map(|ch| (ch as f64 * shade).round().clamp(0.0, 255.0) as u8);
        let [sa, sb, sc] = t.map(|i| screen[i as usize]);
        rasterise(&mut image, &mut depth, [sa, sb, sc], rgb);
    }
    image
}

/// Fills one screen-space triangle where it is nearer than the z-buffer.
/// A pixel is covered when its centre is inside (edge functions of equal
/// sign, either orientation; centres on an edge count as inside).
fn rasterise(image: &mut Image, depth: &mut [f64], [a, b, c]: [[f64; 3]; 3], rgb: Rgb) {
    let edge = |p: [f64; 3], q: [f64; 3], x: f64, y: f64| {
        (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0])
    };
    let area = edge(a, b, c[0], c[1]);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    let (w, h) = (image.width as f64, image.height as f64);
    let x0 = a[0].min(b[0]).min(c[0]).floor().max(0.0) as usize;
    let x1 = a[0].max(b[0]).max(c[0]).ceil().min(w) as usize;
    let y0 = a[1].min(b[1]).min(c[1]).floor().max(0.0) as usize;
    let y1 = a[1].max(b[1]).max(c[1]).ceil().min(h) as usize;
    for y in y0..y1 {
        let py = y as f64 + 0.5;
        for x in x0..x1 {
            let px = x as f64 + 0.5;
            // Barycentric weights of a, b, c (edge functions over the area).
            let wa = edge(b, c, px, py) / area;
            let wb = edge(c, a, px, py) / area;
            let wc = edge(a, b, px, py) / area;
            if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                continue;
            }
            let z = wa * a[2] + wb * b[2] + wc * c[2];
            let slot = &mut depth[y * image.width + x];
            if z > *slot {
                *slot = z;
                image.pixels[y * image.width + x] = rgb;
            }
        }
    }
}

/// Marks `points` with filled squares of side `size` pixels (drawn on top,
/// so handles stay visible behind the surface too).
pub fn mark_points(image: &mut Image, view: &View, points: &[Vec3], size: i64, c: Rgb) {
    for &p in points {
        let s = view.project(p);
        let (x, y) = (s[0].floor() as i64, s[1].floor() as i64);
        image.fill_rect(x - size / 2, y - size / 2, size, size, c);
    }
}

/// The bounding box of several point sets.
pub fn bounding_box<'a>(sets: impl IntoIterator<Item = &'a [Vec3]>) -> (Vec3, Vec3) {
    let mut lo = [f64::MAX; 3];
    let mut hi = [f64::MIN; 3];
    for set in sets {
        for p in set {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BG: Rgb = [255, 255, 255];

    fn square() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        (p, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn a_square_fills_the_fitted_area_without_gaps() {
        let (p, t) = square();
        let view = View::fit(ViewAxis::Z, bounding_box([p.as_slice()]), 100, 100);
        let img = render_mesh(&p, &t, &view, [200, 100, 50], BG);
        // Margins of 6 px: the square covers [6, 94) in both directions.
        let covered = img.pixels.iter().filter(|&&c| c != BG).count();
        assert_eq!(covered, 88 * 88);
        assert_eq!(img.get(5, 50), BG);
        assert_ne!(img.get(50, 50), BG);
        // Both triangles face the viewer equally: one colour.
        assert_eq!(img.get(20, 80), img.get(80, 20));
    }

    #[test]
    fn nearer_triangle_wins_whatever_the_order() {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        let view = View::fit(ViewAxis::Z, bounding_box([p.as_slice()]), 64, 64);
        let near_first = render_mesh(&p, &[[3, 4, 5], [0, 1, 2]], &view, [0, 200, 0], BG);
        let near_last = render_mesh(&p, &[[0, 1, 2], [3, 4, 5]], &view, [0, 200, 0], BG);
        assert_eq!(near_first, near_last);
    }

    #[test]
    fn png_round_trips() {
        let mut img = Image::new(7, 3, BG);
        img.set(2, 1, [1, 2, 3]);
        let bytes = img.to_png();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (7, 3));
        assert_eq!(&buf[(7 + 2) * 3..(7 + 2) * 3 + 3], &[1, 2, 3]);
    }
}
