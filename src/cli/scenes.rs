//! `cannula scenes`: the embedded scenes, one line each.

use crate::scene;
use anyhow::Result;

/// Lists the embedded scenes with their descriptions.
pub fn exec() -> Result<()> {
    let mut text = String::new();
    for (name, body) in scene::EMBEDDED {
        let desc = scene::parse(body).map(|s| s.description).unwrap_or_else(|e| format!("(invalid: {e})"));
        text.push_str(&format!("{name:16} {desc}{}\n", if *name == scene::DEFAULT { "  [default]" } else { "" }));
    }
    super::stdout::emit(&text)
}
