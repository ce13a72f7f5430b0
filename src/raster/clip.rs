//! Homogeneous clipping of a triangle against the view volume (before the divide, so vertices at
//! infinity and behind the eye are cut correctly), and the divide into raster space.

use glam::{DVec2, DVec3, DVec4};

/// A vertex during clipping: clip coordinates and its weights over the source triangle's three
/// homogeneous vertices (both linear in 4-space, so clipping interpolates them alike).
#[derive(Clone, Copy, Debug)]
pub(super) struct ClipVertex {
    pub clip: DVec4,
    pub weights: DVec3,
}

/// A vertex after the divide: raster position, reversed depth, 1/w and the weights over w.
#[derive(Clone, Copy, Debug)]
pub(super) struct ScreenVertex {
    pub p: DVec2,
    pub depth: f64,
    pub inv_w: f64,
    pub weights: DVec3,
}

/// The six planes of the view volume in clip space (inside where plane · clip ≥ 0): near, far,
/// and the four sides, widened to `gx` and `gy` times the image so that samples just outside it
/// still see the triangles that cover them.
pub(super) fn view_volume(gx: f64, gy: f64) -> [DVec4; 6] {
    [
        DVec4::new(0.0, 0.0, 1.0, 0.0),
        DVec4::new(0.0, 0.0, -1.0, 1.0),
        DVec4::new(1.0, 0.0, 0.0, gx),
        DVec4::new(-1.0, 0.0, 0.0, gx),
        DVec4::new(0.0, 1.0, 0.0, gy),
        DVec4::new(0.0, -1.0, 0.0, gy),
    ]
}

/// Clips the polygon in `poly` against `plane` (inside where plane · clip ≥ 0), into `out`.
pub(super) fn clip_polygon(poly: &[ClipVertex], plane: DVec4, out: &mut Vec<ClipVertex>) {
    out.clear();
    for (i, &a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        let da = plane.dot(a.clip);
        let db = plane.dot(b.clip);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(ClipVertex {
                clip: a.clip + (b.clip - a.clip) * t,
                weights: a.weights + (b.weights - a.weights) * t,
            });
        }
    }
}

/// The divide: a clipped vertex in raster space ((0, 0) the top-left corner of a `width` ×
/// `height` image, y down), with its reversed depth 1 − z_ndc.
pub(super) fn to_screen(c: &ClipVertex, width: f64, height: f64) -> ScreenVertex {
    let inv_w = 1.0 / c.clip.w;
    ScreenVertex {
        p: DVec2::new(
            (c.clip.x * inv_w + 1.0) * 0.5 * width,
            (1.0 - c.clip.y * inv_w) * 0.5 * height,
        ),
        depth: (c.clip.w - c.clip.z) * inv_w,
        inv_w,
        weights: c.weights,
    }
}
