//! Packaging: build a model's `cdylib` with cargo and zip it with its generated description into a
//! `.fmu` (`modelDescription.xml`, `binaries/linux64/<id>.so`, `documentation/index.html`).

use super::description::{documentation_html, model_description_xml};
use super::model::FmuModel;
use super::tank::TankFmu;
use crate::Error;
use crate::support::fmu::SupportFmu;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// How an FMU's shared library is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Build {
    /// Unoptimised, with debug data, for this machine (quick to build: tests).
    Debug,
    /// Optimised without debug data (cargo profile `fmu`), and, when `cargo-zigbuild` is found, linked
    /// against glibc 2.17 so that the FMU loads on every Linux of the last decade (RHEL 7 and newer).
    Package,
}

/// The glibc a packaged binary is linked against when `cargo-zigbuild` is found.
pub const GLIBC: &str = "2.17";

/// A built shared library and what it needs to load.
#[derive(Debug)]
pub struct Library {
    pub path: PathBuf,
    /// `Some(GLIBC)` when built with cargo-zigbuild; `None` when it needs this machine's glibc.
    pub glibc: Option<&'static str>,
}

/// Builds `fmu/tank` and writes `<out_dir>/slosh_tank.fmu`; returns its path and binary.
pub fn build_tank_fmu(out_dir: &Path, build: Build) -> Result<(PathBuf, Library), Error> {
    let library = build_cdylib("slosh_tank", build)?;
    Ok((write_fmu::<TankFmu>(&library.path, out_dir)?, library))
}

/// Builds `fmu/support` and writes `<out_dir>/slosh_support.fmu`; returns its path and binary.
pub fn build_support_fmu(out_dir: &Path, build: Build) -> Result<(PathBuf, Library), Error> {
    let library = build_cdylib("slosh_support", build)?;
    Ok((write_fmu::<SupportFmu>(&library.path, out_dir)?, library))
}

/// `cargo-zigbuild` on the PATH, else in this source tree's `.venv/bin` (where `tests/python/requirements.txt`
/// puts it with the zig compiler): the folder to put first on the child's PATH, empty for the PATH itself.
fn zigbuild() -> Option<PathBuf> {
    let on_path = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).any(|dir| dir.join("cargo-zigbuild").is_file()))
        .unwrap_or(false);
    if on_path {
        return Some(PathBuf::new());
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin");
    venv.join("cargo-zigbuild").is_file().then_some(venv)
}

/// Runs `cargo build -p <package>` in this source tree and returns the shared library it produced.
pub fn build_cdylib(package: &str, build: Build) -> Result<Library, Error> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(env!("CARGO_MANIFEST_DIR")).stdout(Stdio::piped());
    let zig = if build == Build::Package { zigbuild() } else { None };
    match &zig {
        Some(dir) => {
            if !dir.as_os_str().is_empty() {
                let path = std::env::var_os("PATH").unwrap_or_default();
                let joined = std::env::join_paths(std::iter::once(dir.clone()).chain(std::env::split_paths(&path)))
                    .map_err(|e| Error::Io(format!("PATH with {}: {e}", dir.display())))?;
                cmd.env("PATH", joined);
            }
            cmd.args(["zigbuild", "--target", &format!("x86_64-unknown-linux-gnu.{GLIBC}")]);
        }
        None => {
            cmd.arg("build");
        }
    }
    cmd.args(["-p", package, "--message-format=json-render-diagnostics"]);
    if build == Build::Package {
        cmd.args(["--profile", "fmu"]);
    }
    let mut child = cmd.spawn().map_err(|e| {
        Error::Io(format!("cannot run {} (needed to build the FMU binary): {e}", cargo.to_string_lossy()))
    })?;
    let mut library = None;
    if let Some(stdout) = child.stdout.take() {
        for line in BufReader::new(stdout).lines() {
            let line = line.map_err(|e| Error::Io(format!("reading cargo's output: {e}")))?;
            let Ok(msg) = serde_json::from_str::<serde_json::Value>(&line) else { continue };
            if msg["reason"] == "compiler-artifact" && msg["target"]["name"] == package {
                let files = msg["filenames"].as_array().into_iter().flatten().filter_map(|f| f.as_str());
                library = files.filter(|f| f.ends_with(".so")).map(PathBuf::from).next_back().or(library);
            }
        }
    }
    let status = child.wait().map_err(|e| Error::Io(format!("waiting for cargo: {e}")))?;
    let how = if zig.is_some() { "cargo zigbuild" } else { "cargo build" };
    if !status.success() {
        return Err(Error::Invalid(format!("{how} -p {package} failed ({status})")));
    }
    let path = library.ok_or_else(|| Error::Invalid(format!("{how} -p {package} produced no shared library (.so)")))?;
    Ok(Library { path, glibc: zig.map(|_| GLIBC) })
}

/// Zips `binary` with the generated description and documentation into `<out_dir>/<id>.fmu`.
pub fn write_fmu<M: FmuModel>(binary: &Path, out_dir: &Path) -> Result<PathBuf, Error> {
    let info = M::info();
    let invalid = |e: super::description::UnknownUnit| Error::Invalid(e.to_string());
    let xml = model_description_xml(&info).map_err(invalid)?;
    let html = documentation_html(&info).map_err(invalid)?;
    let so = std::fs::read(binary).map_err(|e| Error::Io(format!("{}: {e}", binary.display())))?;
    std::fs::create_dir_all(out_dir).map_err(|e| Error::Io(format!("{}: {e}", out_dir.display())))?;
    let path = out_dir.join(format!("{}.fmu", info.identifier));
    let io = |e: &dyn std::fmt::Display| Error::Io(format!("{}: {e}", path.display()));
    let file = std::fs::File::create(&path).map_err(|e| io(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries = [
        ("modelDescription.xml".to_string(), xml.as_bytes()),
        (format!("binaries/linux64/{}.so", info.identifier), so.as_slice()),
        ("documentation/index.html".to_string(), html.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name, options).map_err(|e| io(&e))?;
        zip.write_all(bytes).map_err(|e| io(&e))?;
    }
    zip.finish().map_err(|e| io(&e))?;
    Ok(path)
}
