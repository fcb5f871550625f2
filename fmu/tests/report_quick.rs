//! Smoke test of `fmu report --quick`: the report runs end to end into a
//! temporary directory and writes its tables and figures.
//!
//! Goal: the report command keeps working (CI). Setup: the quick ladder
//! (1 and 0.5 mm, 45 us), plane waves at 5 and 10 particles per
//! wavelength. Reference: the markdown's section headings and table
//! headers, the four PNGs. Tolerance: none (presence checks).

use fmu::report::{report, Options};

#[test]
fn quick_report_writes_tables_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    report(&Options {
        out: dir.path().to_path_buf(),
        finest: 0.0625e-3,
        quick: true,
        budget: 600.0,
    })
    .unwrap();
    let md = std::fs::read_to_string(dir.path().join("accuracy-speed.md")).unwrap();
    for needle in [
        "## Choosing the defaults",
        "## (a) Plane waves against exact answers",
        "| wave | ppw |",
        "## (b) The paper's scene: resolution ladder",
        "| l0 [mm] | form | crack |",
        "| measure | three finest [dB] |",
        "No-crack harmonic floor",
        "## The Courant number and the penalty stiffness",
        "| C | dt [ns] |",
        "### The formulations side by side",
        "| formulation | reference h2, h3 [dB] |",
    ] {
        assert!(md.contains(needle), "missing {needle:?} in\n{md}");
    }
    assert!(
        !md.contains(fmu::report::MARKER),
        "an unfilled placeholder in\n{md}"
    );
    for png in [
        "plane_waves",
        "pareto",
        "convergence",
        "courant",
        "pareto-formulations",
    ] {
        let p = dir.path().join("accuracy-speed").join(format!("{png}.png"));
        let meta = std::fs::metadata(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(meta.len() > 1000, "{} is empty", p.display());
        assert!(md.contains(&format!("accuracy-speed/{png}.png")));
    }
}
