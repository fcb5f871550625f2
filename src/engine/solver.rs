//! The time-stepping simulation: eq. (6) by the MPS operators, symplectic
//! Euler (eq. 7-8), penalty contact on the crack faces (eq. 9), the drive of
//! eq. (10), probes and energy.
//!
//! One step from t_k to t_{k+1} = t_k + dt:
//!
//! 1. (current-configuration form only) the per-interaction coefficients of
//!    eq. (1)-(3) from the current positions r = r0 + u;
//! 2. pass 1, eq. (1): the strains e11 = (grad u1)_1 and e33 = (grad u3)_3
//!    and from them s1 = (C11 - 2 C55) e11 + C13 e33 and
//!    s3 = C13 e11 + (C33 - 2 C55) e33 (the two divergence terms of eq. 6
//!    combined);
//! 3. pass 2, eq. (2)-(3): rho a1 = div(s1 I1) + 2 C55 lap u1 and
//!    rho a3 = div(s3 I3) + 2 C55 lap u3;
//! 4. eq. (9): contact accelerations of the face pairs in penetration;
//! 5. eq. (7): v += dt a; eq. (8): u += dt v; the driven top-face particles
//!    get u3 = u_in(t_{k+1}) exactly.
//!
//! Displacements u = r - r0 are stored, never absolute positions.
//!
//! Formulation 2 (`solver.formulation = 2`, the exact orthotropic
//! equations of src/engine/exact.rs) replaces steps 2-3 by its own two
//! passes (bonds plus remainder stresses); steps 4-5 are the same. Its
//! fixed-stencil sweep is in `solver/exact_step.rs`. In the current
//! configuration formulation 2 is the Green-Lagrange energy of
//! src/engine/hyper.rs (sweep in `solver/hyper_step.rs`; step 1 does not
//! apply: its coefficients stay those of the initial lattice).
//!
//! Formulation 1's default sweep (passes 1 and 2 fused over the rows, rows
//! at rest skipped, AVX2 / AVX-512 by runtime dispatch) is in
//! `solver/fused.rs`. In its linearised form the state may be held in
//! single precision (`solver.singlePrecision`, `Fields<f32>`): the sweep,
//! contact, drive, probes and blow-up check are written for either
//! precision, everything else reads the state through f64 copies.
//!
//! The rooms of this folder: `build.rs` the simulation built from a
//! resolved scene (lattice, crack cut and faces, operator, threads, drive
//! and probes, the time step's check); `contact.rs` eq. (9) and every
//! crack-face law (penalty, gap, closure pressure, roughness, friction, the
//! transition correction) and the face pairs' stiffness; `drive.rs` eq.
//! (10); `probes.rs` the outputs; `stability.rs` the stability limit (power
//! iteration on the linearised operator, the contact's own limit);
//! `state.rs` the saved state and its restore; `diagnostics.rs` energy and
//! the blow-up check; `rest.rs` the rows at rest and the bands' balance;
//! `bands.rs` the worker threads and the parallel passes over row bands;
//! `fused.rs` and `passes.rs` formulation 1's sweeps (fused, and the
//! separate passes), `exact_step.rs` and `hyper_step.rs` formulation 2's,
//! `high_order.rs` formulation 3's; `operator.rs` the operator a simulation
//! steps with (formulation 1's interaction lists, stencil and runs, or
//! formulation 2's or 3's in their place) and the sweep chosen for it once.
//! This file holds the simulation, its accessors and its time loop.
//!
//! The top face inside the transducer aperture has its u3 prescribed at
//! every step: the burst of eq. (10) while it lasts, then 0 (the transducer
//! stays in contact and holds the face still, a rigid boundary for u3);
//! its u1 is free. Outside the aperture the top face is free.

use super::crack::{
    crack_faces, crack_lines, cut_interactions, ContactPair, CrackFaces, CrackLine,
};
use super::exact::ExactOperator;
use super::hyper;
use super::irregular::Irregular;
use super::kernel::{lattice_offsets, n0};
use super::lattice::Lattice;
use super::leap::Leap;
use super::operators::{Mps, Neighbours};
use super::resolve::Resolved;
use super::scene::{
    Crack, DriveMode, FieldError, Formulation, GeometricForm, Geometry, Scene, SceneError,
};
use super::stencil::{
    accelerate_run, accelerate_run_current, bonds, strain_run, strain_run_current, Moduli, Real,
    SRows, Stencil,
};
use std::borrow::Cow;
use std::fmt;
use std::sync::Arc;

/// The six arrays a step's sweep writes (v1, v3, un1, un3, a1, a3) of a
/// simulation or its [`Fields`], as disjoint mutable slices.
macro_rules! step_arrays {
    ($s:expr) => {
        [
            &mut $s.v1[..],
            &mut $s.v3[..],
            &mut $s.un1[..],
            &mut $s.un3[..],
            &mut $s.a1[..],
            &mut $s.a3[..],
        ]
    };
}

mod bands;
mod build;
mod contact;
mod diagnostics;
mod drive;
mod exact_step;
mod fused;
mod high_order;
mod hyper_step;
mod operator;
mod passes;
mod probes;
mod rest;
mod stability;
mod state;

use bands::{over_bands, par_bands_with, runs_in, Workers};
use contact::{contact_law, crack_length_inside, pair_stretch, set_contact, Contact, Transition};
use fused::BandScratch;
use operator::{Operator, Run, Sweep};
use probes::{Listener, ProbeStencil};
use rest::Live;

pub use diagnostics::Energy;
pub use drive::DriveState;
pub use probes::Outputs;
pub use state::State;

/// Steps between two checks for a numerical blow-up.
const BLOWUP_CHECK_INTERVAL: u64 = 32;
/// A particle velocity beyond this fraction of the fastest wave speed
/// c_max is a blow-up: a wave of strain eps moves particles at eps c, so
/// this is a strain of 25 %, far outside the small-strain model, while a
/// crack face that opens wide moves at the wave's particle velocity (a
/// few times 2 pi f A: 250 m/s = 0.03 c_max for the largest drive the
/// scene allows at the paper's spacing).
const BLOWUP_VELOCITY: f64 = 0.25;
/// A displacement beyond this many l0 is a blow-up: particles would pass
/// their neighbours (the crack faces open by a few times the drive
/// amplitude, which is at most 0.05 l0).
const BLOWUP_DISPLACEMENT: f64 = 1.0;
/// A pair counts as in contact for `crack.contactRatio` when it is pressed
/// together by more than this fraction of l0 (the force of eq. 9 acts from
/// any penetration; the threshold keeps round-off-level precursors, 1e-95 m
/// ahead of the wave, from flipping the diagnostic).
pub const CONTACT_REPORT_THRESHOLD: f64 = 1e-10;
/// Power iterations for the stability limit.
const POWER_ITERATIONS: usize = 200;

/// Row bands per worker thread in formulation 2's passes.
const TASKS_PER_THREAD: usize = 4;
/// Time steps above (1 - this) times the computed stability limit are
/// refused: the power iteration approaches the largest eigenvalue from
/// below, so the computed limit is slightly optimistic.
pub const STABILITY_MARGIN: f64 = 0.02;

/// An engine failure.
#[derive(Debug, Clone, PartialEq)]
pub enum EngineError {
    /// Bad scene parameters (each naming its field).
    Scene(SceneError),
    /// The run became unstable.
    BlowUp {
        step: u64,
        time: f64,
        message: String,
    },
    /// A call the simulation cannot honour (e.g. going back in time).
    Usage(String),
}

impl fmt::Display for EngineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EngineError::Scene(e) => write!(f, "{e}"),
            EngineError::BlowUp {
                step,
                time,
                message,
            } => {
                write!(
                    f,
                    "numerical blow-up at step {step} (t = {time:.6e} s): {message}"
                )
            }
            EngineError::Usage(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for EngineError {}

impl From<SceneError> for EngineError {
    fn from(e: SceneError) -> Self {
        EngineError::Scene(e)
    }
}

/// f32 values in f64 (exact).
fn widened(f: &[f32]) -> Vec<f64> {
    f.iter().map(|x| x.wide()).collect()
}

/// `from` into `to` in its precision (exact to f64, rounded to f32).
fn convert<A: Real, B: Real>(from: &[A], to: &mut [B]) {
    for (t, x) in to.iter_mut().zip(from) {
        *t = B::of(x.wide());
    }
}

/// A running simulation of a scene.
#[derive(Clone)]
pub struct Simulation {
    scene: Scene,
    lattice: Lattice,
    op: Operator,
    faces: Option<CrackFaces>,
    dt: f64,
    stability_limit: f64,
    t_start: f64,
    step: u64,
    /// Driven top-face particles.
    driven: Vec<u32>,
    drive: DriveState,
    probes: [ProbeStencil; 2],
    u1: Vec<f64>,
    u3: Vec<f64>,
    v1: Vec<f64>,
    v3: Vec<f64>,
    s1: Vec<f64>,
    s3: Vec<f64>,
    a1: Vec<f64>,
    a3: Vec<f64>,
    /// The displacements of the next step (the fast path writes them while
    /// its pass 2 still reads the current ones).
    un1: Vec<f64>,
    un3: Vec<f64>,
    /// The state in single precision (`solver.singlePrecision`): then the
    /// state itself, and the f64 fields above only scratch and a copy for
    /// the diagnostics ([`Simulation::sync_double`]).
    single: Option<Box<Fields<f32>>>,
    /// The irregular particles in slot-major layout (the stencil path).
    ell: Irregular,
    /// Worker threads (None: one thread).
    pool: Option<Arc<Workers>>,
    /// Particle index boundaries of the threads' row bands.
    bands: Vec<usize>,
    /// The machine's cores (available parallelism).
    cores: usize,
    /// Finer row bands for formulation 2's passes ([`TASKS_PER_THREAD`]
    /// per thread, taken by whichever thread is free: rows cost unequal
    /// amounts, the results do not depend on the layout).
    tasks: Vec<usize>,
    /// Per-band scratch of the fused sweep.
    scratch: Vec<BandScratch>,
    /// The sweep of every step, chosen when built ([`Sweep::of`]).
    sweep: Sweep,
    /// The rows that may be away from rest (the sweeps skip the others).
    live: Live,
    /// Store values below the flush floor as +0 ([`crate::engine::leap`]:
    /// `solver.flushSubnormals`, always in single precision).
    flush: bool,
    /// Outputs at t_{k-1} and t_k, for interpolation at communication times.
    prev: Outputs,
    cur: Outputs,
    /// The running harmonic analysis of the probes' u3 (part of the state).
    listener: Listener,
    /// Advice on the scene as built that changes nothing the user asked
    /// for (coarse spacing, the crack's line on the lattice): logged, not a
    /// warning status.
    advice: Vec<String>,
    /// What the build chose on its own (the automatic spacing), for the
    /// log.
    notes: Vec<String>,
    /// The worker threads chosen and why (`solver.threads`), for the log.
    threads_note: String,
    /// Scratch of the contact: the pairs that changed sides in the last
    /// step.
    transitions: Vec<Transition>,
    /// Friction: each pair's anchor, the tangential relative displacement
    /// at which its tangential spring is unstretched [m].
    slip: Vec<f64>,
    /// Energy dissipated by friction since the start [J/m].
    dissipated: f64,
    /// Formulation 2 in the current configuration (src/engine/hyper.rs):
    /// the first Piola stresses P11, P13, P31, P33 of pass 1 (empty
    /// otherwise).
    piola: [Vec<f64>; 4],
    /// The damping layers of the absorbing faces (None: every face free;
    /// src/engine/boundary.rs).
    absorber: Option<super::boundary::Absorber>,
}

/// The fields that evolve in time, in precision T: displacements u_k,
/// velocities v_{k-1/2}, accelerations and the next displacements (the
/// fast path writes them while its pass 2 still reads the current ones).
#[derive(Debug, Clone, Default)]
struct Fields<T> {
    u1: Vec<T>,
    u3: Vec<T>,
    v1: Vec<T>,
    v3: Vec<T>,
    a1: Vec<T>,
    a3: Vec<T>,
    un1: Vec<T>,
    un3: Vec<T>,
}

impl<T: Real> Fields<T> {
    fn zeros(n: usize) -> Self {
        let z = || vec![T::default(); n];
        Fields {
            u1: z(),
            u3: z(),
            v1: z(),
            v3: z(),
            a1: z(),
            a3: z(),
            un1: z(),
            un3: z(),
        }
    }
}

impl Simulation {
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
    pub fn particles(&self) -> usize {
        self.u1.len()
    }
    /// The internal time step dt [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The largest stable time step of this scene [s], from the largest
    /// eigenvalue of the linearised operator with every contact spring
    /// engaged (k held at k' m / dt^2 of the chosen dt).
    pub fn stability_limit(&self) -> f64 {
        self.stability_limit
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// Time of the current state t_k [s].
    pub fn time(&self) -> f64 {
        self.t_start + self.step as f64 * self.dt
    }
    /// The worker threads the simulation steps on (1: the calling thread).
    pub fn threads(&self) -> usize {
        self.bands.len() - 1
    }
    /// How the worker threads were chosen (`solver.threads`, 0: every
    /// core), for the log.
    pub fn threads_note(&self) -> &str {
        &self.threads_note
    }
    /// What the build chose on its own (the automatic spacing).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }
    /// Advice on the scene as built that changes nothing the user asked
    /// for: fewer particles per wavelength than recommended, a horizontal
    /// crack placed on the line midway between two particle rows.
    pub fn advice(&self) -> &[String] {
        &self.advice
    }
    pub fn faces(&self) -> Option<&CrackFaces> {
        self.faces.as_ref()
    }
    /// Displacements (u1, u3) of every particle [m] (a copy in f64 when
    /// the state is single precision).
    pub fn displacements(&self) -> (Cow<'_, [f64]>, Cow<'_, [f64]>) {
        match &self.single {
            Some(f) => (Cow::Owned(widened(&f.u1)), Cow::Owned(widened(&f.u3))),
            None => (Cow::Borrowed(&self.u1), Cow::Borrowed(&self.u3)),
        }
    }
    /// Velocities (v1, v3) [m/s] (at t_k - dt/2 in the leapfrog sense).
    pub fn velocities(&self) -> (Cow<'_, [f64]>, Cow<'_, [f64]>) {
        match &self.single {
            Some(f) => (Cow::Owned(widened(&f.v1)), Cow::Owned(widened(&f.v3))),
            None => (Cow::Borrowed(&self.v1), Cow::Borrowed(&self.v3)),
        }
    }
    /// Whether the state is held in single precision.
    pub fn single_precision(&self) -> bool {
        self.single.is_some()
    }
    /// Set every displacement and velocity (for tests and initial
    /// conditions; rounded to single precision if the state is).
    pub fn set_fields(&mut self, u1: &[f64], u3: &[f64], v1: &[f64], v3: &[f64]) {
        self.u1.copy_from_slice(u1);
        self.u3.copy_from_slice(u3);
        self.v1.copy_from_slice(v1);
        self.v3.copy_from_slice(v3);
        self.narrow();
        self.live.unknown();
        self.cur = self.measure();
        // At the start the new fields are the first sample of the
        // harmonic analysis; later ones continue it.
        if self.step == 0 {
            self.listen_afresh();
        }
        self.prev = self.cur;
    }

    /// One time step t_k -> t_{k+1}: the fixed-stencil path where the
    /// linearised form allows it, the plain interaction lists otherwise.
    pub fn step(&mut self) {
        self.keep_layer_velocities();
        match self.sweep {
            Sweep::HighOrder => self.step_high(),
            Sweep::Fused => self.step_fused(),
            Sweep::Exact => self.step_exact(),
            Sweep::Hyper => self.step_hyper(),
            Sweep::Passes => self.step_stencil(),
            Sweep::Reference => self.step_reference(),
        }
    }

    /// Store velocities and displacements below the flush floor (1.0e-289
    /// in double, 8.1e-28 in single precision) as +0 (off by default; see
    /// [`crate::engine::leap`]): the numerical precursor far ahead of the
    /// wave then costs no more than the rest.
    pub fn set_flush_subnormals(&mut self, on: bool) {
        self.flush = on;
    }

    /// Whether the sweeps flush subnormal numbers to zero
    /// (`solver.flushSubnormals`, or single precision).
    pub fn flush_subnormals(&self) -> bool {
        self.flush
    }

    /// Let the fused sweep skip the rows whose neighbourhood is exactly at
    /// rest (the default; bit-identical either way) or not (for the tests
    /// and measurements that compare the two).
    #[doc(hidden)]
    pub fn set_skip_at_rest(&mut self, on: bool) {
        self.live.on = on;
    }

    /// The absorbing layers' velocities v_{k-1/2} before a step's sweep
    /// (src/engine/boundary.rs; nothing when every face is free).
    fn keep_layer_velocities(&mut self) {
        if let Some(a) = &mut self.absorber {
            match &self.single {
                Some(f) => a.keep(&f.v1, &f.v3),
                None => a.keep(&self.v1, &self.v3),
            }
        }
    }

    /// Damp the displacement in the absorbing layers as well (the Cerjan
    /// form, for the measurements that compare it; off by default).
    #[doc(hidden)]
    pub fn set_absorb_displacement(&mut self, on: bool) {
        if let Some(a) = &mut self.absorber {
            a.set_displacement(on);
        }
    }

    /// The number of particles in the absorbing layers.
    pub fn absorbing_particles(&self) -> usize {
        self.absorber.as_ref().map_or(0, |a| a.len())
    }

    /// Choose the fused sweep (the default where the lattice allows it)
    /// or the separate passes (for the tests that compare the two);
    /// returns whether the fused sweep is used.
    #[doc(hidden)]
    pub fn set_fused(&mut self, on: bool) -> bool {
        self.sweep = Sweep::of(&self.op, self.single.is_some(), &self.lattice, on);
        self.sweep == Sweep::Fused
    }

    /// One time step by the plain interaction lists of every particle: the
    /// reference implementation of eq. (1)-(10).
    /// In single precision the step is computed in f64 from the state and
    /// rounded back to it.
    pub fn step_reference(&mut self) {
        self.keep_layer_velocities();
        self.sync_double();
        self.reference_acceleration(Contact::Step);
        for i in 0..self.u1.len() {
            self.update(i);
        }
        self.finish_step();
        self.narrow();
    }

    /// Eq. (7) and (8), symplectic Euler, at particle i: v += dt a, then the
    /// next displacement u + dt v.
    #[inline(always)]
    fn update(&mut self, i: usize) {
        let leap = self.leap();
        self.un1[i] = leap.advance(self.u1[i], &mut self.v1[i], self.a1[i]);
        self.un3[i] = leap.advance(self.u3[i], &mut self.v3[i], self.a3[i]);
    }

    /// This step's update: dt and the flush floor (0 unless
    /// `solver.flushSubnormals` or single precision).
    pub(crate) fn leap(&self) -> Leap {
        Leap::new(self.dt, self.flush)
    }

    /// The fields of the state in double precision, taken out of the
    /// simulation for the steps written for either precision
    /// ([`Simulation::put_fields`] puts them back).
    fn take_fields(&mut self) -> Fields<f64> {
        use std::mem::take;
        Fields {
            u1: take(&mut self.u1),
            u3: take(&mut self.u3),
            v1: take(&mut self.v1),
            v3: take(&mut self.v3),
            a1: take(&mut self.a1),
            a3: take(&mut self.a3),
            un1: take(&mut self.un1),
            un3: take(&mut self.un3),
        }
    }

    fn put_fields(&mut self, f: Fields<f64>) {
        (self.u1, self.u3, self.v1, self.v3) = (f.u1, f.u3, f.v1, f.v3);
        (self.a1, self.a3, self.un1, self.un3) = (f.a1, f.a3, f.un1, f.un3);
    }

    /// The drive constraint on the new displacements, then they become the
    /// current ones.
    fn finish_step(&mut self) {
        let mut f = self.take_fields();
        self.finish_step_in(&mut f);
        self.put_fields(f);
    }

    /// [`Simulation::finish_step`] on the fields `f` (either precision).
    fn finish_step_in<T: Real>(&mut self, f: &mut Fields<T>) {
        if let Some(a) = &self.absorber {
            let f = [
                &mut f.u1, &mut f.u3, &mut f.v1, &mut f.v3, &mut f.un1, &mut f.un3,
            ];
            let rows = [Some(self.live.current()), self.live.next_rows()];
            a.damp(f.map(|x| &mut x[..]), rows, self.leap().to::<T>());
        }
        let dt = self.dt;
        let ud = self.drive_at(self.step + 1);
        // The reaction of the plate on the driven face: the sum of m a3 the
        // operator (eq. 6, per unit thickness) gave the driven particles at
        // u_k, before the constraint overrides their motion [N/m], positive
        // when the plate pushes the face along +x3 (outwards).
        let mut force = 0.0;
        for &i in &self.driven {
            let i = i as usize;
            force += self.mass_weight(i) * f.a3[i].wide();
            // The face lands on u_in(t_{k+1}); its velocity is the one that
            // takes it there.
            f.v3[i] = T::of((ud - f.u3[i].wide()) / dt);
            f.un3[i] = T::of(ud);
        }
        let l0 = self.lattice.l0;
        force *= self.scene.material.density * l0 * l0;
        std::mem::swap(&mut f.u1, &mut f.un1);
        std::mem::swap(&mut f.u3, &mut f.un3);
        self.live.advance();
        self.step += 1;
        self.prev = self.cur;
        self.cur = self.measure_in(&f.u1, &f.u3, &f.v1, &f.v3);
        self.cur.drive_u3 = ud;
        self.cur.drive_force = force;
        self.listen();
    }

    /// The acceleration of every particle at the current state, eq. (6)
    /// plus eq. (9), before the drive constraint [m/s^2] (a diagnostic: it
    /// allocates).
    pub fn acceleration(&mut self) -> (Vec<f64>, Vec<f64>) {
        self.sync_double();
        self.reference_acceleration(Contact::Probe);
        (self.a1.clone(), self.a3.clone())
    }

    /// a1, a3 at the current state by the interaction lists: eq. (6) in
    /// the scene's geometric form plus the contact of eq. (9).
    fn reference_acceleration(&mut self, mode: Contact) {
        self.elastic_acceleration();
        self.add_contact(mode);
    }

    /// a1, a3 of the elastic operator at the current state in the scene's
    /// formulation and geometric form (no contact).
    fn elastic_acceleration(&mut self) {
        if self.op.current {
            if let Some(x) = &self.op.exact {
                for p in &mut self.piola {
                    p.resize(self.u1.len(), 0.0);
                }
                hyper::apply(
                    x,
                    &self.op.nb,
                    &self.op.r0,
                    &self.u1,
                    &self.u3,
                    &mut self.piola,
                    &mut self.a1,
                    &mut self.a3,
                );
                return;
            }
            self.op.refresh(&self.u1, &self.u3);
        }
        self.op.apply(
            &self.u1,
            &self.u3,
            &mut self.s1,
            &mut self.s3,
            &mut self.a1,
            &mut self.a3,
        );
    }

    /// Step until the grid time reaches `t_end` (within 1e-6 dt), checking
    /// for a blow-up; `progress` is called with the fraction done every
    /// 1/64th of the way.
    pub fn advance_to(
        &mut self,
        t_end: f64,
        mut progress: impl FnMut(f64),
    ) -> Result<(), EngineError> {
        let remaining = (t_end - self.time()) / self.dt;
        if !remaining.is_finite() {
            return Err(EngineError::Usage(format!(
                "cannot advance to t = {t_end} s"
            )));
        }
        let n = (remaining - 1e-6).ceil().max(0.0) as u64;
        let every = (n / 64).max(1);
        let mut k = 0;
        while k < n {
            let chunk = every.min(n - k);
            self.in_pool(|sim| sim.steps_checked(k, chunk, n))?;
            k += chunk;
            if k.is_multiple_of(every) {
                progress(k as f64 / n as f64);
            }
        }
        Ok(())
    }

    /// Steps k..k + count of a run of n, checking for a blow-up.
    fn steps_checked(&mut self, k: u64, count: u64, n: u64) -> Result<(), EngineError> {
        for j in k..k + count {
            self.step();
            // Every BLOWUP_CHECK_INTERVAL steps the whole field; at the end
            // the outputs the importer gets (a bad output means a bad
            // displacement, which the whole check then finds).
            if self.step.is_multiple_of(BLOWUP_CHECK_INTERVAL)
                || (j + 1 == n && self.outputs_suspect())
            {
                self.check_blowup()?;
            }
        }
        Ok(())
    }

    /// Run `f` on a worker thread of the simulation's pool (directly
    /// without one): the parallel sweeps inside then start on a worker.
    /// From the calling thread each step's sweep was a job handed to a
    /// pool that had fallen asleep (docs/performance.md, change 14).
    fn in_pool<R: Send>(&mut self, f: impl FnOnce(&mut Self) -> R + Send) -> R {
        match self.pool.clone() {
            Some(p) => p.install(|| f(self)),
            None => f(self),
        }
    }

    /// Single precision: the state rounded from the f64 fields u, v.
    fn narrow(&mut self) {
        if let Some(f) = &mut self.single {
            convert(&self.u1, &mut f.u1);
            convert(&self.u3, &mut f.u3);
            convert(&self.v1, &mut f.v1);
            convert(&self.v3, &mut f.v3);
        }
    }

    /// Single precision: the f64 fields u, v set to the state (exactly),
    /// for the diagnostics written in f64 (energy, acceleration).
    fn sync_double(&mut self) {
        if let Some(f) = &self.single {
            convert(&f.u1, &mut self.u1);
            convert(&f.u3, &mut self.u3);
            convert(&f.v1, &mut self.v1);
            convert(&f.v3, &mut self.v3);
        }
    }
}
