//! Messages to the master through its logger callback, filtered by the categories of
//! `fmi2SetDebugLogging`.
//!
//! The callback is C-variadic; it is always called with the format `"%s"` and the message as the one
//! argument, so that a `%` in a message can never be read as a conversion.

use super::description::{LOG_ALL, LOG_CATEGORIES, LOG_STATUS_DISCARD, LOG_STATUS_ERROR, LOG_STATUS_WARNING};
use std::ffi::{CString, c_char, c_int, c_void};

/// `fmi2Status` values.
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;

/// `fmi2CallbackLogger`.
pub type LoggerFn = unsafe extern "C" fn(
    env: *mut c_void,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
    ...
);

/// `fmi2CallbackFunctions`, as laid out by the standard's header (the memory functions are not used:
/// the model description declares `canNotUseMemoryManagementFunctions`).
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

/// The master's logger for one instance, with its debug-logging settings.
pub struct Logger {
    callback: Option<LoggerFn>,
    env: *mut c_void,
    instance: CString,
    /// Debug logging switched on (`loggingOn`).
    on: bool,
    /// `logAll` selected (or no category named), the one category that filters anything: warnings
    /// and failures always pass.
    information: bool,
}

/// A NUL-free C string (interior NULs become spaces).
pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Logger {
    pub fn new(callback: Option<LoggerFn>, env: *mut c_void, instance: &str, on: bool) -> Logger {
        Logger { callback, env, instance: c_string(instance), on, information: true }
    }

    /// `fmi2SetDebugLogging`: with `on` and no categories every category is selected, otherwise
    /// exactly those named. An unknown name is refused (and nothing changes).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        if let Some(c) = categories.iter().find(|c| !LOG_CATEGORIES.iter().any(|(name, _)| name == c)) {
            let names: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
            return Err(format!("unknown log category {c:?}; the categories are {}", names.join(", ")));
        }
        self.on = on;
        self.information = categories.is_empty() || categories.iter().any(|c| c == LOG_ALL);
        Ok(())
    }

    /// Whether a message of this status is passed on: warnings and failures always, so that a call
    /// that returns fmi2Warning or worse always says why (FMI 2.0 §2.1.3 expects the message shown);
    /// information only with debug logging on and `logAll` selected.
    fn passes(&self, status: Status) -> bool {
        status >= WARNING || (self.on && self.information)
    }

    /// The category of a message of this status.
    fn category(status: Status) -> &'static str {
        match status {
            OK => LOG_ALL,
            WARNING => LOG_STATUS_WARNING,
            DISCARD => LOG_STATUS_DISCARD,
            _ => LOG_STATUS_ERROR,
        }
    }

    /// Information (fmi2OK, logAll), formatted only if it is passed on: a step logs one line when
    /// asked to and costs nothing when not.
    pub fn info(&self, message: impl FnOnce() -> String) {
        if self.callback.is_some() && self.passes(OK) {
            self.log(OK, &message());
        }
    }

    pub fn log(&self, status: Status, message: &str) {
        let Some(callback) = self.callback else { return };
        if !self.passes(status) {
            return;
        }
        let category = c_string(Self::category(status));
        let message = c_string(message);
        // SAFETY: the master gave this callback for this instance; every pointer is a valid C string
        // that outlives the call, and "%s" consumes exactly the one string argument passed.
        unsafe {
            callback(self.env, self.instance.as_ptr(), status, category.as_ptr(), c"%s".as_ptr(), message.as_ptr());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categories_select_what_passes() {
        let mut l = Logger::new(None, std::ptr::null_mut(), "i", false);
        assert!(l.passes(ERROR) && l.passes(DISCARD) && l.passes(WARNING) && !l.passes(OK));
        l.set_debug_logging(true, &[]).unwrap();
        assert!(l.passes(WARNING) && l.passes(OK));
        l.set_debug_logging(true, &["logStatusWarning".into()]).unwrap();
        assert!(l.passes(WARNING) && !l.passes(OK) && l.passes(ERROR));
        let e = l.set_debug_logging(true, &["logEverything".into()]).unwrap_err();
        assert!(e.contains("logEverything") && e.contains("logAll"), "{e}");
        assert!(l.passes(WARNING) && !l.passes(OK), "a refused call changes nothing");
        l.set_debug_logging(false, &[]).unwrap();
        assert!(l.passes(WARNING) && !l.passes(OK), "a warning is reported with debug logging off");
    }

    /// Every status has its own declared category, as FMI 2.0 names them.
    #[test]
    fn the_category_follows_the_status() {
        let categories: Vec<&str> = [ERROR, DISCARD, WARNING, OK].into_iter().map(Logger::category).collect();
        assert_eq!(categories, ["logStatusError", "logStatusDiscard", "logStatusWarning", "logAll"]);
        assert!(categories.iter().all(|c| LOG_CATEGORIES.iter().any(|(name, _)| name == c)));
        let mut l = Logger::new(None, std::ptr::null_mut(), "i", false);
        l.set_debug_logging(true, &["logStatusDiscard".into()]).unwrap();
        assert!(l.passes(DISCARD) && !l.passes(OK));
    }
}
