//! The z-buffer proper: every screen triangle scan-converted over the sample positions of one
//! band of rows, keeping the nearest fragment per sample in a reversed-Z float buffer (ties to
//! the lower primitive id).

use glam::DVec2;

use super::sources::Frame;
use super::triangle::{Edges, ScreenTriangle, TriangleCounts, screen_triangles};
use crate::film::window::PixelWindow;
use crate::scene::alpha::Cutout;

/// One band of the z-buffer: samples of rows y0..y1 of the window.
pub(super) struct Band<'a> {
    pub window: PixelWindow,
    pub spp: usize,
    pub positions: &'a [DVec2],
    pub depth: &'a mut [f32],
    pub prim: &'a mut [u32],
    pub bary: &'a mut [[f32; 3]],
    pub fragments: u64,
    pub depth_writes: u64,
}

impl<'a> Band<'a> {
    /// The samples of the band the triangle covers, in order, with their edge functions.
    pub(super) fn covered<'s>(
        &self,
        t: &'s ScreenTriangle,
        reach: f64,
    ) -> impl Iterator<Item = (usize, Edges)> + use<'s, 'a> {
        let (min, max) = t.bounds();
        let (w, spp, positions) = (self.window, self.spp, self.positions);
        // Pixel (x, y)'s samples lie within `reach` of (x + 0.5, y + 0.5).
        let x0 = ((min.x - 0.5 - reach).floor().max(f64::from(w.x0))) as u32;
        let y0 = ((min.y - 0.5 - reach).floor().max(f64::from(w.y0))) as u32;
        let x1 = ((max.x - 0.5 + reach).ceil() + 1.0).min(f64::from(w.x1)) as u32;
        let y1 = ((max.y - 0.5 + reach).ceil() + 1.0).min(f64::from(w.y1)) as u32;
        let row_pixels = (w.x1 - w.x0) as usize;
        (y0..y1)
            .flat_map(move |y| (x0..x1).map(move |x| (y, x)))
            .flat_map(move |(y, x)| {
                let first = ((y - w.y0) as usize * row_pixels + (x - w.x0) as usize) * spp;
                first..first + spp
            })
            .filter_map(move |i| {
                let e = t.edges(positions[i]);
                t.covers(&e).then_some((i, e))
            })
    }

    /// Draws one screen triangle, discarding the fragments `cutout` cuts out.
    pub(super) fn draw(&mut self, t: &ScreenTriangle, reach: f64, cutout: Option<&Cutout>) {
        for (i, e) in self.covered(t, reach) {
            self.fragments += 1;
            let depth = t.depth(&e);
            let stored = self.depth[i];
            if depth < stored || (depth == stored && t.prim >= self.prim[i]) {
                continue;
            }
            let weights = t.weights(&e);
            // A fragment on a cut-out texel of a MASK material is discarded.
            if cutout.is_some_and(|c| c.is_flagged(t.prim) && c.cuts_out(t.prim, weights)) {
                continue;
            }
            self.keep(i, depth, t.prim, weights);
        }
    }

    /// Keeps a fragment of `prim` at sample `i` where it passes the depth test (ties to the
    /// lower primitive id).
    pub(super) fn keep(&mut self, i: usize, depth: f32, prim: u32, bary: [f32; 3]) {
        let stored = self.depth[i];
        if depth < stored || (depth == stored && prim >= self.prim[i]) {
            return;
        }
        self.depth_writes += 1;
        self.depth[i] = depth;
        self.prim[i] = prim;
        self.bary[i] = bary;
    }
}

/// The raster rows whose triangles can cover a sample of `band` (with a pixel's margin).
pub(super) fn band_rows(band: &Band, reach: f64) -> (f64, f64) {
    (
        f64::from(band.window.y0) - 1.0 - reach,
        f64::from(band.window.y1) + 1.0 + reach,
    )
}

/// Clips, projects and draws every triangle of the frame into `band`.
pub(super) fn rasterize_band(frame: &Frame, band: &mut Band, reach: f64) -> TriangleCounts {
    let rows = band_rows(band, reach);
    screen_triangles(frame, rows, |t| band.draw(&t, reach, frame.cutout.as_ref()))
}
