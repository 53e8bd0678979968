//! The exchange plan: the connections' values moved in stages along direct feedthrough,
//! one `fmi2Get*` per (source slave, type) and one `fmi2Set*` per (destination slave, type)
//! of each stage, planned once and run at every communication point (and, for connections
//! between Model Exchange FMUs, at every evaluation of their derivatives).

use std::time::Instant;

use fmi_import::ImportError;

use super::{charge, Link, RunStats};
use crate::error::{Error, Result};
use crate::slave::{Access, Slave};
use crate::Connection;

/// Where the values of a [`Op::Set`] come from in the exchange buffer of its type.
#[derive(Debug)]
pub(super) enum Source {
    /// `buffer[start..start + n]`, in order: the values one get read.
    Slice(usize),
    /// `buffer[i]` for each `i`, copied into the gather buffer first.
    Gather(Vec<usize>),
}

/// One FMI call of the exchange. Precomputed by [`CoSimulation::new`]; `names` (the
/// connections it carries) only goes into error messages.
#[derive(Debug)]
pub(super) enum Op {
    /// `fmi2Get*(slave, vrs)` into `buffer[offset..offset + vrs.len()]`.
    Get {
        slave: usize,
        access: Access,
        vrs: Vec<u32>,
        offset: usize,
        names: String,
    },
    /// `fmi2Set*(slave, vrs)` from `source`.
    Set {
        slave: usize,
        access: Access,
        vrs: Vec<u32>,
        source: Source,
        names: String,
    },
}

/// The links of one stage that one call gets from, or sets on, one slave (while planning).
struct Group {
    slave: usize,
    access: Access,
    vrs: Vec<u32>,
    /// A get: its buffer offset; a set: the buffer slot of each value.
    slots: Vec<usize>,
    /// The links it carries.
    members: Vec<usize>,
}

impl Group {
    fn new(slave: usize, access: Access) -> Group {
        Group {
            slave,
            access,
            vrs: Vec::new(),
            slots: Vec::new(),
            members: Vec::new(),
        }
    }
}

/// The planned calls of an exchange and the buffer sizes they need.
#[derive(Debug, Default)]
pub(super) struct Plan {
    pub(super) ops: Vec<Op>,
    /// Exchange buffer sizes per access (Real, Integer, Boolean, String), and of the
    /// largest gather per access.
    pub(super) sizes: [usize; 4],
    pub(super) gather: [usize; 4],
}

pub(super) fn access_index(access: Access) -> usize {
    match access {
        Access::Real => 0,
        Access::Integer => 1,
        Access::Boolean => 2,
        Access::String => 3,
    }
}

impl Plan {
    /// The plan of the links `include` accepts (their stages already set): per stage, one
    /// get per (source slave, access) in order of first appearance, then one set per
    /// (destination slave, access).
    pub(super) fn new(
        links: &[Link],
        connections: &[Connection],
        include: impl Fn(&Link) -> bool,
    ) -> Plan {
        let mut ops = Vec::new();
        let mut sizes = [0usize; 4];
        let mut gather = [0usize; 4];
        let last = links.iter().map(|l| l.stage).max().unwrap_or(0);
        for stage in 0..=last {
            let members: Vec<usize> = (0..links.len())
                .filter(|&i| links[i].stage == stage && include(&links[i]))
                .collect();
            // Where each member's value lands in its buffer.
            let mut slot = vec![0usize; links.len()];
            let mut gets: Vec<Group> = Vec::new();
            for &i in &members {
                let l = &links[i];
                let g = match gets
                    .iter()
                    .position(|g| g.slave == l.from.0 && g.access == l.access)
                {
                    Some(g) => g,
                    None => {
                        gets.push(Group::new(l.from.0, l.access));
                        gets.len() - 1
                    }
                };
                let get = &mut gets[g];
                if !get.vrs.contains(&l.from.1) {
                    get.vrs.push(l.from.1);
                }
                get.members.push(i);
            }
            for get in &mut gets {
                let k = access_index(get.access);
                let offset = sizes[k];
                sizes[k] += get.vrs.len();
                for &i in &get.members {
                    let position = get
                        .vrs
                        .iter()
                        .position(|&vr| vr == links[i].from.1)
                        .unwrap_or(0);
                    slot[i] = offset + position;
                }
                get.slots.push(offset);
            }
            let mut sets: Vec<Group> = Vec::new();
            for &i in &members {
                let l = &links[i];
                let g = match sets
                    .iter()
                    .position(|g| g.slave == l.to.0 && g.access == l.access)
                {
                    Some(g) => g,
                    None => {
                        sets.push(Group::new(l.to.0, l.access));
                        sets.len() - 1
                    }
                };
                let set = &mut sets[g];
                set.vrs.push(l.to.1);
                set.slots.push(slot[i]);
                set.members.push(i);
            }
            let names = |members: &[usize]| {
                members
                    .iter()
                    .map(|&i| connections[i].to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            for g in gets {
                let offset = g.slots.first().copied().unwrap_or(0);
                ops.push(Op::Get {
                    slave: g.slave,
                    access: g.access,
                    names: names(&g.members),
                    vrs: g.vrs,
                    offset,
                });
            }
            for g in sets {
                let contiguous = g.slots.windows(2).all(|w| w[1] == w[0] + 1);
                let source = if contiguous {
                    Source::Slice(g.slots.first().copied().unwrap_or(0))
                } else {
                    let k = access_index(g.access);
                    gather[k] = gather[k].max(g.slots.len());
                    Source::Gather(g.slots)
                };
                ops.push(Op::Set {
                    slave: g.slave,
                    access: g.access,
                    names: names(&g.members),
                    vrs: g.vrs,
                    source,
                });
            }
        }

        Plan { ops, sizes, gather }
    }

    /// The buffers of this plan.
    pub(super) fn buffers(&self) -> Buffers {
        Buffers::new(self.sizes, self.gather)
    }

    /// Step 1 of the loop: the planned gets and sets, in order. Allocates nothing (but for
    /// String connections: the importer copies strings).
    pub(super) fn run(
        &self,
        slaves: &[Slave],
        t: f64,
        b: &mut Buffers,
        stats: &mut RunStats,
        calls: bool,
    ) -> Result<()> {
        for op in &self.ops {
            match op {
                Op::Get {
                    slave,
                    access,
                    vrs,
                    offset,
                    names,
                } => {
                    let s = &slaves[*slave];
                    let inst = s.instance();
                    let range = *offset..*offset + vrs.len();
                    let before = calls.then(Instant::now);
                    let (call, result) = match access {
                        Access::Real => ("fmi2GetReal", inst.get_real(vrs, &mut b.reals[range])),
                        Access::Integer => (
                            "fmi2GetInteger",
                            inst.get_integer(vrs, &mut b.integers[range]),
                        ),
                        Access::Boolean => (
                            "fmi2GetBoolean",
                            inst.get_boolean(vrs, &mut b.booleans[range]),
                        ),
                        Access::String => {
                            ("fmi2GetString", inst.get_string(vrs, &mut b.strings[range]))
                        }
                    };
                    charge(stats, *slave, before);
                    let status = result.map_err(|e| {
                        import_error(slaves, *slave, call, &format!("for {names}"), t, e)
                    })?;
                    s.check(status, || format!("{call} ({names})"), Some(t), true)?;
                }
                Op::Set {
                    slave,
                    access,
                    vrs,
                    source,
                    names,
                } => {
                    let s = &slaves[*slave];
                    let inst = s.instance();
                    let n = vrs.len();
                    let before = calls.then(Instant::now);
                    let (call, result) = match access {
                        Access::Real => (
                            "fmi2SetReal",
                            inst.set_real(vrs, values(&b.reals, &mut b.gather_reals, source, n)),
                        ),
                        Access::Integer => (
                            "fmi2SetInteger",
                            inst.set_integer(
                                vrs,
                                values(&b.integers, &mut b.gather_integers, source, n),
                            ),
                        ),
                        Access::Boolean => (
                            "fmi2SetBoolean",
                            inst.set_boolean(
                                vrs,
                                values(&b.booleans, &mut b.gather_booleans, source, n),
                            ),
                        ),
                        Access::String => {
                            let texts: Vec<&str> = match source {
                                Source::Slice(start) => b.strings[*start..*start + n]
                                    .iter()
                                    .map(String::as_str)
                                    .collect(),
                                Source::Gather(slots) => {
                                    slots.iter().map(|&i| b.strings[i].as_str()).collect()
                                }
                            };
                            ("fmi2SetString", inst.set_string(vrs, &texts))
                        }
                    };
                    charge(stats, *slave, before);
                    let status = result.map_err(|e| {
                        import_error(slaves, *slave, call, &format!("for {names}"), t, e)
                    })?;
                    s.check(status, || format!("{call} ({names})"), Some(t), true)?;
                }
            }
        }
        Ok(())
    }
}

/// The error of an importer failure in an exchange or the recording.
pub(super) fn import_error(
    slaves: &[Slave],
    slave: usize,
    call: &str,
    what: &str,
    t: f64,
    source: ImportError,
) -> Error {
    Error::Import {
        fmu: slaves
            .get(slave)
            .map_or_else(String::new, |s| s.label().to_owned()),
        context: format!("{call} {what} at t = {t} s"),
        source: Box::new(source),
    }
}

/// The values of a set: a slice of the buffer, or gathered from it.
#[inline]
fn values<'a, T: Copy>(buffer: &'a [T], gather: &'a mut [T], source: &Source, n: usize) -> &'a [T] {
    match source {
        Source::Slice(start) => &buffer[*start..*start + n],
        Source::Gather(slots) => {
            for (g, &i) in gather.iter_mut().zip(slots) {
                *g = buffer[i];
            }
            &gather[..n]
        }
    }
}

/// The exchange buffers of a plan, allocated once per run.
#[derive(Debug)]
pub(super) struct Buffers {
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    strings: Vec<String>,
    gather_reals: Vec<f64>,
    gather_integers: Vec<i32>,
    gather_booleans: Vec<bool>,
}

impl Buffers {
    fn new(sizes: [usize; 4], gather: [usize; 4]) -> Buffers {
        Buffers {
            reals: vec![0.0; sizes[0]],
            integers: vec![0; sizes[1]],
            booleans: vec![false; sizes[2]],
            strings: vec![String::new(); sizes[3]],
            gather_reals: vec![0.0; gather[0]],
            gather_integers: vec![0; gather[1]],
            gather_booleans: vec![false; gather[2]],
        }
    }
}
