//! `step: { height }`: the paper's input, the road rising by `height` [m] at t = 0 (a kerb).

use super::{bounded, RoadError, RoadProfile, Track};

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Step {
    /// [m]
    pub height: f64,
}

impl RoadProfile for Step {
    const KIND: &'static str = "step";
    const PARAMETERS: &'static [&'static str] = &["height"];

    fn in_space(&self) -> bool {
        false
    }

    fn check(&self, _speed: Option<f64>, _duration: f64) -> Result<(), RoadError> {
        if !self.height.is_finite() {
            return Err(RoadError::new("height", format!("must be finite, got {}", self.height)));
        }
        bounded("height", self.height, 1.0, "m (a step beyond 1 m is not a road)")
    }

    fn track(&self, _speed: f64, _duration: f64) -> Track {
        Track::Level(self.height)
    }

    fn get(&self, name: &str) -> Option<f64> {
        (name == "height").then_some(self.height)
    }

    fn set(&mut self, name: &str, value: f64) -> Result<bool, String> {
        if name != "height" {
            return Ok(false);
        }
        self.height = value;
        Ok(true)
    }
}
