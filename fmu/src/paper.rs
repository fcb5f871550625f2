//! `fmu paper`: the paper's comparison, with and without the crack, through
//! the FMU: waveforms (fig2_waveform.png), spectra (fig3_spectrum.png) and
//! the harmonic levels (harmonics.md).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use indicatif::{MultiProgress, ProgressBar};
use mpscrack::engine::analysis::normalised_spectrum;
use plotters::prelude::*;

use crate::runner::{self, Assignment, Experiment, Levels, Run, Summary};
use crate::snapshots::{self, Frames, Recorder, Snapshots};

/// The two cases, in plotting order.
pub const CASES: [(&str, bool); 2] = [("with_crack", true), ("without_crack", false)];

/// The analysed records: (output, short label).
pub const PROBES: [(&str, &str); 2] = [("probe.u3", "probe A"), ("probe2.u3", "probe 2")];

/// Upper end of the spectrum plot [Hz] and its resolution.
pub const SPECTRUM_MAX: f64 = 4e6;
pub const SPECTRUM_POINTS: usize = 801;

/// One finished case.
pub struct Case {
    pub dir: &'static str,
    pub crack: bool,
    pub run: Run,
    pub summary: Summary,
}

impl Case {
    fn label(&self) -> &'static str {
        if self.crack {
            "with crack"
        } else {
            "without crack"
        }
    }
    fn levels(&self, output: &str) -> &Levels {
        if output == "probe.u3" {
            &self.summary.probe_u3
        } else {
            &self.summary.probe2_u3
        }
    }
    fn colour(&self) -> RGBColor {
        if self.crack {
            RGBColor(200, 30, 30)
        } else {
            RGBColor(30, 70, 200)
        }
    }
}

/// The paper's method where the user sets nothing else: its eq. (6)
/// (solver.formulation = 1) in double precision. The FMU's defaults solve
/// the exact equations (formulation 3, single precision); `fmu paper`
/// reproduces the paper.
pub const PAPER_METHOD: [(&str, &str); 2] = [
    ("solver.formulation", "1"),
    ("solver.singlePrecision", "false"),
];

/// `--set` values for one case: the user's, then crack.enabled, the
/// paper's method ([`PAPER_METHOD`]) unless the user set it, and unless
/// the user set it, solver.threads = the cores shared between the cases
/// (they run at the same time; results are the same bits for every thread
/// count). Each instance would otherwise take every core, and bands
/// waiting for each other on an oversubscribed machine measured half the
/// speed.
fn case_sets(sets: &[Assignment], crack: bool, cores: usize) -> Vec<Assignment> {
    let mut v: Vec<Assignment> = sets
        .iter()
        .filter(|a| a.name != "crack.enabled")
        .cloned()
        .collect();
    v.push(Assignment {
        name: "crack.enabled".into(),
        value: crack.to_string(),
    });
    for (name, value) in PAPER_METHOD {
        if !sets.iter().any(|a| a.name == name) {
            v.push(Assignment {
                name: name.into(),
                value: value.into(),
            });
        }
    }
    if !sets.iter().any(|a| a.name == "solver.threads") {
        v.push(Assignment {
            name: "solver.threads".into(),
            value: (cores / CASES.len()).max(1).to_string(),
        });
    }
    v
}

/// Runs both cases on two instances of one loaded FMU, in two threads; with
/// `snapshots` on the engine in process instead (as `fmu run
/// --snapshots`), each case's frames in its directory under the options'
/// one, on one colour scale for both cases (the options' clip, else the
/// largest |field| of either), so the frames compare.
pub fn run_cases(
    fmu_path: &Path,
    exp: &Experiment,
    out: &Path,
    snapshots: Option<&Snapshots>,
) -> Result<(Vec<Case>, Vec<Frames>)> {
    if exp.sets.iter().any(|a| a.name == "crack.enabled") {
        eprintln!("note: --set crack.enabled is ignored: `paper` runs both cases");
    }
    let fmu = match snapshots {
        None => Some(runner::open_fmu(fmu_path)?),
        Some(opts) => {
            opts.check(
                exp.stop_time
                    .unwrap_or(model_description::DEFAULT_STOP_TIME),
            )?;
            None
        }
    };
    let mp = MultiProgress::new();
    let bars: Vec<ProgressBar> = CASES
        .iter()
        .map(|(dir, _)| {
            mp.add(
                ProgressBar::new(1)
                    .with_style(runner::bar_style())
                    .with_prefix(*dir),
            )
        })
        .collect();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let runs: Vec<Result<(Run, Option<Recorder>)>> = std::thread::scope(|s| {
        let handles: Vec<_> = CASES
            .iter()
            .zip(&bars)
            .map(|(&(dir, crack), bar)| {
                let exp = Experiment {
                    sets: case_sets(&exp.sets, crack, cores),
                    ..exp.clone()
                };
                let fmu = fmu.as_ref();
                s.spawn(move || {
                    match (fmu, snapshots) {
                        (Some(fmu), _) => runner::simulate(fmu, dir, &exp, bar).map(|r| (r, None)),
                        (None, Some(opts)) => {
                            let mut rec = Recorder::new(
                                opts,
                                opts.dir.join(dir),
                                model_description::DEFAULT_START_TIME,
                            );
                            snapshots::simulate(&exp, bar, &mut rec).map(|r| (r, Some(rec)))
                        }
                        (None, None) => unreachable!("the FMU is loaded without snapshots"),
                    }
                    .with_context(|| format!("case {dir}"))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    });
    let mut cases = Vec::new();
    let mut recorders = Vec::new();
    for (run, &(dir, crack)) in runs.into_iter().zip(&CASES) {
        let (run, rec) = run?;
        let summary = runner::write_outputs(&run, &out.join(dir))?;
        cases.push(Case {
            dir,
            crack,
            run,
            summary,
        });
        recorders.extend(rec);
    }
    let largest = recorders.iter().fold(0.0f64, |m, r| m.max(r.largest()));
    let frames = recorders
        .into_iter()
        .map(|r| r.finish((largest > 0.0).then_some(largest)))
        .collect::<Result<_>>()?;
    Ok((cases, frames))
}

/// The Markdown table of the harmonic levels.
pub fn harmonics_table(cases: &[Case]) -> String {
    let mut s = String::new();
    s.push_str(
        "| probe | case | gate | h2 [dB] | h3 [dB] | band 2f0 max [dB] | band 3f0 max [dB] |\n",
    );
    s.push_str("|---|---|---|---:|---:|---:|---:|\n");
    for (output, label) in PROBES {
        for c in cases {
            let l = c.levels(output);
            let _ = writeln!(
                s,
                "| {label} ({output}) | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
                c.label(),
                l.gate.label(),
                l.h2_db,
                l.h3_db,
                l.band2_max_db,
                l.band3_max_db
            );
        }
    }
    s
}

fn harmonics_md(cases: &[Case]) -> String {
    let c = &cases[0];
    let p = &c.run.parameters;
    let num = |k: &str| p.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let mut s = String::from("# Harmonic levels, with and without the crack\n\n");
    let _ = writeln!(
        s,
        "Levels of u3 at n f0 relative to f0 = {:.3} MHz (unwindowed Fourier transform of the \
         gated record, `mpscrack::engine::analysis::harmonics`); band maxima are the largest \
         level within +-f0/4 of n f0.\n",
        num("drive.frequency") * 1e-6
    );
    let _ = writeln!(
        s,
        "Scene: mesh.spacing = {} m, {} particles, stop time {:.3} µs, communication step {:.3e} s, \
         internal step {:.4e} s. Probe A at (x1, x3) = ({}, {}) m, probe 2 at ({}, {}) m.\n",
        num("mesh.spacing"),
        c.summary.particles,
        c.run.stop_time * 1e6,
        c.run.step,
        c.summary.time_step,
        num("probe.x1"),
        num("probe.x3"),
        num("probe2.x1"),
        num("probe2.x3"),
    );
    s.push_str(&harmonics_table(cases));
    s.push('\n');
    for (output, label) in PROBES {
        let _ = writeln!(s, "- {label} gate: {}", cases[0].levels(output).gate.note);
    }
    s
}

fn probe_caption(run: &Run, output: &str, label: &str) -> String {
    let prefix = output.trim_end_matches(".u3");
    let get = |k: &str| {
        run.parameters
            .get(&format!("{prefix}.{k}"))
            .and_then(|v| v.as_f64())
            .unwrap_or(f64::NAN)
    };
    format!(
        "{label}: u3 at x1 = {:.1} mm, x3 = {:.1} mm",
        get("x1") * 1e3,
        get("x3") * 1e3
    )
}

type DrawResult<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

/// fig2_waveform.png: u3 against time at both probes, both cases.
pub fn plot_waveforms(cases: &[Case], path: &Path) -> DrawResult<()> {
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "Transmitted wave u3, with and without the crack",
        ("sans-serif", 30),
    )?;
    let panels = root.split_evenly((2, 1));
    for (area, (output, label)) in panels.iter().zip(PROBES) {
        let t_max = cases[0].run.stop_time * 1e6;
        let umax = cases
            .iter()
            .flat_map(|c| c.run.column(output).iter())
            .fold(0.0f64, |m, &u| m.max(u.abs()))
            * 1e9;
        let umax = if umax > 0.0 { umax * 1.1 } else { 1.0 };
        let mut chart = ChartBuilder::on(area)
            .caption(
                probe_caption(&cases[0].run, output, label),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t_max, -umax..umax)?;
        chart
            .configure_mesh()
            .x_desc("time [µs]")
            .y_desc("u3 [nm]")
            .axis_desc_style(("sans-serif", 20))
            .label_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for c in cases {
            let pts = c
                .run
                .time
                .iter()
                .zip(c.run.column(output))
                .map(|(&t, &u)| (t * 1e6, u * 1e9));
            draw_case(&mut chart, c, pts)?;
        }
        if let Some(end) = cases[0].levels(output).gate.end {
            let t = end * 1e6;
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(t, -umax), (t, umax)],
                    8,
                    6,
                    BLACK.stroke_width(1),
                ))?
                .label(format!("analysis gate end ({t:.1} µs)"))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 25, y)], BLACK));
        }
        draw_legend(&mut chart)?;
    }
    root.present()?;
    Ok(())
}

/// One case's line in its colour, labelled in the legend.
fn draw_case<'a, DB: DrawingBackend + 'a, CT: CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'a, DB, CT>,
    c: &Case,
    pts: impl Iterator<Item = (f64, f64)>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let col = c.colour();
    chart
        .draw_series(LineSeries::new(pts, col.stroke_width(2)))?
        .label(c.label())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 25, y)], col.stroke_width(3)));
    Ok(())
}

/// The legend of the paper's figures: upper right, on translucent white.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The normalised spectrum of one gated record in dB, at `freqs`.
pub fn spectrum_db(case: &Case, output: &str, freqs: &[f64]) -> Vec<f64> {
    let run = &case.run;
    let gate = case.levels(output).gate.gate;
    let x = gate.apply(run.column(output), run.time[0], run.step);
    let f0 = run
        .parameters
        .get("drive.frequency")
        .and_then(|v| v.as_f64())
        .unwrap_or(1e6);
    normalised_spectrum(x, run.step, f0, freqs)
        .into_iter()
        .map(|a| 20.0 * a.log10())
        .collect()
}

/// fig3_spectrum.png: |U3(f)|/|U3(f0)| in dB from 0 to 4 MHz at both
/// probes, both cases, on the records the levels were read from.
pub fn plot_spectra(cases: &[Case], path: &Path) -> DrawResult<()> {
    let freqs: Vec<f64> = (0..SPECTRUM_POINTS)
        .map(|k| SPECTRUM_MAX * k as f64 / (SPECTRUM_POINTS - 1) as f64)
        .collect();
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "Spectrum of u3 normalised at the drive frequency, with and without the crack",
        ("sans-serif", 30),
    )?;
    let panels = root.split_evenly((2, 1));
    let f0 = cases[0]
        .run
        .parameters
        .get("drive.frequency")
        .and_then(|v| v.as_f64())
        .unwrap_or(1e6);
    for (area, (output, label)) in panels.iter().zip(PROBES) {
        let spectra: Vec<Vec<f64>> = cases
            .iter()
            .map(|c| spectrum_db(c, output, &freqs))
            .collect();
        let lo = spectra
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::min);
        let lo = ((lo.max(-100.0) / 10.0).floor() * 10.0).min(-40.0);
        let top = spectra
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let hi = ((top.min(100.0) + 3.0) / 10.0).ceil().max(1.0) * 10.0;
        let gate = cases[0].levels(output).gate.label();
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{} (gate: {gate})",
                    probe_caption(&cases[0].run, output, label)
                ),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..SPECTRUM_MAX * 1e-6, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("frequency [MHz]")
            .y_desc("|U3(f)| / |U3(f0)| [dB]")
            .axis_desc_style(("sans-serif", 20))
            .label_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for n in 1..=3 {
            let f = n as f64 * f0 * 1e-6;
            if f > SPECTRUM_MAX * 1e-6 {
                continue;
            }
            chart.draw_series(DashedLineSeries::new(
                vec![(f, lo), (f, hi)],
                6,
                6,
                RGBColor(110, 110, 110).stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                match n {
                    1 => format!("{f} MHz (f0)"),
                    _ => format!("{f} MHz ({n} f0)"),
                },
                (f + 0.03, hi - 0.03 * (hi - lo)),
                ("sans-serif", 16).into_font().color(&RGBColor(80, 80, 80)),
            )))?;
        }
        for (c, db) in cases.iter().zip(&spectra) {
            let pts = freqs
                .iter()
                .zip(db)
                .map(|(&f, &v)| (f * 1e-6, if v.is_finite() { v.max(lo) } else { lo }));
            draw_case(&mut chart, c, pts)?;
        }
        draw_legend(&mut chart)?;
    }
    root.present()?;
    Ok(())
}

/// `fmu paper`: through the FMU, or with `snapshots` on the engine in
/// process ([`run_cases`]).
pub fn paper(
    fmu_path: &Path,
    exp: &Experiment,
    out: &Path,
    snapshots: Option<&Snapshots>,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let (cases, frames) = run_cases(fmu_path, exp, out, snapshots)?;
    for c in &cases {
        println!(
            "{}: {} particles, {} steps in {:.1} s ({:.3e} particle updates/s)",
            c.dir,
            c.summary.particles,
            c.summary.steps,
            c.summary.wall_seconds,
            c.summary.particle_updates_per_second
        );
    }
    let fig2 = out.join("fig2_waveform.png");
    plot_waveforms(&cases, &fig2)
        .map_err(|e| anyhow::anyhow!("drawing {}: {e}", fig2.display()))?;
    let fig3 = out.join("fig3_spectrum.png");
    plot_spectra(&cases, &fig3).map_err(|e| anyhow::anyhow!("drawing {}: {e}", fig3.display()))?;
    let md = harmonics_md(&cases);
    let md_path = out.join("harmonics.md");
    std::fs::write(&md_path, &md).with_context(|| format!("writing {}", md_path.display()))?;
    println!();
    print!("{}", harmonics_table(&cases));
    println!();
    for c in &cases {
        println!(
            "wrote {}/{{probe.csv,summary.json}}",
            out.join(c.dir).display()
        );
    }
    println!(
        "wrote {}, {} and {}",
        fig2.display(),
        fig3.display(),
        md_path.display()
    );
    for f in &frames {
        snapshots::report(f);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_override_crack_enabled() {
        let sets = vec![
            "mesh.spacing=1e-3".parse().unwrap(),
            "crack.enabled=false".parse().unwrap(),
        ];
        let v = case_sets(&sets, true, 2);
        // mesh.spacing, crack.enabled, the paper's method, solver.threads.
        assert_eq!(v.len(), 5);
        assert_eq!(v[1].value, "true");
        assert_eq!(case_sets(&sets, false, 2)[1].value, "false");
    }

    #[test]
    fn cases_run_the_papers_method_unless_set() {
        let value = |sets: &[Assignment], name: &str| {
            case_sets(sets, true, 2)
                .into_iter()
                .filter(|a| a.name == name)
                .map(|a| a.value)
                .collect::<Vec<_>>()
        };
        assert_eq!(value(&[], "solver.formulation"), ["1"]);
        assert_eq!(value(&[], "solver.singlePrecision"), ["false"]);
        let set = vec!["solver.formulation=3".parse().unwrap()];
        assert_eq!(value(&set, "solver.formulation"), ["3"]);
        assert_eq!(value(&set, "solver.singlePrecision"), ["false"]);
    }

    #[test]
    fn cases_share_the_cores_unless_threads_are_set() {
        let threads = |sets: &[Assignment], cores| {
            case_sets(sets, true, cores)
                .into_iter()
                .filter(|a| a.name == "solver.threads")
                .map(|a| a.value)
                .collect::<Vec<_>>()
        };
        assert_eq!(threads(&[], 2), ["1"]);
        assert_eq!(threads(&[], 8), ["4"]);
        assert_eq!(threads(&[], 1), ["1"]);
        let set = vec!["solver.threads=2".parse().unwrap()];
        assert_eq!(threads(&set, 2), ["2"]);
    }
}
