//! The floating-point type of the fluid kernels.
//!
//! Every kernel is written once, generic over [`Real`]; the crate instantiates it for `f64`
//! (the default) and `f32` (half the memory traffic), chosen per scene by the `precision`
//! key ([`crate::config::Precision`]). Everything outside the fluid fields — the membrane,
//! the coupling's interpolation weights, observables and reductions — stays `f64`.

/// A floating-point scalar the kernels can run in.
pub trait Real:
    num_traits::Float
    + num_traits::FromPrimitive
    + std::ops::AddAssign
    + std::ops::SubAssign
    + std::ops::MulAssign
    + std::fmt::Debug
    + std::fmt::Display
    + Default
    + Send
    + Sync
    + 'static
{
    /// Name shown in traces and benchmark output ("f64" or "f32").
    const NAME: &'static str;
    /// Nodes along x that the kernels compute together: one 256-bit AVX2 register of
    /// values (4 × f64, 8 × f32); the kernels support 4 and 8. Any width gives the same bits;
    /// it only sets the packing.
    const LANES: usize;
    /// Converts a literal or a parameter given in `f64`.
    fn lit(v: f64) -> Self;
    /// Widens to `f64` for outputs and reductions.
    fn wide(self) -> f64;
}

impl Real for f64 {
    const NAME: &'static str = "f64";
    const LANES: usize = 4;
    #[inline(always)]
    fn lit(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self
    }
}

impl Real for f32 {
    const NAME: &'static str = "f32";
    const LANES: usize = 8;
    #[inline(always)]
    fn lit(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self as f64
    }
}
