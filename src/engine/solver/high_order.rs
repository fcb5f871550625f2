//! Formulation 3 in the simulation: its operator and crack faces built
//! from the scene (the operator itself is src/engine/high_order/), and its
//! time step: the accelerations by the interior stencil and the particles'
//! own rows, the contact of eq. (9), eq. (7)-(8) and the drive as for the
//! other formulations.

use super::rest::{moved, RowOf};
use super::*;
use crate::engine::high_order::kernels::{
    stencil_block, ClassRuns, ColumnRuns, Interior, Precision,
};
use crate::engine::high_order::{row_cracks, HighOrder, Layout, Material};

/// Half the order of formulation 3's interior differences (order 2s = 6):
/// the lowest order whose plane waves meet 0.1 % phase error at ten
/// particles per wavelength in every direction (the mixed derivative's
/// error is that of the central difference, k^(2s) / (2s + 1)! (s!)^2).
pub const HIGH_ORDER_S: usize = 3;

/// Formulation 3's operator and the faces of its cracks (one
/// [`CrackFaces`] per crack, laws not yet set), if the scene asks for it.
pub(super) fn high_order_operator(
    s: &Scene,
    lattice: &Lattice,
    cracks: &[&Crack],
) -> Result<Option<(HighOrder, Vec<CrackFaces>)>, EngineError> {
    if s.solver.formulation != Formulation::HighOrder {
        return Ok(None);
    }
    let (nx, nz, l0) = (lattice.nx, lattice.nz, lattice.l0);
    let field = |field: &'static str, message: String| -> EngineError {
        SceneError(vec![FieldError { field, message }]).into()
    };
    let rows = row_cracks(s, cracks, nx, nz, l0)
        .map_err(|e| -> EngineError { SceneError(vec![e]).into() })?;
    let layout = Layout::new(
        nx,
        nz,
        [s.geometry.periodic_x1, s.geometry.periodic_x3],
        &rows,
    )
    .map_err(|e| field("crack.x3", e))?;
    let m = &s.material;
    let material = Material {
        rho: m.density,
        c11: m.C11,
        c13: m.C13,
        c33: m.C33,
        c55: m.C55,
    };
    let op = HighOrder::new(layout, material, l0, HIGH_ORDER_S)
        .map_err(|e| field("solver.formulation", e))?;
    // The faces: each twin (upper face) paired with the particle it
    // doubles (lower face), at distance 0 (the linearised stretch is the
    // relative displacement along the pair's normal, down).
    let mut faces = Vec::with_capacity(cracks.len());
    let mut k = 0;
    for (c, r) in cracks.iter().zip(&rows) {
        let count = r.columns.1 - r.columns.0 + 1;
        let pairs: Vec<ContactPair> = op.layout.faces[k..k + count]
            .iter()
            .map(|&(twin, under)| ContactPair {
                i: twin,
                j: under,
                n: [0.0, -1.0],
                rest: 0.0,
                offset: 0.0,
                gain: 0.0,
                mu: 0.0,
            })
            .collect();
        k += count;
        let line = CrackLine {
            centre: [c.x1, r.row as f64 * l0],
            tangent: [1.0, 0.0],
            normal: [0.0, 1.0],
            length: c.length,
        };
        faces.push(CrackFaces {
            line,
            plus: pairs.iter().map(|p| p.i).collect(),
            minus: pairs.iter().map(|p| p.j).collect(),
            pairs,
        });
    }
    Ok(Some((op, faces)))
}

impl Simulation {
    /// The mass of particle i in units of rho l0^2 (formulation 3's
    /// quadrature weight; 1 for the other formulations).
    #[inline]
    pub(super) fn mass_weight(&self, i: usize) -> f64 {
        self.op.high.as_ref().map_or(1.0, |h| h.weight[i])
    }

    /// The mass weight of a contact pair's spring k' m w / dt^2 (the mean
    /// of its particles' weights; they are equal on full-order lines).
    #[inline]
    pub(super) fn pair_weight(&self, p: &ContactPair) -> f64 {
        match &self.op.high {
            Some(h) => 0.5 * (h.weight[p.i as usize] + h.weight[p.j as usize]),
            None => 1.0,
        }
    }

    /// The lattice site of particle i (a twin's is the particle it
    /// doubles).
    #[inline]
    pub(super) fn site(&self, i: usize) -> usize {
        self.op.high.as_ref().map_or(i, |h| h.layout.site(i))
    }

    /// One time step of formulation 3: in row bands over the worker
    /// threads (balanced by the rows to compute), the rows whose
    /// neighbourhood is not at rest ([`rows_pass`]: the stencil's runs with
    /// eq. (7)-(8), the accelerations of the rows of their own), the others
    /// left at rest; then the twins' rows, the contact, and the update of
    /// the particles with rows of their own.
    ///
    /// Rows at rest: a row whose displacements and velocities, and those
    /// of every row within the operator's reach (`row_reach`), are all +0
    /// gets a = +-0, so v = +0 + dt (+-0) = +0 and u = +0: skipping it and
    /// writing +0 is what the full update computes (bit-identical; the
    /// contact's force, added after, gives the same sums either way).
    pub(super) fn step_high(&mut self) {
        match self.single.take() {
            Some(mut f) => {
                self.step_high_in(&mut f);
                self.single = Some(f);
            }
            None => {
                let mut f = self.take_fields();
                self.step_high_in(&mut f);
                self.put_fields(f);
            }
        }
    }

    /// [`Simulation::step_high`] on the fields `f` (either precision).
    fn step_high_in<T: Precision>(&mut self, f: &mut Fields<T>) {
        let h = self.op.high.as_ref().expect("formulation 3");
        let nx = h.layout.nx;
        let lattice = nx * h.layout.nz;
        let bands = self.live.step_bands(self.bands.len() - 1, nx);
        let (u1, u3) = (&f.u1[..], &f.u3[..]);
        let leap = self.leap().to::<T>();
        let live = &self.live;
        let band = |b0: usize, b1: usize, arrays: [&mut [T]; 6], sc: &mut BandScratch| {
            let started = std::time::Instant::now();
            let [v1, v3, un1, un3, a1, a3] = arrays;
            let (r0, r1) = (b0 / nx, b1 / nx);
            let mut r = r0;
            while r < r1 {
                // A stretch of rows of the same kind.
                let on = live.computes(r);
                let mut e = r + 1;
                while e < r1 && live.computes(e) == on && e - r < CHUNK {
                    e += 1;
                }
                let (p, q) = (r * nx - b0, e * nx - b0);
                if on {
                    rows_pass::<T, true>(
                        h,
                        leap,
                        u1,
                        u3,
                        b0,
                        (r, e),
                        [&mut *v1, &mut *v3, &mut *un1, &mut *un3, &mut *a1, &mut *a3],
                    );
                    for z in r..e {
                        let row = z * nx - b0..(z + 1) * nx - b0;
                        sc.live[z] = moved(&v1[row.clone()])
                            || moved(&v3[row.clone()])
                            || moved(&un1[row.clone()])
                            || moved(&un3[row]);
                    }
                } else {
                    for x in [&mut *un1, &mut *un3, &mut *a1, &mut *a3] {
                        x[p..q].fill(T::default());
                    }
                    sc.live[r..e].fill(false);
                }
                r = e;
            }
            sc.busy = started.elapsed().as_secs_f64();
        };
        // The bands end at the lattice's last row (the twins, beyond it,
        // follow on this thread).
        let arrays = step_arrays!(f);
        match &self.pool {
            Some(p) => p.install(|| par_bands_with(&bands, 0, arrays, &mut self.scratch, &band)),
            None => band(0, lattice, arrays, &mut self.scratch[0]),
        }
        let mut next = self
            .live
            .swept(bands, self.scratch.iter().map(BandScratch::swept), nx);
        let runs = &h.classes.runs;
        let first_twin = runs.partition_point(|r| r.0 < lattice);
        crate::simd::dispatch(ClassRuns {
            stencils: &T::coefficients(h).classes,
            runs: &runs[first_twin..],
            u1: &f.u1,
            u3: &f.u3,
            b0: 0,
            out: [&mut f.a1[..], &mut f.a3[..]],
        });
        self.add_contact_in(f, Contact::Step);
        let h = self.op.high.as_ref().expect("formulation 3");
        let mut row = RowOf::new(nx);
        for &i in &h.rows.irregular {
            let i = i as usize;
            f.un1[i] = leap.advance(f.u1[i], &mut f.v1[i], f.a1[i]);
            f.un3[i] = leap.advance(f.u3[i], &mut f.v3[i], f.a3[i]);
            let bits = f.v1[i].bits() | f.v3[i].bits() | f.un1[i].bits() | f.un3[i].bits();
            next[row.of(h.layout.site(i))] |= bits != 0;
        }
        for &i in &self.driven {
            next[i as usize / nx] = true;
        }
        self.live.step_done(next);
        self.finish_step_in(f);
    }

    /// a = -(rho l0^2 w)^-1 K x for every particle into a1, a3 by the
    /// sweep's kernels over the worker threads (the power iteration's
    /// product; the same bits as [`HighOrder::apply`]).
    pub(super) fn apply_high_fast(&mut self, x1: &[f64], x3: &[f64]) {
        let h = self.op.high.as_ref().expect("formulation 3");
        let nx = h.layout.nx;
        let lattice = nx * h.layout.nz;
        let pass = |b0: usize, b1: usize, arrays: [&mut [f64]; 6]| {
            rows_pass::<f64, false>(
                h,
                Leap {
                    dt: 1.0,
                    floor: 0.0,
                },
                x1,
                x3,
                b0,
                (b0 / nx, b1 / nx),
                arrays,
            );
        };
        over_bands(&self.pool, &self.bands, step_arrays!(self), &pass);
        let runs = &h.classes.runs;
        let first_twin = runs.partition_point(|r| r.0 < lattice);
        crate::simd::dispatch(ClassRuns {
            stencils: &h.double.classes,
            runs: &runs[first_twin..],
            u1: x1,
            u3: x3,
            b0: 0,
            out: [&mut self.a1[..], &mut self.a3[..]],
        });
    }
}

/// Rows a band computes at a time (their state stays in cache for the
/// check of which rows moved).
const CHUNK: usize = 8;

/// Formulation 3 on lattice rows [r0, r1) (band slices from particle b0 of
/// v1, v3, un1, un3, a1, a3): the stencil's runs, with eq. (7)-(8)
/// (`ADVANCE`) or their accelerations into a1, a3, and the accelerations
/// of the rows of their own (runs along rows and up columns).
#[inline(always)]
fn rows_pass<T: Precision, const ADVANCE: bool>(
    h: &HighOrder,
    leap: Leap<T>,
    u1: &[T],
    u3: &[T],
    b0: usize,
    (r0, r1): (usize, usize),
    [v1, v3, un1, un3, a1, a3]: [&mut [T]; 6],
) {
    let nx = h.layout.nx;
    let (p0, p1) = (r0 * nx, r1 * nx);
    let coefficients = T::coefficients(h);
    if let Some(st) = &coefficients.interior {
        let lo = h.runs.partition_point(|r| r.1 <= p0);
        let hi = h.runs.partition_point(|r| r.0 < p1);
        let out = if ADVANCE {
            [v1, v3, un1, un3]
        } else {
            [&mut *a1, &mut *a3, v1, v3]
        };
        crate::simd::dispatch(Runs::<T, ADVANCE> {
            st,
            leap,
            u1,
            u3,
            runs: &h.runs[lo..hi.max(lo)],
            b0,
            out,
        });
    }
    let runs = &h.classes.runs;
    let lo = runs.partition_point(|r| r.1 <= p0);
    let hi = runs.partition_point(|r| r.0 < p1);
    crate::simd::dispatch(ClassRuns {
        stencils: &coefficients.classes,
        runs: &runs[lo..hi.max(lo)],
        u1,
        u3,
        b0,
        out: [&mut *a1, &mut *a3],
    });
    crate::simd::dispatch(ColumnRuns {
        columns: &h.classes.columns,
        stencils: &coefficients.classes,
        nx,
        rows: (r0, r1),
        u1,
        u3,
        b0,
        out: [a1, a3],
    });
}

/// Particles of a run whose sums stay in registers (one block).
const BLOCK: usize = 8;

/// The stencil's runs of one band, for [`crate::simd::dispatch`]: the
/// accelerations and eq. (7)-(8) into `out` (v1, v3, un1, un3 of the band,
/// from particle `b0`), or without `ADVANCE` the accelerations into its
/// first two (a1, a3).
///
/// The walk over a run (blocks, then single particles) is written out here
/// and in the operator's class kernels rather than shared through a helper
/// taking a closure: the closure body was compiled without the dispatch's
/// target features, and the run took 1.6 times as long (A/B pairs of
/// `ladder 3 0.125`, 2026-12-21).
struct Runs<'a, 'b, T, const ADVANCE: bool> {
    st: &'a Interior<T>,
    leap: Leap<T>,
    u1: &'a [T],
    u3: &'a [T],
    runs: &'a [(usize, usize)],
    b0: usize,
    out: [&'b mut [T]; 4],
}

impl<T: Precision, const ADVANCE: bool> crate::simd::Kernel for Runs<'_, '_, T, ADVANCE> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        // Blocks of one 512-bit register of the precision's lanes: twice
        // the particles in single precision, which spreads the mixed terms'
        // 2s extra columns of a block over twice as many.
        if std::mem::size_of::<T>() == 4 {
            self.walk::<{ 2 * BLOCK }>()
        } else {
            self.walk::<BLOCK>()
        }
    }
}

impl<T: Precision, const ADVANCE: bool> Runs<'_, '_, T, ADVANCE> {
    /// The runs in blocks of W particles, then one at a time.
    #[inline(always)]
    fn walk<const W: usize>(self) {
        let [v1, v3, un1, un3] = self.out;
        for &(a, b) in self.runs {
            let full = (b - a) / W * W;
            let mut i = a;
            while i < b {
                let o = i - self.b0;
                let out = [&mut v1[o..], &mut v3[o..], &mut un1[o..], &mut un3[o..]];
                if i < a + full {
                    run_block::<T, W, ADVANCE>(self.st, self.leap, self.u1, self.u3, i, out);
                    i += W;
                } else {
                    run_block::<T, 1, ADVANCE>(self.st, self.leap, self.u1, self.u3, i, out);
                    i += 1;
                }
            }
        }
    }
}

/// W particles from a: the stencil's accelerations ([`stencil_block`]),
/// then v += dt a, u_next = u + dt v (without `ADVANCE`: a into the
/// first two outputs).
#[inline(always)]
fn run_block<T: Precision, const W: usize, const ADVANCE: bool>(
    st: &Interior<T>,
    leap: Leap<T>,
    u1: &[T],
    u3: &[T],
    a: usize,
    [v1, v3, un1, un3]: [&mut [T]; 4],
) {
    let (x, z) = stencil_block::<T, W>(st, a, u1, u3);
    if !ADVANCE {
        v1[..W].copy_from_slice(&x);
        v3[..W].copy_from_slice(&z);
        return;
    }
    let (c1, c3) = (&u1[a..a + W], &u3[a..a + W]);
    let (v1, v3, un1, un3) = (&mut v1[..W], &mut v3[..W], &mut un1[..W], &mut un3[..W]);
    for k in 0..W {
        un1[k] = leap.advance(c1[k], &mut v1[k], x[k]);
        un3[k] = leap.advance(c3[k], &mut v3[k], z[k]);
    }
}
