//! Velocity and acceleration from a sampled displacement, by a local polynomial
//! (Savitzky & Golay, Anal. Chem. 36, 1964): at each sample a degree-7 polynomial is fitted
//! by least squares to the 2m + 1 samples around it (the first and last m samples take the
//! window at the record's end), and differentiated there.
//!
//! Raw finite differences amplify measurement noise by 1/h and 1/h²: a 1 µm noise at 2 kHz is
//! 2.8 mm/s on a velocity and 11 m/s² on an acceleration. The window averages it away; its
//! width is chosen from the record so the polynomial still follows the motion: m is an eighth
//! of the shortest half-period between crossings of the mean (where the fit's error on a
//! sine's acceleration is about 1e-6 of it away from the record's ends), at least 4 and at
//! most 50 samples.

use nalgebra::{DMatrix, DVector};

/// The polynomial's degree: exact for degree-7 motion; at a window's centre the same
/// weights as degree 6 for the acceleration and degree 8 for the velocity.
pub const DEGREE: usize = 7;
/// The window's half-width bounds [samples].
pub const MIN_HALF_WIDTH: usize = 4;
pub const MAX_HALF_WIDTH: usize = 50;

/// (velocity, acceleration) of `x` sampled every `h` seconds, with half-width `m`
/// (`None`: chosen from the record, see the module doc).
pub fn velocity_and_acceleration(x: &[f64], h: f64, m: Option<usize>) -> (Vec<f64>, Vec<f64>) {
    let m = m.unwrap_or_else(|| half_width(x)).min((x.len().saturating_sub(1)) / 2).max(1);
    let window = 2 * m + 1;
    // Rows: offsets u = (j - m) / m in [-1, 1] (scaled for conditioning); columns u^k.
    let vandermonde =
        DMatrix::from_fn(window, DEGREE + 1, |j, k| ((j as f64 - m as f64) / m as f64).powi(k as i32));
    // The least-squares coefficients of each window: C y, C = (V^T V)^-1 V^T.
    let pseudo = vandermonde.clone().pseudo_inverse(1e-12).expect("a Vandermonde matrix of distinct nodes");
    let scale = h * m as f64;
    // The first and second derivative at offset u of the polynomial of coefficients c.
    let at = |c: &DVector<f64>, u: f64| -> (f64, f64) {
        let (mut d1, mut d2) = (0.0, 0.0);
        for k in 1..=DEGREE {
            d1 += k as f64 * c[k] * u.powi(k as i32 - 1);
            if k >= 2 {
                d2 += (k * (k - 1)) as f64 * c[k] * u.powi(k as i32 - 2);
            }
        }
        (d1 / scale, d2 / (scale * scale))
    };
    let n = x.len();
    let (mut v, mut a) = (vec![0.0; n], vec![0.0; n]);
    // At a window's centre (u = 0) the derivatives are c1 and 2 c2: two rows of the
    // pseudo-inverse, applied as a convolution.
    let (first, second) = (pseudo.row(1) / scale, pseudo.row(2) * (2.0 / (scale * scale)));
    for i in 0..n {
        // The window's first sample: centred, or held at either end.
        let start = i.saturating_sub(m).min(n - window);
        let samples = &x[start..start + window];
        if start + m == i {
            v[i] = first.iter().zip(samples).map(|(w, x)| w * x).sum();
            a[i] = second.iter().zip(samples).map(|(w, x)| w * x).sum();
        } else {
            let c = &pseudo * DVector::from_column_slice(samples);
            (v[i], a[i]) = at(&c, (i as f64 - (start + m) as f64) / m as f64);
        }
    }
    (v, a)
}

/// The window's half-width for `x` (see the module doc).
pub fn half_width(x: &[f64]) -> usize {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let crossings: Vec<usize> = (1..x.len()).filter(|&i| (x[i - 1] - mean) * (x[i] - mean) < 0.0).collect();
    let shortest = crossings.windows(2).map(|w| w[1] - w[0]).min().unwrap_or(8 * MAX_HALF_WIDTH);
    (shortest / 8).clamp(MIN_HALF_WIDTH, MAX_HALF_WIDTH)
}
