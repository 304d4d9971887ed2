//! Records the git commit crashkit is built from as `CRASHKIT_GIT_HASH` (read with
//! `option_env!` for the reports' metadata block). Without git, or outside a repository,
//! nothing is set and the reports say "unknown"; the build never fails on it. A
//! `CRASHKIT_GIT_HASH` set in the environment (e.g. by a packager) is passed on as it is.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (out.status.success() && !s.is_empty()).then_some(s)
}

fn main() {
    println!("cargo:rerun-if-env-changed=CRASHKIT_GIT_HASH");
    if let Ok(h) = std::env::var("CRASHKIT_GIT_HASH") {
        println!("cargo:rustc-env=CRASHKIT_GIT_HASH={h}");
        return;
    }
    // rebuild when HEAD moves (a checkout, or a commit: both append to logs/HEAD); only
    // files that exist are watched, since a missing one would rerun this script every build
    let branch = git(&["symbolic-ref", "-q", "HEAD"]);
    for p in ["HEAD", "logs/HEAD"].into_iter().chain(branch.as_deref()) {
        if let Some(path) = git(&["rev-parse", "--git-path", p]) {
            if std::path::Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
    if let Some(h) = git(&["rev-parse", "--short=12", "HEAD"]) {
        println!("cargo:rustc-env=CRASHKIT_GIT_HASH={h}");
    }
}
