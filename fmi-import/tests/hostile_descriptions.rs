//! Model descriptions that are well-formed XML but break the FMI 2.0 rules are refused by
//! `Fmu::from_dir` with an error naming the file, the offending variable and the rule, before
//! the library is loaded; the valid description of the same FMU loads.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{build_test_fmu, model_description_xml, TempDir};
use fmi_import::{Fmu, ImportError};

#[test]
fn descriptions_violating_the_rules_are_refused_by_name() {
    let valid = model_description_xml("TestFmu");
    let cases = [
        // Two variables named "x".
        ("duplicate name", valid.replace("name=\"u\"", "name=\"x\""), "\"x\""),
        // Two Reals with value reference 0.
        ("duplicate value reference", valid.replace("name=\"u\" valueReference=\"1\"", "name=\"u\" valueReference=\"0\""), "\"u\""),
        // An output listed as <Unknown> that does not exist.
        ("unknown index", valid.replace("<Unknown index=\"3\"/>\n    </Outputs>", "<Unknown index=\"99\"/>\n    </Outputs>"), "99"),
    ];
    for (label, xml, needle) in cases {
        assert_ne!(xml, valid, "{label}: the edit did not apply");
        let tmp = TempDir::new("md-rules");
        build_test_fmu(tmp.path(), &[]);
        std::fs::write(tmp.path().join("modelDescription.xml"), &xml).unwrap();
        let error = Fmu::from_dir(tmp.path()).unwrap_err();
        assert!(matches!(error, ImportError::ModelDescription { .. }), "{label}: {error:?}");
        let message = error.to_string();
        for part in ["modelDescription.xml", "violates the FMI 2.0 rules", "FMI 2.0 §", needle] {
            assert!(message.contains(part), "{label}: {part:?} not in {message}");
        }
    }
    let tmp = TempDir::new("md-rules-valid");
    build_test_fmu(tmp.path(), &[]);
    Fmu::from_dir(tmp.path()).unwrap();
}
