//! What the rasterizer draws: every primitive of the scene as clip-space triangles tagged with the
//! scene's primitive ids — mesh triangles, sphere and curved-shape tessellations, infinite planes as fans reaching
//! to infinity — and the back-face test.

use glam::{DMat4, DVec3, DVec4};

use super::instanced::{CsgDraw, InstancedMesh};
use crate::geometry::tessellate::Viewer;
use crate::scene::alpha::Cutout;
use crate::scene::{Plane, PrimNumbering, PrimRef, Scene};

/// A triangle to draw: its primitive id, homogeneous world vertices, the attribute each vertex
/// carries (interpolated perspective-correctly into the hit's barycentrics) and whether back-face
/// removal may discard it.
pub(super) struct Source {
    pub prim: u32,
    pub vertices: [DVec4; 3],
    pub attributes: [DVec3; 3],
    pub cullable: bool,
}

/// Barycentric basis: a triangle's vertex k carries the k-th unit vector.
pub(super) const BARYCENTRIC: [DVec3; 3] = [DVec3::X, DVec3::Y, DVec3::Z];

/// A point of the plane and two unit tangents T, B spanning it (B = N × T).
pub fn plane_frame(plane: &Plane) -> (DVec3, DVec3, DVec3) {
    let normal = plane.normal.as_dvec3();
    let tangent = normal.any_orthonormal_vector();
    (plane.point.as_dvec3(), tangent, normal.cross(tangent))
}

/// Everything the triangle loop needs, fixed for one frame.
pub(super) struct Frame<'a> {
    pub scene: &'a Scene,
    pub numbering: PrimNumbering,
    pub clip_from_world: DMat4,
    pub width: f64,
    pub height: f64,
    pub planes: [DVec4; 6],
    pub viewer: Viewer,
    pub cull: bool,
    /// The MASK triangles, whose cut-out fragments are discarded.
    pub cutout: Option<Cutout>,
    pub spheres: Vec<(Vec<DVec3>, Vec<[u32; 3]>)>,
    pub curved: Vec<(Vec<DVec3>, Vec<[u32; 3]>)>,
    /// The instances' curved shapes, tessellated and moved into the world.
    pub instanced_curved: Vec<InstancedMesh>,
    /// Each CSG tree's leaves, tessellated (drawn by the A-buffer, not as sources).
    pub csg: Vec<CsgDraw<'a>>,
}

impl Frame<'_> {
    /// Calls `draw` with every triangle of the scene, each tagged with the id the scene's
    /// [`PrimNumbering`] gives its primitive (a sphere's or curved shape's tessellation and a
    /// plane's fan share their primitive's id). Open cylinders and cones and disks are seen from
    /// both sides, so their triangles are never removed as back faces.
    pub(super) fn for_each_source(&self, mut draw: impl FnMut(&Source)) {
        let mut solid = |prim: u32, vertices: [DVec4; 3]| {
            draw(&Source {
                prim,
                vertices,
                attributes: BARYCENTRIC,
                cullable: true,
            });
        };
        for (m, mesh) in self.scene.meshes.iter().enumerate() {
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let id = self.numbering.id(PrimRef::Triangle {
                    mesh: m,
                    triangle: t,
                });
                solid(
                    id,
                    tri.map(|i| mesh.positions[i as usize].as_dvec3().extend(1.0)),
                );
            }
        }
        for (s, (positions, triangles)) in self.spheres.iter().enumerate() {
            let id = self.numbering.id(PrimRef::Sphere(s));
            for tri in triangles {
                solid(id, tri.map(|i| positions[i as usize].extend(1.0)));
            }
        }
        for (k, instance) in self.scene.instances.iter().enumerate() {
            let meshes = &self.scene.prototypes[instance.prototype].meshes;
            let mirrors = instance.mirrors();
            for (m, mesh) in meshes.iter().enumerate() {
                let world: Vec<DVec4> = mesh
                    .positions
                    .iter()
                    .map(|&p| instance.point_f64(p).extend(1.0))
                    .collect();
                for (t, tri) in mesh.triangles.iter().enumerate() {
                    let id = self.numbering.id(PrimRef::Instanced {
                        instance: k,
                        mesh: m,
                        triangle: t,
                    });
                    let mut vertices = tri.map(|i| world[i as usize]);
                    let mut attributes = BARYCENTRIC;
                    if mirrors {
                        // The mirrored winding, turned back (as when the mesh is flattened),
                        // with the barycentric attributes swapped along.
                        vertices.swap(1, 2);
                        attributes.swap(1, 2);
                    }
                    draw(&Source {
                        prim: id,
                        vertices,
                        attributes,
                        cullable: true,
                    });
                }
            }
        }
        for (c, (positions, triangles)) in self.curved.iter().enumerate() {
            let id = self.numbering.id(PrimRef::Curved(c));
            let cullable = self.scene.curved[c].shape.kind.is_closed();
            for tri in triangles {
                draw(&Source {
                    prim: id,
                    vertices: tri.map(|i| positions[i as usize].extend(1.0)),
                    attributes: BARYCENTRIC,
                    cullable,
                });
            }
        }
        for shape in &self.instanced_curved {
            let (positions, triangles) = &shape.mesh;
            for tri in triangles {
                draw(&Source {
                    prim: shape.prim,
                    vertices: tri.map(|i| positions[i as usize].extend(1.0)),
                    attributes: BARYCENTRIC,
                    cullable: shape.cullable,
                });
            }
        }
        for (k, plane) in self.scene.planes.iter().enumerate() {
            // The whole plane as four triangles fanned around a point, each reaching two
            // vertices at infinity (w = 0): homogeneous clipping cuts them to what is seen.
            // Each vertex carries its plane coordinates homogeneously, (u·w, v·w, w).
            let id = self.numbering.id(PrimRef::Plane(k));
            let (point, tangent, bitangent) = plane_frame(plane);
            let center = point.extend(1.0);
            let dirs = [tangent, bitangent, -tangent, -bitangent].map(|d| d.extend(0.0));
            let uv = [DVec3::X, DVec3::Y, DVec3::NEG_X, DVec3::NEG_Y];
            for k in 0..4 {
                draw(&Source {
                    prim: id,
                    vertices: [center, dirs[k], dirs[(k + 1) % 4]],
                    attributes: [DVec3::Z, uv[k], uv[(k + 1) % 4]],
                    cullable: false,
                });
            }
        }
    }

    /// True when the triangle faces away from the viewer (the lecture's v·N ≥ 0).
    pub(super) fn is_back_face(&self, v: &[DVec4; 3]) -> bool {
        let [p0, p1, p2] = v.map(|p| p.truncate());
        let normal = (p1 - p0).cross(p2 - p0);
        self.viewer.toward(p0).dot(normal) >= 0.0
    }
}
