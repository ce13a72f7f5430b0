//! Warnock's area subdivision, as the lecture describes it, over one band of rows. For an area
//! every polygon is surrounding, intersecting, contained or disjoint. All disjoint: the
//! background. One polygon intersecting or contained: that polygon where it covers, the
//! background elsewhere. One surrounding: its colour. Several, one surrounding and in front of
//! all others over the whole area: its colour. Otherwise the area splits in four, down to the
//! sample size, where the nearest polygon at the sample wins. Polygons whose planes cross inside
//! an area fail the "in front of all others" test, so they force subdivision.

use glam::DVec2;

use super::triangle::ScreenTriangle;
use super::zbuffer::Band;

/// What the area subdivision did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AreaCounts {
    /// Areas examined.
    pub areas: u64,
    /// Areas split in four.
    pub subdivided: u64,
    /// Areas decided sample by sample (down to the sample size).
    pub leaves: u64,
}

/// How a polygon (the fan of triangles one clipped source triangle became) that is not disjoint
/// from an area lies against it (disjoint triangles are dropped first, see [`disjoint`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Relation {
    /// The area lies inside the polygon.
    Surrounding,
    /// The polygon lies inside the area.
    Contained,
    /// Partly in, partly out.
    Intersecting,
}

/// An axis-aligned area of raster space, corners included.
#[derive(Clone, Copy, Debug)]
struct Area {
    min: DVec2,
    max: DVec2,
}

impl Area {
    fn corners(&self) -> [DVec2; 4] {
        [
            self.min,
            DVec2::new(self.max.x, self.min.y),
            DVec2::new(self.min.x, self.max.y),
            self.max,
        ]
    }
}

/// True when the triangle and the area have no point in common.
fn disjoint(t: &ScreenTriangle, area: &Area) -> bool {
    let (lo, hi) = t.bounds();
    if hi.x < area.min.x || hi.y < area.min.y || lo.x > area.max.x || lo.y > area.max.y {
        return true;
    }
    // An edge with the whole area strictly on its outer side separates them.
    let edges = area.corners().map(|c| t.edges(c));
    (0..3).any(|k| edges.iter().all(|e| e[k] < 0.0))
}

/// The nearest reversed depth a polygon can have inside the area: its plane at the area's
/// corners bounds it, and so do its own vertices.
fn nearest_possible(t: &ScreenTriangle, area: &Area) -> f64 {
    let on_plane = area
        .corners()
        .map(|c| t.plane_depth(c))
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    let at_vertices =
        t.v.iter()
            .map(|v| v.depth)
            .fold(f64::NEG_INFINITY, f64::max);
    on_plane.min(at_vertices)
}

/// The farthest reversed depth of a surrounding polygon over the area (its plane at the corners).
fn farthest_over(t: &ScreenTriangle, area: &Area) -> f64 {
    area.corners()
        .map(|c| t.plane_depth(c))
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

/// Subdivision stops at this depth even if distinct samples remain (positions closer than
/// 2^-48 of the area apart), and decides them one by one.
const MAX_LEVELS: u32 = 48;

struct Subdivision<'p, 'b, 'c> {
    polygons: &'p [ScreenTriangle],
    band: &'b mut Band<'c>,
    counts: AreaCounts,
}

impl Subdivision<'_, '_, '_> {
    fn set(&mut self, i: u32, t: &ScreenTriangle) {
        let i = i as usize;
        let e = t.edges(self.band.positions[i]);
        self.band.prim[i] = t.prim;
        self.band.depth[i] = t.depth(&e);
        self.band.bary[i] = t.weights(&e);
    }

    /// The sample-size case: at each sample the nearest covering polygon (the z-buffer's
    /// comparison: reversed depth, ties to the lower primitive id).
    fn per_sample(&mut self, samples: &[u32], relevant: &[u32]) {
        self.counts.leaves += 1;
        for &i in samples {
            let p = self.band.positions[i as usize];
            let mut best: Option<(f32, u32)> = None;
            for &k in relevant {
                let t = &self.polygons[k as usize];
                let e = t.edges(p);
                if !t.covers(&e) {
                    continue;
                }
                let depth = t.depth(&e);
                let nearer = best.is_none_or(|(d, b)| {
                    depth > d || (depth == d && t.prim < self.polygons[b as usize].prim)
                });
                if nearer {
                    best = Some((depth, k));
                }
            }
            if let Some((_, k)) = best {
                let t = self.polygons[k as usize];
                self.set(i, &t);
            }
        }
    }

    /// Gives every sample of the area the polygon made of the fan triangles `members`, each
    /// sample through the member that covers it.
    fn fill(&mut self, samples: &[u32], members: &[u32]) {
        for &i in samples {
            let p = self.band.positions[i as usize];
            let covering = members.iter().find(|&&k| {
                let t = &self.polygons[k as usize];
                t.covers(&t.edges(p))
            });
            match covering {
                Some(&k) => {
                    let t = self.polygons[k as usize];
                    self.set(i, &t);
                }
                None => self.per_sample(&[i], members),
            }
        }
    }

    /// How the polygon of fan triangles `members` (none of them disjoint) lies against `area`.
    fn relation(&self, members: &[u32], area: &Area) -> Relation {
        let triangles = || members.iter().map(|&k| &self.polygons[k as usize]);
        // Surrounding: the fan covers the four corners (the polygon is convex).
        let surrounds = area
            .corners()
            .iter()
            .all(|&c| triangles().any(|t| t.covers(&t.edges(c))));
        if surrounds {
            return Relation::Surrounding;
        }
        let inside = triangles().all(|t| {
            let (lo, hi) = t.bounds();
            lo.cmpge(area.min).all() && hi.cmple(area.max).all()
        });
        if inside {
            Relation::Contained
        } else {
            Relation::Intersecting
        }
    }

    fn area(&mut self, area: Area, samples: Vec<u32>, candidates: &[u32], level: u32) {
        self.counts.areas += 1;
        // The polygons that are not disjoint, each as the triangles of its fan that are not.
        let mut relevant = Vec::new();
        let mut groups: Vec<(u32, Vec<u32>)> = Vec::new();
        for &k in candidates {
            let t = &self.polygons[k as usize];
            if disjoint(t, &area) {
                continue;
            }
            relevant.push(k);
            match groups.last_mut() {
                Some((polygon, members)) if *polygon == t.polygon => members.push(k),
                _ => groups.push((t.polygon, vec![k])),
            }
        }
        // All disjoint: the background, which the band already holds.
        if groups.is_empty() {
            return;
        }
        let relations: Vec<Relation> = groups
            .iter()
            .map(|(_, members)| self.relation(members, &area))
            .collect();
        // One polygon: a surrounding one gives the whole area its colour; an intersecting or
        // contained one is seen where it covers, the background elsewhere.
        if groups.len() == 1 {
            let members = &groups[0].1;
            match relations[0] {
                Relation::Surrounding => self.fill(&samples, members),
                _ => self.per_sample(&samples, members),
            }
            return;
        }
        // Several: a surrounding polygon in front of all the others over the whole area.
        let front = groups
            .iter()
            .zip(&relations)
            .find(|((polygon, members), r)| {
                if **r != Relation::Surrounding {
                    return false;
                }
                let far = farthest_over(&self.polygons[members[0] as usize], &area);
                relevant
                    .iter()
                    .filter(|&&k| self.polygons[k as usize].polygon != *polygon)
                    .all(|&k| far > nearest_possible(&self.polygons[k as usize], &area))
            });
        if let Some(((_, members), _)) = front {
            let members = members.clone();
            self.fill(&samples, &members);
            return;
        }
        // Down to the sample size: one sample position left (or no way to split further).
        let first = self.band.positions[samples[0] as usize];
        let one_position = samples
            .iter()
            .all(|&i| self.band.positions[i as usize] == first);
        if one_position || level >= MAX_LEVELS {
            self.per_sample(&samples, &relevant);
            return;
        }
        self.counts.subdivided += 1;
        let mid = 0.5 * (area.min + area.max);
        let mut quarters: [Vec<u32>; 4] = Default::default();
        for &i in &samples {
            let p = self.band.positions[i as usize];
            quarters[usize::from(p.x >= mid.x) + 2 * usize::from(p.y >= mid.y)].push(i);
        }
        drop(samples);
        for (q, part) in quarters.into_iter().enumerate() {
            if part.is_empty() {
                continue;
            }
            let (right, lower) = (q % 2 == 1, q >= 2);
            let quarter = Area {
                min: DVec2::new(
                    if right { mid.x } else { area.min.x },
                    if lower { mid.y } else { area.min.y },
                ),
                max: DVec2::new(
                    if right { area.max.x } else { mid.x },
                    if lower { area.max.y } else { mid.y },
                ),
            };
            self.area(quarter, part, &relevant, level + 1);
        }
    }
}

/// Resolves the samples of `band` against `polygons` (the band's screen triangles).
pub(super) fn subdivide_band(polygons: &[ScreenTriangle], band: &mut Band) -> AreaCounts {
    let positions = band.positions;
    if positions.is_empty() {
        return AreaCounts::default();
    }
    let (min, max) = positions.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let mut work = Subdivision {
        polygons,
        band,
        counts: AreaCounts::default(),
    };
    let all: Vec<u32> = (0..polygons.len() as u32).collect();
    work.area(
        Area { min, max },
        (0..positions.len() as u32).collect(),
        &all,
        0,
    );
    work.counts
}
