//! One time step of formulation 2 (src/engine/exact.rs) with the fixed
//! stencil on the regular runs (in row bands over the worker threads) and
//! the interaction lists elsewhere; tested equal to
//! [`Simulation::step_reference`] to round-off (tests/engine_exact.rs).

use super::{par_bands, Simulation};
use crate::engine::exact::{ExactOperator, Sweep};
use crate::engine::stencil::advance;

/// Pass 1 over a band's regular runs, for [`crate::simd::dispatch`].
struct Stress<'a, 'b> {
    x: &'a ExactOperator,
    sw: &'a Sweep,
    runs: &'a [(usize, usize, bool)],
    u1: &'a [f64],
    u3: &'a [f64],
    /// The band's first particle.
    b0: usize,
    /// The band's s1, s3.
    out: [&'b mut [f64]; 2],
}

impl crate::simd::Kernel for Stress<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let [s1, s3] = self.out;
        for &(a, b, _) in self.runs.iter().filter(|r| r.2) {
            let (lo, hi) = (a - self.b0, b - self.b0);
            self.x.stress_run(
                self.sw,
                self.u1,
                self.u3,
                a,
                &mut s1[lo..hi],
                &mut s3[lo..hi],
            );
        }
    }
}

/// Pass 2 and the update over a band's regular runs, for
/// [`crate::simd::dispatch`].
struct Accelerate<'a, 'b> {
    x: &'a ExactOperator,
    sw: &'a Sweep,
    runs: &'a [(usize, usize, bool)],
    dt: f64,
    u1: &'a [f64],
    u3: &'a [f64],
    /// The pass-1 fields s1, s3 (whole).
    s: [&'a [f64]; 2],
    b0: usize,
    /// The band's v1, v3, un1, un3.
    out: [&'b mut [f64]; 4],
}

impl crate::simd::Kernel for Accelerate<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let [v1, v3, un1, un3] = self.out;
        let [s1, s3] = self.s;
        for &(a, b, _) in self.runs.iter().filter(|r| r.2) {
            let (lo, hi) = (a - self.b0, b - self.b0);
            self.x.accelerate_run(
                self.sw,
                self.dt,
                self.u1,
                self.u3,
                s1,
                s3,
                a,
                &mut v1[lo..hi],
                &mut v3[lo..hi],
                &mut un1[lo..hi],
                &mut un3[lo..hi],
            );
        }
    }
}

impl Simulation {
    pub(super) fn step_exact(&mut self) {
        let op = &self.op;
        let x = op.exact.as_ref().expect("formulation 2");
        let sw = x.sweep.as_ref().expect("sweep");
        let (u1, u3) = (&self.u1[..], &self.u3[..]);
        let bands = &self.tasks[..];
        let ftz = self.live.flush_subnormals;
        // Pass 1: the remainder stresses.
        let pass1 = |b0: usize, b1: usize, [s1, s3]: [&mut [f64]; 2]| {
            let runs = sw.runs_in(b0, b1);
            crate::simd::flushing(ftz, || {
                let out = [&mut *s1, &mut *s3];
                crate::simd::dispatch(Stress {
                    x,
                    sw,
                    runs,
                    u1,
                    u3,
                    b0,
                    out,
                });
                for &i in sw.irregular_in(b0, b1) {
                    let i = i as usize;
                    (s1[i - b0], s3[i - b0]) = x.stress_at(&op.nb, i, u1, u3);
                }
            });
        };
        let arrays = [&mut self.s1[..], &mut self.s3[..]];
        match &self.pool {
            Some(p) => p.install(|| par_bands(bands, 0, arrays, &pass1)),
            None => pass1(0, u1.len(), arrays),
        }
        // Pass 2 and the update on the regular runs.
        let (s1, s3) = (&self.s1[..], &self.s3[..]);
        let dt = self.dt;
        let pass2 = |b0: usize, b1: usize, [v1, v3, un1, un3, a1, a3]: [&mut [f64]; 6]| {
            let runs = sw.runs_in(b0, b1);
            let s = [s1, s3];
            crate::simd::flushing(ftz, || {
                let out = [&mut *v1, &mut *v3, &mut *un1, &mut *un3];
                crate::simd::dispatch(Accelerate {
                    x,
                    sw,
                    runs,
                    dt,
                    u1,
                    u3,
                    s,
                    b0,
                    out,
                });
                for &i in sw.irregular_in(b0, b1) {
                    let i = i as usize;
                    (a1[i - b0], a3[i - b0]) = x.accel_at(&op.nb, i, u1, u3, s1, s3);
                }
            });
        };
        let arrays = [
            &mut self.v1[..],
            &mut self.v3[..],
            &mut self.un1[..],
            &mut self.un3[..],
            &mut self.a1[..],
            &mut self.a3[..],
        ];
        match &self.pool {
            Some(p) => p.install(|| par_bands(bands, 0, arrays, &pass2)),
            None => pass2(0, u1.len(), arrays),
        }
        // Contact (eq. 9) acts on face particles, which are never regular.
        self.add_contact(super::Contact::Step);
        self.update_off_runs();
        self.finish_step();
    }
}

impl Simulation {
    /// eq. (7)-(8) at formulation 2's particles off the regular runs, after
    /// the contact forces.
    pub(super) fn update_off_runs(&mut self) {
        let (sw, dt) = (
            self.op.exact.as_ref().and_then(|x| x.sweep.as_ref()),
            self.dt,
        );
        for &i in &sw.expect("sweep").irregular {
            let i = i as usize;
            self.un1[i] = advance(dt, self.u1[i], &mut self.v1[i], self.a1[i]);
            self.un3[i] = advance(dt, self.u3[i], &mut self.v3[i], self.a3[i]);
        }
    }

    /// a = (formulation 2, linearised) / rho for the field (x1, x3) into
    /// a1, a3 by the sweep and the interaction lists (one thread, for the
    /// stability limit's power iteration): pass 2 runs with v = 0 and
    /// dt = 1, so its velocity output is a.
    pub(super) fn apply_exact_fast(&mut self, x1: &[f64], x3: &[f64]) {
        let op = &self.op;
        let x = op.exact.as_ref().expect("formulation 2");
        let sw = x.sweep.as_ref().expect("sweep");
        let runs = &sw.runs[..];
        let out = [&mut self.s1[..], &mut self.s3[..]];
        crate::simd::dispatch(Stress {
            x,
            sw,
            runs,
            u1: x1,
            u3: x3,
            b0: 0,
            out,
        });
        for &i in &sw.irregular {
            let i = i as usize;
            (self.s1[i], self.s3[i]) = x.stress_at(&op.nb, i, x1, x3);
        }
        self.a1.fill(0.0);
        self.a3.fill(0.0);
        let (s1, s3) = (&self.s1[..], &self.s3[..]);
        let out = [
            &mut self.a1[..],
            &mut self.a3[..],
            &mut self.un1[..],
            &mut self.un3[..],
        ];
        let (u1, u3, s, b0) = (x1, x3, [s1, s3], 0);
        crate::simd::dispatch(Accelerate {
            x,
            sw,
            runs,
            dt: 1.0,
            u1,
            u3,
            s,
            b0,
            out,
        });
        for &i in &sw.irregular {
            let i = i as usize;
            (self.a1[i], self.a3[i]) = x.accel_at(&op.nb, i, x1, x3, s1, s3);
        }
    }
}
