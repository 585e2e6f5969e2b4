//! `sweep: { amplitude, from, to, law: linear | log }` [m, Hz]: a chirp z_g = A sin(phi(t))
//! whose instantaneous frequency phi'/(2 pi) goes from `from` at t = 0 to `to` at the end of
//! the run (duration T): linearly, f(t) = f0 + (f1 - f0) t / T, so
//! phi = 2 pi (f0 t + (f1 - f0) t^2 / (2 T)); or exponentially ("log"), f(t) = f0 (f1/f0)^(t/T),
//! so phi = 2 pi f0 T (exp(t ln(f1/f0) / T) - 1) / ln(f1/f0).

use super::{bounded, positive, RoadError, RoadProfile, Track};
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepLaw {
    Linear,
    Log,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sweep {
    /// A [m]
    pub amplitude: f64,
    /// f0 [Hz] at t = 0
    pub from: f64,
    /// f1 [Hz] at the end of the run
    pub to: f64,
    pub law: SweepLaw,
}

/// A sweep over a run of known duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedSweep {
    sweep: Sweep,
    duration: f64,
}

impl TimedSweep {
    /// The instantaneous frequency [Hz] at t.
    pub fn frequency(&self, t: f64) -> f64 {
        let Sweep { from, to, law, .. } = self.sweep;
        match law {
            SweepLaw::Linear => from + (to - from) * t / self.duration,
            SweepLaw::Log => from * (to / from).powf(t / self.duration),
        }
    }

    #[inline]
    pub fn displacement(&self, t: f64) -> f64 {
        let Sweep { amplitude, from, to, law } = self.sweep;
        let big_t = self.duration;
        let phase = match law {
            SweepLaw::Linear => 2.0 * PI * (from * t + (to - from) * t * t / (2.0 * big_t)),
            SweepLaw::Log if from == to => 2.0 * PI * from * t,
            SweepLaw::Log => {
                let r = (to / from).ln();
                2.0 * PI * from * big_t * ((t * r / big_t).exp() - 1.0) / r
            }
        };
        amplitude * phase.sin()
    }
}

impl RoadProfile for Sweep {
    const KIND: &'static str = "sweep";
    const PARAMETERS: &'static [&'static str] = &["amplitude", "from", "to"];

    fn in_space(&self) -> bool {
        false
    }

    fn check(&self, _speed: Option<f64>, _duration: f64) -> Result<(), RoadError> {
        bounded("amplitude", self.amplitude, 1.0, "m")?;
        positive("from", self.from, 1e4, "Hz")?;
        positive("to", self.to, 1e4, "Hz")
    }

    fn track(&self, _speed: f64, duration: f64) -> Track {
        Track::Sweep(TimedSweep { sweep: *self, duration })
    }

    fn get(&self, name: &str) -> Option<f64> {
        match name {
            "amplitude" => Some(self.amplitude),
            "from" => Some(self.from),
            "to" => Some(self.to),
            _ => None,
        }
    }

    fn set(&mut self, name: &str, value: f64) -> Result<bool, String> {
        match name {
            "amplitude" => self.amplitude = value,
            "from" => self.from = value,
            "to" => self.to = value,
            _ => return Ok(false),
        }
        Ok(true)
    }
}
