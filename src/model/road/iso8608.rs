//! `iso8608: { class: A..H, seed }` or `{ roughness, waviness, seed }`, with optional `band`
//! and `length`: a random road of ISO 8608:2016 (mechanical vibration, road surface profiles).
//!
//! The one-sided displacement PSD is Gd(n) = Gd(n0) (n / n0)^-w ([`displacement_psd`]) with
//! n the spatial frequency [cycles/m], n0 = 0.1 cycles/m and waviness w = 2; the classes A..H
//! have the geometric-mean roughness Gd(n0) = 16, 64, 256, ..., 262144 x 1e-6 m^3
//! ([`class_roughness`]), each class spanning a factor 4 ([`class_bounds`]). These are the
//! spatial-frequency values. The angular form, Gd(Omega) = Gd(n) / (2 pi) at Omega = 2 pi n,
//! quoted at Omega0 = 1 rad/m is Gd(n0) (2 pi n0)^2 / (2 pi) = Gd(n0) / 15.9: code mixing the
//! two forms is a common source of 16x errors.
//!
//! The road is the sum of cosines z(x) = sum_i a_i cos(2 pi n_i x + phi_i) at every harmonic
//! n_i = i / L of the road's length L inside the band, with a_i = sqrt(2 Gd(n_i) dn), dn = 1 / L
//! (so each cosine carries the variance Gd(n_i) dn), and phases phi_i = 2 pi u_i with u_i the
//! i-th draw (i = 1, 2, ..., one per harmonic whether in the band or not, so changing the band
//! keeps the other phases) of SplitMix64 seeded with `seed` ([`SplitMix64`]): the same seed
//! gives the same road on every machine and release. The sum is evaluated exactly at M knots
//! x_j = j L / M by one inverse FFT (M a power of two with at least 8 knots per shortest
//! wavelength), and the road between knots is the periodic quintic B-spline through them
//! ([`Table::periodic`], its coefficients from the same spectrum divided by the spline's symbol,
//! also one inverse FFT): four times differentiable, so the solver is not made to stop at knots,
//! and within 2e-5 of a unit cosine at 8 knots per wavelength (the cubic spline it replaced was
//! within 6e-5 at 16; tests/roads.rs bounds the road against the directly summed cosines). It
//! repeats with period L. The profile starts at height 0: it is multiplied by
//! (1 - cos(pi x / x_f)) / 2 over its first x_f = min(10 m, L / 10) ([`fade_length`]).

use super::table::quintic_symbol;
use super::{positive, RoadError, RoadProfile, Table, Track};
use crate::model::spectral::{fft, Complex};
use std::f64::consts::PI;

/// n0 [cycles/m], the reference spatial frequency.
pub const N0: f64 = 0.1;
/// The default band [cycles/m]: wavelengths from 91 m down to 0.35 m.
pub const DEFAULT_BAND: [f64; 2] = [0.011, 2.83];
/// The ISO 8608 waviness of the classes.
pub const CLASS_WAVINESS: f64 = 2.0;
/// The class letters, A (very good) to H (very poor).
pub const CLASSES: [char; 8] = ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'];
/// Knots per shortest wavelength of the band, at least (the quintic spline's error there is
/// below 2e-5 of the amplitude, and the top of the band carries the least of it).
const KNOTS_PER_WAVELENGTH: f64 = 8.0;
/// The most knots a road may have (2^24: 128 MiB of f64, twice that while generated).
pub const MAX_KNOTS: usize = 1 << 24;

/// The geometric-mean roughness Gd(n0) [m^3] of an ISO 8608 class (A..H): 16e-6 x 4^k.
pub fn class_roughness(class: char) -> Option<f64> {
    let k = CLASSES.iter().position(|&c| c == class.to_ascii_uppercase())?;
    Some(16e-6 * 4f64.powi(k as i32))
}

/// The lower and upper class limits of Gd(n0) [m^3] (a factor 2 either side of the mean).
pub fn class_bounds(class: char) -> Option<(f64, f64)> {
    class_roughness(class).map(|g| (g / 2.0, g * 2.0))
}

/// The class whose mean roughness this is (with the class waviness), for labels.
pub fn class_of(roughness: f64, waviness: f64) -> Option<char> {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b;
    if !same(waviness, CLASS_WAVINESS) {
        return None;
    }
    CLASSES.iter().copied().find(|&c| class_roughness(c).is_some_and(|g| same(roughness, g)))
}

/// ISO 8608's one-sided displacement PSD Gd(n) = Gd(n0) (n / n0)^-w [m^3] at spatial frequency
/// n [cycles/m], with `roughness` Gd(n0) [m^3] and `waviness` w. The one home of this formula.
pub fn displacement_psd(roughness: f64, waviness: f64, n: f64) -> f64 {
    roughness * (n / N0).powf(-waviness)
}

/// The fade-in length x_f [m] of a road of length L.
pub fn fade_length(length: f64) -> f64 {
    (length / 10.0).min(10.0)
}

/// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014; constants of Vigna's reference code), written
/// here rather than taken from a crate because the stream is part of the road's definition and
/// must never change with a dependency's release.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): the top 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RandomRoad {
    /// Gd(n0) [m^3]
    pub roughness: f64,
    /// w
    pub waviness: f64,
    pub seed: u64,
    /// [n_min, n_max] [cycles/m]
    pub band: [f64; 2],
    /// L [m]; `None`: speed x duration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
}

/// One period of a generated road: knots every `dx` [m], z[M] == z[0], not yet faded in.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedRoad {
    pub dx: f64,
    pub z: Vec<f64>,
    pub length: f64,
}

impl GeneratedRoad {
    /// The periodogram of the generated period, (n_i, G(n_i)) at each harmonic inside
    /// `band`: 2 |Z_i|^2 / (M^2 dn), which for a_i cos(...) is a_i^2 / (2 dn). For the report's
    /// generator check (the tests estimate the PSD on their own).
    pub fn periodogram(&self, band: [f64; 2]) -> Vec<(f64, f64)> {
        let m = self.z.len() - 1;
        let mut buf: Vec<Complex> = self.z[..m].iter().map(|&v| Complex::new(v, 0.0)).collect();
        fft(&mut buf, false);
        let dn = 1.0 / self.length;
        (1..m / 2)
            .map(|i| (i as f64 * dn, 2.0 * buf[i].norm_sqr() / (m as f64 * m as f64 * dn)))
            .filter(|(n, _)| *n >= band[0] && *n <= band[1])
            .collect()
    }
}

impl RandomRoad {
    /// The road's length L [m] for a run at `speed` lasting `duration`.
    pub fn length_for(&self, speed: f64, duration: f64) -> f64 {
        self.length.unwrap_or(speed * duration)
    }

    /// The class letter when the roughness and waviness are a class's.
    pub fn class(&self) -> Option<char> {
        class_of(self.roughness, self.waviness)
    }

    /// Harmonic indices inside the band, and the knot count M, for length L.
    fn layout(&self, length: f64) -> (usize, usize, usize) {
        let lo = (self.band[0] * length - 1e-9).ceil().max(1.0) as usize;
        let hi = (self.band[1] * length + 1e-9).floor().max(0.0) as usize;
        let want = (KNOTS_PER_WAVELENGTH * self.band[1] * length).max(2.0 * hi as f64 + 2.0);
        let m =
            if want >= MAX_KNOTS as f64 { 2 * MAX_KNOTS } else { (want.ceil() as usize).next_power_of_two() };
        (lo, hi, m)
    }

    /// The spectrum of one period of length L [m]: a_i e^{i phi_i} at each harmonic i of the
    /// band, zero elsewhere, in M bins (see the module's documentation).
    fn spectrum(&self, length: f64) -> Vec<Complex> {
        let (lo, hi, m) = self.layout(length);
        let dn = 1.0 / length;
        let mut rng = SplitMix64::new(self.seed);
        let mut buf = vec![Complex::new(0.0, 0.0); m];
        for (i, slot) in buf.iter_mut().enumerate().take(hi + 1).skip(1) {
            let phase = 2.0 * PI * rng.next_f64();
            if i >= lo {
                let a = (2.0 * displacement_psd(self.roughness, self.waviness, i as f64 * dn) * dn).sqrt();
                *slot = Complex::from_polar(a, phase);
            }
        }
        buf
    }

    /// The road over one period of length L [m], its values at the knots.
    pub fn generate(&self, length: f64) -> GeneratedRoad {
        let mut buf = self.spectrum(length);
        let m = buf.len();
        fft(&mut buf, true);
        let mut z: Vec<f64> = buf.iter().map(|c| c.re).collect();
        z.push(z[0]);
        GeneratedRoad { dx: length / m as f64, z, length }
    }

    /// The coefficients of the periodic quintic B-spline through the road's knots over one
    /// period of length L [m], and the knot spacing [m].
    pub fn spline_coefficients(&self, length: f64) -> (Vec<f64>, f64) {
        let mut buf = self.spectrum(length);
        let m = buf.len();
        for (i, slot) in buf.iter_mut().enumerate() {
            if slot.re != 0.0 || slot.im != 0.0 {
                *slot = *slot / quintic_symbol(2.0 * PI * i as f64 / m as f64);
            }
        }
        fft(&mut buf, true);
        (buf.iter().map(|c| c.re).collect(), length / m as f64)
    }
}

impl RoadProfile for RandomRoad {
    const KIND: &'static str = "iso8608";
    const PARAMETERS: &'static [&'static str] = &["roughness", "waviness", "seed", "length"];

    fn in_space(&self) -> bool {
        true
    }

    fn check(&self, speed: Option<f64>, duration: f64) -> Result<(), RoadError> {
        positive("roughness", self.roughness, 1.0, "m^3")?;
        positive("waviness", self.waviness, 4.0, "")?;
        let [lo, hi] = self.band;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi <= 100.0) {
            return Err(RoadError::new(
                "band",
                format!("must be [n_min, n_max] with 0 < n_min and n_max <= 100 cycles/m, got [{lo}, {hi}]"),
            ));
        }
        if lo >= hi {
            return Err(RoadError::new(
                "band",
                format!("is reversed or empty: n_min {lo} must be below n_max {hi}"),
            ));
        }
        if let Some(l) = self.length {
            positive("length", l, 1e7, "m")?;
        }
        let length = self.length_for(speed.unwrap_or(0.0), duration);
        if length.is_nan() || length <= 0.0 {
            return Err(RoadError::new("length", format!("the road's length must be > 0 m, got {length}")));
        }
        let (first, last, m) = self.layout(length);
        if first > last {
            return Err(RoadError::new(
                "length",
                format!(
                    "a road of {length} m has no harmonic i / L inside the band [{lo}, {hi}] cycles/m: make it longer"
                ),
            ));
        }
        if m > MAX_KNOTS {
            return Err(RoadError::new(
                "length",
                format!("a road of {length} m up to {hi} cycles/m needs more than {MAX_KNOTS} knots: shorten it or the band"),
            ));
        }
        Ok(())
    }

    fn track(&self, speed: f64, duration: f64) -> Track {
        let length = self.length_for(speed, duration);
        let (coefficients, dx) = self.spline_coefficients(length);
        Track::Table(Table::periodic(dx / speed, &coefficients, fade_length(length) / speed))
    }

    fn get(&self, name: &str) -> Option<f64> {
        match name {
            "roughness" => Some(self.roughness),
            "waviness" => Some(self.waviness),
            "seed" => Some(self.seed as f64),
            "length" => self.length,
            _ => None,
        }
    }

    fn set(&mut self, name: &str, value: f64) -> Result<bool, String> {
        match name {
            "roughness" => self.roughness = value,
            "waviness" => self.waviness = value,
            "length" => self.length = Some(value),
            "seed" => {
                if !(value >= 0.0 && value.fract() == 0.0 && value < 9007199254740992.0) {
                    return Err(format!("a seed must be a whole number in [0, 2^53), got {value}"));
                }
                self.seed = value as u64;
            }
            _ => return Ok(false),
        }
        Ok(true)
    }
}
