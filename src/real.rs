//! The floating-point type of the fluid kernels.
//!
//! Every kernel is written once, generic over [`Real`]; the crate instantiates it for `f64`
//! (the default, used by every front end) and `f32` (half the memory traffic).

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
    /// Converts a literal or a parameter given in `f64`.
    fn lit(v: f64) -> Self;
    /// Widens to `f64` for outputs and reductions.
    fn wide(self) -> f64;
}

impl Real for f64 {
    const NAME: &'static str = "f64";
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
    #[inline(always)]
    fn lit(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self as f64
    }
}
