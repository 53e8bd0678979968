//! Variable declarations: the one place each FMU states a variable's name, causality,
//! variability, initial, start, unit, display unit, bounds and description. Value references,
//! the XML, the get/set dispatch and the ModelStructure all come from this table.

pub use model_description::{Causality, Initial, Variability};

/// The type-specific part of a declaration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    Real {
        start: Option<f64>,
        unit: Option<&'static str>,
        display_unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
        nominal: Option<f64>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    String {
        start: Option<&'static str>,
    },
    /// An FMI Enumeration of the named type (`ModelInfo::enumerations`); stored as an Integer.
    Enumeration {
        declared_type: &'static str,
        start: Option<i32>,
    },
}

/// The base type a variable is accessed with (`fmi2GetReal`, `fmi2GetInteger`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

/// One `ScalarVariable`. Build it with the `const fn`s below, e.g.
/// `Variable::real("x_p", Output, Continuous).unit("m").display_unit("mm")`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub kind: Kind,
    /// The Knowns it depends on directly (ModelStructure `dependencies`, `Some(&[])`: none):
    /// for outputs and state derivatives, the inputs and (in Model Exchange) continuous
    /// states it is a function of, by name.
    pub depends_on: Option<&'static [&'static str]>,
    /// For a state derivative `der(x)`: the name of the continuous state `x` (the XML's
    /// `derivative` attribute). The states of Model Exchange are these, in table order.
    pub derivative_of: Option<&'static str>,
}

impl Variable {
    const fn new(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        kind: Kind,
    ) -> Self {
        let initial = match causality {
            Causality::Parameter => Some(Initial::Exact),
            Causality::CalculatedParameter | Causality::Output | Causality::Local => {
                Some(Initial::Calculated)
            }
            Causality::Input | Causality::Independent => None,
        };
        Variable {
            name,
            description: "",
            causality,
            variability,
            initial,
            kind,
            depends_on: None,
            derivative_of: None,
        }
    }

    /// A Real variable; its `initial` defaults to the usual choice for the causality
    /// (parameter: exact; calculated parameter, output, local: calculated; input: none).
    pub const fn real(name: &'static str, causality: Causality, variability: Variability) -> Self {
        Self::new(
            name,
            causality,
            variability,
            Kind::Real {
                start: None,
                unit: None,
                display_unit: None,
                min: None,
                max: None,
                nominal: None,
            },
        )
    }

    /// An Integer variable.
    pub const fn integer(
        name: &'static str,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        Self::new(
            name,
            causality,
            variability,
            Kind::Integer {
                start: None,
                min: None,
                max: None,
            },
        )
    }

    /// A Boolean variable.
    pub const fn boolean(
        name: &'static str,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        Self::new(name, causality, variability, Kind::Boolean { start: None })
    }

    /// A String variable.
    pub const fn string(
        name: &'static str,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        Self::new(name, causality, variability, Kind::String { start: None })
    }

    /// An Enumeration variable of the declared type `declared_type`.
    pub const fn enumeration(
        name: &'static str,
        declared_type: &'static str,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        Self::new(
            name,
            causality,
            variability,
            Kind::Enumeration {
                declared_type,
                start: None,
            },
        )
    }

    /// The description attribute.
    pub const fn describe(mut self, text: &'static str) -> Self {
        self.description = text;
        self
    }

    /// Overrides the `initial` attribute.
    pub const fn initial(mut self, initial: Option<Initial>) -> Self {
        self.initial = initial;
        self
    }

    /// Start value of a Real.
    pub const fn start(mut self, value: f64) -> Self {
        if let Kind::Real { ref mut start, .. } = self.kind {
            *start = Some(value);
        }
        self
    }

    /// Start value of an Integer or Enumeration.
    pub const fn start_int(mut self, value: i32) -> Self {
        match self.kind {
            Kind::Integer { ref mut start, .. } | Kind::Enumeration { ref mut start, .. } => {
                *start = Some(value)
            }
            _ => {}
        }
        self
    }

    /// Bounds of an Integer; values outside them are refused by `fmi2SetInteger`.
    pub const fn int_range(mut self, lo: i32, hi: i32) -> Self {
        if let Kind::Integer {
            ref mut min,
            ref mut max,
            ..
        } = self.kind
        {
            *min = Some(lo);
            *max = Some(hi);
        }
        self
    }

    /// Start value of a Boolean.
    pub const fn start_bool(mut self, value: bool) -> Self {
        if let Kind::Boolean { ref mut start } = self.kind {
            *start = Some(value);
        }
        self
    }

    /// Unit of a Real (must be in [`crate::units::UNITS`]).
    pub const fn unit(mut self, name: &'static str) -> Self {
        if let Kind::Real { ref mut unit, .. } = self.kind {
            *unit = Some(name);
        }
        self
    }

    /// Display unit of a Real (one of its unit's display units).
    pub const fn display_unit(mut self, name: &'static str) -> Self {
        if let Kind::Real {
            ref mut display_unit,
            ..
        } = self.kind
        {
            *display_unit = Some(name);
        }
        self
    }

    /// Lower bound of a Real; values below it are refused by `fmi2SetReal`.
    pub const fn min(mut self, value: f64) -> Self {
        if let Kind::Real { ref mut min, .. } = self.kind {
            *min = Some(value);
        }
        self
    }

    /// Upper bound of a Real; values above it are refused by `fmi2SetReal`.
    pub const fn max(mut self, value: f64) -> Self {
        if let Kind::Real { ref mut max, .. } = self.kind {
            *max = Some(value);
        }
        self
    }

    /// Nominal value of a Real.
    pub const fn nominal(mut self, value: f64) -> Self {
        if let Kind::Real {
            ref mut nominal, ..
        } = self.kind
        {
            *nominal = Some(value);
        }
        self
    }

    /// The Knowns (inputs, and continuous states in Model Exchange) an output or a state
    /// derivative depends on directly (ModelStructure `dependencies`).
    pub const fn depends_on(mut self, knowns: &'static [&'static str]) -> Self {
        self.depends_on = Some(knowns);
        self
    }

    /// Makes this variable the derivative of the continuous state `state` (a local
    /// `der(state)`, FMI 2.0 §2.2.7 `derivative`).
    pub const fn derivative_of(mut self, state: &'static str) -> Self {
        self.derivative_of = Some(state);
        self
    }

    /// The base type `fmi2Get*`/`fmi2Set*` use for this variable.
    pub const fn base_type(&self) -> BaseType {
        match self.kind {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
            Kind::String { .. } => BaseType::String,
        }
    }
}

/// An enumeration type of `TypeDefinitions`; items are numbered 1, 2, ... in order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumerationType {
    pub name: &'static str,
    pub description: &'static str,
    /// (item name, item description)
    pub items: &'static [(&'static str, &'static str)],
}

/// `DefaultExperiment`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub tolerance: Option<f64>,
}

/// Everything static about one FMU: the identity, the capability flags that differ between
/// the FMUs, the enumeration types, the default experiment and the variable table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelInfo {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub can_interpolate_inputs: bool,
    pub enumerations: &'static [EnumerationType],
    pub default_experiment: DefaultExperiment,
    pub variables: &'static [Variable],
    /// Model-specific log categories beyond the standard ones of [`crate::logger::CATEGORIES`].
    pub log_categories: &'static [(&'static str, &'static str)],
    /// FMI 2.0 `variableNamingConvention="structured"` (array elements as `name[k]`);
    /// `false` is "flat".
    pub structured_names: bool,
    /// The model has a Model Exchange face (`<ModelExchange>`, the [`crate::Model`]'s
    /// continuous-time methods): its states are the variables that the `der(...)`
    /// variables name ([`Variable::derivative_of`]).
    pub model_exchange: bool,
    /// Number of event indicators ([`crate::Model::event_indicators`]).
    pub event_indicators: usize,
    /// The model gives its partial derivatives ([`crate::Model::directional_derivative`]):
    /// `providesDirectionalDerivative` in both interfaces.
    pub directional_derivatives: bool,
    /// In co-simulation, first-order output derivatives from the partial derivatives
    /// (`maxOutputDerivativeOrder = 1`): `dy/dt = ∂y/∂x·ẋ + ∂y/∂u·u̇`, which holds for a model
    /// whose outputs do not depend on time explicitly (not a controller's reference).
    pub output_derivatives: bool,
}

impl ModelInfo {
    /// Value references of the continuous states, in the order of their derivatives.
    pub fn state_references(&self) -> impl Iterator<Item = usize> + '_ {
        self.variables.iter().filter_map(|d| {
            let state = d.derivative_of?;
            self.variables.iter().position(|v| v.name == state)
        })
    }

    /// Value references of the state derivatives, in table order.
    pub fn derivative_references(&self) -> impl Iterator<Item = usize> + '_ {
        self.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.derivative_of.is_some())
            .map(|(vr, _)| vr)
    }

    /// Number of continuous states.
    pub fn state_count(&self) -> usize {
        self.variables
            .iter()
            .filter(|v| v.derivative_of.is_some())
            .count()
    }
}

/// Declares a variable table and an enum whose discriminants are the value references:
///
/// ```ignore
/// fmi_export::variables! {
///     pub static VARIABLES: [Variable]; pub enum Var {
///         X_P = Variable::real("x_p", Output, Continuous).unit("m"),
///     }
/// }
/// ```
#[macro_export]
macro_rules! variables {
    (pub static $table:ident : [Variable]; pub enum $enum:ident { $($id:ident = $decl:expr),* $(,)? }) => {
        /// Value references of the variables, in the order of the table.
        #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(usize)]
        pub enum $enum { $($id),* }

        impl From<$enum> for usize {
            fn from(v: $enum) -> usize { v as usize }
        }

        /// The variable table; index = value reference.
        pub static $table: &[$crate::decl::Variable] = &[$($decl),*];
    };
}

/// A whole variable table as an array: `head` (a `variables!` table), then `tail`. Kept in a
/// `static OnceLock<[Variable; N]>`, the table lives in the library's static memory, not on
/// the heap, so unloading the library frees it. If `head` and `tail` together are not `N`
/// long, the missing entries are nameless (and the description fails validation).
pub fn table<const N: usize>(
    head: &[Variable],
    tail: impl Iterator<Item = Variable>,
) -> [Variable; N] {
    let mut all = head.iter().copied().chain(tail);
    std::array::from_fn(|_| {
        all.next().unwrap_or(Variable::real(
            "",
            Causality::Local,
            Variability::Continuous,
        ))
    })
}

/// `["name[1]", …, "name[6]"]`: the element names of a six-element array under the
/// structured naming convention (FMI 2.0 §2.2.9).
#[macro_export]
macro_rules! names6 {
    ($name:literal) => {
        [
            concat!($name, "[1]"),
            concat!($name, "[2]"),
            concat!($name, "[3]"),
            concat!($name, "[4]"),
            concat!($name, "[5]"),
            concat!($name, "[6]"),
        ]
    };
}

/// The elements of an array variable: copies of `template`, one per name (in order).
pub fn elements(
    template: Variable,
    names: &'static [&'static str],
) -> impl Iterator<Item = Variable> {
    names.iter().map(move |&name| Variable { name, ..template })
}

/// Real parameters of the given variability from (name, start, unit, display unit,
/// description) rows, for tables generated from a parameter list.
pub fn parameters(
    rows: impl Iterator<
        Item = (
            &'static str,
            f64,
            &'static str,
            Option<&'static str>,
            &'static str,
        ),
    >,
    variability: Variability,
) -> impl Iterator<Item = Variable> {
    rows.map(move |(name, start, unit, display, description)| {
        let v = Variable::real(name, Causality::Parameter, variability)
            .start(start)
            .unit(unit)
            .describe(description);
        match display {
            Some(d) => v.display_unit(d),
            None => v,
        }
    })
}

/// The integrator parameters every FMU with its own integrator inside `fmi2DoStep` declares
/// (the plants): one declaration of each, so both models describe them alike.
pub mod integrator {
    use super::{Causality::*, Variability::*, Variable};

    /// `tolerance`: the relative tolerance of the error-controlled integrator.
    pub const fn tolerance() -> Variable {
        Variable::real("tolerance", Parameter, Fixed)
            .start(1e-6)
            .min(1e-12)
            .max(1e-2)
            .describe("Relative tolerance of the integrator inside fmi2DoStep")
    }

    /// `tolerance_in_use`: `tolerance`, or the master's when that is smaller.
    pub const fn tolerance_in_use() -> Variable {
        Variable::real("tolerance_in_use", CalculatedParameter, Fixed).describe(
            "Relative tolerance of the integrator: tolerance, or fmi2SetupExperiment's tolerance when the master gives a smaller one",
        )
    }

    /// `fixed_step_error`: how coarse the last `fmi2DoStep`'s fixed steps were.
    pub const fn fixed_step_error() -> Variable {
        Variable::real("fixed_step_error", Local, Discrete).describe(
            "With fixed_steps > 0: the largest embedded error estimate of the last fmi2DoStep's steps in units of tolerance (the norm error control holds to 1; above 1 the steps are coarser than tolerance asks); 0 with error control",
        )
    }

    /// The integrator's work since initialisation, as of the last `fmi2DoStep`: `solver_steps`,
    /// `solver_rejected`, `solver_jacobians`, `solver_factorisations` (in this order; Reals,
    /// exact below 2^53).
    pub const SOLVER_COUNTS: [Variable; 4] = [
        count("solver_steps", "Accepted integrator steps since initialisation (as of the last fmi2DoStep; not rewound by fmi2SetFMUstate)"),
        count("solver_rejected", "Rejected integrator step attempts since initialisation (as of the last fmi2DoStep)"),
        count("solver_jacobians", "Jacobian evaluations of the integrator since initialisation (as of the last fmi2DoStep)"),
        count("solver_factorisations", "Factorisations of the integrator's iteration matrix since initialisation (as of the last fmi2DoStep)"),
    ];

    const fn count(name: &'static str, text: &'static str) -> Variable {
        Variable::real(name, Local, Discrete).describe(text)
    }

    /// `fixed_steps` as the integrator takes it (0 when unset; ≥ 0 by its declared range).
    pub fn fixed_steps_of(store: &crate::store::Store, vr: impl Into<usize>) -> u32 {
        u32::try_from(store.integer(vr)).unwrap_or(0)
    }

    /// Writes a `fmi2DoStep`'s work: `fixed_step_error` at `vr` (the coarseness of its fixed
    /// steps, 0 under error control) and the four [`SOLVER_COUNTS`] right after it.
    pub fn report_work(
        store: &mut crate::store::Store,
        vr: impl Into<usize>,
        fixed_step_error: f64,
        counts: [u64; 4],
    ) {
        let vr = vr.into();
        store.set_real(vr, fixed_step_error);
        for (k, n) in counts.into_iter().enumerate() {
            store.set_real(vr + 1 + k, n as f64);
        }
    }

    /// `fixed_steps`: 0 for error control, else that many equal steps per `fmi2DoStep`.
    pub const fn fixed_steps() -> Variable {
        Variable::integer("fixed_steps", Parameter, Fixed)
            .start_int(0)
            .int_range(0, 10_000)
            .describe("Bounded work for hardware-in-the-loop: 0 (default) integrates each fmi2DoStep with error control to tolerance; n > 0 takes exactly n equal linearly implicit steps per communication step, without error control")
    }
}
