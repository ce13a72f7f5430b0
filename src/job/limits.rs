//! The limits and defaults that every path shares — image size, samples per pixel, bounces — in
//! one place, so the command line, the TOML loader and the render loops agree.

use crate::error::{Error, Result};

/// The largest image side raio accepts.
pub const MAX_IMAGE_SIDE: u32 = 32_768;
/// The most pixels raio accepts in one image (16384², about 1 GiB of f32 RGB).
pub const MAX_PIXELS: u64 = 1 << 28;
/// The most samples per pixel raio accepts.
pub const MAX_SPP: u32 = 1 << 16;
/// The most reflection bounces a scene file may ask for.
pub const MAX_DEPTH: u32 = 64;
/// Reflection bounces when neither the scene nor the command line says.
pub const DEFAULT_MAX_DEPTH: u32 = 5;
/// Image width when neither the scene nor the command line says.
pub const DEFAULT_WIDTH: u32 = 960;
/// Image height when nothing (not even a camera's aspect ratio) says.
pub const DEFAULT_HEIGHT: u32 = 540;
/// Aspect ratio (width / height) when neither a camera nor the image size gives one.
pub const DEFAULT_ASPECT: f32 = 16.0 / 9.0;

/// Checks an image size and sample count before anything is allocated.
pub fn check_size(width: u32, height: u32, spp: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(Error::invalid(format!(
            "image size {width}x{height} is out of range: each side must be 1..={MAX_IMAGE_SIDE}"
        )));
    }
    if u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(Error::invalid(format!(
            "image size {width}x{height} has more than {MAX_PIXELS} pixels"
        )));
    }
    if spp == 0 || spp > MAX_SPP {
        return Err(Error::invalid(format!(
            "{spp} samples per pixel is out of range: use 1..={MAX_SPP}"
        )));
    }
    Ok(())
}
