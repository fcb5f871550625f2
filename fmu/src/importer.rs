//! A small FMI 2.0 Co-Simulation importer: what a simulation tool does with
//! an .fmu, in safe Rust.
//!
//! [`Fmu::open`] unzips the archive into a temporary directory, parses its
//! modelDescription.xml ([`ModelDescription`]) and loads
//! `binaries/linux64/<modelIdentifier>.so` with `libloading`, resolving the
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
//! The logger callback: stable Rust cannot define a C-variadic function, so
//! `collect` is an ordinary `extern "C"` function of the five fixed
//! arguments, transmuted to the variadic `fmi2CallbackLogger` type. That is
//! sound on the C ABIs this runs on (x86-64 System V, AArch64 AAPCS): fixed
//! arguments are passed identically to variadic and non-variadic callees,
//! and `collect` never reads variadic arguments. It does not need to: the
//! FMU's layer escapes '%' ("%%") and '#' ("##"), so a message has no
//! conversions; `collect` undoes the escaping as printf would.

use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::fmt;
use std::os::raw::{c_char, c_void};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use fmi_export::ffi::*;
use libloading::Library;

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

/// An FMI 2.0 status as a Rust value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value outside the fmi2Status enumeration.
    Unknown(i32),
}

impl Status {
    #[allow(non_upper_case_globals)] // the C names of the constants
    pub fn from_c(s: fmi2Status) -> Status {
        match s {
            fmi2OK => Status::Ok,
            fmi2Warning => Status::Warning,
            fmi2Discard => Status::Discard,
            fmi2Error => Status::Error,
            fmi2Fatal => Status::Fatal,
            fmi2Pending => Status::Pending,
            other => Status::Unknown(other),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("fmi2OK"),
            Status::Warning => f.write_str("fmi2Warning"),
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Unknown(s) => write!(f, "status {s} (not an fmi2Status)"),
        }
    }
}

/// One message the FMU passed to the logger callback.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    pub instance: String,
    pub status: Status,
    pub category: String,
    /// The message as printf would print it ("%%" -> "%", "##" -> "#").
    pub message: String,
}

impl fmt::Display for LogRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}] {} {}: {}",
            self.instance, self.status, self.category, self.message
        )
    }
}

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
                        write!(f, "\n  {}: {}", m.category, m.message)?;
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

// ---------------------------------------------------------------------------
// modelDescription.xml
// ---------------------------------------------------------------------------

/// The base type of a ScalarVariable (its child element).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    fn from_element(name: &[u8]) -> Option<VarType> {
        Some(match name {
            b"Real" => VarType::Real,
            b"Integer" => VarType::Integer,
            b"Boolean" => VarType::Boolean,
            b"String" => VarType::String,
            b"Enumeration" => VarType::Enumeration,
            _ => return None,
        })
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// One ScalarVariable of modelDescription.xml.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: fmi2ValueReference,
    pub var_type: VarType,
    /// "parameter", "calculatedParameter", "input", "output", "local" or
    /// "independent" (FMI 2.0 default: "local").
    pub causality: String,
    /// FMI 2.0 default: "continuous".
    pub variability: String,
    pub start: Option<String>,
    pub unit: Option<String>,
    pub description: Option<String>,
}

/// The DefaultExperiment element.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// What the importer needs of modelDescription.xml.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    /// The modelIdentifier of the CoSimulation element: the library's name.
    pub model_identifier: String,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<ScalarVariable>,
    by_name: HashMap<String, usize>,
}

/// A value for a variable, typed.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:e}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => write!(f, "{s}"),
        }
    }
}

impl ScalarVariable {
    /// Parses `text` as a value of this variable's type: Real and Integer as
    /// numbers, Boolean as true/false/1/0, String as is.
    pub fn parse_value(&self, text: &str) -> Result<Value> {
        let bad = |why: &str| ImportError::BadValue {
            name: self.name.clone(),
            value: text.to_string(),
            why: why.to_string(),
        };
        let t = text.trim();
        Ok(match self.var_type {
            VarType::Real => Value::Real(t.parse().map_err(|_| bad("not a Real number"))?),
            VarType::Integer | VarType::Enumeration => {
                Value::Integer(t.parse().map_err(|_| bad("not an Integer"))?)
            }
            VarType::Boolean => match t.to_ascii_lowercase().as_str() {
                "true" | "1" => Value::Boolean(true),
                "false" | "0" => Value::Boolean(false),
                _ => return Err(bad("not a Boolean (true, false, 1 or 0)")),
            },
            VarType::String => Value::String(text.to_string()),
        })
    }
}

fn attr_f64(name: &str, text: &str) -> Result<f64> {
    text.trim()
        .parse()
        .map_err(|_| ImportError::Invalid(format!("attribute {name}='{text}' is not a number")))
}

impl ModelDescription {
    /// Parses modelDescription.xml (FMI 2.0).
    pub fn parse(xml: &str) -> Result<ModelDescription> {
        use quick_xml::events::{BytesStart, Event};
        use quick_xml::Reader;

        fn attrs(e: &BytesStart<'_>) -> Result<Vec<(String, String)>> {
            e.attributes()
                .map(|a| {
                    let a = a.map_err(|e| ImportError::Invalid(format!("bad attribute: {e}")))?;
                    let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                    let value = a
                        .unescape_value()
                        .map_err(|e| ImportError::Invalid(format!("bad attribute {key}: {e}")))?
                        .into_owned();
                    Ok((key, value))
                })
                .collect()
        }
        fn get<'a>(a: &'a [(String, String)], key: &str) -> Option<&'a str> {
            a.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
        }

        let mut reader = Reader::from_str(xml);
        let mut md = ModelDescription {
            fmi_version: String::new(),
            model_name: String::new(),
            guid: String::new(),
            model_identifier: String::new(),
            default_experiment: DefaultExperiment::default(),
            variables: Vec::new(),
            by_name: HashMap::new(),
        };
        let mut root_seen = false;
        // The ScalarVariable being read: its attributes, and whether its
        // type element has been seen.
        let mut current: Option<Vec<(String, String)>> = None;
        loop {
            let ev = reader.read_event().map_err(|e| {
                ImportError::Invalid(format!(
                    "modelDescription.xml at byte {}: {e}",
                    reader.buffer_position()
                ))
            })?;
            let (e, empty) = match &ev {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) if e.name().as_ref() == b"ScalarVariable" => {
                    if let Some(a) = current.take() {
                        let name = get(&a, "name").unwrap_or("?");
                        return Err(ImportError::Invalid(format!(
                            "ScalarVariable '{name}' has no type element"
                        )));
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            match e.name().as_ref() {
                b"fmiModelDescription" => {
                    let a = attrs(e)?;
                    root_seen = true;
                    md.fmi_version = get(&a, "fmiVersion").unwrap_or("").to_string();
                    md.model_name = get(&a, "modelName").unwrap_or("").to_string();
                    md.guid = get(&a, "guid").unwrap_or("").to_string();
                }
                b"CoSimulation" => {
                    let a = attrs(e)?;
                    md.model_identifier = get(&a, "modelIdentifier").unwrap_or("").to_string();
                }
                b"DefaultExperiment" => {
                    let a = attrs(e)?;
                    let num = |k: &str| get(&a, k).map(|v| attr_f64(k, v)).transpose();
                    md.default_experiment = DefaultExperiment {
                        start_time: num("startTime")?,
                        stop_time: num("stopTime")?,
                        tolerance: num("tolerance")?,
                        step_size: num("stepSize")?,
                    };
                }
                b"ScalarVariable" => {
                    let a = attrs(e)?;
                    if empty {
                        let name = get(&a, "name").unwrap_or("?");
                        return Err(ImportError::Invalid(format!(
                            "ScalarVariable '{name}' has no type element"
                        )));
                    }
                    current = Some(a);
                }
                other => {
                    let Some(var_type) = VarType::from_element(other) else {
                        continue;
                    };
                    let Some(sv) = current.take() else { continue };
                    let ta = attrs(e)?;
                    let name = get(&sv, "name")
                        .ok_or_else(|| ImportError::Invalid("a ScalarVariable has no name".into()))?
                        .to_string();
                    let vr_text = get(&sv, "valueReference").ok_or_else(|| {
                        ImportError::Invalid(format!("'{name}' has no valueReference"))
                    })?;
                    let value_reference = vr_text.trim().parse().map_err(|_| {
                        ImportError::Invalid(format!(
                            "'{name}': valueReference '{vr_text}' is not an unsigned integer"
                        ))
                    })?;
                    let var = ScalarVariable {
                        value_reference,
                        var_type,
                        causality: get(&sv, "causality").unwrap_or("local").to_string(),
                        variability: get(&sv, "variability").unwrap_or("continuous").to_string(),
                        start: get(&ta, "start").map(str::to_string),
                        unit: get(&ta, "unit").map(str::to_string),
                        description: get(&sv, "description").map(str::to_string),
                        name,
                    };
                    if md
                        .by_name
                        .insert(var.name.clone(), md.variables.len())
                        .is_some()
                    {
                        return Err(ImportError::Invalid(format!(
                            "variable '{}' is declared twice",
                            var.name
                        )));
                    }
                    md.variables.push(var);
                }
            }
        }
        if !root_seen {
            return Err(ImportError::Invalid(
                "no fmiModelDescription element".into(),
            ));
        }
        if md.fmi_version != "2.0" {
            return Err(ImportError::Invalid(format!(
                "fmiVersion '{}': this importer reads FMI 2.0",
                md.fmi_version
            )));
        }
        if md.model_identifier.is_empty() {
            return Err(ImportError::Invalid(
                "no CoSimulation element with a modelIdentifier".into(),
            ));
        }
        Ok(md)
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.by_name
            .get(name)
            .map(|&i| &self.variables[i])
            .ok_or_else(|| ImportError::UnknownVariable(name.to_string()))
    }
}

// ---------------------------------------------------------------------------
// The shared library
// ---------------------------------------------------------------------------

macro_rules! fmi2_functions {
    ($($field:ident : $sym:literal => $ty:ty;)*) => {
        /// The 34 FMI 2.0 common and co-simulation functions, in the order of
        /// the standard's headers.
        pub const FMI2_FUNCTIONS: &[&str] = &[$($sym),*];

        /// The resolved functions; valid while `_lib` is loaded. All 34 are
        /// resolved (loading fails if one is missing), though the wrapper
        /// calls only those of a plain co-simulation run.
        #[allow(dead_code)]
        struct Api {
            $($field: $ty,)*
            _lib: Library,
        }

        impl Api {
            fn load(path: &Path) -> Result<Api> {
                // SAFETY: loading a shared library runs its initialisers; an
                // FMU's binary is trusted code, loaded for exactly that.
                let lib = unsafe { Library::new(path) }
                    .map_err(|e| ImportError::Load(format!("{}: {e}", path.display())))?;
                // SAFETY: each symbol is the FMI 2.0 function of that name,
                // declared with its C signature from the standard's headers;
                // the pointers are kept together with the library.
                unsafe {
                    $(let $field: $ty = *lib
                        .get::<$ty>(concat!($sym, "\0").as_bytes())
                        .map_err(|e| ImportError::Load(format!("{}: {}: {e}", path.display(), $sym)))?;)*
                    Ok(Api { $($field,)* _lib: lib })
                }
            }
        }
    };
}

type Vr = *const fmi2ValueReference;

fmi2_functions! {
    get_types_platform: "fmi2GetTypesPlatform" => unsafe extern "C" fn() -> *const c_char;
    get_version: "fmi2GetVersion" => unsafe extern "C" fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" =>
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    instantiate: "fmi2Instantiate" => unsafe extern "C" fn(
        fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean,
    ) -> fmi2Component;
    free_instance: "fmi2FreeInstance" => unsafe extern "C" fn(fmi2Component);
    setup_experiment: "fmi2SetupExperiment" => unsafe extern "C" fn(
        fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real,
    ) -> fmi2Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    terminate: "fmi2Terminate" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    reset: "fmi2Reset" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    get_real: "fmi2GetReal" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2Real) -> fmi2Status;
    get_integer: "fmi2GetInteger" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2Integer) -> fmi2Status;
    get_boolean: "fmi2GetBoolean" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2Boolean) -> fmi2Status;
    get_string: "fmi2GetString" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2String) -> fmi2Status;
    set_real: "fmi2SetReal" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2Real) -> fmi2Status;
    set_integer: "fmi2SetInteger" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2Integer) -> fmi2Status;
    set_boolean: "fmi2SetBoolean" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2Boolean) -> fmi2Status;
    set_string: "fmi2SetString" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2String) -> fmi2Status;
    get_fmu_state: "fmi2GetFMUstate" => unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    set_fmu_state: "fmi2SetFMUstate" => unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    free_fmu_state: "fmi2FreeFMUstate" => unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" =>
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" =>
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    de_serialize_fmu_state: "fmi2DeSerializeFMUstate" =>
        unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => unsafe extern "C" fn(
        fmi2Component, Vr, usize, Vr, usize, *const fmi2Real, *mut fmi2Real,
    ) -> fmi2Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => unsafe extern "C" fn(
        fmi2Component, Vr, usize, *const fmi2Integer, *const fmi2Real,
    ) -> fmi2Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => unsafe extern "C" fn(
        fmi2Component, Vr, usize, *const fmi2Integer, *mut fmi2Real,
    ) -> fmi2Status;
    do_step: "fmi2DoStep" => unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    cancel_step: "fmi2CancelStep" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    get_status: "fmi2GetStatus" => unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    get_real_status: "fmi2GetRealStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    get_integer_status: "fmi2GetIntegerStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    get_boolean_status: "fmi2GetBooleanStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    get_string_status: "fmi2GetStringStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}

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
        let api = Api::load(&lib)?;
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
        // SAFETY: fmi2GetVersion takes no arguments and returns a static
        // NUL-terminated string.
        unsafe { c_string((self.api.get_version)()) }
    }

    /// fmi2GetTypesPlatform.
    pub fn types_platform(&self) -> String {
        // SAFETY: as for `version`.
        unsafe { c_string((self.api.get_types_platform)()) }
    }

    /// fmi2Instantiate as a co-simulation slave (visible = false), then
    /// fmi2SetDebugLogging for [`DEFAULT_LOG_CATEGORIES`]; messages are
    /// printed to stderr (see [`Instance::on_message`]).
    pub fn instantiate(&self, name: &str, guid: &str, resource_uri: &str) -> Result<Instance<'_>> {
        let cstr = |what: &str, s: &str| {
            CString::new(s).map_err(|_| ImportError::BadValue {
                name: what.into(),
                value: s.into(),
                why: "contains a NUL byte".into(),
            })
        };
        let c_name = cstr("instanceName", name)?;
        let c_guid = cstr("fmuGUID", guid)?;
        let c_uri = cstr("fmuResourceLocation", resource_uri)?;
        let log = Box::new(Collector {
            records: Mutex::new(Vec::new()),
            echo: Mutex::new(Box::new(|r: &LogRecord| eprintln!("{r}"))),
        });
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: collecting_logger(),
            allocateMemory: Some(calloc_cb),
            freeMemory: Some(free_cb),
            stepFinished: None,
            componentEnvironment: &*log as *const Collector as *mut c_void,
        });
        // SAFETY: every string is NUL-terminated and outlives the call; the
        // callbacks struct and the collector it points to are boxed and kept
        // in the Instance, which frees the component before dropping them.
        let c = unsafe {
            (self.api.instantiate)(
                c_name.as_ptr(),
                fmi2CoSimulation,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                fmi2False,
                // Off until the categories are chosen below (else the call
                // trace of fmi2Instantiate itself is logged); errors are
                // logged regardless.
                fmi2False,
            )
        };
        if c.is_null() {
            return Err(ImportError::Call {
                function: "fmi2Instantiate",
                status: Status::Error,
                messages: log.take_all(),
            });
        }
        let inst = Instance {
            fmu: self,
            c,
            log,
            _callbacks: callbacks,
        };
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

/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn c_string(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        // SAFETY: by the caller.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

// ---------------------------------------------------------------------------
// Callbacks
// ---------------------------------------------------------------------------

type Echo = Box<dyn Fn(&LogRecord) + Send>;

/// The logger's componentEnvironment: every message, and where to print it.
struct Collector {
    records: Mutex<Vec<LogRecord>>,
    echo: Mutex<Echo>,
}

impl Collector {
    fn len(&self) -> usize {
        self.records.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
    fn since(&self, mark: usize) -> Vec<LogRecord> {
        let r = self.records.lock().unwrap_or_else(|e| e.into_inner());
        r.get(mark..).map(<[_]>::to_vec).unwrap_or_default()
    }
    fn take_all(&self) -> Vec<LogRecord> {
        std::mem::take(&mut *self.records.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// What printf makes of the FMU's escaped message.
fn unescape(raw: &str) -> String {
    raw.replace("%%", "%").replace("##", "#")
}

unsafe extern "C" fn collect(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    if env.is_null() {
        return;
    }
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // SAFETY: `env` is the boxed Collector of the instance being called,
        // alive for the instance's lifetime; the strings are NUL-terminated
        // or NULL.
        let (col, rec) = unsafe {
            (
                &*(env as *const Collector),
                LogRecord {
                    instance: c_string(instance),
                    status: Status::from_c(status),
                    category: c_string(category),
                    message: unescape(&c_string(message)),
                },
            )
        };
        (col.echo.lock().unwrap_or_else(|e| e.into_inner()))(&rec);
        col.records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(rec);
    }));
}

type Fixed =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);
type Variadic = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// `collect` as an `fmi2CallbackLogger` (see the module documentation).
fn collecting_logger() -> fmi2CallbackLogger {
    // SAFETY: see the module documentation.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(collect) })
}

// The FMU declares canNotUseMemoryManagementFunctions = true, but FMI 2.0
// requires both callbacks anyway.
unsafe extern "C" fn calloc_cb(nobj: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc has no preconditions.
    unsafe { libc_calloc(nobj, size) }
}

unsafe extern "C" fn free_cb(obj: *mut c_void) {
    // SAFETY: `obj` came from calloc_cb (or is NULL), per FMI 2.0.
    unsafe { libc_free(obj) }
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(nobj: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(obj: *mut c_void);
}

// ---------------------------------------------------------------------------
// Instances
// ---------------------------------------------------------------------------

/// One FMU instance (fmi2Component); fmi2FreeInstance on drop.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    c: fmi2Component,
    // Referenced by the component (componentEnvironment, callbacks): dropped
    // only after fmi2FreeInstance in Drop.
    log: Box<Collector>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` came from fmi2Instantiate of this library and is freed
        // exactly once; the callbacks it uses are still alive.
        unsafe { (self.fmu.api.free_instance)(self.c) }
    }
}

impl<'a> Instance<'a> {
    pub fn fmu(&self) -> &'a Fmu {
        self.fmu
    }

    /// Every message logged so far.
    pub fn messages(&self) -> Vec<LogRecord> {
        self.log.since(0)
    }

    /// Prints each message with `f` as it arrives, instead of on stderr.
    pub fn on_message(&self, f: impl Fn(&LogRecord) + Send + 'static) {
        *self.log.echo.lock().unwrap_or_else(|e| e.into_inner()) = Box::new(f);
    }

    /// Runs one FMI call; a status other than OK/Warning becomes an error
    /// with the messages logged during the call.
    fn call(&self, function: &'static str, f: impl FnOnce() -> fmi2Status) -> Result<()> {
        let mark = self.log.len();
        let status = Status::from_c(f());
        match status {
            Status::Ok | Status::Warning => Ok(()),
            _ => Err(ImportError::Call {
                function,
                status,
                messages: self.log.since(mark),
            }),
        }
    }

    /// fmi2SetDebugLogging; an empty `categories` means all of them.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Result<()> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).expect("category names have no NUL"))
            .collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ptrs` holds `ptrs.len()` NUL-terminated strings alive
        // across the call.
        self.call("fmi2SetDebugLogging", || unsafe {
            (self.fmu.api.set_debug_logging)(
                self.c,
                if on { fmi2True } else { fmi2False },
                ptrs.len(),
                ptrs.as_ptr(),
            )
        })
    }

    /// fmi2SetupExperiment (no tolerance).
    pub fn setup_experiment(&self, start_time: f64, stop_time: Option<f64>) -> Result<()> {
        // SAFETY: plain values.
        self.call("fmi2SetupExperiment", || unsafe {
            (self.fmu.api.setup_experiment)(
                self.c,
                fmi2False,
                0.0,
                start_time,
                if stop_time.is_some() {
                    fmi2True
                } else {
                    fmi2False
                },
                stop_time.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&self) -> Result<()> {
        // SAFETY: a live component.
        self.call("fmi2EnterInitializationMode", || unsafe {
            (self.fmu.api.enter_initialization_mode)(self.c)
        })
    }

    pub fn exit_initialization_mode(&self) -> Result<()> {
        // SAFETY: a live component.
        self.call("fmi2ExitInitializationMode", || unsafe {
            (self.fmu.api.exit_initialization_mode)(self.c)
        })
    }

    /// fmi2DoStep from `t` by `h` (noSetFMUStatePriorToCurrentPoint = true).
    pub fn do_step(&self, t: f64, h: f64) -> Result<()> {
        // SAFETY: plain values.
        self.call("fmi2DoStep", || unsafe {
            (self.fmu.api.do_step)(self.c, t, h, fmi2True)
        })
    }

    pub fn terminate(&self) -> Result<()> {
        // SAFETY: a live component.
        self.call("fmi2Terminate", || unsafe {
            (self.fmu.api.terminate)(self.c)
        })
    }

    pub fn reset(&self) -> Result<()> {
        // SAFETY: a live component.
        self.call("fmi2Reset", || unsafe { (self.fmu.api.reset)(self.c) })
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
        assert_eq!(vrs.len(), out.len(), "one output per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        self.call("fmi2GetReal", || unsafe {
            (self.fmu.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        })
    }

    pub fn get_real(&self, name: &str) -> Result<f64> {
        let vr = [self.real_vr(name)?];
        let mut v = [0.0];
        self.get_reals_vr(&vr, &mut v)?;
        Ok(v[0])
    }

    pub fn get_integer(&self, name: &str) -> Result<i32> {
        let vr = [self.typed(name, VarType::Integer)?.value_reference];
        let mut v = [0];
        // SAFETY: one value reference, one output.
        self.call("fmi2GetInteger", || unsafe {
            (self.fmu.api.get_integer)(self.c, vr.as_ptr(), 1, v.as_mut_ptr())
        })?;
        Ok(v[0])
    }

    pub fn get_boolean(&self, name: &str) -> Result<bool> {
        let vr = [self.typed(name, VarType::Boolean)?.value_reference];
        let mut v = [fmi2False];
        // SAFETY: one value reference, one output.
        self.call("fmi2GetBoolean", || unsafe {
            (self.fmu.api.get_boolean)(self.c, vr.as_ptr(), 1, v.as_mut_ptr())
        })?;
        Ok(v[0] != fmi2False)
    }

    pub fn get_string(&self, name: &str) -> Result<String> {
        let vr = [self.typed(name, VarType::String)?.value_reference];
        let mut v: [fmi2String; 1] = [std::ptr::null()];
        // SAFETY: one value reference, one output; the FMU's string stays
        // valid until the next call on this instance, and is copied at once.
        self.call("fmi2GetString", || unsafe {
            (self.fmu.api.get_string)(self.c, vr.as_ptr(), 1, v.as_mut_ptr())
        })?;
        // SAFETY: NULL or NUL-terminated, per FMI 2.0.
        Ok(unsafe { c_string(v[0]) })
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
        // SAFETY: one value reference, one value.
        self.call("fmi2SetReal", || unsafe {
            (self.fmu.api.set_real)(self.c, vr.as_ptr(), 1, [value].as_ptr())
        })
    }

    pub fn set_integer(&self, name: &str, value: i32) -> Result<()> {
        let vr = [self.typed(name, VarType::Integer)?.value_reference];
        // SAFETY: one value reference, one value.
        self.call("fmi2SetInteger", || unsafe {
            (self.fmu.api.set_integer)(self.c, vr.as_ptr(), 1, [value].as_ptr())
        })
    }

    pub fn set_boolean(&self, name: &str, value: bool) -> Result<()> {
        let vr = [self.typed(name, VarType::Boolean)?.value_reference];
        let b = if value { fmi2True } else { fmi2False };
        // SAFETY: one value reference, one value.
        self.call("fmi2SetBoolean", || unsafe {
            (self.fmu.api.set_boolean)(self.c, vr.as_ptr(), 1, [b].as_ptr())
        })
    }

    pub fn set_string(&self, name: &str, value: &str) -> Result<()> {
        let vr = [self.typed(name, VarType::String)?.value_reference];
        let s = CString::new(value).map_err(|_| ImportError::BadValue {
            name: name.into(),
            value: value.into(),
            why: "contains a NUL byte".into(),
        })?;
        // SAFETY: one value reference, one NUL-terminated string alive
        // across the call (the FMU copies it).
        self.call("fmi2SetString", || unsafe {
            (self.fmu.api.set_string)(self.c, vr.as_ptr(), 1, [s.as_ptr()].as_ptr())
        })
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
    fn parses_the_mpscrack_model_description() {
        let md = ModelDescription::parse(&model_description::model_description_xml()).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_identifier, "MpsCrack");
        assert_eq!(md.guid, model_description::guid());
        assert_eq!(md.variables.len(), model_description::VARIABLES.len());
        for v in model_description::VARIABLES {
            let p = md.variable(v.name).unwrap();
            assert_eq!(p.value_reference, v.vr, "{}", v.name);
            assert_eq!(format!("{}", p.var_type), v.kind.as_str(), "{}", v.name);
            assert_eq!(p.causality, v.causality.as_str(), "{}", v.name);
        }
        let de = md.default_experiment;
        assert_eq!(de.stop_time, Some(model_description::DEFAULT_STOP_TIME));
        assert_eq!(de.step_size, Some(model_description::DEFAULT_STEP_SIZE));
        assert!(matches!(
            md.variable("nope"),
            Err(ImportError::UnknownVariable(_))
        ));
    }

    #[test]
    fn values_parse_by_type() {
        let md = ModelDescription::parse(&model_description::model_description_xml()).unwrap();
        let p = |n: &str, t: &str| md.variable(n).unwrap().parse_value(t);
        assert_eq!(p("mesh.spacing", "1e-3").unwrap(), Value::Real(1e-3));
        assert_eq!(p("drive.mode", "2").unwrap(), Value::Integer(2));
        assert_eq!(p("crack.enabled", "0").unwrap(), Value::Boolean(false));
        assert_eq!(p("crack.enabled", "True").unwrap(), Value::Boolean(true));
        assert_eq!(
            p("scene.file", " a b ").unwrap(),
            Value::String(" a b ".into())
        );
        assert!(p("drive.mode", "1.5").is_err());
        assert!(p("crack.enabled", "yes").is_err());
        assert!(p("mesh.spacing", "x").is_err());
    }

    #[test]
    fn rejects_what_is_not_fmi2() {
        assert!(ModelDescription::parse("<a/>").is_err());
        assert!(ModelDescription::parse(
            r#"<fmiModelDescription fmiVersion="3.0"><CoSimulation modelIdentifier="x"/></fmiModelDescription>"#
        )
        .is_err());
        assert!(ModelDescription::parse(
            r#"<fmiModelDescription fmiVersion="2.0" guid="g"><CoSimulation modelIdentifier="x"/>
            <ModelVariables><ScalarVariable name="a" valueReference="1"/></ModelVariables></fmiModelDescription>"#
        )
        .is_err());
    }

    #[test]
    fn file_uris_are_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/ü/resources")),
            "file:///tmp/a%20b/%C3%BC/resources/"
        );
    }

    #[test]
    fn messages_are_unescaped() {
        assert_eq!(unescape("100%% ##r1## done"), "100% #r1# done");
    }
}
