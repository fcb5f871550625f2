//! Co-simulation stepping: the communication step size and point,
//! the direct drive through the input and its derivative,
//! fmi2GetRealStatus.

use super::*;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------
// 11. Communication step size
// ---------------------------------------------------------------------------

/// Linear interpolation of a run at time `t` between its points.
fn interpolate(run: &[(f64, Outputs)], t: f64) -> Outputs {
    let k = run.partition_point(|(tk, _)| *tk < t);
    assert!(k > 0 && k < run.len(), "t = {t:e} outside the reference");
    let ((t0, o0), (t1, o1)) = (run[k - 1], run[k]);
    let a = (t - t0) / (t1 - t0);
    std::array::from_fn(|j| o0[j] + (o1[j] - o0[j]) * a)
}

/// Goal: the outputs do not depend on the communication step size: the
/// internal grid is fixed (dt) and the outputs at a communication point t
/// are the linear interpolation between the grid points around t, so at any
/// t they are one fixed function of t.
/// Setup: the small scene (burst drive), to 10 us; a reference run with
/// h = dt (every grid point); runs with h = 1 us, 0.5 us, 0.25 us, 0.37 us,
/// 10 dt and 2.5 dt.
/// Reference: the h = dt run, interpolated linearly at each run's
/// communication points.
/// Tolerance: 1e-12 of each output's largest magnitude in the reference
/// (round-off of the interpolation weights).
#[test]
fn outputs_do_not_depend_on_the_step_size() {
    let setup = Setup::small(1.1e-5);
    let inst = instantiate("ref");
    inst.init(&setup);
    let dt = inst.real(vr::SOLVER_TIME_STEP);
    let mut reference = vec![(0.0, inst.outputs())];
    reference.extend(inst.run(0.0, dt, (1e-5 / dt).ceil() as usize + 1));
    let scale: Vec<f64> = (0..7)
        .map(|j| {
            reference
                .iter()
                .map(|(_, o)| o[j].abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(scale[1] > 0.05 * A && scale[6] > 0.9 * A, "{scale:?}");
    for h in [1e-6, 0.5e-6, 0.25e-6, 0.37e-6, 10.0 * dt, 2.5 * dt] {
        let inst = instantiate("h");
        inst.init(&setup);
        let n = (1e-5 / h + 1e-9).floor() as usize;
        for (t, o) in inst.run(0.0, h, n) {
            let r = interpolate(&reference, t);
            for j in 0..7 {
                assert!(
                    (o[j] - r[j]).abs() <= 1e-12 * scale[j],
                    "h = {h:e}, t = {t:e}: {} = {:e}, reference {:e}",
                    OUTPUT_NAMES[j],
                    o[j],
                    r[j]
                );
            }
        }
    }
}

/// Goal: fmi2DoStep checks its communication point against the FMU's time
/// (within 1e-3 dt), the stop time and the particle updates of one call;
/// each refusal is an fmi2Error that leaves the instance as it was.
/// Setup: the small scene, stop 1 us; another without a stop time.
/// Reference: the model's TIME_TOLERANCE = 1e-3 of the internal step and
/// MAX_UPDATES_PER_DO_STEP = 1e11; after the refusals the outputs equal a
/// straight run's, bit for bit.
/// Tolerance: exact statuses and bits.
#[test]
fn communication_point_must_match_the_fmu_time() {
    let inst = instantiate("time");
    inst.init(&Setup::small(1e-6));
    let dt = inst.real(vr::SOLVER_TIME_STEP);
    let h = 1e-7;
    // Within 1e-3 dt: accepted; the FMU keeps its own time.
    assert_eq!(inst.step(0.5e-3 * dt, h), fmi2OK);
    assert_eq!(inst.step(h - 0.5e-3 * dt, h), fmi2OK);
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime).1, h + h);
    // Passing the stop time is refused; the refusal changes nothing, and
    // the instance steps on (fmi2Error without the Error state).
    let s = inst.step(2.0 * h, 1e-6);
    // The layer names the function once.
    assert!(
        inst.logged(&["fmi2DoStep: the step to"]),
        "{:?}",
        inst.records()
    );
    assert!(
        !inst.logged(&["fmi2DoStep: fmi2DoStep"]),
        "{:?}",
        inst.records()
    );
    assert_error_logged(&inst, s, &["passes stopTime"]);
    assert_eq!(inst.step(2.0 * h, h), fmi2OK, "{:?}", inst.records());
    // More than 1e-3 dt off: refused, likewise.
    let s = inst.step(3.0 * h + 2e-3 * dt, h);
    assert_error_logged(
        &inst,
        s,
        &["currentCommunicationPoint", "differs from the FMU time"],
    );
    let s = inst.step(3.0 * h - 2e-3 * dt, h);
    assert_error_logged(&inst, s, &["differs from the FMU time"]);
    // After every refusal the run goes on exactly as one never refused.
    assert_eq!(inst.step(3.0 * h, h), fmi2OK, "{:?}", inst.records());
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime).1, 4.0 * h);
    let refused = inst.outputs();
    let straight = instantiate("time2");
    straight.init(&Setup::small(1e-6));
    let run = straight.run(0.0, h, 4);
    assert_eq!(
        refused.map(f64::to_bits),
        run.last().unwrap().1.map(f64::to_bits)
    );
    // Without a stop time: a step of more particle updates than one call
    // may take (1e11) is refused, naming the step size that would fit, and
    // the instance steps on.
    let open = instantiate("time3");
    assert_eq!(open.setup_experiment(0.0, None), fmi2OK);
    assert_eq!(open.enter_init(), fmi2OK);
    open.set_parameters(&Setup::small(1e-6));
    assert_eq!(open.exit_init(), fmi2OK);
    let s = open.step(0.0, 1e3);
    assert_error_logged(&open, s, &["particle updates", "at most"]);
    assert_eq!(open.step(0.0, h), fmi2OK, "{:?}", open.records());
}

/// An importer's sine input A sin(w t) at `f` [Hz]: w, the input and its
/// derivative.
fn sine(f: f64) -> (f64, impl Fn(f64) -> f64, impl Fn(f64) -> f64) {
    let w = 2.0 * PI * f;
    (
        w,
        move |t: f64| A * (w * t).sin(),
        move |t: f64| A * w * (w * t).cos(),
    )
}

/// One communication step of the direct drive: the input `u` and its
/// slope `du` at t, then fmi2DoStep(t, h), each fmi2OK.
#[track_caller]
fn drive_step(inst: &Inst, t: f64, h: f64, u: f64, du: f64) {
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[u]), fmi2OK);
    let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[1], &[du]);
    assert_eq!(s, fmi2OK);
    assert_eq!(inst.step(t, h), fmi2OK);
}

// ---------------------------------------------------------------------------
// 12. Direct drive
// ---------------------------------------------------------------------------

/// Goal: in direct mode (drive.mode = 2) the input drive.amplitude is the
/// top-face displacement: without input derivatives drive.u3 holds the
/// input; with first derivatives the drive follows the line value + slope
/// (t - t_i) over the step and drive.u3 at the communication point is its
/// end value; order 2 is refused.
/// Setup: the small scene, drive.mode = 2, an importer's sine u(t) = A
/// sin(2 pi f t) sampled at communication points h = 10 dt (grid points).
/// Reference: u(t_i) (held) and u(t_i) + u'(t_i) h (first order); the sine
/// itself within the extrapolation error.
/// Tolerance: held value bitwise; the line's end value to 1e-12 A; the sine
/// to A (2 pi f h)^2 / 2 = 2.3 % of A.
#[test]
fn direct_drive_follows_the_input() {
    let setup = Setup::small(2e-5).integer(vr::DRIVE_MODE, 2);
    let (w, u, du) = sine(F);
    for with_derivative in [false, true] {
        let inst = instantiate("direct");
        inst.init(&setup);
        let dt = inst.real(vr::SOLVER_TIME_STEP);
        let h = 10.0 * dt;
        let mut t = 0.0;
        for i in 0..20 {
            assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[u(t)]), fmi2OK);
            if with_derivative {
                let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[1], &[du(t)]);
                assert_eq!(s, fmi2OK, "{:?}", inst.records());
            }
            assert_eq!(inst.step(t, h), fmi2OK, "{:?}", inst.records());
            let got = inst.real(vr::DRIVE_U3);
            if with_derivative {
                let line = u(t) + du(t) * h;
                assert!(
                    (got - line).abs() <= 1e-12 * A,
                    "step {i}: {got:e} vs {line:e}"
                );
                let err = A * (w * h).powi(2) / 2.0;
                assert!((got - u(t + h)).abs() <= err, "step {i}: {got:e} vs sine");
            } else {
                assert_eq!(got.to_bits(), u(t).to_bits(), "step {i}: held input");
            }
            assert_finite(&inst.outputs(), t);
            t += h;
        }
        // The wave reaches probe A.
        assert!(inst.real(vr::PROBE_U3).abs() > 0.0);
        // Order 2 is refused; the instance goes on.
        let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[2], &[0.0]);
        assert_error_logged(&inst, s, &["order 2", "only order 1"]);
        let s = inst.set_input_derivatives(&[vr::PROBE_U3], &[1], &[0.0]);
        assert_error_logged(&inst, s, &["not an input"]);
        assert_eq!(inst.step(t, h), fmi2OK);
    }
}

/// Goal: with communication points between grid points, the direct drive's
/// output at a communication point lies on the input's line: the grid point
/// just past the communication point continues the line, so the linear
/// interpolation between the grid points around it is exact.
/// Setup: as direct_drive_follows_the_input with h = 0.37 us (10.9 dt).
/// Reference: u(t_i) + u'(t_i) h.
/// Tolerance: round-off, 1e-12 A.
#[test]
fn direct_drive_between_grid_points() {
    let setup = Setup::small(1e-5).integer(vr::DRIVE_MODE, 2);
    let (_, u, du) = sine(F);
    let inst = instantiate("direct");
    inst.init(&setup);
    let dt = inst.real(vr::SOLVER_TIME_STEP);
    let h = 0.37e-6;
    let mut t = 0.0;
    for i in 0..20 {
        drive_step(&inst, t, h, u(t), du(t));
        let got = inst.real(vr::DRIVE_U3);
        let line = u(t) + du(t) * h;
        assert!(
            (got - line).abs() <= 1e-12 * A,
            "step {i}: {got:e} vs {line:e} (dt = {dt:e})"
        );
        t += h;
    }
}

/// Goal: in direct drive the FMU outputs the face velocity it gave
/// (drive.velocity) and the plate's reaction on the face (drive.force,
/// positive outwards), which takes energy from the face at the rate of the
/// plane wave's radiation load.
/// Setup: the small scene in direct mode, a 0.2 MHz sine of amplitude A
/// with its derivative, a communication step of one internal step dt, 60
/// steps (4 us: the wave has not reached the crack or the sides).
/// Reference: drive.velocity = the face's move in the step over dt (from
/// the last line's end to this one's, u(t_i) + u'(t_i) dt); the
/// work the face does on the plate, -sum F v h, against the plane-wave
/// load's, sum rho c_P v^2 W h (W = drive.width; the engine test checks the
/// load to 2e-4 on a 1D strip; here the aperture's edges, the lattice's
/// dispersion and the reaction's lag of one internal step count).
/// Tolerance: velocity 1e-9 of A w; the work within 15 % (measured ratio
/// 0.914).
#[test]
fn direct_drive_outputs_the_face_velocity_and_the_reaction() {
    let setup = Setup::small(2e-5).integer(vr::DRIVE_MODE, 2);
    // 0.2 MHz: 15 particles a wavelength at this spacing (at 1 MHz the
    // lattice barely carries the wave and the load is mostly reactive).
    let (w, u, du) = sine(0.2e6);
    let inst = instantiate("direct");
    inst.init(&setup);
    let h = inst.real(vr::SOLVER_TIME_STEP);
    let (rho, c33, width) = (
        inst.real(vr::MATERIAL_DENSITY),
        inst.real(vr::MATERIAL_C33),
        inst.real(vr::DRIVE_WIDTH),
    );
    let mut t = 0.0;
    let (mut work, mut plane, mut last) = (0.0, 0.0, 0.0);
    for i in 0..60 {
        drive_step(&inst, t, h, u(t), du(t));
        let v = inst.real(vr::DRIVE_VELOCITY);
        // The face moved from the last line's end to this one's.
        let end = u(t) + du(t) * h;
        let want = (end - last) / h;
        last = end;
        assert!(
            (v - want).abs() <= 1e-9 * A * w,
            "step {i}: {v:e} vs {want:e}"
        );
        work -= inst.real(vr::DRIVE_FORCE) * v * h;
        plane += rho * (c33 / rho).sqrt() * v * v * width * h;
        t += h;
    }
    let ratio = work / plane;
    println!("direct drive: the face's work {work:.4e} J/m, the plane-wave load's {plane:.4e} J/m, ratio {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.15, "{ratio}");
}

// ---------------------------------------------------------------------------
// 14. fmi2GetRealStatus
// ---------------------------------------------------------------------------

/// Goal: fmi2GetRealStatus(fmi2LastSuccessfulTime) answers the time
/// reached: the start time after exitInit, the end of each step, the same
/// after fmi2Terminate; a refused step does not advance it.
/// Setup: the small scene with startTime = 1 us; steps of 0.1 us.
/// Reference: the importer's own sum of the step sizes.
/// Tolerance: bitwise (the FMU adds h to its time as the importer does).
#[test]
fn last_successful_time() {
    let inst = instantiate("status");
    assert_eq!(inst.setup_experiment(1e-6, Some(3e-6)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&Setup::small(3e-6));
    assert!(ok_or_warning(inst.exit_init()));
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, 1e-6));
    let mut t = 1e-6;
    for _ in 0..10 {
        assert_eq!(inst.step(t, 1e-7), fmi2OK);
        t += 1e-7;
        let (s, got) = inst.real_status(fmi2LastSuccessfulTime);
        assert_eq!((s, got.to_bits()), (fmi2OK, t.to_bits()));
    }
    // The burst starts at startTime: the run equals one from 0, shifted.
    let shifted = inst.outputs();
    let zero = instantiate("zero");
    zero.init(&Setup::small(3e-6));
    let from_zero = zero.run(0.0, 1e-7, 10).last().unwrap().1;
    for j in 0..7 {
        let tol = 1e-9 * from_zero[j].abs().max(1e-30);
        assert!(
            (shifted[j] - from_zero[j]).abs() <= tol,
            "{}",
            OUTPUT_NAMES[j]
        );
    }
    // A refused step leaves the time where it was.
    let s = inst.step(t, 1e-5);
    assert_error_logged(&inst, s, &["passes stopTime"]);
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, t));
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(&Setup::small(3e-6));
    assert_eq!(inst.step(0.0, 1e-7), fmi2OK);
    assert_eq!(inst.terminate(), fmi2OK);
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, 1e-7));
}
