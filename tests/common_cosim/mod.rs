//! Shared by the co-simulation tests: the packaged FMUs (built once per test binary into
//! target/cosim-tests/), system files written on the fly, and reading results CSVs.

#![allow(dead_code)] // each test file uses its own part of the helper

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub struct Fmus {
    pub tank: PathBuf,
    pub support: PathBuf,
}

/// Builds both FMU binaries once (cargo is quick when they are up to date) and lays them out as
/// unpacked FMU folders (`modelDescription.xml`, `binaries/linux64/<id>.so`): zipping and unzipping
/// 10 MB debug binaries with a debug-built deflate would dominate the tests' time. The archive path is
/// covered by the archive tests and the Python tests, which use the packaged `.fmu`.
pub fn fmus() -> &'static Fmus {
    static FMUS: OnceLock<Fmus> = OnceLock::new();
    FMUS.get_or_init(|| {
        // One folder per test binary (binaries run one after the other, never over a loaded copy).
        let exe = std::env::current_exe().expect("test executable path");
        let binary = exe.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/cosim-tests").join(binary);
        Fmus {
            tank: unpacked::<slosh::fmi::tank::TankFmu>("slosh_tank", &out),
            support: unpacked::<slosh::support::fmu::SupportFmu>("slosh_support", &out),
        }
    })
}

fn unpacked<M: slosh::fmi::FmuModel>(package: &str, out: &Path) -> PathBuf {
    let so = slosh::fmi::package::build_cdylib(package, slosh::fmi::package::Build::Debug)
        .expect("build the FMU binary")
        .path;
    let info = M::info();
    let root = out.join(info.identifier);
    let binaries = root.join("binaries/linux64");
    std::fs::create_dir_all(&binaries).unwrap();
    std::fs::write(root.join("modelDescription.xml"), slosh::fmi::description::model_description_xml(&info).unwrap())
        .unwrap();
    std::fs::copy(&so, binaries.join(format!("{}.so", info.identifier))).unwrap();
    root
}

/// A scratch folder for one test.
pub fn scratch(name: &str) -> slosh::cosim::archive::ScratchDir {
    slosh::cosim::archive::ScratchDir::new(name).unwrap()
}

/// Writes `body` as `system.toml` in `dir`, with `{tank}` and `{support}` replaced by the FMU paths.
pub fn system_file(dir: &Path, body: &str) -> PathBuf {
    let f = fmus();
    let text =
        body.replace("{tank}", &f.tank.display().to_string()).replace("{support}", &f.support.display().to_string());
    let path = dir.join("system.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A results CSV as (column names, rows): the header's names in quotes (`"time","u"`), as the master
/// writes them by default, or with units (`time [s],u [m]`), which are dropped.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let names =
        lines.next().unwrap().split(',').map(|h| h.split(" [").next().unwrap().trim_matches('"').to_string()).collect();
    // A partial file's last line says so: `# partial: …`.
    let rows =
        lines.filter(|l| !l.starts_with('#')).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (names, rows)
}

/// The column `name` of a results CSV (a partial one too).
pub fn column(path: &Path, name: &str) -> Vec<f64> {
    let (names, rows) = read_csv(path);
    let k = names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name} in {names:?}"));
    rows.iter().map(|r| r[k]).collect()
}
