#[path = "../tests/common/mod.rs"]
mod common;
use nalgebra::{SMatrix, SVector, Vector3};
use ode::{Rosenbrock, System, Settings, Tolerances};

struct An(common::StiffOscillatory, bool);
impl System<3> for An {
    fn rhs(&mut self, t: f64, x: &SVector<f64, 3>) -> SVector<f64, 3> { self.0.rhs(t, x) }
    fn jacobian(&mut self, _t: f64, _x: &SVector<f64, 3>, j: &mut SMatrix<f64, 3, 3>) -> bool { *j = self.0.a; self.1 }
    fn autonomous(&self) -> bool { true }
}
fn main() {
    let exact = common::StiffOscillatory::plant_like();
    let x0 = Vector3::new(1.0, 0.5, -0.3);
    for analytic in [false, true] {
    for predictive in [true, false] {
    for rtol in [1e-6, 1e-9] {
        let mut sys = An(common::StiffOscillatory::plant_like(), analytic);
        let set = Settings { predictive, ..Settings::default() };
        let mut s = Rosenbrock::with_settings(Tolerances::uniform(rtol, rtol*1e-3), set);
        let (mut t, mut x) = (0.0, x0);
        for k in 1..=100 { s.advance(&mut sys, &mut t, &mut x, k as f64 * 1e-3).unwrap(); }
        let ex = exact.exact(&x0, 0.1);
        println!("analytic {analytic} pred {predictive} rtol {rtol:e}: err {:.3e} steps {} rej {}", (x - ex).amax(), s.stats().steps, s.stats().rejected);
    }}}
}
