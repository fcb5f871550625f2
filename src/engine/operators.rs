//! The MPS operators of eq. (1)-(3), written out plainly for any particle
//! set and neighbour lists.
//!
//! With i's neighbours j, r_ij = r_j - r_i (current), r0_ij on the initial
//! lattice, w the weight of [`super::kernel::weight`], d = 2:
//!
//! - gradient (1): `<grad phi>_i = d/n0 sum_j (phi_j - phi_i) r_ij / (|r0_ij| |r_ij|) w(|r_ij|)`
//! - divergence (2): `<div psi>_i = d/n0 sum_j (psi_j + psi_i) . r_ij / (|r0_ij| |r_ij|) w(|r_ij|)`
//! - Laplacian (3): `<lap phi>_i = 2d/n0 sum_j (phi_j - phi_i) / |r0_ij|^2 w(|r_ij|)`
//!
//! These are the reference the solver's fast kernels are tested against;
//! the solver itself uses precomputed per-pair coefficients
//! ([`PairCoefficients`]) built with the same formulas.

use super::kernel::weight;
use super::lattice::Lattice;
use std::collections::HashSet;

/// Spatial dimension d.
pub const DIM: f64 = 2.0;

/// Neighbour lists in compressed rows: the neighbours of particle i are
/// `index[start[i]..start[i + 1]]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Neighbours {
    pub start: Vec<u32>,
    pub index: Vec<u32>,
}

impl Neighbours {
    /// The interaction lists of the first `lists` lattice particles (the
    /// others get empty ones: formulation 3 has none): every lattice offset
    /// of `offsets` that stays on the lattice, less the interactions the
    /// cracks cut (`cut`: per crack, each once as (i, j), i < j), with
    /// their initial vectors r0 [m] in the same order.
    pub fn of_lattice(
        lattice: &Lattice,
        offsets: &[(i32, i32)],
        cut: &[Vec<(u32, u32)>],
        lists: usize,
    ) -> (Neighbours, Vec<[f64; 2]>) {
        let l0 = lattice.l0;
        let mut nb = Neighbours {
            start: Vec::with_capacity(lattice.len() + 1),
            index: Vec::with_capacity(lists * offsets.len()),
        };
        let mut r0 = Vec::with_capacity(lists * offsets.len());
        // The particles at an end of a cut interaction, and those
        // interactions (severed from the lists).
        let mut touches = vec![false; lattice.len()];
        let severed: HashSet<(u32, u32)> = cut
            .iter()
            .flatten()
            .inspect(|&&(i, j)| {
                touches[i as usize] = true;
                touches[j as usize] = true;
            })
            .copied()
            .collect();
        nb.start.push(0);
        for (i, &near_cut) in touches.iter().enumerate() {
            if i >= lists {
                nb.start.push(0);
                continue;
            }
            let (ix, iz) = ((i % lattice.nx) as i64, (i / lattice.nx) as i64);
            for &(dx, dz) in offsets {
                if let Some(j) = lattice.index(ix + dx as i64, iz + dz as i64) {
                    if near_cut && severed.contains(&(i.min(j) as u32, i.max(j) as u32)) {
                        continue;
                    }
                    nb.index.push(j as u32);
                    r0.push([dx as f64 * l0, dz as f64 * l0]);
                }
            }
            nb.start.push(nb.index.len() as u32);
        }
        (nb, r0)
    }

    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.index[self.start[i] as usize..self.start[i + 1] as usize]
    }

    pub fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The constants of the operators: r_e [m] and n0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mps {
    pub re: f64,
    pub n0: f64,
}

/// The coefficients of one directed interaction i -> j: the gradient and
/// divergence weight vector `d/n0 r_ij / (|r0_ij| |r_ij|) w` and the
/// Laplacian weight `2d/n0 w / |r0_ij|^2`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairCoefficients {
    pub gx: f64,
    pub gz: f64,
    pub lap: f64,
}

impl Mps {
    /// The coefficients of eq. (1)-(3) for an interaction of initial offset
    /// `r0` and current offset `r`.
    #[inline]
    pub fn coefficients(&self, r0: [f64; 2], r: [f64; 2]) -> PairCoefficients {
        let d0 = (r0[0] * r0[0] + r0[1] * r0[1]).sqrt();
        let d = (r[0] * r[0] + r[1] * r[1]).sqrt();
        let w = weight(d, self.re);
        let g = DIM / self.n0 * w / (d0 * d);
        PairCoefficients {
            gx: g * r[0],
            gz: g * r[1],
            lap: 2.0 * DIM / self.n0 * w / (d0 * d0),
        }
    }
}

fn offset(p: &[[f64; 2]], i: usize, j: usize) -> [f64; 2] {
    [p[j][0] - p[i][0], p[j][1] - p[i][1]]
}

/// Eq. (1) at every particle.
pub fn gradient(
    k: &Mps,
    r0: &[[f64; 2]],
    r: &[[f64; 2]],
    nb: &Neighbours,
    phi: &[f64],
) -> Vec<[f64; 2]> {
    (0..nb.len())
        .map(|i| {
            let mut g = [0.0; 2];
            for &j in nb.of(i) {
                let j = j as usize;
                let c = k.coefficients(offset(r0, i, j), offset(r, i, j));
                g[0] += (phi[j] - phi[i]) * c.gx;
                g[1] += (phi[j] - phi[i]) * c.gz;
            }
            g
        })
        .collect()
}

/// Eq. (2) at every particle.
pub fn divergence(
    k: &Mps,
    r0: &[[f64; 2]],
    r: &[[f64; 2]],
    nb: &Neighbours,
    psi: &[[f64; 2]],
) -> Vec<f64> {
    (0..nb.len())
        .map(|i| {
            let mut s = 0.0;
            for &j in nb.of(i) {
                let j = j as usize;
                let c = k.coefficients(offset(r0, i, j), offset(r, i, j));
                s += (psi[j][0] + psi[i][0]) * c.gx + (psi[j][1] + psi[i][1]) * c.gz;
            }
            s
        })
        .collect()
}

/// Eq. (3) at every particle.
pub fn laplacian(
    k: &Mps,
    r0: &[[f64; 2]],
    r: &[[f64; 2]],
    nb: &Neighbours,
    phi: &[f64],
) -> Vec<f64> {
    (0..nb.len())
        .map(|i| {
            let mut s = 0.0;
            for &j in nb.of(i) {
                let j = j as usize;
                let c = k.coefficients(offset(r0, i, j), offset(r, i, j));
                s += (phi[j] - phi[i]) * c.lap;
            }
            s
        })
        .collect()
}

/// The right-hand side of eq. (6), divided by rho, by the operators above:
///
/// ```text
/// rho dv1/dt = C13 div(((grad u1)_1 + (grad u3)_3) I1) + 2 C55 lap u1 + (C11 - C13 - 2 C55) div((grad u1)_1 I1)
/// rho dv3/dt = C13 div(((grad u1)_1 + (grad u3)_3) I3) + 2 C55 lap u3 + (C33 - C13 - 2 C55) div((grad u3)_3 I3)
/// ```
///
/// `c = [rho, C11, C13, C33, C55]`; `u` the displacements, positions
/// `r = r0 + u` (pass `r0` itself for the linearised form).
pub fn paper_acceleration(
    k: &Mps,
    c: [f64; 5],
    r0: &[[f64; 2]],
    r: &[[f64; 2]],
    nb: &Neighbours,
    u: &[[f64; 2]],
) -> Vec<[f64; 2]> {
    let [rho, c11, c13, c33, c55] = c;
    let u1: Vec<f64> = u.iter().map(|v| v[0]).collect();
    let u3: Vec<f64> = u.iter().map(|v| v[1]).collect();
    let e11: Vec<f64> = gradient(k, r0, r, nb, &u1).iter().map(|g| g[0]).collect();
    let e33: Vec<f64> = gradient(k, r0, r, nb, &u3).iter().map(|g| g[1]).collect();
    let vol: Vec<[f64; 2]> = e11.iter().zip(&e33).map(|(a, b)| [a + b, 0.0]).collect();
    let vol3: Vec<[f64; 2]> = e11.iter().zip(&e33).map(|(a, b)| [0.0, a + b]).collect();
    let p1: Vec<[f64; 2]> = e11.iter().map(|a| [*a, 0.0]).collect();
    let p3: Vec<[f64; 2]> = e33.iter().map(|b| [0.0, *b]).collect();
    let d_vol1 = divergence(k, r0, r, nb, &vol);
    let d_vol3 = divergence(k, r0, r, nb, &vol3);
    let d_p1 = divergence(k, r0, r, nb, &p1);
    let d_p3 = divergence(k, r0, r, nb, &p3);
    let l1 = laplacian(k, r0, r, nb, &u1);
    let l3 = laplacian(k, r0, r, nb, &u3);
    (0..u.len())
        .map(|i| {
            [
                (c13 * d_vol1[i] + 2.0 * c55 * l1[i] + (c11 - c13 - 2.0 * c55) * d_p1[i]) / rho,
                (c13 * d_vol3[i] + 2.0 * c55 * l3[i] + (c33 - c13 - 2.0 * c55) * d_p3[i]) / rho,
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::kernel::{lattice_offsets, n0};
    use super::super::lattice::Lattice;
    use super::*;

    /// Goal: eq. (1)-(3) are exact on the fields they should be.
    /// Setup: a 9 x 9 lattice, l0 = 1 mm, r_e = 2.1 l0, linear and quadratic
    /// fields, evaluated at the interior particles (a full neighbourhood).
    /// Reference: the analytic derivatives. Tolerance: round-off (1e-9
    /// relative to the field's derivative scale).
    fn setup() -> (Lattice, Mps, Vec<[f64; 2]>, Neighbours, Vec<usize>) {
        let lat = Lattice::new(8e-3, 8e-3, 1e-3);
        let k = Mps {
            re: 2.1e-3,
            n0: n0(2.1, 1e-3),
        };
        let offs = lattice_offsets(2.1);
        let mut nb = Neighbours {
            start: vec![0],
            index: vec![],
        };
        let mut interior = Vec::new();
        for i in 0..lat.len() {
            let (ix, iz) = ((i % lat.nx) as i64, (i / lat.nx) as i64);
            let mut full = true;
            for &(dx, dz) in &offs {
                match lat.index(ix + dx as i64, iz + dz as i64) {
                    Some(j) => nb.index.push(j as u32),
                    None => full = false,
                }
            }
            nb.start.push(nb.index.len() as u32);
            if full {
                interior.push(i);
            }
        }
        (lat.clone(), k, lat.positions(), nb, interior)
    }

    #[test]
    fn gradient_and_divergence_exact_on_linear_fields() {
        let (_, k, r0, nb, interior) = setup();
        let phi: Vec<f64> = r0.iter().map(|p| 3.0 * p[0] - 2.0 * p[1] + 0.5).collect();
        let g = gradient(&k, &r0, &r0, &nb, &phi);
        let psi: Vec<[f64; 2]> = r0
            .iter()
            .map(|p| [2.0 * p[0] + p[1], -p[0] + 5.0 * p[1]])
            .collect();
        let dv = divergence(&k, &r0, &r0, &nb, &psi);
        for &i in &interior {
            assert!(
                (g[i][0] - 3.0).abs() < 1e-9 && (g[i][1] + 2.0).abs() < 1e-9,
                "{:?}",
                g[i]
            );
            assert!((dv[i] - 7.0).abs() < 1e-9, "{}", dv[i]);
        }
    }

    #[test]
    fn laplacian_exact_on_quadratic_fields() {
        let (_, k, r0, nb, interior) = setup();
        let phi: Vec<f64> = r0
            .iter()
            .map(|p| 1e6 * (2.0 * p[0] * p[0] - 0.5 * p[1] * p[1] + 3.0 * p[0] * p[1]) + p[0])
            .collect();
        let l = laplacian(&k, &r0, &r0, &nb, &phi);
        for &i in &interior {
            assert!((l[i] - 1e6 * (4.0 - 1.0)).abs() < 1e-9 * 1e6, "{}", l[i]);
        }
    }

    /// Goal: the current-configuration form of eq. (1) under a uniform
    /// stretch eps along x1. Reference: by hand, to first order in eps: a
    /// pair of initial direction (cos a, sin a) stretches to
    /// |r| = r0 (1 + eps cos^2 a), its weight drops by (r_e / r0) eps cos^2 a,
    /// its direction turns, and n0 stays the initial one, so
    /// <grad u1>_1 = eps d/n0 sum cos^2 a [w (1 + eps sin^2 a) - eps (r_e/r0) cos^2 a]
    /// = eps (1 - 2.2 eps): a first-order geometric error of
    /// the paper's operator (about 2.2 eps relative).
    /// Tolerance: 1e-2 of that correction (the eps^2 terms dropped).
    #[test]
    fn current_form_gradient_under_a_uniform_stretch() {
        let (_, k, r0, nb, interior) = setup();
        let eps = 1e-4;
        let u: Vec<f64> = r0.iter().map(|p| eps * p[0] + 1e-8).collect();
        let r: Vec<[f64; 2]> = r0.iter().zip(&u).map(|(p, du)| [p[0] + du, p[1]]).collect();
        let g = gradient(&k, &r0, &r, &nb, &u);
        let offs = lattice_offsets(2.1);
        let rr = |o: &(i32, i32)| ((o.0 * o.0 + o.1 * o.1) as f64).sqrt();
        let c2 = |o: &(i32, i32)| (o.0 * o.0) as f64 / rr(o).powi(2);
        let n0: f64 = offs.iter().map(|o| 2.1 / rr(o) - 1.0).sum();
        let expect = eps * DIM / n0
            * offs
                .iter()
                .map(|o| {
                    c2(o)
                        * ((2.1 / rr(o) - 1.0) * (1.0 + eps * (1.0 - c2(o)))
                            - eps * 2.1 / rr(o) * c2(o))
                })
                .sum::<f64>();
        let correction = (eps - expect).abs();
        assert!(
            correction > 2.0 * eps * eps && correction < 2.5 * eps * eps,
            "{correction}"
        );
        for &i in &interior {
            assert!(
                (g[i][0] - expect).abs() < 1e-2 * correction,
                "{:?} vs {expect}",
                g[i]
            );
            assert!(g[i][1].abs() < 1e-15);
        }
    }
}
