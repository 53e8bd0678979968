//! Writer → reader round trip of a realistic description, and the writer's layout rules.

// Test helpers outside #[test] functions may panic as well.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::sample;
use model_description::read::from_xml;
use model_description::validate::validate;
use model_description::write::to_xml;
use model_description::*;

#[test]
fn sample_is_valid() {
    let problems = validate(&sample());
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn sample_round_trips_to_an_equal_struct() {
    let md = sample();
    let xml = to_xml(&md);
    let back = from_xml(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
    assert_eq!(back, md, "\n{xml}");
    // Writing the read-back description gives the same bytes.
    assert_eq!(to_xml(&back), xml);
}

#[test]
fn reals_come_back_bit_identical() {
    let mut md = sample();
    let tricky = [
        -0.0,
        1e-13,
        0.1 + 0.2,
        1.0 / 3.0,
        6.02214076e23,
        f64::MIN_POSITIVE,
        f64::MAX,
        -5e-324,
    ];
    for (i, x) in tricky.iter().enumerate() {
        md.model_variables.push(common::real(
            &format!("r{i}"),
            100 + i as u32,
            Causality::Parameter,
            Variability::Fixed,
            None,
            RealAttributes::default(),
            Some(*x),
        ));
    }
    let back = from_xml(&to_xml(&md)).unwrap();
    for (v, x) in back.model_variables[15..].iter().zip(tricky) {
        match v.kind {
            VariableKind::Real { start: Some(s), .. } => {
                assert_eq!(s.to_bits(), x.to_bits(), "{}", v.name)
            }
            ref other => panic!("{other:?}"),
        }
    }
    let du = &back.unit_definitions[9].display_units[0];
    assert_eq!(du.offset.to_bits(), (-273.15f64).to_bits());
}

#[test]
fn output_is_deterministic() {
    assert_eq!(to_xml(&sample()), to_xml(&sample()));
}

#[test]
fn writes_expected_attribute_spellings() {
    let xml = to_xml(&sample());
    for needle in [
        r#"<?xml version="1.0" encoding="UTF-8"?>"#,
        r#"<ModelExchange modelIdentifier="HydraulicServo" completedIntegratorStepNotNeeded="true" canGetAndSetFMUstate="true"/>"#,
        r#"<CoSimulation modelIdentifier="HydraulicServo" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="1" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true"/>"#,
        r#"<Unit name="Pa">"#,
        r#"<BaseUnit kg="1" m="-1" s="-2"/>"#,
        r#"<DisplayUnit name="bar" factor="1e-5"/>"#,
        r#"<DisplayUnit name="l/min" factor="60000"/>"#,
        r#"<DisplayUnit name="degC" offset="-273.15"/>"#,
        r#"<Unit name="1"/>"#,
        r#"<Real quantity="Pressure" unit="Pa" displayUnit="bar" min="0" max="40000000" nominal="10000000"/>"#,
        r#"<Item name="Fault" value="-3"/>"#,
        r#"<Enumeration declaredType="ValveMode" start="1"/>"#,
        r#"<ScalarVariable name="mode" valueReference="0" description="valve operating mode" causality="input" variability="discrete" canHandleMultipleSetPerTimeInstant="false">"#,
        r#"<Integer declaredType="Count" max="1000000"/>"#,
        r#"<Boolean start="true"/>"#,
        r#"<String start="servo &lt;A&amp;B&gt; &apos;x&apos;"/>"#,
        r#"description="free text &quot;quoted&quot; &lt;tag&gt; &amp; more&#10;second line&#9;tab""#,
        r#"<Real declaredType="Pressure" start="21000000"/>"#,
        r#"<Real unit="m3/(s.Pa)" start="1e-13"/>"#,
        r#"<Real unit="m/s" start="-0" derivative="4"/>"#,
        r#"<Real relativeQuantity="true" unbounded="false" start="2.5"/>"#,
        r#"<ScalarVariable name="x" valueReference="3" description="piston position" causality="output" variability="continuous" initial="exact">"#,
        r#"<DefaultExperiment startTime="0" stopTime="10" tolerance="1e-6" stepSize="0.001"/>"#,
        r#"<Unknown index="7" dependencies="3 4 5" dependenciesKind="dependent fixed dependent"/>"#,
        r#"<Unknown index="11" dependencies=""/>"#,
        r#"<Unknown index="8"/>"#,
        r#"<Unknown index="11" dependencies="" dependenciesKind=""/>"#,
    ] {
        assert!(xml.contains(needle), "missing {needle}\n{xml}");
    }
    // Indented: every element starts on its own line.
    assert!(xml.contains("\n  <CoSimulation"), "{xml}");
    assert!(xml.contains("\n    <ScalarVariable name=\"time\""), "{xml}");
    assert!(!xml.contains("><"), "two tags on one line:\n{xml}");
}

const LISTS: [&str; 10] = [
    "UnitDefinitions",
    "TypeDefinitions",
    "LogCategories",
    "ModelVariables",
    "Outputs",
    "Derivatives",
    "InitialUnknowns",
    "Enumeration",
    "Unit",
    "SimpleType",
];

fn assert_no_empty_lists(xml: &str) {
    for name in LISTS {
        assert!(
            !xml.contains(&format!("<{name}></{name}>")),
            "empty <{name}> in\n{xml}"
        );
        assert!(
            !xml.contains(&format!("<{name}>\n{}</{name}>", " ")),
            "empty <{name}> in\n{xml}"
        );
    }
    for name in &LISTS[..7] {
        assert!(
            !xml.contains(&format!("<{name}/>")),
            "empty <{name}/> in\n{xml}"
        );
    }
}

#[test]
fn no_empty_list_elements() {
    let full = to_xml(&sample());
    assert_no_empty_lists(&full);
    for name in &LISTS[..7] {
        assert!(
            full.contains(&format!("<{name}>")),
            "sample should have <{name}>"
        );
    }

    let mut md = sample();
    md.unit_definitions.clear();
    md.type_definitions.clear();
    md.log_categories.clear();
    md.model_structure.outputs.clear();
    md.model_structure.derivatives.clear();
    let xml = to_xml(&md);
    assert_no_empty_lists(&xml);
    for name in [
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "Outputs",
        "Derivatives",
        "Category",
    ] {
        assert!(
            !xml.contains(&format!("<{name}")),
            "<{name}> written although empty:\n{xml}"
        );
    }
    assert!(xml.contains("<InitialUnknowns>"));
    assert_eq!(from_xml(&xml).unwrap(), md);

    md.model_structure.initial_unknowns.clear();
    md.model_variables.clear();
    md.co_simulation = None;
    md.default_experiment = None;
    let xml = to_xml(&md);
    assert_no_empty_lists(&xml);
    assert!(!xml.contains("<ModelVariables"), "{xml}");
    assert!(xml.contains("<ModelStructure/>"), "{xml}");
    assert_eq!(from_xml(&xml).unwrap(), md);
}

fn position(xml: &str, needle: &str) -> usize {
    xml.find(needle)
        .unwrap_or_else(|| panic!("{needle} not in\n{xml}"))
}

#[test]
fn elements_and_root_attributes_follow_schema_order() {
    let xml = to_xml(&sample());
    let order = [
        "<fmiModelDescription",
        "<ModelExchange",
        "<CoSimulation",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment",
        "<ModelVariables>",
        "<ModelStructure>",
        "<Outputs>",
        "<Derivatives>",
        "<InitialUnknowns>",
        "</ModelStructure>",
        "</fmiModelDescription>",
    ];
    let positions: Vec<usize> = order.iter().map(|n| position(&xml, n)).collect();
    assert!(
        positions.windows(2).all(|w| w[0] < w[1]),
        "order {order:?} at {positions:?}"
    );

    let root_attrs = [
        "fmiVersion=",
        "modelName=",
        "guid=",
        "description=",
        "author=",
        "version=",
        "copyright=",
        "license=",
        "generationTool=",
        "generationDateAndTime=",
        "variableNamingConvention=",
        "numberOfEventIndicators=",
    ];
    let root_end = position(&xml, ">\n  <ModelExchange");
    let root = &xml[position(&xml, "<fmiModelDescription")..root_end];
    let positions: Vec<usize> = root_attrs
        .iter()
        .map(|a| position(root, &format!(" {a}")))
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{root}");

    // ScalarVariables appear in index order; the BaseUnit precedes the DisplayUnits.
    let names: Vec<usize> = sample()
        .model_variables
        .iter()
        .map(|v| position(&xml, &format!("name=\"{}\" valueReference", v.name)))
        .collect();
    assert!(names.windows(2).all(|w| w[0] < w[1]));
    assert!(position(&xml, "<BaseUnit kg=\"1\" m=\"-1\"") < position(&xml, "name=\"bar\""));
}

#[test]
fn reads_open_close_and_self_closing_forms_alike() {
    let compact = to_xml(&sample());
    let expanded = compact
        .replace("/>", "></X>")
        .lines()
        .map(|l| {
            // Turn `<Name attrs></X>` into `<Name attrs></Name>`.
            match (l.trim_start().strip_prefix('<'), l.ends_with("></X>")) {
                (Some(rest), true) => {
                    let name: String = rest.chars().take_while(|c| c.is_alphanumeric()).collect();
                    l.replace("></X>", &format!("></{name}>"))
                }
                _ => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        !expanded.contains("/>") && expanded.contains("<Unknown index=\"8\"></Unknown>"),
        "{expanded}"
    );
    assert_eq!(from_xml(&expanded).unwrap(), sample());
}
