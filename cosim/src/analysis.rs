//! Small measurements on recorded signals (peak, settling time, dominant frequency).

/// The largest `|x|` (0 for an empty slice; NaN propagates).
pub fn peak_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| {
        if v.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(v.abs())
        }
    })
}

/// Indices of the samples with `from ≤ t ≤ to`.
pub fn window(time: &[f64], from: f64, to: f64) -> std::ops::Range<usize> {
    let start = time.partition_point(|&t| t < from);
    let end = time.partition_point(|&t| t <= to);
    start..end.max(start)
}

/// The sample nearest to time `t`.
pub fn value_at(time: &[f64], x: &[f64], t: f64) -> Option<f64> {
    let i = time
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))?
        .0;
    x.get(i).copied()
}

/// Settling time into the band `|x| ≤ fraction·|x(0)|`: the time after which `|x|` stays
/// in the band, linearly interpolated between the last sample outside the band and the
/// next one. `Some(time[0])` if it never leaves the band, `None` if the last sample is
/// still outside (not settled).
pub fn settling_time(time: &[f64], x: &[f64], fraction: f64) -> Option<f64> {
    let band = fraction * x.first()?.abs();
    let n = time.len().min(x.len());
    match (0..n).rev().find(|&k| x[k].abs() > band) {
        None => time.first().copied(),
        Some(k) if k + 1 >= n => None,
        Some(k) => {
            let (a, b) = (x[k].abs(), x[k + 1].abs());
            let s = if a > b { (a - band) / (a - b) } else { 0.0 };
            Some(time[k] + s.clamp(0.0, 1.0) * (time[k + 1] - time[k]))
        }
    }
}

/// Times at which `x − mean` changes sign in the window `[from, to]`, interpolated.
pub fn mean_crossings(time: &[f64], x: &[f64], from: f64, to: f64) -> Vec<f64> {
    let w = window(time, from, to);
    let xs = &x[w.start.min(x.len())..w.end.min(x.len())];
    let ts = &time[w.start..w.end.min(w.start + xs.len())];
    if xs.is_empty() {
        return Vec::new();
    }
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let mut crossings = Vec::new();
    for k in 1..xs.len().min(ts.len()) {
        let (a, b) = (xs[k - 1] - mean, xs[k] - mean);
        if (a < 0.0 && b >= 0.0) || (a >= 0.0 && b < 0.0) {
            let s = if a != b { a / (a - b) } else { 0.0 };
            crossings.push(ts[k - 1] + s * (ts[k] - ts[k - 1]));
        }
    }
    crossings
}

/// The dominant frequency (Hz) of `x` in `[from, to]` from its mean crossings: two per
/// period. `None` with fewer than three crossings.
pub fn crossing_frequency(time: &[f64], x: &[f64], from: f64, to: f64) -> Option<f64> {
    let c = mean_crossings(time, x, from, to);
    if c.len() < 3 {
        return None;
    }
    let (first, last) = (c[0], c[c.len() - 1]);
    Some((c.len() - 1) as f64 / (2.0 * (last - first)))
}

/// `max x − min x` over `[from, to]` (0 for an empty window).
pub fn peak_to_peak(time: &[f64], x: &[f64], from: f64, to: f64) -> f64 {
    let w = window(time, from, to);
    let xs = &x[w.start.min(x.len())..w.end.min(x.len())];
    let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    if xs.is_empty() {
        0.0
    } else {
        max - min
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_a_damped_sine_and_a_decay() {
        let time: Vec<f64> = (0..=2000).map(|i| i as f64 * 1e-3).collect();
        let sine: Vec<f64> = time
            .iter()
            .map(|t| 0.3 + (2.0 * std::f64::consts::PI * 34.0 * t).sin())
            .collect();
        let f = crossing_frequency(&time, &sine, 1.5, 2.0).unwrap();
        assert!((f - 34.0).abs() < 0.2, "{f}");
        assert!((peak_to_peak(&time, &sine, 1.5, 2.0) - 2.0).abs() < 1e-2);
        // e = e0·exp(−t/τ): leaves the 2 % band at τ·ln 50.
        let decay: Vec<f64> = time.iter().map(|t| 2e-3 * (-t / 0.1_f64).exp()).collect();
        let ts = settling_time(&time, &decay, 0.02).unwrap();
        assert!((ts - 0.1 * 50f64.ln()).abs() < 1e-4, "{ts}");
        assert_eq!(settling_time(&time, &sine, 0.02), None);
        assert_eq!(peak_abs(&[1.0, -3.0, 2.0]), 3.0);
        assert_eq!(window(&time, 0.5, 0.5), 500..501);
        assert_eq!(value_at(&time, &decay, 0.0), Some(2e-3));
    }
}
