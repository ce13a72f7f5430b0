//! Floating-point error bounds (pbrt-v4's γ(n) and rounding steps) and the offset of spawned rays
//! from a surface, which scales with the hit point's coordinates instead of a fixed epsilon.

use glam::Vec3;

/// Half an ulp of 1.0: the relative error of one correctly rounded f32 operation.
pub const MACHINE_EPSILON: f32 = f32::EPSILON * 0.5;

/// γ(n) = n·ε / (1 − n·ε), the bound on the relative error of n chained f32 operations.
pub const fn gamma(n: i32) -> f32 {
    let ne = n as f32 * MACHINE_EPSILON;
    ne / (1.0 - ne)
}

/// Moves a point off a surface so that a ray leaving along `w` cannot hit that surface again.
///
/// `p` is the computed hit point, `p_error` a per-component bound on its absolute error and `n`
/// the geometric normal. The point is pushed along ±n by the error box's extent along n, then
/// rounded one more ulp away from the surface.
#[inline(always)]
pub fn offset_ray_origin(p: Vec3, p_error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(p_error);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    for axis in 0..3 {
        if offset[axis] > 0.0 {
            po[axis] = po[axis].next_up();
        } else if offset[axis] < 0.0 {
            po[axis] = po[axis].next_down();
        }
    }
    po
}

/// The affine map p ↦ L·p + t evaluated in f32 as `linear * p + translation` (three products
/// summed in order, then the translation), with a per-component bound on the result's error when
/// `p` itself is off by at most `p_error` (pbrt-v4's transform of an interval point). Four
/// chained roundings per component: γ(4)·(|L|·|p| + |t|), plus (1 + γ(4))·|L|·p_error carried.
pub fn transform_point_with_error(
    linear: &glam::Mat3,
    translation: Vec3,
    p: Vec3,
    p_error: Vec3,
) -> (Vec3, Vec3) {
    let abs = glam::Mat3::from_cols(
        linear.x_axis.abs(),
        linear.y_axis.abs(),
        linear.z_axis.abs(),
    );
    let q = *linear * p + translation;
    let error = gamma(4) * (abs * p.abs() + translation.abs()) + (1.0 + gamma(4)) * (abs * p_error);
    (q, error)
}
