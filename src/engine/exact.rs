//! Formulation 2: the exact 2D orthotropic equations of motion
//!
//! ```text
//! rho u1_tt = C11 u1,11 + C55 u1,33 + (C13 + C55) u3,13
//! rho u3_tt = C55 u3,11 + C33 u3,33 + (C13 + C55) u1,13
//! ```
//!
//! with MPS-style operators, as minus the gradient of a discrete quadratic
//! strain energy (so the stiffness is symmetric, energy is conserved by the
//! symplectic Euler / leapfrog scheme and traction-free surfaces are the
//! natural boundary condition). The stiffness C is split in two parts:
//!
//! 1. **Bonds** (a central-force network on the MPS neighbour lists): bond
//!    i-j of initial direction n and length r carries the energy
//!    `1/2 kappa_ij (n . (u_j - u_i))^2`, `kappa_ij = beta_c w(r)` with the MPS
//!    weight w and one factor beta_c per bond class (along x1, along x3,
//!    off-axis). The lattice moment conditions
//!    `A_abcd = 1 / (2 l0^2) sum_j kappa_j r_a r_b r_c r_d / r^2` fix the
//!    factors: off-axis bonds give A_1313 = A_1133 = C55 (all the shear),
//!    the axis bonds the rest of A_1111 and A_3333 the split leaves them. The
//!    network depends on the strain only (n . (u_j - u_i) vanishes for a
//!    rigid rotation) and has no zero-energy mode but the rigid motions
//!    (nearest plus diagonal bonds brace the square lattice): it controls the
//!    checkerboard modes of part 2 with physical stiffness, no tuning
//!    parameter.
//! 2. **Remainder** (the paper's two-pass structure, with the strains e11 and
//!    e33 only): `W_r = sum_i l0^2 / 2 (Cr11 e11^2 + 2 Cr13 e11 e33 + Cr33 e33^2)`
//!    with `e_i = sum_j (u_j - u_i) g_ij`, `g_ij = B_i^-1 w r_ij / r^2` the
//!    MPS gradient of eq. (1) corrected by the moment matrix
//!    `B_i = sum_j w r r^T / r^2` (exact on linear fields at surfaces and
//!    crack faces too; on the full lattice B = n0 / 2 I and g is eq. (1)).
//!    Its force is the exact transpose: `rho a1_i = s1_i sum_j g_ij,1 -
//!    sum_j s1_j g_ji,1` with s1 = Cr11 e11 + Cr13 e33 (the plus-sign
//!    divergence of eq. (2) in the interior, where g_ji = -g_ij).
//!    `Cr13 = C13 - C55` (what the bonds cannot carry: a central network
//!    obeys the Cauchy relation A_1133 = A_1313), `Cr11 = t P1`,
//!    `Cr33 = t P3` with P1 = C11 - (the off-axis bonds' A_1111), P3 likewise,
//!    and t just above `tau = |C13 - C55| / sqrt(P1 P3)` (t = min(sqrt 2 tau,
//!    (1 + tau) / 2)) so the remainder is positive definite and as small as
//!    possible: the compact bonds carry most of the stiffness (their
//!    dispersion is that of a Laplacian, the two-pass operator's is worse).
//!
//! Interior sum (both parts exact on quadratic fields):
//! bonds `a1 = (C55 + X1) u1,11 + C55 u1,33 + 2 C55 u3,13`, remainder
//! `a1 = Cr11 u1,11 + (C13 - C55) u3,13`, total the exact equation
//! (C11 = Cr11 + C55 + X1). The split needs P1 > 0, P3 > 0, tau < 1 and a
//! radius reaching the diagonal neighbours; [`Split::new`] says why not
//! otherwise.
//!
//! Cut bonds (the crack) are simply absent from the neighbour lists: both
//! parts then see free crack faces; the contact of eq. (9) is added by the
//! solver as for formulation 1.

use super::kernel::{lattice_offsets, weight};
use super::leap::Leap;
use super::operators::Neighbours;

/// The split of the stiffness into bonds and remainder (all in Pa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    /// Bond factor of the bonds along x1: kappa = beta1 w(r).
    pub beta1: f64,
    /// Bond factor of the bonds along x3.
    pub beta3: f64,
    /// Bond factor of the off-axis bonds.
    pub beta_off: f64,
    /// Remainder stiffness Cr11, Cr13, Cr33.
    pub cr11: f64,
    pub cr13: f64,
    pub cr33: f64,
    /// The bonds' A_1111 and A_3333 (C55 + X1, C55 + X3 on the
    /// twelve-neighbour lattice).
    pub bond11: f64,
    pub bond33: f64,
}

impl Split {
    /// The split for material (C11, C13, C33, C55) [Pa] and radius r_e / l0,
    /// or the reason there is none.
    pub fn new(c11: f64, c13: f64, c33: f64, c55: f64, radius: f64) -> Result<Split, String> {
        // Lattice sums (l0 = 1) of w r_a r_b r_c r_d / r^2 / 2 per class.
        let (mut s13, mut s11o, mut s33o, mut s11a, mut s33a) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(dx, dz) in &lattice_offsets(radius) {
            let (x, z) = (dx as f64, dz as f64);
            let r2 = x * x + z * z;
            let w = weight(r2.sqrt(), radius);
            if dx != 0 && dz != 0 {
                s13 += 0.5 * w * x * x * z * z / r2;
                s11o += 0.5 * w * x.powi(4) / r2;
                s33o += 0.5 * w * z.powi(4) / r2;
            } else if dz == 0 {
                s11a += 0.5 * w * x * x;
            } else {
                s33a += 0.5 * w * z * z;
            }
        }
        if s13 <= 0.0 {
            return Err(format!(
                "mesh.radius = {radius} reaches no diagonal neighbour (need > sqrt 2): the bonds cannot carry shear"
            ));
        }
        if c55 <= 0.0 {
            return Err(format!("C55 = {c55} Pa: must be > 0"));
        }
        let beta_off = c55 / s13;
        let p1 = c11 - beta_off * s11o;
        let p3 = c33 - beta_off * s33o;
        let delta = c13 - c55;
        if p1 <= 0.0 || p3 <= 0.0 {
            return Err(format!(
                "the shear bonds alone give A_1111 = {:.4e} Pa, A_3333 = {:.4e} Pa, not below C11 = {c11:.4e}, C33 = {c33:.4e} Pa",
                beta_off * s11o,
                beta_off * s33o
            ));
        }
        let tau = delta.abs() / (p1 * p3).sqrt();
        if tau >= 1.0 {
            return Err(format!(
                "|C13 - C55| = {:.4e} Pa must be below sqrt(P1 P3) = {:.4e} Pa (P1 = C11 - {:.4e}, P3 = C33 - {:.4e}): the split into a central bond network and a remainder is not positive",
                delta.abs(),
                (p1 * p3).sqrt(),
                beta_off * s11o,
                beta_off * s33o
            ));
        }
        let t = if tau == 0.0 {
            0.0
        } else {
            (std::f64::consts::SQRT_2 * tau).min((1.0 + tau) / 2.0)
        };
        Ok(Split {
            beta1: (1.0 - t) * p1 / s11a,
            beta3: (1.0 - t) * p3 / s33a,
            beta_off,
            cr11: t * p1,
            cr13: delta,
            cr33: t * p3,
            bond11: c11 - t * p1,
            bond33: c33 - t * p3,
        })
    }

    /// Bond stiffness kappa [Pa] of a lattice offset (dx, dz) (in l0).
    pub fn kappa(&self, dx: i32, dz: i32, radius: f64) -> f64 {
        let w = weight(((dx * dx + dz * dz) as f64).sqrt(), radius);
        let beta = if dx != 0 && dz != 0 {
            self.beta_off
        } else if dz == 0 {
            self.beta1
        } else {
            self.beta3
        };
        beta * w
    }
}

/// The coefficients of one directed interaction i -> j.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExactPair {
    /// Bond matrix kappa n n^T / m [1/s^2] (k11, k13, k33).
    pub k11: f64,
    pub k13: f64,
    pub k33: f64,
    /// Corrected gradient weight g_ij [1/m].
    pub gx: f64,
    pub gz: f64,
    /// The reverse interaction's weight g_ji [1/m].
    pub hx: f64,
    pub hz: f64,
}

/// The operator of formulation 2 on fixed neighbour lists (divided by rho).
#[derive(Debug, Clone)]
pub struct ExactOperator {
    pub split: Split,
    /// Remainder stiffness / rho [m^2/s^2].
    pub r11: f64,
    pub r13: f64,
    pub r33: f64,
    /// Per directed interaction, in the order of the neighbour lists.
    pub pairs: Vec<ExactPair>,
    /// The fixed-stencil sweep of the regular particles, if the lattice has
    /// them.
    pub sweep: Option<Sweep>,
    radius: f64,
    l0: f64,
    density: f64,
}

impl ExactOperator {
    /// The operator on neighbour lists `nb` with initial offsets `r0` [m]
    /// per directed interaction (symmetric lists: j in N(i) iff i in N(j)).
    pub fn new(
        nb: &Neighbours,
        r0: &[[f64; 2]],
        material: [f64; 5],
        radius: f64,
        l0: f64,
        nx: usize,
    ) -> Result<Self, String> {
        let [rho, c11, c13, c33, c55] = material;
        let split = Split::new(c11, c13, c33, c55, radius)?;
        let n = nb.len();
        let m = rho * l0 * l0;
        let re = radius * l0;
        // Inverse moment matrices B_i^-1.
        let mut binv = vec![[0.0; 3]; n];
        for (i, bi) in binv.iter_mut().enumerate() {
            let (s, e) = (nb.start[i] as usize, nb.start[i + 1] as usize);
            let (mut b11, mut b13, mut b33) = (0.0, 0.0, 0.0);
            for r in &r0[s..e] {
                let d2 = r[0] * r[0] + r[1] * r[1];
                let w = weight(d2.sqrt(), re);
                b11 += w * r[0] * r[0] / d2;
                b13 += w * r[0] * r[1] / d2;
                b33 += w * r[1] * r[1] / d2;
            }
            let det = b11 * b33 - b13 * b13;
            // A particle with collinear (or no) neighbours has no gradient:
            // its remainder strain is taken as zero (the bonds still act).
            *bi = if det > 1e-12 * (b11 + b33).powi(2) && det > 0.0 {
                [b33 / det, -b13 / det, b11 / det]
            } else {
                [0.0; 3]
            };
        }
        let grad = |bi: [f64; 3], r: [f64; 2]| {
            let d2 = r[0] * r[0] + r[1] * r[1];
            let w = weight(d2.sqrt(), re) / d2;
            [
                w * (bi[0] * r[0] + bi[1] * r[1]),
                w * (bi[1] * r[0] + bi[2] * r[1]),
            ]
        };
        let mut pairs = Vec::with_capacity(nb.index.len());
        for i in 0..n {
            let s = nb.start[i] as usize;
            for (k, &j) in nb.of(i).iter().enumerate() {
                let r = r0[s + k];
                let d = (r[0] * r[0] + r[1] * r[1]).sqrt();
                let (dx, dz) = ((r[0] / l0).round() as i32, (r[1] / l0).round() as i32);
                let kap = split.kappa(dx, dz, radius) / m;
                let (n1, n3) = (r[0] / d, r[1] / d);
                let g = grad(binv[i], r);
                let h = grad(binv[j as usize], [-r[0], -r[1]]);
                pairs.push(ExactPair {
                    k11: kap * n1 * n1,
                    k13: kap * n1 * n3,
                    k33: kap * n3 * n3,
                    gx: g[0],
                    gz: g[1],
                    hx: h[0],
                    hz: h[1],
                });
            }
        }
        let sweep = Sweep::new(nb, &pairs, nx);
        Ok(ExactOperator {
            split,
            r11: split.cr11 / rho,
            r13: split.cr13 / rho,
            r33: split.cr33 / rho,
            pairs,
            sweep,
            radius,
            l0,
            density: rho,
        })
    }

    /// Pass 1 over the regular run [a, a + n) of the sweep: the remainder
    /// stresses / rho into `s1`, `s3` (slices of the run's length).
    ///
    /// The run goes in blocks of [`BLOCK`] particles whose sums stay in
    /// registers over the bonds (each particle's sum in bond order, as
    /// before: the same bits).
    #[inline(always)]
    pub fn stress_run(
        &self,
        sw: &Sweep,
        u1: &[f64],
        u3: &[f64],
        a: usize,
        s1: &mut [f64],
        s3: &mut [f64],
    ) {
        for (k0, full) in blocks(s1.len()) {
            let (o1, o3) = (&mut s1[k0..], &mut s3[k0..]);
            if full {
                self.stress_block::<BLOCK>(sw, u1, u3, a + k0, o1, o3);
            } else {
                self.stress_block::<1>(sw, u1, u3, a + k0, o1, o3);
            }
        }
    }

    /// [`ExactOperator::stress_run`] at the W particles from a.
    #[inline(always)]
    fn stress_block<const W: usize>(
        &self,
        sw: &Sweep,
        u1: &[f64],
        u3: &[f64],
        a: usize,
        s1: &mut [f64],
        s3: &mut [f64],
    ) {
        let (mut e11, mut e33) = ([0.0; W], [0.0; W]);
        let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
        for (&off, c) in sw.offsets.iter().zip(&sw.coef) {
            if c.gx == 0.0 && c.gz == 0.0 {
                continue;
            }
            let lo = (a as isize + off) as usize;
            let (x1, x3) = (&u1[lo..lo + W], &u3[lo..lo + W]);
            for k in 0..W {
                e11[k] += c.gx * (x1[k] - c1[k]);
                e33[k] += c.gz * (x3[k] - c3[k]);
            }
        }
        let (s1, s3) = (&mut s1[..W], &mut s3[..W]);
        for k in 0..W {
            s1[k] = self.r11 * e11[k] + self.r13 * e33[k];
            s3[k] = self.r13 * e11[k] + self.r33 * e33[k];
        }
    }

    /// Pass 2 and the update over the regular run [a, a + n): the
    /// acceleration, then v += dt a and u_next = u + dt v (in blocks, as
    /// [`ExactOperator::stress_run`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn accelerate_run(
        &self,
        sw: &Sweep,
        leap: Leap,
        u1: &[f64],
        u3: &[f64],
        s1: &[f64],
        s3: &[f64],
        a: usize,
        v1: &mut [f64],
        v3: &mut [f64],
        un1: &mut [f64],
        un3: &mut [f64],
    ) {
        for (k0, full) in blocks(v1.len()) {
            let out = [&mut v1[k0..], &mut v3[k0..], &mut un1[k0..], &mut un3[k0..]];
            if full {
                self.accelerate_block::<BLOCK>(sw, leap, u1, u3, s1, s3, a + k0, out);
            } else {
                self.accelerate_block::<1>(sw, leap, u1, u3, s1, s3, a + k0, out);
            }
        }
    }

    /// [`ExactOperator::accelerate_run`] at the W particles from a.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn accelerate_block<const W: usize>(
        &self,
        sw: &Sweep,
        leap: Leap,
        u1: &[f64],
        u3: &[f64],
        s1: &[f64],
        s3: &[f64],
        a: usize,
        [v1, v3, un1, un3]: [&mut [f64]; 4],
    ) {
        let (mut a1, mut a3) = ([0.0; W], [0.0; W]);
        let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
        let (p1, p3) = (&s1[a..a + W], &s3[a..a + W]);
        for (&off, c) in sw.offsets.iter().zip(&sw.coef) {
            let lo = (a as isize + off) as usize;
            let (x1, x3) = (&u1[lo..lo + W], &u3[lo..lo + W]);
            let (q1, q3) = (&s1[lo..lo + W], &s3[lo..lo + W]);
            for k in 0..W {
                let (d1, d3) = (x1[k] - c1[k], x3[k] - c3[k]);
                a1[k] += c.k11 * d1 + c.k13 * d3 + (p1[k] * c.gx - q1[k] * c.hx);
                a3[k] += c.k13 * d1 + c.k33 * d3 + (p3[k] * c.gz - q3[k] * c.hz);
            }
        }
        let (v1, v3, un1, un3) = (&mut v1[..W], &mut v3[..W], &mut un1[..W], &mut un3[..W]);
        for k in 0..W {
            un1[k] = leap.advance(c1[k], &mut v1[k], a1[k]);
            un3[k] = leap.advance(c3[k], &mut v3[k], a3[k]);
        }
    }

    /// Pass 1 at particle i: the remainder stresses / rho (s1, s3).
    #[inline]
    pub fn stress_at(&self, nb: &Neighbours, i: usize, u1: &[f64], u3: &[f64]) -> (f64, f64) {
        let (s, e) = (nb.start[i] as usize, nb.start[i + 1] as usize);
        let (ui1, ui3) = (u1[i], u3[i]);
        let (mut e11, mut e33) = (0.0, 0.0);
        for (&j, c) in nb.index[s..e].iter().zip(&self.pairs[s..e]) {
            let j = j as usize;
            e11 += (u1[j] - ui1) * c.gx;
            e33 += (u3[j] - ui3) * c.gz;
        }
        (
            self.r11 * e11 + self.r13 * e33,
            self.r13 * e11 + self.r33 * e33,
        )
    }

    /// Pass 2 at particle i: the acceleration (a1, a3).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn accel_at(
        &self,
        nb: &Neighbours,
        i: usize,
        u1: &[f64],
        u3: &[f64],
        s1: &[f64],
        s3: &[f64],
    ) -> (f64, f64) {
        let (s, e) = (nb.start[i] as usize, nb.start[i + 1] as usize);
        let (ui1, ui3, si1, si3) = (u1[i], u3[i], s1[i], s3[i]);
        let (mut a1, mut a3) = (0.0, 0.0);
        for (&j, c) in nb.index[s..e].iter().zip(&self.pairs[s..e]) {
            let j = j as usize;
            let (d1, d3) = (u1[j] - ui1, u3[j] - ui3);
            a1 += c.k11 * d1 + c.k13 * d3 + (si1 * c.gx - s1[j] * c.hx);
            a3 += c.k13 * d1 + c.k33 * d3 + (si3 * c.gz - s3[j] * c.hz);
        }
        (a1, a3)
    }

    /// a = (the exact equations) / rho for the field (u1, u3) by the
    /// interaction lists; s1, s3 scratch of the particle count.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &self,
        nb: &Neighbours,
        u1: &[f64],
        u3: &[f64],
        s1: &mut [f64],
        s3: &mut [f64],
        a1: &mut [f64],
        a3: &mut [f64],
    ) {
        let n = nb.len();
        for i in 0..n {
            (s1[i], s3[i]) = self.stress_at(nb, i, u1, u3);
        }
        for i in 0..n {
            (a1[i], a3[i]) = self.accel_at(nb, i, u1, u3, s1, s3);
        }
    }

    /// The symbol D(k) (per rho, [1/s^2]) of the operator on the infinite
    /// lattice for a mode exp(i k.x), k in units of 1/l0: a = -D(k) u_hat.
    /// Bonds: sum kappa/m n n^T (1 - cos k.r); remainder: g_a =
    /// 2/n0 sum w r_a sin(k.r) / r^2 / l0 and [[r11 g1^2, r13 g1 g3],
    /// [r13 g1 g3, r33 g3^2]].
    pub fn symbol(&self, kx: f64, kz: f64) -> [f64; 3] {
        let radius = self.radius;
        let l0 = self.l0;
        let m = self.density * l0 * l0;
        let offs = lattice_offsets(radius);
        let n0: f64 = offs
            .iter()
            .map(|&(dx, dz)| weight(((dx * dx + dz * dz) as f64).sqrt(), radius))
            .sum();
        let (mut d11, mut d13, mut d33, mut g1, mut g3) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(dx, dz) in &offs {
            let (x, z) = (dx as f64, dz as f64);
            let r2 = x * x + z * z;
            let w = weight(r2.sqrt(), radius);
            let ph = kx * x + kz * z;
            let kap = self.split.kappa(dx, dz, radius) / m * (1.0 - ph.cos()) / r2;
            d11 += kap * x * x;
            d13 += kap * x * z;
            d33 += kap * z * z;
            g1 += 2.0 / n0 * w * x * ph.sin() / r2 / l0;
            g3 += 2.0 / n0 * w * z * ph.sin() / r2 / l0;
        }
        [
            d11 + self.r11 * g1 * g1,
            d13 + self.r13 * g1 * g3,
            d33 + self.r33 * g3 * g3,
        ]
    }

    /// The largest eigenvalue of [`ExactOperator::symbol`] over the
    /// Brillouin zone (a 96 x 96 grid over the half zone kx in [0, pi],
    /// kz in [-pi, pi], refined around the maximum) [1/s^2].
    pub fn symbol_max(&self) -> f64 {
        symbol_max(|kx, kz| self.symbol(kx, kz))
    }
}

/// The largest eigenvalue of a symbol [D11, D13, D33](k) over the
/// Brillouin zone (a 96 x 96 grid over the half zone kx in [0, pi],
/// kz in [-pi, pi], refined around the maximum).
pub fn symbol_max(symbol: impl Fn(f64, f64) -> [f64; 3]) -> f64 {
    let pi = std::f64::consts::PI;
    let top = |k: (f64, f64)| {
        let [a, b, d] = symbol(k.0, k.1);
        (a + d) / 2.0 + (((a - d) / 2.0).powi(2) + b * b).sqrt()
    };
    let (mut best, mut at) = (0.0, (0.0, 0.0));
    let n = 96;
    for i in 0..=n {
        for j in 0..=2 * n {
            let k = (pi * i as f64 / n as f64, pi * (j as f64 / n as f64 - 1.0));
            let v = top(k);
            if v > best {
                best = v;
                at = k;
            }
        }
    }
    let mut h = pi / n as f64;
    for _ in 0..40 {
        let mut moved = false;
        for (dx, dz) in [(h, 0.0), (-h, 0.0), (0.0, h), (0.0, -h)] {
            let k = ((at.0 + dx).clamp(0.0, pi), (at.1 + dz).clamp(-pi, pi));
            let v = top(k);
            if v > best {
                best = v;
                at = k;
                moved = true;
            }
        }
        if !moved {
            h /= 2.0;
        }
    }
    best
}

/// Particles of a regular run whose sums the sweeps of formulation 2
/// ([`ExactOperator::stress_run`], [`ExactOperator::accelerate_run`] and
/// the hyperelastic ones) keep in registers.
pub(crate) const BLOCK: usize = 16;

/// The blocks of a run of n particles: (start, true) for each full block
/// of [`BLOCK`], then (start, false) for each particle left over.
#[inline(always)]
pub(crate) fn blocks(n: usize) -> impl Iterator<Item = (usize, bool)> {
    let full = n / BLOCK * BLOCK;
    (0..full)
        .step_by(BLOCK)
        .map(|k| (k, true))
        .chain((full..n).map(|k| (k, false)))
}

/// The particles that share one stencil: a full neighbour list at fixed
/// index offsets whose neighbours all have full lists too (so the reverse
/// gradient weights are the interior ones), in runs within rows.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Index offsets of the neighbours, in list order.
    pub offsets: Vec<isize>,
    /// The shared coefficients, in list order.
    pub coef: Vec<ExactPair>,
    /// Runs [start, end) of consecutive particles, regular or not.
    pub runs: Vec<(usize, usize, bool)>,
    /// The particles outside the regular runs.
    pub irregular: Vec<u32>,
}

impl Sweep {
    /// The runs inside the particle range [b0, b1) (a band: runs never
    /// straddle its row-aligned boundaries).
    pub fn runs_in(&self, b0: usize, b1: usize) -> &[(usize, usize, bool)] {
        let first = self.runs.partition_point(|r| r.1 <= b0);
        let last = self.runs.partition_point(|r| r.0 < b1);
        &self.runs[first..last.max(first)]
    }

    /// The particles off the regular runs inside [b0, b1).
    pub fn irregular_in(&self, b0: usize, b1: usize) -> &[u32] {
        let lo = self.irregular.partition_point(|&i| (i as usize) < b0);
        let hi = self.irregular.partition_point(|&i| (i as usize) < b1);
        &self.irregular[lo..hi]
    }

    /// The sweep of a lattice with rows of `nx` particles, if any particle
    /// qualifies.
    pub fn new(nb: &Neighbours, pairs: &[ExactPair], nx: usize) -> Option<Sweep> {
        let n = nb.len();
        let full = (0..n).map(|i| nb.of(i).len()).max()?;
        let offsets_of = |i: usize| -> Vec<isize> {
            nb.of(i).iter().map(|&j| j as isize - i as isize).collect()
        };
        // The reference offsets: those of the particle with the most
        // neighbours nearest the middle of the body.
        let centre = (0..n)
            .filter(|&i| nb.of(i).len() == full)
            .min_by_key(|&i| {
                let (x, z) = ((i % nx) as isize, (i / nx) as isize);
                let (cx, cz) = ((nx / 2) as isize, (n / nx / 2) as isize);
                (x - cx).abs() + (z - cz).abs()
            })?;
        let offsets = offsets_of(centre);
        let s = nb.start[centre] as usize;
        let coef = pairs[s..s + full].to_vec();
        let regular = |i: usize| {
            nb.of(i).len() == full
                && nb
                    .of(i)
                    .iter()
                    .zip(&offsets)
                    .all(|(&j, &o)| j as isize == i as isize + o)
                && nb.of(i).iter().all(|&j| nb.of(j as usize).len() == full)
        };
        let mut runs: Vec<(usize, usize, bool)> = Vec::new();
        let mut irregular = Vec::new();
        for i in 0..n {
            let r = regular(i);
            if !r {
                irregular.push(i as u32);
            }
            match runs.last_mut() {
                Some(last) if last.2 == r && i % nx > 0 => last.1 = i + 1,
                _ => runs.push((i, i + 1, r)),
            }
        }
        // Every regular particle must carry the reference coefficients (the
        // lattice is uniform; a guard against a future irregular layout).
        for &(a, b, r) in &runs {
            if r {
                for i in a..b {
                    let s = nb.start[i] as usize;
                    if pairs[s..s + full] != coef[..] {
                        return None;
                    }
                }
            }
        }
        Some(Sweep {
            offsets,
            coef,
            runs,
            irregular,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_material_splits_with_all_shear_in_the_bonds() {
        let s = Split::new(125.5e9, 8.0e9, 15.1e9, 6.5e9, 2.1).unwrap();
        assert!((s.cr13 - 1.5e9).abs() < 1.0);
        assert!(s.cr11 > 0.0 && s.cr33 > 0.0 && s.cr11 * s.cr33 > s.cr13 * s.cr13);
        // Twelve neighbours: the diagonals carry C55 in A_1111 too.
        assert!((s.bond11 + s.cr11 - 125.5e9).abs() < 1.0);
        // Off-axis bonds: kappa_d = C55 exactly on the 12-neighbour lattice.
        assert!((s.kappa(1, 1, 2.1) - 6.5e9).abs() < 1e-3);
        // An isotropic material with C13 = C55 needs no remainder.
        let iso = Split::new(3.0, 1.0, 3.0, 1.0, 2.1).unwrap();
        assert_eq!((iso.cr11, iso.cr13, iso.cr33), (0.0, 0.0, 0.0));
        assert!(Split::new(3.0, 1.0, 3.0, 1.0, 1.2).is_err());
        assert!(Split::new(1.0, 0.0, 3.0, 2.0, 2.1).is_err());
    }
}
