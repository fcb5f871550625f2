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
//! Rows at rest are skipped (issue #4, "compute only where the wave is"):
//! a row whose displacements and velocities, and those of the four rows
//! either side (the reach of the two passes), are all exactly +0 keeps
//! v = +0 and gets u = +0, which is what the full update computes there
//! (the passes give zeros of either sign, and +0 + (-0) = +0), so skipping
//! is bit-identical. [`Live`] tracks, conservatively, which rows may hold
//! anything else.
//!
//! Every particle's arithmetic is that of [`Simulation::step_stencil`]
//! (the unfused sweeps), so the two are bit-identical
//! (tests/engine_fastpath.rs).

use super::{par_bands_with, Operator, Simulation};
use crate::engine::irregular::Irregular;
use crate::engine::stencil::{
    accelerate_laplacian_run, accelerate_run_current, advance, inverse_lengths,
    strain_laplacian_run, strain_run, strain_run_current, Bond, Coefficients, SRows, RING,
};

/// Two rows below and above for pass 1, four for both passes.
const REACH: usize = 2;

/// One band's scratch: the ring of pass-1 rows and the band's rows of the
/// next [`Live`] flags.
#[derive(Debug, Clone)]
pub(super) struct BandScratch {
    s1: Vec<f64>,
    s3: Vec<f64>,
    live: Vec<bool>,
    /// Current-configuration form: 1 / |r| of the forward bonds (j > i),
    /// [`FORWARD`] rings of rows.
    inv: Vec<f64>,
    /// Wall time of the band's last sweep [s] (for [`Live::balance`]).
    busy: f64,
}

/// Bonds with j > i among the twelve.
const FORWARD: usize = 6;

impl BandScratch {
    pub(super) fn new(nx: usize, nz: usize, current: bool) -> Self {
        BandScratch {
            inv: vec![0.0; if current { FORWARD * RING * nx } else { 0 }],
            s1: vec![0.0; RING * nx],
            s3: vec![0.0; RING * nx],
            live: vec![true; nz],
            busy: 0.0,
        }
    }
}

/// Per row: may its displacements or velocities be anything but +0?
/// (`true` is always safe: the row is then computed.)
#[derive(Debug, Clone)]
pub(super) struct Live {
    /// Skip the rows at rest.
    pub on: bool,
    /// Flush subnormal numbers to zero in the sweep
    /// ([`crate::simd::flushing`]).
    pub flush_subnormals: bool,
    /// The current state u_k, v_k.
    cur: Vec<bool>,
    /// The buffer the next displacements go to (it holds u_{k-1}).
    buf: Vec<bool>,
    /// The state being computed.
    next: Vec<bool>,
    /// `next` was computed by the fused sweep in this step.
    known: bool,
    /// The bands of this step (particle index boundaries).
    bands: Vec<usize>,
    /// Each band's share of the rows to compute, adapted to the measured
    /// band times (empty: equal shares).
    shares: Vec<f64>,
}

impl Live {
    /// At the start: the state is at rest, the buffers not (the setup uses
    /// them as scratch).
    pub(super) fn new(nz: usize) -> Self {
        Live {
            on: true,
            flush_subnormals: false,
            cur: vec![false; nz],
            buf: vec![true; nz],
            next: vec![true; nz],
            known: false,
            bands: Vec::new(),
            shares: Vec::new(),
        }
    }

    /// Whether the sweep computes row r this step (rows whose whole reach
    /// is at rest are skipped).
    #[inline(always)]
    fn computes(&self, r: usize) -> bool {
        !self.on || near(&self.cur, r, 2 * REACH)
    }

    /// Row-aligned bands (particle index boundaries) of `count` threads,
    /// band k holding about `shares[k]` of the rows to compute.
    fn balance(&mut self, bands: &mut Vec<usize>, count: usize, nx: usize) {
        let nz = self.cur.len();
        if self.shares.len() != count {
            self.shares = vec![1.0 / count as f64; count];
        }
        let total = (0..nz).filter(|&r| self.computes(r)).count().max(1) as f64;
        bands.clear();
        bands.push(0);
        let (mut done, mut close) = (0.0, self.shares[0] * total);
        for r in 0..nz {
            // Close band k once it holds shares[..k] of the work.
            if bands.len() < count && done >= close {
                bands.push(r * nx);
                close += self.shares[bands.len() - 1] * total;
            }
            done += self.computes(r) as usize as f64;
        }
        while bands.len() < count {
            bands.push(nz * nx);
        }
        bands.push(nz * nx);
    }

    /// Adapt the shares to the last sweep: rows cost unequal amounts (the
    /// irregular particles of the faces and the crack, the subnormal
    /// precursor ahead of the wave), so each band's next share follows its
    /// measured rate (rows per second), half-way each step. Any band
    /// layout gives the same results (bit-identical), so timing may
    /// choose it.
    fn adapt(&mut self, bands: &[usize], busy: impl Iterator<Item = f64>, nx: usize) {
        let count = self.shares.len();
        if count < 2 {
            return;
        }
        let mut rate = vec![0.0; count];
        for (k, t) in busy.take(count).enumerate() {
            let (r0, r1) = (bands[k] / nx, bands[k + 1] / nx);
            let rows = (r0..r1).filter(|&r| self.computes(r)).count() as f64;
            // A band with (next to) nothing to do keeps its share.
            if rows < 1.0 || t <= 0.0 {
                return;
            }
            rate[k] = rows / t;
        }
        let sum: f64 = rate.iter().sum();
        for (s, r) in self.shares.iter_mut().zip(&rate) {
            // Never below a tenth of an equal share: a band's rate is only
            // known where it has rows.
            *s = (0.5 * *s + 0.5 * r / sum).max(0.1 / count as f64);
        }
        let norm: f64 = self.shares.iter().sum();
        for s in &mut self.shares {
            *s /= norm;
        }
    }

    /// The state was set from outside: assume nothing.
    pub(super) fn unknown(&mut self) {
        self.cur.fill(true);
        self.buf.fill(true);
    }

    /// The step's new displacements became the current ones.
    pub(super) fn advance(&mut self) {
        if self.known {
            std::mem::swap(&mut self.buf, &mut self.cur);
            std::mem::swap(&mut self.cur, &mut self.next);
            self.known = false;
        } else {
            self.unknown();
        }
    }
}

/// Whether any row of `live` within `reach` of row r is live.
#[inline(always)]
fn near(live: &[bool], r: usize, reach: usize) -> bool {
    let (lo, hi) = (r.saturating_sub(reach), (r + reach + 1).min(live.len()));
    live[lo..hi].iter().any(|&l| l)
}

/// Whether any value is other than +0.
#[inline(always)]
fn moved(f: &[f64]) -> bool {
    f.iter().fold(0u64, |a, x| a | x.to_bits()) != 0
}

impl Simulation {
    /// One time step by the fused sweep (formulation 1, either geometric
    /// form), then contact, the update of the irregular particles and the
    /// drive.
    pub(super) fn step_fused(&mut self) {
        let (nx, nz) = (self.lattice.nx, self.lattice.nz);
        // Bands of equal work: rows at rest cost next to nothing, so the
        // bands split the rows to compute, in shares adapted to the
        // measured band times (any layout gives the same results).
        let mut bands = std::mem::take(&mut self.live.bands);
        self.live.balance(&mut bands, self.bands.len() - 1, nx);
        let op = &self.op;
        let ell = &self.ell;
        let dt = self.dt;
        let (u1, u3) = (&self.u1[..], &self.u3[..]);
        let (skip, live, buf) = (self.live.on, &self.live.cur[..], &self.live.buf[..]);
        let ftz = self.live.flush_subnormals;
        let (finished, count) = (std::sync::atomic::AtomicUsize::new(0), bands.len() - 1);
        let spin = count <= self.cores;
        let band = |b0: usize, b1: usize, arrays: [&mut [f64]; 6], sc: &mut BandScratch| {
            let started = std::time::Instant::now();
            crate::simd::flushing(ftz, || {
                crate::simd::dispatch(Band {
                    op,
                    ell,
                    skip,
                    live,
                    buf,
                    nx,
                    nz,
                    dt,
                    u1,
                    u3,
                    b0,
                    b1,
                    arrays,
                    sc,
                })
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
        let arrays = [
            &mut self.v1[..],
            &mut self.v3[..],
            &mut self.un1[..],
            &mut self.un3[..],
            &mut self.a1[..],
            &mut self.a3[..],
        ];
        let n = u1.len();
        match &self.pool {
            Some(p) => p.install(|| par_bands_with(&bands, 0, arrays, &mut self.scratch, &band)),
            None => band(0, n, arrays, &mut self.scratch[0]),
        }
        self.live
            .adapt(&bands, self.scratch.iter().map(|sc| sc.busy), nx);
        // The rows the bands found live, then those of the irregular
        // particles and the drive.
        let mut next = std::mem::take(&mut self.live.next);
        for (k, sc) in self.scratch.iter().enumerate() {
            let (r0, r1) = (bands[k] / nx, bands[k + 1] / nx);
            next[r0..r1].copy_from_slice(&sc.live[r0..r1]);
        }
        // Contact (eq. 9) acts on face particles, which are never regular;
        // then eq. (7)-(8) for them (the other irregular particles were
        // updated with their rows).
        self.add_contact(super::Contact::Step);
        for k in 0..self.ell.held().len() {
            let i = self.ell.held()[k] as usize;
            self.update(i);
            let bits = self.v1[i].to_bits()
                | self.v3[i].to_bits()
                | self.un1[i].to_bits()
                | self.un3[i].to_bits();
            next[i / nx] |= bits != 0;
        }
        for &i in &self.driven {
            next[i as usize / nx] = true;
        }
        self.live.next = next;
        self.live.bands = bands;
        self.live.known = true;
        self.finish_step();
    }
}

/// One band's sweep, for [`crate::simd::dispatch`].
struct Band<'a, 'b> {
    op: &'a Operator,
    ell: &'a Irregular,
    skip: bool,
    live: &'a [bool],
    buf: &'a [bool],
    nx: usize,
    nz: usize,
    dt: f64,
    u1: &'a [f64],
    u3: &'a [f64],
    b0: usize,
    b1: usize,
    arrays: [&'b mut [f64]; 6],
    sc: &'b mut BandScratch,
}

impl crate::simd::Kernel for Band<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let Band {
            op,
            ell,
            skip,
            live,
            buf,
            nx,
            nz,
            dt,
            u1,
            u3,
            b0,
            b1,
            arrays,
            sc,
        } = self;
        let rest = Rest { skip, live, buf };
        sweep_band(op, ell, rest, nx, nz, dt, u1, u3, b0, b1, arrays, sc);
    }
}

/// Which rows a band may skip.
#[derive(Clone, Copy)]
struct Rest<'a> {
    skip: bool,
    live: &'a [bool],
    buf: &'a [bool],
}

/// The band of particles [b0, b1) (whole rows): pass 1 into the ring two
/// rows ahead, pass 2 and the update of the regular runs, pass 2 of the
/// irregular particles into a1, a3 (the arrays are the band's slices of
/// v1, v3, un1, un3, a1, a3).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sweep_band(
    op: &Operator,
    ell: &Irregular,
    rest: Rest,
    nx: usize,
    nz: usize,
    dt: f64,
    u1: &[f64],
    u3: &[f64],
    b0: usize,
    b1: usize,
    [v1, v3, un1, un3, a1, a3]: [&mut [f64]; 6],
    sc: &mut BandScratch,
) {
    let st = op.stencil.as_ref().expect("stencil path");
    // The linearised kernels' coefficients, once per band.
    let k = Coefficients::new(st, &op.m);
    let mps = op.current.then_some(&op.mps);
    let re = op.mps.re;
    let m = &op.m;
    let (r0, r1) = (b0 / nx, b1 / nx);
    let q_end = (r1 + 2).min(nz);
    let mut q = r0.saturating_sub(2);
    let BandScratch {
        s1: ring1,
        s3: ring3,
        live: next,
        inv,
        ..
    } = sc;
    // Current form: bond k's forward bond and whether k is its other end.
    let ends = bond_ends(&op.bonds);
    let ring_len = RING * nx;
    let mut p = r0.saturating_sub(2 * REACH);
    #[allow(clippy::needless_range_loop)] // r also indexes the lattice rows
    for r in r0..r1 {
        // Pass 1 up to row r + 2.
        while q < (r + 3).min(q_end) {
            let (base, row0) = ((q % RING) * nx, q * nx);
            // The inverse lengths of rows up to q (pass 2 at row r reads
            // rows r - 2..=r, pass 1 at q rows q - 2..=q).
            while op.current && p <= q {
                if !rest.skip || near(rest.live, p, 3 * REACH) {
                    inverse_row(&op.bonds, &ends, u1, u3, nx, nz, p, inv);
                }
                p += 1;
            }
            // The linearised form's Laplacians of the band's own rows go
            // to un (pass 2 reads them there): pass 1 loads their points.
            let own = !op.current && (r0..r1).contains(&q);
            if rest.skip && !near(rest.live, q, REACH) {
                ring1[base..base + nx].fill(0.0);
                ring3[base..base + nx].fill(0.0);
                // At rest the Laplacians are +0; pass 2 computes the row
                // when anything is within its reach.
                if own && near(rest.live, q, 2 * REACH) {
                    un1[row0 - b0..row0 + nx - b0].fill(0.0);
                    un3[row0 - b0..row0 + nx - b0].fill(0.0);
                }
                q += 1;
                continue;
            }
            let inv = &inv[..];
            for run in op.regular_runs(q) {
                let (lo, hi) = (base + run.start - row0, base + run.end - row0);
                let (o1, o3) = (&mut ring1[lo..hi], &mut ring3[lo..hi]);
                if op.current {
                    let n = hi - lo;
                    let at = |k| {
                        Some(ring_inv(
                            &op.bonds, &ends, inv, ring_len, nx, run.start, n, k,
                        ))
                    };
                    strain_run_current(&op.bonds, re, m, u1, u3, run.start, o1, o3, at);
                } else if own {
                    let (l1, l3) = (
                        &mut un1[run.start - b0..run.end - b0],
                        &mut un3[run.start - b0..run.end - b0],
                    );
                    strain_laplacian_run(&k, u1, u3, run.start, o1, o3, l1, l3);
                } else {
                    strain_run(st, m, u1, u3, run.start, o1, o3);
                }
            }
            ell.strain_row(q, m, mps, u1, u3, |_, at, a, b| {
                ring1[at] = a;
                ring3[at] = b;
            });
            q += 1;
        }
        // Pass 2 at row r.
        let (s1, s3) = (SRows::ring(ring1, nx), SRows::ring(ring3, nx));
        let row0 = r * nx;
        let (lo, hi) = (row0 - b0, row0 + nx - b0);
        if rest.skip && !near(rest.live, r, 2 * REACH) {
            // At rest: v stays +0, u_next is +0, a is 0 (the irregular
            // particles' update reads it).
            if rest.buf[r] {
                un1[lo..hi].fill(0.0);
                un3[lo..hi].fill(0.0);
            }
            for &i in ell.row(r) {
                a1[i as usize - b0] = 0.0;
                a3[i as usize - b0] = 0.0;
            }
            update_free(ell, r, dt, u1, u3, b0, [v1, v3, un1, un3, a1, a3]);
            next[r] = false;
            continue;
        }
        let inv = &inv[..];
        for run in op.regular_runs(r) {
            let (lo, hi) = (run.start - b0, run.end - b0);
            let n = hi - lo;
            let at = |k| {
                Some(ring_inv(
                    &op.bonds, &ends, inv, ring_len, nx, run.start, n, k,
                ))
            };
            if op.current {
                accelerate_run_current(
                    &op.bonds,
                    re,
                    m,
                    dt,
                    s1,
                    s3,
                    u1,
                    u3,
                    run.start,
                    &mut v1[lo..hi],
                    &mut v3[lo..hi],
                    &mut un1[lo..hi],
                    &mut un3[lo..hi],
                    &mut a1[lo..hi],
                    &mut a3[lo..hi],
                    at,
                );
            } else {
                accelerate_laplacian_run(
                    &k,
                    dt,
                    s1,
                    s3,
                    u1,
                    u3,
                    run.start,
                    &mut v1[lo..hi],
                    &mut v3[lo..hi],
                    &mut un1[lo..hi],
                    &mut un3[lo..hi],
                );
            }
        }
        ell.accel_row(r, m, mps, u1, u3, s1, s3, |i, a, b| {
            a1[i - b0] = a;
            a3[i - b0] = b;
        });
        update_free(ell, r, dt, u1, u3, b0, [v1, v3, un1, un3, a1, a3]);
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
fn update_free(
    ell: &Irregular,
    r: usize,
    dt: f64,
    u1: &[f64],
    u3: &[f64],
    b0: usize,
    [v1, v3, un1, un3, a1, a3]: [&mut [f64]; 6],
) {
    for &i in ell.free_row(r) {
        let (i, k) = (i as usize, i as usize - b0);
        un1[k] = advance(dt, u1[i], &mut v1[k], a1[k]);
        un3[k] = advance(dt, u3[i], &mut v3[k], a3[k]);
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
