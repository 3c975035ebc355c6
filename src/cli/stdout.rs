//! Standard output that ends quietly when the reader goes away (`cannula solve … | head`).

use std::io::Write;

/// Writes `text` to standard output. A closed pipe ends the program quietly with status 0 (the
/// reader has what it wanted); other errors are returned.
pub fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(anyhow::anyhow!("standard output: {e}")),
    }
}
