//! Images used as textures: linear RGBA texels with their mip pyramid, sampled bilinearly at a
//! point or trilinearly over a footprint, with glTF's wrap modes and filters.
//!
//! The folder: the [`Texture`] here; its texels, as f32 or as the bytes of an 8-bit source
//! (`texels`); its mip pyramid (`mipmap`), ray differentials (`differential`) and their
//! footprint at a hit (`footprint`).

pub mod differential;
pub mod footprint;
pub mod mipmap;
pub mod texels;

use std::sync::Arc;

use glam::{Vec2, Vec4};

use crate::texture::mipmap::{MipLevel, pyramid};
use crate::texture::texels::Texels;
pub use crate::texture::texels::{linear_to_srgb, srgb_to_linear};

/// How texture coordinates outside [0, 1] are mapped back into the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    /// Tile the image.
    #[default]
    Repeat,
    /// Tile the image, mirroring every other copy.
    MirroredRepeat,
    /// Use the edge texel.
    ClampToEdge,
}

/// How texels are reconstructed between their centres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Filter {
    /// The nearest texel.
    Nearest,
    /// Bilinear interpolation of the four nearest texels.
    #[default]
    Bilinear,
}

/// The most probes a footprint is filtered by along its longer axis: footprints more elongated
/// than this are blurred across to keep the cost bounded.
pub const MAX_ANISOTROPY: f32 = 16.0;

/// How a footprint wider than a texel picks among the pyramid's levels (glTF's minification
/// filter: `*_MIPMAP_NEAREST` or `*_MIPMAP_LINEAR`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MipFilter {
    /// The level whose texels are nearest the footprint's size.
    Nearest,
    /// A blend of the two levels around the footprint's size (trilinear filtering).
    #[default]
    Linear,
}

/// How the renderer samples textures: filtered over each ray's footprint (its differentials, a
/// mip pyramid), or bilinearly at the hit point alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TextureFilter {
    /// Trilinear over the footprint of the ray's differentials (pbrt-v4's).
    #[default]
    Footprint,
    /// At the point, by the texture's magnification filter, however much of it a pixel covers.
    Bilinear,
}

impl TextureFilter {
    /// The filter called `name` (`footprint`, `bilinear`).
    pub fn from_name(name: &str) -> Option<TextureFilter> {
        match name {
            "footprint" => Some(TextureFilter::Footprint),
            "bilinear" => Some(TextureFilter::Bilinear),
            _ => None,
        }
    }
}

/// A decoded texture: row 0 is the top of the image, as in glTF (uv (0,0) is the top-left corner).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Name or source, for messages.
    pub name: String,
    /// Width in texels (≥ 1).
    pub width: u32,
    /// Height in texels (≥ 1).
    pub height: u32,
    /// RGBA, row-major from the top row.
    pub texels: Texels,
    /// Wrap mode along u.
    pub wrap_u: Wrap,
    /// Wrap mode along v.
    pub wrap_v: Wrap,
    /// Reconstruction filter where the texture is magnified (a texel covers more than a pixel).
    pub filter: Filter,
    /// How levels are chosen where it is minified.
    pub mip_filter: MipFilter,
    /// The levels below the image: half its size each, down to 1 × 1 (see [`crate::texture::mipmap`]).
    pub mips: Arc<Vec<MipLevel>>,
}

fn wrap_index(i: i64, n: u32, wrap: Wrap) -> usize {
    let n = i64::from(n);
    let wrapped = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let period = i.rem_euclid(2 * n);
            if period < n {
                period
            } else {
                2 * n - 1 - period
            }
        }
    };
    wrapped as usize
}

/// Where an image's texels are: the texture's own, or a level of its pyramid.
#[derive(Clone, Copy)]
enum ImageTexels<'a> {
    Own(&'a Texels),
    Level(&'a [Vec4]),
}

/// One image of a texture (the texture itself or a level of its pyramid) with the wrap modes.
struct Image<'a> {
    width: u32,
    height: u32,
    texels: ImageTexels<'a>,
    wrap: (Wrap, Wrap),
}

impl Image<'_> {
    fn texel(&self, x: i64, y: i64) -> Vec4 {
        let xi = wrap_index(x, self.width, self.wrap.0);
        let yi = wrap_index(y, self.height, self.wrap.1);
        let i = yi * self.width as usize + xi;
        match self.texels {
            ImageTexels::Own(t) => t.get(i),
            ImageTexels::Level(t) => t[i],
        }
    }

    /// The image at `uv` (finite) reconstructed by `filter`.
    fn sample(&self, uv: Vec2, filter: Filter) -> Vec4 {
        // Keep the coordinates in a range where f32 → i64 is exact and the wrap is cheap.
        let x = f64::from(uv.x).clamp(-1.0e9, 1.0e9) * f64::from(self.width);
        let y = f64::from(uv.y).clamp(-1.0e9, 1.0e9) * f64::from(self.height);
        match filter {
            Filter::Nearest => self.texel(x.floor() as i64, y.floor() as i64),
            Filter::Bilinear => {
                let (xs, ys) = (x - 0.5, y - 0.5);
                let (x0, y0) = (xs.floor(), ys.floor());
                let (fx, fy) = ((xs - x0) as f32, (ys - y0) as f32);
                let (x0, y0) = (x0 as i64, y0 as i64);
                let top = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), fx);
                let bottom = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), fx);
                top.lerp(bottom, fy)
            }
        }
    }
}

impl Texture {
    /// A texture of `width` × `height` linear texels (repeat, bilinear, trilinear between
    /// levels), its pyramid built.
    pub fn new(name: String, width: u32, height: u32, texels: Vec<Vec4>) -> Texture {
        Texture::of_texels(name, width, height, Texels::Float(Arc::new(texels)))
    }

    /// A texture of `width` × `height` texels kept as given (repeat, bilinear, trilinear), its
    /// pyramid built and kept the same way.
    pub fn of_texels(name: String, width: u32, height: u32, texels: Texels) -> Texture {
        let row = width as usize;
        let mips = pyramid(width, height, |j, out| texels.read(j * row, out));
        Texture::with_levels(name, width, height, texels, mips)
    }

    /// A texture of `width` × `height` texels whose pyramid comes with it (a KTX2 file's
    /// levels): `mips`, each level half the size of the one above (rounded down, at least 1),
    /// down to 1 × 1, as [`pyramid`] makes them.
    pub fn with_levels(
        name: String,
        width: u32,
        height: u32,
        texels: Texels,
        mips: Vec<MipLevel>,
    ) -> Texture {
        Texture {
            mips: Arc::new(mips),
            ..Texture::of_texels_without_pyramid(name, width, height, texels)
        }
    }

    /// The texture without the levels below it.
    fn of_texels_without_pyramid(name: String, width: u32, height: u32, texels: Texels) -> Texture {
        Texture {
            name,
            width,
            height,
            texels,
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            filter: Filter::Bilinear,
            mip_filter: MipFilter::Linear,
            mips: Arc::new(Vec::new()),
        }
    }

    /// Level `level` of the pyramid (0 the texture itself).
    fn level(&self, level: usize) -> Image<'_> {
        let wrap = (self.wrap_u, self.wrap_v);
        match level.checked_sub(1).and_then(|l| self.mips.get(l)) {
            Some(m) => Image {
                width: m.width,
                height: m.height,
                texels: ImageTexels::Level(&m.texels),
                wrap,
            },
            None => Image {
                width: self.width,
                height: self.height,
                texels: ImageTexels::Own(&self.texels),
                wrap,
            },
        }
    }

    /// Samples the texture at `uv` by its magnification filter, without regard to how much of
    /// it a pixel covers; non-finite coordinates give the texel at (0, 0).
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        self.level(0).sample(uv, self.filter)
    }

    /// The footprint spanned by `duv_dx` and `duv_dy`, the changes of the texture coordinates
    /// from one sample to the next along x and y, in texels of the full-size image: its longer
    /// axis (as a texture-coordinate vector) and the lengths of both (longer, shorter).
    fn footprint_axes(&self, duv_dx: Vec2, duv_dy: Vec2) -> (Vec2, f32, f32) {
        let size = Vec2::new(self.width as f32, self.height as f32);
        let (x, y) = ((duv_dx * size).length(), (duv_dy * size).length());
        if x >= y {
            (duv_dx, x, y)
        } else {
            (duv_dy, y, x)
        }
    }

    /// The pyramid level (fractional; 0 is the texture itself) whose texels are as wide as the
    /// footprint of `duv_dx` and `duv_dy` is across (see [`Texture::sample_footprint`]): log2 of
    /// its shorter axis in texels, or of the longer over [`MAX_ANISOTROPY`] where it is more
    /// elongated than that. Negative where the texture is magnified.
    pub fn footprint_level(&self, duv_dx: Vec2, duv_dy: Vec2) -> f32 {
        let (_, longer, shorter) = self.footprint_axes(duv_dx, duv_dy);
        shorter.max(longer / MAX_ANISOTROPY).log2()
    }

    /// Samples the texture at `uv` filtered over the footprint of `duv_dx` and `duv_dy`: where
    /// a texel covers all of it, exactly [`Texture::sample`] (the magnification filter); else
    /// the mean of probes spread evenly along the footprint's longer axis, as many as it is
    /// longer than across (up to [`MAX_ANISOTROPY`]), each bilinear in the level(s) of the
    /// pyramid of [`Texture::footprint_level`], blended between the two around it
    /// ([`MipFilter::Linear`], trilinear) or from the nearest one. A non-finite footprint is
    /// treated as a point.
    pub fn sample_footprint(&self, uv: Vec2, duv_dx: Vec2, duv_dy: Vec2) -> Vec4 {
        let (axis, longer, shorter) = self.footprint_axes(duv_dx, duv_dy);
        if longer.is_nan() || longer <= 1.0 || !longer.is_finite() {
            return self.sample(uv);
        }
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        let level = shorter
            .max(longer / MAX_ANISOTROPY)
            .log2()
            .clamp(0.0, self.mips.len() as f32);
        let probes = (longer / shorter.max(f32::MIN_POSITIVE))
            .ceil()
            .clamp(1.0, MAX_ANISOTROPY) as u32;
        let mut sum = Vec4::ZERO;
        for i in 0..probes {
            let along = (i as f32 + 0.5) / probes as f32 - 0.5;
            sum += self.sample_level(uv + axis * along, level);
        }
        sum / probes as f32
    }

    /// The texture at `uv` (finite) bilinear in fractional pyramid level `level` (within the
    /// pyramid), by the mip filter.
    fn sample_level(&self, uv: Vec2, level: f32) -> Vec4 {
        match self.mip_filter {
            MipFilter::Nearest => self
                .level(level.round() as usize)
                .sample(uv, Filter::Bilinear),
            MipFilter::Linear => {
                let below = level.floor();
                let fine = self.level(below as usize).sample(uv, Filter::Bilinear);
                if below == level {
                    return fine;
                }
                let coarse = self.level(below as usize + 1).sample(uv, Filter::Bilinear);
                fine.lerp(coarse, level - below)
            }
        }
    }
}
