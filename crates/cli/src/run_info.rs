//! The metadata block of this run's reports ([`plot::RunInfo`]): crashkit's version, the git
//! commit it was built from (set by `build.rs` when git knew it), the UTC date and the
//! command line; the report writer adds its inputs.

/// The run's metadata, without inputs.
pub fn run_info() -> plot::RunInfo {
    plot::RunInfo {
        version: env!("CARGO_PKG_VERSION").into(),
        git_hash: option_env!("CRASHKIT_GIT_HASH").map(str::to_string),
        date_utc: results_dir::now_utc(),
        command_line: command_line(std::env::args()),
        inputs: Vec::new(),
    }
}

/// The arguments joined by spaces, each one holding a space or quote in single quotes.
fn command_line(args: impl Iterator<Item = String>) -> String {
    let quote = |a: String| {
        if a.is_empty() || a.contains([' ', '\'', '"', '\t']) {
            format!("'{}'", a.replace('\'', "'\\''"))
        } else {
            a
        }
    };
    args.map(quote).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_with_spaces_are_quoted() {
        let args = ["crashkit", "report", "my dir", "--out", "it's.html"].map(String::from);
        assert_eq!(command_line(args.into_iter()), "crashkit report 'my dir' --out 'it'\\''s.html'");
    }

    #[test]
    fn version_and_date_are_filled() {
        let r = run_info();
        assert_eq!(r.version, env!("CARGO_PKG_VERSION"));
        assert!(r.date_utc.ends_with('Z'), "{}", r.date_utc);
    }
}
