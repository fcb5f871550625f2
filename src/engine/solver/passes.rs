//! Formulation 1's separate passes: pass 1 (strains) over every particle,
//! then pass 2 (accelerations and the update), each in row bands over the
//! worker threads: the path of lattices periodic along x3, where the fused
//! sweep's ring of rows does not apply, and the tests' reference for it.

use super::*;

impl Simulation {
    /// One time step with the fixed stencil on the regular runs, in row
    /// bands over the worker threads, pass 1 and pass 2 separately (the
    /// fused sweep of `solver/fused.rs` is the default; this path serves
    /// lattices periodic along x3 and the tests). Every particle's
    /// arithmetic is the same whatever the band layout, so results do not
    /// depend on the thread count.
    pub(super) fn step_stencil(&mut self) {
        let op = &self.op;
        let re = op.mps.re;
        let st = op.stencil.as_ref().expect("stencil path");
        let (u1, u3) = (&self.u1[..], &self.u3[..]);
        let bands = &self.bands[..];
        // Pass 1, eq. (1).
        let pass1 = |b0: usize, _b1: usize, [s1, s3]: [&mut [f64]; 2]| {
            for r in runs_in(&op.runs, b0, _b1) {
                let (lo, hi) = (r.start - b0, r.end - b0);
                if r.regular && op.current {
                    strain_run_current(
                        &op.bonds,
                        re,
                        &op.m,
                        u1,
                        u3,
                        r.start,
                        &mut s1[lo..hi],
                        &mut s3[lo..hi],
                        |_| None,
                    );
                } else if r.regular {
                    strain_run(st, &op.m, u1, u3, r.start, &mut s1[lo..hi], &mut s3[lo..hi]);
                }
            }
        };
        let arrays = [&mut self.s1[..], &mut self.s3[..]];
        over_bands(&self.pool, bands, arrays, &pass1);
        let mps = op.current.then_some(&op.mps);
        self.ell
            .strain(&op.m, mps, u1, u3, &mut self.s1, &mut self.s3);
        // Pass 2, eq. (2)-(3); the regular runs also update, eq. (7)-(8).
        let (s1, s3) = (&self.s1[..], &self.s3[..]);
        let leap = self.leap();
        let nx = self.lattice.nx;
        let pass2 = |b0: usize, b1: usize, [v1, v3, un1, un3, a1, a3]: [&mut [f64]; 6]| {
            for r in runs_in(&op.runs, b0, b1) {
                let (lo, hi) = (r.start - b0, r.end - b0);
                if r.regular && op.current {
                    accelerate_run_current(
                        &op.bonds,
                        re,
                        &op.m,
                        leap,
                        SRows::full(s1, nx),
                        SRows::full(s3, nx),
                        u1,
                        u3,
                        r.start,
                        &mut v1[lo..hi],
                        &mut v3[lo..hi],
                        &mut un1[lo..hi],
                        &mut un3[lo..hi],
                        &mut a1[lo..hi],
                        &mut a3[lo..hi],
                        |_| None,
                    );
                } else if r.regular {
                    accelerate_run(
                        st,
                        &op.m,
                        leap,
                        SRows::full(s1, nx),
                        SRows::full(s3, nx),
                        u1,
                        u3,
                        r.start,
                        &mut v1[lo..hi],
                        &mut v3[lo..hi],
                        &mut un1[lo..hi],
                        &mut un3[lo..hi],
                    );
                }
            }
        };
        let arrays = step_arrays!(self);
        over_bands(&self.pool, bands, arrays, &pass2);
        self.ell
            .accel(&op.m, mps, u1, u3, s1, s3, &mut self.a1, &mut self.a3, nx);
        // Contact (eq. 9) acts on face particles, which are never regular;
        // then eq. (7)-(8) for the particles off the regular runs.
        self.add_contact(Contact::Step);
        for k in 0..self.op.irregular.len() {
            self.update(self.op.irregular[k] as usize);
        }
        self.finish_step();
    }
}
