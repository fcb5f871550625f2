//! The time-step benchmark: particle updates per second for the paper's
//! scene, each geometric form, 1 and 2 threads.
//!
//! `cargo bench --bench step [-- --steps N|full --spacings 0.25e-3,0.125e-3 --formulations 1,2 --forms linearised,current --threads 1,2 --precision 64,32 --ftz off,on --skip on,off --simd avx512]`
//!
//! `--formulations` picks the equations of motion (1: the paper's eq. 6,
//! the default; 2: the exact orthotropic equations; 3: the same of high
//! order, src/engine/high_order/; it takes the linearised form only).
//!
//! `--precision 64,32` the state's precision (`solver.singlePrecision`;
//! 32 applies to the linearised form of formulations 1 and 3, the other
//! configurations are left out for it).
//!
//! `--simd baseline|avx2|avx512` caps the runtime dispatch level (default:
//! the best the processor has).
//!
//! Each configuration builds the scene (timed apart: the setup column,
//! mostly the stability limit's power iteration), takes 20 warm-up steps,
//! then times N steps of the whole step (both MPS passes, contact, drive,
//! probes) through `Simulation::advance_to`, as the FMU runs them (with
//! its blow-up checks); `--steps full` times the whole default run (stop time 55 us)
//! instead. The cost of a step depends on where the wave is: rows still
//! exactly at rest are skipped (`--skip off` computes them), and far
//! ahead of the front the numerical precursor passes through the
//! subnormal range, which is slow on x86 unless flushed (`--ftz on`). So
//! N steps from the start are not the average of the run: the full-run
//! column extrapolates them, `--steps full` measures it.
//!
//! CPU/wall is the CPU time of the benchmark's threads over the wall
//! time: below the thread count, other processes took the cores.
//!
//! First it prints the kernel ceiling (`--kernels off` leaves it out): the
//! two kernels of the fused linearised sweep alone on one thread over the
//! interior of the paper's lattice (no faces, crack, skipping or
//! bookkeeping), the most the whole step could reach per core as written,
//! in f64 and f32 (the two precisions of the state).
//! Then the machine's streaming limit for the sweep's memory
//! traffic (`--stream off` leaves it out): the same arrays as the scene
//! (u, v and the next u, two components, f64), touched as the sweep
//! touches them (u read, v read and written, the next u written: 80 bytes
//! per particle with the write-allocate read) by a kernel with next to no
//! arithmetic, and the in-place pattern (u and v read and written, 64
//! bytes). No sweep that streams its state once per step can beat these
//! rates.

use mpscrack::engine::leap::Leap;
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::stencil::{
    accelerate_laplacian_run, strain_laplacian_run, Coefficients, Moduli, Real, SRows, Stencil,
    RING,
};
use mpscrack::engine::{Scene, Simulation};
use std::time::Instant;

/// CPU time [s] of all this process's threads (Linux schedstat).
fn cpu_time() -> f64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return f64::NAN;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .sum::<f64>()
        * 1e-9
}

fn list<T>(args: &[String], flag: &str, parse: impl Fn(&str) -> T, default: Vec<T>) -> Vec<T> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|k| args.get(k + 1))
        .map(|s| s.split(',').map(&parse).collect())
        .unwrap_or(default)
}

fn on_off(flag: &'static str) -> impl Fn(&str) -> bool {
    move |s| match s {
        "on" => true,
        "off" => false,
        other => panic!("{flag} on,off: unknown {other}"),
    }
}

/// The two kernels of the fused linearised sweep alone
/// (`strain_laplacian_run` two rows ahead into a ring,
/// `accelerate_laplacian_run`), on one thread over the interior of an
/// nx x nz lattice of the paper's stencil: no faces, no crack, no rows
/// skipped, no bookkeeping. The ceiling of the whole step on one core, in
/// precision T (f64 as the engine; f32 to see what single precision would
/// give).
struct KernelsOnly<'a, T> {
    k: Coefficients<T>,
    leap: Leap<T>,
    u: [&'a [T]; 2],
    out: [&'a mut [T]; 4],
    ring: [&'a mut [T]; 2],
    nz: usize,
}

impl<T: Real> mpscrack::simd::Kernel for KernelsOnly<'_, T> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let KernelsOnly {
            k,
            leap,
            u,
            out,
            ring,
            nz,
        } = self;
        let ([v1, v3, un1, un3], [r1, r3]) = (out, ring);
        let nx = k.nx;
        let (c0, c1) = (2, nx - 2);
        let mut q = 2;
        for r in 4..nz - 4 {
            while q < r + 3 {
                let (base, a) = ((q % RING) * nx, q * nx + c0);
                let n = c1 - c0;
                let (o1, o3) = (&mut r1[base + c0..base + c1], &mut r3[base + c0..base + c1]);
                let (l1, l3) = (&mut un1[a..a + n], &mut un3[a..a + n]);
                strain_laplacian_run(&k, u[0], u[1], a, o1, o3, l1, l3);
                q += 1;
            }
            let (a, b) = (r * nx + c0, r * nx + c1);
            let (s1, s3) = (SRows::ring(&r1[..], nx), SRows::ring(&r3[..], nx));
            let (w1, w3) = (&mut v1[a..b], &mut v3[a..b]);
            let (n1, n3) = (&mut un1[a..b], &mut un3[a..b]);
            accelerate_laplacian_run(&k, leap, s1, s3, u[0], u[1], a, w1, w3, n1, n3);
        }
    }
}

/// Interior particle updates per second of [`KernelsOnly`] in precision T
/// on the paper's lattice at spacing l0 (the best of 5 rounds of 40
/// sweeps), with the flush of tiny values (`solver.flushSubnormals`) or
/// without.
fn kernel_rate<T: Real>(l0: f64, flush: bool) -> f64 {
    let s = Scene::paper();
    let nx = (s.geometry.width / l0).round() as usize + 1;
    let nz = (s.geometry.height / l0).round() as usize + 1;
    let n = nx * nz;
    let n0 = mpscrack::engine::kernel::n0(s.mesh.radius, l0);
    let st = Stencil::new(s.mesh.radius, l0, n0, nx).expect("twelve-neighbour stencil");
    let rho = s.material.density;
    let m = Moduli {
        a11: (s.material.C11 - 2.0 * s.material.C55) / rho,
        b13: s.material.C13 / rho,
        a33: (s.material.C33 - 2.0 * s.material.C55) / rho,
        g55: 2.0 * s.material.C55 / rho,
    };
    let k = Coefficients::<T>::new(&st, &m);
    // A smooth field of nanometres (no subnormals).
    let u1: Vec<T> = (0..n)
        .map(|i| T::of(1e-9 * (i as f64 * 1e-3).sin()))
        .collect();
    let u3: Vec<T> = (0..n)
        .map(|i| T::of(1e-9 * (i as f64 * 2e-3).cos()))
        .collect();
    let (mut v1, mut v3) = (vec![T::of(1e-3); n], vec![T::of(1e-3); n]);
    let (mut un1, mut un3) = (vec![T::of(0.0); n], vec![T::of(0.0); n]);
    let (mut r1, mut r3) = (vec![T::of(0.0); RING * nx], vec![T::of(0.0); RING * nx]);
    // The best of 5 rounds (other load only ever slows a round down).
    let sweeps = 40;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..sweeps {
            mpscrack::simd::dispatch(KernelsOnly {
                k,
                leap: Leap::new(1e-9, flush),
                u: [&u1, &u3],
                out: [&mut v1, &mut v3, &mut un1, &mut un3],
                ring: [&mut r1, &mut r3],
                nz,
            });
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(&v1);
    ((nx - 4) * (nz - 8) * sweeps) as f64 / best
}

/// Particle updates per second of the bare memory traffic over `n`
/// particles on `threads` threads: `in_place` false streams u (read),
/// v (read, write), un (write); true u and v (read, write).
fn stream_rate(n: usize, threads: usize, in_place: bool) -> f64 {
    let mk = || vec![1e-9_f64; n];
    let (mut u1, mut u3, mut v1, mut v3, mut w1, mut w3) = (mk(), mk(), mk(), mk(), mk(), mk());
    let c = 1e-3;
    let chunk = n.div_ceil(threads);
    let mut pass = || {
        std::thread::scope(|sc| {
            let parts = u1
                .chunks_mut(chunk)
                .zip(u3.chunks_mut(chunk))
                .zip(v1.chunks_mut(chunk))
                .zip(v3.chunks_mut(chunk))
                .zip(w1.chunks_mut(chunk))
                .zip(w3.chunks_mut(chunk));
            for (((((u1, u3), v1), v3), w1), w3) in parts {
                sc.spawn(move || {
                    for k in 0..u1.len() {
                        v1[k] += c * u1[k];
                        v3[k] += c * u3[k];
                        if in_place {
                            u1[k] -= c * v1[k];
                            u3[k] -= c * v3[k];
                        } else {
                            w1[k] = u1[k] - c * v1[k];
                            w3[k] = u3[k] - c * v3[k];
                        }
                    }
                });
            }
        })
    };
    pass();
    let reps = (2e9 / n as f64).ceil() as usize;
    let t = Instant::now();
    for _ in 0..reps {
        pass();
    }
    let rate = (n * reps) as f64 / t.elapsed().as_secs_f64();
    std::hint::black_box((&u1, &u3, &v1, &v3, &w1, &w3));
    rate
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: Option<u64> = list(
        &args,
        "--steps",
        |s| (s != "full").then(|| s.parse().expect("--steps N|full")),
        vec![Some(300)],
    )[0];
    let spacings = list(
        &args,
        "--spacings",
        |x| x.parse::<f64>().expect("--spacings a,b"),
        vec![0.25e-3, 0.125e-3],
    );
    let forms = list(
        &args,
        "--forms",
        |f| match f {
            "linearised" => GeometricForm::Linearised,
            "current" => GeometricForm::Current,
            other => panic!("--forms linearised,current: unknown {other}"),
        },
        vec![GeometricForm::Linearised, GeometricForm::Current],
    );
    let formulations = list(
        &args,
        "--formulations",
        |f| match f {
            "1" => Formulation::Paper,
            "2" => Formulation::Exact,
            "3" => Formulation::HighOrder,
            other => panic!("--formulations 1,2,3: unknown {other}"),
        },
        vec![Formulation::Paper],
    );
    let threads = list(
        &args,
        "--threads",
        |x| x.parse::<u32>().expect("--threads 1,2"),
        vec![1, 2],
    );
    let precisions = list(
        &args,
        "--precision",
        |p| match p {
            "64" => false,
            "32" => true,
            other => panic!("--precision 64,32: unknown {other}"),
        },
        vec![false],
    );
    // Flush-to-zero: the engine's choice for the configuration unless
    // given (off in double precision, on in single).
    let ftz: Vec<Option<bool>> = list(&args, "--ftz", |s| Some(on_off("--ftz")(s)), vec![None]);
    let skip = list(&args, "--skip", on_off("--skip"), vec![true]);
    if let Some(level) = list(
        &args,
        "--simd",
        |l| match l {
            "baseline" => Some(mpscrack::simd::Level::Baseline),
            "avx2" => Some(mpscrack::simd::Level::Avx2),
            "avx512" => Some(mpscrack::simd::Level::Avx512),
            other => panic!("--simd baseline|avx2|avx512: unknown {other}"),
        },
        vec![None],
    )[0]
    {
        mpscrack::simd::set_max_level(level);
    }
    let stop = model_description::DEFAULT_STOP_TIME;
    println!("SIMD level: {:?}", mpscrack::simd::level());
    if list(&args, "--kernels", on_off("--kernels"), vec![true])[0] {
        println!("\nKernel ceiling (the fused linearised sweep's two kernels alone, one thread, interior only):\n");
        println!("| l0 [mm] | flush | f64 [M interior updates/s] | f32 [M interior updates/s] |");
        println!("|---|---|---|---|");
        for &l0 in &spacings {
            for flush in [false, true] {
                let (a, b) = (kernel_rate::<f64>(l0, flush), kernel_rate::<f32>(l0, flush));
                let f = if flush { "on" } else { "off" };
                println!("| {} | {f} | {:.1} | {:.1} |", l0 * 1e3, a / 1e6, b / 1e6);
            }
        }
        println!();
    }
    if list(&args, "--stream", on_off("--stream"), vec![true])[0] {
        println!("\nStreaming limit (the sweep's memory traffic alone):\n");
        println!(
            "| l0 [mm] | particles | threads | 80 B/particle (u, v, next u) [M updates/s] | GB/s | 64 B/particle (in place) [M updates/s] | GB/s |"
        );
        println!("|---|---|---|---|---|---|---|");
        for &l0 in &spacings {
            let mut s = Scene::paper();
            s.mesh.spacing = l0;
            let n = ((s.geometry.width / l0).round() as usize + 1)
                * ((s.geometry.height / l0).round() as usize + 1);
            for &t in &threads {
                let (a, b) = (
                    stream_rate(n, t as usize, false),
                    stream_rate(n, t as usize, true),
                );
                println!(
                    "| {} | {n} | {t} | {:.0} | {:.1} | {:.0} | {:.1} |",
                    l0 * 1e3,
                    a / 1e6,
                    a * 80.0 / 1e9,
                    b / 1e6,
                    b * 64.0 / 1e9
                );
            }
        }
        println!();
    }
    println!(
        "| l0 [mm] | formulation | form | threads | precision | ftz | skip | particles | setup [s] | dt [ns] | steps timed | wall [s] | CPU/wall | M updates/s | full run (55 us) [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &l0 in &spacings {
        for (&formulation, &form) in formulations
            .iter()
            .flat_map(|f| forms.iter().map(move |g| (f, g)))
        {
            for (&threads, &single) in threads
                .iter()
                .flat_map(|t| precisions.iter().map(move |p| (t, p)))
            {
                if single
                    && (formulation == Formulation::Exact || form != GeometricForm::Linearised)
                {
                    continue;
                }
                if formulation == Formulation::HighOrder && form != GeometricForm::Linearised {
                    continue;
                }
                for &ftz in &ftz {
                    for &skip in &skip {
                        let mut s = Scene::paper();
                        s.solver.single_precision = single;
                        s.mesh.spacing = l0;
                        s.solver.geometry = form;
                        s.solver.formulation = formulation;
                        s.solver.threads = threads;
                        let setup = Instant::now();
                        let mut sim = Simulation::new(&s, 0.0).expect("paper scene");
                        let setup = setup.elapsed().as_secs_f64();
                        if let Some(on) = ftz {
                            sim.set_flush_subnormals(on);
                        }
                        sim.set_skip_at_rest(skip);
                        let full_steps = (stop / sim.dt()).ceil() as u64;
                        let n = match steps {
                            Some(n) => {
                                for _ in 0..20 {
                                    sim.step();
                                }
                                n
                            }
                            None => full_steps,
                        };
                        let (t, c) = (Instant::now(), cpu_time());
                        // As the FMU steps: advance_to (blow-up checks
                        // included, the steps run on the pool's threads).
                        let t_end = sim.time() + n as f64 * sim.dt();
                        sim.advance_to(t_end, |_| {}).expect("stable run");
                        let wall = t.elapsed().as_secs_f64();
                        let cpu = cpu_time() - c;
                        let rate = sim.particles() as f64 * n as f64 / wall;
                        let on = |b: bool| if b { "on" } else { "off" };
                        println!(
                            "| {} | {} | {:?} | {} | {} | {} | {} | {} | {setup:.2} | {:.3} | {} | {:.3} | {:.2} | {:.1} | {:.1} |",
                            l0 * 1e3,
                            formulation.number(),
                            form,
                            threads,
                            if single { "f32" } else { "f64" },
                            on(sim.flush_subnormals()),
                            on(skip),
                            sim.particles(),
                            sim.dt() * 1e9,
                            n,
                            wall,
                            cpu / wall,
                            rate / 1e6,
                            full_steps as f64 * sim.particles() as f64 / rate
                        );
                    }
                }
            }
        }
    }
}
