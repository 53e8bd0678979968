//! The value store: every variable's current value, indexed by value reference, typed by
//! its declaration. Inputs also carry the first time derivative given by
//! `fmi2SetRealInputDerivatives`.

use crate::bytes::{ByteReader, ByteWriter};
use crate::decl::{Kind, Variable};

/// The values of one instance.
#[derive(Debug)]
pub struct Store {
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    strings: Vec<String>,
    /// d/dt of Real inputs over the next step (0 unless set after the value).
    slopes: Vec<f64>,
    /// Counts changes of `strings`, so that a copy skips them when they are the same (the
    /// rollback copy taken before every step and every set in stepComplete).
    strings_generation: u64,
    /// Names the parameter values held: a new number, never used before in this process,
    /// whenever the importer sets a parameter ([`Store::parameters_changed`]), so that a
    /// model's values kept per point ([`crate::partials::AtPoint`]) can include it in their
    /// key (a restored FMU state brings back its own number with its own values).
    parameter_revision: u64,
}

/// The source of [`Store::parameter_revision`]'s numbers.
static REVISIONS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

fn new_revision() -> u64 {
    REVISIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl PartialEq for Store {
    /// The values (not the bookkeeping).
    fn eq(&self, other: &Self) -> bool {
        self.reals == other.reals
            && self.integers == other.integers
            && self.booleans == other.booleans
            && self.strings == other.strings
            && self.slopes == other.slopes
    }
}

impl Clone for Store {
    fn clone(&self) -> Self {
        Store {
            reals: self.reals.clone(),
            integers: self.integers.clone(),
            booleans: self.booleans.clone(),
            strings: self.strings.clone(),
            slopes: self.slopes.clone(),
            strings_generation: self.strings_generation,
            parameter_revision: self.parameter_revision,
        }
    }

    /// Field by field, reusing the allocations (no heap allocation between stores of one
    /// model, whose strings fit): the rollback copy taken before every step.
    fn clone_from(&mut self, source: &Self) {
        self.reals.clone_from(&source.reals);
        self.integers.clone_from(&source.integers);
        self.booleans.clone_from(&source.booleans);
        if self.strings_generation != source.strings_generation
            || self.strings.len() != source.strings.len()
        {
            self.strings.clone_from(&source.strings);
            self.strings_generation = source.strings_generation;
        }
        self.slopes.clone_from(&source.slopes);
        self.parameter_revision = source.parameter_revision;
    }
}

impl Store {
    /// A store holding every declared start value (0 / false / "" where none is declared).
    pub fn new(variables: &[Variable]) -> Self {
        let n = variables.len();
        let mut store = Store {
            reals: vec![0.0; n],
            integers: vec![0; n],
            booleans: vec![false; n],
            strings: vec![String::new(); n],
            slopes: vec![0.0; n],
            strings_generation: 0,
            parameter_revision: new_revision(),
        };
        for (vr, v) in variables.iter().enumerate() {
            match v.kind {
                Kind::Real { start, .. } => store.reals[vr] = start.unwrap_or(0.0),
                Kind::Integer { start, .. } => store.integers[vr] = start.unwrap_or(0),
                Kind::Enumeration { start, .. } => store.integers[vr] = start.unwrap_or(1),
                Kind::Boolean { start } => store.booleans[vr] = start.unwrap_or(false),
                Kind::String { start } => store.strings[vr] = start.unwrap_or("").to_owned(),
            }
        }
        store
    }

    /// The number of the parameter values held (see the field's description): equal
    /// numbers, equal parameters.
    pub fn parameter_revision(&self) -> u64 {
        self.parameter_revision
    }

    /// Records that a parameter was set: the values get a new [`Store::parameter_revision`].
    pub fn parameters_changed(&mut self) {
        self.parameter_revision = new_revision();
    }

    /// The Real at `vr` (0 for a value reference that is not a Real).
    pub fn real(&self, vr: impl Into<usize>) -> f64 {
        self.reals.get(vr.into()).copied().unwrap_or(0.0)
    }

    /// Sets the Real at `vr`.
    pub fn set_real(&mut self, vr: impl Into<usize>, value: f64) {
        if let Some(slot) = self.reals.get_mut(vr.into()) {
            *slot = value;
        }
    }

    /// The Integer or Enumeration at `vr`.
    pub fn integer(&self, vr: impl Into<usize>) -> i32 {
        self.integers.get(vr.into()).copied().unwrap_or(0)
    }

    /// Sets the Integer or Enumeration at `vr`.
    pub fn set_integer(&mut self, vr: impl Into<usize>, value: i32) {
        if let Some(slot) = self.integers.get_mut(vr.into()) {
            *slot = value;
        }
    }

    /// The Boolean at `vr`.
    pub fn boolean(&self, vr: impl Into<usize>) -> bool {
        self.booleans.get(vr.into()).copied().unwrap_or(false)
    }

    /// Sets the Boolean at `vr`.
    pub fn set_boolean(&mut self, vr: impl Into<usize>, value: bool) {
        if let Some(slot) = self.booleans.get_mut(vr.into()) {
            *slot = value;
        }
    }

    /// The first value reference whose Real is not finite (slots of other types hold 0).
    pub fn first_non_finite_real(&self) -> Option<usize> {
        // A fold without early exit, which the compiler vectorises: this runs after every
        // step and every set.
        if !self.reals.iter().fold(false, |bad, x| bad | !x.is_finite()) {
            None
        } else {
            self.reals.iter().position(|x| !x.is_finite())
        }
    }

    /// The String at `vr`.
    pub fn string(&self, vr: impl Into<usize>) -> &str {
        self.strings
            .get(vr.into())
            .map(String::as_str)
            .unwrap_or("")
    }

    /// Sets the String at `vr`.
    pub fn set_string(&mut self, vr: impl Into<usize>, value: &str) {
        if let Some(slot) = self.strings.get_mut(vr.into()) {
            value.clone_into(slot);
            self.strings_generation += 1;
        }
    }

    /// The slope of the Real input at `vr` for the coming step.
    pub fn slope(&self, vr: impl Into<usize>) -> f64 {
        self.slopes.get(vr.into()).copied().unwrap_or(0.0)
    }

    /// Moves every Real with a slope along it by `h`: `x ← x + slope·h`.
    pub fn advance_slopes(&mut self, h: f64) {
        for (x, slope) in self.reals.iter_mut().zip(&self.slopes) {
            if *slope != 0.0 {
                *x += slope * h;
            }
        }
    }

    /// Sets the slope of the Real input at `vr`.
    pub fn set_slope(&mut self, vr: impl Into<usize>, value: f64) {
        if let Some(slot) = self.slopes.get_mut(vr.into()) {
            *slot = value;
        }
    }

    /// Appends every value to `w` (part of the serialized FMU state).
    pub fn write(&self, w: &mut ByteWriter) {
        w.u64(self.reals.len() as u64);
        for i in 0..self.reals.len() {
            w.f64(self.reals[i]);
            w.i32(self.integers[i]);
            w.bool(self.booleans[i]);
            w.str(&self.strings[i]);
            w.f64(self.slopes[i]);
        }
    }

    /// Reads values written by [`Store::write`] into a store shaped like `self`.
    pub fn read(&self, r: &mut ByteReader) -> Result<Store, String> {
        let n = r.u64()? as usize;
        if n != self.reals.len() {
            return Err(format!(
                "the state holds {n} variables, this FMU has {}",
                self.reals.len()
            ));
        }
        let mut out = self.clone();
        out.strings_generation += 1;
        for i in 0..n {
            out.reals[i] = r.f64()?;
            out.integers[i] = r.i32()?;
            out.booleans[i] = r.bool()?;
            out.strings[i] = r.str()?;
            out.slopes[i] = r.f64()?;
        }
        Ok(out)
    }
}
