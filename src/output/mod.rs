//! Where results go: CSV tables, SVG plots, VTK particle snapshots for ParaView, and the progress
//! of long runs (a bar on a terminal, lines elsewhere). Every file is written whole ([`atomic`]):
//! its name holds the old file or the new one, never a part. Shared by `slosh run`, the
//! co-simulation master and sweeps.

pub mod atomic;
pub mod csv;
pub mod distinct;
pub mod file_name;
pub mod plot;
pub mod progress;
pub mod vtk;

use std::path::{Path, PathBuf};

/// A result file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    /// The file (or directory) being written.
    pub path: PathBuf,
    pub source: std::io::Error,
}

impl WriteError {
    /// Whether the file was a pipe whose reader closed it (`--out /dev/stdout | head`): the reader
    /// has what it asked for, and a command line ends quietly.
    pub fn is_closed_pipe(&self) -> bool {
        self.source.kind() == std::io::ErrorKind::BrokenPipe
    }

    pub(crate) fn at(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
        move |source| WriteError { path: path.to_path_buf(), source }
    }
}

/// Checks that `text` is well-formed XML as far as the writers here need: every element closed in
/// order, attribute quotes paired, `&` only in the five predefined entities.
#[cfg(test)]
pub(crate) fn assert_well_formed_xml(text: &str) {
    let mut open: Vec<&str> = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        let (content, tail) = rest.split_at(start);
        assert!(!content.contains('>'), "stray '>' in text {content:?}");
        for (i, _) in content.match_indices('&') {
            let entity = &content[i..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"].iter().any(|e| entity.starts_with(e)),
                "bare '&' in {content:?}"
            );
        }
        let end = tail.find('>').expect("unclosed tag");
        let tag = &tail[1..end];
        assert_eq!(tag.matches('"').count() % 2, 0, "unpaired quote in <{tag}>");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(open.pop(), Some(name.trim()), "closing </{name}> out of order");
        } else if !tag.starts_with('?') && !tag.starts_with('!') && !tag.ends_with('/') {
            open.push(tag.split_whitespace().next().expect("empty tag"));
        }
        rest = &tail[end + 1..];
    }
    assert!(open.is_empty(), "unclosed elements {open:?}");
}
