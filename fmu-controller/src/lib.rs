//! `JointSpaceController.fmu`: the paper's model-based joint-space controller
//! (`controller.md`; eqs. 9, 10, 14/15, 20/21) as an FMI 2.0 unit with two faces: Model
//! Exchange (the importer integrates the error integral ż = e, the reference's corners are
//! time events, the law's switches state events) and co-simulation (z advanced by forward
//! Euler on the communication grid, as controller.md specifies). The law, the reference
//! generator and the inverse kinematics live in `servo_physics::control`; this crate holds the
//! variable table, the lazy output evaluation and the integral state.

pub mod variables;

use fmi_export::bytes::{ByteReader, ByteWriter};
use fmi_export::instance::Interface;
use fmi_export::partials::{contract_rows, key, AtPoint};
use fmi_export::{
    Context, DefaultExperiment, DiscreteUpdate, Model, ModelInfo, OutputFailure, StepFailure, Store,
};
use law_fmu::FLOW_VELOCITY;
use nalgebra::SVector;
use servo_physics::control::{
    advance_integral, evaluate_reference, next_corner, to_joint, JointSpaceLaw, JointTrajectory,
    LawOutput, Profile, ReferenceParams, Space, Trajectory,
};
use servo_physics::mechanism::beam::Beam;
use servo_physics::PlantParams;
use std::sync::OnceLock;
use variables::{EVENT_INDICATORS, LAW, REFERENCE, REFERENCE_SPACE, V};

/// The controller FMU's static description.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
        model_name: "JointSpaceController",
        model_identifier: "JointSpaceController",
        description: "Model-based joint-space controller for electrohydraulic servos: inverse \
                      kinematics, reference generator and four-quadrant valve inversion from \
                      position and velocity feedback (Davliakos & Papadopoulos, eqs. 14/15, 20/21)",
        version: env!("CARGO_PKG_VERSION"),
        can_interpolate_inputs: false,
        enumerations: &[FLOW_VELOCITY, REFERENCE, REFERENCE_SPACE],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 1e-3,
            tolerance: None,
        },
        variables: variables::all(),
        log_categories: &[],
        structured_names: false,
        model_exchange: true,
        event_indicators: EVENT_INDICATORS,
        directional_derivatives: true,
        output_derivatives: false,
    })
}

/// The controller's model of the plant, as set in the store.
fn model_of(store: &Store) -> PlantParams {
    LAW.model(store)
}

/// The law of the 1-dof servo: one actuator on the beam (the N = 1 case of the joint-space
/// law).
type Law = JointSpaceLaw<1, Beam>;

/// The law for the controller's model `p`.
fn law_of(p: &PlantParams) -> Law {
    Law::new(p.actuator, Beam::new(&p.beam, p.actuator.stroke))
}

fn profile(store: &Store) -> Option<Profile> {
    match store.integer(V::REFERENCE) {
        2 => Some(Profile::Hold),
        3 => Some(Profile::Step),
        4 => Some(Profile::Quintic),
        5 => Some(Profile::Sine),
        _ => None, // 1 = external
    }
}

fn space(store: &Store) -> Space {
    match store.integer(V::SPACE) {
        2 => Space::Beam,
        3 => Space::Tip,
        _ => Space::Joint,
    }
}

fn reference_params(store: &Store) -> ReferenceParams {
    ReferenceParams {
        t_start: store.real(V::T_START),
        duration: store.real(V::DURATION),
        x_start: store.real(V::X_START),
        x_end: store.real(V::X_END),
        amplitude: store.real(V::AMPLITUDE),
        frequency: store.real(V::FREQUENCY),
    }
}

/// The arguments of the law at one instant.
struct LawPoint {
    reference: Trajectory,
    settings: servo_physics::control::LawSettings,
    joint: JointTrajectory<1>,
    q: SVector<f64, 1>,
    qd: SVector<f64, 1>,
    z: SVector<f64, 1>,
}

/// The controller instance: its model of the plant and the error integral z.
#[derive(Clone, Debug)]
pub struct JointSpaceController {
    law: Law,
    /// The model's load lever r_3 (tip-space references).
    r_3: f64,
    /// z = ∫e dt of the corrected law (controller.md, "Flow velocity").
    z: f64,
    /// Inside a saturation episode (its warning has been logged).
    saturated: bool,
    /// Model Exchange: the discrete output `saturated` is held between events
    /// ([`JointSpaceController::held`]); in co-simulation it follows the inputs.
    model_exchange: bool,
    /// The `saturated` output at the last event (Model Exchange).
    held: bool,
    /// The partial derivatives at the last point asked for (time, z and the inputs).
    linear: AtPoint<8, [[f64; 6]; 6]>,
    /// The law at the last point evaluated.
    evaluated: AtPoint<8, (Trajectory, LawOutput<1>)>,
    /// The generator's joint reference at the last time asked for (the inputs set at a
    /// communication point meet the reference the step to it checked).
    generated: AtPoint<2, Trajectory>,
}

impl JointSpaceController {
    /// The joint-space reference at time `t` (generator or external inputs).
    fn reference(&self, store: &Store, t: f64) -> Result<Trajectory, String> {
        let Some(profile) = profile(store) else {
            return Ok(Trajectory {
                x: store.real(V::X_DES),
                v: store.real(V::V_DES),
                a: store.real(V::A_DES),
            });
        };
        let compute = || {
            let task = evaluate_reference(profile, &reference_params(store), t);
            to_joint(&self.law.mechanism, self.r_3, space(store), task)
        };
        self.generated.with(key(store, [t]), compute, |r| Ok(*r))
    }

    /// The law's arguments at time `t` with the inputs in `store`.
    fn law_point(&self, store: &Store, t: f64) -> Result<LawPoint, String> {
        let reference = self.reference(store, t)?;
        let one = |v: f64| SVector::<f64, 1>::new(v);
        Ok(LawPoint {
            reference,
            settings: LAW.settings(store),
            joint: JointTrajectory {
                x: one(reference.x),
                v: one(reference.v),
                a: one(reference.a),
            },
            q: one(store.real(V::X_P)),
            qd: one(store.real(V::V_P)),
            z: one(self.z),
        })
    }

    /// The law at time `t` with the inputs in `store`.
    /// Computed once per point (time, z, the inputs and the parameters): the outputs, the
    /// derivative and the event indicators of one point share it.
    fn evaluate(&self, store: &Store, t: f64) -> Result<(Trajectory, LawOutput<1>), String> {
        let compute = || {
            let p = self.law_point(store, t)?;
            let out = self
                .law
                .evaluate(&mut (), &p.settings, &p.q, &p.qd, &p.joint, &p.z)?;
            Ok((p.reference, out))
        };
        self.evaluated
            .with(self.point(store, t), compute, |v| Ok(*v))
    }

    /// The key of the point at time `t`: time, z and the inputs ([`KNOWNS`]).
    fn point(&self, store: &Store, t: f64) -> [u64; 8] {
        let [_, a, b, c, d, e] = KNOWNS.map(|v| store.real(v));
        key(store, [t, self.z, a, b, c, d, e])
    }

    /// The partial derivatives of [`UNKNOWNS`] with respect to [`KNOWNS`] at time `t`: the
    /// law's ([`JointSpaceLaw::partials`]: analytic through the law, the beam's own terms by
    /// one central difference) through the reference's
    /// ([`JointSpaceController::reference_partials`]).
    fn partials(&self, store: &Store, time: f64) -> Result<[[f64; 6]; 6], OutputFailure> {
        use servo_physics::control::{WRT_A_REF, WRT_Q, WRT_QD, WRT_V_REF, WRT_X_REF, WRT_Z};
        let p = self.law_point(store, time)?;
        let (_, law) = self.evaluate(store, time)?;
        let d = self
            .law
            .partials(&mut (), &p.settings, &p.q, &p.qd, &p.joint, &law)?;
        let r = Self::reference_partials(store);
        // A row over [z, x_p, v_p, x_des, v_des, a_des] from the law's blocks.
        let through = |blocks: &[nalgebra::SMatrix<f64, 1, 1>; 6]| -> [f64; 6] {
            let b = |w: usize| blocks[w][(0, 0)];
            let des =
                |c: usize| b(WRT_X_REF) * r[0][c] + b(WRT_V_REF) * r[1][c] + b(WRT_A_REF) * r[2][c];
            [b(WRT_Z), b(WRT_Q), b(WRT_QD), des(0), des(1), des(2)]
        };
        let e = [0.0, -1.0, 0.0, r[0][0], r[0][1], r[0][2]];
        Ok([
            through(&d.di),
            through(&d.df),
            e,
            [0.0, 0.0, 0.0, r[0][0], r[0][1], r[0][2]],
            [0.0, 0.0, 0.0, r[1][0], r[1][1], r[1][2]],
            [0.0, 0.0, 0.0, r[2][0], r[2][1], r[2][2]],
        ])
    }

    /// The error integral z.
    pub fn integral(&self) -> f64 {
        self.z
    }

    /// `∂(x_ref, v_ref, a_ref)/∂(x_des, v_des, a_des)` of the joint reference: zero for the
    /// generator's profiles, the identity for the external reference (joint space: the
    /// inputs are the reference itself, whatever `reference_space` says).
    fn reference_partials(store: &Store) -> [[f64; 3]; 3] {
        if profile(store).is_some() {
            [[0.0; 3]; 3]
        } else {
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        }
    }
}

/// The Knowns of the directional derivatives: the state z and the five Real inputs.
const KNOWNS: [V; 6] = [V::Z, V::X_P, V::V_P, V::X_DES, V::V_DES, V::A_DES];

/// The unknowns with partial derivatives, in row order (der(z) is e).
const UNKNOWNS: [V; 6] = [V::I_V, V::F_CMD, V::E, V::X_REF, V::V_REF, V::A_REF];

impl Model for JointSpaceController {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn new(store: &Store) -> Self {
        let p = model_of(store);
        JointSpaceController {
            law: law_of(&p),
            r_3: p.beam.r_3,
            z: 0.0,
            saturated: false,
            model_exchange: false,
            held: false,
            linear: AtPoint::default(),
            evaluated: AtPoint::default(),
            generated: AtPoint::default(),
        }
    }

    fn use_interface(&mut self, interface: Interface) {
        self.model_exchange = interface == Interface::ModelExchange;
    }

    fn check_real(&self, store: &Store, vr: usize, value: f64) -> Result<(), String> {
        LAW.check_real::<PlantParams>(store, vr, value)
    }

    /// Builds the model from the parameters and checks the reference is reachable.
    fn initialize(&mut self, store: &mut Store, _ctx: &Context, t0: f64) -> Result<(), String> {
        let p = model_of(store);
        p.validate().map_err(|e| format!("controller model: {e}"))?;
        let rp = reference_params(store);
        rp.validate()
            .map_err(|(name, why)| format!("{name}: {why}"))?;
        self.law = law_of(&p);
        self.r_3 = p.beam.r_3;
        self.z = 0.0;
        self.saturated = false;
        self.held = false;
        // The end points must be reachable; a sine that leaves reach later is discarded at the
        // step where it does (the run may well end before).
        if profile(store).is_some() {
            for (name, x) in [("x_start", rp.x_start), ("x_end", rp.x_end)] {
                let at_rest = Trajectory { x, v: 0.0, a: 0.0 };
                to_joint(&self.law.mechanism, p.beam.r_3, space(store), at_rest)
                    .map_err(|e| format!("{name} = {x} is not reachable: {e}"))?;
            }
        }
        self.held = self.evaluate(store, t0)?.1.saturated();
        self.update_outputs(store, t0).map_err(|e| e.to_string())
    }

    /// i_v and the other outputs from the inputs just set (direct feedthrough, lazily);
    /// `Err` when the reference is not reachable at `time`.
    fn update_outputs(&self, store: &mut Store, time: f64) -> Result<(), OutputFailure> {
        let (reference, out) = self.evaluate(store, time)?;
        store.set_real(V::I_V, out.i_v[0]);
        store.set_real(V::X_REF, reference.x);
        store.set_real(V::V_REF, reference.v);
        store.set_real(V::A_REF, reference.a);
        store.set_real(V::E, out.e[0]);
        store.set_real(V::F_CMD, out.force[0]);
        let saturated = if self.model_exchange {
            self.held
        } else {
            out.saturated()
        };
        store.set_boolean(V::SATURATED, saturated);
        store.set_real(V::Z, self.z);
        store.set_real(V::DER_Z, out.e[0]);
        Ok(())
    }

    /// z ← z + e(t)·h: forward Euler of ż = e ([`Model::derivatives`]) on the communication
    /// grid; a warning once per saturation episode.
    fn do_step(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        t: f64,
        h: f64,
    ) -> Result<(), StepFailure> {
        let inputs = [V::X_P, V::V_P, V::X_DES, V::V_DES, V::A_DES].map(|v| store.real(v));
        if inputs.iter().any(|x| !x.is_finite()) {
            return Err(StepFailure {
                t_reached: t,
                message: format!("an input is not finite: {inputs:?}"),
            });
        }
        let (_, out) = self.evaluate(store, t).map_err(|message| StepFailure {
            t_reached: t,
            message,
        })?;
        let what = if out.force_saturated {
            "the force demand exceeds what the actuator can make"
        } else {
            "|i_v| is clamped to i_max"
        };
        let detail = format_args!(
            "{what} (F = {:.1} N, i_v = {:.3} mA)",
            out.force[0],
            out.i_v[0] * 1e3
        );
        // The outputs at t + h follow on demand (`outputs_on_demand`): what can fail there is
        // the reference, checked here before the step is taken.
        let end = self.reference(store, t + h);
        let finite = end.map(|r| [r.x, r.v, r.a].iter().all(|x| x.is_finite()));
        law_fmu::reference_at_step_end(t, h, finite)?;
        law_fmu::warn_saturation(ctx, &mut self.saturated, out.saturated(), t, detail);
        self.z = advance_integral(&SVector::<f64, 1>::new(self.z), &out.e, h)[0];
        Ok(())
    }

    /// The law at t + h is evaluated when it is first needed: a master sets the new
    /// feedback before it reads i_v, so the end point's evaluation with the old feedback
    /// would be wasted. `do_step` checks the reference at t + h; with it finite and the
    /// inputs and z finite, the law's outputs are.
    fn outputs_on_demand(&self) -> bool {
        true
    }

    fn write_state(&self, w: &mut ByteWriter) {
        w.f64(self.z);
        w.bool(self.saturated);
        w.bool(self.held);
    }

    fn read_state(&self, store: &Store, r: &mut ByteReader) -> Result<Self, String> {
        let z = r.f64()?;
        let saturated = r.bool()?;
        let held = r.bool()?;
        if !z.is_finite() {
            return Err("the controller state holds a non-finite integral".into());
        }
        let p = model_of(store);
        Ok(JointSpaceController {
            law: law_of(&p),
            r_3: p.beam.r_3,
            z,
            saturated,
            model_exchange: self.model_exchange,
            held,
            linear: AtPoint::default(),
            evaluated: AtPoint::default(),
            generated: AtPoint::default(),
        })
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x[0] = self.z;
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.z = x[0];
    }

    /// ż = e = x_ref(t) − x_p (controller.md "Flow velocity").
    fn derivatives(&self, store: &Store, time: f64, dx: &mut [f64]) -> Result<(), OutputFailure> {
        dx[0] = self.evaluate(store, time)?.1.e[0];
        Ok(())
    }

    /// From [`JointSpaceController::partials`], computed once per point.
    fn directional_derivative(
        &self,
        store: &Store,
        time: f64,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), OutputFailure> {
        let point = self.point(store, time);
        let compute = || self.partials(store, time);
        let column = |vr: u32| KNOWNS.iter().position(|k| *k as u32 == vr);
        self.linear.with(point, compute, |d| {
            let row = |vr: u32| {
                let vr = if vr == V::DER_Z as u32 {
                    V::E as u32
                } else {
                    vr
                };
                UNKNOWNS.iter().position(|u| *u as u32 == vr).map(|r| d[r])
            };
            contract_rows(unknowns, knowns, seed, out, row, column)
        })
    }

    /// The law's switches: the inversion's quadrant, force and current saturation.
    fn event_indicators(
        &self,
        store: &Store,
        time: f64,
        z: &mut [f64],
    ) -> Result<(), OutputFailure> {
        let (_, out) = self.evaluate(store, time)?;
        out.switching(store.real(V::I_MAX), z);
        Ok(())
    }

    /// `saturated` follows the law (a warning once per episode); the next time event is the
    /// reference's next corner (the step, the quintic's start and end, the sine's start).
    fn update_discrete_states(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        time: f64,
    ) -> Result<DiscreteUpdate, String> {
        let (_, out) = self.evaluate(store, time)?;
        self.held = out.saturated();
        let detail = format_args!("i_v = {:.3} mA", out.i_v[0] * 1e3);
        law_fmu::warn_saturation(ctx, &mut self.saturated, self.held, time, detail);
        let next_event_time =
            profile(store).and_then(|p| next_corner(p, &reference_params(store), time));
        Ok(DiscreteUpdate {
            values_of_continuous_states_changed: false,
            next_event_time,
        })
    }
}

fmi_export::export_fmu!(crate::JointSpaceController);

/// The equations this FMU implements, for `documentation/index.html`.
pub const EQUATIONS_HTML: &str = include_str!("equations.html");
