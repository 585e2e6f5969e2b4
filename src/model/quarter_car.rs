//! The 2-DOF quarter car with an inerter in parallel with the spring and damper (Eqs 9-10).
//!
//! State `[z_s, dz_s/dt, z_u, dz_u/dt]`. With inertance b the accelerations come from the 2x2
//! mass matrix
//!
//! ```text
//! [ m_s + b    -b    ] [z_s'']   [ F_s         ]      F_s = k (z_u - z_s) + c (z_u' - z_s')
//! [   -b     m_u + b ] [z_u''] = [ F_t - F_s   ]      F_t = k_t (z_g - z_u)
//! ```
//!
//! For the variable inerter b is the flywheel's inertance at the ball-screw speed
//! omega = (2 pi / p) |z_u' - z_s'| at that instant (quasi-static sliders, Eq 7). The sliders'
//! stop makes b(omega) kink; the solver treats "free" and "at stop" as two smooth modes and
//! locates the switch between them. That is the paper's model; model::variable_inerter has two
//! more (the momentum-consistent force, which changes the mass matrix's b, and sliders with their
//! own dynamics, which add a force and the states `[e, e']`, so `QuarterCar<6>`). The state is a
//! fixed-size array sized by the model, so the paper's car keeps its four states.

use super::exact::{Discretisation, LinearSystem};
use super::flywheel::GeometryWarning;
use super::ode::{self, HybridSystem, SolverError, SolverStats, Tolerances};
use super::road::{Road, Track};
pub use super::variable_inerter::{FlywheelInerter, SliderMode, VariableInerter, VariableModel};
pub use super::vehicle::{two_masses, Inerter, Signals, Vehicle};

/// Everything one simulation needs. Its serde form, flattened to dotted paths, is the
/// simulation's cache key (`plan::fields_of`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Simulation {
    pub vehicle: Vehicle,
    /// `Inerter::None` when `strut` is given.
    pub inerter: Inerter,
    /// The whole suspension as a network (model::strut_car), replacing the vehicle's spring,
    /// damper and `inerter`; absent from the key when not given, so no other key moved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strut: Option<super::strut::Strut>,
    pub road: Road,
    /// [s]; samples run over [0, duration], both ends included.
    pub duration: f64,
    /// [Hz]
    pub sample_rate: f64,
    #[serde(rename = "solver")]
    pub tolerances: Tolerances,
}

/// The paper's Table 6 is reproduced with 5 s sampled at 1 kHz (src/model/README.md, "Reproducing Table 6").
pub const DEFAULT_DURATION: f64 = 5.0;
pub const DEFAULT_SAMPLE_RATE: f64 = 1000.0;

impl Simulation {
    /// The paper's setting: Table 3 car, 0.1 m step, default duration and sampling.
    pub fn paper(inerter: Inerter) -> Simulation {
        Simulation {
            vehicle: Vehicle::TABLE3,
            inerter,
            strut: None,
            road: Road::step(0.1),
            duration: DEFAULT_DURATION,
            sample_rate: DEFAULT_SAMPLE_RATE,
            tolerances: Tolerances::default(),
        }
    }

    /// Number of samples: duration * sample_rate intervals, both ends included.
    pub fn sample_count(&self) -> usize {
        (self.duration * self.sample_rate).round() as usize + 1
    }

    /// Why the run's settings (duration, sampling, solver tolerances) cannot give a result
    /// that is right, and the input at fault (its dotted path, as `inputs` names it); `None`
    /// when they can. The one home of these rules: a spec's own values, each point of `vary`,
    /// `for_each` and `variables`, and `simulate`'s flags all come here.
    pub fn settings_error(&self) -> Option<(&'static str, String)> {
        let (d, r) = (self.duration, self.sample_rate);
        let (ds, rs) = (crate::format::format_value(d), crate::format::format_value(r));
        if !(d.is_finite() && d > 0.0) {
            return Some(("duration", format!("must be a positive number of seconds, got {ds}")));
        }
        if !(r.is_finite() && r > 0.0) {
            return Some(("sample_rate", format!("must be a positive number of Hz, got {rs}")));
        }
        // The sample count first: with a huge rate it is the rate that is wrong.
        if d * r > MAX_SAMPLE_INTERVALS {
            return Some(("sample_rate", format!("{ds} s at {rs} Hz is more than 1e8 samples")));
        }
        if d > MAX_DURATION {
            return Some(("duration", format!("must be at most 10000 s, got {ds}")));
        }
        if d * r < MIN_SAMPLE_INTERVALS {
            return Some((
                "sample_rate",
                format!(
                    "must be at least 1/duration = {} Hz, got {rs} Hz over {ds} s: sample_rate x duration \
                     must give at least 2 samples (every metric needs two, and the second must lie inside the run)",
                    crate::format::format_value(1.0 / d)
                ),
            ));
        }
        let t = &self.tolerances;
        if !(t.rtol > 0.0 && t.rtol <= MAX_RTOL) {
            return Some((
                "solver.rtol",
                format!(
                    "must be in (0, 1e-3], got {}: a run's error is a few times rtol, so a looser \
                     tolerance leaves no printed digit right",
                    crate::format::format_value(t.rtol)
                ),
            ));
        }
        if !(t.atol > 0.0 && t.atol <= MAX_ATOL) {
            return Some((
                "solver.atol",
                format!(
                    "must be in (0, 1e-6], got {}: the states are metres and metres per second, and \
                     a looser atol passes any error below it on a road of millimetres",
                    crate::format::format_value(t.atol)
                ),
            ));
        }
        if !(t.max_step.is_finite() && t.max_step >= 0.0) {
            return Some((
                "solver.max_step",
                format!("must be >= 0 s (0: no limit), got {}", crate::format::format_value(t.max_step)),
            ));
        }
        // duration / max_step steps at the least: past the solver's cap the run can only fail,
        // after it has spent the time (a 2 s run at 1e-7 s failed after 10 s of CPU).
        let cap = crate::model::ode::MAX_STEPS as f64;
        if t.max_step > 0.0 && d / t.max_step > cap {
            return Some((
                "solver.max_step",
                format!(
                    "{} s over {ds} s makes at least {} steps, over the {} a run may take: raise it to at least {} s or shorten the run",
                    crate::format::format_value(t.max_step),
                    crate::format::format_value((d / t.max_step).round()),
                    crate::format::thousands(crate::model::ode::MAX_STEPS),
                    crate::format::format_value(d / cap)
                ),
            ));
        }
        None
    }
}

/// The longest run [s].
pub const MAX_DURATION: f64 = 1e4;
/// The most sample intervals (duration x sample_rate) of a run: 1e8 rows are 4.8 GB.
pub const MAX_SAMPLE_INTERVALS: f64 = 1e8;
/// The fewest sample intervals (duration x sample_rate): two samples, at 0 and 1/sample_rate
/// inside the run. Fewer and the second sample falls past the run's end (the count rounds
/// up), and no metric (RMS, peak, settling) has two samples to be taken over.
pub const MIN_SAMPLE_INTERVALS: f64 = 1.0;
/// The loosest relative tolerance of the solver: a run's error is a few times rtol, and the
/// reports print three or four significant digits.
pub const MAX_RTOL: f64 = 1e-3;
/// The loosest absolute tolerance [m, m/s]: a micrometre is 1e-5 of the paper's 0.1 m step
/// and 1e-3 of a millimetre road; past it the error test passes whatever the solver does.
pub const MAX_ATOL: f64 = 1e-6;

/// Sampled outputs of one simulation: its samples whole (read as `r.time`, `r.inertance`
/// through [`Samples`]), the solver's counters and the design's warnings.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Response {
    pub samples: Samples,
    pub stats: SolverStats,
    pub warnings: Vec<GeometryWarning>,
}

impl std::ops::Deref for Response {
    type Target = Samples;

    fn deref(&self) -> &Samples {
        &self.samples
    }
}

/// Rows a long record is produced, stored and read in: a chunk of six f64 columns is 3 MiB,
/// so a task's memory does not grow with its duration.
pub const CHUNK_ROWS: usize = 65_536;

/// Consecutive samples of one simulation (at most [`CHUNK_ROWS`] from `simulate_chunks`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    /// t [s]
    pub time: Vec<f64>,
    /// z_s'' [m/s^2]
    pub body_acceleration: Vec<f64>,
    /// k_t (z_g - z_u) [N]
    pub dynamic_tire_load: Vec<f64>,
    /// z_s - z_u [m]
    pub suspension_travel: Vec<f64>,
    /// b(t) [kg]
    pub inertance: Vec<f64>,
    /// omega(t) [rad/s], the flywheel's speed
    pub flywheel_speed: Vec<f64>,
}

impl Samples {
    fn with_capacity(n: usize) -> Samples {
        let v = || Vec::with_capacity(n);
        Samples {
            time: v(),
            body_acceleration: v(),
            dynamic_tire_load: v(),
            suspension_travel: v(),
            inertance: v(),
            flywheel_speed: v(),
        }
    }

    pub fn len(&self) -> usize {
        self.time.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The columns in [`Response`]'s order (`plan`'s simulation columns).
    pub fn columns(&self) -> [&[f64]; 6] {
        [
            &self.time,
            &self.body_acceleration,
            &self.dynamic_tire_load,
            &self.suspension_travel,
            &self.inertance,
            &self.flywheel_speed,
        ]
    }

    /// From six columns of equal length in that order.
    pub fn from_columns(
        [time, body_acceleration, dynamic_tire_load, suspension_travel, inertance, flywheel_speed]: [Vec<f64>;
            6],
    ) -> Samples {
        Samples { time, body_acceleration, dynamic_tire_load, suspension_travel, inertance, flywheel_speed }
    }

    fn columns_mut(&mut self) -> [&mut Vec<f64>; 6] {
        [
            &mut self.time,
            &mut self.body_acceleration,
            &mut self.dynamic_tire_load,
            &mut self.suspension_travel,
            &mut self.inertance,
            &mut self.flywheel_speed,
        ]
    }

    fn clear(&mut self) {
        self.columns_mut().into_iter().for_each(Vec::clear);
    }
}

/// What a simulation reports besides its samples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outcome {
    pub stats: SolverStats,
    pub warnings: Vec<GeometryWarning>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error("invalid input: {0}")]
    Invalid(String),
    #[error("solver failed: {0}")]
    Solver(#[from] SolverError),
    /// Where the samples went failed (a cache file could not be written).
    #[error("{0}")]
    Output(String),
}

/// The quarter car as an ODE system (crate-visible so tests and benches can drive it). State
/// `[z_s, z_s', z_u, z_u']`, and with sliders that have their own dynamics (N = 6) their
/// `[e, e']` after it.
pub struct QuarterCar<const N: usize = 4> {
    vehicle: Vehicle,
    road: Track,
    inerter: Across,
}

/// The inerter across the masses.
enum Across {
    Constant(f64),
    Flywheel(FlywheelInerter),
}

impl<const N: usize> QuarterCar<N> {
    /// The car with `inerter`. Sliders with their own dynamics need the two states of N = 6.
    pub fn new(vehicle: Vehicle, inerter: Inerter, road: Track) -> QuarterCar<N> {
        let inerter = match inerter {
            Inerter::None => Across::Constant(0.0),
            Inerter::Passive { inertance } => Across::Constant(inertance),
            Inerter::Variable(v) => {
                assert!(
                    4 + v.model.slider_states() <= N,
                    "the {} model needs {} states, the car has {N}",
                    v.model.name(),
                    4 + v.model.slider_states()
                );
                Across::Flywheel(FlywheelInerter::new(v))
            }
        };
        QuarterCar { vehicle, road, inerter }
    }

    /// [e, e'] of the sliders (zeros without slider states).
    fn slider(y: &[f64; N]) -> [f64; 2] {
        [y.get(4).copied().unwrap_or(0.0), y.get(5).copied().unwrap_or(0.0)]
    }

    /// Flywheel speed omega = (2 pi / p) |z_u' - z_s'| driven by the ball-screw.
    pub fn flywheel_speed(&self, y: &[f64; N]) -> f64 {
        match self.inerter {
            Across::Constant(_) => 0.0,
            Across::Flywheel(ref f) => f.speed(y[3] - y[1]),
        }
    }

    /// b in a given mode: (2 pi / p)^2 J of the flywheel (`FlywheelInerter::inertance_of`).
    pub fn inertance(&self, y: &[f64; N], mode: SliderMode) -> f64 {
        match self.inerter {
            Across::Constant(b) => b,
            Across::Flywheel(ref f) => f.inertance_of(y[3] - y[1], Self::slider(y), mode),
        }
    }

    /// Eqs 9-10 solved for (z_s'', z_u''), the inerter's force in its model.
    pub fn accelerations(&self, t: f64, y: &[f64; N], mode: SliderMode) -> (f64, f64) {
        let (body, wheel, _, _) = self.accelerations_and_loads(t, y, mode);
        (body, wheel)
    }

    /// (z_s'', z_u'') with the inerter's coefficient b of the relative acceleration and the
    /// dynamic tyre load they come from, so a sample reads them without evaluating them again.
    fn accelerations_and_loads(&self, t: f64, y: &[f64; N], mode: SliderMode) -> (f64, f64, f64, f64) {
        let v = &self.vehicle;
        let (b, rest) = match self.inerter {
            Across::Constant(b) => (b, 0.0),
            Across::Flywheel(ref f) => f.force_terms(y[3] - y[1], Self::slider(y), mode),
        };
        let suspension = v.suspension_stiffness * (y[2] - y[0]) + v.suspension_damping * (y[3] - y[1]) + rest;
        let tire = self.dynamic_tire_load(t, y);
        let (body, wheel) = two_masses(v, b, suspension, tire);
        (body, wheel, b, tire)
    }

    pub fn dynamic_tire_load(&self, t: f64, y: &[f64; N]) -> f64 {
        self.vehicle.tire_stiffness * (self.road.displacement(t) - y[2])
    }
}

impl<const N: usize> HybridSystem<N> for QuarterCar<N> {
    type Mode = SliderMode;

    fn mode(&self, _t: f64, y: &[f64; N]) -> SliderMode {
        match self.inerter {
            Across::Flywheel(ref f) => f.mode(y[3] - y[1], Self::slider(y)),
            Across::Constant(_) => SliderMode::Free,
        }
    }

    fn derivative(&self, t: f64, y: &[f64; N], mode: SliderMode) -> [f64; N] {
        let (body, wheel) = self.accelerations(t, y, mode);
        let mut dy = [0.0; N];
        dy[..4].copy_from_slice(&[y[1], body, y[3], wheel]);
        if let (Across::Flywheel(ref f), Some(rates)) = (&self.inerter, dy.get_mut(4..6)) {
            rates.copy_from_slice(&f.slider_rates(y[3] - y[1], Self::slider(y), mode));
        }
        dy
    }

    fn switching(&self, _t: f64, y: &[f64; N], mode: SliderMode) -> f64 {
        match self.inerter {
            Across::Constant(_) => 1.0,
            Across::Flywheel(ref f) => f.switching(y[3] - y[1], Self::slider(y), mode),
        }
    }

    fn next_kink(&self, t: f64) -> f64 {
        self.road.next_kink(t)
    }

    fn reset(&self, _t: f64, y: &[f64; N], mode: SliderMode) -> [f64; N] {
        let mut out = *y;
        if let (Across::Flywheel(ref f), Some(slider)) = (&self.inerter, out.get_mut(4..6)) {
            slider.copy_from_slice(&f.impact(Self::slider(y), mode));
        }
        out
    }
}

/// How many simulations this process has started: every one belongs to a planned task, so a
/// run whose tasks are all cached starts none, whatever its reports need.
static SIMULATIONS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

pub fn simulations_started() -> u64 {
    SIMULATIONS.load(std::sync::atomic::Ordering::Relaxed)
}

/// Runs one simulation from rest (all states zero, the road stepping up at t = 0), its samples
/// held whole: [`simulate_chunks`] into columns.
pub fn simulate(sim: &Simulation) -> Result<Response, SimulationError> {
    simulate_with(sim, Solver::Auto)
}

/// Which solver runs a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// The exact discretisation where it covers the car and the road ([`supports_exact`]),
    /// the adaptive solver elsewhere.
    Auto,
    /// The adaptive solver (model::ode) always, at the simulation's tolerances, with the pair
    /// the tolerance chooses: for comparison.
    Adaptive,
    /// The adaptive solver with this pair.
    Pair(ode::Method),
}

/// [`simulate`] with the solver chosen.
pub fn simulate_with(sim: &Simulation, solver: Solver) -> Result<Response, SimulationError> {
    let mut out = Response::default();
    // The whole run is one chunk, recorded straight into the columns returned (no copy).
    let rows = sim.sample_count();
    let outcome = simulate_in_chunks(sim, solver, rows, &mut |chunk: &mut Samples| {
        if out.samples.is_empty() {
            std::mem::swap(&mut out.samples, chunk);
        } else {
            for (column, values) in out.samples.columns_mut().into_iter().zip(chunk.columns()) {
                column.extend_from_slice(values);
            }
        }
        Ok(())
    })?;
    out.stats = outcome.stats;
    out.warnings = outcome.warnings;
    Ok(out)
}

/// Runs one simulation from rest, handing its samples to `sink` in order, [`CHUNK_ROWS`] at a
/// time (the last chunk shorter): the one path of every simulation, whose memory does not
/// grow with its length. A sink's error ends the run with [`SimulationError::Output`].
pub fn simulate_chunks(
    sim: &Simulation,
    sink: &mut dyn FnMut(&Samples) -> Result<(), String>,
) -> Result<Outcome, SimulationError> {
    simulate_chunks_with(sim, Solver::Auto, sink)
}

/// [`simulate_chunks`] with the solver chosen.
pub fn simulate_chunks_with(
    sim: &Simulation,
    solver: Solver,
    sink: &mut dyn FnMut(&Samples) -> Result<(), String>,
) -> Result<Outcome, SimulationError> {
    simulate_in_chunks(sim, solver, CHUNK_ROWS, &mut |chunk: &mut Samples| sink(chunk))
}

/// [`simulate_chunks_with`] in chunks of `rows`, the sink free to take a chunk's columns
/// (the recorder clears what it is handed back and fills it again).
fn simulate_in_chunks(
    sim: &Simulation,
    solver: Solver,
    rows: usize,
    sink: &mut dyn FnMut(&mut Samples) -> Result<(), String>,
) -> Result<Outcome, SimulationError> {
    SIMULATIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    sim.vehicle.check().map_err(SimulationError::Invalid)?;
    if let Some((field, message)) = sim.settings_error() {
        return Err(SimulationError::Invalid(format!("{field} {message}")));
    }
    let warnings = match sim.inerter {
        Inerter::None => Vec::new(),
        Inerter::Passive { inertance } => {
            if !(inertance.is_finite() && inertance >= 0.0) {
                return Err(SimulationError::Invalid(format!(
                    "passive inertance must be >= 0 kg, got {inertance}"
                )));
            }
            Vec::new()
        }
        Inerter::Variable(v) => v.check().map_err(SimulationError::Invalid)?,
    };
    let track = sim.road.track(sim.duration).map_err(|e| SimulationError::Invalid(e.to_string()))?;
    let times = ode::Uniform { count: sim.sample_count(), rate: sim.sample_rate };
    // A linear car (no variable inerter) on a road model::exact covers is solved exactly; its
    // A and B are read off the same car on level roads at 0 m and 1 m.
    let exact = solver == Solver::Auto && supports_exact(sim, &track);
    if let Some(strut) = &sim.strut {
        let car = |road| {
            super::strut_car::StrutCar::new(sim.vehicle, strut, road)
                .map_err(|e| SimulationError::Invalid(format!("strut: {e}")))
        };
        let system = if exact {
            Some(LinearSystem::probe(&car(Track::Level(0.0))?, &car(Track::Level(1.0))?))
        } else {
            None
        };
        let car = car(track)?;
        let exact = system.as_ref().and_then(|s| Discretisation::new(s, car.road(), times.rate));
        return record(&car, exact, solver, times, &sim.tolerances, warnings, rows, sink);
    }
    match sim.inerter {
        Inerter::Variable(v) if v.model.slider_states() > 0 => record(
            &QuarterCar::<6>::new(sim.vehicle, sim.inerter, track),
            None,
            solver,
            times,
            &sim.tolerances,
            warnings,
            rows,
            sink,
        ),
        _ => {
            let car = |road| QuarterCar::<4>::new(sim.vehicle, sim.inerter, road);
            let system = exact.then(|| LinearSystem::probe(&car(Track::Level(0.0)), &car(Track::Level(1.0))));
            let car = car(track);
            let exact = system.as_ref().and_then(|s| Discretisation::new(s, &car.road, times.rate));
            record(&car, exact, solver, times, &sim.tolerances, warnings, rows, sink)
        }
    }
}

/// Whether `sim` is solved by its exact discretisation (model::exact): a car without the
/// variable inerter, on any road but a sweep. Otherwise the adaptive solver (model::ode).
pub fn supports_exact(sim: &Simulation, track: &Track) -> bool {
    let linear = match &sim.strut {
        Some(strut) => !strut.has_variable_inerter(),
        None => !matches!(sim.inerter, Inerter::Variable(_)),
    };
    linear && super::exact::supports(track)
}

impl<const N: usize> Signals<N> for QuarterCar<N> {
    fn signals(&self, t: f64, y: &[f64; N], mode: SliderMode) -> [f64; 5] {
        let (body, _, coefficient, tire) = self.accelerations_and_loads(t, y, mode);
        // The force's coefficient is the flywheel's b except in the momentum model.
        let b = match self.inerter {
            Across::Flywheel(ref f) if f.model() != VariableModel::QuasiStatic => self.inertance(y, mode),
            _ => coefficient,
        };
        [body, tire, y[0] - y[2], b, self.flywheel_speed(y)]
    }
}

/// Integrates `car` from rest, handing its signals at each sample time to `sink` `rows` at a
/// time. After a sink error the solver runs on to its end (the sample callback cannot stop it)
/// but nothing more is handed over.
#[allow(clippy::too_many_arguments)] // one call per state size, each with its car
fn record<const N: usize, S: Signals<N>>(
    car: &S,
    exact: Option<Discretisation<'_, N>>,
    solver: Solver,
    times: ode::Uniform,
    tolerances: &Tolerances,
    warnings: Vec<GeometryWarning>,
    rows: usize,
    sink: &mut dyn FnMut(&mut Samples) -> Result<(), String>,
) -> Result<Outcome, SimulationError> {
    let mut chunk = Samples::with_capacity(times.count.min(rows));
    let mut failed: Option<String> = None;
    let mut on_sample = |t: f64, y: &[f64; N], mode: SliderMode| {
        if failed.is_some() {
            return;
        }
        let [body, tire, travel, b, omega] = car.signals(t, y, mode);
        chunk.time.push(t);
        chunk.body_acceleration.push(body);
        chunk.dynamic_tire_load.push(tire);
        chunk.suspension_travel.push(travel);
        chunk.inertance.push(b);
        chunk.flywheel_speed.push(omega);
        if chunk.len() == rows {
            failed = sink(&mut chunk).err();
            chunk.clear();
        }
    };
    let stats = match exact {
        Some(exact) => exact.integrate([0.0; N], &times, |t, y| on_sample(t, y, SliderMode::Free))?,
        None => {
            let method = match solver {
                Solver::Pair(method) => method,
                _ => ode::Method::for_tolerance(tolerances.rtol),
            };
            ode::integrate_with(method, car, 0.0, [0.0; N], &times, tolerances, &mut on_sample)?
        }
    };
    if failed.is_none() && !chunk.is_empty() {
        failed = sink(&mut chunk).err();
    }
    match failed {
        Some(why) => Err(SimulationError::Output(why)),
        None => Ok(Outcome { stats, warnings }),
    }
}
