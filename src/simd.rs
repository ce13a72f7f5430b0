//! The crate's only `unsafe`: CPU-feature dispatch of the ray-casting kernels and cache prefetch.
//!
//! [`Kernels`] says which code the traversal runs: [`Kernels::Portable`] is plain Rust for any
//! CPU; [`Kernels::Avx2`] runs the same Rust compiled for AVX2 with FMA and BMI (three-operand
//! instructions, broadcasts from memory) and prefetches the nodes and leaves a walk will visit
//! next; [`Kernels::Avx512`] adds AVX-512 (F, VL, BW, DQ) to that set. All compute the same IEEE
//! operations in the same order (Rust never contracts a multiply and an add into an FMA on its
//! own), so they find the same hits, bit for bit. The choice is made at run time:
//! `RAIO_SIMD=portable|avx2|avx512` forces one, `auto` (the default) takes AVX2 where
//! `is_x86_feature_detected!` finds it (AVX-512 is chosen by name only: see
//! [`Kernels::detect`]). One step is written in explicit intrinsics, with a portable twin that
//! computes the same bits: the eight-wide node's slab test and the ordering of the children it
//! enters ([`Kernels::enter8`]), in AVX2 and in AVX-512 (VL, on 256-bit vectors).
#![allow(unsafe_code)]

use std::sync::OnceLock;

/// Which kernels the traversal runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernels {
    /// Plain Rust, the baseline instruction set; no prefetch.
    Portable,
    /// AVX2 with FMA, BMI, LZCNT and POPCNT, and prefetch. Only made where the CPU has every
    /// one of those features, which is what makes [`Kernels::run`] sound.
    Avx2(Detected),
    /// The AVX2 set with AVX-512 F, VL, BW and DQ, and prefetch; only made where the CPU has
    /// all of them.
    Avx512(Detected),
}

/// Proof that the running CPU has the feature set of the variant that holds it: only
/// [`Kernels::available`] makes one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Detected(());

/// The environment variable that picks the kernels.
pub const ENV: &str = "RAIO_SIMD";

impl Kernels {
    /// Every kernel set the running CPU supports, the portable one first.
    pub fn available() -> Vec<Kernels> {
        let mut all = vec![Kernels::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            use std::is_x86_feature_detected as has;
            let avx2 = has!("avx2")
                && has!("fma")
                && has!("bmi1")
                && has!("bmi2")
                && has!("lzcnt")
                && has!("popcnt");
            if avx2 {
                all.push(Kernels::Avx2(Detected(())));
            }
            if avx2 && has!("avx512f") && has!("avx512vl") && has!("avx512bw") && has!("avx512dq") {
                all.push(Kernels::Avx512(Detected(())));
            }
        }
        all
    }

    /// The kernels `auto` picks: AVX2 where the CPU has it. The AVX-512 kernels are not picked
    /// on their own: on this project's AMD EPYC they are level with the AVX2 ones within the
    /// noise on incoherent rays (docs/performance.md, "The AVX-512 node step"), and on Intel
    /// cores code compiled for AVX-512 can lower the clock.
    pub fn detect() -> Kernels {
        Kernels::available()
            .into_iter()
            .find(|k| matches!(k, Kernels::Avx2(_)))
            .unwrap_or(Kernels::Portable)
    }

    /// The kernels a value of `RAIO_SIMD` asks for (`portable`, `avx2`, `avx512` or `auto`;
    /// unset means `auto`); a set the CPU lacks is an error.
    pub fn from_setting(value: Option<&str>) -> Result<Kernels, String> {
        let wanted = match value {
            None | Some("auto") => return Ok(Kernels::detect()),
            Some(name) => name,
        };
        let known = ["portable", "avx2", "avx512"];
        if !known.contains(&wanted) {
            return Err(format!(
                "{ENV}={wanted:?}: expected \"portable\", \"avx2\", \"avx512\" or \"auto\""
            ));
        }
        Kernels::available()
            .into_iter()
            .find(|k| k.name() == wanted)
            .ok_or_else(|| format!("{ENV}={wanted}: this CPU lacks the {wanted} instruction set"))
    }

    /// The kernels `RAIO_SIMD` selects, read once per process; an unknown value selects `auto`
    /// (the command line refuses it first, with [`Kernels::check_env`]).
    pub fn selected() -> Kernels {
        static SELECTED: OnceLock<Kernels> = OnceLock::new();
        *SELECTED.get_or_init(|| Kernels::check_env().unwrap_or_else(|_| Kernels::detect()))
    }

    /// The kernels `RAIO_SIMD` selects, or the error naming the variable and its bad value.
    pub fn check_env() -> Result<Kernels, String> {
        let value = std::env::var(ENV).ok();
        Kernels::from_setting(value.as_deref())
    }

    /// The name of the kernels, as reports print it.
    pub fn name(self) -> &'static str {
        match self {
            Kernels::Portable => "portable",
            Kernels::Avx2(_) => "avx2",
            Kernels::Avx512(_) => "avx512",
        }
    }

    /// Runs `kernel` compiled for these kernels' instruction set: everything `Kernel::run`
    /// inlines is compiled for AVX2 under [`Kernels::Avx2`], for AVX-512 under
    /// [`Kernels::Avx512`]. The work must be the same code either way.
    #[inline(always)]
    pub fn run<K: Kernel>(self, kernel: K) -> K::Output {
        match self {
            Kernels::Portable => kernel.run(),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: a `Detected` in `Avx2` exists only where `available` saw every feature
            // `with_avx2` enables, so its instructions run on this CPU.
            Kernels::Avx2(_) => unsafe { with_avx2(kernel) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: a `Detected` in `Avx512` exists only where `available` saw every feature
            // `with_avx512` enables.
            Kernels::Avx512(_) => unsafe { with_avx512(kernel) },
            #[cfg(not(target_arch = "x86_64"))]
            Kernels::Avx2(_) | Kernels::Avx512(_) => kernel.run(),
        }
    }

    /// Starts fetching the cache line that holds `value` into every cache level (the AVX2 and
    /// AVX-512 kernels; the portable ones do nothing). Changes no result.
    #[inline(always)]
    pub fn prefetch<T>(self, value: &T) {
        #[cfg(target_arch = "x86_64")]
        if self != Kernels::Portable {
            use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
            // SAFETY: prefetching is a hint that never faults and reads nothing into the
            // program; the pointer comes from a live reference, and SSE is part of x86_64.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(std::ptr::from_ref(value).cast::<i8>()) };
        }
    }
}

impl Kernels {
    /// The eight-wide node step: which of eight boxes the ray enters over [t_min, `t_far`]
    /// (the far end of each slab interval multiplied by `far_scale`; a NaN counts as entered),
    /// as a mask (bit k for box k), and the entered children ordered far to near, written to
    /// `out` (see [`Out8`]; the walk passes its stack's next eight slots). With `SHORTCUT`,
    /// when one box is entered (the child is `children[mask.trailing_zeros()]`) or none, `out`
    /// is left as it was: no sorting network, no stores, but a branch on the count. The AVX2
    /// kernels test each slab plane in one 256-bit operation and sort with min/max and
    /// permutes, the AVX-512 kernels compare into a mask register and sort with masked min/max;
    /// the portable twin computes the same bits lane by lane.
    #[inline(always)]
    pub fn enter8<const SHORTCUT: bool>(
        self,
        node: Node8Ref,
        ray: &SlabRay,
        t_far: f32,
        far_scale: f32,
        out: Out8,
    ) -> u32 {
        match self {
            Kernels::Portable => enter8_portable::<SHORTCUT>(node, ray, [t_far, far_scale], out),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: a `Detected` in `Avx2` exists only where `available` saw AVX2 (and the rest
            // of the set `enter8_avx2` enables), so its instructions run on this CPU.
            Kernels::Avx2(_) => unsafe {
                enter8_avx2::<SHORTCUT>(node, ray, [t_far, far_scale], out)
            },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: a `Detected` in `Avx512` exists only where `available` saw AVX-512 F, VL,
            // BW and DQ beside the AVX2 set, all that `enter8_avx512` enables.
            Kernels::Avx512(_) => unsafe {
                enter8_avx512::<SHORTCUT>(node, ray, [t_far, far_scale], out)
            },
            #[cfg(not(target_arch = "x86_64"))]
            Kernels::Avx2(_) | Kernels::Avx512(_) => {
                enter8_portable::<SHORTCUT>(node, ray, [t_far, far_scale], out)
            }
        }
    }
}

/// Eight boxes in SoA: `planes[2 * axis]` holds the boxes' minima along `axis`, `planes[2 * axis
/// + 1]` their maxima, lane k for box k.
pub type Planes8 = [[f32; 8]; 6];

/// A ray as the eight-wide slab test reads it. Its plane indices are private so that they are
/// always in range (which the AVX2 loads rely on).
#[derive(Clone, Copy, Debug)]
pub struct SlabRay {
    origin: [f32; 3],
    inv_dir: [f32; 3],
    /// Per axis, the index in [`Planes8`] of the plane the ray meets first (2·axis + 1 when the
    /// direction is negative); the other is this index ^ 1.
    near: [usize; 3],
    t_min: f32,
}

impl SlabRay {
    /// The ray from `origin` with per-axis reciprocal directions `inv_dir` (whose signs pick
    /// the near planes) over t ≥ `t_min`.
    pub fn new(origin: [f32; 3], inv_dir: [f32; 3], t_min: f32) -> SlabRay {
        SlabRay {
            origin,
            inv_dir,
            near: std::array::from_fn(|axis| {
                2 * axis + usize::from(inv_dir[axis].is_sign_negative())
            }),
            t_min,
        }
    }
}

/// An eight-wide node as [`Kernels::enter8`] reads it: its boxes and its child references.
pub type Node8Ref<'a> = (&'a Planes8, &'a [u32; 8]);

/// Where [`Kernels::enter8`] writes the ordered children: the keys and the child references.
/// Each entered lane has the key (entry distance's bits with the low three cleared, which rounds
/// the non-negative distance down) | lane, each other lane the key 0; the keys go out sorted in
/// descending (unsigned) order, each with the child of its lane beside it, so the first
/// `mask.count_ones()` are the entered children, far to near. With the shortcut, written only
/// when the mask has two bits or more.
pub type Out8<'a> = (&'a mut [u32; 8], &'a mut [u32; 8]);

/// The entry distance (rounded down) of a key that [`Kernels::enter8`] writes.
#[inline(always)]
pub fn key_distance(key: u32) -> f32 {
    f32::from_bits(key & !7)
}

/// The comparators of an optimal eight-input sorting network (19 in 6 layers), as each layer's
/// partner of every lane and the blend of the lanes that take the smaller key (the second of
/// each pair).
const SORT8: [([u32; 8], u8); 6] = [
    ([2, 3, 0, 1, 6, 7, 4, 5], 0b1100_1100),
    ([4, 5, 6, 7, 0, 1, 2, 3], 0b1111_0000),
    ([1, 0, 3, 2, 5, 4, 7, 6], 0b1010_1010),
    ([0, 1, 4, 5, 2, 3, 6, 7], 0b0011_0000),
    ([0, 4, 2, 6, 1, 5, 3, 7], 0b0101_0000),
    ([0, 2, 1, 4, 3, 6, 5, 7], 0b0101_0100),
];

/// `_mm256_max_ps`'s rule, lane by lane: the second operand unless the first is greater (so a
/// NaN in either gives the second).
#[inline(always)]
fn max_as_sse(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// `_mm256_min_ps`'s rule: the second operand unless the first is smaller.
#[inline(always)]
fn min_as_sse(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// The portable twin of [`enter8_avx2`]: the same operations in the same order, lane by lane.
#[inline(always)]
fn enter8_portable<const SHORTCUT: bool>(
    (planes, children): Node8Ref,
    ray: &SlabRay,
    [t_far, far_scale]: [f32; 2],
    (out_keys, out_children): Out8,
) -> u32 {
    let mut keys = [0u32; 8];
    let mut mask = 0u32;
    for (lane, key) in keys.iter_mut().enumerate() {
        let mut near = ray.t_min;
        let mut far = t_far;
        for axis in 0..3 {
            let (o, inv) = (ray.origin[axis], ray.inv_dir[axis]);
            let n = ray.near[axis];
            near = max_as_sse(near, (planes[n][lane] - o) * inv);
            far = min_as_sse(far, (planes[n ^ 1][lane] - o) * inv);
        }
        if near.partial_cmp(&(far * far_scale)) != Some(std::cmp::Ordering::Greater) {
            mask |= 1 << lane;
            *key = (near.to_bits() & !7) | lane as u32;
        }
    }
    if SHORTCUT && mask & mask.wrapping_sub(1) == 0 {
        return mask;
    }
    for (partner, smaller) in SORT8 {
        let before = keys;
        for lane in 0..8 {
            let other = before[partner[lane] as usize];
            keys[lane] = if smaller >> lane & 1 != 0 {
                before[lane].min(other)
            } else {
                before[lane].max(other)
            };
        }
    }
    *out_keys = keys;
    *out_children = keys.map(|k| children[(k & 7) as usize]);
    mask
}

/// The sorted keys and, beside each, the child of its lane (the key's low three bits), written
/// out.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
fn store_sorted_avx2(
    keys: std::arch::x86_64::__m256i,
    children: &[u32; 8],
    (out_keys, out_children): Out8,
) {
    use std::arch::x86_64::*;
    // SAFETY: `children` is eight u32 to read and `out_keys`, `out_children` eight u32 to
    // write, each through a live reference; the unaligned load and stores need no alignment.
    unsafe {
        let refs = _mm256_loadu_si256(children.as_ptr().cast::<__m256i>());
        let refs = _mm256_permutevar8x32_epi32(refs, keys);
        _mm256_storeu_si256(out_keys.as_mut_ptr().cast::<__m256i>(), keys);
        _mm256_storeu_si256(out_children.as_mut_ptr().cast::<__m256i>(), refs);
    }
}

/// A layer's partner lanes as a vector of eight indices.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
fn partner_lanes(partner: [u32; 8]) -> std::arch::x86_64::__m256i {
    let [a, b, c, d, e, f, g, h] = partner.map(|p| p as i32);
    std::arch::x86_64::_mm256_setr_epi32(a, b, c, d, e, f, g, h)
}

/// One layer of the sorting network on eight keys: each lane against its partner's.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
fn sort8_layer<const SMALLER: i32>(
    keys: std::arch::x86_64::__m256i,
    partner: [u32; 8],
) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let other = _mm256_permutevar8x32_epi32(keys, partner_lanes(partner));
    _mm256_blend_epi32::<SMALLER>(_mm256_max_epu32(keys, other), _mm256_min_epu32(keys, other))
}

/// The slab test of eight boxes in AVX2: six plane vectors of eight lanes, one subtraction and
/// one multiplication each (no FMA, as the portable twin); the entry distances, and the exit
/// distances times `far_scale`.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
fn slabs8_avx2(
    planes: &Planes8,
    ray: &SlabRay,
    t_far: f32,
    far_scale: f32,
) -> (std::arch::x86_64::__m256, std::arch::x86_64::__m256) {
    use std::arch::x86_64::*;
    let mut near = _mm256_set1_ps(ray.t_min);
    let mut far = _mm256_set1_ps(t_far);
    for axis in 0..3 {
        let o = _mm256_set1_ps(ray.origin[axis]);
        let inv = _mm256_set1_ps(ray.inv_dir[axis]);
        let n = ray.near[axis];
        // SAFETY: `SlabRay::new` makes `n` 2·axis or 2·axis + 1 with axis < 3, so `n` and
        // `n ^ 1` index rows of `planes` (six rows of eight f32); loadu needs no alignment.
        let (lo, hi) = unsafe {
            (
                _mm256_loadu_ps(planes.as_ptr().add(n).cast::<f32>()),
                _mm256_loadu_ps(planes.as_ptr().add(n ^ 1).cast::<f32>()),
            )
        };
        near = _mm256_max_ps(near, _mm256_mul_ps(_mm256_sub_ps(lo, o), inv));
        far = _mm256_min_ps(far, _mm256_mul_ps(_mm256_sub_ps(hi, o), inv));
    }
    let far = _mm256_mul_ps(far, _mm256_set1_ps(far_scale));
    (near, far)
}

/// [`Kernels::enter8`] in AVX2: the slab test of [`slabs8_avx2`], the keys sorted by the
/// network of [`SORT8`], the children gathered by one permute.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
fn enter8_avx2<const SHORTCUT: bool>(
    (planes, children): Node8Ref,
    ray: &SlabRay,
    [t_far, far_scale]: [f32; 2],
    (out_keys, out_children): Out8,
) -> u32 {
    use std::arch::x86_64::*;
    let (near, far) = slabs8_avx2(planes, ray, t_far, far_scale);
    let entered = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_NGT_UQ>(near, far));
    let mask = _mm256_movemask_ps(_mm256_castsi256_ps(entered)) as u32;
    if SHORTCUT && mask & mask.wrapping_sub(1) == 0 {
        return mask;
    }
    let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let bits = _mm256_and_si256(_mm256_castps_si256(near), _mm256_set1_epi32(!7));
    let mut keys = _mm256_and_si256(_mm256_or_si256(bits, lanes), entered);
    keys = sort8_layer::<{ SORT8[0].1 as i32 }>(keys, SORT8[0].0);
    keys = sort8_layer::<{ SORT8[1].1 as i32 }>(keys, SORT8[1].0);
    keys = sort8_layer::<{ SORT8[2].1 as i32 }>(keys, SORT8[2].0);
    keys = sort8_layer::<{ SORT8[3].1 as i32 }>(keys, SORT8[3].0);
    keys = sort8_layer::<{ SORT8[4].1 as i32 }>(keys, SORT8[4].0);
    keys = sort8_layer::<{ SORT8[5].1 as i32 }>(keys, SORT8[5].0);
    store_sorted_avx2(keys, children, (out_keys, out_children));
    mask
}

/// The sorting network of [`SORT8`] in AVX-512 VL: per layer each lane against its partner's,
/// the max everywhere and the min merged into the layer's lanes under a mask register.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512vl")]
fn sort8_masked(mut keys: std::arch::x86_64::__m256i) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    for (partner, smaller) in SORT8 {
        let other = _mm256_permutevar8x32_epi32(keys, partner_lanes(partner));
        keys = _mm256_mask_min_epu32(_mm256_max_epu32(keys, other), smaller, keys, other);
    }
    keys
}

/// [`Kernels::enter8`] with AVX-512 VL on 256-bit vectors: the slab test of [`slabs8_avx2`],
/// its comparison straight into a mask register (no movemask), the keys made by one
/// zero-masked ternary-logic operation (bits & !7 | lane), and each layer of the sorting network
/// a max and a min merged under the layer's mask (no blend). A 512-bit form, both planes of an
/// axis in one operation, was measured slower on the 100k knot's incoherent rays
/// (docs/performance.md, "The AVX-512 node step") and not kept.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,avx512f,avx512vl,avx512bw,avx512dq")]
fn enter8_avx512<const SHORTCUT: bool>(
    node: Node8Ref,
    ray: &SlabRay,
    bounds: [f32; 2],
    out: Out8,
) -> u32 {
    use std::arch::x86_64::*;
    let [t_far, far_scale] = bounds;
    let (near, far) = slabs8_avx2(node.0, ray, t_far, far_scale);
    let mask = _mm256_cmp_ps_mask::<_CMP_NGT_UQ>(near, far);
    if SHORTCUT && mask & mask.wrapping_sub(1) == 0 {
        return u32::from(mask);
    }
    // (near's bits & !7) | lane in the entered lanes, 0 elsewhere: the truth table of
    // (a & b) | c is 0xEA.
    let keys = _mm256_maskz_ternarylogic_epi32::<0xEA>(
        mask,
        _mm256_castps_si256(near),
        _mm256_set1_epi32(!7),
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
    );
    store_sorted_avx2(sort8_masked(keys), node.1, out);
    u32::from(mask)
}

/// Work for [`Kernels::run`]. Its `run` must be `#[inline(always)]`, and so must everything hot
/// it calls: only what is inlined into [`Kernels::run`]'s AVX2 caller is compiled for AVX2.
/// (A closure would not do: the compiler keeps a large closure out of line, compiled for the
/// baseline, and the AVX2 caller would only jump to it.)
pub trait Kernel {
    /// What the work answers.
    type Output;
    /// Does the work.
    fn run(self) -> Self::Output;
}

/// Calls `kernel` from a function compiled with the AVX2 feature set, so that what it
/// inlines uses it.
///
/// # Safety
/// The CPU must have every feature enabled here.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn with_avx2<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

/// Calls `kernel` from a function compiled with the AVX2 set and AVX-512 F, VL, BW and DQ.
///
/// # Safety
/// The CPU must have every feature enabled here.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,avx512f,avx512vl,avx512bw,avx512dq")]
unsafe fn with_avx512<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_setting_picks_the_kernels_and_names_a_bad_value() {
        assert_eq!(
            Kernels::from_setting(Some("portable")),
            Ok(Kernels::Portable)
        );
        assert_eq!(Kernels::from_setting(Some("auto")), Ok(Kernels::detect()));
        assert_eq!(Kernels::from_setting(None), Ok(Kernels::detect()));
        let err = Kernels::from_setting(Some("avx9")).unwrap_err();
        assert!(err.contains("RAIO_SIMD") && err.contains("avx9"), "{err}");
        // A named set is the one asked for where the CPU has it, an error naming it elsewhere.
        let available = Kernels::available();
        for name in ["avx2", "avx512"] {
            match Kernels::from_setting(Some(name)) {
                Ok(k) => assert!(k.name() == name && available.contains(&k)),
                Err(e) => {
                    assert!(e.contains(name) && e.contains("lacks"), "{e}");
                    assert!(available.iter().all(|k| k.name() != name));
                }
            }
        }
    }

    /// The sum of the square roots of 1..=100.
    struct SquareRoots;

    impl Kernel for SquareRoots {
        type Output = f32;
        #[inline(always)]
        fn run(self) -> f32 {
            (1..=100u32).map(|i| (i as f32).sqrt()).sum()
        }
    }

    #[test]
    fn every_kernel_set_runs_the_same_work() {
        let sum = |k: Kernels| k.run(SquareRoots).to_bits();
        for kernels in Kernels::available() {
            assert_eq!(sum(Kernels::Portable), sum(kernels), "{}", kernels.name());
        }
    }
}
