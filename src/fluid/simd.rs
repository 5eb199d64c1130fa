//! The SIMD plumbing of the fluid kernels: parallel planes, the run-time AVX2 dispatch,
//! lane loops and unchecked loads and stores. Nothing here knows the scheme.

use crate::grid::{Field, Grid};
use crate::real::Real;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs `f(z, plane_chunk)` in parallel for each padded `z` plane in `planes`.
pub(crate) fn par_planes<R: Real>(
    out: &mut Field<R>,
    planes: std::ops::Range<usize>,
    f: impl Fn(usize, &mut [R]) + Sync + Send,
) {
    let stride = out.plane_stride();
    out.data.par_chunks_mut(stride).enumerate().filter(|(z, _)| planes.contains(z)).for_each(|(z, chunk)| f(z, chunk));
}

/// Set by [`force_portable`]: the kernels take the portable path even where AVX2 exists.
static PORTABLE: AtomicBool = AtomicBool::new(false);

/// From now on, in this process, every fluid kernel takes its portable build instead of the
/// AVX2 one (`false` restores the run-time choice). For tests and benchmarks that compare the
/// two dispatch paths; results do not depend on it.
pub fn force_portable(on: bool) {
    PORTABLE.store(on, Ordering::Relaxed);
}

/// Whether the AVX2 builds of the kernels run: the CPU has AVX2 and FMA, and
/// [`force_portable`] is off.
#[cfg(target_arch = "x86_64")]
pub(crate) fn use_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
        && !PORTABLE.load(Ordering::Relaxed)
}

/// Calls a plane kernel, compiled a second time for AVX2 with FMA and chosen at run time
/// ([`use_avx2`]). The two builds do the same IEEE operations in the same order: a product
/// is fused with a sum only where the kernel says so (`mul_add`, one rounding, an FMA
/// instruction in the AVX2 build and the C library's exact `fma` in the portable one), never
/// by the compiler, so results are bit-identical whichever runs (`tests/fluid_dispatch.rs`).
///
/// `simd!(kernel::<R>(args))`, for a kernel written over a [`Pack`](crate::pack::Pack) of
/// lanes, calls `kernel::<R, P>` with `P` the AVX2 register of `R` ([`Real::Avx2`]) in the
/// AVX2 build and its portable array ([`Real::Portable`]) in the other.
macro_rules! simd {
    ($kernel:ident :: <$r:ty> ( $($arg:expr),* )) => {
        $crate::fluid::simd::simd!(@dispatch
            $kernel::<$r, <$r as Real>::Avx2>($($arg),*),
            $kernel::<$r, <$r as Real>::Portable>($($arg),*))
    };
    ($kernel:ident ( $($arg:expr),* )) => {
        $crate::fluid::simd::simd!(@dispatch $kernel($($arg),*), $kernel($($arg),*))
    };
    (@dispatch $wide:expr, $portable:expr) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            unsafe fn wide(f: impl FnOnce()) {
                f()
            }
            if $crate::fluid::simd::use_avx2() {
                // SAFETY: the CPU has AVX2 and FMA.
                unsafe { wide(#[inline(always)] || $wide) }
            } else {
                $portable
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            $portable
        }
    }};
}

/// Unchecked write into a plane chunk.
///
/// # Safety
/// `at < chunk.len()`.
#[inline(always)]
pub(crate) unsafe fn put<R>(chunk: &mut [R], at: usize, v: R) {
    debug_assert!(at < chunk.len());
    unsafe { *chunk.get_unchecked_mut(at) = v }
}

/// Runs `$body` over the padded x indices of `$range`, with `$w` bound to a `const usize`
/// lane count: [`Real::LANES`] of type `$r` nodes at a time (8 for f32, 4 for f64), then 4,
/// then one at a time for the tail. A lane count is a constant per loop, so each loop is a
/// separate monomorphised body (the branch on `LANES` folds away); every lane does the same
/// IEEE operations in the same order, so the width never changes a result.
///
/// With `overlapping,` before the closure, for a body that only writes values of its own
/// nodes from inputs it does not write (so running a node twice changes nothing), the tail of
/// a range of at least 4 nodes is the range's last 4 nodes instead, some of them done twice.
macro_rules! lanes_over {
    ($r:ty, $range:expr, |$x:ident, $w:ident| $body:block) => {
        $crate::fluid::simd::lanes_over!(@run $r, $range, false, |$x, $w| $body)
    };
    ($r:ty, $range:expr, overlapping, |$x:ident, $w:ident| $body:block) => {
        $crate::fluid::simd::lanes_over!(@run $r, $range, true, |$x, $w| $body)
    };
    (@run $r:ty, $range:expr, $overlap:expr, |$x:ident, $w:ident| $body:block) => {{
        let range = $range;
        let mut $x = range.start;
        if <$r as Real>::LANES == 2 * LANES {
            while $x + 2 * LANES <= range.end {
                {
                    const $w: usize = 2 * LANES;
                    $body
                }
                $x += 2 * LANES;
            }
        }
        while $x + LANES <= range.end {
            {
                const $w: usize = LANES;
                $body
            }
            $x += LANES;
        }
        if $overlap && $x < range.end && range.end - range.start >= LANES {
            $x = range.end - LANES;
            {
                const $w: usize = LANES;
                $body
            }
            $x = range.end;
        }
        while $x < range.end {
            {
                const $w: usize = 1;
                $body
            }
            $x += 1;
        }
    }};
}

/// Writes `W` lanes of component `c` at in-plane offset `o` of a plane chunk.
///
/// # Safety
/// `c * plane + o + W <= chunk.len()`.
#[inline(always)]
pub(crate) unsafe fn store<R: Real, const W: usize>(chunk: &mut [R], plane: usize, c: usize, o: usize, v: [R; W]) {
    for (l, x) in v.into_iter().enumerate() {
        unsafe { put(chunk, c * plane + o + l, x) };
    }
}

/// Three consecutive `z` planes of a field (`z − 1`, `z`, `z + 1`) with `K` components each,
/// read by in-plane offset: the neighbour `x + c` of the node at in-plane offset `o` of the
/// middle plane is at offset `o + c_x + c_y n_x` of plane `1 + c_z`. The component bases are
/// fixed once per plane and `c` is a compile-time constant in the stencils, so a read is one
/// address from a base pointer, a row offset and a constant: no index arithmetic per node.
pub(crate) struct Planes<R, const K: usize> {
    base: [[*const R; K]; 3],
    nx: isize,
}

impl<R: Real, const K: usize> Planes<R, K> {
    /// The planes `planes` of a field of row length `nx`, component `k` of each starting
    /// `first + k stride` values into its slice.
    #[inline(always)]
    pub(crate) fn new(planes: [&[R]; 3], first: usize, stride: usize, nx: usize) -> Self {
        let base = planes.map(|p| std::array::from_fn(|k| p.as_ptr().wrapping_add(first + k * stride)));
        Planes { base, nx: nx as isize }
    }

    /// Planes `z − 1`, `z`, `z + 1` of field `f`, its components from the first.
    #[inline(always)]
    pub(crate) fn around(grid: &Grid, f: &Field<R>, z: usize) -> Self {
        let stride = f.plane_stride();
        let planes = std::array::from_fn(|d| &f.data[(z + d - 1) * stride..(z + d) * stride]);
        Planes::new(planes, 0, grid.plane(), grid.np[0])
    }

    /// `W` consecutive values of component `k` at `x + c`, from the node at in-plane
    /// offset `o` of the middle plane.
    ///
    /// # Safety
    /// They lie inside the plane's slice.
    #[inline(always)]
    pub(crate) unsafe fn at<const W: usize>(&self, c: [i32; 3], k: usize, o: usize) -> [R; W] {
        let p = self.base[(1 + c[2]) as usize][k];
        let at = o as isize + c[0] as isize + c[1] as isize * self.nx;
        std::array::from_fn(|l| unsafe { *p.wrapping_offset(at + l as isize) })
    }

    /// Where component `k` at `x + c` of the node at in-plane offset `o` of the middle plane
    /// is (not checked: a kernel reads through it only for nodes whose neighbours lie in the
    /// plane).
    #[inline(always)]
    pub(crate) fn ptr(&self, c: [i32; 3], k: usize, o: usize) -> *const R {
        let p = self.base[(1 + c[2]) as usize][k];
        p.wrapping_offset(o as isize + c[0] as isize + c[1] as isize * self.nx)
    }
}

/// Nodes along x that the kernels compute together at least (f64's [`Real::LANES`]; f32
/// runs twice as many, then this many for the row's tail).
pub const LANES: usize = 4;

pub(crate) use {lanes_over, simd};
