//! The value store: every variable's current value, indexed by value reference, typed by
//! its declaration. Inputs also carry the first time derivative given by
//! `fmi2SetRealInputDerivatives`.

use crate::bytes::{ByteReader, ByteWriter};
use crate::decl::{Kind, Variable};

/// The values of one instance.
///
/// While a journal is open ([`Store::begin_journal`]) a computation that fails can be undone
/// ([`Store::roll_back`]) without a copy of the whole store: the Reals, which computations
/// write many of, are copied when it opens; the writes of other values are recorded with the
/// value they replace. Non-finite Reals written are counted, so that the common case, none,
/// needs no scan ([`Store::first_non_finite_written`]).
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
    /// The Reals when the open journal began.
    saved_reals: Vec<f64>,
    /// The writes of the open journal other than Reals, oldest first, each with the value
    /// it replaced.
    journal: Vec<Undo>,
    /// The String writes of the open journal (rare: kept apart so that the others are
    /// plain values).
    string_journal: Vec<(usize, String)>,
    /// A journal is open.
    journaling: bool,
    /// Non-finite Reals written since the journal opened (0: none, the common case).
    non_finite_writes: usize,
    /// Slopes that are not zero.
    nonzero_slopes: usize,
}

/// One journaled write: the slot and its value before.
#[derive(Clone, Copy, Debug)]
enum Undo {
    Integer(usize, i32),
    Boolean(usize, bool),
    Slope(usize, f64),
    Revision(u64),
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
            saved_reals: Vec::new(),
            journal: Vec::new(),
            string_journal: Vec::new(),
            journaling: false,
            non_finite_writes: 0,
            nonzero_slopes: self.nonzero_slopes,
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
        self.nonzero_slopes = source.nonzero_slopes;
        self.parameter_revision = source.parameter_revision;
        self.commit();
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
            saved_reals: Vec::new(),
            journal: Vec::new(),
            string_journal: Vec::new(),
            journaling: false,
            non_finite_writes: 0,
            nonzero_slopes: 0,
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
        self.record(|s| Undo::Revision(s.parameter_revision));
        self.parameter_revision = new_revision();
    }

    /// Opens a journal (dropping any open one): the writes from now on can be undone.
    pub fn begin_journal(&mut self) {
        self.commit();
        self.saved_reals.clone_from(&self.reals);
        self.journaling = true;
    }

    /// Keeps the journal's writes and closes it.
    pub fn commit(&mut self) {
        self.journal.clear();
        self.string_journal.clear();
        self.journaling = false;
        self.non_finite_writes = 0;
    }

    /// Undoes the journal's writes, newest first, and closes it (nothing happens without
    /// an open journal).
    pub fn roll_back(&mut self) {
        if !self.journaling {
            return;
        }
        self.journaling = false;
        self.non_finite_writes = 0;
        std::mem::swap(&mut self.reals, &mut self.saved_reals);
        while let Some(undo) = self.journal.pop() {
            match undo {
                Undo::Integer(vr, x) => self.integers[vr] = x,
                Undo::Boolean(vr, x) => self.booleans[vr] = x,
                Undo::Slope(vr, x) => self.put_slope(vr, x),
                Undo::Revision(r) => self.parameter_revision = r,
            }
        }
        while let Some((vr, x)) = self.string_journal.pop() {
            self.strings[vr] = x;
            self.strings_generation += 1;
        }
    }

    /// Adds `undo(self)` to the open journal, if any.
    #[inline]
    fn record(&mut self, undo: impl FnOnce(&Self) -> Undo) {
        if self.journaling {
            let entry = undo(self);
            self.journal.push(entry);
        }
    }

    /// The Real at `vr` (0 for a value reference that is not a Real).
    pub fn real(&self, vr: impl Into<usize>) -> f64 {
        self.reals.get(vr.into()).copied().unwrap_or(0.0)
    }

    /// Sets the Real at `vr`.
    pub fn set_real(&mut self, vr: impl Into<usize>, value: f64) {
        let vr = vr.into();
        if let Some(slot) = self.reals.get_mut(vr) {
            *slot = value;
            self.non_finite_writes += usize::from(self.journaling && !value.is_finite());
        }
    }

    /// The Integer or Enumeration at `vr`.
    pub fn integer(&self, vr: impl Into<usize>) -> i32 {
        self.integers.get(vr.into()).copied().unwrap_or(0)
    }

    /// Sets the Integer or Enumeration at `vr`.
    pub fn set_integer(&mut self, vr: impl Into<usize>, value: i32) {
        let vr = vr.into();
        if let Some(&old) = self.integers.get(vr) {
            self.record(|_| Undo::Integer(vr, old));
            self.integers[vr] = value;
        }
    }

    /// The Boolean at `vr`.
    pub fn boolean(&self, vr: impl Into<usize>) -> bool {
        self.booleans.get(vr.into()).copied().unwrap_or(false)
    }

    /// Sets the Boolean at `vr`.
    pub fn set_boolean(&mut self, vr: impl Into<usize>, value: bool) {
        let vr = vr.into();
        if let Some(&old) = self.booleans.get(vr) {
            self.record(|_| Undo::Boolean(vr, old));
            self.booleans[vr] = value;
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

    /// The smallest value reference written since the open journal began whose Real is not
    /// finite: [`Store::first_non_finite_real`] of a store whose Reals were all finite when
    /// the journal began, at the cost of the writes alone.
    pub fn first_non_finite_written(&self) -> Option<usize> {
        if self.non_finite_writes == 0 {
            return None;
        }
        // A non-finite value was written (a later write may have replaced it); the others
        // were finite when the journal began.
        self.first_non_finite_real()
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
        let vr = vr.into();
        if vr < self.strings.len() {
            if self.journaling {
                self.string_journal.push((vr, self.strings[vr].clone()));
            }
            value.clone_into(&mut self.strings[vr]);
            self.strings_generation += 1;
        }
    }

    /// The slope of the Real input at `vr` for the coming step.
    pub fn slope(&self, vr: impl Into<usize>) -> f64 {
        self.slopes.get(vr.into()).copied().unwrap_or(0.0)
    }

    /// Moves every Real with a slope along it by `h`: `x ← x + slope·h`.
    pub fn advance_slopes(&mut self, h: f64) {
        if self.nonzero_slopes == 0 {
            return;
        }
        for vr in 0..self.slopes.len() {
            let slope = self.slopes[vr];
            if slope != 0.0 {
                self.set_real(vr, self.reals[vr] + slope * h);
            }
        }
    }

    /// Sets the slope of the Real input at `vr`.
    pub fn set_slope(&mut self, vr: impl Into<usize>, value: f64) {
        let vr = vr.into();
        if let Some(&old) = self.slopes.get(vr) {
            self.record(|_| Undo::Slope(vr, old));
            self.put_slope(vr, value);
        }
    }

    /// Sets a slope, keeping the count of nonzero ones.
    fn put_slope(&mut self, vr: usize, value: f64) {
        let slot = &mut self.slopes[vr];
        self.nonzero_slopes =
            self.nonzero_slopes + usize::from(value != 0.0) - usize::from(*slot != 0.0);
        *slot = value;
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
        out.nonzero_slopes = out.slopes.iter().filter(|s| **s != 0.0).count();
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{Causality, Variability};

    /// A store of two Reals (one with a start value), an Integer, a Boolean and a String.
    fn store() -> Store {
        let (c, v) = (Causality::Local, Variability::Continuous);
        let (d, t) = (Causality::Parameter, Variability::Tunable);
        Store::new(&[
            Variable::real("a", c, v).start(1.5),
            Variable::real("b", c, v),
            Variable::integer("n", d, t).start_int(3),
            Variable::boolean("on", d, t),
            Variable::string("s", d, t),
        ])
    }

    /// Every value and slope of `s`, for comparisons of whole stores.
    fn values(s: &Store) -> (Vec<f64>, i32, bool, String, Vec<f64>, u64) {
        let reals = (0..2usize).map(|vr| s.real(vr)).collect();
        let slopes = (0..2usize).map(|vr| s.slope(vr)).collect();
        let (n, on, text) = (
            s.integer(2usize),
            s.boolean(3usize),
            s.string(4usize).to_owned(),
        );
        (reals, n, on, text, slopes, s.parameter_revision())
    }

    #[test]
    fn a_rolled_back_journal_leaves_every_value_as_it_was() {
        let mut s = store();
        s.set_slope(0usize, 2.0);
        let before = values(&s);
        s.begin_journal();
        s.set_real(0usize, 7.0);
        s.set_real(0usize, 8.0); // a second write to the same slot
        s.set_real(1usize, -1.0);
        s.set_integer(2usize, 9);
        s.set_boolean(3usize, true);
        s.set_string(4usize, "changed");
        s.set_slope(0usize, 0.0);
        s.set_slope(1usize, 5.0);
        s.parameters_changed();
        s.advance_slopes(0.5);
        assert_ne!(values(&s), before);
        s.roll_back();
        assert_eq!(values(&s), before);
        // The restored slope still moves its value: the count of slopes came back too.
        s.advance_slopes(0.25);
        assert_eq!(s.real(0usize), 1.5 + 2.0 * 0.25);
        assert_eq!(s.real(1usize), 0.0);
    }

    #[test]
    fn a_committed_journal_keeps_the_writes_and_a_closed_one_records_nothing() {
        let mut s = store();
        s.begin_journal();
        s.set_real(1usize, 4.0);
        s.commit();
        s.roll_back();
        assert_eq!(s.real(1usize), 4.0);
        s.set_real(1usize, 5.0);
        s.roll_back();
        assert_eq!(s.real(1usize), 5.0);
    }

    #[test]
    fn the_non_finite_check_sees_what_was_written_and_is_still_there() {
        let mut s = store();
        s.begin_journal();
        assert_eq!(s.first_non_finite_written(), None);
        s.set_real(1usize, f64::NAN);
        s.set_real(0usize, f64::INFINITY);
        // The smallest value reference, as first_non_finite_real reports it.
        assert_eq!(s.first_non_finite_written(), Some(0));
        assert_eq!(s.first_non_finite_real(), Some(0));
        s.set_real(0usize, 2.0);
        assert_eq!(s.first_non_finite_written(), Some(1));
        s.set_real(1usize, 3.0);
        assert_eq!(s.first_non_finite_written(), None);
        s.roll_back();
        assert_eq!((s.real(0usize), s.real(1usize)), (1.5, 0.0));
    }

    #[test]
    fn a_copy_has_no_journal_of_its_own() {
        let mut s = store();
        s.begin_journal();
        s.set_real(0usize, f64::NAN);
        let mut copy = s.clone();
        assert_eq!(copy.first_non_finite_written(), None);
        copy.roll_back();
        assert!(copy.real(0usize).is_nan());
        let mut into = store();
        into.begin_journal();
        into.set_real(1usize, 9.0);
        into.clone_from(&s);
        into.roll_back();
        assert!(into.real(0usize).is_nan());
        assert_eq!(into.real(1usize), 0.0);
    }
}
