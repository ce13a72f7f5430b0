//! Image error against a reference image: the root-mean-square error of linear RGB, and the mean
//! of NVIDIA's perceptual FLIP error (through the `nv-flip` crate) between the 8-bit sRGB images.

use crate::error::{Error, Result};
use crate::film::Film;

/// How far a test image is from a reference image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageError {
    /// Root-mean-square difference of linear RGB over all pixels and channels.
    pub rmse: f64,
    /// Mean FLIP error (0 = identical, 1 = as different as black and white), at FLIP's default
    /// 67 pixels per degree.
    pub mean_flip: f64,
    /// Pixels whose 8-bit sRGB values differ at all.
    pub differing_pixels: usize,
}

fn check_sizes(test: &Film, reference: &Film) -> Result<()> {
    if (test.width, test.height) == (reference.width, reference.height) {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "cannot compare a {}x{} image with a {}x{} reference",
            test.width, test.height, reference.width, reference.height
        )))
    }
}

/// Root-mean-square difference of linear RGB.
pub fn rmse(test: &Film, reference: &Film) -> Result<f64> {
    check_sizes(test, reference)?;
    let n = (test.color.len() * 3).max(1) as f64;
    let sum: f64 = test
        .color
        .iter()
        .zip(&reference.color)
        .map(|(a, b)| (*a - *b).as_dvec3().length_squared())
        .sum();
    Ok((sum / n).sqrt())
}

/// Mean FLIP error between the two images' 8-bit sRGB versions.
pub fn mean_flip(test: &Film, reference: &Film) -> Result<f64> {
    Ok(flip(test, reference)?.0)
}

/// The mean FLIP error and the FLIP error map through the magma colour map (8-bit RGB rows from
/// the top), between the two images' 8-bit sRGB versions.
pub fn flip(test: &Film, reference: &Film) -> Result<(f64, Vec<u8>)> {
    check_sizes(test, reference)?;
    let image = |f: &Film| nv_flip::FlipImageRgb8::with_data(f.width, f.height, &f.to_srgb8());
    let map = nv_flip::flip(
        image(reference),
        image(test),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mean = f64::from(nv_flip::FlipPool::from_image(&map).mean());
    Ok((mean, map.apply_color_lut(&nv_flip::magma_lut()).to_vec()))
}

/// RMSE, mean FLIP and the count of differing pixels.
pub fn compare(test: &Film, reference: &Film) -> Result<ImageError> {
    check_sizes(test, reference)?;
    let differing_pixels = test
        .to_srgb8()
        .chunks(3)
        .zip(reference.to_srgb8().chunks(3))
        .filter(|(a, b)| a != b)
        .count();
    Ok(ImageError {
        rmse: rmse(test, reference)?,
        mean_flip: mean_flip(test, reference)?,
        differing_pixels,
    })
}
