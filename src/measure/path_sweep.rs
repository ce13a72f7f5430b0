//! The path integrator's rows of `raio bench error` (`--integrator path --sections path`): time
//! and error against the long path-traced reference for samples per pixel 1, 4, 16, … of each
//! series — the default (Sobol', MIS, Russian roulette), then one change each: independent
//! numbers, light sampling alone, BSDF sampling alone, no Russian roulette, lights chosen by
//! power alone instead of by the light tree — so the plot shows
//! what each part buys at equal time.

use crate::error::{Error, Result};
use crate::film::Film;
use crate::integrator::IntegratorKind;
use crate::integrator::path::Strategy;
use crate::integrator::path::light_choice::LightSampler;
use crate::job::options::RenderOptions;
use crate::measure::error_sweep::{Bench, Row};
use crate::measure::image_metrics::compare;
use crate::sampler::{SamplePattern, SamplerKind};

/// One series of the path rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathSeries {
    /// The row section (and legend) of the series.
    pub section: &'static str,
    /// Where its numbers come from.
    pub sampler: SamplerKind,
    /// How its light and BSDF sampling share the light.
    pub strategy: Strategy,
    /// Russian roulette on or off.
    pub roulette: bool,
    /// How a vertex chooses its light.
    pub lights: LightSampler,
}

/// The default series, then each with one part changed. A new variant is one more entry.
pub const PATH_SERIES: [PathSeries; 6] = [
    PathSeries {
        section: "path sobol",
        sampler: SamplerKind::Sobol,
        strategy: Strategy::Mis,
        roulette: true,
        lights: LightSampler::Tree,
    },
    PathSeries {
        section: "path independent",
        sampler: SamplerKind::Independent,
        strategy: Strategy::Mis,
        roulette: true,
        lights: LightSampler::Tree,
    },
    PathSeries {
        section: "path light only",
        sampler: SamplerKind::Sobol,
        strategy: Strategy::LightOnly,
        roulette: true,
        lights: LightSampler::Tree,
    },
    PathSeries {
        section: "path bsdf only",
        sampler: SamplerKind::Sobol,
        strategy: Strategy::BsdfOnly,
        roulette: true,
        lights: LightSampler::Tree,
    },
    PathSeries {
        section: "path no roulette",
        sampler: SamplerKind::Sobol,
        strategy: Strategy::Mis,
        roulette: false,
        lights: LightSampler::Tree,
    },
    PathSeries {
        section: "path power lights",
        sampler: SamplerKind::Sobol,
        strategy: Strategy::Mis,
        roulette: true,
        lights: LightSampler::Power,
    },
];

/// The factor between the spp of consecutive rows of a series.
const SPP_STEP: u32 = 4;

impl Bench<'_> {
    /// The rows of every series of [`PATH_SERIES`] against `reference` (the path-traced
    /// reference render); an error unless the bench renders with the path integrator.
    pub fn path_rows(&self, reference: &Film, rows: &mut Vec<Row>) -> Result<()> {
        if self.options.integrator != IntegratorKind::Path {
            return Err(Error::invalid(
                "--sections path measures the path integrator: add --integrator path",
            ));
        }
        for series in PATH_SERIES {
            let mut spp = 1;
            while spp <= self.settings.max_spp {
                // The independent series places its pixel samples by the stratified pattern.
                let pattern = match (series.sampler, self.options.pattern) {
                    (SamplerKind::Independent, SamplePattern::Sobol) => SamplePattern::Stratified,
                    (_, pattern) => pattern,
                };
                let options = RenderOptions {
                    spp,
                    pattern,
                    sampler: series.sampler,
                    strategy: series.strategy,
                    roulette: series.roulette,
                    light_sampler: series.lights,
                    ..self.options.clone()
                };
                let (film, stats) = self.render_with_options(&self.scene, &self.accel, &options)?;
                let note = format!(
                    "{} shadow, {} reflection, {} refraction rays",
                    stats.rays.shadow, stats.rays.reflection, stats.rays.refraction
                );
                rows.push(Row::of_render(
                    (series.section, spp.to_string(), spp),
                    &stats,
                    Some(compare(&film, reference)?),
                    note,
                ));
                self.say(&format!("{} {spp} spp", series.section));
                spp *= SPP_STEP;
            }
        }
        Ok(())
    }
}
