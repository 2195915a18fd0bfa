//! Importing an FMI 2.0 co-simulation FMU: [`Fmu::open`] unpacks a `.fmu` (or takes an unpacked
//! folder), reads its description and loads `binaries/linux64/<modelIdentifier>.so` with every
//! function the master uses; [`Instance`] wraps each `fmi2*` call in a safe method returning
//! `Result`, with the FMU's status and the messages it logged during the call.

use super::archive::{ArchiveError, ScratchDir, unpack};
use super::log::{LogBook, LogMessage};
use super::model_description::{BaseType, DescriptionError, ModelDescription};
use crate::fmi::logger::CallbackFunctions;
use std::ffi::{CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// An FMU that cannot be opened, or a call that failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FmuError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error(transparent)]
    Description(#[from] DescriptionError),
    #[error("{path}: cannot load the FMU binary: {message}")]
    Library { path: String, message: String },
    #[error("{path}: the FMU binary has no function {function}")]
    MissingFunction { path: String, function: String },
    #[error("{instance}: {function} returned {status}{}", log_lines(.messages))]
    Call { instance: String, function: &'static str, status: &'static str, messages: Vec<LogMessage> },
    #[error("{instance}: {message}")]
    Usage { instance: String, message: String },
}

fn log_lines(messages: &[LogMessage]) -> String {
    messages.iter().map(|m| format!("\n  {m}")).collect()
}

/// `fmi2Status` as text.
fn status_name(s: c_int) -> &'static str {
    match s {
        0 => "fmi2OK",
        1 => "fmi2Warning",
        2 => "fmi2Discard",
        3 => "fmi2Error",
        4 => "fmi2Fatal",
        5 => "fmi2Pending",
        _ => "an unknown status",
    }
}

/// How a step ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Stepped {
    /// At its end.
    Complete,
    /// The FMU ended the simulation at `at` [s] (fmi2Discard, then fmi2Terminated = true), with the
    /// messages it logged in the step.
    Ended { at: f64, messages: Vec<LogMessage> },
}

/// The `fmi2Status` and `fmi2StatusKind` values the master looks for.
const DISCARD: c_int = 2;
const LAST_SUCCESSFUL_TIME: c_int = 2;
const TERMINATED: c_int = 3;

type Component = *mut c_void;
type Status = c_int;
type Vr = u32;

/// The functions the master calls, resolved once when the binary is loaded.
struct Api {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const CallbackFunctions,
        c_int,
        c_int,
    ) -> Component,
    free_instance: unsafe extern "C" fn(Component),
    set_debug_logging: unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> Status,
    setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
    enter_initialization_mode: unsafe extern "C" fn(Component) -> Status,
    exit_initialization_mode: unsafe extern "C" fn(Component) -> Status,
    terminate: unsafe extern "C" fn(Component) -> Status,
    get_real: unsafe extern "C" fn(Component, *const Vr, usize, *mut f64) -> Status,
    get_integer: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> Status,
    get_boolean: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> Status,
    get_string: unsafe extern "C" fn(Component, *const Vr, usize, *mut *const c_char) -> Status,
    set_real: unsafe extern "C" fn(Component, *const Vr, usize, *const f64) -> Status,
    set_integer: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> Status,
    set_boolean: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> Status,
    set_string: unsafe extern "C" fn(Component, *const Vr, usize, *const *const c_char) -> Status,
    do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
    /// fmi2GetBooleanStatus and fmi2GetRealStatus, asked after a discarded step whether the FMU ended
    /// the simulation and where (the standard requires them; an FMU without them cannot say so).
    get_boolean_status: Option<unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status>,
    get_real_status: Option<unsafe extern "C" fn(Component, c_int, *mut f64) -> Status>,
    /// Present when the FMU declares `canInterpolateInputs`.
    set_real_input_derivatives:
        Option<unsafe extern "C" fn(Component, *const Vr, usize, *const c_int, *const f64) -> Status>,
    /// Present when the FMU declares `canGetAndSetFMUstate`.
    states: Option<StateApi>,
}

struct StateApi {
    get: unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
    set: unsafe extern "C" fn(Component, *mut c_void) -> Status,
    free: unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
}

/// The loaded binary; kept alive by every instance made from it.
struct Binary {
    api: Api,
    /// One of its instances returned fmi2Fatal: "it is not possible to call any other function for
    /// any of the FMU instances" (FMI 2.0 §2.1.3), fmi2FreeInstance included.
    fatal: AtomicBool,
    /// Dropped last: the function pointers above point into it.
    _library: libloading::Library,
}

/// An opened FMU: its description, its unpacked folder and its loaded binary.
pub struct Fmu {
    pub description: Arc<ModelDescription>,
    /// The folder the FMU was unpacked into (or was given as).
    pub root: PathBuf,
    binary: Arc<Binary>,
    /// The scratch folder of an unpacked `.fmu` (removed when the FMU and its instances are gone).
    scratch: Option<Arc<ScratchDir>>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu").field("model", &self.description.model_name).field("root", &self.root).finish()
    }
}

impl Fmu {
    /// Opens a `.fmu` archive (unpacked into a temporary folder removed afterwards) or an unpacked FMU
    /// folder.
    pub fn open(path: &Path) -> Result<Fmu, FmuError> {
        let (root, scratch) = if path.is_dir() {
            (path.to_path_buf(), None)
        } else {
            let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let scratch = ScratchDir::new(&stem)?;
            // A description beyond what is ever read is refused before anything is written.
            unpack(path, scratch.path(), &[(DESCRIPTION, super::model_description::MAX_BYTES)])?;
            (scratch.path().to_path_buf(), Some(Arc::new(scratch)))
        };
        // Errors name the file inside the user's FMU, not inside the scratch folder it was unpacked to.
        let shown = |e: FmuError| match (&scratch, e) {
            (None, e) => e,
            (Some(_), FmuError::Description(d)) => {
                FmuError::Description(DescriptionError { file: format!("{}/{DESCRIPTION}", path.display()), ..d })
            }
            (Some(s), FmuError::Library { path: p, message }) => {
                FmuError::Library { path: inside(path, s.path(), &p), message }
            }
            (Some(s), FmuError::MissingFunction { path: p, function }) => {
                FmuError::MissingFunction { path: inside(path, s.path(), &p), function }
            }
            (_, e) => e,
        };
        let description = Arc::new(ModelDescription::read(&root.join(DESCRIPTION)).map_err(|e| shown(e.into()))?);
        let so =
            root.join("binaries").join("linux64").join(format!("{}.so", description.co_simulation.model_identifier));
        let binary = Arc::new(load(&so, &description).map_err(shown)?);
        Ok(Fmu { description, root, binary, scratch })
    }

    /// A new co-simulation instance called `name`. `logging_on` prints everything the FMU logs to
    /// stderr; otherwise only its warnings (and errors carry the messages of the failed call).
    ///
    /// The FMU's own debug logging (`loggingOn`) is always switched on and the master filters: FMUs
    /// built on cppfmu, pythonfmu's among them, call the logger only with it, even for the message
    /// that explains an fmi2Fatal, which a run without it would report with no reason. (Narrowing
    /// it to the `logStatus*` categories would lose that message too: cppfmu logs it uncategorised.
    /// Formatting the information that is then dropped costs the tank FMU's linear model nothing
    /// measurable, within the ±2 % noise.)
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance, FmuError> {
        let usage = |message: String| FmuError::Usage { instance: name.to_string(), message };
        let c_name = CString::new(name).map_err(|_| usage("the instance name contains a NUL".into()))?;
        let guid = CString::new(self.description.guid.as_str()).map_err(|_| usage("the GUID contains a NUL".into()))?;
        let resources =
            CString::new(file_uri(&self.root.join("resources"))).map_err(|_| usage("path contains a NUL".into()))?;
        let log = LogBook::new();
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(LogBook::callback()),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: log.environment(),
        });
        // SAFETY: the strings and the callbacks outlive the call; the callbacks and the log book
        // stay at their addresses for the instance's life (both boxed and owned by it).
        let component = unsafe {
            (self.binary.api.instantiate)(
                c_name.as_ptr(),
                1, // fmi2CoSimulation
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                1,
            )
        };
        if component.is_null() {
            return Err(FmuError::Call {
                instance: name.into(),
                function: "fmi2Instantiate",
                status: "NULL",
                messages: log.take(),
            });
        }
        Ok(Instance {
            name: name.to_string(),
            description: self.description.clone(),
            echo: logging_on,
            component,
            binary: self.binary.clone(),
            log,
            _callbacks: callbacks,
            state: None,
            failed: false,
            _scratch: self.scratch.clone(),
        })
    }
}

/// The model description of a `.fmu` archive or an unpacked FMU folder, read without unpacking or
/// loading anything else.
pub fn read_description(path: &Path) -> Result<ModelDescription, FmuError> {
    if path.is_dir() {
        return Ok(ModelDescription::read(&path.join(DESCRIPTION))?);
    }
    let xml = super::archive::read_entry(path, DESCRIPTION, super::model_description::MAX_BYTES)?;
    ModelDescription::parse(&xml)
        .map_err(|message| DescriptionError { file: format!("{}/{DESCRIPTION}", path.display()), message }.into())
}

/// `unpacked`, a path under the folder `scratch` an archive was unpacked to, as the same member of
/// the `archive` the user named: `model.fmu/binaries/linux64/m.so`.
fn inside(archive: &Path, scratch: &Path, unpacked: &str) -> String {
    match Path::new(unpacked).strip_prefix(scratch) {
        Ok(member) => format!("{}/{}", archive.display(), member.display()),
        Err(_) => unpacked.to_string(),
    }
}

/// The description's name in an FMU.
const DESCRIPTION: &str = "modelDescription.xml";

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// `file:///…` with every byte outside the unreserved set and `/` percent-encoded.
fn file_uri(path: &Path) -> String {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut uri = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

fn load(so: &Path, d: &ModelDescription) -> Result<Binary, FmuError> {
    let path = so.display().to_string();
    if !so.is_file() {
        return Err(FmuError::Library { path, message: "no such file (binaries/linux64/<modelIdentifier>.so)".into() });
    }
    let fail = |message: String| FmuError::Library { path: path.clone(), message };
    // SAFETY: loading a shared library runs its initialisers; an FMU is trusted code by definition.
    let library = match unsafe { libloading::Library::new(so) } {
        Ok(library) => library,
        // A binary that runs Python code in its host gets the host's libpython, then loads.
        Err(e) if super::python::is_missing(&e.to_string()) => {
            super::python::provide().map_err(|why| fail(format!("{e}: {why}")))?;
            // SAFETY: as above.
            unsafe { libloading::Library::new(so) }.map_err(|e| fail(e.to_string()))?
        }
        Err(e) => return Err(fail(e.to_string())),
    };
    macro_rules! required {
        ($name:literal) => {
            // SAFETY: the symbol has the signature the FMI 2.0 standard gives it.
            *unsafe { library.get(concat!($name, "\0").as_bytes()) }
                .map_err(|_| FmuError::MissingFunction { path: path.clone(), function: $name.into() })?
        };
    }
    macro_rules! optional {
        ($name:literal) => {
            // SAFETY: as above.
            unsafe { library.get(concat!($name, "\0").as_bytes()) }.ok().map(|f| *f)
        };
    }
    let cs = &d.co_simulation;
    let api = Api {
        instantiate: required!("fmi2Instantiate"),
        free_instance: required!("fmi2FreeInstance"),
        set_debug_logging: required!("fmi2SetDebugLogging"),
        setup_experiment: required!("fmi2SetupExperiment"),
        enter_initialization_mode: required!("fmi2EnterInitializationMode"),
        exit_initialization_mode: required!("fmi2ExitInitializationMode"),
        terminate: required!("fmi2Terminate"),
        get_real: required!("fmi2GetReal"),
        get_integer: required!("fmi2GetInteger"),
        get_boolean: required!("fmi2GetBoolean"),
        get_string: required!("fmi2GetString"),
        set_real: required!("fmi2SetReal"),
        set_integer: required!("fmi2SetInteger"),
        set_boolean: required!("fmi2SetBoolean"),
        set_string: required!("fmi2SetString"),
        do_step: required!("fmi2DoStep"),
        get_boolean_status: optional!("fmi2GetBooleanStatus"),
        get_real_status: optional!("fmi2GetRealStatus"),
        set_real_input_derivatives: if cs.can_interpolate_inputs {
            Some(required!("fmi2SetRealInputDerivatives"))
        } else {
            None
        },
        states: if cs.can_get_and_set_fmu_state {
            Some(StateApi {
                get: required!("fmi2GetFMUstate"),
                set: required!("fmi2SetFMUstate"),
                free: required!("fmi2FreeFMUstate"),
            })
        } else {
            None
        },
    };
    Ok(Binary { api, fatal: AtomicBool::new(false), _library: library })
}

/// One co-simulation instance. Dropping it frees the saved state and the instance.
pub struct Instance {
    pub name: String,
    pub description: Arc<ModelDescription>,
    /// Print every message of a successful call to stderr (else only those of a call that returns
    /// fmi2Warning and the messages logged with fmi2Warning or worse).
    echo: bool,
    component: Component,
    binary: Arc<Binary>,
    log: LogBook,
    _callbacks: Box<CallbackFunctions>,
    /// The state saved by [`Instance::save_state`] (reused by later saves).
    state: Option<*mut c_void>,
    /// A call returned fmi2Error: the standard then allows only fmi2FreeInstance and fmi2Reset (and
    /// fmi2SetFMUstate to a state saved before, which the master does not attempt).
    failed: bool,
    _scratch: Option<Arc<ScratchDir>>,
}

// SAFETY: FMI 2.0 allows an instance to be called from any thread as long as calls do not overlap;
// `&mut self` on every call guarantees that.
unsafe impl Send for Instance {}

impl Instance {
    /// Turns a status into a result, with the messages logged during the call.
    fn check(&mut self, function: &'static str, status: Status) -> Result<(), FmuError> {
        let messages = self.log.take();
        self.failed |= status >= 3;
        if status >= 4 {
            self.binary.fatal.store(true, Ordering::Relaxed);
        }
        if status <= 1 {
            // A warning's explanation is the messages logged as warnings, or all of them if none is.
            let explained = messages.iter().any(|m| m.status >= 1);
            for m in messages.iter().filter(|m| self.echo || m.status >= 1 || (status == 1 && !explained)) {
                eprintln!("{}: {m}", self.name);
            }
            Ok(())
        } else {
            Err(FmuError::Call { instance: self.name.clone(), function, status: status_name(status), messages })
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), FmuError> {
        let c: Vec<CString> = categories.iter().filter_map(|s| CString::new(*s).ok()).collect();
        let ptrs: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: the category strings live until the call returns.
        let s = unsafe { (self.binary.api.set_debug_logging)(self.component, on as c_int, ptrs.len(), ptrs.as_ptr()) };
        self.check("fmi2SetDebugLogging", s)
    }

    /// fmi2SetupExperiment without tolerance, from `start` to `stop` (if given) [s].
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmuError> {
        // SAFETY: a valid component.
        let s = unsafe {
            (self.binary.api.setup_experiment)(
                self.component,
                0,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: a valid component.
        let s = unsafe { (self.binary.api.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", s)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: a valid component.
        let s = unsafe { (self.binary.api.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", s)
    }

    /// Whether the standard still allows calls to this instance: not after it returned fmi2Error, nor
    /// after any instance of its FMU returned fmi2Fatal.
    pub fn usable(&self) -> bool {
        !self.failed && !self.binary.fatal.load(Ordering::Relaxed)
    }

    pub fn terminate(&mut self) -> Result<(), FmuError> {
        // SAFETY: a valid component.
        let s = unsafe { (self.binary.api.terminate)(self.component) };
        self.check("fmi2Terminate", s)
    }

    pub fn get_real(&mut self, vrs: &[Vr]) -> Result<Vec<f64>, FmuError> {
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: the buffers hold vrs.len() elements.
        let s = unsafe { (self.binary.api.get_real)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", s).map(|_| out)
    }

    pub fn get_integer(&mut self, vrs: &[Vr]) -> Result<Vec<i32>, FmuError> {
        let mut out = vec![0; vrs.len()];
        // SAFETY: as above.
        let s = unsafe { (self.binary.api.get_integer)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetInteger", s).map(|_| out)
    }

    pub fn get_boolean(&mut self, vrs: &[Vr]) -> Result<Vec<bool>, FmuError> {
        let mut out = vec![0; vrs.len()];
        // SAFETY: as above.
        let s = unsafe { (self.binary.api.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetBoolean", s).map(|_| out.into_iter().map(|b| b != 0).collect())
    }

    pub fn get_string(&mut self, vrs: &[Vr]) -> Result<Vec<String>, FmuError> {
        let mut out = vec![std::ptr::null(); vrs.len()];
        // SAFETY: as above; the FMU's strings are copied before the next call.
        let s = unsafe { (self.binary.api.get_string)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetString", s)?;
        Ok(out
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            })
            .collect())
    }

    pub fn set_real(&mut self, vrs: &[Vr], values: &[f64]) -> Result<(), FmuError> {
        self.same_length(vrs.len(), values.len())?;
        // SAFETY: both buffers hold vrs.len() elements.
        let s = unsafe { (self.binary.api.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s)
    }

    pub fn set_integer(&mut self, vrs: &[Vr], values: &[i32]) -> Result<(), FmuError> {
        self.same_length(vrs.len(), values.len())?;
        // SAFETY: as above.
        let s = unsafe { (self.binary.api.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetInteger", s)
    }

    pub fn set_boolean(&mut self, vrs: &[Vr], values: &[bool]) -> Result<(), FmuError> {
        self.same_length(vrs.len(), values.len())?;
        let v: Vec<c_int> = values.iter().map(|&b| b as c_int).collect();
        // SAFETY: as above.
        let s = unsafe { (self.binary.api.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), v.as_ptr()) };
        self.check("fmi2SetBoolean", s)
    }

    pub fn set_string(&mut self, vrs: &[Vr], values: &[String]) -> Result<(), FmuError> {
        self.same_length(vrs.len(), values.len())?;
        let c: Vec<CString> = values.iter().map(|s| crate::fmi::logger::c_string(s)).collect();
        let ptrs: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: as above; the strings live until the call returns.
        let s = unsafe { (self.binary.api.set_string)(self.component, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", s)
    }

    /// Whether the FMU takes first derivatives of its Real inputs over a step (`canInterpolateInputs`).
    pub fn can_interpolate_inputs(&self) -> bool {
        self.binary.api.set_real_input_derivatives.is_some()
    }

    /// Whether the FMU can save and restore its state (`canGetAndSetFMUstate`).
    pub fn can_get_and_set_state(&self) -> bool {
        self.binary.api.states.is_some()
    }

    /// fmi2SetRealInputDerivatives of order 1: u'(t) of each input for the coming step [unit/s].
    pub fn set_real_input_slopes(&mut self, vrs: &[Vr], slopes: &[f64]) -> Result<(), FmuError> {
        self.same_length(vrs.len(), slopes.len())?;
        let f = self
            .binary
            .api
            .set_real_input_derivatives
            .ok_or_else(|| self.usage("the FMU cannot interpolate inputs"))?;
        let orders = vec![1 as c_int; vrs.len()];
        // SAFETY: all buffers hold vrs.len() elements.
        let s = unsafe { f(self.component, vrs.as_ptr(), vrs.len(), orders.as_ptr(), slopes.as_ptr()) };
        self.check("fmi2SetRealInputDerivatives", s)
    }

    /// fmi2DoStep from `t` by `h` [s]. A discarded step after which the FMU says it ended the
    /// simulation (fmi2GetBooleanStatus(fmi2Terminated) = true) is [`Stepped::Ended`], at its
    /// fmi2LastSuccessfulTime (the step's start if it gives none within the step); any other
    /// discarded step is an error: the master cannot go on.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Stepped, FmuError> {
        // SAFETY: a valid component.
        let s = unsafe { (self.binary.api.do_step)(self.component, t, h, 1) };
        match self.check("fmi2DoStep", s) {
            Ok(()) => Ok(Stepped::Complete),
            Err(FmuError::Call { messages, .. }) if s == DISCARD && self.ended() => {
                let at = self.last_successful_time().filter(|&at| at >= t && at <= t + h).unwrap_or(t);
                Ok(Stepped::Ended { at, messages })
            }
            Err(e) => Err(e),
        }
    }

    /// fmi2GetBooleanStatus(fmi2Terminated), false if it cannot be asked or fails.
    fn ended(&mut self) -> bool {
        let Some(f) = self.binary.api.get_boolean_status else { return false };
        let mut value: c_int = 0;
        // SAFETY: a valid component and a place for the answer.
        let s = unsafe { f(self.component, TERMINATED, &mut value) };
        self.check("fmi2GetBooleanStatus", s).is_ok() && value != 0
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime), if the FMU gives a finite one.
    fn last_successful_time(&mut self) -> Option<f64> {
        let f = self.binary.api.get_real_status?;
        let mut value = f64::NAN;
        // SAFETY: as above.
        let s = unsafe { f(self.component, LAST_SUCCESSFUL_TIME, &mut value) };
        self.check("fmi2GetRealStatus", s).ok().and(Some(value)).filter(|v| v.is_finite())
    }

    /// Saves the FMU state (fmi2GetFMUstate), overwriting the one saved before.
    pub fn save_state(&mut self) -> Result<(), FmuError> {
        let api = self.binary.api.states.as_ref().ok_or_else(|| self.usage("the FMU cannot get and set its state"))?;
        let mut p = self.state.unwrap_or(std::ptr::null_mut());
        // SAFETY: p is null or a state this instance returned before.
        let s = unsafe { (api.get)(self.component, &mut p) };
        if !p.is_null() {
            self.state = Some(p);
        }
        self.check("fmi2GetFMUstate", s)
    }

    /// Restores the state saved last (fmi2SetFMUstate).
    pub fn restore_state(&mut self) -> Result<(), FmuError> {
        let api = self.binary.api.states.as_ref().ok_or_else(|| self.usage("the FMU cannot get and set its state"))?;
        let p = self.state.ok_or_else(|| self.usage("no state was saved"))?;
        // SAFETY: p is a state this instance returned.
        let s = unsafe { (api.set)(self.component, p) };
        self.check("fmi2SetFMUstate", s)
    }

    /// The name of the variable of base type `base` with value reference `vr` (or the reference).
    pub fn variable_name(&self, base: BaseType, vr: Vr) -> String {
        self.description
            .variables
            .iter()
            .find(|v| v.kind.base() == base && v.value_reference == vr)
            .map_or_else(|| format!("(value reference {vr})"), |v| v.name.clone())
    }

    fn usage(&self, message: &str) -> FmuError {
        FmuError::Usage { instance: self.name.clone(), message: message.into() }
    }

    fn same_length(&self, a: usize, b: usize) -> Result<(), FmuError> {
        if a == b { Ok(()) } else { Err(self.usage(&format!("{a} value references but {b} values"))) }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // After fmi2Fatal nothing may be called: the instance is left to the process's end.
        if self.binary.fatal.load(Ordering::Relaxed) {
            return;
        }
        // SAFETY: the state and the component belong to this instance and are freed once.
        unsafe {
            if let (Some(api), Some(mut p)) = (self.binary.api.states.as_ref(), self.state.take()) {
                (api.free)(self.component, &mut p);
            }
            (self.binary.api.free_instance)(self.component);
        }
    }
}
