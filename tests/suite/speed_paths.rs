//! The faster solver and road paths of issue 32 give the same bits as the code they replaced:
//! every sample column and solver counter of runs covering each path (DOP853 and
//! Dormand-Prince 5(4) dense output at every sample, located switches, the slider-dynamics
//! model's six states, the exact discretisation on the step, a bump, a sine and an ISO road with
//! its fade-in and knots, a series network's substeps, a long run in several chunks) hashed and
//! held to the digests of the build before the change (`d842f3b`, computed there with this
//! same file). And the FFT with its twiddles from one table against the per-stage twiddles it
//! replaced, written out here, bit for bit.

use inerterlab::model::flywheel::FlywheelDesign;
use inerterlab::model::ode::Tolerances;
use inerterlab::model::quarter_car::{
    simulate, simulate_chunks, simulate_with, Inerter, Response, Simulation, Solver, VariableInerter,
    VariableModel,
};
use inerterlab::model::road::{iso8608, Bump, BumpShape, Profile, RandomRoad, Road, Sine};
use inerterlab::model::spectral::{fft, Complex};
use inerterlab::model::strut::{Element, Strut};

fn iso(seed: u64) -> Road {
    Road {
        speed: Some(20.0),
        profile: Profile::Iso8608(RandomRoad {
            roughness: iso8608::class_roughness('C').unwrap(),
            waviness: 2.0,
            seed,
            band: iso8608::DEFAULT_BAND,
            length: None,
        }),
    }
}

fn series() -> Strut {
    let s = Strut::new;
    s(Element::Parallel(vec![
        s(Element::Spring(22000.0)),
        s(Element::Damper(1200.0)),
        s(Element::Series(vec![
            s(Element::Spring(40000.0)),
            s(Element::Inerter(25.0)),
            s(Element::Damper(3000.0)),
        ])),
    ]))
}

fn run(inerter: Inerter, road: Road, duration: f64, rtol: f64) -> Simulation {
    let mut sim = Simulation::paper(inerter);
    sim.road = road;
    sim.duration = duration;
    sim.tolerances = Tolerances { rtol, atol: rtol * 1e-3, max_step: 0.0 };
    sim
}

/// blake3 of every sample's bits, column by column, and of the solver's counters.
fn digest(r: &Response) -> String {
    let mut h = blake3::Hasher::new();
    for column in r.samples.columns() {
        h.update(&(column.len() as u64).to_le_bytes());
        for v in column {
            h.update(&v.to_bits().to_le_bytes());
        }
    }
    let s = r.stats;
    for n in [s.accepted, s.rejected, s.evaluations, s.switches] {
        h.update(&(n as u64).to_le_bytes());
    }
    h.finalize().to_hex()[..16].to_string()
}

fn cases() -> Vec<(&'static str, Simulation, Solver)> {
    let variable = Inerter::variable(FlywheelDesign::TABLE4);
    let passive = Inerter::Passive { inertance: 6.0 };
    let sliders = Inerter::Variable(VariableInerter {
        flywheel: FlywheelDesign::TABLE4,
        model: VariableModel::SliderDynamics,
        slider_damping: 5.0,
    });
    let bump = Road {
        speed: Some(10.0),
        profile: Profile::Bump(Bump { height: 0.05, length: 1.3, shape: BumpShape::Cosine, start: 0.2537 }),
    };
    let sine = Road { speed: None, profile: Profile::Sine(Sine { amplitude: 0.01, frequency: 3.3 }) };
    let mut strut = run(Inerter::None, iso(3), 4.0, 1e-9);
    strut.strut = Some(series());
    vec![
        ("variable step, DOP853", run(variable, Road::step(0.1), 5.0, 1e-9), Solver::Auto),
        ("variable step, Dormand-Prince 5(4)", run(variable, Road::step(0.1), 5.0, 1e-7), Solver::Auto),
        (
            "momentum model, ISO road",
            run(
                Inerter::Variable(VariableInerter {
                    model: VariableModel::Momentum,
                    ..VariableInerter::paper(FlywheelDesign::TABLE4)
                }),
                iso(5),
                3.0,
                1e-9,
            ),
            Solver::Auto,
        ),
        ("slider dynamics, step", run(sliders, Road::step(0.1), 2.0, 1e-9), Solver::Auto),
        ("variable, ISO road", run(variable, iso(1), 4.0, 1e-9), Solver::Auto),
        ("passive, ISO road, adaptive", run(passive, iso(1), 3.0, 1e-9), Solver::Adaptive),
        ("passive, ISO road, exact", run(passive, iso(1), 20.0, 1e-9), Solver::Auto),
        ("none, ISO road, exact", run(Inerter::None, iso(2), 20.0, 1e-9), Solver::Auto),
        ("passive, step, exact", run(passive, Road::step(0.1), 5.0, 1e-9), Solver::Auto),
        ("passive, bump, exact", run(passive, bump, 3.0, 1e-9), Solver::Auto),
        ("passive, sine, exact", run(passive, sine, 4.0, 1e-9), Solver::Auto),
        ("series network, ISO road, exact", strut, Solver::Auto),
        ("passive, ISO road, 70 s in two chunks", run(passive, iso(4), 70.0, 1e-9), Solver::Auto),
    ]
}

/// The digests of `d842f3b` (before the change), in the order of `cases`.
const BEFORE: [&str; 13] = [
    "31577246eeff8699",
    "542711c599efb45b",
    "52b5a28738a36cc8",
    "35697b12e8896d1e",
    "4569819fa651434d",
    "cb58a6dbb6d63648",
    "ff355533ce8889cd",
    "fd3d6ad5fb695d0b",
    "c2bede9bd7f57c95",
    "890e86291282c0d3",
    "5fb38d594a2431dc",
    "65553f16e39b2dec",
    "3ea3126413d6f6b4",
];

#[test]
fn every_path_gives_the_bits_it_gave_before() {
    let mut moved = Vec::new();
    for ((name, sim, solver), before) in cases().into_iter().zip(BEFORE) {
        let now = digest(&simulate_with(&sim, solver).unwrap());
        println!("{name}: {now}");
        if now != before {
            moved.push(format!("{name}: {before} -> {now}"));
        }
    }
    assert!(moved.is_empty(), "runs whose bits moved:\n{}", moved.join("\n"));
}

#[test]
fn a_run_held_whole_is_its_chunks_end_to_end() {
    // 70 s at 1 kHz is 70,001 samples: two chunks of simulate_chunks, one of simulate.
    let sim = run(Inerter::Passive { inertance: 6.0 }, iso(4), 70.0, 1e-9);
    let whole = simulate(&sim).unwrap();
    let mut joined: [Vec<f64>; 6] = Default::default();
    let mut chunks = 0;
    simulate_chunks(&sim, &mut |c| {
        chunks += 1;
        for (j, column) in joined.iter_mut().zip(c.columns()) {
            j.extend_from_slice(column);
        }
        Ok(())
    })
    .unwrap();
    assert_eq!(chunks, 2);
    for (a, b) in whole.samples.columns().iter().zip(&joined) {
        assert_eq!(a.len(), 70_001);
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}

/// The radix-2 FFT before the change: its twiddles computed afresh at every stage.
fn fft_per_stage(data: &mut [Complex], inverse: bool) {
    let n = data.len();
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            data.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        let twiddles: Vec<Complex> = (0..half)
            .map(|k| Complex::from_polar(1.0, sign * 2.0 * std::f64::consts::PI * k as f64 / len as f64))
            .collect();
        for start in (0..n).step_by(len) {
            for (k, w) in twiddles.iter().enumerate() {
                let a = data[start + k];
                let b = data[start + k + half] * *w;
                data[start + k] = a + b;
                data[start + k + half] = a - b;
            }
        }
        len *= 2;
    }
}

#[test]
fn the_fft_with_one_twiddle_table_is_the_per_stage_fft_to_the_bit() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut draw = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for bits in [1, 2, 3, 7, 12, 17] {
        let data: Vec<Complex> = (0..1usize << bits).map(|_| Complex::new(draw(), draw())).collect();
        for inverse in [false, true] {
            let (mut ours, mut before) = (data.clone(), data.clone());
            fft(&mut ours, inverse);
            fft_per_stage(&mut before, inverse);
            for (a, b) in ours.iter().zip(&before) {
                assert_eq!(
                    (a.re.to_bits(), a.im.to_bits()),
                    (b.re.to_bits(), b.im.to_bits()),
                    "n = 2^{bits}"
                );
            }
        }
    }
}
