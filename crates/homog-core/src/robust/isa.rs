//! Which instruction set the kernels run: the build's baseline (SSE2 on x86-64) or AVX2 + FMA,
//! detected at run time, so that wheels and binaries run on any x86-64 and still use 4-lane
//! FMA arithmetic where the CPU has it.
//!
//! Two ways to get the AVX2 code: generic bodies compiled twice by [`isa_dispatch!`] (the
//! scoring kernel, the loop, the block solver), and hand-written `std::arch` kernels (the
//! reductions over the compacted inliers, which LLVM does not vectorise), each beside its
//! portable twin in the file of its concept. Both are `unsafe` to call, and sound by
//! construction: they are reached only through an [`Isa::Avx2Fma`], which carries a
//! [`Avx2FmaToken`] that only [`Isa::detect`] can make, after detecting the features.

/// Which instantiation of the kernels to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// The build's baseline target (SSE2 on x86-64).
    Baseline,
    /// AVX2 + FMA, detected at run time: the token proves it.
    Avx2Fma(Avx2FmaToken),
}

/// Proof that this CPU runs AVX2 and FMA (and POPCNT, which every AVX2 CPU has: the
/// compaction counts with it). Its field is private: the only way to get one is
/// [`Isa::detect`], so holding one makes the `unsafe` AVX2 calls sound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Avx2FmaToken {
    _detected: (),
}

impl Isa {
    /// The best kernel this CPU runs. `HOMOG_FORCE_BASELINE=1` in the environment forces the
    /// baseline path (for benchmarks of the portable path).
    ///
    /// ```
    /// use homog_core::robust::Isa;
    /// let isa = Isa::detect();
    /// assert!(matches!(isa, Isa::Baseline | Isa::Avx2Fma(_)));
    /// ```
    pub fn detect() -> Isa {
        static ISA: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *ISA.get_or_init(|| {
            if std::env::var_os("HOMOG_FORCE_BASELINE").is_some_and(|v| v == "1") {
                return Isa::Baseline;
            }
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                    && std::arch::is_x86_feature_detected!("popcnt")
                {
                    return Isa::Avx2Fma(Avx2FmaToken { _detected: () });
                }
            }
            Isa::Baseline
        })
    }
}

/// `a·b + c`, fused only in the FMA instantiation (elsewhere `mul_add` is a libm call).
#[inline(always)]
pub(crate) fn fma<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Define `$name(isa, args…)`, which runs the generic `$imp::<…, FMA>` compiled for the
/// baseline target or, when `isa` is [`Isa::Avx2Fma`], under `#[target_feature(enable =
/// "avx2,fma")]` (the body must be `#[inline(always)]` so it is compiled with those features).
macro_rules! isa_dispatch {
    ($(#[$m:meta])* $vis:vis fn $name:ident $(<$($g:ident : $b:path),*>)?
        ($($arg:ident : $ty:ty),* $(,)?) -> $ret:ty => $imp:ident;) => {
        $(#[$m])*
        #[allow(unsafe_code)]
        $vis fn $name $(<$($g: $b),*>)? (isa: $crate::robust::Isa, $($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma")]
            fn avx2 $(<$($g: $b),*>)? ($($arg: $ty),*) -> $ret {
                $imp::<$($($g,)*)? true>($($arg),*)
            }
            match isa {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: an `Isa::Avx2Fma` holds a token that only `Isa::detect` makes, after
                // detecting AVX2 and FMA.
                $crate::robust::Isa::Avx2Fma(_) => unsafe { avx2 $(::<$($g),*>)? ($($arg),*) },
                _ => $imp::<$($($g,)*)? false>($($arg),*),
            }
        }
    };
}
pub(crate) use isa_dispatch;

/// Helpers of the hand-written AVX2 kernels (each kernel sits beside its portable twin).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
pub(crate) mod avx2 {
    use std::arch::x86_64::{__m256d, _mm256_loadu_pd, _mm256_storeu_pd};

    /// Horizontal sum of one register.
    #[inline(always)]
    pub(crate) fn hsum(v: __m256d) -> f64 {
        let a = lanes(v);
        (a[0] + a[1]) + (a[2] + a[3])
    }

    /// The four lanes of a register.
    #[inline(always)]
    pub(crate) fn lanes(v: __m256d) -> [f64; 4] {
        let mut a = [0.0f64; 4];
        // SAFETY: `a` holds 4 f64 (an unaligned store).
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) };
        a
    }

    /// Load 4 f64 at `a[j..j + 4]` (bounds-checked).
    #[inline(always)]
    pub(crate) fn load(a: &[f64], j: usize) -> __m256d {
        let s = &a[j..j + 4];
        // SAFETY: `s` holds 4 f64 (an unaligned load).
        unsafe { _mm256_loadu_pd(s.as_ptr()) }
    }
}
