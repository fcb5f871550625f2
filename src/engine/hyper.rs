//! Formulation 2 in the current configuration (`solver.formulation = 2`,
//! `solver.geometry = 2`): the discrete strain energy of
//! src/engine/exact.rs with the Green-Lagrange strain in place of the small
//! strain (total Lagrangian, St. Venant-Kirchhoff type). The force is minus
//! the exact gradient of that energy, so the scheme stays conservative at
//! large displacements (symplectic Euler conserves a modified energy), and
//! the energy depends on the deformation only through F^T F: a rigid finite
//! rotation of the body stores no energy and gets zero force, to round-off.
//!
//! With du = u_j - u_i, r0 the initial offset i -> j, and the coefficients
//! of [`ExactOperator`] (bond stiffness kappa / m = k11 + k33, corrected
//! gradient weights g_ij, g_ji), per unit thickness:
//!
//! 1. **Bonds**: `W_b = sum_bonds 1/2 kappa s^2` with the Green bond strain
//!    times the initial length, `s = (|r0 + du|^2 - |r0|^2) / (2 |r0|) =
//!    (r0 . du + |du|^2 / 2) / |r0|` (linearised: n . du). Its force on i is
//!    `kappa s (r0 + du) / |r0|`: along the current bond direction.
//! 2. **Remainder**: at each particle the corrected MPS gradient
//!    `H_ab = sum_j (u_a,j - u_a,i) g_ij,b` (exact on linear fields, so
//!    H = R - I exactly for a rigid rotation R), F = I + H, the
//!    Green-Lagrange strains `E11 = H11 + (H11^2 + H31^2) / 2`,
//!    `E33 = H33 + (H13^2 + H33^2) / 2` and
//!    `W_r = sum_i l0^2 / 2 (Cr11 E11^2 + 2 Cr13 E11 E33 + Cr33 E33^2)`.
//!    With S = dW/dE (S11 = Cr11 E11 + Cr13 E33, S33 = Cr13 E11 + Cr33 E33,
//!    S13 = 0) the first Piola stress is P = F S:
//!    `P11 = F11 S11, P31 = F31 S11, P13 = F13 S33, P33 = F33 S33`, and
//!    dW_r / du gives the two-pass force
//!    `rho a_a,i = sum_j (P_i,ab g_ij,b - P_j,ab g_ji,b)` (summed over b),
//!    the linearised form's with s replaced by P.
//!
//! At small u every term reduces to formulation 2 (linearised) with
//! corrections of relative size |grad u|. Costs per interaction: pass 1
//! four products (the linearised form: two), pass 2 the bond along the
//! current direction and four stress products (the linearised: a 2 x 2
//! matrix and two); run through the interaction lists, without the fixed
//! stencil.

use super::exact::ExactOperator;
use super::operators::Neighbours;

/// The first Piola stress / rho [m^2/s^2] of the remainder at particle i:
/// [P11, P13, P31, P33].
#[inline]
pub fn stress_at(x: &ExactOperator, nb: &Neighbours, i: usize, u1: &[f64], u3: &[f64]) -> [f64; 4] {
    let (e11, e33, h) = green_strain_at(x, nb, i, u1, u3);
    let s11 = x.r11 * e11 + x.r13 * e33;
    let s33 = x.r13 * e11 + x.r33 * e33;
    [
        (1.0 + h[0]) * s11,
        h[1] * s33,
        h[2] * s11,
        (1.0 + h[3]) * s33,
    ]
}

/// E11, E33 and H = grad u [H11, H13, H31, H33] at particle i.
#[inline]
fn green_strain_at(
    x: &ExactOperator,
    nb: &Neighbours,
    i: usize,
    u1: &[f64],
    u3: &[f64],
) -> (f64, f64, [f64; 4]) {
    let (s, e) = (nb.start[i] as usize, nb.start[i + 1] as usize);
    let (ui1, ui3) = (u1[i], u3[i]);
    let mut h = [0.0; 4];
    for (&j, c) in nb.index[s..e].iter().zip(&x.pairs[s..e]) {
        let j = j as usize;
        let (d1, d3) = (u1[j] - ui1, u3[j] - ui3);
        h[0] += d1 * c.gx;
        h[1] += d1 * c.gz;
        h[2] += d3 * c.gx;
        h[3] += d3 * c.gz;
    }
    let e11 = h[0] + 0.5 * (h[0] * h[0] + h[2] * h[2]);
    let e33 = h[3] + 0.5 * (h[1] * h[1] + h[3] * h[3]);
    (e11, e33, h)
}

/// The bond term of interaction i -> j: q = r0 . du + |du|^2 / 2 (= s |r0|).
#[inline]
fn bond_q(r0: [f64; 2], d1: f64, d3: f64) -> f64 {
    r0[0] * d1 + r0[1] * d3 + 0.5 * (d1 * d1 + d3 * d3)
}

/// The acceleration (a1, a3) at particle i from the stresses `p` of
/// [`stress_at`] (every particle), `r0` the initial offsets per directed
/// interaction.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn accel_at(
    x: &ExactOperator,
    nb: &Neighbours,
    r0: &[[f64; 2]],
    i: usize,
    u1: &[f64],
    u3: &[f64],
    p: &[[f64; 4]],
) -> (f64, f64) {
    let (s, e) = (nb.start[i] as usize, nb.start[i + 1] as usize);
    let (ui1, ui3) = (u1[i], u3[i]);
    let pi = p[i];
    let (mut a1, mut a3) = (0.0, 0.0);
    for ((&j, c), &r) in nb.index[s..e].iter().zip(&x.pairs[s..e]).zip(&r0[s..e]) {
        let j = j as usize;
        let (d1, d3) = (u1[j] - ui1, u3[j] - ui3);
        // kappa s / |r0| along r0 + du, with kappa / m = k11 + k33.
        let f = (c.k11 + c.k33) * bond_q(r, d1, d3) / (r[0] * r[0] + r[1] * r[1]);
        let pj = p[j];
        a1 += f * (r[0] + d1) + (pi[0] * c.gx + pi[1] * c.gz) - (pj[0] * c.hx + pj[1] * c.hz);
        a3 += f * (r[1] + d3) + (pi[2] * c.gx + pi[3] * c.gz) - (pj[2] * c.hx + pj[3] * c.hz);
    }
    (a1, a3)
}

/// a = -(dW / du) / m for the field (u1, u3) by the interaction lists; `p`
/// scratch of the particle count.
#[allow(clippy::too_many_arguments)]
pub fn apply(
    x: &ExactOperator,
    nb: &Neighbours,
    r0: &[[f64; 2]],
    u1: &[f64],
    u3: &[f64],
    p: &mut [[f64; 4]],
    a1: &mut [f64],
    a3: &mut [f64],
) {
    let n = nb.len();
    for (i, pi) in p.iter_mut().enumerate().take(n) {
        *pi = stress_at(x, nb, i, u1, u3);
    }
    for i in 0..n {
        (a1[i], a3[i]) = accel_at(x, nb, r0, i, u1, u3, p);
    }
}

/// The strain energy W = W_b + W_r per unit thickness [J/m] of the field
/// (u1, u3); `mass` the particle mass rho l0^2 per unit thickness.
pub fn strain_energy(
    x: &ExactOperator,
    nb: &Neighbours,
    r0: &[[f64; 2]],
    u1: &[f64],
    u3: &[f64],
    mass: f64,
) -> f64 {
    let mut w = 0.0;
    for i in 0..nb.len() {
        let (s, e) = (nb.start[i] as usize, nb.start[i + 1] as usize);
        // Every bond appears in both lists: a quarter of kappa q^2 / |r0|^2
        // from each direction.
        let mut wb = 0.0;
        for ((&j, c), &r) in nb.index[s..e].iter().zip(&x.pairs[s..e]).zip(&r0[s..e]) {
            let j = j as usize;
            let q = bond_q(r, u1[j] - u1[i], u3[j] - u3[i]);
            wb += 0.25 * (c.k11 + c.k33) * q * q / (r[0] * r[0] + r[1] * r[1]);
        }
        let (e11, e33, _) = green_strain_at(x, nb, i, u1, u3);
        let wr = 0.5 * (x.r11 * e11 * e11 + 2.0 * x.r13 * e11 * e33 + x.r33 * e33 * e33);
        w += mass * (wb + wr);
    }
    w
}
