//! glTF cameras: perspective and orthographic projections placed by their node's world transform.

use glam::{Mat4, Vec3, Vec4};
use gltf::json::{self, camera::Type, validation::Checked};

use super::graph::node_label;
use crate::camera::CameraSpec;
use crate::camera::projection::Projection;

/// Nearest near plane given to an orthographic camera whose znear is 0 (glTF allows it; the
/// renderer wants a positive one).
const MIN_ORTHO_ZNEAR: f32 = 1e-6;

/// The world transform without its scale: a rotation (right-handed, −Z forward, +Y up kept as
/// closely as possible) and the translation.
fn rigid(world: Mat4) -> Mat4 {
    let z = world.z_axis.truncate().try_normalize().unwrap_or(Vec3::Z);
    let y = world.y_axis.truncate();
    let y = (y - z * y.dot(z))
        .try_normalize()
        .unwrap_or_else(|| z.any_orthonormal_vector());
    let x = y.cross(z);
    Mat4::from_cols(
        x.extend(0.0),
        y.extend(0.0),
        z.extend(0.0),
        Vec4::from((world.w_axis.truncate(), 1.0)),
    )
}

/// The camera `camera` placed at node `node`.
pub fn camera_spec(
    root: &json::Root,
    node: usize,
    camera: usize,
    world: Mat4,
) -> Result<CameraSpec, String> {
    let json = root.cameras.get(camera).ok_or_else(|| {
        format!(
            "{} uses camera {camera}, which does not exist",
            node_label(root, node)
        )
    })?;
    let name = super::graph::object_name(root, node, json.name.as_ref(), "camera", camera);
    let bad = |what: &str| format!("camera '{name}': {what}");
    let positive = |v: f32| v.is_finite() && v > 0.0;
    let world_from_camera = rigid(world);
    match (json.type_, &json.perspective, &json.orthographic) {
        (Checked::Valid(Type::Perspective), Some(p), _) => {
            if !(positive(p.yfov) && p.yfov < std::f32::consts::PI) {
                return Err(bad(&format!("yfov {} is not between 0 and π", p.yfov)));
            }
            if !positive(p.znear) {
                return Err(bad(&format!("znear {} is not positive", p.znear)));
            }
            Ok(CameraSpec {
                name,
                world_from_camera,
                projection: Projection::Perspective { yfov: p.yfov },
                aspect: p.aspect_ratio.filter(|&a| positive(a)),
                znear: p.znear,
                // An unusable far plane is taken as infinitely far.
                zfar: p.zfar.filter(|&f| f.is_finite() && f > p.znear),
                lens: None,
            })
        }
        (Checked::Valid(Type::Orthographic), _, Some(o)) => {
            if !(positive(o.ymag.abs()) && o.xmag.is_finite() && o.xmag != 0.0) {
                return Err(bad(
                    "orthographic xmag and ymag must be finite and not zero",
                ));
            }
            let znear = if o.znear.is_finite() && o.znear >= 0.0 {
                o.znear.max(MIN_ORTHO_ZNEAR)
            } else {
                return Err(bad(&format!("znear {} is negative", o.znear)));
            };
            if !(o.zfar.is_finite() && o.zfar > znear) {
                return Err(bad(&format!(
                    "zfar {} is not beyond znear {}",
                    o.zfar, o.znear
                )));
            }
            Ok(CameraSpec {
                name,
                world_from_camera,
                projection: Projection::Orthographic {
                    height: 2.0 * o.ymag.abs(),
                },
                // The view volume's own shape: xmag / ymag.
                aspect: Some(o.xmag.abs() / o.ymag.abs()),
                znear,
                zfar: Some(o.zfar),
                lens: None,
            })
        }
        _ => Err(bad(
            "its type does not match its perspective/orthographic properties",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_removes_scale() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, 3.0, 0.5),
            glam::Quat::from_rotation_y(0.7),
            Vec3::new(1.0, 2.0, 3.0),
        );
        let r = rigid(m);
        let expected = Mat4::from_rotation_translation(
            glam::Quat::from_rotation_y(0.7),
            Vec3::new(1.0, 2.0, 3.0),
        );
        assert!(r.abs_diff_eq(expected, 1e-5));
    }
}
