//! Comparisons in one spec (issue 30): Smith & Wang's (2004) optimal J1 and J3 of the parallel
//! inerter, the series damper-inerter and the series damper with (inerter || spring) against
//! the conventional suspension, and each one's improvement over it, from one spec; checked
//! against the conventional suspension's closed-form optima and against an H2 evaluation of
//! each reported optimum written here (the layouts' state equations by hand, the Lyapunov
//! equation solved in its Kronecker form), not the tool's.

use crate::support::Project;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::f64::consts::PI;
use std::fs;

/// Smith & Wang's car: sprung and unsprung mass (kg), tyre stiffness (N/m).
const MS: f64 = 250.0;
const MU: f64 = 35.0;
const KT: f64 = 150_000.0;
/// Their road: roughness kappa (m^3/cycle) and speed V (m/s).
const KAPPA: f64 = 5e-7;
const SPEED: f64 = 25.0;

const STIFFNESS: [f64; 3] = [10_000.0, 40_000.0, 120_000.0];

const LAYOUTS: [&str; 4] = ["conventional", "parallel", "series", "series with k1"];

fn spec() -> String {
    format!(
        "name: sw
study: optimisation
vehicle: {{ sprung_mass: {MS}, unsprung_mass: {MU}, suspension_stiffness: 10000, suspension_damping: 1000, tire_stiffness: {KT} }}
configurations:
  conventional:
    strut: {{ parallel: [ {{ spring: 10000, name: k }}, {{ damper: 1000, name: c }} ] }}
  parallel:
    strut: {{ parallel: [ {{ spring: 10000, name: k }}, {{ damper: 1000, name: c }}, {{ inerter: 10, name: b }} ] }}
  series:
    strut:
      parallel:
        - {{ spring: 10000, name: k }}
        - series: [ {{ damper: 1000, name: c }}, {{ inerter: 10, name: b }} ]
  series with k1:
    strut:
      parallel:
        - {{ spring: 10000, name: k }}
        - series:
            - {{ damper: 1000, name: c }}
            - parallel: [ {{ inerter: 10, name: b }}, {{ spring: 50000, name: k1 }} ]
variables:
  strut.c: [100, 20000]
  strut.b: [0.1, 1000]
  strut.k1: [100, 1000000]
objectives: [ minimise h2.J1, minimise h2.J3 ]
for_each:
  strut.k: [10000, 40000, 120000]
compare_to: conventional
"
    )
}

/// The conventional car's squared H2 norms from road velocity, derived by solving the
/// Lyapunov equation of its four states [z_s - z_r, z_u - z_r, z_s', z_u'] symbolically
/// (Smith & Wang 2004, Sec. 4 give the same):
/// ||T_J1||^2 = (k_t c^2 + (m_s + m_u) k^2) / (2 c m_s^2),
/// ||T_J3||^2 = (k_t (m_s + m_u)^2 c^2 + (m_s + m_u)^3 k^2 - 2 m_s m_u (m_s + m_u) k_t k
///              + m_s^2 m_u k_t^2) / (2 c m_s^2).
/// Each is (alpha c^2 + beta) / (2 c m_s^2), least at c = sqrt(beta / alpha), where it is
/// sqrt(alpha beta) / m_s^2. Returns (optimal c, optimal J) with J = 2 pi sqrt(kappa V) ||T||.
fn conventional_optimum(objective: &str, k: f64) -> (f64, f64) {
    let m = MS + MU;
    let (alpha, beta) = match objective {
        "h2.J1" => (KT, m * k * k),
        "h2.J3" => (KT * m * m, m.powi(3) * k * k - 2.0 * MS * MU * m * KT * k + MS * MS * MU * KT * KT),
        other => panic!("{other}"),
    };
    ((beta / alpha).sqrt(), 2.0 * PI * (KAPPA * SPEED).sqrt() * ((alpha * beta).sqrt() / (MS * MS)).sqrt())
}

/// The car with one layout as x' = A x + B w (w the road velocity) and its outputs body
/// acceleration, dynamic tyre load k_t (z_r - z_u) and suspension travel z_s - z_u, written
/// out by hand. States [q_s, q_u, v_s, v_u] = [z_s - z_r, z_u - z_r, z_s', z_u'], then the
/// layout's own: the series branch's inerter velocity w_b (and its spring's deflection d_b).
/// The strut's force on the body is -F, on the wheel +F, with F = k d + (the branch force)
/// and d = q_s - q_u.
fn state_space(
    layout: &str,
    k: f64,
    c: f64,
    b: f64,
    k1: f64,
) -> (DMatrix<f64>, DVector<f64>, [DVector<f64>; 3]) {
    let n = match layout {
        "conventional" | "parallel" => 4,
        "series" => 5,
        "series with k1" => 6,
        other => panic!("{other}"),
    };
    let mut a = DMatrix::zeros(n, n);
    let mut bw = DVector::zeros(n);
    // q_s' = v_s - w, q_u' = v_u - w.
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    bw[0] = -1.0;
    bw[1] = -1.0;
    // F as a row over the states (without the inerter across the masses of `parallel`).
    let mut force = DVector::zeros(n);
    force[0] = k;
    force[1] = -k;
    match layout {
        "conventional" | "parallel" => {
            force[2] = c;
            force[3] = -c;
        }
        // Series damper-inerter: the force f = c (d' - w_b) drives the inerter, b w_b' = f.
        "series" => {
            force[2] = c;
            force[3] = -c;
            force[4] = -c;
            a[(4, 2)] = c / b;
            a[(4, 3)] = -c / b;
            a[(4, 4)] = -c / b;
        }
        // Damper in series with (inerter || k1): f = c (d' - w_b) = b w_b' + k1 d_b, d_b' = w_b.
        _ => {
            force[2] = c;
            force[3] = -c;
            force[4] = -c;
            a[(4, 2)] = c / b;
            a[(4, 3)] = -c / b;
            a[(4, 4)] = -c / b;
            a[(4, 5)] = -k1 / b;
            a[(5, 4)] = 1.0;
        }
    }
    // [m_s + e, -e; -e, m_u + e] [z_s''; z_u''] = [-F; F - k_t q_u], e the inerter across the
    // masses (parallel layout only).
    let e = if layout == "parallel" { b } else { 0.0 };
    let mass = nalgebra::Matrix2::new(MS + e, -e, -e, MU + e);
    let inverse = mass.try_inverse().unwrap();
    let mut tyre = DVector::zeros(n);
    tyre[1] = -KT;
    let body_rhs = -&force;
    let wheel_rhs = &force + &tyre;
    let zs = &body_rhs * inverse[(0, 0)] + &wheel_rhs * inverse[(0, 1)];
    let zu = &body_rhs * inverse[(1, 0)] + &wheel_rhs * inverse[(1, 1)];
    for j in 0..n {
        a[(2, j)] = zs[j];
        a[(3, j)] = zu[j];
    }
    let mut travel = DVector::zeros(n);
    travel[0] = 1.0;
    travel[1] = -1.0;
    let mut load = DVector::zeros(n);
    load[1] = -KT;
    (a, bw, [zs, load, travel])
}

/// J1, J3, J5 = 2 pi sqrt(kappa V) sqrt(c P c^T), P from (I (x) A + A (x) I) vec P = -vec(B B^T).
fn h2_by_kronecker(a: &DMatrix<f64>, b: &DVector<f64>, outputs: &[DVector<f64>; 3]) -> [f64; 3] {
    let n = a.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let kron = id.kronecker(a) + a.kronecker(&id);
    let bb = b * b.transpose();
    let rhs = -DVector::from_column_slice(bb.as_slice());
    let p = kron.lu().solve(&rhs).expect("a stable car has one Gramian");
    let p = DMatrix::from_column_slice(n, n, p.as_slice());
    outputs.clone().map(|c| 2.0 * PI * (KAPPA * SPEED).sqrt() * c.dot(&(&p * &c)).sqrt())
}

fn number(row: &Value, column: &str) -> f64 {
    row[column].as_f64().unwrap_or_else(|| panic!("no number `{column}` in {row}"))
}

#[test]
fn smith_and_wangs_improvement_curves_from_one_spec() {
    let p = Project::with(&[("sw.yaml", &spec())]);
    p.run_ok();
    let (code, out, err) = p.cli(&["results", "sw", "--format", "json"]);
    assert_eq!(code, 0, "{out}{err}");
    let rows: Vec<Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(rows.len(), 2 * LAYOUTS.len() * STIFFNESS.len(), "{out}");
    let row = |objective: &str, layout: &str, k: f64| -> &Value {
        rows.iter()
            .find(|r| r["objective"] == objective && r["configuration"] == layout && r["strut.k"] == k)
            .unwrap_or_else(|| panic!("no row {objective} {layout} {k}"))
    };
    for objective in ["h2.J1", "h2.J3"] {
        let (j, other) = match objective {
            "h2.J1" => (0, "h2.J3"),
            _ => (1, "h2.J1"),
        };
        let improvement = format!("{objective}.improvement");
        let mut gains: Vec<Vec<f64>> = Vec::new();
        for layout in LAYOUTS {
            let mut own = Vec::new();
            for k in STIFFNESS {
                let r = row(objective, layout, k);
                let got = number(r, objective);
                // Only its own objective and improvement in a row.
                assert!(r[other].is_null() && r[&format!("{other}.improvement")].is_null(), "{r}");
                assert_eq!(number(r, "feasible"), 1.0, "{r}");
                // The independent H2 of the reported design.
                let var = |name: &str| r[name].as_f64().unwrap_or(f64::NAN);
                let (a, b, c) = state_space(layout, k, var("strut.c"), var("strut.b"), var("strut.k1"));
                let independent = h2_by_kronecker(&a, &b, &c)[if j == 0 { 0 } else { 1 }];
                assert!(
                    (independent - got).abs() <= 1e-9 * got,
                    "{layout} {objective} at k {k}: tool {got}, Kronecker {independent}"
                );
                // The improvement over the closed-form conventional optimum.
                let (c_star, conventional) = conventional_optimum(objective, k);
                let want = 100.0 * (conventional - got) / conventional;
                let gain = number(r, &improvement);
                assert!(
                    (gain - want).abs() <= 1e-4,
                    "{layout} {objective} at k {k}: improvement {gain} %, want {want} %"
                );
                if layout == "conventional" {
                    assert!(
                        (got - conventional).abs() <= 1e-6 * conventional,
                        "k {k}: {got} vs closed form {conventional}"
                    );
                    assert!(
                        (var("strut.c") - c_star).abs() <= 2e-2 * c_star,
                        "k {k}: c {} vs {c_star}",
                        var("strut.c")
                    );
                    assert_eq!(gain, 0.0);
                }
                own.push(gain);
            }
            eprintln!("{objective} improvement of {layout:>16} at k = {STIFFNESS:?}: {own:.3?} %");
            gains.push(own);
        }
        // Smith & Wang's curves: the parallel layout holds the conventional one (b -> 0, up
        // to its 0.1 kg floor), so it is never worse; the series layouts hold it only as
        // b -> infinity, so they may be worse only where b sits on its 1000 kg top (J3 of a
        // soft spring); the series layout with a spring across its inerter holds the plain
        // series layout (k1 -> 0).
        for (l, g) in gains.iter().enumerate().skip(1) {
            for (i, k) in STIFFNESS.iter().enumerate() {
                let capped = number(row(objective, LAYOUTS[l], *k), "strut.b.on_bound") == 1.0;
                assert!(capped || g[i] > -0.1, "{} {objective} at k {k}: {g:?}", LAYOUTS[l]);
            }
        }
        // Where k1 sits at (or within 1 % of) its 100 N/m floor the layout is a hair short
        // of k1 = 0.
        for (i, k) in STIFFNESS.iter().enumerate() {
            let floor = number(row(objective, "series with k1", *k), "strut.k1") <= 101.0;
            let slack = if floor { 0.05 } else { 1e-3 };
            assert!(gains[3][i] >= gains[2][i] - slack, "k {k}: {gains:?}");
        }
        if objective == "h2.J1" {
            // J1: the series damper-inerter gains more the stiffer the spring (their Fig. 4),
            // and every inerter layout gains something at every stiffness.
            assert!(gains[2].windows(2).all(|w| w[1] > w[0]), "{gains:?}");
            assert!(gains[1..].iter().flatten().all(|&x| x > 0.5), "{gains:?}");
        }
    }
    // The conventional optimum of Smith & Wang's Sec. 4 as printed (J1 0.7185 at 10 kN/m),
    // and the independent global optimum of k || (c series (b || k1)) at 10 kN/m that a scipy
    // differential evolution found (`optimisation_study`): 0.56368.
    assert!((conventional_optimum("h2.J1", 10_000.0).1 - 0.7185).abs() < 5e-5);
    let s3 = number(row("h2.J1", "series with k1", 10_000.0), "h2.J1");
    assert!((s3 - 0.56368).abs() <= 1e-3 * 0.56368, "{s3}");

    // The figure: one per objective, every layout a curve, the improvements a panel.
    let md = std::fs::read_to_string(p.path("reports/sw.md")).unwrap();
    for (metric, slug) in [("J1", "h2-j1"), ("J3", "h2-j3")] {
        let svg = std::fs::read_to_string(p.path(&format!("reports/sw/sw-{slug}-compared.svg")))
            .unwrap_or_else(|e| panic!("{slug}: {e}\n{md}"));
        for layout in LAYOUTS {
            assert!(svg.contains(layout), "{slug}: no curve of {layout}");
        }
        assert!(
            svg.contains(&format!("Improvement in {metric}")) && svg.contains("over conventional (%)"),
            "{slug}"
        );
        assert!(md.contains(&format!("Optimal {metric},")), "{md}");
    }
    assert!(md.contains("positive: better than conventional"), "{md}");
    // The glossary's improvement is this one (the compare_to optimum's), not only a comparison's
    // against its first configuration.
    let glossary = md.split("## Glossary").nth(1).unwrap_or_default();
    let entry = glossary.lines().find(|l| l.contains("**Improvement (%)**")).unwrap_or_default();
    assert!(entry.contains("compare") && entry.contains("optimum at the same value"), "{glossary}");
}

/// The hand-written state equations agree with the closed forms where both apply, so a
/// mistake in one does not pass for a finding about the other.
#[test]
fn the_hand_written_car_gives_the_closed_forms() {
    for k in STIFFNESS {
        for (objective, j) in [("h2.J1", 0), ("h2.J3", 1)] {
            let (c, want) = conventional_optimum(objective, k);
            let (a, b, outputs) = state_space("conventional", k, c, f64::NAN, f64::NAN);
            let got = h2_by_kronecker(&a, &b, &outputs)[j];
            assert!((got - want).abs() <= 1e-9 * want, "{objective} at k {k}: {got} vs {want}");
            // Off the optimum, worse on both sides.
            for f in [0.9, 1.1] {
                let (a, b, outputs) = state_space("conventional", k, c * f, f64::NAN, f64::NAN);
                assert!(h2_by_kronecker(&a, &b, &outputs)[j] > want);
            }
        }
        // A vanishing inerter leaves the conventional car; a stiff k1 locks the series layout's
        // inerter, leaving the damper: the conventional car again.
        let (c, want) = conventional_optimum("h2.J1", k);
        for (layout, b, k1) in [("parallel", 1e-9, f64::NAN), ("series with k1", 10.0, 1e12)] {
            let (a, bw, outputs) = state_space(layout, k, c, b, k1);
            let got = h2_by_kronecker(&a, &bw, &outputs)[0];
            assert!((got - want).abs() <= 1e-5 * want, "{layout} at k {k}: {got} vs {want}");
        }
    }
}

/// Each configuration of a comparison is the study of it alone: a spec of the conventional
/// layout and J1 only, run first, leaves every evaluation the comparison's conventional J1
/// part makes in the cache, so only the others are computed; and the optimum is the same to
/// the bit.
#[test]
fn a_comparison_reuses_the_evaluations_of_a_study_of_one() {
    let one = "name: one
study: optimisation
vehicle: table3
configuration:
  strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
variables:
  strut.c: [100, 20000]
objectives: [ minimise h2.J1 ]
for_each:
  strut.k: [10000, 60000]
";
    let both = "name: both
study: optimisation
vehicle: table3
configurations:
  conventional:
    strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
  parallel:
    strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c }, { inerter: 10, name: b } ] }
variables:
  strut.c: [100, 20000]
  strut.b: [0.1, 1000]
objectives: [ minimise h2.J1 ]
for_each:
  strut.k: [10000, 60000]
compare_to: conventional
";
    let p = Project::with(&[("one.yaml", one)]);
    p.run_ok();
    let (_, alone, _) = p.cli(&["results", "one", "--format", "json"]);
    let alone: Vec<Value> = serde_json::from_str(&alone).unwrap();
    let (_, evaluations, _) = p.cli(&["results", "one", "--all", "--format", "json"]);
    let evaluations: Vec<Value> = serde_json::from_str(&evaluations).unwrap();
    p.write("both.yaml", both);
    let spec = p.path("experiments/both.yaml");
    let spec = spec.to_str().unwrap();
    let (code, plan, err) = p.cli(&["plan", spec]);
    assert_eq!(code, 0, "{plan}{err}");
    // `plan` says every one of them is cached before anything runs.
    let cached = format!("{} cached", evaluations.len());
    assert!(plan.lines().any(|l| l.starts_with("both [search]") && l.contains(&cached)), "{plan}");
    let (code, out, err) = p.cli(&["run", spec]);
    assert_eq!(code, 0, "{out}{err}");
    let (_, all, _) = p.cli(&["results", "both", "--all", "--format", "json"]);
    let all: Vec<Value> = serde_json::from_str(&all).unwrap();
    let conventional = all.iter().filter(|r| r["configuration"] == "conventional").count();
    assert_eq!(conventional, evaluations.len());
    let reused = format!("reused {}", evaluations.len());
    assert!(out.contains(&reused) || err.contains(&reused), "want `{reused}`: {out}{err}");
    let (_, rows, _) = p.cli(&["results", "both", "--format", "json"]);
    let rows: Vec<Value> = serde_json::from_str(&rows).unwrap();
    for (a, r) in alone.iter().zip(rows.iter().filter(|r| r["configuration"] == "conventional")) {
        for column in ["strut.k", "strut.c", "h2.J1", "starts_agreed"] {
            assert_eq!(a[column], r[column], "{column}");
        }
        assert_eq!(r["h2.J1.improvement"], 0.0);
    }
    let parallel: Vec<&Value> = rows.iter().filter(|r| r["configuration"] == "parallel").collect();
    assert_eq!(parallel.len(), 2);
    for (r, a) in parallel.iter().zip(&alone) {
        let want = 100.0 * (number(a, "h2.J1") - number(r, "h2.J1")) / number(a, "h2.J1");
        assert!((number(r, "h2.J1.improvement") - want).abs() < 1e-12, "{r}");
        assert!(want > 0.0);
    }
}

/// A Pareto search of one configuration (`name`, `strut`), the spec of a study of it alone.
fn front_of_one(name: &str, strut: &str, generations: usize) -> String {
    format!(
        "name: {name}
study: optimisation
vehicle: table3
configuration:
  strut: {strut}
variables:
  strut.c: [100, 20000]
  strut.b: [0.1, 1000]
objectives: [ minimise h2.J1, minimise h2.J3 ]
algorithm: {{ nsga2: {{ population: 12, generations: {generations}, seed: 1, window: 5, hypervolume_tolerance: 0.01 }} }}
"
    )
}

const CONVENTIONAL: &str = "{ parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }";
const SERIES: &str =
    "{ parallel: [ { spring: 20000, name: k }, { series: [ { damper: 1500, name: c }, { inerter: 10, name: b } ] } ] }";

/// Two configurations' Pareto fronts from one spec: each searched as the study of it alone
/// searches it (every evaluation reused from the cache, the same front to the bit), the
/// results' rows carrying each one's configuration, and the report comparing the fronts on
/// one figure, with a verdict only between fronts that converged.
#[test]
fn a_pareto_front_per_configuration_from_one_spec() {
    let p = Project::with(&[
        ("conv.yaml", &front_of_one("conv", CONVENTIONAL, 40).replace("  strut.b: [0.1, 1000]\n", "")),
        ("ser.yaml", &front_of_one("ser", SERIES, 40)),
    ]);
    p.run_ok();
    let json = |args: &[&str]| -> Vec<Value> {
        let (code, out, err) = p.cli(args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str(&out).unwrap()
    };
    let alone =
        [json(&["results", "conv", "--format", "json"]), json(&["results", "ser", "--format", "json"])];
    let converged = ["conv", "ser"].map(|n| {
        let report = fs::read_to_string(p.path(&format!("reports/{n}.md"))).unwrap();
        !report.contains("Not converged:")
    });
    let both = format!(
        "name: both
study: optimisation
vehicle: table3
configurations:
  conventional: {{ strut: {CONVENTIONAL} }}
  series: {{ strut: {SERIES} }}
variables:
  strut.c: [100, 20000]
  strut.b: [0.1, 1000]
objectives: [ minimise h2.J1, minimise h2.J3 ]
algorithm: {{ nsga2: {{ population: 12, generations: 40, seed: 1, window: 5, hypervolume_tolerance: 0.01 }} }}
"
    );
    fs::create_dir_all(p.path("elsewhere")).unwrap();
    let spec = p.path("elsewhere/both.yaml");
    fs::write(&spec, &both).unwrap();
    let (code, out, err) = p.cli(&["run", spec.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("computed 0,") || err.contains("computed 0,"),
        "every evaluation is cached: {out}{err}"
    );
    let rows = json(&["results", "both", "--format", "json"]);
    for (label, own) in ["conventional", "series"].iter().zip(&alone) {
        let mine: Vec<&Value> = rows.iter().filter(|r| r["configuration"] == *label).collect();
        assert_eq!(mine.len(), own.len(), "{label}");
        for (m, a) in mine.iter().zip(own) {
            for column in ["strut.c", "h2.J1", "h2.J3"] {
                assert_eq!(m[column], a[column], "{label}: {column}");
            }
        }
    }
    assert_eq!(rows.len(), alone[0].len() + alone[1].len());
    let report = fs::read_to_string(p.path("reports/both.md")).unwrap();
    assert!(report.contains("Comparing the fronts: conventional, series"), "{report}");
    assert!(report.contains("The Pareto fronts of 2 studies on one set of axes"), "{report}");
    // Each configuration's extremes and knee, beside the references, simulated as the study
    // of it alone simulates them (the same tasks: nothing was computed above) and drawn as
    // that study draws them, a figure per configuration and signal.
    for (label, alone) in [("conventional", "conv"), ("series", "ser")] {
        let own = fs::read_to_string(p.path(&format!("reports/{alone}.md"))).unwrap();
        let from =
            own.find("Step responses of the front's extremes and knee").expect("a study's own responses");
        let caption = own[from..].lines().next().unwrap().split("](").next().unwrap();
        let caption = caption.replace("the front's", &format!("the {label} front's"));
        assert!(caption.contains("(dashed: "), "{caption}");
        assert_eq!(report.matches(&format!("\n{caption}\n")).count(), 1, "{caption}\n{report}");
    }
    let unfinished: Vec<&str> =
        ["conventional", "series"].into_iter().zip(converged).filter(|(_, c)| !c).map(|(l, _)| l).collect();
    if unfinished.is_empty() {
        assert!(!report.contains("Not converged: "), "{report}");
        assert!(report.contains("Among the converged fronts"), "{report}");
    } else {
        assert!(report.contains(&format!("Not converged: {}.", unfinished.join(", "))), "{report}");
    }
    // Capped at 3 generations, below the stop's window of 5, neither front converged: both
    // are drawn and tabled as not converged, and no verdict is drawn from them.
    fs::write(&spec, both.replace("generations: 40", "generations: 3")).unwrap();
    let (code, out, err) = p.cli(&["run", spec.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    let report = fs::read_to_string(p.path("reports/both.md")).unwrap();
    assert!(report.contains("Not converged: conventional, series."), "{report}");
    assert!(
        report.contains("conventional (not converged)") && report.contains("series (not converged)"),
        "{report}"
    );
    assert!(!report.contains("Among the converged fronts") && !report.contains("At the same"), "{report}");
}

/// Mistakes in a comparison name the file, line and field, and exit 2.
#[test]
fn a_bad_comparison_names_its_field() {
    let base = "name: bad
study: optimisation
vehicle: table3
configurations:
  conventional:
    strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
  parallel:
    strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c }, { inerter: 10, name: b } ] }
variables:
  strut.c: [100, 20000]
  strut.b: [0.1, 1000]
objectives: [ minimise h2.J1, minimise h2.J3 ]
for_each:
  strut.k: [10000, 60000]
compare_to: conventional
";
    let cases = [
        (
            "compare_to: conventional",
            "compare_to: conventionl",
            "bad.yaml:15:13: compare_to: unknown configuration `conventionl`; did you mean `conventional`?",
        ),
        (
            "  strut.b: [0.1, 1000]\n",
            "  strut.b: [0.1, 1000]\n  strut.bb: [0.1, 1000]\n",
            "variables.strut.bb: `strut.bb` applies to none of the configurations",
        ),
        (
            "objectives: [ minimise h2.J1, minimise h2.J3 ]\nfor_each:\n  strut.k: [10000, 60000]\n",
            "objectives: [ minimise h2.J1 ]\n",
            "compared by their Pareto fronts of two objectives (NSGA-II), or by their optima at each value of `for_each`",
        ),
        (
            "configurations:",
            "configuration:\n  strut: { parallel: [ { spring: 1, name: k } ] }\nconfigurations:",
            "give `configuration` or `configurations`, not both",
        ),
    ];
    for (from, to, message) in cases {
        let p = Project::with(&[("bad.yaml", &base.replacen(from, to, 1))]);
        let (code, _, err) = p.cli(&["plan"]);
        assert_eq!(code, 2, "{to}: {err}");
        assert!(err.contains("experiments/bad.yaml:") && err.contains(message), "{to}: {err}");
    }
    // `compare_to` in a study of one configuration.
    let one = "name: one
study: optimisation
configuration:
  strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
variables:
  strut.c: [100, 20000]
objectives: [ minimise h2.J1 ]
for_each:
  strut.k: [10000, 60000]
compare_to: conventional
";
    let p = Project::with(&[("one.yaml", one)]);
    let (code, _, err) = p.cli(&["plan"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("one.yaml:10:1: compare_to:") && err.contains("one `configuration`"), "{err}");
}
