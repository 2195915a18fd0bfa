//! `slosh fmu`: build the FMU crates and package them as .fmu files (see slosh::fmi::package).

use super::Failure;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct FmuArgs {
    /// Folder for the .fmu files
    #[arg(long, default_value = "fmu")]
    out: PathBuf,
    /// Build the shared libraries without optimisation, with debug data, for this machine's glibc
    /// (faster to build, slower to run)
    #[arg(long)]
    debug: bool,
}

pub fn fmu(args: &FmuArgs) -> Result<(), Failure> {
    use slosh::fmi::package::{Build, GLIBC, build_support_fmu, build_tank_fmu};
    let build = if args.debug { Build::Debug } else { Build::Package };
    for package in [build_tank_fmu, build_support_fmu] {
        let (fmu, library) = package(&args.out, build)?;
        println!("{}", fmu.display());
        if build == Build::Package && library.glibc.is_none() {
            eprintln!(
                "note: {} needs this machine's glibc or newer: with cargo-zigbuild and the zig compiler \
                 (pip install cargo-zigbuild ziglang, as tests/python/requirements.txt does) it is linked \
                 against glibc {GLIBC} and loads on older Linux systems too",
                fmu.display()
            );
        }
    }
    Ok(())
}
