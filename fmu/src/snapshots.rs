//! `--snapshots DIR` of `fmu run` and `fmu paper`: the wavefield over the
//! plate, u3 or |u| at the lattice sites, as PNG frames, an animated GIF
//! and VTK image data with a ParaView collection.
//!
//! The field is the engine's state, so a run with snapshots drives the
//! engine in process ([`simulate`]), not the FMU's shared library: the same
//! scene the FMU builds from the same `--set` values (the FMU's defaults,
//! `scene.file` read first, then the other assignments), the same
//! `Simulation::new`, `set_input` and `advance_to` calls at the same
//! communication points as the FMU's fmi2DoStep, so the probe outputs are
//! the FMU's bit for bit (`fmu/tests/snapshots.rs`). Frames are read
//! between `advance_to` calls, never inside the time-step loop: a run
//! without `--snapshots` does not take this path at all.
//!
//! Which state a frame shows: the first internal step at or after each
//! multiple of the interval (k * interval <= t_frame < k * interval + dt);
//! its time is stated on the frame and in frames.csv. Formulation 3's twin
//! particles (a horizontal crack's upper face, beyond the lattice's
//! nx * nz indices) are not shown: every frame is the lattice sites, and
//! on a crack row the site holds the crack's lower face.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use indicatif::ProgressBar;
use model_description::{DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME};
use mpscrack::engine::{Scene, Simulation};
use plotters::backend::DrawingBackend;
use plotters::prelude::*;

use crate::native::{apply, output, parameters};
use crate::runner::{Assignment, Experiment, Run, OUTPUTS};

/// The default interval between frames [s].
pub const DEFAULT_INTERVAL: f64 = 0.5e-6;
/// At most this many frames a run.
pub const MAX_FRAMES: usize = 10_000;
/// The GIF's time per frame [ms].
pub const GIF_DELAY_MS: u32 = 100;

/// The field a frame shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Field {
    /// The displacement u3 (along x3), on a symmetric scale -clip .. +clip.
    #[default]
    U3,
    /// The displacement's magnitude |u| = sqrt(u1^2 + u3^2), 0 .. clip.
    Magnitude,
}

impl Field {
    pub fn label(self) -> &'static str {
        match self {
            Field::U3 => "u3",
            Field::Magnitude => "|u|",
        }
    }
    fn of(self, u1: f64, u3: f64) -> f64 {
        match self {
            Field::U3 => u3,
            Field::Magnitude => u1.hypot(u3),
        }
    }
}

/// What to write.
#[derive(Debug, Clone)]
pub struct Snapshots {
    /// The output directory (created).
    pub dir: PathBuf,
    /// Time between frames [s].
    pub interval: f64,
    pub field: Field,
    /// The colour scale's end [m]; None: the largest |field| of the run
    /// (of both cases in `fmu paper`).
    pub clip: Option<f64>,
    /// Also write DIR/vtk/frame_NNNN.vti and DIR/wavefield.pvd.
    pub vtk: bool,
}

impl Snapshots {
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Snapshots {
            dir: dir.into(),
            interval: DEFAULT_INTERVAL,
            field: Field::U3,
            clip: None,
            vtk: true,
        }
    }

    /// The options' checks, before anything runs: a positive interval and
    /// clip, at most [`MAX_FRAMES`] frames to `stop`, and a directory that
    /// can be created and written.
    pub fn check(&self, stop: f64) -> Result<()> {
        if !(self.interval > 0.0 && self.interval.is_finite()) {
            bail!(
                "--snapshot-interval must be a positive time in seconds, not {}",
                self.interval
            );
        }
        let frames = (stop / self.interval + 1e-9).floor() + 1.0;
        if frames > MAX_FRAMES as f64 {
            bail!(
                "--snapshot-interval {} s gives {frames} frames over {stop} s; at most {MAX_FRAMES}",
                self.interval
            );
        }
        if let Some(c) = self.clip {
            if !(c > 0.0 && c.is_finite()) {
                bail!("--snapshot-clip must be a positive displacement in m, not {c}");
            }
        }
        check_writable(&self.dir)
    }
}

/// Creates `dir` and writes a file into it, with an error naming
/// --snapshots.
fn check_writable(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--snapshots {}: cannot create the directory", dir.display()))?;
    let probe = dir.join(".mpscrack-write-test");
    std::fs::write(&probe, b"").with_context(|| {
        format!(
            "--snapshots {}: cannot write into the directory",
            dir.display()
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The scene the FMU builds from `exp`'s assignments: `scene.file` (here
/// relative to the working directory; the FMU resolves it against its
/// resources directory) over the FMU's defaults, then every other
/// assignment.
pub fn scene_of(exp: &Experiment) -> Result<Scene> {
    let file = exp
        .sets
        .iter()
        .rev()
        .find(|a| a.name == "scene.file")
        .map(|a| a.value.trim())
        .filter(|v| !v.is_empty());
    let mut scene = match file {
        Some(f) => Scene::from_file(Path::new(f))
            .map_err(|e| anyhow::anyhow!("--set scene.file={f}: {e}"))?,
        None => Scene::default(),
    };
    let rest: Vec<Assignment> = exp
        .sets
        .iter()
        .filter(|a| a.name != "scene.file")
        .cloned()
        .collect();
    apply(
        &mut scene,
        &Experiment {
            sets: rest,
            ..exp.clone()
        },
    )?;
    Ok(scene)
}

/// The geometry marked on every frame [m].
#[derive(Debug, Clone)]
struct Marks {
    cracks: Vec<[[f64; 2]; 2]>,
    probes: [[f64; 2]; 2],
    aperture: Option<[f64; 2]>,
}

impl Marks {
    fn of(scene: &Scene) -> Self {
        let cracks = scene
            .enabled_cracks()
            .into_iter()
            .map(|c| {
                let (s, co) = c.angle.sin_cos();
                let h = c.length / 2.0;
                [[c.x1 - h * co, c.x3 - h * s], [c.x1 + h * co, c.x3 + h * s]]
            })
            .collect();
        let d = &scene.drive;
        Marks {
            cracks,
            probes: [
                [scene.probe.x1, scene.probe.x3],
                [scene.probe2.x1, scene.probe2.x3],
            ],
            aperture: (d.width > 0.0).then(|| [d.x1 - d.width / 2.0, d.x1 + d.width / 2.0]),
        }
    }
}

/// Frame layout [px]: the field area and the margins around it.
const LEFT: usize = 24;
const TOP: usize = 60;
const RIGHT: usize = 130;
const BOTTOM: usize = 48;
/// Lattices whose longer side has fewer particles than this are scaled up
/// by a whole factor to about this many pixels; longer than [`MAX_SIZE`]
/// sampled down to at most it (square pixels either way).
const TARGET_SIZE: usize = 800;
const MAX_SIZE: usize = 1000;

/// The field area of a frame: pixel columns and rows to lattice columns
/// and rows (nearest site; row 0 of the image is the top face).
#[derive(Debug, Clone)]
struct Raster {
    nx: usize,
    nz: usize,
    l0: f64,
    cols: Vec<usize>,
    rows: Vec<usize>,
}

impl Raster {
    fn new(nx: usize, nz: usize, l0: f64) -> Self {
        let n = nx.max(nz);
        let (fw, fh) = if n <= MAX_SIZE {
            let k = (TARGET_SIZE / n).max(1);
            (nx * k, nz * k)
        } else {
            let s = n.div_ceil(MAX_SIZE);
            (nx.div_ceil(s), nz.div_ceil(s))
        };
        let cols = (0..fw)
            .map(|p| (((p as f64 + 0.5) * nx as f64 / fw as f64) as usize).min(nx - 1))
            .collect();
        let rows = (0..fh)
            .map(|p| nz - 1 - (((p as f64 + 0.5) * nz as f64 / fh as f64) as usize).min(nz - 1))
            .collect();
        Raster {
            nx,
            nz,
            l0,
            cols,
            rows,
        }
    }
    fn fw(&self) -> usize {
        self.cols.len()
    }
    fn fh(&self) -> usize {
        self.rows.len()
    }
    /// The whole frame [px].
    fn size(&self) -> (u32, u32) {
        (
            (LEFT + self.fw() + RIGHT) as u32,
            (TOP + self.fh() + BOTTOM) as u32,
        )
    }
    /// The pixel of the point (x1, x3) [m].
    fn pixel(&self, [x1, x3]: [f64; 2]) -> (i32, i32) {
        let px = LEFT as f64 + (x1 / self.l0 + 0.5) * self.fw() as f64 / self.nx as f64;
        let py =
            (TOP + self.fh()) as f64 - (x3 / self.l0 + 0.5) * self.fh() as f64 / self.nz as f64;
        (px.round() as i32, py.round() as i32)
    }
}

/// The diverging colour map (blue, white, red) at s in [-1, 1].
pub fn colour(s: f64) -> [u8; 3] {
    const STOPS: [(f64, [f64; 3]); 7] = [
        (-1.0, [5.0, 48.0, 97.0]),
        (-0.6, [33.0, 102.0, 172.0]),
        (-0.3, [146.0, 197.0, 222.0]),
        (0.0, [247.0, 247.0, 247.0]),
        (0.3, [244.0, 165.0, 130.0]),
        (0.6, [178.0, 24.0, 43.0]),
        (1.0, [103.0, 0.0, 31.0]),
    ];
    let s = if s.is_nan() { 0.0 } else { s.clamp(-1.0, 1.0) };
    let k = STOPS
        .windows(2)
        .position(|w| s <= w[1].0)
        .unwrap_or(STOPS.len() - 2);
    let ((a, ca), (b, cb)) = (STOPS[k], STOPS[k + 1]);
    let f = (s - a) / (b - a);
    std::array::from_fn(|c| (ca[c] + f * (cb[c] - ca[c])).round() as u8)
}

/// One frame held for rendering: its time and the field at the raster's
/// pixels.
struct Frame {
    time: f64,
    pixels: Vec<f32>,
    /// The largest |field| over every lattice site [m].
    largest: f64,
}

/// What a run's snapshots wrote.
#[derive(Debug, Clone)]
pub struct Frames {
    pub dir: PathBuf,
    /// The state's time of each frame [s].
    pub times: Vec<f64>,
    /// The colour scale's end [m] and the largest |field| of the run.
    pub clip: f64,
    pub largest: f64,
    pub png: Vec<PathBuf>,
    pub gif: PathBuf,
    /// DIR/wavefield.pvd (with DIR/vtk/frame_NNNN.vti), if written.
    pub pvd: Option<PathBuf>,
    /// Reading the field and writing the VTK files during the run [s].
    pub capture_seconds: f64,
    /// Drawing the PNG frames and the GIF after it [s].
    pub render_seconds: f64,
}

/// The frames of one run: taken during it ([`Recorder::take`]), drawn
/// after it ([`Recorder::finish`]) on a colour scale fixed for the whole
/// run.
pub struct Recorder {
    opts: Snapshots,
    dir: PathBuf,
    start: f64,
    next: usize,
    raster: Option<Raster>,
    marks: Option<Marks>,
    frames: Vec<Frame>,
    capture_seconds: f64,
}

impl Recorder {
    /// Frames into `dir` (the options' directory, or a case's directory
    /// in it), the first at `start`.
    pub fn new(opts: &Snapshots, dir: PathBuf, start: f64) -> Self {
        Recorder {
            opts: opts.clone(),
            dir,
            start,
            next: 0,
            raster: None,
            marks: None,
            frames: Vec::new(),
            capture_seconds: 0.0,
        }
    }

    /// The time of the next frame, if it is at most `t` (within 1e-9 of
    /// the interval).
    pub fn due(&self, t: f64) -> Option<f64> {
        let ts = self.start + self.next as f64 * self.opts.interval;
        (ts <= t + 1e-9 * self.opts.interval).then_some(ts)
    }

    /// The largest |field| of the frames taken so far [m].
    pub fn largest(&self) -> f64 {
        self.frames.iter().fold(0.0, |m, f| m.max(f.largest))
    }

    /// Takes the next frame from the simulation's current state.
    pub fn take(&mut self, sim: &Simulation) -> Result<()> {
        let t0 = Instant::now();
        let lat = sim.lattice();
        let (nx, nz) = (lat.nx, lat.nz);
        if self.raster.is_none() {
            std::fs::create_dir_all(&self.dir)
                .with_context(|| format!("--snapshots: creating {}", self.dir.display()))?;
            if self.opts.vtk {
                let v = self.dir.join("vtk");
                std::fs::create_dir_all(&v)
                    .with_context(|| format!("--snapshots: creating {}", v.display()))?;
            }
            self.raster = Some(Raster::new(nx, nz, lat.l0));
            self.marks = Some(Marks::of(sim.scene()));
        }
        let raster = self.raster.as_ref().expect("set above");
        let (u1, u3) = sim.displacements();
        // The lattice sites only (formulation 3's twins follow them).
        let (u1, u3) = (&u1[..nx * nz], &u3[..nx * nz]);
        let field = self.opts.field;
        let largest = u1
            .iter()
            .zip(u3)
            .fold(0.0f64, |m, (&a, &b)| m.max(field.of(a, b).abs()));
        let mut pixels = Vec::with_capacity(raster.fw() * raster.fh());
        for &iz in &raster.rows {
            for &ix in &raster.cols {
                let i = iz * nx + ix;
                pixels.push(field.of(u1[i], u3[i]) as f32);
            }
        }
        let time = sim.time();
        if self.opts.vtk {
            let path = self.dir.join(vti_name(self.next));
            write_vti(&path, nx, nz, lat.l0, time, u1, u3)?;
        }
        self.frames.push(Frame {
            time,
            pixels,
            largest,
        });
        self.next += 1;
        self.capture_seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Draws the frames on the scale `clip` (None: the options' clip, else
    /// this run's largest |field|) and writes the PNGs, the GIF,
    /// frames.csv and the ParaView collection.
    pub fn finish(self, clip: Option<f64>) -> Result<Frames> {
        let t0 = Instant::now();
        let largest = self.largest();
        let given = self.opts.clip.or(clip);
        let clip = match given {
            Some(c) => c,
            None if largest > 0.0 => largest,
            None => 1e-9,
        };
        let (Some(raster), Some(marks)) = (&self.raster, &self.marks) else {
            bail!("--snapshots: the run took no frame");
        };
        let scale_note = if self.opts.clip.is_some() {
            "--snapshot-clip"
        } else {
            "largest of the run"
        };
        let size = raster.size();
        let gif = self.dir.join("wavefield.gif");
        let mut anim = BitMapBackend::gif(&gif, size, GIF_DELAY_MS)
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", gif.display()))?;
        let mut png = Vec::new();
        let mut csv = String::from("frame,time_s,largest_m,png\n");
        for (k, f) in self.frames.iter().enumerate() {
            let buf = render(raster, marks, self.opts.field, f, clip, scale_note)?;
            let path = self.dir.join(format!("frame_{k:04}.png"));
            {
                let mut b = BitMapBackend::new(&path, size);
                b.blit_bitmap((0, 0), size, &buf)
                    .and_then(|_| b.present())
                    .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))?;
            }
            anim.blit_bitmap((0, 0), size, &buf)
                .and_then(|_| anim.present())
                .map_err(|e| anyhow::anyhow!("writing {}: {e}", gif.display()))?;
            let _ = writeln!(csv, "{k},{:e},{:e},frame_{k:04}.png", f.time, f.largest);
            png.push(path);
        }
        drop(anim);
        let csv_path = self.dir.join("frames.csv");
        std::fs::write(&csv_path, csv)
            .with_context(|| format!("writing {}", csv_path.display()))?;
        let pvd = if self.opts.vtk {
            let path = self.dir.join("wavefield.pvd");
            let mut s = String::from(
                "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
            );
            for (k, f) in self.frames.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "    <DataSet timestep=\"{:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
                    f.time,
                    vti_name(k)
                );
            }
            s.push_str("  </Collection>\n</VTKFile>\n");
            std::fs::write(&path, s).with_context(|| format!("writing {}", path.display()))?;
            Some(path)
        } else {
            None
        };
        Ok(Frames {
            dir: self.dir.clone(),
            times: self.frames.iter().map(|f| f.time).collect(),
            clip,
            largest,
            png,
            gif,
            pvd,
            capture_seconds: self.capture_seconds,
            render_seconds: t0.elapsed().as_secs_f64(),
        })
    }
}

fn vti_name(k: usize) -> String {
    format!("vtk/frame_{k:04}.vti")
}

/// One frame as VTK XML image data: the lattice sites as points
/// (x = x1, y = x3, spacing l0 [m]), u1 and u3 [m] as Float32 point data
/// in raw appended binary, the time [s] as field data TimeValue.
fn write_vti(
    path: &Path,
    nx: usize,
    nz: usize,
    l0: f64,
    time: f64,
    u1: &[f64],
    u3: &[f64],
) -> Result<()> {
    let n = nx * nz;
    let bytes = (4 * n) as u64;
    let header = format!(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
         \x20 <ImageData WholeExtent=\"0 {x} 0 {z} 0 0\" Origin=\"0 0 0\" Spacing=\"{l0:e} {l0:e} {l0:e}\">\n\
         \x20   <FieldData>\n\
         \x20     <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time:e}</DataArray>\n\
         \x20   </FieldData>\n\
         \x20   <Piece Extent=\"0 {x} 0 {z} 0 0\">\n\
         \x20     <PointData Scalars=\"u3\">\n\
         \x20       <DataArray type=\"Float32\" Name=\"u1\" format=\"appended\" offset=\"0\"/>\n\
         \x20       <DataArray type=\"Float32\" Name=\"u3\" format=\"appended\" offset=\"{o}\"/>\n\
         \x20     </PointData>\n\
         \x20   </Piece>\n\
         \x20 </ImageData>\n\
         \x20 <AppendedData encoding=\"raw\">\n_",
        x = nx - 1,
        z = nz - 1,
        o = 8 + bytes,
    );
    let f = std::fs::File::create(path).with_context(|| format!("writing {}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    let io = (|| -> std::io::Result<()> {
        w.write_all(header.as_bytes())?;
        for a in [u1, u3] {
            w.write_all(&bytes.to_le_bytes())?;
            for &v in a {
                w.write_all(&(v as f32).to_le_bytes())?;
            }
        }
        w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
        w.flush()
    })();
    io.with_context(|| format!("writing {}", path.display()))
}

/// The RGB pixels of one frame: the field, the colour bar, the marks and
/// the text.
fn render(
    raster: &Raster,
    marks: &Marks,
    field: Field,
    f: &Frame,
    clip: f64,
    scale_note: &str,
) -> Result<Vec<u8>> {
    let (w, h) = raster.size();
    let (w, h) = (w as usize, h as usize);
    let mut buf = vec![255u8; 3 * w * h];
    let (fw, fh) = (raster.fw(), raster.fh());
    for py in 0..fh {
        let row = &f.pixels[py * fw..(py + 1) * fw];
        let o = 3 * ((TOP + py) * w + LEFT);
        for (px, &v) in row.iter().enumerate() {
            buf[o + 3 * px..o + 3 * px + 3].copy_from_slice(&colour(v as f64 / clip));
        }
    }
    // The colour bar: top +clip, bottom -clip (|u|: 0).
    let bar_x = LEFT + fw + 16;
    let bar_w = 16;
    let lo = match field {
        Field::U3 => -1.0,
        Field::Magnitude => 0.0,
    };
    for py in 0..fh {
        let s = 1.0 - (1.0 - lo) * py as f64 / (fh.max(2) - 1) as f64;
        let c = colour(s);
        for px in 0..bar_w {
            let o = 3 * ((TOP + py) * w + bar_x + px);
            buf[o..o + 3].copy_from_slice(&c);
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)).into_drawing_area();
        let draw = || -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
            let black = BLACK.stroke_width(1);
            root.draw(&Text::new(
                format!("{} at t = {:.2} µs", field.label(), f.time * 1e6),
                (LEFT as i32, 8),
                ("sans-serif", 20).into_font(),
            ))?;
            root.draw(&Text::new(
                format!(
                    "colour scale {}{:.3e} m ({scale_note})",
                    if field == Field::U3 { "±" } else { "0 .. " },
                    clip
                ),
                (LEFT as i32, 32),
                ("sans-serif", 14).into_font(),
            ))?;
            // The plate's outline and the colour bar's frame.
            root.draw(&Rectangle::new(
                [
                    (LEFT as i32 - 1, TOP as i32 - 1),
                    ((LEFT + fw) as i32, (TOP + fh) as i32),
                ],
                black,
            ))?;
            root.draw(&Rectangle::new(
                [
                    (bar_x as i32 - 1, TOP as i32 - 1),
                    ((bar_x + bar_w) as i32, (TOP + fh) as i32),
                ],
                black,
            ))?;
            let label = |v: f64| {
                if v == 0.0 {
                    "0 m".to_string()
                } else {
                    format!("{v:+.2e} m")
                }
            };
            let font = ("sans-serif", 13).into_font();
            let lx = (bar_x + bar_w + 4) as i32;
            root.draw(&Text::new(label(clip), (lx, TOP as i32 - 4), font.clone()))?;
            root.draw(&Text::new(
                label(lo * clip),
                (lx, (TOP + fh) as i32 - 10),
                font.clone(),
            ))?;
            if field == Field::U3 {
                root.draw(&Text::new(
                    "0 m",
                    (lx, (TOP + fh / 2) as i32 - 6),
                    font.clone(),
                ))?;
            }
            // The driven aperture: a green bar above the top face.
            let green = RGBColor(0, 150, 0);
            if let Some([a, b]) = marks.aperture {
                let (xa, _) = raster.pixel([a, 0.0]);
                let (xb, _) = raster.pixel([b, 0.0]);
                root.draw(&Rectangle::new(
                    [(xa, TOP as i32 - 7), (xb, TOP as i32 - 2)],
                    green.filled(),
                ))?;
            }
            for c in &marks.cracks {
                root.draw(&PathElement::new(
                    vec![raster.pixel(c[0]), raster.pixel(c[1])],
                    BLACK.stroke_width(2),
                ))?;
            }
            let (a, b) = (raster.pixel(marks.probes[0]), raster.pixel(marks.probes[1]));
            root.draw(&Circle::new(a, 5, BLACK.stroke_width(2)))?;
            root.draw(&Rectangle::new(
                [(b.0 - 5, b.1 - 5), (b.0 + 5, b.1 + 5)],
                BLACK.stroke_width(2),
            ))?;
            root.draw(&Text::new("A", (a.0 + 7, a.1 - 16), font.clone()))?;
            root.draw(&Text::new("2", (b.0 + 7, b.1 - 16), font.clone()))?;
            let bottom = (TOP + fh + 8) as i32;
            root.draw(&Text::new(
                format!(
                    "plate {:.1} x {:.1} mm; black line: crack",
                    (raster.nx - 1) as f64 * raster.l0 * 1e3,
                    (raster.nz - 1) as f64 * raster.l0 * 1e3
                ),
                (LEFT as i32, bottom),
                font.clone(),
            ))?;
            root.draw(&Text::new(
                "circle: probe A; square: probe 2; green: driven aperture",
                (LEFT as i32, bottom + 17),
                font,
            ))?;
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| anyhow::anyhow!("drawing a frame: {e}"))?;
    }
    Ok(buf)
}

/// Runs `exp` on the engine in process as the FMU runs it through
/// `fmu run` (the same scene, inputs and communication points; see the
/// module's documentation), taking the frames of `rec` between the steps.
/// The [`Run`] is that of [`crate::runner::simulate`]; its parameters are
/// the scene's (no `scene.file`).
pub fn simulate(exp: &Experiment, bar: &ProgressBar, rec: &mut Recorder) -> Result<Run> {
    let start_time = DEFAULT_START_TIME;
    let stop_time = exp.stop_time.unwrap_or(DEFAULT_STOP_TIME);
    let step = exp.step.unwrap_or(DEFAULT_STEP_SIZE);
    if !(step > 0.0 && step.is_finite()) {
        bail!("the communication step must be positive, not {step}");
    }
    if !(stop_time > start_time && stop_time.is_finite()) {
        bail!("the stop time {stop_time} s must be after the start time {start_time} s");
    }
    let n = ((stop_time - start_time) / step - 1e-9).ceil().max(1.0) as usize;
    let scene = scene_of(exp)?;
    let t_init = Instant::now();
    let mut sim = Simulation::new(&scene, start_time).map_err(|e| anyhow::anyhow!("{e}"))?;
    for m in sim.notes().iter().chain(sim.advice()) {
        bar.suspend(|| eprintln!("note: {m}"));
    }
    // The FMU's input drive.amplitude starts at the scene's value.
    let input = scene.drive.amplitude;
    sim.set_input(input, 0.0, start_time);
    let init_seconds = t_init.elapsed().as_secs_f64();

    let mut time = Vec::with_capacity(n + 1);
    let mut columns = vec![Vec::with_capacity(n + 1); OUTPUTS.len()];
    let mut record = |t: f64, sim: &Simulation| {
        let o = sim.outputs_at(t);
        time.push(t);
        for (c, name) in columns.iter_mut().zip(OUTPUTS) {
            c.push(output(&o, name));
        }
    };
    record(start_time, &sim);
    bar.set_length(n as u64);
    bar.set_position(0);
    bar.set_message(format!("{} particles, in process", sim.particles()));
    bar.reset_elapsed();
    bar.reset_eta();
    let t_run = Instant::now();
    let engine = |e| anyhow::anyhow!("{e}");
    let at = |k: usize| (start_time + k as f64 * step).min(stop_time);
    // The FMU's time: each fmi2DoStep ends at its time plus h.
    let mut now = start_time;
    for k in 0..n {
        let (t0, t1) = (at(k), if k + 1 == n { stop_time } else { at(k + 1) });
        let t_end = now + (t1 - t0);
        sim.set_input(input, 0.0, now);
        while let Some(ts) = rec.due(t_end) {
            sim.advance_to(ts, |_| {}).map_err(engine)?;
            rec.take(&sim)?;
        }
        sim.advance_to(t_end, |_| {})
            .map_err(engine)
            .with_context(|| format!("at t = {t0:e} s"))?;
        record(t_end, &sim);
        now = t_end;
        bar.inc(1);
    }
    let wall_seconds = t_run.elapsed().as_secs_f64();
    bar.finish();
    Ok(Run {
        time,
        columns,
        stop_time,
        step,
        particles: sim.particles().min(i32::MAX as usize) as i32,
        time_step: sim.dt(),
        stability_limit: sim.stability_limit(),
        init_seconds,
        wall_seconds,
        parameters: parameters(&scene),
    })
}

/// Prints where the frames went.
pub fn report(f: &Frames) {
    println!(
        "snapshots: {} frames from {:.2} to {:.2} µs, colour scale {:.3e} m (largest of the run {:.3e} m); \
         reading and VTK {:.1} s, drawing {:.1} s; wrote {}/{{frame_NNNN.png,wavefield.gif,frames.csv{}}}",
        f.times.len(),
        f.times.first().map_or(0.0, |t| t * 1e6),
        f.times.last().map_or(0.0, |t| t * 1e6),
        f.clip,
        f.largest,
        f.capture_seconds,
        f.render_seconds,
        f.dir.display(),
        if f.pvd.is_some() { ",wavefield.pvd,vtk/" } else { "" }
    );
}
