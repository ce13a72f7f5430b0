//! The image being rendered — linear RGB plus optional depth and normal layers — and its output
//! as 8-bit sRGB PNG or linear float OpenEXR, written atomically ([`crate::film::atomic_write`]).
//!
//! The folder: the [`Film`] here; the per-sample hit buffer every visibility method fills
//! (`sample_buffer`), pixel rectangles (`window`), shards (`shard`), putting shards together
//! (`merge`) and atomic writes (`atomic_write`).

pub mod atomic_write;
pub mod merge;
pub mod sample_buffer;
pub mod shard;
pub mod window;

use std::path::Path;

use glam::Vec3;

use crate::error::{Error, Result};
use crate::film::atomic_write::write_atomically;
use crate::texture::linear_to_srgb;

/// One EXR layer of float channels.
pub type ExrLayer = exr::prelude::Layer<exr::prelude::AnyChannels<exr::prelude::FlatSamples>>;

/// Output formats, chosen by the file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// 8-bit sRGB PNG.
    Png,
    /// Linear 32-bit float OpenEXR.
    Exr,
}

impl ImageFormat {
    /// The format a path asks for, or an error naming the path.
    pub fn from_path(path: &Path) -> Result<ImageFormat> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(ImageFormat::Png),
            Some("exr") => Ok(ImageFormat::Exr),
            _ => Err(Error::Output {
                path: path.to_path_buf(),
                message: "unknown image format: the output must end in .png or .exr".into(),
            }),
        }
    }
}

/// One pixel of the film: the mean of its samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmPixel {
    /// Linear RGB.
    pub color: Vec3,
    /// Mean ray distance of the samples that hit something, +∞ when none did.
    pub depth: f32,
    /// Unit mean shading normal of those samples (zero when none hit).
    pub normal: Vec3,
}

/// A rendered image, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB per pixel.
    pub color: Vec<Vec3>,
    /// Mean ray distance of the first hit per pixel (+∞ where every sample missed), with `--aov`.
    pub depth: Option<Vec<f32>>,
    /// Mean shading normal per pixel, with `--aov`.
    pub normal: Option<Vec<Vec3>>,
}

impl Film {
    /// A black film, with or without the depth and normal layers.
    pub fn new(width: u32, height: u32, aov: bool) -> Film {
        let n = width as usize * height as usize;
        Film {
            width,
            height,
            color: vec![Vec3::ZERO; n],
            depth: aov.then(|| vec![f32::INFINITY; n]),
            normal: aov.then(|| vec![Vec3::ZERO; n]),
        }
    }

    /// Pixel (x, y) in every layer the film keeps (+∞ depth and a zero normal without them).
    pub fn get(&self, x: u32, y: u32) -> FilmPixel {
        let i = y as usize * self.width as usize + x as usize;
        FilmPixel {
            color: self.color[i],
            depth: self.depth.as_ref().map_or(f32::INFINITY, |d| d[i]),
            normal: self.normal.as_ref().map_or(Vec3::ZERO, |n| n[i]),
        }
    }

    /// Sets pixel (x, y) of the film, in every layer it keeps.
    pub fn set(&mut self, x: u32, y: u32, pixel: &FilmPixel) {
        let i = y as usize * self.width as usize + x as usize;
        self.color[i] = pixel.color;
        if let Some(depth) = &mut self.depth {
            depth[i] = pixel.depth;
        }
        if let Some(normal) = &mut self.normal {
            normal[i] = pixel.normal;
        }
    }

    /// The colour of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        self.color[y as usize * self.width as usize + x as usize]
    }

    /// 8-bit sRGB RGB bytes, row-major from the top.
    pub fn to_srgb8(&self) -> Vec<u8> {
        self.color
            .iter()
            .flat_map(|c| c.to_array())
            .map(|v| (linear_to_srgb(v) * 255.0 + 0.5) as u8)
            .collect()
    }

    /// Writes the film to `path` in the format its extension names. The image appears under its
    /// name only once it is complete.
    pub fn write(&self, path: &Path) -> Result<()> {
        let format = ImageFormat::from_path(path)?;
        write_atomically(path, |temp| match format {
            ImageFormat::Png => self.write_png(temp),
            ImageFormat::Exr => self.write_exr(temp),
        })
    }

    fn write_png(&self, path: &Path) -> std::result::Result<(), String> {
        image::save_buffer_with_format(
            path,
            &self.to_srgb8(),
            self.width,
            self.height,
            image::ColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(|e| e.to_string())
    }

    fn write_exr(&self, path: &Path) -> std::result::Result<(), String> {
        use exr::prelude::WritableImage;
        exr::prelude::Image::from_layer(self.exr_layer(None))
            .write()
            .to_file(path)
            .map_err(|e| e.to_string())
    }

    /// The film as one EXR layer: R, G, B, and Z, N.X, N.Y, N.Z when it keeps them; named
    /// `name` (its channels then read `name.R`, ...) or unnamed.
    pub fn exr_layer(&self, name: Option<&str>) -> ExrLayer {
        use exr::prelude::*;
        let channel =
            |name: &str, values: Vec<f32>| AnyChannel::new(name, FlatSamples::F32(values));
        let component = |k: usize| self.color.iter().map(|c| c[k]).collect::<Vec<f32>>();
        let mut list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
        list.push(channel("R", component(0)));
        list.push(channel("G", component(1)));
        list.push(channel("B", component(2)));
        if let Some(depth) = &self.depth {
            list.push(channel("Z", depth.clone()));
        }
        if let Some(normal) = &self.normal {
            for (k, name) in ["N.X", "N.Y", "N.Z"].into_iter().enumerate() {
                list.push(channel(name, normal.iter().map(|n| n[k]).collect()));
            }
        }
        Layer::new(
            (self.width as usize, self.height as usize),
            name.map_or_else(LayerAttributes::default, LayerAttributes::named),
            // Blocks in increasing order: parallel compression would otherwise write them in
            // whatever order the threads finish, and the same image would not give the same bytes.
            Encoding {
                line_order: LineOrder::Increasing,
                ..Encoding::FAST_LOSSLESS
            },
            AnyChannels::sort(list),
        )
    }
}

/// Writes a stereo pair as one EXR file with two layers, "left" and "right" (same size),
/// atomically.
pub fn write_exr_views(path: &Path, left: &Film, right: &Film) -> Result<()> {
    if ImageFormat::from_path(path)? != ImageFormat::Exr {
        return Err(Error::Output {
            path: path.to_path_buf(),
            message: "a two-view image must be an .exr file".into(),
        });
    }
    use exr::prelude::{Image, ImageAttributes, IntegerBounds, SmallVec, WritableImage};
    let layers = SmallVec::from_vec(vec![
        left.exr_layer(Some("left")),
        right.exr_layer(Some("right")),
    ]);
    let bounds = IntegerBounds::from_dimensions((left.width as usize, left.height as usize));
    let image = Image::from_layers(ImageAttributes::new(bounds), layers);
    write_atomically(path, |temp| {
        image.write().to_file(temp).map_err(|e| e.to_string())
    })
}
