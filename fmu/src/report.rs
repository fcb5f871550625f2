//! `fmu report`: the accuracy/speed report (docs/accuracy-speed.md and
//! its figures): plane waves against exact answers, a resolution ladder of
//! the paper's scene with and without the crack, a Courant study of the
//! contact, both geometric forms, and the defaults chosen from them.
//!
//! Every number in the written markdown is formatted from a measurement of
//! this run; nothing is copied in by hand.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use mpscrack::engine::analysis::{harmonics, Gate, Harmonics};
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::verify::{self, Wave};
use mpscrack::engine::{Scene, Simulation};
use plotters::prelude::*;

/// The FMU's DefaultExperiment communication step and stop time: the
/// records are sampled as an FMU user sees them.
/// The start of every marker the report fills in once it is complete
/// (braces and a name: text that occurs in no table, prose or processor
/// name, unlike a single character such as '@').
pub const MARKER: &str = "{{report:";
/// Where the total wall time goes.
const TOTAL: &str = "{{report:total}}";
/// Where the defaults section goes (computed after the sections it cites).
const DEFAULTS: &str = "{{report:defaults}}";

const SAMPLE: f64 = model_description::DEFAULT_STEP_SIZE;
const STOP: f64 = model_description::DEFAULT_STOP_TIME;

/// The full ladder of the paper's scene [m], coarsest first.
const LADDER: [f64; 4] = [0.5e-3, 0.25e-3, 0.125e-3, 0.0625e-3];
/// The quick ladder (`--quick`) and its stop time [s] (after the probe 2
/// gate, so the gate is exercised).
const QUICK_LADDER: [f64; 2] = [1.0e-3, 0.5e-3];
const QUICK_STOP: f64 = 45e-6;
/// The current-configuration form runs the rungs at or above this spacing.
const CURRENT_FINEST: f64 = 0.125e-3;
/// Formulation 2's current form (the Green-Lagrange energy) down to this.
const CURRENT_FINEST_F2: f64 = 0.25e-3;
/// The Courant study: its spacing (the FMU default's rung if in the ladder)
/// and Courant numbers.
const COURANTS: [f64; 5] = [0.1, 0.2, 0.3, 0.6, 1.0];
/// Plane waves: particles per wavelength, and the travelled distance in
/// wavelengths for the waveform error.
const PPW: [usize; 4] = [5, 10, 20, 40];
const QUICK_PPW: [usize; 2] = [5, 10];
const WAVELENGTHS: f64 = 10.0;
/// The accuracy criterion on the harmonic levels [dB].
const CRITERION_DB: f64 = 1.0;
/// Steps of the reference (per-interaction-list) path timed for the
/// "before" figure.
const REFERENCE_STEPS: u64 = 200;
const QUICK_REFERENCE_STEPS: u64 = 20;

/// What `fmu report` runs.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    /// The finest spacing of the paper-scene ladder [m].
    pub finest: f64,
    /// The development / smoke-test version: two coarse rungs, short runs.
    pub quick: bool,
    /// Wall-time budget of the linearised ladder [s]: a rung whose estimated
    /// cost would take the ladder past it is not run (and the report says
    /// so).
    pub budget: f64,
}

impl Options {
    fn command(&self) -> String {
        let mut s = format!(
            "cargo run --profile tool -p fmu -- report --out {} --finest {:e} --budget-minutes {}",
            self.out.display(),
            self.finest,
            self.budget / 60.0
        );
        if self.quick {
            s.push_str(" --quick");
        }
        s
    }
}

// ---------------------------------------------------------------- plane waves

/// One plane-wave measurement.
#[derive(Debug, Clone)]
struct WaveRow {
    formulation: i32,
    form: GeometricForm,
    wave: Wave,
    ppw: usize,
    exact: f64,
    continuum: f64,
    speed: verify::PhaseSpeed,
    /// Travelling wave after WAVELENGTHS wavelengths (at the continuum
    /// speed): phase error [rad] and relative L2 errors against the
    /// continuum and the exact wave, the same derived from the phase.
    phase: f64,
    waveform_continuum: f64,
    waveform_exact: f64,
    waveform_derived: f64,
    ns_per_update: f64,
}

impl WaveRow {
    fn err_continuum(&self) -> f64 {
        self.speed.spatial / self.continuum - 1.0
    }
    fn err_full(&self) -> f64 {
        self.speed.full / self.continuum - 1.0
    }
    fn err_exact(&self) -> f64 {
        self.speed.spatial / self.exact - 1.0
    }
}

fn base_scene(formulation: Formulation, form: GeometricForm) -> Scene {
    let mut s = Scene::paper();
    s.solver.formulation = formulation;
    s.solver.geometry = form;
    s
}

fn plane_waves(quick: bool) -> Result<Vec<WaveRow>> {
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
struct Spec {
    l0: f64,
    crack: bool,
    form: GeometricForm,
    formulation: (i32, Formulation),
    courant: f64,
    penalty: f64,
    /// Skip the rows at rest (the default) or compute every row.
    skip: bool,
    /// `mesh.spacing = 0`: the engine chooses l0 (`l0` is then what
    /// [`verify::auto_spacing`] says it chooses, for the tables).
    auto: bool,
    /// `solver.singlePrecision`.
    single: bool,
}

impl Spec {
    fn scene(&self) -> Scene {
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
struct PaperRun {
    spec: Spec,
    probe2: Vec<f64>,
    particles: usize,
    steps: u64,
    dt: f64,
    /// Scene set-up (lattice, crack, stability limit) and the stepping [s].
    setup: f64,
    stepping: f64,
    h_a: Harmonics,
    h_2: Harmonics,
}

impl PaperRun {
    fn total(&self) -> f64 {
        self.setup + self.stepping
    }
    fn updates_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.stepping.max(1e-12)
    }
}

/// The probe 2 gate (before its bottom echo, as `fmu paper` uses), or the
/// whole record when the record ends earlier.
fn probe2_gate(scene: &Scene, stop: f64) -> Gate {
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
fn run_paper(spec: &Spec, stop: f64) -> std::result::Result<PaperRun, String> {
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
fn waveform_error(x: &[f64], reference: &[f64], gate: Gate) -> f64 {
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
/// differences shrink monotonically (same sign, |d2| < |d1|).
/// The observed order below which three rungs are taken as outside the
/// asymptotic range (the schemes are second order): no extrapolation.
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
const MEASURES: [&str; 4] = [
    "h2 probe 2 (gated)",
    "h3 probe 2 (gated)",
    "h2 probe A",
    "h3 probe A",
];

fn measures(r: &PaperRun) -> [f64; 4] {
    [r.h_2.h2_db, r.h_2.h3_db, r.h_a.h2_db, r.h_a.h3_db]
}

/// The reference levels of one formulation: extrapolated where the three
/// finest linearised rungs converge monotonically, else the finest.
#[derive(Debug, Clone)]
struct Reference {
    values: [f64; 4],
    /// Per measure: Some((order, the three values)) if extrapolated.
    how: Vec<RefHow>,
    finest_l0: f64,
}

impl Reference {
    /// Whether both probe 2 levels (h2, h3) are the finest rung's own,
    /// not extrapolated.
    fn finest_only(&self) -> bool {
        self.how[..2]
            .iter()
            .all(|h| matches!(h, RefHow::Finest { .. }))
    }
}

#[derive(Debug, Clone)]
enum RefHow {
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

// ---------------------------------------------------------------- machine

fn machine() -> String {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let date = std::process::Command::new("date")
        .args(["-u", "+%Y-%m-%d %H:%M UTC"])
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown date".into());
    format!("{cores} cores (nproc), {cpu}, {date}")
}

// ---------------------------------------------------------------- plots

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error + Send + Sync>>;

const RED: RGBColor = RGBColor(200, 30, 30);
const BLUE: RGBColor = RGBColor(30, 70, 200);
const GREEN: RGBColor = RGBColor(20, 140, 60);
const ORANGE: RGBColor = RGBColor(220, 120, 0);
const GREY: RGBColor = RGBColor(110, 110, 110);
const PALETTE: [RGBColor; 5] = [RED, BLUE, GREEN, ORANGE, GREY];

/// A log axis range covering the positive values, padded.
fn log_range(v: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = v
        .filter(|x| *x > 0.0 && x.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return 0.1..10.0;
    }
    let lo = 10f64.powf((lo / 1.2).log10().floor());
    let hi = 10f64.powf((hi * 1.2).log10().ceil()).max(lo * 10.0);
    lo..hi
}

/// A series on a log-log chart: points (x, y), its colour, whether to use
/// triangles (else circles), and its label.
struct Series {
    pts: Vec<(f64, f64)>,
    colour: RGBColor,
    triangle: bool,
    label: String,
}

/// One log-log panel of series, with optional horizontal lines (value,
/// label).
#[allow(clippy::too_many_arguments)]
fn loglog_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    hlines: &[(f64, String)],
    legend: SeriesLabelPosition,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let xr = log_range(series.iter().flat_map(|s| s.pts.iter().map(|p| p.0)));
    let yr = log_range(
        series
            .iter()
            .flat_map(|s| s.pts.iter().map(|p| p.1))
            .chain(hlines.iter().map(|h| h.0)),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.clone().log_scale(), yr.log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style(("sans-serif", 20))
        .label_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (v, label) in hlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(xr.start, *v), (xr.end, *v)],
                8,
                6,
                BLACK.stroke_width(1),
            ))?
            .label(label.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 25, y)], BLACK));
    }
    for s in series {
        let pts: Vec<(f64, f64)> = s
            .pts
            .iter()
            .copied()
            .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
            .collect();
        if pts.is_empty() {
            continue;
        }
        let col = s.colour;
        chart.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?;
        let tri = s.triangle;
        if tri {
            chart.draw_series(
                pts.iter()
                    .map(|&p| TriangleMarker::new(p, 7, col.filled()).into_dyn()),
            )?
        } else {
            chart.draw_series(
                pts.iter()
                    .map(|&p| Circle::new(p, 6, col.filled()).into_dyn()),
            )?
        }
        .label(s.label.clone())
        .legend(move |(x, y)| {
            if tri {
                TriangleMarker::new((x + 12, y), 6, col.filled()).into_dyn()
            } else {
                Circle::new((x + 12, y), 5, col.filled()).into_dyn()
            }
        });
    }
    chart
        .configure_series_labels()
        .position(legend)
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// One panel: caption, x and y descriptions, series, horizontal lines.
type Panel<'a> = (String, &'a str, &'a str, Vec<Series>, Vec<(f64, String)>);

fn draw(path: &Path, title: &str, legend: SeriesLabelPosition, panels: &[Panel]) -> Result<()> {
    let run = || -> DrawResult<()> {
        let root = BitMapBackend::new(path, (1400, 700 * panels.len().div_ceil(2) as u32))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 30))?;
        let areas = root.split_evenly((panels.len().div_ceil(2), panels.len().min(2)));
        for (area, (cap, xd, yd, series, hl)) in areas.iter().zip(panels) {
            loglog_panel(area, cap, xd, yd, series, hl, legend.clone())?;
        }
        root.present()?;
        Ok(())
    };
    run().map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))
}

/// Courant study plot: levels against the Courant number (linear axes).
fn draw_courant(path: &Path, rows: &[CourantRow]) -> Result<()> {
    let run = || -> DrawResult<()> {
        let root = BitMapBackend::new(path, (1400, 700)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(
            "Harmonic levels at probe 2 (gated) against the Courant number",
            ("sans-serif", 30),
        )?;
        let vals: Vec<f64> = rows
            .iter()
            .flat_map(|r| [&r.fixed_kp, &r.fixed_k])
            .filter_map(|r| r.as_ref().ok())
            .flat_map(|r| [r.h_2.h2_db, r.h_2.h3_db])
            .collect();
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() {
            ((lo - 2.0).floor(), (hi + 2.0).ceil())
        } else {
            (-60.0, 0.0)
        };
        let cmax = rows.iter().map(|r| r.courant).fold(0.0, f64::max) * 1.05;
        let mut chart = ChartBuilder::on(&root)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..cmax, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("Courant number C (dt = C l0 / c_max)")
            .y_desc("level re f0 [dB]")
            .axis_desc_style(("sans-serif", 20))
            .label_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (h, col) in [(2usize, RED), (3, BLUE)] {
            for fixed_k in [false, true] {
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter_map(|r| {
                        let run = if fixed_k { &r.fixed_k } else { &r.fixed_kp };
                        run.as_ref()
                            .ok()
                            .map(|x| (r.courant, if h == 2 { x.h_2.h2_db } else { x.h_2.h3_db }))
                    })
                    .collect();
                let label = format!(
                    "h{h}, {}",
                    if fixed_k {
                        "k = k' m / dt^2 held fixed"
                    } else {
                        "k' held fixed"
                    }
                );
                if fixed_k {
                    chart
                        .draw_series(DashedLineSeries::new(
                            pts.clone(),
                            8,
                            6,
                            col.stroke_width(2),
                        ))?
                        .label(label)
                        .legend(move |(x, y)| {
                            TriangleMarker::new((x + 12, y), 6, col.filled()).into_dyn()
                        });
                    chart.draw_series(
                        pts.iter()
                            .map(|&p| TriangleMarker::new(p, 7, col.filled()).into_dyn()),
                    )?;
                } else {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?
                        .label(label)
                        .legend(move |(x, y)| Circle::new((x + 12, y), 5, col.filled()).into_dyn());
                    chart.draw_series(
                        pts.iter()
                            .map(|&p| Circle::new(p, 6, col.filled()).into_dyn()),
                    )?;
                }
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
        Ok(())
    };
    run().map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))
}

// ---------------------------------------------------------------- courant

struct CourantRow {
    courant: f64,
    kp_scaled: f64,
    fixed_kp: std::result::Result<PaperRun, String>,
    fixed_k: std::result::Result<PaperRun, String>,
}

// ---------------------------------------------------------------- report

fn form_name(f: GeometricForm) -> &'static str {
    match f {
        GeometricForm::Linearised => "linearised",
        GeometricForm::Current => "current",
    }
}

fn mm(l0: f64) -> String {
    format!("{}", l0 * 1e3)
}

fn pct(x: f64) -> String {
    format!("{:+.3} %", 100.0 * x)
}

fn fmt_order(o: f64) -> String {
    if o.is_finite() {
        format!("{o:.2}")
    } else {
        "-".into()
    }
}

/// `fmu report`.
pub fn report(opts: &Options) -> Result<()> {
    let started = Instant::now();
    let fig_dir = opts.out.join("accuracy-speed");
    std::fs::create_dir_all(&fig_dir).with_context(|| format!("creating {}", fig_dir.display()))?;
    let paper = Scene::paper();
    let default_courant = paper.solver.courant;
    let default_penalty = paper.crack.penalty;
    let default_l0 = paper.mesh.spacing;
    let stop = if opts.quick { QUICK_STOP } else { STOP };
    let ladder_all: Vec<f64> = if opts.quick {
        QUICK_LADDER.to_vec()
    } else {
        LADDER
            .iter()
            .copied()
            .filter(|&l| l >= opts.finest * (1.0 - 1e-9))
            .collect()
    };
    anyhow::ensure!(
        !ladder_all.is_empty(),
        "--finest {} is coarser than the coarsest rung {} m",
        opts.finest,
        LADDER[0]
    );

    // (a) plane waves
    eprintln!("report: plane waves");
    let t_waves = Instant::now();
    let waves = plane_waves(opts.quick)?;
    let waves_seconds = t_waves.elapsed().as_secs_f64();

    // (b) the ladder: formulation 1 linearised first, within the budget.
    let formulations = verify::formulations();
    let f1 = formulations[0];
    let mut runs: Vec<PaperRun> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let mut ladder_run: Vec<f64> = Vec::new();
    let spec = |l0: f64, crack: bool, form: GeometricForm, f: (i32, Formulation)| Spec {
        l0,
        crack,
        form,
        formulation: f,
        courant: default_courant,
        penalty: default_penalty,
        skip: true,
        auto: false,
        single: false,
    };
    for &f in &formulations {
        let t_ladder = Instant::now();
        let mut last: Option<(f64, f64)> = None; // (l0, cost of the pair)
        for &l0 in &ladder_all {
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
                let r = run_paper(&spec(l0, crack, GeometricForm::Linearised, f), stop)
                    .map_err(|e| anyhow::anyhow!("l0 = {l0}: {e}"))?;
                runs.push(r);
            }
            last = Some((l0, t.elapsed().as_secs_f64()));
            if f == f1 {
                ladder_run.push(l0);
            }
        }
    }
    let finest_run = *ladder_run.last().expect("at least one rung");

    // The same rungs of formulation 1's linearised form in single precision.
    let mut single_runs: Vec<PaperRun> = Vec::new();
    for &l0 in &ladder_run {
        for crack in [true, false] {
            let spec = Spec {
                single: true,
                ..spec(l0, crack, GeometricForm::Linearised, f1)
            };
            let r = run_paper(&spec, stop)
                .map_err(|e| anyhow::anyhow!("single precision, l0 = {l0}: {e}"))?;
            single_runs.push(r);
        }
    }

    // The Courant study at the FMU default's spacing if run, else the finest.
    let courant_l0 = if ladder_run.iter().any(|&l| (l - default_l0).abs() < 1e-12) {
        default_l0
    } else {
        finest_run
    };
    let mut courant_rows = Vec::new();
    for &c in &COURANTS {
        let kp_scaled = default_penalty * (c / default_courant).powi(2);
        let mk = |kp: f64| Spec {
            courant: c,
            penalty: kp,
            ..spec(courant_l0, true, GeometricForm::Linearised, f1)
        };
        let fixed_kp = if (c - default_courant).abs() < 1e-12 {
            runs.iter()
                .find(|r| {
                    r.spec.crack
                        && r.spec.l0 == courant_l0
                        && r.spec.form == GeometricForm::Linearised
                        && r.spec.formulation == f1
                })
                .cloned()
                .ok_or_else(|| "missing".to_string())
        } else {
            run_paper(&mk(default_penalty), stop)
        };
        let fixed_k = if (c - default_courant).abs() < 1e-12 {
            fixed_kp.clone()
        } else {
            run_paper(&mk(kp_scaled), stop)
        };
        courant_rows.push(CourantRow {
            courant: c,
            kp_scaled,
            fixed_kp,
            fixed_k,
        });
    }

    // The current-configuration form on the rungs at or above CURRENT_FINEST.
    let current_rungs: Vec<f64> = ladder_run
        .iter()
        .copied()
        .filter(|&l| opts.quick || l >= CURRENT_FINEST * (1.0 - 1e-9))
        .collect();
    // Formulation 2's current form (about 2.5 times its linearised form's
    // time) down to CURRENT_FINEST_F2.
    let current_runs: Vec<(f64, (i32, Formulation))> = formulations
        .iter()
        .flat_map(|&f| {
            let finest = if f == f1 {
                CURRENT_FINEST
            } else {
                CURRENT_FINEST_F2
            };
            current_rungs
                .iter()
                .filter(move |&&l| opts.quick || l >= finest * (1.0 - 1e-9))
                .map(move |&l| (l, f))
        })
        .collect();
    for &(l0, f) in &current_runs {
        for crack in [true, false] {
            match run_paper(&spec(l0, crack, GeometricForm::Current, f), stop) {
                Ok(r) => runs.push(r),
                Err(e) => notes.push(format!(
                    "Formulation {}'s current form at l0 = {} mm (crack {crack}) was refused: {e}",
                    f.0,
                    mm(l0)
                )),
            }
        }
    }

    // References per formulation (its linearised ladder with the crack).
    let ladder_of = |f: (i32, Formulation), form: GeometricForm, crack: bool| -> Vec<&PaperRun> {
        let mut v: Vec<&PaperRun> = runs
            .iter()
            .filter(|r| {
                r.spec.formulation == f
                    && r.spec.form == form
                    && r.spec.crack == crack
                    && r.spec.courant == default_courant
                    && r.spec.penalty == default_penalty
            })
            .collect();
        v.sort_by(|a, b| b.spec.l0.total_cmp(&a.spec.l0));
        v
    };

    // "Before": the reference path (per-interaction lists, as the first
    // version stepped every particle) timed at the chosen rung.
    let refs: Vec<(i32, Reference)> = formulations
        .iter()
        .map(|&f| {
            (
                f.0,
                reference(&ladder_of(f, GeometricForm::Linearised, true)),
            )
        })
        .collect();

    // ------------------------------------------------------------ markdown
    let mut md = String::new();
    let _ = writeln!(md, "# Accuracy against speed\n");
    let _ = writeln!(
        md,
        "Written by `{}` (issue #4); every number below is measured by that command, \
         which rewrites this page and its figures in `{}/accuracy-speed/`. Timings \
         vary with the machine's load; the errors reproduce.\n",
        opts.command(),
        opts.out.display()
    );
    let _ = writeln!(md, "Machine: {}.\n", machine());
    if opts.quick {
        let _ = writeln!(
            md,
            "**Quick version** (`--quick`): a coarse ladder and a {:.0} µs record, for \
             development and the smoke test; its numbers are not the report's.\n",
            stop * 1e6
        );
    }
    let _ = writeln!(
        md,
        "Total wall time of the report: {TOTAL} s (plane waves {waves_seconds:.1} s).\n"
    );
    // defaults section first (computed below), inserted at its marker
    md.push_str(DEFAULTS);
    md.push('\n');

    // --- plane waves
    let _ = writeln!(md, "## (a) Plane waves against exact answers\n");
    let _ = writeln!(
        md,
        "A doubly periodic strip (`mpscrack::engine::verify`: 6 particles across, one \
         wavelength along), Courant number {default_courant}, amplitude 1e-9 m. The phase \
         speed comes from three steps of a standing Fourier mode, which on the periodic \
         lattice is an exact discrete eigenmode: *spatial* is omega / k of the spatial \
         operator alone, *full* theta / (k dt) with the time stepping. The waveform error is \
         **run**, not derived: a travelling wave A sin(k x - omega t), started with the \
         velocity of the discrete mode, is stepped over {WAVELENGTHS} wavelengths (at the \
         formulation's continuum speed) and compared over every particle with the continuum \
         wave and with the exact orthotropic wave (relative L2). The same error derived from \
         the measured phase, 2 |sin(phase/2)|, agrees with the run to {:.1e} (largest \
         difference in the table). The phase error after {WAVELENGTHS} wavelengths is given \
         in radians too, since the L2 error saturates at 2.\n",
        waves
            .iter()
            .map(|w| (w.waveform_continuum - w.waveform_derived).abs())
            .fold(0.0, f64::max)
    );
    let _ = writeln!(
        md,
        "Exact orthotropic speeds: P along x3 sqrt(C33/rho) = {:.1} m/s, P along x1 \
         sqrt(C11/rho) = {:.1} m/s, S along x3 sqrt(C55/rho) = {:.1} m/s. Formulation 1 \
         (the paper's eq. 6) carries shear at sqrt(2 C55/rho) = {:.1} m/s by design: its S \
         rows are measured against that continuum speed and the exact one.\n",
        verify::exact_speed(&paper, Wave::P3),
        verify::exact_speed(&paper, Wave::P1),
        verify::exact_speed(&paper, Wave::S3),
        verify::continuum_speed(&paper, Wave::S3),
    );
    let _ = writeln!(
        md,
        "Formulations in this build: {}.\n",
        formulations
            .iter()
            .map(|f| format!("{} ({:?})", f.0, f.1))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for &(n, _) in &formulations {
        let _ = writeln!(md, "### Formulation {n}, linearised form\n");
        let _ = writeln!(
            md,
            "| wave | ppw | continuum [m/s] | spatial error | order | full error | error against exact | phase after {WAVELENGTHS} λ [rad] | waveform error (continuum) | waveform error (exact) | ns / particle-step |"
        );
        let _ = writeln!(
            md,
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for wave in Wave::ALL {
            let rows: Vec<&WaveRow> = waves
                .iter()
                .filter(|w| {
                    w.formulation == n && w.form == GeometricForm::Linearised && w.wave == wave
                })
                .collect();
            for (i, w) in rows.iter().enumerate() {
                let order = if i > 0 {
                    fmt_order(
                        (rows[i - 1].err_continuum() / w.err_continuum()).log2()
                            / (w.ppw as f64 / rows[i - 1].ppw as f64).log2(),
                    )
                } else {
                    "-".into()
                };
                let _ = writeln!(
                    md,
                    "| {} | {} | {:.1} | {} | {} | {} | {} | {:+.3} | {:.2e} | {:.2e} | {:.1} |",
                    wave.label(),
                    w.ppw,
                    w.continuum,
                    pct(w.err_continuum()),
                    order,
                    pct(w.err_full()),
                    pct(w.err_exact()),
                    w.phase,
                    w.waveform_continuum,
                    w.waveform_exact,
                    w.ns_per_update
                );
            }
        }
        md.push('\n');
        // current against linearised
        let pairs: Vec<(f64, f64)> = waves
            .iter()
            .filter(|w| w.formulation == n && w.form == GeometricForm::Current)
            .filter_map(|c| {
                waves
                    .iter()
                    .find(|l| {
                        l.formulation == n
                            && l.form == GeometricForm::Linearised
                            && l.wave == c.wave
                            && l.ppw == c.ppw
                    })
                    .map(|l| {
                        (
                            (c.speed.spatial / l.speed.spatial - 1.0).abs(),
                            (c.waveform_continuum - l.waveform_continuum).abs(),
                        )
                    })
            })
            .collect();
        let dmax = pairs.iter().map(|p| p.0).fold(0.0, f64::max);
        let wmax = pairs.iter().map(|p| p.1).fold(0.0, f64::max);
        let ns_cur: Vec<f64> = waves
            .iter()
            .filter(|w| w.formulation == n && w.form == GeometricForm::Current)
            .map(|w| w.ns_per_update)
            .collect();
        let ns_lin: Vec<f64> = waves
            .iter()
            .filter(|w| w.formulation == n && w.form == GeometricForm::Linearised)
            .map(|w| w.ns_per_update)
            .collect();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        if ns_cur.is_empty() {
            let _ = writeln!(
                md,
                "Current-configuration form: not available for this formulation.\n"
            );
            continue;
        }
        let _ = writeln!(
            md,
            "Current-configuration form: at 1e-9 m amplitude its phase speeds equal the \
             linearised form's to {dmax:.1e} (relative, largest over the table) and its \
             waveform errors to {wmax:.1e}: the geometric nonlinearity is of the size of the \
             strain, so the table above holds for both forms. It costs {:.0} ns per \
             particle-step on these strips against {:.0} ns for the linearised form (the \
             strips are tiny, so both include per-step overhead; the paper scene's rates \
             are below).\n",
            mean(&ns_cur),
            mean(&ns_lin)
        );
    }
    draw(
        &fig_dir.join("plane_waves.png"),
        "Plane waves: phase speed error against particles per wavelength",
        SeriesLabelPosition::UpperRight,
        &[
            (
                "spatial error |omega/k / c - 1| (c: the formulation's continuum speed)".into(),
                "particles per wavelength",
                "relative phase speed error",
                wave_series(&waves, &formulations, |w| w.err_continuum().abs()),
                vec![],
            ),
            (
                format!("waveform error after {WAVELENGTHS} wavelengths (relative L2, run)"),
                "particles per wavelength",
                "relative L2 error",
                wave_series(&waves, &formulations, |w| w.waveform_continuum),
                vec![],
            ),
        ],
    )?;
    let _ = writeln!(md, "![plane waves](accuracy-speed/plane_waves.png)\n");

    // --- the paper's scene
    let _ = writeln!(md, "## (b) The paper's scene: resolution ladder\n");
    let _ = writeln!(
        md,
        "The paper's scene (`Scene::paper()`: 50 mm x 100 mm, crack 2 mm at x3 = {} mm, 1 MHz \
         5-cycle burst) at Courant {default_courant} and k' = {default_penalty}, stop {:.1} µs, \
         probes sampled every {:.0} ns as the FMU's DefaultExperiment does \
         (`Simulation::advance_to` + `outputs_at`). Levels (dB re f0, at exactly n f0, \
         `analysis::harmonics`): probe 2 gated before its bottom echo (t < {:.2} µs), probe A \
         the whole record. Ladder: {} mm (finest requested {} mm). Threads: all cores; wall \
         times are set-up (lattice, crack, stability limit) plus stepping.\n",
        paper.crack.x3 * 1e3,
        stop * 1e6,
        SAMPLE * 1e9,
        probe2_gate(&paper, stop).end * 1e6,
        ladder_run
            .iter()
            .map(|&l| mm(l))
            .collect::<Vec<_>>()
            .join(", "),
        mm(if opts.quick {
            QUICK_LADDER[1]
        } else {
            opts.finest
        }),
    );
    for n in &notes {
        let _ = writeln!(md, "- {n}");
    }
    if !notes.is_empty() {
        md.push('\n');
    }
    for &(n, ref rf) in &refs {
        let f = *formulations.iter().find(|f| f.0 == n).expect("listed");
        let _ = writeln!(md, "### Formulation {n}: reference levels\n");
        let _ = writeln!(
            md,
            "The reference of each level is a Richardson extrapolation from the three finest \
             linearised rungs where their differences shrink monotonically (observed order \
             p = log2(d1/d2)), else the finest rung (l0 = {} mm). The waveform reference is \
             the finest rung's record.\n",
            mm(rf.finest_l0)
        );
        let _ = writeln!(
            md,
            "| measure | three finest [dB] | observed order | reference [dB] | reference is |"
        );
        let _ = writeln!(md, "|---|---|---:|---:|---|");
        for (m, name) in MEASURES.iter().enumerate() {
            match &rf.how[m] {
                RefHow::Extrapolated { order, three } => {
                    let _ = writeln!(
                        md,
                        "| {name} | {:.2}, {:.2}, {:.2} | {} | {:.2} | extrapolated |",
                        three[0],
                        three[1],
                        three[2],
                        fmt_order(*order),
                        rf.values[m]
                    );
                }
                RefHow::Finest { why } => {
                    let _ = writeln!(md, "| {name} | - | - | {:.2} | {why} |", rf.values[m]);
                }
            }
        }
        md.push('\n');
        let _ = writeln!(md, "### Formulation {n}: every run\n");
        let _ = writeln!(
            md,
            "Δ: the level minus the reference; waveform: relative L2 of probe 2 u3 against \
             the finest linearised run with the same crack setting, over the probe 2 gate.\n"
        );
        let _ = writeln!(
            md,
            "| l0 [mm] | form | crack | particles | steps | dt [ns] | set-up [s] | stepping [s] | M updates/s | h2 p2 [dB] | h3 p2 [dB] | h2 A [dB] | h3 A [dB] | Δh2 p2 | Δh3 p2 | Δh2 A | Δh3 A | waveform p2 |"
        );
        let _ = writeln!(md, "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        for form in [GeometricForm::Linearised, GeometricForm::Current] {
            for crack in [true, false] {
                let finest_ref = ladder_of(f, GeometricForm::Linearised, crack);
                let fr = finest_ref.last().copied();
                for r in ladder_of(f, form, crack) {
                    let v = measures(r);
                    let gate = probe2_gate(&r.spec.scene(), stop);
                    let we = fr.map(|fr| waveform_error(&r.probe2, &fr.probe2, gate));
                    let d = |m: usize| {
                        if crack {
                            format!("{:+.2}", v[m] - rf.values[m])
                        } else {
                            "-".into()
                        }
                    };
                    let _ = writeln!(
                        md,
                        "| {} | {} | {} | {} | {} | {:.3} | {:.2} | {:.1} | {:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} | {} | {} |",
                        mm(r.spec.l0),
                        form_name(form),
                        if crack { "yes" } else { "no" },
                        r.particles,
                        r.steps,
                        r.dt * 1e9,
                        r.setup,
                        r.stepping,
                        r.updates_per_second() * 1e-6,
                        v[0],
                        v[1],
                        v[2],
                        v[3],
                        d(0),
                        d(1),
                        d(2),
                        d(3),
                        match we {
                            Some(w) if w > 0.0 => format!("{w:.2e}"),
                            _ => "0 (reference)".into(),
                        }
                    );
                }
            }
        }
        md.push('\n');
        // observed order of the waveform differences
        let lin = ladder_of(f, GeometricForm::Linearised, true);
        if lin.len() >= 3 {
            let gate = probe2_gate(&paper, stop);
            let n = lin.len();
            let d1 = waveform_error(&lin[n - 3].probe2, &lin[n - 2].probe2, gate);
            let d2 = waveform_error(&lin[n - 2].probe2, &lin[n - 1].probe2, gate);
            // A relative L2 difference near or above 1 is a phase error of
            // half a period or more: saturated, no order to read.
            let order = if d1 < 0.5 && d2 < d1 {
                format!("observed order {}", fmt_order((d1 / d2).log2()))
            } else {
                "no observed order: the coarser difference is saturated (relative L2 \
                 near 1 or above, a phase error of a large part of a period) or the \
                 differences do not fall"
                    .to_string()
            };
            let _ = writeln!(
                md,
                "Waveform convergence (probe 2, with the crack): the difference between \
                 successive rungs falls from {d1:.2e} ({} -> {} mm) to {d2:.2e} ({} -> {} mm): \
                 {order}.\n",
                mm(lin[n - 3].spec.l0),
                mm(lin[n - 2].spec.l0),
                mm(lin[n - 2].spec.l0),
                mm(lin[n - 1].spec.l0),
            );
        }
        // the no-crack floor
        let nc = ladder_of(f, GeometricForm::Linearised, false);
        let wc = ladder_of(f, GeometricForm::Linearised, true);
        let _ = writeln!(
            md,
            "No-crack harmonic floor (linearised) and the crack's margin above it:\n"
        );
        let _ = writeln!(md, "| l0 [mm] | floor h2 p2 | floor h3 p2 | floor h2 A | floor h3 A | margin h2 p2 | margin h3 p2 | margin h2 A | margin h3 A |");
        let _ = writeln!(md, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        for (a, b) in wc.iter().zip(&nc) {
            let (x, y) = (measures(a), measures(b));
            let _ = writeln!(
                md,
                "| {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
                mm(a.spec.l0),
                y[0],
                y[1],
                y[2],
                y[3],
                x[0] - y[0],
                x[1] - y[1],
                x[2] - y[2],
                x[3] - y[3]
            );
        }
        md.push('\n');
    }

    md.push_str(&single_precision_md(
        &ladder_of(f1, GeometricForm::Linearised, true),
        &ladder_of(f1, GeometricForm::Linearised, false),
        &single_runs,
        &refs[0].1,
        probe2_gate(&paper, stop),
    ));

    // plots of the ladder, per formulation
    let rf1 = &refs[0].1;
    for (f, (_, rf)) in formulations.iter().copied().zip(&refs) {
        let suffix = if f == f1 {
            String::new()
        } else {
            format!("-formulation-{}", f.0)
        };
        let mut pareto_h = Vec::new();
        let mut pareto_w = Vec::new();
        let mut conv = Vec::new();
        for (fi, form) in [GeometricForm::Linearised, GeometricForm::Current]
            .into_iter()
            .enumerate()
        {
            let tri = fi == 1;
            let rs = ladder_of(f, form, true);
            let fr = ladder_of(f, GeometricForm::Linearised, true);
            let Some(&fr) = fr.last() else { continue };
            let gate = probe2_gate(&paper, stop);
            for (m, col) in [(0usize, RED), (1, BLUE)] {
                let pts_t: Vec<(f64, f64)> = rs
                    .iter()
                    .map(|r| (r.total(), (measures(r)[m] - rf.values[m]).abs()))
                    .collect();
                let pts_l: Vec<(f64, f64)> = rs
                    .iter()
                    .map(|r| (r.spec.l0 * 1e3, (measures(r)[m] - rf.values[m]).abs()))
                    .collect();
                let label = format!("|Δh{}| probe 2, {}", m + 2, form_name(form));
                pareto_h.push(Series {
                    pts: pts_t,
                    colour: col,
                    triangle: tri,
                    label: label.clone(),
                });
                let order = observed_order(&pts_l);
                conv.push(Series {
                    pts: pts_l,
                    colour: col,
                    triangle: tri,
                    label: format!("{label} (order {})", fmt_order(order)),
                });
            }
            for (m, col) in [(2usize, ORANGE), (3, GREY)] {
                let pts_l: Vec<(f64, f64)> = rs
                    .iter()
                    .map(|r| (r.spec.l0 * 1e3, (measures(r)[m] - rf.values[m]).abs()))
                    .collect();
                let order = observed_order(&pts_l);
                conv.push(Series {
                    pts: pts_l,
                    colour: col,
                    triangle: tri,
                    label: format!(
                        "|Δh{}| probe A, {} (order {})",
                        m,
                        form_name(form),
                        fmt_order(order)
                    ),
                });
            }
            let wt: Vec<(f64, f64)> = rs
                .iter()
                .map(|r| (r.total(), waveform_error(&r.probe2, &fr.probe2, gate)))
                .collect();
            let wl: Vec<(f64, f64)> = rs
                .iter()
                .map(|r| (r.spec.l0 * 1e3, waveform_error(&r.probe2, &fr.probe2, gate)))
                .collect();
            pareto_w.push(Series {
                pts: wt,
                colour: GREEN,
                triangle: tri,
                label: format!("probe 2 waveform, {}", form_name(form)),
            });
            let order = observed_order(&wl);
            conv.push(Series {
                pts: wl.iter().map(|&(l, e)| (l, e * 10.0)).collect(),
                colour: GREEN,
                triangle: tri,
                label: format!(
                    "probe 2 waveform x 10 [1], {} (order {})",
                    form_name(form),
                    fmt_order(order)
                ),
            });
        }
        draw(
        &fig_dir.join(format!("pareto{suffix}.png")),
        &format!("Formulation {}, paper's scene, crack: error against wall time (circles linearised, triangles current form)", f.0),
        SeriesLabelPosition::UpperRight,
        &[
            (
                "harmonic levels at probe 2 against the reference".into(),
                "wall time per run [s]",
                "|Δ level| [dB]",
                pareto_h,
                vec![(CRITERION_DB, format!("{CRITERION_DB} dB"))],
            ),
            (
                "probe 2 u3 waveform against the finest run (relative L2)".into(),
                "wall time per run [s]",
                "relative L2 error",
                pareto_w,
                vec![],
            ),
        ],
    )?;
        draw(
        &fig_dir.join(format!("convergence{suffix}.png")),
        &format!("Formulation {}, paper's scene with the crack: error against l0 (observed order: slope of the two finest points)", f.0),
        SeriesLabelPosition::UpperLeft,
        &[(
            "harmonic levels [dB] and probe 2 waveform error x 10 [1]".into(),
            "l0 [mm]",
            "error",
            conv,
            vec![(CRITERION_DB, format!("{CRITERION_DB} dB"))],
        )],
    )?;
        let _ = writeln!(md, "Formulation {}:\n", f.0);
        let _ = writeln!(
            md,
            "![Pareto, formulation {}](accuracy-speed/pareto{suffix}.png)\n",
            f.0
        );
        let _ = writeln!(
            md,
            "![convergence, formulation {}](accuracy-speed/convergence{suffix}.png)\n",
            f.0
        );
    }

    // --- Courant study
    let _ = writeln!(md, "## The Courant number and the penalty stiffness\n");
    let _ = writeln!(
        md,
        "The contact stiffness is k = k' m / dt^2 (eq. 9), so the time step changes it. At \
         l0 = {} mm with the crack, the Courant number C is varied with k' held at \
         {default_penalty} (k changes as 1/C^2) and with the physical k held at the \
         default's (k' = {default_penalty} (C / {default_courant})^2). Δ is against the \
         smallest C with k held fixed.\n",
        mm(courant_l0)
    );
    let base_ref = courant_rows
        .iter()
        .find_map(|r| r.fixed_k.as_ref().ok())
        .map(|r| (r.h_2.h2_db, r.h_2.h3_db, r.spec.courant));
    let _ = writeln!(md, "| C | dt [ns] | k' held: h2 p2 | h3 p2 | h2 A | h3 A | k held (k') | h2 p2 | h3 p2 | h2 A | h3 A | Δh2 p2 (k held) | Δh3 p2 (k held) | wall [s] |");
    let _ = writeln!(
        md,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for row in &courant_rows {
        let cell = |r: &std::result::Result<PaperRun, String>| match r {
            Ok(r) => format!(
                "{:.2} | {:.2} | {:.2} | {:.2}",
                r.h_2.h2_db, r.h_2.h3_db, r.h_a.h2_db, r.h_a.h3_db
            ),
            Err(e) => format!("refused: {} | | |", e.replace('|', "/")),
        };
        let (dh2, dh3) = match (&row.fixed_k, base_ref) {
            (Ok(r), Some(b)) => (
                format!("{:+.2}", r.h_2.h2_db - b.0),
                format!("{:+.2}", r.h_2.h3_db - b.1),
            ),
            _ => ("-".into(), "-".into()),
        };
        let dt = row
            .fixed_kp
            .as_ref()
            .or(row.fixed_k.as_ref())
            .map(|r| format!("{:.3}", r.dt * 1e9))
            .unwrap_or_else(|_| "-".into());
        let wall = row
            .fixed_k
            .as_ref()
            .or(row.fixed_kp.as_ref())
            .map(|r| format!("{:.1}", r.total()))
            .unwrap_or_else(|_| "-".into());
        let _ = writeln!(
            md,
            "| {} | {dt} | {} | {:.4} | {} | {dh2} | {dh3} | {wall} |",
            row.courant,
            cell(&row.fixed_kp),
            row.kp_scaled,
            cell(&row.fixed_k)
        );
    }
    md.push('\n');
    draw_courant(&fig_dir.join("courant.png"), &courant_rows)?;
    let _ = writeln!(md, "![Courant study](accuracy-speed/courant.png)\n");
    // spreads
    let spread = |fixed_k: bool, h: usize| {
        let v: Vec<f64> = courant_rows
            .iter()
            .filter_map(|r| {
                if fixed_k {
                    r.fixed_k.as_ref().ok()
                } else {
                    r.fixed_kp.as_ref().ok()
                }
            })
            .map(|r| if h == 2 { r.h_2.h2_db } else { r.h_2.h3_db })
            .collect();
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let cmin = COURANTS[0];
    let cmax = COURANTS[COURANTS.len() - 1];
    let _ = writeln!(
        md,
        "Over C = {cmin} .. {cmax} the probe 2 levels move by {:.2} dB (h2) and {:.2} dB (h3) \
         with k' held fixed, and by {:.2} dB and {:.2} dB with the physical stiffness k held \
         fixed. {}\n",
        spread(false, 2),
        spread(false, 3),
        spread(true, 2),
        spread(true, 3),
        if spread(true, 2).max(spread(true, 3)) < spread(false, 2).max(spread(false, 3)) {
            "Hold the physical stiffness fixed: when changing `solver.courant`, scale \
             `crack.penalty` by (C_new / C_old)^2 so k = k' m / dt^2 stays the same; with k' \
             held instead, the contact itself changes with the time step."
        } else {
            "Holding k fixed does not make the levels less sensitive to C than holding k' \
             fixed in this study: the time step's own error dominates the contact's."
        }
    );

    // --- choosing the defaults
    let lin1 = ladder_of(f1, GeometricForm::Linearised, true);
    let chosen = coarsest_within(&lin1, rf1);
    let reference_is_finest_only = rf1.finest_only();
    let mut d = String::new();
    let _ = writeln!(d, "## Choosing the defaults\n");
    match chosen {
        Some(r) if !(reference_is_finest_only && r.spec.l0 == rf1.finest_l0) => {
            let speed = r.updates_per_second();
            let _ = writeln!(
                d,
                "**Spacing:** the coarsest rung whose probe 2 levels h2 and h3 (gated) are \
                 within {CRITERION_DB} dB of the reference, with every finer rung also within \
                 it, is **l0 = {} mm** ({} particles): h2 {:.2} dB (reference {:.2}, Δ {:+.2}), \
                 h3 {:.2} dB (reference {:.2}, Δ {:+.2}). One run of the paper's scene at it \
                 takes **{:.1} s** here ({:.1} s set-up, {:.1} s for {} steps, {:.1} M \
                 updates/s).",
                mm(r.spec.l0),
                r.particles,
                r.h_2.h2_db,
                rf1.values[0],
                r.h_2.h2_db - rf1.values[0],
                r.h_2.h3_db,
                rf1.values[1],
                r.h_2.h3_db - rf1.values[1],
                r.total(),
                r.setup,
                r.stepping,
                r.steps,
                speed * 1e-6
            );
            if (r.spec.l0 - default_l0).abs() > 1e-12 {
                let _ = writeln!(
                    d,
                    " The FMU's default mesh.spacing = {} mm {}.",
                    mm(default_l0),
                    if default_l0 > r.spec.l0 {
                        "is coarser than that: it does not meet the criterion"
                    } else {
                        "is finer than needed"
                    }
                );
                if let Some(dr) = lin1.iter().find(|x| (x.spec.l0 - default_l0).abs() < 1e-12) {
                    let _ = writeln!(
                        d,
                        " At the default: h2 Δ {:+.2} dB, h3 Δ {:+.2} dB, {:.1} s per run ({:.2} of the time at {} mm).",
                        dr.h_2.h2_db - rf1.values[0],
                        dr.h_2.h3_db - rf1.values[1],
                        dr.total(),
                        dr.total() / r.total(),
                        mm(r.spec.l0)
                    );
                }
            } else {
                let _ = writeln!(d, " That is the FMU's current default mesh.spacing.");
            }
            // A measure whose reference is the chosen rung itself has a zero
            // Δ by construction: say so.
            for (m, name) in ["h2", "h3"].iter().enumerate() {
                if r.spec.l0 == rf1.finest_l0 && matches!(rf1.how[m], RefHow::Finest { .. }) {
                    let _ = writeln!(
                        d,
                        " (The {name} reference is this rung itself, the finest run: its \
                         Δ is 0 by construction, and the criterion on {name} rests on the \
                         coarser rungs converging towards it, table below.)"
                    );
                }
            }
            let _ = writeln!(d, "\n{}", before_after(r, rf1, &single_runs, opts, stop));
        }
        Some(r) => {
            let _ = writeln!(
                d,
                "Only the finest rung (l0 = {} mm) is within {CRITERION_DB} dB, and it is its \
                 own reference: the ladder does not resolve the criterion. Run with a finer \
                 `--finest`.",
                mm(r.spec.l0)
            );
            let _ = writeln!(
                d,
                "\nAt that rung:\n\n{}",
                before_after(r, rf1, &single_runs, opts, stop)
            );
        }
        None => {
            let _ = writeln!(
                d,
                "No rung is within {CRITERION_DB} dB of the reference on both h2 and h3 at \
                 probe 2: the ladder does not resolve the criterion."
            );
        }
    }
    // Courant choice: the largest C (k held fixed) within the criterion of the smallest.
    if let Some(b) = base_ref {
        let ok: Vec<f64> = courant_rows
            .iter()
            .filter_map(|r| r.fixed_k.as_ref().ok())
            .filter(|r| {
                (r.h_2.h2_db - b.0).abs() <= CRITERION_DB
                    && (r.h_2.h3_db - b.1).abs() <= CRITERION_DB
            })
            .map(|r| r.spec.courant)
            .collect();
        let mut largest = b.2;
        for &c in &COURANTS {
            if ok.contains(&c) {
                largest = c;
            } else if c > b.2 {
                break;
            }
        }
        let _ = writeln!(
            d,
            "\n**Courant number:** at l0 = {} mm with the physical stiffness k held fixed, \
             every C up to **{largest}** keeps h2 and h3 at probe 2 within {CRITERION_DB} dB \
             of C = {}. A larger C shortens the run in proportion (the default C = \
             {default_courant} takes {} steps at that spacing). When changing C, hold k fixed \
             (scale crack.penalty by (C / {default_courant})^2); the default k' = \
             {default_penalty} at C = {default_courant} is the contact stiffness of the \
             paper's k' = {} at Courant 0.3.",
            mm(courant_l0),
            b.2,
            courant_rows
                .iter()
                .find(|r| r.courant == default_courant)
                .and_then(|r| r.fixed_k.as_ref().ok())
                .map(|r| r.steps.to_string())
                .unwrap_or_else(|| "-".into()),
            default_penalty * (0.3 / default_courant).powi(2)
        );
    }
    d.push('\n');
    let mut per_formulation: Vec<(String, i32, Vec<&PaperRun>, &Reference)> = formulations
        .iter()
        .zip(&refs)
        .map(|(&f, (_, rf))| {
            let ladder = ladder_of(f, GeometricForm::Linearised, true);
            (f.0.to_string(), f.0, ladder, rf)
        })
        .collect();
    // Formulation 1 in single precision, against its double-precision
    // reference (the same equations).
    let mut single_crack: Vec<&PaperRun> = single_runs.iter().filter(|r| r.spec.crack).collect();
    single_crack.sort_by(|a, b| b.spec.l0.total_cmp(&a.spec.l0));
    if !single_crack.is_empty() {
        per_formulation.insert(1, ("1, single precision".into(), f1.0, single_crack, rf1));
    }
    d.push_str(&formulations_md(
        &per_formulation,
        probe2_gate(&paper, stop),
    ));
    draw_formulations(
        &fig_dir.join("pareto-formulations.png"),
        &per_formulation,
        probe2_gate(&paper, stop),
    )?;

    let md = md
        .replace(&format!("{DEFAULTS}\n"), &d)
        .replace(TOTAL, &format!("{:.0}", started.elapsed().as_secs_f64()));
    let path = opts.out.join("accuracy-speed.md");
    std::fs::write(&path, &md).with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {} and {}/*.png", path.display(), fig_dir.display());
    Ok(())
}

/// The coarsest rung of `ladder` (coarse to fine) whose probe 2 levels h2
/// and h3 are within the criterion of `rf`, every finer rung too.
fn coarsest_within<'a>(ladder: &[&'a PaperRun], rf: &Reference) -> Option<&'a PaperRun> {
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

/// How a reference level was obtained, in a few words.
fn ref_how(h: &RefHow) -> String {
    match h {
        RefHow::Extrapolated { order, .. } => format!("extrapolated, order {}", fmt_order(*order)),
        RefHow::Finest { .. } => "finest rung".into(),
    }
}

/// The formulations side by side: the time to the criterion on both
/// levels, each against its own converged levels (formulation 1 solves the
/// paper's eq. 6, formulations 2 and 3 the exact orthotropic equations:
/// their limits differ), and the rung it takes.
fn formulations_md(per: &[(String, i32, Vec<&PaperRun>, &Reference)], gate: Gate) -> String {
    let mut d = String::new();
    let _ = writeln!(d, "### The formulations side by side\n");
    let _ = writeln!(
        d,
        "Time to {CRITERION_DB} dB on h2 and h3 at probe 2 (gated), each formulation \
         against its own reference (its converged levels: formulation 1 solves the paper's \
         eq. 6, formulations 2 and 3 the exact orthotropic equations, so their limits \
         differ; the last column gives formulation 1's and 2's levels against formulation \
         3's reference, the exact physics converged). The waveform column is the probe 2 \
         u3 record against the formulation's own finest rung.\n"
    );
    let _ = writeln!(
        d,
        "| formulation | reference h2, h3 [dB] | coarsest rung within {CRITERION_DB} dB | particles | steps | wall [s] | Δh2 | Δh3 | waveform vs own finest | levels against formulation 3's reference |"
    );
    let _ = writeln!(d, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let exact = per.iter().find(|p| p.1 == 3).map(|p| p.3.values);
    for (f, number, ladder, rf) in per {
        let refs = format!(
            "{:.2} ({}), {:.2} ({})",
            rf.values[0],
            ref_how(&rf.how[0]),
            rf.values[1],
            ref_how(&rf.how[1])
        );
        let chosen = coarsest_within(ladder, rf);
        let own = |r: &PaperRun| r.spec.l0 == rf.finest_l0 && rf.finest_only();
        match chosen {
            Some(r) if !own(r) => {
                let finest = ladder.last().expect("a rung");
                let we = waveform_error(&r.probe2, &finest.probe2, gate);
                let vs = match exact {
                    Some(x) if *number != 3 => {
                        format!("{:+.2}, {:+.2}", r.h_2.h2_db - x[0], r.h_2.h3_db - x[1])
                    }
                    _ => "-".into(),
                };
                let _ = writeln!(
                    d,
                    "| {f} | {refs} | {} mm | {} | {} | {:.1} | {:+.2} | {:+.2} | {} | {vs} |",
                    mm(r.spec.l0),
                    r.particles,
                    r.steps,
                    r.total(),
                    r.h_2.h2_db - rf.values[0],
                    r.h_2.h3_db - rf.values[1],
                    if we > 0.0 {
                        pct(we)
                    } else {
                        "0 (finest)".into()
                    },
                );
            }
            _ => {
                let _ = writeln!(
                    d,
                    "| {f} | {refs} | not resolved by the ladder | | | | | | | |"
                );
            }
        }
    }
    let _ = writeln!(
        d,
        "\n![The formulations on the same axes](accuracy-speed/pareto-formulations.png)\n"
    );
    d
}

/// Every formulation's ladder (linearised, with the crack) on the same
/// axes: the larger of |Δh2|, |Δh3| at probe 2 against its own reference,
/// and the probe 2 waveform against its own finest rung, over wall time.
fn draw_formulations(
    path: &Path,
    per: &[(String, i32, Vec<&PaperRun>, &Reference)],
    gate: Gate,
) -> Result<()> {
    let mut levels = Vec::new();
    let mut waves = Vec::new();
    for (k, (f, _, ladder, rf)) in per.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        levels.push(Series {
            pts: ladder
                .iter()
                .map(|r| {
                    let e = (r.h_2.h2_db - rf.values[0])
                        .abs()
                        .max((r.h_2.h3_db - rf.values[1]).abs());
                    (r.total(), e)
                })
                .collect(),
            colour,
            triangle: false,
            label: format!("formulation {f}"),
        });
        if let Some(finest) = ladder.last() {
            waves.push(Series {
                pts: ladder
                    .iter()
                    .map(|r| (r.total(), waveform_error(&r.probe2, &finest.probe2, gate)))
                    .collect(),
                colour,
                triangle: true,
                label: format!("formulation {f}"),
            });
        }
    }
    draw(
        path,
        "The formulations on the same axes: paper's scene with the crack, one point per rung \
         (coarse to fine, left to right)",
        SeriesLabelPosition::UpperRight,
        &[
            (
                "max(|Δh2|, |Δh3|) at probe 2 against its own reference".into(),
                "wall time per run [s]",
                "|Δ level| [dB]",
                levels,
                vec![(CRITERION_DB, format!("{CRITERION_DB} dB"))],
            ),
            (
                "probe 2 u3 waveform against its own finest rung (relative L2)".into(),
                "wall time per run [s]",
                "relative L2 error",
                waves,
                vec![],
            ),
        ],
    )
}

/// The slope of log(error) against log(l0) between the two finest points
/// with a positive error.
fn observed_order(pts: &[(f64, f64)]) -> f64 {
    let p: Vec<&(f64, f64)> = pts.iter().filter(|p| p.1 > 0.0).collect();
    if p.len() < 2 {
        return f64::NAN;
    }
    let (a, b) = (p[p.len() - 2], p[p.len() - 1]);
    (a.1 / b.1).ln() / (a.0 / b.0).ln()
}

/// "Before and after" at the chosen rung `r`: the reference path (timed
/// over a few steps), the fused sweep computing every row, the default
/// (rows at rest skipped), and the automatic spacing (`mesh.spacing = 0`).
fn before_after(
    r: &PaperRun,
    rf: &Reference,
    single: &[PaperRun],
    opts: &Options,
    stop: f64,
) -> String {
    let mut d = String::new();
    let steps = if opts.quick {
        QUICK_REFERENCE_STEPS
    } else {
        REFERENCE_STEPS
    };
    let delta = |x: &PaperRun| (x.h_2.h2_db - rf.values[0], x.h_2.h3_db - rf.values[1]);
    let within = |x: &PaperRun| {
        let (a, b) = delta(x);
        a.abs() <= CRITERION_DB && b.abs() <= CRITERION_DB
    };
    let _ = writeln!(
        d,
        "**Time to {CRITERION_DB} dB on h2 and h3, before and after the optimisations** \
         (probe 2, the paper's scene with the crack; Δ against the reference):\n"
    );
    let _ = writeln!(
        d,
        "| how the run is computed | l0 [mm] | particles | Δh2 p2 [dB] | Δh3 p2 [dB] | wall [s] | times faster than the first |"
    );
    let _ = writeln!(d, "|---|---:|---:|---:|---:|---:|---:|");
    let (dh2, dh3) = delta(r);
    let first = match time_reference_path(&r.spec, steps) {
        Ok((per_step, setup)) => {
            let before = setup + per_step * r.steps as f64;
            let _ = writeln!(
                d,
                "| reference path (`Simulation::step_reference`: per-interaction lists for \
                 every particle, one thread, as the first version stepped; {steps} steps timed \
                 and scaled to {}, plus today's set-up of {setup:.1} s) | {} | {} | {dh2:+.2} \
                 | {dh3:+.2} | {before:.0} (estimated) | 1 |",
                r.steps,
                mm(r.spec.l0),
                r.particles
            );
            Some(before)
        }
        Err(e) => {
            let _ = writeln!(
                d,
                "| reference path: could not be timed ({e}) | | | | | | |"
            );
            None
        }
    };
    let speedup = |t: f64| first.map_or("-".into(), |f| format!("{:.1}", f / t));
    let row = |d: &mut String, what: &str, x: &PaperRun| {
        let (a, b) = delta(x);
        let _ = writeln!(
            d,
            "| {what} | {} | {} | {a:+.2} | {b:+.2} | {:.1} | {} |",
            mm(x.spec.l0),
            x.particles,
            x.total(),
            speedup(x.total())
        );
    };
    match run_paper(
        &Spec {
            skip: false,
            ..r.spec.clone()
        },
        stop,
    ) {
        Ok(x) => row(
            &mut d,
            "fixed stencil, fused sweep, threads, SIMD; every row computed",
            &x,
        ),
        Err(e) => {
            let _ = writeln!(d, "| every row computed: refused ({e}) | | | | | | |");
        }
    }
    row(
        &mut d,
        "the same, rows at rest skipped (the default; bit-identical)",
        r,
    );
    let mut after = r.total();
    // The same in single precision (the single-precision ladder's run).
    if let Some(x) = single
        .iter()
        .find(|x| x.spec.crack && x.spec.l0 == r.spec.l0)
    {
        row(
            &mut d,
            "the same in single precision (`solver.singlePrecision`)",
            x,
        );
        if within(x) {
            after = after.min(x.total());
        }
    }
    // The automatic spacing at the default accuracy and harmonics.
    let mut auto_scene = r.spec.scene();
    auto_scene.mesh.spacing = 0.0;
    let auto = verify::auto_spacing(&auto_scene);
    match auto {
        Ok(a) if !opts.quick => {
            let spec = Spec {
                auto: true,
                l0: a.l0,
                ..r.spec.clone()
            };
            match run_paper(&spec, stop) {
                Ok(x) => {
                    row(
                        &mut d,
                        &format!(
                            "automatic spacing (`mesh.spacing = 0`, mesh.harmonics = {}, \
                             mesh.accuracy = {}), rows at rest skipped",
                            auto_scene.mesh.harmonics, auto_scene.mesh.accuracy
                        ),
                        &x,
                    );
                    let _ = writeln!(d, "\nThe automatic spacing's choice: {}", a.note);
                    if within(&x) {
                        after = after.min(x.total());
                    } else {
                        let _ = writeln!(
                            d,
                            " It is not within {CRITERION_DB} dB on both levels here, so the \
                             time to {CRITERION_DB} dB is the chosen rung's."
                        );
                    }
                }
                Err(e) => {
                    let _ = writeln!(d, "| automatic spacing: refused ({e}) | | | | | | |");
                }
            }
        }
        Ok(a) => {
            let _ = writeln!(
                d,
                "\n(`--quick`: the automatic spacing's run is left out; it would choose: {})",
                a.note
            );
        }
        Err(e) => {
            let _ = writeln!(d, "\n(The automatic spacing failed: {e}.)");
        }
    }
    if let Some(f) = first {
        let _ = writeln!(
            d,
            "\nTime to {CRITERION_DB} dB: **{f:.0} s** before, **{after:.1} s** after \
             ({:.1} times faster). At one spacing the paths give the same levels: the fast \
             path equals the reference path to round-off and skipping is bit-identical (both \
             tested in tests/engine_fastpath.rs). (The first version's set-up was slower \
             too; it is not reproduced here.)",
            f / after
        );
    }
    d
}

/// The single-precision section: each rung of formulation 1's linearised
/// ladder in both precisions (`double_crack`, `double_free` coarsest
/// first, `single` the same rungs), the precision's effect on the levels
/// and the probe 2 waveform beside the discretisation error (the level's
/// distance from the reference, the waveform's from the finest rung).
fn single_precision_md(
    double_crack: &[&PaperRun],
    double_free: &[&PaperRun],
    single: &[PaperRun],
    rf: &Reference,
    gate: Gate,
) -> String {
    let mut d = String::new();
    let _ = writeln!(
        d,
        "### Single precision
"
    );
    let _ = writeln!(
        d,
        "Formulation 1's linearised form with the state in single precision \
         (`solver.singlePrecision = true`: displacements, velocities and accelerations in \
         f32; positions, coefficients, contact, drive and probes in f64) on the same rungs. \
         *precision*: the single-precision run against the double-precision run at the same \
         spacing (largest level difference over h2, h3 at probe 2 and probe A; relative L2 of \
         probe 2 u3 over its gate). *discretisation*: the double-precision run against the \
         reference levels (with the crack; largest |Δ| over the same four) and against the \
         finest rung's waveform.\n"
    );
    let _ = writeln!(
        d,
        "| l0 [mm] | crack | M updates/s f64 | f32 | speed-up | h2 p2 f64 / f32 [dB] | h3 p2 f64 / f32 [dB] | precision: largest level difference [dB] | discretisation: largest |Δ| [dB] | precision: waveform p2 | discretisation: waveform p2 |"
    );
    let _ = writeln!(d, "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut worst: Option<(f64, f64)> = None; // (precision / discretisation) of levels, waveform
    for (ladder, crack) in [(double_crack, true), (double_free, false)] {
        let Some(finest) = ladder.last() else {
            continue;
        };
        for r in ladder.iter() {
            let Some(x) = single
                .iter()
                .find(|x| x.spec.crack == crack && x.spec.l0 == r.spec.l0)
            else {
                continue;
            };
            let (a, b) = (measures(r), measures(x));
            let level = (0..4).map(|m| (a[m] - b[m]).abs()).fold(0.0, f64::max);
            let disc = crack.then(|| {
                (0..4)
                    .map(|m| (a[m] - rf.values[m]).abs())
                    .fold(0.0, f64::max)
            });
            let wave = waveform_error(&x.probe2, &r.probe2, gate);
            let wave_disc = (r.spec.l0 != finest.spec.l0)
                .then(|| waveform_error(&r.probe2, &finest.probe2, gate));
            if let (Some(dl), Some(dw)) = (disc, wave_disc) {
                let ratio = (level / dl, wave / dw);
                worst = Some(worst.map_or(ratio, |w| (w.0.max(ratio.0), w.1.max(ratio.1))));
            }
            let _ = writeln!(
                d,
                "| {} | {} | {:.1} | {:.1} | {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {level:.1e} | {} | {wave:.1e} | {} |",
                mm(r.spec.l0),
                if crack { "yes" } else { "no" },
                r.updates_per_second() * 1e-6,
                x.updates_per_second() * 1e-6,
                x.updates_per_second() / r.updates_per_second(),
                a[0],
                b[0],
                a[1],
                b[1],
                disc.map_or("-".into(), |v| format!("{v:.2}")),
                wave_disc.map_or("- (finest)".into(), |v| format!("{v:.1e}")),
            );
        }
    }
    match worst {
        Some((l, w)) => {
            let _ = writeln!(
                d,
                "\nOn the rungs that have both (with the crack, coarser than the finest), the \
                 precision's effect is at most {l:.1e} of the discretisation error on the \
                 levels and {w:.1e} on the waveform.\n"
            );
        }
        None => {
            let _ = writeln!(
                d,
                "\n(No rung has both a reference and a finer rung: no ratio.)\n"
            );
        }
    }
    d
}

/// Wall time per step of the reference path at `spec` over `steps` steps,
/// and the set-up time.
fn time_reference_path(spec: &Spec, steps: u64) -> std::result::Result<(f64, f64), String> {
    let t = Instant::now();
    let mut sim = Simulation::new(&spec.scene(), 0.0).map_err(|e| e.to_string())?;
    let setup = t.elapsed().as_secs_f64();
    let t = Instant::now();
    for _ in 0..steps {
        sim.step_reference();
    }
    Ok((t.elapsed().as_secs_f64() / steps as f64, setup))
}

fn wave_series(
    waves: &[WaveRow],
    formulations: &[(i32, Formulation)],
    y: impl Fn(&WaveRow) -> f64,
) -> Vec<Series> {
    let mut out = Vec::new();
    for (fi, &(n, _)) in formulations.iter().enumerate() {
        for (wi, wave) in Wave::ALL.into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = waves
                .iter()
                .filter(|w| {
                    w.formulation == n && w.form == GeometricForm::Linearised && w.wave == wave
                })
                .map(|w| (w.ppw as f64, y(w)))
                .collect();
            out.push(Series {
                pts,
                colour: PALETTE[wi % PALETTE.len()],
                triangle: fi % 2 == 1,
                label: format!("{}, formulation {n}", wave.label()),
            });
        }
    }
    out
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

    #[test]
    fn observed_order_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [0.5, 0.25, 0.125]
            .iter()
            .map(|&h| (h, 3.0 * h * h))
            .collect();
        assert!((observed_order(&pts) - 2.0).abs() < 1e-12);
    }
}
