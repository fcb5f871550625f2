//! `--snapshots`: the frames' count, times, pixels and files, the VTK
//! values against the engine, the options' checks, and the probe outputs
//! of the in-process snapshot path against the FMU's.
//!
//! The scene of every test: the paper's plate at l0 = 1 mm (51 x 101
//! particles), fast in a debug build.

mod common;

use std::path::Path;

use fmu::runner::{Assignment, Experiment, OUTPUTS};
use fmu::snapshots::{self, Field, Recorder, Snapshots};
use indicatif::ProgressBar;
use mpscrack::engine::Simulation;

const NX: usize = 51;
const NZ: usize = 101;

/// The 1 mm scene on one thread by the paper's method (formulation 1 in
/// double precision, the bounds below were measured with it), then
/// `extra` (later assignments win).
fn experiment(extra: &[&str], stop: f64) -> Experiment {
    let mut sets: Vec<Assignment> = [
        "solver.formulation=1",
        "solver.singlePrecision=false",
        "mesh.spacing=1e-3",
        "solver.threads=1",
    ]
    .iter()
    .chain(extra)
    .map(|s| s.parse().unwrap())
    .collect();
    sets.dedup_by(|a, b| a.name == b.name);
    Experiment {
        sets,
        stop_time: Some(stop),
        step: Some(1e-7),
    }
}

fn tempdir(prefix: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(prefix)
        .tempdir()
        .expect("temporary directory")
}

/// Runs `exp` with snapshots into `dir`; returns the run and the frames.
fn run_with(exp: &Experiment, opts: &Snapshots) -> (fmu::runner::Run, snapshots::Frames) {
    opts.check(exp.stop_time.unwrap()).unwrap();
    let mut rec = Recorder::new(opts, opts.dir.clone(), 0.0);
    let run = snapshots::simulate(exp, &ProgressBar::hidden(), &mut rec).unwrap();
    (run, rec.finish(None).unwrap())
}

fn decode_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// The field area of the frames at 51 x 101 particles: each particle 7 x 7
/// pixels (the lattice scaled up by a whole factor to about 800 pixels
/// along its longer side), 24 pixels from the left, 60 from the top.
const FW: usize = 7 * NX;
const FH: usize = 7 * NZ;
const LEFT: usize = 24;
const TOP: usize = 60;

/// The mean distance from the white at zero displacement over the field
/// area, and the fraction of its pixels that are visibly coloured.
fn field_stats(w: u32, rgb: &[u8]) -> (f64, f64) {
    let (mut sum, mut coloured) = (0.0, 0usize);
    for y in TOP + 2..TOP + FH - 2 {
        for x in LEFT + 2..LEFT + FW - 2 {
            let o = 3 * (y * w as usize + x);
            let d: f64 = rgb[o..o + 3]
                .iter()
                .map(|&c| (c as f64 - 247.0).abs())
                .sum();
            sum += d;
            coloured += (d > 30.0) as usize;
        }
    }
    let n = ((FW - 4) * (FH - 4)) as f64;
    (sum / n, coloured as f64 / n)
}

/// The raw appended Float32 arrays u1 and u3 of a .vti file, after
/// checking its header.
fn read_vti(path: &Path) -> (f64, Vec<f32>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    let start = bytes
        .windows(22)
        .position(|w| w == b"<AppendedData encoding")
        .unwrap();
    let head = std::str::from_utf8(&bytes[..start]).unwrap();
    let extent = format!("WholeExtent=\"0 {} 0 {} 0 0\"", NX - 1, NZ - 1);
    assert!(head.contains(&extent), "{head}");
    assert!(head.contains("Spacing=\"1e-3 1e-3 1e-3\""), "{head}");
    assert!(head.contains("Name=\"u1\" format=\"appended\" offset=\"0\""));
    let n = NX * NZ;
    let offset3 = format!("Name=\"u3\" format=\"appended\" offset=\"{}\"", 8 + 4 * n);
    assert!(head.contains(&offset3), "{head}");
    let time: f64 = head
        .split("Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">")
        .nth(1)
        .unwrap()
        .split('<')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let data = start + bytes[start..].iter().position(|&b| b == b'_').unwrap() + 1;
    let array = |at: usize| -> Vec<f32> {
        let len = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        assert_eq!(len, 4 * n, "the point count of {}", path.display());
        bytes[at + 8..at + 8 + len]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect()
    };
    let (u1, u3) = (array(data), array(data + 8 + 4 * n));
    assert!(bytes[data + 16 + 8 * n..].starts_with(b"\n  </AppendedData>\n</VTKFile>"));
    (time, u1, u3)
}

#[test]
fn frames_follow_the_interval_and_show_the_wave() {
    let dir = tempdir("mpscrack-snapshots-");
    let exp = experiment(&[], 8e-6);
    let mut opts = Snapshots::new(dir.path().join("frames"));
    opts.interval = 1e-6;
    let (run, f) = run_with(&exp, &opts);
    let dt = run.time_step;

    // Frames at 0, 1, .. 8 us: the first internal step at or after each.
    assert_eq!(f.times.len(), 9);
    for (k, &t) in f.times.iter().enumerate() {
        let due = k as f64 * 1e-6;
        assert!(t >= due - 1e-6 * dt && t < due + dt, "frame {k} at {t:e} s");
    }
    let csv = std::fs::read_to_string(f.dir.join("frames.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9);

    // PNG: the size of the layout, blank at t = 0, the wave later.
    assert_eq!(f.png.len(), 9);
    let (w0, h0, first) = decode_png(&f.png[0]);
    assert_eq!((w0 as usize, h0 as usize), (LEFT + FW + 130, TOP + FH + 48));
    let (m0, c0) = field_stats(w0, &first);
    let mut last = (m0, c0);
    for p in &f.png[1..] {
        let (w, h, rgb) = decode_png(p);
        assert_eq!((w, h), (w0, h0));
        last = field_stats(w, &rgb);
    }
    assert!(
        c0 < 0.01,
        "the field at t = 0 is white except the marks: {c0}"
    );
    assert!(
        last.1 > 0.05 && last.0 > 5.0 * m0.max(0.1),
        "the wave shows at 8 us: {last:?} against {:?}",
        (m0, c0)
    );
    // The scale is the run's largest |u3|: the driven face, about the drive
    // amplitude (10 nm).
    assert_eq!(f.clip, f.largest);
    assert!(f.largest > 5e-9 && f.largest < 2e-8, "{}", f.largest);

    // The GIF: one frame per PNG, the PNGs' size.
    let mut opt = gif::DecodeOptions::new();
    opt.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opt.read_info(std::fs::File::open(&f.gif).unwrap()).unwrap();
    assert_eq!((dec.width() as u32, dec.height() as u32), (w0, h0));
    let mut frames = 0;
    while dec.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert_eq!(frames, 9);

    // VTK: the collection lists every frame with its time; each file holds
    // the engine's u1, u3 at that time (in Float32).
    let pvd = std::fs::read_to_string(f.pvd.as_ref().unwrap()).unwrap();
    assert_eq!(pvd.matches("<DataSet ").count(), 9);
    let scene = snapshots::scene_of(&exp).unwrap();
    let mut sim = Simulation::new(&scene, 0.0).unwrap();
    for k in [0, 4, 8] {
        assert!(pvd.contains(&format!(
            "timestep=\"{:e}\" group=\"\" part=\"0\" file=\"vtk/frame_{k:04}.vti\"",
            f.times[k]
        )));
        let (t, u1, u3) = read_vti(&f.dir.join(format!("vtk/frame_{k:04}.vti")));
        assert_eq!(t, f.times[k]);
        sim.advance_to(t, |_| {}).unwrap();
        assert!((sim.time() - t).abs() < 1e-6 * dt);
        let (e1, e3) = sim.displacements();
        let narrow = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<_>>();
        assert_eq!(u1, narrow(&e1), "u1 of frame {k}");
        assert_eq!(u3, narrow(&e3), "u3 of frame {k}");
        if k > 0 {
            assert!(u3.iter().any(|&x| x != 0.0));
        }
    }
}

#[test]
fn bad_options_name_the_option() {
    let dir = tempdir("mpscrack-snapshots-bad-");
    let exp = experiment(&[], 1e-6);
    let out = dir.path().join("out");
    let no_fmu = dir.path().join("none.fmu");
    let err = |opts: &Snapshots| {
        format!(
            "{:#}",
            fmu::runner::run(&no_fmu, &exp, &out, Some(opts)).unwrap_err()
        )
    };
    for bad in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        let mut o = Snapshots::new(dir.path().join("frames"));
        o.interval = bad;
        let e = err(&o);
        assert!(e.contains("--snapshot-interval"), "{bad}: {e}");
    }
    let mut o = Snapshots::new(dir.path().join("frames"));
    o.interval = 1e-12;
    assert!(err(&o).contains("--snapshot-interval"));
    o.interval = 1e-7;
    o.clip = Some(-1.0);
    assert!(err(&o).contains("--snapshot-clip"));
    // A directory under a regular file cannot be made.
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = Snapshots::new(file.join("frames"));
    let e = err(&o);
    assert!(e.contains("--snapshots") && e.contains("a-file"), "{e}");
    assert!(!out.exists(), "nothing ran");
}

// ---------------------------------------------------------------------------
// Against the FMU
// ---------------------------------------------------------------------------

/// The probe outputs of the snapshot path equal the FMU's bit for bit at
/// every communication point: formulation 1 with the crack (the burst
/// reaches and claps it), formulation 3 (its twins are not drawn but
/// stepped), and the direct drive; |u| frames on the way.
#[test]
fn snapshot_path_outputs_equal_the_fmu_path() {
    let dir = tempdir("mpscrack-snapshots-fmu-");
    let fmu_path = dir.path().join("MpsCrack.fmu");
    fmu::package::write_fmu(&fmu_path, common::cdylib()).unwrap();
    let fmu = fmu::runner::open_fmu(&fmu_path).unwrap();
    // The crack 10 mm below the top face so the burst claps it early.
    let near = ["crack.x3=0.09", "probe2.x3=0.08"];
    let cases: [(&str, Vec<&str>); 3] = [
        ("formulation 1", near.to_vec()),
        (
            "formulation 3",
            [&near[..], &["solver.formulation=3"]].concat(),
        ),
        (
            "direct drive",
            [&near[..], &["drive.mode=2", "drive.amplitude=2e-9"]].concat(),
        ),
    ];
    for (k, (label, sets)) in cases.iter().enumerate() {
        let exp = experiment(sets, 1.2e-5);
        let through_fmu = fmu::runner::simulate(&fmu, label, &exp, &ProgressBar::hidden()).unwrap();
        let mut opts = Snapshots::new(dir.path().join(format!("frames{k}")));
        opts.interval = 0.7e-6;
        opts.field = Field::Magnitude;
        opts.vtk = k == 0;
        let (in_process, f) = run_with(&exp, &opts);
        assert_eq!(f.times.len(), 18, "{label}");
        assert_eq!(in_process.time, through_fmu.time, "{label}");
        assert_eq!(in_process.particles, through_fmu.particles, "{label}");
        assert_eq!(in_process.time_step, through_fmu.time_step, "{label}");
        for (name, (a, b)) in OUTPUTS
            .iter()
            .zip(in_process.columns.iter().zip(&through_fmu.columns))
        {
            let first = a
                .iter()
                .zip(b)
                .position(|(x, y)| x.to_bits() != y.to_bits());
            assert_eq!(first, None, "{label}: {name} differs at sample {first:?}");
        }
        let peak = in_process
            .column("probe2.u3")
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(peak > 1e-11, "{label}: the wave reached probe 2 ({peak:e})");
    }
}

/// `fmu paper --snapshots`: both cases in process, each case's frames in
/// its directory, on one colour scale (the larger case's largest |u3|).
#[test]
fn paper_cases_share_one_colour_scale() {
    let dir = tempdir("mpscrack-snapshots-paper-");
    let exp = experiment(&["crack.x3=0.09", "probe2.x3=0.08"], 4e-6);
    let mut opts = Snapshots::new(dir.path().join("frames"));
    opts.interval = 1e-6;
    opts.vtk = false;
    let no_fmu = dir.path().join("none.fmu");
    let (cases, frames) =
        fmu::paper::run_cases(&no_fmu, &exp, &dir.path().join("out"), Some(&opts)).unwrap();
    assert_eq!(cases.len(), 2);
    assert_eq!(frames.len(), 2);
    let largest = frames.iter().fold(0.0f64, |m, f| m.max(f.largest));
    for (f, (case, _)) in frames.iter().zip(fmu::paper::CASES) {
        assert_eq!(f.dir, opts.dir.join(case));
        assert_eq!(f.times.len(), 5);
        assert_eq!(f.clip, largest);
        assert!(f.gif.is_file() && f.png.iter().all(|p| p.is_file()));
        assert!(f.pvd.is_none() && !f.dir.join("vtk").exists());
    }
    assert!(dir.path().join("out/with_crack/probe.csv").is_file());
}
