//! KHR_texture_basisu: KTX2 images supercompressed with Basis Universal (ETC1S in BasisLZ, or
//! UASTC, with or without Zstandard), transcoded to 8-bit RGBA by the `basisu` crate — a
//! pure-Rust port of Binomial's C++ transcoder, byte-exact against it, so no C++ toolchain is
//! needed to build raio. The levels below the image come from the file where it holds the whole
//! chain down to 1 × 1 (they are what its author made); a file with fewer levels gets raio's own
//! pyramid. Sizes are checked before anything is transcoded, so a header that claims a huge image
//! is refused, not allocated.

use std::sync::Arc;

use basisu::{DecodeFlags, TargetFormat, Transcoder};
use glam::Vec4;

use super::Res;
use crate::texture::Texture;
use crate::texture::mipmap::MipLevel;
use crate::texture::texels::{Encoding, Texels};

/// The twelve bytes a KTX2 file begins with.
const IDENTIFIER: &[u8; 12] = b"\xABKTX 20\xBB\r\n\x1A\n";

/// Whether `bytes` are a KTX2 file (by its identifier).
pub fn is_ktx2(bytes: &[u8]) -> bool {
    bytes.starts_with(IDENTIFIER)
}

/// Reads a little-endian u32 / u64 at `at`.
fn u32_at(bytes: &[u8], at: usize) -> Option<u64> {
    Some(u64::from(u32::from_le_bytes(
        bytes.get(at..at + 4)?.try_into().ok()?,
    )))
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?))
}

/// The most mip levels a KTX2 file raio accepts may hold (a 16384-texel side has 15).
const MAX_LEVELS: u64 = 15;

/// Checks the KTX2 header's sizes before the transcoder sees them (it trusts them, and would
/// try to allocate what a corrupt length says): the image no larger than `check_size` accepts,
/// at most [`MAX_LEVELS`] levels, every level and the supercompression data inside the file,
/// and no level inflating to more bytes than its 4 × 4 blocks hold (16 bytes a block).
fn check_header(bytes: &[u8], check_size: &impl Fn(u32, u32) -> Res<()>) -> Res<()> {
    let truncated = || "the KTX2 header is cut short".to_string();
    let field = |at: usize| u32_at(bytes, at).ok_or_else(truncated);
    let (width, height) = (field(20)?, field(24)?);
    let as_side = |n: u64| u32::try_from(n).unwrap_or(u32::MAX);
    check_size(as_side(width), as_side(height.max(1)))?;
    let (depth, layers, faces) = (field(28)?, field(32)?.max(1), field(36)?.max(1));
    let levels = field(40)?.max(1);
    if levels > MAX_LEVELS || depth > 1 || layers > 1 || faces > 1 {
        return Err(format!(
            "the KTX2 header states {levels} levels, depth {depth}, {layers} layers and {faces} \
             faces: a glTF texture is one 2D image of at most {MAX_LEVELS} levels"
        ));
    }
    let file = bytes.len() as u64;
    let inside =
        |offset: u64, length: u64| offset.checked_add(length).is_some_and(|end| end <= file);
    let (sgd_offset, sgd_length) = (
        u64_at(bytes, 64).ok_or_else(truncated)?,
        u64_at(bytes, 72).ok_or_else(truncated)?,
    );
    if !inside(sgd_offset, sgd_length) {
        return Err("the KTX2 supercompression data lies outside the file".to_string());
    }
    for level in 0..levels {
        let at = 80 + 24 * level as usize;
        let read = |k: usize| u64_at(bytes, at + 8 * k).ok_or_else(truncated);
        let (offset, length, inflated) = (read(0)?, read(1)?, read(2)?);
        let blocks = |n: u64| (n >> level).max(1).div_ceil(4);
        let most = 16 * blocks(width) * blocks(height.max(1));
        if !inside(offset, length) || inflated > most {
            return Err(format!(
                "KTX2 level {level} states {length} bytes at {offset} inflating to {inflated}, \
                 for a file of {file} bytes and at most {most} bytes of blocks"
            ));
        }
    }
    Ok(())
}

/// The image's texels at `level`, as 8-bit RGBA in the encoding of `encoding`.
fn level_texels(file: &Transcoder, level: u32, encoding: Encoding) -> Res<(u32, u32, Texels)> {
    let info = file
        .image_level_info(level)
        .map_err(|e| format!("KTX2 level {level}: {e:?}"))?;
    let rgba = file
        .transcode(level, TargetFormat::Rgba32, DecodeFlags::NONE)
        .map_err(|e| format!("cannot transcode KTX2 level {level}: {e:?}"))?;
    if rgba.len() as u64 != 4 * u64::from(info.width) * u64::from(info.height) {
        return Err(format!(
            "KTX2 level {level} transcoded to {} bytes for {}×{} texels",
            rgba.len(),
            info.width,
            info.height
        ));
    }
    let texels = Texels::Bytes {
        rgba: Arc::new(rgba),
        encoding,
    };
    Ok((info.width, info.height, texels))
}

/// The file's levels below the image as a pyramid (linear f32, as raio's own levels are kept),
/// where they are the whole chain of halved sizes down to 1 × 1; `None` otherwise.
fn file_pyramid(
    file: &Transcoder,
    (width, height): (u32, u32),
    encoding: Encoding,
) -> Res<Option<Vec<MipLevel>>> {
    let halved = |n: u32| (n / 2).max(1);
    let mut size = (width, height);
    let mut levels = Vec::new();
    for level in 1..file.level_count() {
        if size == (1, 1) {
            break;
        }
        size = (halved(size.0), halved(size.1));
        let (w, h, texels) = level_texels(file, level, encoding)?;
        if (w, h) != size {
            return Ok(None);
        }
        let mut linear = vec![Vec4::ZERO; texels.len()];
        texels.read(0, &mut linear);
        levels.push(MipLevel {
            width: w,
            height: h,
            texels: linear,
        });
    }
    Ok((size == (1, 1)).then_some(levels))
}

/// Decodes a KTX2 file into a texture named `name`, its colour read as sRGB when `srgb` is set
/// (as glTF says of the texture's use, whatever the file's transfer function). `check_size`
/// refuses sizes raio does not accept, before anything is transcoded.
pub fn decode(
    bytes: &[u8],
    srgb: bool,
    name: String,
    check_size: impl Fn(u32, u32) -> Res<()>,
) -> Res<Texture> {
    check_header(bytes, &check_size)?;
    let file = Transcoder::new(bytes)
        .map_err(|e| format!("not a Basis Universal KTX2 image (ETC1S or UASTC): {e:?}"))?;
    if file.is_video() {
        return Err("a KTX2 video: a glTF texture is one 2D image".to_string());
    }
    let (width, height) = file.base_dimensions();
    check_size(width, height)?;
    let encoding = if srgb {
        Encoding::Srgb
    } else {
        Encoding::Linear
    };
    let (_, _, texels) = level_texels(&file, 0, encoding)?;
    Ok(match file_pyramid(&file, (width, height), encoding)? {
        Some(levels) => Texture::with_levels(name, width, height, texels, levels),
        None => Texture::of_texels(name, width, height, texels),
    })
}
