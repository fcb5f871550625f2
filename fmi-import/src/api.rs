//! The shared library and its 34 FMI 2.0 functions.

use std::fmt;
use std::os::raw::c_char;
use std::path::Path;

use fmi_export::ffi::*;
use libloading::Library;

/// Why a binary or one of its functions could not be loaded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadError(pub String);

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LoadError {}

macro_rules! fmi2_functions {
    ($($field:ident : $sym:literal => $ty:ty;)*) => {
        /// The 34 FMI 2.0 common and co-simulation functions, in the order of
        /// the standard's headers.
        pub const FMI2_FUNCTIONS: &[&str] = &[$($sym),*];

        /// A loaded binary and its 34 functions, each with its C signature
        /// from the standard's headers; the pointers are valid while the
        /// `Api` lives (it keeps the library loaded). Loading fails if one
        /// is missing.
        pub struct Api {
            $(pub $field: $ty,)*
            _lib: Library,
        }

        impl Api {
            /// Loads the binary at `path` and resolves every function.
            pub fn load(path: &Path) -> Result<Api, LoadError> {
                // SAFETY: loading a shared library runs its initialisers; an
                // FMU's binary is trusted code, loaded for exactly that.
                let lib = unsafe { Library::new(path) }
                    .map_err(|e| LoadError(format!("{}: {e}", path.display())))?;
                // SAFETY: each symbol is the FMI 2.0 function of that name,
                // declared with its C signature from the standard's headers;
                // the pointers are kept together with the library.
                unsafe {
                    $(let $field: $ty = *lib
                        .get::<$ty>(concat!($sym, "\0").as_bytes())
                        .map_err(|e| LoadError(format!("{}: {}: {e}", path.display(), $sym)))?;)*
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

impl Api {
    /// fmi2GetVersion.
    pub fn version(&self) -> String {
        // SAFETY: fmi2GetVersion takes no arguments and returns a static
        // NUL-terminated string.
        unsafe { crate::c_string((self.get_version)()) }
    }

    /// fmi2GetTypesPlatform.
    pub fn types_platform(&self) -> String {
        // SAFETY: as for `version`.
        unsafe { crate::c_string((self.get_types_platform)()) }
    }
}
