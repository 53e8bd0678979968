//! One test per validation rule: the (valid) sample passes the rule's check, and a variant
//! violating the rule yields a problem whose message names the culprit — also through
//! `validate`.

// Test helpers outside #[test] functions may panic as well.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{sample, unknown};
use model_description::validate::*;
use model_description::*;

use Causality as C;
use DependencyKind as K;
use Variability as V;

type Check = fn(&ModelDescription) -> Vec<Problem>;

/// The sample is clean for `check`, `broken` has a problem containing every `needle`, of
/// severity [`Severity::Warn`] (the FMU loads), and `validate` reports it too.
fn assert_rule(check: Check, broken: &ModelDescription, needles: &[&str]) {
    assert_rule_severity(check, broken, needles, Severity::Warn);
}

/// [`assert_rule`] for a breach an importer must refuse ([`Severity::Refuse`]).
fn assert_refusal(check: Check, broken: &ModelDescription, needles: &[&str]) {
    assert_rule_severity(check, broken, needles, Severity::Refuse);
}

fn assert_rule_severity(
    check: Check,
    broken: &ModelDescription,
    needles: &[&str],
    severity: Severity,
) {
    let clean = check(&sample());
    assert!(clean.is_empty(), "sample not clean: {clean:#?}");
    let problems = check(broken);
    let hit = problems
        .iter()
        .find(|p| needles.iter().all(|n| p.message.contains(n)));
    let Some(hit) = hit else {
        panic!("no problem containing {needles:?} in {problems:#?}")
    };
    assert_eq!(hit.severity, severity, "{hit}");
    assert_eq!(hit.is_refusal(), severity == Severity::Refuse);
    assert!(validate(broken).contains(hit), "validate() misses {hit}");
    assert!(hit.to_string().contains("(FMI 2.0 §"), "{hit}");
}

fn var<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut ScalarVariable {
    md.model_variables
        .iter_mut()
        .find(|v| v.name == name)
        .unwrap()
}

fn set_real_start(md: &mut ModelDescription, name: &str, value: Option<f64>) {
    match &mut var(md, name).kind {
        VariableKind::Real { start, .. } => *start = value,
        other => panic!("{other:?}"),
    }
}

fn real_attrs<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut RealAttributes {
    match &mut var(md, name).kind {
        VariableKind::Real { attributes, .. } => attributes,
        other => panic!("{other:?}"),
    }
}

#[test]
fn fmi_version_must_be_2_0() {
    let mut md = sample();
    md.fmi_version = "3.0".into();
    assert_refusal(check_fmi_version, &md, &["fmiVersion", "\"3.0\""]);
    md.fmi_version = "2.0.4".into();
    assert_rule(check_fmi_version, &md, &["fmiVersion", "\"2.0.4\""]);
}

#[test]
fn guid_must_not_be_empty() {
    let mut md = sample();
    md.guid = " ".into();
    assert_rule(check_guid, &md, &["guid"]);
}

#[test]
fn naming_convention_is_flat_or_structured() {
    let mut md = sample();
    md.variable_naming_convention = Some("camel".into());
    assert_rule(check_naming_convention, &md, &["\"camel\""]);
    md.variable_naming_convention = Some("flat".into());
    assert!(check_naming_convention(&md).is_empty());
}

#[test]
fn structured_names_follow_the_grammar() {
    for good in [
        "x",
        "i_v[1]",
        "a.b[2,10].c",
        "der(x)",
        "der(p.x[3],2)",
        "'quoted name'[1]",
        "_k",
    ] {
        assert!(is_structured_name(good), "{good}");
    }
    for bad in [
        "1x", "i_v[0]", "i_v[01]", "i_v[]", "i_v[1", "a..b", "a.", "der(x,0)", "p-1", "x[1]y",
        "''", "der()",
    ] {
        assert!(!is_structured_name(bad), "{bad}");
    }
    let mut md = sample();
    md.variable_naming_convention = Some("structured".into());
    var(&mut md, "x").name = "x[0]".into();
    assert_rule(check_structured_names, &md, &["x[0]", "structured"]);
    // A flat description may name its variables anything.
    md.variable_naming_convention = Some("flat".into());
    assert!(check_structured_names(&md).is_empty());
}

#[test]
fn co_simulation_required_with_c_identifier() {
    let mut md = sample();
    md.co_simulation = None;
    assert_refusal(check_co_simulation, &md, &["<CoSimulation>", "missing"]);
    let mut md = sample();
    md.co_simulation.as_mut().unwrap().model_identifier = "Hydraulic-Servo".into();
    assert_rule(
        check_co_simulation,
        &md,
        &["\"Hydraulic-Servo\"", "C identifier"],
    );
    // One that is not a plain file name would load a library outside binaries/<platform>.
    for bad in ["../HydraulicServo", "a\\b", ".", ""] {
        md.co_simulation.as_mut().unwrap().model_identifier = bad.into();
        assert_refusal(
            check_co_simulation,
            &md,
            &[&format!("\"{bad}\""), "plain file name"],
        );
    }
}

/// The sample with a state: `der(x)`, the derivative of `x`, listed in Derivatives.
fn with_state() -> ModelDescription {
    let mut md = sample();
    let x = md
        .model_variables
        .iter()
        .position(|v| v.name == "x")
        .unwrap() as u32
        + 1;
    let vr = md
        .model_variables
        .iter()
        .map(|v| v.value_reference)
        .max()
        .unwrap()
        + 1;
    md.model_variables.push(ScalarVariable {
        name: "der(x)".into(),
        value_reference: vr,
        description: None,
        causality: C::Local,
        variability: V::Continuous,
        initial: None,
        can_handle_multiple_set_per_time_instant: None,
        kind: VariableKind::Real {
            declared_type: None,
            attributes: RealAttributes::default(),
            start: None,
            derivative: Some(x),
            reinit: false,
        },
    });
    let der = md.model_variables.len() as u32;
    md.model_structure
        .derivatives
        .push(unknown(der, None, None));
    md
}

#[test]
fn model_exchange_lists_every_state_and_has_a_c_identifier() {
    assert!(check_model_exchange(&with_state()).is_empty());
    let mut md = sample();
    md.model_exchange.as_mut().unwrap().model_identifier = "../HydraulicServo".into();
    assert_refusal(
        check_model_exchange,
        &md,
        &["ModelExchange", "plain file name"],
    );
    let mut md = with_state();
    md.model_structure.derivatives.clear();
    assert_refusal(check_model_exchange, &md, &["der(x)", "does not list"]);
    let mut md = with_state();
    var(&mut md, "x").variability = V::Discrete;
    assert_refusal(
        check_model_exchange,
        &md,
        &["\"x\"", "continuous-time state"],
    );
    // Without <ModelExchange> the rules do not apply.
    let mut md = with_state();
    md.model_exchange = None;
    md.model_structure.derivatives.clear();
    assert!(check_model_exchange(&md).is_empty());
}

#[test]
fn variable_names_unique() {
    let mut md = sample();
    var(&mut md, "v").name = "x".into();
    assert_refusal(check_unique_names, &md, &["\"x\"", "index 4", "index 5"]);
    let mut md = sample();
    var(&mut md, "v").name.clear();
    assert_rule(check_unique_names, &md, &["index 5 has an empty name"]);
}

#[test]
fn value_references_unique_per_base_type() {
    // The sample reuses 0 across Real, Integer/Enumeration, Boolean and String: fine.
    let mut md = sample();
    var(&mut md, "a").value_reference = 4;
    assert_eq!(
        check_unique_value_references(&md),
        [],
        "a legal alias is not a problem"
    );
    // Enumeration and Integer share one space; an output may alias an input.
    let mut md = sample();
    var(&mut md, "stepCount").value_reference = 0;
    assert_eq!(
        check_unique_value_references(&md),
        [],
        "an output aliasing an Enumeration input is legal"
    );
    // Two variables the importer sets cannot share one: a parameter and an input ...
    let mut md = sample();
    var(&mut md, "p_supply").value_reference = 2;
    assert_refusal(
        check_unique_value_references,
        &md,
        &["\"valveCurrent\"", "\"p_supply\"", "parameter or input"],
    );
    // ... two parameters, even after a legal alias of the first (a local of vr 1).
    let mut md = sample();
    var(&mut md, "v").value_reference = 1;
    var(&mut md, "leakCoefficient").value_reference = 1;
    let problems = check_unique_value_references(&md);
    assert_eq!(
        problems.iter().map(|p| p.severity).collect::<Vec<_>>(),
        [Severity::Refuse],
        "{problems:#?}"
    );
    assert!(
        problems[0].message.contains("\"leakCoefficient\"")
            && problems[0].message.contains("\"p_supply\""),
        "{}",
        problems[0]
    );
    assert!(
        problems[0].message.contains("causality=\"parameter\""),
        "{}",
        problems[0]
    );
}

#[test]
fn causality_variability_combinations() {
    for (name, variability) in [
        ("p_supply", V::Continuous),
        ("valveCurrent", V::Constant),
        ("time", V::Discrete),
        ("flow", V::Tunable),
    ] {
        let mut md = sample();
        var(&mut md, name).variability = variability;
        assert_rule(
            check_causality_variability,
            &md,
            &[
                &format!("\"{name}\""),
                &format!("variability=\"{}\"", variability.xml_name()),
                "not allowed",
            ],
        );
    }
}

#[test]
fn initial_must_match_the_table() {
    let cases = [
        ("p_supply", Initial::Approx),
        ("valveCurrent", Initial::Exact),
        ("area", Initial::Exact),
        ("time", Initial::Calculated),
    ];
    for (name, initial) in cases {
        let mut md = sample();
        var(&mut md, name).initial = Some(initial);
        assert_rule(
            check_initial,
            &md,
            &[
                &format!("\"{name}\""),
                &format!("initial=\"{}\"", initial.xml_name()),
            ],
        );
    }
    // Allowed alternatives pass.
    let mut md = sample();
    var(&mut md, "area").initial = Some(Initial::Approx);
    var(&mut md, "flow").initial = Some(Initial::Exact);
    assert!(check_initial(&md).is_empty());
}

#[test]
fn start_value_required_or_forbidden() {
    let mut md = sample();
    set_real_start(&mut md, "p_supply", None); // parameter: default initial exact
    assert_rule(
        check_start_values,
        &md,
        &["\"p_supply\"", "initial=\"exact\"", "no start value"],
    );

    let mut md = sample();
    set_real_start(&mut md, "valveCurrent", None);
    assert_rule(
        check_start_values,
        &md,
        &["\"valveCurrent\"", "causality=\"input\"", "no start value"],
    );

    let mut md = sample();
    set_real_start(&mut md, "p_A", None);
    assert_rule(
        check_start_values,
        &md,
        &["\"p_A\"", "initial=\"approx\"", "no start value"],
    );

    let mut md = sample();
    set_real_start(&mut md, "flow", Some(1.0));
    assert_rule(
        check_start_values,
        &md,
        &[
            "\"flow\"",
            "initial=\"calculated\"",
            "must not have a start",
        ],
    );

    let mut md = sample();
    set_real_start(&mut md, "time", Some(0.0));
    assert_rule(
        check_start_values,
        &md,
        &["\"time\"", "independent", "must not have a start"],
    );

    // Default initial of a discrete output is calculated: no start allowed.
    let mut md = sample();
    let v = var(&mut md, "stepCount");
    v.initial = None;
    v.kind = VariableKind::Integer {
        declared_type: None,
        min: None,
        max: None,
        start: Some(3),
    };
    assert_rule(
        check_start_values,
        &md,
        &["\"stepCount\"", "must not have a start"],
    );
}

#[test]
fn only_real_may_be_continuous() {
    let mut md = sample();
    var(&mut md, "stepCount").variability = V::Continuous;
    assert_rule(
        check_continuous_only_real,
        &md,
        &["\"stepCount\"", "Integer", "continuous"],
    );
    let mut md = sample();
    var(&mut md, "mode").variability = V::Continuous;
    assert_rule(
        check_continuous_only_real,
        &md,
        &["\"mode\"", "Enumeration"],
    );
}

#[test]
fn multiple_set_flag_only_for_inputs() {
    let mut md = sample();
    var(&mut md, "flow").can_handle_multiple_set_per_time_instant = Some(true);
    assert_rule(
        check_multiple_set_only_inputs,
        &md,
        &["\"flow\"", "canHandleMultipleSetPerTimeInstant"],
    );
}

#[test]
fn min_start_max_ordering() {
    let mut md = sample();
    set_real_start(&mut md, "valveCurrent", Some(0.02));
    assert_rule(
        check_bounds,
        &md,
        &["\"valveCurrent\"", "start = 0.02", "above max = 0.01"],
    );

    let mut md = sample();
    real_attrs(&mut md, "valveCurrent").min = Some(0.05);
    assert_rule(
        check_bounds,
        &md,
        &["\"valveCurrent\"", "min = 0.05 is greater than max = 0.01"],
    );

    // Bounds inherited from the declared type "Pressure" (min 0).
    let mut md = sample();
    set_real_start(&mut md, "p_A", Some(-1.0));
    assert_rule(check_bounds, &md, &["\"p_A\"", "below min = 0"]);
    // ... unless the variable overrides them.
    real_attrs(&mut md, "p_A").min = Some(-10.0);
    assert!(check_bounds(&md).is_empty());

    let mut md = sample();
    if let VariableKind::Integer { min, .. } = &mut var(&mut md, "stepCount").kind {
        *min = Some(2_000_000);
    }
    assert_rule(
        check_bounds,
        &md,
        &["\"stepCount\"", "greater than max = 1000000"],
    );

    let mut md = sample();
    if let SimpleTypeKind::Real(r) = &mut md.type_definitions[1].kind {
        r.min = Some(1.0);
    }
    assert_rule(
        check_bounds,
        &md,
        &["type \"Position\"", "min = 1 is greater than max = 0.1"],
    );
}

#[test]
fn units_and_display_units_defined() {
    let mut md = sample();
    real_attrs(&mut md, "flow").unit = Some("m3/h".into());
    assert_rule(
        check_units,
        &md,
        &["\"flow\"", "unit \"m3/h\" is not defined"],
    );

    let mut md = sample();
    real_attrs(&mut md, "flow").display_unit = Some("gal/min".into());
    assert_rule(
        check_units,
        &md,
        &["\"flow\"", "displayUnit \"gal/min\"", "unit \"m3/s\""],
    );

    // A variable's own displayUnit is checked against the unit of its declared type.
    let mut md = sample();
    real_attrs(&mut md, "p_A").display_unit = Some("mm".into());
    assert_rule(
        check_units,
        &md,
        &["\"p_A\"", "displayUnit \"mm\"", "unit \"Pa\""],
    );
    real_attrs(&mut md, "p_A").display_unit = Some("MPa".into());
    assert!(check_units(&md).is_empty());

    let mut md = sample();
    if let SimpleTypeKind::Real(r) = &mut md.type_definitions[0].kind {
        r.display_unit = Some("psi".into());
    }
    assert_rule(check_units, &md, &["type \"Pressure\"", "\"psi\""]);

    let mut md = sample();
    let a = real_attrs(&mut md, "gain");
    a.display_unit = Some("mm".into());
    assert_rule(check_units, &md, &["\"gain\"", "without a unit"]);

    let mut md = sample();
    md.unit_definitions.push(Unit {
        name: "Pa".into(),
        base_unit: None,
        display_units: vec![],
    });
    assert_rule(check_units, &md, &["unit \"Pa\" is defined more than once"]);
}

#[test]
fn declared_types_exist_and_match() {
    let mut md = sample();
    if let VariableKind::Real { declared_type, .. } = &mut var(&mut md, "x").kind {
        *declared_type = Some("Length".into());
    }
    assert_rule(
        check_declared_types,
        &md,
        &["\"x\"", "declaredType \"Length\" is not defined"],
    );

    let mut md = sample();
    if let VariableKind::Real { declared_type, .. } = &mut var(&mut md, "x").kind {
        *declared_type = Some("ValveMode".into());
    }
    assert_rule(
        check_declared_types,
        &md,
        &["\"x\"", "is Real", "\"ValveMode\" is Enumeration"],
    );

    let mut md = sample();
    if let VariableKind::Enumeration { start, .. } = &mut var(&mut md, "mode").kind {
        *start = Some(5);
    }
    assert_rule(
        check_declared_types,
        &md,
        &["\"mode\"", "start = 5", "\"ValveMode\""],
    );

    let mut md = sample();
    if let SimpleTypeKind::Enumeration { items, .. } = &mut md.type_definitions[2].kind {
        items[1].value = 1;
    }
    assert_rule(
        check_declared_types,
        &md,
        &["\"ValveMode\"", "item value 1"],
    );

    let mut md = sample();
    md.type_definitions[5].name = "Pressure".into();
    assert_refusal(
        check_declared_types,
        &md,
        &["type \"Pressure\" is defined more than once"],
    );

    let mut md = sample();
    md.type_definitions[5].name = "label".into();
    assert_rule(
        check_declared_types,
        &md,
        &["type \"label\"", "same name as a variable"],
    );
}

#[test]
fn outputs_list_exactly_the_outputs_in_index_order() {
    let mut md = sample();
    md.model_structure.outputs.remove(1);
    assert_rule(check_outputs, &md, &["Outputs lacks", "\"flow\" (index 7)"]);

    let mut md = sample();
    md.model_structure.outputs.insert(0, unknown(2, None, None));
    assert_rule(
        check_outputs,
        &md,
        &["Outputs lists", "\"p_supply\" (index 2)", "does not belong"],
    );

    let mut md = sample();
    md.model_structure.outputs.swap(0, 1);
    assert_rule(check_outputs, &md, &["Outputs", "not ordered by index"]);

    let mut md = sample();
    md.model_structure.outputs.push(unknown(99, None, None));
    assert_refusal(
        check_outputs,
        &md,
        &["Outputs", "index 99 is out of range 1..=15"],
    );

    let mut md = sample();
    md.model_structure.outputs.push(unknown(11, None, None));
    assert_rule(check_outputs, &md, &["Outputs", "index 11 is listed twice"]);

    // A new output variable must be listed.
    let mut md = sample();
    var(&mut md, "gain").causality = C::Output;
    assert_rule(check_outputs, &md, &["Outputs lacks", "\"gain\""]);
}

#[test]
fn derivatives_refer_to_real_derivatives() {
    let mut md = sample();
    md.model_structure
        .derivatives
        .push(unknown(7, Some(&[]), None));
    assert_rule(
        check_derivatives,
        &md,
        &["\"flow\" (index 7)", "derivative attribute"],
    );

    let mut md = sample();
    if let VariableKind::Real { derivative, .. } = &mut var(&mut md, "a").kind {
        *derivative = Some(42);
    }
    assert_refusal(check_derivatives, &md, &["\"a\"", "derivative = 42"]);

    let mut md = sample();
    if let VariableKind::Real { derivative, .. } = &mut var(&mut md, "a").kind {
        *derivative = Some(12);
    }
    assert_rule(
        check_derivatives,
        &md,
        &["\"a\"", "\"enabled\"", "not Real"],
    );

    let mut md = sample();
    md.model_structure.derivatives.push(unknown(5, None, None));
    assert_rule(
        check_derivatives,
        &md,
        &["Derivatives", "index 5 is listed twice"],
    );

    let mut md = sample();
    md.model_structure.derivatives.push(unknown(0, None, None));
    assert_refusal(
        check_derivatives,
        &md,
        &["Derivatives", "index 0 is out of range"],
    );
}

#[test]
fn initial_unknowns_are_exactly_the_required_set_in_order() {
    assert_eq!(
        expected_initial_unknowns(&sample())
            .into_iter()
            .collect::<Vec<_>>(),
        vec![6, 7, 8, 9, 11]
    );

    let mut md = sample();
    md.model_structure.initial_unknowns.remove(3);
    assert_rule(
        check_initial_unknowns,
        &md,
        &["InitialUnknowns lacks", "\"area\" (index 9)"],
    );

    let mut md = sample();
    md.model_structure
        .initial_unknowns
        .insert(0, unknown(4, None, None));
    assert_rule(
        check_initial_unknowns,
        &md,
        &["InitialUnknowns lists", "\"x\" (index 4)"],
    );

    let mut md = sample();
    md.model_structure.initial_unknowns.swap(0, 4);
    assert_rule(
        check_initial_unknowns,
        &md,
        &["InitialUnknowns", "not ordered by index"],
    );

    let mut md = sample();
    md.model_structure
        .initial_unknowns
        .push(unknown(16, None, None));
    assert_refusal(
        check_initial_unknowns,
        &md,
        &["InitialUnknowns", "index 16 is out of range 1..=15"],
    );

    // A state derivative that becomes exact leaves the set; one that is listed is then extra.
    let mut md = sample();
    var(&mut md, "a").initial = Some(Initial::Exact);
    set_real_start(&mut md, "a", Some(0.0));
    assert_rule(
        check_initial_unknowns,
        &md,
        &["InitialUnknowns lists", "\"a\" (index 6)"],
    );

    // A state with initial approx joins the set.
    let mut md = sample();
    var(&mut md, "v").initial = Some(Initial::Approx);
    assert_rule(
        check_initial_unknowns,
        &md,
        &["InitialUnknowns lacks", "\"v\" (index 5)"],
    );
}

#[test]
fn dependencies_refer_to_knowns() {
    // Parameters are not Knowns at communication points.
    let mut md = sample();
    md.model_structure.outputs[1].dependencies = Some(vec![2, 3]);
    md.model_structure.outputs[1].dependencies_kind = None;
    assert_rule(
        check_dependencies,
        &md,
        &[
            "Outputs",
            "\"flow\"",
            "dependency variable \"p_supply\" (index 2) is not a Known",
        ],
    );

    // Calculated variables are not Knowns of the initialization.
    let mut md = sample();
    md.model_structure.initial_unknowns[1].dependencies = Some(vec![2, 6]);
    assert_rule(
        check_dependencies,
        &md,
        &["InitialUnknowns", "\"a\" (index 6) is not a Known"],
    );

    let mut md = sample();
    md.model_structure.outputs[2].dependencies = Some(vec![4, 77]);
    assert_refusal(
        check_dependencies,
        &md,
        &["\"p_A\"", "dependency 77 is not a variable index"],
    );

    let mut md = sample();
    md.model_structure.outputs[2].dependencies = Some(vec![5, 4]);
    assert_rule(
        check_dependencies,
        &md,
        &["\"p_A\"", "not strictly ascending"],
    );

    let mut md = sample();
    md.model_structure.outputs[1].dependencies_kind = Some(vec![K::Dependent]);
    assert_refusal(
        check_dependencies,
        &md,
        &["\"flow\"", "3 dependencies but 1 dependenciesKind"],
    );

    let mut md = sample();
    md.model_structure.initial_unknowns[2].dependencies_kind = Some(vec![]);
    assert_rule(
        check_dependencies,
        &md,
        &["\"p_A\"", "dependenciesKind without dependencies"],
    );

    let mut md = sample();
    md.model_structure.initial_unknowns[3].dependencies_kind = Some(vec![K::Tunable]);
    assert_rule(
        check_dependencies,
        &md,
        &[
            "InitialUnknowns",
            "\"area\"",
            "\"tunable\"",
            "only dependent or constant",
        ],
    );

    let mut md = sample();
    md.model_structure.outputs[3].dependencies = Some(vec![10]);
    md.model_structure.outputs[3].dependencies_kind = Some(vec![K::Constant]);
    assert_rule(
        check_dependencies,
        &md,
        &["\"stepCount\"", "\"constant\"", "requires Real"],
    );
}

#[test]
fn log_categories_unique() {
    let mut md = sample();
    md.log_categories.push(LogCategory {
        name: "logEvents".into(),
        description: None,
    });
    assert_rule(
        check_log_categories,
        &md,
        &["\"logEvents\"", "more than once"],
    );
}

#[test]
fn default_experiment_consistent() {
    let mut md = sample();
    md.default_experiment.as_mut().unwrap().stop_time = Some(0.0);
    assert_rule(
        check_default_experiment,
        &md,
        &["startTime = 0 is not less than stopTime = 0"],
    );

    let mut md = sample();
    md.default_experiment.as_mut().unwrap().step_size = Some(0.0);
    assert_rule(
        check_default_experiment,
        &md,
        &["stepSize = 0 is not positive"],
    );

    let mut md = sample();
    md.default_experiment.as_mut().unwrap().tolerance = Some(-1e-6);
    assert_rule(
        check_default_experiment,
        &md,
        &["tolerance = -0.000001 is not positive"],
    );

    let mut md = sample();
    md.default_experiment.as_mut().unwrap().step_size = Some(f64::NAN);
    assert_rule(
        check_default_experiment,
        &md,
        &["stepSize = NaN is not positive"],
    );
}

#[test]
fn validate_collects_problems_from_several_rules() {
    let mut md = sample();
    md.guid.clear();
    var(&mut md, "p_supply").variability = V::Continuous;
    md.log_categories.push(LogCategory {
        name: "logEvents".into(),
        description: None,
    });
    let problems = validate(&md);
    let sections: Vec<&str> = problems.iter().map(|p| p.section).collect();
    assert!(
        sections.contains(&"2.2.1") && sections.contains(&"2.2.7") && sections.contains(&"2.2.4"),
        "{problems:#?}"
    );
}
