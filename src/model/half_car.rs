//! The half car: a rigid body that heaves and pitches on two axles, each a quarter car's
//! wheel, tyre and linear strut; the road reaches the rear wheel a wheelbase after the front.
//!
//! **Coordinates.** The body is described by its displacement over each axle, z_f = z + a θ
//! and z_r = z - b θ (z the heave of the centre of mass, θ the pitch, nose up positive, a and
//! b the axles' distances from the centre of mass, L = a + b). Its kinetic energy
//! ½ m z'² + ½ I θ'² is then ½ [z_f' z_r'] M_b [z_f' z_r']^T with
//!
//! ```text
//! M_b = (1 / L²) [ m b² + I    m a b - I ]
//!                [ m a b - I   m a² + I  ]
//! ```
//!
//! so each axle is a quarter car whose sprung masses are coupled only through M_b's
//! off-diagonal term: when I = m a b the axles decouple into quarter cars of sprung mass
//! m b / L (front) and m a / L (rear) (the classic result, e.g. Gillespie, *Fundamentals of
//! Vehicle Dynamics*, 1992, ch. 5).
//!
//! **State space.** As in [`super::linear`]: positions relative to each axle's own road,
//! `[z_f - g_f, z_r - g_r, z_uf - g_f, z_ur - g_r]`, the four absolute velocities, then each
//! strut's internal states; inputs the road velocities under the front and rear wheels. Each
//! strut is its realisation F = e dv/dt + d v + c.x, x' = A x + b v, v = z_u' - z_b' (its
//! inerter term e enters the mass matrix); a strut with static stiffness has a combination of
//! states at rest that the road never excites, and it is eliminated as in the quarter car.
//!
//! **Delay.** The rear wheel meets the road τ = L / V after the front, so per unit front road
//! displacement the gain of an output is G_f(jω) + G_r(jω) e^(-jωτ). Its H2 norm from front
//! road velocity (Smith & Wang's white road) has the cross term of the two wheels' impulse
//! responses h_f, h_r at lag τ:
//!
//! ```text
//! ||T||² = ||T_f||² + ||T_r||² + 2 ∫ h_f(t) h_r(t - τ) dt
//!        = C P_ff C^T + C P_rr C^T + 2 C e^(A τ) X C^T,    A X + X A^T + B_f B_r^T = 0
//! ```
//!
//! (the integral from τ on, with t - τ = u: C e^(Aτ) ∫ e^(Au) B_f B_r^T e^(A^T u) du C^T).

use super::linear::{
    decaying_schur, lyapunov_quasi_triangular, pairs_of, real_poles_of, schur_of, LinearError, Mode,
    RealPole, RestModeElimination, StrutRealisation, SINGULAR_LYAPUNOV,
};
use super::strut::Strut;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// One axle: its wheel, tyre and strut.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Axle {
    /// [kg]
    pub unsprung_mass: f64,
    /// [N/m]
    pub tire_stiffness: f64,
    /// Between the body over this axle and its wheel (the vehicle's spring and damper written
    /// as `Strut::parallel_layout(k, c, 0)`).
    pub strut: Strut,
}

/// The half car's inputs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HalfCar {
    /// m [kg]
    pub sprung_mass: f64,
    /// I about the centre of mass [kg m²]
    pub pitch_inertia: f64,
    /// a: centre of mass to the front axle [m]
    pub front_distance: f64,
    /// b: centre of mass to the rear axle [m]
    pub rear_distance: f64,
    pub front: Axle,
    pub rear: Axle,
}

/// The outputs, in the order of [`LinearHalfCar::outputs`] and [`HalfCarPoint::gains`]: the
/// keys of `response --format json` for a half car.
pub const HALF_CAR_OUTPUTS: [&str; 8] = [
    "heave_acceleration",
    "pitch_acceleration",
    "front.body_acceleration",
    "rear.body_acceleration",
    "front.suspension_travel",
    "rear.suspension_travel",
    "front.dynamic_tire_load",
    "rear.dynamic_tire_load",
];

impl HalfCar {
    /// L = a + b [m].
    pub fn wheelbase(&self) -> f64 {
        self.front_distance + self.rear_distance
    }

    /// The time from the front wheel to the rear at `speed` [s].
    pub fn delay(&self, speed: f64) -> f64 {
        self.wheelbase() / speed
    }

    /// Every input positive and finite (errors: the key, why).
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let positive = [
            ("sprung_mass", self.sprung_mass),
            ("pitch_inertia", self.pitch_inertia),
            ("front_distance", self.front_distance),
            ("rear_distance", self.rear_distance),
            ("front.unsprung_mass", self.front.unsprung_mass),
            ("front.tire_stiffness", self.front.tire_stiffness),
            ("rear.unsprung_mass", self.rear.unsprung_mass),
            ("rear.tire_stiffness", self.rear.tire_stiffness),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((key, format!("must be a positive, finite number, got {v}")));
            }
        }
        Ok(())
    }

    /// The value of an input by its path (`pitch_inertia`, `front.tire_stiffness`,
    /// `rear.strut.b`), `None` where the car has no such input.
    pub fn get(&self, path: &str) -> Option<f64> {
        match path {
            "sprung_mass" => Some(self.sprung_mass),
            "pitch_inertia" => Some(self.pitch_inertia),
            "front_distance" => Some(self.front_distance),
            "rear_distance" => Some(self.rear_distance),
            _ => {
                let (axle, rest) = self.axle_of(path)?;
                match rest {
                    "unsprung_mass" => Some(axle.unsprung_mass),
                    "tire_stiffness" => Some(axle.tire_stiffness),
                    _ => axle.strut.get(rest.strip_prefix("strut.")?),
                }
            }
        }
    }

    /// Sets the input at `path`; returns whether the car has it.
    pub fn set(&mut self, path: &str, value: f64) -> Result<bool, String> {
        if self.get(path).is_none() {
            return Ok(false);
        }
        let slot = match path {
            "sprung_mass" => &mut self.sprung_mass,
            "pitch_inertia" => &mut self.pitch_inertia,
            "front_distance" => &mut self.front_distance,
            "rear_distance" => &mut self.rear_distance,
            _ => {
                let (which, rest) = path.split_once('.').unwrap_or((path, ""));
                let axle = if which == "front" { &mut self.front } else { &mut self.rear };
                match rest {
                    "unsprung_mass" => &mut axle.unsprung_mass,
                    "tire_stiffness" => &mut axle.tire_stiffness,
                    _ => return axle.strut.set(&rest["strut.".len()..], value),
                }
            }
        };
        *slot = value;
        Ok(true)
    }

    /// Every input path of [`Self::get`], the struts' elements included (`front.strut.b`).
    pub fn paths(&self) -> Vec<String> {
        let mut out: Vec<String> =
            ["sprung_mass", "pitch_inertia", "front_distance", "rear_distance"].map(String::from).to_vec();
        for (name, axle) in [("front", &self.front), ("rear", &self.rear)] {
            out.push(format!("{name}.unsprung_mass"));
            out.push(format!("{name}.tire_stiffness"));
            out.extend(axle.strut.paths().into_iter().map(|p| format!("{name}.strut.{p}")));
        }
        out
    }

    /// The axle a path starts with (`front.` or `rear.`) and the rest of the path.
    fn axle_of<'p>(&self, path: &'p str) -> Option<(&Axle, &'p str)> {
        match path.split_once('.')? {
            ("front", rest) => Some((&self.front, rest)),
            ("rear", rest) => Some((&self.rear, rest)),
            _ => None,
        }
    }

    /// The body's mass matrix over the axles' displacements (M_b of the module doc).
    fn body_mass_matrix(&self) -> [[f64; 2]; 2] {
        let (m, i, a, b) = (self.sprung_mass, self.pitch_inertia, self.front_distance, self.rear_distance);
        let l2 = (a + b) * (a + b);
        let off = (m * a * b - i) / l2;
        [[(m * b * b + i) / l2, off], [off, (m * a * a + i) / l2]]
    }
}

/// Gains of one frequency per unit road displacement at the front wheel, in
/// [`HALF_CAR_OUTPUTS`] order: accelerations [m/s² per m; pitch rad/s² per m], travels
/// [m per m], tyre loads k_t (g - z_u) [N per m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfCarPoint {
    /// [Hz]
    pub frequency: f64,
    pub gains: [Complex<f64>; 8],
}

/// One half car's gains at `frequency` [Hz] at `speed` [m/s] (which sets the rear wheel's
/// delay): a frequency-response task's inputs, its serde form its cache key.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HalfCarSweep {
    pub car: HalfCar,
    pub speed: f64,
    pub frequency: Vec<f64>,
}

impl HalfCarSweep {
    /// The gains at every frequency; an error where one is not finite (an undamped resonance
    /// on the grid), which no result may hold.
    pub fn compute(&self) -> Result<Vec<HalfCarPoint>, LinearError> {
        let car = LinearHalfCar::new(&self.car, self.speed)?;
        let points: Vec<HalfCarPoint> = self.frequency.iter().map(|&f| car.response(f)).collect();
        if points.iter().any(|p| p.gains.iter().any(|g| !g.norm().is_finite())) {
            return Err(LinearError::NotFinite);
        }
        Ok(points)
    }
}

/// The linear half car: x' = A x + B_f w_f + B_r w_r (w the road velocities under the wheels),
/// y_i = C_i x.
#[derive(Debug, Clone)]
pub struct LinearHalfCar {
    pub a: DMatrix<f64>,
    pub front_input: DVector<f64>,
    pub rear_input: DVector<f64>,
    /// Rows in [`HALF_CAR_OUTPUTS`] order.
    pub outputs: Vec<DVector<f64>>,
    /// V [m/s], which the rear wheel's delay and the H2 measures' road depend on.
    pub speed: f64,
    /// τ = L / V [s].
    pub delay: f64,
}

// Indices of the mechanical states: positions, then velocities, of the body over the front
// and rear axles and of the front and rear wheels.
const BF: usize = 0;
const BR: usize = 1;
const UF: usize = 2;
const UR: usize = 3;
const V: usize = 4;

impl LinearHalfCar {
    /// The car at `speed` [m/s] (which sets the rear wheel's delay).
    pub fn new(car: &HalfCar, speed: f64) -> Result<LinearHalfCar, LinearError> {
        car.check().map_err(|(key, why)| LinearError::Vehicle(format!("{key}: {why}")))?;
        if !(speed.is_finite() && speed > 0.0) {
            return Err(LinearError::Vehicle(format!("speed: must be positive, got {speed}")));
        }
        let struts = [StrutRealisation::of(&car.front.strut)?, StrutRealisation::of(&car.rear.strut)?];
        let (mf, mr) = (struts[0].states(), struts[1].states());
        let offset = [2 * V, 2 * V + mf];
        let n = 2 * V + mf + mr;
        // Mass matrix over [z_f, z_r, z_uf, z_ur]: the body's, the wheels', and each strut's
        // inerter term e (v_u' - v_b') moved to the left as e g g^T, g = e_body - e_wheel.
        let mut mass = DMatrix::<f64>::zeros(V, V);
        let body = car.body_mass_matrix();
        for (i, row) in body.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                mass[(i, j)] = v;
            }
        }
        mass[(UF, UF)] = car.front.unsprung_mass;
        mass[(UR, UR)] = car.rear.unsprung_mass;
        let pairs = [(BF, UF), (BR, UR)];
        for (s, &(b, u)) in struts.iter().zip(&pairs) {
            mass[(b, b)] += s.e;
            mass[(u, u)] += s.e;
            mass[(b, u)] -= s.e;
            mass[(u, b)] -= s.e;
        }
        // Generalised forces as rows over the state: each strut's d v + c.x pushes the body up
        // and the wheel down; each tyre k_t (g - z_u) = -k_t q_u pushes its wheel up.
        let mut forces = DMatrix::<f64>::zeros(V, n);
        for (k, (s, &(b, u))) in struts.iter().zip(&pairs).enumerate() {
            let mut f = DVector::<f64>::zeros(n);
            f[V + u] = s.d;
            f[V + b] = -s.d;
            f.rows_mut(offset[k], s.states()).copy_from(&s.c);
            for j in 0..n {
                forces[(b, j)] += f[j];
                forces[(u, j)] -= f[j];
            }
        }
        let tire = [car.front.tire_stiffness, car.rear.tire_stiffness];
        forces[(UF, UF)] -= tire[0];
        forces[(UR, UR)] -= tire[1];
        let inverse = mass.try_inverse().ok_or(LinearError::NotFinite)?;
        let accelerations = &inverse * &forces;
        let mut a = DMatrix::<f64>::zeros(n, n);
        for i in 0..V {
            a[(i, V + i)] = 1.0;
            a.row_mut(V + i).copy_from(&accelerations.row(i));
        }
        for (k, (s, &(b, u))) in struts.iter().zip(&pairs).enumerate() {
            let o = offset[k];
            a.view_mut((o, o), (s.states(), s.states())).copy_from(&s.a);
            for i in 0..s.states() {
                a[(o + i, V + u)] += s.b[i];
                a[(o + i, V + b)] -= s.b[i];
            }
        }
        // Positions are relative to each axle's own road: q' = v - w.
        let mut front_input = DVector::zeros(n);
        front_input[BF] = -1.0;
        front_input[UF] = -1.0;
        let mut rear_input = DVector::zeros(n);
        rear_input[BR] = -1.0;
        rear_input[UR] = -1.0;
        let (l, (fa, ra)) = (car.wheelbase(), (car.front_distance, car.rear_distance));
        let row = |i: usize| DVector::from_fn(n, |j, _| a[(V + i, j)]);
        let (af, ar) = (row(BF), row(BR));
        // z = (b z_f + a z_r) / L and θ = (z_f - z_r) / L.
        let heave = (&af * ra + &ar * fa) / l;
        let pitch = (&af - &ar) / l;
        let unit = |pairs: &[(usize, f64)]| {
            let mut r = DVector::zeros(n);
            for &(i, v) in pairs {
                r[i] = v;
            }
            r
        };
        let outputs = vec![
            heave,
            pitch,
            af,
            ar,
            unit(&[(BF, 1.0), (UF, -1.0)]),
            unit(&[(BR, 1.0), (UR, -1.0)]),
            unit(&[(UF, -tire[0])]),
            unit(&[(UR, -tire[1])]),
        ];
        let mut car_ss =
            LinearHalfCar { a, front_input, rear_input, outputs, speed, delay: car.delay(speed) };
        // Each strut's constant combination h.x (h^T A_s = 0) with (h.b_s)(q_b - q_u): a mode
        // at rest, eliminated one after the other (the second carried into the reduced states).
        let mut rests: Vec<DVector<f64>> = Vec::new();
        for (k, (s, &(b, u))) in struts.iter().zip(&pairs).enumerate() {
            if let Some(h) = s.constant_combination() {
                let hb = h.dot(&s.b);
                let mut g = DVector::zeros(n);
                g[b] = hb;
                g[u] = -hb;
                g.rows_mut(offset[k], s.states()).copy_from(&h);
                rests.push(g);
            }
        }
        while let Some(g) = rests.pop() {
            let reduce = RestModeElimination::of(g.as_slice());
            car_ss.a = reduce.matrix(&car_ss.a);
            car_ss.front_input = reduce.column(&car_ss.front_input);
            car_ss.rear_input = reduce.column(&car_ss.rear_input);
            car_ss.outputs = car_ss.outputs.iter().map(|o| reduce.row(o)).collect();
            rests = rests.iter().map(|o| reduce.row(o)).collect();
        }
        if car_ss.a.iter().any(|v| !v.is_finite()) {
            return Err(LinearError::NotFinite);
        }
        Ok(car_ss)
    }

    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// Eigenvalues of A (NaN when its Schur form cannot be found).
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        match schur_of(&self.a) {
            Some(schur) => schur.complex_eigenvalues().iter().copied().collect(),
            None => vec![Complex::new(f64::NAN, f64::NAN); self.states()],
        }
    }

    /// The oscillating modes by rising frequency (eigenvalue pairs only).
    pub fn pairs(&self) -> Vec<Mode> {
        pairs_of(&self.eigenvalues())
    }

    /// The real eigenvalues as time constants.
    pub fn real_poles(&self) -> Vec<RealPole> {
        real_poles_of(&self.eigenvalues())
    }

    /// Gains per unit front road displacement at `frequency` [Hz]:
    /// jω C (jω I - A)^-1 (B_f + B_r e^(-jωτ)).
    pub fn response(&self, frequency: f64) -> HalfCarPoint {
        let n = self.states();
        let w = 2.0 * PI * frequency;
        let jw = Complex::new(0.0, w);
        let m = DMatrix::from_fn(n, n, |i, j| {
            let d = if i == j { jw } else { Complex::new(0.0, 0.0) };
            d - Complex::new(self.a[(i, j)], 0.0)
        });
        let lag = Complex::from_polar(1.0, -w * self.delay);
        let rhs =
            DVector::from_fn(n, |i, _| (Complex::from(self.front_input[i]) + lag * self.rear_input[i]) * jw);
        let x =
            m.lu().solve(&rhs).unwrap_or_else(|| DVector::from_element(n, Complex::new(f64::NAN, f64::NAN)));
        let out = |row: &DVector<f64>| (0..n).map(|i| x[i] * row[i]).sum::<Complex<f64>>();
        HalfCarPoint { frequency, gains: std::array::from_fn(|k| out(&self.outputs[k])) }
    }

    /// ||T||_2 from front road velocity (white, unit intensity) to each output, the rear
    /// wheel's input delayed by τ (the module doc's formula), in [`HALF_CAR_OUTPUTS`] order.
    pub fn h2_norms(&self) -> Result<[f64; 8], LinearError> {
        let schur = decaying_schur(&self.a)?;
        let (q, t) = schur.unpack();
        let (qf, qr) = (q.tr_mul(&self.front_input), q.tr_mul(&self.rear_input));
        // Gramians in Schur coordinates: T Y + Y T^T = -(Q^T B)(Q^T B')^T.
        let solve = |f: &DMatrix<f64>, symmetric| {
            lyapunov_quasi_triangular(&t, f, symmetric).ok_or(SINGULAR_LYAPUNOV)
        };
        let yff = solve(&(-&qf * qf.transpose()), true)?;
        let yrr = solve(&(-&qr * qr.transpose()), true)?;
        let yfr = solve(&(-&qf * qr.transpose()), false)?;
        // e^(Aτ) X = Q e^(Tτ) Y_fr Q^T; with u = Q^T C the cross term is u^T e^(Tτ) Y_fr u.
        let lag = (&t * self.delay).exp();
        let norms: Vec<f64> = self
            .outputs
            .iter()
            .map(|c| {
                let u = q.tr_mul(c);
                let direct = u.dot(&(&yff * &u)) + u.dot(&(&yrr * &u));
                let cross = u.dot(&(&lag * (&yfr * &u)));
                (direct + 2.0 * cross).max(0.0).sqrt()
            })
            .collect();
        if norms.iter().any(|v| !v.is_finite()) {
            return Err(LinearError::NotFinite);
        }
        Ok(std::array::from_fn(|k| norms[k]))
    }

    /// Smith & Wang's scaling of [`Self::h2_norms`] for roughness `kappa` [m³/cycle] at the
    /// car's speed: J = 2π sqrt(κ V) ||T||_2.
    pub fn h2(&self, kappa: f64) -> Result<[f64; 8], LinearError> {
        let scale = 2.0 * PI * (kappa * self.speed).sqrt();
        Ok(self.h2_norms()?.map(|v| scale * v))
    }
}
