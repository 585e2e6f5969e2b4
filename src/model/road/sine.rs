//! `sine: { amplitude, frequency }` [m, Hz]: z_g = A sin(2 pi f t), defined in time.

use super::{bounded, positive, RoadError, RoadProfile, Track};
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sine {
    /// A [m]
    pub amplitude: f64,
    /// f [Hz]
    pub frequency: f64,
}

impl Sine {
    #[inline]
    pub fn displacement(&self, t: f64) -> f64 {
        self.amplitude * (2.0 * PI * self.frequency * t).sin()
    }
}

impl RoadProfile for Sine {
    const KIND: &'static str = "sine";
    const PARAMETERS: &'static [&'static str] = &["amplitude", "frequency"];

    fn in_space(&self) -> bool {
        false
    }

    fn check(&self, _speed: Option<f64>, _duration: f64) -> Result<(), RoadError> {
        bounded("amplitude", self.amplitude, 1.0, "m")?;
        positive("frequency", self.frequency, 1e4, "Hz")
    }

    fn track(&self, _speed: f64, _duration: f64) -> Track {
        Track::Sine(*self)
    }

    fn get(&self, name: &str) -> Option<f64> {
        match name {
            "amplitude" => Some(self.amplitude),
            "frequency" => Some(self.frequency),
            _ => None,
        }
    }

    fn set(&mut self, name: &str, value: f64) -> Result<bool, String> {
        match name {
            "amplitude" => self.amplitude = value,
            "frequency" => self.frequency = value,
            _ => return Ok(false),
        }
        Ok(true)
    }
}
