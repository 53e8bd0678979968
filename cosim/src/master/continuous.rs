//! The Model Exchange FMUs of a system, integrated together as one ODE by the project's
//! stiff integrator ([`ode::DynRosenbrock`], Rodas4P) between communication points.
//!
//! # One ODE
//!
//! The state vector is every ME FMU's continuous states, in stepping order. An evaluation
//! of `f(t, x)` sets time and states on every ME FMU (`fmi2SetTime`,
//! `fmi2SetContinuousStates`), runs the exchange of the connections *between* ME FMUs (the
//! same stages along direct feedthrough as the communication-point exchange, so a
//! controller's `i_v` reaches the plant within the evaluation: no communication delay) and
//! reads `fmi2GetDerivatives`. Inputs from co-simulation FMUs are held over a communication
//! step (zero-order hold, set by the exchange at the communication point). A derivative
//! call that returns `fmi2Discard` (a trial state outside the model's domain) rejects the
//! step and the integrator retries a shorter one; `fmi2Error`/`fmi2Fatal` stops the run.
//! The Jacobian, column by column through the connections (chain rule): first the connected
//! outputs, stage by stage along direct feedthrough, then every FMU's derivatives from its
//! seeded states and connected inputs (an FMU whose seeds are all zero is not called). Each
//! FMU's part comes from `fmi2GetDirectionalDerivative` where it provides it, else from a
//! central difference along the seed of that FMU alone (its states and connected inputs
//! moved by `δ·seed` and back, `δ = ε^(1/3)·min_k max(|v_k|, typical_k)/|seed_k|` with the
//! states' nominals and the inputs' `nominal` or 1 as typical sizes). When no FMU provides
//! directional derivatives, or where an FMU discards a call, the whole Jacobian is formed
//! by forward differences of `f` (the ode crate's).
//!
//! Tolerances: `rtol` ([`RunOptions::tolerance`](super::RunOptions), default 1e-6) and per
//! state `atol = rtol · nominal` from `fmi2GetNominalsOfContinuousStates`, as CVODE-based
//! importers do.
//!
//! # Events (FMI 2.0 §3.1)
//!
//! After each accepted step, at the step's end point: `fmi2CompletedIntegratorStep` (a step
//! event when it asks for event mode) and `fmi2GetEventIndicators`. An indicator whose
//! domain (`z > 0` or `z ≤ 0`) changed is a state event: its time is located by bisection
//! of the step, each trial point a single Rodas4P step from the step's start (the same
//! order as the step itself), to [`EVENT_TIME_TOLERANCE`]; the event is handled at the
//! trial point just past the crossing. Time events: integration stops exactly at the
//! smallest `nextEventTime`. An event: `fmi2EnterEventMode` on every ME FMU, then rounds
//! of `fmi2NewDiscreteStates` (with the ME exchange after each round, so changed discrete
//! outputs reach the other FMUs) until none needs another (at most
//! [`MAX_EVENT_ITERATIONS`]), `fmi2EnterContinuousTimeMode`, the states read back
//! (`valuesOfContinuousStatesChanged`: a bouncing ball's velocity reset) and the
//! integrator's step-size history forgotten.

use nalgebra::{DMatrix, DVector, Dyn};
use ode::{DynRosenbrock, Settings, SystemOf, TolerancesOf};

use super::exchange::{Buffers, Plan};
use super::RunStats;
use model_description::VariableKind;

use crate::error::{Error, Result};
use crate::slave::Slave;

/// A state event's time is located to within this many seconds (relative to `max(1, |t|)`).
pub const EVENT_TIME_TOLERANCE: f64 = 1e-12;

/// The largest number of `fmi2NewDiscreteStates` rounds of one event.
pub const MAX_EVENT_ITERATIONS: usize = 100;

/// The default relative tolerance.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// One ME FMU's part of the ODE.
#[derive(Debug)]
struct Member {
    slave: usize,
    /// Its states are `x[states.0..states.0 + states.1]`.
    states: (usize, usize),
    /// Its indicators are `z[indicators.0..indicators.0 + indicators.1]`.
    indicators: (usize, usize),
    /// Its last `nextEventTime`.
    next_event: Option<f64>,
}

/// Work counters of the ME integration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContinuousStats {
    /// The integrator's counters (steps, rejections, evaluations, Jacobians, LUs).
    pub integrator: ode::Stats,
    /// Events handled: state, time and step events (an event that is several at once
    /// counts once, under the first in this order).
    pub state_events: u64,
    pub time_events: u64,
    pub step_events: u64,
    /// Events at communication points that set discrete inputs.
    pub input_events: u64,
    /// When an FMU asked to end the simulation (`terminateSimulation`): the time. The run
    /// ends there, its last row at that time.
    pub terminated: Option<f64>,
}

/// The directional-derivative plan of the Jacobian.
#[derive(Debug)]
struct Directional {
    /// Per member: its Knowns (the states' value references, then those of the inputs driven
    /// by other members), the link driving each of those inputs, and its derivatives.
    knowns: Vec<Vec<u32>>,
    input_links: Vec<Vec<usize>>,
    derivatives: Vec<Vec<u32>>,
    /// Per member: it provides `fmi2GetDirectionalDerivative` (else: central differences).
    provides: Vec<bool>,
    /// Per member, the typical size of each known (states, then connected inputs).
    typical: Vec<Vec<f64>>,
    /// The number of links between members.
    links: usize,
    /// The connected outputs, in exchange order: one call per (stage, source member).
    outputs: Vec<OutputGroup>,
}

/// The outputs of one member in one exchange stage that drive other members' inputs.
#[derive(Debug)]
struct OutputGroup {
    stage: usize,
    member: usize,
    vrs: Vec<u32>,
    /// `(link, i)`: the link's value is `vrs[i]`'s.
    links: Vec<(usize, usize)>,
}

/// The ME FMUs of a system and their integrator.
#[derive(Debug)]
pub(super) struct Continuous {
    members: Vec<Member>,
    /// The exchange of the connections between ME FMUs.
    plan: Plan,
    directional: Option<Directional>,
    rtol: f64,
    /// The states' nominals (from initialization).
    nominals: Vec<f64>,
    solver: Option<DynRosenbrock>,
    x: DVector<f64>,
    z: Vec<f64>,
    pub(super) stats: ContinuousStats,
}

/// The ODE as the integrator sees it: one evaluation sets every member's time and states,
/// runs the ME exchange and reads the derivatives.
struct Rhs<'a> {
    slaves: &'a [Slave],
    members: &'a [Member],
    plan: &'a Plan,
    directional: Option<&'a Directional>,
    buffers: &'a mut Buffers,
    stats: &'a mut RunStats,
    /// A hard failure (an FMU error): every later evaluation is NaN and the run stops.
    failure: Option<Error>,
    /// While integrating: the event watch of the accepted points ([`SystemOf::stop`]).
    watch: Option<Watch>,
}

/// What the integration saw at its accepted points.
struct Watch {
    /// The indicators at the last accepted point before a crossing (at the last one when
    /// none was seen).
    z: Vec<f64>,
    /// The last accepted point and the one before it.
    last: (f64, DVector<f64>),
    prev: (f64, DVector<f64>),
    /// An indicator changed its domain at `last`.
    crossed: bool,
    /// An FMU asked for event mode at `last`.
    step_event: bool,
    /// An FMU asked to end the simulation at `last`.
    terminate: bool,
}

impl Rhs<'_> {
    /// At an accepted point: the FMUs set to it, `fmi2CompletedIntegratorStep`, the `n_z`
    /// indicators.
    fn accept(&mut self, t: f64, x: &DVector<f64>, n_z: usize) -> Result<Point> {
        if !self.set_point(t, x)? {
            return Err(Error::Coupling {
                message: format!("a Model Exchange FMU discarded the accepted state at t = {t} s"),
            });
        }
        let (mut step_event, mut terminate) = (false, false);
        for m in self.members {
            let s = &self.slaves[m.slave];
            let end = s
                .instance()
                .completed_integrator_step(true)
                .map_err(|e| import(s, "fmi2CompletedIntegratorStep", t, e))?;
            s.check(
                end.status,
                || "fmi2CompletedIntegratorStep".into(),
                Some(t),
                false,
            )?;
            terminate |= end.terminate_simulation;
            step_event |= end.enter_event_mode;
        }
        Ok(Point {
            z: self.indicators(t, n_z)?,
            step_event,
            terminate,
        })
    }

    /// Every member's `n_z` indicators at the point the FMUs hold.
    fn indicators(&self, t: f64, n_z: usize) -> Result<Vec<f64>> {
        indicators(self.slaves, self.members, n_z, t)
    }

    /// `fmi2SetTime` and `fmi2SetContinuousStates` on every member, then the exchange.
    /// `Ok(false)`: an FMU discarded the point.
    fn set_point(&mut self, t: f64, x: &DVector<f64>) -> Result<bool> {
        let mut fine = true;
        for m in self.members {
            let s = &self.slaves[m.slave];
            let inst = s.instance();
            checked(s, "fmi2SetTime", t, inst.set_time(t))?;
            let range = m.states.0..m.states.0 + m.states.1;
            let status = inst
                .set_continuous_states(&x.as_slice()[range])
                .map_err(|e| import(s, "fmi2SetContinuousStates", t, e))?;
            if status == fmi_import::Status::Discard {
                fine = false;
            } else {
                s.check(status, || "fmi2SetContinuousStates".into(), Some(t), false)?;
            }
        }
        if fine {
            self.plan
                .run(self.slaves, t, self.buffers, self.stats, false)?;
        }
        Ok(fine)
    }

    /// `f(t, x)`; `None` when an FMU discarded the point.
    fn derivatives(&mut self, t: f64, x: &DVector<f64>) -> Result<Option<DVector<f64>>> {
        if !self.set_point(t, x)? {
            return Ok(None);
        }
        let mut dx = DVector::zeros(x.len());
        for m in self.members {
            let s = &self.slaves[m.slave];
            let range = m.states.0..m.states.0 + m.states.1;
            let status = s
                .instance()
                .get_derivatives(&mut dx.as_mut_slice()[range])
                .map_err(|e| import(s, "fmi2GetDerivatives", t, e))?;
            if status == fmi_import::Status::Discard {
                return Ok(None);
            }
            s.check(status, || "fmi2GetDerivatives".into(), Some(t), false)?;
        }
        Ok(Some(dx))
    }
}

impl SystemOf<Dyn> for Rhs<'_> {
    fn jacobian(&mut self, t: f64, x: &DVector<f64>, j: &mut DMatrix<f64>) -> bool {
        let Some(d) = self.directional else {
            return false;
        };
        if self.failure.is_some() {
            return false;
        }
        match self.set_point(t, x).and_then(|fine| {
            if fine {
                self.directional_jacobian(d, t, j)
            } else {
                Ok(false)
            }
        }) {
            Ok(done) => done,
            Err(e) => {
                self.failure = Some(e);
                false
            }
        }
    }

    /// After each accepted step: the point checked ([`Rhs::accept`]); stops at a crossing
    /// or a step event.
    fn stop(&mut self, t: f64, x: &DVector<f64>) -> bool {
        let Some(mut watch) = self.watch.take() else {
            return false;
        };
        let point = match self.accept(t, x, watch.z.len()) {
            Ok(p) => p,
            Err(e) => {
                self.failure = Some(e);
                return true;
            }
        };
        watch.prev = std::mem::replace(&mut watch.last, (t, x.clone()));
        let stop = if point.terminate {
            watch.terminate = true;
            true
        } else if crossed(&watch.z, &point.z) {
            watch.crossed = true;
            true
        } else {
            watch.z = point.z;
            watch.step_event = point.step_event;
            point.step_event
        };
        self.watch = Some(watch);
        stop
    }

    fn rhs(&mut self, t: f64, x: &DVector<f64>) -> DVector<f64> {
        let nan = || DVector::from_element(x.len(), f64::NAN);
        if self.failure.is_some() {
            return nan();
        }
        match self.derivatives(t, x) {
            Ok(Some(dx)) => dx,
            Ok(None) => nan(),
            Err(e) => {
                self.failure = Some(e);
                nan()
            }
        }
    }
}

/// The seed of one Jacobian column for one member: the column (a state of the whole ODE), the
/// connected inputs' directional derivatives so far, and the buffers the seed is built in.
struct Seeded<'a> {
    column: usize,
    du: &'a [f64],
    buffers: &'a mut SeedBuffers,
}

/// A member's seed over all its Knowns, and its nonzero part (what the FMU is asked for).
#[derive(Default)]
struct SeedBuffers {
    seed: Vec<f64>,
    knowns: Vec<u32>,
    values: Vec<f64>,
}

impl Rhs<'_> {
    /// `∂f/∂x` into `j` from directional derivatives at the point the FMUs hold; `Ok(false)`
    /// when an FMU discarded a call (the integrator then forms it by differences).
    fn directional_jacobian(&self, d: &Directional, t: f64, j: &mut DMatrix<f64>) -> Result<bool> {
        let mut du = vec![0.0; d.links];
        let (mut out, mut buffers) = (Vec::new(), SeedBuffers::default());
        for column in 0..j.ncols() {
            du.iter_mut().for_each(|v| *v = 0.0);
            for g in &d.outputs {
                out.resize(g.vrs.len(), 0.0);
                let m = &self.members[g.member];
                let seeded = Seeded {
                    column,
                    du: &du,
                    buffers: &mut buffers,
                };
                if !self.seeded(d, g.member, m, seeded, &g.vrs, &mut out, t)? {
                    return Ok(false);
                }
                for &(link, i) in &g.links {
                    du[link] = out[i];
                }
            }
            for (k, m) in self.members.iter().enumerate() {
                out.resize(m.states.1, 0.0);
                let seeded = Seeded {
                    column,
                    du: &du,
                    buffers: &mut buffers,
                };
                if !self.seeded(d, k, m, seeded, &d.derivatives[k], &mut out, t)? {
                    return Ok(false);
                }
                for (r, v) in out.iter().enumerate() {
                    j[(m.states.0 + r, column)] = *v;
                }
            }
        }
        Ok(true)
    }

    /// `fmi2GetDirectionalDerivative` of member `k`'s `unknowns` for the seed of state
    /// `column` of the whole ODE and the connected inputs' `du` (in `at`); zeros without a
    /// call when every seed is zero. `Ok(false)`: the FMU discarded it.
    #[allow(clippy::too_many_arguments)]
    fn seeded(
        &self,
        d: &Directional,
        k: usize,
        m: &Member,
        at: Seeded<'_>,
        unknowns: &[u32],
        out: &mut [f64],
        t: f64,
    ) -> Result<bool> {
        let knowns = &d.knowns[k];
        let b = at.buffers;
        b.seed.clear();
        b.seed
            .extend((0..m.states.1).map(|i| f64::from(u8::from(m.states.0 + i == at.column))));
        b.seed
            .extend(d.input_links[k].iter().map(|&link| at.du[link]));
        if b.seed.iter().all(|v| *v == 0.0) {
            out.iter_mut().for_each(|v| *v = 0.0);
            return Ok(true);
        }
        let s = &self.slaves[m.slave];
        if !d.provides[k] {
            let seed = &b.seed;
            return self.central_difference(s, m, &d.typical[k], knowns, seed, unknowns, out, t);
        }
        // Only the Knowns seeded: the FMU checks and contracts what it is given.
        b.knowns.clear();
        b.values.clear();
        for (&known, &v) in knowns.iter().zip(&b.seed) {
            if v != 0.0 {
                b.knowns.push(known);
                b.values.push(v);
            }
        }
        let status = s
            .instance()
            .get_directional_derivative(unknowns, &b.knowns, &b.values, out)
            .map_err(|e| import(s, "fmi2GetDirectionalDerivative", t, e))?;
        if status == fmi_import::Status::Discard {
            return Ok(false);
        }
        s.check(
            status,
            || "fmi2GetDirectionalDerivative".into(),
            Some(t),
            false,
        )?;
        Ok(true)
    }
}

impl Rhs<'_> {
    /// The directional derivative of `unknowns` of an FMU without
    /// `fmi2GetDirectionalDerivative`: a central difference along `seed` over its states
    /// (the first `m.states.1` knowns) and connected inputs, which are restored after.
    /// `Ok(false)`: the FMU discarded a point.
    #[allow(clippy::too_many_arguments)]
    fn central_difference(
        &self,
        s: &Slave,
        m: &Member,
        typical: &[f64],
        knowns: &[u32],
        seed: &[f64],
        unknowns: &[u32],
        out: &mut [f64],
        t: f64,
    ) -> Result<bool> {
        let inst = s.instance();
        let n_x = m.states.1;
        let mut v = vec![0.0; knowns.len()];
        let (xs, us) = v.split_at_mut(n_x);
        checked(
            s,
            "fmi2GetContinuousStates",
            t,
            inst.get_continuous_states(xs),
        )?;
        checked(s, "fmi2GetReal", t, inst.get_real(&knowns[n_x..], us))?;
        let delta = f64::EPSILON.cbrt()
            * seed
                .iter()
                .zip(&v)
                .zip(typical)
                .filter(|((s, _), _)| **s != 0.0)
                .map(|((s, v), n)| v.abs().max(*n) / s.abs())
                .fold(f64::INFINITY, f64::min);
        let mut plus = vec![0.0; out.len()];
        let mut minus = vec![0.0; out.len()];
        let moved = |sign: f64| -> Vec<f64> {
            v.iter()
                .zip(seed)
                .map(|(v, s)| v + sign * delta * s)
                .collect()
        };
        let mut fine = self.values_at(s, &moved(1.0), n_x, knowns, unknowns, &mut plus, t)?;
        fine &= self.values_at(s, &moved(-1.0), n_x, knowns, unknowns, &mut minus, t)?;
        // Back to the point (the evaluation of the ODE goes on from it).
        let mut here = vec![0.0; out.len()];
        fine &= self.values_at(s, &v, n_x, knowns, unknowns, &mut here, t)?;
        for (o, (p, q)) in out.iter_mut().zip(plus.iter().zip(&minus)) {
            *o = (p - q) / (2.0 * delta);
        }
        Ok(fine && out.iter().all(|v| v.is_finite()))
    }

    /// Sets an FMU's states and connected inputs to `v` and reads `unknowns` into `out`;
    /// `Ok(false)` when the FMU discarded the point.
    #[allow(clippy::too_many_arguments)]
    fn values_at(
        &self,
        s: &Slave,
        v: &[f64],
        n_x: usize,
        knowns: &[u32],
        unknowns: &[u32],
        out: &mut [f64],
        t: f64,
    ) -> Result<bool> {
        let inst = s.instance();
        let statuses = [
            inst.set_continuous_states(&v[..n_x])
                .map_err(|e| import(s, "fmi2SetContinuousStates", t, e))?,
            inst.set_real(&knowns[n_x..], &v[n_x..])
                .map_err(|e| import(s, "fmi2SetReal", t, e))?,
            inst.get_real(unknowns, out)
                .map_err(|e| import(s, "fmi2GetReal", t, e))?,
        ];
        if statuses.contains(&fmi_import::Status::Discard) {
            return Ok(false);
        }
        for status in statuses {
            s.check(
                status,
                || "fmi2SetContinuousStates/SetReal/GetReal (a central difference)".into(),
                Some(t),
                false,
            )?;
        }
        Ok(true)
    }
}

/// Every member's indicators (`n_z` in all) at the point the FMUs hold.
fn indicators(slaves: &[Slave], members: &[Member], n_z: usize, t: f64) -> Result<Vec<f64>> {
    let mut z = vec![0.0; n_z];
    for m in members {
        let s = &slaves[m.slave];
        let range = m.indicators.0..m.indicators.0 + m.indicators.1;
        checked(
            s,
            "fmi2GetEventIndicators",
            t,
            s.instance().get_event_indicators(&mut z[range]),
        )?;
    }
    Ok(z)
}

/// The result of a member's FMI call `call` at `t`: an importer error named, any status but
/// OK or Warning an error with the FMU's log.
fn checked(
    s: &Slave,
    call: &str,
    t: f64,
    result: std::result::Result<fmi_import::Status, fmi_import::ImportError>,
) -> Result<()> {
    let status = result.map_err(|e| import(s, call, t, e))?;
    s.check(status, || call.to_owned(), Some(t), false)
}

fn import(s: &Slave, call: &str, t: f64, source: fmi_import::ImportError) -> Error {
    Error::Import {
        fmu: s.label().to_owned(),
        context: format!("{call} at t = {t} s"),
        source: Box::new(source),
    }
}

/// Which indicators changed domain (`z > 0` against `z ≤ 0`) from `before` to `after`.
fn crossed(before: &[f64], after: &[f64]) -> bool {
    before
        .iter()
        .zip(after)
        .any(|(a, b)| (*a > 0.0) != (*b > 0.0))
}

impl Continuous {
    /// The ME members among `slaves` (none: `None`), with the plan of the connections
    /// between them.
    pub(super) fn new(
        slaves: &[Slave],
        plan: Plan,
        links: &[(usize, u32, usize, u32, usize)],
        rtol: f64,
    ) -> Result<Option<Continuous>> {
        let mut members = Vec::new();
        let (mut n, mut n_z) = (0, 0);
        for (i, s) in slaves.iter().enumerate() {
            if !s.instance().is_model_exchange() {
                continue;
            }
            let (nx, nz) = (
                s.instance().number_of_states(),
                s.instance().number_of_event_indicators(),
            );
            members.push(Member {
                slave: i,
                states: (n, nx),
                indicators: (n_z, nz),
                next_event: None,
            });
            n += nx;
            n_z += nz;
        }
        if members.is_empty() {
            return Ok(None);
        }
        let directional = Self::directional(slaves, &members, links)?;
        Ok(Some(Continuous {
            members,
            plan,
            directional,
            rtol,
            nominals: vec![1.0; n],
            solver: None,
            x: DVector::zeros(n),
            z: vec![0.0; n_z],
            stats: ContinuousStats::default(),
        }))
    }

    /// The directional-derivative plan when every member provides directional derivatives
    /// (`<ModelExchange providesDirectionalDerivative="true">`), else `None`.
    fn directional(
        slaves: &[Slave],
        members: &[Member],
        links: &[(usize, u32, usize, u32, usize)],
    ) -> Result<Option<Directional>> {
        let provides = members
            .iter()
            .map(|m| {
                slaves[m.slave]
                    .model_description()
                    .model_exchange
                    .as_ref()
                    .is_some_and(|me| me.provides_directional_derivative)
            })
            .collect::<Vec<bool>>();
        if !provides.contains(&true) {
            // Differences through every FMU: those of the whole ODE are as good and cheaper.
            return Ok(None);
        }
        let member_of = |slave: usize| members.iter().position(|m| m.slave == slave);
        let mut d = Directional {
            knowns: Vec::new(),
            input_links: vec![Vec::new(); members.len()],
            derivatives: Vec::new(),
            provides,
            typical: vec![Vec::new(); members.len()],
            links: 0,
            outputs: Vec::new(),
        };
        for m in members {
            let s = &slaves[m.slave];
            let i = crate::linearize::interface(s.model_description(), s.label())?;
            d.knowns.push(i.states.iter().map(|(vr, _)| *vr).collect());
            d.derivatives.push(i.derivatives);
        }
        let mut inner: Vec<(usize, usize, u32, usize)> = Vec::new();
        for &(from, out_vr, to, in_vr, stage) in links {
            let (Some(src), Some(dst)) = (member_of(from), member_of(to)) else {
                continue;
            };
            d.knowns[dst].push(in_vr);
            d.input_links[dst].push(d.links);
            inner.push((stage, src, out_vr, d.links));
            d.links += 1;
        }
        // One call per (stage, source member), stage by stage.
        inner.sort_by_key(|&(stage, src, _, _)| (stage, src));
        for (stage, src, vr, link) in inner.iter().copied() {
            let same = matches!(d.outputs.last(), Some(g) if g.member == src && g.stage == stage);
            if !same {
                d.outputs.push(OutputGroup {
                    stage,
                    member: src,
                    vrs: Vec::new(),
                    links: Vec::new(),
                });
            }
            let Some(group) = d.outputs.last_mut() else {
                continue;
            };
            let i = match group.vrs.iter().position(|&v| v == vr) {
                Some(i) => i,
                None => {
                    group.vrs.push(vr);
                    group.vrs.len() - 1
                }
            };
            group.links.push((link, i));
        }
        for (k, m) in members.iter().enumerate() {
            let md = slaves[m.slave].model_description();
            let nominal = |vr: u32| {
                md.model_variables
                    .iter()
                    .find(|v| {
                        v.value_reference == vr && matches!(v.kind, VariableKind::Real { .. })
                    })
                    .and_then(|v| match &v.kind {
                        VariableKind::Real { attributes, .. } => attributes.nominal,
                        _ => None,
                    })
                    .map_or(1.0, f64::abs)
            };
            d.typical[k] = vec![1.0; m.states.1];
            let inputs: Vec<f64> = d.knowns[k][m.states.1..]
                .iter()
                .map(|&vr| nominal(vr))
                .collect();
            d.typical[k].extend(inputs);
        }
        Ok(Some(d))
    }

    /// After `fmi2ExitInitializationMode` (the members are in event mode): the event
    /// iteration, continuous-time mode, the states, their nominals (the tolerances) and the
    /// indicators at `t0`.
    pub(super) fn initialize(
        &mut self,
        slaves: &[Slave],
        t0: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
    ) -> Result<()> {
        self.iterate_events(slaves, t0, buffers, stats)?;
        let mut nominals = vec![1.0; self.x.len()];
        for m in &self.members {
            let s = &slaves[m.slave];
            let range = m.states.0..m.states.0 + m.states.1;
            checked(
                s,
                "fmi2GetNominalsOfContinuousStates",
                t0,
                s.instance()
                    .get_nominals_of_continuous_states(&mut nominals[range]),
            )?;
        }
        let atol: Vec<f64> = nominals
            .iter()
            .map(|v| {
                let v = v.abs();
                self.rtol * if v.is_finite() && v > 0.0 { v } else { 1.0 }
            })
            .collect();
        if let Some(d) = &mut self.directional {
            for (k, m) in self.members.iter().enumerate() {
                for i in 0..m.states.1 {
                    let v = nominals[m.states.0 + i].abs();
                    d.typical[k][i] = if v.is_finite() && v > 0.0 { v } else { 1.0 };
                }
            }
        }
        self.nominals = nominals
            .iter()
            .map(|v| {
                if v.is_finite() && *v != 0.0 {
                    v.abs()
                } else {
                    1.0
                }
            })
            .collect();
        let tol = TolerancesOf::new(self.rtol, DVector::from_vec(atol));
        self.solver = Some(DynRosenbrock::with_solver(tol, Settings::default()));
        Ok(())
    }

    /// Event mode: rounds of `fmi2NewDiscreteStates` until none needs another, then
    /// continuous-time mode; reads the states, the next time event and the indicators.
    fn iterate_events(
        &mut self,
        slaves: &[Slave],
        t: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
    ) -> Result<()> {
        let mut round = 0;
        loop {
            round += 1;
            let mut again = false;
            for m in &mut self.members {
                let s = &slaves[m.slave];
                let (status, info) = s
                    .instance()
                    .new_discrete_states()
                    .map_err(|e| import(s, "fmi2NewDiscreteStates", t, e))?;
                s.check(status, || "fmi2NewDiscreteStates".into(), Some(t), false)?;
                if info.terminate_simulation {
                    self.stats.terminated = Some(t);
                }
                again |= info.new_discrete_states_needed;
                m.next_event = info.next_event_time;
            }
            self.plan.run(slaves, t, buffers, stats, false)?;
            if self.stats.terminated.is_some() {
                // The FMU ends the simulation: no continuous-time mode any more.
                return Ok(());
            }
            if !again {
                break;
            }
            if round >= MAX_EVENT_ITERATIONS {
                return Err(Error::Coupling {
                    message: format!(
                        "the event iteration at t = {t} s did not settle in {MAX_EVENT_ITERATIONS} rounds of fmi2NewDiscreteStates"
                    ),
                });
            }
        }
        for m in &self.members {
            let s = &slaves[m.slave];
            checked(
                s,
                "fmi2EnterContinuousTimeMode",
                t,
                s.instance().enter_continuous_time_mode(),
            )?;
        }
        self.read_states(slaves, t)?;
        self.z = indicators(slaves, &self.members, self.z.len(), t)?;
        Ok(())
    }

    fn read_states(&mut self, slaves: &[Slave], t: f64) -> Result<()> {
        for m in &self.members {
            let s = &slaves[m.slave];
            let range = m.states.0..m.states.0 + m.states.1;
            checked(
                s,
                "fmi2GetContinuousStates",
                t,
                s.instance()
                    .get_continuous_states(&mut self.x.as_mut_slice()[range]),
            )?;
        }
        Ok(())
    }

    fn next_time_event(&self) -> Option<f64> {
        self.members
            .iter()
            .filter_map(|m| m.next_event)
            .min_by(f64::total_cmp)
    }

    /// Integrates from `t0` to `t1` (a communication step), handling every event on the
    /// way; the FMUs hold the state at `t1` on return, or, when an FMU asked to end the
    /// simulation, at that time (returned).
    pub(super) fn advance(
        &mut self,
        slaves: &[Slave],
        t0: f64,
        t1: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
    ) -> Result<Option<f64>> {
        if self.stats.terminated.is_some() {
            return Ok(self.stats.terminated);
        }
        let Some(mut solver) = self.solver.take() else {
            return Err(Error::Coupling {
                message: "the Model Exchange FMUs were not initialized".into(),
            });
        };
        let result = self.advance_with(&mut solver, slaves, t0, t1, buffers, stats);
        self.stats.integrator = solver.stats();
        self.solver = Some(solver);
        result.map(|()| self.stats.terminated)
    }

    fn advance_with(
        &mut self,
        solver: &mut DynRosenbrock,
        slaves: &[Slave],
        t0: f64,
        t1: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
    ) -> Result<()> {
        let mut t = t0;
        while t < t1 {
            // Time events at or before t were handled (at initialization or as the last event).
            let time_event = self.next_time_event().filter(|&te| te > t && te <= t1);
            let t_stop = time_event.unwrap_or(t1);
            let mut rhs = self.rhs(slaves, buffers, stats);
            rhs.watch = Some(Watch {
                z: self.z.clone(),
                last: (t, self.x.clone()),
                prev: (t, self.x.clone()),
                crossed: false,
                step_event: false,
                terminate: false,
            });
            let mut x = self.x.clone();
            if x.is_empty() {
                // No continuous states (only discrete ones and time events): nothing to
                // integrate; the end point is checked as an accepted one.
                t = t_stop;
                rhs.stop(t, &x);
            } else {
                let advanced = solver.advance(&mut rhs, &mut t, &mut x, t_stop);
                if let Some(e) = rhs.failure.take() {
                    return Err(e);
                }
                advanced.map_err(|e| Error::Coupling {
                    message: format!("integrating the Model Exchange FMUs: {e}"),
                })?;
            }
            if let Some(e) = rhs.failure.take() {
                return Err(e);
            }
            let watch = rhs.watch.take();
            self.x = x;
            let Some(watch) = watch else {
                break;
            };
            if watch.terminate {
                self.x = watch.last.1;
                self.stats.terminated = Some(t);
                return Ok(());
            }
            let event = if watch.crossed {
                let (te, xe) = self.locate(solver, slaves, &watch, t, buffers, stats)?;
                t = te;
                self.x = xe;
                let n_z = self.z.len();
                let x = self.x.clone();
                self.z = self.rhs(slaves, buffers, stats).accept(t, &x, n_z)?.z;
                Some(&mut self.stats.state_events)
            } else {
                self.z = watch.z;
                if watch.step_event {
                    Some(&mut self.stats.step_events)
                } else if time_event == Some(t) {
                    Some(&mut self.stats.time_events)
                } else {
                    None
                }
            };
            if let Some(count) = event {
                *count += 1;
                self.handle_event(slaves, t, buffers, stats)?;
                solver.reset();
                if self.stats.terminated.is_some() {
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    /// The coupled system's state-space model at the current point `t`: `A = ∂f/∂x` by the
    /// chain rule of the Jacobian (or, `differences`, by central differences of `f` along
    /// each state, `δ_j = ε^(1/3)·max(|x_j|, nominal_j)`), states named `instance.state`.
    pub(super) fn linearize(
        &mut self,
        slaves: &[Slave],
        t: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
        differences: bool,
    ) -> Result<crate::linearize::StateSpace> {
        let n = self.x.len();
        let x = self.x.clone();
        let mut a = DMatrix::zeros(n, n);
        // Without any directional derivatives the chain rule would be differences anyway.
        let differences = differences || self.directional.is_none();
        let mut rhs = self.rhs(slaves, buffers, stats);
        if differences {
            let mut xp = x.clone();
            for j in 0..n {
                let delta = f64::EPSILON.cbrt() * x[j].abs().max(self.nominals[j]);
                xp[j] = x[j] + delta;
                let fp = rhs.rhs(t, &xp);
                xp[j] = x[j] - delta;
                let fm = rhs.rhs(t, &xp);
                xp[j] = x[j];
                a.set_column(j, &((fp - fm) / (2.0 * delta)));
            }
        } else {
            let fine = rhs.set_point(t, &x)?
                && match self.directional.as_ref() {
                    Some(d) => rhs.directional_jacobian(d, t, &mut a)?,
                    None => false,
                };
            if !fine {
                return Err(Error::Coupling {
                    message: format!("an FMU discarded a directional derivative at t = {t} s"),
                });
            }
        }
        if let Some(e) = rhs.failure.take() {
            return Err(e);
        }
        if !rhs.set_point(t, &x)? || a.iter().any(|v| !v.is_finite()) {
            return Err(Error::Coupling {
                message: format!("the Jacobian at t = {t} s is not finite"),
            });
        }
        let mut states = Vec::with_capacity(n);
        for m in &self.members {
            let s = &slaves[m.slave];
            let io = crate::linearize::interface(s.model_description(), s.label())?;
            states.extend(
                io.states
                    .iter()
                    .map(|(_, name)| format!("{}.{name}", s.name())),
            );
        }
        let rows: Vec<Vec<f64>> = (0..n).map(|i| a.row(i).iter().copied().collect()).collect();
        Ok(crate::linearize::StateSpace {
            states,
            inputs: Vec::new(),
            outputs: Vec::new(),
            time: t,
            x: x.iter().copied().collect(),
            u: Vec::new(),
            eigenvalues: crate::linearize::eigenvalues(&rows),
            nominals: self.nominals.to_vec(),
            b: vec![Vec::new(); n],
            c: Vec::new(),
            d: Vec::new(),
            a: rows,
        })
    }

    /// The ODE over `slaves` with the exchange buffers, watching nothing.
    fn rhs<'a>(
        &'a self,
        slaves: &'a [Slave],
        buffers: &'a mut Buffers,
        stats: &'a mut RunStats,
    ) -> Rhs<'a> {
        Rhs {
            slaves,
            members: &self.members,
            plan: &self.plan,
            directional: self.directional.as_ref(),
            buffers,
            stats,
            failure: None,
            watch: None,
        }
    }

    /// The first crossing after `watch.prev` (whose indicators are `watch.z`): bisection on
    /// time up to `t`, where the crossing was seen, each trial point one Rodas4P step from
    /// `watch.prev`; returns the point just past the crossing.
    fn locate(
        &self,
        solver: &DynRosenbrock,
        slaves: &[Slave],
        watch: &Watch,
        t: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
    ) -> Result<(f64, DVector<f64>)> {
        let start = &watch.prev;
        let (mut a, mut b) = (start.0, t);
        let mut xb = watch.last.1.clone();
        let tol = EVENT_TIME_TOLERANCE * t.abs().max(1.0);
        let mut trial = solver.clone();
        let mut rhs = self.rhs(slaves, buffers, stats);
        while b - a > tol {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            let (mut tm, mut xm) = (start.0, start.1.clone());
            let stepped = trial.integrate_fixed(&mut rhs, &mut tm, &mut xm, mid, 1);
            if let Some(e) = rhs.failure.take() {
                return Err(e);
            }
            stepped.map_err(|e| Error::Coupling {
                message: format!("locating a state event near t = {t} s: {e}"),
            })?;
            if !rhs.set_point(mid, &xm)? {
                return Err(Error::Coupling {
                    message: format!(
                        "a Model Exchange FMU discarded the state at t = {mid} s while locating an event"
                    ),
                });
            }
            let z = rhs.indicators(mid, watch.z.len())?;
            if crossed(&watch.z, &z) {
                (b, xb) = (mid, xm);
            } else {
                a = mid;
            }
        }
        Ok((b, xb))
    }

    /// Event mode on every member, the event iteration, back to continuous time.
    fn handle_event(
        &mut self,
        slaves: &[Slave],
        t: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
    ) -> Result<()> {
        self.enter_event_mode(slaves, t)?;
        self.iterate_events(slaves, t, buffers, stats)
    }

    /// After [`Continuous::enter_event_mode`] and the exchange at a communication point that
    /// set discrete inputs: the event iteration, back to continuous time, the integrator's
    /// history forgotten.
    pub(super) fn input_event(
        &mut self,
        slaves: &[Slave],
        t: f64,
        buffers: &mut Buffers,
        stats: &mut RunStats,
    ) -> Result<()> {
        if self.stats.terminated.is_some() {
            return Ok(());
        }
        self.stats.input_events += 1;
        self.iterate_events(slaves, t, buffers, stats)?;
        if let Some(s) = &mut self.solver {
            s.reset();
        }
        Ok(())
    }

    /// `fmi2EnterEventMode` on every member.
    pub(super) fn enter_event_mode(&mut self, slaves: &[Slave], t: f64) -> Result<()> {
        if self.stats.terminated.is_some() {
            return Ok(());
        }
        for m in &self.members {
            let s = &slaves[m.slave];
            checked(s, "fmi2EnterEventMode", t, s.instance().enter_event_mode())?;
        }
        Ok(())
    }
}

/// What an accepted point reports.
struct Point {
    z: Vec<f64>,
    step_event: bool,
    terminate: bool,
}
