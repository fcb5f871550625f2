//! Randomised scenes: valid ones stay finite and bounded, broken ones
//! are refused naming the field.

use super::*;
use mpscrack::engine::scene::GeometricForm;
use proptest::prelude::*;

// ---------------------------------------------------------------------------
// Randomised scenes
// ---------------------------------------------------------------------------

/// A valid scene on a small lattice: l0 in [1, 2] mm, a body of 12-30 mm,
/// an orthotropic material within formulation 1's condition (C11 / C33 in
/// [1/50, 50]), a crack of any angle inside it with k' <= 0.3, Courant
/// 0.03-0.6, either geometric form, mesh.radius 2.1 or in [2, 3), a drive
/// of 0.5-3 cycles whose period is 12-40 time steps (so the run is short),
/// amplitude up to 0.01 l0.
fn valid_scene() -> impl Strategy<Value = Scene> {
    (
        (1e-3..2e-3f64, 12..=30u32, 12..=30u32, any::<bool>()),
        (-1.0..1.0f64, 0.05..0.95f64, 0.0..1.0f64, 500.0..8000.0f64),
        (
            any::<bool>(),
            0.2..0.8f64,
            0.2..0.8f64,
            2.0..6.0f64,
            -3.1..3.1f64,
            0.0..1.0f64,
        ),
        (0.5..3.0f64, 12.0..40.0f64, -1.0..1.0f64, 0.2..1.0f64),
        (0.05..0.9f64, 1.5..3.0f64),
    )
        .prop_map(|(mesh, mat, crack, drive, solver)| {
            let mut s = Scene::paper();
            let (l0, wn, hn, current) = mesh;
            s.mesh.spacing = l0;
            s.geometry.width = wn as f64 * l0;
            s.geometry.height = hn as f64 * l0;
            s.solver.geometry = if current {
                GeometricForm::Current
            } else {
                GeometricForm::Linearised
            };
            s.solver.threads = 1;
            // Material: C33 = 15 GPa, C11 / C33 in [1/50, 50], C55 up to
            // its bound min(C11, C33) / 2, C13 anywhere within formulation
            // 1's bound.
            let (log_ratio, c55f, c13f, rho) = mat;
            let m = &mut s.material;
            m.density = rho;
            m.C33 = 15e9;
            m.C11 = m.C33 * 10f64.powf(1.7 * log_ratio);
            m.C55 = c55f * m.C11.min(m.C33) / 2.0;
            let bound = ((m.C11 - 2.0 * m.C55) * (m.C33 - 2.0 * m.C55)).sqrt();
            m.C13 = (2.0 * c13f - 1.0) * bound * (1.0 - 1e-9);
            let (on, fx, fz, len_l0, angle, k) = crack;
            let (w, h) = (s.geometry.width, s.geometry.height);
            s.crack.enabled = on;
            s.crack.x1 = fx * w;
            s.crack.x3 = fz * h;
            // Long enough to cut, short enough to stay inside: at most
            // 0.4 of the smaller side.
            s.crack.length = (len_l0 * l0).min(0.4 * w.min(h)).max(2.0 * l0);
            s.crack.angle = angle;
            // k' <= 0.3 and Courant <= 0.6: stiffer contact pumps energy at
            // the contact transitions (see
            // stiff_penalty_keeps_the_energy_bounded_on_a_long_run).
            s.crack.penalty = 0.3 * k;
            let (cycles, period_steps, amp, width) = drive;
            s.solver.courant = solver.0 * 0.6 / 0.9;
            s.mesh.radius = if solver.1 < 2.0 { 2.1 } else { solver.1 };
            s.drive.cycles = cycles;
            s.drive.frequency = 1.0 / (period_steps * s.time_step());
            s.drive.amplitude = amp * 0.01 * l0;
            s.drive.width = (width * w).max(l0);
            s.drive.x1 = w / 2.0;
            s.probe.x1 = w / 2.0;
            s.probe.x3 = 0.0;
            s.probe2.x1 = fx * w;
            s.probe2.x3 = h / 2.0;
            s
        })
        .prop_filter("the crack must fit (valid scenes only)", |s| {
            s.validate().is_ok()
        })
}

/// One field broken in one way, with the field the error must name.
fn broken_scene() -> impl Strategy<Value = (Scene, &'static str)> {
    let breaks: Vec<(&'static str, f64)> = vec![
        ("material.density", -1.0),
        ("material.density", f64::NAN),
        ("material.C11", 0.0),
        ("material.C11", f64::INFINITY),
        ("material.C33", -15e9),
        ("material.C55", -1.0),
        ("material.C55", 60e9),
        ("material.C13", 1e13),
        ("material.C13", f64::NEG_INFINITY),
        ("geometry.width", 0.0),
        ("geometry.height", -0.1),
        ("crack.length", 1e-4),
        ("crack.penalty", -0.1),
        ("crack.penalty", 2.5),
        ("crack.angle", 4.0),
        ("crack.x1", 1.0),
        ("crack.x3", f64::NAN),
        ("drive.amplitude", 1e-3),
        ("drive.frequency", 0.0),
        ("drive.cycles", 0.0),
        ("drive.cycles", 2000.0),
        ("drive.width", -1e-3),
        ("drive.x1", 1.0),
        ("probe.x1", -0.5),
        ("probe.x3", 2.0),
        ("probe2.x3", -1.0),
        ("probe.gateEnd", 2000.0),
        ("probe2.gateEnd", 0.0),
        ("mesh.spacing", -1e-4),
        ("mesh.spacing", 0.05),
        ("mesh.radius", 1.0),
        ("mesh.radius", 5.0),
        ("solver.courant", 0.0),
        ("solver.courant", 3.0),
    ];
    (valid_scene(), proptest::sample::select(breaks)).prop_map(|(mut s, (field, x))| {
        s.set(field, mpscrack::engine::scene::Value::Real(x))
            .unwrap();
        // Crack fields are checked only for a scene with the crack.
        s.crack.enabled |= field.starts_with("crack.");
        // The field the error names: the one broken (a probe outside the
        // body by the coordinate that is out).
        (s, field)
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 16,
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    /// Goal: randomised valid scenes never give NaN and keep their energy
    /// bounded; a scene the stability check refuses names solver.courant
    /// or crack.penalty.
    /// Setup: [`valid_scene`] (small lattices, both forms, any crack
    /// angle), run for the burst plus 300 steps, sampled every 10 steps.
    /// Reference: the energy one period after the burst.
    /// Tolerance: every output finite; max |u| below 20 A; the energy
    /// within 5e-2 of its first value after the burst (contact error and
    /// the current form's O(strain) drift, both ~1e-3 at these amplitudes;
    /// see the printed values).
    #[test]
    fn random_valid_scenes_stay_finite_and_bounded(s in valid_scene()) {
        let dt = s.time_step();
        let stop = ((s.drive.cycles + 1.0) / s.drive.frequency + 300.0 * dt).max(50.0 * dt);
        match Simulation::new(&s, 0.0) {
            Err(e) => {
                let f = fields(&e);
                prop_assert!(
                    f.contains(&"solver.courant") || f.contains(&"crack.penalty"),
                    "a valid scene refused: {e}"
                );
            }
            Ok(mut sim) => {
                let st = measure_sim(&mut sim, &s, stop, 10.0 * dt)
                    .map_err(|e| TestCaseError::fail(format!("{e}")))?;
                let a = s.drive.amplitude.abs();
                println!(
                    "{} x {} particles, {:?}, crack {} (angle {:.2}, k' {:.2}), C11/C33 {:.3}: max |u| {:.2} A, drift [{:+.2e}, {:+.2e}]",
                    sim.lattice().nx, sim.lattice().nz, s.solver.geometry, s.crack.enabled,
                    s.crack.angle, s.crack.penalty, s.material.C11 / s.material.C33,
                    st.max_u / a, st.drift.0, st.drift.1
                );
                prop_assert!(st.max_u < 20.0 * a + 1e-30, "{st:?}");
                if st.e0 > 0.0 {
                    prop_assert!(st.drift.0 > -5e-2 && st.drift.1 < 5e-2, "{st:?}");
                }
            }
        }
    }

    /// Goal: a scene with one bad field is always refused with an error
    /// naming that field. Setup: [`broken_scene`]. Reference: the field
    /// broken. Tolerance: exact field name.
    #[test]
    fn random_invalid_scenes_name_the_field((s, field) in broken_scene()) {
        let e = s.validate().err();
        let via_new = Simulation::new(&s, 0.0).err();
        prop_assert!(e.is_some() && via_new.is_some(), "{field}: accepted");
        let named: Vec<_> = e.unwrap().0.iter().map(|f| f.field).collect();
        prop_assert!(named.contains(&field), "{field} not in {named:?}");
        prop_assert!(fields(&via_new.unwrap()).contains(&field));
    }
}
