//! `[render]`: image size, samples, bounces, background, the ambient term I_a, attenuation,
//! default shading and shadows.

use crate::camera::view::FRAMING_DIRECTION;
use glam::Vec3;

use super::schema::{AttenuationName, RenderTable};
use super::{non_negative, reject};
use crate::job::limits::{DEFAULT_MAX_DEPTH, MAX_DEPTH, MAX_IMAGE_SIDE, MAX_SPP};
use crate::light::Attenuation;
use crate::material::Shading;
use crate::material::glossy::{DEFAULT_GLOSSY_SAMPLES, MAX_GLOSSY_SAMPLES};
use crate::scene::Settings;

/// I_a when the file does not give it: 0.1 grey.
pub const DEFAULT_AMBIENT: f32 = 0.1;
/// K of the lecture's 1/(r + K) when the file does not give it.
pub const DEFAULT_ATTENUATION_K: f32 = 1.0;

fn in_range(
    what: &str,
    field: &str,
    v: Option<u32>,
    lo: u32,
    hi: u32,
) -> Result<Option<u32>, String> {
    match v {
        Some(v) if !(lo..=hi).contains(&v) => Err(format!(
            "{what}: `{field}` must be between {lo} and {hi}, found {v}"
        )),
        v => Ok(v),
    }
}

/// The render settings of `[render]` (all defaults when it is absent).
pub fn settings(table: Option<RenderTable>) -> Result<Settings, String> {
    let t = table.unwrap_or_default();
    let what = "[render]";
    let attenuation = match t.attenuation.unwrap_or(AttenuationName::Lecture) {
        AttenuationName::Lecture => {
            let k = t.attenuation_k.map_or(DEFAULT_ATTENUATION_K, |k| k.0);
            if k < 0.0 {
                return Err(format!("{what}: `attenuation_k` must be ≥ 0, found {k}"));
            }
            Attenuation::Lecture { k }
        }
        other => {
            reject(
                what,
                "attenuation_k",
                t.attenuation_k.is_some(),
                "it only applies to attenuation = \"lecture\"",
            )?;
            if other == AttenuationName::InverseSquare {
                Attenuation::InverseSquare
            } else {
                Attenuation::None
            }
        }
    };
    Ok(Settings {
        width: in_range(what, "width", t.width, 1, MAX_IMAGE_SIDE)?,
        height: in_range(what, "height", t.height, 1, MAX_IMAGE_SIDE)?,
        spp: in_range(what, "spp", t.spp, 1, MAX_SPP)?,
        max_depth: in_range(what, "max_depth", t.max_depth, 0, MAX_DEPTH)?
            .unwrap_or(DEFAULT_MAX_DEPTH),
        background: non_negative(what, "background", t.background.map_or(Vec3::ZERO, |c| c.0))?,
        ambient: non_negative(
            what,
            "ambient",
            t.ambient.map_or(Vec3::splat(DEFAULT_AMBIENT), |c| c.0),
        )?,
        attenuation,
        shading: t.shading.unwrap_or(Shading::Phong),
        shadows: t.shadows.unwrap_or(true),
        pattern: match (t.pattern, t.spp) {
            (Some(p), Some(spp)) => {
                p.check(spp).map_err(|e| format!("{what}: {e}"))?;
                Some(p)
            }
            (p, _) => p,
        },
        glossy_samples: in_range(
            what,
            "glossy_samples",
            t.glossy_samples,
            1,
            MAX_GLOSSY_SAMPLES,
        )?
        .unwrap_or(DEFAULT_GLOSSY_SAMPLES),
        framing_direction: FRAMING_DIRECTION,
        // `[environment]` is its own table (see `environment.rs`).
        environment: None,
        texture_filter: t.texture_filter,
        integrator: t.integrator,
        sampler: t.sampler,
        default_light: false,
        adaptive: match t.adaptive.map(|n| n.0) {
            Some(a) if !(a.is_finite() && (0.0..=3.0).contains(&a)) => {
                return Err(format!(
                    "{what}: `adaptive` is the anti-aliasing threshold |Δr| + |Δg| + |Δb|, from 0 \
                     to 3 (POV-Ray's default 0.3), found {a}"
                ));
            }
            a => a,
        },
    })
}
