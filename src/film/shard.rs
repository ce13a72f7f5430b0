//! A shard of a render: part K of N, made of the tiles whose index is K modulo N — interleaved
//! over the image, so the shards get nearly the same number of tiles and the same mix of cheap
//! and costly regions. Which tiles a shard owns depends only on K, N and the image size.

use crate::error::{Error, Result};

/// Part `index` of `count` (0 ≤ index < count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shard {
    /// Which part, from 0.
    pub index: u32,
    /// How many parts.
    pub count: u32,
}

/// The most shards one render may be cut into.
pub const MAX_SHARDS: u32 = 1 << 16;

impl Shard {
    /// The shard a `K/N` argument names.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            Error::invalid(format!(
                "--shard {text}: expected K/N with 0 <= K < N <= {MAX_SHARDS} (K counts from 0, as SLURM_ARRAY_TASK_ID does with --array=0-N-1)"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u32 = k.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// True when tile `tile` belongs to this shard.
    pub fn owns(&self, tile: usize) -> bool {
        tile % self.count as usize == self.index as usize
    }
}
