//! Contact sheets: a grid of equally sized tiles with row labels on the left
//! and column labels on top, white gaps between tiles.

use super::{Image, Rgb, font};

/// Background of the sheet around the tiles.
pub const SHEET_BACKGROUND: Rgb = [255, 255, 255];
/// Background inside a tile (distinct from the sheet's, so tiles can be found
/// in the picture).
pub const TILE_BACKGROUND: Rgb = [232, 235, 240];
/// Label colour.
const INK: Rgb = [30, 30, 30];
/// Font pixel size of the labels.
const TEXT_SCALE: usize = 2;
/// Gap between tiles, pixels.
const GAP: usize = 4;

/// A grid of tiles (all the same size), row-major.
pub struct Sheet {
    pub row_labels: Vec<String>,
    pub column_labels: Vec<String>,
    pub tiles: Vec<Vec<Image>>,
}

/// Where things go in the composed picture.
struct Layout {
    label_w: usize,
    header_h: usize,
    tile_w: usize,
    tile_h: usize,
}

impl Layout {
    /// Top-left corner of tile `(r, c)`.
    fn origin(&self, r: usize, c: usize) -> (usize, usize) {
        (
            self.label_w + c * (self.tile_w + GAP),
            self.header_h + r * (self.tile_h + GAP),
        )
    }
}

impl Sheet {
    fn layout(&self) -> Layout {
        let first = self.tiles.first().and_then(|r| r.first());
        let label_w = self
            .row_labels
            .iter()
            .map(|l| font::text_width(l) * TEXT_SCALE)
            .max()
            .unwrap_or(0)
            + 2 * GAP;
        Layout {
            label_w,
            header_h: font::GLYPH_H * TEXT_SCALE + 2 * GAP,
            tile_w: first.map_or(0, |t| t.width),
            tile_h: first.map_or(0, |t| t.height),
        }
    }

    /// The composed picture.
    pub fn compose(&self) -> Image {
        let l = self.layout();
        let n_cols = self.tiles.iter().map(Vec::len).max().unwrap_or(0);
        let (width, height) = l.origin(self.tiles.len(), n_cols);
        let mut img = Image::new(width, height, SHEET_BACKGROUND);
        let scale = TEXT_SCALE as i64;
        for (c, label) in self.column_labels.iter().enumerate() {
            let (x, _) = l.origin(0, c);
            let x = x + l
                .tile_w
                .saturating_sub(font::text_width(label) * TEXT_SCALE)
                / 2;
            img.text(x as i64, GAP as i64, label, scale, INK);
        }
        for (r, row) in self.tiles.iter().enumerate() {
            if let Some(label) = self.row_labels.get(r) {
                let (_, y) = l.origin(r, 0);
                let y = y + l.tile_h.saturating_sub(font::GLYPH_H * TEXT_SCALE) / 2;
                img.text(GAP as i64, y as i64, label, scale, INK);
            }
            for (c, tile) in row.iter().enumerate() {
                let (x, y) = l.origin(r, c);
                img.blit(tile, x, y);
            }
        }
        img
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_land_on_the_grid() {
        let red = Image::new(10, 8, [255, 0, 0]);
        let blue = Image::new(10, 8, [0, 0, 255]);
        let sheet = Sheet {
            row_labels: vec!["a".into(), "bb".into()],
            column_labels: vec!["1".into(), "2".into()],
            tiles: vec![vec![red.clone(), blue.clone()], vec![blue, red]],
        };
        let img = sheet.compose();
        let l = sheet.layout();
        let (x, y) = l.origin(1, 0);
        assert_eq!(img.get(x, y), [0, 0, 255]);
        assert_eq!(img.get(x + 9, y + 7), [0, 0, 255]);
        assert_eq!(img.get(x + 10, y), SHEET_BACKGROUND);
        let (x, y) = l.origin(1, 1);
        assert_eq!(img.get(x, y), [255, 0, 0]);
        assert_eq!((img.width, img.height), l.origin(2, 2));
    }
}
