use nalgebra::{SMatrix, SVector};
use ode::{Rosenbrock, System, Tolerances};
use std::time::Instant;

struct Linear<const N: usize> { a: SMatrix<f64, N, N>, b: SVector<f64, N>, u: f64, analytic: bool }
impl<const N: usize> System<N> for Linear<N> {
    fn rhs(&mut self, _t: f64, x: &SVector<f64, N>) -> SVector<f64, N> { self.a * x + self.b * self.u }
    fn jacobian(&mut self, _t: f64, _x: &SVector<f64, N>, j: &mut SMatrix<f64, N, N>) -> bool { if self.analytic { *j = self.a; } self.analytic }
    fn autonomous(&self) -> bool { true }
}
fn plant_like_8() -> (SMatrix<f64, 8, 8>, SVector<f64, 8>) {
    let tau = 2.0 * std::f64::consts::PI;
    let mut d = SMatrix::<f64, 8, 8>::zeros();
    d[(0, 0)] = -1e5; d[(1, 1)] = -2e4;
    let (w1, w2) = (tau * 100.0, tau * 220.0);
    d[(2, 2)] = -5.0; d[(3, 3)] = -5.0; d[(2, 3)] = w1; d[(3, 2)] = -w1;
    d[(4, 4)] = -8.0; d[(5, 5)] = -8.0; d[(4, 5)] = w2; d[(5, 4)] = -w2;
    d[(6, 6)] = -30.0; d[(7, 7)] = -2.0;
    let v = SVector::<f64, 8>::from_fn(|i, _| (i + 1) as f64);
    let t = SMatrix::<f64, 8, 8>::identity() - v * v.transpose() * (2.0 / v.dot(&v));
    let b = SVector::<f64, 8>::from_fn(|i, _| 1e3 * ((i as f64) - 3.5));
    (t * d * t, b)
}
fn main() {
    let (a, b) = plant_like_8();
    for analytic in [true, false] {
    for rep in 0..100 {
        let mut sys = Linear { a, b, u: 1.0, analytic };
        let mut s = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-9));
        let (mut t, mut x) = (0.0, SVector::<f64, 8>::zeros());
        let st = Instant::now();
        s.advance(&mut sys, &mut t, &mut x, 1.0).unwrap();
        let el = st.elapsed().as_secs_f64();
        let stt = s.stats();
        if rep < 2 { println!("{:?} {:.1} ns/attempt {:.1} ns/rhs-eval", stt, el * 1e9 / (stt.steps + stt.rejected) as f64, el*1e9/stt.rhs_evals as f64); }
    }
    }
}
