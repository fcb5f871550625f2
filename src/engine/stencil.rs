//! The linearised operator of eq. (6) as a fixed stencil.
//!
//! In the linearised form every interior particle of the regular lattice
//! (all twelve neighbours of r_e = 2.1 l0 present, no interaction cut by the
//! crack) has the same coefficients, so passes 1 and 2 are branch-free
//! sweeps over runs of such particles. With the symmetric lattice the sums
//! of eq. (1)-(3) pair up: for the gradient and divergence weights
//! `c_k = d/n0 w_k x_k / r_k^2` of opposite neighbours are opposite, so the
//! centre value drops out and
//!
//! ```text
//! e11 = c1 (u[+1] - u[-1]) + c2 (u[+2] - u[-2]) + cd (u[+1+nx] + u[+1-nx] - u[-1+nx] - u[-1-nx])
//! ```
//!
//! (and the same along x3 with the row stride), and the Laplacian is
//! `l1 (sum of the 4 nearest - 4 u) + ld (4 diagonal - 4 u) + l2 (4 second-nearest - 4 u)`.
//! Particles near surfaces and the crack keep their own per-interaction
//! coefficients (the compressed neighbour lists). Both give eq. (1)-(3) to
//! round-off; a test checks it.

use super::kernel::{lattice_offsets, weight};
use super::leap::Leap;
use super::operators::DIM;

/// The coefficients shared by every regular particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stencil {
    /// Row stride (particles per row).
    pub nx: usize,
    /// Gradient / divergence weights of the nearest, second-nearest and
    /// diagonal neighbours [1/m].
    pub c1: f64,
    pub c2: f64,
    pub cd: f64,
    /// Laplacian weights of the nearest, diagonal and second-nearest
    /// neighbours [1/m^2].
    pub l1: f64,
    pub ld: f64,
    pub l2: f64,
}

impl Stencil {
    /// The stencil for spacing l0 and radius r_e / l0, if the radius gives
    /// exactly the twelve-neighbour set the sweeps are written for.
    pub fn new(radius: f64, l0: f64, n0: f64, nx: usize) -> Option<Stencil> {
        let offs = lattice_offsets(radius);
        let twelve = offs.len() == 12 && offs.iter().all(|&(dx, dz)| dx * dx + dz * dz <= 4);
        if !twelve || radius <= 2.0 || radius > 5f64.sqrt() {
            return None;
        }
        let re = radius * l0;
        let g = |r: f64| DIM / n0 * weight(r, re);
        Some(Stencil {
            nx,
            c1: g(l0) * l0 / (l0 * l0),
            c2: g(2.0 * l0) * (2.0 * l0) / (4.0 * l0 * l0),
            cd: g(2f64.sqrt() * l0) * l0 / (2.0 * l0 * l0),
            l1: 2.0 * DIM / n0 * weight(l0, re) / (l0 * l0),
            ld: 2.0 * DIM / n0 * weight(2f64.sqrt() * l0, re) / (2.0 * l0 * l0),
            l2: 2.0 * DIM / n0 * weight(2.0 * l0, re) / (4.0 * l0 * l0),
        })
    }

    /// The offsets (dx, dz) of the twelve neighbours in the order of
    /// [`lattice_offsets`] (what a regular particle's neighbour list holds).
    pub fn offsets(&self) -> Vec<isize> {
        lattice_offsets(2.1)
            .iter()
            .map(|&(dx, dz)| dz as isize * self.nx as isize + dx as isize)
            .collect()
    }
}

/// Material constants of eq. (6) divided by rho.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moduli {
    /// (C11 - 2 C55) / rho
    pub a11: f64,
    /// C13 / rho
    pub b13: f64,
    /// (C33 - 2 C55) / rho
    pub a33: f64,
    /// 2 C55 / rho
    pub g55: f64,
}

/// A floating-point type the stencil kernels and the state run in: f64,
/// or f32 (`solver.singlePrecision`).
pub trait Real:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::AddAssign
    + Send
    + Sync
    + Default
    + std::fmt::Debug
    + 'static
{
    /// x rounded to this type.
    fn of(x: f64) -> Self;
    /// The value in f64 (exact).
    fn wide(self) -> f64;
    /// The bit pattern (zero exactly for +0).
    fn bits(self) -> u64;
    /// The flush floor of this precision ([`crate::engine::leap`]).
    const FLOOR: Self;
    /// +0 if |self| < floor, else self (a compare and a select).
    fn flushed(self, floor: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn of(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self
    }
    #[inline(always)]
    fn bits(self) -> u64 {
        self.to_bits()
    }
    /// 2^-960 = 1.0e-289.
    const FLOOR: f64 = f64::from_bits(63 << 52);
    #[inline(always)]
    fn flushed(self, floor: f64) -> f64 {
        if self.abs() < floor {
            0.0
        } else {
            self
        }
    }
}

impl Real for f32 {
    #[inline(always)]
    fn of(x: f64) -> f32 {
        x as f32
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn bits(self) -> u64 {
        self.to_bits() as u64
    }
    /// 2^-90 = 8.1e-28.
    const FLOOR: f32 = f32::from_bits(37 << 23);
    #[inline(always)]
    fn flushed(self, floor: f32) -> f32 {
        if self.abs() < floor {
            0.0
        } else {
            self
        }
    }
}

/// The coefficients of the linearised kernels ([`Stencil`], [`Moduli`])
/// in precision T.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients<T> {
    pub nx: usize,
    pub c1: T,
    pub c2: T,
    pub cd: T,
    pub l1: T,
    pub ld: T,
    pub l2: T,
    pub a11: T,
    pub b13: T,
    pub a33: T,
    pub g55: T,
}

impl<T: Real> Coefficients<T> {
    pub fn new(st: &Stencil, m: &Moduli) -> Self {
        Coefficients {
            nx: st.nx,
            c1: T::of(st.c1),
            c2: T::of(st.c2),
            cd: T::of(st.cd),
            l1: T::of(st.l1),
            ld: T::of(st.ld),
            l2: T::of(st.l2),
            a11: T::of(m.a11),
            b13: T::of(m.b13),
            a33: T::of(m.a33),
            g55: T::of(m.g55),
        }
    }
}

/// The `n` values of `f` starting at index `a + off`.
#[inline(always)]
fn shifted<T>(f: &[T], a: usize, n: usize, off: isize) -> &[T] {
    let lo = (a as isize + off) as usize;
    &f[lo..lo + n]
}

/// Rows of the ring buffer of the fused sweep (pass-1 rows kept in cache).
pub const RING: usize = 5;

/// Where pass 2 reads a pass-1 field: the full array, or the ring of the
/// fused sweep (row q of the lattice in ring row q mod [`RING`]).
#[derive(Debug, Clone, Copy)]
pub struct SRows<'a, T = f64> {
    pub data: &'a [T],
    pub nx: usize,
    pub ring: bool,
}

impl<'a, T: Copy> SRows<'a, T> {
    /// The whole field.
    pub fn full(data: &'a [T], nx: usize) -> Self {
        SRows {
            data,
            nx,
            ring: false,
        }
    }
    /// A ring of [`RING`] rows.
    pub fn ring(data: &'a [T], nx: usize) -> Self {
        SRows {
            data,
            nx,
            ring: true,
        }
    }
    /// The `n` values from particle `a` shifted by `dz` rows and `dx`
    /// columns (a run's neighbours, all inside the lattice).
    #[inline(always)]
    pub fn shifted(&self, a: usize, n: usize, dz: isize, dx: isize) -> &'a [T] {
        let nx = self.nx as isize;
        if self.ring {
            let row = (a / self.nx) as isize + dz;
            let col = (a % self.nx) as isize + dx;
            let lo = (row.rem_euclid(RING as isize) * nx + col) as usize;
            &self.data[lo..lo + n]
        } else {
            shifted(self.data, a, n, dz * nx + dx)
        }
    }
    /// The value at particle j (ring position `at` of j in the ring).
    #[inline(always)]
    pub fn get(&self, j: usize, at: usize) -> T {
        if self.ring {
            self.data[at]
        } else {
            self.data[j]
        }
    }
}

/// The difference formula shared by eq. (1)'s strains and eq. (2)'s
/// divergences on the stencil along one axis,
/// `c1 (f[+1] - f[-1]) + c2 (f[+2] - f[-2]) + cd ((f[+a] + f[+b]) - (f[-a] + f[-b]))`,
/// with +a, +b the diagonal neighbours on the + side, -a, -b on the - side.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn difference<T: Real>(
    st: &Coefficients<T>,
    p1: T,
    m1: T,
    p2: T,
    m2: T,
    pa: T,
    pb: T,
    ma: T,
    mb: T,
) -> T {
    st.c1 * (p1 - m1) + st.c2 * (p2 - m2) + st.cd * ((pa + pb) - (ma + mb))
}

/// The stencil's Laplacian (without 2 C55 / rho) at one particle: centre
/// c, the four nearest `n4`, the four diagonal `d4` and the four
/// second-nearest `s4` neighbours.
#[inline(always)]
fn laplacian<T: Real>(st: &Coefficients<T>, c: T, n4: [T; 4], d4: [T; 4], s4: [T; 4]) -> T {
    let c4 = T::of(4.0) * c;
    st.l1 * (((n4[0] + n4[1]) + (n4[2] + n4[3])) - c4)
        + st.ld * (((d4[0] + d4[1]) + (d4[2] + d4[3])) - c4)
        + st.l2 * (((s4[0] + s4[1]) + (s4[2] + s4[3])) - c4)
}

/// Indices into [`points`]: centre, nearest (E, W, N, S), diagonal (NE,
/// NW, SE, SW), second-nearest (E, W, N, S); N is +x3 (the next row).
const C: usize = 0;
const E1: usize = 1;
const W1: usize = 2;
const N1: usize = 3;
const S1: usize = 4;
const NE: usize = 5;
const NW: usize = 6;
const SE: usize = 7;
const SW: usize = 8;
const E2: usize = 9;
const W2: usize = 10;
const N2: usize = 11;
const S2: usize = 12;

/// The thirteen points of the stencil (in the order of the indices above)
/// around the run of `n` particles from `a` in f.
#[inline(always)]
fn points<T>(f: &[T], a: usize, n: usize, nx: usize) -> [&[T]; 13] {
    let nx = nx as isize;
    let sl = |off| shifted(f, a, n, off);
    [
        sl(0),
        sl(1),
        sl(-1),
        sl(nx),
        sl(-nx),
        sl(nx + 1),
        sl(nx - 1),
        sl(1 - nx),
        sl(-1 - nx),
        sl(2),
        sl(-2),
        sl(2 * nx),
        sl(-2 * nx),
    ]
}

/// eq. (1)'s strains e11, e33 at run position k from the points of u1
/// (`x`) and u3 (`z`).
#[inline(always)]
fn strains<T: Real>(st: &Coefficients<T>, x: &[&[T]; 13], z: &[&[T]; 13], k: usize) -> (T, T) {
    let e11 = difference(
        st, x[E1][k], x[W1][k], x[E2][k], x[W2][k], x[NE][k], x[SE][k], x[NW][k], x[SW][k],
    );
    let e33 = difference(
        st, z[N1][k], z[S1][k], z[N2][k], z[S2][k], z[NE][k], z[NW][k], z[SE][k], z[SW][k],
    );
    (e11, e33)
}

/// The Laplacian at run position k from the points of f.
#[inline(always)]
fn laplacian_at<T: Real>(st: &Coefficients<T>, f: &[&[T]; 13], k: usize) -> T {
    laplacian(
        st,
        f[C][k],
        [f[E1][k], f[W1][k], f[N1][k], f[S1][k]],
        [f[NE][k], f[NW][k], f[SE][k], f[SW][k]],
        [f[E2][k], f[W2][k], f[N2][k], f[S2][k]],
    )
}

/// Pass 1 over the regular run of particles [a, b): the strains by eq. (1)
/// and the divergence arguments s1 = (C11 - 2 C55) e11 + C13 e33,
/// s3 = C13 e11 + (C33 - 2 C55) e33 (per rho), written to `s1`, `s3`
/// (slices of the run's length).
#[inline(always)]
pub fn strain_run(
    st: &Stencil,
    m: &Moduli,
    u1: &[f64],
    u3: &[f64],
    a: usize,
    s1: &mut [f64],
    s3: &mut [f64],
) {
    strain_run_with(&Coefficients::new(st, m), u1, u3, a, s1, s3);
}

/// [`strain_run`] with the coefficients in precision T.
#[inline(always)]
pub fn strain_run_with<T: Real>(
    k: &Coefficients<T>,
    u1: &[T],
    u3: &[T],
    a: usize,
    s1: &mut [T],
    s3: &mut [T],
) {
    let n = s1.len();
    let s3 = &mut s3[..n];
    let (x, z) = (points(u1, a, n, k.nx), points(u3, a, n, k.nx));
    for i in 0..n {
        let (e11, e33) = strains(k, &x, &z, i);
        s1[i] = k.a11 * e11 + k.b13 * e33;
        s3[i] = k.b13 * e11 + k.a33 * e33;
    }
}

/// [`strain_run`] and the stencil's Laplacians of u1 and u3 (without the
/// factor 2 C55 / rho) into `l1`, `l3`, in one loop, in precision T: the
/// Laplacian's thirteen points include the strains' eight, so the fused
/// sweep loads u once for both ([`accelerate_laplacian_run`] then reads
/// l1, l3). (The outputs are separate parameters: `&mut` slices packed in
/// an array lose the no-alias guarantee that lets the loop vectorise
/// without checks, measured 10 % slower.)
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn strain_laplacian_run<T: Real>(
    k: &Coefficients<T>,
    u1: &[T],
    u3: &[T],
    a: usize,
    s1: &mut [T],
    s3: &mut [T],
    l1: &mut [T],
    l3: &mut [T],
) {
    let n = s1.len();
    let (s3, l1, l3) = (&mut s3[..n], &mut l1[..n], &mut l3[..n]);
    let (x, z) = (points(u1, a, n, k.nx), points(u3, a, n, k.nx));
    for i in 0..n {
        let (e11, e33) = strains(k, &x, &z, i);
        s1[i] = k.a11 * e11 + k.b13 * e33;
        s3[i] = k.b13 * e11 + k.a33 * e33;
        l1[i] = laplacian_at(k, &x, i);
        l3[i] = laplacian_at(k, &z, i);
    }
}

/// The stencil's Laplacian (without the factor 2 C55 / rho) of f over the
/// run [a, a + out.len()) into `out`.
#[inline(always)]
fn laplacian_run(k: &Coefficients<f64>, f: &[f64], a: usize, out: &mut [f64]) {
    let n = out.len();
    let p = points(f, a, n, k.nx);
    for (i, o) in out.iter_mut().enumerate() {
        *o = laplacian_at(k, &p, i);
    }
}

/// Pass 2 and the update over the regular run [a, b): the acceleration by
/// eq. (2)-(3), then eq. (7) v += dt a and eq. (8) u_next = u + dt v.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn accelerate_run(
    st: &Stencil,
    m: &Moduli,
    leap: Leap,
    s1: SRows,
    s3: SRows,
    u1: &[f64],
    u3: &[f64],
    a: usize,
    v1: &mut [f64],
    v3: &mut [f64],
    un1: &mut [f64],
    un3: &mut [f64],
) {
    let k = Coefficients::new(st, m);
    let n = v1.len();
    // The Laplacians go through the output slices first (no allocation).
    laplacian_run(&k, u1, a, &mut un1[..n]);
    laplacian_run(&k, u3, a, &mut un3[..n]);
    accelerate_laplacian_run(&k, leap, s1, s3, u1, u3, a, v1, v3, un1, un3);
}

/// [`accelerate_run`] with the Laplacians of u1, u3 already in `un1`,
/// `un3` (from [`strain_laplacian_run`]): they are read, then overwritten
/// by the next displacements; in precision T (separate parameters, as
/// [`strain_laplacian_run`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn accelerate_laplacian_run<T: Real>(
    k: &Coefficients<T>,
    leap: Leap<T>,
    s1: SRows<T>,
    s3: SRows<T>,
    u1: &[T],
    u3: &[T],
    a: usize,
    v1: &mut [T],
    v3: &mut [T],
    un1: &mut [T],
    un3: &mut [T],
) {
    let n = v1.len();
    let (v3, un1, un3) = (&mut v3[..n], &mut un1[..n], &mut un3[..n]);
    let p = |dz, dx| s1.shifted(a, n, dz, dx);
    let q = |dz, dx| s3.shifted(a, n, dz, dx);
    // Divergence of s1 I1 along x1 and of s3 I3 along x3.
    let (pe1, pw1, pe2, pw2) = (p(0, 1), p(0, -1), p(0, 2), p(0, -2));
    let (pne, pnw, pse, psw) = (p(1, 1), p(1, -1), p(-1, 1), p(-1, -1));
    let (qn1, qs1, qn2, qs2) = (q(1, 0), q(-1, 0), q(2, 0), q(-2, 0));
    let (qne, qnw, qse, qsw) = (q(1, 1), q(1, -1), q(-1, 1), q(-1, -1));
    let (c1, c3) = (shifted(u1, a, n, 0), shifted(u3, a, n, 0));
    for i in 0..n {
        let d1 = difference(
            k, pe1[i], pw1[i], pe2[i], pw2[i], pne[i], pse[i], pnw[i], psw[i],
        );
        let d3 = difference(
            k, qn1[i], qs1[i], qn2[i], qs2[i], qne[i], qnw[i], qse[i], qsw[i],
        );
        let a1 = d1 + k.g55 * un1[i];
        let a3 = d3 + k.g55 * un3[i];
        un1[i] = leap.advance(c1[i], &mut v1[i], a1);
        un3[i] = leap.advance(c3[i], &mut v3[i], a3);
    }
}

/// One of the twelve interactions of a regular particle, for the
/// current-configuration sweeps: offset r0 [m], index offset, and the
/// constant factors d/n0 / |r0| and 2d/n0 / |r0|^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bond {
    pub ox: f64,
    pub oz: f64,
    pub off: isize,
    /// Row and column offsets.
    pub dz: isize,
    pub dx: isize,
    pub cg: f64,
    pub cl: f64,
}

/// The twelve bonds of the stencil (in the order of the interaction lists).
pub fn bonds(st: &Stencil, l0: f64, n0: f64) -> Vec<Bond> {
    lattice_offsets(2.1)
        .iter()
        .map(|&(dx, dz)| {
            let d0 = l0 * ((dx * dx + dz * dz) as f64).sqrt();
            Bond {
                ox: dx as f64 * l0,
                oz: dz as f64 * l0,
                off: dz as isize * st.nx as isize + dx as isize,
                dz: dz as isize,
                dx: dx as isize,
                cg: DIM / n0 / d0,
                cl: 2.0 * DIM / n0 / (d0 * d0),
            }
        })
        .collect()
}

/// The current-configuration coefficients of a bond: with r = r0 + du,
/// g = d/n0 w(|r|) / (|r0| |r|), w = r_e/|r| - 1, so g = cg (r_e/|r|^2 - 1/|r|)
/// and the Laplacian weight cl (r_e/|r| - 1). Returns (g rx, g rz, lap).
#[inline(always)]
fn current(b: &Bond, re: f64, du1: f64, du3: f64) -> (f64, f64, f64) {
    let (rx, rz) = (b.ox + du1, b.oz + du3);
    current_with(b, re, rx, rz, inverse_length(rx, rz))
}

/// 1 / |r| for r = (rx, rz).
#[inline(always)]
fn inverse_length(rx: f64, rz: f64) -> f64 {
    1.0 / (rx * rx + rz * rz).sqrt()
}

/// As [`current`] with r = (rx, rz) and 1 / |r| given.
#[inline(always)]
fn current_with(b: &Bond, re: f64, rx: f64, rz: f64, inv: f64) -> (f64, f64, f64) {
    let g = b.cg * (re * inv * inv - inv);
    (g * rx, g * rz, b.cl * (re * inv - 1.0))
}

/// The inverse lengths 1 / |r0 + u_j - u_i| of bond `b` (a forward one:
/// j = i + b.off) for the particles [a, a + out.len()). The bond -b of
/// particle j has r negated exactly (IEEE sums are symmetric under
/// negation), so the same value serves both ends: the fused sweep
/// computes each bond's square root and division once instead of four
/// times (two ends, two passes), bit-identical to computing them.
#[inline(always)]
pub fn inverse_lengths(b: &Bond, u1: &[f64], u3: &[f64], a: usize, out: &mut [f64]) {
    let n = out.len();
    let (c1, c3) = (shifted(u1, a, n, 0), shifted(u3, a, n, 0));
    let (j1, j3) = (shifted(u1, a, n, b.off), shifted(u3, a, n, b.off));
    for k in 0..n {
        let (rx, rz) = (b.ox + (j1[k] - c1[k]), b.oz + (j3[k] - c3[k]));
        out[k] = inverse_length(rx, rz);
    }
}

/// Pass 1 of the current-configuration form over a regular run [a, a + n):
/// eq. (1) with weights and directions from r = r0 + u.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn strain_run_current<'s>(
    bonds: &[Bond],
    re: f64,
    m: &Moduli,
    u1: &[f64],
    u3: &[f64],
    a: usize,
    s1: &mut [f64],
    s3: &mut [f64],
    inv: impl Fn(usize) -> Option<&'s [f64]>,
) {
    let n = s1.len();
    let s3 = &mut s3[..n];
    s1.fill(0.0);
    s3.fill(0.0);
    let (c1, c3) = (shifted(u1, a, n, 0), shifted(u3, a, n, 0));
    for (bi, b) in bonds.iter().enumerate() {
        let (j1, j3) = (shifted(u1, a, n, b.off), shifted(u3, a, n, b.off));
        if let Some(inv) = inv(bi) {
            let inv = &inv[..n];
            for k in 0..n {
                let (du1, du3) = (j1[k] - c1[k], j3[k] - c3[k]);
                let (gx, gz, _) = current_with(b, re, b.ox + du1, b.oz + du3, inv[k]);
                s1[k] += du1 * gx;
                s3[k] += du3 * gz;
            }
            continue;
        }
        for k in 0..n {
            let (du1, du3) = (j1[k] - c1[k], j3[k] - c3[k]);
            let (gx, gz, _) = current(b, re, du1, du3);
            s1[k] += du1 * gx;
            s3[k] += du3 * gz;
        }
    }
    for k in 0..n {
        let (e11, e33) = (s1[k], s3[k]);
        s1[k] = m.a11 * e11 + m.b13 * e33;
        s3[k] = m.b13 * e11 + m.a33 * e33;
    }
}

/// Pass 2 and the update of the current-configuration form over a regular
/// run [a, a + n); `d1`, `d3` are scratch of the run's length.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn accelerate_run_current<'s>(
    bonds: &[Bond],
    re: f64,
    m: &Moduli,
    leap: Leap,
    s1: SRows,
    s3: SRows,
    u1: &[f64],
    u3: &[f64],
    a: usize,
    v1: &mut [f64],
    v3: &mut [f64],
    un1: &mut [f64],
    un3: &mut [f64],
    d1: &mut [f64],
    d3: &mut [f64],
    inv: impl Fn(usize) -> Option<&'s [f64]>,
) {
    let n = v1.len();
    let (v3, un1, un3, d1, d3) = (
        &mut v3[..n],
        &mut un1[..n],
        &mut un3[..n],
        &mut d1[..n],
        &mut d3[..n],
    );
    for f in [&mut *un1, &mut *un3, &mut *d1, &mut *d3] {
        f.fill(0.0);
    }
    let (c1, c3) = (shifted(u1, a, n, 0), shifted(u3, a, n, 0));
    let (p1, p3) = (s1.shifted(a, n, 0, 0), s3.shifted(a, n, 0, 0));
    for (bi, b) in bonds.iter().enumerate() {
        let (j1, j3) = (shifted(u1, a, n, b.off), shifted(u3, a, n, b.off));
        let (q1, q3) = (s1.shifted(a, n, b.dz, b.dx), s3.shifted(a, n, b.dz, b.dx));
        if let Some(inv) = inv(bi) {
            let inv = &inv[..n];
            for k in 0..n {
                let (du1, du3) = (j1[k] - c1[k], j3[k] - c3[k]);
                let (gx, gz, lap) = current_with(b, re, b.ox + du1, b.oz + du3, inv[k]);
                d1[k] += (q1[k] + p1[k]) * gx;
                d3[k] += (q3[k] + p3[k]) * gz;
                un1[k] += du1 * lap;
                un3[k] += du3 * lap;
            }
            continue;
        }
        for k in 0..n {
            let (du1, du3) = (j1[k] - c1[k], j3[k] - c3[k]);
            let (gx, gz, lap) = current(b, re, du1, du3);
            d1[k] += (q1[k] + p1[k]) * gx;
            d3[k] += (q3[k] + p3[k]) * gz;
            un1[k] += du1 * lap;
            un3[k] += du3 * lap;
        }
    }
    for k in 0..n {
        let a1 = d1[k] + m.g55 * un1[k];
        let a3 = d3[k] + m.g55 * un3[k];
        un1[k] = leap.advance(c1[k], &mut v1[k], a1);
        un3[k] = leap.advance(c3[k], &mut v3[k], a3);
    }
}
