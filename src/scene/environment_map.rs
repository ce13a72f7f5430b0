//! Reading an environment map — an equirectangular image of linear radiance in a Radiance HDR
//! (`.hdr`) or OpenEXR (`.exr`) file — and the environment a command line or scene states.

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;

use crate::light::environment::{
    DEFAULT_ENVIRONMENT_SAMPLES, Environment, EnvironmentRadiance, MAX_ENVIRONMENT_SAMPLES,
    RadianceMap,
};

/// Most texels a side of an environment map may have.
const MAX_SIDE: usize = 16_384;
/// Most texels in all (a 16k × 8k map).
const MAX_TEXELS: usize = 1 << 27;

/// The environment of radiance `source` (a colour, or a map read from a file) times `scale`,
/// the map turned `rotate_deg` degrees about +Y, sampled `samples` times per shading point.
pub fn environment(
    source: EnvironmentRadianceSource<'_>,
    scale: f32,
    rotate_deg: f32,
    samples: Option<u32>,
) -> Result<Environment, String> {
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(format!("the intensity must be ≥ 0, found {scale}"));
    }
    if !rotate_deg.is_finite() {
        return Err(format!("the rotation must be finite, found {rotate_deg}"));
    }
    let samples = samples.unwrap_or(DEFAULT_ENVIRONMENT_SAMPLES);
    if samples == 0 || samples > MAX_ENVIRONMENT_SAMPLES {
        return Err(format!(
            "the environment samples must be 1 to {MAX_ENVIRONMENT_SAMPLES}, found {samples}"
        ));
    }
    let radiance = match source {
        EnvironmentRadianceSource::Color(c) => {
            if !c.is_finite() || c.min_element() < 0.0 {
                return Err(format!(
                    "the colour must be finite and ≥ 0, found {:?}",
                    c.to_array()
                ));
            }
            EnvironmentRadiance::Uniform(c * scale)
        }
        EnvironmentRadianceSource::File(path) => {
            let (width, height, texels) = read_radiance(path)?;
            let texels = texels.into_iter().map(|t| t * scale).collect();
            let map = RadianceMap::new(width, height, texels, rotate_deg.to_radians()).ok_or_else(
                || {
                    format!(
                        "{}: the map has negative or non-finite texels",
                        path.display()
                    )
                },
            )?;
            EnvironmentRadiance::Map(Arc::new(map))
        }
    };
    Ok(Environment { radiance, samples })
}

/// Where an environment's radiance comes from.
#[derive(Clone, Copy, Debug)]
pub enum EnvironmentRadianceSource<'a> {
    /// A uniform colour.
    Color(Vec3),
    /// An equirectangular map in this file.
    File(&'a Path),
}

/// Parses `--environment`'s value: `R,G,B` or one number (a grey) is a uniform colour, anything
/// else a file.
pub fn parse_source(text: &str) -> Option<Vec3> {
    let values: Result<Vec<f32>, _> = text.split(',').map(|v| v.trim().parse::<f32>()).collect();
    match values.ok()?.as_slice() {
        [g] => Some(Vec3::splat(*g)),
        [r, g, b] => Some(Vec3::new(*r, *g, *b)),
        _ => None,
    }
}

/// The texels of an `.hdr` or `.exr` file: width, height and linear RGB from the top row.
fn read_radiance(path: &Path) -> Result<(usize, usize, Vec<Vec3>), String> {
    let name = path.display();
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (width, height, texels) = match extension.as_deref() {
        Some("exr") => read_exr(path).map_err(|e| format!("{name}: {e}"))?,
        Some("hdr") => read_hdr(path).map_err(|e| format!("{name}: {e}"))?,
        _ => {
            return Err(format!(
                "{name}: an environment map must be a Radiance .hdr or OpenEXR .exr file"
            ));
        }
    };
    Ok((width, height, texels))
}

fn check_size(width: usize, height: usize) -> Result<(), String> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(format!(
            "the map is {width}×{height} texels; raio accepts 1 to {MAX_SIDE} a side"
        ));
    }
    if width * height > MAX_TEXELS {
        return Err(format!(
            "the map is {width}×{height} texels, more than raio accepts ({MAX_TEXELS})"
        ));
    }
    Ok(())
}

fn read_hdr(path: &Path) -> Result<(usize, usize, Vec<Vec3>), String> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| format!("cannot open the map: {e}"))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read the map: {e}"))?;
    let (width, height) = reader
        .into_dimensions()
        .map_err(|e| format!("not a readable Radiance HDR image: {e}"))?;
    check_size(width as usize, height as usize)?;
    let image = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| format!("cannot read the map: {e}"))?
        .decode()
        .map_err(|e| format!("cannot decode the map: {e}"))?
        .to_rgb32f();
    let texels = image.pixels().map(|p| Vec3::from_array(p.0)).collect();
    Ok((width as usize, height as usize, texels))
}

fn read_exr(path: &Path) -> Result<(usize, usize, Vec<Vec3>), String> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |resolution, _| {
                let (w, h) = (resolution.width(), resolution.height());
                match check_size(w, h) {
                    Ok(()) => (w, vec![Vec3::ZERO; w * h]),
                    // Too large: keep nothing, and say so below.
                    Err(_) => (0, Vec::new()),
                }
            },
            |(w, texels): &mut (usize, Vec<Vec3>), position, (r, g, b): (f32, f32, f32)| {
                if let Some(t) = texels.get_mut(position.y() * *w + position.x()) {
                    *t = Vec3::new(r, g, b);
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| format!("not a readable OpenEXR RGB image: {e}"))?;
    let layer = image.layer_data;
    let size = layer.size;
    check_size(size.width(), size.height())?;
    let (_, texels) = layer.channel_data.pixels;
    Ok((size.width(), size.height(), texels))
}
