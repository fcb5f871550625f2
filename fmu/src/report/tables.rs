//! The report's markdown up to the paper scene's ladder: the header, the
//! plane waves against exact answers, and per formulation its reference
//! levels, every run, the waveform's convergence and the no-crack floor.

use std::fmt::Write as _;

use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::verify::{self, Wave};

use super::measure::{
    measures, probe2_gate, waveform_error, RefHow, Reference, Runs, WaveRow, MEASURES,
};
use super::{
    fmt_order, form_name, mm, pct, Plan, DEFAULTS, QUICK_LADDER, SAMPLE, TOTAL, WAVELENGTHS,
};

// ---------------------------------------------------------------- header

/// The title, the command and machine, and the markers of the total wall
/// time and of the defaults section (filled in at the end).
pub(super) fn header(plan: &Plan, waves_seconds: f64) -> String {
    let opts = plan.opts;
    let stop = plan.stop;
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
    // defaults section first (computed last), inserted at its marker
    md.push_str(DEFAULTS);
    md.push('\n');
    md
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

// ---------------------------------------------------------------- plane waves

/// Section (a): the method, the exact speeds, and per formulation its
/// table and the current form against the linearised.
pub(super) fn plane_waves(plan: &Plan, waves: &[WaveRow]) -> String {
    let default_courant = plan.default_courant;
    let paper = &plan.paper;
    let formulations = &plan.formulations;
    let mut md = String::new();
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
        verify::exact_speed(paper, Wave::P3),
        verify::exact_speed(paper, Wave::P1),
        verify::exact_speed(paper, Wave::S3),
        verify::continuum_speed(paper, Wave::S3),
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
    for &(n, _) in formulations {
        wave_table(&mut md, n, waves);
        current_form_note(&mut md, n, waves);
    }
    md
}

/// One formulation's plane-wave table (linearised form).
fn wave_table(md: &mut String, n: i32, waves: &[WaveRow]) {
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
            .filter(|w| w.formulation == n && w.form == GeometricForm::Linearised && w.wave == wave)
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
}

/// The current-configuration form against the linearised one (current
/// against linearised): their largest differences and their costs, or
/// that the formulation has none.
fn current_form_note(md: &mut String, n: i32, waves: &[WaveRow]) {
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
        return;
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

// ---------------------------------------------------------------- the ladder

/// Section (b): the scene and the ladder run, the notes, and per
/// formulation its reference levels, every run, the waveform's
/// convergence and the no-crack floor.
pub(super) fn ladder(plan: &Plan, runs: &Runs, refs: &[(i32, Reference)]) -> String {
    let opts = plan.opts;
    let paper = &plan.paper;
    let stop = plan.stop;
    let default_courant = plan.default_courant;
    let default_penalty = plan.default_penalty;
    let ladder_run = &runs.ladder_run;
    let notes = &runs.notes;
    let mut md = String::new();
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
        probe2_gate(paper, stop).end * 1e6,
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
    for n in notes {
        let _ = writeln!(md, "- {n}");
    }
    if !notes.is_empty() {
        md.push('\n');
    }
    for &(n, ref rf) in refs {
        let f = *plan.formulations.iter().find(|f| f.0 == n).expect("listed");
        references_table(&mut md, n, rf);
        every_run_table(&mut md, plan, runs, f, rf);
        waveform_convergence(&mut md, plan, runs, f);
        floor_table(&mut md, runs, f);
    }
    md
}

/// One formulation's reference levels: how each was obtained.
fn references_table(md: &mut String, n: i32, rf: &Reference) {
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
}

/// Every run of one formulation: its levels, their Δ against the
/// reference and its waveform against the finest linearised run.
fn every_run_table(
    md: &mut String,
    plan: &Plan,
    runs: &Runs,
    f: (i32, Formulation),
    rf: &Reference,
) {
    let n = f.0;
    let stop = plan.stop;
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
    let _ = writeln!(
        md,
        "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for form in [GeometricForm::Linearised, GeometricForm::Current] {
        for crack in [true, false] {
            let finest_ref = runs.ladder_of(f, GeometricForm::Linearised, crack);
            let fr = finest_ref.last().copied();
            for r in runs.ladder_of(f, form, crack) {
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
}

/// The observed order of the waveform differences (the three finest
/// linearised rungs with the crack).
fn waveform_convergence(md: &mut String, plan: &Plan, runs: &Runs, f: (i32, Formulation)) {
    let (paper, stop) = (&plan.paper, plan.stop);
    let lin = runs.ladder_of(f, GeometricForm::Linearised, true);
    if lin.len() >= 3 {
        let gate = probe2_gate(paper, stop);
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
}

/// The no-crack floor (linearised) and the crack's margin above it.
fn floor_table(md: &mut String, runs: &Runs, f: (i32, Formulation)) {
    let nc = runs.ladder_of(f, GeometricForm::Linearised, false);
    let wc = runs.ladder_of(f, GeometricForm::Linearised, true);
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
