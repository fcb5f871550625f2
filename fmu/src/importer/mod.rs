//! A small FMI 2.0 Co-Simulation importer: what a simulation tool does with
//! an .fmu, in safe Rust.
//!
//! [`Fmu::open`] unzips the archive into a temporary directory, parses its
//! modelDescription.xml ([`ModelDescription`]) and loads
//! `binaries/linux64/<modelIdentifier>.so` (`fmi_import::Api`), resolving the
//! 34 FMI 2.0 functions with their C signatures (types from
//! `fmi_export::ffi`). [`Fmu::instantiate`] gives an [`Instance`], whose
//! methods wrap the calls of a co-simulation run and address variables by
//! name, with value reference and type taken from the parsed model
//! description. An [`Instance`] frees itself (fmi2FreeInstance) on drop.
//!
//! Status handling: fmi2OK and fmi2Warning are success (a warning's messages
//! have been printed and are kept in [`Instance::messages`]); every other
//! status is an [`ImportError::Call`] carrying the messages the FMU logged
//! during that call.
//!
//! The library, its functions, the logger callback and the calls are the
//! workspace's one importer (`fmi_import`); this module adds what a tool
//! needs on top: the archive, the model description, variables by name and
//! errors with the messages of the failed call.

use std::fmt;
use std::path::{Path, PathBuf};

use fmi_export::ffi::*;
use fmi_import::{Api, Instantiate};
pub use fmi_import::{Record as LogRecord, Status, FMI2_FUNCTIONS};

/// The FMI 2.0 platform directory of this machine under binaries/.
pub const PLATFORM: &str = "linux64";

/// The log categories an [`Instance`] enables by default: warnings, errors,
/// the scene the FMU built and the advice on it (a few messages at
/// initialization). The call trace (logAll, logEvents) would log every
/// fmi2DoStep.
pub const DEFAULT_LOG_CATEGORIES: &[&str] = &[
    "logStatusWarning",
    "logStatusError",
    "logStatusFatal",
    "logScene",
    "logAdvice",
];

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// Why loading, parsing or a call failed.
#[derive(Debug)]
pub enum ImportError {
    /// A file could not be read, written or unpacked.
    Io { context: String, message: String },
    /// The archive or its modelDescription.xml is not a usable FMU.
    Invalid(String),
    /// The shared library or one of its functions could not be loaded.
    Load(String),
    /// No variable of that name in the model description.
    UnknownVariable(String),
    /// A value that does not fit the variable's type.
    BadValue {
        name: String,
        value: String,
        why: String,
    },
    /// An FMI function returned a status other than fmi2OK / fmi2Warning
    /// (or fmi2Instantiate returned NULL).
    Call {
        function: &'static str,
        status: Status,
        messages: Vec<LogRecord>,
    },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Io { context, message } => write!(f, "{context}: {message}"),
            ImportError::Invalid(m) => write!(f, "not a usable FMU: {m}"),
            ImportError::Load(m) => write!(f, "cannot load the FMU binary: {m}"),
            ImportError::UnknownVariable(n) => {
                write!(f, "the model description has no variable '{n}'")
            }
            ImportError::BadValue { name, value, why } => {
                write!(f, "'{name}' = '{value}': {why}")
            }
            ImportError::Call {
                function,
                status,
                messages,
            } => {
                write!(f, "{function} returned {status}")?;
                if messages.is_empty() {
                    write!(f, " (the FMU logged no message)")?;
                } else {
                    write!(f, "; the FMU logged:")?;
                    for m in messages {
                        write!(f, "\n  {}: {}", m.category, m.text())?;
                    }
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ImportError {}

fn io_error(context: impl Into<String>) -> impl FnOnce(std::io::Error) -> ImportError {
    let context = context.into();
    move |e| ImportError::Io {
        context,
        message: e.to_string(),
    }
}

pub type Result<T, E = ImportError> = std::result::Result<T, E>;

mod model_description;

pub use model_description::{DefaultExperiment, ModelDescription, ScalarVariable, Value, VarType};

/// A loaded FMU: its unpacked files, model description and library.
///
/// `Fmu` is `Sync`: several threads may each create and drive their own
/// [`Instance`] of one loaded FMU (the MpsCrack FMU keeps no global state;
/// `canBeInstantiatedOnlyOncePerProcess` is false).
pub struct Fmu {
    // Field order is drop order: the library is unloaded before the
    // temporary directory holding it is removed.
    api: Api,
    md: ModelDescription,
    root: PathBuf,
    _unpacked: Option<tempfile::TempDir>,
}

impl Fmu {
    /// Unzips `fmu` into a temporary directory (removed on drop) and loads it.
    pub fn open(fmu: &Path) -> Result<Fmu> {
        let file =
            std::fs::File::open(fmu).map_err(io_error(format!("opening {}", fmu.display())))?;
        let mut archive = zip::ZipArchive::new(file)
            .map_err(|e| ImportError::Invalid(format!("{}: {e}", fmu.display())))?;
        let dir = tempfile::Builder::new()
            .prefix("mpscrack-fmu-")
            .tempdir()
            .map_err(io_error("creating a temporary directory"))?;
        archive
            .extract(dir.path())
            .map_err(|e| ImportError::Invalid(format!("unzipping {}: {e}", fmu.display())))?;
        let mut f = Fmu::from_dir(dir.path())?;
        f._unpacked = Some(dir);
        Ok(f)
    }

    /// Loads an FMU already unpacked in `root`.
    pub fn from_dir(root: &Path) -> Result<Fmu> {
        let md_path = root.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path)
            .map_err(io_error(format!("reading {}", md_path.display())))?;
        let md = ModelDescription::parse(&xml)?;
        let lib = root
            .join("binaries")
            .join(PLATFORM)
            .join(format!("{}.so", md.model_identifier));
        if !lib.is_file() {
            return Err(ImportError::Invalid(format!(
                "no binary for this platform: binaries/{PLATFORM}/{}.so is missing",
                md.model_identifier
            )));
        }
        let api = Api::load(&lib).map_err(|e| ImportError::Load(e.0))?;
        let root = root
            .canonicalize()
            .map_err(io_error(format!("resolving {}", root.display())))?;
        Ok(Fmu {
            api,
            md,
            root,
            _unpacked: None,
        })
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.md
    }

    /// The directory the FMU is unpacked in.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The `file:` URI of the unpacked resources/ directory (with a
    /// trailing slash), as fmuResourceLocation.
    pub fn resource_uri(&self) -> String {
        file_uri(&self.root.join("resources"))
    }

    /// fmi2GetVersion.
    pub fn version(&self) -> String {
        self.api.version()
    }

    /// fmi2GetTypesPlatform.
    pub fn types_platform(&self) -> String {
        self.api.types_platform()
    }

    /// fmi2Instantiate as a co-simulation slave (visible = false), then
    /// fmi2SetDebugLogging for [`DEFAULT_LOG_CATEGORIES`]; messages are
    /// printed to stderr (see [`Instance::on_message`]).
    pub fn instantiate(&self, name: &str, guid: &str, resource_uri: &str) -> Result<Instance<'_>> {
        for (what, s) in [
            ("instanceName", name),
            ("fmuGUID", guid),
            ("fmuResourceLocation", resource_uri),
        ] {
            no_nul(what, s)?;
        }
        let inner = fmi_import::Instance::new(
            &self.api,
            Instantiate {
                name: Some(name),
                guid: Some(guid),
                resources: Some(resource_uri),
                memory: true,
                echo: Some(Box::new(|r: &LogRecord| eprintln!("{r}"))),
                // Off until the categories are chosen below (else the call
                // trace of fmi2Instantiate itself is logged); errors are
                // logged regardless.
                logging_on: false,
                ..Default::default()
            },
        )
        .expect("checked for NUL bytes above");
        if inner.c.is_null() {
            return Err(ImportError::Call {
                function: "fmi2Instantiate",
                status: Status::Error,
                messages: inner.log.take_all(),
            });
        }
        let inst = Instance { fmu: self, inner };
        inst.set_debug_logging(true, DEFAULT_LOG_CATEGORIES)?;
        Ok(inst)
    }

    /// [`Fmu::instantiate`] with the model description's GUID and this
    /// FMU's resource URI.
    pub fn instantiate_default(&self, name: &str) -> Result<Instance<'_>> {
        self.instantiate(name, &self.md.guid, &self.resource_uri())
    }
}

/// `file://` + the percent-encoded absolute path + '/'.
pub fn file_uri(dir: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let mut uri = String::from("file://");
    for &b in dir.as_os_str().as_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    if !uri.ends_with('/') {
        uri.push('/');
    }
    uri
}

// ---------------------------------------------------------------------------
// Instances
// ---------------------------------------------------------------------------

/// `s` as a C string argument: no NUL byte.
fn no_nul(what: &str, s: &str) -> Result<()> {
    if s.contains('\0') {
        return Err(ImportError::BadValue {
            name: what.into(),
            value: s.into(),
            why: "contains a NUL byte".into(),
        });
    }
    Ok(())
}

/// One FMU instance (fmi2Component); fmi2FreeInstance on drop.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    inner: fmi_import::Instance<'a>,
}

impl<'a> Instance<'a> {
    pub fn fmu(&self) -> &'a Fmu {
        self.fmu
    }

    /// Every message logged so far.
    pub fn messages(&self) -> Vec<LogRecord> {
        self.inner.records()
    }

    /// Prints each message with `f` as it arrives, instead of on stderr.
    pub fn on_message(&self, f: impl Fn(&LogRecord) + Send + 'static) {
        self.inner.log.set_echo(Some(Box::new(f)));
    }

    /// Runs one FMI call; a status other than OK/Warning becomes an error
    /// with the messages logged during the call.
    fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&fmi_import::Instance<'a>) -> fmi2Status,
    ) -> Result<()> {
        let mark = self.inner.log.len();
        let status = Status::from_c(f(&self.inner));
        if status.is_success() {
            return Ok(());
        }
        Err(ImportError::Call {
            function,
            status,
            messages: self.inner.log.since(mark),
        })
    }

    /// fmi2SetDebugLogging; an empty `categories` means all of them.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Result<()> {
        self.call("fmi2SetDebugLogging", |i| {
            i.set_debug_logging(on, categories)
        })
    }

    /// fmi2SetupExperiment (no tolerance).
    pub fn setup_experiment(&self, start_time: f64, stop_time: Option<f64>) -> Result<()> {
        self.call("fmi2SetupExperiment", |i| {
            i.setup_experiment(start_time, stop_time)
        })
    }

    pub fn enter_initialization_mode(&self) -> Result<()> {
        self.call("fmi2EnterInitializationMode", |i| i.enter_init())
    }

    pub fn exit_initialization_mode(&self) -> Result<()> {
        self.call("fmi2ExitInitializationMode", |i| i.exit_init())
    }

    /// fmi2DoStep from `t` by `h` (noSetFMUStatePriorToCurrentPoint = true).
    pub fn do_step(&self, t: f64, h: f64) -> Result<()> {
        self.call("fmi2DoStep", |i| i.step(t, h))
    }

    pub fn terminate(&self) -> Result<()> {
        self.call("fmi2Terminate", |i| i.terminate())
    }

    pub fn reset(&self) -> Result<()> {
        self.call("fmi2Reset", |i| i.reset())
    }

    /// The variable `name`, checked to be of type `t`.
    fn typed(&self, name: &str, t: VarType) -> Result<&'a ScalarVariable> {
        let v = self.fmu.md.variable(name)?;
        let ok = v.var_type == t || (t == VarType::Integer && v.var_type == VarType::Enumeration);
        if !ok {
            return Err(ImportError::BadValue {
                name: name.into(),
                value: String::new(),
                why: format!("is a {} variable, not {t}", v.var_type),
            });
        }
        Ok(v)
    }

    /// The value reference of the Real variable `name`.
    pub fn real_vr(&self, name: &str) -> Result<fmi2ValueReference> {
        Ok(self.typed(name, VarType::Real)?.value_reference)
    }

    /// fmi2GetReal for several value references at once.
    pub fn get_reals_vr(&self, vrs: &[fmi2ValueReference], out: &mut [f64]) -> Result<()> {
        self.call("fmi2GetReal", |i| i.get_reals_into(vrs, out))
    }

    pub fn get_real(&self, name: &str) -> Result<f64> {
        let vr = [self.real_vr(name)?];
        let mut v = [0.0];
        self.get_reals_vr(&vr, &mut v)?;
        Ok(v[0])
    }

    pub fn get_integer(&self, name: &str) -> Result<i32> {
        let get = fmi_import::Instance::get_integers;
        self.get_c_int(name, VarType::Integer, "fmi2GetInteger", get)
    }

    pub fn get_boolean(&self, name: &str) -> Result<bool> {
        let get = fmi_import::Instance::get_booleans;
        Ok(self.get_c_int(name, VarType::Boolean, "fmi2GetBoolean", get)? != fmi2False)
    }

    /// One Integer or Boolean variable (both an int in C) by `get`.
    fn get_c_int(
        &self,
        name: &str,
        t: VarType,
        function: &'static str,
        get: fn(&fmi_import::Instance<'a>, &[u32]) -> (fmi2Status, Vec<i32>),
    ) -> Result<i32> {
        let vr = [self.typed(name, t)?.value_reference];
        let mut v = vec![];
        self.call(function, |i| {
            let (s, got) = get(i, &vr);
            v = got;
            s
        })?;
        Ok(v[0])
    }

    pub fn get_string(&self, name: &str) -> Result<String> {
        let vr = [self.typed(name, VarType::String)?.value_reference];
        let mut v = vec![];
        self.call("fmi2GetString", |i| {
            let (s, got) = i.get_strings(&vr);
            v = got;
            s
        })?;
        Ok(v.swap_remove(0))
    }

    /// Reads `name` whatever its type.
    pub fn get(&self, name: &str) -> Result<Value> {
        Ok(match self.fmu.md.variable(name)?.var_type {
            VarType::Real => Value::Real(self.get_real(name)?),
            VarType::Integer | VarType::Enumeration => Value::Integer(self.get_integer(name)?),
            VarType::Boolean => Value::Boolean(self.get_boolean(name)?),
            VarType::String => Value::String(self.get_string(name)?),
        })
    }

    pub fn set_real(&self, name: &str, value: f64) -> Result<()> {
        let vr = [self.real_vr(name)?];
        self.call("fmi2SetReal", |i| i.set_reals(&vr, &[value]))
    }

    pub fn set_integer(&self, name: &str, value: i32) -> Result<()> {
        let vr = [self.typed(name, VarType::Integer)?.value_reference];
        self.call("fmi2SetInteger", |i| i.set_integers(&vr, &[value]))
    }

    pub fn set_boolean(&self, name: &str, value: bool) -> Result<()> {
        let vr = [self.typed(name, VarType::Boolean)?.value_reference];
        let b = if value { fmi2True } else { fmi2False };
        self.call("fmi2SetBoolean", |i| i.set_booleans(&vr, &[b]))
    }

    pub fn set_string(&self, name: &str, value: &str) -> Result<()> {
        let vr = [self.typed(name, VarType::String)?.value_reference];
        no_nul(name, value)?;
        self.call("fmi2SetString", |i| i.set_strings(&vr, &[value]))
    }

    /// Sets `name` to a typed value.
    pub fn set(&self, name: &str, value: &Value) -> Result<()> {
        match value {
            Value::Real(x) => self.set_real(name, *x),
            Value::Integer(i) => self.set_integer(name, *i),
            Value::Boolean(b) => self.set_boolean(name, *b),
            Value::String(s) => self.set_string(name, s),
        }
    }

    /// Sets `name` from text, parsed by the variable's type in the model
    /// description.
    pub fn set_from_str(&self, name: &str, text: &str) -> Result<()> {
        let v = self.fmu.md.variable(name)?.parse_value(text)?;
        self.set(name, &v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_are_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/ü/resources")),
            "file:///tmp/a%20b/%C3%BC/resources/"
        );
    }
}
