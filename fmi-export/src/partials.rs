//! Helpers for a model's partial derivatives ([`Model::directional_derivative`]): a value
//! computed at one point and kept until the point changes (importers ask for directional
//! derivatives one at a time: one column of a Jacobian, one output row, so a model computes
//! its partial derivatives once per point of its Knowns), and the contraction of an
//! unknown's row with the seed.
//!
//! [`Model::directional_derivative`]: crate::Model::directional_derivative

use crate::model::OutputFailure;
use crate::store::Store;
use std::cell::RefCell;
use std::ops::Index;

/// `out[i] = Σ_j entry(unknown(unknowns[i]), column(knowns[j]))·seed[j]`, the zero seeds
/// skipped (an importer seeds one Known at a time, a master its states' and inputs' few): an
/// unknown the model does not know or a Known without a column is refused by value reference.
pub fn contract<U>(
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    out: &mut [f64],
    unknown: impl Fn(u32) -> Option<U>,
    column: impl Fn(u32) -> Option<usize>,
    entry: impl Fn(&U, usize) -> f64,
) -> Result<(), OutputFailure> {
    // The nonzero seeds by column, found once (on the stack for up to 64 of them).
    const ON_STACK: usize = 64;
    let mut near = [(0usize, 0.0f64); ON_STACK];
    let (mut n, mut far) = (0, Vec::new());
    for (&known, &s) in knowns.iter().zip(seed) {
        let c = column(known).ok_or_else(|| {
            OutputFailure::Refused(format!("value reference {known} is not a Known"))
        })?;
        if s == 0.0 {
            continue;
        }
        if n < ON_STACK {
            near[n] = (c, s);
            n += 1;
        } else {
            far.push((c, s));
        }
    }
    for (o, &vr) in out.iter_mut().zip(unknowns) {
        let u = unknown(vr).ok_or_else(|| {
            OutputFailure::Refused(format!("value reference {vr} is not an unknown"))
        })?;
        *o = near[..n]
            .iter()
            .chain(&far)
            .map(|&(c, s)| entry(&u, c) * s)
            .sum();
    }
    Ok(())
}

/// [`contract`] over rows that index by column (`row(vr)[column]`).
pub fn contract_rows<R: Index<usize, Output = f64>>(
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    out: &mut [f64],
    row: impl Fn(u32) -> Option<R>,
    column: impl Fn(u32) -> Option<usize>,
) -> Result<(), OutputFailure> {
    contract(unknowns, knowns, seed, out, row, column, |r, c| r[c])
}

/// The key of a point: the number of the parameter values in `store`
/// ([`Store::parameter_revision`]), then the bits of `values` (`NaN`s with their payloads,
/// `-0.0` apart from `0.0`: the same bits, the same point). `N` is one more than the values.
pub fn key<const N: usize>(store: &Store, values: impl IntoIterator<Item = f64>) -> [u64; N] {
    let mut key = [0; N];
    key[0] = store.parameter_revision();
    for (k, v) in key.iter_mut().skip(1).zip(values) {
        *k = v.to_bits();
    }
    key
}

/// A value of type `T` at the point whose [`key`] has `N` words. A copy starts empty (what
/// is kept is not part of a model's state, and a model is copied before every step). The
/// value lives on the heap, allocated once and overwritten in place afterwards, so that a
/// model holding a large one (a Jacobian) stays small to copy.
#[derive(Debug)]
pub struct AtPoint<const N: usize, T> {
    cell: RefCell<Option<Box<Kept<N, T>>>>,
}

/// A point's key and its value.
type Kept<const N: usize, T> = ([u64; N], T);

impl<const N: usize, T> Default for AtPoint<N, T> {
    fn default() -> Self {
        AtPoint {
            cell: RefCell::new(None),
        }
    }
}

impl<const N: usize, T> Clone for AtPoint<N, T> {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl<const N: usize, T> AtPoint<N, T> {
    /// `read` of the value at `point`: the kept one when the point is the last one asked for,
    /// else `compute`d and kept (a failed computation keeps nothing). The value stays where
    /// it is between calls (a Jacobian is not moved per call).
    pub fn with<R, E>(
        &self,
        point: [u64; N],
        compute: impl FnOnce() -> Result<T, E>,
        read: impl FnOnce(&T) -> Result<R, E>,
    ) -> Result<R, E> {
        // A nested call (a computation asking for its own point) computes afresh, keeping
        // nothing, instead of a second borrow that would panic.
        let Ok(mut cell) = self.cell.try_borrow_mut() else {
            return read(&compute()?);
        };
        if let Some(kept) = &*cell {
            if kept.0 == point {
                return read(&kept.1);
            }
        }
        let value = compute()?;
        let kept = match &mut *cell {
            Some(kept) => {
                **kept = (point, value);
                kept
            }
            none => none.insert(Box::new((point, value))),
        };
        read(&kept.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn computes_once_per_point_and_again_when_the_point_changes() {
        let memo = AtPoint::<3, f64>::default();
        let store = Store::new(&[]);
        let mut computed = 0;
        let mut at = |x: f64, y: f64| {
            memo.with(
                key(&store, [x, y]),
                || {
                    computed += 1;
                    Ok::<_, ()>(x * y)
                },
                |v| Ok(*v),
            )
        };
        assert_eq!(at(2.0, 3.0), Ok(6.0));
        assert_eq!(at(2.0, 3.0), Ok(6.0));
        assert_eq!(at(2.0, 4.0), Ok(8.0));
        assert_eq!(at(-0.0, 4.0), Ok(-0.0));
        assert_eq!(at(0.0, 4.0), Ok(0.0));
        assert_eq!(computed, 4);
    }

    #[test]
    fn a_failed_computation_keeps_nothing() {
        let memo = AtPoint::<2, f64>::default();
        let store = Store::new(&[]);
        let failed: Result<f64, &str> = memo.with(key(&store, [1.0]), || Err("no"), |v| Ok(*v));
        assert_eq!(failed, Err("no"));
        let again: Result<f64, &str> = memo.with(key(&store, [1.0]), || Ok(5.0), |v| Ok(*v));
        assert_eq!(again, Ok(5.0));
    }

    #[test]
    fn a_parameter_change_is_another_point() {
        let memo = AtPoint::<2, f64>::default();
        let mut store = Store::new(&[]);
        let mut computed = 0;
        let mut at = |store: &Store| {
            memo.with(
                key(store, [1.0]),
                || {
                    computed += 1;
                    Ok::<_, ()>(1.0)
                },
                |v| Ok(*v),
            )
        };
        at(&store).unwrap();
        at(&store).unwrap();
        let before = store.clone();
        store.parameters_changed();
        at(&store).unwrap();
        // A restored copy names its own values.
        at(&before).unwrap();
        assert_eq!(computed, 3);
    }
}
