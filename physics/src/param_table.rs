//! Parameters as tables: name, unit, display unit, description and accessors of every field
//! of a parameter struct, declared once beside the struct. An FMU declares its parameters
//! from a [`ParamSet`], the actuator's table followed by its mechanism's, so names, units and
//! defaults cannot drift apart between the plants and the controllers' models of them.

/// A refused parameter value: which parameter, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamError {
    /// The parameter's spec name.
    pub name: &'static str,
    /// What is wrong with its value.
    pub reason: String,
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "parameter `{}`: {}", self.name, self.reason)
    }
}

impl std::error::Error for ParamError {}

/// `Err` refusing parameter `name` for `reason`.
pub(crate) fn refuse(name: &'static str, reason: String) -> Result<(), ParamError> {
    Err(ParamError { name, reason })
}

/// One parameter of a parameter struct `P`.
#[derive(Debug)]
pub struct ParamField<P> {
    pub name: &'static str,
    pub unit: &'static str,
    pub display_unit: Option<&'static str>,
    pub description: &'static str,
    pub get: fn(&P) -> f64,
    pub set: fn(&mut P, f64),
}

impl<P> Clone for ParamField<P> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<P> Copy for ParamField<P> {}

/// A parameter's declaration without its accessors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamMeta {
    pub name: &'static str,
    pub unit: &'static str,
    pub display_unit: Option<&'static str>,
    pub description: &'static str,
}

impl<P> ParamField<P> {
    /// The declaration.
    pub fn meta(&self) -> ParamMeta {
        ParamMeta {
            name: self.name,
            unit: self.unit,
            display_unit: self.display_unit,
            description: self.description,
        }
    }
}

/// `pub const NAME: &[ParamField<Struct>]` with one entry per `field: unit, display, description;`.
#[macro_export]
macro_rules! param_fields {
    ($(#[$doc:meta])* $vis:vis const $table:ident: $ty:ty { $($field:ident : $unit:literal, $display:expr, $description:literal;)* }) => {
        $(#[$doc])*
        $vis const $table: &[$crate::param_table::ParamField<$ty>] = &[$(
            $crate::param_table::ParamField {
                name: stringify!($field),
                unit: $unit,
                display_unit: $display,
                description: $description,
                get: |p| p.$field,
                set: |p, v| p.$field = v,
            }
        ),*];
    };
}

/// The range rules every parameter struct shares: every field of `table` finite, the fields
/// named in `positive` > 0, those in `non_negative` ≥ 0; the error names the first field
/// that breaks a rule.
pub fn check_ranges<P>(
    p: &P,
    table: &[ParamField<P>],
    positive: &[&str],
    non_negative: &[&str],
) -> Result<(), ParamError> {
    let value = |name: &str| {
        table
            .iter()
            .find(|f| f.name == name)
            .map_or(f64::NAN, |f| (f.get)(p))
    };
    if let Some((f, v)) = table
        .iter()
        .map(|f| (f, (f.get)(p)))
        .find(|(_, v)| !v.is_finite())
    {
        return refuse(f.name, format!("must be finite, is {v}"));
    }
    for (names, ok, rule) in [
        (positive, (|v| v > 0.0) as fn(f64) -> bool, "> 0"),
        (non_negative, |v| v >= 0.0, ">= 0"),
    ] {
        if let Some((name, v)) = names.iter().map(|n| (*n, value(n))).find(|(_, v)| !ok(*v)) {
            return Err(ParamError {
                name: field_name(table, name),
                reason: format!("must be {rule}, is {v}"),
            });
        }
    }
    Ok(())
}

/// The table's own `'static` name for `name`.
fn field_name<P>(table: &[ParamField<P>], name: &str) -> &'static str {
    table
        .iter()
        .find(|f| f.name == name)
        .map_or("?", |f| f.name)
}

/// The rows an FMU's variable table declares for a parameter set: name, default, unit,
/// display unit and description of each parameter, in order.
pub fn declaration_rows<P: ParamSet>() -> impl Iterator<
    Item = (
        &'static str,
        f64,
        &'static str,
        Option<&'static str>,
        &'static str,
    ),
> {
    (0..P::LEN).map(|i| {
        let f = P::meta(i);
        (
            f.name,
            P::default_value(i),
            f.unit,
            f.display_unit,
            f.description,
        )
    })
}

/// The parameters an FMU declares: the actuator's, then its mechanism's, in table order.
pub trait ParamSet: Copy + Default + 'static {
    /// Number of parameters.
    const LEN: usize;
    /// The declaration of parameter `i`.
    fn meta(i: usize) -> ParamMeta;
    /// The value of parameter `i`.
    fn get(&self, i: usize) -> f64;
    /// Sets parameter `i`.
    fn set(&mut self, i: usize, value: f64);
    /// Every rule of the model; the error names the parameter.
    fn validate(&self) -> Result<(), ParamError>;

    /// The index of the parameter `name`.
    fn index_of(name: &str) -> Option<usize> {
        (0..Self::LEN).find(|&i| Self::meta(i).name == name)
    }

    /// The default of parameter `i`.
    fn default_value(i: usize) -> f64 {
        Self::default().get(i)
    }

    /// The parameters read from `value(i)`, the value of parameter `i`.
    fn from_values(value: impl Fn(usize) -> f64) -> Self {
        let mut p = Self::default();
        for i in 0..Self::LEN {
            p.set(i, value(i));
        }
        p
    }

    /// Checks `value` for parameter `index` against `self`: refused (with the parameter's name
    /// and the rule) when the set with it fails [`ParamSet::validate`] for that very
    /// parameter. `Ok` for an index that is not a parameter.
    fn check(&self, index: usize, value: f64) -> Result<(), String> {
        if index >= Self::LEN {
            return Ok(());
        }
        let mut p = *self;
        p.set(index, value);
        match p.validate() {
            Err(e) if e.name == Self::meta(index).name => Err(e.to_string()),
            _ => Ok(()),
        }
    }
}

/// Implements [`ParamSet`] for a struct of two parameter parts with their tables:
/// `two_part_params!(Plant { actuator: ACTUATOR_FIELDS, beam: BEAM_FIELDS })`.
#[macro_export]
macro_rules! two_part_params {
    ($ty:ty { $first:ident : $first_table:expr, $second:ident : $second_table:expr }) => {
        impl $crate::param_table::ParamSet for $ty {
            const LEN: usize = $first_table.len() + $second_table.len();
            fn meta(i: usize) -> $crate::param_table::ParamMeta {
                match $first_table.get(i) {
                    Some(f) => f.meta(),
                    None => $second_table[i - $first_table.len()].meta(),
                }
            }
            fn get(&self, i: usize) -> f64 {
                match $first_table.get(i) {
                    Some(f) => (f.get)(&self.$first),
                    None => $second_table
                        .get(i - $first_table.len())
                        .map_or(f64::NAN, |f| (f.get)(&self.$second)),
                }
            }
            fn set(&mut self, i: usize, value: f64) {
                match $first_table.get(i) {
                    Some(f) => (f.set)(&mut self.$first, value),
                    None => {
                        if let Some(f) = $second_table.get(i - $first_table.len()) {
                            (f.set)(&mut self.$second, value)
                        }
                    }
                }
            }
            fn validate(&self) -> Result<(), $crate::param_table::ParamError> {
                <$ty>::validate(self)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PlantParams;

    #[test]
    fn every_field_is_listed_once_and_accessors_match_names() {
        // Setting each field to a distinct value and reading all back shows that no two
        // entries share an accessor.
        let p = PlantParams::from_values(|i| 1000.0 + i as f64);
        for i in 0..PlantParams::LEN {
            assert_eq!(p.get(i), 1000.0 + i as f64, "{}", PlantParams::meta(i).name);
        }
        assert_eq!(PlantParams::LEN, 41);
        let debug = format!("{:?}", PlantParams::default());
        for i in 0..PlantParams::LEN {
            let name = PlantParams::meta(i).name;
            assert!(
                debug.contains(&format!(" {name}: ")),
                "{name} is not a field"
            );
        }
        // The structs have exactly as many number fields as the tables.
        assert_eq!(debug.matches(": ").count() - 2, PlantParams::LEN, "{debug}");
    }

    #[test]
    fn check_names_the_refused_parameter() {
        let p = PlantParams::default();
        let a_1 = PlantParams::index_of("A_1").unwrap();
        let err = p.check(a_1, -1.0).unwrap_err();
        assert!(err.contains("A_1"), "{err}");
        assert!(p.check(a_1, 7e-4).is_ok());
        assert!(p.check(PlantParams::LEN, -1.0).is_ok());
    }
}
