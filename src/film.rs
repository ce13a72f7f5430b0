//! The image being rendered — linear RGB plus optional depth and normal layers — and its output
//! as 8-bit sRGB PNG or linear float OpenEXR, written atomically (temporary file, then rename).

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::error::{Error, Result};
use crate::texture::linear_to_srgb;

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
        let temp = temporary_path(path);
        let result = match format {
            ImageFormat::Png => self.write_png(&temp),
            ImageFormat::Exr => self.write_exr(&temp),
        }
        .and_then(|()| std::fs::rename(&temp, path).map_err(|e| e.to_string()));
        result.map_err(|message| {
            let _ = std::fs::remove_file(&temp);
            Error::Output {
                path: path.to_path_buf(),
                message,
            }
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
        let layer = Layer::new(
            (self.width as usize, self.height as usize),
            LayerAttributes::default(),
            // Blocks in increasing order: parallel compression would otherwise write them in
            // whatever order the threads finish, and the same image would not give the same bytes.
            Encoding {
                line_order: LineOrder::Increasing,
                ..Encoding::FAST_LOSSLESS
            },
            AnyChannels::sort(list),
        );
        Image::from_layer(layer)
            .write()
            .to_file(path)
            .map_err(|e| e.to_string())
    }
}

/// A sibling of `path` that no other raio process writes to at the same time.
fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Keep the real extension last: the encoders pick the format from it.
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("png");
    path.with_file_name(format!(".{name}.{}.partial.{ext}", std::process::id()))
}
