//! `bump: { height, length, shape: cosine | half_sine, start }`: one bump of `height` [m]
//! (negative: a pothole) and `length` [m] along the road, which the tyre reaches at `start`
//! [s]. With x the distance into the bump, `cosine` is z = h/2 (1 - cos(2 pi x / length))
//! (smooth slope at both ends) and `half_sine` z = h sin(pi x / length) (slope kinks at both
//! ends). Both ends are kinks of the track, located for the solver.

use super::{bounded, positive, RoadError, RoadProfile, Track};
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BumpShape {
    Cosine,
    HalfSine,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bump {
    /// h [m]
    pub height: f64,
    /// [m] along the road
    pub length: f64,
    pub shape: BumpShape,
    /// [s] when the tyre reaches the bump
    pub start: f64,
}

/// A bump crossed at a known speed: it lasts `length / speed` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedBump {
    pub height: f64,
    pub shape: BumpShape,
    pub start: f64,
    pub duration: f64,
}

impl TimedBump {
    #[inline]
    pub fn displacement(&self, t: f64) -> f64 {
        let s = (t - self.start) / self.duration;
        if !(s > 0.0 && s < 1.0) {
            return 0.0;
        }
        match self.shape {
            BumpShape::Cosine => 0.5 * self.height * (1.0 - (2.0 * PI * s).cos()),
            BumpShape::HalfSine => self.height * (PI * s).sin(),
        }
    }

    pub fn next_kink(&self, t: f64) -> f64 {
        let end = self.start + self.duration;
        if t < self.start {
            self.start
        } else if t < end {
            end
        } else {
            f64::INFINITY
        }
    }
}

impl RoadProfile for Bump {
    const KIND: &'static str = "bump";
    const PARAMETERS: &'static [&'static str] = &["height", "length", "start"];

    fn in_space(&self) -> bool {
        true
    }

    fn check(&self, _speed: Option<f64>, duration: f64) -> Result<(), RoadError> {
        bounded("height", self.height, 1.0, "m")?;
        positive("length", self.length, 1e3, "m")?;
        if !(self.start.is_finite() && self.start >= 0.0) {
            return Err(RoadError::new("start", format!("must be >= 0 s, got {}", self.start)));
        }
        // A bump the run never reaches leaves a flat road: every metric 0, as if the
        // suspension were perfect.
        if self.start >= duration {
            return Err(RoadError::new(
                "start",
                format!(
                    "the tyre reaches the bump at {} s, when the run of {duration} s is over: start it before the run ends",
                    self.start
                ),
            ));
        }
        Ok(())
    }

    fn track(&self, speed: f64, _duration: f64) -> Track {
        Track::Bump(TimedBump {
            height: self.height,
            shape: self.shape,
            start: self.start,
            duration: self.length / speed,
        })
    }

    fn get(&self, name: &str) -> Option<f64> {
        match name {
            "height" => Some(self.height),
            "length" => Some(self.length),
            "start" => Some(self.start),
            _ => None,
        }
    }

    fn set(&mut self, name: &str, value: f64) -> Result<bool, String> {
        match name {
            "height" => self.height = value,
            "length" => self.length = value,
            "start" => self.start = value,
            _ => return Ok(false),
        }
        Ok(true)
    }
}
