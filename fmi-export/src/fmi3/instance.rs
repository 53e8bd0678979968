//! An FMI 3.0 instance: the FMI 2.0 [`Instance`] (state machine, values, model, FMU states)
//! seen through the FMI 3.0 variables of its [`Layout`]. Each method takes FMI 3.0 value
//! references, expands them into the table's rows, checks the array sizes FMI 3.0 passes
//! (`nValues`) and calls the instance; nothing of the model is FMI-version specific.

use super::layout::{Expansion, Holds, Layout, Type3};
use crate::ffi::fmi2Status;
use crate::instance::{Instance, Interface, Status};
use crate::logger::Logger;
use crate::machine::{Call, Phase};
use crate::model::Model;
use std::ffi::CString;

/// An FMU instance of model `M` behind the FMI 3.0 C API.
pub struct Instance3<M: Model> {
    pub inner: Instance<M>,
    pub layout: Layout,
    /// The table rows of the value references of the call under way (kept: no allocation
    /// per call once it has grown).
    rows: Vec<u32>,
    /// States in the model's order, a column of the partial derivatives.
    scratch: Vec<f64>,
}

impl<M: Model> AsMut<Instance<M>> for Instance3<M> {
    fn as_mut(&mut self) -> &mut Instance<M> {
        &mut self.inner
    }
}

impl<M: Model> Instance3<M> {
    pub fn new(logger: Logger, interface: Interface, layout: Layout) -> Self {
        let mut inner = Instance::with_interface(logger, interface);
        inner.fmi3 = true;
        Instance3 {
            inner,
            layout,
            rows: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Logs and returns fmi3Error for `function`.
    pub fn error(&mut self, function: &str, message: &str) -> Status {
        self.inner.error(function, message)
    }

    /// The rows of `vrs` (all of type `ty`) into `self.rows`, with `n_values` checked against
    /// their sizes.
    fn expand(
        &mut self,
        function: &str,
        vrs: &[u32],
        ty: Type3,
        n_values: usize,
    ) -> Result<Expansion, Status> {
        self.rows.clear();
        let expansion = match self.layout.expand(vrs, ty, &mut self.rows) {
            Ok(e) => e,
            Err(why) => return Err(self.error(function, &why)),
        };
        let info = M::info();
        let size: usize = match expansion {
            Expansion::Rows => self.rows.len(),
            Expansion::Special => vrs
                .iter()
                .filter_map(|vr| self.layout.get(*vr))
                .map(|v| v.size(info))
                .sum(),
        };
        if size != n_values {
            return Err(self.error(
                function,
                &format!(
                    "nValues = {n_values}, but the {} value references hold {size} values",
                    vrs.len()
                ),
            ));
        }
        Ok(expansion)
    }

    /// `fmi3GetFloat64`: table rows in one call; `time` and the event indicators in place.
    pub fn get_float64(
        &mut self,
        function: &'static str,
        vrs: &[u32],
        values: &mut [f64],
    ) -> Status {
        match self.expand(function, vrs, Type3::Float64, values.len()) {
            Ok(Expansion::Rows) => {
                let rows = std::mem::take(&mut self.rows);
                let status = self.inner.get_real(&rows, values);
                self.rows = rows;
                status
            }
            Ok(Expansion::Special) => self.get_float64_each(function, vrs, values),
            Err(s) => s,
        }
    }

    fn get_float64_each(
        &mut self,
        function: &'static str,
        vrs: &[u32],
        values: &mut [f64],
    ) -> Status {
        let info = M::info();
        let (layout, inner) = (&self.layout, &mut self.inner);
        let mut at = 0;
        for vr in vrs {
            // `expand` checked every value reference and the sizes.
            let Some(v) = layout.get(*vr) else {
                return inner.error(function, &format!("no variable has value reference {vr}"));
            };
            let n = v.size(info);
            let out = &mut values[at..at + n];
            at += n;
            let status = match &v.holds {
                Holds::Table(rows) => inner.get_real(rows, out),
                Holds::Time => match inner.guard(Call::Get, function) {
                    Ok(()) => {
                        out[0] = inner.time();
                        fmi2Status::OK
                    }
                    Err(s) => s,
                },
                Holds::EventIndicators => inner.event_indicator_values(function, out),
            };
            if status != fmi2Status::OK {
                return status;
            }
        }
        fmi2Status::OK
    }

    /// `fmi3SetFloat64`: `time` and the event indicators cannot be set.
    pub fn set_float64(&mut self, function: &'static str, vrs: &[u32], values: &[f64]) -> Status {
        match self.expand(function, vrs, Type3::Float64, values.len()) {
            Ok(Expansion::Rows) => {
                let rows = std::mem::take(&mut self.rows);
                let status = self.inner.set_real(&rows, values);
                self.rows = rows;
                status
            }
            Ok(Expansion::Special) => self.error(
                function,
                "time and the event indicators cannot be set (fmi3SetTime sets the time of a Model Exchange instance)",
            ),
            Err(s) => s,
        }
    }

    /// The rows of `vrs` of type `ty`, sizes checked; `time` and the indicators are Float64,
    /// so every other type expands to rows alone.
    fn rows_of(
        &mut self,
        function: &str,
        vrs: &[u32],
        ty: Type3,
        n: usize,
    ) -> Result<Vec<u32>, Status> {
        self.expand(function, vrs, ty, n)?;
        Ok(std::mem::take(&mut self.rows))
    }

    /// `call` on the instance with the rows of `vrs` (of type `ty`, `n` values in all).
    fn on_rows(
        &mut self,
        function: &'static str,
        vrs: &[u32],
        ty: Type3,
        n: usize,
        call: impl FnOnce(&mut Instance<M>, &[u32]) -> Status,
    ) -> Status {
        match self.rows_of(function, vrs, ty, n) {
            Ok(rows) => {
                let status = call(&mut self.inner, &rows);
                self.rows = rows;
                status
            }
            Err(s) => s,
        }
    }

    /// `fmi3GetInt32` (Integer variables) and `fmi3GetInt64` (Enumerations).
    pub fn get_integer(
        &mut self,
        function: &'static str,
        ty: Type3,
        vrs: &[u32],
        values: &mut [i32],
    ) -> Status {
        let n = values.len();
        self.on_rows(function, vrs, ty, n, |i, rows| i.get_integer(rows, values))
    }

    /// `fmi3SetInt32` and `fmi3SetInt64`.
    pub fn set_integer(
        &mut self,
        function: &'static str,
        ty: Type3,
        vrs: &[u32],
        values: &[i32],
    ) -> Status {
        let n = values.len();
        self.on_rows(function, vrs, ty, n, |i, rows| i.set_integer(rows, values))
    }

    /// `fmi3GetBoolean`.
    pub fn get_boolean(
        &mut self,
        function: &'static str,
        vrs: &[u32],
        values: &mut [bool],
    ) -> Status {
        let n = values.len();
        self.on_rows(function, vrs, Type3::Boolean, n, |i, rows| {
            i.get_boolean(rows, values)
        })
    }

    /// `fmi3SetBoolean`.
    pub fn set_boolean(&mut self, function: &'static str, vrs: &[u32], values: &[bool]) -> Status {
        let n = values.len();
        self.on_rows(function, vrs, Type3::Boolean, n, |i, rows| {
            i.set_boolean(rows, values)
        })
    }

    /// `fmi3GetString`: the strings stay valid until the next call on this instance.
    pub fn get_string(
        &mut self,
        function: &'static str,
        vrs: &[u32],
        n: usize,
    ) -> Result<&[CString], Status> {
        let rows = self.rows_of(function, vrs, Type3::String, n)?;
        self.inner.get_string(&rows)
    }

    /// `fmi3SetString`.
    pub fn set_string(&mut self, function: &'static str, vrs: &[u32], values: &[&str]) -> Status {
        let n = values.len();
        self.on_rows(function, vrs, Type3::String, n, |i, rows| {
            i.set_string(rows, values)
        })
    }

    /// A get or set of a type no variable has (Float32, the 8-, 16- and unsigned integers,
    /// Binary, Clock): fine for no value references, else the first one is named.
    pub fn no_such_type(
        &mut self,
        function: &'static str,
        call: Call,
        vrs: &[u32],
        type_name: &str,
    ) -> Status {
        if let Err(s) = self.inner.guard(call, function) {
            return s;
        }
        let Some(vr) = vrs.first() else {
            return fmi2Status::OK;
        };
        let why = match self.layout.get(*vr) {
            Some(v) => format!(
                "value reference {vr} is {} (a {}), not a {type_name}: this FMU has no {type_name} variables",
                v.name,
                v.ty.name()
            ),
            None => format!("no variable has value reference {vr}"),
        };
        self.error(function, &why)
    }

    // ---- Model Exchange: the states in FMI 3.0's order --------------------------------

    /// Runs `f` on a buffer in the model's state order and copies it out in FMI 3.0's.
    fn states_out(
        &mut self,
        out: &mut [f64],
        f: impl FnOnce(&mut Instance<M>, &mut [f64]) -> Status,
    ) -> Status {
        let Some(order) = &self.layout.state_order else {
            return f(&mut self.inner, out);
        };
        if out.len() != order.len() {
            // The instance names the length mismatch.
            return f(&mut self.inner, out);
        }
        self.scratch.resize(out.len(), 0.0);
        let status = f(&mut self.inner, &mut self.scratch);
        if status == fmi2Status::OK {
            for (o, m) in out.iter_mut().zip(order) {
                *o = self.scratch[*m];
            }
        }
        status
    }

    /// `fmi3GetContinuousStates`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        self.states_out(x, |i, x| i.get_continuous_states(x))
    }

    /// `fmi3GetContinuousStateDerivatives`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        self.states_out(dx, |i, dx| i.get_derivatives(dx))
    }

    /// `fmi3GetNominalsOfContinuousStates`.
    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> Status {
        self.states_out(nominals, |i, n| i.get_nominals_of_continuous_states(n))
    }

    /// `fmi3SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        match &self.layout.state_order {
            Some(order) if order.len() == x.len() => {
                self.scratch.resize(x.len(), 0.0);
                for (v, m) in x.iter().zip(order) {
                    self.scratch[*m] = *v;
                }
                let scratch = std::mem::take(&mut self.scratch);
                let status = self.inner.set_continuous_states(&scratch);
                self.scratch = scratch;
                status
            }
            _ => self.inner.set_continuous_states(x),
        }
    }

    // ---- partial derivatives ----------------------------------------------------------

    /// The rows of the unknowns and of the Knowns, each size checked.
    fn partial_rows(
        &mut self,
        function: &'static str,
        unknowns: &[u32],
        knowns: &[u32],
        n_unknown_values: usize,
        n_known_values: usize,
    ) -> Result<(Vec<u32>, Vec<u32>), Status> {
        let mut rows = Vec::new();
        for (vrs, n, what) in [
            (unknowns, n_unknown_values, "unknowns"),
            (knowns, n_known_values, "knowns"),
        ] {
            if self.expand(function, vrs, Type3::Float64, n)? == Expansion::Special {
                return Err(self.error(
                    function,
                    &format!("{what}: time and the event indicators are neither unknowns nor Knowns of the partial derivatives"),
                ));
            }
            rows.push(std::mem::take(&mut self.rows));
        }
        let knowns = rows.pop().unwrap_or_default();
        let unknowns = rows.pop().unwrap_or_default();
        Ok((unknowns, knowns))
    }

    /// `fmi3GetDirectionalDerivative`: sensitivity = J·seed.
    pub fn directional(
        &mut self,
        function: &'static str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Status {
        match self.partial_rows(function, unknowns, knowns, sensitivity.len(), seed.len()) {
            Ok((u, k)) => self
                .inner
                .get_directional_derivative(&u, &k, seed, sensitivity),
            Err(s) => s,
        }
    }

    /// `fmi3GetAdjointDerivative`: sensitivity = Jᵀ·seed, one Known's column at a time
    /// (the model keeps its partial derivatives per point, so the columns cost one
    /// evaluation).
    pub fn adjoint(
        &mut self,
        function: &'static str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Status {
        let (u, k) =
            match self.partial_rows(function, unknowns, knowns, seed.len(), sensitivity.len()) {
                Ok(rows) => rows,
                Err(s) => return s,
            };
        let mut column = std::mem::take(&mut self.scratch);
        column.resize(u.len(), 0.0);
        let mut status = fmi2Status::OK;
        for (known, out) in k.iter().zip(sensitivity.iter_mut()) {
            status = self.inner.get_directional_derivative(
                &u,
                std::slice::from_ref(known),
                &[1.0],
                &mut column,
            );
            if status != fmi2Status::OK {
                break;
            }
            *out = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        }
        self.scratch = column;
        status
    }

    /// `fmi3GetOutputDerivatives`: each value reference's order for all its elements.
    pub fn output_derivatives(
        &mut self,
        function: &'static str,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Status {
        let info = M::info();
        let mut element_orders = Vec::with_capacity(values.len());
        for (vr, order) in vrs.iter().zip(orders) {
            let n = self.layout.get(*vr).map_or(0, |v| v.size(info));
            element_orders.extend(std::iter::repeat_n(*order, n));
        }
        match self.rows_of(function, vrs, Type3::Float64, values.len()) {
            Ok(rows) => {
                let status = self
                    .inner
                    .get_real_output_derivatives(&rows, &element_orders, values);
                self.rows = rows;
                status
            }
            Err(s) => s,
        }
    }

    /// `fmi3DoStep`: the status, `terminateSimulation` (the step failed: the model cannot go
    /// on from where it stopped) and `lastSuccessfulTime`.
    pub fn do_step(&mut self, t: f64, h: f64) -> (Status, bool, f64) {
        let status = self.inner.do_step(t, h);
        let failed = self.inner.phase() == Phase::StepFailed;
        (status, failed, self.inner.last_successful_time())
    }
}
