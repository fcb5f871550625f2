//! The rows at rest: which rows of the lattice may hold anything but +0,
//! so that the sweeps (formulations 1 and 3) skip the others, and the
//! bands of each step balanced by the rows to compute.
//!
//! Rows at rest are skipped (issue #4, "compute only where the wave is"):
//! a row whose displacements and velocities, and those of the rows within
//! the sweep's reach either side (four for formulation 1's two passes,
//! six for formulation 3's operator), are all exactly +0 keeps
//! v = +0 and gets u = +0, which is what the full update computes there
//! (the passes give zeros of either sign, and +0 + (-0) = +0), so skipping
//! is bit-identical. [`Live`] tracks, conservatively, which rows may hold
//! anything else.
//!
//! The bands' shares follow their measured times (any band layout gives
//! the same bits).

use crate::engine::stencil::Real;

/// Per row: may its displacements or velocities be anything but +0?
/// (`true` is always safe: the row is then computed.)
#[derive(Debug, Clone)]
pub(super) struct Live {
    /// Skip the rows at rest.
    pub on: bool,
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
    /// The rows a row's update reads either side (formulation 1's two
    /// passes: 4; formulation 3: its operator's).
    reach: usize,
}

impl Live {
    /// At the start: the state is at rest, the buffers not (the setup uses
    /// them as scratch).
    pub(super) fn new(nz: usize, reach: usize) -> Self {
        Live {
            on: true,
            cur: vec![false; nz],
            buf: vec![true; nz],
            next: vec![true; nz],
            known: false,
            bands: Vec::new(),
            shares: Vec::new(),
            reach,
        }
    }

    /// The flags of the current state u_k, v_k.
    pub(super) fn current(&self) -> &[bool] {
        &self.cur
    }

    /// The flags of the state being computed, once this step's sweep has
    /// set them ([`Live::step_done`]; None before, or for a sweep that
    /// does not track them: then assume every row live).
    pub(super) fn next_rows(&self) -> Option<&[bool]> {
        self.known.then_some(&self.next[..])
    }

    /// The flags of the buffer the next displacements go to.
    pub(super) fn buffer(&self) -> &[bool] {
        &self.buf
    }

    /// Whether the sweep computes row r this step (rows whose whole reach
    /// is at rest are skipped).
    #[inline(always)]
    pub(super) fn computes(&self, r: usize) -> bool {
        !self.on || near(&self.cur, r, self.reach)
    }

    /// This step's bands over `count` threads, balanced by the rows to
    /// compute (give them back with [`Live::step_done`]).
    pub(super) fn step_bands(&mut self, count: usize, nx: usize) -> Vec<usize> {
        let mut bands = std::mem::take(&mut self.bands);
        self.balance(&mut bands, count, nx);
        bands
    }

    /// The bands' sweep is done: adapt the shares to the bands' measured
    /// times, keep the bands for the next step, and hand out the flags of
    /// the state being computed with the rows the bands found live (each
    /// band's wall time [s] and its flags over the whole lattice, of which
    /// its own rows are read; the caller adds the particles it updates
    /// itself, then gives them back with [`Live::step_done`]).
    pub(super) fn swept<'a>(
        &mut self,
        bands: Vec<usize>,
        swept: impl Iterator<Item = (f64, &'a [bool])> + Clone,
        nx: usize,
    ) -> Vec<bool> {
        self.adapt(&bands, swept.clone().map(|(busy, _)| busy), nx);
        let mut next = std::mem::take(&mut self.next);
        for (k, (_, live)) in swept.enumerate().take(bands.len() - 1) {
            let (r0, r1) = (bands[k] / nx, bands[k + 1] / nx);
            next[r0..r1].copy_from_slice(&live[r0..r1]);
        }
        self.bands = bands;
        next
    }

    /// The flags of the new state are complete.
    pub(super) fn step_done(&mut self, next: Vec<bool>) {
        self.next = next;
        self.known = true;
    }

    /// Row-aligned bands (particle index boundaries) of `count` threads,
    /// band k holding about `shares[k]` of the rows to compute.
    fn balance(&mut self, bands: &mut Vec<usize>, count: usize, nx: usize) {
        let nz = self.cur.len();
        if count < 2 {
            // One band: the whole lattice, no rows to count.
            bands.clear();
            bands.extend([0, nz * nx]);
            return;
        }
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

/// The lattice row of a particle index, without a division while the
/// indices asked for stay on one row (the particles updated after the
/// sweep come in index order, a row's at a time).
#[derive(Debug, Clone, Copy)]
pub(super) struct RowOf {
    nx: usize,
    row: usize,
    lo: usize,
    hi: usize,
}

impl RowOf {
    pub(super) fn new(nx: usize) -> Self {
        RowOf {
            nx,
            row: 0,
            lo: 0,
            hi: nx,
        }
    }

    /// The row of lattice site `s` (s / nx).
    #[inline(always)]
    pub(super) fn of(&mut self, s: usize) -> usize {
        if s < self.lo || s >= self.hi {
            self.row = s / self.nx;
            self.lo = self.row * self.nx;
            self.hi = self.lo + self.nx;
        }
        self.row
    }
}

/// Whether any row of `live` within `reach` of row r is live.
#[inline(always)]
pub(super) fn near(live: &[bool], r: usize, reach: usize) -> bool {
    let (lo, hi) = (r.saturating_sub(reach), (r + reach + 1).min(live.len()));
    live[lo..hi].iter().any(|&l| l)
}

/// Whether any value is other than +0.
#[inline(always)]
pub(super) fn moved<T: Real>(f: &[T]) -> bool {
    f.iter().fold(0u64, |a, x| a | x.bits()) != 0
}
