//! Sharded renders put back together. A shard's part is a linear float EXR of the whole image
//! (its own tiles rendered, the rest black, which the EXR's run-length coding stores in almost no
//! space) carrying metadata: a fingerprint of the scene's content and of every setting that
//! changes pixels, the shard's index and count, and the image size. [`merge`] checks that the
//! parts belong together — one render, every shard once — and takes each tile from its owner, so
//! the result is the film one unsharded render makes, to the byte.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use exr::prelude::{AttributeValue, Text, WritableImage};
use glam::Vec3;

use crate::error::{Error, Result};
use crate::film::Film;
use crate::film::atomic_write::write_atomically;
use crate::film::shard::Shard;
use crate::film::window::{PixelWindow, TILE};
use crate::job::Job;

const FINGERPRINT: &str = "raio.fingerprint";
const INDEX: &str = "raio.shard";
const COUNT: &str = "raio.shards";
const TILE_SIDE: &str = "raio.tile";

/// What a part says about itself.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartInfo {
    /// The fingerprint of the render it belongs to.
    pub fingerprint: String,
    /// Which shard it holds.
    pub shard: Shard,
}

/// Two FNV-1a hashes (different offsets) over formatted text, 128 bits together.
struct Fingerprint([u64; 2]);

impl std::fmt::Write for Fingerprint {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for byte in s.bytes() {
            for h in &mut self.0 {
                *h = (*h ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        Ok(())
    }
}

/// The fingerprint of everything that decides a job's pixels: the loaded scene (geometry,
/// materials, textures, lights, settings), the camera's matrices and image size, and the options
/// that change samples — not the thread count, the progress bar or the shard.
pub fn fingerprint(job: &Job) -> String {
    let mut h = Fingerprint([0xcbf2_9ce4_8422_2325, 0x6c62_272e_07bb_0142]);
    let o = &job.options;
    let _ = write!(
        h,
        "{:?}|{:?}|{:?}|{}x{}|{} {} {:?} {} {} {:?} {:?} {:?}",
        job.scene,
        job.camera.world_from_camera,
        job.camera.clip_from_camera,
        job.camera.width,
        job.camera.height,
        o.spp,
        o.seed,
        o.crop,
        o.max_depth,
        o.aov,
        o.pattern,
        o.filter,
        o.adaptive
    );
    format!("{:016x}{:016x}", h.0[0], h.0[1])
}

/// Writes a shard's film as a part file (EXR, atomically).
pub fn write_part(path: &Path, film: &Film, info: &PartInfo) -> Result<()> {
    let mut layer = film.exr_layer(None);
    let other = &mut layer.attributes.other;
    other.insert(
        Text::from(FINGERPRINT),
        AttributeValue::Text(Text::from(info.fingerprint.as_str())),
    );
    other.insert(
        Text::from(INDEX),
        AttributeValue::I32(info.shard.index as i32),
    );
    other.insert(
        Text::from(COUNT),
        AttributeValue::I32(info.shard.count as i32),
    );
    other.insert(Text::from(TILE_SIDE), AttributeValue::I32(TILE as i32));
    write_atomically(path, |temp| {
        exr::prelude::Image::from_layer(layer)
            .write()
            .to_file(temp)
            .map_err(|e| e.to_string())
    })
}

/// Reads a part file: its film and what it says about itself.
pub fn read_part(path: &Path) -> Result<(Film, PartInfo)> {
    let fail = |message: String| Error::file(path, message);
    let image = exr::prelude::read_first_flat_layer_from_file(path)
        .map_err(|e| fail(format!("cannot read the part: {e}")))?;
    let layer = &image.layer_data;
    let attribute = |name: &str| layer.attributes.other.get(&Text::from(name));
    let number = |name: &str| match attribute(name) {
        Some(AttributeValue::I32(v)) if *v >= 0 => Ok(*v as u32),
        _ => Err(fail(format!(
            "not a raio shard: no `{name}` attribute (render it with --shard K/N)"
        ))),
    };
    let fingerprint = match attribute(FINGERPRINT) {
        Some(AttributeValue::Text(t)) => t.to_string(),
        _ => {
            return Err(fail(
                "not a raio shard: no fingerprint (render it with --shard K/N)".into(),
            ));
        }
    };
    let (index, count, tile) = (number(INDEX)?, number(COUNT)?, number(TILE_SIDE)?);
    if count == 0 || index >= count || tile != TILE {
        return Err(fail(format!(
            "shard {index} of {count} with {tile}-pixel tiles is not a part this raio can merge"
        )));
    }
    let (width, height) = (layer.size.0 as u32, layer.size.1 as u32);
    let channel = |name: &str| {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.eq(name))
            .map(|c| c.sample_data.values_as_f32().collect::<Vec<f32>>())
    };
    let (Some(r), Some(g), Some(b)) = (channel("R"), channel("G"), channel("B")) else {
        return Err(fail("a part needs R, G and B channels".into()));
    };
    let depth = channel("Z");
    let normal = match (channel("N.X"), channel("N.Y"), channel("N.Z")) {
        (Some(x), Some(y), Some(z)) => Some(
            (0..x.len())
                .map(|i| Vec3::new(x[i], y[i], z[i]))
                .collect::<Vec<_>>(),
        ),
        _ => None,
    };
    let film = Film {
        width,
        height,
        color: (0..r.len()).map(|i| Vec3::new(r[i], g[i], b[i])).collect(),
        depth,
        normal,
    };
    Ok((
        film,
        PartInfo {
            fingerprint,
            shard: Shard { index, count },
        },
    ))
}

/// Puts the parts of one sharded render back together: every shard of the same render exactly
/// once. Errors name the file that does not belong, the shards given twice or the ones missing.
pub fn merge(paths: &[PathBuf]) -> Result<Film> {
    let Some(first_path) = paths.first() else {
        return Err(Error::invalid(
            "merge needs the part files of a sharded render",
        ));
    };
    let mut parts = Vec::with_capacity(paths.len());
    for path in paths {
        parts.push(read_part(path)?);
    }
    let (first, info) = (&parts[0].0, &parts[0].1);
    let count = info.shard.count;
    let mut owner: Vec<Option<usize>> = vec![None; count as usize];
    for (k, (film, part)) in parts.iter().enumerate() {
        let path = &paths[k];
        let same_size = (film.width, film.height) == (first.width, first.height);
        let same_layers = film.depth.is_some() == first.depth.is_some()
            && film.normal.is_some() == film.depth.is_some();
        if part.fingerprint != info.fingerprint || part.shard.count != count || !same_size {
            return Err(Error::file(
                path,
                format!(
                    "belongs to another render than {} (a different scene, camera or setting, or another shard count)",
                    first_path.display()
                ),
            ));
        }
        if !same_layers {
            return Err(Error::file(
                path,
                format!("has other layers than {}", first_path.display()),
            ));
        }
        let slot = &mut owner[part.shard.index as usize];
        if let Some(other) = *slot {
            return Err(Error::invalid(format!(
                "shard {} of {count} is given twice: {} and {}",
                part.shard.index,
                paths[other].display(),
                path.display()
            )));
        }
        *slot = Some(k);
    }
    let missing: Vec<String> = (0..count as usize)
        .filter(|&i| owner[i].is_none())
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(Error::invalid(format!(
            "missing shard{} {} of {count} (numbered from 0)",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        )));
    }
    let owner: Vec<usize> = owner.into_iter().flatten().collect();
    let window = PixelWindow::whole(first.width, first.height);
    let mut film = Film::new(first.width, first.height, first.depth.is_some());
    for y in 0..window.y1 {
        for x in 0..window.x1 {
            let tile = window.tile_of(x, y);
            let from = &parts[owner[tile % count as usize]].0;
            film.set(x, y, &from.get(x, y));
        }
    }
    Ok(film)
}
