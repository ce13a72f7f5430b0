//! Owen-scrambled Sobol' samples, padded: every dimension (or pair of dimensions) a path asks
//! for is drawn from the first two dimensions of the Sobol' sequence — van der Corput's radical
//! inverse and the sequence's second dimension, which together are a (0, 2)-sequence in base 2 —
//! at the sample's index shuffled for that dimension, each coordinate scrambled by its own seed.
//! The seeds hash the pixel, the render's seed and the dimension, so neighbouring pixels and
//! different bounces are decorrelated (pbrt-v4's padded Sobol' sampler works this way), while
//! the samples of one pixel stay a stratified net in every pair of dimensions: with 2^m samples
//! per pixel each of the 2^m elementary boxes of any shape holds exactly one of them.
//!
//! The scramble is a nested uniform one of the hash-based kind (Laine and Karras 2011, Burley
//! 2020): each digit of the coordinate is flipped by a function of the digits above it and the
//! seed, so boxes map onto boxes and the net survives. The shuffle is a seeded permutation of
//! the sample indices 0..count (a bijection on the next power of two, walked until it lands in
//! range). Everything is a function of (seed, pixel, index, dimension): no state, no thread.

use glam::Vec2;

use crate::sampler::mix64;

/// The samples of one camera sample: its index among the pixel's `count`, and the pixel's key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SobolSample {
    key: u64,
    index: u32,
    count: u32,
    /// The shuffle's range, the next power of two from `count`, as a mask and its digits.
    mask: u32,
    digits: u32,
}

impl SobolSample {
    /// Sample `index` of `count` of pixel (x, y) under `seed`.
    pub fn new(seed: u64, (x, y): (u32, u32), index: u32, count: u32) -> SobolSample {
        let key = mix64(
            seed.wrapping_add(0x5851_f42d_4c95_7f2d) ^ mix64(u64::from(y) << 32 | u64::from(x)),
        );
        let count = count.max(index + 1);
        let digits = 32 - (count - 1).leading_zeros();
        SobolSample {
            key,
            index,
            count,
            mask: mask_of(digits),
            digits,
        }
    }

    /// The sample's index shuffled for the dimension of `seed`.
    fn shuffled(&self, seed: u64) -> u32 {
        shuffle_within(self.index, self.count, (self.mask, self.digits), seed)
    }

    /// The hash of dimension `dim` of this pixel.
    fn dimension_seed(&self, dim: u32) -> u64 {
        mix64(self.key ^ u64::from(dim).wrapping_mul(0x2545_f491_4f6c_dd1d))
    }

    /// A number in [0, 1) for dimension `dim`.
    pub fn get_1d(&self, dim: u32) -> f32 {
        let seed = self.dimension_seed(dim);
        let i = self.shuffled(seed);
        // The radical inverse reversed is the index itself.
        unit(scramble_reversed(i, scramble_seed(seed) as u32).reverse_bits())
    }

    /// A point of [0, 1)² for dimensions `dim` and the one after it (one seed for the pair).
    pub fn get_2d(&self, dim: u32) -> Vec2 {
        let seed = self.dimension_seed(dim);
        let i = self.shuffled(seed);
        let scramble = scramble_seed(seed);
        let second = sobol_second_reversed(i, self.digits);
        Vec2::new(
            unit(scramble_reversed(i, scramble as u32).reverse_bits()),
            unit(scramble_reversed(second, (scramble >> 32) as u32).reverse_bits()),
        )
    }
}

/// The scrambles' seeds of a dimension, apart from the bits its shuffle takes.
fn scramble_seed(seed: u64) -> u64 {
    (seed ^ seed >> 31).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

/// The second dimension of the Sobol' sequence at `index`, as a 32-bit fraction: the sum
/// (exclusive or) of the direction numbers of the index's set bits, v₀ = ½ and
/// v_k = v_{k−1} ⊕ v_{k−1}/2 (the primitive polynomial x + 1).
pub fn sobol_second(index: u32) -> u32 {
    sobol_second_reversed(index, 32).reverse_bits()
}

/// [`sobol_second`] with its bits reversed, from the index's first `digits` bits (the rest
/// must be zero): the reversed direction numbers are r₀ = 1, r_k = r_{k−1} ⊕ 2·r_{k−1}, summed
/// without a branch for a fixed number of steps.
fn sobol_second_reversed(index: u32, digits: u32) -> u32 {
    let mut direction = 1u32;
    let mut value = 0;
    for k in 0..digits {
        value ^= direction & 0u32.wrapping_sub((index >> k) & 1);
        direction ^= direction << 1;
    }
    value
}

/// A nested uniform scramble of the 32-bit fraction `v`: each bit flipped by a function of the
/// seed (a hash: its bits are taken as they come) and of the bits above it. With the bits reversed, every step below changes bit k only by
/// a function of bits 0..k, and keeps it a bijection (an addition, a multiplication by an odd
/// number, an exclusive or with a multiple by an even one).
pub fn owen_scramble(v: u32, seed: u32) -> u32 {
    scramble_reversed(v.reverse_bits(), seed).reverse_bits()
}

/// [`owen_scramble`] on the reversed bits (the lowest bit the fraction's first digit).
fn scramble_reversed(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0xb504_f334);
    x = x.wrapping_mul(seed.rotate_left(13) | 1);
    x ^= x.wrapping_mul(0x6a09_e668);
    x = x.wrapping_add(seed.rotate_left(21));
    x ^= x.wrapping_mul(seed.rotate_left(7) << 1);
    x.wrapping_mul(0x9e37_79b9)
}

/// Element `index` of a seeded permutation of 0..count (`index` < `count`).
pub fn shuffle(index: u32, count: u32, seed: u64) -> u32 {
    let digits = 32 - count.max(1).wrapping_sub(1).leading_zeros();
    shuffle_within(index, count, (mask_of(digits), digits), seed)
}

/// All ones in the lowest `digits` bits.
fn mask_of(digits: u32) -> u32 {
    if digits >= 32 {
        u32::MAX
    } else {
        (1u32 << digits) - 1
    }
}

/// [`shuffle`] with the next power of two from `count` given as its mask and digits.
fn shuffle_within(index: u32, count: u32, (mask, digits): (u32, u32), seed: u64) -> u32 {
    if count <= 1 {
        return 0;
    }
    let shift = digits.div_ceil(2).max(1);
    let mut x = index;
    loop {
        x = scramble_masked(x, mask, shift, seed);
        if x < count {
            return x;
        }
    }
}

/// One seeded bijection of 0..=mask (mask = 2^k − 1): four rounds of a multiplication by an
/// odd number (carrying low bits up; the numbers a linear congruential walk from the seed) and
/// x ⊕ x/2^shift (folding high bits down), each invertible on k bits, between exclusive ors with
/// the seed.
fn scramble_masked(mut x: u32, mask: u32, shift: u32, seed: u64) -> u32 {
    x ^= seed as u32 & mask;
    let mut odd = (seed >> 32) as u32 | 1;
    for _ in 0..4 {
        x = x.wrapping_mul(odd) & mask;
        x ^= x >> shift;
        odd = odd.wrapping_mul(0x2c92_77b5).wrapping_add(0xac56_4b06) | 1;
    }
    x ^ ((seed >> 40) as u32 & mask)
}

/// The fraction of a 32-bit fixed-point number as an f32 in [0, 1) (its top 24 bits).
fn unit(v: u32) -> f32 {
    (v >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether the points form a (0, m, 2)-net: for every split of m bits between the axes,
    /// each box of 2^-a × 2^-(m−a) holds exactly one point.
    fn is_net(points: &[(u32, u32)], m: u32) -> bool {
        (0..=m).all(|a| {
            let mut seen = vec![false; 1 << m];
            points.iter().all(|&(x, y)| {
                let cx = if a == 0 { 0 } else { x >> (32 - a) };
                let cy = if a == m { 0 } else { y >> (32 - (m - a)) };
                let cell = ((cx << (m - a)) | cy) as usize;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    #[test]
    fn the_first_two_dimensions_are_nets_before_and_after_scrambling() {
        for m in 0..=10u32 {
            let n = 1u32 << m;
            let plain: Vec<_> = (0..n)
                .map(|i| (i.reverse_bits(), sobol_second(i)))
                .collect();
            assert!(is_net(&plain, m), "plain 2^{m}");
            for seed in [1u32, 7, 0xdead_beef] {
                let scrambled: Vec<_> = plain
                    .iter()
                    .map(|&(x, y)| (owen_scramble(x, seed), owen_scramble(y, seed ^ 0x55)))
                    .collect();
                assert!(is_net(&scrambled, m), "scrambled 2^{m}, seed {seed}");
            }
        }
        // The test can fail: independent points are not a net.
        let mut rng = crate::sampler::PixelRng::new(3, 0, 0);
        let random: Vec<_> = (0..64)
            .map(|_| ((rng.next_f32() * 4e9) as u32, (rng.next_f32() * 4e9) as u32))
            .collect();
        assert!(!is_net(&random, 6));
    }

    #[test]
    fn the_sobol_pattern_puts_one_pixel_sample_in_every_strip() {
        // 256 box-filtered samples of a pixel: one in each of the 256 horizontal strips of
        // height 1/256 (an axis-aligned edge crossing the pixel is then estimated to 1/256);
        // the stratified pattern's 16 × 16 jittered grid leaves strips empty and doubled.
        let strips = |pattern| {
            let mut offsets = Vec::new();
            let filter = crate::sampler::PixelFilter::Box;
            crate::sampler::pixel_offsets(4, (7, 9), 256, (pattern, filter), &mut offsets);
            let mut count = [0u32; 256];
            for o in &offsets {
                count[((o.y + 0.5) * 256.0) as usize] += 1;
            }
            count.iter().filter(|&&c| c == 1).count()
        };
        assert_eq!(strips(crate::sampler::SamplePattern::Sobol), 256);
        assert!(strips(crate::sampler::SamplePattern::Stratified) < 200);
    }

    #[test]
    fn the_second_dimension_starts_as_the_sequence_does() {
        let firsts: Vec<f64> = (0..8)
            .map(|i| f64::from(sobol_second(i)) / 2f64.powi(32))
            .collect();
        // In index order (not Gray-code order): 2^m-point prefixes are the same sets either way.
        assert_eq!(firsts, [0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875]);
    }

    #[test]
    fn the_scramble_flips_each_leading_digit_for_half_the_seeds() {
        // Nested: points sharing their first k digits still share them; over seeds the first
        // digit is 1 half the time; points apart in their first digit have their second
        // digits flipped independently (equal half the time).
        let (a, b) = (0x1234_5678u32, 0x1234_f000u32);
        let mut first_ones = 0;
        let mut second_differ = 0;
        let seeds = 4096;
        for seed in 0..seeds {
            let (sa, sb) = (owen_scramble(a, seed), owen_scramble(b, seed));
            assert_eq!(sa >> 16, sb >> 16, "shared leading digits stay shared");
            first_ones += sa >> 31;
            let (c, d) = (owen_scramble(0x8000_0000, seed), owen_scramble(0, seed));
            second_differ += ((c >> 30) ^ (d >> 30)) & 1;
        }
        let ones = f64::from(first_ones) / f64::from(seeds);
        let differ = f64::from(second_differ) / f64::from(seeds);
        assert!((ones - 0.5).abs() < 0.05, "first digit set for {ones}");
        assert!(
            (differ - 0.5).abs() < 0.05,
            "second digit flipped apart for {differ}"
        );
    }

    #[test]
    fn shuffles_are_permutations() {
        for count in 1..300u32 {
            for seed in [0u64, 11, u64::MAX] {
                let mut seen = vec![false; count as usize];
                for i in 0..count {
                    let j = shuffle(i, count, mix64(seed + u64::from(count)));
                    assert!(j < count && !std::mem::replace(&mut seen[j as usize], true));
                }
            }
        }
    }

    #[test]
    fn a_pixels_samples_integrate_a_smooth_function_far_better_than_independent_ones() {
        // ∫∫ sin(πx)·sin(πy) dx dy = 4/π² over the unit square, 256 samples a pixel, 64 pixels.
        let f = |p: Vec2| (std::f32::consts::PI * p.x).sin() * (std::f32::consts::PI * p.y).sin();
        let exact = 4.0 / std::f32::consts::PI.powi(2);
        let (mut sobol, mut independent) = (0.0f64, 0.0f64);
        for pixel in 0..64 {
            let mut rng = crate::sampler::PixelRng::new(9, pixel, 0);
            let (mut s, mut r) = (0.0f32, 0.0f32);
            for i in 0..256 {
                s += f(SobolSample::new(9, (pixel, 0), i, 256).get_2d(5));
                r += f(Vec2::new(rng.next_f32(), rng.next_f32()));
            }
            sobol += f64::from((s / 256.0 - exact).powi(2));
            independent += f64::from((r / 256.0 - exact).powi(2));
        }
        let ratio = independent / sobol;
        assert!(ratio > 50.0, "independent/Sobol' squared error {ratio}");
    }

    /// The correlation coefficient of the pairs.
    fn correlation(pairs: &[(f32, f32)]) -> f64 {
        let n = pairs.len() as f64;
        let mean = |g: &dyn Fn(f64, f64) -> f64| {
            pairs
                .iter()
                .map(|&(x, y)| g(f64::from(x), f64::from(y)))
                .sum::<f64>()
                / n
        };
        let (mx, my) = (mean(&|x, _| x), mean(&|_, y| y));
        let cov = mean(&|x, y| (x - mx) * (y - my));
        cov / (mean(&|x, _| (x - mx).powi(2)) * mean(&|_, y| (y - my).powi(2))).sqrt()
    }

    #[test]
    fn dimensions_are_decorrelated() {
        // Pairs of dimensions of a pixel's 1024 samples: near-zero correlation (|r| < 0.1,
        // about three standard errors), because each dimension shuffles the indices its own way.
        let n = 1024;
        for (pixel, a, b) in [
            ((3, 4), 0, 1),
            ((0, 0), 2, 7),
            ((9, 1), 3, 100),
            ((5, 5), 8, 9),
        ] {
            let shuffled: Vec<_> = (0..n)
                .map(|i| {
                    let s = SobolSample::new(1, pixel, i, n);
                    (s.get_1d(a), s.get_1d(b))
                })
                .collect();
            let r = correlation(&shuffled);
            assert!(r.abs() < 0.1, "dimensions {a}, {b}: correlation {r}");
        }
        // Without the shuffle, two dimensions scrambled by different seeds still share the
        // index's leading digit (flipped or not): they correlate (or anti-correlate) plainly.
        let unshuffled: Vec<_> = (0..n)
            .map(|i| {
                let v = i.reverse_bits();
                (unit(owen_scramble(v, 5)), unit(owen_scramble(v, 6)))
            })
            .collect();
        let naive = correlation(&unshuffled);
        assert!(naive.abs() > 0.5, "unshuffled correlation {naive}");
    }
}
