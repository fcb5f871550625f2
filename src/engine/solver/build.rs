//! Building a simulation from a resolved scene: the lattice, the crack's
//! cut and faces, the operator of the chosen formulation (interaction
//! lists, the fixed stencil's runs, formulation 2's or 3's operator), the
//! threads and their bands, the driven particles and the probes, then the
//! stability limit and the time step's check.

use super::*;
use crate::engine::boundary::Absorber;

/// The operator and what building it found: the crack lines and their cut
/// interactions (the other formulations), formulation 3's faces (it
/// builds its own), the lattice offsets of the interaction lists.
struct Built {
    op: Operator,
    lines: Vec<CrackLine>,
    cut: Vec<Vec<(u32, u32)>>,
    high_faces: Option<Vec<CrackFaces>>,
    offsets: usize,
    /// Particles (the lattice's, and formulation 3's twins).
    n: usize,
}

/// The threads' pool, bands, tasks and per-band scratch.
struct Threads {
    /// How many and why, for the log.
    note: String,
    pool: Option<Arc<Workers>>,
    bands: Vec<usize>,
    tasks: Vec<usize>,
    scratch: Vec<BandScratch>,
}

impl Simulation {
    /// Build the simulation of a resolved scene (every automatic choice
    /// made: [`Scene::resolve`], which [`Simulation::new`] calls) starting
    /// at time `t_start` [s]: validate, lay out the lattice, cut the crack,
    /// compute the stability limit and, with `check_stability`, refuse a
    /// time step above it.
    pub(crate) fn from_resolved(
        resolved: &Resolved,
        t_start: f64,
        check_stability: bool,
    ) -> Result<Self, EngineError> {
        let scene = &resolved.scene;
        let mut advice = scene.validate()?;
        let s = scene.clone();
        let l0 = s.mesh.spacing;
        let lattice = Lattice::with_periodicity(
            s.geometry.width,
            s.geometry.height,
            l0,
            [s.geometry.periodic_x1, s.geometry.periodic_x3],
        );
        let built = operator(&s, &lattice)?;
        // Single precision where the formulation has a sweep for it, else
        // double precision and the log says why.
        let fallback = no_single_sweep(&s, &built.op, built.offsets);
        let single = s.solver.single_precision && fallback.is_none();
        let mut notes = resolved.notes.clone();
        notes.extend(fallback);
        let Built {
            op,
            lines,
            cut,
            high_faces,
            n,
            ..
        } = built;
        let Threads {
            pool,
            bands,
            tasks,
            scratch,
            note: threads_note,
        } = threads(&s, &lattice, &op, single)?;
        let slotted: &[u32] = if op.exact.is_some() || op.high.is_some() {
            &[]
        } else {
            &op.irregular
        };
        let mut ell = Irregular::new(
            slotted, &op.nb, &op.r0, &op.coef, l0, lattice.nx, lattice.nz,
        );
        let dt = s.time_step();
        let faces = faces(&s, &lattice, lines, &cut, high_faces, dt);
        if let Some(f) = &faces {
            let contact: Vec<u32> = f.pairs.iter().flat_map(|p| [p.i, p.j]).collect();
            ell.set_contact(&contact, lattice.nx);
        }
        let driven = driven(&s, &lattice)?;
        if let Some(f) = faces.as_ref().filter(|_| s.crack.enabled) {
            advice.extend(crack_advice(&s, f, op.high.is_some()));
        }
        let probes = [
            ProbeStencil::new(&lattice, s.probe.x1, s.probe.x3),
            ProbeStencil::new(&lattice, s.probe2.x1, s.probe2.x3),
        ];
        let drive = match s.drive.mode {
            DriveMode::Burst => DriveState::Burst {
                amplitude: s.drive.amplitude,
            },
            DriveMode::Direct => DriveState::Direct {
                value: 0.0,
                slope: 0.0,
                t0: t_start,
            },
        };
        let faces_pairs = faces.as_ref().map_or(0, |f| f.pairs.len());
        // The rows a row's update reads either side.
        let reach = op
            .high
            .as_ref()
            .map_or(fused::REACH_OF_BOTH_PASSES, |h| h.row_reach);
        let mut sim = Simulation {
            // The fused sweep keeps pass-1 rows in a ring, so a row's
            // neighbours must be the rows next to it (no wrap along x3).
            sweep: Sweep::of(&op, single, &lattice, true),
            live: Live::new(lattice.nz, reach),
            lattice,
            op,
            faces,
            dt,
            stability_limit: f64::INFINITY,
            t_start,
            step: 0,
            driven,
            drive,
            probes,
            u1: vec![0.0; n],
            u3: vec![0.0; n],
            v1: vec![0.0; n],
            v3: vec![0.0; n],
            s1: vec![0.0; n],
            s3: vec![0.0; n],
            a1: vec![0.0; n],
            a3: vec![0.0; n],
            un1: vec![0.0; n],
            un3: vec![0.0; n],
            single: None,
            ell,
            pool,
            bands,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            tasks,
            scratch,
            // In single precision always: f32's floor (8.1e-28) is some 8
            // orders of magnitude below the state's own round-off at any
            // drive of the scene (6e-20 m at 1e-12 m), and its subnormals
            // (below 1.2e-38) would be computed slowly.
            flush: s.solver.flush_subnormals || single,
            prev: Outputs::default(),
            cur: Outputs::default(),
            listener: Listener::new(&s, dt),
            advice,
            notes,
            threads_note,
            transitions: Vec::with_capacity(faces_pairs),
            slip: vec![0.0; faces_pairs],
            dissipated: 0.0,
            piola: Default::default(),
            absorber: None,
            scene: s,
        };
        let site = |i| sim.site(i);
        sim.absorber = Absorber::new(&sim.scene, &sim.lattice, dt, n, site);
        sim.stability_limit = sim.compute_stability_limit();
        if check_stability {
            sim.check_time_step()?;
        }
        if single {
            sim.single = Some(Box::new(Fields::zeros(n)));
        }
        sim.cur = sim.measure();
        sim.listen_afresh();
        sim.prev = sim.cur;
        Ok(sim)
    }

    /// Refuse a time step above the stability limit (less the margin),
    /// naming the crack's springs when they set it.
    fn check_time_step(&mut self) -> Result<(), EngineError> {
        let dt = self.dt;
        if dt <= self.stability_limit * (1.0 - STABILITY_MARGIN) {
            return Ok(());
        }
        if let Some(e) = self.contact_stability_error() {
            return Err(SceneError(vec![e]).into());
        }
        let max_courant = self.max_stable_courant();
        Err(SceneError(vec![FieldError {
            field: "solver.courant",
            message: format!(
                "{} gives dt = {dt:.4e} s, above the stability limit {:.4e} s of this scene (with the {:.0}% margin: allowed range (0, {max_courant:.4}])",
                self.scene.solver.courant,
                self.stability_limit,
                STABILITY_MARGIN * 100.0
            ),
        }])
        .into())
    }
}

/// The operator of the scene's formulation on `lattice`, with the cut of
/// the enabled cracks.
fn operator(s: &Scene, lattice: &Lattice) -> Result<Built, EngineError> {
    let l0 = s.mesh.spacing;
    let offs = lattice_offsets(s.mesh.radius);
    let mps = Mps {
        re: s.mesh.radius * l0,
        n0: n0(s.mesh.radius, l0),
    };
    let cracks = s.enabled_cracks();
    let lines = crack_lines(s, lattice);
    // Formulation 3 has particles of its own (the lattice's and the
    // cracks' twins) and no MPS interaction lists.
    let high = high_order::high_order_operator(s, lattice, &cracks)?;
    let n = high.as_ref().map_or(lattice.len(), |h| h.0.len());
    let mps_lists = if high.is_some() { 0 } else { lattice.len() };
    let cut = if high.is_some() {
        vec![Vec::new(); lines.len()]
    } else {
        cut_interactions(lattice, &lines, &offs)
    };
    let (nb, r0) = Neighbours::of_lattice(lattice, &offs, &cut, mps_lists);
    let coef = r0.iter().map(|&d| mps.coefficients(d, d)).collect();
    let m = &s.material;
    let exact = exact_operator(s, &nb, &r0, lattice.nx)?;
    // The paper's fixed stencil does not apply to formulation 2.
    let stencil = Stencil::new(s.mesh.radius, l0, mps.n0, lattice.nx)
        .filter(|_| exact.is_none() && high.is_none());
    let (high, high_faces) = match high {
        Some((h, f)) => (Some(h), Some(f)),
        None => (None, None),
    };
    let (runs, irregular) = classify(lattice, &nb, stencil.as_ref());
    let row_runs = (0..=lattice.nz)
        .map(|q| runs.partition_point(|r| r.start < q * lattice.nx))
        .collect();
    let bonds = stencil
        .as_ref()
        .map(|st| bonds(st, l0, mps.n0))
        .unwrap_or_default();
    let op = Operator {
        nb,
        r0,
        coef,
        mps,
        m: Moduli {
            a11: (m.C11 - 2.0 * m.C55) / m.density,
            b13: m.C13 / m.density,
            a33: (m.C33 - 2.0 * m.C55) / m.density,
            g55: 2.0 * m.C55 / m.density,
        },
        stencil,
        bonds,
        current: s.solver.geometry == GeometricForm::Current,
        runs,
        row_runs,
        irregular,
        exact,
        high,
    };
    Ok(Built {
        op,
        lines,
        cut,
        high_faces,
        offsets: offs.len(),
        n,
    })
}

/// Why single precision, asked for, does not apply to `op` (None: it
/// applies, or it was not asked for): formulation 3 and formulation 1
/// linearised, not periodic along x3, on its fixed stencil of twelve
/// neighbours have a single-precision sweep.
fn no_single_sweep(s: &Scene, op: &Operator, offsets: usize) -> Option<String> {
    let sv = &s.solver;
    if !sv.single_precision {
        return None;
    }
    let why = match sv.formulation {
        Formulation::HighOrder => return None,
        Formulation::Exact => String::new(),
        Formulation::Paper if sv.geometry == GeometricForm::Current => {
            " in the current configuration (solver.geometry = 2)".to_string()
        }
        Formulation::Paper if s.geometry.periodic_x3 => " periodic along x3".to_string(),
        Formulation::Paper if op.stencil.is_none() => format!(
            " off its fixed stencil of twelve neighbours (2 < mesh.radius < sqrt 5; mesh.radius = {} gives {offsets})",
            s.mesh.radius
        ),
        Formulation::Paper => return None,
    };
    Some(format!(
        "solver.singlePrecision = true: formulation {}{why} has no single-precision sweep; the state is held in double precision",
        sv.formulation.number()
    ))
}

/// The worker threads (`solver.threads`, 0: every core), their row bands
/// (and the smaller tasks of formulation 2's sweeps) and band scratch.
///
/// Every core even for the smallest scenes: within one call of many steps
/// two threads pay from a few hundred particles on (docs/performance.md,
/// "Small scenes"); only one step per call loses to the hand-off.
fn threads(
    s: &Scene,
    lattice: &Lattice,
    op: &Operator,
    single: bool,
) -> Result<Threads, EngineError> {
    let (threads, note) = match s.solver.threads {
        0 => {
            let t = std::thread::available_parallelism().map_or(1, |n| n.get());
            (t, format!("solver.threads = 0: {t} threads (every core)"))
        }
        t => (t as usize, format!("solver.threads = {t}")),
    };
    let pool = if threads > 1 {
        Some(Arc::new(Workers::new(threads)?))
    } else {
        None
    };
    let bands = bands(lattice, threads);
    let tasks = match threads {
        1 => bands.clone(),
        t => self::bands(lattice, t * TASKS_PER_THREAD),
    };
    let scratch = (0..bands.len() - 1)
        .map(|_| BandScratch::new(lattice.nx, lattice.nz, op.current, single))
        .collect();
    Ok(Threads {
        note,
        pool,
        bands,
        tasks,
        scratch,
    })
}

/// The enabled cracks' faces and contact pairs, their springs set for
/// the time step `dt` (formulation 3's from its own faces).
fn faces(
    s: &Scene,
    lattice: &Lattice,
    lines: Vec<CrackLine>,
    cut: &[Vec<(u32, u32)>],
    high_faces: Option<Vec<CrackFaces>>,
    dt: f64,
) -> Option<CrackFaces> {
    let l0 = s.mesh.spacing;
    let mass = s.material.density * l0 * l0;
    let each = match high_faces {
        // Formulation 3: eq. (9)'s spring k' m_i / dt^2 with the face
        // particles' own mass m_i = m w_i (their quadrature weight), so
        // its gain per unit mass is the other formulations'.
        Some(all) => all,
        None => crack_faces(lattice, lines, cut),
    };
    let cracks = s.enabled_cracks();
    CrackFaces::merge(
        each.into_iter()
            .zip(&cracks)
            .map(|(mut f, c)| {
                let length = crack_length_inside(c, &s.geometry);
                set_contact(&mut f, c, length, l0, dt, mass);
                f
            })
            .collect(),
    )
}

/// The top-face particles inside the transducer aperture (none without a
/// drive); an aperture that holds none is refused.
fn driven(s: &Scene, lattice: &Lattice) -> Result<Vec<u32>, EngineError> {
    let l0 = s.mesh.spacing;
    let top = lattice.nz - 1;
    let (a0, a1) = (
        s.drive.x1 - s.drive.width / 2.0,
        s.drive.x1 + s.drive.width / 2.0,
    );
    let tol = 1e-9 * l0;
    let drive_on = s.drive.width > 0.0 && !s.geometry.periodic_x3;
    let driven: Vec<u32> = (0..lattice.nx)
        .filter(|_| drive_on)
        .filter(|&ix| {
            let x = ix as f64 * l0;
            x >= a0 - tol && x <= a1 + tol
        })
        .map(|ix| (top * lattice.nx + ix) as u32)
        .collect();
    if drive_on && driven.is_empty() {
        return Err(SceneError(vec![FieldError {
            field: "drive.width",
            message: format!(
                "{} m: the aperture holds no particle of the top face (spacing {l0} m); widen it",
                s.drive.width
            ),
        }])
        .into());
    }
    Ok(driven)
}

/// Where the first crack's line was put when it is off its requested x3
/// (between rows, or formulation 3's nearest row).
fn crack_advice(s: &Scene, f: &CrackFaces, high: bool) -> Option<String> {
    let shift = f.line.centre[1] - s.crack.x3;
    if shift == 0.0 {
        None
    } else if high {
        Some(format!(
            "crack.x3 = {} m: formulation 3 puts a horizontal crack on the nearest particle row, here x3 = {} m ({shift:+.3e} m, at most half a spacing)",
            s.crack.x3, f.line.centre[1]
        ))
    } else {
        Some(format!(
            "crack.x3 = {} m: a horizontal crack runs midway between two particle rows, here at x3 = {} m ({shift:+.3e} m, at most half a spacing: docs/method.md)",
            s.crack.x3, f.line.centre[1]
        ))
    }
}

/// The operator of formulation 2 for the scene, if it asks for it.
fn exact_operator(
    s: &Scene,
    nb: &Neighbours,
    r0: &[[f64; 2]],
    nx: usize,
) -> Result<Option<ExactOperator>, EngineError> {
    if s.solver.formulation != Formulation::Exact {
        return Ok(None);
    }
    let m = &s.material;
    let c = [m.density, m.C11, m.C13, m.C33, m.C55];
    ExactOperator::new(nb, r0, c, s.mesh.radius, s.mesh.spacing, nx)
        .map(Some)
        .map_err(|message| {
            SceneError(vec![FieldError {
                field: "solver.formulation",
                message,
            }])
            .into()
        })
}

/// Split every row into runs of regular particles (whose interaction list
/// is exactly the stencil's twelve neighbours, in order) and the rest.
fn classify(lat: &Lattice, nb: &Neighbours, stencil: Option<&Stencil>) -> (Vec<Run>, Vec<u32>) {
    let offs = stencil.map(|s| s.offsets()).unwrap_or_default();
    let regular = |i: usize| {
        stencil.is_some() && {
            let list = nb.of(i);
            list.len() == offs.len()
                && list
                    .iter()
                    .zip(&offs)
                    .all(|(&j, &o)| j as isize == i as isize + o)
        }
    };
    let mut runs: Vec<Run> = Vec::new();
    let mut irregular = Vec::new();
    for iz in 0..lat.nz {
        for ix in 0..lat.nx {
            let i = iz * lat.nx + ix;
            let r = regular(i);
            if !r {
                irregular.push(i as u32);
            }
            match runs.last_mut() {
                Some(last) if last.regular == r && ix > 0 => last.end = i + 1,
                _ => runs.push(Run {
                    start: i,
                    end: i + 1,
                    regular: r,
                }),
            }
        }
    }
    (runs, irregular)
}

/// Row-aligned particle ranges, one per thread, of near-equal size.
fn bands(lat: &Lattice, threads: usize) -> Vec<usize> {
    let t = threads.clamp(1, lat.nz);
    (0..=t).map(|k| (k * lat.nz / t) * lat.nx).collect()
}
