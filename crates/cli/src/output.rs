//! Printing results: one JSON object on stdout with `--json`, an aligned table otherwise.
//!
//! Every line goes through [`write_stdout`] (the `outln!` / `out!` macros of `main.rs`):
//! a stdout that cannot be written (a full disk, `>/dev/full`) ends the command with exit
//! code 1 and a message instead of a panic. Messages on stderr (`errln!`) never fail: a
//! full stderr keeps the exit code the command had.

use crate::error::{CliError, CliResult};
use serde::Serialize;
use std::io::Write;

/// Exit code when stdout cannot be written.
const EXIT_STDOUT: i32 = 1;

/// Writes to stdout; on failure reports on stderr (if it can) and exits with code 1.
pub fn write_stdout(args: std::fmt::Arguments<'_>, newline: bool) {
    let mut out = std::io::stdout().lock();
    let r = out.write_fmt(args).and_then(|_| if newline { out.write_all(b"\n") } else { Ok(()) });
    if let Err(e) = r.and_then(|_| if newline { out.flush() } else { Ok(()) }) {
        write_stderr(format_args!("error: cannot write to stdout: {e}"));
        std::process::exit(EXIT_STDOUT);
    }
}

/// Writes a line to stderr, ignoring failures (a message that cannot be shown must not
/// change the outcome).
pub fn write_stderr(args: std::fmt::Arguments<'_>) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_fmt(args).and_then(|_| err.write_all(b"\n"));
}

/// Prints `value` as one line of JSON on stdout.
pub fn print_json<T: Serialize>(value: &T) -> CliResult {
    let s =
        serde_json::to_string(value).map_err(|e| CliError::runtime(format!("cannot encode JSON: {e}")))?;
    outln!("{s}");
    Ok(())
}

/// Prints rows of (name, value, unit) as an aligned two-column table.
pub fn print_table(title: &str, rows: &[(&str, String, &str)]) {
    outln!("{title}");
    let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    for (name, value, unit) in rows {
        if unit.is_empty() {
            outln!("  {name:<w$}  {value}");
        } else {
            outln!("  {name:<w$}  {value} {unit}");
        }
    }
}

/// Formats a number for tables when no particular quantity applies: 4 significant digits,
/// exponent form when very small or large ([`plot::Quantity::Other`]; tables of a known
/// quantity use its [`plot::Quantity`] directly).
pub fn num(x: f64) -> String {
    plot::Quantity::Other.format(x)
}
