//! Physics of the electrohydraulic servo (`plant.md`, `controller.md`), in plain Rust with no
//! FMI types: shared by the plant FMU (which integrates it) and the controller FMU (which
//! inverts it with its own copy of the parameters).

pub mod params;
pub mod param_table;
pub mod valve;
pub mod chamber;
pub mod mechanism;
pub mod friction;
pub mod plant;
pub mod jacobian;
pub mod control;

pub use params::PlantParams;
