//! Coefficients of the 6-stage, stiffly accurate Rosenbrock methods of order 4(3).
//!
//! All are given in the transformed form of Hairer & Wanner, *Solving Ordinary Differential
//! Equations II*, 2nd ed., section IV.7 ("Implementation of Rosenbrock-type methods"), with
//! variables `u_i = Σ_j γ_ij k_j`:
//!
//! ```text
//! (I/(hγ) − J) u_i = f(t + c_i h, x + Σ_{j<i} a_ij u_j) + Σ_{j<i} (C_ij / h) u_j + h d_i ∂f/∂t
//! ```
//!
//! For these methods the argument of stage 6 is `x + Σ_{j≤4} a_5j u_j + u_5` (the embedded
//! order-3 solution) and the order-4 solution is that argument plus `u_6`; hence `u_6` itself
//! is the local error estimate, and `c_5 = c_6 = 1`, `d_5 = d_6 = 0`.
//! The unit tests below rebuild `α`, `Γ` and `b` from these numbers and check the order
//! conditions of HW II Table IV.7.1 and L-stability, so a mistyped digit cannot go unnoticed.

/// A 6-stage Rodas-type tableau in the transformed form (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tableau {
    /// Diagonal coefficient γ.
    pub gamma: f64,
    /// `a[i][j]`: stage-argument coefficients, row `i` = stage `i+1` (row 0 unused).
    /// Row 5 is `[a51, a52, a53, a54, 1]` by the stiffly accurate structure.
    pub a: [[f64; 5]; 6],
    /// `cc[i][j]`: the `C_ij` coupling coefficients (strictly lower).
    pub cc: [[f64; 5]; 6],
    /// Stage times `c_i` (fractions of the step).
    pub c: [f64; 6],
    /// `d_i = γ_i = Σ_j γ_ij`, multiplying `h ∂f/∂t`.
    pub d: [f64; 6],
}

const fn build(
    gamma: f64,
    a: [[f64; 4]; 5],
    cc: [[f64; 5]; 6],
    c: [f64; 4],
    d: [f64; 4],
) -> Tableau {
    Tableau {
        gamma,
        a: [
            [0.0; 5],
            [a[1][0], 0.0, 0.0, 0.0, 0.0],
            [a[2][0], a[2][1], 0.0, 0.0, 0.0],
            [a[3][0], a[3][1], a[3][2], 0.0, 0.0],
            [a[4][0], a[4][1], a[4][2], a[4][3], 0.0],
            [a[4][0], a[4][1], a[4][2], a[4][3], 1.0],
        ],
        cc,
        c: [c[0], c[1], c[2], c[3], 1.0, 1.0],
        d: [d[0], d[1], d[2], d[3], 0.0, 0.0],
    }
}

/// RODAS4 of Hairer & Wanner (HW II, section VI.4, "RODAS"; coefficients of the
/// Fortran code `rodas.f`, METH = 1). L-stable, stiffly accurate, order 4(3).
pub(crate) const RODAS4: Tableau = build(
    0.25,
    [
        [0.0; 4],
        [1.544, 0.0, 0.0, 0.0],
        [0.946_678_528_081_582_6, 0.255_701_169_898_328_4, 0.0, 0.0],
        [
            3.314_825_187_068_521,
            2.896_124_015_972_201,
            0.998_641_913_997_781_7,
            0.0,
        ],
        [
            1.221_224_509_226_641,
            6.019_134_481_288_629,
            12.537_083_329_320_87,
            -0.687_886_036_105_895,
        ],
    ],
    [
        [0.0; 5],
        [-5.668_8, 0.0, 0.0, 0.0, 0.0],
        [
            -2.430_093_356_833_875,
            -0.206_359_915_709_191_5,
            0.0,
            0.0,
            0.0,
        ],
        [
            -0.107_352_905_815_137_5,
            -9.594_562_251_023_355,
            -20.470_286_148_096_16,
            0.0,
            0.0,
        ],
        [
            7.496_443_313_967_647,
            -10.246_804_314_643_52,
            -33.999_903_528_199_05,
            11.708_908_932_061_6,
            0.0,
        ],
        [
            8.083_246_795_921_522,
            -7.981_132_988_064_893,
            -31.521_594_328_743_71,
            16.319_305_431_231_36,
            -6.058_818_238_834_054,
        ],
    ],
    [0.0, 0.386, 0.21, 0.63],
    [0.25, -0.1043, 0.1035, -0.036_200_000_000_000_23],
);

/// Rodas4P ("RODASP") of Steinebach (1995), *Order reduction of ROW methods for DAEs and method
/// of lines applications*, Preprint 1741, TH Darmstadt. Same structure as RODAS4 but order 4
/// also on the Prothero–Robinson model problem `y' = λ(y − g(t)) + g'(t)` for `|hλ| → ∞`,
/// i.e. no order reduction for fast modes driven by slowly varying forcing.
pub(crate) const RODAS4P: Tableau = build(
    0.25,
    [
        [0.0; 4],
        [3.0, 0.0, 0.0, 0.0],
        [1.831_036_793_486_759, 0.495_518_396_743_379_5, 0.0, 0.0],
        [
            2.304_376_582_692_669,
            -0.052_492_752_457_430_01,
            -1.176_798_761_832_782,
            0.0,
        ],
        [
            -7.170_454_962_423_024,
            -4.741_636_671_481_785,
            -16.310_026_313_309_71,
            -1.062_004_044_111_401,
        ],
    ],
    [
        [0.0; 5],
        [-12.0, 0.0, 0.0, 0.0, 0.0],
        [
            -8.791_795_173_947_035,
            -2.207_865_586_973_518,
            0.0,
            0.0,
            0.0,
        ],
        [
            10.817_930_568_571_53,
            6.780_270_611_428_266,
            19.534_859_446_424_1,
            0.0,
            0.0,
        ],
        [
            34.190_950_067_496_76,
            15.496_711_537_259_63,
            54.747_608_759_641_3,
            14.160_053_921_485_34,
            0.0,
        ],
        [
            34.626_058_309_305_32,
            15.300_849_761_144_73,
            56.999_555_786_626_67,
            18.408_070_097_930_95,
            -5.714_285_714_285_717,
        ],
    ],
    [0.0, 0.75, 0.21, 0.63],
    [0.25, -0.5, -0.023_504, -0.0362],
);

/// Rodas4P2 of Steinebach (2020), *Improvement of Rosenbrock-Wanner method RODASP*, in:
/// Progress in Differential-Algebraic Equations II, Springer. Rodas4P with the embedded
/// method also free of order reduction on the Prothero–Robinson problem.
pub(crate) const RODAS4P2: Tableau = build(
    0.25,
    [
        [0.0; 4],
        [3.0, 0.0, 0.0, 0.0],
        [0.906_377_755_268_814, -0.189_707_390_391_685, 0.0, 0.0],
        [
            3.758_617_027_739_064,
            1.161_741_776_019_525,
            -0.849_258_085_312_803,
            0.0,
        ],
        [
            7.089_566_927_282_776,
            4.573_591_406_461_604,
            -8.423_496_976_860_259,
            -0.959_280_113_459_775,
        ],
    ],
    [
        [0.0; 5],
        [-12.0, 0.0, 0.0, 0.0, 0.0],
        [-6.354_581_592_719_008, 0.338_972_550_544_623, 0.0, 0.0, 0.0],
        [
            -8.575_016_317_114_033,
            -7.606_483_992_117_508,
            12.224_997_650_124_82,
            0.0,
            0.0,
        ],
        [
            -5.888_975_457_523_102,
            -8.157_396_617_841_82,
            24.805_546_872_612_922,
            12.790_401_512_796_98,
            0.0,
        ],
        [
            -4.408_651_676_063_871,
            -6.692_003_137_674_639,
            24.625_568_527_593_117,
            16.627_521_966_636_085,
            -5.714_285_714_285_718,
        ],
    ],
    [0.0, 0.75, 0.321_448_134_013_046, 0.519_745_732_277_726],
    [0.25, -0.5, -0.189_532_918_363_016, 0.085_612_108_792_769],
);

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, SVector};

    type M6 = SMatrix<f64, 6, 6>;
    type V6 = SVector<f64, 6>;

    /// Rebuilds `(α, B = α + Γ, b, b̂)` of the untransformed method (HW II eq. (7.4)) from
    /// the transformed coefficients: `Γ⁻¹ = diag(1/γ) − C`, `α = a·Γ`, `bᵀ = mᵀ·Γ`.
    fn untransform(tab: &Tableau) -> (M6, M6, V6, V6) {
        let mut ginv = M6::identity() / tab.gamma;
        let mut a = M6::zeros();
        for i in 0..6 {
            for j in 0..i {
                ginv[(i, j)] = -tab.cc[i][j];
                a[(i, j)] = tab.a[i][j];
            }
        }
        let Some(g) = ginv.try_inverse() else {
            unreachable!("Γ⁻¹ is triangular with non-zero diagonal")
        };
        let alpha = a * g;
        let m = V6::new(tab.a[5][0], tab.a[5][1], tab.a[5][2], tab.a[5][3], 1.0, 1.0);
        let mhat = V6::new(tab.a[5][0], tab.a[5][1], tab.a[5][2], tab.a[5][3], 1.0, 0.0);
        let b = g.transpose() * m;
        let bhat = g.transpose() * mhat;
        (alpha, alpha + g, b, bhat)
    }

    /// Residuals of the 8 order conditions up to order 4 (HW II Table IV.7.1, written with
    /// `B = α + Γ` including the diagonal, which turns the right-hand sides into `1/γ(t)`).
    fn order_residuals(alpha: &M6, bb: &M6, b: &V6) -> [f64; 8] {
        let one = V6::repeat(1.0);
        let c = alpha * one;
        let c2 = c.component_mul(&c);
        let b1 = bb * one;
        [
            b.dot(&one) - 1.0,
            b.dot(&b1) - 0.5,
            b.dot(&c2) - 1.0 / 3.0,
            b.dot(&(bb * b1)) - 1.0 / 6.0,
            b.dot(&c2.component_mul(&c)) - 0.25,
            b.dot(&c.component_mul(&(alpha * b1))) - 0.125,
            b.dot(&(bb * c2)) - 1.0 / 12.0,
            b.dot(&(bb * bb * b1)) - 1.0 / 24.0,
        ]
    }

    fn check(tab: &Tableau, name: &str) {
        let (alpha, bb, b, bhat) = untransform(tab);
        let r = order_residuals(&alpha, &bb, &b);
        for (k, v) in r.iter().enumerate() {
            assert!(
                v.abs() < 1e-12,
                "{name}: order-4 condition {} residual {v:e}",
                k + 1
            );
        }
        let rh = order_residuals(&alpha, &bb, &bhat);
        for (k, v) in rh.iter().take(4).enumerate() {
            assert!(
                v.abs() < 1e-12,
                "{name}: embedded condition {} residual {v:e}",
                k + 1
            );
        }
        // The embedded method must really be only order 3, else the estimate is useless.
        assert!(
            rh[4..].iter().any(|v| v.abs() > 1e-4),
            "{name}: embedded is order 4?"
        );
        // Tabulated stage times and d_i must be the row sums of α and Γ.
        let g = bb - alpha;
        for i in 0..6 {
            let ci: f64 = (0..6).map(|j| alpha[(i, j)]).sum();
            let di: f64 = (0..6).map(|j| g[(i, j)]).sum();
            assert!(
                (ci - tab.c[i]).abs() < 1e-12,
                "{name}: c_{} = {ci} vs {}",
                i + 1,
                tab.c[i]
            );
            assert!(
                (di - tab.d[i]).abs() < 1e-12,
                "{name}: d_{} = {di} vs {}",
                i + 1,
                tab.d[i]
            );
        }
        // Stability function R(z) = 1 + z bᵀ (I − zB)⁻¹ 1 (HW II eq. IV.7.14).
        let r_of = |z: nalgebra::Complex<f64>| {
            let m =
                M6::identity().map(nalgebra::Complex::from) - bb.map(nalgebra::Complex::from) * z;
            let Some(inv) = m.try_inverse() else {
                unreachable!("I − zB is triangular with diagonal 1 − zγ ≠ 0 here")
            };
            let s: nalgebra::Complex<f64> = (0..6)
                .map(|i| (0..6).map(|j| inv[(i, j)]).sum::<nalgebra::Complex<f64>>() * b[i])
                .sum();
            nalgebra::Complex::new(1.0, 0.0) + z * s
        };
        // L-stable: R(−∞) = 0 (stiffly accurate methods give R(∞) = 0 exactly).
        let r_inf = r_of(nalgebra::Complex::new(-1e12, 0.0)).norm();
        assert!(r_inf < 1e-9, "{name}: |R(-1e12)| = {r_inf:e}");
        // A-stable: |R(iy)| ≤ 1 on the imaginary axis (poles are at 1/γ > 0).
        for k in 0..2000 {
            let y = 10f64.powf(-3.0 + 9.0 * k as f64 / 2000.0);
            let v = r_of(nalgebra::Complex::new(0.0, y)).norm();
            assert!(v <= 1.0 + 1e-12, "{name}: |R({y}i)| = {v}");
        }
    }

    #[test]
    fn rodas4_satisfies_order_conditions_and_is_l_stable() {
        check(&RODAS4, "RODAS4");
    }

    #[test]
    fn rodas4p_satisfies_order_conditions_and_is_l_stable() {
        check(&RODAS4P, "Rodas4P");
    }

    #[test]
    fn rodas4p2_satisfies_order_conditions_and_is_l_stable() {
        check(&RODAS4P2, "Rodas4P2");
    }

    #[test]
    fn a_corrupted_coefficient_is_detected() {
        let mut bad = RODAS4P;
        bad.cc[4][2] += 1e-6;
        let (alpha, bb, b, _) = untransform(&bad);
        let r = order_residuals(&alpha, &bb, &b);
        assert!(r.iter().any(|v| v.abs() > 1e-9), "{r:?}");
    }
}
