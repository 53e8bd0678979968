//! The FMI 2.0 model description (`fmiModelDescription`, FMI 2.0.x §2.2) as plain Rust data.
//!
//! Field names follow the schema's attribute names in snake case. Optional attributes are
//! `Option`s; an empty list means the element is omitted when written.

/// `<fmiModelDescription>`: the root element.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    pub number_of_event_indicators: Option<u32>,
    pub model_exchange: Option<ModelExchange>,
    pub co_simulation: Option<CoSimulation>,
    pub unit_definitions: Vec<Unit>,
    pub type_definitions: Vec<SimpleType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub model_variables: Vec<ScalarVariable>,
    pub model_structure: ModelStructure,
}

/// `<ModelExchange>` and its capability flags (FMI 2.0 §3.3.1). Flags default to false.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelExchange {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub completed_integrator_step_not_needed: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// `<CoSimulation>` and its capability flags (FMI 2.0 §4.3.1). Flags default to false.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// `<Unit>` with its optional `<BaseUnit>` and `<DisplayUnit>`s.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Unit {
    pub name: String,
    pub base_unit: Option<BaseUnit>,
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>`: exponents of the SI base units, `factor` and `offset` (defaults 0, 1, 0).
#[derive(Clone, Debug, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
    pub offset: f64,
}

impl Default for BaseUnit {
    fn default() -> Self {
        BaseUnit {
            kg: 0,
            m: 0,
            s: 0,
            a: 0,
            k: 0,
            mol: 0,
            cd: 0,
            rad: 0,
            factor: 1.0,
            offset: 0.0,
        }
    }
}

/// `<DisplayUnit>`: `value_display = factor · value_unit + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

/// `<SimpleType>` of `<TypeDefinitions>`.
#[derive(Clone, Debug, PartialEq)]
pub struct SimpleType {
    pub name: String,
    pub description: Option<String>,
    pub kind: SimpleTypeKind,
}

/// The one child element of a `<SimpleType>`.
#[derive(Clone, Debug, PartialEq)]
pub enum SimpleTypeKind {
    Real(RealAttributes),
    Integer {
        quantity: Option<String>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean,
    String,
    Enumeration {
        quantity: Option<String>,
        items: Vec<EnumerationItem>,
    },
}

/// `<Item>` of an `<Enumeration>` type.
#[derive(Clone, Debug, PartialEq)]
pub struct EnumerationItem {
    pub name: String,
    pub value: i32,
    pub description: Option<String>,
}

/// Attributes a `<Real>` type definition and a `<Real>` variable share.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RealAttributes {
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub relative_quantity: Option<bool>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    pub unbounded: Option<bool>,
}

/// `<Category>` of `<LogCategories>`.
#[derive(Clone, Debug, PartialEq)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// `causality` of a `<ScalarVariable>` (FMI 2.0 §2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// `variability` of a `<ScalarVariable>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` of a `<ScalarVariable>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// `<ScalarVariable>` with its one type element.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the attribute is absent (the standard then implies a default, §2.2.7 table).
    pub initial: Option<Initial>,
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    pub kind: VariableKind,
}

/// The type element of a `<ScalarVariable>` and its type-specific attributes.
#[derive(Clone, Debug, PartialEq)]
pub enum VariableKind {
    Real {
        declared_type: Option<String>,
        attributes: RealAttributes,
        start: Option<f64>,
        /// 1-based index of the variable this one is the derivative of.
        derivative: Option<u32>,
        reinit: bool,
    },
    Integer {
        declared_type: Option<String>,
        min: Option<i32>,
        max: Option<i32>,
        start: Option<i32>,
    },
    Boolean {
        declared_type: Option<String>,
        start: Option<bool>,
    },
    String {
        declared_type: Option<String>,
        start: Option<String>,
    },
    Enumeration {
        declared_type: String,
        min: Option<i32>,
        max: Option<i32>,
        start: Option<i32>,
    },
}

/// `<ModelStructure>`: every list holds `<Unknown>`s by 1-based variable index.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

/// `<Unknown index=".." dependencies=".." dependenciesKind="..">`.
/// `dependencies: None` means the attribute is absent (depends on everything);
/// `Some(vec![])` means it is present and empty (depends on nothing).
#[derive(Clone, Debug, PartialEq)]
pub struct Unknown {
    pub index: u32,
    pub dependencies: Option<Vec<u32>>,
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

/// `dependenciesKind` entries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DependencyKind {
    Dependent,
    Constant,
    Fixed,
    Tunable,
    Discrete,
}

// ---------------------------------------------------------------------------------------------
// Helpers: the XML spelling of the enumerated attributes and small accessors.
// ---------------------------------------------------------------------------------------------

impl Causality {
    /// All causalities, in the column order of the FMI 2.0 §2.2.7 table.
    pub const ALL: [Causality; 6] = [
        Causality::Parameter,
        Causality::CalculatedParameter,
        Causality::Input,
        Causality::Output,
        Causality::Local,
        Causality::Independent,
    ];

    /// The attribute value as spelled in the schema.
    pub fn xml_name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }

    /// Parses the schema spelling; `None` for anything else.
    pub fn from_xml_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.xml_name() == s)
    }
}

impl Variability {
    /// All variabilities, in the row order of the FMI 2.0 §2.2.7 table.
    pub const ALL: [Variability; 5] = [
        Variability::Constant,
        Variability::Fixed,
        Variability::Tunable,
        Variability::Discrete,
        Variability::Continuous,
    ];

    /// The attribute value as spelled in the schema.
    pub fn xml_name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }

    /// Parses the schema spelling; `None` for anything else.
    pub fn from_xml_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.xml_name() == s)
    }
}

impl Initial {
    /// All values of `initial`.
    pub const ALL: [Initial; 3] = [Initial::Exact, Initial::Approx, Initial::Calculated];

    /// The attribute value as spelled in the schema.
    pub fn xml_name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }

    /// Parses the schema spelling; `None` for anything else.
    pub fn from_xml_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.xml_name() == s)
    }
}

impl DependencyKind {
    /// All values of a `dependenciesKind` entry.
    pub const ALL: [DependencyKind; 5] = [
        DependencyKind::Dependent,
        DependencyKind::Constant,
        DependencyKind::Fixed,
        DependencyKind::Tunable,
        DependencyKind::Discrete,
    ];

    /// The list entry as spelled in the schema.
    pub fn xml_name(self) -> &'static str {
        match self {
            DependencyKind::Dependent => "dependent",
            DependencyKind::Constant => "constant",
            DependencyKind::Fixed => "fixed",
            DependencyKind::Tunable => "tunable",
            DependencyKind::Discrete => "discrete",
        }
    }

    /// Parses the schema spelling; `None` for anything else.
    pub fn from_xml_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.xml_name() == s)
    }
}

impl VariableKind {
    /// The type element's name: "Real", "Integer", "Boolean", "String" or "Enumeration".
    pub fn type_name(&self) -> &'static str {
        match self {
            VariableKind::Real { .. } => "Real",
            VariableKind::Integer { .. } => "Integer",
            VariableKind::Boolean { .. } => "Boolean",
            VariableKind::String { .. } => "String",
            VariableKind::Enumeration { .. } => "Enumeration",
        }
    }

    /// The `declaredType` attribute, if any.
    pub fn declared_type(&self) -> Option<&str> {
        match self {
            VariableKind::Real { declared_type, .. }
            | VariableKind::Integer { declared_type, .. }
            | VariableKind::Boolean { declared_type, .. }
            | VariableKind::String { declared_type, .. } => declared_type.as_deref(),
            VariableKind::Enumeration { declared_type, .. } => Some(declared_type),
        }
    }

    /// Whether a `start` attribute is present.
    pub fn has_start(&self) -> bool {
        match self {
            VariableKind::Real { start, .. } => start.is_some(),
            VariableKind::Integer { start, .. } => start.is_some(),
            VariableKind::Boolean { start, .. } => start.is_some(),
            VariableKind::String { start, .. } => start.is_some(),
            VariableKind::Enumeration { start, .. } => start.is_some(),
        }
    }
}

impl SimpleTypeKind {
    /// The type element's name: "Real", "Integer", "Boolean", "String" or "Enumeration".
    pub fn type_name(&self) -> &'static str {
        match self {
            SimpleTypeKind::Real(_) => "Real",
            SimpleTypeKind::Integer { .. } => "Integer",
            SimpleTypeKind::Boolean => "Boolean",
            SimpleTypeKind::String => "String",
            SimpleTypeKind::Enumeration { .. } => "Enumeration",
        }
    }
}

impl ModelDescription {
    /// The variable with the 1-based ModelVariables `index` (as used by ModelStructure and
    /// the `derivative` attribute, FMI 2.0 §2.2.8), if it exists.
    pub fn variable_by_index(&self, index: u32) -> Option<&ScalarVariable> {
        let i = usize::try_from(index).ok()?.checked_sub(1)?;
        self.model_variables.get(i)
    }

    /// The `<SimpleType>` named `name`, if defined.
    pub fn simple_type(&self, name: &str) -> Option<&SimpleType> {
        self.type_definitions.iter().find(|t| t.name == name)
    }

    /// The `<Unit>` named `name`, if defined.
    pub fn unit(&self, name: &str) -> Option<&Unit> {
        self.unit_definitions.iter().find(|u| u.name == name)
    }
}
