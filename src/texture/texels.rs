//! The texels of one image or pyramid level: linear f32 RGBA, or, where the source image has
//! 8 bits a channel (PNG, JPEG and WebP textures nearly always do), its bytes as stored — a
//! quarter of the memory — read through a 256-entry table per channel: sRGB-decoded colour for
//! colour textures, n/255 for the other channels. Colour textures read exactly as their decode
//! to f32 gave them; the others within an ulp of it (the test is beside the decoder,
//! `scene/gltf/images.rs`). The sRGB transfer functions live here too. (Pyramid levels
//! are f32: see [`crate::texture::mipmap`].)

use std::sync::{Arc, LazyLock};

use glam::Vec4;

/// How the colour channels of 8-bit texels are encoded (alpha is always linear).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// sRGB-encoded colour (base colour, emissive, specular colour).
    Srgb,
    /// Linear values (normals, occlusion, metallic-roughness...).
    Linear,
}

/// n/255 for every byte n, rounded once (the image crate's own conversion to f32 is an ulp
/// off it for some bytes).
static DIVIDED: LazyLock<[f32; 256]> = LazyLock::new(|| std::array::from_fn(|n| n as f32 / 255.0));

/// The linear value of every sRGB-encoded byte.
static SRGB: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|n| srgb_to_linear(n as f32 / 255.0)));

impl Encoding {
    /// The linear value of each byte of a colour channel, and of alpha.
    fn tables(self) -> (&'static [f32; 256], &'static [f32; 256]) {
        match self {
            Encoding::Srgb => (&SRGB, &DIVIDED),
            Encoding::Linear => (&DIVIDED, &DIVIDED),
        }
    }
}

/// Row-major texels from the top row, shared (never changed once made): a scene's copy shares
/// its textures' texels with the scene it came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Texels {
    /// Linear RGBA.
    Float(Arc<Vec<Vec4>>),
    /// Four bytes a texel (RGBA), the colour encoded as `encoding` says.
    Bytes {
        /// R, G, B, A, R, G, B, A...
        rgba: Arc<Vec<u8>>,
        /// The colour channels' encoding.
        encoding: Encoding,
    },
}

impl Texels {
    /// How many texels there are.
    pub fn len(&self) -> usize {
        match self {
            Texels::Float(t) => t.len(),
            Texels::Bytes { rgba, .. } => rgba.len() / 4,
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Texels `first`, `first` + 1, ... into `out`, linear RGBA.
    pub fn read(&self, first: usize, out: &mut [Vec4]) {
        match self {
            Texels::Float(t) => out.copy_from_slice(&t[first..][..out.len()]),
            Texels::Bytes { rgba, encoding } => {
                let (colour, alpha) = encoding.tables();
                let bytes = rgba[4 * first..][..4 * out.len()].chunks_exact(4);
                for (o, c) in out.iter_mut().zip(bytes) {
                    let at = |b: u8| colour[usize::from(b)];
                    *o = Vec4::new(at(c[0]), at(c[1]), at(c[2]), alpha[usize::from(c[3])]);
                }
            }
        }
    }

    /// Texel `i`, linear RGBA.
    pub fn get(&self, i: usize) -> Vec4 {
        match self {
            Texels::Float(t) => t[i],
            Texels::Bytes { rgba, encoding } => {
                let (colour, alpha) = encoding.tables();
                let [r, g, b, a] = [
                    rgba[4 * i],
                    rgba[4 * i + 1],
                    rgba[4 * i + 2],
                    rgba[4 * i + 3],
                ];
                let at = |c: u8| colour[usize::from(c)];
                Vec4::new(at(r), at(g), at(b), alpha[usize::from(a)])
            }
        }
    }
}

/// Converts an sRGB-encoded channel in [0, 1] to linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Converts a linear channel to sRGB encoding, clamped to [0, 1].
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}
