//! One time step of formulation 2 in the current configuration
//! (src/engine/hyper.rs): the fixed stencil on the regular runs of
//! formulation 2's sweep (in row bands over the worker threads) and the
//! interaction lists elsewhere; the same arithmetic per particle as
//! [`Simulation::step_reference`] (tests/engine_hyper.rs).

use super::exact_step::{accelerate_band, stress_band, RunPass};
use super::{over_bands, Simulation};
use crate::engine::exact::{ExactOperator, Sweep};
use crate::engine::hyper;
use crate::engine::leap::Leap;

/// Pass 1: the first Piola stresses P11, P13, P31, P33.
struct Stress<'a> {
    x: &'a ExactOperator,
    sw: &'a Sweep,
    u1: &'a [f64],
    u3: &'a [f64],
}

impl RunPass<4> for Stress<'_> {
    #[inline(always)]
    fn run(&self, a: usize, p: [&mut [f64]; 4]) {
        hyper::stress_run(self.x, self.sw, self.u1, self.u3, a, p);
    }
}

/// Pass 2 and the update into v1, v3, un1, un3 (`r0` the stencil's
/// initial offsets, `p` the stresses, whole).
struct Accelerate<'a> {
    sw: &'a Sweep,
    r0: &'a [[f64; 2]],
    leap: Leap,
    u1: &'a [f64],
    u3: &'a [f64],
    p: hyper::Piola<'a>,
}

impl RunPass<4> for Accelerate<'_> {
    #[inline(always)]
    fn run(&self, a: usize, [v1, v3, un1, un3]: [&mut [f64]; 4]) {
        let (u1, u3) = (self.u1, self.u3);
        hyper::accelerate_run(
            self.sw, self.r0, self.leap, u1, u3, self.p, a, v1, v3, un1, un3,
        );
    }
}

impl Simulation {
    pub(super) fn step_hyper(&mut self) {
        let op = &self.op;
        let x = op.exact.as_ref().expect("formulation 2");
        let sw = x.sweep.as_ref().expect("sweep");
        let n = self.u1.len();
        for p in &mut self.piola {
            p.resize(n, 0.0);
        }
        // The stencil's initial offsets, in the sweep's order: those of any
        // regular particle.
        let r0: &[[f64; 2]] = match sw.runs.iter().find(|r| r.2) {
            Some(&(a, _, _)) => {
                let s = op.nb.start[a] as usize;
                &op.r0[s..s + sw.offsets.len()]
            }
            None => &[],
        };
        let (u1, u3) = (&self.u1[..], &self.u3[..]);
        let bands = &self.tasks[..];
        // Pass 1: the first Piola stresses.
        let pass1 = |b0: usize, b1: usize, out: [&mut [f64]; 4]| {
            let pass = Stress { x, sw, u1, u3 };
            stress_band(sw, pass, (b0, b1), out, |i| {
                hyper::stress_at(x, &op.nb, i, u1, u3)
            });
        };
        let [q11, q13, q31, q33] = &mut self.piola;
        let arrays = [&mut q11[..], &mut q13[..], &mut q31[..], &mut q33[..]];
        over_bands(&self.pool, bands, arrays, &pass1);
        // Pass 2 and the update on the regular runs.
        let p = [
            &self.piola[0][..],
            &self.piola[1][..],
            &self.piola[2][..],
            &self.piola[3][..],
        ];
        let leap = self.leap();
        let pass2 = |b0: usize, b1: usize, out: [&mut [f64]; 6]| {
            let pass = Accelerate {
                sw,
                r0,
                leap,
                u1,
                u3,
                p,
            };
            accelerate_band(sw, pass, (b0, b1), out, |i| {
                hyper::accel_at(x, &op.nb, &op.r0, i, u1, u3, p)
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
