//! `profile: { file: roads/NAME.csv }`: a measured road profile, rows `distance,height` [m]
//! (an optional header line, `#` comments and blank lines allowed), distances strictly
//! increasing. The tyre is at the first distance at t = 0 and meets distance x at
//! (x - x_0) / speed; heights are taken relative to the first one, so the car starts at rest on
//! the road, and the road between rows is the straight line through them (each row a kink).
//! The file's blake3, not its path, is the profile's serde form (so its cache key): editing
//! the file reruns exactly the tasks that use it, moving or renaming it reruns none.

use super::{RoadError, RoadProfile, Table, Track};
use std::path::Path;
use std::sync::Arc;

/// Far above any measured road: a million `distance,height` rows are about 30 MB.
pub const MAX_PROFILE_BYTES: u64 = 64 << 20;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeasuredProfile {
    /// The file as the spec names it (relative to the project root): where the profile was
    /// read, not what it is, so not serialised (keyed); the inputs JSON names it for people
    /// (`study::quarter_car::settings_json`).
    #[serde(skip_serializing, default)]
    pub file: String,
    /// blake3 of the file's bytes, hex.
    pub blake3: String,
    /// (distance [m], height [m]) rows as read.
    #[serde(skip)]
    pub points: Arc<Vec<(f64, f64)>>,
}

/// A profile file that cannot be used, located at its line when the problem is on one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}{}: {message}", .line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct ProfileFileError {
    pub file: String,
    pub line: Option<usize>,
    pub message: String,
}

impl MeasuredProfile {
    /// Reads and checks `root/file`: a regular file inside the project, at most
    /// [`MAX_PROFILE_BYTES`] (`safe_fs::read_inside`, as a spec file is guarded).
    pub fn load(root: &Path, file: &str) -> Result<MeasuredProfile, ProfileFileError> {
        let error = |line, message: String| ProfileFileError { file: file.to_string(), line, message };
        let bytes = crate::safe_fs::read_inside(root, file, MAX_PROFILE_BYTES)
            .map_err(|e| error(None, format!("cannot read: {e}")))?;
        let text = std::str::from_utf8(&bytes).map_err(|e| error(None, format!("not UTF-8 text: {e}")))?;
        let mut points: Vec<(f64, f64)> = Vec::new();
        let mut first = true;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let numbers: Vec<Option<f64>> =
                fields.iter().map(|f| f.parse::<f64>().ok().filter(|v| v.is_finite())).collect();
            let header = first && numbers.iter().all(Option::is_none);
            first = false;
            if header {
                continue;
            }
            if fields.len() != 2 {
                return Err(error(
                    Some(i + 1),
                    format!("expected 2 columns (distance, height), got {}", fields.len()),
                ));
            }
            let (Some(x), Some(z)) = (numbers[0], numbers[1]) else {
                let bad = if numbers[0].is_none() { fields[0] } else { fields[1] };
                return Err(error(Some(i + 1), format!("`{bad}` is not a finite number")));
            };
            if let Some(&(last, _)) = points.last() {
                if x <= last {
                    return Err(error(
                        Some(i + 1),
                        format!("distances must increase: {x} m follows {last} m"),
                    ));
                }
            }
            if z.abs() > 1.0 {
                return Err(error(Some(i + 1), format!("height {z} m is not a road: keep it within 1 m")));
            }
            points.push((x, z));
        }
        if points.len() < 2 {
            return Err(error(None, format!("a profile needs at least 2 rows, got {}", points.len())));
        }
        Ok(MeasuredProfile {
            file: file.to_string(),
            blake3: blake3::hash(&bytes).to_hex().to_string(),
            points: Arc::new(points),
        })
    }

    /// The distance the profile covers [m].
    pub fn span(&self) -> f64 {
        match (self.points.first(), self.points.last()) {
            (Some(a), Some(b)) => b.0 - a.0,
            _ => 0.0,
        }
    }
}

impl RoadProfile for MeasuredProfile {
    const KIND: &'static str = "profile";
    const PARAMETERS: &'static [&'static str] = &[];

    fn in_space(&self) -> bool {
        true
    }

    fn check(&self, speed: Option<f64>, duration: f64) -> Result<(), RoadError> {
        let need = speed.unwrap_or(0.0) * duration;
        if self.span() < need {
            return Err(RoadError::new(
                "file",
                format!(
                    "{} covers {} m, too short for {duration} s at {} m/s ({need} m)",
                    self.file,
                    self.span(),
                    speed.unwrap_or(0.0)
                ),
            ));
        }
        Ok(())
    }

    fn track(&self, speed: f64, _duration: f64) -> Track {
        let (x0, z0) = self.points[0];
        let times = self.points.iter().map(|(x, _)| (x - x0) / speed).collect();
        let z = self.points.iter().map(|(_, z)| z - z0).collect();
        Track::Table(Table::at(times, z))
    }

    fn get(&self, _name: &str) -> Option<f64> {
        None
    }

    fn set(&mut self, _name: &str, _value: f64) -> Result<bool, String> {
        Ok(false)
    }
}
