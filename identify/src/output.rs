//! Estimates as FMU parameter values: the plant's `[[fmu]]` entry for the master's scenario
//! files (`scenarios/README.md`, format 2) and a JSON object for fmpy's `start_values`. Names
//! are the FMU's parameter names, values SI.

/// The head of the plant's entry in a scenario file (format 2): the parameters follow.
pub const PLANT_ENTRY: &str = "\
# The plant's entry of a scenario file (format 2, scenarios/README.md): put it in place of
# the plant's [[fmu]] entry (and its path where the FMU is), or copy the lines below
# [fmu.parameters] into that entry's parameters.
[[fmu]]
name = \"plant\"
path = \"../dist/HydraulicServo.fmu\"
[fmu.parameters]
";

/// One parameter value for the FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct Value {
    pub name: String,
    pub value: f64,
    /// Shown after the value in the TOML (e.g. the standard error).
    pub note: String,
}

/// The parameters written by one identification, with header comments.
#[derive(Clone, Debug, Default)]
pub struct ParamSet {
    pub comments: Vec<String>,
    pub values: Vec<Value>,
}

/// A number in a form both TOML and JSON read exactly: the shortest round-trip
/// representation, exponent form (`6.57e8`, `1e-9`).
pub fn number(v: f64) -> String {
    format!("{v:e}")
}

impl ParamSet {
    pub fn push(&mut self, name: &str, value: f64, note: impl Into<String>) {
        self.values.push(Value {
            name: name.to_string(),
            value,
            note: note.into(),
        });
    }

    /// The plant's `[[fmu]]` entry of a format-2 scenario file, with these parameters.
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        for c in &self.comments {
            s.push_str(&format!("# {c}\n"));
        }
        s.push_str(PLANT_ENTRY);
        for v in &self.values {
            if v.note.is_empty() {
                s.push_str(&format!("{} = {}\n", v.name, number(v.value)));
            } else {
                s.push_str(&format!(
                    "{} = {}    # {}\n",
                    v.name,
                    number(v.value),
                    v.note
                ));
            }
        }
        s
    }

    /// The JSON object `{"name": value, ...}`.
    pub fn to_json(&self) -> String {
        let body: Vec<String> = self
            .values
            .iter()
            .map(|v| format!("  \"{}\": {}", v.name, number(v.value)))
            .collect();
        format!("{{\n{}\n}}\n", body.join(",\n"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_formats_are_well_formed() {
        for v in [6.57e8, 1.072e-12, 3.75e7, 1.0, 0.000123456789, 300.0] {
            assert_eq!(number(v).parse::<f64>().unwrap(), v);
        }
        let mut p = ParamSet::default();
        p.comments.push("test".into());
        p.push("R_11", 6.57e8, "± 1e6");
        p.push("C_11", 1.072e-12, "");
        let toml = p.to_toml();
        assert!(
            toml.contains("[fmu.parameters]\nR_11 = 6.57e8    # ± 1e6\nC_11 = 1.072e-12\n"),
            "{toml}"
        );
        assert_eq!(
            p.to_json(),
            "{\n  \"R_11\": 6.57e8,\n  \"C_11\": 1.072e-12\n}\n"
        );
    }
}
