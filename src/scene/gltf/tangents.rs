//! Tangents for normal maps, at each triangle's corners: the file's TANGENT moved to world space, or MikkTSpace's (`bevy_mikktspace`) from the world-space geometry and the normal map's coordinates.
//!
//! A normal map's green channel points up the image (glTF 2.0 §3.9.3), towards smaller v in
//! glTF's top-down texture coordinates; MikkTSpace's bitangent follows growing v, so it is
//! given (u, 1 − v), as glTF viewers do. B = w·(N × T) in both cases.

use bevy_mikktspace::{Geometry, TangentSpace, generate_tangents};
use glam::{Mat3, Vec2, Vec3, Vec4};

/// A unit tangent with handedness w, or one perpendicular to `normal` where `t` gives none.
fn unit_or_any(t: Vec3, w: f32, normal: Vec3) -> Vec4 {
    let w = if w < 0.0 { -1.0 } else { 1.0 };
    match t.try_normalize() {
        Some(t) => t.extend(w),
        None => normal.any_orthonormal_vector().extend(w),
    }
}

/// The file's TANGENT attribute `tangents` (object space) at the corners of `triangles`,
/// turned by the node's `linear` part; a mirroring placement flips the handedness, since it
/// flips the N × T the bitangent is made from.
pub(super) fn from_attribute(
    tangents: &[Vec4],
    normals: &[Vec3],
    triangles: &[[u32; 3]],
    linear: Mat3,
    mirrors: bool,
) -> Vec<[Vec4; 3]> {
    let handedness = if mirrors { -1.0 } else { 1.0 };
    triangles
        .iter()
        .map(|triangle| {
            triangle.map(|v| {
                let t = tangents[v as usize];
                unit_or_any(linear * t.truncate(), t.w * handedness, normals[v as usize])
            })
        })
        .collect()
}

/// A mesh as MikkTSpace reads it, and the tangents it writes back.
struct MikkMesh<'a> {
    positions: &'a [Vec3],
    /// Vertex normals; `None`: each face's own (flat) normal.
    normals: Option<&'a [Vec3]>,
    texcoords: &'a [Vec2],
    triangles: &'a [[u32; 3]],
    tangents: Vec<[Vec4; 3]>,
}

impl MikkMesh<'_> {
    fn vertex(&self, face: usize, corner: usize) -> usize {
        self.triangles[face][corner] as usize
    }

    fn face_normal(&self, face: usize) -> Vec3 {
        let [a, b, c] = self.triangles[face].map(|v| self.positions[v as usize]);
        (b - a).cross(c - a).normalize_or(Vec3::Z)
    }

    fn normal_at(&self, face: usize, corner: usize) -> Vec3 {
        match self.normals {
            Some(n) => n[self.vertex(face, corner)],
            None => self.face_normal(face),
        }
    }
}

impl Geometry for MikkMesh<'_> {
    fn num_faces(&self) -> usize {
        self.triangles.len()
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normal_at(face, vert).to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let uv = self.texcoords[self.vertex(face, vert)];
        [uv.x, 1.0 - uv.y]
    }

    fn set_tangent(&mut self, tangent_space: Option<TangentSpace>, face: usize, vert: usize) {
        let normal = self.normal_at(face, vert);
        let [x, y, z, w] = tangent_space.unwrap_or_default().tangent_encoded();
        self.tangents[face][vert] = unit_or_any(Vec3::new(x, y, z), w, normal);
    }
}

/// MikkTSpace tangents of a world-space mesh (`normals`: its vertex normals, `None` for flat
/// faces) with the normal map's texture coordinates `texcoords`.
pub(super) fn generate(
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    texcoords: &[Vec2],
    triangles: &[[u32; 3]],
) -> Vec<[Vec4; 3]> {
    let mut mesh = MikkMesh {
        positions,
        normals,
        texcoords,
        triangles,
        tangents: vec![[Vec4::new(1.0, 0.0, 0.0, 1.0); 3]; triangles.len()],
    };
    // The crate's error type has no values; were it to fail, the initial tangents would stand.
    generate_tangents(&mut mesh).ok();
    mesh.tangents
}
