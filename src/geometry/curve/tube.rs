//! A piece of a curve as triangles for the rasterizer: a tube of rings, each ring the circle
//! along which the sweep's sphere touches the envelope (shifted along the tangent and shrunk
//! where the radius changes), carried along the piece by parallel transport so that it does not
//! twist, closed at both ends by the end spheres' caps (at a joint between pieces they lie
//! inside the sweep and are hidden).

use glam::DVec3;

use super::eval::{Ctrl, eval, max_radius, span_error};

/// The ring of the sweep at `u`: its centre, radius and the piece's unit tangent there.
fn ring(c: &Ctrl, u: f64) -> (DVec3, f64, DVec3) {
    let [p, dp, _] = eval(c, u);
    let speed = dp.truncate().length();
    let t = dp.truncate().normalize_or(DVec3::X);
    let slope = if speed > 0.0 {
        (dp.w / speed).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let centre = p.truncate() - p.w * slope * t;
    (centre, p.w * (1.0 - slope * slope).sqrt(), t)
}

/// Vertex positions and counter-clockwise (seen from outside) triangles of the tube of `c` at
/// `around` slices and `along` rings (≥ 1), with `around / 4` (at least 2) bands on each cap.
pub fn tube(c: &Ctrl, around: u32, along: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let (_, _, t0) = ring(c, 0.0);
    let mut normal = t0.any_orthonormal_vector();
    let angle = |j: u32| std::f64::consts::TAU * f64::from(j % around) / f64::from(around);
    // Rows of `around` points: the first cap's bands, the rings, the last cap's bands.
    let bands = (around / 4).max(2);
    let mut rows: Vec<[DVec3; 3]> = Vec::new(); // (centre, radial x, radial y) scaled
    for k in 0..=along {
        let u = f64::from(k) / f64::from(along);
        let (centre, radius, t) = ring(c, u);
        normal = (normal - normal.dot(t) * t).normalize_or(t.any_orthonormal_vector());
        let x = normal * radius;
        let y = t.cross(normal) * radius;
        if k == 0 || k == along {
            let sphere = eval(c, u)[0];
            let (pole, r) = (sphere.truncate(), sphere.w);
            let out = if k == 0 { -t } else { t };
            let cap: Vec<[DVec3; 3]> = (0..bands)
                .map(|b| {
                    // From the pole (b = 0) towards the ring.
                    let f = f64::from(b) / f64::from(bands);
                    let a = (centre - pole).dot(out) / r.max(1e-300);
                    let theta = f * a.clamp(-1.0, 1.0).acos();
                    let (s, co) = theta.sin_cos();
                    let scale = if radius > 0.0 { r * s / radius } else { 0.0 };
                    [pole + out * (r * co), x * scale, y * scale]
                })
                .collect();
            if k == 0 {
                rows.extend(cap);
                rows.push([centre, x, y]);
            } else {
                rows.push([centre, x, y]);
                rows.extend(cap.into_iter().rev());
            }
        } else {
            rows.push([centre, x, y]);
        }
    }
    for [centre, x, y] in &rows {
        for j in 0..around {
            let (s, co) = angle(j).sin_cos();
            positions.push(*centre + *x * co + *y * s);
        }
    }
    let at = |row: u32, j: u32| row * around + j % around;
    for row in 0..rows.len() as u32 - 1 {
        for j in 0..around {
            triangles.push([at(row, j), at(row, j + 1), at(row + 1, j + 1)]);
            triangles.push([at(row, j), at(row + 1, j + 1), at(row + 1, j)]);
        }
    }
    (positions, triangles)
}

/// An estimate of the largest distance between the sweep of `c` and its tube: the rings' chord
/// height plus the linear interpolation error between rings ([`span_error`]).
pub fn tube_error(c: &Ctrl, around: u32, along: u32) -> f64 {
    let r = max_radius(c);
    r * (1.0 - (std::f64::consts::PI / f64::from(around)).cos()) + span_error(c, along)
}
