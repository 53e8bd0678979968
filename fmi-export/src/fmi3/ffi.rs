//! The FMI 3.0 C types: [`fmi_sys::fmi3`]'s, shared with the importer.

pub use fmi_sys::fmi3::*;
