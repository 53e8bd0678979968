//! A liberal importer: model descriptions that break an FMI 2.0 rule the ecosystem tolerates
//! load, with a warning citing the rule, and run; those whose names, value references or
//! indices are ambiguous or out of range are refused by `Fmu::from_dir`, before the library
//! is loaded, with an error naming the file, the culprit and the rule. (Missing binaries and
//! functions: `tests/fmu.rs`; unsafe archive paths: `tests/unpack.rs`.)
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{build_test_fmu, model_description_xml, TempDir, GUID};
use fmi_import::{Fmu, ImportError, Severity, Status};

/// The C test FMU with `xml` as its model description.
fn load(label: &str, xml: &str) -> (TempDir, Result<Fmu, ImportError>) {
    let tmp = TempDir::new(label);
    build_test_fmu(tmp.path(), &[]);
    std::fs::write(tmp.path().join("modelDescription.xml"), xml).unwrap();
    let fmu = Fmu::from_dir(tmp.path());
    (tmp, fmu)
}

/// `valid` with `from` replaced by `to` (which must change it).
fn edit(valid: &str, label: &str, from: &str, to: &str) -> String {
    let xml = valid.replacen(from, to, 1);
    assert_ne!(xml, valid, "{label}: the edit did not apply");
    xml
}

#[test]
fn the_valid_description_loads_without_warnings() {
    let (_tmp, fmu) = load("md-valid", &model_description_xml("TestFmu"));
    assert_eq!(fmu.unwrap().warnings(), &[]);
}

#[test]
fn a_legal_alias_loads_without_warnings() {
    // FMI 2.0 §2.2.7: variables sharing a value reference are aliases; at most one of them
    // may be settable. An output aliasing an input is legal, so no warning.
    let valid = model_description_xml("TestFmu");
    let xml = edit(
        &valid,
        "alias",
        "name=\"y\" valueReference=\"2\"",
        "name=\"y\" valueReference=\"1\"",
    );
    let (_tmp, fmu) = load("md-alias", &xml);
    assert_eq!(fmu.unwrap().warnings(), &[]);
}

#[test]
fn tolerated_breaches_load_with_a_warning_naming_the_rule_and_run() {
    let valid = model_description_xml("TestFmu");
    let y_output = "<Unknown index=\"3\"/>\n    </Outputs>";
    let cases = [
        // The Reference FMU BouncingBall's breach: a parameter (x) listed as a dependency.
        (
            "parameter as dependency",
            edit(
                &valid,
                "dep",
                y_output,
                "<Unknown index=\"3\" dependencies=\"1 2\"/>\n    </Outputs>",
            ),
            "2.2.8",
            vec![
                "Outputs",
                "\"y\"",
                "dependency variable \"x\" (index 1) is not a Known",
            ],
        ),
        (
            "InitialUnknowns not the required set",
            edit(
                &valid,
                "iu",
                "<InitialUnknowns>\n      <Unknown index=\"3\"/>\n    </InitialUnknowns>",
                "<InitialUnknowns/>",
            ),
            "2.2.8",
            vec!["InitialUnknowns lacks", "\"y\""],
        ),
        (
            "unit not in UnitDefinitions",
            edit(
                &valid,
                "unit",
                "<Real start=\"1\"/>",
                "<Real start=\"1\" unit=\"bar\"/>",
            ),
            "2.2.2",
            vec!["\"x\"", "unit \"bar\" is not defined in UnitDefinitions"],
        ),
        (
            "min above start",
            edit(
                &valid,
                "min",
                "<Real start=\"1\"/>",
                "<Real start=\"1\" min=\"2\"/>",
            ),
            "2.2.7",
            vec!["\"x\"", "start = 1 is below min = 2"],
        ),
        (
            "non-structured name under the structured convention",
            edit(
                &valid,
                "structured",
                "variableNamingConvention=\"flat\"",
                "variableNamingConvention=\"structured\"",
            )
            .replace("name=\"label\"", "name=\"label text\""),
            "2.2.9",
            vec!["\"label text\"", "not a structured name"],
        ),
        (
            "input without start",
            edit(&valid, "start", "<Real start=\"0\"/>", "<Real/>"),
            "2.2.7",
            vec!["\"u\"", "causality=\"input\" but no start value"],
        ),
        (
            "continuous parameter",
            edit(
                &valid,
                "variability",
                "causality=\"parameter\" variability=\"tunable\"",
                "causality=\"parameter\" variability=\"continuous\"",
            ),
            "2.2.7",
            vec!["\"x\"", "variability=\"continuous\" is not allowed"],
        ),
    ];
    for (label, xml, section, needles) in cases {
        let (_tmp, fmu) = load("md-tolerated", &xml);
        let fmu = fmu.unwrap_or_else(|e| panic!("{label}: refused: {e}"));
        let warnings = fmu.warnings();
        assert!(
            warnings.iter().all(|w| w.severity == Severity::Warn),
            "{label}: {warnings:#?}"
        );
        let hit = warnings
            .iter()
            .find(|w| needles.iter().all(|n| w.message.contains(n)))
            .unwrap_or_else(|| panic!("{label}: no warning with {needles:?} in {warnings:#?}"));
        assert_eq!(hit.section, section, "{label}: {hit}");
        assert!(
            hit.to_string().ends_with(&format!("(FMI 2.0 §{section})")),
            "{label}: {hit}"
        );
        // And it runs.
        let inst = fmu.instantiate("tolerated", false, false).unwrap();
        assert_eq!(
            inst.setup_experiment(None, 0.0, Some(1.0)),
            Status::Ok,
            "{label}"
        );
        assert_eq!(inst.enter_initialization_mode(), Status::Ok, "{label}");
        assert_eq!(inst.exit_initialization_mode(), Status::Ok, "{label}");
        assert_eq!(inst.do_step(0.0, 0.5, true), Status::Ok, "{label}");
        let mut y = [0.0];
        assert_eq!(
            inst.get_real(&[fmu.value_reference("y").unwrap().0], &mut y)
                .unwrap(),
            Status::Ok
        );
        assert_eq!(inst.terminate(), Status::Ok, "{label}");
    }
}

#[test]
fn unsafe_descriptions_are_refused_by_name() {
    let valid = model_description_xml("TestFmu");
    let y_output = "<Unknown index=\"3\"/>\n    </Outputs>";
    let cases = [
        // Two variables named "x": lookup by name is ambiguous.
        ("duplicate name", edit(&valid, "name", "name=\"u\"", "name=\"x\""), vec!["variable name \"x\"", "index 1 and index 2", "§2.2.7"]),
        // A parameter and an input with one Real value reference: setting one sets the other.
        (
            "settable variables sharing a value reference",
            edit(&valid, "vr", "name=\"u\" valueReference=\"1\"", "name=\"u\" valueReference=\"0\""),
            vec!["\"u\"", "value reference 0 (Real)", "\"x\"", "settable variables cannot be aliases", "§2.2.7"],
        ),
        ("Outputs index out of range", edit(&valid, "index", y_output, "<Unknown index=\"99\"/>\n    </Outputs>"), vec!["Outputs: index 99 is out of range 1..=6", "§2.2.8"]),
        (
            "dependency out of range",
            edit(&valid, "dependency", y_output, "<Unknown index=\"3\" dependencies=\"2 7\"/>\n    </Outputs>"),
            vec!["\"y\"", "dependency 7 is not a variable index", "§2.2.8"],
        ),
        (
            "derivative out of range",
            edit(&valid, "derivative", "initial=\"calculated\">\n      <Real/>", "initial=\"calculated\">\n      <Real derivative=\"0\"/>"),
            vec!["\"y\"", "derivative = 0 does not refer to a variable", "§2.2.7"],
        ),
        (
            "two types of one name",
            edit(
                &valid,
                "types",
                "  <LogCategories>",
                "  <TypeDefinitions>\n    <SimpleType name=\"T\"><Real/></SimpleType>\n    <SimpleType name=\"T\"><Integer/></SimpleType>\n  </TypeDefinitions>\n  <LogCategories>",
            ),
            vec!["type \"T\" is defined more than once", "§2.2.3"],
        ),
    ];
    for (label, xml, needles) in cases {
        let (_tmp, result) = load("md-refused", &xml);
        let error = result.unwrap_err();
        assert!(
            matches!(error, ImportError::ModelDescription { .. }),
            "{label}: {error:?}"
        );
        let message = error.to_string();
        for part in [
            "modelDescription.xml",
            "violates the FMI 2.0 rules that make running it unsafe",
        ]
        .iter()
        .chain(&needles)
        {
            assert!(message.contains(part), "{label}: {part:?} not in {message}");
        }
    }
    // Only the refusals are listed, not the warnings beside them.
    let both = edit(&valid, "both", "name=\"u\"", "name=\"x\"")
        .replace("<Real start=\"1\"/>", "<Real start=\"1\" unit=\"bar\"/>");
    let message = load("md-refused-both", &both).1.unwrap_err().to_string();
    assert!(
        message.contains("variable name \"x\"") && !message.contains("\"bar\""),
        "{message}"
    );
}

/// The importer cannot know the binary's GUID: a description with another one loads, and the
/// FMU's fmi2Instantiate, which receives the description's GUID, refuses it.
#[test]
fn a_guid_mismatch_is_refused_by_the_fmu_at_instantiation() {
    let xml =
        model_description_xml("TestFmu").replace(GUID, "{00000000-0000-0000-0000-000000000000}");
    let (_tmp, fmu) = load("md-guid", &xml);
    let fmu = fmu.unwrap();
    assert_eq!(fmu.warnings(), &[]);
    let error = fmu.instantiate("g", false, false).unwrap_err();
    let ImportError::InstantiateFailed { log, .. } = &error else {
        panic!("{error:?}")
    };
    assert!(
        log.iter()
            .any(|r| r.message.contains("wrong GUID \"{00000000")),
        "{log:?}"
    );
}
