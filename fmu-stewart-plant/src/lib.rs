//! `StewartPlatform.fmu`: the 6-dof electrohydraulic Stewart–Gough platform of `stewart.md`
//! (six hydraulic actuators of `plant.md`, one per leg, on a rigid platform) as an FMI 2.0
//! unit with two faces: Model Exchange (the importer integrates the 49 states of
//! [`states`], the quaternion's norm held by a restoring term) and co-simulation
//! (`fmi2DoStep` integrates the same derivatives with the project's Rosenbrock method and
//! renormalises the quaternion at each communication point). The physics lives in
//! `servo-physics` (`platform`), the integrator in `ode`, the FMI plumbing in `fmi-export`;
//! this crate holds the variable table, the step, the state and the platform's structured
//! linear algebra.

pub mod block_lu;
pub mod partials;
pub mod states;
pub mod variables;

use fmi_export::bytes::{ByteReader, ByteWriter};
use fmi_export::decl::integrator;
use fmi_export::partials::{contract, key, AtPoint};
use fmi_export::{
    Context, DefaultExperiment, DiscreteUpdate, Model, ModelInfo, OutputFailure, StepFailure, Store,
};
use nalgebra::{SMatrix, Vector6};
use ode::{Rosenbrock, SolverState, System, Tolerances};
use servo_physics::actuator::validity::{Severity, Validity};
use servo_physics::actuator::{
    PortPressures, N_HYDRAULIC, P_1, P_2, P_C11 as PC11, P_C12 as PC12, Q_11 as Q11, Q_12 as Q12,
};
use servo_physics::mechanism::stewart::LEGS;
use servo_physics::platform::jacobian::PlatformPartials;
use servo_physics::platform::{
    leg, LegPorts, PlatformOutputs, PlatformPlant, State, BODY, N_STATES, POS, QUAT,
};
use servo_physics::{ParamSet, StewartParams};
use std::cell::OnceCell;
use std::sync::OnceLock;
use variables::{vr, Array, DER_BASE, PARAM_BASE, V};

/// The platform FMU's static description.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
        model_name: "StewartPlatform",
        model_identifier: "StewartPlatform",
        description: "Electrohydraulic 6-dof Stewart-Gough platform: six servovalve-controlled cylinders (valve \
                      bridge with leakage, R-I-C hoses, chambers with entrained air, friction, end stops) \
                      on a rigid platform (Davliakos & Papadopoulos, section III applied to the 6-6 platform)",
        version: env!("CARGO_PKG_VERSION"),
        can_interpolate_inputs: true,
        enumerations: &[],
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 1e-3, tolerance: Some(1e-6) },
        variables: variables::all(),
        log_categories: &[],
        structured_names: true,
        model_exchange: true,
        event_indicators: EVENT_INDICATORS,
        directional_derivatives: true,
        output_derivatives: true,
    })
}

/// Four per leg: its two end stops (x_p[k] = 0 and = stroke) and its chambers' cavitation.
pub const EVENT_INDICATORS: usize = 4 * LEGS;

/// The plant parameters held in a store.
pub fn params_of(store: &Store) -> StewartParams {
    StewartParams::from_values(|i| store.real(PARAM_BASE + i))
}

/// The initial pose parameters `x_0 … yaw_0`.
fn initial_pose(store: &Store) -> [f64; 6] {
    [V::X_0, V::Y_0, V::Z_0, V::ROLL_0, V::PITCH_0, V::YAW_0].map(|v| store.real(v))
}

/// Full scale of each state: each leg's hydraulic states as the actuator's
/// ([`servo_physics::actuator::Actuator::full_scales`]); the position by the stroke, the
/// quaternion by 1/10 (0.1 rad of attitude), the velocity by the rated-flow speed Q_N/A_1,
/// the angular velocity by that speed over the platform joint radius.
pub fn full_scales(plant: &PlatformPlant) -> State {
    let a = &plant.params.actuator;
    let h = plant.actuator.full_scales();
    let speed = a.Q_N.abs() / a.A_1.abs();
    let turn = speed / plant.params.platform.r_b.abs();
    State::from_fn(|i, _| match i {
        i if i < BODY => h[i % N_HYDRAULIC],
        i if i < BODY + 3 => a.stroke.abs(),
        i if i < BODY + 7 => 0.1,
        i if i < BODY + 10 => speed,
        _ => turn,
    })
}

/// The integrator tolerances at relative tolerance `rtol`: `atol_i = rtol·full scale_i`
/// ([`full_scales`]), each leg's chamber pressures held relative to their size below the
/// air knee ([`servo_physics::actuator::Actuator::air_knee`]), as in `HydraulicServo.fmu`.
pub fn tolerances(rtol: f64, plant: &PlatformPlant) -> Tolerances<N_STATES> {
    let scales = full_scales(plant);
    let knee = plant.actuator.air_knee();
    let knees = State::from_fn(|i, _| {
        if i < BODY && (i % N_HYDRAULIC == P_1 || i % N_HYDRAULIC == P_2) {
            knee
        } else {
            0.0
        }
    });
    Tolerances::new(rtol, State::from_fn(|i, _| rtol * scales[i])).with_knees(knees)
}

/// The platform's integrator: Rodas4P with the block linear algebra of [`block_lu`].
pub type Solver = Rosenbrock<N_STATES, block_lu::PlatformLu>;

/// A fresh [`Solver`] with tolerances `tol` and default settings.
pub fn solver(tol: Tolerances<N_STATES>) -> Solver {
    Solver::with_solver(tol, ode::Settings::default())
}

/// The platform during one step, as the integrator sees it: each leg's current follows
/// `i_0 + slope·(t − t_0)`, held constant without input derivatives.
pub struct Step<'a> {
    /// The model.
    pub plant: &'a PlatformPlant,
    /// Port pressures: warm start in, last solution out.
    pub ports: LegPorts,
    /// Currents at `t_0`, A.
    pub i_0: Vector6<f64>,
    /// Current slopes, A/s (0: held).
    pub slope: Vector6<f64>,
    /// Start of the step, s.
    pub t_0: f64,
}

impl Step<'_> {
    fn currents(&self, t: f64) -> Vector6<f64> {
        self.i_0 + self.slope * (t - self.t_0)
    }
}

impl System<N_STATES> for Step<'_> {
    fn rhs(&mut self, t: f64, x: &State) -> State {
        self.plant
            .derivatives(x, &self.currents(t), &mut self.ports)
    }

    /// Analytic hydraulics, differenced geometry ([`PlatformPlant::jacobian`]).
    fn jacobian(&mut self, t: f64, x: &State, j: &mut SMatrix<f64, N_STATES, N_STATES>) -> bool {
        self.plant
            .jacobian(x, &self.currents(t), &mut self.ports, j);
        true
    }

    fn autonomous(&self) -> bool {
        self.slope.iter().all(|s| *s == 0.0)
    }
}

/// The platform instance: its parameters, continuous state and integrator.
#[derive(Clone, Debug)]
pub struct StewartPlatform {
    plant: PlatformPlant,
    x: State,
    /// The outputs at `x`, computed when first read after `x` changed (they depend on it
    /// alone; a solver's trial states need only the derivatives).
    at_x: OnceCell<PlatformOutputs>,
    ports: LegPorts,
    solver: Solver,
    /// Each leg's excursions beyond the model's validity at the last step's end.
    validity: [Validity; LEGS],
    /// The discrete output `cavitating` at the last event (Model Exchange) or communication
    /// point (co-simulation), held in between.
    cavitating: bool,
    /// The partial derivatives at the last point asked for: the states, the currents and the
    /// port starts they were solved from.
    linear: AtPoint<{ 1 + N_STATES + LEGS + LEGS * PortPressures::WORDS }, PlatformPartials>,
}

impl StewartPlatform {
    /// The continuous state.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// Integrator work so far.
    pub fn solver_stats(&self) -> ode::Stats {
        self.solver.stats()
    }

    /// The physics.
    pub fn plant(&self) -> &PlatformPlant {
        &self.plant
    }

    /// The outputs at the current state.
    fn outputs(&self) -> &PlatformOutputs {
        self.at_x.get_or_init(|| self.plant.outputs(&self.x))
    }
}

/// The currents and their slopes in `store`.
fn currents(store: &Store) -> (Vector6<f64>, Vector6<f64>) {
    let i = Vector6::from_fn(|k, _| store.real(vr(Array::IV, k)));
    let s = Vector6::from_fn(|k, _| store.slope(vr(Array::IV, k)));
    (i, s)
}

impl Model for StewartPlatform {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn new(store: &Store) -> Self {
        let plant = PlatformPlant::new(params_of(store));
        // Until initialization: at rest at home, unit quaternion, empty chambers.
        let mut x = State::zeros();
        x[QUAT] = 1.0;
        x[POS + 2] = plant.platform.z_home;
        StewartPlatform {
            plant,
            x,
            at_x: OnceCell::new(),
            ports: [PortPressures::default(); LEGS],
            solver: solver(tolerances(store.real(V::TOLERANCE), &plant)),
            validity: [Validity::default(); LEGS],
            cavitating: false,
            linear: AtPoint::default(),
        }
    }

    /// A physical parameter is refused when the parameter set with it fails
    /// [`StewartParams::validate`] for that parameter; the initial pose is checked against
    /// the workspace at initialization.
    fn check_real(&self, store: &Store, vr: usize, value: f64) -> Result<(), String> {
        match vr.checked_sub(PARAM_BASE) {
            Some(index) => params_of(store).check(index, value),
            None => Ok(()),
        }
    }

    /// The static equilibrium at the initial pose (`stewart.md` "Plant").
    fn initialize(&mut self, store: &mut Store, ctx: &Context, _t0: f64) -> Result<(), String> {
        let p = params_of(store);
        p.validate().map_err(|e| e.to_string())?;
        let plant = PlatformPlant::new(p);
        let d = initial_pose(store);
        let eq = plant.equilibrium(&d).map_err(|e| {
            format!("the initial pose (x_0, y_0, z_0, roll_0, pitch_0, yaw_0) = ({}, {}, {}, {}, {}, {}) is refused: {e}", d[0], d[1], d[2], d[3], d[4], d[5])
        })?;
        self.plant = plant;
        self.x = eq.state;
        self.at_x = OnceCell::new();
        self.ports = eq.ports;
        let rtol = ctx.tolerance_in_use(store.real(V::TOLERANCE));
        store.set_real(V::TOLERANCE_IN_USE, rtol);
        self.solver = solver(tolerances(rtol, &plant));
        self.validity = [Validity::default(); LEGS];
        self.cavitating = self.outputs().cavitating;
        store.set_real(V::K_1, plant.actuator.k_1);
        store.set_real(V::Z_HOME, plant.platform.z_home);
        for k in 0..LEGS {
            store.set_real(vr(Array::IHold, k), eq.i_hold[k]);
        }
        self.update_outputs(store, 0.0).map_err(|e| e.to_string())
    }

    fn update_outputs(&self, store: &mut Store, time: f64) -> Result<(), OutputFailure> {
        let o = self.outputs();
        let scalars = [
            (V::X, o.pose[0]),
            (V::Y, o.pose[1]),
            (V::Z, o.pose[2]),
            (V::ROLL, o.pose[3]),
            (V::PITCH, o.pose[4]),
            (V::YAW, o.pose[5]),
            (V::V_X, o.v[0]),
            (V::V_Y, o.v[1]),
            (V::V_Z, o.v[2]),
            (V::OMEGA_X, o.omega[0]),
            (V::OMEGA_Y, o.omega[1]),
            (V::OMEGA_Z, o.omega[2]),
        ];
        for (v, value) in scalars {
            store.set_real(v, value);
        }
        for k in 0..LEGS {
            for (array, values) in [
                (Array::XP, &o.x_p),
                (Array::VP, &o.v_p),
                (Array::P1, &o.p_1),
                (Array::P2, &o.p_2),
                (Array::FLeg, &o.f_leg),
            ] {
                store.set_real(vr(array, k), values[k]);
            }
        }
        store.set_boolean(V::CAVITATING, self.cavitating);
        for k in 0..LEGS {
            let h = leg(k);
            let hoses = [
                (Array::PC11, h + PC11),
                (Array::PC12, h + PC12),
                (Array::Q11, h + Q11),
                (Array::Q12, h + Q12),
            ];
            for (array, i) in hoses {
                store.set_real(vr(array, k), self.x[i]);
            }
        }
        for (i, v) in [V::R_1, V::R_2, V::R_3, V::Q_1, V::Q_2, V::Q_3, V::Q_4]
            .into_iter()
            .enumerate()
        {
            store.set_real(v, self.x[POS + i]);
        }
        // The variables der(x): exactly what fmi2GetDerivatives returns.
        let mut dx = [0.0; N_STATES];
        self.derivatives(store, time, &mut dx)?;
        for (i, d) in dx.into_iter().enumerate() {
            store.set_real(DER_BASE + i, d);
        }
        Ok(())
    }

    /// Any six finite currents give outputs at any state a step reached (each valve clamps
    /// its current to ±i_N and its port solves converge), so the master's set of them before
    /// each step costs no evaluation of outputs that the step replaces.
    fn inputs_on_demand(&self) -> bool {
        true
    }

    fn do_step(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        t: f64,
        h: f64,
    ) -> Result<(), StepFailure> {
        let (i_0, slope) = currents(store);
        if !(i_0.iter().all(|v| v.is_finite()) && slope.iter().all(|v| v.is_finite())) {
            return Err(StepFailure {
                t_reached: t,
                message: format!(
                    "an input i_v[k] is not finite: {:?} (slopes {:?})",
                    i_0.as_slice(),
                    slope.as_slice()
                ),
            });
        }
        let mut step = Step {
            plant: &self.plant,
            ports: self.ports,
            i_0,
            slope,
            t_0: t,
        };
        let (mut time, mut x) = (t, self.x);
        let fixed = integrator::fixed_steps_of(store, V::FIXED_STEPS);
        let result = self
            .solver
            .advance_or_fixed(&mut step, &mut time, &mut x, t + h, fixed);
        let (coarseness, counts) = (self.solver.last_fixed_error(), self.solver.stats().counts());
        integrator::report_work(store, V::FIXED_STEP_ERROR, coarseness, counts);
        let ports = step.ports;
        if x.iter().all(|v| v.is_finite()) {
            PlatformPlant::normalise(&mut x);
            self.x = x;
            self.at_x = OnceCell::new();
            self.ports = ports;
        }
        self.cavitating = self.outputs().cavitating;
        self.report_validity(ctx, time);
        result.map_err(|e| StepFailure {
            t_reached: e.time(),
            message: format!("the integrator stopped: {e}"),
        })
    }

    fn write_state(&self, w: &mut ByteWriter) {
        w.f64s(self.x.as_slice());
        for p in &self.ports {
            w.f64s(&p.to_words());
        }
        for v in &self.validity {
            w.bool(v.cavitating);
            w.bool(v.negative);
        }
        w.bool(self.cavitating);
        w.f64s(&self.solver.state().to_words());
    }

    fn read_state(&self, store: &Store, r: &mut ByteReader) -> Result<Self, String> {
        let x: [f64; N_STATES] = r.f64s()?;
        let mut ports = [PortPressures::default(); LEGS];
        for p in &mut ports {
            *p = PortPressures::from_words(r.f64s()?);
        }
        let mut validity = [Validity::default(); LEGS];
        for v in &mut validity {
            *v = Validity {
                cavitating: r.bool()?,
                negative: r.bool()?,
            };
        }
        let cavitating = r.bool()?;
        let solver_state = SolverState::from_words(r.f64s()?)?;
        if !(x.iter().all(|v| v.is_finite())
            && ports
                .iter()
                .all(|p| p.p_p().is_finite() && p.p_r().is_finite()))
        {
            return Err("the platform state holds a non-finite value".into());
        }
        let plant = PlatformPlant::new(params_of(store));
        let in_use = store.real(V::TOLERANCE_IN_USE);
        let rtol = if in_use > 0.0 {
            in_use
        } else {
            store.real(V::TOLERANCE)
        };
        let mut solver = solver(tolerances(rtol, &plant));
        solver.set_state(solver_state);
        let x = State::from_column_slice(&x);
        Ok(StewartPlatform {
            plant,
            x,
            at_x: OnceCell::new(),
            ports,
            solver,
            validity,
            cavitating,
            linear: AtPoint::default(),
        })
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.x.as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.x = State::from_column_slice(x);
        self.at_x = OnceCell::new();
    }

    /// [`PlatformPlant::derivatives`] with the quaternion's norm-restoring term
    /// ([`PlatformPlant::quaternion_restoring_rate`]); the port solves start from the port
    /// pressures of the last step, accepted integrator step or initialization.
    fn derivatives(&self, store: &Store, _time: f64, dx: &mut [f64]) -> Result<(), OutputFailure> {
        let (i_v, _) = currents(store);
        let mut ports = self.ports;
        let mut d = self.plant.derivatives(&self.x, &i_v, &mut ports);
        let restore = PlatformPlant::quaternion_restoring_rate(&self.x);
        for (i, r) in restore.iter().enumerate() {
            d[QUAT + i] += r;
        }
        dx.copy_from_slice(d.as_slice());
        Ok(())
    }

    /// From the analytic partial derivatives ([`PlatformPlant::partials`], with the restoring
    /// term of [`Model::derivatives`]), from the same port starts as the derivatives, computed
    /// once per point.
    fn directional_derivative(
        &self,
        store: &Store,
        _time: f64,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), OutputFailure> {
        let (i_v, _) = currents(store);
        let ports = self.ports.iter().flat_map(|p| p.to_words());
        let point = key(store, self.x.iter().chain(&i_v).copied().chain(ports));
        let compute = || {
            let mut ports = self.ports;
            let p = self.plant.partials(&self.x, &i_v, &mut ports);
            Ok(partials::with_restoring_term(p, &self.x))
        };
        let a = &self.plant.params.actuator;
        self.linear.with(point, compute, |p| {
            let entry = |u: &partials::Unknown, c| partials::entry(u, c, p, a.A_1, a.A_2);
            let (unknown, column) = (partials::unknown, partials::known_column);
            contract(unknowns, knowns, seed, out, unknown, column, entry)
        })
    }

    /// Each leg's end stops (x_p[k] = 0, = stroke) and chambers (p = p_cavitation).
    fn event_indicators(
        &self,
        _store: &Store,
        _time: f64,
        z: &mut [f64],
    ) -> Result<(), OutputFailure> {
        let a = &self.plant.params.actuator;
        for (k, chunk) in z.chunks_exact_mut(4).enumerate() {
            let x_k = self.outputs().x_p[k];
            chunk.copy_from_slice(&[
                x_k,
                a.stroke - x_k,
                self.x[leg(k) + P_1] - a.p_cavitation,
                self.x[leg(k) + P_2] - a.p_cavitation,
            ]);
        }
        Ok(())
    }

    /// The legs' port pressures at the accepted state become the start of the next steps'
    /// port solves (as after a co-simulation step).
    fn completed_integrator_step(&mut self, store: &Store, _time: f64) {
        let (i_v, _) = currents(store);
        let mut ports = self.ports;
        self.plant.solve_ports(&self.x, &i_v, &mut ports);
        if ports
            .iter()
            .all(|p| p.p_p().is_finite() && p.p_r().is_finite())
        {
            self.ports = ports;
        }
    }

    /// The `cavitating` flag follows the chambers (logged as in co-simulation).
    fn update_discrete_states(
        &mut self,
        _store: &mut Store,
        ctx: &Context,
        time: f64,
    ) -> Result<DiscreteUpdate, String> {
        self.cavitating = self.outputs().cavitating;
        self.report_validity(ctx, time);
        Ok(DiscreteUpdate::default())
    }
}

/// `" in leg 1"` … `" in leg 6"`, for the validity messages.
const LEG_NAMES: [&str; LEGS] = [
    " in leg 1",
    " in leg 2",
    " in leg 3",
    " in leg 4",
    " in leg 5",
    " in leg 6",
];

impl StewartPlatform {
    /// Logs the start and end of each leg's excursions below `p_cavitation` and, without
    /// entrained air, below 0 Pa (`plant.md` "Validity").
    fn report_validity(&mut self, ctx: &Context, t: f64) {
        let p = self.plant.params.actuator;
        for (k, (validity, who)) in self.validity.iter_mut().zip(LEG_NAMES).enumerate() {
            let (p_1, p_2) = (self.x[leg(k) + P_1], self.x[leg(k) + P_2]);
            validity.update(&p, who, t, p_1, p_2, |severity, message| match severity {
                Severity::Warning => ctx.warning(message),
                Severity::Event => ctx.event(fmi_export::ffi::fmi2Status::OK, message),
            });
        }
    }
}

fmi_export::export_fmu!(crate::StewartPlatform);

/// The equations this FMU implements, for `documentation/index.html`.
pub const EQUATIONS_HTML: &str = include_str!("equations.html");
