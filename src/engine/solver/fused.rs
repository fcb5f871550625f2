//! The fused sweep of formulation 1: passes 1 and 2 in one pass over the
//! rows of each thread's band.
//!
//! Pass 2 at row r needs pass 1 at rows r-2..r+2 (the stencil reaches two
//! rows), so pass 1 runs two rows ahead of pass 2 into a ring of
//! [`RING`] rows per band that stays in cache: s1 and s3 never go to
//! memory. A band computes pass 1 on the two rows either side of it too
//! (the same arithmetic as its neighbour band, so the results do not
//! depend on the band layout). The row's irregular particles (faces,
//! crack) are handled with the row from their slot-major group, so they
//! run on the band's thread as well. The whole band runs inside
//! [`crate::simd::dispatch`] (AVX2 / AVX-512 where available, the same
//! results at every level).
//!
//! In the current-configuration form the ring also holds each bond's
//! 1 / |r| (one square root and division per bond, shared by its two ends
//! and both passes; [`inverse_lengths`]).
//!
//! Rows at rest are skipped ([`super::rest`]).
//!
//! Every particle's arithmetic is that of [`Simulation::step_stencil`]
//! (the unfused sweeps), so the two are bit-identical
//! (tests/engine_fastpath.rs).

use super::rest::{moved, near};
use super::{par_bands_with, Fields, Operator, Simulation};
use crate::engine::irregular::Irregular;
use crate::engine::leap::Leap;
use crate::engine::stencil::{
    accelerate_laplacian_run, accelerate_run_current, inverse_lengths, strain_laplacian_run,
    strain_run_current, strain_run_with, Bond, Coefficients, Real, SRows, RING,
};

/// Two rows below and above for pass 1, four for both passes.
const REACH: usize = 2;

/// The rows a row's update reads either side ([`super::rest::Live`]).
pub(super) const REACH_OF_BOTH_PASSES: usize = 2 * REACH;

/// One band's scratch: the ring of pass-1 rows and the band's rows of the
/// next [`Live`] flags.
#[derive(Debug, Clone)]
pub(super) struct BandScratch {
    rings: Rings,
    pub(super) live: Vec<bool>,
    /// Current-configuration form: 1 / |r| of the forward bonds (j > i),
    /// [`FORWARD`] rings of rows.
    inv: Vec<f64>,
    /// Wall time of the band's last sweep [s] (for [`Live::balance`]).
    pub(super) busy: f64,
}

/// Bonds with j > i among the twelve.
const FORWARD: usize = 6;

/// The ring of pass-1 rows (s1, s3) in the precision of the state.
#[derive(Debug, Clone)]
pub(super) struct Rings {
    d1: Vec<f64>,
    d3: Vec<f64>,
    s1: Vec<f32>,
    s3: Vec<f32>,
}

impl BandScratch {
    /// The band's last sweep for [`super::rest::Live::swept`]: its wall
    /// time and its rows' flags.
    pub(super) fn swept(&self) -> (f64, &[bool]) {
        (self.busy, &self.live)
    }

    pub(super) fn new(nx: usize, nz: usize, current: bool, single: bool) -> Self {
        let (d, s) = if single {
            (0, RING * nx)
        } else {
            (RING * nx, 0)
        };
        BandScratch {
            inv: vec![0.0; if current { FORWARD * RING * nx } else { 0 }],
            rings: Rings {
                d1: vec![0.0; d],
                d3: vec![0.0; d],
                s1: vec![0.0; s],
                s3: vec![0.0; s],
            },
            live: vec![true; nz],
            busy: 0.0,
        }
    }
}

impl Simulation {
    /// One time step by the fused sweep (formulation 1, either geometric
    /// form; the linearised one in either precision), then contact, the
    /// update of the irregular particles and the drive.
    pub(super) fn step_fused(&mut self) {
        match self.single.take() {
            Some(mut f) => {
                self.step_fused_in(&mut f);
                self.single = Some(f);
            }
            None => {
                let mut f = self.take_fields();
                self.step_fused_in(&mut f);
                self.put_fields(f);
            }
        }
    }

    /// [`Simulation::step_fused`] on the fields `f`.
    fn step_fused_in<T: Precision>(&mut self, f: &mut Fields<T>) {
        let (nx, nz) = (self.lattice.nx, self.lattice.nz);
        // Bands of equal work: rows at rest cost next to nothing, so the
        // bands split the rows to compute, in shares adapted to the
        // measured band times (any layout gives the same results).
        let bands = self.live.step_bands(self.bands.len() - 1, nx);
        let op = &self.op;
        let ell = &self.ell;
        let leap = self.leap();
        let (u1, u3) = (&f.u1[..], &f.u3[..]);
        let (skip, live, buf) = (self.live.on, self.live.current(), self.live.buffer());
        let (finished, count) = (std::sync::atomic::AtomicUsize::new(0), bands.len() - 1);
        let spin = count <= self.cores;
        let band = |b0: usize, b1: usize, arrays: [&mut [T]; 6], sc: &mut BandScratch| {
            let started = std::time::Instant::now();
            crate::simd::dispatch(Band {
                parts: Parts {
                    op,
                    ell,
                    rest: Rest { skip, live, buf },
                    nx,
                    nz,
                    leap,
                    u1,
                    u3,
                    b0,
                    b1,
                },
                arrays,
                sc,
            });
            sc.busy = started.elapsed().as_secs_f64();
            // Wait for the other bands here rather than in the pool: a
            // worker idle in the pool falls asleep within some tens of
            // microseconds (about the bands' residual imbalance), and
            // waking it for the next step's sweep costs more than that.
            // Only while every band has a core of its own, and for at
            // most a fifth of the band's own time (a band whose thread
            // lost its core is not waited for long).
            finished.fetch_add(1, std::sync::atomic::Ordering::AcqRel);
            if spin {
                let until = std::time::Instant::now() + (started.elapsed() / 5);
                while finished.load(std::sync::atomic::Ordering::Acquire) < count
                    && std::time::Instant::now() < until
                {
                    std::hint::spin_loop();
                }
            }
        };
        let arrays = step_arrays!(f);
        let n = u1.len();
        match &self.pool {
            Some(p) => p.install(|| par_bands_with(&bands, 0, arrays, &mut self.scratch, &band)),
            None => band(0, n, arrays, &mut self.scratch[0]),
        }
        // The rows the bands found live, then those of the irregular
        // particles and the drive.
        let mut next = self
            .live
            .swept(bands, self.scratch.iter().map(BandScratch::swept), nx);
        // Contact (eq. 9) acts on face particles, which are never regular;
        // then eq. (7)-(8) for them (the other irregular particles were
        // updated with their rows).
        self.add_contact_in(f, super::Contact::Step);
        let leap = self.leap().to::<T>();
        let mut row = super::rest::RowOf::new(nx);
        for &i in self.ell.held() {
            let i = i as usize;
            f.un1[i] = leap.advance(f.u1[i], &mut f.v1[i], f.a1[i]);
            f.un3[i] = leap.advance(f.u3[i], &mut f.v3[i], f.a3[i]);
            let bits = f.v1[i].bits() | f.v3[i].bits() | f.un1[i].bits() | f.un3[i].bits();
            next[row.of(i)] |= bits != 0;
        }
        for &i in &self.driven {
            next[i as usize / nx] = true;
        }
        self.live.step_done(next);
        self.finish_step_in(f);
    }
}

/// The precision of the fused sweep's state.
pub(super) trait Precision: Real {
    /// The band's rings of pass-1 rows in this precision.
    fn rings(r: &mut Rings) -> (&mut [Self], &mut [Self]);
    /// The band's sweep.
    fn sweep(b: Band<Self>);
}

impl Precision for f64 {
    #[inline(always)]
    fn rings(r: &mut Rings) -> (&mut [f64], &mut [f64]) {
        (&mut r.d1, &mut r.d3)
    }
    /// Either geometric form.
    #[inline(always)]
    fn sweep(Band { parts, arrays, sc }: Band<f64>) {
        let BandScratch {
            rings, live, inv, ..
        } = sc;
        let (ring1, ring3) = Self::rings(rings);
        let Parts {
            op,
            nx,
            nz,
            leap,
            b0,
            ..
        } = parts;
        if op.current {
            let form = Current {
                op,
                ends: bond_ends(&op.bonds),
                inv,
                ring_len: RING * nx,
                nx,
                nz,
                leap,
                p: (b0 / nx).saturating_sub(2 * REACH),
            };
            sweep_band(parts, arrays, ring1, ring3, live, form);
        } else {
            let form = Linear::new(op, leap);
            sweep_band(parts, arrays, ring1, ring3, live, form);
        }
    }
}

impl Precision for f32 {
    #[inline(always)]
    fn rings(r: &mut Rings) -> (&mut [f32], &mut [f32]) {
        (&mut r.s1, &mut r.s3)
    }
    /// The linearised form (the scene check refuses single precision in
    /// the current configuration).
    #[inline(always)]
    fn sweep(Band { parts, arrays, sc }: Band<f32>) {
        debug_assert!(!parts.op.current, "single precision in the current form");
        let BandScratch { rings, live, .. } = sc;
        let (ring1, ring3) = Self::rings(rings);
        let form = Linear::new(parts.op, parts.leap);
        sweep_band(parts, arrays, ring1, ring3, live, form);
    }
}

/// One band's sweep, for [`crate::simd::dispatch`]: what it reads, the
/// band's slices of v1, v3, un1, un3, a1, a3 and its scratch.
pub(super) struct Band<'a, 'b, T> {
    parts: Parts<'a, T>,
    arrays: [&'b mut [T]; 6],
    sc: &'b mut BandScratch,
}

impl<T: Precision> crate::simd::Kernel for Band<'_, '_, T> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        T::sweep(self)
    }
}

/// What a band's sweep reads: the operator, the band [b0, b1) (whole
/// rows) and the displacements.
#[derive(Clone, Copy)]
pub(super) struct Parts<'a, T> {
    op: &'a Operator,
    ell: &'a Irregular,
    rest: Rest<'a>,
    nx: usize,
    nz: usize,
    leap: Leap,
    u1: &'a [T],
    u3: &'a [T],
    b0: usize,
    b1: usize,
}

/// Which rows a band may skip.
#[derive(Clone, Copy)]
struct Rest<'a> {
    skip: bool,
    live: &'a [bool],
    buf: &'a [bool],
}

/// What a geometric form computes on the regular runs of a row.
trait Form<T: Real> {
    /// Pass 1 writes the Laplacians of the band's own rows to un (pass 2
    /// reads them there).
    const LAPLACIANS: bool;
    /// Before pass 1 at row q.
    fn prepare(&mut self, q: usize, rest: Rest, u1: &[T], u3: &[T]);
    /// Pass 1, eq. (1), on the regular run from particle a into the ring
    /// slices o1, o3 (and with `l` the Laplacians into it).
    #[allow(clippy::too_many_arguments)]
    fn strain(
        &self,
        a: usize,
        u1: &[T],
        u3: &[T],
        o1: &mut [T],
        o3: &mut [T],
        l: Option<(&mut [T], &mut [T])>,
    );
    /// Pass 2, eq. (2)-(3), and the update, eq. (7)-(8), on the regular
    /// run from particle a (the slices of the run of v1, v3, un1, un3,
    /// a1, a3).
    fn accelerate(
        &self,
        a: usize,
        s1: SRows<T>,
        s3: SRows<T>,
        u1: &[T],
        u3: &[T],
        out: [&mut [T]; 6],
    );
}

/// The linearised form: the fixed stencil's coefficients in precision T.
struct Linear<T> {
    k: Coefficients<T>,
    leap: Leap<T>,
}

impl<T: Real> Linear<T> {
    #[inline(always)]
    fn new(op: &Operator, leap: Leap) -> Self {
        let st = op.stencil.as_ref().expect("stencil path");
        Linear {
            k: Coefficients::new(st, &op.m),
            leap: leap.to(),
        }
    }
}

impl<T: Real> Form<T> for Linear<T> {
    const LAPLACIANS: bool = true;
    #[inline(always)]
    fn prepare(&mut self, _: usize, _: Rest, _: &[T], _: &[T]) {}
    #[inline(always)]
    fn strain(
        &self,
        a: usize,
        u1: &[T],
        u3: &[T],
        o1: &mut [T],
        o3: &mut [T],
        l: Option<(&mut [T], &mut [T])>,
    ) {
        match l {
            Some((l1, l3)) => strain_laplacian_run(&self.k, u1, u3, a, o1, o3, l1, l3),
            None => strain_run_with(&self.k, u1, u3, a, o1, o3),
        }
    }
    #[inline(always)]
    fn accelerate(
        &self,
        a: usize,
        s1: SRows<T>,
        s3: SRows<T>,
        u1: &[T],
        u3: &[T],
        out: [&mut [T]; 6],
    ) {
        let [v1, v3, un1, un3, _, _] = out;
        accelerate_laplacian_run(&self.k, self.leap, s1, s3, u1, u3, a, v1, v3, un1, un3);
    }
}

/// The current-configuration form: the bonds' inverse lengths in a ring
/// of rows ([`inverse_lengths`]), one square root and division per bond
/// shared by its two ends and both passes.
struct Current<'a> {
    op: &'a Operator,
    /// Each bond's forward bond and whether it is its other end.
    ends: [(usize, bool); 12],
    inv: &'a mut [f64],
    ring_len: usize,
    nx: usize,
    nz: usize,
    leap: Leap,
    /// The next row whose inverse lengths are due.
    p: usize,
}

impl Current<'_> {
    /// The inverse lengths of bond k for the run of n particles from a.
    #[inline(always)]
    fn at(&self, a: usize, n: usize, k: usize) -> Option<&[f64]> {
        Some(ring_inv(
            &self.op.bonds,
            &self.ends,
            self.inv,
            self.ring_len,
            self.nx,
            a,
            n,
            k,
        ))
    }
}

impl Form<f64> for Current<'_> {
    const LAPLACIANS: bool = false;
    /// The inverse lengths of rows up to q (pass 2 at row r reads rows
    /// r - 2..=r, pass 1 at q rows q - 2..=q).
    #[inline(always)]
    fn prepare(&mut self, q: usize, rest: Rest, u1: &[f64], u3: &[f64]) {
        while self.p <= q {
            if !rest.skip || near(rest.live, self.p, 3 * REACH) {
                let (bonds, ends) = (&self.op.bonds, &self.ends);
                inverse_row(bonds, ends, u1, u3, self.nx, self.nz, self.p, self.inv);
            }
            self.p += 1;
        }
    }
    #[inline(always)]
    fn strain(
        &self,
        a: usize,
        u1: &[f64],
        u3: &[f64],
        o1: &mut [f64],
        o3: &mut [f64],
        _: Option<(&mut [f64], &mut [f64])>,
    ) {
        let (op, n) = (self.op, o1.len());
        let at = |k| self.at(a, n, k);
        strain_run_current(&op.bonds, op.mps.re, &op.m, u1, u3, a, o1, o3, at);
    }
    #[inline(always)]
    fn accelerate(
        &self,
        a: usize,
        s1: SRows<f64>,
        s3: SRows<f64>,
        u1: &[f64],
        u3: &[f64],
        [v1, v3, un1, un3, a1, a3]: [&mut [f64]; 6],
    ) {
        let (op, n) = (self.op, v1.len());
        let at = |k| self.at(a, n, k);
        accelerate_run_current(
            &op.bonds, op.mps.re, &op.m, self.leap, s1, s3, u1, u3, a, v1, v3, un1, un3, a1, a3, at,
        );
    }
}

/// The band of particles [b0, b1) (whole rows): pass 1 into the ring two
/// rows ahead, pass 2 and the update of the regular runs, pass 2 of the
/// irregular particles into a1, a3 (the arrays are the band's slices of
/// v1, v3, un1, un3, a1, a3), in the geometric form `form`.
#[inline(always)]
fn sweep_band<T: Real, F: Form<T>>(
    parts: Parts<T>,
    [v1, v3, un1, un3, a1, a3]: [&mut [T]; 6],
    ring1: &mut [T],
    ring3: &mut [T],
    next: &mut [bool],
    mut form: F,
) {
    let Parts {
        op,
        ell,
        rest,
        nx,
        nz,
        leap,
        u1,
        u3,
        b0,
        b1,
    } = parts;
    let mps = op.current.then_some(&op.mps);
    let m = &op.m;
    let zero = T::default();
    let (r0, r1) = (b0 / nx, b1 / nx);
    let q_end = (r1 + 2).min(nz);
    let mut q = r0.saturating_sub(2);
    #[allow(clippy::needless_range_loop)] // r also indexes the lattice rows
    for r in r0..r1 {
        // Pass 1 up to row r + 2.
        while q < (r + 3).min(q_end) {
            let (base, row0) = ((q % RING) * nx, q * nx);
            form.prepare(q, rest, u1, u3);
            // The linearised form's Laplacians of the band's own rows go
            // to un (pass 2 reads them there): pass 1 loads their points.
            let own = F::LAPLACIANS && (r0..r1).contains(&q);
            if rest.skip && !near(rest.live, q, REACH) {
                ring1[base..base + nx].fill(zero);
                ring3[base..base + nx].fill(zero);
                // At rest the Laplacians are +0; pass 2 computes the row
                // when anything is within its reach.
                if own && near(rest.live, q, 2 * REACH) {
                    un1[row0 - b0..row0 + nx - b0].fill(zero);
                    un3[row0 - b0..row0 + nx - b0].fill(zero);
                }
                q += 1;
                continue;
            }
            for run in op.regular_runs(q) {
                let (lo, hi) = (base + run.start - row0, base + run.end - row0);
                let (o1, o3) = (&mut ring1[lo..hi], &mut ring3[lo..hi]);
                let l = own.then(|| {
                    (
                        &mut un1[run.start - b0..run.end - b0],
                        &mut un3[run.start - b0..run.end - b0],
                    )
                });
                form.strain(run.start, u1, u3, o1, o3, l);
            }
            ell.strain_row(q, m, mps, u1, u3, |_, at, a, b| {
                ring1[at] = T::of(a);
                ring3[at] = T::of(b);
            });
            q += 1;
        }
        // Pass 2 at row r.
        let (s1, s3) = (SRows::ring(&ring1[..], nx), SRows::ring(&ring3[..], nx));
        let row0 = r * nx;
        let (lo, hi) = (row0 - b0, row0 + nx - b0);
        if rest.skip && !near(rest.live, r, 2 * REACH) {
            // At rest: v stays +0, u_next is +0, a is 0 (the irregular
            // particles' update reads it).
            if rest.buf[r] {
                un1[lo..hi].fill(zero);
                un3[lo..hi].fill(zero);
            }
            for &i in ell.row(r) {
                a1[i as usize - b0] = zero;
                a3[i as usize - b0] = zero;
            }
            update_free(ell, r, leap, u1, u3, b0, [v1, v3, un1, un3, a1, a3]);
            next[r] = false;
            continue;
        }
        for run in op.regular_runs(r) {
            let (lo, hi) = (run.start - b0, run.end - b0);
            let out = [
                &mut v1[lo..hi],
                &mut v3[lo..hi],
                &mut un1[lo..hi],
                &mut un3[lo..hi],
                &mut a1[lo..hi],
                &mut a3[lo..hi],
            ];
            form.accelerate(run.start, s1, s3, u1, u3, out);
        }
        ell.accel_row(r, m, mps, u1, u3, s1, s3, |i, a, b| {
            a1[i - b0] = T::of(a);
            a3[i - b0] = T::of(b);
        });
        update_free(ell, r, leap, u1, u3, b0, [v1, v3, un1, un3, a1, a3]);
        // (The row's particles in contact are still the last step's here:
        // a conservative flag; their update adds its own.)
        next[r] =
            moved(&v1[lo..hi]) || moved(&v3[lo..hi]) || moved(&un1[lo..hi]) || moved(&un3[lo..hi]);
    }
}

/// eq. (7)-(8) at the irregular particles of row r outside contact, whose
/// acceleration is final after pass 2 (the arithmetic of
/// `Simulation::update`; the band's slices of v1, v3, un1, un3, a1, a3
/// from particle b0).
#[inline(always)]
fn update_free<T: Real>(
    ell: &Irregular,
    r: usize,
    leap: Leap,
    u1: &[T],
    u3: &[T],
    b0: usize,
    [v1, v3, un1, un3, a1, a3]: [&mut [T]; 6],
) {
    let leap = leap.to::<T>();
    for &i in ell.free_row(r) {
        let (i, k) = (i as usize, i as usize - b0);
        un1[k] = leap.advance(u1[i], &mut v1[k], a1[k]);
        un3[k] = leap.advance(u3[i], &mut v3[k], a3[k]);
    }
}

/// For each bond, the index among the forward bonds (j > i) of it or of
/// its reverse, and whether it is the reverse.
#[inline(always)]
fn bond_ends(bonds: &[Bond]) -> [(usize, bool); 12] {
    let mut ends = [(0, false); 12];
    let forward = bonds.iter().filter(|b| b.off > 0);
    for (k, b) in bonds.iter().enumerate().take(12) {
        let back = b.off < 0;
        let f = forward
            .clone()
            .position(|f| {
                if back {
                    f.off == -b.off
                } else {
                    f.off == b.off
                }
            })
            .expect("the stencil is symmetric");
        ends[k] = (f, back);
    }
    ends
}

/// 1 / |r| of the forward bonds of row p (the particles whose partner is
/// inside the lattice) into the ring rows p mod [`RING`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn inverse_row(
    bonds: &[Bond],
    ends: &[(usize, bool); 12],
    u1: &[f64],
    u3: &[f64],
    nx: usize,
    nz: usize,
    p: usize,
    inv: &mut [f64],
) {
    for (k, b) in bonds.iter().enumerate().take(12) {
        let (f, back) = ends[k];
        if back || p as isize + b.dz >= nz as isize {
            continue;
        }
        let lo = (-b.dx).max(0) as usize;
        let hi = (nx as isize - b.dx.max(0)) as usize;
        let at = f * RING * nx + (p % RING) * nx;
        inverse_lengths(b, u1, u3, p * nx + lo, &mut inv[at + lo..at + hi]);
    }
}

/// The inverse lengths of bond k for the run of n particles from a.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn ring_inv<'a>(
    bonds: &[Bond],
    ends: &[(usize, bool); 12],
    inv: &'a [f64],
    ring_len: usize,
    nx: usize,
    a: usize,
    n: usize,
    k: usize,
) -> &'a [f64] {
    let (f, back) = ends[k];
    let (row, col) = (a / nx, a % nx);
    let (row, col) = if back {
        let b = &bonds[k];
        (
            (row as isize + b.dz) as usize,
            (col as isize + b.dx) as usize,
        )
    } else {
        (row, col)
    };
    let at = f * ring_len + (row % RING) * nx + col;
    &inv[at..at + n]
}
