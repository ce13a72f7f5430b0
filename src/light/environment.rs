//! Environment light: a uniform colour or an equirectangular radiance map at infinity, which rays
//! that leave the scene see, and which lights diffuse surfaces through seeded, importance-sampled
//! occlusion rays (cosine-weighted for a uniform colour, by the map's luminance for an image).
//!
//! The map's layout: +Y is up (the top row), the image's centre column looks towards −Z and a
//! quarter of the width to its right towards +X; `rotate` turns it about +Y.

use std::f32::consts::{PI, TAU};
use std::fmt;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::sampler::{PixelRng, concentric_disk, jittered_grid};

/// Default number of environment rays per shading point and camera sample.
pub const DEFAULT_ENVIRONMENT_SAMPLES: u32 = 16;
/// Most environment rays per shading point and camera sample.
pub const MAX_ENVIRONMENT_SAMPLES: u32 = 4096;

/// Radiance arriving from every direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// A colour or a map.
    pub radiance: EnvironmentRadiance,
    /// Occlusion rays per shading point and camera sample (stratified).
    pub samples: u32,
}

/// Where the radiance comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvironmentRadiance {
    /// The same radiance from every direction.
    Uniform(Vec3),
    /// An equirectangular image of linear radiance.
    Map(Arc<RadianceMap>),
}

/// One direction drawn for a shading point: where it goes and the weight that turns the
/// radiance seen along it into its share of k_d's term (L·cos θ/(π·pdf), over the count).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvironmentSample {
    /// Unit direction, world space.
    pub direction: Vec3,
    /// Radiance from that direction times its weight.
    pub radiance: Vec3,
}

impl Environment {
    /// The radiance arriving along unit direction `d` (seen looking along `d`).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        match &self.radiance {
            EnvironmentRadiance::Uniform(l) => *l,
            EnvironmentRadiance::Map(map) => map.lookup(d),
        }
    }

    /// Calls `each` for the environment directions lighting a point of unit normal `n`, drawn
    /// from `rng`: their weighted radiances average, unoccluded, to (1/π)∫L·cos θ dω over the
    /// hemisphere, so that k_d times it is the diffuse term (a white surface under a uniform
    /// radiance L is shaded exactly L).
    pub fn for_each_sample(
        &self,
        n: Vec3,
        rng: &mut PixelRng,
        mut each: impl FnMut(EnvironmentSample),
    ) {
        let count = self.samples.max(1);
        let share = 1.0 / count as f32;
        let (t, b) = n.any_orthonormal_pair();
        jittered_grid(rng, count, |u, _| match &self.radiance {
            EnvironmentRadiance::Uniform(l) => {
                // Malley: a uniform point of the disk lifted onto the hemisphere is
                // cosine-distributed, and L·cos/(π·cos/π) = L.
                let d = concentric_disk(u);
                let z = (1.0 - d.length_squared()).max(0.0).sqrt();
                let direction = (d.x * t + d.y * b + z * n).normalize_or_zero();
                each(EnvironmentSample {
                    direction,
                    radiance: *l * share,
                });
            }
            EnvironmentRadiance::Map(map) => {
                let (direction, pdf) = map.sample(u);
                let cos = direction.dot(n);
                if cos > 0.0 && pdf > 0.0 {
                    let weight = cos / (PI * pdf) * share;
                    each(EnvironmentSample {
                        direction,
                        radiance: map.lookup(direction) * weight,
                    });
                }
            }
        });
    }
}

/// An equirectangular radiance image with the tables that sample it in proportion to luminance
/// times sin θ (the solid angle a texel covers).
#[derive(Clone, PartialEq)]
pub struct RadianceMap {
    width: usize,
    height: usize,
    texels: Vec<Vec3>,
    /// Turn about +Y, radians.
    rotate: f32,
    /// Cumulative weights of the rows, normalised: `height + 1` entries from 0 to 1.
    rows: Vec<f32>,
    /// Per row, the cumulative weights of its texels, normalised: `width + 1` entries each.
    columns: Vec<f32>,
    /// Sum of all weights, for the density.
    total: f64,
}

impl fmt::Debug for RadianceMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "RadianceMap({}×{}, rotate {})",
            self.width, self.height, self.rotate
        )
    }
}

/// The luminance weights of linear RGB (Rec. 709).
fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

impl RadianceMap {
    /// A map of `width` × `height` linear radiance texels (row 0 at the top), turned `rotate`
    /// radians about +Y. `None` when the sizes disagree or a texel is negative or not finite.
    pub fn new(width: usize, height: usize, texels: Vec<Vec3>, rotate: f32) -> Option<RadianceMap> {
        if width == 0 || height == 0 || texels.len() != width * height {
            return None;
        }
        if texels
            .iter()
            .any(|t| !t.is_finite() || t.min_element() < 0.0)
        {
            return None;
        }
        let mut columns = Vec::with_capacity(height * (width + 1));
        let mut row_weights = Vec::with_capacity(height);
        for y in 0..height {
            let sin = (PI * (y as f32 + 0.5) / height as f32).sin();
            let start = columns.len();
            let mut sum = 0.0f64;
            columns.push(0.0);
            for x in 0..width {
                sum += f64::from(luminance(texels[y * width + x]) * sin);
                columns.push(sum as f32);
            }
            normalise(&mut columns[start..], sum);
            row_weights.push(sum);
        }
        let mut rows = Vec::with_capacity(height + 1);
        let mut total = 0.0f64;
        rows.push(0.0);
        for w in &row_weights {
            total += w;
            rows.push(total as f32);
        }
        normalise(&mut rows, total);
        Some(RadianceMap {
            width,
            height,
            texels,
            rotate,
            rows,
            columns,
            total,
        })
    }

    /// The texel seen looking along unit direction `d` (nearest, so the radiance is the
    /// piecewise-constant function the sampling tables describe).
    pub fn lookup(&self, d: Vec3) -> Vec3 {
        let (u, v) = self.uv(d);
        let x = ((u * self.width as f32) as usize).min(self.width - 1);
        let y = ((v * self.height as f32) as usize).min(self.height - 1);
        self.texels[y * self.width + x]
    }

    fn uv(&self, d: Vec3) -> (f32, f32) {
        let phi = d.x.atan2(-d.z) - self.rotate;
        let u = (phi / TAU + 0.5).rem_euclid(1.0);
        let v = d.y.clamp(-1.0, 1.0).acos() / PI;
        (u, v)
    }

    fn direction(&self, u: f32, v: f32) -> Vec3 {
        let phi = TAU * (u - 0.5) + self.rotate;
        let theta = PI * v;
        let s = theta.sin();
        Vec3::new(s * phi.sin(), theta.cos(), -s * phi.cos())
    }

    /// A direction drawn from the unit-square point `u` in proportion to luminance × sin θ, with
    /// its density per unit solid angle (0 for a black map).
    pub fn sample(&self, u: Vec2) -> (Vec3, f32) {
        if self.total <= 0.0 {
            return (Vec3::Y, 0.0);
        }
        let (y, fy) = invert(&self.rows, u.y);
        let row = &self.columns[y * (self.width + 1)..(y + 1) * (self.width + 1)];
        let (x, fx) = invert(row, u.x);
        let (su, sv) = (
            (x as f32 + fx) / self.width as f32,
            (y as f32 + fy) / self.height as f32,
        );
        let direction = self.direction(su, sv);
        (direction, self.density(x, y))
    }

    /// The density per unit solid angle with which [`RadianceMap::sample`] draws unit `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        if self.total <= 0.0 {
            return 0.0;
        }
        let (u, v) = self.uv(d);
        let x = ((u * self.width as f32) as usize).min(self.width - 1);
        let y = ((v * self.height as f32) as usize).min(self.height - 1);
        self.density(x, y)
    }

    /// The mean of the texels' radiance over the sphere (each weighted by its solid angle).
    pub fn mean(&self) -> Vec3 {
        let mut sum = Vec3::ZERO;
        let mut weight = 0.0;
        for y in 0..self.height {
            let sin = (PI * (y as f32 + 0.5) / self.height as f32).sin();
            for x in 0..self.width {
                sum += self.texels[y * self.width + x] * sin;
                weight += sin;
            }
        }
        if weight > 0.0 {
            sum / weight
        } else {
            Vec3::ZERO
        }
    }

    /// The density per unit solid angle of texel (x, y)'s directions.
    fn density(&self, x: usize, y: usize) -> f32 {
        let sin = (PI * (y as f32 + 0.5) / self.height as f32).sin();
        let weight = f64::from(luminance(self.texels[y * self.width + x]) * sin);
        // Per unit of the image's square, then per steradian (dω = 2π²·sin θ du dv).
        let per_square = weight * (self.width * self.height) as f64 / self.total;
        (per_square / (2.0 * f64::from(PI * PI) * f64::from(sin))) as f32
    }
}

/// Divides a cumulative table by its sum (a zero sum leaves an even table).
fn normalise(cdf: &mut [f32], sum: f64) {
    let n = cdf.len() - 1;
    for (i, c) in cdf.iter_mut().enumerate() {
        *c = if sum > 0.0 {
            (f64::from(*c) / sum) as f32
        } else {
            i as f32 / n as f32
        };
    }
    cdf[n] = 1.0;
}

/// The bin of a cumulative table that `u` falls in, and where in it (0..1).
fn invert(cdf: &[f32], u: f32) -> (usize, f32) {
    let bins = cdf.len() - 1;
    let i = cdf.partition_point(|&c| c <= u).clamp(1, bins) - 1;
    let width = cdf[i + 1] - cdf[i];
    let f = if width > 0.0 {
        ((u - cdf[i]) / width).clamp(0.0, 1.0 - f32::EPSILON)
    } else {
        0.5
    };
    (i, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient_map() -> RadianceMap {
        let (w, h) = (64, 32);
        let texels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                Vec3::new(
                    1.0 + x as f32,
                    0.5 + y as f32 * 0.1,
                    if x == 7 { 50.0 } else { 0.2 },
                )
            })
            .collect();
        RadianceMap::new(w, h, texels, 0.3).unwrap()
    }

    #[test]
    fn directions_and_texels_round_trip() {
        let map = gradient_map();
        for k in 0..200 {
            let u = (k as f32 * 0.618_034).fract();
            let v = 0.02 + 0.96 * (k as f32 * 0.414_213).fract();
            let d = map.direction(u, v);
            assert!((d.length() - 1.0).abs() < 1e-5);
            let (u2, v2) = map.uv(d);
            let du = (u2 - u).abs().min(1.0 - (u2 - u).abs());
            assert!(du < 1e-4 && (v2 - v).abs() < 1e-4, "{u},{v} -> {u2},{v2}");
        }
        // The centre of an unturned map looks along −Z, a quarter to the right along +X.
        let plain = RadianceMap::new(4, 2, vec![Vec3::ONE; 8], 0.0).unwrap();
        assert!((plain.direction(0.5, 0.5) - Vec3::NEG_Z).length() < 1e-6);
        assert!((plain.direction(0.75, 0.5) - Vec3::X).length() < 1e-6);
        assert!((plain.direction(0.5, 0.0) - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn the_density_integrates_to_one_and_matches_the_drawn_texels() {
        let map = gradient_map();
        // ∫ p dω over the sphere, by the texels' solid angles.
        let mut integral = 0.0f64;
        for y in 0..map.height {
            let (v0, v1) = (
                y as f64 / map.height as f64,
                (y + 1) as f64 / map.height as f64,
            );
            let band = 2.0
                * std::f64::consts::PI
                * ((std::f64::consts::PI * v0).cos() - (std::f64::consts::PI * v1).cos())
                / map.width as f64;
            for x in 0..map.width {
                integral += f64::from(map.density(x, y)) * band;
            }
        }
        assert!((integral - 1.0).abs() < 2e-3, "{integral}");
        // The bright column x = 7 is drawn about as often as its weight says.
        let mut hits = 0;
        let n = 20_000;
        for k in 0..n {
            let u = Vec2::new((k as f32 + 0.5) / n as f32, (k as f32 * 0.618_034).fract());
            let (d, _) = map.sample(u);
            let (su, _) = map.uv(d);
            hits += usize::from((su * map.width as f32) as usize == 7);
        }
        let share = hits as f64 / n as f64;
        let expected: f64 = (0..map.height)
            .map(|y| {
                f64::from(map.columns[y * 65 + 8] - map.columns[y * 65 + 7])
                    * f64::from(map.rows[y + 1] - map.rows[y])
            })
            .sum();
        assert!(
            (share - expected).abs() < 0.01,
            "{share} against {expected}"
        );
    }
}
