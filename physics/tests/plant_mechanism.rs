//! Mechanism (plant.md "The one-dof mechanism"): analytic derivatives against finite
//! differences, the reference table, closure of the linkage, G from the potential energy.

use servo_physics::mechanism::beam::Beam;
use servo_physics::{BeamParams, PlantParams};

const XS: [f64; 9] = [-0.02, 0.0, 0.03, 0.1, 0.15, 0.2, 0.27, 0.3, 0.32];

fn mech() -> (PlantParams, Beam) {
    let p = PlantParams::default();
    (p, Beam::new(&p.beam, p.actuator.stroke))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn k_1_from_the_data_sheet() {
    let p = PlantParams::default();
    // Q_N = 38 l/min, i_N = 15 mA, dp_N = 35 bar.
    let expect = (38.0 / 60_000.0) / (0.015 * 35e5_f64.sqrt());
    assert!(close(p.k_1(), expect, 1e-18));
    assert!(close(p.k_1(), 2.25687e-5, 0.000005e-5), "K_1 = {}", p.k_1());
}

#[test]
fn eyes_as_in_the_spec() {
    let (_, m) = mech();
    let [b_x, b_y] = m.base_eye();
    let [c_x, c_y] = m.rod_eye();
    assert!(close(b_x, 1.04, 1e-15) && close(b_y, -0.08 - 0.70, 1e-15));
    assert!(close(c_x, 1.04, 1e-15) && close(c_y, -0.08, 1e-15));
}

#[test]
fn linkage_closes_and_theta_is_the_cylinder_axis() {
    let (p, m) = mech();
    let [b_x, b_y] = m.base_eye();
    for x in XS {
        let k = m.kinematics(x);
        let (sn, cs) = k.phi.sin_cos();
        let (cx, cy) = (cs * 1.04 - sn * (-0.08), sn * 1.04 + cs * (-0.08));
        let len = (cx - b_x).hypot(cy - b_y);
        assert!(close(len, p.beam.L_0 + x, 1e-13), "x={x}: |C-B| = {len}");
        let theta = (cy - b_y).atan2(cx - b_x);
        assert!(close(k.theta, theta, 1e-13), "x={x}");
    }
}

#[test]
fn first_derivatives_match_central_differences() {
    let (_, m) = mech();
    let h = 1e-5;
    for x in XS {
        let k = m.kinematics(x);
        let (a, b) = (m.kinematics(x - h), m.kinematics(x + h));
        let fd_phi = (b.phi - a.phi) / (2.0 * h);
        let fd_theta = (b.theta - a.theta) / (2.0 * h);
        let fd_dphi = (b.dphi - a.dphi) / (2.0 * h);
        let fd_dtheta = (b.dtheta - a.dtheta) / (2.0 * h);
        assert!(
            close(k.dphi, fd_phi, 1e-8),
            "phi' at {x}: {} vs {fd_phi}",
            k.dphi
        );
        assert!(
            close(k.dtheta, fd_theta, 1e-8),
            "theta' at {x}: {} vs {fd_theta}",
            k.dtheta
        );
        assert!(
            close(k.ddphi, fd_dphi, 1e-7),
            "phi'' at {x}: {} vs {fd_dphi}",
            k.ddphi
        );
        assert!(
            close(k.ddtheta, fd_dtheta, 1e-7),
            "theta'' at {x}: {} vs {fd_dtheta}",
            k.ddtheta
        );
    }
}

#[test]
fn second_derivatives_match_second_differences_of_the_angles() {
    let (_, m) = mech();
    let h = 1e-4;
    for x in XS {
        let k = m.kinematics(x);
        let (a, c, b) = (m.kinematics(x - h), m.kinematics(x), m.kinematics(x + h));
        let dd_phi = (b.phi - 2.0 * c.phi + a.phi) / (h * h);
        let dd_theta = (b.theta - 2.0 * c.theta + a.theta) / (h * h);
        assert!(
            close(k.ddphi, dd_phi, 1e-5),
            "phi'' at {x}: {} vs {dd_phi}",
            k.ddphi
        );
        assert!(
            close(k.ddtheta, dd_theta, 1e-5),
            "theta'' at {x}: {} vs {dd_theta}",
            k.ddtheta
        );
    }
}

#[test]
fn v_is_half_the_mass_derivative_and_g_the_potential_gradient() {
    let (p, m) = mech();
    let h = 1e-5;
    let potential = |x: f64| {
        let k = m.kinematics(x);
        p.beam.g
            * ((p.beam.beam_moment + p.beam.m_load * p.beam.r_3) * k.phi.sin()
                + p.beam.cyl_moment * k.theta.sin())
    };
    for x in XS {
        let d = m.dynamics(x);
        let fd_m = (m.dynamics(x + h).m - m.dynamics(x - h).m) / (2.0 * h);
        assert!(
            close(d.v_coeff, 0.5 * fd_m, 1e-6 * d.m),
            "V at {x}: {} vs {}",
            d.v_coeff,
            0.5 * fd_m
        );
        let fd_u = (potential(x + h) - potential(x - h)) / (2.0 * h);
        assert!(
            close(d.g, fd_u, 1e-6 * d.g.abs()),
            "G at {x}: {} vs {fd_u}",
            d.g
        );
        let k = d.kin;
        let j_a = p.beam.J_beam + p.beam.m_load * p.beam.r_3 * p.beam.r_3;
        let m_expect = j_a * k.dphi * k.dphi + p.beam.J_cyl * k.dtheta * k.dtheta + p.beam.m_p;
        assert!(close(d.m, m_expect, 1e-12 * m_expect));
        let lean = m.mass_terms(x);
        assert!(close(lean.m, d.m, 1e-12 * d.m));
        assert!(close(lean.v_coeff, d.v_coeff, 1e-12 * d.m));
        assert!(close(lean.g, d.g, 1e-12 * d.g.abs()));
        assert!(close(lean.dphi, k.dphi, 1e-15));
    }
}

#[test]
fn g_with_a_cylinder_moment() {
    let p = PlantParams {
        beam: BeamParams {
            cyl_moment: 7.5,
            ..Default::default()
        },
        ..Default::default()
    };
    let m = Beam::new(&p.beam, p.actuator.stroke);
    let h = 1e-5;
    let potential = |x: f64| {
        let k = m.kinematics(x);
        p.beam.g
            * ((p.beam.beam_moment + p.beam.m_load * p.beam.r_3) * k.phi.sin()
                + p.beam.cyl_moment * k.theta.sin())
    };
    for x in [0.0, 0.1, 0.3] {
        let fd_u = (potential(x + h) - potential(x - h)) / (2.0 * h);
        assert!(close(m.dynamics(x).g, fd_u, 1e-6 * fd_u.abs()), "x = {x}");
    }
}

/// plant.md's reference table, to its printed digits (half a unit of the last digit, plus
/// 1e-9 for the rounding boundary). The V/v_p² column is the exception, see below.
#[test]
fn reference_table_of_the_spec() {
    let (_, m) = mech();
    // x_p, φ (deg), φ', θ (deg), θ', M, G, V/v_p²
    let table: [[f64; 8]; 4] = [
        [
            0.00, -8.3663, 0.993138, 92.3662, -0.491644, 190.7163, 1053.6390, -182.5989,
        ],
        [
            0.10, -2.7619, 0.967218, 90.4463, -0.205462, 169.7111, 1035.9732, -52.4342,
        ],
        [
            0.15, 0.0000, 0.961538, 90.0000, -0.109890, 165.9696, 1031.0876, -24.6070,
        ],
        [
            0.30, 8.2467, 0.960928, 89.9514, 0.080133, 165.4203, 1019.7775, 14.2399,
        ],
    ];
    for row in table {
        let d = m.dynamics(row[0]);
        let got = [
            d.kin.phi.to_degrees(),
            d.kin.dphi,
            d.kin.theta.to_degrees(),
            d.kin.dtheta,
            d.m,
            d.g,
        ];
        let half_ulp = [0.5e-4, 0.5e-6, 0.5e-4, 0.5e-6, 0.5e-4, 0.5e-4];
        for j in 0..6 {
            assert!(
                close(got[j], row[j + 1], half_ulp[j] + 1e-9),
                "x_p = {}: column {} is {} (table {})",
                row[0],
                j + 1,
                got[j],
                row[j + 1]
            );
        }
        // The table's V column differs from a 40-digit evaluation (below) by up to 2.6e-4
        // kg/m at x_p = 0: it is matched to 3e-4 only.
        assert!(
            close(d.v_coeff, row[7], 3e-4),
            "x_p = {}: V/v² = {}",
            row[0],
            d.v_coeff
        );
    }
}

/// Values computed independently with mpmath at 40 digits (law of cosines, atan2 and
/// numerical differentiation of φ(x_p), θ(x_p), M(x_p) from plant.md's definitions):
/// x_p, φ'', θ'', V/v_p² (= ½M').
#[test]
fn high_precision_reference() {
    let (_, m) = mech();
    let rows: [[f64; 4]; 4] = [
        [0.00, -0.3987360439, 3.790892138, -182.5986499],
        [0.10, -0.1514779966, 2.152397352, -52.43421531],
        [0.15, -0.0792476754, 1.696654993, -24.60701177],
        [0.30, 0.05764931853, 0.946762877, 14.23984837],
    ];
    for r in rows {
        let d = m.dynamics(r[0]);
        assert!(
            close(d.kin.ddphi, r[1], 1e-9),
            "phi'' at {}: {}",
            r[0],
            d.kin.ddphi
        );
        assert!(
            close(d.kin.ddtheta, r[2], 1e-8),
            "theta'' at {}: {}",
            r[0],
            d.kin.ddtheta
        );
        assert!(close(d.v_coeff, r[3], 1e-6), "V at {}: {}", r[0], d.v_coeff);
    }
}

#[test]
fn finite_far_outside_the_assemblable_range() {
    let (_, m) = mech();
    for x in [
        -1e300,
        -1e6,
        -10.0,
        -0.55,
        -0.3,
        1.6,
        2.0,
        1e3,
        1e12,
        f64::MAX,
    ] {
        let d = m.dynamics(x);
        let v = [
            d.kin.phi,
            d.kin.dphi,
            d.kin.ddphi,
            d.kin.theta,
            d.kin.dtheta,
            d.kin.ddtheta,
            d.m,
            d.v_coeff,
            d.g,
        ];
        assert!(v.iter().all(|a| a.is_finite()), "x = {x}: {d:?}");
        assert!(d.m > 0.0);
    }
}
