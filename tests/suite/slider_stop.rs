//! The slider stop (`slider_stop: paper | slot_end`, `model::flywheel::SliderStop`) against
//! what is known without the model: the closed forms of Eqs 3-8 written out here for the Table 2
//! design with the stop inside the slot (e_max = L - t); the geometry check passing a design
//! that fits and still warning one whose slot runs past the rim; the paper's stop unchanged to
//! the bit (step simulations and formulas pinned before the option existed) and out of the cache
//! key; bad values refused at their field; and a `flywheel buildable` optimisation that, with the
//! stop inside the slot, evaluates slotted designs that pass.

use crate::support;

use inerterlab::model::flywheel::{FlywheelDesign, GeometryWarning, SliderStop};
use inerterlab::model::quarter_car::{
    simulate, Inerter, Response, Simulation, SliderMode, VariableInerter, VariableModel,
};
use inerterlab::model::variable_inerter::FlywheelInerter;
use inerterlab::{plan, spec, study};
use std::f64::consts::PI;
use std::path::Path;
use support::Project;

fn slot_end(d: FlywheelDesign) -> FlywheelDesign {
    FlywheelDesign { slider_stop: SliderStop::SlotEnd, ..d }
}

fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    assert!((got - want).abs() <= tol * want.abs(), "{what}: {got} against {want}");
}

/// Table 2 (rho 2700 kg/m^3, d_o 0.15 m, d_i 0.02 m, a 0.005 m, L 0.05 m, t 0.04 m, p 0.025 m,
/// k 1030 N/m, n 4), written out rather than read from the model.
const RHO: f64 = 2700.0;
const D_O: f64 = 0.15;
const D_I: f64 = 0.02;
const A: f64 = 0.005;
const L: f64 = 0.05;
const T: f64 = 0.04;
const P: f64 = 0.025;
const K: f64 = 1030.0;
const N: f64 = 4.0;

/// b with the sliders at e, from Eqs 2-6 as printed: (2 pi / p)^2 (J_disc - n J_slot + n J_slider(e)).
fn table2_inertance_at(e: f64) -> f64 {
    let l_o = D_I / 2.0 + A;
    let j_disc = RHO * PI * T * (D_O.powi(4) - D_I.powi(4)) / 32.0; // Eq 4
    let j_slot = RHO * L * T * T * ((L * L + T * T) / 12.0 + (l_o + L / 2.0).powi(2)); // Eq 5
    let j_slider = RHO * PI * T.powi(3) / 6.0 * (T * T / 10.0 + (l_o + e + T / 2.0).powi(2)); // Eq 6
    (2.0 * PI / P).powi(2) * (j_disc - N * j_slot + N * j_slider) // Eqs 2-3
}

/// The stop speed solving m w^2 (r_0 + e_max) = k e_max (Eq 7 at the stop) for w.
fn table2_stop_speed(e_max: f64) -> f64 {
    let m = RHO * PI * T.powi(3) / 6.0;
    let r_0 = D_I / 2.0 + A + T / 2.0;
    (K * e_max / (m * (r_0 + e_max))).sqrt()
}

#[test]
fn the_stop_inside_the_slot_gives_the_closed_forms_for_table2() {
    // e_max = L - t = 10 mm (the paper's L - t/2: 30 mm).
    let (inside, paper) = (slot_end(FlywheelDesign::TABLE2), FlywheelDesign::TABLE2);
    assert_rel(inside.slider_travel(), L - T, 1e-15, "e_max inside the slot");
    assert_rel(paper.slider_travel(), L - T / 2.0, 1e-15, "e_max at the paper's stop");
    assert!((inside.slider_travel() - 0.010).abs() < 1e-15);

    // Stop speed: 50.30 rad/s inside the slot, 72.49 rad/s at the paper's stop.
    let w_inside = table2_stop_speed(L - T);
    assert!((w_inside - 50.2969).abs() < 1e-4, "{w_inside}");
    assert_rel(inside.stop_speed(), w_inside, 1e-14, "stop speed inside the slot");
    assert_rel(paper.stop_speed(), table2_stop_speed(L - T / 2.0), 1e-14, "the paper's stop speed");
    // Eq 7 at that speed puts the free slider at the stop, and the clamp of Eq 8 holds it there.
    assert_rel(inside.free_slider_position(w_inside), L - T, 1e-12, "Eq 7 at the stop speed");
    assert_eq!(inside.slider_position(1.5 * w_inside), inside.slider_travel());
    assert!(inside.slider_position(0.9 * w_inside) < L - T);

    // b at the stop: 282.93 kg inside the slot, 333.22 kg at the paper's; b at rest 264.64 kg in both.
    let b_inside = table2_inertance_at(L - T);
    assert!((b_inside - 282.930).abs() < 1e-3, "{b_inside}");
    let (rest, top) = inside.inertance_range();
    assert_rel(top, b_inside, 1e-13, "b at the stop inside the slot");
    assert_rel(rest, table2_inertance_at(0.0), 1e-13, "b at rest");
    assert_eq!(inside.inertance_range().0, paper.inertance_range().0);
    assert_rel(
        paper.inertance_range().1,
        table2_inertance_at(L - T / 2.0),
        1e-13,
        "the paper's b at the stop",
    );
    for w in [w_inside, 2.0 * w_inside, 500.0] {
        assert_rel(inside.inertance(w), b_inside, 1e-13, "b(omega) past the stop speed");
    }

    // The quarter car's "at stop" mode: the same speed and b, in every model.
    for model in VariableModel::ALL {
        let car = FlywheelInerter::new(VariableInerter { flywheel: inside, model, slider_damping: 0.0 });
        assert_rel(car.stop_speed, w_inside, 1e-14, "the quarter car's stop speed");
        assert_rel(
            car.inertance(3.0 * w_inside, SliderMode::AtStop),
            b_inside,
            1e-13,
            "b in the at-stop mode",
        );
        let v = |omega: f64| omega * P / (2.0 * PI);
        if model != VariableModel::SliderDynamics {
            assert_eq!(car.mode(v(1.01 * w_inside), [0.0; 2]), SliderMode::AtStop);
            assert_eq!(car.mode(v(0.99 * w_inside), [0.0; 2]), SliderMode::Free);
        } else {
            // The slider's own state must be on the stop as well.
            assert_eq!(car.mode(v(1.01 * w_inside), [L - T, 0.0]), SliderMode::AtStop);
            assert_eq!(car.mode(v(1.01 * w_inside), [0.5 * (L - T), 0.0]), SliderMode::Free);
        }
    }
}

/// A step through the quarter car: with the stop inside the slot, b(t) rises to the closed-form
/// b at that stop and no further, in the quasi-static and the slider-dynamics model.
#[test]
fn a_step_holds_b_at_the_stop_inside_the_slot() {
    for model in [VariableModel::QuasiStatic, VariableModel::SliderDynamics] {
        let flywheel = slot_end(FlywheelDesign::TABLE2);
        let inerter = Inerter::Variable(VariableInerter { flywheel, model, slider_damping: 0.0 });
        let r = simulate(&Simulation { duration: 1.0, ..Simulation::paper(inerter) }).unwrap();
        let omega_max = r.flywheel_speed.iter().fold(0.0, |m: f64, w| m.max(w.abs()));
        assert!(omega_max > 1.2 * table2_stop_speed(L - T), "{model:?}: the step must pass the stop speed");
        let b_max = r.inertance.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_rel(b_max, table2_inertance_at(L - T), 1e-9, "the highest b(t)");
        let paper = Inerter::Variable(VariableInerter {
            flywheel: FlywheelDesign::TABLE2,
            model,
            slider_damping: 0.0,
        });
        let r = simulate(&Simulation { duration: 1.0, ..Simulation::paper(paper) }).unwrap();
        let b_max = r.inertance.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(b_max > 1.1 * table2_inertance_at(L - T), "{model:?}: the paper's stop is further out");
    }
}

fn past_slot_end(w: &[GeometryWarning]) -> bool {
    w.iter().any(|w| matches!(w, GeometryWarning::SliderPastSlotEnd { .. }))
}

#[test]
fn the_geometry_check_passes_a_slider_that_fits_and_warns_a_slot_past_the_rim() {
    // Table 2 with a 20 mm disc: slots end at r = 65 mm inside the 75 mm rim, half-width 10 mm
    // below L_o tan(pi/4) = 15 mm. Inside the slot the slider's edge is at 65 mm: no warning.
    let thin = FlywheelDesign { thickness: 0.02, ..FlywheelDesign::TABLE2 };
    assert_eq!(slot_end(thin).check().unwrap(), vec![]);
    // At the paper's stop its outer half is past the slot's end: 75 mm against 65 mm.
    let paper = thin.check().unwrap();
    match paper.as_slice() {
        [GeometryWarning::SliderPastSlotEnd { slider_edge, slot_end, stop: SliderStop::Paper }] => {
            assert_rel(*slider_edge, 0.075, 1e-12, "the paper's slider edge");
            assert_rel(*slot_end, 0.065, 1e-12, "the slot's end");
        }
        other => panic!("{other:?}"),
    }
    // Table 2 itself: inside the slot the slider fits; its slots still overlap at the hub.
    let table2 = slot_end(FlywheelDesign::TABLE2).check().unwrap();
    assert!(!past_slot_end(&table2), "{table2:?}");
    assert!(table2.iter().any(|w| matches!(w, GeometryWarning::SlotsOverlap { .. })), "{table2:?}");
    // Table 4's slots run past the rim (55 mm against 50 mm): the slider at the slot's end is
    // past the rim, so both warnings stay, the message naming the stop it was checked at.
    let table4 = slot_end(FlywheelDesign::TABLE4).check().unwrap();
    assert!(table4.iter().any(|w| matches!(w, GeometryWarning::SlotPastRim { .. })), "{table4:?}");
    let past = table4.iter().find(|w| matches!(w, GeometryWarning::SliderPastSlotEnd { .. })).unwrap();
    assert!(past.to_string().contains("e = L - t,"), "{past}");
    // A slot shorter than the slider is an error at slot_length only inside the slot (L >= t).
    let short = FlywheelDesign { slot_length: 0.03, ..FlywheelDesign::TABLE2 };
    assert!(short.check().is_ok());
    let err = slot_end(short).check().unwrap_err().to_string();
    assert!(err.contains("slot_length") && err.contains("L - t "), "{err}");
}

/// The columns of a response, hashed by their bits.
fn digest(r: &Response) -> String {
    let mut h = blake3::Hasher::new();
    for column in r.columns() {
        for x in column {
            h.update(&x.to_bits().to_le_bytes());
        }
    }
    h.finalize().to_hex().to_string()
}

/// The paper's stop, the default, to the bit as it was before the option existed: these digests
/// and bits were taken at commit 88701f4 (a model change that moves them on purpose retakes them).
#[test]
fn the_papers_stop_is_unchanged_to_the_bit() {
    let pinned = [
        (
            FlywheelDesign::TABLE4,
            VariableModel::QuasiStatic,
            "e86977b278b7a8aede0ea9b0abd3c0bc65fcf4c610bb5a2b80844f484838bc51",
        ),
        (
            FlywheelDesign::TABLE4,
            VariableModel::SliderDynamics,
            "15589d0869fe1246820067b65072114e6fedb830b34b770ce3596d33b0e688b4",
        ),
        (
            FlywheelDesign::TABLE2,
            VariableModel::QuasiStatic,
            "3f786097523667e9e706273e36191e3cf566e7f5e8b941d7b3903426494e1f75",
        ),
        (
            FlywheelDesign::TABLE2,
            VariableModel::SliderDynamics,
            "9f282b7f3c42c5ab96ce01de4fb1ee46fdebc11ea324ea7108acc0a0f09b8bc1",
        ),
    ];
    for (flywheel, model, want) in pinned {
        assert_eq!(flywheel.slider_stop, SliderStop::Paper);
        let inerter = Inerter::Variable(VariableInerter { flywheel, model, slider_damping: 0.0 });
        let r = simulate(&Simulation { duration: 1.0, ..Simulation::paper(inerter) }).unwrap();
        assert_eq!(r.len(), 1001);
        assert_eq!(digest(&r), want, "{model:?}");
        // The stop inside the slot is another design: its step differs.
        let inside =
            Inerter::Variable(VariableInerter { flywheel: slot_end(flywheel), model, slider_damping: 0.0 });
        assert_ne!(
            digest(&simulate(&Simulation { duration: 1.0, ..Simulation::paper(inside) }).unwrap()),
            want
        );
    }
    let bits = |d: FlywheelDesign| {
        let (rest, top) = d.inertance_range();
        [d.slider_travel(), d.stop_speed(), rest, top].map(f64::to_bits)
    };
    assert_eq!(
        bits(FlywheelDesign::TABLE4),
        [0x3f9999999999999a, 0x40646d8f8eeabe8c, 0x4006802bf8ee9625, 0x4014a98ff3af46b6]
    );
    assert_eq!(
        bits(FlywheelDesign::TABLE2),
        [0x3f9eb851eb851eb9, 0x40521f13182080e7, 0x40708a440d9a08c8, 0x4074d38f8387cf6b]
    );
}

fn spec_key(flywheel: &str) -> Result<(String, plan::Fields), spec::SpecError> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = spec::Presets::load(&root.join("experiments"), root).unwrap();
    let text = format!(
        "name: stops\nstudy: quarter-car\nduration: 1\nconfigurations:\n  A: {{ inerter: {{ variable: {{ flywheel: {flywheel} }} }} }}\n"
    );
    let s = study::parse_study("stops.yaml", &text, &presets)?;
    let task = study::tasks(&s).remove(0);
    let fields = task.fields();
    Ok((task.key, fields))
}

#[test]
fn the_papers_stop_stays_out_of_the_key_and_the_stop_inside_the_slot_names_itself() {
    let (default, fields) = spec_key("table4").unwrap();
    assert!(fields.keys().all(|k| !k.contains("slider_stop")), "{fields:?}");
    // The key Simulation::paper of Table 4 had before the option (tests/suite/keys.rs pins it too).
    assert_eq!(
        plan::key_of_inputs(
            inerterlab::compute::SIMULATION,
            &Simulation::paper(Inerter::variable(FlywheelDesign::TABLE4))
        ),
        "384a079892dd595e7f30622f4204a48ac1979ccd43f3e173951b3fbd68defe5e"
    );
    assert_eq!(spec_key("{ preset: table4, slider_stop: paper }").unwrap().0, default);
    let (inside, fields) = spec_key("{ preset: table4, slider_stop: slot_end }").unwrap();
    assert_ne!(inside, default);
    assert_eq!(fields["inerter.variable.flywheel.slider_stop"], plan::Field::Text("slot_end".into()));
    // A bad value is refused at its field, with a did-you-mean.
    let err = spec_key("{ preset: table4, slider_stop: slot-end }").unwrap_err();
    assert_eq!(err.path, "configurations.A.inerter.variable.flywheel.slider_stop");
    assert!(err.location.is_some() && err.message.contains("did you mean `slot_end`"), "{err}");
    let err = spec_key("{ preset: table4, slider_stop: 3 }").unwrap_err();
    assert_eq!(err.path, "configurations.A.inerter.variable.flywheel.slider_stop", "{err}");
}

/// A `flywheel buildable` front over slot length and count, Table 4's disc widened to 120 mm so
/// that its slots (L <= 45 mm) end inside the rim: with the stop inside the slot the search
/// evaluates slotted designs that pass; at the paper's stop none does, and the report names the
/// option.
const BUILDABLE: &str = "name: stops
study: optimisation
vehicle: table3
road: { step: { height: 0.1 } }
duration: 0.5
sample_rate: 200
configuration:
  inerter: { variable: { flywheel: { preset: table4, outer_diameter: 0.12, slider_stop: slot_end } } }
variables:
  inerter.variable.flywheel.slot_length: [0.03, 0.045]
  inerter.variable.flywheel.slot_count: [0, 4]
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
constraints: [ flywheel buildable ]
algorithm: { nsga2: { population: 8, generations: 2, seed: 1 } }
";

/// (slotted designs evaluated, of them buildable and feasible) from `results --all`.
fn slotted_counts(p: &Project) -> (usize, usize) {
    let (code, out, err) = p.cli(&["results", "stops", "--all"]);
    assert_eq!(code, 0, "{out}{err}");
    let mut lines = out.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |c: &str| header.iter().position(|h| *h == c).unwrap_or_else(|| panic!("{c}: {header:?}"));
    let (n, buildable, feasible) =
        (at("inerter.variable.flywheel.slot_count"), at("flywheel.buildable"), at("feasible"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let slotted: Vec<&Vec<&str>> = rows.iter().filter(|r| r[n].parse::<f64>().unwrap() > 0.0).collect();
    let passing = slotted.iter().filter(|r| r[buildable] == "1" && r[feasible] == "1").count();
    (slotted.len(), passing)
}

#[test]
fn a_buildable_front_with_the_stop_inside_the_slot_keeps_slotted_designs() {
    let p = Project::with(&[("stops.yaml", BUILDABLE)]);
    p.run_ok();
    let (slotted, passing) = slotted_counts(&p);
    assert!(slotted > 0 && passing == slotted, "{passing} of {slotted} slotted designs buildable");
    let report = std::fs::read_to_string(p.path("reports/stops.md")).unwrap();
    assert!(!report.contains("decides this study"), "{report}");

    let paper = Project::with(&[("stops.yaml", &BUILDABLE.replace(", slider_stop: slot_end", ""))]);
    paper.run_ok();
    let (slotted, passing) = slotted_counts(&paper);
    assert!(
        slotted > 0 && passing == 0,
        "{passing} of {slotted} slotted designs buildable at the paper's stop"
    );
    let report = std::fs::read_to_string(paper.path("reports/stops.md")).unwrap();
    assert!(report.contains("decides this study"), "{report}");
    assert!(report.contains("`slider_stop: slot_end` on the flywheel"), "{report}");
}

/// `inerterlab ARGS`: (exit code, stdout, stderr).
fn inerterlab(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerterlab")).args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

#[test]
fn the_command_line_sets_the_stop_by_name() {
    let inertance = |set: &str| {
        inerterlab(&["inertance", "--flywheel", "table2", "--set", set, "--omega", "100", "--format", "csv"])
    };
    let (code, out, err) = inertance("slider_stop=slot_end");
    assert_eq!(code, 0, "{err}");
    let row: Vec<f64> = out.lines().nth(1).unwrap().split(',').map(|c| c.parse().unwrap()).collect();
    assert_rel(row[1], L - T, 1e-14, "e at 100 rad/s");
    assert_rel(row[3], table2_inertance_at(L - T), 1e-13, "b at 100 rad/s");
    let (code, _, err) = inertance("slider_stop=inside");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("slider_stop") && err.contains("known: paper, slot_end"), "{err}");
}
