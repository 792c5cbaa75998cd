//! The pictures the commands write: grids of shaded frames.

use meshseq::MeshSequence;
use meshseq::geometry::Vec3;

use crate::cli::ViewAxis;
use crate::render::sheet::{Sheet, TILE_BACKGROUND};
use crate::render::{Image, Rgb, View, aspect_ratio, bounding_box, mark_points, render_mesh};

/// Surface colour of rest (original) frames.
pub const ORIGINAL: Rgb = [150, 160, 175];
/// Surface colour of edited frames.
pub const EDITED: Rgb = [95, 150, 220];
/// Handle markers.
pub const HANDLE: Rgb = [220, 40, 30];
/// Tile height in pixels; the width follows the shown box's aspect ratio
/// (within limits), so tall figures get narrow tiles.
pub const TILE_HEIGHT: usize = 220;

/// `(width, height)` of a tile for content of aspect ratio `aspect`.
pub fn tile_size(aspect: f64) -> (usize, usize) {
    let width = (TILE_HEIGHT as f64 * aspect * 1.05).round();
    (
        width.clamp(60.0, 2.0 * TILE_HEIGHT as f64) as usize,
        TILE_HEIGHT,
    )
}

/// One row of a sheet: a label, the `K x V` positions it shows, its colour.
pub struct Row<'a> {
    pub label: String,
    pub positions: &'a [Vec3],
    pub colour: Rgb,
}

/// A sheet with one row per `rows` entry and one column per frame of
/// `frames`; all tiles share one view fitted to everything shown, so sizes
/// and positions compare across tiles. `handles` are `(frame, vertices)`
/// marked in every row's tile of that frame.
pub fn frames_sheet(
    seq: &MeshSequence,
    rows: &[Row<'_>],
    frames: std::ops::RangeInclusive<usize>,
    handles: &[(usize, Vec<u32>)],
    axis: ViewAxis,
) -> Image {
    let v = seq.n_vertices();
    let shown = rows.iter().flat_map(|r| {
        frames
            .clone()
            .map(move |k| &r.positions[k * v..(k + 1) * v])
    });
    let bbox = bounding_box(shown);
    let (width, height) = tile_size(aspect_ratio(axis, bbox));
    let view = View::fit(axis, bbox, width, height);
    let triangles = seq.connectivity().triangles();
    let tiles = rows
        .iter()
        .map(|row| {
            frames
                .clone()
                .map(|k| {
                    let frame = &row.positions[k * v..(k + 1) * v];
                    let mut tile =
                        render_mesh(frame, triangles, &view, row.colour, TILE_BACKGROUND);
                    for (_, vertices) in handles.iter().filter(|(f, _)| *f == k) {
                        let points: Vec<Vec3> =
                            vertices.iter().map(|&i| frame[i as usize]).collect();
                        mark_points(&mut tile, &view, &points, 3, HANDLE);
                    }
                    tile
                })
                .collect()
        })
        .collect();
    let column_labels = frames
        .map(|k| {
            if handles.iter().any(|(f, _)| *f == k) {
                format!("key {k}")
            } else {
                format!("{k}")
            }
        })
        .collect();
    Sheet {
        row_labels: rows.iter().map(|r| r.label.clone()).collect(),
        column_labels,
        tiles,
    }
    .compose()
}
