//! Parameter and start values as given by a user or a scenario file.

use std::fmt;

/// A value to set on an FMU variable before initialization.
///
/// | variable type | accepted values |
/// |---|---|
/// | Real | `Real`, `Integer` (converted exactly) |
/// | Integer | `Integer` |
/// | Boolean | `Boolean` |
/// | Enumeration | `Enum(item name)`, resolved through the model description's `<TypeDefinitions>`, or `Integer` (the item's value, checked against the items) |
/// | String | `Enum(text)`: a scenario's strings name enumeration items or are a String's value |
/// | Binary (FMI 3.0) | `Enum(hexadecimal digits)`, two per byte (`"ff00a5"`) |
///
/// Anything else (e.g. a `Real` on an Enumeration, a `Boolean` on a Real) is a type error
/// naming the FMU and the variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    /// A string: an enumeration item by name, or the value of a String variable.
    Enum(String),
}

impl Value {
    /// What kind of value this is, for messages ("Real value 2.5").
    pub fn describe(&self) -> String {
        match self {
            Value::Real(x) => format!("Real value {x}"),
            Value::Integer(n) => format!("Integer value {n}"),
            Value::Boolean(b) => format!("Boolean value {b}"),
            Value::Enum(item) => format!("enumeration item {item:?}"),
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Integer(n) => write!(f, "{n}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::Enum(item) => write!(f, "{item:?}"),
        }
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Real(x)
    }
}

impl From<i32> for Value {
    fn from(n: i32) -> Self {
        Value::Integer(n)
    }
}

impl From<bool> for Value {
    fn from(b: bool) -> Self {
        Value::Boolean(b)
    }
}

impl From<&str> for Value {
    fn from(item: &str) -> Self {
        Value::Enum(item.to_owned())
    }
}
