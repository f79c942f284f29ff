//! Run-time CPU dispatch: one switch for every fast kernel of the crate.
//!
//! Kernels with an AVX2 build ask `avx2()` at each call (not per pixel) and
//! otherwise run the portable build of the same code. Tests must exercise
//! both paths on every machine, including an AVX2 CI machine where the
//! portable path would otherwise never run: with the `reference` feature (or
//! in the crate's own tests) `force` pins one path for the life of a guard.
//!
//! # Example
//! ```ignore
//! // (needs the `reference` feature)
//! for path in imaging::simd::paths() {
//!     let _pinned = imaging::simd::force(path);
//!     assert_eq!(fast_kernel(&img), reference_kernel(&img));
//! }
//! ```

pub(crate) mod isa;

/// Defines `$name(args)` that runs `$imp(args)` compiled for AVX2 when
/// [`avx2`] says so, and the baseline build otherwise: the same code twice,
/// so the same results. `$imp` must be `#[inline(always)]` so its body is
/// compiled inside the AVX2 function. (Kernels that choose once per call
/// take an [`isa::Isa`] through `isa_fn!` instead.)
macro_rules! dispatch_avx2 {
    ($vis:vis fn $name:ident($($a:ident: $t:ty),* $(,)?) => $imp:path) => {
        $vis fn $name($($a: $t),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                fn avx2($($a: $t),*) {
                    $imp($($a),*)
                }
                if crate::simd::avx2() {
                    // SAFETY: the CPU supports AVX2, checked just above.
                    unsafe { avx2($($a),*) };
                    return;
                }
            }
            $imp($($a),*)
        }
    };
}
pub(crate) use dispatch_avx2;

#[cfg(any(test, feature = "reference"))]
use std::sync::atomic::{AtomicBool, Ordering};

#[cfg(any(test, feature = "reference"))]
static FORCE_PORTABLE: AtomicBool = AtomicBool::new(false);

/// Whether the AVX2 build of a kernel should run: the CPU has AVX2 (std caches
/// the detection) and no test has pinned the portable path.
#[inline]
pub(crate) fn avx2() -> bool {
    #[cfg(any(test, feature = "reference"))]
    if FORCE_PORTABLE.load(Ordering::Relaxed) {
        return false;
    }
    avx2_available()
}

/// Whether the AVX2 builds should run: [`avx2_available`], unless a test
/// pinned the portable path with `force` (`reference` feature). The one
/// switch for the dispatched kernels of the crates above too, so their
/// tests can run the portable build on an AVX2 machine.
#[inline]
pub fn avx2_enabled() -> bool {
    avx2()
}

/// Whether this CPU can run the AVX2 paths: AVX2 and FMA (every AVX2 CPU
/// of Intel and AMD has both; the warp coordinates use fused multiply-adds).
#[inline]
pub fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// A code path of the dispatched kernels.
#[cfg(any(test, feature = "reference"))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// The baseline build (what a CPU without AVX2 runs).
    Portable,
    /// The AVX2 build (only where the CPU has AVX2).
    Avx2,
}

/// The paths this machine can run: always [`Path::Portable`], and
/// [`Path::Avx2`] where the CPU has it.
#[cfg(any(test, feature = "reference"))]
pub fn paths() -> Vec<Path> {
    let mut p = vec![Path::Portable];
    if avx2_available() {
        p.push(Path::Avx2);
    }
    p
}

/// Pins `path` until the guard is dropped. Guards are exclusive (a global
/// lock), so two tests cannot pin different paths at once; code that does not
/// pin runs whichever path is pinned, which is correct either way since both
/// paths give the same results.
#[cfg(any(test, feature = "reference"))]
pub fn force(path: Path) -> SimdGuard {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let lock = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    FORCE_PORTABLE.store(path == Path::Portable, Ordering::Relaxed);
    SimdGuard { _lock: lock }
}

/// Runs `f` with the portable path pinned (see [`force`]).
#[cfg(any(test, feature = "reference"))]
pub fn with_portable<R>(f: impl FnOnce() -> R) -> R {
    let _pinned = force(Path::Portable);
    f()
}

/// Keeps a path pinned (see [`force`]); dropping it restores automatic dispatch.
#[cfg(any(test, feature = "reference"))]
#[derive(Debug)]
pub struct SimdGuard {
    _lock: std::sync::MutexGuard<'static, ()>,
}

#[cfg(any(test, feature = "reference"))]
impl Drop for SimdGuard {
    fn drop(&mut self) {
        FORCE_PORTABLE.store(false, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forcing_portable_turns_avx2_off_and_dropping_restores_it() {
        {
            let _g = force(Path::Portable);
            assert!(!avx2());
        }
        let _g = force(Path::Avx2);
        assert_eq!(avx2(), avx2_available());
        assert_eq!(paths().len(), 1 + avx2_available() as usize);
    }
}
