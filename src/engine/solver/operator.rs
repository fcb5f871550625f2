//! The operator a simulation steps with, and the sweep chosen for it once
//! when the simulation is built: formulation 1's interaction lists, fixed
//! stencil and runs of regular particles (eq. 1-3), or formulation 2's or
//! 3's operator in its place.

use super::super::exact::ExactOperator;
use super::super::high_order::HighOrder;
use super::super::lattice::Lattice;
use super::super::operators::{Mps, Neighbours, PairCoefficients};
use super::super::stencil::{Bond, Moduli, Stencil};

/// A run of consecutive particles of one row, all regular (the fixed
/// stencil applies) or all not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Run {
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) regular: bool,
}

/// The operator of eq. (6) on the lattice (divided by rho).
#[derive(Debug, Clone)]
pub(super) struct Operator {
    pub(super) nb: Neighbours,
    /// Initial offsets r0_j - r0_i of every directed interaction.
    pub(super) r0: Vec<[f64; 2]>,
    /// Coefficients of every directed interaction (fixed in the linearised
    /// form, refreshed each step in the current-configuration form).
    pub(super) coef: Vec<PairCoefficients>,
    pub(super) mps: Mps,
    pub(super) m: Moduli,
    /// The fixed stencil of the regular particles (the twelve-neighbour
    /// radius).
    pub(super) stencil: Option<Stencil>,
    /// The stencil's bonds, for the current-configuration sweeps.
    pub(super) bonds: Vec<Bond>,
    /// Current-configuration form: coefficients from r = r0 + u.
    pub(super) current: bool,
    /// Every particle in index order, in runs within rows.
    pub(super) runs: Vec<Run>,
    /// Row q's runs are `runs[row_runs[q]..row_runs[q + 1]]`.
    pub(super) row_runs: Vec<usize>,
    /// Particles outside the regular runs.
    pub(super) irregular: Vec<u32>,
    /// Formulation 2 (the exact equations), replacing eq. (6) when set.
    pub(super) exact: Option<ExactOperator>,
    /// Formulation 3 (the exact equations of high order), replacing eq.
    /// (6) when set; its particles include the cracks' twins.
    pub(super) high: Option<HighOrder>,
}

impl Operator {
    /// The regular runs of row q.
    #[inline(always)]
    pub(super) fn regular_runs(&self, q: usize) -> impl Iterator<Item = &Run> {
        self.runs[self.row_runs[q]..self.row_runs[q + 1]]
            .iter()
            .filter(|r| r.regular)
    }

    /// Coefficients from the current positions r = r0 + u.
    pub(super) fn refresh(&mut self, u1: &[f64], u3: &[f64]) {
        for i in 0..self.nb.len() {
            self.refresh_at(i, u1, u3);
        }
    }

    /// The coefficients of particle i's interactions from r = r0 + u.
    #[inline]
    pub(super) fn refresh_at(&mut self, i: usize, u1: &[f64], u3: &[f64]) {
        let (s, e) = (self.nb.start[i] as usize, self.nb.start[i + 1] as usize);
        for p in s..e {
            let j = self.nb.index[p] as usize;
            let r0 = self.r0[p];
            let r = [r0[0] + u1[j] - u1[i], r0[1] + u3[j] - u3[i]];
            self.coef[p] = self.mps.coefficients(r0, r);
        }
    }

    /// Pass 1 at particle i from its interaction list, eq. (1): (s1, s3).
    #[inline]
    pub(super) fn strain_at(&self, i: usize, u1: &[f64], u3: &[f64]) -> (f64, f64) {
        let (s, e) = (self.nb.start[i] as usize, self.nb.start[i + 1] as usize);
        let (ui1, ui3) = (u1[i], u3[i]);
        let (mut e11, mut e33) = (0.0, 0.0);
        for (&j, c) in self.nb.index[s..e].iter().zip(&self.coef[s..e]) {
            let j = j as usize;
            e11 += (u1[j] - ui1) * c.gx;
            e33 += (u3[j] - ui3) * c.gz;
        }
        let m = &self.m;
        (m.a11 * e11 + m.b13 * e33, m.b13 * e11 + m.a33 * e33)
    }

    /// Pass 2 at particle i from its interaction list, eq. (2)-(3): the
    /// acceleration (a1, a3).
    #[inline]
    pub(super) fn accel_at(
        &self,
        i: usize,
        u1: &[f64],
        u3: &[f64],
        s1: &[f64],
        s3: &[f64],
    ) -> (f64, f64) {
        let (s, e) = (self.nb.start[i] as usize, self.nb.start[i + 1] as usize);
        let (ui1, ui3, si1, si3) = (u1[i], u3[i], s1[i], s3[i]);
        let (mut d1, mut d3, mut l1, mut l3) = (0.0, 0.0, 0.0, 0.0);
        for (&j, c) in self.nb.index[s..e].iter().zip(&self.coef[s..e]) {
            let j = j as usize;
            d1 += (s1[j] + si1) * c.gx;
            d3 += (s3[j] + si3) * c.gz;
            l1 += (u1[j] - ui1) * c.lap;
            l3 += (u3[j] - ui3) * c.lap;
        }
        (d1 + self.m.g55 * l1, d3 + self.m.g55 * l3)
    }

    /// a = (eq. 6) / rho for the displacement field (u1, u3) by the plain
    /// interaction lists (the reference every fast path is tested
    /// against); s1, s3 are scratch of the particle count.
    pub(super) fn apply(
        &self,
        u1: &[f64],
        u3: &[f64],
        s1: &mut [f64],
        s3: &mut [f64],
        a1: &mut [f64],
        a3: &mut [f64],
    ) {
        if let Some(x) = &self.exact {
            x.apply(&self.nb, u1, u3, s1, s3, a1, a3);
            return;
        }
        if let Some(h) = &self.high {
            h.apply(u1, u3, a1, a3);
            return;
        }
        let n = self.nb.len();
        for i in 0..n {
            (s1[i], s3[i]) = self.strain_at(i, u1, u3);
        }
        for i in 0..n {
            (a1[i], a3[i]) = self.accel_at(i, u1, u3, s1, s3);
        }
    }
}

/// The sweep a simulation steps with: one per operator (and formulation
/// 1's separate passes or its reference path), chosen once when the
/// simulation is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Sweep {
    /// Formulation 3 (`solver/high_order.rs`).
    HighOrder,
    /// Formulation 1's fused sweep, either form, either precision
    /// (`solver/fused.rs`).
    Fused,
    /// Formulation 2, linearised (`solver/exact_step.rs`).
    Exact,
    /// Formulation 2, current configuration (`solver/hyper_step.rs`).
    Hyper,
    /// Formulation 1's separate passes (`solver/passes.rs`).
    Passes,
    /// Every particle's interaction list (the reference implementation).
    Reference,
}

impl Sweep {
    /// The sweep of operator `op`: formulation 1's fused one when `fused`
    /// is asked for and the lattice allows it (not periodic along x3; single
    /// precision has no other).
    pub(super) fn of(op: &Operator, single: bool, lattice: &Lattice, fused: bool) -> Sweep {
        if op.high.is_some() {
            Sweep::HighOrder
        } else if single {
            // The scene check admits single precision only where the fused
            // sweep applies.
            Sweep::Fused
        } else if op.exact.as_ref().is_some_and(|x| x.sweep.is_some()) {
            if op.current {
                Sweep::Hyper
            } else {
                Sweep::Exact
            }
        } else if op.stencil.is_some() && fused && !lattice.periodic[1] {
            Sweep::Fused
        } else if op.stencil.is_some() {
            Sweep::Passes
        } else {
            Sweep::Reference
        }
    }
}
