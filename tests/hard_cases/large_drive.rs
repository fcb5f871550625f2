//! A large drive in the current configuration, formulations 1 and 2.

use super::*;
use mpscrack::engine::scene::{Formulation, GeometricForm};

/// [`measure`] over 30 us sampled every 0.25 us, printed as `label` with
/// the amplitude and the stats in units of it.
fn measured(label: &str, s: &Scene) -> Stats {
    let amp = s.drive.amplitude;
    let st = measure(s, 30e-6, 0.25e-6).unwrap_or_else(|e| panic!("{amp}: {e}"));
    println!(
        "{label}, {:.0} um: max |u| {:.2} A, opening [{:.2}, {:.2}] A, contact after opening {:.2}, drift [{:+.2e}, {:+.2e}]",
        amp * 1e6,
        st.max_u / amp,
        st.opening.0 / amp,
        st.opening.1 / amp,
        st.contact_after_opening,
        st.drift.0,
        st.drift.1
    );
    st
}

// ---------------------------------------------------------------------------
// Large drive, current configuration
// ---------------------------------------------------------------------------

/// Goal: a large drive with the current-configuration form opens the crack
/// wide, the contact re-engages, the run stays bounded, and the energy
/// after the burst is measured.
/// Setup: [`box_quarter_mm`] (l0 = 0.25 mm, where drive.amplitude is
/// limited to 0.05 l0 = 12.5 um), current form, 1 um and 10 um, 30 us
/// (the wave crosses the box every ~4 us).
/// Reference: the linearised form, whose energy changes only at grazing
/// contact transitions (measured within [-3.3e-4, +1.8e-4] here at any
/// amplitude: the linearised run is positively homogeneous).
/// Tolerance, from the measurement: the faces open to more than 1.5 A
/// (measured 3.2-3.7 A) and close again (contact ratio after the first
/// opening > 0.3, measured 0.75-0.90); max |u| below 4.5 A (measured
/// 3.3-3.4 A). The
/// current-configuration form is not energy conserving at large strain
/// (its forces are no gradient of a potential): after the burst its energy
/// changes by [-2.9e-4, +3.0e-4] (1 um) and [-4.5e-4, +1.0e-2] (10 um,
/// strain ~2 %) within 30 us (the contact energy taken, as the force, from
/// the current stretch |r| - rest; with the linearised stretch the 1 um
/// range read [-1.8e-3, +8.4e-5]), and keeps growing without the crack (+4.2e-2
/// at 10 um in 60 us, +9 % in 200 us). Asserted: drift within [-3e-3,
/// +3e-3] at 1 um and [-3e-3, +3e-2] at 10 um; 13 um refused naming
/// drive.amplitude.
#[test]
fn large_drive_in_the_current_configuration() {
    let mut lin = box_quarter_mm();
    lin.drive.amplitude = 10e-6;
    let st = measure(&lin, 30e-6, 0.25e-6).unwrap();
    println!("linearised, 10 um: {st:?}");
    assert!(st.drift.0 > -1e-3 && st.drift.1 < 1e-3, "{st:?}");
    for (amp, hi) in [(1e-6, 3e-3), (10e-6, 3e-2)] {
        let mut s = box_quarter_mm();
        s.solver.geometry = GeometricForm::Current;
        s.drive.amplitude = amp;
        let st = measured("current", &s);
        assert!(st.opening.1 > 1.5 * amp, "{st:?}");
        assert!(st.contact_after_opening > 0.3, "{st:?}");
        assert!(st.max_u < 4.5 * amp, "{st:?}");
        assert!(st.drift.0 > -3e-3 && st.drift.1 < hi, "{amp}: {st:?}");
    }
    let mut s = box_quarter_mm();
    s.solver.geometry = GeometricForm::Current;
    s.drive.amplitude = 13e-6;
    assert_refused(&s, "drive.amplitude", &["allowed |A| <= 0.05 l0"]);
}

/// Goal: issue #6 with formulation 2 in the current configuration (the
/// Green-Lagrange energy of src/engine/hyper.rs): with a large drive the
/// crack opens wide, the contact re-engages, and the energy does not grow.
/// Setup: [`box_quarter_mm`], formulation 2, current form, 1 um and 10 um,
/// 30 us, with and without the crack. Reference: formulation 1's current
/// form in [`large_drive_in_the_current_configuration`] (+1.0e-2 at 10 um
/// with the crack and +3.1e-2 without, in 30 us) and formulation 2
/// linearised with the crack ([-1.2e-4, +4.3e-5] at any amplitude).
/// Tolerance, from the measurement: opening > 1.5 A (measured 3.08-3.10 A),
/// contact ratio after the first opening > 0.3 (measured 0.33 at 1 um, 0.41
/// at 10 um), max |u| < 4.5 A; the leapfrog energy after the burst within
/// [-5e-4, +5e-4] with the crack (measured [-9.8e-5, +3.5e-5] at 1 um and
/// [-2.0e-4, +1.1e-4] at 10 um: the contact transitions, as linearised) and
/// within 2e-5 (1 um; measured -1.5e-6) and 3e-4 (10 um; measured -9.7e-5)
/// without it. Without the crack what remains is the O(dt^2) difference
/// between the leapfrog energy and the scheme's conserved modified energy,
/// which moves as the nonlinearity shifts energy to higher frequencies (it
/// has one sign and scales with dt^2 and A^2); the corrected energy is
/// constant to 1.5e-7, see tests/engine_hyper.rs.
#[test]
fn large_drive_formulation_2_in_the_current_configuration() {
    for crack in [true, false] {
        for (amp, bound) in [(1e-6, 2e-5), (10e-6, 3e-4)] {
            let mut s = box_quarter_mm();
            s.solver.formulation = Formulation::Exact;
            s.solver.geometry = GeometricForm::Current;
            s.crack.enabled = crack;
            s.drive.amplitude = amp;
            let st = measured(&format!("formulation 2 current, crack {crack}"), &s);
            assert!(st.max_u < 4.5 * amp, "{st:?}");
            if crack {
                assert!(st.opening.1 > 1.5 * amp, "{st:?}");
                assert!(st.contact_after_opening > 0.3, "{st:?}");
                assert!(st.drift.0 > -5e-4 && st.drift.1 < 5e-4, "{amp}: {st:?}");
            } else {
                assert!(st.drift.0 > -bound && st.drift.1 < bound, "{amp}: {st:?}");
            }
        }
    }
}
