//! Road inputs z_g(t). A type of its own so that new profiles never touch the solver.

/// A road profile under the tyre.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Road {
    /// The paper's input: the road rises by `height` [m] at t = 0 (a kerb).
    Step { height: f64 },
}

impl Road {
    /// z_g(t) [m]. The step is already up at t = 0: the sample at t = 0 sees it.
    pub fn displacement(&self, _t: f64) -> f64 {
        match *self {
            Road::Step { height } => height,
        }
    }

    /// Checks the profile's parameters.
    pub fn check(&self) -> Result<(), String> {
        match *self {
            Road::Step { height } if !height.is_finite() => {
                Err(format!("road step height must be finite, got {height}"))
            }
            Road::Step { height } if height.abs() > 1.0 => {
                Err(format!("road step height {height} m is not a road: keep it within 1 m"))
            }
            Road::Step { .. } => Ok(()),
        }
    }
}
