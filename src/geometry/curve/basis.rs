//! The curve bases a scene may give — cubic Bézier, uniform cubic B-spline and Catmull–Rom —
//! and their exact conversion to Bézier segments. Each control point carries its radius as a
//! fourth coordinate, so the radius follows the same spline as the centre (as POV-Ray's
//! `sphere_sweep` interpolates it).

use glam::DVec4;

use super::eval::Ctrl;

/// How the control points make the curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Basis {
    /// Cubic Bézier segments sharing their ends: 3k + 1 points make k segments.
    Bezier,
    /// The uniform cubic B-spline (POV-Ray's `b_spline`): n points make n − 3 segments; the curve
    /// passes near, not through, the points.
    BSpline,
    /// The uniform Catmull–Rom spline: n points make n − 3 segments through points 2 to n − 1.
    CatmullRom,
}

/// The Bézier segments of the curve through `points` (x, y, z: centre; w: radius) in `basis`.
pub fn bezier_segments(basis: Basis, points: &[DVec4]) -> Result<Vec<Ctrl>, String> {
    let n = points.len();
    if n < 4 {
        return Err(format!(
            "a cubic curve needs at least 4 control points, found {n}"
        ));
    }
    let third = 1.0 / 3.0;
    let sixth = 1.0 / 6.0;
    let segments: Vec<Ctrl> = match basis {
        Basis::Bezier => {
            if !(n - 1).is_multiple_of(3) {
                return Err(format!(
                    "a Bézier curve needs 3k + 1 control points (segments share their ends), found {n}"
                ));
            }
            points
                .windows(4)
                .step_by(3)
                .map(|w| [w[0], w[1], w[2], w[3]])
                .collect()
        }
        Basis::BSpline => points
            .windows(4)
            .map(|w| {
                [
                    (w[0] + 4.0 * w[1] + w[2]) * sixth,
                    (2.0 * w[1] + w[2]) * third,
                    (w[1] + 2.0 * w[2]) * third,
                    (w[1] + 4.0 * w[2] + w[3]) * sixth,
                ]
            })
            .collect(),
        Basis::CatmullRom => points
            .windows(4)
            .map(|w| {
                [
                    w[1],
                    w[1] + (w[2] - w[0]) * sixth,
                    w[2] - (w[3] - w[1]) * sixth,
                    w[2],
                ]
            })
            .collect(),
    };
    if segments.iter().flatten().any(|p| p.w < 0.0) {
        return Err(
            "the radius the spline makes goes below 0 between the points (a Bézier control radius is negative)"
                .to_string(),
        );
    }
    Ok(segments)
}
