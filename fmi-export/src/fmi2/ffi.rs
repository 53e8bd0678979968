//! The FMI 2.0 C types: [`fmi_sys::fmi2`]'s, shared with the importer.

pub use fmi_sys::fmi2::*;
