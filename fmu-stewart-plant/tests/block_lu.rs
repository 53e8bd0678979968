//! The platform's block linear algebra against the dense LU: on the plant's own iteration
//! matrices (analytic Jacobians at states of a run, hγ from 1e-9 to 1 s) the block path is
//! taken and solves like the dense LU; a matrix without the structure falls back to it.
#![allow(clippy::unwrap_used)]

use nalgebra::{SMatrix, SVector, Vector6};
use ode::{DenseLu, LinearSolver};
use servo_physics::platform::jacobian::Jacobian;
use servo_physics::platform::{leg, PlatformPlant, N_STATES, OMEGA, VEL};
use servo_physics::StewartParams;
use stewart_platform::block_lu::PlatformLu;

type M = SMatrix<f64, N_STATES, N_STATES>;

fn matrices() -> Vec<(String, M)> {
    jacobians()
        .into_iter()
        .map(|(name, j, h_gamma)| (name, M::identity() / h_gamma - j))
        .collect()
}

/// Analytic Jacobians at states of a run, with the hγ of each case.
fn jacobians() -> Vec<(String, M, f64)> {
    let plant = PlatformPlant::new(StewartParams::default());
    let eq = plant
        .equilibrium(&[0.02, -0.01, 0.05, 0.03, -0.02, 0.04])
        .unwrap();
    let mut moving = eq.state;
    moving[VEL] = 0.2;
    moving[OMEGA + 1] = 0.3;
    for k in 0..6 {
        moving[leg(k)] += 3e5 * k as f64;
    }
    let mut out = Vec::new();
    for (name, x, i) in [
        ("rest", eq.state, eq.i_hold),
        (
            "moving",
            moving,
            Vector6::from_fn(|k, _| 4e-3 * (k as f64 - 2.5)),
        ),
    ] {
        let mut j = Jacobian::zeros();
        plant.jacobian(&x, &i, &mut eq.ports.clone(), &mut j);
        for h_gamma in [1e-9, 1e-6, 1e-4, 1e-2, 1.0] {
            out.push((format!("{name}, hγ = {h_gamma:e}"), j, h_gamma));
        }
    }
    out
}

fn rhs(seed: u64) -> SVector<f64, N_STATES> {
    SVector::from_fn(|i, _| ((i as u64 * 2654435761 + seed) % 1000) as f64 / 500.0 - 1.0)
}

#[test]
fn the_block_path_solves_like_the_dense_lu() {
    for (name, m) in matrices() {
        let block = PlatformLu::factor(m).unwrap();
        assert!(
            matches!(block, PlatformLu::Block(_)),
            "{name}: the structure was not used"
        );
        let dense = DenseLu::factor(m).unwrap();
        for seed in 0..3 {
            let b = rhs(seed);
            let (mut x, mut y) = (b, b);
            block.solve_in_place(&mut x);
            dense.solve_in_place(&mut y);
            let residual = (m * x - b).amax() / (m.amax() * x.amax() + b.amax());
            assert!(residual < 1e-13, "{name}: relative residual {residual:e}");
            assert!(
                (x - y).amax() <= 1e-9 * y.amax(),
                "{name}: block {x} vs dense {y}"
            );
        }
    }
}

#[test]
fn from_the_jacobian_it_factors_the_same_iteration_matrix() {
    // What the integrator calls: the blocks read −J + 1/(hγ) without forming the matrix.
    for (name, j, h_gamma) in jacobians() {
        let direct = PlatformLu::factor_iteration(&j, h_gamma).unwrap();
        let formed = PlatformLu::factor(ode::iteration_matrix(&j, h_gamma)).unwrap();
        assert!(matches!(direct, PlatformLu::Block(_)), "{name}");
        let b = rhs(3);
        let (mut x, mut y) = (b, b);
        direct.solve_in_place(&mut x);
        formed.solve_in_place(&mut y);
        assert_eq!(x, y, "{name}: the same numbers");
    }
}

#[test]
fn a_matrix_without_the_structure_goes_to_the_dense_lu() {
    let (_, mut m) = matrices().remove(2);
    // Couple leg 1's hose node to leg 2 (as a Jacobian by differences might).
    m[(leg(0) + 2, leg(1) + 3)] = 1e-20;
    let lu = PlatformLu::factor(m).unwrap();
    assert!(matches!(lu, PlatformLu::Dense(_)));
    let b = rhs(7);
    let mut x = b;
    lu.solve_in_place(&mut x);
    assert!((m * x - b).amax() < 1e-12 * (m.amax() * x.amax()));
    // A singular matrix is refused.
    assert!(PlatformLu::factor(M::zeros()).is_none());
}
