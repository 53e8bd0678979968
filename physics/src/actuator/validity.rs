//! The validity of the lumped chamber model (`plant.md` "Validity"): a chamber below
//! `p_cavitation` (air comes out of solution) and, without entrained air, below 0 Pa
//! absolute (a tension no oil carries). A [`Validity`] tracks one actuator's excursions and
//! reports each start and end once, with the time.

use super::params::ActuatorParams;

/// How a change is to be logged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// A warning (`logStatusWarning`).
    Warning,
    /// An event of the model (`logEvents`).
    Event,
}

/// Whether an actuator is inside an excursion of either kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Validity {
    /// A chamber is below `p_cavitation`.
    pub cavitating: bool,
    /// A chamber is below 0 Pa without entrained air.
    pub negative: bool,
}

impl Validity {
    /// Updates the excursions with the chamber pressures `p_1`, `p_2` (Pa) at time `t` and
    /// passes each start and end to `log`; `who` names the actuator in the messages (e.g.
    /// `" in leg 3"`, or empty). Formats nothing unless a change happens.
    pub fn update(
        &mut self,
        p: &ActuatorParams,
        who: &str,
        t: f64,
        p_1: f64,
        p_2: f64,
        mut log: impl FnMut(Severity, std::fmt::Arguments<'_>),
    ) {
        let cavitating = p_1 < p.p_cavitation || p_2 < p.p_cavitation;
        if cavitating && !self.cavitating {
            log(
                Severity::Warning,
                format_args!(
                    "cavitation at t = {t} s{who}: p_1 = {:.4} bar, p_2 = {:.4} bar, below p_cavitation = {:.4} bar absolute \
                     (air comes out of solution; the lumped chamber model is at the edge of its validity)",
                    p_1 * 1e-5,
                    p_2 * 1e-5,
                    p.p_cavitation * 1e-5
                ),
            );
        } else if !cavitating && self.cavitating {
            log(
                Severity::Event,
                format_args!("cavitation ended at t = {t} s{who}"),
            );
        }
        self.cavitating = cavitating;
        let negative = p.air_fraction == 0.0 && (p_1 < 0.0 || p_2 < 0.0);
        if negative && !self.negative {
            log(
                Severity::Warning,
                format_args!(
                    "unphysical pressure at t = {t} s{who}: p_1 = {:.3} bar, p_2 = {:.3} bar absolute; with air_fraction = 0 the \
                     chambers pull a tension no oil can carry (set air_fraction > 0)",
                    p_1 * 1e-5,
                    p_2 * 1e-5
                ),
            );
        } else if !negative && self.negative {
            log(
                Severity::Event,
                format_args!("chamber pressures positive again at t = {t} s{who}"),
            );
        }
        self.negative = negative;
    }
}
