//! The plant's condensed solve of `I/(hγ) − J` ([`hydraulic_servo::condensed`]) against the
//! dense 8×8 LU, on the plant's own Jacobians over states that visit both current signs,
//! valve null, saturation, the end stops, and over step sizes from 1 ns to 1 s.

// The helpers outside #[test] functions build the test matrices: failing loudly is right.
#![allow(clippy::expect_used)]

use hydraulic_servo::condensed::PlantLu;
use nalgebra::{SMatrix, SVector};
use ode::{DenseLu, LinearSolver};
use servo_physics::plant::{Plant, PortPressures, State, N_STATES, P_C11};
use servo_physics::PlantParams;

type M8 = SMatrix<f64, N_STATES, N_STATES>;

fn states(plant: &Plant) -> Vec<(State, f64)> {
    let eq = plant.equilibrium(0.1).expect("equilibrium");
    let s = |p_1: f64, p_2: f64, q_11: f64, q_12: f64, v_p: f64, x_p: f64| {
        State::from([p_1, p_2, 100e5, 2e5, q_11, q_12, v_p, x_p])
    };
    vec![
        (eq.state, eq.i_hold),
        (s(60e5, 30e5, 2.5e-4, 1.0e-4, 0.3, 0.15), 4e-3),
        (s(30e5, 70e5, 1.0e-4, 2.5e-4, -0.4, 0.2), -4e-3),
        (s(80e5, 20e5, 5e-4, 2e-4, 0.5, 0.1), 20e-3),
        (s(50e5, 50.001e5, 1e-7, 1e-7, 0.0, 0.05), 0.0),
        (s(10e5, 90e5, 1e-5, 1e-5, -0.02, -1e-3), -2e-3),
        (s(90e5, 10e5, 1e-5, 1e-5, 0.02, 0.3 + 1e-3), 2e-3),
    ]
}

fn iteration_matrix(plant: &Plant, x: &State, i_v: f64, h_gamma: f64) -> M8 {
    let mut ports = PortPressures::default();
    plant.derivatives(x, i_v, &mut ports);
    let mut j = M8::zeros();
    plant.jacobian(x, i_v, &mut ports, &mut j);
    M8::identity() / h_gamma - j
}

/// The residual `|M·z − b|` of each row, relative to the size of that row's terms.
fn relative_residual(m: &M8, z: &SVector<f64, N_STATES>, b: &SVector<f64, N_STATES>) -> f64 {
    (0..N_STATES)
        .map(|r| {
            let terms: f64 =
                (0..N_STATES).map(|c| (m[(r, c)] * z[c]).abs()).sum::<f64>() + b[r].abs();
            ((m * z)[r] - b[r]).abs() / terms.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

#[test]
fn condensed_solves_match_the_dense_lu() {
    let plant = Plant::new(PlantParams::default());
    let (mut worst, mut worst_res): (f64, f64) = (0.0, 0.0);
    let (mut condensed_cases, mut cases) = (0, 0);
    for (x, i_v) in states(&plant) {
        // hγ up to 1 s: beyond a step of 1.05 s (γ = 0.25), the longest a call takes.
        for h_gamma in [1e-9, 1e-6, 2.5e-5, 1e-4, 1e-3, 1e-1, 0.27, 1.0] {
            let m = iteration_matrix(&plant, &x, i_v, h_gamma);
            let condensed = <PlantLu as LinearSolver<N_STATES>>::factor(m).expect("factor");
            if matches!(condensed, PlantLu::Condensed(_)) {
                condensed_cases += 1;
            }
            let dense = DenseLu::factor(m).expect("dense factor");
            // Right sides with the scales of the states' derivatives (Pa/s, m³/s², m/s², m/s).
            let b = SVector::<f64, N_STATES>::from([3e8, -2e8, 5e7, -1e7, 0.3, -0.2, 40.0, 0.5]);
            let (mut z_c, mut z_d) = (b, b);
            condensed.solve_in_place(&mut z_c);
            dense.solve_in_place(&mut z_d);
            // Backward stable: the residual at round-off, like the dense LU's.
            let res = relative_residual(&m, &z_c, &b);
            worst_res = worst_res.max(res);
            assert!(res < 1e-13, "residual {res:e} at i = {i_v}, hγ = {h_gamma}");
            cases += 1;
            for k in 0..N_STATES {
                let d = (z_c[k] - z_d[k]).abs() / z_d[k].abs().max(1e-300);
                worst = worst.max(d);
                assert!(
                    d < 1e-10,
                    "state {k}: {} vs {} at i = {i_v}, hγ = {h_gamma}",
                    z_c[k],
                    z_d[k]
                );
            }
        }
    }
    eprintln!("{condensed_cases} of {cases} condensed; largest relative difference to the dense LU: {worst:.1e}; largest residual {worst_res:.1e}");
    // Everywhere but in the end stops with long steps.
    assert!(
        condensed_cases * 10 >= cases * 8,
        "only {condensed_cases} of {cases} matrices were condensed"
    );
}

#[test]
fn a_matrix_without_the_structure_takes_the_dense_lu() {
    let plant = Plant::new(PlantParams::default());
    let (x, i_v) = states(&plant)[1];
    let mut m = iteration_matrix(&plant, &x, i_v, 1e-4);
    m[(P_C11, 0)] = 1e-3; // a coupling of p_C11 to p_1, as a Jacobian by differences may hold
    let lu = <PlantLu as LinearSolver<N_STATES>>::factor(m).expect("factor");
    assert!(matches!(lu, PlantLu::Dense(_)));
    let b = SVector::<f64, N_STATES>::from([1.0, 2.0, 3.0, 4.0, 5e-9, 6e-9, 7e-3, 8e-3]);
    let mut z = b;
    lu.solve_in_place(&mut z);
    assert!(relative_residual(&m, &z, &b) < 1e-13);
}

#[test]
fn singular_pivots_are_refused() {
    let mut m = M8::identity();
    m[(P_C11, P_C11)] = 0.0;
    assert!(<PlantLu as LinearSolver<N_STATES>>::factor(m).is_none());
    m[(P_C11, P_C11)] = f64::NAN;
    assert!(<PlantLu as LinearSolver<N_STATES>>::factor(m).is_none());
}

/// In an end stop with a long step the elimination of x_p would grow the v_p entry some
/// hundredfold (k_stop/(M/(hγ)) against 1/(hγ)): the dense LU takes over, and its residual
/// is what the dense LU gives.
#[test]
fn element_growth_falls_back_to_the_dense_lu() {
    let plant = Plant::new(PlantParams::default());
    let (x, i_v) = states(&plant)[5]; // in the lower end stop
    let short = iteration_matrix(&plant, &x, i_v, 1e-4);
    assert!(matches!(
        <PlantLu as LinearSolver<N_STATES>>::factor(short),
        Some(PlantLu::Condensed(_))
    ));
    let long = iteration_matrix(&plant, &x, i_v, 0.27);
    assert!(matches!(
        <PlantLu as LinearSolver<N_STATES>>::factor(long),
        Some(PlantLu::Dense(_))
    ));
}
