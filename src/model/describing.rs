//! The describing function of the non-linear quarter car (the variable inerter, whose inertance
//! follows the flywheel's speed): the steady-state gain and phase of each signal's fundamental
//! under a sine road z = A sin(2 pi f t), found by simulation (`quarter_car::simulate`). It
//! depends on the amplitude A; for a linear car it is the frequency response of
//! `model::linear`, which the tests hold it to.
//!
//! **How long.** The car starts at rest, so the run first waits out the start-up transient: the
//! slowest mode of the car with its variable inerter frozen at the lowest and at the highest
//! inertance decays at a rate sigma, and the run settles for ln(1e6) / sigma (the transient
//! then below 1e-6 of its start), at least three periods, before the measured periods.
//!
//! **The fundamental.** Sampled `SAMPLES_PER_PERIOD` times a period over the last
//! `MEASURED_PERIODS` whole periods, Y = (2 / N) sum y_k e^{-j w t_k} (exact for every harmonic
//! below half the samples a period), and H = j Y / A (the road is Re(-j A e^{j w t})). Its halves
//! (the first and the last half of the measured periods) must agree to `STEADY_TOLERANCE`, else
//! the response is not periodic at the road's period (sub-harmonic or chaotic) and the point is
//! an error rather than a number.

use super::flywheel::FlywheelDesign;
use super::linear::{FrequencyPoint, LinearQuarterCar};
use super::ode::Tolerances;
use super::quarter_car::{simulate, Inerter, Simulation, Vehicle};
use super::road::sine::Sine;
use super::road::{Profile, Road};
use super::strut::{Element, Strut, Suspension};
use nalgebra::Complex;
use std::f64::consts::PI;

/// Samples a period: harmonics up to the 63rd are resolved exactly.
pub const SAMPLES_PER_PERIOD: usize = 128;
/// Whole periods the fundamental is read over (an even number: two halves are compared).
pub const MEASURED_PERIODS: usize = 8;
/// The fundamental of the two halves agree to this, relative to its size, or it is not steady.
pub const STEADY_TOLERANCE: f64 = 1e-4;
/// The longest settling a describing function waits [s] (a simulation lasts at most 10,000 s).
pub const MAX_SETTLING_TIME: f64 = 5000.0;
/// The transient's decay before measuring, in time constants of the slowest mode: e^-13.8 = 1e-6.
const SETTLING_TIME_CONSTANTS: f64 = 13.815_510_557_964_274;

/// One describing-function sweep: its serde form is its cache key.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DescribingSweep {
    pub vehicle: Vehicle,
    #[serde(flatten)]
    pub suspension: Suspension,
    /// Road amplitude A [m].
    pub amplitude: f64,
    /// [Hz]
    pub frequency: Vec<f64>,
    #[serde(rename = "solver")]
    pub tolerances: Tolerances,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DescribingError {
    #[error("the amplitude must be positive and finite, got {0} m")]
    Amplitude(f64),
    #[error("the car with the inerter frozen at {inertance} kg: {why}")]
    Frozen { inertance: f64, why: String },
    #[error("its slowest mode (damping ratio {damping_ratio:.2e} at {frequency:.3} Hz) needs {settle:.0} s to settle, beyond the {MAX_SETTLING_TIME} s a run may last: it is nearly undamped")]
    TooSlow { frequency: f64, damping_ratio: f64, settle: f64 },
    #[error("at {frequency} Hz: {why}")]
    Simulation { frequency: f64, why: String },
    #[error("at {frequency} Hz the response is not steady after {settle} s: its fundamental moved by {change:.2e} of itself between the last periods (sub-harmonic or chaotic?)")]
    NotSteady { frequency: f64, settle: f64, change: f64 },
}

/// The suspension with each variable inerter replaced by a constant one of the inertance `pick`
/// gives its flywheel.
pub fn frozen(suspension: &Suspension, pick: fn(&FlywheelDesign) -> f64) -> Suspension {
    fn strut(s: &Strut, pick: fn(&FlywheelDesign) -> f64) -> Strut {
        let element = match &s.element {
            Element::VariableInerter(v) => Element::Inerter(pick(&v.flywheel)),
            Element::Parallel(nodes) => Element::Parallel(nodes.iter().map(|n| strut(n, pick)).collect()),
            Element::Series(nodes) => Element::Series(nodes.iter().map(|n| strut(n, pick)).collect()),
            other => other.clone(),
        };
        Strut { element, name: s.name.clone() }
    }
    match suspension {
        Suspension::Inerter(Inerter::Variable(v)) => {
            Suspension::Inerter(Inerter::Passive { inertance: pick(&v.flywheel) })
        }
        Suspension::Inerter(i) => Suspension::Inerter(*i),
        Suspension::Strut(s) => Suspension::Strut(strut(s, pick)),
    }
}

/// Whether the suspension holds a variable inerter (and so needs a describing function).
pub fn is_nonlinear(suspension: &Suspension) -> bool {
    match suspension {
        Suspension::Inerter(i) => matches!(i, Inerter::Variable(_)),
        Suspension::Strut(s) => s.has_variable_inerter(),
    }
}

/// The inertances the settling time is judged at: at rest and at the stop.
const FROZEN_AT: [fn(&FlywheelDesign) -> f64; 2] = [|f| f.inertance_range().0, |f| f.inertance_range().1];

impl DescribingSweep {
    /// The settling time [s]: ln(1e6) time constants of the slowest mode of either frozen car.
    pub fn settling_time(&self) -> Result<f64, DescribingError> {
        let mut slowest = f64::INFINITY;
        let mut slowest_mode = (f64::NAN, f64::NAN);
        for pick in FROZEN_AT {
            let s = frozen(&self.suspension, pick);
            let inertance = match &s {
                Suspension::Inerter(Inerter::Passive { inertance }) => *inertance,
                _ => f64::NAN,
            };
            let car = LinearQuarterCar::new(&self.vehicle, &s)
                .map_err(|e| DescribingError::Frozen { inertance, why: e.to_string() })?;
            for l in car.eigenvalues() {
                if l.re.is_nan() || l.re >= 0.0 {
                    let why = "a mode does not decay, so no steady state is reached".to_string();
                    return Err(DescribingError::Frozen { inertance, why });
                }
                if -l.re < slowest {
                    slowest = -l.re;
                    slowest_mode = (l.norm() / (2.0 * PI), -l.re / l.norm());
                }
            }
        }
        let settle = SETTLING_TIME_CONSTANTS / slowest;
        if settle > MAX_SETTLING_TIME {
            let (frequency, damping_ratio) = slowest_mode;
            return Err(DescribingError::TooSlow { frequency, damping_ratio, settle });
        }
        Ok(settle)
    }

    /// The gains of each frequency, per unit road displacement.
    pub fn compute(&self) -> Result<Vec<FrequencyPoint>, DescribingError> {
        if !(self.amplitude.is_finite() && self.amplitude > 0.0) {
            return Err(DescribingError::Amplitude(self.amplitude));
        }
        let settle = self.settling_time()?;
        self.frequency.iter().map(|&f| self.point(f, settle)).collect()
    }

    /// The whole periods simulated at `frequency`: settling, then the measured ones.
    pub fn periods(frequency: f64, settle: f64) -> usize {
        ((settle * frequency).ceil() as usize).max(3) + MEASURED_PERIODS
    }

    /// Each frequency's simulated duration [s] (for the plan's cost estimate).
    pub fn durations(&self) -> Result<Vec<f64>, DescribingError> {
        let settle = self.settling_time()?;
        Ok(self.frequency.iter().map(|&f| Self::periods(f, settle) as f64 / f).collect())
    }

    /// The simulation read at each frequency: the settling periods and the measured ones, on
    /// a sine road of the sweep's amplitude, at [`SAMPLES_PER_PERIOD`] samples a period.
    pub fn simulations(&self) -> Result<Vec<Simulation>, DescribingError> {
        let settle = self.settling_time()?;
        Ok(self.frequency.iter().map(|&f| self.simulation(f, settle)).collect())
    }

    fn simulation(&self, frequency: f64, settle: f64) -> Simulation {
        let periods = Self::periods(frequency, settle);
        let (inerter, strut) = match &self.suspension {
            Suspension::Inerter(i) => (*i, None),
            Suspension::Strut(s) => (Inerter::None, Some(s.clone())),
        };
        Simulation {
            vehicle: self.vehicle,
            inerter,
            strut,
            road: Road { speed: None, profile: Profile::Sine(Sine { amplitude: self.amplitude, frequency }) },
            duration: periods as f64 / frequency,
            sample_rate: SAMPLES_PER_PERIOD as f64 * frequency,
            tolerances: self.tolerances,
        }
    }

    fn point(&self, frequency: f64, settle: f64) -> Result<FrequencyPoint, DescribingError> {
        let sim = self.simulation(frequency, settle);
        let r = simulate(&sim).map_err(|e| DescribingError::Simulation { frequency, why: e.to_string() })?;
        let n = SAMPLES_PER_PERIOD * MEASURED_PERIODS;
        // The last n samples before the final one (which repeats the first of the next period).
        let end = r.time.len() - 1;
        let start = end - n;
        let w = 2.0 * PI * frequency;
        // The fundamental's complex amplitude over samples [from, to).
        let fundamental = |y: &[f64], from: usize, to: usize| -> Complex<f64> {
            let sum: Complex<f64> = (from..to).map(|k| Complex::from_polar(y[k], -w * r.time[k])).sum();
            sum * (2.0 / (to - from) as f64)
        };
        let mid = start + n / 2;
        let mut gains = [Complex::new(0.0, 0.0); 3];
        let signals = [&r.body_acceleration, &r.dynamic_tire_load, &r.suspension_travel];
        for (g, y) in gains.iter_mut().zip(signals) {
            let (first, last) = (fundamental(y, start, mid), fundamental(y, mid, end));
            let whole = (first + last) * 0.5;
            // Relative to the fundamental, with a floor at the solver's noise on the signal's
            // size, so a near-zero fundamental (an antiresonance) is not judged by its noise.
            let size = y[start..end].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let change = (first - last).norm() / whole.norm().max(1e-6 * size).max(f64::MIN_POSITIVE);
            if change > STEADY_TOLERANCE {
                return Err(DescribingError::NotSteady {
                    frequency,
                    settle: start as f64 / sim.sample_rate,
                    change,
                });
            }
            *g = Complex::new(0.0, 1.0) * whole / self.amplitude;
        }
        Ok(FrequencyPoint {
            frequency,
            body_acceleration: gains[0],
            dynamic_tire_load: gains[1],
            suspension_travel: gains[2],
        })
    }
}

/// Quadrature points a period of [`device_describing`].
pub const DEVICE_SAMPLES: usize = 4096;

/// The describing function of a variable inerter alone under a displacement x = X sin(ωt)
/// across its terminals (a test rig's): the fundamental F₁ of its force over a period, as the
/// apparent inertance b_app = −Re(F₁/X)/ω² and damping c_app = Im(F₁/X)/ω (the rig's
/// convention, `identify::apparent`). The quasi-static model (the paper's, Eqs 2-8) and the
/// momentum model have no state of their own under a given motion: the force is
/// F = coefficient(v) a (`FlywheelInerter::force_terms`), read at [`DEVICE_SAMPLES`] midpoints a
/// period (exact for harmonics below that many; the corners of b(|v|) at rest and at the stop
/// speed leave an error of order N⁻²). `None` for the slider-dynamics model, whose sliders
/// would have to be simulated to their periodic state.
pub fn device_describing(
    inerter: &crate::model::variable_inerter::VariableInerter,
    amplitude: f64,
    frequency: f64,
) -> Option<(f64, f64)> {
    use crate::model::variable_inerter::{FlywheelInerter, VariableModel};
    if inerter.model == VariableModel::SliderDynamics || !(amplitude > 0.0 && frequency > 0.0) {
        return None;
    }
    let flywheel = FlywheelInerter::new(*inerter);
    let w = 2.0 * PI * frequency;
    let n = DEVICE_SAMPLES;
    let mut sum = Complex::new(0.0, 0.0);
    for k in 0..n {
        let phase = 2.0 * PI * (k as f64 + 0.5) / n as f64;
        let (v, a) = (amplitude * w * phase.cos(), -amplitude * w * w * phase.sin());
        let mode = flywheel.mode(v, [0.0, 0.0]);
        let (coefficient, rest) = flywheel.force_terms(v, [0.0, 0.0], mode);
        sum += Complex::from_polar(coefficient * a + rest, -phase);
    }
    // F(t) = Re(F₁ e^{jωt}), x(t) = Re(−jX e^{jωt}).
    let ratio = sum * (2.0 / n as f64) / Complex::new(0.0, -amplitude);
    Some((-ratio.re / (w * w), ratio.im / w))
}
