//! `StewartController.fmu`: the paper's model-based joint-space controller for the
//! electrohydraulic Stewart platform (`stewart.md` "Controller": eq. 14 for n = 6) as an FMI
//! 2.0 unit with a Model Exchange and a co-simulation face, as `JointSpaceController.fmu`: the
//! six error integrals are its continuous states (ż_k = e_k), the reference's corners time
//! events and the law's switches state events. The law is
//! `servo_physics::control::JointSpaceLaw` on the platform mechanism — the same law as
//! `JointSpaceController.fmu`, with six actuators; this crate holds the variable table, the
//! task-space reference, the error integrals and the pose estimate that warm-starts the
//! forward kinematics.

pub mod variables;

use fmi_export::bytes::{ByteReader, ByteWriter};
use fmi_export::instance::Interface;
use fmi_export::partials::{contract, key, AtPoint};
use fmi_export::{
    Context, DefaultExperiment, DiscreteUpdate, Model, ModelInfo, OutputFailure, StepFailure, Store,
};
use law_fmu::FLOW_VELOCITY;
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};
use servo_physics::control::{
    evaluate_reference, next_corner, JointSpaceLaw, JointTrajectory, LawOutput, Profile,
    ReferenceParams,
};
use servo_physics::mechanism::stewart::{Platform, Pose, TaskTrajectory, LEGS};
use servo_physics::StewartParams;
use std::sync::OnceLock;
use variables::{
    vr, Array, COORDINATE_PARAMS, ESTIMATE, EVENT_INDICATORS, LAW, POSE_INPUTS, TASK_REFERENCE, V,
};

/// The controller FMU's static description.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
        model_name: "StewartController",
        model_identifier: "StewartController",
        description: "Model-based joint-space controller for the electrohydraulic Stewart platform: forward \
                      kinematics from the six leg displacements, the joint-space model M, V, G, the task-space \
                      reference by inverse kinematics and each leg's four-quadrant valve inversion (Davliakos & \
                      Papadopoulos, eq. 14 for n = 6)",
        version: env!("CARGO_PKG_VERSION"),
        can_interpolate_inputs: false,
        enumerations: &[FLOW_VELOCITY, TASK_REFERENCE],
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 1e-3, tolerance: None },
        variables: variables::all(),
        log_categories: &[],
        structured_names: true,
        model_exchange: true,
        event_indicators: EVENT_INDICATORS,
        directional_derivatives: true,
        output_derivatives: false,
    })
}

/// The controller's model of the plant, as set in the store.
fn model_of(store: &Store) -> StewartParams {
    LAW.model(store)
}

/// The law for six legs on the platform.
type Law = JointSpaceLaw<LEGS, Platform>;

fn law_of(p: &StewartParams) -> Law {
    Law::new(p.actuator, Platform::new(&p.platform, p.actuator.stroke))
}

/// The generator's profile (`None`: external).
fn profile(store: &Store) -> Option<Profile> {
    match store.integer(V::REFERENCE) {
        2 => Some(Profile::Hold),
        3 => Some(Profile::Quintic),
        4 => Some(Profile::Sine),
        _ => None,
    }
}

/// The generator's parameters of coordinate `c` (x, y, z, roll, pitch, yaw).
fn coordinate(store: &Store, c: usize) -> ReferenceParams {
    ReferenceParams {
        t_start: store.real(V::T_START),
        duration: store.real(V::DURATION),
        x_start: store.real(COORDINATE_PARAMS[0][c]),
        x_end: store.real(COORDINATE_PARAMS[1][c]),
        amplitude: store.real(COORDINATE_PARAMS[2][c]),
        frequency: store.real(V::FREQUENCY),
    }
}

/// The generated task trajectory at `t`: each coordinate's profile with its exact rates.
fn generated(store: &Store, profile: Profile, t: f64) -> TaskTrajectory {
    let mut task = TaskTrajectory::default();
    for c in 0..6 {
        let r = evaluate_reference(profile, &coordinate(store, c), t);
        (task.pose[c], task.rate[c], task.accel[c]) = (r.x, r.v, r.a);
    }
    task
}

/// The task trajectory at `t` (generator or external inputs).
fn task(store: &Store, t: f64) -> TaskTrajectory {
    match profile(store) {
        Some(p) => generated(store, p, t),
        None => {
            let read = |row: &[V; 6]| row.map(|v| store.real(v));
            TaskTrajectory {
                pose: read(&POSE_INPUTS[0]),
                rate: read(&POSE_INPUTS[1]),
                accel: read(&POSE_INPUTS[2]),
            }
        }
    }
}

/// Times at which a generated trajectory is checked against the workspace at initialization:
/// the start, 201 points through the quintic and one just after it (its end pose, even when
/// the duration is below the resolution of `t_start`), 400 through one period of the sines.
fn sample_times(store: &Store, profile: Profile) -> Vec<f64> {
    let t_start = store.real(V::T_START);
    match profile {
        Profile::Hold | Profile::Step => vec![t_start],
        Profile::Quintic => {
            let duration = store.real(V::DURATION);
            let t_end = t_start + duration;
            let after = t_end + t_end.abs().max(1.0) * 4.0 * f64::EPSILON;
            (0..=200)
                .map(|k| t_start + duration * k as f64 / 200.0)
                .chain([after])
                .collect()
        }
        Profile::Sine => {
            let f = store.real(V::FREQUENCY);
            if f > 0.0 {
                (0..400).map(|k| t_start + k as f64 / (400.0 * f)).collect()
            } else {
                vec![t_start]
            }
        }
    }
}

/// The controller instance: its model, the legs' error integrals and the last pose estimate.
#[derive(Clone, Debug)]
pub struct StewartController {
    law: Law,
    /// z_k = ∫e_k dt of the corrected law.
    z: Vector6<f64>,
    /// The pose estimated at the last communication point: the warm start of the forward
    /// kinematics.
    pose: Pose,
    /// Inside a saturation episode (its warning has been logged).
    saturated: bool,
    /// Model Exchange: `saturated` is held between events ([`StewartController::held`]).
    model_exchange: bool,
    /// The `saturated` output at the last event (Model Exchange).
    held: bool,
    /// The partial derivatives ([`StewartController::partials`]) at the last point asked
    /// for: time, then the Knowns' values.
    linear: AtPoint<{ 2 + KNOWNS }, Partials>,
    /// The law at the last point evaluated.
    evaluated: AtPoint<{ 2 + KNOWNS }, Evaluation>,
    /// The generator's task and joint references at the last time asked for (the legs set at
    /// a communication point meet the reference the step to it checked).
    generated: AtPoint<2, (TaskTrajectory, JointTrajectory<LEGS>)>,
}

/// The Knowns of the directional derivatives, in column order: z[k], x_p[k], v_p[k] (six
/// each), then the 18 task inputs (pose, rates, accelerations: [`POSE_INPUTS`]).
const KNOWNS: usize = 36;
/// The unknowns with partial derivatives, in row order: i_v[k], F_cmd[k], e[k] (= der(z[k])),
/// x_ref[k], pose_ref[c], the estimate (six each).
const UNKNOWNS: usize = 36;
const TASK: usize = 18;

/// ∂unknowns/∂Knowns, rows and columns as [`UNKNOWNS`], [`KNOWNS`].
type Partials = SMatrix<f64, UNKNOWNS, KNOWNS>;

/// Column of Known `vr` ([`KNOWNS`]) and row of unknown `vr` ([`UNKNOWNS`]), from one table
/// by value reference (every directional derivative looks each of them up).
fn lookup(vr: u32) -> (Option<usize>, Option<usize>) {
    static TABLE: OnceLock<Vec<(Option<usize>, Option<usize>)>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let mut table = vec![(None, None); variables::N_VARIABLES];
        let columns = [Array::Z, Array::XP, Array::VP];
        for c in 0..18 {
            table[variables::vr(columns[c / 6], c % 6)].0 = Some(c);
        }
        for (c, v) in POSE_INPUTS.iter().flatten().enumerate() {
            table[*v as usize].0 = Some(18 + c);
        }
        let rows = [
            Array::IV,
            Array::FCmd,
            Array::E,
            Array::XRef,
            Array::PoseRef,
        ];
        for r in 0..30 {
            table[variables::vr(rows[r / 6], r % 6)].1 = Some(r);
        }
        for k in 0..6 {
            table[variables::vr(Array::DerZ, k)].1 = Some(12 + k);
        }
        for (c, v) in ESTIMATE.iter().enumerate() {
            table[*v as usize].1 = Some(30 + c);
        }
        table
    });
    table.get(vr as usize).copied().unwrap_or((None, None))
}

/// Column of Known `vr` ([`KNOWNS`]).
fn known_column(vr: u32) -> Option<usize> {
    lookup(vr).0
}

/// Row of unknown `vr` ([`UNKNOWNS`]).
fn unknown_row(vr: u32) -> Option<usize> {
    lookup(vr).1
}

/// What one evaluation gives.
#[derive(Clone, Copy, Debug)]
struct Evaluation {
    task: TaskTrajectory,
    reference: JointTrajectory<LEGS>,
    out: LawOutput<LEGS>,
    pose: Pose,
}

impl StewartController {
    /// The law at time `t` with the inputs in `store`, forward kinematics warm-started from the
    /// last estimate. A reference out of reach is refused; legs whose forward kinematics does
    /// not converge, or whose Jacobian is near-singular, are a discard (`stewart.md`).
    /// Computed once per point (time, the integrals, the inputs and the parameters): the
    /// outputs, derivatives and event indicators of one point share it.
    fn evaluate(&self, store: &Store, t: f64) -> Result<Evaluation, OutputFailure> {
        let point = key(store, std::iter::once(t).chain(self.knowns(store)));
        self.evaluated
            .with(point, || self.evaluate_afresh(store, t), |e| Ok(*e))
    }

    /// The task reference at time `t` and its joint-space image; out of reach is refused. A
    /// generated one is kept by time (a step checks the one at its end, the next point's set
    /// uses it).
    fn reference(
        &self,
        store: &Store,
        t: f64,
    ) -> Result<(TaskTrajectory, JointTrajectory<LEGS>), String> {
        let compute = || {
            let task = task(store, t);
            let joint = self
                .law
                .mechanism
                .joint_trajectory(&task)
                .map_err(|e| format!("the reference at t = {t} s is out of reach: {e}"))?;
            Ok((task, joint))
        };
        if profile(store).is_none() {
            return compute();
        }
        self.generated.with(key(store, [t]), compute, |r| Ok(*r))
    }

    /// [`StewartController::evaluate`] without the kept value.
    fn evaluate_afresh(&self, store: &Store, t: f64) -> Result<Evaluation, OutputFailure> {
        let (task, reference) = self.reference(store, t)?;
        let q = Vector6::from_fn(|k, _| store.real(vr(Array::XP, k)));
        let qd = Vector6::from_fn(|k, _| store.real(vr(Array::VP, k)));
        let mut pose = self.pose;
        let out = self
            .law
            .evaluate(
                &mut pose,
                &LAW.settings(store),
                &q,
                &qd,
                &reference,
                &self.z,
            )
            .map_err(OutputFailure::Discard)?;
        Ok(Evaluation {
            task,
            reference,
            out,
            pose,
        })
    }

    /// The partial derivatives of every unknown with respect to every Known at time `t`
    /// ([`UNKNOWNS`] × [`KNOWNS`]): the law's ([`JointSpaceLaw::partials`]: analytic through
    /// the law and the inversions, the platform's joint-space model by central differences)
    /// through the external reference's inverse kinematics
    /// ([`Platform::joint_trajectory_partials`]; a generated reference depends on time
    /// alone), and the estimate's as the inverse of [`Platform::pose_jacobian`].
    fn partials(&self, store: &Store, t: f64) -> Result<Partials, OutputFailure> {
        use servo_physics::control::{WRT_A_REF, WRT_Q, WRT_QD, WRT_V_REF, WRT_X_REF, WRT_Z};
        let Evaluation {
            task,
            reference,
            out,
            mut pose,
        } = self.evaluate(store, t)?;
        let platform = &self.law.mechanism;
        let q = Vector6::from_fn(|k, _| store.real(vr(Array::XP, k)));
        let qd = Vector6::from_fn(|k, _| store.real(vr(Array::VP, k)));
        let estimate = pose.displacement(platform.z_home);
        let law = self
            .law
            .partials(&mut pose, &LAW.settings(store), &q, &qd, &reference, &out)
            .map_err(OutputFailure::Discard)?;
        let r = match profile(store) {
            Some(_) => SMatrix::<f64, TASK, TASK>::zeros(),
            None => platform
                .joint_trajectory_partials(&task)
                .map_err(OutputFailure::Discard)?,
        };
        let (r_x, r_v, r_a) = (
            r.fixed_rows::<6>(0).into_owned(),
            r.fixed_rows::<6>(6).into_owned(),
            r.fixed_rows::<6>(12).into_owned(),
        );
        let mut d = Partials::zeros();
        for (row, blocks) in [(0, &law.di), (6, &law.df)] {
            d.fixed_view_mut::<6, 6>(row, 0).copy_from(&blocks[WRT_Z]);
            d.fixed_view_mut::<6, 6>(row, 6).copy_from(&blocks[WRT_Q]);
            d.fixed_view_mut::<6, 6>(row, 12).copy_from(&blocks[WRT_QD]);
            let task_columns =
                blocks[WRT_X_REF] * r_x + blocks[WRT_V_REF] * r_v + blocks[WRT_A_REF] * r_a;
            d.fixed_view_mut::<6, TASK>(row, 18)
                .copy_from(&task_columns);
        }
        // e = x_ref − x_p; x_ref; the task reference (the external pose itself).
        d.fixed_view_mut::<6, 6>(12, 6)
            .copy_from(&-Matrix6::identity());
        d.fixed_view_mut::<6, TASK>(12, 18).copy_from(&r_x);
        d.fixed_view_mut::<6, TASK>(18, 18).copy_from(&r_x);
        if profile(store).is_none() {
            d.fixed_view_mut::<6, 6>(24, 18)
                .copy_from(&Matrix6::identity());
        }
        let legs = platform.legs(&Pose::from_displacement(&estimate, platform.z_home));
        let inverse = platform
            .pose_jacobian(&legs, &estimate)
            .try_inverse()
            .ok_or_else(|| {
                OutputFailure::Discard("the leg Jacobian of the estimate is singular".into())
            })?;
        d.fixed_view_mut::<6, 6>(30, 6).copy_from(&inverse);
        Ok(d)
    }

    /// The values of the Knowns in column order ([`KNOWNS`]).
    fn knowns(&self, store: &Store) -> [f64; KNOWNS] {
        std::array::from_fn(|c| match c {
            0..=5 => self.z[c],
            6..=11 => store.real(vr(Array::XP, c - 6)),
            12..=17 => store.real(vr(Array::VP, c - 12)),
            _ => store.real(POSE_INPUTS[(c - 18) / 6][(c - 18) % 6]),
        })
    }

    /// The error integrals.
    pub fn integrals(&self) -> Vector6<f64> {
        self.z
    }

    /// The last pose estimate.
    pub fn pose(&self) -> Pose {
        self.pose
    }
}

impl Model for StewartController {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn new(store: &Store) -> Self {
        let p = model_of(store);
        let law = law_of(&p);
        let pose = Pose::home(law.mechanism.z_home);
        StewartController {
            law,
            z: Vector6::zeros(),
            pose,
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
        LAW.check_real::<StewartParams>(store, vr, value)
    }

    /// Builds the model, checks the generated reference against the workspace and starts
    /// the pose estimate at the reference's start.
    fn initialize(&mut self, store: &mut Store, _ctx: &Context, t0: f64) -> Result<(), String> {
        let p = model_of(store);
        p.validate().map_err(|e| format!("controller model: {e}"))?;
        self.law = law_of(&p);
        self.z = Vector6::zeros();
        self.saturated = false;
        let platform = &self.law.mechanism;
        if let Some(profile) = profile(store) {
            for t in sample_times(store, profile) {
                platform
                    .joint_trajectory(&generated(store, profile, t))
                    .map_err(|e| {
                        format!("the generated reference leaves the workspace at t = {t} s: {e}")
                    })?;
            }
        }
        // The estimate starts where the measured legs say, from home.
        let q = Vector6::from_fn(|k, _| store.real(vr(Array::XP, k)));
        let home = Pose::home(platform.z_home);
        self.pose = platform.forward(&q, &home).unwrap_or(home);
        self.held = self
            .evaluate(store, t0)
            .map_err(|e| e.to_string())?
            .out
            .saturated();
        self.update_outputs(store, t0).map_err(|e| e.to_string())
    }

    /// The outputs from the inputs just set (direct feedthrough); `Err` when the reference is
    /// out of reach or the forward kinematics fails.
    fn update_outputs(&self, store: &mut Store, time: f64) -> Result<(), OutputFailure> {
        let Evaluation {
            task,
            reference,
            out,
            pose,
        } = self.evaluate(store, time)?;
        for k in 0..LEGS {
            store.set_real(vr(Array::PoseRef, k), task.pose[k]);
            store.set_real(vr(Array::IV, k), out.i_v[k]);
            store.set_real(vr(Array::E, k), out.e[k]);
            store.set_real(vr(Array::XRef, k), reference.x[k]);
            store.set_real(vr(Array::FCmd, k), out.force[k]);
            store.set_real(vr(Array::Z, k), self.z[k]);
            store.set_real(vr(Array::DerZ, k), out.e[k]);
        }
        let saturated = if self.model_exchange {
            self.held
        } else {
            out.saturated()
        };
        store.set_boolean(V::SATURATED, saturated);
        for (v, value) in ESTIMATE
            .iter()
            .zip(pose.displacement(self.law.mechanism.z_home))
        {
            store.set_real(*v, value);
        }
        Ok(())
    }

    /// z ← z + e(t)·h with the errors of the law at t (forward Euler on the communication
    /// grid); the estimate at t becomes the next warm start; a warning once per saturation
    /// episode. The outputs at t + h follow on demand ([`Model::outputs_on_demand`]): what
    /// could fail there, the reference at t + h, is checked first.
    fn do_step(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        t: f64,
        h: f64,
    ) -> Result<(), StepFailure> {
        let failed = |message: String| StepFailure {
            t_reached: t,
            message,
        };
        let ev = self.evaluate(store, t).map_err(|f| failed(f.to_string()))?;
        let e = ev.out.e;
        if !e.iter().all(|v| v.is_finite()) {
            return Err(failed(format!(
                "a leg error is not finite: {:?}",
                e.as_slice()
            )));
        }
        let finite = self
            .reference(store, t + h)
            .map(|(_, r)| r.x.iter().chain(&r.v).chain(&r.a).all(|v| v.is_finite()));
        law_fmu::reference_at_step_end(t, h, finite)?;
        let d = ev.pose.displacement(self.law.mechanism.z_home);
        self.pose = Pose::from_displacement(&d, self.law.mechanism.z_home);
        let i = ev.out.i_v * 1e3;
        law_fmu::warn_saturation(
            ctx,
            &mut self.saturated,
            ev.out.saturated(),
            t,
            format_args!("a leg is saturated (i_v = {:.3?} mA)", i.as_slice()),
        );
        self.z += e * h;
        Ok(())
    }

    /// The law at t + h is evaluated when first needed: a master sets the new legs before it
    /// reads the currents, so the end point's evaluation with the old legs would be wasted.
    /// `do_step` checks the reference at t + h; the legs are those whose pose was found at
    /// t, and with the reference, the legs and z finite the law's outputs are.
    fn outputs_on_demand(&self) -> bool {
        true
    }

    fn write_state(&self, w: &mut ByteWriter) {
        w.f64s(self.z.as_slice());
        w.f64s(self.pose.p.as_slice());
        w.f64s(self.pose.r.as_slice());
        w.bool(self.saturated);
        w.bool(self.held);
    }

    fn read_state(&self, store: &Store, r: &mut ByteReader) -> Result<Self, String> {
        let z: [f64; 6] = r.f64s()?;
        let p: [f64; 3] = r.f64s()?;
        let rot: [f64; 9] = r.f64s()?;
        let saturated = r.bool()?;
        let held = r.bool()?;
        if !(z.iter().chain(&p).chain(&rot).all(|v| v.is_finite())) {
            return Err("the controller state holds a non-finite value".into());
        }
        let pose = Pose {
            p: Vector3::from(p),
            r: Matrix3::from_column_slice(&rot),
        };
        Ok(StewartController {
            law: law_of(&model_of(store)),
            z: Vector6::from(z),
            pose,
            saturated,
            model_exchange: self.model_exchange,
            held,
            linear: AtPoint::default(),
            evaluated: AtPoint::default(),
            generated: AtPoint::default(),
        })
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.z.as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.z = Vector6::from_column_slice(x);
    }

    /// ż_k = e_k. The forward kinematics starts from the estimate of the last event (or
    /// communication point) and converges to the same pose from any start in the workspace.
    fn derivatives(&self, store: &Store, time: f64, dx: &mut [f64]) -> Result<(), OutputFailure> {
        dx.copy_from_slice(self.evaluate(store, time)?.out.e.as_slice());
        Ok(())
    }

    /// From [`StewartController::partials`], computed once per point.
    fn directional_derivative(
        &self,
        store: &Store,
        time: f64,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), OutputFailure> {
        let point = key(store, std::iter::once(time).chain(self.knowns(store)));
        let compute = || self.partials(store, time);
        self.linear.with(point, compute, |d| {
            let entry = |&r: &usize, c| d[(r, c)];
            contract(
                unknowns,
                knowns,
                seed,
                out,
                unknown_row,
                known_column,
                entry,
            )
        })
    }

    /// Each leg's switches: the inversion's quadrant, force and current saturation.
    fn event_indicators(
        &self,
        store: &Store,
        time: f64,
        z: &mut [f64],
    ) -> Result<(), OutputFailure> {
        self.evaluate(store, time)?
            .out
            .switching(store.real(V::I_MAX), z);
        Ok(())
    }

    /// `saturated` follows the law (a warning once per episode), the pose estimate becomes the
    /// warm start; the next time event is the reference's next corner (the quintic's start
    /// and end, the sine's start).
    fn update_discrete_states(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        time: f64,
    ) -> Result<DiscreteUpdate, String> {
        let evaluation = self.evaluate(store, time).map_err(|e| e.to_string())?;
        self.held = evaluation.out.saturated();
        self.pose = evaluation.pose;
        let i = evaluation.out.i_v * 1e3;
        let detail = format_args!("a leg is saturated (i_v = {:.3?} mA)", i.as_slice());
        law_fmu::warn_saturation(ctx, &mut self.saturated, self.held, time, detail);
        let next_event_time =
            profile(store).and_then(|p| next_corner(p, &coordinate(store, 0), time));
        Ok(DiscreteUpdate {
            values_of_continuous_states_changed: false,
            next_event_time,
        })
    }
}

fmi_export::export_fmu!(crate::StewartController);

/// The equations this FMU implements, for `documentation/index.html`.
pub const EQUATIONS_HTML: &str = include_str!("equations.html");
