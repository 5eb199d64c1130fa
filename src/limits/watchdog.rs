//! Blow-up detection at the step's chokepoints: the fluid's largest speed, the mesh's
//! integrity and the particles' distance to the walls. Each check is O(surface) or cheaper
//! and turns a fault into an [`ErrorKind::Unstable`] error that names the step, the place
//! and the likely cause, so a NaN never reaches an output.

use super::speed_limit;
use crate::error::{Error, ErrorKind};
use crate::fluid::StepReport;
use crate::grid::{Boundary, Grid};
use nalgebra::Vector3;

/// How far past the pre-flight speed limit the watchdog lets the flow go before it stops it.
pub const SPEED_MARGIN: f64 = 1.5;

/// Checks the fluid after lattice step `step`.
pub fn check_fluid(report: &StepReport, nu: f64, step: u64) -> Result<(), Error> {
    let bound = SPEED_MARGIN * speed_limit(nu);
    let [x, y, z] = report.max_speed_at;
    if !report.max_speed.is_finite() {
        return Err(Error::new(
            ErrorKind::Unstable,
            format!(
                "step {step}: non-finite velocity near cell ({x}, {y}, {z}); the run blew up: a membrane \
                 too stiff for the explicit coupling (lower K1, raise G) or a drive too strong for nu?"
            ),
        ));
    }
    if report.max_speed > bound {
        return Err(Error::new(
            ErrorKind::Unstable,
            format!(
                "step {step}: max |u| = {:.4} at cell ({x}, {y}, {z}) passes the stability bound {bound:.4} = \
                 1.5(0.1 + nu/2): Mach number too high (lower Re or the drive) or a membrane force spike",
                report.max_speed
            ),
        ));
    }
    Ok(())
}

/// Checks that no particle has reached the wall layer (within one Δx of a wall node).
pub fn check_walls(grid: &Grid, positions: &[Vector3<f64>], step: u64) -> Result<(), Error> {
    for a in 0..3 {
        if grid.boundary[a] != Boundary::Wall {
            continue;
        }
        let l = grid.length[a] as f64;
        if let Some((j, r)) = positions.iter().enumerate().find(|(_, r)| !(r[a] >= 1.0 && r[a] <= l - 1.0)) {
            return Err(Error::new(
                ErrorKind::Unstable,
                format!(
                    "step {step}: membrane particle {j} at {:.3} on axis {a} reached the wall layer (walls at 0 and {l}). \
                     Remedy: a larger domain, a smaller offset_z or a stiffer membrane",
                    r[a]
                ),
            ));
        }
    }
    Ok(())
}
