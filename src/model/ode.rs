//! Adaptive Dormand-Prince 5(4) or 8(5,3) (DOP853, at tight tolerances) with dense output and
//! located mode switches.
//!
//! Written by hand rather than taken from a crate because the quarter car needs three things
//! together that the Rust ODE crates we measured do not combine: a fixed-size state on the stack
//! (no allocation per step, so a 5 s run costs microseconds), dense output evaluated exactly at
//! the sample times, and *hybrid modes*: the variable inerter's inertance has a kink where the
//! sliders reach their stop, and integrating across a kink silently drops the method to first
//! order. Here each mode's right-hand side is smooth, a switching function's sign change is
//! located on the dense output, the step is cut there, and integration restarts in the new mode
//! (after the system's `reset`, which may make the state jump, as a slider's impact does).
//!
//! Coefficients: Dormand & Prince (1980), "A family of embedded Runge-Kutta formulae", J. Comput.
//! Appl. Math. 6; Prince & Dormand (1981), "High order embedded Runge-Kutta formulae", J. Comput.
//! Appl. Math. 7 (the 8th-order pair). Dense output, error estimate and step control: Hairer,
//! Norsett & Wanner, *Solving ODEs I*, 2nd ed., Section II.10, the `contd5` interpolant of DOPRI5
//! and the `contd8` one of DOP853 (Hairer's `dop853.f`). Which pair runs is chosen by the
//! tolerance ([`Method::for_tolerance`]): at rtol 1e-9 DOP853 needs far fewer evaluations.

/// A system of N first-order ODEs whose right-hand side is smooth within each mode.
pub trait HybridSystem<const N: usize> {
    type Mode: Copy + PartialEq;
    /// The mode a state belongs to (used at the start and after each located switch).
    fn mode(&self, t: f64, y: &[f64; N]) -> Self::Mode;
    /// dy/dt within `mode`, extended smoothly a little past the mode's boundary.
    fn derivative(&self, t: f64, y: &[f64; N], mode: Self::Mode) -> [f64; N];
    /// Changes sign where the system leaves `mode`. Return a constant for "never".
    fn switching(&self, t: f64, y: &[f64; N], mode: Self::Mode) -> f64;
    /// The first time after `t` at which the right-hand side has a kink known in advance (a
    /// road's knot or a bump's end): steps end exactly there, so none straddles it. Infinity
    /// for none. The right-hand side must stay continuous there (a kink, not a jump).
    fn next_kink(&self, _t: f64) -> f64 {
        f64::INFINITY
    }
    /// The state just after a located switch out of `mode`, before the new mode is read: a jump
    /// such as an impact's loss of velocity. The state itself by default (no jump).
    fn reset(&self, _t: f64, y: &[f64; N], _mode: Self::Mode) -> [f64; N] {
        *y
    }
}

/// Error control and limits.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Relative tolerance per step.
    pub rtol: f64,
    /// Absolute tolerance per step (in the state's units).
    pub atol: f64,
    /// Largest step [s]; 0 for none.
    #[serde(default)]
    pub max_step: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { rtol: 1e-9, atol: 1e-12, max_step: 0.0 }
    }
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    #[error("step size underflow at t = {t} s (h = {h:e} s): the problem is too stiff or singular")]
    StepSizeUnderflow { t: f64, h: f64 },
    #[error("state became non-finite at t = {t} s")]
    NonFinite { t: f64 },
    #[error("more than {0} steps")]
    TooManySteps(usize),
    #[error("tolerances must be finite and positive (rtol = {rtol}, atol = {atol})")]
    BadTolerances { rtol: f64, atol: f64 },
}

/// Counters, for benchmarks and convergence tests.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolverStats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
    pub switches: usize,
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// DOP853's tableau (Hairer's dop853.f): nodes, stages (rows 13-15 for the dense output
// only), weights, the 5th- and 3rd-order error estimators and the dense output's last four rows.
const DOP853_C: [f64; 16] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
];
const DOP853_A: [[f64; 16]; 16] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.05260015195876773, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [
        0.0197250569845379,
        0.0591751709536137,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.02958758547680685,
        0.0,
        0.08876275643042054,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.2413651341592667,
        0.0,
        -0.8845494793282861,
        0.924834003261792,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037037037037037035,
        0.0,
        0.0,
        0.17082860872947386,
        0.12546768756682242,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037109375,
        0.0,
        0.0,
        0.17025221101954405,
        0.06021653898045596,
        -0.017578125,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03709200011850479,
        0.0,
        0.0,
        0.17038392571223998,
        0.10726203044637328,
        -0.015319437748624402,
        0.008273789163814023,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.6241109587160757,
        0.0,
        0.0,
        -3.3608926294469414,
        -0.868219346841726,
        27.59209969944671,
        20.154067550477894,
        -43.48988418106996,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.47766253643826434,
        0.0,
        0.0,
        -2.4881146199716677,
        -0.590290826836843,
        21.230051448181193,
        15.279233632882423,
        -33.28821096898486,
        -0.020331201708508627,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.9371424300859873,
        0.0,
        0.0,
        5.186372428844064,
        1.0914373489967295,
        -8.149787010746927,
        -18.52006565999696,
        22.739487099350505,
        2.4936055526796523,
        -3.0467644718982196,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.273310147516538,
        0.0,
        0.0,
        -10.53449546673725,
        -2.0008720582248625,
        -17.9589318631188,
        27.94888452941996,
        -2.8589982771350235,
        -8.87285693353063,
        12.360567175794303,
        0.6433927460157636,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.054293734116568765,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450312892752409,
        1.8915178993145003,
        -5.801203960010585,
        0.3111643669578199,
        -0.1521609496625161,
        0.20136540080403034,
        0.04471061572777259,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.056167502283047954,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.25350021021662483,
        -0.2462390374708025,
        -0.12419142326381637,
        0.15329179827876568,
        0.00820105229563469,
        0.007567897660545699,
        -0.008298,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03183464816350214,
        0.0,
        0.0,
        0.0,
        0.0,
        0.028300909672366776,
        0.053541988307438566,
        -0.05492374857139099,
        0.0,
        0.0,
        -0.00010834732869724932,
        0.0003825710908356584,
        -0.00034046500868740456,
        0.1413124436746325,
        0.0,
        0.0,
    ],
    [
        -0.42889630158379194,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.697621415361164,
        7.683421196062599,
        4.06898981839711,
        0.3567271874552811,
        0.0,
        0.0,
        0.0,
        -0.0013990241651590145,
        2.9475147891527724,
        -9.15095847217987,
        0.0,
    ],
];
const DOP853_B: [f64; 12] = [
    0.054293734116568765,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    0.3111643669578199,
    -0.1521609496625161,
    0.20136540080403034,
    0.04471061572777259,
];
const DOP853_E3: [f64; 13] = [
    -0.18980075407240762,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    -0.4226823213237919,
    -0.1521609496625161,
    0.20136540080403034,
    0.02265179219836082,
    0.0,
];
const DOP853_E5: [f64; 13] = [
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
    0.0,
];
const DOP853_D: [[f64; 16]; 4] = [
    [
        -8.428938276109013,
        0.0,
        0.0,
        0.0,
        0.0,
        0.5667149535193777,
        -3.0689499459498917,
        2.38466765651207,
        2.117034582445028,
        -0.871391583777973,
        2.2404374302607883,
        0.6315787787694688,
        -0.08899033645133331,
        18.148505520854727,
        -9.194632392478356,
        -4.436036387594894,
    ],
    [
        10.427508642579134,
        0.0,
        0.0,
        0.0,
        0.0,
        242.28349177525817,
        165.20045171727028,
        -374.5467547226902,
        -22.113666853125306,
        7.733432668472264,
        -30.674084731089398,
        -9.332130526430229,
        15.697238121770845,
        -31.139403219565178,
        -9.35292435884448,
        35.81684148639408,
    ],
    [
        19.985053242002433,
        0.0,
        0.0,
        0.0,
        0.0,
        -387.0373087493518,
        -189.17813819516758,
        527.8081592054236,
        -11.57390253995963,
        6.8812326946963,
        -1.0006050966910838,
        0.7777137798053443,
        -2.778205752353508,
        -60.19669523126412,
        84.32040550667716,
        11.99229113618279,
    ],
    [
        -25.69393346270375,
        0.0,
        0.0,
        0.0,
        0.0,
        -154.18974869023643,
        -231.5293791760455,
        357.6391179106141,
        93.40532418362432,
        -37.45832313645163,
        104.0996495089623,
        29.8402934266605,
        -43.53345659001114,
        96.32455395918828,
        -39.17726167561544,
        -149.72683625798564,
    ],
];

/// Samples of one step evaluated together before they are handed over (see `run`).
const SAMPLE_BATCH: usize = 16;

/// A run's cap on steps (accepted and rejected): past it the solver stops with
/// `TooManySteps` rather than run away.
pub const MAX_STEPS: usize = 10_000_000;

/// y + h sum_j c_j k_j. The sum runs over the terms in order for each state, the states in
/// vector lanes (term by term over all N), which is the same sum per state as state by state.
#[inline]
fn axpy<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut s = [0.0; N];
    for (c, k) in terms {
        for (si, ki) in s.iter_mut().zip(k.iter()) {
            *si += c * ki;
        }
    }
    std::array::from_fn(|i| y[i] + h * s[i])
}

/// The dense-output polynomial of one accepted step, in Hairer's nested form
/// y0 + x (f_0 + (1 - x) (f_1 + x (f_2 + (1 - x) (...)))), x = (t - t0) / h: DOPRI5's `contd5`
/// (T = 4 terms) and DOP853's `contd8` (T = 7). The number of terms is a constant of the type
/// so that [`Dense::at`], called at every sample, is unrolled and runs across the N states in
/// vector lanes (the same operations in the same order as a loop over a runtime count, so the
/// same bits: tests/suite/speed_paths.rs).
#[derive(Clone, Copy)]
struct Dense<const N: usize, const T: usize> {
    t0: f64,
    h: f64,
    y0: [f64; N],
    f: [[f64; N]; T],
}

impl<const N: usize, const T: usize> Dense<N, T> {
    #[inline]
    fn at(&self, t: f64) -> [f64; N] {
        let x = (t - self.t0) / self.h;
        let x1 = 1.0 - x;
        let mut acc = [0.0; N];
        for k in (0..T).rev() {
            let factor = if k % 2 == 0 { x } else { x1 };
            for (a, fk) in acc.iter_mut().zip(&self.f[k]) {
                *a = (*a + fk) * factor;
            }
        }
        std::array::from_fn(|i| self.y0[i] + acc[i])
    }
}

/// A pair's dense output, as the integration loop reads it.
trait Interpolant<const N: usize>: Copy {
    fn at(&self, t: f64) -> [f64; N];
}

impl<const N: usize, const T: usize> Interpolant<N> for Dense<N, T> {
    #[inline]
    fn at(&self, t: f64) -> [f64; N] {
        Dense::at(self, t)
    }
}

/// Increasing sample times, given by index: a slice, or [`Uniform`] times computed as they
/// are asked for (a long record's times are never all held).
pub trait SampleTimes {
    fn len(&self) -> usize;
    fn at(&self, i: usize) -> f64;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl SampleTimes for [f64] {
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl<const M: usize> SampleTimes for [f64; M] {
    fn len(&self) -> usize {
        M
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl SampleTimes for Vec<f64> {
    fn len(&self) -> usize {
        Vec::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

/// `count` samples at `rate` [Hz] from 0: t_i = i / rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    pub count: usize,
    pub rate: f64,
}

impl SampleTimes for Uniform {
    fn len(&self) -> usize {
        self.count
    }
    fn at(&self, i: usize) -> f64 {
        i as f64 / self.rate
    }
}

/// The embedded Runge-Kutta pair of an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand & Prince 5(4), 7 stages (6 evaluations a step, first same as last).
    DormandPrince54,
    /// Dormand & Prince 8(5,3), DOP853: 12 stages (12 evaluations a step), and 3 more for the
    /// dense output of a step that holds a sample or a switch.
    DormandPrince853,
}

/// Below this rtol DOP853 takes the integration: measured on the variable inerter's 5 s step at
/// 1 kHz (tests/benches/physics.rs, `method_by_tolerance`; tests/benches/README.md, "Solver"):
/// DOP853 is faster from rtol 1e-7 down, Dormand-Prince 5(4) at 1e-6 and looser.
pub const DOP853_BELOW_RTOL: f64 = 5e-7;

impl Method {
    /// The faster pair at `rtol` (see [`DOP853_BELOW_RTOL`]).
    pub fn for_tolerance(rtol: f64) -> Method {
        if rtol < DOP853_BELOW_RTOL {
            Method::DormandPrince853
        } else {
            Method::DormandPrince54
        }
    }
}

/// Integrates `system` from `y0` at `t_start`, calling `sample(t, &y, mode)` at each of the
/// increasing `sample_times` (all within [t_start, t_end] with t_end = last sample time), with
/// the pair [`Method::for_tolerance`] chooses.
pub fn integrate<const N: usize, S: HybridSystem<N>, T: SampleTimes + ?Sized>(
    system: &S,
    t_start: f64,
    y0: [f64; N],
    sample_times: &T,
    tol: &Tolerances,
    sample: impl FnMut(f64, &[f64; N], S::Mode),
) -> Result<SolverStats, SolverError> {
    integrate_with(Method::for_tolerance(tol.rtol), system, t_start, y0, sample_times, tol, sample)
}

/// [`integrate`] with the pair given.
pub fn integrate_with<const N: usize, S: HybridSystem<N>, T: SampleTimes + ?Sized>(
    method: Method,
    system: &S,
    t_start: f64,
    y0: [f64; N],
    sample_times: &T,
    tol: &Tolerances,
    sample: impl FnMut(f64, &[f64; N], S::Mode),
) -> Result<SolverStats, SolverError> {
    match method {
        Method::DormandPrince54 => run::<N, S, T, Dopri5>(system, t_start, y0, sample_times, tol, sample),
        Method::DormandPrince853 => run::<N, S, T, Dop853>(system, t_start, y0, sample_times, tol, sample),
    }
}

/// One trial step of a pair: the new state, the derivative there (the next step's first
/// stage), the scaled error norm, and what the dense output needs.
struct Trial<const N: usize, K> {
    y_new: [f64; N],
    f_new: [f64; N],
    error: f64,
    stages: K,
}

/// An embedded pair: its step, its error norm and its dense output.
trait Pair<const N: usize> {
    /// The stages a step keeps for its dense output.
    type Stages;
    /// Its dense output.
    type Dense: Interpolant<N>;
    /// The order that sets the step-size exponent -1/ORDER (Hairer: 5 for DOPRI5, 8 for DOP853).
    const ORDER: f64;
    /// The PI controller's beta (0: a plain controller) and the bounds of h_new / h.
    const BETA: f64;
    const MIN_FACTOR: f64;
    const MAX_FACTOR: f64;
    /// Evaluations a step costs (first same as last not counted).
    const EVALUATIONS: usize;
    /// Interior points (of SCAN_POINTS - 1) where the switching function is also read; 0: the
    /// step's ends only.
    const SCAN_POINTS: usize;
    fn step<S: HybridSystem<N>>(
        system: &S,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        mode: S::Mode,
        tol: &Tolerances,
    ) -> Trial<N, Self::Stages>;
    /// The dense output of an accepted step, and the evaluations it cost.
    fn dense<S: HybridSystem<N>>(
        system: &S,
        t: f64,
        h: f64,
        y: &[f64; N],
        trial: &Trial<N, Self::Stages>,
        mode: S::Mode,
    ) -> (Self::Dense, usize);
}

/// Hairer's scaled RMS norm of `err` (sc_i = atol + rtol max(|y_i|, |y_new_i|)), squared.
fn scaled_sq<const N: usize>(tol: &Tolerances, y: &[f64; N], y_new: &[f64; N], err: &[f64; N]) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        let sc = tol.atol + tol.rtol * y[i].abs().max(y_new[i].abs());
        s += (err[i] / sc).powi(2);
    }
    s
}

fn run<const N: usize, S: HybridSystem<N>, T: SampleTimes + ?Sized, P: Pair<N>>(
    system: &S,
    t_start: f64,
    y0: [f64; N],
    sample_times: &T,
    tol: &Tolerances,
    mut sample: impl FnMut(f64, &[f64; N], S::Mode),
) -> Result<SolverStats, SolverError> {
    if !(tol.rtol > 0.0 && tol.atol > 0.0 && tol.rtol.is_finite() && tol.atol.is_finite()) {
        return Err(SolverError::BadTolerances { rtol: tol.rtol, atol: tol.atol });
    }
    let mut stats = SolverStats::default();
    if sample_times.is_empty() {
        return Ok(stats);
    }
    let t_end = sample_times.at(sample_times.len() - 1);
    let mut next_sample = 0;
    let mut t = t_start;
    let mut y = y0;
    let mut mode = system.mode(t, &y);
    while next_sample < sample_times.len() && sample_times.at(next_sample) <= t {
        sample(sample_times.at(next_sample), &y, mode);
        next_sample += 1;
    }
    let span = t_end - t_start;
    if span <= 0.0 {
        return Ok(stats);
    }
    let max_step = if tol.max_step > 0.0 { tol.max_step } else { span };
    let exponent = -1.0 / P::ORDER;

    let mut k1 = system.derivative(t, &y, mode);
    stats.evaluations += 1;
    let mut h = initial_step(system, t, &y, &k1, mode, tol, max_step, P::ORDER, &mut stats);
    let mut err_prev: f64 = 1e-4;
    let mut last_rejected = false;
    while t < t_end {
        if stats.accepted + stats.rejected > MAX_STEPS {
            return Err(SolverError::TooManySteps(MAX_STEPS));
        }
        h = h.min(max_step);
        // A step that would pass a known kink ends on it instead; the controller's proposal is
        // kept for the step after.
        let h_free = h;
        let kink = system.next_kink(t);
        let at_kink = kink < t_end && t + h >= kink;
        if at_kink {
            h = kink - t;
        }
        // A step that would end within 1 % of t_end is stretched to end exactly there (as in
        // Hairer's DOPRI5), so rounding in t never leaves a sliver of a last step.
        let last = !at_kink && t + 1.01 * h >= t_end;
        if last {
            h = t_end - t;
        }
        let t_new = if last {
            t_end
        } else if at_kink {
            kink
        } else {
            t + h
        };
        if h < 1e-14 * t.abs().max(1.0) {
            return Err(SolverError::StepSizeUnderflow { t, h });
        }
        let trial = P::step(system, t, &y, &k1, h, mode, tol);
        stats.evaluations += P::EVALUATIONS;
        let e = trial.error;
        if !e.is_finite() {
            if h < 1e-12 {
                return Err(SolverError::NonFinite { t });
            }
            h *= 0.1;
            stats.rejected += 1;
            last_rejected = true;
            continue;
        }
        if e > 1.0 {
            let fac = (0.9 * e.powf(exponent)).max(P::MIN_FACTOR);
            h *= fac;
            stats.rejected += 1;
            last_rejected = true;
            continue;
        }
        let y_new = trial.y_new;
        // Accepted. The dense output is built only when a sample or a switch needs it (DOP853
        // pays three evaluations for it).
        let mut dense: Option<P::Dense> = None;
        let dense_at = |dense: &mut Option<P::Dense>, stats: &mut SolverStats, at: f64| {
            dense
                .get_or_insert_with(|| {
                    let (d, evaluations) = P::dense(system, t, h, &y, &trial, mode);
                    stats.evaluations += evaluations;
                    d
                })
                .at(at)
        };
        let g0 = system.switching(t, &y, mode);
        let g1 = system.switching(t_new, &y_new, mode);
        let mut bracket = (g0 != 0.0 && g1.signum() != g0.signum() && g1 != 0.0).then_some((t, t_new, g0));
        if bracket.is_none() && g0 != 0.0 && P::SCAN_POINTS > 0 {
            // A long step can pass a short excursion into another mode (both ends on the same
            // side): look for one at interior points of the dense output.
            let (mut a, mut ga) = (t, g0);
            for k in 1..P::SCAN_POINTS {
                let tk = t + h * k as f64 / P::SCAN_POINTS as f64;
                let gk = system.switching(tk, &dense_at(&mut dense, &mut stats, tk), mode);
                if gk != 0.0 && gk.signum() != ga.signum() {
                    bracket = Some((a, tk, ga));
                    break;
                }
                (a, ga) = (tk, gk);
            }
        }
        if let Some((from, to, g_from)) = bracket {
            // Restart from the dense output at the located switch: `locate_switch` returns the
            // end on the new mode's side, so the restart state really lies in the new mode and
            // the next step's g0 has the new sign (re-integrating to the switch would land a
            // local error away, possibly still on the old side).
            let d = match dense {
                Some(d) => d,
                None => {
                    let (d, evaluations) = P::dense(system, t, h, &y, &trial, mode);
                    stats.evaluations += evaluations;
                    d
                }
            };
            dense = Some(d);
            let t_switch = locate_switch(system, &d, mode, from, to, g_from);
            let ys = if t_switch >= t_new { y_new } else { d.at(t_switch) };
            while next_sample < sample_times.len() && sample_times.at(next_sample) <= t_switch {
                let ts = sample_times.at(next_sample);
                sample(ts, &if ts >= t_switch { ys } else { dense_at(&mut dense, &mut stats, ts) }, mode);
                next_sample += 1;
            }
            stats.accepted += 1;
            stats.switches += 1;
            let hs = t_switch - t;
            t = t_switch;
            y = system.reset(t, &ys, mode);
            let new_mode = system.mode(t, &y);
            mode = if new_mode == mode { flip_hint(system, t, &y, mode) } else { new_mode };
            k1 = system.derivative(t, &y, mode);
            stats.evaluations += 1;
            h = hs.max(h * 0.5);
            last_rejected = false;
            continue;
        }
        // The step's samples a batch at a time: their states first (independent evaluations of
        // one polynomial), then handed over in order, so that the samples' own evaluations (a
        // chain of divisions each, independent of one another) follow with nothing between.
        let mut batch = [(0.0, [0.0; N]); SAMPLE_BATCH];
        while next_sample < sample_times.len() && sample_times.at(next_sample) <= t_new {
            let mut held = 0;
            while held < SAMPLE_BATCH
                && next_sample < sample_times.len()
                && sample_times.at(next_sample) <= t_new
            {
                let ts = sample_times.at(next_sample);
                batch[held] = (ts, if ts >= t_new { y_new } else { dense_at(&mut dense, &mut stats, ts) });
                held += 1;
                next_sample += 1;
            }
            for (ts, ys) in &batch[..held] {
                sample(*ts, ys, mode);
            }
        }
        stats.accepted += 1;
        for v in &y_new {
            if !v.is_finite() {
                return Err(SolverError::NonFinite { t: t_new });
            }
        }
        t = t_new;
        y = y_new;
        k1 = trial.f_new;
        // PI step-size controller (Hairer & Wanner; DOP853 uses beta = 0, a plain controller).
        // x^0 is 1 for every x (IEEE 754 pow), so a plain controller skips that pow.
        let memory = if P::BETA == 0.0 { 1.0 } else { err_prev.powf(P::BETA) };
        let mut fac = 0.9 * e.max(1e-10).powf(exponent + 0.75 * P::BETA) * memory;
        fac = fac.clamp(P::MIN_FACTOR, P::MAX_FACTOR);
        if last_rejected {
            fac = fac.min(1.0);
        }
        h *= fac;
        if at_kink && !last_rejected {
            h = h.max(h_free);
        }
        err_prev = e.max(1e-4);
        last_rejected = false;
    }
    // Any samples at exactly t_end not yet emitted (rounding) get the final state.
    while next_sample < sample_times.len() {
        sample(sample_times.at(next_sample), &y, mode);
        next_sample += 1;
    }
    Ok(stats)
}

/// After a located switch, `mode()` may still report the old mode because the state sits on
/// the boundary to rounding. Decide from the switching function just past the switch.
fn flip_hint<const N: usize, S: HybridSystem<N>>(system: &S, t: f64, y: &[f64; N], mode: S::Mode) -> S::Mode {
    // Probe a short Euler step ahead in the current mode and ask for the mode there.
    let f = system.derivative(t, y, mode);
    let dt = 1e-9;
    let mut probe = *y;
    for i in 0..N {
        probe[i] += dt * f[i];
    }
    system.mode(t + dt, &probe)
}

/// Dormand & Prince 5(4) (1980) with DOPRI5's dense output.
struct Dopri5;

impl<const N: usize> Pair<N> for Dopri5 {
    type Stages = [[f64; N]; 6];
    type Dense = Dense<N, 4>;
    const ORDER: f64 = 5.0;
    const BETA: f64 = 0.04;
    const MIN_FACTOR: f64 = 0.2;
    const MAX_FACTOR: f64 = 10.0;
    const EVALUATIONS: usize = 6;
    const SCAN_POINTS: usize = 0;

    fn step<S: HybridSystem<N>>(
        system: &S,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        mode: S::Mode,
        tol: &Tolerances,
    ) -> Trial<N, Self::Stages> {
        let k2 = system.derivative(t + C2 * h, &axpy(y, h, &[(A21, k1)]), mode);
        let k3 = system.derivative(t + C3 * h, &axpy(y, h, &[(A31, k1), (A32, &k2)]), mode);
        let k4 = system.derivative(t + C4 * h, &axpy(y, h, &[(A41, k1), (A42, &k2), (A43, &k3)]), mode);
        let k5 = system.derivative(
            t + C5 * h,
            &axpy(y, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
            mode,
        );
        let k6 = system.derivative(
            t + h,
            &axpy(y, h, &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)]),
            mode,
        );
        let y_new = axpy(y, h, &[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
        let k7 = system.derivative(t + h, &y_new, mode);
        let mut err = [0.0; N];
        for i in 0..N {
            err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        let error = (scaled_sq(tol, y, &y_new, &err) / N as f64).sqrt();
        Trial { y_new, f_new: k7, error, stages: [*k1, k2, k3, k4, k5, k6] }
    }

    fn dense<S: HybridSystem<N>>(
        _system: &S,
        t: f64,
        h: f64,
        y: &[f64; N],
        trial: &Trial<N, Self::Stages>,
        _mode: S::Mode,
    ) -> (Dense<N, 4>, usize) {
        let [k1, _k2, k3, k4, k5, k6] = &trial.stages;
        let (y_new, k7) = (&trial.y_new, &trial.f_new);
        let mut f = [[0.0; N]; 4];
        for i in 0..N {
            let dy = y_new[i] - y[i];
            let bspl = h * k1[i] - dy;
            f[0][i] = dy;
            f[1][i] = bspl;
            f[2][i] = dy - h * k7[i] - bspl;
            f[3][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        (Dense { t0: t, h, y0: *y, f }, 0)
    }
}

/// DOP853: Dormand & Prince's 8(5,3) pair with its 7th-order dense output, as in Hairer's
/// `dop853.f` (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., Section II.10). The
/// coefficients are Hairer's, to the digits of `dop853.f` (the same digits as scipy's
/// `dop853_coefficients.py`), rounded to f64.
struct Dop853;

/// sum_j a_j k_j over the stages of `k` that `a` reaches, the states in vector lanes (as in
/// [`axpy`]). A zero a_j is passed over: adding its term (+-0) leaves every finite sum as it
/// was, a sum that starts at +0 never being -0, so the sums are the same to the bit; the
/// tableau is a third zeros.
#[inline]
fn weighted<const N: usize>(a: &[f64], k: &[[f64; N]]) -> [f64; N] {
    let mut s = [0.0; N];
    for (aj, kj) in a.iter().zip(k) {
        if *aj == 0.0 {
            continue;
        }
        for (si, ki) in s.iter_mut().zip(kj.iter()) {
            *si += aj * ki;
        }
    }
    s
}

/// y + h sum_j a_j k_j over the first `stages` of `k`.
#[inline]
fn combine<const N: usize>(y: &[f64; N], h: f64, a: &[f64], k: &[[f64; N]]) -> [f64; N] {
    let s = weighted(a, k);
    std::array::from_fn(|i| y[i] + h * s[i])
}

impl<const N: usize> Pair<N> for Dop853 {
    /// The 12 stages and the derivative at the new point (Hairer's k1..k12 and k4 reused).
    type Stages = [[f64; N]; 13];
    type Dense = Dense<N, 7>;
    const ORDER: f64 = 8.0;
    const BETA: f64 = 0.0;
    const MIN_FACTOR: f64 = 0.333;
    const MAX_FACTOR: f64 = 6.0;
    const EVALUATIONS: usize = 12;
    /// DOP853's steps are long enough to pass a short excursion past the stop speed (2 of 8
    /// switches missed at rtol 1e-9 with the Table 4 flywheel at 7,500 kg/m^3): read g at 7
    /// interior points of each step.
    const SCAN_POINTS: usize = 8;

    fn step<S: HybridSystem<N>>(
        system: &S,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        mode: S::Mode,
        tol: &Tolerances,
    ) -> Trial<N, Self::Stages> {
        let mut k = [[0.0; N]; 13];
        k[0] = *k1;
        for s in 1..12 {
            let ys = combine(y, h, &DOP853_A[s][..s], &k[..s]);
            k[s] = system.derivative(t + DOP853_C[s] * h, &ys, mode);
        }
        let y_new = combine(y, h, &DOP853_B, &k[..12]);
        k[12] = system.derivative(t + h, &y_new, mode);
        // Hairer's error estimate: the 5th-order estimate, scaled by the 3rd-order one.
        let err5 = weighted(&DOP853_E5, &k);
        let err3 = weighted(&DOP853_E3, &k);
        let e5 = scaled_sq(tol, y, &y_new, &err5);
        let e3 = scaled_sq(tol, y, &y_new, &err3);
        let error =
            if e5 == 0.0 && e3 == 0.0 { 0.0 } else { h.abs() * e5 / (N as f64 * (e5 + 0.01 * e3)).sqrt() };
        Trial { y_new, f_new: k[12], error, stages: k }
    }

    fn dense<S: HybridSystem<N>>(
        system: &S,
        t: f64,
        h: f64,
        y: &[f64; N],
        trial: &Trial<N, Self::Stages>,
        mode: S::Mode,
    ) -> (Dense<N, 7>, usize) {
        let mut k = [[0.0; N]; 16];
        k[..13].copy_from_slice(&trial.stages);
        for s in 13..16 {
            let ys = combine(y, h, &DOP853_A[s][..s], &k[..s]);
            k[s] = system.derivative(t + DOP853_C[s] * h, &ys, mode);
        }
        let mut f = [[0.0; N]; 7];
        for i in 0..N {
            let dy = trial.y_new[i] - y[i];
            f[0][i] = dy;
            f[1][i] = h * k[0][i] - dy;
            f[2][i] = 2.0 * dy - h * (trial.f_new[i] + k[0][i]);
        }
        for (r, row) in DOP853_D.iter().enumerate() {
            let s = weighted(row, &k);
            f[3 + r] = s.map(|v| h * v);
        }
        (Dense { t0: t, h, y0: *y, f }, 3)
    }
}

#[allow(clippy::too_many_arguments)] // the solver state, passed rather than bundled for one call
fn initial_step<const N: usize, S: HybridSystem<N>>(
    system: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    mode: S::Mode,
    tol: &Tolerances,
    max_step: f64,
    order: f64,
    stats: &mut SolverStats,
) -> f64 {
    // Hairer-Wanner's starting-step heuristic (`hinit` of DOPRI5 and DOP853).
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..N {
        let sc = tol.atol + tol.rtol * y[i].abs();
        d0 += (y[i] / sc).powi(2);
        d1 += (f0[i] / sc).powi(2);
    }
    let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    let h0 = h0.min(max_step);
    let y1 = axpy(y, h0, &[(1.0, f0)]);
    let f1 = system.derivative(t + h0, &y1, mode);
    stats.evaluations += 1;
    let mut d2 = 0.0;
    for i in 0..N {
        let sc = tol.atol + tol.rtol * y[i].abs();
        d2 += ((f1[i] - f0[i]) / sc).powi(2);
    }
    let d2 = (d2 / N as f64).sqrt() / h0;
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(1.0 / order) };
    (100.0 * h0).min(h1).min(max_step)
}

/// Finds the switching time on the dense output by the Illinois variant of regula falsi.
fn locate_switch<const N: usize, S: HybridSystem<N>, D: Interpolant<N>>(
    system: &S,
    dense: &D,
    mode: S::Mode,
    mut a: f64,
    mut b: f64,
    mut ga: f64,
) -> f64 {
    let mut gb = system.switching(b, &dense.at(b), mode);
    let mut side = 0;
    for _ in 0..100 {
        if (b - a).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0) {
            break;
        }
        let c = (a * gb - b * ga) / (gb - ga);
        let c = if c.is_finite() && c > a && c < b { c } else { 0.5 * (a + b) };
        let gc = system.switching(c, &dense.at(c), mode);
        if gc == 0.0 {
            return c;
        }
        if gc.signum() == gb.signum() {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    // The end on the new-mode side, so the restart really is past the switch.
    b
}
