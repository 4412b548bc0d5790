//! Which engine made a run and where it ran: the provenance baked in at
//! build time (`build.rs`) and read off the host at run time.

use schemas::Origin;

/// The engine's git commit (40 hex digits), or "unknown".
pub const COMMIT: &str = env!("SIM_COMMIT");
/// "clean", "dirty" (tracked files differed from [`COMMIT`]) or "unknown".
pub const TREE: &str = env!("SIM_TREE");
/// The build profile and optimisation level.
pub const PROFILE: &str = env!("SIM_PROFILE");
/// The target features the build was compiled for, comma separated.
pub const TARGET_FEATURES: &str = env!("SIM_TARGET_FEATURES");

/// The widest vector unit the build's kernels use. The vector paths are
/// chosen at compile time (`target-cpu`, `.cargo/config.toml`) and give the
/// same bits as the plain loops.
pub const VECTOR_PATH: &str = if cfg!(all(target_arch = "x86_64", target_feature = "avx512f")) {
    "avx512"
} else if cfg!(all(target_arch = "x86_64", target_feature = "avx2")) {
    "avx2"
} else {
    "scalar"
};

/// The host's CPU model (`/proc/cpuinfo`), or "unknown".
pub fn host_cpu() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// This process's command line, each argument quoted for a POSIX shell
/// where it needs to be.
pub fn command_line() -> String {
    std::env::args().map(|a| shell_quote(&a)).collect::<Vec<_>>().join(" ")
}

fn shell_quote(arg: &str) -> String {
    let plain = !arg.is_empty()
        && arg
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_./=:,+@%".contains(&b));
    if plain {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// The origin of a run on `threads` threads started by this process.
pub fn of_this_run(threads: usize) -> Origin {
    Origin {
        commit: COMMIT.into(),
        tree: TREE.into(),
        profile: PROFILE.into(),
        vector_path: VECTOR_PATH.into(),
        target_features: TARGET_FEATURES.into(),
        host_cpu: host_cpu(),
        threads: threads as u64,
        command_line: command_line(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_are_quoted_only_where_a_shell_needs_it() {
        assert_eq!(shell_quote("contact.friction=0.3"), "contact.friction=0.3");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn the_vector_path_is_one_the_build_has() {
        let features: Vec<&str> = TARGET_FEATURES.split(',').collect();
        match VECTOR_PATH {
            "avx512" => assert!(features.contains(&"avx512f")),
            "avx2" => assert!(features.contains(&"avx2") && !features.contains(&"avx512f")),
            _ => assert!(!features.contains(&"avx2")),
        }
        assert!(COMMIT == "unknown" || (COMMIT.len() == 40 && COMMIT.bytes().all(|b| b.is_ascii_hexdigit())));
        assert!(["clean", "dirty", "unknown"].contains(&TREE));
    }
}
