//! The cylinder chambers' compliance (`plant.md` "Equations of motion", "Entrained air and
//! cavitation"): the oil volume of each chamber over its effective bulk modulus, with the
//! undissolved air that keeps the pressure above zero.
//!
//! # Effective bulk modulus
//!
//! With `a = α·p_atm` (air fraction α at atmospheric pressure, compressed isothermally) and
//! `p̃ = max(p, p_floor)`:
//!
//! ```text
//! beta_eff(p) = beta·(1 + a/p̃) / (1 + a·beta/p̃²)
//! ```
//!
//! α = 0 gives `beta` exactly (the paper's constant bulk modulus). As p → 0, beta_eff → p,
//! so a draining chamber approaches zero pressure exponentially and never crosses it.
//! With `u = 1/p̃`, `N = 1 + a·u`, `D = 1 + a·beta·u²`:
//! `d beta_eff/dp = beta·a·u²·(2·beta·u·N − D)/D²` for p > p_floor, 0 below.

/// Atmospheric pressure at which `air_fraction` is measured, Pa.
pub const P_ATM: f64 = 1.01325e5;

/// Guard of the air law's pressure, Pa (`plant.md`: only a guard; the law keeps p > 0).
pub const P_FLOOR: f64 = 1.0;

/// The effective bulk modulus of oil with entrained air: `beta`, Pa, and `a = α·p_atm`, Pa.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirLaw {
    beta: f64,
    a: f64,
}

impl AirLaw {
    /// Oil of bulk modulus `beta` (Pa) carrying the air volume fraction `air_fraction` at p_atm.
    pub fn new(beta: f64, air_fraction: f64) -> Self {
        AirLaw {
            beta,
            a: air_fraction * P_ATM,
        }
    }

    /// `beta_eff(p)`, Pa; exactly `beta` without air.
    #[inline]
    pub fn beta_eff(&self, p: f64) -> f64 {
        if self.a == 0.0 {
            return self.beta;
        }
        let u = 1.0 / p.max(P_FLOOR);
        self.beta * (1.0 + self.a * u) / (1.0 + self.a * self.beta * u * u)
    }

    /// `(beta_eff(p), d beta_eff/dp)`; the slope is 0 without air and below `P_FLOOR`.
    #[inline]
    pub fn beta_eff_slope(&self, p: f64) -> (f64, f64) {
        if self.a == 0.0 {
            return (self.beta, 0.0);
        }
        let u = 1.0 / p.max(P_FLOOR);
        let n = 1.0 + self.a * u;
        let d = 1.0 + self.a * self.beta * u * u;
        let value = self.beta * n / d;
        let slope = if p > P_FLOOR {
            self.beta * self.a * u * u * (2.0 * self.beta * u * n - d) / (d * d)
        } else {
            0.0
        };
        (value, slope)
    }
}

/// The oil volumes of the two chambers (m³), floored at a tenth of their dead volumes
/// (`plant.md`: `max(V_01 + A_1·x_p, V_01/10)`, `max(V_02 + A_2·(stroke − x_p), V_02/10)`),
/// and whether each depends on x_p there (not floored).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Volumes {
    /// Chamber 1 (piston side) volume, m³.
    pub v_1: f64,
    /// Chamber 2 (rod side) volume, m³.
    pub v_2: f64,
    /// `dV_1/dx_p` is `A_1` (true) or 0 (floored).
    pub v_1_moves: bool,
    /// `dV_2/dx_p` is `−A_2` (true) or 0 (floored).
    pub v_2_moves: bool,
}

impl Volumes {
    /// The chamber volumes at piston displacement `x_p`.
    #[inline]
    pub fn at(a_1: f64, a_2: f64, v_01: f64, v_02: f64, stroke: f64, x_p: f64) -> Self {
        let (free_1, free_2) = (a_1 * x_p + v_01, a_2 * (stroke - x_p) + v_02);
        let (floor_1, floor_2) = (0.1 * v_01, 0.1 * v_02);
        Volumes {
            v_1: free_1.max(floor_1),
            v_2: free_2.max(floor_2),
            v_1_moves: free_1 > floor_1,
            v_2_moves: free_2 > floor_2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_air_the_modulus_is_beta_to_the_bit() {
        let law = AirLaw::new(1.4e9, 0.0);
        for p in [-300e5, -1.0, 0.0, 0.5, 1e5, 250e5] {
            assert_eq!(law.beta_eff(p).to_bits(), 1.4e9_f64.to_bits());
            assert_eq!(law.beta_eff_slope(p), (1.4e9, 0.0));
        }
    }

    #[test]
    fn with_air_the_modulus_tends_to_the_pressure_at_zero_and_to_beta_at_high_pressure() {
        let law = AirLaw::new(1.4e9, 1e-4);
        // Far below a = α·p_atm the gas dominates: beta_eff = p·(1 + p/a + O(p²/(a·beta))).
        let wet = AirLaw::new(1.4e9, 1e-2);
        let a = 1e-2 * P_ATM;
        for p in [1.0, 3.0, 10.0] {
            let b = wet.beta_eff(p);
            assert!((b / p - 1.0 - p / a).abs() < 1e-6, "p {p}: {b}");
        }
        // At supply pressure the air is nearly dissolved away in its effect: within 1 %.
        let b = law.beta_eff(110e5);
        assert!((b / 1.4e9 - 1.0).abs() < 0.01 && b < 1.4e9, "{b}");
        // Monotone increasing over the working range, bounded by beta.
        let mut last = 0.0;
        for k in 1..=400 {
            let b = law.beta_eff(k as f64 * 0.5e5);
            assert!(b > last && b < 1.4e9);
            last = b;
        }
        // Below the floor the guard holds the value.
        assert_eq!(law.beta_eff(-5.0), law.beta_eff(P_FLOOR));
    }

    #[test]
    fn the_slope_matches_a_central_difference() {
        for alpha in [1e-4, 1e-2] {
            let law = AirLaw::new(1.4e9, alpha);
            for p in [30.0, 2e3, 0.3e5, 1e5, 5e5, 40e5, 200e5] {
                let h = 1e-5 * p;
                let fd = (law.beta_eff(p + h) - law.beta_eff(p - h)) / (2.0 * h);
                let (value, slope) = law.beta_eff_slope(p);
                assert_eq!(value, law.beta_eff(p));
                assert!(
                    (slope - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                    "alpha {alpha}, p {p}: {slope} vs {fd}"
                );
            }
        }
    }
}
