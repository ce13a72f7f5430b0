//! Procedural meshes in their local space: the icosphere and the latitude/longitude sphere (both
//! of radius 1, closed, with bit-identical shared vertices and no normals, so the renderer
//! averages the face normals), the unit cube and the unit square (with their face normals).

use std::collections::HashMap;

use glam::{Vec2, Vec3};

/// A mesh before it is placed in the world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Counter-clockwise triangles seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Unit vertex normals, when the shape has exact ones.
    pub normals: Option<Vec<Vec3>>,
    /// Texture coordinates, (0, 0) the top-left corner of the image.
    pub uvs: Option<Vec<Vec2>>,
}

/// Most subdivisions of an icosphere (20 · 4⁷ = 327 680 triangles).
pub const MAX_SUBDIVISIONS: u32 = 7;
/// Most segments or rings of a uv_sphere.
pub const MAX_SEGMENTS: u32 = 4096;

/// The regular icosahedron on the unit sphere, each triangle split in four `subdivisions`
/// times with the new vertices pushed out onto the sphere. Every vertex is shared by index.
pub fn icosphere(subdivisions: u32) -> Geometry {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .into_iter()
    .map(|p| Vec3::from_array(p).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions.min(MAX_SUBDIVISIONS) {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (lo, hi) = (a.min(b) as usize, a.max(b) as usize);
                positions.push((positions[lo] + positions[hi]).normalize());
                (positions.len() - 1) as u32
            })
        };
        let mut finer = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            finer.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = finer;
    }
    Geometry {
        positions,
        triangles,
        normals: None,
        uvs: None,
    }
}

/// A sphere of radius 1 around the Y axis: `rings` bands from the north pole (+Y) to the south
/// pole and `segments` slices around. u runs once around (starting on +Z, towards +X), v from
/// the north pole (0) to the south pole (1). The seam column and the pole vertices repeat
/// positions bit for bit, so the mesh is closed once equal positions are welded.
pub fn uv_sphere(segments: u32, rings: u32) -> Geometry {
    let (segments, rings) = (
        segments.clamp(3, MAX_SEGMENTS),
        rings.clamp(2, MAX_SEGMENTS),
    );
    let columns = segments + 1;
    let mut positions = Vec::with_capacity((columns * (rings + 1)) as usize);
    let mut uvs = Vec::with_capacity(positions.capacity());
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * (s % segments) as f32 / segments as f32;
            let p = if r == 0 {
                Vec3::Y
            } else if r == rings {
                Vec3::NEG_Y
            } else {
                Vec3::new(
                    theta.sin() * phi.sin(),
                    theta.cos(),
                    theta.sin() * phi.cos(),
                )
            };
            positions.push(p);
            let u = if r == 0 || r == rings {
                (s as f32 + 0.5) / segments as f32
            } else {
                s as f32 / segments as f32
            };
            uvs.push(Vec2::new(u, r as f32 / rings as f32));
        }
    }
    let index = |r: u32, s: u32| r * columns + s;
    let mut triangles = Vec::with_capacity((2 * segments * (rings - 1)) as usize);
    for r in 0..rings {
        for s in 0..segments {
            let (a, b, c, d) = (
                index(r, s),
                index(r + 1, s),
                index(r + 1, s + 1),
                index(r, s + 1),
            );
            if r == 0 {
                triangles.push([a, b, c]);
            } else if r == rings - 1 {
                triangles.push([a, b, d]);
            } else {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
    }
    Geometry {
        positions,
        triangles,
        normals: None,
        uvs: Some(uvs),
    }
}

/// Appends the square face centred on `center` spanned by `right` and `up` (half-lengths), seen
/// from the side `right × up` points to, with the image upright on it.
fn face(g: &mut Geometry, center: Vec3, right: Vec3, up: Vec3) {
    let base = g.positions.len() as u32;
    let normal = right.cross(up).normalize();
    let corners = [(-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)];
    for (x, y) in corners {
        g.positions.push(center + x * right + y * up);
        g.uvs
            .get_or_insert_with(Vec::new)
            .push(Vec2::new(0.5 * (x + 1.0), 0.5 * (1.0 - y)));
        g.normals.get_or_insert_with(Vec::new).push(normal);
    }
    g.triangles.push([base, base + 1, base + 2]);
    g.triangles.push([base, base + 2, base + 3]);
}

/// The cube [−0.5, 0.5]³: four vertices per face with its normal, so it looks flat under every
/// shading method; each face carries the whole texture.
pub fn cube() -> Geometry {
    let mut g = Geometry::default();
    let h = 0.5;
    for (n, right, up) in [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ] {
        face(&mut g, n * h, right * h, up * h);
    }
    g
}

/// The square [−0.5, 0.5]² in the XY plane, facing +Z, the texture upright on it.
pub fn quad() -> Geometry {
    let mut g = Geometry::default();
    face(&mut g, Vec3::ZERO, Vec3::X * 0.5, Vec3::Y * 0.5);
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    fn face_normal(g: &Geometry, t: [u32; 3]) -> (Vec3, Vec3) {
        let [a, b, c] = t.map(|i| g.positions[i as usize]);
        ((b - a).cross(c - a), (a + b + c) / 3.0)
    }

    #[test]
    fn closed_shapes_face_outwards() {
        for g in [icosphere(0), icosphere(2), uv_sphere(8, 5), cube()] {
            for &t in &g.triangles {
                let (n, centroid) = face_normal(&g, t);
                assert!(n.length() > 0.0, "degenerate triangle {t:?}");
                assert!(n.dot(centroid) > 0.0, "triangle {t:?} faces inwards");
            }
        }
    }

    #[test]
    fn sizes_and_counts() {
        assert_eq!(icosphere(0).positions.len(), 12);
        assert_eq!(icosphere(1).triangles.len(), 80);
        assert_eq!(icosphere(2).positions.len(), 162);
        assert_eq!(uv_sphere(8, 4).triangles.len(), 2 * 8 * 3);
        for p in icosphere(3)
            .positions
            .iter()
            .chain(&uv_sphere(16, 8).positions)
        {
            assert!((p.length() - 1.0).abs() < 1e-6);
        }
        let c = cube();
        assert_eq!((c.positions.len(), c.triangles.len()), (24, 12));
        assert!(c.positions.iter().all(|p| p.abs().max_element() == 0.5));
        let q = quad();
        let (n, _) = face_normal(&q, q.triangles[0]);
        assert!(n.normalize().abs_diff_eq(Vec3::Z, 1e-6));
    }

    #[test]
    fn face_normals_match_stored_normals_and_textures_are_not_mirrored() {
        for g in [cube(), quad()] {
            let normals = g.normals.as_ref().unwrap();
            let uvs = g.uvs.as_ref().unwrap();
            for &t in &g.triangles {
                let (n, _) = face_normal(&g, t);
                assert!(n.normalize().abs_diff_eq(normals[t[0] as usize], 1e-6));
                // dP/du × dP/dv points inwards when u runs right and v runs down the image.
                let [a, b, c] = t.map(|i| g.positions[i as usize]);
                let [ua, ub, uc] = t.map(|i| uvs[i as usize]);
                let (e1, e2, d1, d2) = (b - a, c - a, ub - ua, uc - ua);
                let det = d1.x * d2.y - d2.x * d1.y;
                let dpdu = (e1 * d2.y - e2 * d1.y) / det;
                let dpdv = (e2 * d1.x - e1 * d2.x) / det;
                assert!(dpdu.cross(dpdv).dot(n) < 0.0);
            }
        }
    }
}
