//! The z-buffer proper: triangles clipped and divided into raster space, then scan-converted over
//! the sample positions of one band of rows under a top-left fill rule, keeping the nearest
//! fragment per sample in a reversed-Z float buffer (ties to the lower primitive id).

use glam::{DVec2, DVec4};

use super::clip::{ClipVertex, ScreenVertex, clip_polygon, to_screen};
use super::sources::Frame;
use crate::window::PixelWindow;

/// The signed doubled area of (a, b, p), computed with the edge's endpoints in a fixed order so
/// that the two triangles sharing an edge see exactly opposite values (no gaps, no overlaps).
fn edge_function(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let orient = |a: DVec2, b: DVec2| (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
    if (a.x, a.y) < (b.x, b.y) {
        orient(a, b)
    } else {
        -orient(b, a)
    }
}

/// The top-left rule for a triangle of positive area in raster space (y down): a sample exactly
/// on an edge belongs to it only when the edge is a top edge (horizontal, going right) or a left
/// edge (going up).
fn owns_edge(a: DVec2, b: DVec2) -> bool {
    (a.y == b.y && b.x > a.x) || b.y < a.y
}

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

impl Band<'_> {
    /// Draws one screen triangle of primitive `prim`.
    fn draw(&mut self, prim: u32, tri: [ScreenVertex; 3], reach: f64) {
        let mut v = tri;
        let mut area = edge_function(v[0].p, v[1].p, v[2].p);
        if area.is_nan() || area == 0.0 {
            return;
        }
        if area < 0.0 {
            v.swap(1, 2);
            area = -area;
        }
        let min = v[0].p.min(v[1].p).min(v[2].p);
        let max = v[0].p.max(v[1].p).max(v[2].p);
        let w = self.window;
        // Pixel (x, y)'s samples lie within `reach` of (x + 0.5, y + 0.5).
        let x0 = ((min.x - 0.5 - reach).floor().max(f64::from(w.x0))) as u32;
        let y0 = ((min.y - 0.5 - reach).floor().max(f64::from(w.y0))) as u32;
        let x1 = ((max.x - 0.5 + reach).ceil() + 1.0).min(f64::from(w.x1)) as u32;
        let y1 = ((max.y - 0.5 + reach).ceil() + 1.0).min(f64::from(w.y1)) as u32;
        let owns = [
            owns_edge(v[1].p, v[2].p),
            owns_edge(v[2].p, v[0].p),
            owns_edge(v[0].p, v[1].p),
        ];
        let inside = |e: f64, k: usize| e > 0.0 || (e == 0.0 && owns[k]);
        let row_pixels = (w.x1 - w.x0) as usize;
        for y in y0..y1 {
            for x in x0..x1 {
                let first = ((y - w.y0) as usize * row_pixels + (x - w.x0) as usize) * self.spp;
                for i in first..first + self.spp {
                    let p = self.positions[i];
                    let e = [
                        edge_function(v[1].p, v[2].p, p),
                        edge_function(v[2].p, v[0].p, p),
                        edge_function(v[0].p, v[1].p, p),
                    ];
                    if !(inside(e[0], 0) && inside(e[1], 1) && inside(e[2], 2)) {
                        continue;
                    }
                    self.fragments += 1;
                    let l = e.map(|e| e / area);
                    let depth = (l[0] * v[0].depth + l[1] * v[1].depth + l[2] * v[2].depth) as f32;
                    let stored = self.depth[i];
                    if depth < stored || (depth == stored && prim >= self.prim[i]) {
                        continue;
                    }
                    self.depth_writes += 1;
                    // Perspective-correct: screen-space weights over w, rescaled (for barycentrics,
                    // which are ≥ 0 inside, to sum to 1).
                    let c = v[0].weights * (l[0] * v[0].inv_w)
                        + v[1].weights * (l[1] * v[1].inv_w)
                        + v[2].weights * (l[2] * v[2].inv_w);
                    let scale = c.abs().element_sum();
                    let b = if scale > 0.0 { c / scale } else { c };
                    self.depth[i] = depth;
                    self.prim[i] = prim;
                    self.bary[i] = [b.x as f32, b.y as f32, b.z as f32];
                }
            }
        }
    }
}

/// Counts of what happened to source triangles (kept for one band only).
#[derive(Default)]
pub(super) struct TriangleCounts {
    pub triangles: u64,
    pub back_faces: u64,
    pub outside: u64,
    pub clipped: u64,
}

/// Clips, projects and draws every triangle of the frame into `band`.
pub(super) fn rasterize_band(frame: &Frame, band: &mut Band, reach: f64) -> TriangleCounts {
    let mut counts = TriangleCounts::default();
    let mut poly = Vec::with_capacity(12);
    let mut scratch = Vec::with_capacity(12);
    let band_top = f64::from(band.window.y0) - 1.0 - reach;
    let band_bottom = f64::from(band.window.y1) + 1.0 + reach;
    frame.for_each_source(|source| {
        counts.triangles += 1;
        if frame.cull && source.cullable && frame.is_back_face(&source.vertices) {
            counts.back_faces += 1;
            return;
        }
        let corners: [ClipVertex; 3] = std::array::from_fn(|k| ClipVertex {
            clip: frame.clip_from_world * source.vertices[k],
            weights: source.attributes[k],
        });
        let outside_of = |plane: &DVec4| corners.iter().all(|c| plane.dot(c.clip) < 0.0);
        if frame.planes.iter().any(outside_of) {
            counts.outside += 1;
            return;
        }
        poly.clear();
        poly.extend_from_slice(&corners);
        let mut cut = false;
        for plane in &frame.planes {
            if poly.iter().all(|c| plane.dot(c.clip) >= 0.0) {
                continue;
            }
            cut = true;
            clip_polygon(&poly, *plane, &mut scratch);
            std::mem::swap(&mut poly, &mut scratch);
            if poly.len() < 3 {
                break;
            }
        }
        counts.clipped += u64::from(cut);
        if poly.len() < 3 {
            return;
        }
        let screen: Vec<ScreenVertex> = poly
            .iter()
            .map(|c| to_screen(c, frame.width, frame.height))
            .collect();
        let (top, bottom) = screen
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(t, b), v| {
                (t.min(v.p.y), b.max(v.p.y))
            });
        if bottom < band_top || top > band_bottom {
            return;
        }
        for k in 1..screen.len() - 1 {
            band.draw(source.prim, [screen[0], screen[k], screen[k + 1]], reach);
        }
    });
    counts
}
