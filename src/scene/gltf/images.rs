//! Material textures: PNG, JPEG, WebP (EXT_texture_webp) and KTX2 (KHR_texture_basisu, see
//! [`super::ktx2`]) images decoded from files, data: URIs or buffer views, kept as their 8-bit
//! texels where they have 8 bits a channel, else as linear RGBA.
//!
//! Colour textures (base colour, emissive, specular colour) are decoded from sRGB, the others
//! (normal, occlusion, metallic-roughness...) read as stored. Each image is decoded once per
//! encoding; textures that share it with other sampler settings copy its texels.

use std::io::Cursor;
use std::sync::Arc;

use glam::Vec4;
use gltf::json::{
    self,
    texture::{MagFilter, MinFilter, WrappingMode},
    validation::Checked,
};
use image::{DynamicImage, ImageReader, Limits};
use rayon::prelude::*;

use super::{Loader, Res, ktx2, uri};
use crate::texture::texels::{Encoding, Texels};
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

/// The image a texture shows, and the one it falls back to where that cannot be decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct TextureImage {
    /// The image to decode: the texture's KHR_texture_basisu (KTX2) image, else its
    /// EXT_texture_webp image, else its `source`.
    pub image: usize,
    /// The texture's own `source` (PNG or JPEG), where `image` is an extension's image.
    pub fallback: Option<usize>,
}

/// The image each texture shows (`None`: it has none, with a warning).
pub(super) fn texture_images(root: &json::Root) -> (Vec<Option<TextureImage>>, Vec<String>) {
    let mut warnings = Vec::new();
    let images = root
        .textures
        .iter()
        .enumerate()
        .map(|(t, texture)| {
            let extension = |name: &str| {
                texture
                    .extensions
                    .as_ref()
                    .and_then(|e| e.others.get(name))
                    .and_then(|w| w.get("source"))
                    .and_then(serde_json::Value::as_u64)
                    .and_then(|i| usize::try_from(i).ok())
            };
            // Without `source`, the gltf crate reads u32::MAX.
            let source = Some(texture.source.value()).filter(|&s| s != u32::MAX as usize);
            let chosen = extension("KHR_texture_basisu")
                .or_else(|| extension("EXT_texture_webp"))
                .or(source);
            if chosen.is_none() {
                warnings.push(format!("texture {t} has no image: it is not applied"));
            }
            chosen.map(|image| TextureImage {
                image,
                fallback: source.filter(|&s| s != image),
            })
        })
        .collect();
    (images, warnings)
}

/// The (image, sRGB) pairs the file's materials refer to, each once, in order of first
/// reference: what [`Loader::predecode`] decodes before the materials are built.
fn images_referenced(
    root: &json::Root,
    texture_images: &[Option<TextureImage>],
) -> Vec<(usize, bool)> {
    let mut wanted = Vec::new();
    for (texture, srgb) in root
        .materials
        .iter()
        .flat_map(super::materials::texture_references)
    {
        if let Some(&Some(TextureImage { image, .. })) = texture_images.get(texture)
            && !wanted.contains(&(image, srgb))
        {
            wanted.push((image, srgb));
        }
    }
    wanted
}

impl Loader<'_> {
    /// Decodes every image the materials refer to (with its pyramid) at once, in parallel, for
    /// [`Loader::texture`] to take: one after another, five 2048² images took most of a second.
    /// A failure is kept and reported only where the image is used, as a decode on first use
    /// would report it; images no material ends up using are dropped with the loader.
    pub(super) fn predecode(&mut self) {
        let wanted = images_referenced(self.root, &self.texture_images);
        let this = &*self;
        let decoded = wanted
            .par_iter()
            .map(|&(image, srgb)| ((image, srgb), this.decode_image(image, srgb)))
            .collect();
        self.predecoded = decoded;
    }

    /// Image `index` decoded (from sRGB when `srgb` is set): taken from those
    /// [`Loader::predecode`] decoded, else decoded now.
    fn decoded_image(&mut self, index: usize, srgb: bool) -> Res<Texture> {
        match self
            .predecoded
            .iter()
            .position(|(k, _)| *k == (index, srgb))
        {
            Some(at) => self.predecoded.swap_remove(at).1,
            None => self.decode_image(index, srgb),
        }
    }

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
        let Some(source) = self.texture_images.get(index).copied().flatten() else {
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
        let sampling = (wrap_u, wrap_v, filter, mip_filter);
        let scene_index = match self.scene_texture(source.image, srgb, sampling) {
            Ok(t) => t,
            Err(e) => {
                let Some(fallback) = source.fallback else {
                    return Err(e);
                };
                self.warn(format!(
                    "texture {index}: {e}; its fallback image {fallback} is used instead"
                ));
                self.scene_texture(fallback, srgb, sampling)?
            }
        };
        self.texture_cache.push(((index, srgb), scene_index));
        Ok(Some(scene_index))
    }

    /// The scene texture of glTF image `image` (from sRGB when `srgb` is set) with the sampler
    /// settings `sampling`: one made before, a copy of one with other settings (sharing its
    /// texels), or the image decoded now.
    fn scene_texture(
        &mut self,
        image: usize,
        srgb: bool,
        (wrap_u, wrap_v, filter, mip_filter): (Wrap, Wrap, Filter, MipFilter),
    ) -> Res<usize> {
        let key = (image, srgb, wrap_u, wrap_v, filter, mip_filter);
        if let Some(&(_, t)) = self.image_cache.iter().find(|(k, _)| *k == key) {
            return Ok(t);
        }
        let decoded_before = self
            .image_cache
            .iter()
            .find(|(k, _)| (k.0, k.1) == (image, srgb))
            .and_then(|&(_, t)| self.scene.textures.get(t).cloned());
        let mut texture = match decoded_before {
            Some(texture) => texture,
            None => self.decoded_image(image, srgb)?,
        };
        texture.wrap_u = wrap_u;
        texture.wrap_v = wrap_v;
        texture.filter = filter;
        texture.mip_filter = mip_filter;
        let t = self.scene.textures.len();
        self.scene.textures.push(texture);
        self.image_cache.push((key, t));
        Ok(t)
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
        let name = image
            .name
            .clone()
            .or_else(|| image.uri.as_deref().map(uri::shown))
            .unwrap_or_else(|| format!("image {index}"));
        let texture = if ktx2::is_ktx2(&bytes) {
            ktx2::decode(&bytes, srgb, name, check_size)
        } else {
            decode(&bytes, srgb).map(|(w, h, texels)| Texture::of_texels(name, w, h, texels))
        };
        texture.map_err(|e| format!("{label}: {e}"))
    }
}

/// Refuses an image of no texels, or larger than raio accepts.
fn check_size(width: u32, height: u32) -> Res<()> {
    if width == 0 || height == 0 {
        return Err(format!("the image is {width}×{height} pixels"));
    }
    if width > MAX_SIDE || height > MAX_SIDE || u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(format!(
            "the image is {width}×{height} pixels, larger than raio accepts ({MAX_SIDE} a side, \
             256 Mpx in all)"
        ));
    }
    Ok(())
}

/// Decodes PNG, JPEG or WebP bytes into (width, height, RGBA texels from the top row), converting
/// the colour channels from sRGB to linear when `srgb` is set.
fn decode(bytes: &[u8], srgb: bool) -> Res<(u32, u32, Texels)> {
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
    check_size(width, height)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_PIXELS * 16);
    let mut decoder = reader()?;
    decoder.limits(limits);
    let image = decoder
        .decode()
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    let texels = texels_of(image, srgb);
    if texels.len() as u64 != u64::from(width) * u64::from(height) {
        return Err("the decoded image does not have the size its header states".to_string());
    }
    Ok((width, height, texels))
}

/// The texels of a decoded image: its bytes as they are where it has 8 bits a channel (grey
/// and grey-alpha widened to RGBA), else linear f32; colour from sRGB when `srgb` is set, alpha
/// kept linear as glTF specifies.
fn texels_of(image: DynamicImage, srgb: bool) -> Texels {
    let encoding = if srgb {
        Encoding::Srgb
    } else {
        Encoding::Linear
    };
    match image {
        DynamicImage::ImageLuma8(_)
        | DynamicImage::ImageLumaA8(_)
        | DynamicImage::ImageRgb8(_)
        | DynamicImage::ImageRgba8(_) => Texels::Bytes {
            rgba: Arc::new(image.into_rgba8().into_raw()),
            encoding,
        },
        other => {
            let decode = |c: f32| if srgb { srgb_to_linear(c) } else { c };
            let float = other.to_rgba32f();
            let texels = float.pixels().map(|p| {
                let [r, g, b, a] = p.0;
                Vec4::new(decode(r), decode(g), decode(b), a)
            });
            Texels::Float(Arc::new(texels.collect()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The f32 texels an 8-bit image was decoded to before it was kept as bytes: colour from
    /// sRGB through n/255, alpha n/255; other textures through the image crate's conversion.
    fn decoded_as_floats(image: &DynamicImage, srgb: bool) -> Vec<Vec4> {
        let pixels = image.to_rgba8();
        let floats = image.to_rgba32f();
        let divided = |c: u8| f32::from(c) / 255.0;
        pixels
            .pixels()
            .zip(floats.pixels())
            .map(|(p, f)| match srgb {
                true => {
                    let colour = |c: u8| srgb_to_linear(divided(c));
                    Vec4::new(colour(p[0]), colour(p[1]), colour(p[2]), divided(p[3]))
                }
                false => Vec4::from_array(f.0),
            })
            .collect()
    }

    #[test]
    fn eight_bit_texels_read_as_their_f32_decode_gave_them() {
        // Every byte value in every channel, grey and RGBA: colour textures bit for bit, the
        // others within an ulp (n/255 rounded once, where the image crate's conversion is an
        // ulp off for some bytes).
        let rgba = image::RgbaImage::from_fn(256, 4, |x, y| {
            let n = x as u8;
            image::Rgba([n, n.wrapping_add(y as u8 * 61), n ^ 0x5a, 255 - n])
        });
        let grey = image::GrayAlphaImage::from_fn(256, 1, |x, _| image::LumaA([x as u8, 7]));
        for image in [
            DynamicImage::ImageRgba8(rgba),
            DynamicImage::ImageLumaA8(grey),
        ] {
            for srgb in [true, false] {
                let want = decoded_as_floats(&image, srgb);
                let texels = texels_of(image.clone(), srgb);
                assert!(matches!(texels, Texels::Bytes { .. }));
                for (i, w) in want.iter().enumerate() {
                    let got = texels.get(i);
                    let off = (got - *w).abs().max_element();
                    let allowed = if srgb { 0.0 } else { 6e-8 };
                    assert!(off <= allowed, "texel {i} (sRGB {srgb}): {got} against {w}");
                }
            }
        }
        // Read without the sRGB table, colour texels are far off.
        let plain = Texels::Bytes {
            rgba: Arc::new(vec![128, 128, 128, 255]),
            encoding: Encoding::Linear,
        };
        assert!((plain.get(0).x - srgb_to_linear(128.0 / 255.0)).abs() > 0.2);
    }
}
