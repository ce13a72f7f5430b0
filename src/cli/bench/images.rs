//! `raio bench images`: mean FLIP and PSNR between two 8-bit images (raio's and a peer's).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use raio::film::Film;
use raio::measure::image_metrics::image_difference;
use raio::texture::srgb_to_linear;

/// The arguments of `raio bench images`.
#[derive(Args)]
pub struct ImagesArgs {
    /// The reference image (PNG or JPEG, 8-bit sRGB).
    reference: PathBuf,
    /// The image compared with it.
    test: PathBuf,
    /// Also write the FLIP error map here (PNG).
    #[arg(long)]
    heat_map: Option<PathBuf>,
}

/// An 8-bit sRGB image file as a linear film.
fn read_image(path: &std::path::Path) -> Result<Film> {
    let image = image::open(path)
        .with_context(|| format!("{}: cannot read the image", path.display()))?
        .to_rgb8();
    let (width, height) = image.dimensions();
    let mut film = Film::new(width, height, false);
    for (pixel, rgb) in film.color.iter_mut().zip(image.pixels()) {
        *pixel = glam::Vec3::from_array(rgb.0.map(|c| srgb_to_linear(f32::from(c) / 255.0)));
    }
    Ok(film)
}

/// Runs `raio bench images`.
pub fn run(args: &ImagesArgs) -> Result<()> {
    let reference = read_image(&args.reference)?;
    let test = read_image(&args.test)?;
    let difference = image_difference(&reference, &test)?;
    if let Some(path) = &args.heat_map {
        let map = Film {
            color: difference
                .heat_map
                .chunks_exact(3)
                .map(|c| {
                    glam::Vec3::from_array(
                        [c[0], c[1], c[2]].map(|v| srgb_to_linear(f32::from(v) / 255.0)),
                    )
                })
                .collect(),
            ..Film::new(reference.width, reference.height, false)
        };
        map.write(path)?;
    }
    let psnr = difference
        .psnr_db
        .map_or("identical".to_string(), |p| format!("{p:.2} dB"));
    println!(
        "{} vs {}: {}x{} px, mean FLIP {:.5}, PSNR {psnr}",
        args.reference.display(),
        args.test.display(),
        reference.width,
        reference.height,
        difference.mean_flip
    );
    Ok(())
}
