//! The report's measurements: plane waves against exact answers, the
//! paper's scene on the ladders (each formulation's linearised form, then
//! the current forms), and each formulation's reference levels
//! (Richardson extrapolation where the ladder converges).

use std::time::Instant;

use anyhow::Result;
use mpscrack::engine::analysis::{harmonics, Gate, Harmonics};
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::verify::{self, Wave};
use mpscrack::engine::{Scene, Simulation};

use super::{
    mm, Plan, CRITERION_DB, CURRENT_FINEST, CURRENT_FINEST_F2, PPW, QUICK_PPW, SAMPLE, WAVELENGTHS,
};

// ---------------------------------------------------------------- plane waves

/// One plane-wave measurement.
#[derive(Debug, Clone)]
pub(super) struct WaveRow {
    pub(super) formulation: i32,
    pub(super) form: GeometricForm,
    pub(super) wave: Wave,
    pub(super) ppw: usize,
    pub(super) exact: f64,
    pub(super) continuum: f64,
    pub(super) speed: verify::PhaseSpeed,
    /// Travelling wave after WAVELENGTHS wavelengths (at the continuum
    /// speed): phase error [rad] and relative L2 errors against the
    /// continuum and the exact wave, the same derived from the phase.
    pub(super) phase: f64,
    pub(super) waveform_continuum: f64,
    pub(super) waveform_exact: f64,
    pub(super) waveform_derived: f64,
    pub(super) ns_per_update: f64,
}

impl WaveRow {
    pub(super) fn err_continuum(&self) -> f64 {
        self.speed.spatial / self.continuum - 1.0
    }
    pub(super) fn err_full(&self) -> f64 {
        self.speed.full / self.continuum - 1.0
    }
    pub(super) fn err_exact(&self) -> f64 {
        self.speed.spatial / self.exact - 1.0
    }
}

fn base_scene(formulation: Formulation, form: GeometricForm) -> Scene {
    let mut s = Scene::paper();
    s.solver.formulation = formulation;
    s.solver.geometry = form;
    s
}

pub(super) fn plane_waves(quick: bool) -> Result<Vec<WaveRow>> {
    let ppws: &[usize] = if quick { &QUICK_PPW } else { &PPW };
    let l0 = 1e-3; // the errors depend on ppw only
    let mut rows = Vec::new();
    for (n, f) in verify::formulations() {
        for form in [GeometricForm::Linearised, GeometricForm::Current] {
            let mut base = base_scene(f, form);
            base.solver.threads = 1;
            // A geometric form the formulation does not offer is left out
            // (the text below only compares forms that ran).
            if base.validate().is_err() {
                continue;
            }
            for wave in Wave::ALL {
                for &ppw in ppws {
                    let scene = verify::strip(&base, wave, ppw, l0);
                    let speed = verify::measure(&scene, wave, ppw)
                        .map_err(|e| anyhow::anyhow!("{wave:?} {ppw} ppw: {e}"))?;
                    let exact = verify::exact_speed(&base, wave);
                    let continuum = verify::continuum_speed(&base, wave);
                    let lambda = ppw as f64 * l0;
                    let run = verify::travelling_wave(
                        &scene,
                        wave,
                        ppw,
                        speed.theta,
                        WAVELENGTHS * lambda,
                        continuum,
                    )
                    .map_err(|e| anyhow::anyhow!("{wave:?} {ppw} ppw: {e}"))?;
                    let phase = (speed.theta / speed.dt - run.k * continuum) * run.time;
                    rows.push(WaveRow {
                        formulation: n,
                        form,
                        wave,
                        ppw,
                        exact,
                        continuum,
                        speed,
                        phase,
                        waveform_continuum: run.error_against(continuum),
                        waveform_exact: run.error_against(exact),
                        waveform_derived: verify::waveform_error_from_phase(phase),
                        ns_per_update: run.seconds_per_particle_step() * 1e9,
                    });
                }
            }
        }
    }
    Ok(rows)
}

// ---------------------------------------------------------------- paper scene

/// One run of the paper's scene.
#[derive(Debug, Clone)]
pub(super) struct Spec {
    pub(super) l0: f64,
    pub(super) crack: bool,
    pub(super) form: GeometricForm,
    pub(super) formulation: (i32, Formulation),
    pub(super) courant: f64,
    pub(super) penalty: f64,
    /// Skip the rows at rest (the default) or compute every row.
    pub(super) skip: bool,
    /// `mesh.spacing = 0`: the engine chooses l0 (`l0` is then what
    /// [`verify::auto_spacing`] says it chooses, for the tables).
    pub(super) auto: bool,
    /// `solver.singlePrecision`.
    pub(super) single: bool,
}

impl Spec {
    pub(super) fn scene(&self) -> Scene {
        let mut s = base_scene(self.formulation.1, self.form);
        s.mesh.spacing = if self.auto { 0.0 } else { self.l0 };
        s.crack.enabled = self.crack;
        s.solver.courant = self.courant;
        s.crack.penalty = self.penalty;
        s.solver.single_precision = self.single;
        s
    }
}

#[derive(Debug, Clone)]
pub(super) struct PaperRun {
    pub(super) spec: Spec,
    pub(super) probe2: Vec<f64>,
    pub(super) particles: usize,
    pub(super) steps: u64,
    pub(super) dt: f64,
    /// Scene set-up (lattice, crack, stability limit) and the stepping [s].
    pub(super) setup: f64,
    pub(super) stepping: f64,
    pub(super) h_a: Harmonics,
    pub(super) h_2: Harmonics,
}

impl PaperRun {
    pub(super) fn total(&self) -> f64 {
        self.setup + self.stepping
    }
    pub(super) fn updates_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.stepping.max(1e-12)
    }
}

/// The probe 2 gate (before its bottom echo, as `fmu paper` uses), or the
/// whole record when the record ends earlier.
pub(super) fn probe2_gate(scene: &Scene, stop: f64) -> Gate {
    let c = (scene.material.C33 / scene.material.density).sqrt();
    match Gate::before_bottom_echo(
        scene.geometry.height,
        scene.probe2.x3,
        c,
        scene.drive.frequency,
    ) {
        Some(g) if g.end <= stop => g,
        _ => Gate::ALL,
    }
}

/// Run one spec; Err(message) if the engine refuses it.
pub(super) fn run_paper(spec: &Spec, stop: f64) -> std::result::Result<PaperRun, String> {
    let scene = spec.scene();
    let start = Instant::now();
    let skip = spec.skip;
    let rec = mpscrack::engine::run::run_with(
        &scene,
        stop,
        SAMPLE,
        |sim| sim.set_skip_at_rest(skip),
        |_| {},
    )
    .map_err(|e| e.to_string())?;
    let total = start.elapsed().as_secs_f64();
    let f0 = scene.drive.frequency;
    let probe_a = rec.probe_u3(0);
    let probe2 = rec.probe_u3(1);
    let h_a = harmonics(&probe_a, 0.0, SAMPLE, f0, Gate::ALL);
    let h_2 = harmonics(&probe2, 0.0, SAMPLE, f0, probe2_gate(&scene, stop));
    let r = PaperRun {
        spec: spec.clone(),
        probe2,
        particles: rec.particles,
        steps: rec.steps,
        dt: rec.dt,
        setup: total - rec.wall_seconds,
        stepping: rec.wall_seconds,
        h_a,
        h_2,
    };
    eprintln!(
        "report: l0 = {} mm{}{} {:?} formulation {} crack {} C = {} k' = {:.4}: {} particles, {} steps, {:.1} s ({:.1} M updates/s); probe 2 h2 {:.2} h3 {:.2} dB",
        spec.l0 * 1e3,
        if spec.auto { " (automatic)" } else { "" },
        if spec.skip { "" } else { " every row" },
        spec.form,
        spec.formulation.0,
        spec.crack,
        spec.courant,
        spec.penalty,
        r.particles,
        r.steps,
        r.total(),
        r.updates_per_second() * 1e-6,
        r.h_2.h2_db,
        r.h_2.h3_db
    );
    Ok(r)
}

/// Relative L2 difference of two records over the probe 2 gate.
pub(super) fn waveform_error(x: &[f64], reference: &[f64], gate: Gate) -> f64 {
    let a = gate.apply(x, 0.0, SAMPLE);
    let b = gate.apply(reference, 0.0, SAMPLE);
    let n = a.len().min(b.len());
    let num: f64 = a[..n]
        .iter()
        .zip(&b[..n])
        .map(|(x, y)| (x - y) * (x - y))
        .sum();
    let den: f64 = b[..n].iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Richardson extrapolation from three values at spacings h, h/2, h/4
/// (coarsest first): Some((extrapolated, observed order)) when the
const MIN_ORDER: f64 = 1.0;

/// A Richardson extrapolation of three rungs if they converge
/// monotonically at an observed order of at least [`MIN_ORDER`], else why
/// not (the reference is then the finest rung).
fn extrapolate(three: [f64; 3]) -> std::result::Result<(f64, f64), String> {
    let [a, b, c] = three;
    match richardson(three) {
        None => Err(format!(
            "non-monotone ({a:.2}, {b:.2}, {c:.2} dB): the finest"
        )),
        Some((_, order)) if order < MIN_ORDER => Err(format!(
            "observed order {order:.2} below {MIN_ORDER} ({a:.2}, {b:.2}, {c:.2} dB): not in \
             the asymptotic range, the finest"
        )),
        Some(x) => Ok(x),
    }
}

/// Richardson extrapolation from three values at spacings h, h/2, h/4
/// (coarsest first): Some((extrapolated, observed order)) when the
/// differences shrink monotonically (same sign, |d2| < |d1|).
fn richardson(q: [f64; 3]) -> Option<(f64, f64)> {
    let d1 = q[1] - q[0];
    let d2 = q[2] - q[1];
    if d2 == 0.0 {
        return Some((q[2], f64::INFINITY));
    }
    let ratio = d1 / d2;
    if ratio.is_nan() || ratio <= 1.0 || ratio.is_infinite() {
        return None;
    }
    Some((q[2] + d2 / (ratio - 1.0), ratio.log2()))
}

/// The four harmonic measures of a run, in table order.
pub(super) const MEASURES: [&str; 4] = [
    "h2 probe 2 (gated)",
    "h3 probe 2 (gated)",
    "h2 probe A",
    "h3 probe A",
];

pub(super) fn measures(r: &PaperRun) -> [f64; 4] {
    [r.h_2.h2_db, r.h_2.h3_db, r.h_a.h2_db, r.h_a.h3_db]
}

/// The reference levels of one formulation: extrapolated where the three
/// finest linearised rungs converge monotonically, else the finest.
#[derive(Debug, Clone)]
pub(super) struct Reference {
    pub(super) values: [f64; 4],
    /// Per measure: Some((order, the three values)) if extrapolated.
    pub(super) how: Vec<RefHow>,
    pub(super) finest_l0: f64,
}

impl Reference {
    /// Whether both probe 2 levels (h2, h3) are the finest rung's own,
    /// not extrapolated.
    pub(super) fn finest_only(&self) -> bool {
        self.how[..2]
            .iter()
            .all(|h| matches!(h, RefHow::Finest { .. }))
    }
}

#[derive(Debug, Clone)]
pub(super) enum RefHow {
    Extrapolated { order: f64, three: [f64; 3] },
    Finest { why: String },
}

fn reference(ladder: &[&PaperRun]) -> Reference {
    let finest = ladder.last().expect("a ladder of at least one rung");
    let mut values = measures(finest);
    let mut how = Vec::new();
    for (m, value) in values.iter_mut().enumerate() {
        if ladder.len() < 3 {
            how.push(RefHow::Finest {
                why: format!("{} rung(s): no extrapolation", ladder.len()),
            });
            continue;
        }
        let n = ladder.len();
        let three = [
            measures(ladder[n - 3])[m],
            measures(ladder[n - 2])[m],
            measures(ladder[n - 1])[m],
        ];
        match extrapolate(three) {
            Ok((ext, order)) => {
                *value = ext;
                how.push(RefHow::Extrapolated { order, three });
            }
            Err(why) => how.push(RefHow::Finest { why }),
        }
    }
    Reference {
        values,
        how,
        finest_l0: finest.spec.l0,
    }
}

/// The coarsest rung of `ladder` (coarse to fine) whose probe 2 levels h2
/// and h3 are within the criterion of `rf`, every finer rung too.
pub(super) fn coarsest_within<'a>(ladder: &[&'a PaperRun], rf: &Reference) -> Option<&'a PaperRun> {
    let within = |r: &PaperRun| {
        (r.h_2.h2_db - rf.values[0]).abs() <= CRITERION_DB
            && (r.h_2.h3_db - rf.values[1]).abs() <= CRITERION_DB
    };
    let mut chosen = None;
    for r in ladder.iter().rev() {
        if within(r) {
            chosen = Some(*r);
        } else {
            break;
        }
    }
    chosen
}

/// Wall time per step of the reference path at `spec` over `steps` steps,
/// and the set-up time.
pub(super) fn time_reference_path(
    spec: &Spec,
    steps: u64,
) -> std::result::Result<(f64, f64), String> {
    let t = Instant::now();
    let mut sim = Simulation::new(&spec.scene(), 0.0).map_err(|e| e.to_string())?;
    let setup = t.elapsed().as_secs_f64();
    let t = Instant::now();
    for _ in 0..steps {
        sim.step_reference();
    }
    Ok((t.elapsed().as_secs_f64() / steps as f64, setup))
}

// ---------------------------------------------------------------- ladders

/// The runs of the paper's scene at the default Courant number and
/// penalty: each formulation's linearised ladder (within the budget), then
/// the current-configuration forms.
pub(super) struct Runs {
    pub(super) runs: Vec<PaperRun>,
    /// Rungs left out by the budget and runs the engine refused, for the
    /// text.
    pub(super) notes: Vec<String>,
    /// The rungs formulation 1's linearised ladder ran [m], coarsest first.
    pub(super) ladder_run: Vec<f64>,
    /// The default Courant number and penalty (what [`Runs::ladder_of`]
    /// selects).
    courant: f64,
    penalty: f64,
}

impl Runs {
    /// Every formulation's linearised ladder, with and without the crack:
    /// a rung whose estimated cost would take the formulation's ladder past
    /// the budget is not run.
    pub(super) fn ladders(plan: &Plan) -> Result<Runs> {
        let opts = plan.opts;
        let f1 = plan.f1;
        let mut runs: Vec<PaperRun> = Vec::new();
        let mut notes: Vec<String> = Vec::new();
        let mut ladder_run: Vec<f64> = Vec::new();
        for &f in &plan.formulations {
            let t_ladder = Instant::now();
            let mut last: Option<(f64, f64)> = None; // (l0, cost of the pair)
            for &l0 in &plan.ladder_all {
                if let Some((lp, cost)) = last {
                    let estimate = cost * (lp / l0).powi(3);
                    let spent = t_ladder.elapsed().as_secs_f64();
                    if spent + estimate > opts.budget {
                        notes.push(format!(
                            "Formulation {}: the rung l0 = {} mm was not run: its estimated {:.0} s \
                             (the previous rung's {:.0} s times (l0 ratio)^3) would take the ladder \
                             to {:.0} s, past the budget of {:.0} s (`--budget-minutes`).",
                            f.0,
                            mm(l0),
                            estimate,
                            cost,
                            spent + estimate,
                            opts.budget
                        ));
                        break;
                    }
                }
                let t = Instant::now();
                for crack in [true, false] {
                    let r = run_paper(
                        &plan.spec(l0, crack, GeometricForm::Linearised, f),
                        plan.stop,
                    )
                    .map_err(|e| anyhow::anyhow!("l0 = {l0}: {e}"))?;
                    runs.push(r);
                }
                last = Some((l0, t.elapsed().as_secs_f64()));
                if f == f1 {
                    ladder_run.push(l0);
                }
            }
        }
        Ok(Runs {
            runs,
            notes,
            ladder_run,
            courant: plan.default_courant,
            penalty: plan.default_penalty,
        })
    }

    /// The current-configuration form on the rungs at or above
    /// CURRENT_FINEST, formulation 2's down to CURRENT_FINEST_F2; a run the
    /// engine refuses becomes a note.
    pub(super) fn current_forms(&mut self, plan: &Plan) {
        let quick = plan.opts.quick;
        let f1 = plan.f1;
        let current_rungs: Vec<f64> = self
            .ladder_run
            .iter()
            .copied()
            .filter(|&l| quick || l >= CURRENT_FINEST * (1.0 - 1e-9))
            .collect();
        // Formulation 2's current form (about 2.5 times its linearised form's
        // time) down to CURRENT_FINEST_F2.
        let current_runs: Vec<(f64, (i32, Formulation))> = plan
            .formulations
            .iter()
            .flat_map(|&f| {
                let finest = if f == f1 {
                    CURRENT_FINEST
                } else {
                    CURRENT_FINEST_F2
                };
                current_rungs
                    .iter()
                    .filter(move |&&l| quick || l >= finest * (1.0 - 1e-9))
                    .map(move |&l| (l, f))
            })
            .collect();
        for &(l0, f) in &current_runs {
            for crack in [true, false] {
                match run_paper(&plan.spec(l0, crack, GeometricForm::Current, f), plan.stop) {
                    Ok(r) => self.runs.push(r),
                    Err(e) => self.notes.push(format!(
                        "Formulation {}'s current form at l0 = {} mm (crack {crack}) was refused: {e}",
                        f.0,
                        mm(l0)
                    )),
                }
            }
        }
    }

    /// One formulation's runs in one form with or without the crack, at the
    /// default Courant number and penalty, coarsest first.
    pub(super) fn ladder_of(
        &self,
        f: (i32, Formulation),
        form: GeometricForm,
        crack: bool,
    ) -> Vec<&PaperRun> {
        let mut v: Vec<&PaperRun> = self
            .runs
            .iter()
            .filter(|r| {
                r.spec.formulation == f
                    && r.spec.form == form
                    && r.spec.crack == crack
                    && r.spec.courant == self.courant
                    && r.spec.penalty == self.penalty
            })
            .collect();
        v.sort_by(|a, b| b.spec.l0.total_cmp(&a.spec.l0));
        v
    }

    /// The reference levels of each formulation, from its linearised
    /// ladder with the crack.
    pub(super) fn references(&self, plan: &Plan) -> Vec<(i32, Reference)> {
        plan.formulations
            .iter()
            .map(|&f| {
                (
                    f.0,
                    reference(&self.ladder_of(f, GeometricForm::Linearised, true)),
                )
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_extrapolates_second_order_and_refuses_non_monotone() {
        // q(h) = 1 + h^2 at h = 4, 2, 1.
        let (ext, p) = richardson([17.0, 5.0, 2.0]).unwrap();
        assert!((ext - 1.0).abs() < 1e-12 && (p - 2.0).abs() < 1e-12);
        assert!(richardson([1.0, 2.0, 1.5]).is_none());
        assert!(richardson([1.0, 2.0, 4.0]).is_none());
        // Monotone but at order log2(1.25) = 0.32: refused.
        assert!(extrapolate([0.0, 5.0, 9.0]).is_err());
        assert!(extrapolate([17.0, 5.0, 2.0]).is_ok());
    }
}
