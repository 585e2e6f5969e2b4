//! The quarter car with a linear strut as a state-space system: frequency responses, modes
//! (eigenvalues) and the H2 measures J1, J3, J5 of Smith & Wang (2004).
//!
//! **The strut as an LTI map.** Each subnetwork is held as `F = e dv/dt + d v + c.x`,
//! `x' = A x + b v` from its relative velocity v to its force F (an admittance), or the same
//! shape from force to velocity (an impedance). Parallel nodes stack admittances, series nodes
//! stack impedances, and one form turns into the other by inverting the map (three cases, by
//! which term leads; a passive network's admittance has relative degree -1, 0 or 1, Smith 2002).
//! Same-kind elements side by side are merged first (two parallel springs are one spring), so
//! the realisation has one state per independent spring deflection and inerter velocity, and no
//! spurious mode at rest. A network whose realisation is not asymptotically stable is refused.
//!
//! **The car** (Eqs 9-10 with the strut in place of k, c, b): states
//! `[z_s - z_g, z_u - z_g, z_s', z_u', x]`, input the road velocity w = z_g'. The strut's `e`
//! (an inerter straight across the masses) enters the mass matrix as the paper's b does:
//!
//! ```text
//! [ m_s + e    -e    ] [z_s'']   [ F            ]      F = d (z_u' - z_s') + c.x
//! [   -e     m_u + e ] [z_u''] = [ -F - k_t q_u ]      q_u = z_u - z_g
//! ```
//!
//! Outputs: body acceleration z_s'', dynamic tyre load k_t (z_g - z_u), suspension travel
//! z_s - z_u (the time model's signs). Relative coordinates keep every state decaying, so the
//! H2 norm from road velocity is finite.
//!
//! **H2.** ||T||_2^2 = (1/2 pi) integral |T(j w)|^2 dw = tr(C P C^T) with A P + P A^T + B B^T = 0
//! (the controllability Gramian), solved on A's real Schur form (Bartels & Stewart 1972).
//! Smith & Wang's road: velocity white noise of two-sided spectral density 2 pi kappa V, and
//! J = 2 pi sqrt(kappa V) ||T_{w -> y}||_2 for y = body acceleration (J1), dynamic tyre load (J3),
//! suspension travel (J5).

use super::comfort::wk_gain;
use super::road::iso8608::{displacement_psd, RandomRoad};
use super::strut::{Element, Strut, StrutError, Suspension};
use super::vehicle::{Inerter, Vehicle};
use nalgebra::{Complex, DMatrix, DVector, Dyn, Matrix4, Schur, Vector4};
use std::f64::consts::PI;

/// Smith & Wang's road roughness default [m^3/cycle].
pub const DEFAULT_KAPPA: f64 = 5e-7;
/// Smith & Wang's speed default [m/s].
pub const DEFAULT_SPEED: f64 = 25.0;

/// The largest road roughness of the H2 measures [m^3/cycle]: far above ISO 8608's class H
/// (kappa = Gd(n0) n0^2 = 1.6e-4 for a road velocity of white spectrum).
pub const MAX_KAPPA: f64 = 1e-3;

/// The H2 measures' `kappa` and `speed`, as the spec and the CLI check them: positive, the
/// roughness at most [`MAX_KAPPA`] and the speed a road's (`road::MAX_SPEED`); beyond, J is
/// no road's, or overflows. Errors: (the key, why).
pub fn check_h2_road(kappa: f64, speed: f64) -> Result<(), (&'static str, String)> {
    let max_speed = crate::model::road::MAX_SPEED;
    if !(kappa.is_finite() && kappa > 0.0 && kappa <= MAX_KAPPA) {
        return Err(("kappa", format!("must be > 0 and at most {MAX_KAPPA} m^3/cycle, got {kappa}")));
    }
    if !(speed.is_finite() && speed > 0.0 && speed <= max_speed) {
        return Err(("speed", format!("must be > 0 and at most {max_speed} m/s, got {speed}")));
    }
    Ok(())
}

/// The largest strut realisation accepted (internal states).
pub const MAX_STRUT_STATES: usize = 16;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearError {
    #[error(transparent)]
    Strut(#[from] StrutError),
    #[error("the variable inerter is non-linear: its frequency response is a describing function, found by simulation")]
    NonLinear,
    #[error("the strut needs {0} internal states; at most {MAX_STRUT_STATES} are supported")]
    TooLarge(usize),
    #[error("the strut's admittance has relative degree 2 or more, which no passive network has")]
    Improper,
    #[error("the coupled system is not asymptotically stable (a mode at {frequency} Hz has damping ratio {damping_ratio}): {why}")]
    NotStable { frequency: f64, damping_ratio: f64, why: &'static str },
    #[error("the linear model's numbers are past floating point (eigenvalues lost in rounding, or H2 measures not finite): an input is beyond what it can compute with")]
    NotFinite,
    #[error("vehicle: {0}")]
    Vehicle(String),
    #[error("the response to the random road: {0}")]
    Random(String),
}

/// A subnetwork as an LTI map from in to out: out = e in' + d in + c.x, x' = a x + b in.
#[derive(Debug, Clone)]
struct Form {
    a: DMatrix<f64>,
    b: DVector<f64>,
    c: DVector<f64>,
    d: f64,
    e: f64,
}

impl Form {
    fn gain(d: f64, e: f64) -> Form {
        Form { a: DMatrix::zeros(0, 0), b: DVector::zeros(0), c: DVector::zeros(0), d, e }
    }

    /// One state: out = c x, x' = b in (an integrator).
    fn integrator(b: f64, c: f64) -> Form {
        Form {
            a: DMatrix::zeros(1, 1),
            b: DVector::from_element(1, b),
            c: DVector::from_element(1, c),
            d: 0.0,
            e: 0.0,
        }
    }

    fn states(&self) -> usize {
        self.b.len()
    }

    /// Maps driven by the same input whose outputs add.
    fn sum(forms: Vec<Form>) -> Form {
        let n: usize = forms.iter().map(Form::states).sum();
        let mut out =
            Form { a: DMatrix::zeros(n, n), b: DVector::zeros(n), c: DVector::zeros(n), d: 0.0, e: 0.0 };
        let mut at = 0;
        for f in forms {
            let m = f.states();
            out.a.view_mut((at, at), (m, m)).copy_from(&f.a);
            out.b.rows_mut(at, m).copy_from(&f.b);
            out.c.rows_mut(at, m).copy_from(&f.c);
            out.d += f.d;
            out.e += f.e;
            at += m;
        }
        out
    }

    /// The inverse map (in from out).
    fn invert(&self) -> Result<Form, LinearError> {
        let n = self.states();
        if self.e != 0.0 {
            // in' = (out - d in - c.x) / e: `in` becomes a state, the output.
            let mut a = DMatrix::zeros(n + 1, n + 1);
            a.view_mut((0, 0), (n, n)).copy_from(&self.a);
            a.view_mut((0, n), (n, 1)).copy_from(&self.b);
            for j in 0..n {
                a[(n, j)] = -self.c[j] / self.e;
            }
            a[(n, n)] = -self.d / self.e;
            let mut b = DVector::zeros(n + 1);
            b[n] = 1.0 / self.e;
            let mut c = DVector::zeros(n + 1);
            c[n] = 1.0;
            return Ok(Form { a, b, c, d: 0.0, e: 0.0 });
        }
        if self.d != 0.0 {
            let d = self.d;
            let a = &self.a - &self.b * self.c.transpose() / d;
            return Ok(Form { a, b: &self.b / d, c: -&self.c / d, d: 1.0 / d, e: 0.0 });
        }
        // out = c.x, so out' = c.A x + (c.b) in: in = (out' - c.A x)/(c.b). The state keeps to the
        // hyperplane c.z = 0 after the shift z = x - b out/(c.b); Q spans it (Householder).
        let cb = self.c.dot(&self.b);
        if n == 0 || cb == 0.0 {
            return Err(LinearError::Improper);
        }
        let projector = DMatrix::identity(n, n) - &self.b * self.c.transpose() / cb;
        let q = null_space_of_row(&self.c);
        let pa = &projector * &self.a;
        let ca = self.a.transpose() * &self.c;
        let a = q.transpose() * &pa * &q;
        let b = q.transpose() * (&pa * &self.b) / cb;
        let c = -(q.transpose() * &ca) / cb;
        let d = -ca.dot(&self.b) / (cb * cb);
        Ok(Form { a, b, c, d, e: 1.0 / cb })
    }
}

/// An orthonormal basis (n x (n-1)) of the vectors orthogonal to `row`.
fn null_space_of_row(row: &DVector<f64>) -> DMatrix<f64> {
    let n = row.len();
    let norm = row.norm();
    let mut u = row / norm;
    // Reflect e_1 onto the row's direction; the other columns span its complement.
    let sign = if u[0] >= 0.0 { 1.0 } else { -1.0 };
    u[0] += sign;
    let h = DMatrix::identity(n, n) - &u * u.transpose() * (2.0 / u.norm_squared());
    h.columns(1, n - 1).into_owned()
}

/// What a [`Form`] will be, counted without its matrices: states, and whether `e` and `d`
/// are nonzero (they decide how [`Form::invert`] changes the count).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Shape {
    states: usize,
    e: bool,
    d: bool,
}

impl Shape {
    fn sum(shapes: impl Iterator<Item = Shape>) -> Shape {
        shapes.fold(Shape { states: 0, e: false, d: false }, |a, b| Shape {
            states: a.states + b.states,
            e: a.e || b.e,
            d: a.d || b.d,
        })
    }

    /// As [`Form::invert`]: `in` becomes a state when e != 0; the count is kept when d != 0;
    /// else one state is taken up by the constraint c.x = out (and e becomes 1/(c.b)). The
    /// last case's `d` is not known from the shape, but it is never read: a form whose e is
    /// nonzero, or any sum it enters, inverts by the first case.
    fn inverted(self) -> Shape {
        if self.e {
            Shape { states: self.states + 1, e: false, d: false }
        } else if self.d {
            Shape { states: self.states, e: false, d: true }
        } else {
            Shape { states: self.states.saturating_sub(1), e: true, d: true }
        }
    }
}

/// A linear network reduced for realisation: zero elements open, same kinds merged, nested
/// combinators of one kind flattened.
#[derive(Debug, Clone, PartialEq)]
enum Net {
    Spring(f64),
    Damper(f64),
    Inerter(f64),
    Parallel(Vec<Net>),
    Series(Vec<Net>),
}

impl Net {
    /// `None` for a node that passes no force.
    fn of(strut: &Strut) -> Result<Option<Net>, LinearError> {
        let leaf = |x: f64, f: fn(f64) -> Net| Ok((x != 0.0).then(|| f(x)));
        match &strut.element {
            Element::Spring(k) => leaf(*k, Net::Spring),
            Element::Damper(c) => leaf(*c, Net::Damper),
            Element::Inerter(b) => leaf(*b, Net::Inerter),
            Element::VariableInerter(_) => Err(LinearError::NonLinear),
            Element::Parallel(children) => {
                let mut kept = Vec::new();
                for child in children {
                    match Net::of(child)? {
                        Some(Net::Parallel(inner)) => kept.extend(inner),
                        Some(n) => kept.push(n),
                        None => {}
                    }
                }
                Ok(Net::merged(kept, true))
            }
            Element::Series(children) => {
                let mut kept = Vec::new();
                for child in children {
                    match Net::of(child)? {
                        Some(Net::Series(inner)) => kept.extend(inner),
                        Some(n) => kept.push(n),
                        None => return Ok(None),
                    }
                }
                Ok(Net::merged(kept, false))
            }
        }
    }

    /// Same-kind elements of a parallel (values add) or series (reciprocals add) node as one.
    fn merged(nodes: Vec<Net>, parallel: bool) -> Option<Net> {
        let combine = |a: f64, b: f64| if parallel { a + b } else { 1.0 / (1.0 / a + 1.0 / b) };
        // A damper in parallel adds c, an inerter b, a spring k; in series reciprocals add.
        let mut out: Vec<Net> = Vec::new();
        for n in nodes {
            let merged = out.iter_mut().find_map(|m| match (m, &n) {
                (Net::Spring(a), Net::Spring(b))
                | (Net::Damper(a), Net::Damper(b))
                | (Net::Inerter(a), Net::Inerter(b)) => {
                    *a = combine(*a, *b);
                    Some(())
                }
                _ => None,
            });
            if merged.is_none() {
                out.push(n);
            }
        }
        match out.len() {
            0 => None,
            1 => out.pop(),
            _ if parallel => Some(Net::Parallel(out)),
            _ => Some(Net::Series(out)),
        }
    }

    /// The shape of [`Net::admittance`]'s form without building it: its states, and whether
    /// its feed-throughs `e` and `d` are nonzero. Every element of a passive network is
    /// positive, so a sum's `e` (`d`) is nonzero exactly when one of its terms' is.
    fn admittance_shape(&self) -> Shape {
        match self {
            Net::Spring(_) => Shape { states: 1, e: false, d: false },
            Net::Damper(_) => Shape { states: 0, e: false, d: true },
            Net::Inerter(_) => Shape { states: 0, e: true, d: false },
            Net::Parallel(children) => Shape::sum(children.iter().map(Net::admittance_shape)),
            Net::Series(_) => self.impedance_shape().inverted(),
        }
    }

    /// The shape of [`Net::impedance`]'s form, as [`Net::admittance_shape`].
    fn impedance_shape(&self) -> Shape {
        match self {
            Net::Spring(_) => Shape { states: 0, e: true, d: false },
            Net::Damper(_) => Shape { states: 0, e: false, d: true },
            Net::Inerter(_) => Shape { states: 1, e: false, d: false },
            Net::Series(children) => Shape::sum(children.iter().map(Net::impedance_shape)),
            Net::Parallel(_) => self.admittance_shape().inverted(),
        }
    }

    /// Force from relative velocity: spring k/s, damper c, inerter b s.
    fn admittance(&self) -> Result<Form, LinearError> {
        match self {
            Net::Spring(k) => Ok(Form::integrator(1.0, *k)),
            Net::Damper(c) => Ok(Form::gain(*c, 0.0)),
            Net::Inerter(b) => Ok(Form::gain(0.0, *b)),
            Net::Parallel(children) => {
                Ok(Form::sum(children.iter().map(Net::admittance).collect::<Result<_, _>>()?))
            }
            Net::Series(_) => self.impedance()?.invert(),
        }
    }

    /// Relative velocity from force: spring s/k, damper 1/c, inerter 1/(b s) (state: its velocity).
    fn impedance(&self) -> Result<Form, LinearError> {
        match self {
            Net::Spring(k) => Ok(Form::gain(0.0, 1.0 / k)),
            Net::Damper(c) => Ok(Form::gain(1.0 / c, 0.0)),
            Net::Inerter(b) => Ok(Form::integrator(1.0 / b, 1.0)),
            Net::Series(children) => {
                Ok(Form::sum(children.iter().map(Net::impedance).collect::<Result<_, _>>()?))
            }
            Net::Parallel(_) => self.admittance()?.invert(),
        }
    }
}

/// The strut realised: F = e dv/dt + d v + c.x, x' = A x + b v, v = z_u' - z_s'.
#[derive(Debug, Clone)]
pub struct StrutRealisation {
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub c: DVector<f64>,
    pub d: f64,
    pub e: f64,
}

impl StrutRealisation {
    /// Realises a linear strut (errors: a variable inerter, no static stiffness, decoupled).
    pub fn of(strut: &Strut) -> Result<StrutRealisation, LinearError> {
        strut.check()?;
        let net = Net::of(strut)?.ok_or(StrutError::Decoupled)?;
        // Counted before any matrix is built: n states cost n² numbers at once (21,000
        // branches asked for 3.5 GB).
        let states = net.admittance_shape().states;
        if states > MAX_STRUT_STATES {
            return Err(LinearError::TooLarge(states));
        }
        let f = net.admittance()?;
        debug_assert_eq!(f.states(), states);
        Ok(StrutRealisation { a: f.a, b: f.b, c: f.c, d: f.d, e: f.e })
    }

    pub fn states(&self) -> usize {
        self.b.len()
    }

    /// h with h^T a = 0, when a is singular (smallest singular value at most 1e-10 of the
    /// largest): the combination h.x of the states that only the relative velocity moves. A
    /// strut with static stiffness has one (its spring deflections, Y(s) ~ k/s at rest).
    pub(crate) fn constant_combination(&self) -> Option<DVector<f64>> {
        if self.states() == 0 {
            return None;
        }
        let svd = self.a.transpose().svd(false, true);
        let v_t = svd.v_t?;
        let (k, smallest) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold((0, f64::INFINITY), |m, (i, &x)| if x < m.1 { (i, x) } else { m });
        let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
        if smallest.is_nan() || smallest > 1e-10 * largest {
            return None;
        }
        Some(v_t.row(k).transpose())
    }
}

/// A real eigenvalue lambda of the coupled system: a motion that decays as e^(lambda t)
/// without oscillating (a series damper's, for instance), said by its time constant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RealPole {
    /// lambda [1/s].
    pub eigenvalue: f64,
    /// -1 / lambda [s]: the time in which it decays by 1/e (negative: it grows).
    pub time_constant: f64,
}

/// One mode of the coupled system: an eigenvalue pair (or a real eigenvalue).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Undamped natural frequency |lambda| / (2 pi) [Hz].
    pub frequency: f64,
    /// -Re(lambda) / |lambda|; 1 for a real eigenvalue (an overdamped, non-oscillating mode).
    pub damping_ratio: f64,
}

/// Smith & Wang's H2 measures.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct H2 {
    /// Body acceleration [m/s^2].
    #[serde(rename = "J1")]
    pub j1: f64,
    /// Dynamic tyre load [N].
    #[serde(rename = "J3")]
    pub j3: f64,
    /// Suspension travel [m].
    #[serde(rename = "J5")]
    pub j5: f64,
}

/// Gains of one frequency, per unit road displacement (complex: magnitude and phase).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyPoint {
    /// [Hz]
    pub frequency: f64,
    /// [m/s^2 per m]
    pub body_acceleration: Complex<f64>,
    /// [N per m]
    pub dynamic_tire_load: Complex<f64>,
    /// [m per m]
    pub suspension_travel: Complex<f64>,
}

/// The signals, in the order of [`LinearQuarterCar::outputs`] (`quantity::SIGNALS` order).
pub const OUTPUTS: [&str; 3] = ["body_acceleration", "dynamic_tire_load", "suspension_travel"];

/// The linear quarter car: x' = A x + B w (w road velocity), y_i = C_i x.
#[derive(Debug, Clone)]
pub struct LinearQuarterCar {
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    /// Rows for body acceleration, dynamic tyre load, suspension travel.
    pub outputs: [DVector<f64>; 3],
}

impl LinearQuarterCar {
    /// The paper's layout with a constant inerter (none: b = 0) and the vehicle's k and c.
    pub fn with_inerter(vehicle: &Vehicle, inerter: &Inerter) -> Result<LinearQuarterCar, LinearError> {
        let b = match inerter {
            Inerter::None => 0.0,
            Inerter::Passive { inertance } => *inertance,
            Inerter::Variable { .. } => return Err(LinearError::NonLinear),
        };
        let strut = Strut::parallel_layout(vehicle.suspension_stiffness, vehicle.suspension_damping, b);
        LinearQuarterCar::with_strut(vehicle, &strut)
    }

    /// The car with `strut` between the masses (the vehicle's k and c are not used).
    pub fn with_strut(vehicle: &Vehicle, strut: &Strut) -> Result<LinearQuarterCar, LinearError> {
        vehicle.check().map_err(LinearError::Vehicle)?;
        let s = StrutRealisation::of(strut)?;
        let m = s.states();
        let n = 4 + m;
        let (ms, mu, kt) = (vehicle.sprung_mass, vehicle.unsprung_mass, vehicle.tire_stiffness);
        // Indices: q_s, q_u, v_s, v_u, then the strut's states.
        const QS: usize = 0;
        const QU: usize = 1;
        const VS: usize = 2;
        const VU: usize = 3;
        // F and the tyre force as rows over the state.
        let mut force = DVector::zeros(n);
        force[VU] = s.d;
        force[VS] = -s.d;
        force.rows_mut(4, m).copy_from(&s.c);
        let mut tire = DVector::zeros(n);
        tire[QU] = -kt;
        // Inverse of the mass matrix [[ms+e, -e], [-e, mu+e]].
        let det = ms * mu + s.e * (ms + mu);
        let (i11, i12, i22) = ((mu + s.e) / det, s.e / det, (ms + s.e) / det);
        let body = &force * i11 + (-&force + &tire) * i12;
        let wheel = &force * i12 + (-&force + &tire) * i22;
        let mut a = DMatrix::zeros(n, n);
        a[(QS, VS)] = 1.0;
        a[(QU, VU)] = 1.0;
        a.row_mut(VS).copy_from(&body.transpose());
        a.row_mut(VU).copy_from(&wheel.transpose());
        a.view_mut((4, 4), (m, m)).copy_from(&s.a);
        for i in 0..m {
            a[(4 + i, VU)] += s.b[i];
            a[(4 + i, VS)] -= s.b[i];
        }
        let mut b = DVector::zeros(n);
        b[QS] = -1.0;
        b[QU] = -1.0;
        let mut travel = DVector::zeros(n);
        travel[QS] = 1.0;
        travel[QU] = -1.0;
        // The tyre force row k_t (z_g - z_u) is the dynamic tyre load itself.
        let car = LinearQuarterCar { a, b, outputs: [body, tire, travel] };
        // The strut's constant combination h.x (h^T a_s = 0) moves with q_u - q_s: since
        // x' = a_s x + b_s (v_u - v_s), g.X = (h.b_s)(q_s - q_u) + h.x is constant.
        Ok(match s.constant_combination() {
            Some(h) => {
                let hb = h.dot(&s.b);
                let mut g = vec![0.0; n];
                g[QS] = hb;
                g[QU] = -hb;
                g[4..].copy_from_slice(h.as_slice());
                car.without_rest_mode(&g)
            }
            None => car,
        })
    }

    pub fn states(&self) -> usize {
        self.b.len()
    }

    /// A combination g.X of the states that stays constant (g^T A = 0, g.B = 0: zero from
    /// rest) is a mode at rest that the road never excites. Eliminating the state with the
    /// largest |g_j| (X = P X_r on g.X = 0) leaves every response unchanged and every mode
    /// decaying: A_r = L A P, B_r = L B, C_r = C P, with L the identity without row j and P
    /// the identity without column j whose row j is -g_i / g_j.
    fn without_rest_mode(self, g: &[f64]) -> LinearQuarterCar {
        let reduce = RestModeElimination::of(g);
        LinearQuarterCar {
            a: reduce.matrix(&self.a),
            b: reduce.column(&self.b),
            outputs: self.outputs.map(|out| reduce.row(&out)),
        }
    }

    /// The real Schur form A = Q T Q^T (T quasi-upper-triangular: a 1x1 block per real
    /// eigenvalue, a 2x2 block per complex pair), shared by the modes and the Lyapunov solve;
    /// `None` when the QR iteration does not settle (an error, never a hang).
    fn schur(&self) -> Option<Schur<f64, Dyn>> {
        schur_of(&self.a)
    }

    /// Eigenvalues of A (NaN when its Schur form cannot be found).
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        match self.schur() {
            Some(schur) => schur.complex_eigenvalues().iter().copied().collect(),
            None => vec![Complex::new(f64::NAN, f64::NAN); self.states()],
        }
    }

    /// The oscillating modes (eigenvalue pairs) by rising frequency, without the real poles.
    pub fn pairs(&self) -> Vec<Mode> {
        pairs_of(&self.eigenvalues())
    }

    /// The real eigenvalues by rising |lambda| (falling time constant).
    pub fn real_poles(&self) -> Vec<RealPole> {
        real_poles_of(&self.eigenvalues())
    }

    /// The modes: oscillating ones (eigenvalue pairs) by rising frequency, then real eigenvalues
    /// by rising |lambda| (as modes of damping ratio 1, -1 if unstable, and frequency |lambda| / 2 pi:
    /// where the random-road quadrature breaks its panels). [`Self::pairs`] and
    /// [`Self::real_poles`] say them apart.
    pub fn modes(&self) -> Vec<Mode> {
        modes_of(&self.eigenvalues())
    }

    /// Gains per unit road displacement at `frequency` [Hz]: j w C (j w I - A)^-1 B.
    pub fn response(&self, frequency: f64) -> FrequencyPoint {
        let n = self.states();
        let jw = Complex::new(0.0, 2.0 * PI * frequency);
        let m = DMatrix::from_fn(n, n, |i, j| {
            let d = if i == j { jw } else { Complex::new(0.0, 0.0) };
            d - Complex::new(self.a[(i, j)], 0.0)
        });
        let rhs = DVector::from_fn(n, |i, _| Complex::new(self.b[i], 0.0) * jw);
        let x =
            m.lu().solve(&rhs).unwrap_or_else(|| DVector::from_element(n, Complex::new(f64::NAN, f64::NAN)));
        let out = |row: &DVector<f64>| (0..n).map(|i| x[i] * row[i]).sum::<Complex<f64>>();
        FrequencyPoint {
            frequency,
            body_acceleration: out(&self.outputs[0]),
            dynamic_tire_load: out(&self.outputs[1]),
            suspension_travel: out(&self.outputs[2]),
        }
    }

    /// ||T_{w -> y}||_2 of each output (road velocity to body acceleration, dynamic tyre load,
    /// suspension travel): sqrt(C P C^T), P the controllability Gramian,
    /// A P + P A^T + B B^T = 0. With A = Q T Q^T and Y = Q^T P Q the equation is
    /// T Y + Y T^T = -(Q^T B)(Q^T B)^T, solved by back substitution (Bartels & Stewart 1972):
    /// O(n^3), where the Kronecker form's LU is O(n^6), and on the Schur form the stability
    /// check needs anyway. Then C P C^T = (Q^T C)^T Y (Q^T C).
    pub fn h2_norms(&self) -> Result<[f64; 3], LinearError> {
        let schur = decaying_schur(&self.a)?;
        let (q, t) = schur.unpack();
        let qb = q.tr_mul(&self.b);
        let y = lyapunov_quasi_triangular(&t, &(-&qb * qb.transpose()), true).ok_or(SINGULAR_LYAPUNOV)?;
        Ok(self.outputs.clone().map(|c| {
            let u = q.tr_mul(&c);
            u.dot(&(&y * &u)).max(0.0).sqrt()
        }))
    }

    /// J1, J3, J5 for roughness `kappa` [m^3/cycle] at `speed` [m/s].
    pub fn h2(&self, kappa: f64, speed: f64) -> Result<H2, LinearError> {
        let [a, t, s] = self.h2_norms()?;
        let scale = 2.0 * PI * (kappa * speed).sqrt();
        let h2 = H2 { j1: scale * a, j3: scale * t, j5: scale * s };
        // Never a null or an infinity in place of a measure.
        if ![h2.j1, h2.j3, h2.j5].iter().all(|j| j.is_finite()) {
            return Err(LinearError::NotFinite);
        }
        Ok(h2)
    }
}

/// The real eigenvalues of `eig` by rising |lambda| (see [`LinearQuarterCar::real_poles`]).
pub(crate) fn real_poles_of(eig: &[Complex<f64>]) -> Vec<RealPole> {
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let tiny = 1e-9 * scale.max(1.0);
    let mut real: Vec<f64> = eig.iter().filter(|l| l.im.abs() <= tiny).map(|l| l.re).collect();
    real.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    real.into_iter().map(|re| RealPole { eigenvalue: re, time_constant: -1.0 / re }).collect()
}

/// The oscillating modes of eigenvalues `eig` (see [`LinearQuarterCar::pairs`]).
pub(crate) fn pairs_of(eig: &[Complex<f64>]) -> Vec<Mode> {
    // `modes_of` lists the real eigenvalues last, by the same test of what is real.
    let mut modes = modes_of(eig);
    modes.truncate(modes.len().saturating_sub(real_poles_of(eig).len()));
    modes
}

/// The modes of eigenvalues `eig` (see [`LinearQuarterCar::modes`]).
pub(crate) fn modes_of(eig: &[Complex<f64>]) -> Vec<Mode> {
    let mode = |l: Complex<f64>| {
        let r = l.norm();
        Mode { frequency: r / (2.0 * PI), damping_ratio: if r > 0.0 { -l.re / r } else { 0.0 } }
    };
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let tiny = 1e-9 * scale.max(1.0);
    let mut oscillating: Vec<Mode> = eig.iter().filter(|l| l.im > tiny).map(|&l| mode(l)).collect();
    let mut real: Vec<Mode> = eig
        .iter()
        .filter(|l| l.im.abs() <= tiny)
        .map(|&l| Mode { damping_ratio: if l.re < 0.0 { 1.0 } else { -1.0 }, ..mode(l) })
        .collect();
    oscillating.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    real.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    oscillating.extend(real);
    oscillating
}

/// The elimination of one state on a constant combination g.X = 0 (see
/// [`LinearQuarterCar::without_rest_mode`]): X = P X_r, P the identity without column j whose
/// row j is -g_i / g_j, j the state of largest |g_j|.
pub(crate) struct RestModeElimination {
    j: usize,
    keep: Vec<usize>,
    ratio: Vec<f64>,
}

impl RestModeElimination {
    pub(crate) fn of(g: &[f64]) -> RestModeElimination {
        let n = g.len();
        let j = (0..n).fold(0, |best, i| if g[i].abs() > g[best].abs() { i } else { best });
        let keep: Vec<usize> = (0..n).filter(|&i| i != j).collect();
        let ratio: Vec<f64> = keep.iter().map(|&i| -g[i] / g[j]).collect();
        RestModeElimination { j, keep, ratio }
    }

    /// L A P.
    pub(crate) fn matrix(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        let (keep, j, ratio) = (&self.keep, self.j, &self.ratio);
        DMatrix::from_fn(keep.len(), keep.len(), |r, c| a[(keep[r], keep[c])] + a[(keep[r], j)] * ratio[c])
    }

    /// L B: an input column.
    pub(crate) fn column(&self, b: &DVector<f64>) -> DVector<f64> {
        DVector::from_fn(self.keep.len(), |r, _| b[self.keep[r]])
    }

    /// C P: an output row (or another constant combination, to be eliminated next).
    pub(crate) fn row(&self, out: &DVector<f64>) -> DVector<f64> {
        DVector::from_fn(self.keep.len(), |c, _| out[self.keep[c]] + out[self.j] * self.ratio[c])
    }
}

/// QR sweeps allowed per state for the Schur form (LAPACK allows 30 per eigenvalue).
const SCHUR_SWEEPS_PER_STATE: usize = 100;

/// The real Schur form A = Q T Q^T; `None` when the QR iteration does not settle.
pub(crate) fn schur_of(a: &DMatrix<f64>) -> Option<Schur<f64, Dyn>> {
    Schur::try_new(a.clone(), f64::EPSILON, SCHUR_SWEEPS_PER_STATE * a.nrows().max(1))
}

/// The error of a Lyapunov or Sylvester equation with a singular block.
pub(crate) const SINGULAR_LYAPUNOV: LinearError = LinearError::NotStable {
    frequency: f64::NAN,
    damping_ratio: f64::NAN,
    why: "the Lyapunov equation is singular",
};

/// A's Schur form when every mode decays (an H2 norm is finite), else why not.
pub(crate) fn decaying_schur(a: &DMatrix<f64>) -> Result<Schur<f64, Dyn>, LinearError> {
    let Some(schur) = schur_of(a) else {
        let why = "the QR iteration for its eigenvalues did not settle";
        return Err(LinearError::NotStable { frequency: f64::NAN, damping_ratio: f64::NAN, why });
    };
    // Eigenvalues are found to within about EPSILON ||A||: one no larger than that is
    // rounding, not a mode (a 1e300 spring beside the car's 1e4 s^-2).
    let resolution = 1e3 * f64::EPSILON * a.norm();
    for &l in schur.complex_eigenvalues().iter() {
        let r = l.norm();
        if !(l.re.is_finite() && l.im.is_finite() && resolution.is_finite()) || r <= resolution {
            // Not a mode that fails to decay: numbers past floating point.
            return Err(LinearError::NotFinite);
        }
        if l.re >= -1e-9 * r.max(1.0) {
            let damping_ratio = if r > 0.0 { -l.re / r } else { 0.0 };
            let why = "a mode that does not decay has an infinite H2 norm (is the damping zero?)";
            return Err(LinearError::NotStable { frequency: r / (2.0 * PI), damping_ratio, why });
        }
    }
    Ok(schur)
}

/// The diagonal blocks of a quasi-upper-triangular T: (first row, size 1 or 2).
fn diagonal_blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && t[(i + 1, i)] != 0.0 { 2 } else { 1 };
        blocks.push((i, size));
        i += size;
    }
    blocks
}

/// Y with T Y + Y T^T = F, T quasi-upper-triangular (Bartels & Stewart 1972). Block (i, j)
/// needs only blocks below it in its column and right of it in its row, so the blocks are
/// solved from the bottom right, each a Sylvester equation T_ii X + X T_jj^T = R of at most 4
/// unknowns. With F `symmetric` so is Y: only blocks i >= j are solved and (j, i) is X^T.
/// `None` when a block is singular (eigenvalues with l_i + l_j = 0: no decaying system has them).
pub(crate) fn lyapunov_quasi_triangular(
    t: &DMatrix<f64>,
    f: &DMatrix<f64>,
    symmetric: bool,
) -> Option<DMatrix<f64>> {
    let n = t.nrows();
    let blocks = diagonal_blocks(t);
    let mut y = DMatrix::zeros(n, n);
    for (bi, &(r0, p)) in blocks.iter().enumerate().rev() {
        let columns = if symmetric { &blocks[..=bi] } else { &blocks[..] };
        for &(c0, q) in columns.iter().rev() {
            // R = F_ij - sum_{k past block i} T_ik Y_kj - sum_{l past block j} Y_il T_jl^T.
            let mut rhs = [0.0; 4];
            for a in 0..p {
                for b in 0..q {
                    let (r, c) = (r0 + a, c0 + b);
                    let mut v = f[(r, c)];
                    for k in r0 + p..n {
                        v -= t[(r, k)] * y[(k, c)];
                    }
                    for l in c0 + q..n {
                        v -= y[(r, l)] * t[(c, l)];
                    }
                    rhs[a + p * b] = v;
                }
            }
            // (I_q (x) T_ii + T_jj (x) I_p) vec(X) = vec(R), column-major vec; the rows and
            // columns past p q are the identity's (their unknowns 0), so one fixed-size LU
            // (no allocation) serves every block size.
            let mut m = Matrix4::identity();
            for a in 0..p {
                for b in 0..q {
                    let row = a + p * b;
                    m[(row, row)] = 0.0;
                    for a2 in 0..p {
                        m[(row, a2 + p * b)] += t[(r0 + a, r0 + a2)];
                    }
                    for b2 in 0..q {
                        m[(row, a + p * b2)] += t[(c0 + b, c0 + b2)];
                    }
                }
            }
            let x = m.lu().solve(&Vector4::from(rhs)).filter(|x| x.iter().all(|v| v.is_finite()))?;
            for a in 0..p {
                for b in 0..q {
                    y[(r0 + a, c0 + b)] = x[a + p * b];
                    if symmetric {
                        y[(c0 + b, r0 + a)] = x[a + p * b];
                    }
                }
            }
            if symmetric && r0 == c0 && p == 2 {
                // The diagonal block is symmetric: its two solved off-diagonal entries averaged.
                let s = 0.5 * (x[1] + x[2]);
                y[(r0 + 1, r0)] = s;
                y[(r0, r0 + 1)] = s;
            }
        }
    }
    Some(y)
}

/// RMS responses to a stationary random road (`LinearQuarterCar::random_response`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RandomResponse {
    /// [m/s^2]
    pub body_acceleration: f64,
    /// ISO 2631-1 Wk-weighted [m/s^2]
    pub weighted_body_acceleration: f64,
    /// [N]
    pub dynamic_tire_load: f64,
    /// [m]
    pub suspension_travel: f64,
}

/// Gauss-Legendre 5-point nodes on [-1, 1] and their weights (exact for degree-9 polynomials).
const GAUSS_NODES: [f64; 5] =
    [-0.906_179_845_938_664, -0.538_469_310_105_683_1, 0.0, 0.538_469_310_105_683_1, 0.906_179_845_938_664];
const GAUSS_WEIGHTS: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// The quadrature's relative tolerance on each output's mean square.
const RANDOM_TOLERANCE: f64 = 1e-9;
/// Panel splits allowed; a response that needs more is refused rather than printed wrong.
const MAX_SPLITS: usize = 100_000;
/// Breakpoints around each mode, in half-power bandwidths (zeta f) from its frequency: a
/// lightly damped resonance narrower than the base panels is never stepped over.
const MODE_OFFSETS: [f64; 9] = [-30.0, -10.0, -3.0, -1.0, 0.0, 1.0, 3.0, 10.0, 30.0];
/// Base panels, even in ln n, before the modes' breakpoints are added.
const BASE_PANELS: usize = 64;

/// Mean squares of [acceleration, weighted acceleration, tyre load, travel] on one panel.
type Squares = [f64; 4];

/// One panel of the adaptive quadrature: its estimate (two half-panel rules) and the error
/// estimate (their difference from the whole-panel rule), `key` the error relative to scale.
struct Panel {
    a: f64,
    b: f64,
    halves: [Squares; 2],
    error: Squares,
    key: f64,
}

impl PartialEq for Panel {
    fn eq(&self, other: &Self) -> bool {
        self.key.total_cmp(&other.key).is_eq()
    }
}
impl Eq for Panel {}
impl PartialOrd for Panel {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Panel {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.key.total_cmp(&other.key)
    }
}

fn add(a: Squares, b: Squares) -> Squares {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

impl LinearQuarterCar {
    /// The RMS of each output driven by a stationary road of one-sided displacement PSD Gd(n)
    /// (ISO 8608, `iso8608::displacement_psd`) over `road.band` [cycles/m] at `speed` [m/s]:
    ///
    /// ```text
    /// sigma_y^2 = integral_{n_min}^{n_max} |H_y(j 2 pi V n)|^2 Gd(n) dn
    /// ```
    ///
    /// (the road seen in time has PSD Gd(f / V) / V at f = V n). Body acceleration is also
    /// weighted by |Wk(V n)|^2 (ISO 2631-1, `comfort::wk_gain`). This is the ensemble mean over
    /// seeds and the limit of a long road: a generated road of length L has the mean square
    /// sum_i |H_y(n_i)|^2 Gd(n_i) dn at n_i = i / L, which tends to the integral as L grows.
    ///
    /// No crate integrates a vector of complex-rational integrands this way, and the rule is
    /// short: globally adaptive 5-point Gauss-Legendre in ln n (the PSD is a power law and
    /// resonances are narrow in relative frequency), as QUADPACK's QAG does it: panels broken at
    /// each mode's frequency and a few bandwidths around it, then the panel of largest error
    /// bisected until every output's summed error is below 1e-9 of its mean square.
    pub fn random_response(&self, road: &RandomRoad, speed: f64) -> Result<RandomResponse, LinearError> {
        let [n_min, n_max] = road.band;
        if !(speed.is_finite() && speed > 0.0 && n_min > 0.0 && n_max > n_min && n_max.is_finite()) {
            return Err(LinearError::Random(format!(
                "it needs speed > 0 and 0 < n_min < n_max, got speed {speed}, band [{n_min}, {n_max}]"
            )));
        }
        let (u0, u1) = (n_min.ln(), n_max.ln());
        let mut breaks: Vec<f64> =
            (0..=BASE_PANELS).map(|i| u0 + (u1 - u0) * i as f64 / BASE_PANELS as f64).collect();
        for m in self.modes() {
            for k in MODE_OFFSETS {
                let f = m.frequency * (1.0 + k * m.damping_ratio.min(0.5));
                let u = (f / speed).ln();
                if f > 0.0 && u > u0 && u < u1 {
                    breaks.push(u);
                }
            }
        }
        breaks.sort_by(f64::total_cmp);
        breaks.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * (u1 - u0));
        let rule = |a: f64, b: f64| -> Squares {
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            let mut sum = [0.0; 4];
            for (x, w) in GAUSS_NODES.iter().zip(GAUSS_WEIGHTS) {
                let n = (mid + half * x).exp();
                let f = speed * n;
                let g = self.response(f);
                // dn = n du over a panel of half-width `half`.
                let weight = w * half * n * displacement_psd(road.roughness, road.waviness, n);
                let a2 = g.body_acceleration.norm_sqr();
                sum[0] += weight * a2;
                sum[1] += weight * a2 * wk_gain(f).powi(2);
                sum[2] += weight * g.dynamic_tire_load.norm_sqr();
                sum[3] += weight * g.suspension_travel.norm_sqr();
            }
            sum
        };
        let first: Vec<Squares> = breaks.windows(2).map(|w| rule(w[0], w[1])).collect();
        // Each output's error is judged against its first estimate (fixed, so keys stay valid).
        let scale = first.iter().fold([0.0; 4], |t, p| add(t, *p)).map(|v| v.abs().max(f64::MIN_POSITIVE));
        let panel = |a: f64, b: f64, whole: Squares| -> Panel {
            let m = 0.5 * (a + b);
            let halves = [rule(a, m), rule(m, b)];
            let sum = add(halves[0], halves[1]);
            let error: Squares = std::array::from_fn(|k| (sum[k] - whole[k]).abs());
            let key = (0..4).map(|k| error[k] / scale[k]).fold(0.0, f64::max);
            Panel { a, b, halves, error, key }
        };
        let mut heap: std::collections::BinaryHeap<Panel> =
            breaks.windows(2).zip(&first).map(|(w, &whole)| panel(w[0], w[1], whole)).collect();
        let settled = |heap: &std::collections::BinaryHeap<Panel>| {
            let error = heap.iter().fold([0.0; 4], |t, p| add(t, p.error));
            let total = heap.iter().fold([0.0; 4], |t, p| add(t, add(p.halves[0], p.halves[1])));
            ((0..4).all(|k| error[k] <= RANDOM_TOLERANCE * total[k].abs()), total)
        };
        let mut splits = 0;
        let total = loop {
            // The exact sums cost a pass over the panels: taken every 64 splits.
            if splits % 64 == 0 {
                let (done, total) = settled(&heap);
                if done {
                    break total;
                }
            }
            let Some(worst) = heap.pop() else { break [0.0; 4] };
            let m = 0.5 * (worst.a + worst.b);
            if splits >= MAX_SPLITS || !(m > worst.a && m < worst.b) {
                let why = "the integral over the band does not settle (a resonance too sharp to resolve)";
                return Err(LinearError::Random(why.into()));
            }
            heap.push(panel(worst.a, m, worst.halves[0]));
            heap.push(panel(m, worst.b, worst.halves[1]));
            splits += 1;
        };
        if total.iter().any(|v| !v.is_finite()) {
            return Err(LinearError::Random("it is not finite".into()));
        }
        let rms = total.map(|v| v.max(0.0).sqrt());
        Ok(RandomResponse {
            body_acceleration: rms[0],
            weighted_body_acceleration: rms[1],
            dynamic_tire_load: rms[2],
            suspension_travel: rms[3],
        })
    }
}

/// One frequency-response computation: its serde form is its cache key
/// (`vehicle.*`, `inerter.*` or `strut.*`, `frequency`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrequencySweep {
    pub vehicle: Vehicle,
    #[serde(flatten)]
    pub suspension: Suspension,
    /// [Hz]
    pub frequency: Vec<f64>,
}

impl LinearQuarterCar {
    /// The car with either kind of suspension.
    pub fn new(vehicle: &Vehicle, suspension: &Suspension) -> Result<LinearQuarterCar, LinearError> {
        match suspension {
            Suspension::Inerter(i) => LinearQuarterCar::with_inerter(vehicle, i),
            Suspension::Strut(s) => LinearQuarterCar::with_strut(vehicle, s),
        }
    }
}

impl FrequencySweep {
    /// The gains at every frequency.
    pub fn compute(&self) -> Result<Vec<FrequencyPoint>, LinearError> {
        let car = LinearQuarterCar::new(&self.vehicle, &self.suspension)?;
        Ok(self.frequency.iter().map(|&f| car.response(f)).collect())
    }
}

/// Phase of a gain [degrees], in (-180, 180].
pub fn phase_degrees(g: Complex<f64>) -> f64 {
    g.arg().to_degrees()
}

/// An ISO 8608 road at a speed [m/s], as the `random.*` measures see it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RandomRoadAt {
    pub speed: f64,
    pub iso8608: RandomRoad,
}

/// The linear measures of one design (an optimisation's candidate): H2 at `kappa` and
/// `speed`, and with `road` the RMS responses predicted on it. Its serde form is its cache key.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LinearMeasures {
    pub vehicle: Vehicle,
    #[serde(flatten)]
    pub suspension: Suspension,
    pub kappa: f64,
    pub speed: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub road: Option<RandomRoadAt>,
}

impl LinearMeasures {
    /// J1, J3, J5, then (with a road) the four `random.*` RMS values, in that order.
    pub fn compute(&self) -> Result<Vec<f64>, LinearError> {
        let car = LinearQuarterCar::new(&self.vehicle, &self.suspension)?;
        let h2 = car.h2(self.kappa, self.speed)?;
        let mut out = vec![h2.j1, h2.j3, h2.j5];
        if let Some(r) = &self.road {
            let rms = car.random_response(&r.iso8608, r.speed)?;
            out.extend([
                rms.body_acceleration,
                rms.weighted_body_acceleration,
                rms.dynamic_tire_load,
                rms.suspension_travel,
            ]);
        }
        Ok(out)
    }
}
