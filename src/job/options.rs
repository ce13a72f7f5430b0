//! How to render — samples, seed, threads, crop window, bounces, layers, progress — shared by
//! both render paths (the ray caster and the rasterizer) and resolved by [`crate::job`].

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::film::shard::Shard;
use crate::film::window::PixelWindow;
use crate::integrator::path::Strategy;
use crate::integrator::path::light_choice::LightSampler;
use crate::integrator::visibility::Visibility;
use crate::integrator::{IntegratorKind, Tracer};
use crate::job::limits::{DEFAULT_MAX_DEPTH, check_size};
use crate::sampler::{PixelFilter, SamplePattern, SamplerKind, Samples};
use crate::scene::Scene;
use crate::texture::TextureFilter;

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Samples per pixel (1 = exactly through the pixel centre).
    pub spp: u32,
    /// Seed of the sample pattern.
    pub seed: u64,
    /// Worker threads; 0 uses every core.
    pub threads: usize,
    /// The part of the image to render (the output is that part only); `None` is all of it.
    pub crop: Option<PixelWindow>,
    /// Maximum reflection depth.
    pub max_depth: u32,
    /// Also keep depth and normal layers.
    pub aov: bool,
    /// Where the samples of a pixel go.
    pub pattern: SamplePattern,
    /// Reconstruction filter (stratified pattern).
    pub filter: PixelFilter,
    /// Show a progress bar (only drawn when stderr is a terminal).
    pub progress: bool,
    /// Render only this shard's tiles (the rest of the film stays black).
    pub shard: Option<Shard>,
    /// Adaptive anti-aliasing: one sample at each pixel centre first, then the full `spp` only
    /// for the pixels that differ from a 4-neighbour by more than this threshold
    /// (|Δr| + |Δg| + |Δb| of colours clamped to [0, 1], POV-Ray's `+AM1` rule; 0 refines every
    /// pixel). `None` gives every pixel `spp` samples.
    pub adaptive: Option<f32>,
    /// How textures are sampled.
    pub texture_filter: TextureFilter,
    /// Which integrator renders.
    pub integrator: IntegratorKind,
    /// Path mode: how light sampling and BSDF sampling share the light both can find.
    pub strategy: Strategy,
    /// Path mode: whether Russian roulette ends paths.
    pub roulette: bool,
    /// Path mode: where the paths' numbers come from.
    pub sampler: SamplerKind,
    /// Path mode: how a vertex chooses the light it samples.
    pub light_sampler: LightSampler,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            spp: 1,
            seed: 0,
            threads: 0,
            crop: None,
            max_depth: DEFAULT_MAX_DEPTH,
            aov: false,
            pattern: SamplePattern::default(),
            filter: PixelFilter::default(),
            progress: false,
            shard: None,
            adaptive: None,
            texture_filter: TextureFilter::default(),
            integrator: IntegratorKind::default(),
            strategy: Strategy::default(),
            roulette: true,
            sampler: SamplerKind::default(),
            light_sampler: LightSampler::default(),
        }
    }
}

impl RenderOptions {
    /// The pixels to render: the crop window, else the whole image of `camera`.
    pub fn window(&self, camera: &Camera) -> PixelWindow {
        self.crop
            .unwrap_or(PixelWindow::whole(camera.width, camera.height))
    }

    /// Where the samples of each pixel go.
    pub fn samples(&self) -> Samples {
        Samples {
            spp: self.spp,
            seed: self.seed,
            pattern: self.pattern,
            filter: self.filter,
        }
    }

    /// A tracer of `scene` through `accel` for these options, seen through `camera` (whose ray
    /// differentials give textures their footprints).
    pub fn tracer<'a, V: Visibility>(
        &self,
        scene: &'a Scene,
        accel: &'a V,
        camera: &'a Camera,
    ) -> Tracer<'a, V> {
        let tracer = Tracer::new(scene, accel, self.max_depth).with_seed(self.seed);
        let tracer = match self.texture_filter {
            TextureFilter::Footprint => tracer.with_footprints(camera),
            TextureFilter::Bilinear => tracer,
        };
        match self.integrator {
            IntegratorKind::Whitted => tracer,
            IntegratorKind::Path => tracer.with_path(
                (self.strategy, self.roulette),
                self.sampler,
                self.light_sampler,
            ),
        }
    }

    /// Checks the image size, the sample count, that the pattern can place it and the adaptive
    /// threshold.
    pub fn check(&self, camera: &Camera) -> Result<()> {
        check_size(camera.width, camera.height, self.spp)?;
        self.pattern.check(self.spp).map_err(Error::invalid)?;
        if let Some(threshold) = self.adaptive {
            check_adaptive(threshold, self.spp)?;
        }
        Ok(())
    }

    /// A thread pool with the requested number of threads (0: one per core).
    pub fn thread_pool(&self) -> Result<rayon::ThreadPool> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .map_err(|e| Error::invalid(format!("cannot start {} threads: {e}", self.threads)))
    }
}

/// Checks an adaptive anti-aliasing threshold and the sample count of the pixels it refines.
pub fn check_adaptive(threshold: f32, spp: u32) -> Result<()> {
    if !(threshold.is_finite() && (0.0..=3.0).contains(&threshold)) {
        return Err(Error::invalid(format!(
            "adaptive anti-aliasing threshold {threshold}: expected 0 to 3 (the summed \
             |Δr| + |Δg| + |Δb| of two neighbouring pixels; POV-Ray's default is 0.3)"
        )));
    }
    if spp < 2 {
        return Err(Error::invalid(format!(
            "adaptive anti-aliasing needs at least 2 samples per pixel for the pixels it refines \
             (--spp or [render] spp), not {spp}"
        )));
    }
    Ok(())
}
