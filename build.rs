//! Build script: the build identity of `ctsim` (`ctsim::build_info::BUILD`), the git commit the
//! sources were built from, with `-modified` when the files that go into the binary (`src`,
//! `scenarios`, `Cargo.toml`, `Cargo.lock`, this script) differ from it; `unknown` outside a git
//! checkout (a source archive). Recordings carry it (README, "Bug reports").

use std::path::Path;
use std::process::Command;

/// The files whose changes make the binary differ from the commit.
const SOURCES: [&str; 5] = ["src", "scenarios", "Cargo.toml", "Cargo.lock", "build.rs"];

fn main() {
    for path in SOURCES {
        println!("cargo:rerun-if-changed={path}");
    }
    println!("cargo:rerun-if-env-changed=CTSIM_BUILD");
    let build = std::env::var("CTSIM_BUILD")
        .ok()
        .filter(|b| !b.is_empty())
        .or_else(git_build)
        .unwrap_or_else(|| "unknown".to_owned());
    println!("cargo:rustc-env=CTSIM_BUILD={build}");
}

/// `git` in the package folder, its standard output trimmed; `None` when it fails.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// The commit of `HEAD` and whether the sources differ from it; reruns when `HEAD` or the branch
/// it points to move (a commit, a checkout), besides the sources themselves. Not on the index:
/// staging changes neither the sources nor the commit.
fn git_build() -> Option<String> {
    let commit = git(&["rev-parse", "HEAD"])?;
    let mut watched = vec!["HEAD".to_owned(), "packed-refs".to_owned()];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(branch);
    }
    for name in watched {
        if let Some(path) = git(&["rev-parse", "--git-path", &name]) {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
            if path.exists() {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
    let mut status = vec!["status", "--porcelain", "--untracked-files=normal", "--"];
    status.extend(SOURCES);
    let modified = git(&status).is_none_or(|s| !s.is_empty());
    Some(if modified {
        format!("{commit}-modified")
    } else {
        commit
    })
}
