//! The instruction set a kernel runs with, chosen once per call (from
//! [`super::avx2`], so [`super::force`] pins it too).
//!
//! Kernels with an AVX2 build take an [`Isa`] instead of testing the CPU row
//! by row, so that tests can force the portable build on a machine with
//! AVX2 and compare both with the plain reference on every machine.

/// Which build of a kernel runs: the portable one, or the AVX2 one (`pub`
/// in a crate-private module, so it may appear in the sealed kernel traits
/// yet stays out of the API). The
/// field is private, so an `Isa` with AVX2 exists only on a CPU that has it:
/// that is what makes the `unsafe` calls of [`isa_fn!`] sound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Isa {
    avx2: bool,
}

impl Isa {
    /// The best build this CPU runs (AVX2 when it has it and no test has
    /// pinned the portable path).
    #[inline]
    pub(crate) fn detect() -> Isa {
        Isa {
            avx2: super::avx2(),
        }
    }

    /// The portable build, whatever the CPU.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) const fn portable() -> Isa {
        Isa { avx2: false }
    }

    /// Whether the AVX2 build runs (true only if the CPU has AVX2).
    #[inline]
    pub(crate) fn avx2(self) -> bool {
        self.avx2
    }

    /// Every build this machine can run: the portable one, then AVX2 if
    /// the CPU has it. Tests run each kernel with each.
    #[cfg(test)]
    pub(crate) fn all() -> Vec<Isa> {
        let mut v = vec![Isa::portable()];
        if super::avx2_available() {
            v.push(Isa { avx2: true });
        }
        v
    }
}

/// Defines `$vis fn $name(isa: Isa, args) -> R` that runs `$avx2(args)`
/// compiled with AVX2 enabled when `isa.avx2()`, and `$portable(args)`
/// otherwise. Both must be `#[inline(always)]` so their bodies are compiled
/// inside the AVX2 function.
macro_rules! isa_fn {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($a:ident: $t:ty),* $(,)?) $(-> $r:ty)?
        => avx2: $avx2:expr, portable: $portable:expr $(,)?) => {
        $(#[$m])*
        $vis fn $name(isa: $crate::simd::isa::Isa, $($a: $t),*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                fn avx2($($a: $t),*) $(-> $r)? {
                    $avx2($($a),*)
                }
                if isa.avx2() {
                    // SAFETY: `Isa::avx2()` is true only for an `Isa` made
                    // by `Isa::detect()` on a CPU with AVX2.
                    return unsafe { avx2($($a),*) };
                }
            }
            let _ = isa;
            $portable($($a),*)
        }
    };
}
pub(crate) use isa_fn;
