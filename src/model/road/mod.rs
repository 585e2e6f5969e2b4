//! Road inputs z_g(t): what the tyre meets. A spec's `road:` map is a [`Road`]: an optional
//! vehicle `speed` [m/s] beside one profile, each profile kind a file of its own here
//! ([`step`], [`bump`], [`sine`], [`sweep`], [`iso8608`], [`profile`]) implementing
//! [`RoadProfile`]. Adding a road is a new file plus a variant of [`Profile`].
//!
//! The serde form of a `Road` is its part of the cache key (`road.speed`,
//! `road.iso8608.seed`, `road.profile.blake3`, ...). The paper's step keeps its old form
//! (`{"step": {"height": 0.1}}`, no speed), so the paper's cache keys did not change.
//!
//! Before a simulation the road becomes a [`Track`], z_g as a function of time, precomputed
//! once per task (a random road's thousands of cosines become a sampled table, never summed in
//! the right-hand side). Kinks of the track (a bump's ends, a table's knots) are known in
//! advance and reported by [`Track::next_kink`], so the solver ends its steps exactly there.

pub mod bump;
pub mod iso8608;
pub mod profile;
pub mod sine;
pub mod step;
pub mod sweep;
pub mod table;

use serde::Serialize;

pub use bump::{Bump, BumpShape};
pub use iso8608::RandomRoad;
pub use profile::MeasuredProfile;
pub use sine::Sine;
pub use step::Step;
pub use sweep::{Sweep, SweepLaw};
pub use table::Table;

/// A road input that cannot be simulated: which field of the `road:` map, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("road.{field}: {message}")]
pub struct RoadError {
    /// Dotted path inside the `road:` map (`speed`, `iso8608.band`, `bump.length`).
    pub field: String,
    pub message: String,
}

impl RoadError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> RoadError {
        RoadError { field: field.into(), message: message.into() }
    }
}

/// One kind of road profile.
pub trait RoadProfile {
    /// The profile's key in a `road:` map (`bump`).
    const KIND: &'static str;
    /// Its numeric inputs, by name, as vary paths `road.<kind>.<name>` see them.
    const PARAMETERS: &'static [&'static str];
    /// Whether the profile is defined in space, so that it needs the vehicle's `speed`.
    fn in_space(&self) -> bool;
    /// Checks the parameters for a run of `duration` [s] at `speed` [m/s] (`None` when the road
    /// has none and the profile is defined in time). Errors name the field without the kind.
    fn check(&self, speed: Option<f64>, duration: f64) -> Result<(), RoadError>;
    /// z_g(t) over [0, duration], precomputed; called only after `check` passed.
    fn track(&self, speed: f64, duration: f64) -> Track;
    fn get(&self, name: &str) -> Option<f64>;
    /// Sets a parameter; `Err` for a value the parameter cannot hold (a fractional seed).
    fn set(&mut self, name: &str, value: f64) -> Result<bool, String>;
}

/// The profile of a road. Externally tagged: `{"bump": {...}}`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    Step(Step),
    Bump(Bump),
    Sine(Sine),
    Sweep(Sweep),
    Iso8608(RandomRoad),
    Profile(MeasuredProfile),
}

/// Calls `$body` with `$p` bound to the profile inside any variant.
macro_rules! each_profile {
    ($profile:expr, $p:ident => $body:expr) => {
        match $profile {
            Profile::Step($p) => $body,
            Profile::Bump($p) => $body,
            Profile::Sine($p) => $body,
            Profile::Sweep($p) => $body,
            Profile::Iso8608($p) => $body,
            Profile::Profile($p) => $body,
        }
    };
}

/// Every profile kind with its parameters, in the order of [`Profile`].
pub const KINDS: [(&str, &[&str]); 6] = [
    (Step::KIND, Step::PARAMETERS),
    (Bump::KIND, Bump::PARAMETERS),
    (Sine::KIND, Sine::PARAMETERS),
    (Sweep::KIND, Sweep::PARAMETERS),
    (RandomRoad::KIND, RandomRoad::PARAMETERS),
    (MeasuredProfile::KIND, MeasuredProfile::PARAMETERS),
];

/// A road profile under the tyre, with the vehicle's speed over it.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Road {
    /// [m/s]. Required by profiles defined in space (bump, iso8608, profile); kept, but
    /// without effect, for those defined in time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    #[serde(flatten)]
    pub profile: Profile,
}

/// The fastest vehicle a road accepts [m/s] (a typo guard: 100 m/s is 360 km/h).
pub const MAX_SPEED: f64 = 100.0;

impl Road {
    /// The paper's input: a step of `height` [m] at t = 0.
    pub fn step(height: f64) -> Road {
        Road { speed: None, profile: Profile::Step(Step { height }) }
    }

    pub fn kind(&self) -> &'static str {
        each_profile!(&self.profile, p => kind_of(p))
    }

    /// Checks the road for a run of `duration` [s]: the speed, then the profile's parameters.
    pub fn check(&self, duration: f64) -> Result<(), RoadError> {
        if let Some(v) = self.speed {
            if !(v.is_finite() && v > 0.0 && v <= MAX_SPEED) {
                return Err(RoadError::new(
                    "speed",
                    format!("must be > 0 and at most {MAX_SPEED} m/s, got {v}"),
                ));
            }
        }
        let kind = self.kind();
        each_profile!(&self.profile, p => {
            if p.in_space() && self.speed.is_none() {
                return Err(RoadError::new(
                    "speed",
                    format!("a `{kind}` road is defined in space: give the vehicle's `speed` [m/s]"),
                ));
            }
            p.check(self.speed, duration)
                .map_err(|e| RoadError::new(format!("{kind}.{}", e.field), e.message))
        })
    }

    /// z_g(t) for a run of `duration` [s], precomputed. Checks the road first.
    pub fn track(&self, duration: f64) -> Result<Track, RoadError> {
        self.check(duration)?;
        let speed = self.speed.unwrap_or(0.0);
        Ok(each_profile!(&self.profile, p => p.track(speed, duration)))
    }

    /// The value of an input path inside the road (`speed`, `bump.height`), or `None` when it
    /// does not apply to this road.
    pub fn get(&self, path: &str) -> Option<f64> {
        if path == "speed" {
            return self.speed;
        }
        let (kind, name) = path.split_once('.')?;
        if kind != self.kind() {
            return None;
        }
        each_profile!(&self.profile, p => p.get(name))
    }

    /// Sets an input path that applies (see [`Road::get`]); returns whether it did.
    pub fn set(&mut self, path: &str, value: f64) -> Result<bool, String> {
        if self.get(path).is_none() {
            return Ok(false);
        }
        if path == "speed" {
            self.speed = Some(value);
            return Ok(true);
        }
        let name = path.split_once('.').map_or(path, |(_, n)| n);
        each_profile!(&mut self.profile, p => p.set(name, value))
    }

    /// Every input path a road may have (`speed`, then `<kind>.<parameter>`), for `vary:`.
    pub fn paths() -> Vec<String> {
        let mut out = vec!["speed".to_string()];
        for (kind, params) in KINDS {
            out.extend(params.iter().map(|p| format!("{kind}.{p}")));
        }
        out
    }
}

fn kind_of<P: RoadProfile>(_: &P) -> &'static str {
    P::KIND
}

/// A finite number within `limit` in magnitude, or the error for `field`.
pub(crate) fn bounded(field: &str, value: f64, limit: f64, unit: &str) -> Result<(), RoadError> {
    if value.is_finite() && value.abs() <= limit {
        Ok(())
    } else {
        Err(RoadError::new(field, format!("must be finite and within {limit} {unit}, got {value}")))
    }
}

/// A finite number in (0, limit], or the error for `field`.
pub(crate) fn positive(field: &str, value: f64, limit: f64, unit: &str) -> Result<(), RoadError> {
    if value.is_finite() && value > 0.0 && value <= limit {
        Ok(())
    } else {
        Err(RoadError::new(field, format!("must be > 0 and at most {limit} {unit}, got {value}")))
    }
}

/// z_g(t) [m] as the solver reads it: a closed form or a sampled table, built once per task.
#[derive(Debug, Clone, PartialEq)]
pub enum Track {
    /// The step: `height` from t = 0 on (the sample at t = 0 already sees it).
    Level(f64),
    Bump(bump::TimedBump),
    Sine(Sine),
    Sweep(sweep::TimedSweep),
    Table(Table),
}

impl Track {
    /// z_g(t) [m].
    #[inline(always)]
    pub fn displacement(&self, t: f64) -> f64 {
        match self {
            Track::Level(h) => *h,
            Track::Bump(b) => b.displacement(t),
            Track::Sine(s) => s.displacement(t),
            Track::Sweep(s) => s.displacement(t),
            Track::Table(table) => table.displacement(t),
        }
    }

    /// The first time after `t` where z_g has a kink (its slope jumps), or infinity. The only
    /// jump of any road, the step's, is at t = 0, where integration starts.
    #[inline]
    pub fn next_kink(&self, t: f64) -> f64 {
        match self {
            Track::Level(_) | Track::Sine(_) | Track::Sweep(_) => f64::INFINITY,
            Track::Bump(b) => b.next_kink(t),
            Track::Table(table) => table.next_kink(t),
        }
    }
}
