//! Savitzky–Golay smoothing and differentiation of uniformly sampled signals: at each sample,
//! a polynomial of degree `order` is fitted by least squares to the `window` samples centred
//! on it; its value (smoothing) or its first derivative (differentiation) at the centre is
//! the output. A linear-phase (symmetric) FIR filter: no delay, noise gain
//! of the derivative ≈ `sqrt(12/window³)/dt` for order 1–2, far below the `√2/dt` of a finite
//! difference. Samples closer than `window/2` to either end are dropped.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

/// Window (odd, in samples) and polynomial order of the Savitzky–Golay filters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SavGol {
    pub window: usize,
    pub order: usize,
}

impl SavGol {
    /// Checks the window is odd and longer than the order.
    pub fn validate(&self) -> Result<()> {
        if (self.window / 2) * 2 == self.window
            || self.window < 3
            || self.order >= self.window
            || self.order < 1
        {
            return Err(Error::Invalid(format!(
                "Savitzky-Golay window {} / order {}: the window must be odd, ≥ 3 and longer than the order (≥ 1)",
                self.window, self.order
            )));
        }
        Ok(())
    }

    /// Half-width `(window − 1)/2`: the samples lost at each end.
    pub fn half(&self) -> usize {
        self.window / 2
    }

    /// FIR weights of the `deriv`-th derivative (0 or 1) at the centre, per unit sample
    /// spacing: row `deriv` of the pseudo-inverse of the Vandermonde matrix, times `deriv!`.
    pub fn weights(&self, deriv: usize) -> Result<Vec<f64>> {
        self.validate()?;
        let h = self.half() as f64;
        let vander = DMatrix::from_fn(self.window, self.order + 1, |i, k| {
            ((i as f64 - h) / h).powi(k as i32)
        });
        let pinv = vander
            .pseudo_inverse(1e-12)
            .map_err(|e| Error::Invalid(format!("Savitzky-Golay weights: {e}")))?;
        // The abscissa was scaled by 1/h: d/di = (1/h)·d/du.
        let scale = if deriv == 1 { 1.0 / h } else { 1.0 };
        Ok(pinv.row(deriv).iter().map(|w| w * scale).collect())
    }

    /// RMS gain of white noise through `kernel` followed by the smoother (per unit sample
    /// spacing; divide by `dt` for the central difference).
    pub fn noise_gain(&self, kernel: Kernel) -> Result<f64> {
        let s = self.weights(0)?;
        let k: &[f64] = match kernel {
            Kernel::Trapezoid => &[0.25, 0.5, 0.25],
            Kernel::CentralDifference => &[-0.5, 0.0, 0.5],
        };
        let mut conv = vec![0.0; s.len() + 2];
        for (i, si) in s.iter().enumerate() {
            for (j, kj) in k.iter().enumerate() {
                conv[i + j] += si * kj;
            }
        }
        Ok(conv.iter().map(|c| c * c).sum::<f64>().sqrt())
    }

    /// Applies the `deriv`-th derivative filter to `x` sampled every `dt`; output has
    /// `x.len() − window + 1` samples, output `k` belonging to input `k + half`.
    pub fn apply(&self, x: &[f64], dt: f64, deriv: usize) -> Result<Vec<f64>> {
        let w = self.weights(deriv)?;
        if x.len() < self.window {
            return Err(Error::TooFewSamples {
                what: format!("a Savitzky-Golay window of {}", self.window),
                got: x.len(),
                needed: self.window,
            });
        }
        let scale = if deriv == 1 { 1.0 / dt } else { 1.0 };
        let wv = DVector::from_vec(w);
        Ok(x.windows(self.window)
            .map(|seg| scale * seg.iter().zip(wv.iter()).map(|(a, b)| a * b).sum::<f64>())
            .collect())
    }
}

/// The two-sample kernels applied before the smoother.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// [`trapezoid_mean`].
    Trapezoid,
    /// [`central_difference`] (per unit spacing).
    CentralDifference,
}

/// Central difference `(x_{k+1} − x_{k−1})/(2·dt)` at the interior samples (`len − 2` values).
pub fn central_difference(x: &[f64], dt: f64) -> Vec<f64> {
    x.windows(3).map(|w| (w[2] - w[0]) / (2.0 * dt)).collect()
}

/// Trapezoid mean over `[t_{k−1}, t_{k+1}]`: `(x_{k−1} + 2·x_k + x_{k+1})/4`, so that
/// `central_difference(q) = trapezoid_mean(dq/dt)` up to the trapezoid rule's error.
pub fn trapezoid_mean(x: &[f64]) -> Vec<f64> {
    x.windows(3)
        .map(|w| 0.25 * (w[0] + 2.0 * w[1] + w[2]))
        .collect()
}

/// Standard deviation of white measurement noise on `x`, estimated from its second
/// differences (`Δ²x` of white noise has variance 6σ²; a signal sampled fast has small `Δ²x`),
/// robustly: 1.4826·median|Δ²x − median(Δ²x)| / √6.
pub fn white_noise_sd(x: &[f64]) -> f64 {
    let mut d2: Vec<f64> = x.windows(3).map(|w| w[0] - 2.0 * w[1] + w[2]).collect();
    if d2.is_empty() {
        return 0.0;
    }
    d2.sort_by(f64::total_cmp);
    let med = d2[d2.len() / 2];
    let dev: Vec<f64> = d2.iter().map(|v| v - med).collect();
    crate::lsq::mad_scale(&dev) / 6f64.sqrt()
}

/// The constant sample time of `t`, refusing steps that differ from the mean by more than
/// 1 % (errors name the 1-based data row that ends the offending step).
pub fn sample_time(t: &[f64]) -> Result<f64> {
    if t.len() < 2 {
        return Err(Error::TooFewSamples {
            what: "a time series".into(),
            got: t.len(),
            needed: 2,
        });
    }
    let dt_mean = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for (k, pair) in t.windows(2).enumerate() {
        let dt = pair[1] - pair[0];
        if dt.is_nan() || dt <= 0.0 || (dt - dt_mean).abs() > 0.01 * dt_mean {
            return Err(Error::NonUniformTime {
                row: k + 2,
                dt,
                dt_mean,
            });
        }
    }
    Ok(dt_mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_polynomials_of_its_order() {
        let sg = SavGol {
            window: 11,
            order: 3,
        };
        let dt = 0.01;
        let x: Vec<f64> = (0..40)
            .map(|i| {
                let t = i as f64 * dt;
                2.0 + t - 3.0 * t * t + 5.0 * t.powi(3)
            })
            .collect();
        let d = sg.apply(&x, dt, 1).unwrap();
        let s = sg.apply(&x, dt, 0).unwrap();
        for (k, (dk, sk)) in d.iter().zip(&s).enumerate() {
            let t = (k + 5) as f64 * dt;
            assert!((dk - (1.0 - 6.0 * t + 15.0 * t * t)).abs() < 1e-9, "{k}");
            assert!((sk - x[k + 5]).abs() < 1e-12);
        }
    }

    #[test]
    fn derivative_noise_is_reduced_against_a_finite_difference() {
        // White noise, unit variance (a fixed LCG): SG derivative noise ≪ finite difference.
        let mut state = 12345u64;
        let x: Vec<f64> = (0..4000)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 12f64.sqrt()
            })
            .collect();
        let sg = SavGol {
            window: 21,
            order: 2,
        };
        let d = sg.apply(&x, 1.0, 1).unwrap();
        let fd: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(
            crate::lsq::rms(&d) < 0.1 * crate::lsq::rms(&fd),
            "{} {}",
            crate::lsq::rms(&d),
            crate::lsq::rms(&fd)
        );
    }

    #[test]
    fn estimates_white_noise_on_a_smooth_signal() {
        // Near-Gaussian noise of sd 0.5 (sum of 12 uniforms), on a large slow sine.
        let mut state = 7u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let x: Vec<f64> = (0..20000)
            .map(|i| {
                (i as f64 * 1e-3).sin() * 100.0
                    + 0.5 * ((0..12).map(|_| uniform()).sum::<f64>() - 6.0)
            })
            .collect();
        let sd = white_noise_sd(&x);
        assert!((sd / 0.5 - 1.0).abs() < 0.1, "{sd}");
    }

    #[test]
    fn refuses_bad_windows_and_uneven_time() {
        assert!(SavGol {
            window: 10,
            order: 2
        }
        .validate()
        .is_err());
        assert!(SavGol {
            window: 5,
            order: 5
        }
        .validate()
        .is_err());
        let e = sample_time(&[0.0, 1.0, 2.0, 3.5, 4.0])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not uniformly sampled") && e.contains("data row 4"),
            "{e}"
        );
    }
}
