//! In-plane strain laws of the membrane on linear triangles (the finite-element formulation
//! of Charrier, Shrivastava & Wu 1989 and Krüger, Varnik & Raabe 2011).
//!
//! Each triangle deforms homogeneously. With reference edge vectors `E1 = X_b − X_a`,
//! `E2 = X_c − X_a` and current ones `e1`, `e2`, the reference and current metrics are
//! `G_ij = E_i·E_j` and `g_ij = e_i·e_j`; the in-plane right Cauchy–Green tensor `C = G⁻¹g`
//! has the eigenvalues `λ1²`, `λ2²` (the squared principal stretches), so
//!
//! * `I1 = λ1² + λ2² − 2 = tr(G⁻¹g) − 2 = p g11 + 2q g12 + r g22 − 2`, with `G⁻¹ = [[p, q], [q, r]]`;
//! * `I2 = λ1²λ2² − 1 = det g / det G − 1`, with `det g = |e1 × e2|²`.
//!
//! Both are invariant under rigid motion, so no local frame is needed. The triangle's energy
//! is `A0 W(I1, I2)` (`A0` its reference area), and with `W1 = ∂W/∂I1`, `W2 = ∂W/∂I2`:
//!
//! * `∂I1/∂e1 = 2(p e1 + q e2)`, `∂I1/∂e2 = 2(q e1 + r e2)`;
//! * `∂I2/∂e1 = 2(g22 e1 − g12 e2)/det G`, `∂I2/∂e2 = 2(g11 e2 − g12 e1)/det G`;
//! * `F_b = −A0 (W1 ∂I1/∂e1 + W2 ∂I2/∂e1)`, `F_c` likewise with `e2`, `F_a = −F_b − F_c`.
//!
//! The laws, with surface shear modulus `G_s` (energy per area):
//!
//! | law | `W` | `W1` | `W2` | area modulus `K_s` |
//! |---|---|---|---|---|
//! | neo-Hookean | `(G_s/2)(I1 + 1/(I2 + 1) − 1)` | `G_s/2` | `−(G_s/2)/(I2 + 1)²` | `3 G_s` |
//! | Skalak | `(G_s/4)(I1² + 2I1 − 2I2 + C I2²)` | `(G_s/2)(I1 + 1)` | `(G_s/2)(C I2 − 1)` | `(1 + 2C) G_s` |
//!
//! The neo-Hookean `W` is the usual `(G_s/2)(I1 + 1 + 1/(I2 + 1))` less its rest value `G_s`,
//! so the stress-free mesh has zero energy. Under a uniform isotropic stretch `λ` the
//! tension (force per deformed length) is `G_s(1 − λ⁻⁶)` (neo-Hookean) and
//! `G_s(λ² − 1 + Cλ²(λ⁴ − 1))` (Skalak); `K_s` is its slope in the area strain at `λ = 1`.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The in-plane elastic law of the membrane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Law {
    /// The paper's springs, Eq. (2.1), with `K¹` of [`super::Moduli`].
    #[default]
    Springs,
    /// Neo-Hookean strain energy with surface shear modulus `shear` (`G_s`).
    NeoHookean {
        /// `G_s`, energy per area.
        shear: f64,
    },
    /// Skalak strain energy with surface shear modulus `shear` and area coefficient `c`.
    Skalak {
        /// `G_s`, energy per area.
        shear: f64,
        /// `C`: the area modulus is `(1 + 2C) G_s`.
        c: f64,
    },
}

impl Law {
    /// `G_s` of a finite-element law; `None` for the springs.
    pub fn shear_modulus(self) -> Option<f64> {
        match self {
            Law::Springs => None,
            Law::NeoHookean { shear } | Law::Skalak { shear, .. } => Some(shear),
        }
    }

    /// Linear area-dilation modulus `K_s` of a finite-element law (`½ K_s α²` per area for
    /// an area strain `α`); `None` for the springs.
    pub fn area_modulus(self) -> Option<f64> {
        match self {
            Law::Springs => None,
            Law::NeoHookean { shear } => Some(3.0 * shear),
            Law::Skalak { shear, c } => Some((1.0 + 2.0 * c) * shear),
        }
    }

    /// `(W, ∂W/∂I1, ∂W/∂I2)` at the invariants `i1`, `i2` (zeros for the springs).
    fn density(self, i1: f64, i2: f64) -> (f64, f64, f64) {
        match self {
            Law::Springs => (0.0, 0.0, 0.0),
            Law::NeoHookean { shear } => {
                let j2 = i2 + 1.0;
                (0.5 * shear * (i1 + 1.0 / j2 - 1.0), 0.5 * shear, -0.5 * shear / (j2 * j2))
            }
            Law::Skalak { shear, c } => (
                0.25 * shear * (i1 * i1 + 2.0 * i1 - 2.0 * i2 + c * i2 * i2),
                0.5 * shear * (i1 + 1.0),
                0.5 * shear * (c * i2 - 1.0),
            ),
        }
    }
}

/// `[p, q, r]` of the inverse reference metric `G⁻¹ = [[p, q], [q, r]]` of the triangle
/// with corners `a`, `b`, `c`.
pub fn inverse_metric([a, b, c]: [Vector3<f64>; 3]) -> [f64; 3] {
    let (e1, e2) = (b - a, c - a);
    let (g11, g12, g22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
    let det = g11 * g22 - g12 * g12;
    [g22 / det, -g12 / det, g11 / det]
}

/// One triangle's strain energy `A0 W` under `law`, from its current corners, its
/// `inverse` reference metric and reference area `a0`; also returns the forces on its
/// corners `a`, `b`, `c` (module doc).
pub(crate) fn triangle(
    law: Law,
    [a, b, c]: [Vector3<f64>; 3],
    [p, q, r]: [f64; 3],
    a0: f64,
) -> (f64, [Vector3<f64>; 3]) {
    let (e1, e2) = (b - a, c - a);
    let (g11, g12, g22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
    let inv_det_ref = p * r - q * q;
    let i1 = p * g11 + 2.0 * q * g12 + r * g22 - 2.0;
    let i2 = (g11 * g22 - g12 * g12) * inv_det_ref - 1.0;
    let (w, w1, w2) = law.density(i1, i2);
    let (s1, s2) = (-2.0 * a0 * w1, -2.0 * a0 * w2 * inv_det_ref);
    let fb = (e1 * p + e2 * q) * s1 + (e1 * g22 - e2 * g12) * s2;
    let fc = (e1 * q + e2 * r) * s1 + (e2 * g11 - e1 * g12) * s2;
    (a0 * w, [-(fb + fc), fb, fc])
}
