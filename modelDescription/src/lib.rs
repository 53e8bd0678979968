//! FMI 2.0 model descriptions (and FMI 3.0's, [`fmi3`]): the data model ([`model`]), a writer ([`write`](mod@write)) that follows the
//! schema's element order, a reader ([`read`]) and the standard's rules as validation
//! functions ([`validate`]).

pub mod fmi3;
pub mod model;
pub mod read;
pub mod validate;
pub mod write;

pub use model::*;
