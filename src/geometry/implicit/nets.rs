//! Surface nets (Gibson, "Constrained elementary surface nets", 1998) for the rasterizer: the
//! implicit solid's signed function (< 0 inside) sampled on a grid over its box, padded by one
//! cell on every side so that the mesh closes; one vertex per cell the surface crosses (the
//! mean of its edges' crossings, then moved onto the surface by Newton steps along the
//! gradient) and one quad per grid edge the surface crosses, joining the four cells around it,
//! wound counter-clockwise seen from outside.

use glam::DVec3;

/// The grid: its first point, its step per axis and its number of points per axis.
struct Grid {
    origin: DVec3,
    step: DVec3,
    points: usize,
}

impl Grid {
    fn index(&self, [i, j, k]: [usize; 3]) -> usize {
        (i * self.points + j) * self.points + k
    }

    fn point(&self, [i, j, k]: [usize; 3]) -> DVec3 {
        self.origin + self.step * DVec3::new(i as f64, j as f64, k as f64)
    }
}

/// The closed mesh of {s < 0} in the box [lo, hi] at `cells` cells per axis: positions and
/// outward counter-clockwise triangles.
pub fn surface_net(
    s: &impl Fn(DVec3) -> f64,
    (lo, hi): (DVec3, DVec3),
    cells: usize,
) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let step = (hi - lo) / cells as f64;
    let grid = Grid {
        origin: lo - step,
        step,
        points: cells + 3,
    };
    let n = grid.points;
    let mut values = vec![0.0; n * n * n];
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                values[grid.index([i, j, k])] = s(grid.point([i, j, k]));
            }
        }
    }
    let inside = |q: [usize; 3]| values[grid.index(q)] < 0.0;
    let (positions, vertex) = cell_vertices(s, &grid, &values);
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let q = [i, j, k];
                for a in 0..3 {
                    let mut r = q;
                    r[a] += 1;
                    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                    if r[a] >= n || q[b] == 0 || q[c] == 0 || inside(q) == inside(r) {
                        continue;
                    }
                    let cell = |db: usize, dc: usize| {
                        let mut m = q;
                        m[b] = m[b] + db - 1;
                        m[c] = m[c] + dc - 1;
                        vertex[grid.index(m)]
                    };
                    let mut quad = [cell(0, 0), cell(1, 0), cell(1, 1), cell(0, 1)];
                    if !inside(q) {
                        quad.reverse();
                    }
                    triangles.push([quad[0], quad[1], quad[2]]);
                    triangles.push([quad[0], quad[2], quad[3]]);
                }
            }
        }
    }
    (positions, triangles)
}

/// The vertex of every cell the surface crosses (indexed by the cell's lowest grid point), and
/// per cell its vertex's index.
fn cell_vertices(s: &impl Fn(DVec3) -> f64, grid: &Grid, values: &[f64]) -> (Vec<DVec3>, Vec<u32>) {
    let n = grid.points;
    let mut positions = Vec::new();
    let mut vertex = vec![u32::MAX; n * n * n];
    let corner = |q: [usize; 3], c: usize| [q[0] + (c & 1), q[1] + (c >> 1 & 1), q[2] + (c >> 2)];
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            for k in 0..n - 1 {
                let q = [i, j, k];
                let (mut sum, mut count) = (DVec3::ZERO, 0.0);
                for (c0, c1) in EDGES {
                    let (a, b) = (corner(q, c0), corner(q, c1));
                    let (va, vb) = (values[grid.index(a)], values[grid.index(b)]);
                    if (va < 0.0) != (vb < 0.0) {
                        let w = (va / (va - vb)).clamp(0.0, 1.0);
                        sum += grid.point(a).lerp(grid.point(b), w);
                        count += 1.0;
                    }
                }
                if count > 0.0 {
                    vertex[grid.index(q)] = positions.len() as u32;
                    positions.push(project(s, sum / count, grid.step.min_element()));
                }
            }
        }
    }
    (positions, vertex)
}

/// A cube's twelve edges, as pairs of corners (bit 0: +x, bit 1: +y, bit 2: +z).
const EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// `p` moved onto {s = 0} by Newton steps along the gradient, each at most `h` long.
fn project(s: &impl Fn(DVec3) -> f64, mut p: DVec3, h: f64) -> DVec3 {
    let e = 1e-4 * h;
    for _ in 0..3 {
        let v = s(p);
        let g = DVec3::new(
            s(p + DVec3::X * e) - s(p - DVec3::X * e),
            s(p + DVec3::Y * e) - s(p - DVec3::Y * e),
            s(p + DVec3::Z * e) - s(p - DVec3::Z * e),
        ) / (2.0 * e);
        let step = -v * g / g.length_squared();
        if !step.is_finite() {
            break;
        }
        p += step.clamp_length_max(h);
    }
    p
}
