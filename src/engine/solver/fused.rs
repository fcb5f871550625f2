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
//! Every particle's arithmetic is that of [`Simulation::step_stencil`]
//! (the unfused sweeps), so the two are bit-identical
//! (tests/engine_fastpath.rs).

use super::{par_bands_with, runs_in, Operator, Simulation};
use crate::engine::irregular::Irregular;
use crate::engine::stencil::{
    accelerate_run, accelerate_run_current, strain_run, strain_run_current, SRows, RING,
};

/// One band's scratch: the ring of pass-1 rows and the accumulators of
/// the irregular groups.
#[derive(Debug, Clone)]
pub(super) struct BandScratch {
    s1: Vec<f64>,
    s3: Vec<f64>,
    acc: [Vec<f64>; 4],
}

impl BandScratch {
    pub(super) fn new(nx: usize, ell: &Irregular) -> Self {
        BandScratch {
            s1: vec![0.0; RING * nx],
            s3: vec![0.0; RING * nx],
            acc: ell.accumulators(),
        }
    }
}

impl Simulation {
    /// One time step by the fused sweep (formulation 1, either geometric
    /// form), then contact, the update of the irregular particles and the
    /// drive.
    pub(super) fn step_fused(&mut self) {
        let op = &self.op;
        let ell = &self.ell;
        let (nx, nz) = (self.lattice.nx, self.lattice.nz);
        let dt = self.dt;
        let (u1, u3) = (&self.u1[..], &self.u3[..]);
        let band = |b0: usize, b1: usize, arrays: [&mut [f64]; 6], sc: &mut BandScratch| {
            crate::simd::dispatch(Band {
                op,
                ell,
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
            Some(p) => {
                p.install(|| par_bands_with(&self.bands, 0, arrays, &mut self.scratch, &band))
            }
            None => band(0, n, arrays, &mut self.scratch[0]),
        }
        // Contact (eq. 9) acts on face particles, which are never regular;
        // then eq. (7)-(8) for the particles off the regular runs.
        self.add_contact(false);
        for k in 0..self.op.irregular.len() {
            self.update(self.op.irregular[k] as usize);
        }
        self.finish_step();
    }
}

/// One band's sweep, for [`crate::simd::dispatch`].
struct Band<'a, 'b> {
    op: &'a Operator,
    ell: &'a Irregular,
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
        sweep_band(op, ell, nx, nz, dt, u1, u3, b0, b1, arrays, sc);
    }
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
    let mps = op.current.then_some(&op.mps);
    let re = op.mps.re;
    let m = &op.m;
    let (r0, r1) = (b0 / nx, b1 / nx);
    let q_end = (r1 + 2).min(nz);
    let mut q = r0.saturating_sub(2);
    let BandScratch {
        s1: ring1,
        s3: ring3,
        acc,
    } = sc;
    for r in r0..r1 {
        // Pass 1 up to row r + 2.
        while q < (r + 3).min(q_end) {
            let (base, row0) = ((q % RING) * nx, q * nx);
            for run in runs_in(&op.runs, row0, row0 + nx).filter(|run| run.regular) {
                let (lo, hi) = (base + run.start - row0, base + run.end - row0);
                let (o1, o3) = (&mut ring1[lo..hi], &mut ring3[lo..hi]);
                if op.current {
                    strain_run_current(&op.bonds, re, m, u1, u3, run.start, o1, o3);
                } else {
                    strain_run(st, m, u1, u3, run.start, o1, o3);
                }
            }
            ell.strain_row(q, m, mps, u1, u3, acc, |_, at, a, b| {
                ring1[at] = a;
                ring3[at] = b;
            });
            q += 1;
        }
        // Pass 2 at row r.
        let (s1, s3) = (SRows::ring(ring1, nx), SRows::ring(ring3, nx));
        let row0 = r * nx;
        for run in runs_in(&op.runs, row0, row0 + nx).filter(|run| run.regular) {
            let (lo, hi) = (run.start - b0, run.end - b0);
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
                );
            } else {
                accelerate_run(
                    st,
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
                );
            }
        }
        ell.accel_row(r, m, mps, u1, u3, s1, s3, acc, |i, a, b| {
            a1[i - b0] = a;
            a3[i - b0] = b;
        });
    }
}
