//! Material textures: PNG, JPEG and WebP (EXT_texture_webp) images decoded from files, data: URIs or buffer views, to linear RGBA.
//!
//! Colour textures (base colour, emissive, specular colour) are decoded from sRGB, the others
//! (normal, occlusion, metallic-roughness...) read as stored. Each image is decoded once per
//! encoding; textures that share it with other sampler settings copy its texels.

use std::io::Cursor;

use glam::Vec4;
use gltf::json::{
    self,
    texture::{MagFilter, MinFilter, WrappingMode},
    validation::Checked,
};
use image::{DynamicImage, ImageReader, Limits};

use super::{Loader, Res, uri};
use crate::texture::{Filter, MipFilter, Texture, Wrap, srgb_to_linear};

/// Largest accepted image side, in pixels.
const MAX_SIDE: u32 = 16_384;

/// Largest accepted image area, in pixels (256 Mpx).
const MAX_PIXELS: u64 = 256 * 1024 * 1024;

/// What makes two scene textures identical: the image, its encoding (sRGB or linear) and the
/// sampler settings.
pub(super) type ImageKey = (usize, bool, Wrap, Wrap, Filter, MipFilter);

fn wrap(mode: Checked<WrappingMode>) -> Wrap {
    match mode {
        Checked::Valid(WrappingMode::ClampToEdge) => Wrap::ClampToEdge,
        Checked::Valid(WrappingMode::MirroredRepeat) => Wrap::MirroredRepeat,
        _ => Wrap::Repeat,
    }
}

/// A glTF image's name for messages and for the texture: its name, its file, or its index.
fn image_label(image: &json::Image, index: usize) -> String {
    match (&image.name, &image.uri, image.buffer_view) {
        (Some(name), _, _) => format!("image {index} ('{name}')"),
        (None, Some(u), _) => format!("image {index} ('{}')", uri::shown(u)),
        (None, None, Some(view)) => format!("image {index} (buffer view {})", view.value()),
        (None, None, None) => format!("image {index}"),
    }
}

/// The image each texture shows (`None`: none raio can decode, with a warning): its
/// EXT_texture_webp image where it has one, else its `source`.
pub(super) fn texture_images(root: &json::Root) -> (Vec<Option<usize>>, Vec<String>) {
    let mut warnings = Vec::new();
    let images = root
        .textures
        .iter()
        .enumerate()
        .map(|(t, texture)| {
            let extension =
                |name: &str| texture.extensions.as_ref().and_then(|e| e.others.get(name));
            let webp = extension("EXT_texture_webp")
                .and_then(|w| w.get("source"))
                .and_then(serde_json::Value::as_u64);
            // Without `source`, the gltf crate reads u32::MAX.
            let source = Some(texture.source.value() as u64).filter(|&s| s != u64::from(u32::MAX));
            let image = webp.or(source).and_then(|i| usize::try_from(i).ok());
            if image.is_none() {
                let why = if extension("KHR_texture_basisu").is_some() {
                    "only a KHR_texture_basisu (KTX2) image, which raio does not decode"
                } else {
                    "no image"
                };
                warnings.push(format!("texture {t} has {why}: it is not applied"));
            }
            image
        })
        .collect();
    (images, warnings)
}

impl Loader<'_> {
    /// The scene texture for glTF texture `index`, its colour decoded from sRGB when `srgb` is
    /// set, decoding its image on first use; `None` for a texture without an image raio can
    /// decode.
    pub(super) fn texture(&mut self, index: usize, srgb: bool) -> Res<Option<usize>> {
        if let Some(&(_, t)) = self.texture_cache.iter().find(|(k, _)| *k == (index, srgb)) {
            return Ok(Some(t));
        }
        let root = self.root;
        let json = root
            .textures
            .get(index)
            .ok_or_else(|| format!("texture {index} does not exist"))?;
        let Some(image) = self.texture_images.get(index).copied().flatten() else {
            return Ok(None);
        };
        let sampler = match json.sampler {
            Some(s) => Some(
                root.samplers
                    .get(s.value())
                    .ok_or_else(|| format!("texture {index} uses a missing sampler"))?,
            ),
            None => None,
        };
        let (wrap_u, wrap_v) = sampler.map_or((Wrap::Repeat, Wrap::Repeat), |s| {
            (wrap(s.wrap_s), wrap(s.wrap_t))
        });
        let filter = match sampler.and_then(|s| s.mag_filter) {
            Some(Checked::Valid(MagFilter::Nearest)) => Filter::Nearest,
            _ => Filter::Bilinear,
        };
        // Minification always filters over the footprint (a file without mipmaps in its
        // minification filter still asks for a picture, not for aliasing); `*_MIPMAP_NEAREST`
        // keeps to one level.
        let mip_filter = match sampler.and_then(|s| s.min_filter) {
            Some(Checked::Valid(
                MinFilter::NearestMipmapNearest | MinFilter::LinearMipmapNearest,
            )) => MipFilter::Nearest,
            _ => MipFilter::Linear,
        };
        let key = (image, srgb, wrap_u, wrap_v, filter, mip_filter);
        let scene_index = if let Some(&(_, t)) = self.image_cache.iter().find(|(k, _)| *k == key) {
            t
        } else {
            let decoded_before = self
                .image_cache
                .iter()
                .find(|(k, _)| (k.0, k.1) == (image, srgb))
                .and_then(|&(_, t)| self.scene.textures.get(t).cloned());
            let mut texture = match decoded_before {
                Some(texture) => texture,
                None => self.decode_image(image, srgb)?,
            };
            texture.wrap_u = wrap_u;
            texture.wrap_v = wrap_v;
            texture.filter = filter;
            texture.mip_filter = mip_filter;
            let t = self.scene.textures.len();
            self.scene.textures.push(texture);
            self.image_cache.push((key, t));
            t
        };
        self.texture_cache.push(((index, srgb), scene_index));
        Ok(Some(scene_index))
    }

    /// The encoded bytes of glTF image `index` and a label naming it in messages.
    fn image_bytes(&self, index: usize) -> Res<(String, std::borrow::Cow<'_, [u8]>)> {
        let root = self.root;
        let image = root
            .images
            .get(index)
            .ok_or_else(|| format!("image {index} does not exist"))?;
        let label = image_label(image, index);
        let bytes: std::borrow::Cow<[u8]> = match (&image.uri, image.buffer_view) {
            (Some(u), _) => uri::load(&self.dir, u)
                .map_err(|e| format!("{label}: {e}"))?
                .into(),
            (None, Some(view)) => self
                .buffers
                .view(root, view.value())
                .map_err(|e| format!("{label}: {e}"))?
                .into(),
            (None, None) => return Err(format!("{label} has neither a uri nor a bufferView")),
        };
        Ok((label, bytes))
    }

    /// Decodes glTF image `index` into a texture (repeat, bilinear, trilinear) with its pyramid,
    /// its colour from sRGB when `srgb` is set.
    fn decode_image(&self, index: usize, srgb: bool) -> Res<Texture> {
        let (label, bytes) = self.image_bytes(index)?;
        let image = &self.root.images[index];
        let decoded = decode(&bytes, srgb).map_err(|e| format!("{label}: {e}"))?;
        let name = image
            .name
            .clone()
            .or_else(|| image.uri.as_deref().map(uri::shown))
            .unwrap_or_else(|| format!("image {index}"));
        Ok(Texture::new(name, decoded.0, decoded.1, decoded.2))
    }
}

/// Decodes PNG, JPEG or WebP bytes into (width, height, RGBA texels from the top row), converting
/// the colour channels from sRGB to linear when `srgb` is set.
fn decode(bytes: &[u8], srgb: bool) -> Res<(u32, u32, Vec<Vec4>)> {
    let reader = || {
        ImageReader::new(Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| format!("cannot read the image: {e}"))
    };
    let probe = reader()?;
    if probe.format().is_none() {
        return Err("not a PNG, JPEG or WebP image".to_string());
    }
    let (width, height) = probe
        .into_dimensions()
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    if width == 0 || height == 0 {
        return Err(format!("the image is {width}×{height} pixels"));
    }
    if width > MAX_SIDE || height > MAX_SIDE || u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(format!(
            "the image is {width}×{height} pixels, larger than raio accepts ({MAX_SIDE} a side, \
             256 Mpx in all)"
        ));
    }
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_PIXELS * 16);
    let mut decoder = reader()?;
    decoder.limits(limits);
    let image = decoder
        .decode()
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    let texels = if srgb {
        to_linear(image)
    } else {
        image
            .to_rgba32f()
            .pixels()
            .map(|p| Vec4::from_array(p.0))
            .collect()
    };
    if texels.len() as u64 != u64::from(width) * u64::from(height) {
        return Err("the decoded image does not have the size its header states".to_string());
    }
    Ok((width, height, texels))
}

/// sRGB-encoded colour to linear, alpha kept linear as glTF specifies.
fn to_linear(image: DynamicImage) -> Vec<Vec4> {
    match image {
        DynamicImage::ImageLuma8(_)
        | DynamicImage::ImageLumaA8(_)
        | DynamicImage::ImageRgb8(_)
        | DynamicImage::ImageRgba8(_) => {
            let lut: [f32; 256] = std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0));
            let linear = |c: u8| lut[usize::from(c)];
            image
                .to_rgba8()
                .pixels()
                .map(|p| {
                    let [r, g, b, a] = p.0;
                    Vec4::new(linear(r), linear(g), linear(b), f32::from(a) / 255.0)
                })
                .collect()
        }
        other => other
            .to_rgba32f()
            .pixels()
            .map(|p| {
                let [r, g, b, a] = p.0;
                Vec4::new(srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b), a)
            })
            .collect(),
    }
}
