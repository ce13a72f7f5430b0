//! A piece of a patch as triangles for the rasterizer: an n × n grid over its parameter box,
//! every vertex on the surface, and a bound of the distance between the surface and the grid's
//! facets from the second differences of the piece's own control net.

use glam::DVec3;

use super::Piece;
use super::eval::local;
use super::split::sub_net;

impl Piece {
    /// Vertex positions and triangles of the piece cut into `n` × `n` cells (n ≥ 1), each cell
    /// two triangles wound so that their normals follow Pu × Pv.
    pub fn grid(&self, n: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let (net, b) = (self.net64(), self.params());
        let at = |k: u32, range: [f64; 2]| {
            range[0] + (range[1] - range[0]) * f64::from(k) / f64::from(n)
        };
        let mut positions = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
        for i in 0..=n {
            for j in 0..=n {
                positions.push(local(&net, at(j, b.u), at(i, b.v)).p);
            }
        }
        let index = |i: u32, j: u32| i * (n + 1) + j;
        let mut triangles = Vec::with_capacity((2 * n * n) as usize);
        for i in 0..n {
            for j in 0..n {
                let (a, b, c, d) = (
                    index(i, j),
                    index(i, j + 1),
                    index(i + 1, j + 1),
                    index(i + 1, j),
                );
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
        (positions, triangles)
    }

    /// A bound of the distance between the piece and its `n` × `n` grid: the linear
    /// interpolation error (h²/4)·(Muu + 2·Muv + Mvv) over cells of side h = 1/n, where the M
    /// bound the second derivatives of the piece over [0, 1]² (6 and 9 times the largest second
    /// differences of its net).
    pub fn grid_error(&self, n: u32) -> f64 {
        let s = sub_net(&self.net64(), self.params());
        let p = |i: usize, j: usize| s[4 * i + j];
        let (mut uu, mut vv, mut uv): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for i in 0..4 {
            for j in 0..2 {
                uu = uu.max((p(i, j + 2) - 2.0 * p(i, j + 1) + p(i, j)).length());
                vv = vv.max((p(j + 2, i) - 2.0 * p(j + 1, i) + p(j, i)).length());
            }
        }
        for i in 0..3 {
            for j in 0..3 {
                uv = uv.max((p(i + 1, j + 1) - p(i + 1, j) - p(i, j + 1) + p(i, j)).length());
            }
        }
        let h = 1.0 / f64::from(n);
        0.25 * h * h * (6.0 * uu + 18.0 * uv + 6.0 * vv)
    }
}
