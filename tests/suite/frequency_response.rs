//! `study: frequency-response` and `inerterlab response`: the spec, the results columns the
//! optimisation uses (h2.J1, h2.J3, h2.J5, mode<i>.frequency, mode<i>.damping_ratio), the
//! gain rows, the JSON contract, and located errors.

use crate::support;

use inerterlab::model::linear::LinearQuarterCar;
use inerterlab::model::quarter_car::{Inerter, Vehicle};
use inerterlab::model::strut::{Element, Strut};
use serde_json::Value;
use support::Project;

const NETWORKS: &str = "name: nets
study: frequency-response
vehicle: table3
frequency: { from: 0.5, to: 20, points: 5 }
configurations:
  Conventional: { inerter: none }
  Parallel 6 kg: { inerter: { passive: { inertance: 6 } } }
  Series:
    strut: { parallel: [ { spring: 22000 }, { series: [ { damper: 1500 }, { inerter: 100, name: b } ] } ] }
vary:
  strut.b: [50, 200]
";

/// A one-shot command (no `--root`) run in the project folder.
fn oneshot(p: &Project, args: &[&str]) -> (i32, String, String) {
    p.oneshot_within(args, std::time::Duration::from_secs(60))
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

fn series(b: f64) -> Strut {
    let s = |e| Strut::new(e);
    s(Element::Parallel(vec![
        s(Element::Spring(22000.0)),
        s(Element::Series(vec![s(Element::Damper(1500.0)), s(Element::Inerter(b))])),
    ]))
}

#[test]
fn results_rows_carry_h2_and_modes_equal_to_the_model() {
    let p = Project::with(&[("nets.yaml", NETWORKS)]);
    let (code, out, err) = p.cli(&["run"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(p.path("reports/nets.html").exists());
    let (code, out, err) = p.cli(&["results", "nets", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let rows = json(&out);
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4, "{rows:?}");
    let configs: Vec<&str> = rows.iter().map(|r| r["configuration"].as_str().unwrap()).collect();
    assert_eq!(configs, ["Conventional", "Parallel 6 kg", "Series", "Series"]);
    for key in ["h2.J1", "h2.J3", "h2.J5", "mode1.frequency", "mode1.damping_ratio", "mode2.frequency"] {
        assert!(rows.iter().all(|r| r[key].is_f64()), "{key}");
    }
    let v = Vehicle::TABLE3;
    let check = |row: &Value, car: LinearQuarterCar| {
        let h2 = car.h2(5e-7, 25.0).unwrap();
        assert_eq!(row["h2.J1"].as_f64(), Some(h2.j1));
        assert_eq!(row["h2.J3"].as_f64(), Some(h2.j3));
        assert_eq!(row["h2.J5"].as_f64(), Some(h2.j5));
        let m = car.modes();
        assert_eq!(row["mode1.frequency"].as_f64(), Some(m[0].frequency));
        assert_eq!(row["mode2.damping_ratio"].as_f64(), Some(m[1].damping_ratio));
    };
    check(&rows[1], LinearQuarterCar::with_inerter(&v, &Inerter::Passive { inertance: 6.0 }).unwrap());
    assert_eq!(rows[3]["strut.b"].as_f64(), Some(200.0));
    assert!(rows[0]["strut.b"].is_null());
    check(&rows[3], LinearQuarterCar::with_strut(&v, &series(200.0)).unwrap());
    // A series network has a real eigenvalue as well: a real pole, said by its time constant
    // -1/lambda, not a third mode of damping ratio 1.
    assert!(
        rows[3]["mode3.frequency"].is_null() && rows[3]["mode3.damping_ratio"].is_null(),
        "{:?}",
        rows[3]
    );
    let car = LinearQuarterCar::with_strut(&v, &series(200.0)).unwrap();
    let real: Vec<f64> = car.eigenvalues().iter().filter(|l| l.im == 0.0).map(|l| l.re).collect();
    assert_eq!(real.len(), 1, "{:?}", car.eigenvalues());
    assert_eq!(rows[3]["pole1.time_constant"].as_f64(), Some(-1.0 / real[0]));
    assert!(rows[0]["pole1.time_constant"].is_null());
    // The report lists it under real poles, in ms, and no mode of damping ratio 1.
    let md = std::fs::read_to_string(p.path("reports/nets.md")).unwrap();
    let poles = md
        .split("Real poles: the time constant of each real eigenvalue")
        .nth(1)
        .expect("a table of real poles");
    assert!(
        poles.contains("Real pole 1 time constant (ms)") && poles.contains(&format!("{:.2}", -1e3 / real[0])),
        "{poles}"
    );
    let modes =
        md.split("Modes: natural frequency and damping ratio of each eigenvalue pair").nth(1).unwrap();
    assert!(!modes.split("Real poles").next().unwrap().contains("Mode 3"), "{modes}");

    let (code, out, err) = p.cli(&["results", "nets", "--frequencies"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "study,configuration,strut.b,frequency,body_acceleration,body_acceleration_phase,dynamic_tire_load,dynamic_tire_load_phase,suspension_travel,suspension_travel_phase"
    );
    assert_eq!(lines.len(), 1 + 4 * 5);
    let last: Vec<&str> = lines[20].split(',').collect();
    assert_eq!(last[2], "200");
    assert_eq!(last[3].parse::<f64>().unwrap(), 20.0);
    let car = LinearQuarterCar::with_strut(&v, &series(200.0)).unwrap();
    let want = car.response(20.0).body_acceleration.norm();
    assert!((last[4].parse::<f64>().unwrap() - want).abs() <= 1e-12 * want);

    let (code, _, err) = p.cli(&["results", "nets", "--frequencies", "--series", "Series, b = 50 kg"]);
    assert_eq!(code, 2, "{err}");
    // The gain rows are built whole, so they are held to the memory budget (issue 27: 3.2
    // million rows took 2.3 GB under any budget).
    let (code, _, err) = p.cli(&["results", "nets", "--frequencies", "--memory", "1K"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--frequencies: 20 rows need about") && err.contains("over the memory budget"),
        "{err}"
    );
}

#[test]
fn bad_networks_are_located_errors() {
    let cases = [
        ("configurations:\n  X: { strut: { parallel: [ { damper: 1500 }, { inerter: 3 } ] } }\n", "6:15", "no static stiffness"),
        ("configurations:\n  X: { strut: { series: [ { spring: 1000 }, { damper: 0 } ] } }\n", "6:15", "decouples the masses"),
        ("configurations:\n  X: { strut: { parallel: [ { spring: 1000, damper: 3 } ] } }\n", "6:29", "exactly one of"),
        ("configurations:\n  X: { strut: { parallel: [ { sprin: 1000 } ] } }\n", "6:31", "did you mean `spring`"),
        ("configurations:\n  X: { strut: { parallel: [ { spring: -5 } ] } }\n", "6:39", "must be >= 0 N/m"),
        ("configurations:\n  X: { strut: { parallel: [] } }\n", "6:27", "empty"),
        (
            "configurations:\n  X: { strut: { parallel: [ { spring: 1, name: k }, { damper: 1, name: k } ] } }\n",
            "6:72",
            "already used",
        ),
        ("configurations:\n  X: { inerter: none }\nvary:\n  strut.b: [1]\n", "8:3", "unknown input path"),
        ("configurations:\n  X: { inerter: none }\nfrequency: { from: 5, to: 1, points: 3 }\n", "7:27", "must exceed"),
    ];
    let mut wrong = Vec::new();
    for (body, at, message) in cases {
        let text = format!("name: e\nstudy: frequency-response\nvehicle: table3\nkappa: 5e-7\n{body}");
        let p = Project::with(&[("e.yaml", &text)]);
        let (code, out, err) = p.cli(&["plan"]);
        if code != 2 || !(err.contains(&format!("e.yaml:{at}:")) && err.contains(message)) {
            wrong.push(format!("{body}: want {at} {message}, got {code}: {out}{err}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn response_json_has_the_contract_fields() {
    let p = Project::with(&[]);
    let (code, out, err) = oneshot(
        &p,
        &[
            "response",
            "--vehicle",
            "table3",
            "--inerter",
            "passive:6",
            "--frequency",
            "0.5,1,10",
            "--format",
            "json",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for key in ["frequency", "body_acceleration", "suspension_travel", "dynamic_tire_load"] {
        assert!(rows.iter().all(|r| r[key].is_f64()), "{key}");
    }
    let car = LinearQuarterCar::with_inerter(&Vehicle::TABLE3, &Inerter::Passive { inertance: 6.0 }).unwrap();
    assert_eq!(rows[2]["suspension_travel"].as_f64(), Some(car.response(10.0).suspension_travel.norm()));
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    assert!(modes[0]["frequency"].is_f64() && modes[0]["damping_ratio"].is_f64());
    // A passive inerter beside the spring and damper adds no state: no real pole.
    assert_eq!(v["real_poles"].as_array().map(Vec::len), Some(0));
    let h2 = car.h2(5e-7, 25.0).unwrap();
    assert_eq!(v["h2"]["J1"].as_f64(), Some(h2.j1));
    assert_eq!(v["h2"]["J5"].as_f64(), Some(h2.j5));

    let strut = "{parallel: [{spring: 22000}, {series: [{damper: 1500}, {inerter: 300}]}]}";
    let args = [
        "response",
        "--vehicle",
        "table3",
        "--strut",
        strut,
        "--frequency",
        "0.1:30:200",
        "--kappa",
        "5e-7",
        "--speed",
        "25",
        "--format",
        "json",
    ];
    let (code, out, err) = oneshot(&p, &args);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["rows"].as_array().unwrap().len(), 200);
    assert_eq!(v["rows"][199]["frequency"].as_f64(), Some(30.0));
    // Five states (two masses, the inerter's rate in series with the damper): two eigenvalue
    // pairs under `modes`, the one real eigenvalue apart, under `real_poles`.
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2, "{modes:?}");
    assert!(modes.iter().all(|m| m.as_object().unwrap().keys().eq(["damping_ratio", "frequency"])));
    assert!(modes.iter().all(|m| m["damping_ratio"].as_f64().unwrap() < 1.0), "{modes:?}");
    let poles = v["real_poles"].as_array().unwrap();
    assert_eq!(poles.len(), 1, "{poles:?}");
    let (lambda, tau) =
        (poles[0]["eigenvalue"].as_f64().unwrap(), poles[0]["time_constant"].as_f64().unwrap());
    assert_eq!(tau, -1.0 / lambda);
    // The eigenvalues sum to the trace of A, written by hand: with F = c (v_s - v_u - x) and
    // b dx/dt = F, the diagonal is -c/m_s, -c/m_u and -c/b. A pair sums to 2 Re = -2 zeta w_n.
    let (ms, mu, c, b) = (317.5, 45.4, 1500.0, 300.0);
    let trace = -c * (1.0 / ms + 1.0 / mu + 1.0 / b);
    let pairs: f64 = modes
        .iter()
        .map(|m| {
            -2.0 * m["damping_ratio"].as_f64().unwrap()
                * 2.0
                * std::f64::consts::PI
                * m["frequency"].as_f64().unwrap()
        })
        .sum();
    assert!(((pairs + lambda) - trace).abs() < 1e-9 * trace.abs(), "{pairs} + {lambda} != {trace}");
    assert!(lambda < 0.0 && tau > 0.0);
    let h2 = LinearQuarterCar::with_strut(&Vehicle::TABLE3, &series(300.0)).unwrap().h2(5e-7, 25.0).unwrap();
    assert_eq!(v["h2"]["J3"].as_f64(), Some(h2.j3));

    let (code, out, _) =
        oneshot(&p, &["response", "--inerter", "none", "--frequency", "1,2", "--format", "csv"]);
    assert_eq!(code, 0);
    assert_eq!(out.lines().next(), Some("frequency,body_acceleration,suspension_travel,dynamic_tire_load"));
    assert_eq!(out.lines().count(), 3);

    for (args, message) in [
        (vec!["response", "--strut", "{parallel: [{damper: 1}]}"], "no static stiffness"),
        (vec!["response", "--strut", "{parallel: [{sprng: 1}]}"], "--strut:1:14: parallel.0.sprng"),
        (vec!["response", "--inerter", "none", "--strut", "{spring: 1}"], "not both"),
        (vec!["response", "--frequency", "0:1:3"], "0 < from < to"),
        (vec!["response", "--kappa", "-1"], "--kappa"),
    ] {
        let (code, _, err) = oneshot(&p, &args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(message) && err.lines().count() == 1, "{args:?}: {err}");
    }
}

#[test]
fn simulate_takes_a_strut() {
    let p = Project::with(&[]);
    let strut = "{parallel: [{spring: 22000}, {damper: 1500}, {inerter: 6}]}";
    let (code, a, err) = oneshot(&p, &["simulate", "--strut", strut, "--duration", "1"]);
    assert_eq!(code, 0, "{err}");
    let (code, b, _) = oneshot(&p, &["simulate", "--inerter", "passive:6", "--duration", "1"]);
    assert_eq!(code, 0);
    let rms = |t: &str| json(t)["metrics"]["body_acceleration"]["rms"].as_f64().unwrap();
    assert!((rms(&a) - rms(&b)).abs() < 1e-7 * rms(&b), "{a} vs {b}");
    let (code, _, err) = oneshot(&p, &["simulate", "--strut", strut, "--inerter", "passive:6"]);
    assert_eq!(code, 2, "{err}");
}
