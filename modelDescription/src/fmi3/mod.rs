//! The FMI 3.0 model description (`fmiModelDescription`, FMI 3.0.2 §2.4) as plain Rust data,
//! and its writer ([`write`]). The parts FMI 3.0 shares with FMI 2.0 (units, log categories,
//! the default experiment, causality, variability, initial, dependency kinds) are the FMI 2.0
//! types of [`crate::model`].
//!
//! Value references name everything: `derivative`, ModelStructure entries and their
//! dependencies refer to variables by value reference, not by index as in FMI 2.0.

pub mod read;
pub mod validate;
pub mod write;

pub use crate::model::{
    Causality, DefaultExperiment, DependencyKind, EnumerationItem, Initial, LogCategory,
    RealAttributes, Unit, Variability,
};

/// `<fmiModelDescription fmiVersion="3.0">`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelDescription {
    pub model_name: String,
    pub instantiation_token: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    pub model_exchange: Option<ModelExchange>,
    pub co_simulation: Option<CoSimulation>,
    /// A `<ScheduledExecution>` element is present (read, not written: the project's FMUs
    /// do not offer it).
    pub scheduled_execution: bool,
    pub unit_definitions: Vec<Unit>,
    pub type_definitions: Vec<EnumerationType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub model_variables: Vec<Variable>,
    pub model_structure: ModelStructure,
}

/// `<ModelExchange>` (FMI 3.0 §3.4). Flags default to false.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelExchange {
    pub model_identifier: String,
    pub needs_completed_integrator_step: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivatives: bool,
    pub provides_adjoint_derivatives: bool,
}

/// `<CoSimulation>` (FMI 3.0 §4.4). Flags default to false.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivatives: bool,
    pub provides_adjoint_derivatives: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub max_output_derivative_order: u32,
    pub has_event_mode: bool,
}

/// `<EnumerationType>` of `<TypeDefinitions>` (the only type definition the project uses).
#[derive(Clone, Debug, PartialEq)]
pub struct EnumerationType {
    pub name: String,
    pub description: Option<String>,
    pub items: Vec<EnumerationItem>,
}

/// A variable: a scalar, or an array with fixed `dimensions` (`<Dimension start="n"/>`,
/// row-major); `start` then holds every element.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the attribute is absent (the standard's default for the combination).
    pub initial: Option<Initial>,
    pub kind: VariableKind,
    pub dimensions: Vec<u64>,
    /// The names of its `<Alias>` elements (read, not written).
    pub aliases: Vec<String>,
}

/// The variable's element name and its type-specific attributes.
#[derive(Clone, Debug, PartialEq)]
pub enum VariableKind {
    Float64 {
        attributes: RealAttributes,
        start: Vec<f64>,
        /// Value reference of the state this is the derivative of.
        derivative: Option<u32>,
    },
    Int32 {
        min: Option<i32>,
        max: Option<i32>,
        start: Vec<i32>,
    },
    Boolean {
        start: Vec<bool>,
    },
    String {
        start: Vec<String>,
    },
    Enumeration {
        declared_type: String,
        start: Vec<i64>,
    },
    /// The types the project's FMUs do not use but other FMUs do (read, not written).
    Float32 {
        start: Vec<f64>,
        derivative: Option<u32>,
    },
    /// Int8, UInt8, Int16, UInt16, UInt32, Int64, UInt64 (values as `i128`: every one fits).
    Integer {
        ty: IntType,
        start: Vec<i128>,
    },
    Binary {
        start: Vec<Vec<u8>>,
    },
    Clock,
}

/// The integer types besides Int32.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntType {
    Int8,
    UInt8,
    Int16,
    UInt16,
    UInt32,
    Int64,
    UInt64,
}

impl IntType {
    pub const ALL: [IntType; 7] = [
        IntType::Int8,
        IntType::UInt8,
        IntType::Int16,
        IntType::UInt16,
        IntType::UInt32,
        IntType::Int64,
        IntType::UInt64,
    ];

    /// The element name.
    pub fn name(self) -> &'static str {
        match self {
            IntType::Int8 => "Int8",
            IntType::UInt8 => "UInt8",
            IntType::Int16 => "Int16",
            IntType::UInt16 => "UInt16",
            IntType::UInt32 => "UInt32",
            IntType::Int64 => "Int64",
            IntType::UInt64 => "UInt64",
        }
    }

    /// The range of the type.
    pub fn range(self) -> (i128, i128) {
        match self {
            IntType::Int8 => (i8::MIN.into(), i8::MAX.into()),
            IntType::UInt8 => (0, u8::MAX.into()),
            IntType::Int16 => (i16::MIN.into(), i16::MAX.into()),
            IntType::UInt16 => (0, u16::MAX.into()),
            IntType::UInt32 => (0, u32::MAX.into()),
            IntType::Int64 => (i64::MIN.into(), i64::MAX.into()),
            IntType::UInt64 => (0, u64::MAX.into()),
        }
    }
}

impl VariableKind {
    /// The element name of the type ("Float64", "Int32", ...).
    pub fn type_name(&self) -> &'static str {
        match self {
            VariableKind::Float64 { .. } => "Float64",
            VariableKind::Int32 { .. } => "Int32",
            VariableKind::Boolean { .. } => "Boolean",
            VariableKind::String { .. } => "String",
            VariableKind::Enumeration { .. } => "Enumeration",
            VariableKind::Float32 { .. } => "Float32",
            VariableKind::Integer { ty, .. } => ty.name(),
            VariableKind::Binary { .. } => "Binary",
            VariableKind::Clock => "Clock",
        }
    }

    /// The `derivative` attribute of a Float variable.
    pub fn derivative(&self) -> Option<u32> {
        match self {
            VariableKind::Float64 { derivative, .. } | VariableKind::Float32 { derivative, .. } => {
                *derivative
            }
            _ => None,
        }
    }
}

impl Variable {
    /// The number of scalar elements (1 for a scalar).
    pub fn size(&self) -> u64 {
        self.dimensions.iter().product()
    }
}

/// `<ModelStructure>` (FMI 3.0 §2.4.8): each list in the order the standard requires (the
/// continuous state derivatives in the order of the state vector).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub continuous_state_derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    pub event_indicators: Vec<Unknown>,
}

/// One entry: the unknown's value reference and, when `dependencies` is `Some`, exactly the
/// Knowns it depends on (by value reference; `Some(vec![])`: on none).
#[derive(Clone, Debug, PartialEq)]
pub struct Unknown {
    pub value_reference: u32,
    pub dependencies: Option<Vec<u32>>,
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

impl ModelDescription {
    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&Variable> {
        self.model_variables
            .iter()
            .find(|v| v.value_reference == vr)
    }

    /// The number of continuous states: the elements of every state derivative.
    pub fn number_of_continuous_states(&self) -> u64 {
        self.element_count(&self.model_structure.continuous_state_derivatives)
    }

    /// The number of event indicators: the elements of every event indicator variable.
    pub fn number_of_event_indicators(&self) -> u64 {
        self.element_count(&self.model_structure.event_indicators)
    }

    fn element_count(&self, list: &[Unknown]) -> u64 {
        list.iter()
            .filter_map(|u| self.variable(u.value_reference))
            .map(Variable::size)
            .sum()
    }
}
