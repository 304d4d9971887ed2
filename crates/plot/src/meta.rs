//! The metadata block of a report: which inputs, which crashkit (version, git hash when it
//! was known at build time), when, and with which command line. Every HTML and Markdown
//! report of crashkit writes it with [`RunInfo::html`] or [`RunInfo::markdown`], so that a
//! page read months later still says where its numbers came from.

use serde::{Deserialize, Serialize};

/// Heading of the block (reports and tests look for it).
pub const HEADING: &str = "Metadata";

/// Where a report came from.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RunInfo {
    /// Version of crashkit that wrote the report (`CARGO_PKG_VERSION`).
    pub version: String,
    /// Git commit crashkit was built from, if known at build time.
    #[serde(default)]
    pub git_hash: Option<String>,
    /// UTC date and time the report was written (ISO 8601).
    pub date_utc: String,
    /// The command line that wrote it.
    pub command_line: String,
    /// Inputs and settings: (name, value), e.g. ("results folder", "out/d3").
    #[serde(default)]
    pub inputs: Vec<(String, String)>,
}

impl RunInfo {
    /// Adds an input or setting row.
    pub fn input(mut self, name: impl Into<String>, value: impl Into<String>) -> Self {
        self.inputs.push((name.into(), value.into()));
        self
    }

    /// All rows of the block: the inputs first, then version, git hash, date, command line.
    pub fn rows(&self) -> Vec<(String, String)> {
        let mut rows = self.inputs.clone();
        rows.push(("crashkit version".into(), self.version.clone()));
        rows.push(("git commit".into(), self.git_hash.clone().unwrap_or_else(|| "unknown".into())));
        rows.push(("report date (UTC)".into(), self.date_utc.clone()));
        rows.push(("command line".into(), self.command_line.clone()));
        rows
    }

    /// The block as an HTML section (`<h2>Metadata</h2>` and a two-column table).
    pub fn html(&self) -> String {
        let mut s = format!("<h2>{HEADING}</h2><table class=\"meta\"><tbody>");
        for (k, v) in self.rows() {
            // left-aligned whatever the page's table style (reports right-align numbers)
            s.push_str(&format!(
                "<tr><th style=\"text-align:left\">{}</th><td style=\"text-align:left\">{}</td></tr>",
                esc(&k),
                esc(&v)
            ));
        }
        s.push_str("</tbody></table>\n");
        s
    }

    /// The block as a Markdown section (`## Metadata` and a two-column table).
    pub fn markdown(&self) -> String {
        let mut s = format!("\n## {HEADING}\n\n| item | value |\n|---|---|\n");
        for (k, v) in self.rows() {
            s.push_str(&format!("| {} | {} |\n", md_cell(&k), md_cell(&v)));
        }
        s.push('\n');
        s
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A table cell's text with the characters that would break a Markdown row escaped.
fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace(['\n', '\r'], " ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> RunInfo {
        RunInfo {
            version: "0.1.0".into(),
            git_hash: None,
            date_utc: "2026-12-18T17:00:00Z".into(),
            command_line: "crashkit report a|b --out <x>.html".into(),
            inputs: Vec::new(),
        }
        .input("results folder", "out/demo1")
    }

    #[test]
    fn html_block_names_inputs_version_date_and_command() {
        let h = info().html();
        assert!(h.starts_with("<h2>Metadata</h2>"), "{h}");
        for part in
            ["results folder", "out/demo1", "0.1.0", "unknown", "2026-12-18T17:00:00Z", "&lt;x&gt;.html"]
        {
            assert!(h.contains(part), "{part} missing in {h}");
        }
    }

    #[test]
    fn markdown_block_escapes_pipes() {
        let m = info().markdown();
        assert!(m.contains("## Metadata"), "{m}");
        assert!(m.contains("| command line | crashkit report a\\|b --out <x>.html |"), "{m}");
        let with_hash = RunInfo { git_hash: Some("abc123".into()), ..info() };
        assert!(with_hash.markdown().contains("| git commit | abc123 |"));
    }
}
