//! `HydraulicServo.fmu`: the 8-state electrohydraulic servo of `plant.md` (paper eqs. 1–8,
//! 16, 17a–h) as an FMI 2.0 unit with two faces: Model Exchange (the importer integrates
//! [`Plant::derivatives`]) and co-simulation (`fmi2DoStep` integrates the same derivatives
//! with the project's Rosenbrock method). The physics lives in `servo-physics`, the
//! integrator in `ode`, the FMI plumbing in `fmi-export`; this crate holds the variable
//! table, the step, the event indicators and the state.

pub mod condensed;
pub mod variables;

use fmi_export::bytes::{ByteReader, ByteWriter};
use fmi_export::decl::integrator;
use fmi_export::partials::{contract_rows, key, AtPoint};
use fmi_export::{
    Context, DefaultExperiment, DiscreteUpdate, Model, ModelInfo, OutputFailure, StepFailure, Store,
};
use nalgebra::SMatrix;
use ode::{Rosenbrock, SolverState, System, Tolerances};
use servo_physics::actuator::validity::{Severity, Validity};
use servo_physics::actuator::Actuator;
use servo_physics::plant::jacobian::{Jacobian, Row, Sensitivities};
use servo_physics::plant::{self, Plant, PortPressures, State, StateOutputs, N_STATES};
use servo_physics::{ActuatorParams, ParamSet, PlantParams};
use std::sync::OnceLock;
use variables::{EVENT_INDICATORS, PARAM_BASE, V};

/// The plant FMU's static description.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
        model_name: "HydraulicServo",
        model_identifier: "HydraulicServo",
        description:
            "Electrohydraulic servo: four-orifice servovalve with leakage, R-I-C supply and \
                      return hoses, cylinder chambers and the 1-dof beam mechanism with friction \
                      (Davliakos & Papadopoulos, eqs. 1-8, 16, 17a-h)",
        version: env!("CARGO_PKG_VERSION"),
        can_interpolate_inputs: true,
        enumerations: &[],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 1e-3,
            tolerance: Some(1e-6),
        },
        variables: variables::all(),
        log_categories: &[],
        structured_names: false,
        model_exchange: true,
        event_indicators: EVENT_INDICATORS,
        directional_derivatives: true,
        output_derivatives: true,
    })
}

/// Full scale of each state, from the parameters: the actuator's for its hydraulic states
/// ([`Actuator::full_scales`]), the rated-flow speed Q_N/A_1 for v_p and the stroke for x_p.
pub fn full_scales(p: &ActuatorParams) -> State {
    let h = Actuator::new(*p).full_scales();
    State::from([
        h[0],
        h[1],
        h[2],
        h[3],
        h[4],
        h[5],
        p.Q_N.abs() / p.A_1.abs(),
        p.stroke.abs(),
    ])
}

/// The integrator tolerances for relative tolerance `rtol`: `atol_i = rtol·full scale_i`
/// ([`full_scales`]), so a state is held to `rtol` of its own size or of its full scale,
/// whichever is larger. At the default 1e-6 that is 11 Pa, 6e-9 m³/s, 1 µm/s, 0.3 µm.
///
/// With entrained air, the chamber pressures below [`Actuator::air_knee`] are held relative
/// to their own size instead (`atol·p/knee + rtol·p`, about 1e-5 of p at the defaults): a
/// fixed 11 Pa would be a large part of a pressure of a few hundred Pa. Measured against the
/// scipy model at 1e-10 on a valve closing at speed that drains both chambers to 4–7 mbar
/// (`python/tests/test_plant_vs_reference.py`): x_p 3.2 µm and p 0.26 bar off without the
/// knee, 0.08 µm and 0.006 bar with it; the test profile, whose lowest pressure is 1.6 bar,
/// takes 2 % more steps, and Fig. 8 (above 15 bar) none.
pub fn tolerances(rtol: f64, p: &ActuatorParams) -> Tolerances<N_STATES> {
    let scales = full_scales(p);
    let knee = Actuator::new(*p).air_knee();
    let mut knees = State::zeros();
    (knees[plant::P_1], knees[plant::P_2]) = (knee, knee);
    Tolerances::new(rtol, State::from_fn(|i, _| rtol * scales[i])).with_knees(knees)
}

/// The plant's integrator: Rodas4P with the condensed linear algebra of [`condensed`].
pub type Solver = Rosenbrock<N_STATES, condensed::PlantLu>;

/// A fresh [`Solver`] with tolerances `tol` and default settings.
pub fn solver(tol: Tolerances<N_STATES>) -> Solver {
    Solver::with_solver(tol, ode::Settings::default())
}

/// The plant parameters held in a store.
pub fn params_of(store: &Store) -> PlantParams {
    PlantParams::from_values(|i| store.real(PARAM_BASE + i))
}

/// The plant during one step, as the integrator sees it: the current follows
/// `i_0 + slope·(t − t_0)`, held constant without input derivatives (`plant.md` "Accuracy").
/// Public so that benchmarks and tests can drive exactly the FMU's step.
pub struct Step<'a> {
    /// The model.
    pub plant: &'a Plant,
    /// Port pressures: warm start in, last solution out.
    pub ports: PortPressures,
    /// Current at `t_0`, A.
    pub i_0: f64,
    /// Current slope, A/s (0: held).
    pub slope: f64,
    /// Start of the step, s.
    pub t_0: f64,
}

impl Step<'_> {
    /// i_v(t) = i_0 + slope·(t − t_0).
    fn current(&self, t: f64) -> f64 {
        self.i_0 + self.slope * (t - self.t_0)
    }
}

impl System<N_STATES> for Step<'_> {
    fn rhs(&mut self, t: f64, x: &State) -> State {
        self.plant.derivatives(x, self.current(t), &mut self.ports)
    }

    /// Analytic ([`Plant::jacobian`]).
    fn jacobian(&mut self, t: f64, x: &State, j: &mut SMatrix<f64, N_STATES, N_STATES>) -> bool {
        self.plant.jacobian(x, self.current(t), &mut self.ports, j);
        true
    }

    fn autonomous(&self) -> bool {
        self.slope == 0.0
    }
}

/// The plant instance: its parameters, continuous state and integrator.
#[derive(Clone, Debug)]
pub struct HydraulicServo {
    plant: Plant,
    x: State,
    /// The outputs that depend on `x` alone, computed whenever `x` changes (a set of the
    /// current in stepComplete then recomputes only the port pressures).
    at_x: StateOutputs,
    ports: PortPressures,
    solver: Solver,
    /// The chambers' excursions beyond the model's validity at the last step's end.
    validity: Validity,
    /// The discrete output `cavitating`: the state's flag at the last event (in Model
    /// Exchange) or communication point (in co-simulation), held in between.
    cavitating: bool,
    /// The Jacobian and sensitivities at the last point asked for: the states, the current
    /// and the port start they were solved from.
    linear: AtPoint<{ 1 + N_STATES + 1 + PortPressures::WORDS }, (Jacobian, Sensitivities)>,
}

impl HydraulicServo {
    /// The continuous state (spec order p_1, p_2, p_C11, p_C12, Q_11, Q_12, v_p, x_p).
    pub fn state(&self) -> &State {
        &self.x
    }

    /// Integrator work so far.
    pub fn solver_stats(&self) -> ode::Stats {
        self.solver.stats()
    }
}

impl Model for HydraulicServo {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn new(store: &Store) -> Self {
        let params = params_of(store);
        let (plant, x) = (Plant::new(params), State::zeros());
        HydraulicServo {
            plant,
            x,
            at_x: plant.state_outputs(&x),
            ports: PortPressures::default(),
            solver: solver(tolerances(store.real(V::TOLERANCE), &params.actuator)),
            validity: Validity::default(),
            cavitating: false,
            linear: AtPoint::default(),
        }
    }

    /// A physical parameter is refused when the parameter set with it fails
    /// [`PlantParams::validate`] for that parameter; x_0 must be inside the stroke.
    fn check_real(&self, store: &Store, vr: usize, value: f64) -> Result<(), String> {
        if let Some(index) = vr.checked_sub(PARAM_BASE) {
            params_of(store).check(index, value)?;
        } else if vr == V::X_0 as usize {
            params_of(store)
                .validate_x0(value)
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// The static equilibrium at x_0 (`plant.md` "Initialisation"); the integrator's relative
    /// tolerance is the parameter `tolerance`, or the master's fmi2SetupExperiment tolerance
    /// when that is smaller ([`Context::tolerance_in_use`]).
    fn initialize(&mut self, store: &mut Store, ctx: &Context, _t0: f64) -> Result<(), String> {
        let p = params_of(store);
        p.validate().map_err(|e| e.to_string())?;
        let x_0 = store.real(V::X_0);
        p.validate_x0(x_0).map_err(|e| e.to_string())?;
        let plant = Plant::new(p);
        let eq = plant
            .equilibrium(x_0)
            .map_err(|e| format!("no static equilibrium at x_0 = {x_0} m: {e}"))?;
        self.plant = plant;
        self.x = eq.state;
        self.at_x = plant.state_outputs(&self.x);
        self.ports = eq.ports;
        let rtol = ctx.tolerance_in_use(store.real(V::TOLERANCE));
        store.set_real(V::TOLERANCE_IN_USE, rtol);
        self.solver = solver(tolerances(rtol, &p.actuator));
        self.validity = Validity::default();
        self.cavitating = self.at_x.cavitating;
        store.set_real(V::K_1, plant.k_1());
        store.set_real(V::I_HOLD, eq.i_hold);
        self.update_outputs(store, 0.0).map_err(|e| e.to_string())
    }

    fn update_outputs(&self, store: &mut Store, _time: f64) -> Result<(), OutputFailure> {
        let x = &self.x;
        // On a copy of the warm start: reading the outputs must not change the trajectory
        // (fmu-plant/tests/accuracy.rs, reading_the_outputs_does_not_change_the_trajectory).
        // The variables der(x), exactly what fmi2GetDerivatives returns (the same solve from
        // the same start), and the port pressures that solve found.
        let mut ports = self.ports;
        let dx = self.plant.derivatives(x, store.real(V::I_V), &mut ports);
        let (p_p, p_r) = (ports.p_p(), ports.p_r());
        for (vr, d) in (V::DER_P_1 as usize..).zip(dx.iter().copied()) {
            store.set_real(vr, d);
        }
        let out = &self.at_x;
        for (vr, i) in STATES {
            store.set_real(vr, x[i]);
        }
        store.set_real(V::P_P, p_p);
        store.set_real(V::P_R, p_r);
        store.set_real(V::F_P, out.f_p);
        store.set_real(V::Q_S, out.q_s);
        store.set_real(V::Q_T, out.q_t);
        store.set_real(V::F_FR, out.f_fr);
        store.set_real(V::PHI, out.phi);
        store.set_real(V::Y_TIP, out.y_tip);
        store.set_boolean(V::CAVITATING, self.cavitating);
        Ok(())
    }

    /// Any finite i_v gives outputs at any state a step reached: the valve clamps it to
    /// ±i_N, the port solves converge (bracketed), and the flows and derivatives are finite
    /// there (`tests/bad_inputs.rs` sets ±1e300 in stepComplete). The master's set of i_v before each step so costs no evaluation of
    /// outputs that the step replaces.
    fn inputs_on_demand(&self) -> bool {
        true
    }

    /// The outputs at a step's end are computed when read: a master reads the states x_p
    /// and v_p (in the store after the step, read without an evaluation), sets i_v, and
    /// steps again. What could fail there cannot: the integrator accepted a finite state,
    /// and at a finite state any finite current gives finite outputs (as for
    /// [`Model::inputs_on_demand`]).
    fn outputs_on_demand(&self) -> bool {
        true
    }

    fn do_step(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        t: f64,
        h: f64,
    ) -> Result<(), StepFailure> {
        let (i_0, slope) = (store.real(V::I_V), store.slope(V::I_V));
        if !(i_0.is_finite() && slope.is_finite()) {
            return Err(StepFailure {
                t_reached: t,
                message: format!("input i_v = {i_0} (slope {slope}) is not finite"),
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
            self.x = x;
            self.at_x = self.plant.state_outputs(&x);
            self.ports = ports;
        }
        self.cavitating = self.at_x.cavitating;
        self.report_cavitation(ctx, time);
        result.map_err(|e| StepFailure {
            t_reached: e.time(),
            message: format!("the integrator stopped: {e}"),
        })
    }

    fn write_state(&self, w: &mut ByteWriter) {
        w.f64s(self.x.as_slice());
        w.f64s(&self.ports.to_words());
        w.bool(self.validity.cavitating);
        w.bool(self.validity.negative);
        w.bool(self.cavitating);
        w.f64s(&self.solver.state().to_words());
    }

    fn read_state(&self, store: &Store, r: &mut ByteReader) -> Result<Self, String> {
        let x: [f64; N_STATES] = r.f64s()?;
        let ports = PortPressures::from_words(r.f64s()?);
        let validity = Validity {
            cavitating: r.bool()?,
            negative: r.bool()?,
        };
        let cavitating = r.bool()?;
        let solver_state = SolverState::from_words(r.f64s()?)?;
        // The port models' slopes may be anything: a non-finite prediction falls back to the
        // solver's own start.
        if !(x.iter().all(|v| v.is_finite()) && ports.p_p().is_finite() && ports.p_r().is_finite())
        {
            return Err("the plant state holds a non-finite value".into());
        }
        // A state taken before initialization has no tolerance in use yet.
        let in_use = store.real(V::TOLERANCE_IN_USE);
        let rtol = if in_use > 0.0 {
            in_use
        } else {
            store.real(V::TOLERANCE)
        };
        let mut solver = solver(tolerances(rtol, &params_of(store).actuator));
        solver.set_state(solver_state);
        let plant = Plant::new(params_of(store));
        let x = State::from_column_slice(&x);
        Ok(HydraulicServo {
            plant,
            x,
            at_x: plant.state_outputs(&x),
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
        self.at_x = self.plant.state_outputs(&self.x);
    }

    /// [`Plant::derivatives`] at the states and i_v. The port solve starts from the port
    /// pressures of the last step (co-simulation), accepted integrator step (Model Exchange)
    /// or initialization: a fixed guess between steps, so within a step the result depends on
    /// the states and i_v alone, and it converges to the same root from any guess.
    fn derivatives(&self, store: &Store, _time: f64, dx: &mut [f64]) -> Result<(), OutputFailure> {
        let mut ports = self.ports;
        let d = self
            .plant
            .derivatives(&self.x, store.real(V::I_V), &mut ports);
        dx.copy_from_slice(d.as_slice());
        Ok(())
    }

    /// The end stops (x_p = 0 and x_p = stroke: contact begins or ends) and the chambers'
    /// cavitation (p_1, p_2 = p_cavitation: the `cavitating` flag changes).
    fn event_indicators(
        &self,
        _store: &Store,
        _time: f64,
        z: &mut [f64],
    ) -> Result<(), OutputFailure> {
        let a = &self.plant.params.actuator;
        let indicators: [f64; EVENT_INDICATORS] = [
            self.x[plant::X_P],
            a.stroke - self.x[plant::X_P],
            self.x[plant::P_1] - a.p_cavitation,
            self.x[plant::P_2] - a.p_cavitation,
        ];
        z.copy_from_slice(&indicators);
        Ok(())
    }

    /// From the analytic Jacobian ([`Plant::jacobian`]) and the outputs' and current's
    /// derivatives ([`Plant::sensitivities`]), both from the same port start as
    /// [`Model::derivatives`].
    fn directional_derivative(
        &self,
        store: &Store,
        _time: f64,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), OutputFailure> {
        let i_v = store.real(V::I_V);
        let values = self
            .x
            .iter()
            .copied()
            .chain([i_v])
            .chain(self.ports.to_words());
        let point = key(store, values);
        let compute = || {
            // One port solve: the sensitivities start from the Jacobian's solution.
            let (mut j, mut ports) = (Jacobian::zeros(), self.ports);
            self.plant.jacobian(&self.x, i_v, &mut ports, &mut j);
            Ok((j, self.plant.sensitivities(&self.x, i_v, &mut ports)))
        };
        let column = |vr: u32| match STATES.iter().position(|&(v, _)| v as u32 == vr) {
            Some(k) => Some(STATES[k].1),
            None => (vr == V::I_V as u32).then_some(N_STATES),
        };
        self.linear.with(point, compute, |(j, s)| {
            contract_rows(
                unknowns,
                knowns,
                seed,
                out,
                |vr| unknown_row(vr, j, s),
                column,
            )
        })
    }

    /// The port pressures at the accepted state become the start of the next steps' port
    /// solves (as after a co-simulation step).
    fn completed_integrator_step(&mut self, store: &Store, _time: f64) {
        let mut ports = self.ports;
        let (p_p, p_r) = self
            .plant
            .port_outputs(&self.x, store.real(V::I_V), &mut ports);
        if p_p.is_finite() && p_r.is_finite() {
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
        self.cavitating = self.at_x.cavitating;
        self.report_cavitation(ctx, time);
        Ok(DiscreteUpdate::default())
    }
}

/// The state outputs and their index in the physics' state.
const STATES: [(V, usize); N_STATES] = [
    (V::P_1, plant::P_1),
    (V::P_2, plant::P_2),
    (V::P_C11, plant::P_C11),
    (V::P_C12, plant::P_C12),
    (V::Q_11, plant::Q_11),
    (V::Q_12, plant::Q_12),
    (V::V_P, plant::V_P),
    (V::X_P, plant::X_P),
];

/// The partial derivatives of unknown `vr` with respect to the eight states and i_v: a state
/// derivative's row of the Jacobian with its current column, a state output's unit row, or a
/// non-state output's row of [`Sensitivities`]; `None` for a variable that is neither.
fn unknown_row(vr: u32, j: &Jacobian, s: &Sensitivities) -> Option<Row> {
    let der = V::DER_P_1 as u32;
    if (der..der + N_STATES as u32).contains(&vr) {
        let i = (vr - der) as usize;
        let mut row = [0.0; N_STATES + 1];
        for (c, r) in row.iter_mut().take(N_STATES).enumerate() {
            *r = j[(i, c)];
        }
        row[N_STATES] = s.di[i];
        return Some(row);
    }
    if let Some(&(_, i)) = STATES.iter().find(|(v, _)| *v as u32 == vr) {
        let mut row = [0.0; N_STATES + 1];
        row[i] = 1.0;
        return Some(row);
    }
    let outputs = [
        (V::P_P, &s.p_p),
        (V::P_R, &s.p_r),
        (V::F_P, &s.f_p),
        (V::Q_S, &s.q_s),
        (V::Q_T, &s.q_t),
        (V::F_FR, &s.f_fr),
        (V::PHI, &s.phi),
        (V::Y_TIP, &s.y_tip),
    ];
    outputs
        .iter()
        .find(|(v, _)| *v as u32 == vr)
        .map(|(_, row)| **row)
}

impl HydraulicServo {
    /// Logs the start and end of each excursion below `p_cavitation` (`plant.md` "Validity")
    /// and, without entrained air, of each excursion below 0 Pa absolute (unphysical).
    fn report_cavitation(&mut self, ctx: &Context, t: f64) {
        let (p_1, p_2) = (self.x[plant::P_1], self.x[plant::P_2]);
        self.validity.update(
            &self.plant.params.actuator,
            "",
            t,
            p_1,
            p_2,
            |severity, message| log(ctx, severity, message),
        );
    }
}

/// Logs a validity change through the host's callback.
fn log(ctx: &Context, severity: Severity, message: std::fmt::Arguments<'_>) {
    match severity {
        Severity::Warning => ctx.warning(message),
        Severity::Event => ctx.event(fmi_export::ffi::fmi2Status::OK, message),
    }
}

fmi_export::export_fmu!(crate::HydraulicServo);

/// The equations this FMU implements, for `documentation/index.html`.
pub const EQUATIONS_HTML: &str = include_str!("equations.html");
