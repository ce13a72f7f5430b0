//! The crate's only `unsafe`: CPU-feature dispatch of the ray-casting kernels and cache prefetch.
//!
//! [`Kernels`] says which code the traversal runs: [`Kernels::Portable`] is plain Rust for any
//! CPU; [`Kernels::Avx2`] runs the same Rust compiled for AVX2 with FMA and BMI (three-operand
//! instructions, broadcasts from memory) and prefetches the nodes and leaves a walk will visit
//! next. AVX-512 is not used: on this project's Xeon the same kernels compiled for it rendered
//! `scenes/spheres.toml` 30 % slower (the 512-bit moves lower the core's clock). Both compute
//! the same IEEE operations in the same order (Rust never contracts a multiply and an add into
//! an FMA on its own), so they find the same hits, bit for bit. The choice is made at run time:
//! `RAIO_SIMD=portable` forces the portable kernels, `auto` (the default) takes AVX2 where
//! `is_x86_feature_detected!` finds it.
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
}

/// Proof that the running CPU has the AVX2 feature set: only [`Kernels::detect`] makes one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Detected(());

/// The environment variable that picks the kernels.
pub const ENV: &str = "RAIO_SIMD";

impl Kernels {
    /// The fastest kernels the running CPU supports.
    pub fn detect() -> Kernels {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma")
            && std::is_x86_feature_detected!("bmi1")
            && std::is_x86_feature_detected!("bmi2")
            && std::is_x86_feature_detected!("lzcnt")
            && std::is_x86_feature_detected!("popcnt")
        {
            return Kernels::Avx2(Detected(()));
        }
        Kernels::Portable
    }

    /// The kernels a value of `RAIO_SIMD` asks for (`portable` or `auto`; unset means `auto`).
    pub fn from_setting(value: Option<&str>) -> Result<Kernels, String> {
        match value {
            None | Some("auto") => Ok(Kernels::detect()),
            Some("portable") => Ok(Kernels::Portable),
            Some(other) => Err(format!(
                "{ENV}={other:?}: expected \"portable\" or \"auto\""
            )),
        }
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
        }
    }

    /// Runs `kernel` compiled for these kernels' instruction set: everything `Kernel::run`
    /// inlines is compiled for AVX2 under [`Kernels::Avx2`]. The work must be the same code
    /// either way.
    #[inline(always)]
    pub fn run<K: Kernel>(self, kernel: K) -> K::Output {
        match self {
            Kernels::Portable => kernel.run(),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: a `Detected` exists only where `detect` saw every feature `with_avx2`
            // enables, so its instructions run on this CPU.
            Kernels::Avx2(_) => unsafe { with_avx2(kernel) },
            #[cfg(not(target_arch = "x86_64"))]
            Kernels::Avx2(_) => kernel.run(),
        }
    }

    /// Starts fetching the cache line that holds `value` into every cache level (the AVX2
    /// kernels only; the portable ones do nothing). Changes no result.
    #[inline(always)]
    pub fn prefetch<T>(self, value: &T) {
        #[cfg(target_arch = "x86_64")]
        if let Kernels::Avx2(_) = self {
            use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
            // SAFETY: prefetching is a hint that never faults and reads nothing into the
            // program; the pointer comes from a live reference, and SSE is part of x86_64.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(std::ptr::from_ref(value).cast::<i8>()) };
        }
    }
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
    fn both_kernels_run_the_same_work() {
        let sum = |k: Kernels| k.run(SquareRoots);
        assert_eq!(
            sum(Kernels::Portable).to_bits(),
            sum(Kernels::detect()).to_bits()
        );
    }
}
