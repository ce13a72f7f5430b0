//! What a group of emitters can send towards a point, bounded: their box, their power, and the
//! cone of their emission (the normals within `theta_o` of an axis, each point emitting within
//! `theta_e` of its normal), the bounds a light tree keeps at every node. From them the
//! importance of the group at a shading point: an estimate of its light there that is never 0
//! where one of its emitters could light the point (the cone and distance are taken at their
//! most favourable over the box), so sampling by it stays unbiased. The bounds and the cosine-
//! weighted cone measure follow Conty Estevez and Kulla, "Importance Sampling of Many Lights with
//! Adaptive Tree Splitting" (2018), as pbrt-v4's light BVH uses them.

use std::f32::consts::{FRAC_PI_2, PI};

use glam::Vec3;

use crate::geometry::bounds::Bounds;

/// Angles are widened by this much (radians) against rounding, so a bound stays a bound.
const SLACK: f32 = 1e-4;

/// The smallest factor an emitter that can reach a point keeps (a grazing light is not 0).
const FLOOR: f32 = 1e-3;

/// Bounds on the emission of one emitter or of a group of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmissionBounds {
    /// Where the emitters are.
    pub bounds: Bounds,
    /// Their power (an estimate, ≥ 0).
    pub power: f32,
    /// The unit axis of the normals' cone.
    pub axis: Vec3,
    /// The half-angle of the normals' cone about `axis` (π: any direction).
    pub theta_o: f32,
    /// How far from its normal a point emits (π/2 for a Lambertian surface, 0 for a spot).
    pub theta_e: f32,
    /// Whether the emitters shine from both sides of their normal.
    pub two_sided: bool,
    /// cos θo, sin θo and cos(θe + slack), kept for [`EmissionBounds::importance`].
    trig: [f32; 3],
}

impl EmissionBounds {
    /// A point emitting in every direction (a point light, an isotropic area light's points).
    pub fn everywhere(bounds: Bounds, power: f32) -> EmissionBounds {
        EmissionBounds {
            bounds,
            power,
            axis: Vec3::Z,
            theta_o: PI,
            theta_e: FRAC_PI_2,
            two_sided: false,
            trig: [0.0; 3],
        }
        .cached()
    }

    /// A spot light at `p` shining along unit `direction` within the cone of cosine `cos_outer`.
    pub fn spot(p: Vec3, direction: Vec3, cos_outer: f32, power: f32) -> EmissionBounds {
        EmissionBounds {
            bounds: Bounds { min: p, max: p },
            power,
            axis: direction,
            theta_o: cos_outer.clamp(-1.0, 1.0).acos(),
            theta_e: 0.0,
            two_sided: false,
            trig: [0.0; 3],
        }
        .cached()
    }

    /// A flat Lambertian emitter facing unit `normal` (both ways if `two_sided`).
    pub fn surface(bounds: Bounds, normal: Vec3, two_sided: bool, power: f32) -> EmissionBounds {
        EmissionBounds {
            bounds,
            power,
            axis: normal,
            theta_o: 0.0,
            theta_e: FRAC_PI_2,
            two_sided,
            trig: [0.0; 3],
        }
        .cached()
    }

    /// The bounds of both groups.
    pub fn union(&self, other: &EmissionBounds) -> EmissionBounds {
        let (axis, theta_o) = cone_union((self.axis, self.theta_o), (other.axis, other.theta_o));
        EmissionBounds {
            bounds: Bounds {
                min: self.bounds.min.min(other.bounds.min),
                max: self.bounds.max.max(other.bounds.max),
            },
            power: self.power + other.power,
            axis,
            theta_o,
            theta_e: self.theta_e.max(other.theta_e),
            two_sided: self.two_sided || other.two_sided,
            trig: [0.0; 3],
        }
        .cached()
    }

    /// The bounds with their cosines computed.
    fn cached(mut self) -> EmissionBounds {
        let (sin_o, cos_o) = self.theta_o.sin_cos();
        self.trig = [cos_o, sin_o, (self.theta_e + SLACK).min(PI).cos()];
        self
    }

    /// The measure of the directions the group emits into, weighted by the cosine beyond the
    /// normals' cone: 2π(1 − cos θo) + π/2·(2θw sin θo − cos(θo − 2θw) − 2θo sin θo + cos θo),
    /// θw = min(θo + θe, π). The tree's build weighs splits by it.
    pub fn cone_measure(&self) -> f32 {
        let (o, w) = (self.theta_o, (self.theta_o + self.theta_e).min(PI));
        let (sin_o, cos_o) = o.sin_cos();
        2.0 * PI * (1.0 - cos_o)
            + FRAC_PI_2 * (2.0 * w * sin_o - (o - 2.0 * w).cos() - 2.0 * o * sin_o + cos_o)
    }

    /// The group's importance at `p`, whose surface has unit normal `n` (zero: a point in a
    /// medium, lit from every side): power × the most favourable emission cosine × the most
    /// favourable receiving cosine / the squared distance (no less than the box's half-diagonal
    /// squared); 0 only where no emitter of the group can send light to `p`.
    pub fn importance(&self, p: Vec3, n: Vec3) -> f32 {
        if self.power <= 0.0 {
            return 0.0;
        }
        let radius = self.bounds.radius();
        let to = p - self.bounds.center();
        let dist2 = to.length_squared();
        let d2 = dist2.max(radius * radius).max(f32::MIN_POSITIVE);
        // The box seen from p lies within θb of the direction to its centre (all around when p
        // is inside its sphere). Angles are subtracted through their cosines and sines.
        let (wi, cos_b, sin_b) = if dist2 <= radius * radius || dist2 == 0.0 {
            (self.axis, -1.0, 0.0)
        } else {
            let dist = dist2.sqrt();
            let sin_b = (radius * (1.0 + SLACK) / dist).min(1.0);
            (to / dist, (1.0 - sin_b * sin_b).sqrt(), sin_b)
        };
        let [cos_o, sin_o, cos_e] = self.trig;
        let cos_w = self.axis.dot(wi).clamp(-1.0, 1.0);
        let cos_w = if self.two_sided { cos_w.abs() } else { cos_w };
        // θ' = max(0, θw − θo − θb), as its cosine.
        let cos_theta = match minus((cos_w, cos_o, sin_o)) {
            Some(x) => minus((x.0, cos_b, sin_b)).map_or(1.0, |(c, _)| c),
            None => 1.0,
        };
        if cos_theta < cos_e {
            return 0.0;
        }
        let emitted = cos_theta.max(FLOOR);
        let received = if n == Vec3::ZERO {
            1.0
        } else {
            let cos_i = n.dot(wi).abs().min(1.0);
            minus((cos_i, cos_b, sin_b)).map_or(1.0, |(c, _)| c.max(FLOOR))
        };
        self.power * emitted * received / d2
    }
}

/// cos and sin of θa − θb from cos θa, cos θb and sin θb (θa, θb ∈ [0, π]); `None` where
/// θa ≤ θb (the difference clamps to 0).
fn minus((cos_a, cos_b, sin_b): (f32, f32, f32)) -> Option<(f32, f32)> {
    if cos_a >= cos_b {
        return None;
    }
    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
    Some((cos_a * cos_b + sin_a * sin_b, sin_a * cos_b - cos_a * sin_b))
}

/// The smallest cone (axis, half-angle) holding cones `a` and `b`.
fn cone_union(a: (Vec3, f32), b: (Vec3, f32)) -> (Vec3, f32) {
    if a.1 >= PI || b.1 >= PI {
        return (a.0, PI);
    }
    let between = a.0.dot(b.0).clamp(-1.0, 1.0).acos();
    if between + b.1 <= a.1 {
        return a;
    }
    if between + a.1 <= b.1 {
        return b;
    }
    let half = 0.5 * (a.1 + between + b.1) + SLACK;
    if half >= PI {
        return (a.0, PI);
    }
    let Some(towards) = (b.0 - a.0 * a.0.dot(b.0)).try_normalize() else {
        return (a.0, PI);
    };
    let (sin, cos) = (half - a.1).sin_cos();
    ((a.0 * cos + towards * sin).normalize(), half)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit directions spread over the sphere.
    fn directions(n: usize) -> Vec<Vec3> {
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
                let phi = 2.399_963 * i as f32;
                let r = (1.0 - z * z).sqrt();
                Vec3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect()
    }

    #[test]
    fn a_union_of_cones_holds_both() {
        let dirs = directions(60);
        for (i, &a) in dirs.iter().enumerate() {
            for &b in &dirs[i..] {
                for (ta, tb) in [(0.0, 0.0), (0.3, 0.1), (1.2, 0.0), (0.0, 2.0)] {
                    let (axis, half) = cone_union((a, ta), (b, tb));
                    for (d, t) in [(a, ta), (b, tb)] {
                        let off = axis.dot(d).clamp(-1.0, 1.0).acos();
                        assert!(half >= PI || off + t <= half + 1e-3, "{a} {b} {ta} {tb}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_cone_measure_of_a_lambertian_surface_is_pi_and_of_a_point_light_4_pi() {
        let b = Bounds::EMPTY;
        let flat = EmissionBounds::surface(b, Vec3::Z, false, 1.0);
        assert!(
            (flat.cone_measure() - PI).abs() < 1e-5,
            "{}",
            flat.cone_measure()
        );
        let point = EmissionBounds::everywhere(b, 1.0);
        assert!((point.cone_measure() - 4.0 * PI).abs() < 1e-4);
    }

    #[test]
    fn importance_vanishes_only_behind_a_one_sided_emitter() {
        let quad = Bounds {
            min: Vec3::new(-1.0, -1.0, 0.0),
            max: Vec3::new(1.0, 1.0, 0.0),
        };
        let light = EmissionBounds::surface(quad, Vec3::Z, false, 1.0);
        for d in directions(400) {
            let p = 3.0 * d;
            let importance = light.importance(p, Vec3::ZERO);
            // Every point above the quad's plane is lit by it; well behind it nothing is (the
            // bound is conservative between: near the plane's far side it may not be 0).
            if p.z > 0.0 {
                assert!(importance > 0.0, "{p}");
            }
            if d.z < -0.9 {
                assert_eq!(importance, 0.0, "{p}");
            }
        }
        let both = EmissionBounds::surface(quad, Vec3::Z, true, 1.0);
        assert!(both.importance(Vec3::new(0.0, 0.0, -2.0), Vec3::ZERO) > 0.0);
        // A point just above the quad's rim at its plane's height is still lit by the quad's
        // far part: not 0.
        assert!(light.importance(Vec3::new(1.5, 0.0, 1e-3), Vec3::ZERO) > 0.0);
        let spot = EmissionBounds::spot(Vec3::ZERO, -Vec3::Z, 0.9, 1.0);
        assert!(spot.importance(Vec3::new(0.0, 0.0, -2.0), Vec3::ZERO) > 0.0);
        assert_eq!(spot.importance(Vec3::new(0.0, 2.0, -2.0), Vec3::ZERO), 0.0);
    }

    #[test]
    fn a_group_lights_a_point_its_centre_does_not_face() {
        // Quad A on the floor faces up; quad B faces up too, 10 above. From p, 20 away at
        // height 4, the group's centre (height 5) lies above: the cone's axis points away from
        // p there, yet A, below p, lights it.
        let quad = |z: f32| Bounds {
            min: Vec3::new(-1.0, -1.0, z),
            max: Vec3::new(1.0, 1.0, z),
        };
        let a = EmissionBounds::surface(quad(0.0), Vec3::Z, false, 1.0);
        let b = EmissionBounds::surface(quad(10.0), Vec3::Z, false, 1.0);
        let group = a.union(&b);
        let p = Vec3::new(20.0, 0.0, 4.0);
        assert!(a.importance(p, Vec3::ZERO) > 0.0);
        assert!(group.importance(p, Vec3::ZERO) > 0.0);
        // Taking the cone at the centre's direction alone (no allowance for the box's extent)
        // finds nothing there: sampling by it would never draw A at p.
        let to = (p - group.bounds.center()).normalize();
        let naive = group.axis.dot(to).acos() - group.theta_o;
        assert!(naive > group.theta_e, "{naive}");
    }
}
