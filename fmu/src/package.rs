//! `fmu build`: compile the FMU libraries and zip MpsCrack.fmu and
//! Transducer.fmu.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{bail, Context, Result};
use zip::write::SimpleFileOptions;

use crate::importer::{self, FMI2_FUNCTIONS, PLATFORM};

/// The workspace root (the mpscrack crate), where this tool was compiled.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu/ lies inside the workspace")
        .to_path_buf()
}

/// The cargo target directory: CARGO_TARGET_DIR (relative to the current
/// directory, as cargo reads it) or `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => workspace_root().join("target"),
    }
}

/// Where `build` writes the FMU and `run`/`paper` look for it by default.
pub fn default_fmu_path() -> PathBuf {
    Model::MpsCrack.default_path()
}

/// The FMUs of the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// MpsCrack.fmu, from the root crate `mpscrack`.
    MpsCrack,
    /// Transducer.fmu, from the crate `transducer`.
    Transducer,
}

impl Model {
    pub const ALL: [Model; 2] = [Model::MpsCrack, Model::Transducer];

    /// The cargo package (and library target) of the model.
    pub fn package(self) -> &'static str {
        match self {
            Model::MpsCrack => "mpscrack",
            Model::Transducer => "transducer",
        }
    }
    /// The modelIdentifier: the name of binaries/<platform>/<id>.so.
    pub fn identifier(self) -> &'static str {
        match self {
            Model::MpsCrack => model_description::MODEL_IDENTIFIER,
            Model::Transducer => model_description::transducer::MODEL_IDENTIFIER,
        }
    }
    /// modelDescription.xml, generated from the interface definition the
    /// library was compiled against, so its GUID is the library's.
    pub fn model_description_xml(self) -> String {
        match self {
            Model::MpsCrack => model_description::model_description_xml(),
            Model::Transducer => model_description::transducer::model_description_xml(),
        }
    }
    /// documentation/index.html.
    pub fn documentation_html(self) -> String {
        match self {
            Model::MpsCrack => model_description::documentation_html(),
            Model::Transducer => model_description::transducer::documentation_html(),
        }
    }
    /// <target dir>/fmu/<id>.fmu.
    pub fn default_path(self) -> PathBuf {
        target_dir()
            .join("fmu")
            .join(format!("{}.fmu", self.identifier()))
    }
}

/// The cargo that runs this tool (CARGO, set by `cargo run`), else `cargo`.
fn cargo() -> PathBuf {
    std::env::var_os("CARGO")
        .map(PathBuf::from)
        .unwrap_or_else(|| "cargo".into())
}

/// The target directory of the library build: its own, under the target
/// directory, because building `mpscrack` alone unifies its dependencies'
/// features differently from building it inside this tool, and one shared
/// directory would rebuild both on every alternation.
pub fn library_target_dir() -> PathBuf {
    target_dir().join("fmu-lib")
}

/// `cargo build --release -p mpscrack --lib` into [`library_target_dir`];
/// returns the path of the built shared library, read from cargo's JSON
/// artifact messages.
pub fn cargo_build_library() -> Result<PathBuf> {
    cargo_build_model_library(Model::MpsCrack)
}

/// The glibc the packaged libraries are linked against: the manylinux2014
/// level, so that they load on RHEL 7/8 and Ubuntu 18.04/20.04 hosts.
pub const GLIBC_BASELINE: &str = "2.17";

/// The target of the packaged libraries when cargo-zigbuild is available:
/// x86-64 Linux against the [`GLIBC_BASELINE`] (the portable x86-64
/// baseline; the engine picks AVX2 / AVX-512 at run time).
fn zig_target() -> String {
    format!("x86_64-unknown-linux-gnu.{GLIBC_BASELINE}")
}

/// Whether `cargo zigbuild` runs (cargo-zigbuild and zig, e.g. from the
/// Python registry: `pip install cargo-zigbuild ziglang`).
fn zigbuild_available() -> bool {
    Command::new("cargo-zigbuild")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// `cargo build --release -p <package> --lib` for `model` into
/// [`library_target_dir`]; returns the path of the built shared library.
/// With cargo-zigbuild on the PATH the library is linked against glibc
/// [`GLIBC_BASELINE`] (`cargo zigbuild --target x86_64-unknown-linux-gnu.2.17`);
/// without it, against this machine's glibc, and a note says so.
pub fn cargo_build_model_library(model: Model) -> Result<PathBuf> {
    let package = model.package();
    let manifest = workspace_root().join("Cargo.toml");
    let mut cmd = Command::new(cargo());
    let zig = zigbuild_available();
    if zig {
        cmd.args(["zigbuild", "--target", &zig_target()]);
    } else {
        eprintln!(
            "note: cargo-zigbuild not found: lib{package}.so is linked against this machine's glibc, not {GLIBC_BASELINE} (pip install cargo-zigbuild ziglang)"
        );
        cmd.arg("build");
    }
    cmd.args(["--release", "-p", package, "--lib"])
        .arg("--manifest-path")
        .arg(&manifest)
        .arg("--target-dir")
        .arg(library_target_dir())
        .arg("--message-format=json-render-diagnostics")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    eprintln!(
        "running {:?} (target directory {})",
        cmd.get_args().collect::<Vec<_>>(),
        library_target_dir().display()
    );
    let mut child = cmd
        .spawn()
        .with_context(|| format!("starting {}", cargo().display()))?;
    let stdout = child.stdout.take().expect("piped");
    let mut lib = None;
    for line in BufReader::new(stdout).lines() {
        let line = line.context("reading cargo's output")?;
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(&line) else {
            continue;
        };
        if msg["reason"] != "compiler-artifact" || msg["target"]["name"] != package {
            continue;
        }
        let is_cdylib = msg["target"]["kind"]
            .as_array()
            .is_some_and(|k| k.iter().any(|k| k == "cdylib"));
        if !is_cdylib {
            continue;
        }
        if let Some(files) = msg["filenames"].as_array() {
            lib = files
                .iter()
                .filter_map(|f| f.as_str())
                .find(|f| f.ends_with(".so"))
                .map(PathBuf::from)
                .or(lib);
        }
    }
    let status = child.wait().context("waiting for cargo")?;
    if !status.success() {
        bail!("cargo build failed ({status})");
    }
    match lib {
        Some(l) => Ok(l),
        None => {
            // Not reported (should not happen): the conventional place.
            let mut l = library_target_dir();
            if zig {
                l.push("x86_64-unknown-linux-gnu");
            }
            let l = l.join("release").join(format!("lib{package}.so"));
            if l.is_file() {
                Ok(l)
            } else {
                bail!(
                    "cargo reported no lib{package}.so and {} does not exist",
                    l.display()
                )
            }
        }
    }
}

/// The outcome of the export check.
#[derive(Debug)]
pub enum ExportCheck {
    /// Exactly the 34 FMI 2.0 functions (and `others` non-fmi2 symbols).
    Exact { others: Vec<String> },
    /// `nm` is not available.
    Skipped(String),
}

/// Checks with `nm -D --defined-only` that `lib` exports exactly the 34
/// FMI 2.0 functions (missing or extra `fmi2*` symbols are an error; other
/// symbols are reported).
pub fn check_exports(lib: &Path) -> Result<ExportCheck> {
    let out = match Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(lib)
        .output()
    {
        Ok(o) => o,
        Err(e) => return Ok(ExportCheck::Skipped(format!("nm not available ({e})"))),
    };
    if !out.status.success() {
        bail!(
            "nm -D --defined-only {} failed: {}",
            lib.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let mut fmi2 = Vec::new();
    let mut others = Vec::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        // "<address> <type> <name>"; only code and data count.
        let mut f = line.split_whitespace();
        let (Some(_addr), Some(kind), Some(name)) = (f.next(), f.next(), f.next()) else {
            continue;
        };
        if !matches!(
            kind,
            "T" | "t" | "D" | "d" | "B" | "b" | "R" | "r" | "W" | "V" | "i"
        ) {
            continue;
        }
        if name.starts_with("fmi2") {
            fmi2.push(name.to_string());
        } else {
            others.push(name.to_string());
        }
    }
    let missing: Vec<_> = FMI2_FUNCTIONS
        .iter()
        .filter(|f| !fmi2.iter().any(|s| s == *f))
        .collect();
    let extra: Vec<_> = fmi2
        .iter()
        .filter(|s| !FMI2_FUNCTIONS.contains(&s.as_str()))
        .collect();
    if !missing.is_empty() || !extra.is_empty() {
        bail!(
            "{} does not export exactly the {} FMI 2.0 functions: missing {missing:?}, unexpected {extra:?}",
            lib.display(),
            FMI2_FUNCTIONS.len()
        );
    }
    Ok(ExportCheck::Exact { others })
}

/// Writes the FMU archive: modelDescription.xml, binaries/linux64/<id>.so,
/// documentation/index.html and an empty resources/ directory. Entries are
/// deflated and carry the zip format's fixed 1980-01-01 timestamp, so the
/// archive depends only on its contents.
pub fn write_fmu(out: &Path, lib: &Path) -> Result<()> {
    write_model_fmu(Model::MpsCrack, out, lib)
}

/// [`write_fmu`] for `model`.
pub fn write_model_fmu(model: Model, out: &Path, lib: &Path) -> Result<()> {
    let so = std::fs::read(lib).with_context(|| format!("reading {}", lib.display()))?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let part = out.with_extension("fmu.part");
    let file =
        std::fs::File::create(&part).with_context(|| format!("creating {}", part.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let xml = model.model_description_xml();
    let html = model.documentation_html();
    let entries: [(String, &[u8], u32); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes(), 0o644),
        (
            format!("binaries/{PLATFORM}/{}.so", model.identifier()),
            &so,
            0o755,
        ),
        ("documentation/index.html".into(), html.as_bytes(), 0o644),
    ];
    // The XML and HTML are built here from the same crate the library was
    // compiled against, so their GUID is the library's.
    for (name, data, mode) in entries {
        zip.start_file(name.as_str(), opts.unix_permissions(mode))
            .with_context(|| format!("adding {name}"))?;
        zip.write_all(data)
            .with_context(|| format!("writing {name}"))?;
    }
    zip.add_directory("resources/", opts.unix_permissions(0o755))
        .context("adding resources/")?;
    zip.finish().context("finishing the archive")?;
    std::fs::rename(&part, out)
        .with_context(|| format!("renaming {} to {}", part.display(), out.display()))?;
    Ok(())
}

/// `fmu build` of MpsCrack.fmu: compile (unless `prebuilt` names the
/// library to package), check the exports, zip, and load the result once.
pub fn build(out: &Path, prebuilt: Option<&Path>) -> Result<()> {
    build_model(Model::MpsCrack, out, prebuilt)
}

/// [`build`] for `model`.
pub fn build_model(model: Model, out: &Path, prebuilt: Option<&Path>) -> Result<()> {
    let lib = match prebuilt {
        Some(l) => l.to_path_buf(),
        None => cargo_build_model_library(model)?,
    };
    match check_exports(&lib)? {
        ExportCheck::Exact { others } => {
            eprintln!(
                "{} exports exactly the {} FMI 2.0 functions",
                lib.display(),
                FMI2_FUNCTIONS.len()
            );
            if !others.is_empty() {
                eprintln!("note: it also exports {others:?}");
            }
        }
        ExportCheck::Skipped(why) => {
            eprintln!("note: export check skipped: {why}")
        }
    }
    write_model_fmu(model, out, &lib)?;
    // What an importer does first: unzip, parse, load, resolve.
    let fmu = importer::Fmu::open(out).with_context(|| format!("loading {}", out.display()))?;
    if fmu.version() != "2.0" || fmu.types_platform() != "default" {
        bail!(
            "{}: fmi2GetVersion = {}, fmi2GetTypesPlatform = {}",
            out.display(),
            fmu.version(),
            fmu.types_platform()
        );
    }
    let size = std::fs::metadata(out)?.len();
    println!(
        "{} ({} bytes, {:.1} MiB)",
        out.display(),
        size,
        size as f64 / (1024.0 * 1024.0)
    );
    Ok(())
}
