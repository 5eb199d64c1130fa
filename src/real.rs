//! The floating-point type of the fluid kernels.
//!
//! Every kernel is written once, generic over [`Real`]; the crate instantiates it for `f64`
//! (the default) and `f32` (half the memory traffic), chosen per scene by the `precision`
//! key ([`Precision`]). Everything outside the fluid fields — the membrane,
//! the coupling's interpolation weights, observables and reductions — stays `f64`.

use crate::pack::Pack;
use serde::{Deserialize, Serialize};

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
    /// [`Self::LANES`] values in one AVX2 register, for the AVX2 build of the
    /// hand-vectorised kernels (the portable array off x86-64).
    type Avx2: Pack<Self>;
    /// [`Self::LANES`] values as an array, for the portable build.
    type Portable: Pack<Self>;
    /// Converts a literal or a parameter given in `f64`.
    fn lit(v: f64) -> Self;
    /// Widens to `f64` for outputs and reductions.
    fn wide(self) -> f64;
}

impl Real for f64 {
    const NAME: &'static str = "f64";
    const LANES: usize = 4;
    #[cfg(target_arch = "x86_64")]
    type Avx2 = crate::pack::F64x4;
    #[cfg(not(target_arch = "x86_64"))]
    type Avx2 = [f64; 4];
    type Portable = [f64; 4];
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
    #[cfg(target_arch = "x86_64")]
    type Avx2 = crate::pack::F32x8;
    #[cfg(not(target_arch = "x86_64"))]
    type Avx2 = [f32; 8];
    type Portable = [f32; 8];
    #[inline(always)]
    fn lit(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self as f64
    }
}

/// Floating-point type of the fluid fields and kernels ([`crate::real::Real`]). The
/// membrane, the coupling weights, the observables and every reduction stay `f64`.
///
/// The scene key accepts exactly `"f64"` and `"f32"`; anything else is refused with a
/// message that names the key and both values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// Double precision (default).
    #[default]
    F64,
    /// Single precision: half the memory traffic; the error against f64 is charted in
    /// `docs/data/precision.csv` (`examples/evidence/precision.rs`).
    F32,
}

impl Precision {
    /// `"f64"` or `"f32"`, as in scene files and traces.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }

    /// Whether it is the default, f64 (scene files leave the key out then).
    pub fn is_f64(&self) -> bool {
        *self == Precision::F64
    }
}

impl<'de> Deserialize<'de> for Precision {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Name;
        impl serde::de::Visitor<'_> for Name {
            type Value = Precision;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(r#"`precision` = "f64" or "f32""#)
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<Precision, E> {
                match v {
                    "f64" => Ok(Precision::F64),
                    "f32" => Ok(Precision::F32),
                    _ => Err(E::custom(format!(r#"`precision` must be "f64" or "f32", got {v:?}"#))),
                }
            }
        }
        d.deserialize_str(Name)
    }
}
