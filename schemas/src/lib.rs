//! The layout of recorded runs, owned in one place: the names and units
//! ([`layout`], described for people in `LAYOUT.md`), the data types
//! ([`frame`]), the writer used by `sim` ([`writer`]), the typed reader used
//! by `analyze` ([`reader`]) and the ParaView sidecars ([`xdmf`]).

pub mod fields;
pub mod frame;
pub mod layout;
pub mod reader;
pub mod writer;
pub mod xdmf;

pub use frame::{
    Contacts, Frame, Observables, Origin, Phase, Provenance, RunSummary, StaticData, Status, WallContacts, WallInfo,
};
pub use reader::{ReadError, Recording};
pub use writer::{WriteError, WriteOptions, Writer, partial_path};

/// Columns of the final-state CSV written by `sim run`, in order, with units.
pub const FINAL_STATE_COLUMNS: [(&str, &str); 9] = [
    ("disc", "index"),
    ("grain", "index"),
    ("x", "length"),
    ("y", "length"),
    ("radius", "length"),
    ("vx", "length/time"),
    ("vy", "length/time"),
    ("theta", "radian"),
    ("omega", "1/time"),
];

/// The current time as RFC 3339 in UTC, e.g. `2026-12-14T03:36:25Z`.
/// Refuses an output path that exists and is not a regular file (a device
/// such as `/dev/null`, a pipe, a folder): writing a partial file and
/// renaming it there would replace the device or pipe itself (as
/// `/dev/null` once was, after which every reader of it read that output).
pub fn refuse_special(path: &std::path::Path) -> std::io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.is_file() && !m.file_type().is_symlink() => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{}: exists and is not a regular file (a device, pipe or folder); give a file name",
                path.display()
            ),
        )),
        _ => Ok(()),
    }
}

/// Renames the finished `partial` to `path`, refusing a `path` that
/// [`refuse_special`] refuses.
pub fn rename_into_place(partial: &std::path::Path, path: &std::path::Path) -> std::io::Result<()> {
    refuse_special(path)?;
    std::fs::rename(partial, path)
}

pub fn now_rfc3339() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    rfc3339(secs)
}

/// Seconds since 1970 as RFC 3339 (days to civil date after H. Hinnant).
pub fn rfc3339(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn rfc3339_of_known_instants() {
        assert_eq!(super::rfc3339(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::rfc3339(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(super::rfc3339(1_797_219_385), "2026-12-14T03:36:25Z");
    }
}
