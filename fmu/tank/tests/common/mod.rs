//! Loads the tank FMU's binary that cargo built for these tests and calls it through its C symbols,
//! collecting what it logs. The crate is also an rlib, so `cargo test -p slosh_tank` always rebuilds
//! the library; its `.so` lands next to the test executable, in `target/<profile>/deps/`.

#![allow(dead_code)] // each test file uses its own part of the helper

use libloading::{Library, Symbol};
use slosh::fmi::FmuModel;
use slosh::fmi::logger::{CallbackFunctions, LoggerFn};
use slosh::fmi::tank::TankFmu;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::{Arc, Mutex};

pub const OK: c_int = 0;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;

pub fn library_path() -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent().expect("target/<profile>/deps").join("libslosh_tank.so")
}

pub fn load() -> Arc<Library> {
    let path = library_path();
    // SAFETY: the library is this workspace's FMU binary; loading it runs no initialisers of note.
    Arc::new(unsafe { Library::new(&path) }.unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

pub fn guid() -> String {
    slosh::fmi::description::guid(&TankFmu::info()).unwrap()
}

/// A crafted copy of the serialised state `bytes`: what follows the first `key` up to and
/// including the next comma replaced by `with` (empty: the first element of an array removed).
pub fn crafted(bytes: &[u8], key: &str, with: &str) -> Vec<u8> {
    let text = std::str::from_utf8(bytes).expect("a serialised state is JSON text");
    let at = text.find(key).unwrap_or_else(|| panic!("{key} in the state")) + key.len();
    let end = at + text[at..].find(',').expect("a comma after the value") + 1;
    format!("{}{with}{}", &text[..at], &text[end..]).into_bytes()
}

/// One logged message: status, category, and the text after formatting.
#[derive(Clone, Debug)]
pub struct Message {
    pub status: c_int,
    pub category: String,
    pub text: String,
}

/// Receives the logger calls. The shim always calls with format "%s" and the message as the single
/// variadic argument; on x86-64 System V a variadic call passes that argument in the same register
/// as a sixth fixed argument, so a non-variadic Rust function can receive it (stable Rust cannot
/// define C-variadic functions). The format is checked.
extern "C" fn receive(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    // SAFETY: env is the Mutex given in `Callbacks::new`; the strings are valid C strings.
    unsafe {
        let log = &*(env as *const Mutex<Vec<Message>>);
        let format = CStr::from_ptr(format).to_string_lossy();
        assert_eq!(format, "%s", "the logger must be called with the format %s");
        log.lock().unwrap().push(Message {
            status,
            category: CStr::from_ptr(category).to_string_lossy().into_owned(),
            text: CStr::from_ptr(arg).to_string_lossy().into_owned(),
        });
    }
}

pub struct Callbacks {
    pub functions: Box<CallbackFunctions>,
    pub log: Box<Mutex<Vec<Message>>>,
}

impl Callbacks {
    pub fn new() -> Callbacks {
        let log = Box::new(Mutex::new(Vec::new()));
        type Fixed = extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, *const c_char);
        // SAFETY: see `receive`: same calling convention for the arguments the shim passes.
        let logger: LoggerFn = unsafe { std::mem::transmute::<Fixed, LoggerFn>(receive) };
        let functions = Box::new(CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Mutex<Vec<Message>> as *mut c_void,
        });
        Callbacks { functions, log }
    }
}

/// An instance of the FMU, freed on drop.
pub struct Instance {
    pub lib: Arc<Library>,
    pub c: *mut c_void,
    pub callbacks: Callbacks,
}

// The instance is used from one thread at a time (moved into a thread in the concurrency test).
unsafe impl Send for Instance {}

macro_rules! sym {
    ($lib:expr, $name:expr, $ty:ty) => {{
        // SAFETY: the symbol has the standard's signature.
        let s: Symbol<$ty> = unsafe { $lib.get($name) }.expect("symbol");
        *s
    }};
}

type Ptr = *mut c_void;

impl Instance {
    /// Instantiates with the given GUID; None if the FMU refuses (its log is then returned).
    pub fn try_new(lib: &Arc<Library>, guid: &str) -> Result<Instance, Vec<Message>> {
        let callbacks = Callbacks::new();
        let f = sym!(
            lib,
            b"fmi2Instantiate",
            unsafe extern "C" fn(
                *const c_char,
                c_int,
                *const c_char,
                *const c_char,
                *const CallbackFunctions,
                c_int,
                c_int,
            ) -> Ptr
        );
        let name = CString::new("tank").unwrap();
        let guid = CString::new(guid).unwrap();
        let c = unsafe { f(name.as_ptr(), 1, guid.as_ptr(), c"file:///tmp".as_ptr(), &*callbacks.functions, 0, 0) };
        if c.is_null() {
            return Err(callbacks.log.lock().unwrap().clone());
        }
        Ok(Instance { lib: lib.clone(), c, callbacks })
    }

    pub fn new(lib: &Arc<Library>) -> Instance {
        Instance::try_new(lib, &guid()).unwrap_or_else(|log| panic!("fmi2Instantiate refused: {log:?}"))
    }

    pub fn log(&self) -> Vec<Message> {
        self.callbacks.log.lock().unwrap().clone()
    }

    /// The text of the last message logged.
    pub fn last_message(&self) -> String {
        self.log().last().map(|m| m.text.clone()).unwrap_or_default()
    }

    pub fn call0(&self, name: &str) -> c_int {
        let n = CString::new(name).unwrap();
        let f = sym!(self.lib, n.as_bytes_with_nul(), unsafe extern "C" fn(Ptr) -> c_int);
        unsafe { f(self.c) }
    }

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> c_int {
        let f = sym!(
            self.lib,
            b"fmi2SetDebugLogging",
            unsafe extern "C" fn(Ptr, c_int, usize, *const *const c_char) -> c_int
        );
        let names: Vec<CString> = categories.iter().map(|c| CString::new(*c).unwrap()).collect();
        let ptrs: Vec<*const c_char> = names.iter().map(|c| c.as_ptr()).collect();
        unsafe { f(self.c, on as c_int, ptrs.len(), ptrs.as_ptr()) }
    }

    pub fn setup(&self, start: f64) -> c_int {
        let f = sym!(self.lib, b"fmi2SetupExperiment", unsafe extern "C" fn(Ptr, c_int, f64, f64, c_int, f64) -> c_int);
        unsafe { f(self.c, 0, 0.0, start, 0, 0.0) }
    }

    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> c_int {
        let f = sym!(self.lib, b"fmi2SetReal", unsafe extern "C" fn(Ptr, *const u32, usize, *const f64) -> c_int);
        unsafe { f(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn set_integer(&self, vr: &[u32], v: &[c_int]) -> c_int {
        let f = sym!(self.lib, b"fmi2SetInteger", unsafe extern "C" fn(Ptr, *const u32, usize, *const c_int) -> c_int);
        unsafe { f(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn get_real(&self, vr: &[u32]) -> (c_int, Vec<f64>) {
        let f = sym!(self.lib, b"fmi2GetReal", unsafe extern "C" fn(Ptr, *const u32, usize, *mut f64) -> c_int);
        let mut v = vec![f64::NAN; vr.len()];
        let s = unsafe { f(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }

    pub fn set_input_derivative(&self, vr: u32, d: f64) -> c_int {
        let f = sym!(
            self.lib,
            b"fmi2SetRealInputDerivatives",
            unsafe extern "C" fn(Ptr, *const u32, usize, *const c_int, *const f64) -> c_int
        );
        unsafe { f(self.c, &vr, 1, &1, &d) }
    }

    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        let f = sym!(self.lib, b"fmi2DoStep", unsafe extern "C" fn(Ptr, f64, f64, c_int) -> c_int);
        unsafe { f(self.c, t, h, 0) }
    }

    pub fn real_status(&self, kind: c_int) -> (c_int, f64) {
        let f = sym!(self.lib, b"fmi2GetRealStatus", unsafe extern "C" fn(Ptr, c_int, *mut f64) -> c_int);
        let mut v = f64::NAN;
        let s = unsafe { f(self.c, kind, &mut v) };
        (s, v)
    }

    pub fn get_state(&self, state: &mut Ptr) -> c_int {
        let f = sym!(self.lib, b"fmi2GetFMUstate", unsafe extern "C" fn(Ptr, *mut Ptr) -> c_int);
        unsafe { f(self.c, state) }
    }

    pub fn set_state(&self, state: Ptr) -> c_int {
        let f = sym!(self.lib, b"fmi2SetFMUstate", unsafe extern "C" fn(Ptr, Ptr) -> c_int);
        unsafe { f(self.c, state) }
    }

    pub fn free_state(&self, state: &mut Ptr) -> c_int {
        let f = sym!(self.lib, b"fmi2FreeFMUstate", unsafe extern "C" fn(Ptr, *mut Ptr) -> c_int);
        unsafe { f(self.c, state) }
    }

    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    pub fn serialize(&self, state: Ptr) -> Vec<u8> {
        let size = sym!(self.lib, b"fmi2SerializedFMUstateSize", unsafe extern "C" fn(Ptr, Ptr, *mut usize) -> c_int);
        let ser = sym!(self.lib, b"fmi2SerializeFMUstate", unsafe extern "C" fn(Ptr, Ptr, *mut c_char, usize) -> c_int);
        let mut n = 0;
        assert_eq!(unsafe { size(self.c, state, &mut n) }, OK);
        let mut buf = vec![0u8; n];
        assert_eq!(unsafe { ser(self.c, state, buf.as_mut_ptr() as *mut c_char, n) }, OK);
        buf
    }

    pub fn deserialize(&self, bytes: &[u8], state: &mut Ptr) -> c_int {
        let f = sym!(
            self.lib,
            b"fmi2DeSerializeFMUstate",
            unsafe extern "C" fn(Ptr, *const c_char, usize, *mut Ptr) -> c_int
        );
        unsafe { f(self.c, bytes.as_ptr() as *const c_char, bytes.len(), state) }
    }

    /// Asserts that fmi2DeSerializeFMUstate refuses `bytes` with a message containing `reason`
    /// and hands back no state.
    pub fn assert_refuses(&self, bytes: &[u8], reason: &str) {
        let mut state = std::ptr::null_mut();
        assert_eq!(self.deserialize(bytes, &mut state), ERROR);
        assert!(self.last_message().contains(reason), "{}", self.last_message());
        assert!(state.is_null());
    }

    /// Sets parameters and initialises at t = 0; panics on failure.
    pub fn initialise(&self, reals: &[(u32, f64)], integers: &[(u32, c_int)]) {
        assert_eq!(self.setup(0.0), OK);
        assert_eq!(self.call0("fmi2EnterInitializationMode"), OK);
        for &(vr, v) in reals {
            assert_eq!(self.set_real(&[vr], &[v]), OK, "{:?}", self.log());
        }
        for &(vr, v) in integers {
            assert_eq!(self.set_integer(&[vr], &[v]), OK, "{:?}", self.log());
        }
        assert_eq!(self.call0("fmi2ExitInitializationMode"), OK, "{:?}", self.log());
    }

    /// Every output, in channel order.
    pub fn outputs(&self) -> Vec<f64> {
        let n = slosh::Outputs::channels(slosh::fmi::tank::MAX_PROBES).len() as u32;
        let vrs: Vec<u32> = (0..n).map(|k| slosh::fmi::tank::vr::OUTPUTS + k).collect();
        let (s, v) = self.get_real(&vrs);
        assert_eq!(s, OK, "{:?}", self.log());
        v
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        let f = sym!(self.lib, b"fmi2FreeInstance", unsafe extern "C" fn(Ptr));
        unsafe { f(self.c) }
    }
}
