//! Image error against a reference image, computed in one place: the root-mean-square error of
//! linear RGB, the mean of NVIDIA's perceptual FLIP error (through the `nv-flip` crate) and PSNR
//! between the 8-bit sRGB images, the count of differing pixels, and the FLIP heat-map.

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

/// How two images differ, with the picture of where.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageDifference {
    /// Root-mean-square difference of linear RGB.
    pub rmse: f64,
    /// Mean FLIP error (0 identical, 1 most different).
    pub mean_flip: f64,
    /// PSNR of the 8-bit sRGB images, dB; `None` when they are identical.
    pub psnr_db: Option<f64>,
    /// Pixels whose 8-bit sRGB values differ at all.
    pub differing_pixels: usize,
    /// The FLIP error map through the magma colour map, 8-bit RGB rows from the top.
    pub heat_map: Vec<u8>,
}

impl ImageDifference {
    /// The numbers without the heat-map.
    pub fn error(&self) -> ImageError {
        ImageError {
            rmse: self.rmse,
            mean_flip: self.mean_flip,
            differing_pixels: self.differing_pixels,
        }
    }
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

/// Everything about how `test` differs from `reference` (same size): RMSE, mean FLIP, PSNR, the
/// differing pixels and the FLIP heat-map.
pub fn image_difference(reference: &Film, test: &Film) -> Result<ImageDifference> {
    check_sizes(test, reference)?;
    let (a, b) = (reference.to_srgb8(), test.to_srgb8());
    let image = |f: &Film, rgb: &[u8]| nv_flip::FlipImageRgb8::with_data(f.width, f.height, rgb);
    let map = nv_flip::flip(
        image(reference, &a),
        image(test, &b),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mean_flip = f64::from(nv_flip::FlipPool::from_image(&map).mean());
    let squared: f64 = a
        .iter()
        .zip(&b)
        .map(|(&p, &q)| (f64::from(p) - f64::from(q)).powi(2))
        .sum();
    let mse = squared / a.len().max(1) as f64;
    let differing_pixels = a.chunks(3).zip(b.chunks(3)).filter(|(p, q)| p != q).count();
    Ok(ImageDifference {
        rmse: rmse(test, reference)?,
        mean_flip,
        psnr_db: (mse > 0.0).then(|| 10.0 * (255.0 * 255.0 / mse).log10()),
        differing_pixels,
        heat_map: map.apply_color_lut(&nv_flip::magma_lut()).to_vec(),
    })
}

/// RMSE, mean FLIP and the count of differing pixels of `test` against `reference`.
pub fn compare(test: &Film, reference: &Film) -> Result<ImageError> {
    Ok(image_difference(reference, test)?.error())
}
