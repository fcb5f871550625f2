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
//! matrix and two). The regular particles of formulation 2's fixed-stencil
//! sweep ([`Sweep`]) go through [`stress_run`] and [`accelerate_run`] (per
//! particle the same arithmetic as [`stress_at`] and [`accel_at`], so the
//! two paths agree to the last bit), the rest through their lists.

use super::exact::{blocks, ExactOperator, ExactPair, Sweep, BLOCK};
use super::leap::Leap;
use super::operators::Neighbours;

/// The four first Piola stress components / rho [m^2/s^2] of the
/// remainder per particle: P11, P13, P31, P33, each of the particle count.
pub type Piola<'a> = [&'a [f64]; 4];

/// H = grad u [H11, H13, H31, H33] at particle i.
#[inline]
fn gradient_at(x: &ExactOperator, nb: &Neighbours, i: usize, u1: &[f64], u3: &[f64]) -> [f64; 4] {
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
    h
}

/// The Green-Lagrange strains (E11, E33) of H = grad u.
#[inline(always)]
fn green(h: [f64; 4]) -> (f64, f64) {
    (
        h[0] + 0.5 * (h[0] * h[0] + h[2] * h[2]),
        h[3] + 0.5 * (h[1] * h[1] + h[3] * h[3]),
    )
}

/// P = F S / rho [P11, P13, P31, P33] from H = grad u.
#[inline(always)]
fn piola(x: &ExactOperator, h: [f64; 4]) -> [f64; 4] {
    let (e11, e33) = green(h);
    let s11 = x.r11 * e11 + x.r13 * e33;
    let s33 = x.r13 * e11 + x.r33 * e33;
    [
        (1.0 + h[0]) * s11,
        h[1] * s33,
        h[2] * s11,
        (1.0 + h[3]) * s33,
    ]
}

/// The first Piola stress / rho of the remainder at particle i.
#[inline]
pub fn stress_at(x: &ExactOperator, nb: &Neighbours, i: usize, u1: &[f64], u3: &[f64]) -> [f64; 4] {
    piola(x, gradient_at(x, nb, i, u1, u3))
}

/// The bond term of interaction i -> j: q = r0 . du + |du|^2 / 2 (= s |r0|).
#[inline(always)]
fn bond_q(r0: [f64; 2], d1: f64, d3: f64) -> f64 {
    r0[0] * d1 + r0[1] * d3 + 0.5 * (d1 * d1 + d3 * d3)
}

/// (kappa / m) / |r0|^2 of an interaction (kappa / m = k11 + k33).
#[inline(always)]
fn bond_factor(c: &ExactPair, r0: [f64; 2]) -> f64 {
    (c.k11 + c.k33) / (r0[0] * r0[0] + r0[1] * r0[1])
}

/// The acceleration of one interaction i -> j: the bond, kappa s / |r0|
/// along r0 + du, and the remainder's P_i g_ij - P_j g_ji (the same
/// expression on both paths).
#[inline(always)]
fn pair_accel(
    kb: f64,
    r0: [f64; 2],
    d: [f64; 2],
    c: &ExactPair,
    pi: [f64; 4],
    pj: [f64; 4],
) -> (f64, f64) {
    let f = kb * bond_q(r0, d[0], d[1]);
    (
        f * (r0[0] + d[0]) + (pi[0] * c.gx + pi[1] * c.gz) - (pj[0] * c.hx + pj[1] * c.hz),
        f * (r0[1] + d[1]) + (pi[2] * c.gx + pi[3] * c.gz) - (pj[2] * c.hx + pj[3] * c.hz),
    )
}

/// The acceleration (a1, a3) at particle i from the stresses `p` of
/// [`stress_at`], `r0` the initial offsets per directed interaction.
#[inline]
pub fn accel_at(
    x: &ExactOperator,
    nb: &Neighbours,
    r0: &[[f64; 2]],
    i: usize,
    u1: &[f64],
    u3: &[f64],
    p: Piola,
) -> (f64, f64) {
    let (s, e) = (nb.start[i] as usize, nb.start[i + 1] as usize);
    let (ui1, ui3) = (u1[i], u3[i]);
    let pi = [p[0][i], p[1][i], p[2][i], p[3][i]];
    let (mut a1, mut a3) = (0.0, 0.0);
    for ((&j, c), &r) in nb.index[s..e].iter().zip(&x.pairs[s..e]).zip(&r0[s..e]) {
        let j = j as usize;
        let pj = [p[0][j], p[1][j], p[2][j], p[3][j]];
        let (b1, b3) = pair_accel(bond_factor(c, r), r, [u1[j] - ui1, u3[j] - ui3], c, pi, pj);
        a1 += b1;
        a3 += b3;
    }
    (a1, a3)
}

/// a = -(dW / du) / m for the field (u1, u3) by the interaction lists; `p`
/// scratch (four arrays of the particle count).
#[allow(clippy::too_many_arguments)]
pub fn apply(
    x: &ExactOperator,
    nb: &Neighbours,
    r0: &[[f64; 2]],
    u1: &[f64],
    u3: &[f64],
    p: &mut [Vec<f64>; 4],
    a1: &mut [f64],
    a3: &mut [f64],
) {
    let n = nb.len();
    for i in 0..n {
        let q = stress_at(x, nb, i, u1, u3);
        for (pk, qk) in p.iter_mut().zip(q) {
            pk[i] = qk;
        }
    }
    let p = [&p[0][..], &p[1][..], &p[2][..], &p[3][..]];
    for i in 0..n {
        (a1[i], a3[i]) = accel_at(x, nb, r0, i, u1, u3, p);
    }
}

/// Pass 1 over the regular run [a, a + n) of the sweep: P into the four
/// slices `p` of the run's length (P11, P13, P31, P33), in blocks of
/// [`BLOCK`] particles whose H sums stay in registers (each in list order
/// as in gradient_at: the same bits).
#[inline(always)]
pub fn stress_run(
    x: &ExactOperator,
    sw: &Sweep,
    u1: &[f64],
    u3: &[f64],
    a: usize,
    p: [&mut [f64]; 4],
) {
    let n = p[0].len();
    let [p11, p13, p31, p33] = p;
    for (k0, full) in blocks(n) {
        let out = [
            &mut p11[k0..],
            &mut p13[k0..],
            &mut p31[k0..],
            &mut p33[k0..],
        ];
        if full {
            stress_block::<BLOCK>(x, sw, u1, u3, a + k0, out);
        } else {
            stress_block::<1>(x, sw, u1, u3, a + k0, out);
        }
    }
}

/// [`stress_run`] at the W particles from a.
#[inline(always)]
fn stress_block<const W: usize>(
    x: &ExactOperator,
    sw: &Sweep,
    u1: &[f64],
    u3: &[f64],
    a: usize,
    [p11, p13, p31, p33]: [&mut [f64]; 4],
) {
    let mut h = [[0.0; 4]; W];
    let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
    for (&off, c) in sw.offsets.iter().zip(&sw.coef) {
        let lo = (a as isize + off) as usize;
        let (x1, x3) = (&u1[lo..lo + W], &u3[lo..lo + W]);
        for k in 0..W {
            let (d1, d3) = (x1[k] - c1[k], x3[k] - c3[k]);
            h[k][0] += d1 * c.gx;
            h[k][1] += d1 * c.gz;
            h[k][2] += d3 * c.gx;
            h[k][3] += d3 * c.gz;
        }
    }
    let (p11, p13, p31, p33) = (&mut p11[..W], &mut p13[..W], &mut p31[..W], &mut p33[..W]);
    for k in 0..W {
        [p11[k], p13[k], p31[k], p33[k]] = piola(x, h[k]);
    }
}

/// Pass 2 and the update over the regular run [a, a + n): the
/// acceleration, then v += dt a and u_next = u + dt v; `r0` the initial
/// offsets of the sweep's stencil, in its order (in blocks, as
/// [`stress_run`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn accelerate_run(
    sw: &Sweep,
    r0: &[[f64; 2]],
    leap: Leap,
    u1: &[f64],
    u3: &[f64],
    p: Piola,
    a: usize,
    v1: &mut [f64],
    v3: &mut [f64],
    un1: &mut [f64],
    un3: &mut [f64],
) {
    for (k0, full) in blocks(v1.len()) {
        let out = [&mut v1[k0..], &mut v3[k0..], &mut un1[k0..], &mut un3[k0..]];
        if full {
            accelerate_block::<BLOCK>(sw, r0, leap, u1, u3, p, a + k0, out);
        } else {
            accelerate_block::<1>(sw, r0, leap, u1, u3, p, a + k0, out);
        }
    }
}

/// [`accelerate_run`] at the W particles from a.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn accelerate_block<const W: usize>(
    sw: &Sweep,
    r0: &[[f64; 2]],
    leap: Leap,
    u1: &[f64],
    u3: &[f64],
    p: Piola,
    a: usize,
    [v1, v3, un1, un3]: [&mut [f64]; 4],
) {
    let (mut a1, mut a3) = ([0.0; W], [0.0; W]);
    let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
    let pi = p.map(|q| &q[a..a + W]);
    for ((&off, c), &r) in sw.offsets.iter().zip(&sw.coef).zip(r0) {
        let lo = (a as isize + off) as usize;
        let (x1, x3) = (&u1[lo..lo + W], &u3[lo..lo + W]);
        let pj = p.map(|q| &q[lo..lo + W]);
        let kb = bond_factor(c, r);
        for k in 0..W {
            let (b1, b3) = pair_accel(
                kb,
                r,
                [x1[k] - c1[k], x3[k] - c3[k]],
                c,
                [pi[0][k], pi[1][k], pi[2][k], pi[3][k]],
                [pj[0][k], pj[1][k], pj[2][k], pj[3][k]],
            );
            a1[k] += b1;
            a3[k] += b3;
        }
    }
    let (v1, v3, un1, un3) = (&mut v1[..W], &mut v3[..W], &mut un1[..W], &mut un3[..W]);
    for k in 0..W {
        un1[k] = leap.advance(c1[k], &mut v1[k], a1[k]);
        un3[k] = leap.advance(c3[k], &mut v3[k], a3[k]);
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
        let (e11, e33) = green(gradient_at(x, nb, i, u1, u3));
        let wr = 0.5 * (x.r11 * e11 * e11 + 2.0 * x.r13 * e11 * e33 + x.r33 * e33 * e33);
        w += mass * (wb + wr);
    }
    w
}
