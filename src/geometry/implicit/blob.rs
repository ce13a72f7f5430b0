//! POV-Ray's `blob` (metaballs): spherical components, each adding strength·(1 − (r/R)²)² to the
//! field within its radius R (r the distance from its centre), the solid being where the field
//! exceeds the threshold.
//!
//! Along a line the field is a piecewise quartic in the distance s from a piece's start: the
//! chords of the components' spheres cut the line into pieces, on each of which the same
//! components are active, and their quartics add. Each piece's roots come from the bracketing
//! quartic solver ([`crate::geometry::quartic`]), so every crossing is exact to the rounding
//! of the polynomial. A small BVH over the components' spheres ([`super::tree`]) picks the
//! components the line meets.

use glam::DVec3;

use super::tree::SphereTree;
use crate::geometry::quartic::roots_in;

/// One spherical component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Component {
    /// Centre.
    pub center: DVec3,
    /// Radius of influence (> 0).
    pub radius: f64,
    /// Strength (may be negative: it then takes away from the field).
    pub strength: f64,
}

impl Component {
    /// The component's field at `p`.
    fn field(&self, p: DVec3) -> f64 {
        let g = 1.0 - (p - self.center).length_squared() / (self.radius * self.radius);
        if g > 0.0 { self.strength * g * g } else { 0.0 }
    }

    /// The field's gradient at `p`.
    fn gradient(&self, p: DVec3) -> DVec3 {
        let r2 = self.radius * self.radius;
        let g = 1.0 - (p - self.center).length_squared() / r2;
        if g > 0.0 {
            (p - self.center) * (-4.0 * self.strength * g / r2)
        } else {
            DVec3::ZERO
        }
    }

    /// The coefficients (of s⁰ … s⁴) of the field along p + s·u (u a unit vector).
    fn quartic(&self, p: DVec3, u: DVec3) -> [f64; 5] {
        let w = p - self.center;
        let inv = 1.0 / (self.radius * self.radius);
        let (a0, a1, a2) = (1.0 - w.length_squared() * inv, -2.0 * w.dot(u) * inv, -inv);
        let k = self.strength;
        [
            k * a0 * a0,
            k * 2.0 * a0 * a1,
            k * (a1 * a1 + 2.0 * a0 * a2),
            k * 2.0 * a1 * a2,
            k * a2 * a2,
        ]
    }
}

/// A blob in its own coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Blob {
    /// The components.
    pub components: Vec<Component>,
    /// The field's value on the surface (> 0).
    pub threshold: f64,
    tree: SphereTree,
}

impl Blob {
    /// The blob of `components` at `threshold`.
    pub fn new(components: Vec<Component>, threshold: f64) -> Blob {
        let spheres: Vec<(DVec3, f64)> = components.iter().map(|c| (c.center, c.radius)).collect();
        Blob {
            tree: SphereTree::new(&spheres),
            components,
            threshold,
        }
    }

    /// What is wrong with the numbers, if anything.
    pub fn check(&self) -> Result<(), String> {
        if !(self.threshold.is_finite() && self.threshold > 0.0) {
            return Err(format!(
                "the threshold must be > 0 (found {})",
                self.threshold
            ));
        }
        if !self.components.iter().any(|c| c.strength > 0.0) {
            return Err(
                "no component has a strength > 0: the field never reaches the threshold"
                    .to_string(),
            );
        }
        for (i, c) in self.components.iter().enumerate() {
            let fine = c.center.is_finite() && c.radius.is_finite() && c.radius > 0.0;
            if !(fine && c.strength.is_finite()) {
                return Err(format!(
                    "component {}: needs a finite centre and strength and a radius > 0",
                    i + 1
                ));
            }
        }
        Ok(())
    }

    /// The field at `p`.
    pub fn field(&self, p: DVec3) -> f64 {
        self.components.iter().map(|c| c.field(p)).sum()
    }

    /// The field's gradient at `p`.
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        self.components.iter().map(|c| c.gradient(p)).sum()
    }

    /// Whether `p` lies inside (field > threshold).
    pub fn contains(&self, p: DVec3) -> bool {
        self.field(p) > self.threshold
    }

    /// A box around every component that adds to the field.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let adding = self.components.iter().filter(|c| c.strength > 0.0);
        adding.fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), c| {
            (lo.min(c.center - c.radius), hi.max(c.center + c.radius))
        })
    }

    /// Appends to `out` every t where the line o + t·d crosses the surface.
    pub fn crossings(&self, o: DVec3, d: DVec3, out: &mut Vec<f64>) {
        let len = d.length();
        if !(len > 0.0 && len.is_finite()) {
            return;
        }
        let u = d / len;
        // (s_in, s_out, component) of every component whose sphere the line meets.
        let mut chords: Vec<(f64, f64, usize)> = Vec::new();
        self.tree.visit(o, u, &mut |i| {
            let c = &self.components[i];
            let mid = (c.center - o).dot(u);
            let off = (o + mid * u - c.center).length_squared();
            let half = (c.radius * c.radius - off).sqrt();
            if half > 0.0 {
                chords.push((mid - half, mid + half, i));
            }
        });
        let mut cuts: Vec<f64> = chords.iter().flat_map(|&(a, b, _)| [a, b]).collect();
        cuts.sort_unstable_by(f64::total_cmp);
        cuts.dedup();
        for piece in cuts.windows(2) {
            self.piece_roots(o, u, (piece[0], piece[1]), &chords, &mut |s| {
                out.push(s / len)
            });
        }
    }

    /// The roots on the piece [s0, s1] of the line o + s·u, where the components of `chords`
    /// whose chord covers the piece are active.
    fn piece_roots(
        &self,
        o: DVec3,
        u: DVec3,
        (s0, s1): (f64, f64),
        chords: &[(f64, f64, usize)],
        found: &mut impl FnMut(f64),
    ) {
        let mid = 0.5 * (s0 + s1);
        let start = o + s0 * u;
        let mut sum = [-self.threshold, 0.0, 0.0, 0.0, 0.0];
        for &(a, b, i) in chords {
            if a <= mid && mid <= b {
                let q = self.components[i].quartic(start, u);
                for k in 0..5 {
                    sum[k] += q[k];
                }
            }
        }
        let mut degree = 4;
        while degree > 0 && sum[degree] == 0.0 {
            degree -= 1;
        }
        for &s in roots_in(&sum[..=degree], 0.0, s1 - s0).as_slice() {
            found(s0 + s);
        }
    }
}
