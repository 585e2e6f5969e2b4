//! ISO 2631-1 comfort measures against the standard: Wk against its table of weighting
//! factors, the discretised filter against the gain on sines, VDV and crest factor against
//! closed forms for a sine, and the comfort bands of Annex C.

use inerterlab::model::comfort::{comfort_band, vibration_dose_value, weighted, wk_gain};
use inerterlab::model::metrics::{crest_factor, rms};
use std::f64::consts::PI;

/// ISO 2631-1:1997 Table 3, Wk: (nominal one-third-octave frequency [Hz], weighting factor x
/// 1000), as printed in the standard (which computes them at the nominal frequencies).
const TABLE_3_WK: [(f64, &str); 37] = [
    (0.1, "31.2"),
    (0.125, "48.6"),
    (0.16, "79.0"),
    (0.2, "121"),
    (0.25, "182"),
    (0.315, "263"),
    (0.4, "352"),
    (0.5, "418"),
    (0.63, "459"),
    (0.8, "477"),
    (1.0, "482"),
    (1.25, "484"),
    (1.6, "494"),
    (2.0, "531"),
    (2.5, "631"),
    (3.15, "804"),
    (4.0, "967"),
    (5.0, "1039"),
    (6.3, "1054"),
    (8.0, "1036"),
    (10.0, "988"),
    (12.5, "902"),
    (16.0, "768"),
    (20.0, "636"),
    (25.0, "513"),
    (31.5, "405"),
    (40.0, "314"),
    (50.0, "246"),
    (63.0, "186"),
    (80.0, "132"),
    (100.0, "88.7"),
    (125.0, "54.0"),
    (160.0, "28.5"),
    (200.0, "15.2"),
    (250.0, "7.90"),
    (315.0, "3.98"),
    (400.0, "1.95"),
];

#[test]
fn wk_rounds_to_the_standards_table() {
    for (f, printed) in TABLE_3_WK {
        let want: f64 = printed.parse().unwrap();
        let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
        let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
        let got = 1000.0 * wk_gain(f);
        // Within the table's rounding, or 0.2 % where the standard's own arithmetic differs
        // (484 at 1.25 Hz for 484.55).
        assert!(
            (got - want).abs() <= half_unit.max(2e-3 * want),
            "{f} Hz: {got:.3} against the table's {printed}"
        );
    }
}

#[test]
fn the_discretised_filter_has_the_gain_on_sines() {
    let dt = 1e-3;
    for f in [0.5, 1.0, 4.0, 8.0, 16.0] {
        let n = (20.0 / dt) as usize;
        let u: Vec<f64> = (0..=n).map(|k| (2.0 * PI * f * k as f64 * dt).sin()).collect();
        let y = weighted(&u, dt);
        // Steady state: the last 10 s, a whole number of periods of each f.
        let tail = &y[n / 2..n];
        let got = rms(tail) * 2f64.sqrt();
        // First-order hold of a sine: exact up to the interpolation's O((2 pi f dt)^2 / 12).
        assert!((got / wk_gain(f) - 1.0).abs() < 2e-3, "{f} Hz: {got} vs {}", wk_gain(f));
    }
}

#[test]
fn vdv_and_crest_factor_of_a_sine() {
    // a_w = A sin(2 pi f t) over whole periods: VDV^4 = 3 A^4 T / 8, crest factor sqrt 2.
    let (a, f, dt, t) = (0.7, 2.0, 1e-4, 5.0);
    let n = (t / dt) as usize;
    let x: Vec<f64> = (0..=n).map(|k| a * (2.0 * PI * f * k as f64 * dt).sin()).collect();
    let vdv = vibration_dose_value(&x, dt);
    let want = (3.0 * a.powi(4) * t / 8.0).powf(0.25);
    assert!((vdv / want - 1.0).abs() < 1e-6, "{vdv} vs {want}");
    assert!((crest_factor(&x) / 2f64.sqrt() - 1.0).abs() < 1e-3);
}

#[test]
fn comfort_bands_follow_annex_c() {
    assert_eq!(comfort_band(0.2), "not uncomfortable");
    assert_eq!(comfort_band(0.4), "a little uncomfortable");
    assert_eq!(comfort_band(0.55), "a little uncomfortable to fairly uncomfortable");
    assert_eq!(comfort_band(0.9), "fairly uncomfortable to uncomfortable");
    assert_eq!(comfort_band(3.0), "extremely uncomfortable");
}
