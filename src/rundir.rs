//! Run folders: `runs/<kind>-<UTC timestamp>` (or a user-chosen folder), holding the resolved
//! config next to whatever the run writes.

use crate::config::Config;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// UTC time as `YYYYmmdd-HHMMSS`.
pub fn timestamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Create the run folder (`out`, or `runs/<kind>-<timestamp>`, made unique) and save the
/// resolved config in it.
pub fn create(out: Option<&Path>, kind: &str, cfg: &Config) -> Result<PathBuf> {
    let dir = match out {
        Some(p) => p.to_path_buf(),
        None => {
            let base = PathBuf::from("runs").join(format!("{kind}-{}", timestamp()));
            let mut dir = base.clone();
            let mut k = 1;
            while dir.exists() {
                k += 1;
                dir = PathBuf::from(format!("{}-{k}", base.display()));
            }
            dir
        }
    };
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("creating run folder {}", dir.display()))?;
    crate::atomic::write(&dir.join("config.toml"), cfg.to_toml().as_bytes())?;
    Ok(dir)
}

#[cfg(test)]
mod tests {
    #[test]
    fn timestamp_has_the_documented_shape() {
        let t = super::timestamp();
        assert_eq!(t.len(), 15);
        assert!(t.starts_with("20") && t.as_bytes()[8] == b'-');
    }
}
