//! `study: optimisation` through the real pipeline: every evaluation a cached task, the same
//! seed giving byte-identical `results`, an interrupted optimisation resuming from the cache,
//! per-point optima by the pattern search, and a 2-variable passive front checked against the
//! front of a dense grid of the same evaluations (brute force).

use crate::support;

use inerterlab::optimise::hypervolume::hypervolume;
use inerterlab::optimise::{non_dominated, Evaluation};
use support::Project;

/// Passive (b, c) on a short step: 8 x (3 + 1) = 32 evaluations, well under a second in debug.
const PASSIVE: &str = "name: pareto
study: optimisation
vehicle: table3
road: { step: { height: 0.1 } }
duration: 0.5
sample_rate: 200
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 20]
  vehicle.suspension_damping: [500, 4000]
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
constraints: [ suspension_travel.peak <= 0.12 ]
algorithm: { nsga2: { population: 8, generations: 3, seed: 1 } }
";

fn csv(p: &Project, args: &[&str]) -> String {
    let (code, out, err) = p.cli(args);
    assert_eq!(code, 0, "{args:?}: {out}{err}");
    out
}

#[test]
fn same_seed_gives_byte_identical_results_and_a_rerun_computes_nothing() {
    let a = Project::with(&[("pareto.yaml", PASSIVE)]);
    let b = Project::with(&[("pareto.yaml", PASSIVE)]);
    let first = a.run_ok();
    // The count includes the evaluations (8 x 4 candidates, some repeated) beside the 5 full
    // simulations of the report's designs.
    let computed: usize = first
        .lines()
        .find_map(|l| l.strip_prefix("computed ")?.split(',').next()?.parse().ok())
        .unwrap_or_else(|| panic!("{first}"));
    assert!((5 + 16..=5 + 32).contains(&computed), "{first}");
    b.run_ok();
    for args in [&["results", "pareto"][..], &["results", "pareto", "--all", "--format", "json"]] {
        assert_eq!(csv(&a, args), csv(&b, args), "{args:?}");
    }
    // Every evaluation is in the cache: a second run computes nothing.
    let again = a.run_ok();
    assert!(again.contains("computed 0,"), "{again}");
    let all = csv(&a, &["results", "pareto", "--all"]);
    let mut lines = all.lines();
    let header = lines.next().unwrap();
    assert_eq!(
        header,
        "study,configuration,generation,inerter.passive.inertance,vehicle.suspension_damping,\
         body_acceleration.rms,dynamic_tire_load.rms,suspension_travel.peak,violation,feasible"
    );
    assert_eq!(lines.count(), 32);
    // The Pareto set: one row per design, each non-dominated among the feasible evaluations.
    let front = csv(&a, &["results", "pareto"]);
    assert!(front.lines().count() > 2, "{front}");
    // Another seed draws other candidates.
    let other = Project::with(&[("pareto.yaml", &PASSIVE.replace("seed: 1", "seed: 2"))]);
    other.run_ok();
    assert_ne!(csv(&other, &["results", "pareto", "--all"]), all);
    // The report renders and has the front.
    let html = std::fs::read_to_string(a.path("reports/pareto.html")).unwrap();
    assert!(html.contains("Pareto front") && html.contains("hypervolume"), "no front in the report");
}

#[test]
fn plan_before_a_run_lists_the_first_generation_and_results_refuse() {
    let p = Project::with(&[("pareto.yaml", PASSIVE)]);
    let (code, out, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    // Only the initial population can be known before anything is computed.
    assert_eq!(out.matches("[evaluation]: new").count(), 8, "{out}");
    let (code, _, err) = p.cli(&["results", "pareto"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("of the 32 tasks of `pareto` are not cached"), "{err}");
}

/// The `N tasks: C cached, U to compute` line of `plan`.
fn plan_counts(plan: &str) -> (usize, usize, usize) {
    let last = plan.lines().last().unwrap_or_default();
    let numbers: Vec<usize> =
        last.split(|c: char| !c.is_ascii_digit()).filter_map(|n| n.parse().ok()).collect();
    assert_eq!(numbers.len(), 3, "{plan}");
    (numbers[0], numbers[1], numbers[2])
}

/// `plan` counts a search as what it is: up to its cap of evaluations (8 x 4 here), costed with
/// the budget's model, beside the study's own tasks, and the run computes no more than that;
/// once run, the search is finished from the cache and nothing is left to compute.
#[test]
fn plan_counts_a_search_whole_and_the_run_stays_within_it() {
    let p = Project::with(&[("pareto.yaml", PASSIVE)]);
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        plan.contains("\npareto [search]: up to 32 evaluations and 5 simulations of the report's designs, 0 cached, about "),
        "{plan}"
    );
    // The report's designs (the front's extremes, the references) are known only once the
    // search has run: before it, the study's tasks are its evaluations.
    let own = plan.lines().filter(|l| l.starts_with("pareto / ") && !l.contains("[evaluation]")).count();
    let (total, cached, to_compute) = plan_counts(&plan);
    assert_eq!((total, cached, to_compute), (own + 37, 0, own + 37), "{plan}");
    let estimate = plan.lines().find(|l| l.starts_with("estimate: ")).unwrap_or_else(|| panic!("{plan}"));
    assert!(
        estimate.contains("(the searches about ")
            && plan.ends_with(" tasks at most: 0 cached, 37 to compute\n"),
        "{plan}"
    );
    let out = p.run_ok();
    let computed: usize = out
        .lines()
        .find_map(|l| l.strip_prefix("computed ")?.split(',').next()?.parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    assert!(computed <= to_compute, "the run computed {computed}, over the plan's {to_compute}");
    let (code, plan, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{err}");
    assert!(plan.contains("\npareto [search]: finished from the cache ("), "{plan}");
    let (total, cached, to_compute) = plan_counts(&plan);
    assert_eq!((cached, to_compute), (total, 0), "{plan}");
    assert!(!plan.contains("estimate: "), "nothing to estimate: {plan}");
}

#[test]
fn an_interrupted_optimisation_resumes_where_it_stopped() {
    // What a search stopped after generation 1 keeps: the same seed's first two generations
    // (a candidate's key is its inputs, so the shorter search caches exactly those).
    let whole = Project::with(&[("pareto.yaml", PASSIVE)]);
    whole.run_ok();
    let want = csv(&whole, &["results", "pareto", "--all"]);
    let stopped = PASSIVE.replace("generations: 3", "generations: 1");
    let p = Project::with(&[("pareto.yaml", &stopped)]);
    p.run_ok();
    let loose = support::keys_by_label(&p.path("cache"));
    assert!(!loose.keys().any(|l| l.starts_with("generation ")), "evaluations stored loose: {loose:?}");
    let packed: usize = support::packs_with_labels(&p.path("cache")).values().map(Vec::len).sum();
    assert!(packed >= 8, "the two generations' evaluations are packed: {packed}");
    std::fs::write(p.path("experiments/pareto.yaml"), PASSIVE).unwrap();
    let (_, plan, _) = p.cli(&["plan"]);
    assert!(plan.contains("generation 2, candidate 0 [evaluation]: new"), "{plan}");
    assert!(plan.contains("pareto [search]: up to 32 evaluations and 5 simulations of the report's designs, 16 cached, about "), "{plan}");
    assert!(!plan.contains("generation 1, candidate 0 [evaluation]: new"), "{plan}");
    assert!(!plan.contains("generation 3"), "generation 3 cannot be known before 2: {plan}");
    let out = p.run_ok();
    let computed: usize = out
        .split("computed ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count in {out}"));
    // At most generations 2 and 3 (8 candidates each) and the report's five designs.
    assert!(computed > 0 && computed <= 16 + 5, "only generations 2 and 3 are new: {out}");
    assert_eq!(csv(&p, &["results", "pareto", "--all"]), want);
}

#[test]
fn per_point_optima_by_pattern_search() {
    let spec = "name: optima
study: optimisation
duration: 0.5
sample_rate: 200
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  vehicle.suspension_damping: [200, 4000]
objectives: [ minimise body_acceleration.rms ]
for_each:
  vehicle.suspension_stiffness: [15000, 30000]
algorithm: { pattern_search: { tolerance: 0.01, max_iterations: 30 } }
";
    let p = Project::with(&[("optima.yaml", spec)]);
    p.run_ok();
    let out = csv(&p, &["results", "optima"]);
    let rows: Vec<Vec<&str>> = out.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(
        out.lines().next().unwrap(),
        "study,configuration,vehicle.suspension_stiffness,vehicle.suspension_damping,body_acceleration.rms,\
         violation,feasible,converged,starts,starts_agreed,vehicle.suspension_damping.on_bound"
    );
    assert_eq!(rows.len(), 2);
    // Each optimum is no worse than every evaluation at its stiffness.
    let all = csv(&p, &["results", "optima", "--all"]);
    for row in &rows {
        let best: f64 = row[4].parse().unwrap();
        for line in all.lines().skip(1) {
            let cells: Vec<&str> = line.split(',').collect();
            if cells[3] == row[2] {
                assert!(cells[5].parse::<f64>().unwrap() >= best, "{line} beats {row:?}");
            }
        }
    }
}

#[test]
fn bad_optimisation_specs_name_the_field() {
    let cases = [
        (
            "variables:\n  inerter.passive.inertance: [0, 20]",
            "variables:\n  inerter.variable.flywheel.pitch: [0.01, 0.1]",
            "does not apply",
        ),
        (
            "minimise body_acceleration.rms, minimise",
            "minimise body_acceleration.rmss, minimise",
            "did you mean",
        ),
        ("suspension_travel.peak <= 0.12", "suspension_travel.peak < 0.12", "write `<metric> <= <number>`"),
        ("population: 8", "population: 2", "must be a whole number >= 4"),
        ("[0, 20]", "[20, 0]", "must be below the upper"),
        (
            "constraints: [ suspension_travel.peak <= 0.12 ]",
            "constraints: [ flywheel buildable ]",
            "needs a variable inerter",
        ),
    ];
    for (from, to, message) in cases {
        let p = Project::with(&[("pareto.yaml", &PASSIVE.replacen(from, to, 1))]);
        let (code, _, err) = p.cli(&["plan"]);
        assert_eq!(code, 2, "{to}: {err}");
        assert!(err.contains("experiments/pareto.yaml:") && err.contains(message), "{to}: {err}");
    }
}

/// The brute-force check: passive b in [0, 20] kg and c in [500, 4000] N s/m on a 1 s step
/// (200 Hz), NSGA-II with population 12 over 10 generations (132 evaluations) against the
/// non-dominated points of a 12 x 12 grid of the same evaluations (144): the hypervolume
/// ratio, both fronts normalised to the grid front's range, reference point 1.1.
#[test]
fn a_passive_front_against_the_front_of_a_dense_grid() {
    let spec = PASSIVE
        .replace("duration: 0.5", "duration: 1.0")
        .replace("population: 8, generations: 3", "population: 12, generations: 10");
    let values = |lo: f64, hi: f64| -> String {
        let v: Vec<String> = (0..12).map(|i| format!("{}", lo + (hi - lo) * i as f64 / 11.0)).collect();
        format!("[{}]", v.join(", "))
    };
    let grid = format!(
        "name: grid
study: quarter-car
duration: 1.0
sample_rate: 200
vary:
  inerter.passive.inertance: {}
  vehicle.suspension_damping: {}
configurations:
  Passive: {{ inerter: {{ passive: {{ inertance: 6 }} }} }}
",
        values(0.0, 20.0),
        values(500.0, 4000.0)
    );
    let p = Project::with(&[("pareto.yaml", &spec), ("grid.yaml", &grid)]);
    p.run_ok();
    let read = |args: &[&str], cols: [&str; 3]| -> Vec<Evaluation> {
        let out = csv(&p, args);
        let mut lines = out.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let at = |c: &str| header.iter().position(|h| *h == c).unwrap();
        lines
            .map(|l| {
                let cells: Vec<f64> = l.split(',').map(|c| c.parse().unwrap_or(f64::NAN)).collect();
                let travel = cells[at(cols[2])];
                Evaluation {
                    objectives: vec![cells[at(cols[0])], cells[at(cols[1])]],
                    violation: (travel - 0.12).max(0.0),
                }
            })
            .collect()
    };
    let cols = ["body_acceleration.rms", "dynamic_tire_load.rms", "suspension_travel.peak"];
    let grid_points = read(&["results", "grid"], cols);
    assert_eq!(grid_points.len(), 144);
    let found = read(&["results", "pareto"], cols);
    let front = |pts: &[Evaluation]| -> Vec<Vec<f64>> {
        non_dominated(pts)
            .into_iter()
            .filter(|&i| pts[i].feasible())
            .map(|i| pts[i].objectives.clone())
            .collect()
    };
    let (g, f) = (front(&grid_points), front(&found));
    let lo: Vec<f64> = (0..2).map(|k| g.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min)).collect();
    let hi: Vec<f64> = (0..2).map(|k| g.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let norm = |pts: &[Vec<f64>]| -> Vec<Vec<f64>> {
        pts.iter().map(|p| (0..2).map(|k| (p[k] - lo[k]) / (hi[k] - lo[k])).collect()).collect()
    };
    let (hg, hf) = (hypervolume(&norm(&g), &[1.1, 1.1]), hypervolume(&norm(&f), &[1.1, 1.1]));
    eprintln!("passive (b, c) front: NSGA-II {} designs HV {hf:.4}, 12x12 grid front {} designs HV {hg:.4}, ratio {:.4}", f.len(), g.len(), hf / hg);
    assert!(hf / hg > 0.97, "NSGA-II front {hf} against the grid's {hg}");
}

/// Smith & Wang's optimal J1 against static stiffness, on the linear model (no simulation):
/// each optimum's J1 is the linear model's at the optimal damping, and no damping on a fine
/// scan of the same strut beats it by more than the search's tolerance.
#[test]
fn optimal_j1_of_a_strut_on_the_linear_model() {
    use inerterlab::model::linear::LinearQuarterCar;
    use inerterlab::model::quarter_car::Vehicle;
    use inerterlab::model::strut::{Element, Strut};
    let spec = "name: j1
study: optimisation
vehicle: table3
configuration:
  strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
variables:
  strut.c: [100, 20000]
objectives: [ minimise h2.J1 ]
for_each:
  strut.k: [15000, 60000]
algorithm: { pattern_search: { tolerance: 0.0001, max_iterations: 100 } }
";
    let p = Project::with(&[("j1.yaml", spec)]);
    p.run_ok();
    let out = csv(&p, &["results", "j1"]);
    assert_eq!(
        out.lines().next().unwrap(),
        "study,configuration,strut.k,strut.c,h2.J1,violation,feasible,converged,starts,starts_agreed,strut.c.on_bound"
    );
    let j1 = |k: f64, c: f64| {
        let strut = Strut::new(Element::Parallel(vec![
            Strut::new(Element::Spring(k)),
            Strut::new(Element::Damper(c)),
        ]));
        LinearQuarterCar::with_strut(&Vehicle::TABLE3, &strut).unwrap().h2(5e-7, 25.0).unwrap().j1
    };
    let rows: Vec<Vec<f64>> =
        out.lines().skip(1).map(|l| l.split(',').skip(2).map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 2);
    for row in rows {
        let (k, c, best) = (row[0], row[1], row[2]);
        assert!((j1(k, c) - best).abs() <= 1e-12 * best, "{row:?}");
        let scanned = (0..=400).map(|i| j1(k, 100.0 + 49.75 * i as f64)).fold(f64::INFINITY, f64::min);
        assert!(best <= scanned * (1.0 + 1e-6), "k {k}: optimum {best} at c {c}, scan finds {scanned}");
    }

    for (body, message) in [
        ("objectives: [ minimise h2.J1, minimise suspension_travel.peak ]", "one or the other"),
        ("objectives: [ minimise random.body_acceleration.rms ]", "ISO 8608 road"),
    ] {
        let text = spec.replace("objectives: [ minimise h2.J1 ]", body).replace(
            "algorithm: { pattern_search: { tolerance: 0.0001, max_iterations: 100 } }\n",
            if body.contains(',') {
                ""
            } else {
                "algorithm: { pattern_search: { tolerance: 0.0001, max_iterations: 100 } }\n"
            },
        );
        let text = if body.contains(',') {
            text.replace("for_each:\n  strut.k: [15000, 60000]\n", "")
        } else {
            text
        };
        let p = Project::with(&[("j1.yaml", &text)]);
        let (code, _, err) = p.cli(&["plan"]);
        assert_eq!(code, 2, "{body}: {err}");
        assert!(err.contains("experiments/j1.yaml:") && err.contains(message), "{body}: {err}");
    }
}

/// Smith & Wang's car (250 / 35 kg, k_t 150 kN/m) as an inline vehicle map.
const SMITH_WANG: &str = "{ sprung_mass: 250, unsprung_mass: 35, suspension_stiffness: 10000, suspension_damping: 1000, tire_stiffness: 150000 }";

/// The rows of `results` as maps of column to value.
fn rows_by_name(csv: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    lines.map(|l| header.iter().cloned().zip(l.split(',').map(str::to_string)).collect()).collect()
}

/// The layout k || (c series (b || k1)) through the real pipeline with the default
/// search: J1 at 10 and 20 kN/m within 1e-3 of the optima an independent scipy differential
/// evolution (log-scaled c, b, k1, polished) found, each the linear model's J1 at the reported
/// design, converged, with the search's verdict columns; and the conventional layout's optima
/// against the closed form J1 = 2 pi sqrt(kappa V) sqrt(k sqrt((m_s + m_u) k_t)) / m_s.
#[test]
fn the_default_search_finds_the_global_j1_optima_of_the_series_inerter_strut() {
    use inerterlab::model::linear::LinearQuarterCar;
    use inerterlab::model::quarter_car::Vehicle;
    use inerterlab::model::strut::{Element, Strut};
    let series = format!(
        "name: sw
study: optimisation
vehicle: {SMITH_WANG}
configuration:
  strut:
    parallel:
      - {{ spring: 10000, name: k }}
      - series:
          - {{ damper: 1000, name: c }}
          - parallel: [ {{ inerter: 10, name: b }}, {{ spring: 50000, name: k1 }} ]
variables:
  strut.c: [100, 20000]
  strut.b: {{ bounds: [0.1, 1000], scale: log }}
  strut.k1: [100, 1000000]
objectives: [ minimise h2.J1 ]
for_each:
  strut.k: [10000, 20000]
"
    );
    let conventional = format!(
        "name: conv
study: optimisation
vehicle: {SMITH_WANG}
configuration:
  strut: {{ parallel: [ {{ spring: 10000, name: k }}, {{ damper: 1000, name: c }} ] }}
variables:
  strut.c: [100, 20000]
objectives: [ minimise h2.J1 ]
for_each:
  strut.k: [10000, 20000]
"
    );
    let p = Project::with(&[("sw.yaml", &series), ("conv.yaml", &conventional)]);
    p.run_ok();
    let car = Vehicle {
        sprung_mass: 250.0,
        unsprung_mass: 35.0,
        suspension_stiffness: 10000.0,
        suspension_damping: 1000.0,
        tire_stiffness: 150000.0,
    };
    let s = Strut::new;
    let j1 = |strut: Strut| LinearQuarterCar::with_strut(&car, &strut).unwrap().h2(5e-7, 25.0).unwrap().j1;
    let num = |row: &std::collections::BTreeMap<String, String>, c: &str| -> f64 {
        row.get(c).unwrap_or_else(|| panic!("no {c} in {row:?}")).parse().unwrap()
    };
    let rows = rows_by_name(&csv(&p, &["results", "sw"]));
    assert_eq!(rows.len(), 2);
    for (row, want) in rows.iter().zip([0.56368, 0.90822]) {
        let (k, c, b, k1, got) = (
            num(row, "strut.k"),
            num(row, "strut.c"),
            num(row, "strut.b"),
            num(row, "strut.k1"),
            num(row, "h2.J1"),
        );
        assert!((got - want).abs() <= 1e-3 * want, "k {k}: J1 {got}, want {want}: {row:?}");
        let model = j1(s(Element::Parallel(vec![
            s(Element::Spring(k)),
            s(Element::Series(vec![
                s(Element::Damper(c)),
                s(Element::Parallel(vec![s(Element::Inerter(b)), s(Element::Spring(k1))])),
            ])),
        ])));
        assert!((model - got).abs() <= 1e-12 * got, "{row:?}: the model gives {model}");
        assert_eq!(num(row, "converged"), 1.0, "{row:?}");
        assert!(
            num(row, "starts_agreed") >= 1.0 && num(row, "starts_agreed") <= num(row, "starts"),
            "{row:?}"
        );
        for v in ["strut.c", "strut.b", "strut.k1"] {
            assert_eq!(num(row, &format!("{v}.on_bound")), 0.0, "{v} on its bound: {row:?}");
        }
    }
    let rows = rows_by_name(&csv(&p, &["results", "conv"]));
    for (row, printed) in rows.iter().zip([0.7185, 1.0161]) {
        let k = num(row, "strut.k");
        let closed =
            2.0 * std::f64::consts::PI * (5e-7f64 * 25.0).sqrt() * (k * (285.0f64 * 150000.0).sqrt()).sqrt()
                / 250.0;
        assert!((closed - printed).abs() < 5e-5, "closed form {closed} vs Smith & Wang's {printed}");
        let got = num(row, "h2.J1");
        assert!((got - closed).abs() <= 1e-6 * closed, "k {k}: J1 {got}, closed form {closed}");
        assert!((num(row, "strut.c") - k * (285.0f64 / 150000.0).sqrt()).abs() <= 1e-2 * num(row, "strut.c"));
    }
}

/// A variable as `{ bounds, scale }` is accepted; a log scale
/// on a bound that is not positive, an unknown scale, a missing `bounds` and bad global-search
/// settings are errors naming the file, line and field (exit 2).
#[test]
fn a_design_variable_map_sets_its_scale_and_bad_ones_name_the_field() {
    let log = PASSIVE.replace("[500, 4000]", "{ bounds: [500, 4000], scale: linear }");
    let p = Project::with(&[("pareto.yaml", &log)]);
    let (code, out, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{out}{err}");
    let one = "objectives: [ minimise body_acceleration.rms ]";
    let cases = [
        ("[0, 20]", "{ bounds: [0, 20], scale: log }", "a log scale needs a positive lower bound, got 0"),
        ("[500, 4000]", "{ bounds: [500, 4000], scale: cubic }", "expected `log` or `linear`"),
        ("[500, 4000]", "{ scale: log }", "missing required key `bounds`"),
        ("[500, 4000]", "{ bounds: [500, 4000], scael: log }", "unknown key `scael`"),
        (
            "nsga2: { population: 8, generations: 3, seed: 1 }",
            "global_search: { population: 2 }",
            "whole number >= 5",
        ),
        ("nsga2: { population: 8, generations: 3, seed: 1 }", "global_search: {}", "minimises one objective"),
    ];
    for (from, to, message) in cases {
        let p = Project::with(&[("pareto.yaml", &PASSIVE.replacen(from, to, 1))]);
        let (code, _, err) = p.cli(&["plan"]);
        assert_eq!(code, 2, "{to}: {err}");
        assert!(err.contains("experiments/pareto.yaml:") && err.contains(message), "{to}: {err}");
    }
    // One objective: the global search without `for_each` is one optimisation.
    let single = PASSIVE
        .replace("objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]", one)
        .replace(
            "nsga2: { population: 8, generations: 3, seed: 1 }",
            "global_search: { population: 8, max_generations: 2, starts: 1 }",
        );
    let p = Project::with(&[("pareto.yaml", &single)]);
    let (code, out, err) = p.cli(&["plan"]);
    assert_eq!(code, 0, "{out}{err}");
}

/// A series layout whose inertance may be 0 (`strut.b: [0, 1000]`): with b = 0 the branch
/// carries no force and the body's mode does not decay (an infinite H2 norm). The search starts
/// from its configuration, b = 0, so at least that candidate is unstable: it is infeasible, the
/// study completes, says how many were unstable, and a rerun (from the cache) says the same.
const UNSTABLE: &str = "name: unstable
study: optimisation
vehicle: table3
configuration:
  strut:
    parallel:
      - { spring: 22000 }
      - series: [ { damper: 1500, name: c }, { inerter: 0, name: b } ]
variables:
  strut.b: [0, 1000]
  strut.c: [500, 8000]
objectives: [ minimise h2.J1, minimise h2.J3 ]
algorithm: { nsga2: { population: 20, generations: 10, seed: 1 } }
";

#[test]
fn unstable_candidates_are_infeasible_counted_and_the_study_completes() {
    let p = Project::with(&[("unstable.yaml", UNSTABLE)]);
    p.run_ok();
    let all = csv(&p, &["results", "unstable", "--all"]);
    let header: Vec<&str> = all.lines().next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = all.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let unstable = rows.iter().filter(|r| r[at("strut.b")] == "0").count();
    assert!(unstable >= 1, "the configuration (b = 0) is among the candidates: {all}");
    // Every b = 0 candidate is infeasible with no measure; every other one has its J1.
    for r in &rows {
        let zero = r[at("strut.b")] == "0";
        assert_eq!(r[at("feasible")] == "0", zero, "{r:?}");
        assert_eq!(r[at("h2.J1")].is_empty(), zero, "{r:?}");
    }
    let (_, json, _) = p.cli(&["results", "unstable", "--format", "json"]);
    let distinct: std::collections::BTreeSet<&str> =
        rows.iter().filter(|r| r[at("strut.b")] == "0").map(|r| r[at("strut.c")]).collect();
    assert!(!distinct.is_empty(), "{json}");
    let html = std::fs::read_to_string(p.path("reports/unstable.html")).unwrap();
    let said = format!("of {} candidates unstable", rows.len());
    assert!(html.contains(&said), "the report counts the unstable candidates ({said})");
    // From the cache the same failures replay: nothing is computed again, the same rows.
    let again = p.run_ok();
    assert!(again.contains("computed 0,"), "{again}");
    assert_eq!(csv(&p, &["results", "unstable", "--all"]), all);
}

#[test]
fn a_study_whose_every_candidate_fails_is_an_error_naming_why() {
    // No damper at all (a spring beside an inerter, on an undamped tyre): no mode decays,
    // whatever k and b are.
    let spec = "name: undamped
study: optimisation
vehicle: table3
configuration:
  strut: { parallel: [ { spring: 22000, name: k }, { inerter: 10, name: b } ] }
variables:
  strut.k: [10000, 50000]
  strut.b: [1, 100]
objectives: [ minimise h2.J1, minimise h2.J3 ]
algorithm: { nsga2: { population: 8, generations: 2, seed: 1 } }
";
    let p = Project::with(&[("undamped.yaml", spec)]);
    let (code, out, err) = p.cli(&["run"]);
    assert_ne!(code, 0, "{out}{err}");
    assert!(err.contains("every one of the 24 candidates failed: 24 unstable"), "{err}");
}

/// A search cut short by its generation cap before it could tell whether its front still grows says so: `results`
/// carries `converged` 0 on every row of its front, and the report a "Not converged" warning.
#[test]
fn a_front_stopped_at_its_cap_is_marked_not_converged() {
    let p = Project::with(&[("pareto.yaml", PASSIVE)]);
    p.run_ok();
    let front = csv(&p, &["results", "pareto"]);
    let header: Vec<&str> = front.lines().next().unwrap().split(',').collect();
    let at = header.iter().position(|h| *h == "converged").expect("a converged column");
    assert!(front.lines().skip(1).all(|l| l.split(',').nth(at) == Some("0")), "{front}");
    let html = std::fs::read_to_string(p.path("reports/pareto.html")).unwrap();
    // Three generations never fill the stop's window of ten: the gain was never measured.
    assert!(html.contains("Not converged: the cap of 3 generations came before a full window"), "no warning");
    // The configuration (generation 0, candidate 0: the search starts from it) is matched or
    // dominated by a member of the front.
    let all = csv(&p, &["results", "pareto", "--all"]);
    let numbers = |line: &str, skip: usize| -> Vec<f64> {
        line.split(',').skip(skip).take(5).map(|c| c.parse().unwrap()).collect()
    };
    let config = numbers(all.lines().nth(1).unwrap(), 3);
    assert_eq!(config[..2], [6.0, 1500.0], "{all}");
    assert!(config[4] <= 0.12, "the configuration is feasible: {all}");
    let members: Vec<Vec<f64>> = front.lines().skip(1).map(|l| numbers(l, 2)).collect();
    assert!(
        members.iter().any(|m| m[2] <= config[2] && m[3] <= config[3]),
        "the configuration {config:?} is beaten by nothing on the front {members:?}"
    );
}

/// Constraints no design meets: `results` and the report label the least violating designs
/// infeasible, with their violation, and never call them the Pareto set or the optimum.
#[test]
fn when_nothing_is_feasible_every_view_says_infeasible() {
    let spec = PASSIVE.replace("suspension_travel.peak <= 0.12", "suspension_travel.peak <= 0.001");
    let p = Project::with(&[("pareto.yaml", &spec)]);
    p.run_ok();
    let front = csv(&p, &["results", "pareto"]);
    let header: Vec<&str> = front.lines().next().unwrap().split(',').collect();
    let (f, v) = (
        header.iter().position(|h| *h == "feasible").unwrap(),
        header.iter().position(|h| *h == "violation").unwrap(),
    );
    for line in front.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[f], "0", "{line}");
        assert!(cells[v].parse::<f64>().unwrap() > 1.0, "travel far above 1 mm: {line}");
    }
    let html = std::fs::read_to_string(p.path("reports/pareto.html")).unwrap();
    assert!(html.contains("Infeasible: no design meets the constraints"), "no infeasible caption");
    assert!(html.contains("not the Pareto set"), "no warning");
    assert!(!html.contains("The Pareto set:"), "the least violating designs called the Pareto set");

    // Per point: each value's least violating design is labelled so in the table.
    let per_point = "name: optima
study: optimisation
vehicle: table3
configuration:
  strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
variables:
  strut.c: [100, 20000]
objectives: [ minimise h2.J1 ]
constraints: [ h2.J3 <= 1 ]
for_each:
  strut.k: [15000, 60000]
";
    let p = Project::with(&[("optima.yaml", per_point)]);
    p.run_ok();
    let rows = csv(&p, &["results", "optima"]);
    let feasible = rows.lines().next().unwrap().split(',').position(|h| h == "feasible").unwrap();
    assert!(rows.lines().skip(1).all(|l| l.split(',').nth(feasible) == Some("0")), "{rows}");
    let html = std::fs::read_to_string(p.path("reports/optima.html")).unwrap();
    assert!(html.contains("(infeasible: violation"), "no infeasible label in the optima table");
    assert!(html.contains("not the optima"), "no warning");
}

/// One objective without `for_each` (a pattern or global search over the box): the answer is
/// one design, shown as the optimum with its starts and whether it converged; no front and no
/// hypervolume figure, which had no finite points and failed the report after the work was done.
#[test]
fn a_one_objective_search_without_for_each_renders_its_optimum() {
    let one = PASSIVE.replace(
        "objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]",
        "objectives: [ minimise body_acceleration.rms ]",
    );
    for (algorithm, heading) in [
        (
            "pattern_search: { max_iterations: 2 }",
            "Not converged: the best design the search found before its cap",
        ),
        (
            "global_search: { population: 5, starts: 2 }",
            "The optimum: the best design the search found, converged",
        ),
    ] {
        let spec = one.replace("nsga2: { population: 8, generations: 3, seed: 1 }", algorithm);
        let p = Project::with(&[("pareto.yaml", &spec)]);
        p.run_ok();
        let md = std::fs::read_to_string(p.path("reports/pareto.md")).unwrap();
        assert!(md.contains(heading), "{algorithm}: {md}");
        assert!(md.contains("| Starts agreed | Converged |"), "{algorithm}: {md}");
        assert!(!md.contains("hypervolume") && !md.contains("Pareto"), "{algorithm}: {md}");
    }
}
