//! The linearised model of an instance: `fmi2GetDirectionalDerivative` (both interfaces) and
//! co-simulation's first-order `fmi2GetRealOutputDerivatives`, from the model's partial
//! derivatives ([`Model::directional_derivative`]).

use super::{Instance, Status};
use crate::decl::{Kind, Variable};
use crate::ffi::fmi2Status;
use crate::machine::{Call, Phase};
use crate::model::{Model, OutputFailure};
use model_description::Causality;

/// The most knowns a first-order output derivative seeds (the states and Real inputs) without
/// allocating.
const MAX_KNOWNS: usize = 64;

impl<M: Model> Instance<M> {
    /// Refused unless the model provides its partial derivatives, outside initialization mode.
    /// The outputs are not recomputed first: the partial derivatives are of the states and
    /// inputs, which the model reads itself.
    fn linearisable(&mut self, function: &str) -> Result<(), Status> {
        if !M::info().directional_derivatives {
            let why =
                "partial derivatives are not provided (providesDirectionalDerivative = false)";
            return Err(self.error(function, why));
        }
        if self.phase == Phase::InitializationMode {
            let why = "partial derivatives are provided after fmi2ExitInitializationMode, not \
                       with respect to the initialization's Knowns";
            return Err(self.error(function, why));
        }
        Ok(())
    }

    /// `vr` names a Real output or a state derivative (an unknown of the ModelStructure).
    fn check_unknown(&mut self, function: &str, vr: u32) -> Result<(), Status> {
        if self.structure.unknown.get(vr as usize) == Some(&true) {
            return Ok(());
        }
        let v = self.variable(function, vr, crate::decl::BaseType::Real)?;
        let why = format!("{} is neither an output nor a state derivative", v.name);
        Err(self.error(function, &why))
    }

    /// `vr` names a continuous state or a continuous Real input (a Known).
    fn check_known(&mut self, function: &str, vr: u32) -> Result<(), Status> {
        if self.structure.known.get(vr as usize) == Some(&true) {
            return Ok(());
        }
        let v: &Variable = self.variable(function, vr, crate::decl::BaseType::Real)?;
        let why = format!("{} is neither a continuous state nor an input", v.name);
        Err(self.error(function, &why))
    }

    /// The model's contraction, its failures mapped to the standard's statuses and a result
    /// that is not finite a discard.
    fn contract(
        &mut self,
        function: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let result =
            self.model
                .directional_derivative(&self.store, self.time, unknowns, knowns, seed, out);
        match result {
            Ok(()) if out.iter().all(|v| v.is_finite()) => fmi2Status::OK,
            Ok(()) => self.discard(
                function,
                "a partial derivative is not finite at these values",
            ),
            Err(OutputFailure::Discard(why)) => self.discard(function, &why),
            Err(OutputFailure::Refused(why)) => self.error(function, &why),
        }
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = ∂unknowns/∂knowns · dv_known` at the
    /// current values, the unknowns outputs or state derivatives, the knowns continuous states
    /// or inputs (FMI 2.0 §2.1.9).
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Status {
        const F: &str = "fmi2GetDirectionalDerivative";
        if let Err(s) = self.guard(Call::GetDirectionalDerivative, F) {
            return s;
        }
        if let Err(s) = self.linearisable(F) {
            return s;
        }
        for &vr in unknowns {
            if let Err(s) = self.check_unknown(F, vr) {
                return s;
            }
        }
        for (&vr, &d) in knowns.iter().zip(dv_known) {
            if let Err(s) = self.check_known(F, vr) {
                return s;
            }
            if !d.is_finite() {
                return self.error(F, &format!("dvKnown = {d} is not finite"));
            }
        }
        self.contract(F, unknowns, knowns, dv_known, dv_unknown)
    }

    /// `fmi2GetRealOutputDerivatives` of order 1 (`maxOutputDerivativeOrder = 1`): the
    /// outputs' time derivatives at the communication point, `∂y/∂x·ẋ + ∂y/∂u·u̇` with the
    /// state derivatives and the inputs' slopes (`fmi2SetRealInputDerivatives`, else 0).
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Status {
        const F: &str = "fmi2GetRealOutputDerivatives";
        if let Err(s) = self.guard(Call::GetRealOutputDerivatives, F) {
            return s;
        }
        if let Err(s) = self.linearisable(F) {
            return s;
        }
        if !M::info().output_derivatives {
            let why = "output derivatives are not provided (maxOutputDerivativeOrder = 0: the \
                       outputs depend on time explicitly)";
            return self.error(F, why);
        }
        for (&vr, &order) in vrs.iter().zip(orders) {
            let v = match self.variable(F, vr, crate::decl::BaseType::Real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Output {
                return self.error(F, &format!("{} is not an output", v.name));
            }
            if order != 1 {
                let why = format!("{}: order {order} (maxOutputDerivativeOrder = 1)", v.name);
                return self.error(F, &why);
            }
        }
        let info = M::info();
        let inputs = info.variables.iter().enumerate().filter(|(_, v)| {
            v.causality == Causality::Input && matches!(v.kind, Kind::Real { .. })
        });
        let n_states = self.structure.states.len();
        let mut knowns = [0u32; MAX_KNOWNS];
        let mut seed = [0.0; MAX_KNOWNS];
        let mut n = 0;
        let states = self.structure.states.iter().copied();
        for vr in states.chain(inputs.map(|(vr, _)| vr)) {
            if n == MAX_KNOWNS {
                return self.error(
                    F,
                    "the model has more states and inputs than this call seeds",
                );
            }
            knowns[n] = vr as u32;
            seed[n] = if n < n_states {
                0.0
            } else {
                self.store.slope(vr)
            };
            n += 1;
        }
        let rates = &mut seed[..n_states];
        match self.model.derivatives(&self.store, self.time, rates) {
            Ok(()) => {}
            Err(OutputFailure::Discard(why)) => return self.discard(F, &why),
            Err(OutputFailure::Refused(why)) => return self.error(F, &why),
        }
        self.contract(F, vrs, &knowns[..n], &seed[..n], values)
    }
}
