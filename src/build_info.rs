//! The build identity of ctsim, in one place: the version of the package and the build (the
//! git commit it was built from, by `build.rs`). Every recording carries both in its `ctsim`
//! property ([`crate::recording::paths::PROPERTY_CTSIM`]), so that `ctsim run FILE.rrd` can say
//! which ctsim made a file and warn when the running one differs. Both are constant for a
//! binary: two runs of the same binary still record the same data.

/// The version of the ctsim package (`Cargo.toml`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit the binary was built from, `<commit>-modified` when its sources (`src`,
/// `scenarios`, `Cargo.toml`, `Cargo.lock`, `build.rs`) differed from that commit, `unknown`
/// when it was not built from a git checkout; the environment variable `CTSIM_BUILD` at build
/// time replaces it (a packager's own identity).
pub const BUILD: &str = env!("CTSIM_BUILD");

/// The version and build of a ctsim, as a recording states them.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct BuildInfo {
    /// [`VERSION`] of the ctsim that made it.
    pub version: String,
    /// [`BUILD`] of the ctsim that made it.
    pub build: String,
}

impl BuildInfo {
    /// This binary's.
    pub fn running() -> Self {
        Self {
            version: VERSION.to_owned(),
            build: BUILD.to_owned(),
        }
    }

    /// Whether `self` and `other` name the same build: the same version and the same build
    /// string. A build that is `unknown` or `-modified` may still differ in its sources
    /// ([`Self::is_exact`]).
    pub fn same_build(&self, other: &Self) -> bool {
        self.version == other.version && self.build == other.build
    }

    /// Whether the build names one commit exactly (neither `unknown` nor `-modified`).
    pub fn is_exact(&self) -> bool {
        self.build != "unknown" && !self.build.ends_with("-modified")
    }
}

impl std::fmt::Display for BuildInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ctsim {} (build {})", self.version, self.build)
    }
}
