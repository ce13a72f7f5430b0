//! Vertex normals averaged from the faces that share a vertex (the lecture's first Gouraud step).

use std::collections::HashMap;

use glam::Vec3;

/// For each vertex, the normalised mean of the unit normals of the faces around it. Vertices at
/// bit-identical positions count as one, so a mesh split along seams still shades smoothly.
/// Degenerate faces contribute nothing; a vertex with no usable face gets +Z.
pub fn averaged_vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut welded: HashMap<[u32; 3], usize> = HashMap::new();
    let key = |p: Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let slot: Vec<usize> = positions
        .iter()
        .map(|&p| {
            let next = welded.len();
            *welded.entry(key(p)).or_insert(next)
        })
        .collect();
    let mut sums = vec![Vec3::ZERO; welded.len()];
    for tri in triangles {
        let [a, b, c] = tri.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        let len = n.length();
        if len > 0.0 && len.is_finite() {
            let unit = n / len;
            for &i in tri {
                sums[slot[i as usize]] += unit;
            }
        }
    }
    slot.iter()
        .map(|&s| sums[s].try_normalize().unwrap_or(Vec3::Z))
        .collect()
}
