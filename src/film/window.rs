//! A rectangle of image pixels — the whole image, a crop window, a tile or a z-buffer band — and the
//! orders its pixels are visited in.

use crate::error::{Error, Result};

/// Side of the square tiles a window is cut into: the unit the render loop hands to its threads
/// and that shards are made of.
pub const TILE: u32 = 16;

/// A window of the image, in pixels: columns x0..x1, rows y0..y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelWindow {
    /// First column.
    pub x0: u32,
    /// One past the last column.
    pub x1: u32,
    /// First row.
    pub y0: u32,
    /// One past the last row.
    pub y1: u32,
}

impl PixelWindow {
    /// The whole of a `width` × `height` image.
    pub fn whole(width: u32, height: u32) -> PixelWindow {
        PixelWindow {
            x0: 0,
            x1: width,
            y0: 0,
            y1: height,
        }
    }

    /// The pixels of a crop window given as fractions of the image (pbrt's `cropwindow`).
    pub fn from_fractions(crop: [f32; 4], width: u32, height: u32) -> Result<PixelWindow> {
        let [fx0, fx1, fy0, fy1] = crop;
        let ok = |a: f32, b: f32| (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) && a < b;
        if !ok(fx0, fx1) || !ok(fy0, fy1) {
            return Err(Error::invalid(format!(
                "--crop {fx0},{fx1},{fy0},{fy1}: expected x0,x1,y0,y1 with 0 ≤ x0 < x1 ≤ 1 and 0 ≤ y0 < y1 ≤ 1"
            )));
        }
        let px = |f: f32, n: u32| ((f * n as f32).ceil() as u32).min(n);
        let window = PixelWindow {
            x0: px(fx0, width),
            x1: px(fx1, width),
            y0: px(fy0, height),
            y1: px(fy1, height),
        };
        if window.x0 >= window.x1 || window.y0 >= window.y1 {
            return Err(Error::invalid("--crop selects no pixel"));
        }
        Ok(window)
    }

    /// Columns covered.
    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    /// Rows covered.
    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    /// True when pixel (x, y) lies inside the window.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    /// Pixels covered.
    pub fn pixel_count(&self) -> usize {
        self.width() as usize * self.height() as usize
    }

    /// Every pixel, row by row from the top.
    pub fn rows(&self) -> Vec<(u32, u32)> {
        (self.y0..self.y1)
            .flat_map(|y| (self.x0..self.x1).map(move |x| (x, y)))
            .collect()
    }

    /// Every pixel in square blocks of `side` (row by row within a block, blocks row by row), so
    /// that consecutive pixels are neighbours.
    pub fn blocks(&self, side: u32) -> Vec<(u32, u32)> {
        let step = side.max(1) as usize;
        let mut pixels = Vec::with_capacity(self.pixel_count());
        for by in (self.y0..self.y1).step_by(step) {
            for bx in (self.x0..self.x1).step_by(step) {
                for y in by..(by + side).min(self.y1) {
                    for x in bx..(bx + side).min(self.x1) {
                        pixels.push((x, y));
                    }
                }
            }
        }
        pixels
    }

    /// Number of [`TILE`]-sided tiles, row by row (the last column and row may be narrower).
    pub fn tile_count(&self) -> usize {
        self.width().div_ceil(TILE) as usize * self.height().div_ceil(TILE) as usize
    }

    /// Tile `index` (row by row from the window's top-left corner).
    pub fn tile(&self, index: usize) -> PixelWindow {
        let tiles_x = self.width().div_ceil(TILE) as usize;
        let x0 = self.x0 + (index % tiles_x) as u32 * TILE;
        let y0 = self.y0 + (index / tiles_x) as u32 * TILE;
        PixelWindow {
            x0,
            x1: (x0 + TILE).min(self.x1),
            y0,
            y1: (y0 + TILE).min(self.y1),
        }
    }

    /// The index of the tile holding pixel (x, y), counted from the window's corner.
    pub fn tile_of(&self, x: u32, y: u32) -> usize {
        let tiles_x = self.width().div_ceil(TILE) as usize;
        ((y - self.y0) / TILE) as usize * tiles_x + ((x - self.x0) / TILE) as usize
    }
}
