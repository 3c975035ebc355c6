//! The JSON of a report, written step by step: the same text as `serde_json::to_string_pretty`
//! of the whole report, without holding every step.

use super::schema::{Report, StepReport};

/// Pretty JSON of `v` (it cannot fail for the report's plain records).
fn pretty<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string_pretty(v).unwrap_or_else(|e| unreachable!("report records serialize: {e}"))
}

/// Streams a report as pretty JSON: [`Self::begin`], one [`Self::step`] per step, then
/// [`Self::finish`].
#[derive(Debug, Default)]
pub struct JsonStream {
    steps: usize,
}

/// The marker between the fields before and after the steps.
const STEPS: &str = "\"steps\": []";

impl JsonStream {
    /// The text up to the opening of the steps array (`head` carries the header fields).
    pub fn begin(&mut self, head: &Report) -> String {
        let text = pretty(head);
        let at = text.find(STEPS).unwrap_or_else(|| unreachable!("a report has steps"));
        format!("{}\"steps\": [", &text[..at])
    }

    /// One step, indented as an element of the steps array.
    pub fn step(&mut self, st: &StepReport) -> String {
        let body: Vec<String> = pretty(st).lines().map(|l| format!("    {l}")).collect();
        let sep = if self.steps == 0 { "\n" } else { ",\n" };
        self.steps += 1;
        format!("{sep}{}", body.join("\n"))
    }

    /// The end of the steps array and the fields after it (`tail` carries them).
    pub fn finish(&mut self, tail: &Report) -> String {
        let text = pretty(tail);
        let at = text.find(STEPS).unwrap_or_else(|| unreachable!("a report has steps")) + STEPS.len();
        let close = if self.steps == 0 { "]" } else { "\n  ]" };
        format!("{close}{}\n", &text[at..])
    }
}
