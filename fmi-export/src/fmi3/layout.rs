//! The FMI 3.0 view of a variable table: the elements `a[1]` … `a[n]` of the table (FMI 2.0's
//! structured names) become one array variable `a` with `<Dimension start="n"/>`, `der(a[k])`
//! the array `der(a)`; every other row stays a scalar. FMI 3.0 adds two variables the table
//! does not hold: the independent variable `time` and the event indicators (a Float64 array:
//! FMI 3.0 names each event indicator by a variable, §2.4.8).
//!
//! Value references: a variable keeps the FMI 2.0 value reference of its first element, so a
//! scalar has the same value reference in both versions; `time` and the event indicators take
//! the two after the table.

use crate::decl::{Kind, ModelInfo, Variable};

/// What an FMI 3.0 variable holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Holds {
    /// Rows of the variable table, by FMI 2.0 value reference, in element order.
    Table(Vec<u32>),
    /// The independent variable.
    Time,
    /// The model's event indicators (`ModelInfo::event_indicators` of them).
    EventIndicators,
}

/// The FMI 3.0 type a variable is accessed with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type3 {
    Float64,
    Int32,
    /// Accessed with `fmi3GetInt64`/`fmi3SetInt64` (FMI 3.0 §2.4.7.6).
    Enumeration,
    Boolean,
    String,
}

impl Type3 {
    pub fn name(self) -> &'static str {
        match self {
            Type3::Float64 => "Float64",
            Type3::Int32 => "Int32",
            Type3::Enumeration => "Enumeration (Int64)",
            Type3::Boolean => "Boolean",
            Type3::String => "String",
        }
    }

    fn of(v: &Variable) -> Type3 {
        match v.kind {
            Kind::Real { .. } => Type3::Float64,
            Kind::Integer { .. } => Type3::Int32,
            Kind::Enumeration { .. } => Type3::Enumeration,
            Kind::Boolean { .. } => Type3::Boolean,
            Kind::String { .. } => Type3::String,
        }
    }
}

/// One FMI 3.0 variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable3 {
    pub name: String,
    pub value_reference: u32,
    pub ty: Type3,
    pub holds: Holds,
    /// `Some(n)`: an array of n elements.
    pub dimension: Option<usize>,
    /// The declaration of the first element (attributes common to all elements).
    pub template: Option<&'static Variable>,
}

impl Variable3 {
    /// The number of values it takes in a get or set.
    pub fn size(&self, info: &ModelInfo) -> usize {
        match &self.holds {
            Holds::Table(rows) => rows.len(),
            Holds::Time => 1,
            Holds::EventIndicators => info.event_indicators,
        }
    }
}

/// Every FMI 3.0 variable of a model, and where its values are.
#[derive(Clone, Debug)]
pub struct Layout {
    /// In description order: `time`, the table's variables, the event indicators.
    pub variables: Vec<Variable3>,
    /// Per FMI 3.0 value reference: its index in `variables`.
    by_vr: Vec<Option<usize>>,
    /// Per table row: the FMI 3.0 variable that holds it.
    pub owner: Vec<usize>,
    /// The model's state index of each element of FMI 3.0's continuous-state vector
    /// (the state-derivative variables in description order, element by element); `None`
    /// when the two orders agree.
    pub state_order: Option<Vec<usize>>,
}

/// `a[k]` → (`a`, k) for the last bracket of a name (`der(a[k])` → (`der(a)`, k)).
fn split_index(name: &str) -> Option<(String, usize)> {
    let open = name.rfind('[')?;
    let close = open + name[open..].find(']')?;
    let k: usize = name[open + 1..close].parse().ok()?;
    Some((format!("{}{}", &name[..open], &name[close + 1..]), k))
}

/// The declarations agree in everything but name, start, description and dependencies.
fn same_shape(a: &Variable, b: &Variable) -> bool {
    let strip = |v: &Variable| {
        let kind = match v.kind {
            Kind::Real {
                unit,
                display_unit,
                min,
                max,
                nominal,
                ..
            } => Kind::Real {
                start: None,
                unit,
                display_unit,
                min,
                max,
                nominal,
            },
            Kind::Integer { min, max, .. } => Kind::Integer {
                start: None,
                min,
                max,
            },
            Kind::Boolean { .. } => Kind::Boolean { start: None },
            Kind::String { .. } => Kind::String { start: None },
            Kind::Enumeration { declared_type, .. } => Kind::Enumeration {
                declared_type,
                start: None,
            },
        };
        (
            v.causality,
            v.variability,
            v.initial,
            kind,
            v.derivative_of.is_some(),
        )
    };
    strip(a) == strip(b)
}

impl Layout {
    /// The FMI 3.0 variables of `info`; `Err` when the elements of an array do not number
    /// 1…n in table order.
    pub fn of(info: &ModelInfo) -> Result<Layout, String> {
        let table = info.variables;
        let time = table.len() as u32;
        let mut variables = vec![Variable3 {
            name: "time".into(),
            value_reference: time,
            ty: Type3::Float64,
            holds: Holds::Time,
            dimension: None,
            template: None,
        }];
        let mut owner = vec![usize::MAX; table.len()];
        let scalar = |row: usize, v: &'static Variable| Variable3 {
            name: v.name.into(),
            value_reference: row as u32,
            ty: Type3::of(v),
            holds: Holds::Table(vec![row as u32]),
            dimension: None,
            template: Some(v),
        };
        for (row, v) in table.iter().enumerate() {
            if owner[row] != usize::MAX {
                continue;
            }
            let Some((name, 1)) = split_index(v.name) else {
                owner[row] = variables.len();
                variables.push(scalar(row, v));
                continue;
            };
            let mut rows = vec![row as u32];
            for (other, w) in table.iter().enumerate().skip(row + 1) {
                match split_index(w.name) {
                    Some((n, k)) if n == name => {
                        if k != rows.len() + 1 {
                            return Err(format!("{}: element {k} out of order", w.name));
                        }
                        rows.push(other as u32);
                    }
                    _ => {}
                }
            }
            // Elements that differ (a pose of lengths and angles) stay scalars under their
            // structured names, as FMI 3.0's naming convention allows.
            if rows.iter().any(|r| !same_shape(v, &table[*r as usize])) {
                for r in rows {
                    owner[r as usize] = variables.len();
                    variables.push(scalar(r as usize, &table[r as usize]));
                }
                continue;
            }
            for r in &rows {
                owner[*r as usize] = variables.len();
            }
            variables.push(Variable3 {
                name,
                value_reference: row as u32,
                ty: Type3::of(v),
                dimension: Some(rows.len()),
                holds: Holds::Table(rows),
                template: Some(v),
            });
        }
        if info.event_indicators > 0 {
            variables.push(Variable3 {
                name: "event_indicators".into(),
                value_reference: time + 1,
                ty: Type3::Float64,
                holds: Holds::EventIndicators,
                dimension: Some(info.event_indicators),
                template: None,
            });
        }
        let mut by_vr = vec![None; time as usize + 2];
        for (i, v) in variables.iter().enumerate() {
            by_vr[v.value_reference as usize] = Some(i);
        }
        let mut layout = Layout {
            variables,
            by_vr,
            owner,
            state_order: None,
        };
        layout.state_order = layout.permutation(info)?;
        Ok(layout)
    }

    /// FMI 3.0's state order against the model's (the table's derivative order).
    fn permutation(&self, info: &ModelInfo) -> Result<Option<Vec<usize>>, String> {
        let model: Vec<usize> = info.derivative_references().collect();
        let mut order = Vec::with_capacity(model.len());
        for v in self.derivatives() {
            if let Holds::Table(rows) = &v.holds {
                for r in rows {
                    let at = model.iter().position(|m| *m == *r as usize);
                    order.push(at.ok_or_else(|| format!("{} is not a state derivative", v.name))?);
                }
            }
        }
        let identity = order.iter().enumerate().all(|(i, m)| i == *m);
        Ok((!identity).then_some(order))
    }

    /// The state-derivative variables, in description order.
    pub fn derivatives(&self) -> impl Iterator<Item = &Variable3> {
        self.variables
            .iter()
            .filter(|v| v.template.is_some_and(|t| t.derivative_of.is_some()))
    }

    /// The variable with FMI 3.0 value reference `vr`.
    pub fn get(&self, vr: u32) -> Option<&Variable3> {
        let i = (*self.by_vr.get(vr as usize)?)?;
        self.variables.get(i)
    }

    /// The FMI 3.0 variable holding the table row named `name`.
    pub fn owner_of(&self, info: &ModelInfo, name: &str) -> Option<&Variable3> {
        let row = info.variables.iter().position(|v| v.name == name)?;
        self.variables.get(*self.owner.get(row)?)
    }
}

/// Why an FMI 3.0 value reference list cannot be served as table rows.
#[derive(Clone, Debug, PartialEq)]
pub enum Expansion {
    /// Every variable is in the table: these rows, in order.
    Rows,
    /// A variable outside the table (`time`, the event indicators) is among them.
    Special,
}

impl Layout {
    /// Appends the table rows of `vrs` (each of type `ty`) to `rows`: `Ok(Rows)`, or
    /// `Ok(Special)` when `time` or the event indicators are among them (nothing appended
    /// for those); `Err` names an unknown value reference or a type mismatch.
    pub fn expand(&self, vrs: &[u32], ty: Type3, rows: &mut Vec<u32>) -> Result<Expansion, String> {
        let mut kind = Expansion::Rows;
        for &vr in vrs {
            let v = self
                .get(vr)
                .ok_or_else(|| format!("no variable has value reference {vr}"))?;
            if v.ty != ty {
                return Err(format!(
                    "value reference {vr} is {} (a {}), not a {}",
                    v.name,
                    v.ty.name(),
                    ty.name()
                ));
            }
            match &v.holds {
                Holds::Table(r) => rows.extend_from_slice(r),
                Holds::Time | Holds::EventIndicators => kind = Expansion::Special,
            }
        }
        Ok(kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_split_at_their_last_index() {
        assert_eq!(split_index("p_1[3]"), Some(("p_1".into(), 3)));
        assert_eq!(split_index("der(q[4])"), Some(("der(q)".into(), 4)));
        assert_eq!(split_index("x_p"), None);
        assert_eq!(split_index("a[x]"), None);
    }
}
