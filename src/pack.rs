//! Registers of lanes for the hand-vectorised fluid kernels: [`Pack`], one 256-bit AVX2
//! register ([`F64x4`], [`F32x8`]) or an array of scalars (`[R; W]`, the portable build and
//! the row tails).
//!
//! A kernel written over `P: Pack<R>` does the same IEEE operations in the same order at any
//! width and in either build, so its results do not depend on which runs. The compiler's own
//! vectorisation of `[R; W]` arrays may split four-lane sums into two-lane halves; a register
//! type leaves it no choice.

/// `W` values of one scalar type computed together.
///
/// A pack comes into being only through [`Pack::load`] or [`Pack::splat`], both `unsafe`: the
/// caller promises that the CPU runs the pack's instructions (any CPU for an array, AVX for
/// [`F64x4`] and [`F32x8`]). Holding a pack is that promise kept, so its other operations are
/// safe.
pub trait Pack<R: Copy>: Copy {
    /// Lanes.
    const W: usize;
    /// `W` values from `p`.
    ///
    /// # Safety
    /// `p .. p + W` are readable values of `R`, and the CPU runs the pack's instructions.
    unsafe fn load(p: *const R) -> Self;
    /// Writes the lanes to `p .. p + W`.
    ///
    /// # Safety
    /// `p .. p + W` are writable.
    unsafe fn store(self, p: *mut R);
    /// `v` in every lane.
    ///
    /// # Safety
    /// The CPU runs the pack's instructions.
    unsafe fn splat(v: R) -> Self;
    /// `self + b`, lane by lane.
    fn add(self, b: Self) -> Self;
    /// `self − b`, lane by lane.
    fn sub(self, b: Self) -> Self;
    /// `self · b`, lane by lane.
    fn mul(self, b: Self) -> Self;
    /// `self` where `self > b`, else `b`, lane by lane (so `b` where either is NaN).
    fn max(self, b: Self) -> Self;
}

impl<R, const W: usize> Pack<R> for [R; W]
where
    R: Copy + PartialOrd + std::ops::Add<Output = R> + std::ops::Sub<Output = R> + std::ops::Mul<Output = R>,
{
    const W: usize = W;
    #[inline(always)]
    unsafe fn load(p: *const R) -> Self {
        // SAFETY: the caller's.
        std::array::from_fn(|l| unsafe { *p.add(l) })
    }
    #[inline(always)]
    unsafe fn store(self, p: *mut R) {
        for (l, v) in self.into_iter().enumerate() {
            // SAFETY: the caller's.
            unsafe { *p.add(l) = v };
        }
    }
    #[inline(always)]
    unsafe fn splat(v: R) -> Self {
        [v; W]
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] + b[l])
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] - b[l])
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        std::array::from_fn(|l| self[l] * b[l])
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        std::array::from_fn(|l| if self[l] > b[l] { self[l] } else { b[l] })
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::Pack;
    use std::arch::x86_64::*;

    /// Four `f64` in one AVX register. Only the AVX2 build of a kernel may use it (the
    /// intrinsics need the CPU feature; `fluid::simd::use_avx2` checks it).
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(__m256d);

    /// Eight `f32` in one AVX register, under the same rule as [`F64x4`].
    #[derive(Clone, Copy, Debug)]
    pub struct F32x8(__m256);

    // SAFETY (every intrinsic below): a value of these types exists only where its creator
    // (`load`, `splat`) promised that the CPU has AVX, which the kernels check at run time
    // (`fluid::simd::use_avx2`); loads and stores are unaligned and within the caller's range.
    macro_rules! avx_pack {
        ($t:ident, $r:ty, $w:literal, $load:ident, $store:ident, $set:ident, $add:ident, $sub:ident, $mul:ident, $max:ident) => {
            impl Pack<$r> for $t {
                const W: usize = $w;
                #[inline(always)]
                unsafe fn load(p: *const $r) -> Self {
                    $t(unsafe { $load(p) })
                }
                #[inline(always)]
                unsafe fn store(self, p: *mut $r) {
                    unsafe { $store(p, self.0) }
                }
                #[inline(always)]
                unsafe fn splat(v: $r) -> Self {
                    $t(unsafe { $set(v) })
                }
                #[inline(always)]
                fn add(self, b: Self) -> Self {
                    $t(unsafe { $add(self.0, b.0) })
                }
                #[inline(always)]
                fn sub(self, b: Self) -> Self {
                    $t(unsafe { $sub(self.0, b.0) })
                }
                #[inline(always)]
                fn mul(self, b: Self) -> Self {
                    $t(unsafe { $mul(self.0, b.0) })
                }
                // maxpd(a, b) is `a > b ? a : b`, the portable rule.
                #[inline(always)]
                fn max(self, b: Self) -> Self {
                    $t(unsafe { $max(self.0, b.0) })
                }
            }
        };
    }
    avx_pack!(
        F64x4,
        f64,
        4,
        _mm256_loadu_pd,
        _mm256_storeu_pd,
        _mm256_set1_pd,
        _mm256_add_pd,
        _mm256_sub_pd,
        _mm256_mul_pd,
        _mm256_max_pd
    );
    avx_pack!(
        F32x8,
        f32,
        8,
        _mm256_loadu_ps,
        _mm256_storeu_ps,
        _mm256_set1_ps,
        _mm256_add_ps,
        _mm256_sub_ps,
        _mm256_mul_ps,
        _mm256_max_ps
    );
}

#[cfg(target_arch = "x86_64")]
pub use avx::{F32x8, F64x4};
