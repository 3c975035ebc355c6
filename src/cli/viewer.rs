//! A live viewer as an output: the `--connect` address checked as a Rerun proxy URL when the
//! flags are parsed (a malformed one is a usage error), and a viewer that must answer before
//! any work starts, so that a run with no viewer listening ends at once instead of streaming
//! into a client that retries for ever.

use anyhow::{bail, Result};
use rerun::external::re_uri::RedapUri;
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// How long a viewer has to accept the connection.
pub const ANSWER_WITHIN: Duration = Duration::from_secs(3);

/// clap's parser of `--connect`: a `rerun+http://HOST:PORT/proxy` address.
pub fn parse_url(text: &str) -> Result<String, String> {
    match text.parse::<RedapUri>() {
        Ok(RedapUri::Proxy(_)) => Ok(text.to_string()),
        Ok(_) => Err(format!("{text:?} is not a viewer's proxy address (expected rerun+http://HOST:PORT/proxy)")),
        Err(e) => Err(format!("{text:?}: {e} (expected rerun+http://HOST:PORT/proxy)")),
    }
}

/// Checks that something accepts connections at the viewer address `url` within
/// [`ANSWER_WITHIN`]; the error says what to do.
pub fn check_listening(url: &str) -> Result<()> {
    let Ok(RedapUri::Proxy(p)) = url.parse::<RedapUri>() else {
        bail!("--connect {url}: not a viewer's proxy address (expected rerun+http://HOST:PORT/proxy)");
    };
    let host = p.origin.host.to_string();
    let host = host.trim_start_matches('[').trim_end_matches(']');
    let hint =
        "start a viewer there (`rerun --port PORT`), or use --spawn to start one, or -o FILE.rrd to write a file";
    let addrs: Vec<_> = match (host, p.origin.port).to_socket_addrs() {
        Ok(a) => a.collect(),
        Err(e) => bail!("--connect {url}: cannot resolve {host}: {e}"),
    };
    let mut last = None;
    for a in &addrs {
        match TcpStream::connect_timeout(a, ANSWER_WITHIN) {
            Ok(_) => return Ok(()),
            Err(e) => last = Some(e),
        }
    }
    let why = last.map_or("no address".to_string(), |e| e.to_string());
    bail!("--connect {url}: no Rerun viewer answers there ({why}); {hint}")
}
