//! How to render — samples, seed, threads, crop window, bounces, layers, progress — shared by
//! both render paths (the ray caster and the rasterizer) and resolved by [`crate::job`].

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::limits::{DEFAULT_MAX_DEPTH, check_size};
use crate::sampler::{PixelFilter, SamplePattern, Samples};
use crate::shard::Shard;
use crate::window::PixelWindow;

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

    /// Checks the image size, the sample count and that the pattern can place it.
    pub fn check(&self, camera: &Camera) -> Result<()> {
        check_size(camera.width, camera.height, self.spp)?;
        self.pattern.check(self.spp).map_err(Error::invalid)
    }

    /// A thread pool with the requested number of threads (0: one per core).
    pub fn thread_pool(&self) -> Result<rayon::ThreadPool> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .map_err(|e| Error::invalid(format!("cannot start {} threads: {e}", self.threads)))
    }
}
