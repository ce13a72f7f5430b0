//! A closed triangle mesh as a CSG solid: the check that it is closed (once equal positions are
//! welded, every edge is run as often one way as the other, so the surface has no hole), its line crossings (an f64 ray/triangle test
//! with the edges included, so that a line through an edge is found, twice at worst), its exact
//! inside test (the generalised winding number: the solid angles of the triangles seen from the
//! point, van Oosterom and Strackee's formula, summed and divided by 4π) and its nearest point.
//!
//! The triangles are tested one by one inside the mesh's box: meshes in CSG are meant to be
//! small (the box of a cut, a polyhedron), not the million-triangle meshes the BVH carries.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DVec2, DVec3};

use super::slabs;
use crate::geometry::curved::CurvedPoint;

/// A closed mesh in its solid's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedMesh {
    triangles: Arc<[[DVec3; 3]]>,
    lo: DVec3,
    hi: DVec3,
}

impl ClosedMesh {
    /// The mesh of `positions` and counter-clockwise `triangles` (indices in range), when it
    /// is closed and finite; else what is wrong.
    pub fn new(positions: &[DVec3], triangles: &[[u32; 3]]) -> Result<ClosedMesh, String> {
        if triangles.is_empty() || positions.iter().any(|p| !p.is_finite()) {
            return Err("needs triangles and finite positions".to_string());
        }
        // Equal positions are one vertex, whatever their index (a cube's faces repeat corners).
        let mut welded: HashMap<[u64; 3], u32> = HashMap::new();
        let key = |p: DVec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let ids: Vec<u32> = positions
            .iter()
            .map(|&p| {
                let next = welded.len() as u32;
                *welded.entry(key(p)).or_insert(next)
            })
            .collect();
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in triangles {
            let v = t.map(|i| ids[i as usize]);
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        let bad = edges.values().filter(|&&n| n != 0).count();
        if bad > 0 {
            return Err(format!(
                "it is not closed ({bad} of its edges are not run once each way by the triangles \
                 beside them): a CSG operand must enclose a volume"
            ));
        }
        let triangles: Arc<[[DVec3; 3]]> = triangles
            .iter()
            .map(|t| t.map(|i| positions[i as usize]))
            .collect();
        let (lo, hi) = triangles
            .iter()
            .flatten()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        Ok(ClosedMesh { triangles, lo, hi })
    }

    /// The triangles.
    pub fn triangles(&self) -> &[[DVec3; 3]] {
        &self.triangles
    }

    /// The mesh's box.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        (self.lo, self.hi)
    }

    /// Pushes the t of every crossing of the line o + t·d with a triangle.
    pub fn crossings(&self, o: DVec3, d: DVec3, ts: &mut Vec<f64>) {
        if slabs(self.lo, self.hi, o, d).is_none() {
            return;
        }
        for [a, b, c] in self.triangles.iter() {
            let (e1, e2) = (*b - *a, *c - *a);
            let p = d.cross(e2);
            let det = e1.dot(p);
            if det == 0.0 {
                continue;
            }
            let s = o - *a;
            let u = s.dot(p) / det;
            let q = s.cross(e1);
            let v = d.dot(q) / det;
            if u >= 0.0 && v >= 0.0 && u + v <= 1.0 {
                ts.push(e2.dot(q) / det);
            }
        }
    }

    /// The generalised winding number at `p` is above ½: inside.
    pub fn contains(&self, p: DVec3) -> bool {
        if p.cmplt(self.lo).any() || p.cmpgt(self.hi).any() {
            return false;
        }
        let total: f64 = self
            .triangles
            .iter()
            .map(|[a, b, c]| {
                let (a, b, c) = (*a - p, *b - p, *c - p);
                let (la, lb, lc) = (a.length(), b.length(), c.length());
                let numerator = a.dot(b.cross(c));
                let denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
                2.0 * numerator.atan2(denominator)
            })
            .sum();
        total.abs() > 2.0 * std::f64::consts::PI
    }

    /// The point of the mesh nearest `q`, with its triangle's normal.
    pub fn surface_at(&self, q: DVec3) -> CurvedPoint {
        let mut best = (f64::INFINITY, q, DVec3::Z);
        for [a, b, c] in self.triangles.iter() {
            let p = nearest_on_triangle(*a, *b, *c, q);
            let distance = (p - q).length_squared();
            if distance < best.0 {
                best = (distance, p, (*b - *a).cross(*c - *a).normalize_or(DVec3::Z));
            }
        }
        let extent = (self.hi - self.lo).max(DVec3::splat(f64::MIN_POSITIVE));
        let uv = (best.1 - self.lo) / extent;
        CurvedPoint {
            p: best.1,
            normal: best.2,
            uv: DVec2::new(uv.x, uv.y),
        }
    }
}

/// The point of triangle abc nearest p (by its Voronoi regions; Ericson, *Real-Time Collision
/// Detection* §5.1.5).
fn nearest_on_triangle(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denominator = 1.0 / (va + vb + vc);
    a + ab * (vb * denominator) + ac * (vc * denominator)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        (p, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    }

    #[test]
    fn a_closed_mesh_is_solid_and_an_open_one_is_refused() {
        let (p, t) = tetrahedron();
        let m = ClosedMesh::new(&p, &t).unwrap();
        assert!(m.contains(DVec3::splat(0.2)) && !m.contains(DVec3::splat(0.5)));
        let mut ts = Vec::new();
        m.crossings(DVec3::new(0.2, 0.2, -1.0), DVec3::Z, &mut ts);
        ts.sort_by(f64::total_cmp);
        assert_eq!(ts.len(), 2);
        assert!((ts[0] - 1.0).abs() < 1e-12 && (ts[1] - 1.6).abs() < 1e-12);
        let err = ClosedMesh::new(&p, &t[..3]).unwrap_err();
        assert!(err.contains("not closed"), "{err}");
    }
}
