//! Formulation 3: the exact orthotropic equations by high-order
//! summation-by-parts operators on the particle lattice (`operator.rs`,
//! its sweep's kernels in `kernels.rs`),
//! on lines of particles with twins along the cracks (`layout.rs`), with
//! the SBP derivatives of `sbp.rs`.

pub mod kernels;
pub mod layout;
pub mod operator;
pub mod sbp;

pub use layout::{Layout, RowCrack};
pub use operator::{HighOrder, Material};

use crate::engine::scene::{Crack, FieldError, Scene};

/// The cracks of a scene on the lattice of formulation 3 (nx x nz
/// particles at spacing l0): each on its nearest particle row, cutting the
/// columns within its length (the whole row of a periodic strip it spans).
pub fn row_cracks(
    s: &Scene,
    cracks: &[&Crack],
    nx: usize,
    nz: usize,
    l0: f64,
) -> Result<Vec<RowCrack>, FieldError> {
    let tol = 1e-9 * l0;
    cracks
        .iter()
        .map(|c| {
            let (a, b) = (c.x1 - c.length / 2.0, c.x1 + c.length / 2.0);
            let (first, last) = if s.geometry.periodic_x1 && c.length >= s.geometry.width - tol {
                (0, nx - 1)
            } else {
                (
                    ((a - tol) / l0).ceil().max(0.0) as usize,
                    (((b + tol) / l0).floor().max(0.0) as usize).min(nx - 1),
                )
            };
            if first > last {
                return Err(FieldError {
                    field: "crack.length",
                    message: format!(
                        "{} m: the crack holds no particle column (spacing {l0} m); lengthen it",
                        c.length
                    ),
                });
            }
            let row = (c.x3 / l0).round() as i64;
            let row = if s.geometry.periodic_x3 {
                row.rem_euclid(nz as i64) as usize
            } else {
                row.clamp(0, nz as i64 - 1) as usize
            };
            Ok(RowCrack {
                row,
                columns: (first, last),
            })
        })
        .collect()
}

/// The particles of formulation 3 for a scene at spacing l0 on an nx x nz
/// lattice: the lattice's plus one twin per column its cracks cut.
pub fn particle_count(s: &Scene, nx: usize, nz: usize, l0: f64) -> Result<usize, FieldError> {
    let cracks = s.enabled_cracks();
    let twins: usize = row_cracks(s, &cracks, nx, nz, l0)?
        .iter()
        .map(|r| r.columns.1 - r.columns.0 + 1)
        .sum();
    Ok(nx * nz + twins)
}
