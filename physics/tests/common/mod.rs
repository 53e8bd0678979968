//! Helpers shared by the physics tests: independent reference computations.

/// Root of a function increasing on `[a, b]` by plain bisection (300 halvings: to
/// round-off from any finite bracket), independent of the crate's solvers.
pub fn bisect(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..300 {
        let m = 0.5 * (a + b);
        if f(m) < 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}
