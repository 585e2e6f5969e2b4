//! Long time series are streamed, not held: the solver hands its samples over in chunks, the
//! cache writes each chunk as a Parquet row group and reads them back one at a time, and the
//! summary metrics are computed in two passes over the chunks. The numbers are those of the
//! whole series (checked here against the slice formulas as they were before streaming), and
//! a long run's peak memory no longer grows with its length.

use crate::support;

use inerterlab::model::metrics::MetricSettings;
use inerterlab::model::ode::{self, Tolerances};
use inerterlab::model::quarter_car::{
    simulate, simulate_chunks, simulate_chunks_with, simulate_with, Inerter, QuarterCar, Signals, Simulation,
    Solver, Vehicle, CHUNK_ROWS,
};
use inerterlab::quantity::SummaryStream;
use std::time::Duration;
use support::{record, Project};

const LIMIT: Duration = Duration::from_secs(120);

/// A passive car over `duration` s at 10 kHz: cheap to solve, long to record.
fn long(duration: f64) -> Simulation {
    Simulation { duration, sample_rate: 10_000.0, ..Simulation::paper(Inerter::Passive { inertance: 6.0 }) }
}

// The slice formulas as they were before streaming (src/model/metrics.rs at 8215bd7..fcf0a3f):
// the streamed measures must reproduce them bit for bit.
mod before {
    pub fn peak_index(x: &[f64]) -> Option<usize> {
        let mut best = None;
        let mut best_abs = -1.0;
        for (i, v) in x.iter().enumerate() {
            if v.abs() > best_abs {
                best_abs = v.abs();
                best = Some(i);
            }
        }
        best
    }

    fn first_crossing(time: &[f64], x: &[f64], sign: f64, level: f64, until: usize) -> f64 {
        for i in 0..=until {
            let v = sign * x[i];
            if v >= level {
                if i == 0 {
                    return time[0];
                }
                let u = sign * x[i - 1];
                return time[i - 1] + (level - u) / (v - u) * (time[i] - time[i - 1]);
            }
        }
        time[until]
    }

    pub fn rise_time(time: &[f64], x: &[f64], low: f64, high: f64) -> f64 {
        let Some(p) = peak_index(x) else { return 0.0 };
        let sign = x[p].signum();
        let pk = x[p].abs();
        if pk == 0.0 {
            return 0.0;
        }
        first_crossing(time, x, sign, high * pk, p) - first_crossing(time, x, sign, low * pk, p)
    }

    pub fn peak(x: &[f64]) -> f64 {
        x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
    }

    pub fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    pub fn settling_time(time: &[f64], x: &[f64], band: f64) -> f64 {
        let (Some(&last), Some(&t0)) = (x.last(), time.first()) else { return 0.0 };
        let tol = band * peak(x);
        for i in (0..x.len()).rev() {
            let d = (x[i] - last).abs();
            if d > tol {
                if i + 1 >= x.len() {
                    return time[i] - t0;
                }
                let dn = (x[i + 1] - last).abs();
                let frac = if d == dn { 0.0 } else { (d - tol) / (d - dn) };
                return time[i] + frac * (time[i + 1] - time[i]) - t0;
            }
        }
        0.0
    }

    pub fn overshoot(x: &[f64]) -> f64 {
        let Some(p) = peak_index(x) else { return 0.0 };
        let pk = x[p];
        if pk == 0.0 {
            return 0.0;
        }
        let opposite = x[p..].iter().fold(0.0_f64, |m, v| m.max(-v * pk.signum()));
        100.0 * opposite / pk.abs()
    }

    pub fn vdv(w: &[f64], dt: f64) -> f64 {
        let n = w.len();
        let fourth = |v: f64| v * v * v * v;
        let inner: f64 = w[1..n - 1].iter().map(|&v| fourth(v)).sum();
        (dt * (inner + 0.5 * (fourth(w[0]) + fourth(w[n - 1])))).powf(0.25)
    }
}

/// The summary of a whole series by the formulas before streaming, in `metric_names` order.
fn summary_before(
    time: &[f64],
    signals: [&[f64]; 3],
    b: &[f64],
    static_load: f64,
    s: &MetricSettings,
) -> Vec<f64> {
    let range = inerterlab::model::metrics::window_range(time, s.window);
    let t = &time[range.clone()];
    let mut out = Vec::new();
    for x in signals {
        let x = &x[range.clone()];
        let mut transient = x.to_vec();
        if s.step_after_first_sample {
            transient[0] = 0.0;
        }
        out.extend([
            before::rms(x),
            before::peak(x),
            before::rise_time(t, &transient, s.rise_low, s.rise_high),
            before::settling_time(t, &transient, s.settling_band),
            before::overshoot(&transient),
        ]);
    }
    let dt = time[1] - time[0];
    let weighted = inerterlab::model::comfort::weighted(signals[0], dt);
    let aw = &weighted[range.clone()];
    let rms = before::rms(aw);
    out.extend([
        rms,
        before::vdv(aw, dt),
        before::peak(aw) / rms,
        before::rms(&signals[1][range]) / static_load,
    ]);
    out.push(b.iter().copied().fold(f64::INFINITY, f64::min));
    out.push(b.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    out
}

#[test]
fn the_solver_hands_over_bit_identical_samples_in_chunks() {
    let sim = long(7.0);
    let n = sim.sample_count();
    let mut chunks = Vec::new();
    // The adaptive solver's samples (a linear car is otherwise solved exactly, model::exact).
    simulate_chunks_with(&sim, Solver::Adaptive, &mut |c| {
        chunks.push(c.len());
        Ok(())
    })
    .unwrap();
    assert_eq!(chunks, [CHUNK_ROWS, n - CHUNK_ROWS]);
    // The samples as the solver gave them before: integrated over a slice of every time.
    let car = QuarterCar::<4>::new(Vehicle::TABLE3, sim.inerter, sim.road.track(sim.duration).unwrap());
    let times: Vec<f64> = (0..n).map(|i| i as f64 / sim.sample_rate).collect();
    let mut whole = Vec::new();
    ode::integrate(&car, 0.0, [0.0; 4], &times, &Tolerances::default(), |t, y, mode| {
        whole.push((t, car.signals(t, y, mode)));
    })
    .unwrap();
    let r = simulate_with(&sim, Solver::Adaptive).unwrap();
    assert_eq!(r.time.len(), n);
    for (i, (t, [a, f, x, b, w])) in whole.into_iter().enumerate() {
        let got = [
            r.time[i],
            r.body_acceleration[i],
            r.dynamic_tire_load[i],
            r.suspension_travel[i],
            r.inertance[i],
            r.flywheel_speed[i],
        ];
        assert_eq!(got.map(f64::to_bits), [t, a, f, x, b, w].map(f64::to_bits), "sample {i}");
    }
}

#[test]
fn streamed_metrics_equal_the_whole_series_bit_for_bit() {
    let sim = long(7.0);
    let r = simulate(&sim).unwrap();
    let static_load = 362.9 * 9.80665;
    let windowed = MetricSettings {
        window: Some([0.25, 6.5]),
        step_after_first_sample: true,
        settling_band: 0.002,
        ..Default::default()
    };
    for settings in [MetricSettings::default(), windowed] {
        let want = summary_before(
            &r.time,
            [&r.body_acceleration, &r.dynamic_tire_load, &r.suspension_travel],
            &r.inertance,
            static_load,
            &settings,
        );
        // Pass one as the solver runs, pass two over a second run: nothing is kept.
        let mut first = SummaryStream::new(static_load, &settings);
        simulate_chunks(&sim, &mut |c| {
            first.push_samples(c);
            Ok(())
        })
        .unwrap();
        let mut second = first.second_pass();
        simulate_chunks(&sim, &mut |c| {
            second.push_samples(c);
            Ok(())
        })
        .unwrap();
        let got = second.finish();
        assert_eq!(got.len(), want.len());
        for ((name, g), w) in inerterlab::quantity::metric_names().iter().zip(&got).zip(&want) {
            assert_eq!(g.to_bits(), w.to_bits(), "{name}: streamed {g}, whole {w} ({settings:?})");
        }
        // The settling and rise times are real measurements here, not zeros.
        assert!(got[3] > 0.1 && got[2] > 0.0, "{got:?}");
    }
}

#[test]
fn a_long_series_is_stored_as_row_groups_and_read_back_streaming() {
    use polars::prelude::*;
    // 7 s at 10 kHz: two row groups in the cache.
    let p = Project::with(&[("record.yaml", &record(7))]);
    let (code, out, err) = p.cli_within(&["run"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    let n = 70_001;
    let keys = support::keys_by_label(&p.path("cache"));
    let key = &keys["Passive"];
    let file = std::fs::File::open(p.path(&format!("cache/{key}.parquet"))).unwrap();
    let mut reader = ParquetReader::new(file);
    let metadata = reader.get_metadata().unwrap().clone();
    let groups: Vec<usize> = metadata.row_groups.iter().map(|g| g.num_rows()).collect();
    assert_eq!(groups, [CHUNK_ROWS, n - CHUNK_ROWS]);

    // `results --series` streams every row; its numbers are the model's.
    let (code, csv, err) = p.cli_within(&["results", "record", "--series", "Passive"], LIMIT);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), n + 1);
    assert_eq!(
        lines[0],
        "time,body_acceleration,dynamic_tire_load,suspension_travel,inertance,flywheel_speed"
    );
    let r = simulate(&long(7.0)).unwrap();
    for i in [0, 1, CHUNK_ROWS - 1, CHUNK_ROWS, n - 1] {
        let cells: Vec<f64> = lines[i + 1].split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells[0].to_bits(), r.time[i].to_bits(), "row {i}");
        assert_eq!(cells[1].to_bits(), r.body_acceleration[i].to_bits(), "row {i}");
        assert_eq!(cells[3].to_bits(), r.suspension_travel[i].to_bits(), "row {i}");
    }

    // The study's table: every metric of the whole series (CSV: Rust parses it exactly).
    let (code, csv, err) = p.cli_within(&["results", "record"], LIMIT);
    assert_eq!(code, 0, "{err}");
    let mut lines = csv.lines();
    let (header, row) = (lines.next().unwrap(), lines.next().unwrap());
    let table: std::collections::BTreeMap<&str, &str> = header.split(',').zip(row.split(',')).collect();
    let static_load = (Vehicle::TABLE3.sprung_mass + Vehicle::TABLE3.unsprung_mass) * 9.80665;
    let want = summary_before(
        &r.time,
        [&r.body_acceleration, &r.dynamic_tire_load, &r.suspension_travel],
        &r.inertance,
        static_load,
        &MetricSettings::default(),
    );
    for (name, w) in inerterlab::quantity::metric_names().iter().zip(&want) {
        let got: f64 = table[name.as_str()].parse().unwrap_or_else(|e| panic!("{name} in {csv}: {e}"));
        assert_eq!(got.to_bits(), w.to_bits(), "{name}");
    }
    // The report plots it from a subsample of its rows, and the cache checks it whole.
    let html = std::fs::read_to_string(p.path("reports/record.html")).unwrap();
    assert!(html.contains("<svg") || html.contains(".svg"), "no time plot");
    let (code, out, err) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_eq!(code, 0, "{out}{err}");
    // One flipped byte in a row group is caught by the file's checksum.
    let path = p.path(&format!("cache/{key}.parquet"));
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[CHUNK_ROWS * 8 + 1000] ^= 1;
    std::fs::write(&path, bytes).unwrap();
    let (code, out, err) = p.cli_within(&["cache", "verify"], LIMIT);
    assert_ne!(code, 0, "{out}{err}");
    assert!(format!("{out}{err}").contains("checksum"), "{out}{err}");
}

#[test]
fn the_estimate_of_a_long_series_is_a_chunks_and_its_disk_is_checked() {
    use inerterlab::{budget, study};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let presets = inerterlab::spec::Presets::load(&root.join("experiments"), root).unwrap();
    // 3e7 samples: 5.6 GB at its peak before streaming.
    let spec = record(3000);
    let s = study::parse_study("record.yaml", &spec, &presets).unwrap();
    let tasks = study::tasks(&s);
    let cost = budget::cost(&tasks[0]);
    assert!(cost.peak < 64 << 20, "{cost:?}");
    assert!(cost.held < 8 << 20, "{cost:?}");
    assert_eq!(cost.disk, 30_000_001 * 48);
    let missing: Vec<_> = tasks.iter().collect();
    assert!(budget::check_disk(&missing, Some(4 << 30)).is_ok());
    let err = budget::check_disk(&missing, Some(1 << 30)).unwrap_err().to_string();
    assert!(err.starts_with("record / Passive: this run would write about 1.3 GiB"), "{err}");
    assert!(err.contains("1.0 GiB free"), "{err}");
}

#[test]
fn a_streamed_entry_is_written_whole_or_not_at_all() {
    use inerterlab::cache::{Cache, Proof, Shape};
    let dir = tempfile::tempdir().unwrap();
    let cache = Cache::open(dir.path()).unwrap().proving(Proof::SidecarKey);
    let key = "cd".repeat(32);
    let columns = ["t", "x"];
    let shape = Shape { rows: 3, columns: &columns };
    let meta = serde_json::Value::Null;
    let leftovers = || std::fs::read_dir(dir.path()).unwrap().count();
    // A fill that fails half way, one that writes too few rows, one with a NaN: nothing stays.
    let failed = cache.put_series(&key, shape, meta.clone(), |w| {
        w.write(&[&[0.0, 1.0], &[2.0, 3.0]])?;
        Err::<(), String>("the solver failed".into())
    });
    assert_eq!(failed.unwrap(), Err("the solver failed".to_string()));
    let short = cache.put_series(&key, shape, meta.clone(), |w| w.write(&[&[0.0], &[2.0]]));
    assert!(short.unwrap_err().to_string().contains("1 rows were written where 3 belong"));
    let nan =
        cache.put_series(&key, shape, meta.clone(), |w| w.write(&[&[0.0, 1.0, 2.0], &[2.0, f64::NAN, 1.0]]));
    assert!(nan.unwrap().unwrap_err().contains("non-finite result: column `x` is NaN at row 1"));
    assert_eq!(leftovers(), 0, "a failed write left files behind");
    // Written in two chunks, read back a row group (a chunk) at a time: the same rows.
    cache
        .put_series(&key, shape, meta, |w| {
            w.write(&[&[0.0, 1.0], &[2.0, 3.0]])?;
            w.write(&[&[2.0], &[-0.0]])
        })
        .unwrap()
        .unwrap();
    let stored = cache.series(&key, shape).unwrap().unwrap();
    let read: Vec<Vec<f64>> =
        stored.chunks().map(|c| inerterlab::study::column(&c.unwrap(), "x").unwrap()).collect();
    assert_eq!(read, [vec![2.0, 3.0], vec![-0.0]]);
    assert_eq!(leftovers(), 2, "an entry is its Parquet file and its sidecar");
}

/// The whole-series path (`quantity::summary`: the second pass searches rise from the start and
/// settling from the end, reading only what they depend on) against the reference, bit for
/// bit: the car's responses and signals made to be awkward (noise that never settles, a zero
/// signal, a negative peak, a step), with and without a window and the step after the first
/// sample.
#[test]
fn whole_series_metrics_equal_the_reference_bit_for_bit() {
    let r = simulate(&long(3.0)).unwrap();
    let n = r.time.len();
    let mut seed = 12345u64;
    let mut noise = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let noisy: Vec<f64> = (0..n).map(|_| noise()).collect();
    let zero = vec![0.0; n];
    let negative: Vec<f64> = r.suspension_travel.iter().map(|x| -x * (1.0 + 0.1 * noise())).collect();
    let step: Vec<f64> =
        r.time.iter().map(|&t| if t < 0.5 { 0.0 } else { 1.0 - (-(t - 0.5) * 9.0).exp() }).collect();
    let sets: [[&[f64]; 3]; 3] = [
        [&r.body_acceleration, &r.dynamic_tire_load, &r.suspension_travel],
        [&noisy, &zero, &negative],
        [&step, &noisy, &r.body_acceleration],
    ];
    let settings = [
        MetricSettings::default(),
        MetricSettings {
            window: Some([0.25, 2.5]),
            step_after_first_sample: true,
            settling_band: 0.002,
            ..Default::default()
        },
        MetricSettings { window: Some([1.0, 3.0]), rise_low: 0.3, rise_high: 0.6, ..Default::default() },
        MetricSettings { step_after_first_sample: true, ..Default::default() },
    ];
    for (i, signals) in sets.iter().enumerate() {
        for s in &settings {
            let want = summary_before(&r.time, *signals, &r.inertance, 3559.0, s);
            let got = inerterlab::quantity::summary(&r.time, *signals, &r.inertance, 3559.0, s);
            for ((name, g), w) in inerterlab::quantity::metric_names().iter().zip(&got).zip(&want) {
                assert_eq!(g.to_bits(), w.to_bits(), "set {i}, {name}: {g} against {w} ({s:?})");
            }
        }
    }
}
