//! Runtime dispatch of the engine's sweeps to AVX2 or AVX-512 code.
//!
//! The shipped library is built for portable x86-64 (SSE2); [`dispatch`]
//! runs a [`Kernel`] inside a function compiled with more target features
//! when the processor has them, so the engine's `#[inline(always)]`
//! kernels inlined there are vectorised 4 or 8 doubles wide. The kernels
//! are plain Rust: Rust never contracts a * b + c into a fused
//! multiply-add, so every level performs the same IEEE operations in the
//! same order and gives bit-identical results (tests/engine_fastpath.rs
//! checks it by capping the level with [`set_max_level`]).
//!
//! This module holds the crate's only `unsafe` outside the FMI exports:
//! calling a `#[target_feature]` function is unsafe because the processor
//! might lack the feature; each call below is guarded by the runtime
//! detection of exactly the features the callee enables. The processor's
//! floating-point mode is never changed: the flush of tiny values is
//! arithmetic in the kernels ([`crate::engine::leap`]).

use std::sync::atomic::{AtomicU8, Ordering};

/// An instruction-set level of the sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u8)]
pub enum Level {
    /// The build's baseline (SSE2 on x86-64).
    Baseline = 0,
    /// AVX2 (256-bit vectors).
    Avx2 = 1,
    /// AVX-512F (512-bit vectors).
    Avx512 = 2,
}

/// The highest level the dispatch may use (tests cap it).
static MAX_LEVEL: AtomicU8 = AtomicU8::new(Level::Avx512 as u8);

/// Cap the level [`dispatch`] uses (for tests and measurements); the
/// processor's own limit still applies.
pub fn set_max_level(level: Level) {
    MAX_LEVEL.store(level as u8, Ordering::Relaxed);
}

/// The highest level this processor supports.
pub fn detected() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        // Every feature each path is compiled for (its target_feature list
        // below; avx512f implies avx2, fma and f16c to the compiler, so a
        // virtual machine that masks one of them must not get that path).
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
            && std::arch::is_x86_feature_detected!("f16c")
        {
            return Level::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("avx")
        {
            return Level::Avx2;
        }
    }
    Level::Baseline
}

/// The level [`dispatch`] uses now.
pub fn level() -> Level {
    let cap = MAX_LEVEL.load(Ordering::Relaxed);
    let d = detected();
    if (d as u8) <= cap {
        d
    } else if cap >= Level::Avx2 as u8 {
        Level::Avx2
    } else {
        Level::Baseline
    }
}

/// Work to run at the best available level: [`Kernel::run`] must be
/// `#[inline(always)]` (as every function it calls that should be
/// vectorised), so it is compiled into the target-feature function that
/// calls it.
pub trait Kernel {
    type Output;
    fn run(self) -> Self::Output;
}

/// Run `k` compiled for the best available level (see the module doc).
#[inline(always)]
pub fn dispatch<K: Kernel>(k: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    match level() {
        // SAFETY: level() returns Avx512 only when avx512f, avx2, fma and
        // f16c are detected.
        Level::Avx512 => return unsafe { with_avx512(k) },
        // SAFETY: level() returns Avx2 only when avx2 and avx are detected.
        Level::Avx2 => return unsafe { with_avx2(k) },
        Level::Baseline => {}
    }
    k.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma,f16c")]
fn with_avx512<K: Kernel>(k: K) -> K::Output {
    k.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx")]
fn with_avx2<K: Kernel>(k: K) -> K::Output {
    k.run()
}
