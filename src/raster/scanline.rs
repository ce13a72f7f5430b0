//! The lecture's scan-line method over one band of rows. A polygon table holds every screen
//! triangle of the band with its plane equation and an in/out flag; an edge table holds their
//! non-horizontal edges sorted by the top y. Scan line by scan line (each distinct y of the
//! band's samples, top to bottom), the active edge list gains the edges that start and loses
//! those that end, and is sorted by the x of its crossings. Sweeping the line left to right,
//! each crossing flips its polygon's flag; at each sample the one polygon whose flag is set is
//! seen, and where two or more are set, z comparisons on their planes pick the nearest — at every
//! sample, so interpenetrating polygons come out right. One line of depth at a time.

use std::cmp::Ordering;

use glam::DVec2;

use super::triangle::ScreenTriangle;
use super::zbuffer::Band;

/// What the scan-line method did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ScanCounts {
    /// Edges entered in the edge table.
    pub edges: u64,
    /// Scan lines swept.
    pub scan_lines: u64,
    /// Spans between consecutive crossings inside at least one polygon.
    pub spans: u64,
}

/// One non-horizontal edge of a polygon, active on scan lines y with top ≤ y < bottom.
struct Edge {
    polygon: u32,
    top: f64,
    bottom: f64,
    /// The crossing of scan line y is x0 + (y − y0)·slope, from the edge's upper endpoint, so the
    /// two triangles that share the edge compute the same crossing.
    x0: f64,
    y0: f64,
    slope: f64,
}

impl Edge {
    fn x_at(&self, y: f64) -> f64 {
        self.x0 + (y - self.y0) * self.slope
    }
}

/// The edge table of `polygons`, sorted by the top of each edge.
fn edge_table(polygons: &[ScreenTriangle]) -> Vec<Edge> {
    let mut edges = Vec::with_capacity(polygons.len() * 3);
    for (k, t) in polygons.iter().enumerate() {
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            let (mut p, mut q) = (t.v[a].p, t.v[b].p);
            if p.y == q.y {
                continue;
            }
            if (q.y, q.x) < (p.y, p.x) {
                std::mem::swap(&mut p, &mut q);
            }
            edges.push(Edge {
                polygon: k as u32,
                top: p.y,
                bottom: q.y,
                x0: p.x,
                y0: p.y,
                slope: (q.x - p.x) / (q.y - p.y),
            });
        }
    }
    edges.sort_by(|a, b| a.top.total_cmp(&b.top));
    edges
}

/// The nearest of the polygons whose flags are set, at the sample at `p`: larger reversed depth
/// on its plane, ties to the lower primitive id.
fn nearest(polygons: &[ScreenTriangle], inside: &[u32], p: DVec2) -> u32 {
    let mut best = inside[0];
    let mut best_depth = polygons[best as usize].plane_depth(p);
    for &k in &inside[1..] {
        let depth = polygons[k as usize].plane_depth(p);
        let nearer = match depth.total_cmp(&best_depth) {
            Ordering::Greater => true,
            Ordering::Equal => polygons[k as usize].prim < polygons[best as usize].prim,
            Ordering::Less => false,
        };
        if nearer {
            best = k;
            best_depth = depth;
        }
    }
    best
}

/// Resolves the samples of `band` against `polygons` (the band's screen triangles).
pub(super) fn scan_band(polygons: &[ScreenTriangle], band: &mut Band) -> ScanCounts {
    let edges = edge_table(polygons);
    let mut counts = ScanCounts {
        edges: edges.len() as u64,
        ..ScanCounts::default()
    };
    // The band's samples in scan order: by y, then by x along the line.
    let mut order: Vec<u32> = (0..band.positions.len() as u32).collect();
    let at = |i: u32| band.positions[i as usize];
    order.sort_by(|&i, &j| {
        let (p, q) = (at(i), at(j));
        p.y.total_cmp(&q.y)
            .then(p.x.total_cmp(&q.x))
            .then(i.cmp(&j))
    });
    let mut next_edge = 0;
    let mut active: Vec<u32> = Vec::new();
    let mut crossings: Vec<(f64, u32)> = Vec::new();
    let mut flag = vec![false; polygons.len()];
    let mut inside: Vec<u32> = Vec::new();
    let mut line_start = 0;
    while line_start < order.len() {
        let y = at(order[line_start]).y;
        let mut line_end = line_start;
        while line_end < order.len() && at(order[line_end]).y == y {
            line_end += 1;
        }
        counts.scan_lines += 1;
        // Update the active edge list: edges that start on or above this line come in, edges
        // that end on or above it go out.
        while next_edge < edges.len() && edges[next_edge].top <= y {
            active.push(next_edge as u32);
            next_edge += 1;
        }
        active.retain(|&e| edges[e as usize].bottom > y);
        crossings.clear();
        crossings.extend(active.iter().map(|&e| {
            let edge = &edges[e as usize];
            (edge.x_at(y), edge.polygon)
        }));
        crossings.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        // Sweep: flip flags at crossings at or left of each sample, then decide the sample.
        let mut c = 0;
        let flip = |c: usize, inside: &mut Vec<u32>, flag: &mut [bool]| {
            let k = crossings[c].1;
            let f = &mut flag[k as usize];
            *f = !*f;
            if *f {
                inside.push(k);
            } else if let Some(pos) = inside.iter().position(|&q| q == k) {
                inside.swap_remove(pos);
            }
        };
        for &i in &order[line_start..line_end] {
            let p = at(i);
            while c < crossings.len() && crossings[c].0 <= p.x {
                flip(c, &mut inside, &mut flag);
                c += 1;
                counts.spans += u64::from(!inside.is_empty());
            }
            let i = i as usize;
            let seen = match inside.len() {
                0 => continue,
                1 => inside[0],
                _ => nearest(polygons, &inside, p),
            };
            let t = &polygons[seen as usize];
            let e = t.edges(p);
            band.prim[i] = t.prim;
            band.depth[i] = t.depth(&e);
            band.bary[i] = t.weights(&e);
        }
        while c < crossings.len() {
            flip(c, &mut inside, &mut flag);
            c += 1;
            counts.spans += u64::from(!inside.is_empty());
        }
        // Every triangle crosses a line an even number of times, so nothing is left inside.
        for k in inside.drain(..) {
            flag[k as usize] = false;
        }
        line_start = line_end;
    }
    counts
}
