//! One time step of formulation 2 (src/engine/exact.rs) with the fixed
//! stencil on the regular runs (in row bands over the worker threads) and
//! the interaction lists elsewhere; tested equal to
//! [`Simulation::step_reference`] to round-off (tests/engine_exact.rs).

use super::{over_bands, Simulation};
use crate::engine::exact::{ExactOperator, Sweep};
use crate::engine::leap::Leap;

/// One pass of formulation 2 over the regular run of particles from `a`,
/// writing the run's slices of K arrays.
pub(super) trait RunPass<const K: usize> {
    fn run(&self, a: usize, out: [&mut [f64]; K]);
}

/// A [`RunPass`] over a band's regular runs, for [`crate::simd::dispatch`]
/// (`out`: the band's arrays, from particle `b0`).
pub(super) struct OverRuns<'a, 'b, P, const K: usize> {
    pub pass: P,
    pub runs: &'a [(usize, usize, bool)],
    pub b0: usize,
    pub out: [&'b mut [f64]; K],
}

impl<P: RunPass<K>, const K: usize> crate::simd::Kernel for OverRuns<'_, '_, P, K> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let mut out = self.out;
        for &(a, b, _) in self.runs.iter().filter(|r| r.2) {
            let (lo, hi) = (a - self.b0, b - self.b0);
            self.pass.run(a, out.each_mut().map(|o| &mut o[lo..hi]));
        }
    }
}

/// Pass 1 over the band [b0, b1) of formulation 2's sweep: `pass` on the
/// band's regular runs, then `at(i)` at its particles off them, each into
/// the K arrays `out` (the band's slices, from particle `b0`).
#[inline(always)]
pub(super) fn stress_band<P: RunPass<K>, const K: usize>(
    sw: &Sweep,
    pass: P,
    (b0, b1): (usize, usize),
    mut out: [&mut [f64]; K],
    at: impl Fn(usize) -> [f64; K],
) {
    let runs = sw.runs_in(b0, b1);
    let band = out.each_mut().map(|o| &mut **o);
    crate::simd::dispatch(OverRuns {
        pass,
        runs,
        b0,
        out: band,
    });
    for &i in sw.irregular_in(b0, b1) {
        let i = i as usize;
        for (o, q) in out.iter_mut().zip(at(i)) {
            o[i - b0] = q;
        }
    }
}

/// Pass 2 and the update over the band [b0, b1) of formulation 2's sweep:
/// `pass` on the band's regular runs into v1, v3, un1, un3, then
/// `accel_at(i)` into a1, a3 at its particles off them (updated after the
/// contact forces, [`Simulation::update_off_runs`]).
#[inline(always)]
pub(super) fn accelerate_band<P: RunPass<4>>(
    sw: &Sweep,
    pass: P,
    (b0, b1): (usize, usize),
    [v1, v3, un1, un3, a1, a3]: [&mut [f64]; 6],
    accel_at: impl Fn(usize) -> (f64, f64),
) {
    let runs = sw.runs_in(b0, b1);
    let out = [v1, v3, un1, un3];
    crate::simd::dispatch(OverRuns {
        pass,
        runs,
        b0,
        out,
    });
    for &i in sw.irregular_in(b0, b1) {
        let i = i as usize;
        (a1[i - b0], a3[i - b0]) = accel_at(i);
    }
}

/// Pass 1: the remainder stresses s1, s3.
struct Stress<'a> {
    x: &'a ExactOperator,
    sw: &'a Sweep,
    u1: &'a [f64],
    u3: &'a [f64],
}

impl RunPass<2> for Stress<'_> {
    #[inline(always)]
    fn run(&self, a: usize, [s1, s3]: [&mut [f64]; 2]) {
        self.x.stress_run(self.sw, self.u1, self.u3, a, s1, s3);
    }
}

/// Pass 2 and the update into v1, v3, un1, un3 (`s`: s1, s3, whole).
struct Accelerate<'a> {
    x: &'a ExactOperator,
    sw: &'a Sweep,
    leap: Leap,
    u1: &'a [f64],
    u3: &'a [f64],
    s: [&'a [f64]; 2],
}

impl RunPass<4> for Accelerate<'_> {
    #[inline(always)]
    fn run(&self, a: usize, [v1, v3, un1, un3]: [&mut [f64]; 4]) {
        let (x, [s1, s3]) = (self.x, self.s);
        x.accelerate_run(
            self.sw, self.leap, self.u1, self.u3, s1, s3, a, v1, v3, un1, un3,
        );
    }
}

impl Simulation {
    pub(super) fn step_exact(&mut self) {
        let op = &self.op;
        let x = op.exact.as_ref().expect("formulation 2");
        let sw = x.sweep.as_ref().expect("sweep");
        let (u1, u3) = (&self.u1[..], &self.u3[..]);
        let bands = &self.tasks[..];
        // Pass 1: the remainder stresses.
        let pass1 = |b0: usize, b1: usize, out: [&mut [f64]; 2]| {
            let pass = Stress { x, sw, u1, u3 };
            stress_band(sw, pass, (b0, b1), out, |i| {
                let (s1, s3) = x.stress_at(&op.nb, i, u1, u3);
                [s1, s3]
            });
        };
        let arrays = [&mut self.s1[..], &mut self.s3[..]];
        over_bands(&self.pool, bands, arrays, &pass1);
        // Pass 2 and the update on the regular runs.
        let (s1, s3) = (&self.s1[..], &self.s3[..]);
        let leap = self.leap();
        let pass2 = |b0: usize, b1: usize, out: [&mut [f64]; 6]| {
            let s = [s1, s3];
            let pass = Accelerate {
                x,
                sw,
                leap,
                u1,
                u3,
                s,
            };
            accelerate_band(sw, pass, (b0, b1), out, |i| {
                x.accel_at(&op.nb, i, u1, u3, s1, s3)
            });
        };
        let arrays = step_arrays!(self);
        over_bands(&self.pool, bands, arrays, &pass2);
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
        let (sw, leap) = (
            self.op.exact.as_ref().and_then(|x| x.sweep.as_ref()),
            self.leap(),
        );
        for &i in &sw.expect("sweep").irregular {
            let i = i as usize;
            self.un1[i] = leap.advance(self.u1[i], &mut self.v1[i], self.a1[i]);
            self.un3[i] = leap.advance(self.u3[i], &mut self.v3[i], self.a3[i]);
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
        let n = self.s1.len();
        let out = [&mut self.s1[..], &mut self.s3[..]];
        let pass = Stress {
            x,
            sw,
            u1: x1,
            u3: x3,
        };
        stress_band(sw, pass, (0, n), out, |i| {
            let (s1, s3) = x.stress_at(&op.nb, i, x1, x3);
            [s1, s3]
        });
        self.a1.fill(0.0);
        self.a3.fill(0.0);
        let (s1, s3) = (&self.s1[..], &self.s3[..]);
        let out = [
            &mut self.a1[..],
            &mut self.a3[..],
            &mut self.un1[..],
            &mut self.un3[..],
        ];
        let pass = Accelerate {
            x,
            sw,
            leap: Leap {
                dt: 1.0,
                floor: 0.0,
            },
            u1: x1,
            u3: x3,
            s: [s1, s3],
        };
        crate::simd::dispatch(OverRuns {
            pass,
            runs: &sw.runs,
            b0: 0,
            out,
        });
        for &i in &sw.irregular {
            let i = i as usize;
            (self.a1[i], self.a3[i]) = x.accel_at(&op.nb, i, x1, x3, s1, s3);
        }
    }
}
