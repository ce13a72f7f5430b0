//! Mip pyramids: each level the one above box-filtered to half its size (odd sizes by exact
//! fractional coverage, so every level keeps the image's mean), filtered and kept in f32, from
//! an image read a row at a time (its texels may be bytes: `texture::texels`).

use glam::Vec4;
use rayon::prelude::*;

/// One level of a pyramid: linear RGBA texels, row-major from the top row.
#[derive(Clone, Debug, PartialEq)]
pub struct MipLevel {
    /// Width in texels (≥ 1).
    pub width: u32,
    /// Height in texels (≥ 1).
    pub height: u32,
    /// Linear RGBA, row-major from the top row.
    pub texels: Vec<Vec4>,
}

/// The taps that make output texel `i` of a row of `n` texels box-filtered down to `m`: output
/// texel i covers input [i·n/m, (i+1)·n/m), each input texel weighted by the share of that span
/// it covers. For even n these are two taps of ½ (the 2×2 box); an odd n gives up to three.
fn box_taps(n: u32, m: u32, i: u32) -> impl Iterator<Item = (usize, f32)> {
    let scale = f64::from(n) / f64::from(m);
    let (lo, hi) = (f64::from(i) * scale, f64::from(i + 1) * scale);
    let first = lo.floor() as u32;
    let last = (hi.ceil() as u32).min(n);
    (first..last).map(move |j| {
        let covered = hi.min(f64::from(j + 1)) - lo.max(f64::from(j));
        (j as usize, (covered / scale) as f32)
    })
}

/// The size of the level below one `n` texels wide: half, rounded down, at least 1.
fn halved(n: u32) -> u32 {
    (n / 2).max(1)
}

/// A `w` × `h` image (row `j` read into a buffer by `read_row`) box-filtered to half its width
/// and height (rounded down, at least 1 texel): along x, then along y, since the box filter is
/// separable. Output rows are filtered in parallel, each from the input rows under it read and
/// filtered along x as they are needed (no image-sized intermediate); each output texel sums
/// its taps in the same order whatever the thread count.
fn downsample(w: u32, h: u32, read_row: impl Fn(usize, &mut [Vec4]) + Sync) -> Vec<Vec4> {
    let (w2, h2) = (halved(w), halved(h));
    let x_taps: Vec<Vec<(usize, f32)>> = (0..w2).map(|x| box_taps(w, w2, x).collect()).collect();
    let mut filtered = vec![Vec4::ZERO; w2 as usize * h2 as usize];
    filtered
        .par_chunks_mut(w2 as usize)
        .enumerate()
        .for_each_init(
            || (vec![Vec4::ZERO; w as usize], vec![Vec4::ZERO; w2 as usize]),
            |(input, along_x), (y, out)| {
                for (j, k) in box_taps(h, h2, y as u32) {
                    read_row(j, input);
                    for (o, taps) in along_x.iter_mut().zip(&x_taps) {
                        *o = taps.iter().map(|&(i, k)| input[i] * k).sum::<Vec4>();
                    }
                    for (o, &a) in out.iter_mut().zip(along_x.iter()) {
                        *o += a * k;
                    }
                }
            },
        );
    filtered
}

/// The levels below a `width` × `height` image whose row `j` `read_row` reads into a buffer,
/// from half its size down to 1 × 1 (empty for a single texel), in f32 whatever the image's own
/// texels are (levels rounded to 8 bits moved DamagedHelmet's pixels by up to 21/255 through
/// its normal and roughness maps).
pub fn pyramid(
    width: u32,
    height: u32,
    read_row: impl Fn(usize, &mut [Vec4]) + Sync,
) -> Vec<MipLevel> {
    let mut levels: Vec<MipLevel> = Vec::new();
    let (mut w, mut h) = (width, height);
    while w > 1 || h > 1 {
        let row = w as usize;
        let next = match levels.last() {
            Some(above) => downsample(w, h, |j, out| {
                out.copy_from_slice(&above.texels[j * row..][..row]);
            }),
            None => downsample(w, h, &read_row),
        };
        (w, h) = (halved(w), halved(h));
        levels.push(MipLevel {
            width: w,
            height: h,
            texels: next,
        });
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean(texels: &[Vec4]) -> glam::DVec4 {
        texels.iter().map(|t| t.as_dvec4()).sum::<glam::DVec4>() / texels.len() as f64
    }

    /// The pyramid of `texels`, `w` texels a row.
    fn pyramid_of(w: u32, h: u32, texels: &[Vec4]) -> Vec<MipLevel> {
        let row = w as usize;
        pyramid(w, h, |j, out| {
            out.copy_from_slice(&texels[j * row..][..row])
        })
    }

    /// Every level of an odd-sized (and an even-sized) random image has the image's mean: the
    /// box filter with fractional coverage loses and double-counts nothing. Dropping the odd
    /// row and column instead (plain 2×2 boxes over the even part) misses the mean by far more
    /// than the tolerance.
    #[test]
    fn every_level_keeps_the_mean() {
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        for (w, h) in [(37u32, 23u32), (64, 16), (5, 1), (1, 9)] {
            let texels: Vec<Vec4> = (0..w * h)
                .map(|_| Vec4::new(next(), next(), next(), next()))
                .collect();
            let want = mean(&texels);
            let levels = pyramid_of(w, h, &texels);
            let last = levels.last().expect("levels");
            assert_eq!((last.width, last.height), (1, 1));
            for level in &levels {
                let got = mean(&level.texels);
                assert!(
                    (got - want).abs().max_element() < 2e-6,
                    "{w}x{h} level {}x{}: {got} vs {want}",
                    level.width,
                    level.height
                );
            }
            if w % 2 == 1 && h % 2 == 1 && w.min(h) > 1 {
                // The naive halving of the even part.
                let (w2, h2) = (w / 2, h / 2);
                let naive: Vec<Vec4> = (0..w2 * h2)
                    .map(|i| {
                        let (x, y) = ((2 * (i % w2)) as usize, (2 * (i / w2)) as usize);
                        let at = |dx: usize, dy: usize| texels[(y + dy) * w as usize + x + dx];
                        (at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1)) * 0.25
                    })
                    .collect();
                assert!((mean(&naive) - want).abs().max_element() > 1e-4);
            }
        }
    }

    /// An even level is exactly the 2×2 box: each texel the mean of its four parents.
    #[test]
    fn even_sizes_are_the_two_by_two_box() {
        let texels: Vec<Vec4> = (0..16).map(|i| Vec4::splat(i as f32)).collect();
        let levels = pyramid_of(4, 4, &texels);
        let level = &levels[0];
        assert_eq!((level.width, level.height), (2, 2));
        let want = [2.5, 4.5, 10.5, 12.5];
        for (got, want) in level.texels.iter().zip(want) {
            assert_eq!(got.x, want);
        }
    }
}
