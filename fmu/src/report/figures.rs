//! The report's figures (plotters, PNG): the plane waves, each
//! formulation's ladder against wall time and against l0, the Courant
//! study, and the formulations on the same axes.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use mpscrack::engine::analysis::Gate;
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::verify::Wave;
use plotters::prelude::*;

use super::courant::CourantRow;
use super::measure::{measures, probe2_gate, waveform_error, PaperRun, Reference, Runs, WaveRow};
use super::{fmt_order, form_name, Plan, CRITERION_DB, WAVELENGTHS};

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

/// The plane waves: the spatial phase speed error and the run waveform
/// error against particles per wavelength.
pub(super) fn plane_waves(
    path: &Path,
    waves: &[WaveRow],
    formulations: &[(i32, Formulation)],
) -> Result<()> {
    draw(
        path,
        "Plane waves: phase speed error against particles per wavelength",
        SeriesLabelPosition::UpperRight,
        &[
            (
                "spatial error |omega/k / c - 1| (c: the formulation's continuum speed)".into(),
                "particles per wavelength",
                "relative phase speed error",
                wave_series(waves, formulations, |w| w.err_continuum().abs()),
                vec![],
            ),
            (
                format!("waveform error after {WAVELENGTHS} wavelengths (relative L2, run)"),
                "particles per wavelength",
                "relative L2 error",
                wave_series(waves, formulations, |w| w.waveform_continuum),
                vec![],
            ),
        ],
    )
}

/// One series per formulation and wave of the linearised plane waves:
/// `y` against particles per wavelength.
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

/// The ladder's figures, per formulation: error against wall time
/// (Pareto) and against l0 (convergence), both forms; returns the
/// markdown that shows them.
pub(super) fn ladders(
    plan: &Plan,
    runs: &Runs,
    refs: &[(i32, Reference)],
    fig_dir: &Path,
) -> Result<String> {
    let gate = probe2_gate(&plan.paper, plan.stop);
    let mut md = String::new();
    for (f, (_, rf)) in plan.formulations.iter().copied().zip(refs) {
        let suffix = if f == plan.f1 {
            String::new()
        } else {
            format!("-formulation-{}", f.0)
        };
        let (pareto_h, pareto_w, conv) = ladder_series(runs, f, rf, gate);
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
    Ok(md)
}

/// One formulation's series with the crack, circles linearised and
/// triangles current form: the probe 2 levels' and waveform's errors
/// against wall time (the Pareto plot's two panels), and every error
/// against l0 with its observed order (the convergence plot).
fn ladder_series(
    runs: &Runs,
    f: (i32, Formulation),
    rf: &Reference,
    gate: Gate,
) -> (Vec<Series>, Vec<Series>, Vec<Series>) {
    let mut pareto_h = Vec::new();
    let mut pareto_w = Vec::new();
    let mut conv = Vec::new();
    for (fi, form) in [GeometricForm::Linearised, GeometricForm::Current]
        .into_iter()
        .enumerate()
    {
        let tri = fi == 1;
        let rs = runs.ladder_of(f, form, true);
        let fr = runs.ladder_of(f, GeometricForm::Linearised, true);
        let Some(&fr) = fr.last() else { continue };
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
    (pareto_h, pareto_w, conv)
}

/// Courant study plot: levels against the Courant number (linear axes).
pub(super) fn draw_courant(path: &Path, rows: &[CourantRow]) -> Result<()> {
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

/// Every formulation's ladder (linearised, with the crack) on the same
/// axes: the larger of |Δh2|, |Δh3| at probe 2 against its own reference,
/// and the probe 2 waveform against its own finest rung, over wall time.
pub(super) fn draw_formulations(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observed_order_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [0.5, 0.25, 0.125]
            .iter()
            .map(|&h| (h, 3.0 * h * h))
            .collect();
        assert!((observed_order(&pts) - 2.0).abs() < 1e-12);
    }
}
