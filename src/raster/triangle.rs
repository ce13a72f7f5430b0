//! A triangle in raster space as every image-space method sees it: its three divided vertices
//! turned to positive area, the edge functions and top-left ownership that decide which samples
//! it covers, the plane of its depth, and the perspective-correct weights of a covered sample.
//! The z-buffer, the scan-line and the area-subdivision methods all decide coverage and depth
//! here, so they agree sample for sample wherever visibility is not in question.

use glam::{DVec2, DVec4};

use super::clip::{ClipVertex, ScreenVertex, clip_polygon, to_screen};
use super::sources::{Frame, Source};

/// The signed doubled area of (a, b, p), computed with the edge's endpoints in a fixed order so
/// that the two triangles sharing an edge see exactly opposite values (no gaps, no overlaps).
pub(super) fn edge_function(a: DVec2, b: DVec2, p: DVec2) -> f64 {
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

/// A screen triangle of one primitive, of positive area.
#[derive(Clone, Copy, Debug)]
pub(super) struct ScreenTriangle {
    /// The primitive id.
    pub prim: u32,
    /// Which clipped polygon of the frame it belongs to: the triangles of one polygon's fan share
    /// this number (and their plane).
    pub polygon: u32,
    /// Vertices, ordered so that the area is positive.
    pub v: [ScreenVertex; 3],
    /// Twice the area.
    pub area: f64,
    /// Whether the edge opposite each vertex owns samples exactly on it.
    owns: [bool; 3],
    /// The plane of the reversed depth: depth(x, y) = a·x + b·y + c.
    pub plane: [f64; 3],
}

/// Where a sample lies against a triangle: its three edge functions.
pub(super) type Edges = [f64; 3];

impl ScreenTriangle {
    /// The triangle, or `None` when it has no area (or a NaN vertex).
    pub fn new(prim: u32, polygon: u32, tri: [ScreenVertex; 3]) -> Option<ScreenTriangle> {
        let mut v = tri;
        let mut area = edge_function(v[0].p, v[1].p, v[2].p);
        if area.is_nan() || area == 0.0 {
            return None;
        }
        if area < 0.0 {
            v.swap(1, 2);
            area = -area;
        }
        let owns = [
            owns_edge(v[1].p, v[2].p),
            owns_edge(v[2].p, v[0].p),
            owns_edge(v[0].p, v[1].p),
        ];
        // Solve a·x + b·y + c = depth at the three vertices (Cramer's rule on the edge vectors).
        let (d1, d2) = (v[1].p - v[0].p, v[2].p - v[0].p);
        let (z1, z2) = (v[1].depth - v[0].depth, v[2].depth - v[0].depth);
        let det = d1.x * d2.y - d2.x * d1.y;
        let a = (z1 * d2.y - z2 * d1.y) / det;
        let b = (d1.x * z2 - d2.x * z1) / det;
        let c = v[0].depth - a * v[0].p.x - b * v[0].p.y;
        Some(ScreenTriangle {
            prim,
            polygon,
            v,
            area,
            owns,
            plane: [a, b, c],
        })
    }

    /// The same triangle as part of clipped polygon `polygon`.
    pub fn in_polygon(self, polygon: u32) -> ScreenTriangle {
        ScreenTriangle { polygon, ..self }
    }

    /// The smallest and largest corner of the bounding box.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        let v = &self.v;
        (
            v[0].p.min(v[1].p).min(v[2].p),
            v[0].p.max(v[1].p).max(v[2].p),
        )
    }

    /// The edge functions at `p` (each ≥ 0 inside).
    pub fn edges(&self, p: DVec2) -> Edges {
        let v = &self.v;
        [
            edge_function(v[1].p, v[2].p, p),
            edge_function(v[2].p, v[0].p, p),
            edge_function(v[0].p, v[1].p, p),
        ]
    }

    /// True when a sample with these edge functions is covered (top-left rule on the edges).
    pub fn covers(&self, e: &Edges) -> bool {
        let inside = |k: usize| e[k] > 0.0 || (e[k] == 0.0 && self.owns[k]);
        inside(0) && inside(1) && inside(2)
    }

    /// The reversed depth at a covered sample, interpolated as the z-buffer stores it.
    pub fn depth(&self, e: &Edges) -> f32 {
        let v = &self.v;
        let l = e.map(|e| e / self.area);
        (l[0] * v[0].depth + l[1] * v[1].depth + l[2] * v[2].depth) as f32
    }

    /// The reversed depth of the triangle's plane at any point `p` (the lecture's plane equation).
    pub fn plane_depth(&self, p: DVec2) -> f64 {
        self.plane[0] * p.x + self.plane[1] * p.y + self.plane[2]
    }

    /// The perspective-correct weights of a covered sample over the source triangle's vertex
    /// attributes: screen-space weights over w, rescaled (for barycentrics, which are ≥ 0 inside,
    /// to sum to 1).
    pub fn weights(&self, e: &Edges) -> [f32; 3] {
        let v = &self.v;
        let l = e.map(|e| e / self.area);
        let c = v[0].weights * (l[0] * v[0].inv_w)
            + v[1].weights * (l[1] * v[1].inv_w)
            + v[2].weights * (l[2] * v[2].inv_w);
        let scale = c.abs().element_sum();
        let b = if scale > 0.0 { c / scale } else { c };
        [b.x as f32, b.y as f32, b.z as f32]
    }
}

/// Counts of what happened to source triangles on the way to raster space.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct TriangleCounts {
    pub triangles: u64,
    pub back_faces: u64,
    pub outside: u64,
    pub clipped: u64,
}

/// Clips, divides and hands to `visit` every triangle of the frame that reaches raster rows
/// `top..=bottom` (a clipped polygon as a fan of triangles), in primitive-id order.
pub(super) fn screen_triangles(
    frame: &Frame,
    rows: (f64, f64),
    mut visit: impl FnMut(ScreenTriangle),
) -> TriangleCounts {
    let mut counts = TriangleCounts::default();
    let mut buffers = ClipBuffers::default();
    frame.for_each_source(|source| {
        counts.triangles += 1;
        if frame.cull && source.cullable && frame.is_back_face(&source.vertices) {
            counts.back_faces += 1;
            return;
        }
        let polygon = (counts.triangles - 1) as u32;
        let mut fan = |t: ScreenTriangle| visit(t.in_polygon(polygon));
        match screen_source(frame, source, rows, &mut buffers, &mut fan) {
            Reached::Outside => counts.outside += 1,
            Reached::Clipped => counts.clipped += 1,
            Reached::Whole => {}
        }
    });
    counts
}

/// The polygon being clipped and the clipper's scratch space, reused from triangle to triangle.
#[derive(Default)]
pub(super) struct ClipBuffers {
    poly: Vec<ClipVertex>,
    scratch: Vec<ClipVertex>,
}

/// What clipping did to a source triangle.
pub(super) enum Reached {
    /// Nothing of it is in the view volume.
    Outside,
    /// A clip plane cut it.
    Clipped,
    /// It lies inside.
    Whole,
}

/// Clips and divides one source triangle and hands to `visit` the triangles of its fan that
/// reach raster rows `top..=bottom` (with polygon number 0).
pub(super) fn screen_source(
    frame: &Frame,
    source: &Source,
    (top, bottom): (f64, f64),
    buffers: &mut ClipBuffers,
    visit: &mut impl FnMut(ScreenTriangle),
) -> Reached {
    let corners: [ClipVertex; 3] = std::array::from_fn(|k| ClipVertex {
        clip: frame.clip_from_world * source.vertices[k],
        weights: source.attributes[k],
    });
    let outside_of = |plane: &DVec4| corners.iter().all(|c| plane.dot(c.clip) < 0.0);
    if frame.planes.iter().any(outside_of) {
        return Reached::Outside;
    }
    let ClipBuffers { poly, scratch } = buffers;
    poly.clear();
    poly.extend_from_slice(&corners);
    let mut cut = false;
    for plane in &frame.planes {
        if poly.iter().all(|c| plane.dot(c.clip) >= 0.0) {
            continue;
        }
        cut = true;
        clip_polygon(poly, *plane, scratch);
        std::mem::swap(poly, scratch);
        if poly.len() < 3 {
            break;
        }
    }
    let reached = if cut {
        Reached::Clipped
    } else {
        Reached::Whole
    };
    if poly.len() < 3 {
        return reached;
    }
    let screen: Vec<ScreenVertex> = poly
        .iter()
        .map(|c| to_screen(c, frame.width, frame.height))
        .collect();
    let (low, high) = screen
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(t, b), v| {
            (t.min(v.p.y), b.max(v.p.y))
        });
    if high < top || low > bottom {
        return reached;
    }
    for k in 1..screen.len() - 1 {
        let corners = [screen[0], screen[k], screen[k + 1]];
        if let Some(t) = ScreenTriangle::new(source.prim, 0, corners) {
            visit(t);
        }
    }
    reached
}
