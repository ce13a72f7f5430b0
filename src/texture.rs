//! Images used as textures: linear RGBA texels and bilinear sampling with glTF's wrap modes.

use glam::{Vec2, Vec4};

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

/// A decoded texture: row 0 is the top of the image, as in glTF (uv (0,0) is the top-left corner).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Name or source, for messages.
    pub name: String,
    /// Width in texels (≥ 1).
    pub width: u32,
    /// Height in texels (≥ 1).
    pub height: u32,
    /// Linear RGBA, row-major from the top row.
    pub texels: Vec<Vec4>,
    /// Wrap mode along u.
    pub wrap_u: Wrap,
    /// Wrap mode along v.
    pub wrap_v: Wrap,
    /// Reconstruction filter.
    pub filter: Filter,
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

impl Texture {
    fn texel(&self, x: i64, y: i64) -> Vec4 {
        let xi = wrap_index(x, self.width, self.wrap_u);
        let yi = wrap_index(y, self.height, self.wrap_v);
        self.texels[yi * self.width as usize + xi]
    }

    /// Samples the texture at `uv`; non-finite coordinates give the texel at (0, 0).
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        // Keep the coordinates in a range where f32 → i64 is exact and the wrap is cheap.
        let x = f64::from(uv.x).clamp(-1.0e9, 1.0e9) * f64::from(self.width);
        let y = f64::from(uv.y).clamp(-1.0e9, 1.0e9) * f64::from(self.height);
        match self.filter {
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
