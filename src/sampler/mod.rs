//! Seeded, stratified pixel sample positions. Each pixel's samples depend only on (seed, pixel,
//! sample index), never on which thread renders it, so the image bytes do not depend on the
//! thread count.
//!
//! The path integrator draws its numbers through a [`PathSampler`]: Owen-scrambled Sobol'
//! ([`sobol`], the default) or independent numbers from the sample's [`PixelRng`].

pub mod sobol;

use std::f32::consts::FRAC_PI_4;

use glam::{DVec2, Vec2};

use crate::sampler::sobol::SobolSample;

/// Where the path integrator's numbers come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SamplerKind {
    /// Owen-scrambled Sobol', padded per dimension.
    #[default]
    Sobol,
    /// Independent uniform numbers.
    Independent,
}

impl SamplerKind {
    /// The name used on the command line and in scene files.
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Sobol => "sobol",
            SamplerKind::Independent => "independent",
        }
    }

    /// The sampler of a name.
    pub fn from_name(name: &str) -> Option<SamplerKind> {
        [SamplerKind::Sobol, SamplerKind::Independent]
            .into_iter()
            .find(|k| k.name() == name)
    }
}

/// Which camera sample a number is for: the pixel, the sample's index and the pixel's count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleId {
    /// The pixel (image coordinates).
    pub pixel: (u32, u32),
    /// The sample's index among the pixel's.
    pub index: u32,
    /// How many samples the pixel takes.
    pub count: u32,
}

/// The numbers of one camera sample's path, asked for by dimension: a path gives each use at
/// each bounce its own dimension, so a use's numbers do not shift when another draws more.
#[derive(Clone, Debug)]
pub enum PathSampler {
    /// Sobol' points; the dimension picks the scramble and shuffle.
    Sobol(SobolSample),
    /// The sample's generator, drawn from in order (the dimension is not needed).
    Independent(PixelRng),
}

impl PathSampler {
    /// The sampler of kind `kind` for sample `id` under `seed`.
    pub fn new(kind: SamplerKind, seed: u64, id: SampleId) -> PathSampler {
        match kind {
            SamplerKind::Sobol => {
                PathSampler::Sobol(SobolSample::new(seed, id.pixel, id.index, id.count))
            }
            SamplerKind::Independent => PathSampler::Independent(sample_rng(seed, id)),
        }
    }

    /// A number in [0, 1) for dimension `dim`.
    pub fn get_1d(&mut self, dim: u32) -> f32 {
        match self {
            PathSampler::Sobol(s) => s.get_1d(dim),
            PathSampler::Independent(rng) => rng.next_f32(),
        }
    }

    /// A point of [0, 1)² for dimensions `dim` and `dim + 1`.
    pub fn get_2d(&mut self, dim: u32) -> Vec2 {
        match self {
            PathSampler::Sobol(s) => s.get_2d(dim),
            PathSampler::Independent(rng) => Vec2::new(rng.next_f32(), rng.next_f32()),
        }
    }
}

/// The generator of camera sample `id` under `seed`: a function of the seed, the pixel and the
/// index only, so the bytes do not depend on which thread shades it.
pub fn sample_rng(seed: u64, id: SampleId) -> PixelRng {
    PixelRng::new(seed, id.pixel.0, id.pixel.1).stream(u64::from(id.index))
}

/// The reconstruction filter, applied by placing samples with the filter's distribution
/// (filter importance sampling: every sample then has weight 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PixelFilter {
    /// Box of width 1 pixel: samples uniform over the pixel.
    Box,
    /// Tent (triangle) of radius 1 pixel.
    #[default]
    Tent,
}

/// Where the samples of a pixel go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SamplePattern {
    /// Seeded stratified samples warped through the reconstruction filter.
    #[default]
    Stratified,
    /// The pixel centre plus a regular k×k grid (spp = 1 + k², equal weights): POV-Ray's
    /// `+AM1 +R2 -J` pattern at spp = 5 (centre and the four points at ±0.25 px).
    CenterGrid,
    /// Owen-scrambled Sobol' points warped through the filter: with 2^m samples a (0, m, 2)-net,
    /// one sample in every elementary box of the pixel (also 1 × 1/2^m strips, where a jittered
    /// grid leaves a row of √(2^m) samples to chance): the default of the path integrator with
    /// its Sobol' sampler.
    Sobol,
}

impl SamplePattern {
    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SamplePattern::Stratified => "stratified",
            SamplePattern::CenterGrid => "center-grid",
            SamplePattern::Sobol => "sobol",
        }
    }

    /// The pattern of a name.
    pub fn from_name(name: &str) -> Option<SamplePattern> {
        [
            SamplePattern::Stratified,
            SamplePattern::CenterGrid,
            SamplePattern::Sobol,
        ]
        .into_iter()
        .find(|p| p.name() == name)
    }

    /// Checks that the pattern can place `spp` samples.
    pub fn check(self, spp: u32) -> Result<(), String> {
        match self {
            SamplePattern::Stratified | SamplePattern::Sobol => Ok(()),
            SamplePattern::CenterGrid => {
                let k = center_grid_side(spp);
                if spp > 1 && k * k + 1 == spp {
                    Ok(())
                } else {
                    Err(format!(
                        "the center-grid pattern needs 1 + k² samples per pixel (2, 5, 10, 17, ...), not {spp}"
                    ))
                }
            }
        }
    }
}

fn center_grid_side(spp: u32) -> u32 {
    (f64::from(spp.saturating_sub(1))).sqrt().round() as u32
}

/// SplitMix64's finaliser: a bijective 64-bit mix.
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A small counter-based generator for one pixel.
#[derive(Clone, Debug)]
pub struct PixelRng {
    key: u64,
    counter: u64,
}

impl PixelRng {
    /// The generator of pixel (x, y) for `seed`.
    pub fn new(seed: u64, x: u32, y: u32) -> PixelRng {
        let key = mix64(seed ^ mix64((u64::from(y) << 32) | u64::from(x)));
        PixelRng { key, counter: 0 }
    }

    /// A uniform number in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        self.counter += 1;
        let bits = mix64(
            self.key
                .wrapping_add(self.counter.wrapping_mul(0x9e37_79b9_7f4a_7c15)),
        );
        (bits >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// An independent generator for `stream` of the same pixel: each camera sample and each
    /// use within it (lens, lights, environment) draws from its own stream, so adding one effect
    /// does not shift the numbers another sees.
    pub fn stream(&self, stream: u64) -> PixelRng {
        PixelRng {
            key: mix64(self.key ^ mix64(stream.wrapping_add(0x632b_e59b_d9b4_e019))),
            counter: 0,
        }
    }

    /// A uniform integer in [0, n).
    pub fn below(&mut self, n: u32) -> u32 {
        ((self.next_f32() as f64) * f64::from(n)) as u32 % n.max(1)
    }
}

/// Appends `n` stratified points of the unit square to `out`: a jittered k×k grid when n = k²,
/// else N-rooks (one point per row and per column of an n×n grid, columns shuffled).
pub fn stratified_unit_square(rng: &mut PixelRng, n: u32, out: &mut Vec<Vec2>) {
    let k = (n as f64).sqrt().round() as u32;
    if k * k == n {
        for j in 0..k {
            for i in 0..k {
                let u = (i as f32 + rng.next_f32()) / k as f32;
                let v = (j as f32 + rng.next_f32()) / k as f32;
                out.push(Vec2::new(u, v));
            }
        }
    } else {
        let mut columns: Vec<u32> = (0..n).collect();
        for i in (1..n as usize).rev() {
            columns.swap(i, rng.below(i as u32 + 1) as usize);
        }
        for (row, &column) in columns.iter().enumerate() {
            let u = (column as f32 + rng.next_f32()) / n as f32;
            let v = (row as f32 + rng.next_f32()) / n as f32;
            out.push(Vec2::new(u, v));
        }
    }
}

/// Calls `each(u, rng)` for `count` points of the unit square jittered on the most nearly
/// square k1 × k2 grid, row by row, drawing a point's two numbers from `rng` before `each`
/// (which may draw more) sees it: the stratified samples of area lights, the environment and
/// glossy lobes, without allocating.
pub fn jittered_grid(rng: &mut PixelRng, count: u32, mut each: impl FnMut(Vec2, &mut PixelRng)) {
    let (k1, k2) = grid_factors(count);
    for j in 0..k2 {
        for i in 0..k1 {
            let u = (i as f32 + rng.next_f32()) / k1 as f32;
            let v = (j as f32 + rng.next_f32()) / k2 as f32;
            each(Vec2::new(u, v), rng);
        }
    }
}

/// The most nearly square factorisation k1 × k2 = n (k1 ≤ k2).
fn grid_factors(n: u32) -> (u32, u32) {
    let n = n.max(1);
    let mut k1 = (f64::from(n)).sqrt() as u32;
    while k1 > 1 && !n.is_multiple_of(k1) {
        k1 -= 1;
    }
    let k1 = k1.max(1);
    (k1, n / k1)
}

/// Shirley and Chiu's concentric map from the unit square onto the unit disk (area-preserving,
/// so stratified squares stay stratified discs).
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, FRAC_PI_4 * (o.y / o.x))
    } else {
        (o.y, 2.0 * FRAC_PI_4 - FRAC_PI_4 * (o.x / o.y))
    };
    r * Vec2::new(theta.cos(), theta.sin())
}

/// The Sobol' dimension pair of the pixel positions: apart from every dimension a path takes.
const PIXEL_DIMENSION: u32 = u32::MAX;

fn tent_warp(u: f32) -> f32 {
    if u < 0.5 {
        (2.0 * u).sqrt() - 1.0
    } else {
        1.0 - (2.0 - 2.0 * u).sqrt()
    }
}

/// Fills `out` with `spp` sample offsets from the centre of pixel (x, y), in pixels.
///
/// One sample is exactly the centre. With [`SamplePattern::CenterGrid`] the centre comes first,
/// then the k×k grid. With [`SamplePattern::Sobol`] the unit square holds the pixel's Sobol'
/// points, warped through the filter. Otherwise the unit square is stratified — a jittered k×k grid when
/// spp = k², else N-rooks (one sample per row and per column of an spp×spp grid, columns
/// shuffled) — and each stratified point is warped through the filter.
pub fn pixel_offsets(
    seed: u64,
    (x, y): (u32, u32),
    spp: u32,
    (pattern, filter): (SamplePattern, PixelFilter),
    out: &mut Vec<Vec2>,
) {
    out.clear();
    if spp <= 1 {
        out.push(Vec2::ZERO);
        return;
    }
    if pattern == SamplePattern::CenterGrid {
        let k = center_grid_side(spp).max(1);
        out.push(Vec2::ZERO);
        for j in 0..k {
            for i in 0..k {
                let cell = |n: u32| (n as f32 + 0.5) / k as f32 - 0.5;
                out.push(Vec2::new(cell(i), cell(j)));
            }
        }
        return;
    }
    if pattern == SamplePattern::Sobol {
        out.extend(
            (0..spp).map(|i| SobolSample::new(seed, (x, y), i, spp).get_2d(PIXEL_DIMENSION)),
        );
    } else {
        let mut rng = PixelRng::new(seed, x, y);
        stratified_unit_square(&mut rng, spp, out);
    }
    for p in out.iter_mut() {
        *p = match filter {
            PixelFilter::Box => *p - Vec2::splat(0.5),
            PixelFilter::Tent => Vec2::new(tent_warp(p.x), tent_warp(p.y)),
        };
    }
}

/// The centre of pixel (x, y) in raster coordinates ((0, 0) is the image's top-left corner).
pub fn pixel_center(x: u32, y: u32) -> DVec2 {
    DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5)
}

/// Where the samples of every pixel go: how many, the seed and the pattern. The ray caster and
/// the rasterizer place theirs through this one description, so both see the same positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Samples {
    /// Samples per pixel.
    pub spp: u32,
    /// Seed of the pattern.
    pub seed: u64,
    /// Stratified or centre-and-grid.
    pub pattern: SamplePattern,
    /// Reconstruction filter the stratified samples are placed by.
    pub filter: PixelFilter,
}

impl Samples {
    /// One sample at each pixel centre.
    pub const CENTRES: Samples = Samples {
        spp: 1,
        seed: 0,
        pattern: SamplePattern::Stratified,
        filter: PixelFilter::Tent,
    };

    /// How far (pixels) a sample may lie from its pixel's centre.
    pub fn reach(&self) -> f64 {
        match (self.spp, self.pattern, self.filter) {
            (0 | 1, _, _) => 0.0,
            (_, SamplePattern::CenterGrid, _) | (_, _, PixelFilter::Box) => 0.5,
            (_, _, PixelFilter::Tent) => 1.0,
        }
    }

    /// Appends the raster positions of pixel (x, y)'s samples to `out`; `offsets` is scratch.
    pub fn place(&self, pixel: (u32, u32), offsets: &mut Vec<Vec2>, out: &mut Vec<DVec2>) {
        let spp = self.spp.max(1);
        pixel_offsets(self.seed, pixel, spp, (self.pattern, self.filter), offsets);
        let centre = pixel_center(pixel.0, pixel.1);
        out.extend(offsets.iter().map(|o| centre + o.as_dvec2()));
    }
}
