//! Documentation generated from the variable table: a Markdown table for the
//! README and the self-contained documentation/index.html of the FMU.

use std::fmt::Write;

use crate::variables::{Causality, Kind, Start, Variable, VARIABLES};
use crate::xml::{
    fmt_real, guid, log_category_description, DEFAULT_START_TIME, DEFAULT_STEP_SIZE,
    DEFAULT_STOP_TIME, LOG_CATEGORIES, MODEL_IDENTIFIER, MODEL_NAME,
};

/// The start value as written in modelDescription.xml (strings quoted).
pub(crate) fn start_text(v: &Variable) -> String {
    match v.start {
        None => String::new(),
        Some(Start::Real(x)) => fmt_real(x),
        Some(Start::Integer(i)) => i.to_string(),
        Some(Start::Boolean(b)) => b.to_string(),
        Some(Start::String(s)) => format!("\"{s}\""),
    }
}

fn bound_text(v: &Variable, b: f64) -> String {
    match v.kind {
        Kind::Integer => format!("{}", b as i64),
        _ => fmt_real(b),
    }
}

/// `[min, max]`, with an open side when only one bound is given.
pub(crate) fn range_text(v: &Variable) -> String {
    match (v.min, v.max) {
        (None, None) => String::new(),
        (min, max) => format!(
            "[{}, {}]",
            min.map_or("-inf".to_string(), |b| bound_text(v, b)),
            max.map_or("inf".to_string(), |b| bound_text(v, b)),
        ),
    }
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// A Markdown table of every variable: name, causality, type, unit, start,
/// range, description.
pub fn variables_markdown() -> String {
    variables_markdown_of(VARIABLES)
}

/// A Markdown table of the variables `vars`.
pub fn variables_markdown_of(vars: &[Variable]) -> String {
    let mut out = String::from(
        "| name | causality | type | unit | start | range | description |\n\
         | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for v in vars {
        let start = start_text(v);
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} | {} | {} |",
            v.name,
            v.causality.as_str(),
            v.kind.as_str(),
            md_cell(v.unit.unwrap_or("")),
            if start.is_empty() {
                String::new()
            } else {
                format!("`{start}`")
            },
            range_text(v),
            md_cell(v.description),
        );
    }
    out
}

/// Escapes text for HTML element content and attribute values.
pub(crate) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// An HTML table of the variables of `all` with the given causality (none
/// if there are none).
pub(crate) fn variable_table(
    out: &mut String,
    all: &[Variable],
    title: &str,
    causality: Causality,
    intro: &str,
) {
    let vars: Vec<&Variable> = all.iter().filter(|v| v.causality == causality).collect();
    if vars.is_empty() {
        return;
    }
    let _ = writeln!(out, "<h3>{}</h3>\n<p>{}</p>", esc(title), esc(intro));
    out.push_str(
        "<table>\n<thead><tr><th>name</th><th>type</th><th>unit</th><th>start</th>\
         <th>range</th><th>vr</th><th>description</th></tr></thead>\n<tbody>\n",
    );
    for v in vars {
        let _ = writeln!(
            out,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td></tr>",
            esc(v.name),
            v.kind.as_str(),
            esc(v.unit.unwrap_or("")),
            esc(&start_text(v)),
            esc(&range_text(v)),
            v.vr,
            esc(v.description),
        );
    }
    out.push_str("</tbody>\n</table>\n");
}

pub(crate) const STYLE: &str =
    "body { font-family: sans-serif; max-width: 60em; margin: 2em auto; \
padding: 0 1em; line-height: 1.45; color: #222; }
h1, h2, h3 { line-height: 1.2; }
table { border-collapse: collapse; width: 100%; font-size: 0.9em; margin-bottom: 1.5em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
code, pre { font-family: monospace; }
pre { background: #f6f6f6; border: 1px solid #ddd; padding: 0.75em; overflow-x: auto; }
.small { font-size: 0.85em; color: #555; }";

/// The self-contained documentation/index.html of the FMU (no external CSS
/// or JavaScript).
pub fn documentation_html() -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{name} - FMI 2.0 Co-Simulation FMU</title>\n<style>\n{STYLE}\n</style>\n\
         </head>\n<body>\n<h1>{name}</h1>\n\
         <p>An FMI 2.0 Co-Simulation FMU (model identifier <code>{id}</code>) that simulates \
         nonlinear ultrasound generated by a clapping crack in a unidirectional CFRP plate.</p>\n",
        name = esc(MODEL_NAME),
        id = esc(MODEL_IDENTIFIER),
    );

    out.push_str(
        "<h2>The model</h2>\n\
         <p>A crack that opens under tension and closes under compression (contact acoustic \
         nonlinearity) turns a pure tone into a signal with higher harmonics; nonlinear \
         ultrasonic testing uses them to find closed cracks that linear ultrasound misses. \
         The FMU implements the particle simulation of this effect by Noguchi &amp; Saitoh \
         (Gunma University) with the MPS (Moving Particle Semi-implicit) method: a 2D \
         orthotropic elastic solid in the plane (x1, x3) is discretised into particles on a \
         square lattice of spacing l0; the MPS gradient, divergence and Laplacian operators \
         (eq. 1-3) give the equations of motion of the orthotropic solid (eq. 4-6), which are \
         advanced by symplectic Euler (eq. 7-8); the crack cuts the interactions across its \
         faces, and the faces repel each other with a penalty force when they touch (eq. 9). \
         The drive is a tone burst on the top face (eq. 10).</p>\n\
         <p>Equation numbers refer to the paper as restated in the project's documentation \
         (PAPER.md). With the crack, the spectrum of the transmitted wave shows distinct peaks \
         at the 2nd and 3rd harmonics of the 1 MHz drive; without it (<code>crack.enabled = \
         false</code>), the spectrum decays smoothly away from 1 MHz.</p>\n\
         <h2>Scene and coordinates</h2>\n\
         <p>The domain is a rectangle <code>geometry.width</code> by <code>geometry.height</code>; \
         x1 runs along the width from the left face, x3 upwards from the bottom face. The \
         defaults are the scene of the paper: unidirectional CFRP (density 1600 kg/m3, C11 = \
         125.5 GPa, C13 = 8.0 GPa, C33 = 15.1 GPa, C55 = 6.5 GPa), 50 mm by 100 mm, a \
         horizontal 2 mm crack centred 37.5 mm above the middle of the bottom face, a 5-cycle \
         1 MHz burst of 10 nm on the top face, probe point A on the bottom face below the \
         crack and a second probe 10 mm below the crack.</p>\n\
         <h2>Drive modes</h2>\n\
         <ul>\n\
         <li><code>drive.mode = 1</code> (burst): the FMU generates the tone burst \
         u3 = -A sin(2 pi f t) for <code>drive.cycles</code> cycles of frequency \
         <code>drive.frequency</code>, with A the input <code>drive.amplitude</code>, over the \
         aperture <code>drive.width</code> centred at <code>drive.x1</code> on the top face.</li>\n\
         <li><code>drive.mode = 2</code> (direct): the input <code>drive.amplitude</code> is \
         the top-face displacement u3 itself; within a communication step it is interpolated \
         linearly from the input derivative set with fmi2SetRealInputDerivatives.</li>\n\
         </ul>\n\
         <p>The output <code>drive.u3</code> reports the displacement applied at each \
         communication point.</p>\n\
         <h2>Solver options</h2>\n\
         <p>The internal time step is dt = <code>solver.courant</code> * l0 / c_max, reported as \
         <code>solver.timeStep</code> next to the measured stability limit \
         <code>solver.stabilityLimit</code>; a communication step is split into internal steps. \
         <code>solver.geometry</code> chooses between the linearised operator (MPS weights \
         precomputed on the initial lattice, the default) and the current configuration; \
         <code>solver.formulation</code> between the paper's eq. (6) and the exact orthotropic \
         equations. All parameters are fixed: set them before fmi2ExitInitializationMode.</p>\n",
    );

    out.push_str("<h2>Variables</h2>\n");
    variable_table(
        &mut out,
        VARIABLES,
        "Input",
        Causality::Input,
        "Continuous; the FMU can interpolate it within a step.",
    );
    variable_table(
        &mut out,
        VARIABLES,
        "Outputs",
        Causality::Output,
        "Continuous, available at every communication point.",
    );
    variable_table(
        &mut out,
        VARIABLES,
        "Parameters",
        Causality::Parameter,
        "Fixed: set before fmi2ExitInitializationMode.",
    );
    variable_table(
        &mut out,
        VARIABLES,
        "Calculated parameters",
        Causality::CalculatedParameter,
        "Computed when the scene is built, readable after initialization.",
    );
    out.push_str(
        "<p><code>scene.file</code> optionally names a TOML or JSON scene file, relative to the \
         FMU's resources directory or absolute.</p>\n",
    );

    let _ = write!(
        out,
        "<h2>Default experiment</h2>\n<p>Start time {} s, stop time {} s, communication step \
         {} s.</p>\n<h2>Log categories</h2>\n<ul>\n",
        fmt_real(DEFAULT_START_TIME),
        fmt_real(DEFAULT_STOP_TIME),
        fmt_real(DEFAULT_STEP_SIZE),
    );
    for c in LOG_CATEGORIES {
        let _ = writeln!(
            out,
            "<li><code>{}</code>: {}</li>",
            esc(c),
            esc(log_category_description(c).unwrap_or(""))
        );
    }
    out.push_str("</ul>\n");

    out.push_str(
        "<h2>Usage with FMPy</h2>\n<pre><code>from fmpy import simulate_fmu\n\n\
         # the paper's scene without the crack: the linear reference\n\
         r = simulate_fmu('MpsCrack.fmu', start_values={'crack.enabled': False})\n\
         print(r['time'], r['probe.u3'])\n\n\
         # with the crack, a 2 MHz drive\n\
         r = simulate_fmu('MpsCrack.fmu', start_values={'drive.frequency': 2e6})\n\
         </code></pre>\n",
    );

    let _ = write!(
        out,
        "<p class=\"small\">Generated from the interface definition; GUID {}.</p>\n\
         </body>\n</html>\n",
        esc(guid()),
    );
    out
}

/// The markers around the generated variable table in README.md.
pub const README_BEGIN: &str = "<!-- variables: generated by `cargo run -p model-description --bin write-md -- --readme README.md` -->";
pub const README_END: &str = "<!-- variables: end -->";

/// `readme` with the block between [`README_BEGIN`] and [`README_END`]
/// replaced by [`variables_markdown`]; None if the markers are missing.
pub fn readme_with_variables(readme: &str) -> Option<String> {
    let b = readme.find(README_BEGIN)? + README_BEGIN.len();
    let e = readme[b..].find(README_END)? + b;
    Some(format!(
        "{}\n\n{}\n{}",
        &readme[..b],
        variables_markdown().trim_end(),
        &readme[e..]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_has_one_row_per_variable() {
        let md = variables_markdown();
        let rows: Vec<&str> = md.lines().skip(2).collect();
        assert_eq!(rows.len(), VARIABLES.len());
        for (row, v) in rows.iter().zip(VARIABLES) {
            assert!(row.starts_with(&format!("| `{}` |", v.name)), "{row}");
            assert_eq!(
                row.matches(" | ").count() + row.matches("\\|").count(),
                6,
                "{row}"
            );
        }
        assert!(md.contains("| `drive.frequency` | parameter | Real | Hz | `1e6` | [1e3, 1e8] |"));
        assert!(md.contains("| `scene.file` | parameter | String |  | `\"\"` |  |"));
        assert!(md.contains("| `solver.threads` | parameter | Integer |  | `0` | [0, 256] |"));
    }

    #[test]
    fn html_is_self_contained_and_complete() {
        let html = documentation_html();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.trim_end().ends_with("</html>"));
        for forbidden in ["<script", "<link", "http://", "https://", "src="] {
            assert!(!html.contains(forbidden), "external reference {forbidden}");
        }
        for v in VARIABLES {
            assert!(
                html.contains(&format!("<code>{}</code>", v.name)),
                "{}",
                v.name
            );
        }
        assert!(html.contains("Noguchi &amp; Saitoh"));
        assert!(
            html.contains("simulate_fmu('MpsCrack.fmu', start_values={'crack.enabled': False})")
        );
        assert!(html.contains(guid()));
        // Every opened table is closed.
        assert_eq!(
            html.matches("<table>").count(),
            html.matches("</table>").count()
        );
        assert_eq!(html.matches("<tr>").count(), html.matches("</tr>").count());
    }

    #[test]
    fn html_escaping() {
        assert_eq!(
            esc("a<b & 'c' \"d\">"),
            "a&lt;b &amp; &#39;c&#39; &quot;d&quot;&gt;"
        );
    }
}
