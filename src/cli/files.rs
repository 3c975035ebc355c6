//! Files at the edge of the program. Inputs are read only if they are regular files no larger
//! than a limit (no devices, FIFOs or unbounded reads). Outputs are written to a temporary file
//! beside the target and renamed into place only on success; a non-regular target is never
//! replaced; the temporary file is removed on every error path and on SIGINT / SIGTERM.

use anyhow::{bail, Context, Result};
use std::io::Read;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Default largest input file [MiB] (`--max-file-mib` raises it).
pub const DEFAULT_MAX_FILE_MIB: u64 = 64;

/// Exit status after SIGINT or SIGTERM.
pub const EXIT_INTERRUPTED: i32 = 130;

/// Temporary outputs to remove if the process is interrupted.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the SIGINT / SIGTERM handler that removes pending temporary outputs and exits with
/// [`EXIT_INTERRUPTED`].
pub fn install_interrupt_cleanup() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(pending) = PENDING.lock() {
            for p in pending.iter() {
                let _ = std::fs::remove_file(p);
            }
        }
        eprintln!("interrupted: no output written");
        std::process::exit(EXIT_INTERRUPTED);
    });
}

/// The text of `path`, a regular file of at most `max_mib` MiB; `what` names it in errors.
pub fn read_text(path: &Path, what: &str, max_mib: u64) -> Result<String> {
    let shown = path.display();
    let meta = std::fs::metadata(path).with_context(|| format!("{shown}: cannot read the {what}"))?;
    if !meta.is_file() {
        bail!("{shown}: the {what} is not a regular file");
    }
    let max = max_mib.saturating_mul(1 << 20);
    let too_big = |len: u64| {
        anyhow::anyhow!(
            "{shown}: the {what} is {:.1} MiB, more than the limit of {max_mib} MiB (raise it with --max-file-mib)",
            len as f64 / (1u64 << 20) as f64
        )
    };
    if meta.len() > max {
        return Err(too_big(meta.len()));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(max.saturating_add(1)).read_to_end(&mut bytes))
        .with_context(|| format!("{shown}: cannot read the {what}"))?;
    if bytes.len() as u64 > max {
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes)
        .map_err(|e| anyhow::anyhow!("{shown}: the {what} is not UTF-8 text (byte {})", e.utf8_error().valid_up_to()))
}

/// An output file being written: a temporary file beside `target`, renamed onto it by
/// [`Output::commit`], removed if dropped before.
pub struct Output {
    target: PathBuf,
    tmp: PathBuf,
}

impl Output {
    /// Checks that `target` can be written (its directory exists; it is not a directory or
    /// another non-regular file, which would be replaced) and reserves the temporary name.
    pub fn new(target: &Path) -> Result<Output> {
        let shown = target.display();
        let name = target.file_name().with_context(|| format!("{shown}: not a file name"))?;
        let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            bail!("{shown}: the output directory {} does not exist", dir.display());
        }
        match std::fs::metadata(target) {
            Ok(m) if m.is_dir() => bail!("{shown}: is a directory; name a file"),
            Ok(m) if !m.is_file() => {
                bail!("{shown}: is not a regular file (a device, FIFO or socket); refusing to replace it")
            }
            _ => {}
        }
        let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
        if let Ok(mut p) = PENDING.lock() {
            p.push(tmp.clone());
        }
        Ok(Output { target: target.to_path_buf(), tmp })
    }

    /// The temporary file to write.
    pub fn tmp(&self) -> &Path {
        &self.tmp
    }

    /// The requested output.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes `text` to the temporary file and commits it.
    pub fn write_all(self, text: &str) -> Result<()> {
        std::fs::write(&self.tmp, text).map_err(|e| self.explain(e))?;
        self.commit()
    }

    /// Moves the temporary file into place.
    pub fn commit(self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.target).map_err(|e| self.explain(e))?;
        Ok(())
    }

    /// An I/O error on this output, said in terms of the requested file.
    pub fn explain(&self, e: std::io::Error) -> anyhow::Error {
        let why = match e.kind() {
            std::io::ErrorKind::StorageFull => "no space left on device".to_string(),
            std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
            _ => e.to_string(),
        };
        anyhow::anyhow!("{}: cannot write: {why}", self.target.display())
    }

    /// Whether the output's directory still takes a small write.
    pub fn writable(&self) -> bool {
        self.probe().is_ok()
    }

    /// Writes and removes a 64 KiB probe file beside the output.
    fn probe(&self) -> std::io::Result<()> {
        let probe = self.tmp.with_extension("probe");
        let result = std::fs::File::create(&probe).and_then(|mut f| {
            use std::io::Write;
            f.write_all(&[0u8; 1 << 16])?;
            f.sync_all()
        });
        let _ = std::fs::remove_file(&probe);
        result
    }

    /// Why writing into the output's directory fails, found by writing a probe file (used when
    /// a library reports only that its writer stopped).
    pub fn diagnose(&self) -> anyhow::Error {
        match self.probe() {
            Err(e) => self.explain(e),
            Ok(()) => anyhow::anyhow!("{}: cannot write the recording", self.target.display()),
        }
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.tmp);
        if let Ok(mut p) = PENDING.lock() {
            p.retain(|x| x != &self.tmp);
        }
    }
}

/// What a path names, compared as files: an existing file by its device and inode (after
/// symlinks: a link to a file, a hard link and a `./` spelling are that file); a file not yet
/// there by its directory's device and inode and its name.
#[derive(Debug, Clone, PartialEq, Eq)]
enum FileId {
    Existing(u64, u64),
    New(u64, u64, std::ffi::OsString),
}

impl FileId {
    fn of(path: &Path) -> Option<FileId> {
        if let Ok(m) = std::fs::metadata(path) {
            return Some(FileId::Existing(m.dev(), m.ino()));
        }
        let name = path.file_name()?.to_os_string();
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let d = std::fs::metadata(dir).ok()?;
        Some(FileId::New(d.dev(), d.ino(), name))
    }
}

/// A file a command reads or writes, with the words that name it in messages (`"the scene
/// file"`, `"--output"`).
pub struct Named<'a> {
    /// How the file is called in messages.
    pub what: &'a str,
    /// Its path as given.
    pub path: &'a Path,
}

/// Refuses, before any work, an output that is one of the run's inputs or another of its
/// outputs (compared as files: device and inode): the message names both.
pub fn distinct(inputs: &[Named], outputs: &[Named]) -> Result<()> {
    let ins: Vec<_> = inputs.iter().map(|n| (n, FileId::of(n.path))).collect();
    let mut seen: Vec<(&Named, FileId)> = Vec::new();
    for out in outputs {
        let Some(id) = FileId::of(out.path) else { continue };
        if let Some((input, _)) = ins.iter().find(|(_, i)| i.as_ref() == Some(&id)) {
            bail!(
                "{}: {} is {} {} (the same file); refusing to replace an input: choose another path",
                out.path.display(),
                out.what,
                input.what,
                input.path.display()
            );
        }
        if let Some((other, _)) = seen.iter().find(|(_, o)| *o == id) {
            bail!(
                "{}: {} and {} ({}) name the same file; give each output its own path",
                out.path.display(),
                other.what,
                out.what,
                other.path.display()
            );
        }
        seen.push((out, id));
    }
    Ok(())
}
