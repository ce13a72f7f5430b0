//! What the rasterizer draws of the instances' curved shapes and CSG solids (Bézier pieces,
//! curves, isosurfaces, blobs...): each shape of a prototype tessellated in its object space at
//! the level its instance's projected size asks for, then moved into the world by the instance's
//! transform, the winding turned where it mirrors. The level follows the world-space rule of
//! the shapes outside instances, the object-space error measured against the pixels one
//! object-space unit covers. Also the record of one CSG tree the A-buffer draws, world-space or
//! instanced.

use glam::{DAffine3, DMat3, DVec3};

use super::projected_radius_px;
use crate::camera::Camera;
use crate::geometry::csg::Csg;
use crate::geometry::tessellate::{Viewer, choose_curved_lod, tessellate_curved};
use crate::scene::{Instance, PrimNumbering, PrimRef, Scene};

/// The tessellation of one CSG leaf or curved shape, world space, counter-clockwise seen from
/// outside.
pub(super) type LeafMesh = (Vec<DVec3>, Vec<[u32; 3]>);

/// One CSG tree to draw: the tree, the id of its first leaf, the transform from the world into
/// its space (an instance's; `None` for a world-space solid), and its leaves tessellated, world
/// space.
pub(super) struct CsgDraw<'a> {
    pub csg: &'a Csg,
    pub first_id: u32,
    pub object_from_world: Option<DAffine3>,
    pub leaves: Vec<LeafMesh>,
}

/// An instanced curved shape's tessellation: its primitive id, whether back faces of it may be
/// removed, and its world-space triangles.
pub(super) struct InstancedMesh {
    pub prim: u32,
    pub cullable: bool,
    pub mesh: LeafMesh,
}

/// The instance's object-to-world transform in f64.
pub(super) fn world_from_object(instance: &Instance) -> DAffine3 {
    DAffine3::from_mat4(instance.world_from_object.as_dmat4())
}

/// An upper bound of how much `linear` stretches any vector: √(‖L‖₁ ‖L‖∞), exact for a uniform
/// scale.
fn stretch(linear: DMat3) -> f64 {
    let cols = [linear.x_axis, linear.y_axis, linear.z_axis];
    let column_sums = cols.map(|c| c.abs().element_sum());
    let row_sums = [0, 1, 2].map(|r| cols.iter().map(|c| c[r].abs()).sum::<f64>());
    let most = |v: [f64; 3]| v.into_iter().fold(0.0, f64::max);
    (most(column_sums) * most(row_sums)).sqrt()
}

/// The world sphere that holds the object-space sphere (`center`, `radius`) under `m`.
pub(super) fn world_sphere(m: &DAffine3, center: DVec3, radius: f64) -> (DVec3, f64) {
    (m.transform_point3(center), radius * stretch(m.matrix3))
}

/// The viewer in the space `m` (object to world) moves out of: the eye moved in, or the
/// direction of a parallel projection.
pub(super) fn object_viewer(m: &DAffine3, viewer: Viewer) -> Viewer {
    let object = m.inverse();
    match viewer {
        Viewer::Eye(eye) => Viewer::Eye(object.transform_point3(eye)),
        Viewer::Direction(d) => Viewer::Direction(object.transform_vector3(d)),
    }
}

/// `mesh` moved by `m`, its winding turned where `m` mirrors.
pub(super) fn moved(m: &DAffine3, (positions, mut triangles): LeafMesh) -> LeafMesh {
    if m.matrix3.determinant() < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    let positions = positions.iter().map(|&p| m.transform_point3(p)).collect();
    (positions, triangles)
}

/// Every instance's curved shapes, tessellated so that their geometric error stays within
/// `tolerance_px` at their projected size.
pub(super) fn instanced_curved(
    scene: &Scene,
    (camera, viewer): (&Camera, Viewer),
    numbering: &PrimNumbering,
    tolerance_px: f64,
) -> Vec<InstancedMesh> {
    let clip_from_world = camera.clip_from_world_f64();
    let mut out = Vec::new();
    for (k, instance) in scene.instances.iter().enumerate() {
        let m = world_from_object(instance);
        for (j, c) in scene.prototypes[instance.prototype]
            .curved
            .iter()
            .enumerate()
        {
            let (center, radius) = c.shape.bounding_sphere();
            let (center, world_radius) = world_sphere(&m, center, radius);
            let size = projected_radius_px(camera, &clip_from_world, center, world_radius);
            let seen = object_viewer(&m, viewer);
            let level = choose_curved_lod(j, &c.shape, (size, seen), tolerance_px).level;
            let mesh = tessellate_curved(&c.shape, level.segments, level.rings, seen);
            out.push(InstancedMesh {
                prim: numbering.id(PrimRef::InstancedCurved {
                    instance: k,
                    curved: j,
                }),
                cullable: c.shape.kind.is_closed(),
                mesh: moved(&m, mesh),
            });
        }
    }
    out
}

/// The ray (origin, direction) in the space of `instance` (unchanged without one): the same
/// points at the same parameters.
pub(super) fn object_ray(instance: Option<&Instance>, o: DVec3, d: DVec3) -> (DVec3, DVec3) {
    match instance {
        None => (o, d),
        Some(i) => {
            let object = world_from_object(i).inverse();
            (object.transform_point3(o), object.transform_vector3(d))
        }
    }
}

/// The parameter of the point of the line o + t·d nearest `q`.
pub(super) fn along_in(o: DVec3, d: DVec3, q: DVec3) -> f64 {
    (q - o).dot(d) / d.length_squared()
}
