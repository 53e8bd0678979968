//! Allocation-free, error-controlled stiff integrator for small fixed-size ODE systems (and,
//! with the same code, for systems whose size is known at run time only).
//!
//! Built for `fmi2DoStep` of the hydraulic-servo plant FMU: an 8-state model with lightly
//! damped oil-column modes (100–220 Hz), fast real poles (1e4–1e5 1/s) near valve null and at
//! the end stops, and non-smooth spots (`max(0, ·)` stops, `tanh` friction).
//!
//! # Method
//!
//! A linearly implicit Rosenbrock method, **Rodas4P** (G. Steinebach, *Order-reduction of
//! ROW-methods for DAEs and method of lines applications*, Preprint 1741, TH Darmstadt, 1995),
//! implemented in the transformed form of Hairer & Wanner, *Solving ODEs II* (HW II), 2nd ed.,
//! section IV.7 "Implementation of Rosenbrock-type methods": 6 stages, order 4 with an
//! embedded order-3 solution, one LU factorisation and 6 RHS evaluations per step. Why:
//!
//! * **L-stable and stiffly accurate** (`|R(z)| ≤ 1` on `Re z ≤ 0`, `R(−∞) = 0`; the result
//!   is the last stage value): the 1e4–1e5 1/s poles are damped at any step size, never
//!   amplified and without the ±1 ringing of A-stable-only schemes (trapezoidal rule), and
//!   quasi-static components land on their slow manifold.
//! * **No order reduction on Prothero–Robinson-type problems** `y' = λ(y − g(t)) + g'(t)`
//!   with `|hλ| ≫ 1`, i.e. fast pressure states tracking a moving valve or load. RODAS4
//!   (HW II section VI.4, code `rodas.f`) has the same structure but loses order there;
//!   Rodas4P was built to avoid that (the test `prothero_robinson_is_tracked_without_order_`
//!   `reduction` shows ~1 step per 1 ms call, where RODAS4 needs > 10× more).
//! * **Order 4** keeps the 100–220 Hz modes accurate with few steps.
//! * Linearly implicit: no Newton iteration, so no convergence failures at the non-smooth
//!   spots, and a fixed, small amount of work per step.
//! * The embedded difference is the last stage increment itself (free error estimate).
//!
//! RODAS4 and Rodas4P2 (Steinebach 2020, improved embedded method) are selectable through
//! [`Settings::method`]. The unit tests of the private tableau module rebuild the
//! untransformed coefficients of all three and check the order-4 conditions (HW II
//! Table IV.7.1), the order-3 conditions of the embedded method, `R(−∞) = 0` and
//! `|R(iy)| ≤ 1`, so a mistyped digit cannot go unnoticed.
//!
//! # Work per step
//!
//! 6 RHS evaluations (the first is the `f(x_new)` of the previous step), 1 LU and 6 triangular
//! solves; plus, once per accepted step, the Jacobian (analytic via [`System::jacobian`], else
//! N forward differences) and, for non-autonomous systems, one evaluation for `∂f/∂t`. After
//! a rejected step the Jacobian, `∂f/∂t` and `f(t, x)` are reused (same point) and only the
//! LU is redone. The Jacobian is *not* carried across accepted steps: a Rosenbrock method
//! needs the Jacobian of the current point for its order (only W-methods relax this, HW II
//! section IV.7), and a stale Jacobian near an end stop is exactly where it would hurt.
//! Nothing but the step-size controller state is carried across [`Rosenbrock::advance`]
//! calls, because the caller may change inputs of the system between calls.
//!
//! # Step-size control
//!
//! Error norm `‖e‖ = sqrt(1/N Σ (e_i / (atol_i + rtol·max(|x_i|, |x_new,i|)))²)` (HW I
//! section II.4) and the predictive controller of Gustafsson as used in `rodas.f` (HW II
//! section IV.8), with a safety factor and bounds on the step ratio. Steps are rejected and
//! shrunk on `‖e‖ > 1`, on non-finite values anywhere in the step (stages, result, or `f` at
//! the new point) and on a singular iteration matrix. The last step of a call is shortened
//! (or stretched by at most 5 %) to land exactly on `t_end`, and the step size the controller
//! wanted is kept for the next call.
//!
//! A call may begin where the caller changed the system's inputs (a communication point of a
//! zero-order-hold input): its first step then starts a transient that the inner steps'
//! history knows nothing about, and is rejected far more often (in the servo plant, 720 of
//! 722 rejected steps were first steps of a call). So the first accepted step of each call
//! leaves its own classic proposal ([`SolverState::h_first`]), and the next call starts with
//! no larger step than that. A call shorter than the step wanted (one step, shortened to
//! land) may raise the proposal but not lower it. In the plant this cut rejected steps from
//! 722 to 45 per simulated second and step attempts by 14 %.
//!
//! No heap allocation happens anywhere (fixed-size `nalgebra` vectors and an in-crate
//! fixed-size LU); a test with a counting global allocator checks this.
//!
//! # Fixed and run-time sizes
//!
//! The algorithm is written once over a `nalgebra` dimension `D` ([`RosenbrockOf`],
//! [`SystemOf`], [`TolerancesOf`], [`FactorOf`]). A fixed-size system implements [`System`]
//! and runs in a [`Rosenbrock`] (`D = Const<N>`: stack vectors, no allocation); a system whose
//! size is known only at run time (the Model Exchange FMUs a master integrates as one ODE)
//! implements `SystemOf<Dyn>` and runs in a [`DynRosenbrock`] (heap vectors, `nalgebra`'s LU).
//! [`RosenbrockOf::step`] takes one accepted step at a time, for a caller that watches event
//! indicators between steps.
//!
//! # Example
//!
//! ```
//! use nalgebra::{SVector, Vector2};
//! use ode::{Rosenbrock, System, Tolerances};
//!
//! /// A stiff linear system: a −1e5 1/s pole coupled to a slow one.
//! struct Stiff;
//! impl System<2> for Stiff {
//!     fn rhs(&mut self, _t: f64, x: &SVector<f64, 2>) -> SVector<f64, 2> {
//!         Vector2::new(-1e5 * (x[0] - x[1]), -x[1])
//!     }
//!     fn autonomous(&self) -> bool {
//!         true
//!     }
//! }
//!
//! let mut solver = Rosenbrock::new(Tolerances::new(1e-6, Vector2::new(1e-9, 1e-9)));
//! let (mut t, mut x) = (0.0, Vector2::new(0.0, 1.0));
//! for k in 1..=1000 {
//!     solver.advance(&mut Stiff, &mut t, &mut x, 1e-3 * k as f64)?;
//! }
//! assert_eq!(t, 1.0);
//! assert!((x[1] - (-1.0f64).exp()).abs() < 1e-5);
//! assert!(solver.stats().steps < 3000);
//! # Ok::<(), ode::StepError>(())
//! ```

use core::fmt;
use core::marker::PhantomData;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OMatrix, OVector, SMatrix, SVector, U1};

mod lu;
mod tableau;

pub use lu::{DenseLu, DynLu};
use tableau::{Tableau, RODAS4, RODAS4P, RODAS4P2};

/// The ODE system `dx/dt = f(t, x)`.
pub trait System<const N: usize> {
    /// `dx/dt` at `(t, x)`. Non-finite output makes the solver reject the step.
    fn rhs(&mut self, t: f64, x: &SVector<f64, N>) -> SVector<f64, N>;

    /// Optional analytic Jacobian `∂f/∂x` written to `j`, which holds zeros on entry (a
    /// sparse Jacobian writes its nonzero entries only); return `false` to have it computed
    /// by forward differences (N extra RHS evaluations).
    fn jacobian(&mut self, _t: f64, _x: &SVector<f64, N>, _j: &mut SMatrix<f64, N, N>) -> bool {
        false
    }

    /// `true` when `f` does not depend on `t` explicitly (skips the `∂f/∂t` evaluation).
    fn autonomous(&self) -> bool {
        false
    }

    /// Called with each accepted step's end point (an observer for tests and tools; the
    /// default does nothing).
    #[inline]
    fn accepted(&mut self, _t: f64, _x: &SVector<f64, N>) {}
}

/// [`System`] over any `nalgebra` dimension `D`: every `System<N>` is a `SystemOf<Const<N>>`;
/// implement it with `D = Dyn` for a system whose size is known at run time only (e.g. the
/// Model Exchange FMUs a master integrates together). The methods mean what they mean in
/// [`System`].
pub trait SystemOf<D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// See [`System::rhs`].
    fn rhs(&mut self, t: f64, x: &OVector<f64, D>) -> OVector<f64, D>;
    /// See [`System::jacobian`].
    fn jacobian(&mut self, _t: f64, _x: &OVector<f64, D>, _j: &mut OMatrix<f64, D, D>) -> bool {
        false
    }
    /// See [`System::autonomous`].
    fn autonomous(&self) -> bool {
        false
    }
    /// See [`System::accepted`].
    #[inline]
    fn accepted(&mut self, _t: f64, _x: &OVector<f64, D>) {}
    /// Asked after [`SystemOf::accepted`]: `true` ends the [`RosenbrockOf::advance`] call at
    /// this accepted point (it returns `Ok` with `*t` there, before `t_end`), for a caller
    /// that watches event indicators. The default never stops.
    #[inline]
    fn stop(&mut self, _t: f64, _x: &OVector<f64, D>) -> bool {
        false
    }
}

impl<const N: usize, S: System<N>> SystemOf<Const<N>> for S {
    #[inline]
    fn rhs(&mut self, t: f64, x: &SVector<f64, N>) -> SVector<f64, N> {
        System::rhs(self, t, x)
    }
    #[inline]
    fn jacobian(&mut self, t: f64, x: &SVector<f64, N>, j: &mut SMatrix<f64, N, N>) -> bool {
        System::jacobian(self, t, x, j)
    }
    #[inline]
    fn autonomous(&self) -> bool {
        System::autonomous(self)
    }
    #[inline]
    fn accepted(&mut self, t: f64, x: &SVector<f64, N>) {
        System::accepted(self, t, x)
    }
}

/// Error tolerances: component `i` is controlled to `atol[i] + rtol·|x_i|`, or, below a
/// positive knee `knee[i]`, to `atol[i]·|x_i|/knee[i] + rtol·|x_i|` (relative control of a
/// quantity whose dynamics depend on its own size near zero).
#[derive(Clone, Debug, PartialEq)]
pub struct TolerancesOf<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Relative tolerance (default 1e-6).
    pub rtol: f64,
    /// Absolute tolerance per component, in the component's unit.
    pub atol: OVector<f64, D>,
    /// Per component, the size below which the absolute tolerance shrinks in proportion to
    /// the component (0: never).
    pub knee: OVector<f64, D>,
}

/// [`TolerancesOf`] a fixed-size system.
pub type Tolerances<const N: usize> = TolerancesOf<Const<N>>;

impl<const N: usize> Copy for TolerancesOf<Const<N>> {}

/// Smallest fraction of `atol` a knee leaves (keeps the scale positive at exactly 0).
const KNEE_FLOOR: f64 = 1e-9;

impl<const N: usize> TolerancesOf<Const<N>> {
    /// The same absolute tolerance for every component.
    pub fn uniform(rtol: f64, atol: f64) -> Self {
        Self::new(rtol, SVector::repeat(atol))
    }
}

impl TolerancesOf<Dyn> {
    /// The same absolute tolerance for each of `n` components.
    pub fn uniform_dyn(n: usize, rtol: f64, atol: f64) -> Self {
        Self::new(rtol, OVector::<f64, Dyn>::from_element(n, atol))
    }
}

impl<D: Dim> TolerancesOf<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// Tolerances with a per-component absolute tolerance vector.
    pub fn new(rtol: f64, atol: OVector<f64, D>) -> Self {
        let knee = OVector::zeros_generic(atol.shape_generic().0, U1);
        Self { rtol, atol, knee }
    }

    /// These tolerances with the knees `knee`.
    pub fn with_knees(self, knee: OVector<f64, D>) -> Self {
        Self { knee, ..self }
    }

    /// The error scale of component `i` at size `m` (≥ 0).
    #[inline]
    fn scale(&self, i: usize, m: f64) -> f64 {
        let knee = self.knee[i];
        let absolute = if knee > 0.0 && m < knee {
            self.atol[i] * (m / knee).max(KNEE_FLOOR)
        } else {
            self.atol[i]
        };
        absolute + self.rtol * m
    }

    fn valid(&self) -> bool {
        let knee_ok = self.knee.iter().all(|k| k.is_finite() && *k >= 0.0);
        let atol_ok = knee_ok && self.atol.iter().all(|a| a.is_finite() && *a >= 0.0);
        let rtol_ok = self.rtol.is_finite() && self.rtol >= 0.0;
        // Every component needs a positive scale, whatever its value.
        let scale_ok = self.rtol > 0.0 || self.atol.iter().all(|a| *a > 0.0);
        atol_ok && rtol_ok && scale_ok
    }
}

impl<const N: usize> Default for TolerancesOf<Const<N>> {
    /// `rtol = 1e-6`, `atol = 1e-9` for every component (set `atol` per state in real use).
    fn default() -> Self {
        Self::uniform(1e-6, 1e-9)
    }
}

/// Cumulative work counters (never reset by [`Rosenbrock::reset`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts (error too large, non-finite values or singular matrix).
    pub rejected: u64,
    /// Calls of [`System::rhs`], including those for finite-difference derivatives.
    pub rhs_evals: u64,
    /// Jacobian evaluations (analytic or by finite differences).
    pub jacobians: u64,
    /// LU factorisations.
    pub lu: u64,
}

impl Stats {
    /// Accepted steps, rejected attempts, Jacobians and factorisations, in this order (what an
    /// FMU reports as its `solver_*` variables).
    pub fn counts(&self) -> [u64; 4] {
        [self.steps, self.rejected, self.jacobians, self.lu]
    }
}

/// The Rosenbrock tableau (all: 6 stages, order 4(3), L-stable, stiffly accurate).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Rodas4P, Steinebach (1995): no order reduction on Prothero–Robinson problems.
    #[default]
    Rodas4P,
    /// RODAS4, Hairer & Wanner (HW II section VI.4, `rodas.f`).
    Rodas4,
    /// Rodas4P2, Steinebach (2020): Rodas4P with an improved embedded method.
    Rodas4P2,
}

impl Method {
    fn tableau(self) -> &'static Tableau {
        match self {
            Method::Rodas4P => &RODAS4P,
            Method::Rodas4 => &RODAS4,
            Method::Rodas4P2 => &RODAS4P2,
        }
    }
}

/// Knobs of the step-size controller; the defaults follow `rodas.f` (HW II).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Safety factor on the optimal step size (default 0.9).
    pub safety: f64,
    /// Smallest step-size ratio `h_new/h` (default 0.2).
    pub fac_min: f64,
    /// Largest step-size ratio `h_new/h` (default 6).
    pub fac_max: f64,
    /// Largest step size (default `f64::INFINITY`).
    pub h_max: f64,
    /// Absolute lower bound on the step size; the effective bound is `max(h_min, 16 ε |t|)`
    /// (default 0).
    pub h_min: f64,
    /// Maximal number of step attempts (accepted + rejected) in one `advance` call
    /// (default 100 000).
    pub max_steps: u64,
    /// Gustafsson's predictive controller (default `true`); `false` gives the classic one.
    pub predictive: bool,
    /// The tableau (default [`Method::Rodas4P`]).
    pub method: Method,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 6.0,
            h_max: f64::INFINITY,
            h_min: 0.0,
            max_steps: 100_000,
            predictive: true,
            method: Method::Rodas4P,
        }
    }
}

/// The part of the solver that carries over between [`Rosenbrock::advance`] calls and
/// determines the future trajectory. Save it with the FMU state and restore it with
/// [`Rosenbrock::set_state`] to continue bit-for-bit identically.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolverState {
    /// Step size the next step starts with; `0` means unknown (an initial step size is then
    /// estimated, HW I section II.4).
    pub h: f64,
    /// Size of the last accepted step, for the predictive controller (`0` = none).
    pub h_prev: f64,
    /// Error norm of the last accepted step, for the predictive controller (`0` = none).
    pub err_prev: f64,
    /// Largest step size the next call starts with: the classic proposal from the first
    /// accepted step of the last call (`0` = none; see "Step-size control").
    pub h_first: f64,
}

impl SolverState {
    /// The four numbers in a fixed order, for serialized FMU states.
    pub fn to_words(self) -> [f64; 4] {
        [self.h, self.h_prev, self.err_prev, self.h_first]
    }

    /// The inverse of [`SolverState::to_words`]; refuses non-finite or negative step sizes.
    pub fn from_words([h, h_prev, err_prev, h_first]: [f64; 4]) -> Result<Self, &'static str> {
        let finite = [h, h_prev, err_prev, h_first].iter().all(|v| v.is_finite());
        if finite && h >= 0.0 && h_prev >= 0.0 && err_prev >= 0.0 && h_first >= 0.0 {
            Ok(SolverState {
                h,
                h_prev,
                err_prev,
                h_first,
            })
        } else {
            Err("the integrator state is invalid")
        }
    }
}

/// Why [`Rosenbrock::advance`] stopped. In every case the caller's `t` and `x` hold the last
/// accepted point (finite); `t` is repeated in the variant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// `f` (or its Jacobian) stayed non-finite even for tiny steps, or was non-finite at the
    /// current point itself.
    NonFinite {
        /// Time reached.
        t: f64,
    },
    /// The step size fell below the minimum without meeting the tolerance.
    StepTooSmall {
        /// Time reached.
        t: f64,
        /// Step size that was refused.
        h: f64,
    },
    /// [`Settings::max_steps`] attempts did not reach `t_end`.
    TooManySteps {
        /// Time reached.
        t: f64,
    },
    /// `t_end < t`, a non-finite time, a non-finite initial state, or invalid tolerances or
    /// settings; nothing was done.
    InvalidInput {
        /// Time of the call (unchanged).
        t: f64,
    },
}

impl StepError {
    /// The time reached (where the caller's state was left).
    pub fn time(&self) -> f64 {
        match *self {
            StepError::NonFinite { t }
            | StepError::StepTooSmall { t, .. }
            | StepError::TooManySteps { t }
            | StepError::InvalidInput { t } => t,
        }
    }
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::NonFinite { t } => write!(f, "non-finite derivative at t = {t}"),
            StepError::StepTooSmall { t, h } => write!(f, "step size {h:e} too small at t = {t}"),
            StepError::TooManySteps { t } => write!(f, "too many steps, stopped at t = {t}"),
            StepError::InvalidInput { t } => {
                write!(
                    f,
                    "invalid input (interval, state, tolerances or settings) at t = {t}"
                )
            }
        }
    }
}

impl std::error::Error for StepError {}

/// A step's order-4 solution and error estimate, or why it failed (internal).
type Stage<D> = Result<(OVector<f64, D>, OVector<f64, D>), Failure>;

/// Why a step attempt failed (internal).
#[derive(Clone, Copy, PartialEq)]
enum Failure {
    NonFinite,
    Singular,
}

/// Factorises the iteration matrix `I/(hγ) − J` of a step and solves with it. [`DenseLu`]
/// (partial pivoting) serves any system; a system whose Jacobian has a known structure can
/// bring its own ([`Rosenbrock::with_solver`]).
pub trait LinearSolver<const N: usize>: Sized {
    /// `None` when the matrix is singular or not finite (the step is then rejected).
    fn factor(m: SMatrix<f64, N, N>) -> Option<Self>;
    /// Factorises the iteration matrix `I/(hγ) − J` of the Jacobian `jac` (what the integrator
    /// calls). The default forms the matrix ([`iteration_matrix`]) and calls
    /// [`LinearSolver::factor`]; a solver that knows the structure may read only the entries
    /// it needs, and must use the same numbers (`−J`, plus `1/(hγ)` on the diagonal).
    #[inline]
    fn factor_iteration(jac: &SMatrix<f64, N, N>, h_gamma: f64) -> Option<Self> {
        Self::factor(iteration_matrix(jac, h_gamma))
    }
    /// [`LinearSolver::factor_iteration`] into `slot`, whose earlier factorisation a solver
    /// may overwrite in place (a large one saves the moves of building a new value); the
    /// numbers must be those of `factor_iteration`. False (and `slot` empty) when singular.
    #[inline]
    fn refactor_iteration(slot: &mut Option<Self>, jac: &SMatrix<f64, N, N>, h_gamma: f64) -> bool {
        *slot = Self::factor_iteration(jac, h_gamma);
        slot.is_some()
    }
    /// Solves `M·x = b` in place.
    fn solve_in_place(&self, b: &mut SVector<f64, N>);
}

/// [`LinearSolver`] over any dimension `D`, the trait the integrator uses: every
/// `LinearSolver<N>` is a `FactorOf<Const<N>>`, and [`DynLu`] is the one for `D = Dyn`.
pub trait FactorOf<D: Dim>: Sized
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// See [`LinearSolver::factor_iteration`].
    fn factor_iteration(jac: &OMatrix<f64, D, D>, h_gamma: f64) -> Option<Self>;
    /// See [`LinearSolver::refactor_iteration`].
    #[inline]
    fn refactor_iteration(slot: &mut Option<Self>, jac: &OMatrix<f64, D, D>, h_gamma: f64) -> bool {
        *slot = Self::factor_iteration(jac, h_gamma);
        slot.is_some()
    }
    /// See [`LinearSolver::solve_in_place`].
    fn solve_in_place(&self, b: &mut OVector<f64, D>);
}

impl<const N: usize, L: LinearSolver<N>> FactorOf<Const<N>> for L {
    #[inline]
    fn factor_iteration(jac: &SMatrix<f64, N, N>, h_gamma: f64) -> Option<Self> {
        LinearSolver::factor_iteration(jac, h_gamma)
    }
    #[inline]
    fn refactor_iteration(slot: &mut Option<Self>, jac: &SMatrix<f64, N, N>, h_gamma: f64) -> bool {
        LinearSolver::refactor_iteration(slot, jac, h_gamma)
    }
    #[inline]
    fn solve_in_place(&self, b: &mut SVector<f64, N>) {
        LinearSolver::solve_in_place(self, b)
    }
}

/// Rodas4P integrator for a system of dimension `D`, its linear algebra by `L`; see the
/// crate documentation.
///
/// `Clone` copies everything, so a clone continues exactly like the original.
#[derive(Clone, Debug, PartialEq)]
pub struct RosenbrockOf<D: Dim, L>
where
    DefaultAllocator: Allocator<D>,
{
    tol: TolerancesOf<D>,
    settings: Settings,
    state: SolverState,
    stats: Stats,
    /// The largest error estimate of the steps of the last [`RosenbrockOf::integrate_fixed`].
    fixed_error: f64,
    /// `tol` and `settings` are valid (checked when they are set, not at every call).
    valid: bool,
    solver: PhantomData<fn() -> L>,
}

/// The integrator of an `N`-state system (fixed size, allocation-free; dense LU unless `L`
/// says otherwise).
pub type Rosenbrock<const N: usize, L = DenseLu<N>> = RosenbrockOf<Const<N>, L>;

/// The integrator of a system whose size is known at run time only ([`SystemOf`]`<Dyn>`).
pub type DynRosenbrock = RosenbrockOf<Dyn, DynLu>;

/// Point-dependent data of a step: `f`, `∂f/∂t` and the Jacobian at `(t, x)`.
struct PointData<D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    f0: OVector<f64, D>,
    ft: OVector<f64, D>,
    jac: OMatrix<f64, D, D>,
}

impl<D: Dim> PointData<D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    fn new(d: D) -> Self {
        PointData {
            f0: OVector::zeros_generic(d, U1),
            ft: OVector::zeros_generic(d, U1),
            jac: OMatrix::zeros_generic(d, d),
        }
    }
}

const SQRT_EPS: f64 = 1.490_116_119_384_765_6e-8; // sqrt(f64::EPSILON)

impl<const N: usize> RosenbrockOf<Const<N>, DenseLu<N>> {
    /// A solver with the given tolerances and default [`Settings`] (dense LU).
    pub fn new(tol: Tolerances<N>) -> Self {
        Self::with_settings(tol, Settings::default())
    }

    /// A solver with the given tolerances and settings (dense LU).
    pub fn with_settings(tol: Tolerances<N>, settings: Settings) -> Self {
        Self::with_solver(tol, settings)
    }
}

impl<D: Dim, L: FactorOf<D>> RosenbrockOf<D, L>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// A solver with the given tolerances and settings whose linear algebra is `L`.
    pub fn with_solver(tol: TolerancesOf<D>, settings: Settings) -> Self {
        let valid = usable(&tol, &settings);
        Self {
            tol,
            settings,
            state: SolverState::default(),
            stats: Stats::default(),
            fixed_error: 0.0,
            valid,
            solver: PhantomData,
        }
    }

    /// Work counters since creation (or the last [`Rosenbrock::reset_stats`]).
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The largest embedded error estimate, in units of the tolerances (the norm the error
    /// control holds to 1), of the steps of the last [`RosenbrockOf::integrate_fixed`] call:
    /// above 1, its fixed steps were coarser than the tolerances ask (0 before any call).
    pub fn last_fixed_error(&self) -> f64 {
        self.fixed_error
    }

    /// Zeroes the work counters.
    pub fn reset_stats(&mut self) {
        self.stats = Stats::default();
    }

    /// Forgets the step-size history (call after a discontinuity or an external state change);
    /// the next step size is estimated afresh.
    pub fn reset(&mut self) {
        self.state = SolverState::default();
    }

    /// The state that carries over between calls (see [`SolverState`]).
    pub fn state(&self) -> SolverState {
        self.state
    }

    /// Restores a state obtained from [`Rosenbrock::state`].
    pub fn set_state(&mut self, state: SolverState) {
        self.state = state;
    }

    /// Current tolerances.
    pub fn tolerances(&self) -> TolerancesOf<D> {
        self.tol.clone()
    }

    /// Replaces the tolerances (invalid ones make the next `advance` refuse to run).
    pub fn set_tolerances(&mut self, tol: TolerancesOf<D>) {
        self.tol = tol;
        self.valid = usable(&self.tol, &self.settings);
    }

    /// Current settings.
    pub fn settings(&self) -> Settings {
        self.settings
    }

    /// Replaces the settings (invalid ones make the next `advance` refuse to run).
    pub fn set_settings(&mut self, settings: Settings) {
        self.settings = settings;
        self.valid = usable(&self.tol, &self.settings);
    }

    /// Integrates from `*t` to `t_end` with error control. On `Ok`, `*t == t_end` exactly and
    /// `*x` is the solution there (unless [`SystemOf::stop`] ended the call earlier, at an
    /// accepted point). On `Err`, `*t`/`*x` are the last accepted point.
    ///
    /// The last step is shortened (or stretched by at most 5 %) to land on `t_end`; the step
    /// size the controller wanted is kept for the next call.
    pub fn advance<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        x: &mut OVector<f64, D>,
        t_end: f64,
    ) -> Result<(), StepError> {
        self.run(sys, t, x, t_end, false)
    }

    /// Bounded work on request: [`RosenbrockOf::advance`] (error-controlled) when
    /// `fixed_steps` is 0, else [`RosenbrockOf::integrate_fixed`] with that many equal steps
    /// (one Jacobian, one factorisation and the stages each, whatever the solution does: the
    /// cost of a call is known in advance). [`RosenbrockOf::last_fixed_error`] is then that
    /// call's, and 0 after an error-controlled one.
    pub fn advance_or_fixed<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        x: &mut OVector<f64, D>,
        t_end: f64,
        fixed_steps: u32,
    ) -> Result<(), StepError> {
        match fixed_steps {
            0 => {
                self.fixed_error = 0.0;
                self.advance(sys, t, x, t_end)
            }
            n => self.integrate_fixed(sys, t, x, t_end, n),
        }
    }

    /// [`RosenbrockOf::advance`] that stops after the first accepted step: `*t` is then at
    /// most `t_end` (exactly `t_end` when the step landed there). A master that watches event
    /// indicators between steps calls this in a loop.
    pub fn step<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        x: &mut OVector<f64, D>,
        t_end: f64,
    ) -> Result<(), StepError> {
        self.run(sys, t, x, t_end, true)
    }

    fn run<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        x: &mut OVector<f64, D>,
        t_end: f64,
        one_step: bool,
    ) -> Result<(), StepError> {
        let t0 = *t;
        let valid_interval = t0.is_finite() && t_end.is_finite() && t_end >= t0;
        let valid = valid_interval && all_finite(x) && self.valid;
        if !valid {
            return Err(StepError::InvalidInput { t: t0 });
        }
        if t_end == t0 {
            return Ok(());
        }
        let tab = self.settings.method.tableau();
        let set = self.settings;

        // f, ∂f/∂t and the Jacobian at the current accepted point, filled in place (no move of
        // an N×N matrix per attempt) and kept across rejections.
        let mut pd = PointData::new(x.shape_generic().0);
        // The factorisation, refactored in place at every attempt.
        let mut lu: Option<L> = None;
        let mut have_point = false;
        // f at the current point when already known (evaluated when accepting a step).
        let mut f_next: Option<OVector<f64, D>> = None;
        // A step size below the smallest admissible one (a restored state may hold anything
        // finite) counts as unknown and is estimated afresh; so is such a first-step proposal.
        let h_min = self.h_min(t0);
        let mut h = if self.state.h >= h_min {
            self.state.h
        } else {
            0.0
        };
        if self.state.h_first >= h_min {
            h = h.min(self.state.h_first);
        }
        let mut first_accepted = true;
        let mut attempts: u64 = 0;
        let mut last_rejected = false;
        let first_attempt = self.state.h_prev == 0.0;

        loop {
            if attempts >= set.max_steps {
                self.state.h = h;
                return Err(StepError::TooManySteps { t: *t });
            }
            attempts += 1;

            if !have_point {
                let f0 = match f_next.take() {
                    Some(f) => f,
                    None => {
                        self.stats.rhs_evals += 1;
                        sys.rhs(*t, x)
                    }
                };
                if !all_finite(&f0) {
                    self.state.h = 0.0;
                    return Err(StepError::NonFinite { t: *t });
                }
                if !(h > 0.0 && h.is_finite()) {
                    h = self.initial_step(sys, *t, x, &f0, t_end - *t);
                }
                h = h.min(set.h_max);
                if self.point_data(sys, *t, x, f0, &mut pd).is_none() {
                    self.state.h = 0.0;
                    return Err(StepError::NonFinite { t: *t });
                }
                have_point = true;
            }

            // Land exactly on t_end: stretch by ≤ 5 %, or split the rest into equal steps no
            // longer than 1.05·h (when it is less than 8 steps).
            let h_nominal = h;
            let remaining = t_end - *t;
            let last = remaining <= 1.05 * h && remaining <= set.h_max;
            let h_try = if last {
                remaining
            } else if remaining < 8.0 * h {
                remaining / (remaining / (1.05 * h).min(set.h_max)).ceil()
            } else {
                h
            };
            let t_new = if last { t_end } else { *t + h_try };

            // Iteration matrix I/(hγ) − J.
            self.stats.lu += 1;
            let factored = L::refactor_iteration(&mut lu, &pd.jac, h_try * tab.gamma);
            let mut outcome = match (factored, &lu) {
                (true, Some(f)) => self.stages(sys, tab, *t, x, &pd, f, h_try),
                _ => Err(Failure::Singular),
            };

            // Error test; for an inner step also require a finite f at the new point (it is
            // the first stage of the next step, so this costs nothing).
            let mut err = f64::INFINITY;
            if let Ok((x_new, err_vec)) = &outcome {
                err = self.error_norm(x, x_new, err_vec);
                if err <= 1.0 && !last {
                    self.stats.rhs_evals += 1;
                    let f1 = sys.rhs(t_new, x_new);
                    if all_finite(&f1) {
                        f_next = Some(f1);
                    } else {
                        outcome = Err(Failure::NonFinite);
                    }
                }
            }

            match outcome {
                Ok((x_new, _)) if err <= 1.0 => {
                    self.stats.steps += 1;
                    if first_accepted {
                        first_accepted = false;
                        // A call shorter than the step wanted may raise the proposal, never
                        // lower it: its shortened step says little about a longer call's.
                        let proposal = first_step_proposal(h_try, err, &set);
                        self.state.h_first = if last && h_try < h_nominal {
                            proposal.max(self.state.h_first)
                        } else {
                            proposal
                        };
                    }
                    *x = x_new;
                    *t = t_new;
                    have_point = false;
                    sys.accepted(*t, x);
                    let stop = one_step || sys.stop(*t, x);
                    let mut h_next = self.accept_step_size(h_try, err, last_rejected);
                    if h_try < h_nominal {
                        // A step shortened to land on t_end says little about the step size
                        // wanted: keep the nominal one (growing it by at most fac_max) unless
                        // the error estimate extrapolated from the short step forbids it.
                        let h_est = if err > 0.0 {
                            h_try * set.safety / root4(err)
                        } else {
                            f64::INFINITY
                        };
                        h_next = h_next.max((h_nominal * set.fac_max).min(h_est));
                    }
                    h = h_next.min(set.h_max);
                    last_rejected = false;
                    if last {
                        *t = t_end;
                    }
                    if last || stop {
                        self.state.h = h;
                        return Ok(());
                    }
                }
                Ok(_) => {
                    // Error too large: classic shrink, bounded by fac_min (HW I section II.4).
                    self.stats.rejected += 1;
                    let fac = (root4(err) / set.safety).min(1.0 / set.fac_min);
                    h = h_try / fac;
                    if first_attempt && attempts == 1 {
                        // The very first step after a reset failed: the guess was poor.
                        h = h.min(0.1 * h_try);
                    }
                    last_rejected = true;
                    if h < self.h_min(*t) {
                        self.state.h = 0.0;
                        return Err(StepError::StepTooSmall { t: *t, h });
                    }
                }
                Err(failure) => {
                    self.stats.rejected += 1;
                    h = 0.25 * h_try;
                    last_rejected = true;
                    if h < self.h_min(*t) {
                        self.state.h = 0.0;
                        return Err(match failure {
                            Failure::NonFinite => StepError::NonFinite { t: *t },
                            Failure::Singular => StepError::StepTooSmall { t: *t, h },
                        });
                    }
                }
            }
        }
    }

    /// Integrates from `*t` to `t_end` in `n` equal steps *without* error control (for
    /// bounded work per call, convergence-order studies and verification); the largest
    /// embedded error estimate of its steps is kept ([`RosenbrockOf::last_fixed_error`]). Fails if a step produces non-finite
    /// values or a singular matrix; `*t`/`*x` then hold the last completed step.
    pub fn integrate_fixed<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        x: &mut OVector<f64, D>,
        t_end: f64,
        n: u32,
    ) -> Result<(), StepError> {
        let t0 = *t;
        if n == 0 || !(t0.is_finite() && t_end.is_finite() && t_end >= t0) {
            return Err(StepError::InvalidInput { t: t0 });
        }
        let tab = self.settings.method.tableau();
        let h = (t_end - t0) / f64::from(n);
        self.fixed_error = 0.0;
        let mut pd = PointData::new(x.shape_generic().0);
        for k in 1..=n {
            self.stats.rhs_evals += 1;
            let f0 = sys.rhs(*t, x);
            if !all_finite(&f0) || self.point_data(sys, *t, x, f0, &mut pd).is_none() {
                return Err(StepError::NonFinite { t: *t });
            }
            self.stats.lu += 1;
            let Some(f) = L::factor_iteration(&pd.jac, h * tab.gamma) else {
                return Err(StepError::StepTooSmall { t: *t, h });
            };
            match self.stages(sys, tab, *t, x, &pd, &f, h) {
                Ok((x_new, err_vec)) => {
                    self.stats.steps += 1;
                    let err = self.error_norm(x, &x_new, &err_vec);
                    self.fixed_error = self.fixed_error.max(err);
                    *x = x_new;
                    *t = if k == n { t_end } else { t0 + f64::from(k) * h };
                    sys.accepted(*t, x);
                }
                Err(_) => return Err(StepError::NonFinite { t: *t }),
            }
        }
        Ok(())
    }

    /// Smallest admissible step at `t`: `max(h_min, 16 ε |t|)` (below that `t + h` loses the
    /// step; cf. `rodas.f`), and never below the smallest normal number.
    fn h_min(&self, t: f64) -> f64 {
        self.settings
            .h_min
            .max(16.0 * f64::EPSILON * t.abs())
            .max(f64::MIN_POSITIVE)
    }

    /// Step size after an accepted step: classic `h·safety·err^(-1/4)` (HW I section II.4)
    /// combined with Gustafsson's predictive formula (HW II section IV.8, as in `rodas.f`),
    /// ratio-bounded by `fac_min`/`fac_max`.
    fn accept_step_size(&mut self, h: f64, err: f64, last_rejected: bool) -> f64 {
        let s = &self.settings;
        let lo = 1.0 / s.fac_max; // fac = h / h_new
        let hi = 1.0 / s.fac_min;
        let mut fac = (root4(err) / s.safety).clamp(lo, hi);
        if s.predictive && self.state.h_prev > 0.0 && self.state.err_prev > 0.0 {
            let gus = (self.state.h_prev / h) * root4(err * err / self.state.err_prev) / s.safety;
            fac = fac.max(gus.clamp(lo, hi));
        }
        self.state.h_prev = h;
        self.state.err_prev = err.max(1e-2);
        let h_new = h / fac;
        if last_rejected {
            h_new.min(h)
        } else {
            h_new
        }
    }

    /// RMS error norm weighted with `atol + rtol·max(|x|, |x_new|)` (HW I section II.4).
    fn error_norm(&self, x: &OVector<f64, D>, x_new: &OVector<f64, D>, e: &OVector<f64, D>) -> f64 {
        let mut s = 0.0;
        for i in 0..x.len() {
            let sc = self.tol.scale(i, x[i].abs().max(x_new[i].abs()));
            let r = e[i] / sc;
            s += r * r;
        }
        (s / x.len() as f64).sqrt()
    }

    /// `∂f/∂t` and `∂f/∂x` at `(t, x)` given `f0 = f(t, x)` (finite), written into `pd`;
    /// `None` if any is non-finite.
    fn point_data<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &OVector<f64, D>,
        f0: OVector<f64, D>,
        pd: &mut PointData<D>,
    ) -> Option<()> {
        self.stats.jacobians += 1;
        let PointData { f0: f, ft, jac } = pd;
        *f = f0;
        jac.as_mut_slice().fill(0.0);
        if !(sys.jacobian(t, x, jac) && all_finite_slice(jac.as_slice())) {
            self.fd_jacobian(sys, t, x, f, jac)?;
        }
        if sys.autonomous() {
            ft.fill(0.0);
        } else {
            *ft = self.fd_time_derivative(sys, t, x, f)?;
        }
        Some(())
    }

    /// Forward-difference Jacobian; column `j` uses the increment `√ε·max(|x_j|, atol_j/rtol)`
    /// (per-component scale: below `atol_j/rtol` the component is controlled absolutely;
    /// cf. `√(ε·max(1e-5, |x_j|))` in `rodas.f`). Falls back to a backward difference where
    /// the forward point gives non-finite values (e.g. beyond an end stop).
    ///
    /// Forward differences are accurate to about `√ε` relative; with fast poles and
    /// `rtol ≲ 1e-8` that error shows up as extra steps (Rosenbrock methods need the exact
    /// Jacobian, HW II section IV.7), so supply [`System::jacobian`] for tight tolerances.
    fn fd_jacobian<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &OVector<f64, D>,
        f0: &OVector<f64, D>,
        jac: &mut OMatrix<f64, D, D>,
    ) -> Option<()> {
        let tol = &self.tol;
        let mut xp = x.clone();
        for j in 0..x.len() {
            let xj = x[j];
            let floor = if tol.rtol > 0.0 {
                tol.atol[j] / tol.rtol
            } else {
                0.0
            };
            let mut scale = xj.abs().max(floor);
            if !(scale > 0.0 && scale.is_finite()) {
                scale = 1e-5;
            }
            let delta = SQRT_EPS * scale;
            let mut col = None;
            for sign in [1.0, -1.0] {
                xp[j] = xj + sign * delta;
                let d = xp[j] - xj; // exactly representable increment
                self.stats.rhs_evals += 1;
                let fp = sys.rhs(t, &xp);
                if all_finite(&fp) && d != 0.0 {
                    col = Some((fp - f0) / d);
                    break;
                }
            }
            xp[j] = xj;
            jac.set_column(j, &col?);
        }
        Some(())
    }

    /// Forward (else backward) difference for `∂f/∂t`, increment `√(ε·max(1e-5, |t|))` as in
    /// `rodas.f`.
    fn fd_time_derivative<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &OVector<f64, D>,
        f0: &OVector<f64, D>,
    ) -> Option<OVector<f64, D>> {
        let delta = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
        for sign in [1.0, -1.0] {
            let tp = t + sign * delta;
            let d = tp - t;
            self.stats.rhs_evals += 1;
            let fp = sys.rhs(tp, x);
            if all_finite(&fp) && d != 0.0 {
                return Some((fp - f0) / d);
            }
        }
        None
    }

    /// Initial step size (HW I section II.4, algorithm with one explicit Euler probe), at most
    /// the interval and `h_max`.
    fn initial_step<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &OVector<f64, D>,
        f0: &OVector<f64, D>,
        interval: f64,
    ) -> f64 {
        let tol = &self.tol;
        let norm = |v: &OVector<f64, D>| -> f64 {
            let mut s = 0.0;
            for i in 0..x.len() {
                let r = v[i] / tol.scale(i, x[i].abs());
                s += r * r;
            }
            (s / x.len() as f64).sqrt()
        };
        let d0 = norm(x);
        let d1 = norm(f0);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let h0 = h0.min(interval).min(self.settings.h_max);
        let x1 = x + f0 * h0;
        self.stats.rhs_evals += 1;
        let f1 = sys.rhs(t + h0, &x1);
        let h = if all_finite(&f1) {
            let d2 = norm(&(f1 - f0)) / h0;
            let dm = d1.max(d2);
            let h1 = if dm <= 1e-15 {
                (h0 * 1e-3).max(1e-6)
            } else {
                (0.01 / dm).powf(0.2)
            };
            h1.min(100.0 * h0)
        } else {
            h0
        };
        let h = h.min(interval).min(self.settings.h_max);
        if h > 0.0 && h.is_finite() {
            h
        } else {
            interval.min(1e-6)
        }
    }

    /// One Rodas step of size `h` from `(t, x)` (HW II section IV.7, transformed form).
    /// Returns the order-4 solution and the error estimate `u_6` (difference to the embedded
    /// order-3 solution); `Err` on a non-finite stage.
    #[allow(clippy::too_many_arguments)]
    fn stages<S: SystemOf<D>>(
        &mut self,
        sys: &mut S,
        tab: &Tableau,
        t: f64,
        x: &OVector<f64, D>,
        pd: &PointData<D>,
        lu: &L,
        h: f64,
    ) -> Stage<D> {
        let inv_h = 1.0 / h;
        let d = x.shape_generic().0;
        let mut u: [OVector<f64, D>; 6] = core::array::from_fn(|_| OVector::zeros_generic(d, U1));
        for i in 0..6 {
            let (done, rest) = u.split_at_mut(i);
            let mut rhs = if i == 0 {
                pd.f0.clone()
            } else {
                // Stage argument x + Σ_j a_ij u_j, then f + Σ_j (C_ij / h) u_j.
                let mut g = x.clone();
                for (uj, &a) in done.iter().zip(&tab.a[i]) {
                    axpy(&mut g, a, uj);
                }
                self.stats.rhs_evals += 1;
                let mut r = sys.rhs(t + tab.c[i] * h, &g);
                for (uj, &c) in done.iter().zip(&tab.cc[i]) {
                    axpy(&mut r, c * inv_h, uj);
                }
                r
            };
            if tab.d[i] != 0.0 {
                axpy(&mut rhs, tab.d[i] * h, &pd.ft);
            }
            lu.solve_in_place(&mut rhs);
            if !all_finite(&rhs) {
                return Err(Failure::NonFinite);
            }
            rest[0] = rhs;
        }
        // x_new = (stage-6 argument) + u_6; the stage-6 argument is the embedded solution.
        let mut x_new = x.clone();
        for (uj, &a) in u.iter().zip(&tab.a[5]) {
            axpy(&mut x_new, a, uj);
        }
        axpy(&mut x_new, 1.0, &u[5]);
        if !all_finite(&x_new) {
            return Err(Failure::NonFinite);
        }
        let [.., e] = u;
        Ok((x_new, e))
    }
}

/// Tolerances and settings an integrator can run with ([`RosenbrockOf::advance`] refuses
/// others): positive error scales, and the step-size controller's bounds in order with a step
/// budget.
fn usable<D: Dim>(tol: &TolerancesOf<D>, s: &Settings) -> bool
where
    DefaultAllocator: Allocator<D>,
{
    tol.valid()
        && s.safety > 0.0
        && s.safety <= 1.0
        && s.fac_min > 0.0
        && s.fac_min < 1.0
        && s.fac_max > 1.0
        && s.fac_max.is_finite()
        && s.h_max > 0.0
        && s.h_min >= 0.0
        && s.h_min.is_finite()
        && s.max_steps > 0
}

/// `y ← y + a·x` over the slices (the same numbers as nalgebra's `axpy(a, x, 1)`, which runs
/// its element iterators: several times the instructions for a long state).
#[inline]
fn axpy<D: Dim>(y: &mut OVector<f64, D>, a: f64, x: &OVector<f64, D>)
where
    DefaultAllocator: Allocator<D>,
{
    for (yi, xi) in y.as_mut_slice().iter_mut().zip(x.as_slice()) {
        *yi += a * xi;
    }
}

/// `I/(hγ) − J`: the same numbers as nalgebra's `identity()/hγ − J` (up to the sign of
/// zero entries, −0 for +0), with one division instead of N².
#[inline]
pub fn iteration_matrix<D: Dim>(jac: &OMatrix<f64, D, D>, h_gamma: f64) -> OMatrix<f64, D, D>
where
    DefaultAllocator: Allocator<D, D>,
{
    let (rows, cols) = jac.shape_generic();
    let mut m = OMatrix::<f64, D, D>::zeros_generic(rows, cols);
    for (mi, ji) in m.as_mut_slice().iter_mut().zip(jac.as_slice()) {
        *mi = -ji;
    }
    let d = 1.0 / h_gamma;
    for i in 0..jac.nrows() {
        m[(i, i)] += d;
    }
    m
}

/// The classic step-size proposal `h·safety/err^(1/4)` after an accepted step, at most
/// `fac_max·h` (HW I section II.4), kept as [`SolverState::h_first`].
fn first_step_proposal(h: f64, err: f64, set: &Settings) -> f64 {
    let grown = h * set.fac_max;
    if err > 0.0 {
        (h * set.safety / root4(err)).min(grown)
    } else {
        grown
    }
}

/// `x^(1/4)` (the error exponent `1/(q+1)` of the order-3 embedded estimate), cheaper than
/// `powf`.
#[inline]
fn root4(x: f64) -> f64 {
    x.sqrt().sqrt()
}

#[inline]
fn all_finite<D: Dim>(v: &OVector<f64, D>) -> bool
where
    DefaultAllocator: Allocator<D>,
{
    all_finite_slice(v.as_slice())
}

/// Over a slice, without early exit (the compiler vectorises it; nalgebra's element
/// iterator was 5 % of the plant's step).
#[inline]
fn all_finite_slice(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, a| ok & a.is_finite())
}
