//! The C types of FMI 2.0 ([`fmi2`]) and FMI 3.0 ([`fmi3`]) as Rust declarations, written once
//! for both sides of the C boundary: the export layer (`fmi-export`, the FMUs' entry points)
//! and the importer (`fmi-import`, the function tables it loads); and each version's
//! `binaries/` folder name for this build target (`fmi2::PLATFORM`, `fmi3::PLATFORM`), for the
//! importer and the test FMUs' builders.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub mod fmi2;
pub mod fmi3;
