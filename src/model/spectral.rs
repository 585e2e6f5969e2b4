//! Complex numbers and a radix-2 FFT, for generating ISO 8608 roads (one inverse DFT), their
//! periodograms, and the ISO 2631-1 filter's poles and residues.
//!
//! Written here rather than taken from `rustfft` (with `num-complex`, `num-integer`,
//! `primal-check`, `strength_reduce`, `transpose`): only power-of-two lengths are needed (the
//! road generator chooses its knot count), which is ~30 lines of radix-2, and the complex
//! arithmetic the Wk filter needs is a few operators; five crates for that did not pay.

use std::cell::RefCell;
use std::ops::{Add, Div, Mul, Neg, Sub};
use std::rc::Rc;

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
///
/// The butterflies are the textbook's, each with the same operands; only their order differs,
/// within what the data allow (a butterfly runs after the two it reads from), so the result is
/// the same to the bit (tests/suite/speed_paths.rs): the stages up to [`FFT_BLOCK`] points run
/// one cache-sized block after another, and the longer stages two at a time, so that a long
/// transform passes over memory a few times instead of once a stage.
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
    let twiddles = twiddles(n, inverse);
    let block = n.min(FFT_BLOCK);
    for chunk in data.chunks_exact_mut(block) {
        let mut len = 2;
        while len <= block {
            butterflies(chunk, len, &twiddles, n / len);
            len *= 2;
        }
    }
    let mut len = 2 * block;
    while len <= n {
        if 2 * len <= n {
            // Stages len and 2 len together: each group of four points meets both in registers.
            let (half, stride) = (len / 2, n / len);
            for start in (0..n).step_by(2 * len) {
                for k in 0..half {
                    let (w, w_next, w_far) =
                        (twiddles[k * stride], twiddles[k * stride / 2], twiddles[(k + half) * stride / 2]);
                    let [i0, i1, i2, i3] =
                        [start + k, start + k + half, start + len + k, start + len + k + half];
                    let (a, b) = (data[i0], data[i1] * w);
                    let (c, d) = (data[i2], data[i3] * w);
                    let (p0, p1, p2, p3) = (a + b, a - b, c + d, c - d);
                    let q2 = p2 * w_next;
                    let q3 = p3 * w_far;
                    data[i0] = p0 + q2;
                    data[i2] = p0 - q2;
                    data[i1] = p1 + q3;
                    data[i3] = p1 - q3;
                }
            }
            len *= 4;
        } else {
            butterflies(data, len, &twiddles, n / len);
            len *= 2;
        }
    }
}

thread_local! {
    /// Each direction's last twiddle table, by its transform's length: a sweep's roads are of
    /// one length, so each of its runs would compute the same n / 2 sin-cos pairs again.
    static TWIDDLES: RefCell<[(usize, Rc<[Complex]>); 2]> = RefCell::new([(0, Rc::from([])), (0, Rc::from([]))]);
}

/// The twiddles e^{-+ 2 pi i k / n}, k < n / 2, of a transform of length n.
///
/// From the angle directly (not by repeated multiplication), so rounding does not accumulate
/// over long transforms; one table for the last stage, whose k-th is the (k n / len)-th of any
/// stage's: the angle 2 pi k / len is 2 pi (k n / len) / n to the bit (the scalings by n / len
/// are powers of two), so the table costs n / 2 sin-cos pairs where one per stage cost n - 1.
fn twiddles(n: usize, inverse: bool) -> Rc<[Complex]> {
    TWIDDLES.with(|held| {
        let slot = &mut held.borrow_mut()[usize::from(inverse)];
        if slot.0 != n {
            let sign = if inverse { 1.0 } else { -1.0 };
            let table: Rc<[Complex]> = (0..n / 2)
                .map(|k| Complex::from_polar(1.0, sign * 2.0 * std::f64::consts::PI * k as f64 / n as f64))
                .collect();
            *slot = (n, table);
        }
        slot.1.clone()
    })
}

/// The points of an FFT stage done a block at a time (2^11 points: 32 KiB).
const FFT_BLOCK: usize = 1 << 11;

/// One radix-2 stage of `len` over `data` (a whole number of `len`-point groups), twiddle k
/// being `twiddles[k * stride]`.
#[inline]
fn butterflies(data: &mut [Complex], len: usize, twiddles: &[Complex], stride: usize) {
    let half = len / 2;
    for group in data.chunks_exact_mut(len) {
        let (lo, hi) = group.split_at_mut(half);
        for (k, (a, b)) in lo.iter_mut().zip(hi.iter_mut()).enumerate() {
            let w = twiddles[k * stride];
            let (x, y) = (*a, *b * w);
            *a = x + y;
            *b = x - y;
        }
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
