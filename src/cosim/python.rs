//! The Python runtime an FMU may need from its host. A pythonfmu FMU (`needsExecutionTool = true`)
//! runs its model in the process's Python: its binary uses libpython's symbols without linking
//! libpython, as a Python process provides them (fmpy runs it as is). `slosh cosim` provides them
//! too: when a binary fails to load for a Python symbol (`undefined symbol: _Py_NoneStruct`), the
//! shared libpython of the interpreter `$SLOSH_PYTHON` (by default `python3` on the PATH) is loaded
//! into the process, globally, once, and the binary loaded again. The model's own imports are then
//! that interpreter's.

use std::process::Command;
use std::sync::OnceLock;

/// The variable that names the interpreter whose libpython is loaded.
pub const INTERPRETER_VARIABLE: &str = "SLOSH_PYTHON";

/// Asks the interpreter where its shared library is.
const WHERE: &str = "import os, sysconfig; v = sysconfig.get_config_var; \
                     print(os.path.join(v('LIBDIR') or '', v('INSTSONAME') or v('LDLIBRARY') or ''))";

/// Whether a binary failed to load for want of a Python symbol (the text of the loader's error).
pub fn is_missing(load_error: &str) -> bool {
    load_error.split("undefined symbol: ").nth(1).is_some_and(|s| s.starts_with("Py") || s.starts_with("_Py"))
}

/// Loads the interpreter's libpython into the process with its symbols global (once; later calls
/// give the first one's outcome). The error says what went wrong and what to do.
pub fn provide() -> Result<(), String> {
    static LOADED: OnceLock<Result<(), String>> = OnceLock::new();
    LOADED.get_or_init(load).clone()
}

fn load() -> Result<(), String> {
    let interpreter = std::env::var(INTERPRETER_VARIABLE).unwrap_or_else(|_| "python3".into());
    let fix = format!(
        "set {INTERPRETER_VARIABLE} to a Python 3 interpreter with a shared libpython (Debian and Ubuntu: the \
         libpython3.X package; pyenv: PYTHON_CONFIGURE_OPTS=--enable-shared), or start slosh with \
         LD_PRELOAD=/path/to/libpython3.X.so"
    );
    let need = "the FMU runs Python code in its host (pythonfmu, needsExecutionTool = true) and needs libpython";
    let output = Command::new(&interpreter)
        .args(["-c", WHERE])
        .output()
        .map_err(|e| format!("{need}, but {interpreter} could not be run to find it ({e}): {fix}"))?;
    let path = String::from_utf8_lossy(&output.stdout).trim().to_string();
    if !output.status.success() || !std::path::Path::new(&path).is_file() {
        return Err(format!("{need}, but {interpreter} has no shared one (it points to `{path}`): {fix}"));
    }
    use libloading::os::unix::{Library, RTLD_GLOBAL, RTLD_NOW};
    // SAFETY: loading libpython runs its initialisers, which only set up the library; it stays loaded
    // for the process's life, since the FMUs' binaries bind to its symbols.
    let library = unsafe { Library::open(Some(&path), RTLD_NOW | RTLD_GLOBAL) }
        .map_err(|e| format!("{need}, but {path} (from {interpreter}) does not load ({e}): {fix}"))?;
    std::mem::forget(library);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_python_symbol_is_recognised() {
        let e = "/tmp/x/binaries/linux64/Model.so: undefined symbol: _Py_NoneStruct";
        assert!(is_missing(e) && is_missing("m.so: undefined symbol: PyUnicode_AsUTF8"));
        assert!(!is_missing("m.so: undefined symbol: cblas_dgemm") && !is_missing("m.so: cannot open shared object"));
    }
}
