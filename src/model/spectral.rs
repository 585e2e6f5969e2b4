//! Complex numbers and a radix-2 FFT, for generating ISO 8608 roads (one inverse DFT), their
//! periodograms, and the ISO 2631-1 filter's poles and residues.
//!
//! Written here rather than taken from `rustfft` (with `num-complex`, `num-integer`,
//! `primal-check`, `strength_reduce`, `transpose`): only power-of-two lengths are needed (the
//! road generator chooses its knot count), which is ~30 lines of radix-2, and the complex
//! arithmetic the Wk filter needs is a few operators; five crates for that did not pay.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A complex number re + i im.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const fn new(re: f64, im: f64) -> Complex {
        Complex { re, im }
    }

    /// r e^{i theta}
    pub fn from_polar(r: f64, theta: f64) -> Complex {
        Complex::new(r * theta.cos(), r * theta.sin())
    }

    pub fn conj(self) -> Complex {
        Complex::new(self.re, -self.im)
    }

    pub fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }

    pub fn norm(self) -> f64 {
        self.re.hypot(self.im)
    }

    pub fn exp(self) -> Complex {
        Complex::from_polar(self.re.exp(), self.im)
    }
}

impl Add for Complex {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Complex {
    type Output = Complex;
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for Complex {
    type Output = Complex;
    fn mul(self, o: Complex) -> Complex {
        Complex::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
}

impl Div for Complex {
    type Output = Complex;
    fn div(self, o: Complex) -> Complex {
        let d = o.norm_sqr();
        Complex::new((self.re * o.re + self.im * o.im) / d, (self.im * o.re - self.re * o.im) / d)
    }
}

impl Neg for Complex {
    type Output = Complex;
    fn neg(self) -> Complex {
        Complex::new(-self.re, -self.im)
    }
}

impl Add<f64> for Complex {
    type Output = Complex;
    fn add(self, o: f64) -> Complex {
        Complex::new(self.re + o, self.im)
    }
}

impl Sub<f64> for Complex {
    type Output = Complex;
    fn sub(self, o: f64) -> Complex {
        Complex::new(self.re - o, self.im)
    }
}

impl Mul<f64> for Complex {
    type Output = Complex;
    fn mul(self, o: f64) -> Complex {
        Complex::new(self.re * o, self.im * o)
    }
}

impl Div<f64> for Complex {
    type Output = Complex;
    fn div(self, o: f64) -> Complex {
        Complex::new(self.re / o, self.im / o)
    }
}

impl Add<Complex> for f64 {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        o + self
    }
}

impl Mul<Complex> for f64 {
    type Output = Complex;
    fn mul(self, o: Complex) -> Complex {
        o * self
    }
}

impl Div<Complex> for f64 {
    type Output = Complex;
    fn div(self, o: Complex) -> Complex {
        Complex::new(self, 0.0) / o
    }
}

impl std::iter::Sum for Complex {
    fn sum<I: Iterator<Item = Complex>>(iter: I) -> Complex {
        iter.fold(Complex::default(), |a, b| a + b)
    }
}

/// In-place DFT of a power-of-two length: X_k = sum_j x_j e^{-+ 2 pi i jk / n}, `inverse`
/// taking the + sign; unnormalised both ways. Iterative radix-2 Cooley-Tukey.
pub fn fft(data: &mut [Complex], inverse: bool) {
    let n = data.len();
    assert!(n.is_power_of_two(), "fft length {n} is not a power of two");
    let bits = n.trailing_zeros();
    if bits == 0 {
        return;
    }
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            data.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    // Twiddles from the angle directly (not by repeated multiplication), so rounding does not
    // accumulate over long transforms; computed once for the last stage, whose k-th is the
    // (k n / len)-th of any stage's: the angle 2 pi k / len is 2 pi (k n / len) / n to the
    // bit (the scalings by n / len are powers of two), so the table costs n / 2 sin-cos pairs
    // where one per stage cost n - 1.
    let twiddles: Vec<Complex> = (0..n / 2)
        .map(|k| Complex::from_polar(1.0, sign * 2.0 * std::f64::consts::PI * k as f64 / n as f64))
        .collect();
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..half {
                let w = twiddles[k * stride];
                let a = data[start + k];
                let b = data[start + k + half] * w;
                data[start + k] = a + b;
                data[start + k + half] = a - b;
            }
        }
        len *= 2;
    }
}

/// Welch's averaged periodogram (P. D. Welch, IEEE Trans. Audio Electroacoust. 15, 1967): the
/// one-sided PSD of a stream of samples, from half-overlapping Hann-windowed segments of
/// `segment` samples (a power of two), each with its mean removed, whose periodograms
/// 2 |X_k|^2 / (fs sum w_j^2) are averaged. Fed a sample at a time, so a long record is never
/// held whole; sum_k G(f_k) df is the record's variance (Parseval, up to the window's leakage).
#[derive(Debug, Clone)]
pub struct Welch {
    window: Vec<f64>,
    /// sum w_j^2, the periodogram's normalisation.
    power: f64,
    pending: Vec<f64>,
    sum: Vec<f64>,
    segments: usize,
    rate: f64,
}

impl Welch {
    /// Segments of `segment` samples (a power of two, at least 4) at `rate` [Hz].
    pub fn new(segment: usize, rate: f64) -> Welch {
        assert!(
            segment.is_power_of_two() && segment >= 4,
            "Welch segment {segment} is not a power of two >= 4"
        );
        let window: Vec<f64> = (0..segment)
            .map(|j| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * j as f64 / segment as f64).cos()))
            .collect();
        let power = window.iter().map(|w| w * w).sum();
        Welch {
            window,
            power,
            pending: Vec::with_capacity(segment),
            sum: vec![0.0; segment / 2],
            segments: 0,
            rate,
        }
    }

    pub fn push(&mut self, x: f64) {
        self.pending.push(x);
        let n = self.window.len();
        if self.pending.len() == n {
            let mean = self.pending.iter().sum::<f64>() / n as f64;
            let mut buf: Vec<Complex> = self
                .pending
                .iter()
                .zip(&self.window)
                .map(|(x, w)| Complex::new((x - mean) * w, 0.0))
                .collect();
            fft(&mut buf, false);
            for (k, s) in self.sum.iter_mut().enumerate().skip(1) {
                *s += 2.0 * buf[k].norm_sqr() / (self.rate * self.power);
            }
            self.segments += 1;
            self.pending.drain(..n / 2);
        }
    }

    /// (f_k [Hz], G(f_k) [unit^2 / Hz]) for 0 < k < segment / 2, or nothing before the first
    /// whole segment.
    pub fn psd(&self) -> Vec<(f64, f64)> {
        if self.segments == 0 {
            return Vec::new();
        }
        let df = self.rate / self.window.len() as f64;
        self.sum.iter().enumerate().skip(1).map(|(k, s)| (k as f64 * df, s / self.segments as f64)).collect()
    }
}
