//! A realistic, valid co-simulation description of an electrohydraulic servo axis, shared by
//! the integration tests.
#![allow(dead_code)]

use model_description::*;

pub fn real(
    name: &str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    attributes: RealAttributes,
    start: Option<f64>,
) -> ScalarVariable {
    ScalarVariable {
        name: name.into(),
        value_reference: vr,
        description: None,
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant: None,
        kind: VariableKind::Real {
            declared_type: None,
            attributes,
            start,
            derivative: None,
            reinit: false,
        },
    }
}

pub fn unit_attr(unit: &str) -> RealAttributes {
    RealAttributes {
        unit: Some(unit.into()),
        ..Default::default()
    }
}

pub fn unknown(index: u32, deps: Option<&[u32]>, kinds: Option<&[DependencyKind]>) -> Unknown {
    Unknown {
        index,
        dependencies: deps.map(<[u32]>::to_vec),
        dependencies_kind: kinds.map(<[DependencyKind]>::to_vec),
    }
}

fn unit(name: &str, base: BaseUnit, display: &[(&str, f64, f64)]) -> Unit {
    Unit {
        name: name.into(),
        base_unit: Some(base),
        display_units: display
            .iter()
            .map(|(n, f, o)| DisplayUnit {
                name: (*n).into(),
                factor: *f,
                offset: *o,
            })
            .collect(),
    }
}

/// Indices (1-based): 1 time, 2 p_supply, 3 valveCurrent, 4 x, 5 v, 6 a, 7 flow, 8 p_A,
/// 9 area, 10 mode, 11 stepCount, 12 enabled, 13 label, 14 leakCoefficient, 15 gain.
pub fn sample() -> ModelDescription {
    use Causality as C;
    use DependencyKind as K;
    use Variability as V;
    let mut vars = vec![
        real(
            "time",
            0,
            C::Independent,
            V::Continuous,
            None,
            unit_attr("s"),
            None,
        ),
        real(
            "p_supply",
            1,
            C::Parameter,
            V::Fixed,
            None,
            RealAttributes::default(),
            Some(210e5),
        ),
        real(
            "valveCurrent",
            2,
            C::Input,
            V::Continuous,
            None,
            RealAttributes {
                unit: Some("A".into()),
                display_unit: Some("mA".into()),
                min: Some(-0.01),
                max: Some(0.01),
                ..Default::default()
            },
            Some(0.0),
        ),
        real(
            "x",
            3,
            C::Output,
            V::Continuous,
            Some(Initial::Exact),
            RealAttributes::default(),
            Some(0.0),
        ),
        real(
            "v",
            4,
            C::Local,
            V::Continuous,
            Some(Initial::Exact),
            unit_attr("m/s"),
            Some(-0.0),
        ),
        real(
            "a",
            5,
            C::Local,
            V::Continuous,
            Some(Initial::Calculated),
            unit_attr("m/s2"),
            None,
        ),
        real(
            "flow",
            6,
            C::Output,
            V::Continuous,
            Some(Initial::Calculated),
            RealAttributes {
                unit: Some("m3/s".into()),
                display_unit: Some("l/min".into()),
                nominal: Some(1e-4),
                ..Default::default()
            },
            None,
        ),
        real(
            "p_A",
            7,
            C::Output,
            V::Continuous,
            Some(Initial::Approx),
            RealAttributes::default(),
            Some(1.01325e5),
        ),
        real(
            "area",
            8,
            C::CalculatedParameter,
            V::Fixed,
            None,
            unit_attr("m2"),
            None,
        ),
        ScalarVariable {
            name: "mode".into(),
            value_reference: 0,
            description: Some("valve operating mode".into()),
            causality: C::Input,
            variability: V::Discrete,
            initial: None,
            can_handle_multiple_set_per_time_instant: Some(false),
            kind: VariableKind::Enumeration {
                declared_type: "ValveMode".into(),
                min: None,
                max: None,
                start: Some(1),
            },
        },
        ScalarVariable {
            name: "stepCount".into(),
            value_reference: 1,
            description: None,
            causality: C::Output,
            variability: V::Discrete,
            initial: Some(Initial::Calculated),
            can_handle_multiple_set_per_time_instant: None,
            kind: VariableKind::Integer {
                declared_type: Some("Count".into()),
                min: None,
                max: Some(1_000_000),
                start: None,
            },
        },
        ScalarVariable {
            name: "enabled".into(),
            value_reference: 0,
            description: None,
            causality: C::Parameter,
            variability: V::Fixed,
            initial: Some(Initial::Exact),
            can_handle_multiple_set_per_time_instant: None,
            kind: VariableKind::Boolean {
                declared_type: None,
                start: Some(true),
            },
        },
        ScalarVariable {
            name: "label".into(),
            value_reference: 0,
            description: Some("free text \"quoted\" <tag> & more\nsecond line\ttab".into()),
            causality: C::Parameter,
            variability: V::Fixed,
            initial: None,
            can_handle_multiple_set_per_time_instant: None,
            kind: VariableKind::String {
                declared_type: None,
                start: Some("servo <A&B> 'x'".into()),
            },
        },
        real(
            "leakCoefficient",
            9,
            C::Parameter,
            V::Tunable,
            None,
            unit_attr("m3/(s.Pa)"),
            Some(1e-13),
        ),
        real(
            "gain",
            10,
            C::Local,
            V::Constant,
            None,
            RealAttributes {
                relative_quantity: Some(true),
                unbounded: Some(false),
                ..Default::default()
            },
            Some(2.5),
        ),
    ];
    // Declared types: x is a Position, p_supply and p_A are Pressures.
    for (i, ty) in [(1, "Pressure"), (3, "Position"), (7, "Pressure")] {
        if let VariableKind::Real { declared_type, .. } = &mut vars[i].kind {
            *declared_type = Some(ty.into());
        }
    }
    // v = der(x), a = der(v).
    for (i, state) in [(4, 4), (5, 5)] {
        if let VariableKind::Real { derivative, .. } = &mut vars[i].kind {
            *derivative = Some(state);
        }
    }
    vars[3].description = Some("piston position".into());

    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "HydraulicServo".into(),
        guid: "{8c4e810f-3df3-4a00-8276-176fa3c9f9e0}".into(),
        description: Some("Electrohydraulic servo axis: valve, cylinder & load".into()),
        author: Some("servo-fmus".into()),
        version: Some("0.1.0".into()),
        copyright: Some("(c) 2024".into()),
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some("model-description".into()),
        generation_date_and_time: Some("2024-01-01T00:00:00Z".into()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        model_exchange: Some(ModelExchange {
            model_identifier: "HydraulicServo".into(),
            completed_integrator_step_not_needed: true,
            can_get_and_set_fmu_state: true,
            ..Default::default()
        }),
        co_simulation: Some(CoSimulation {
            model_identifier: "HydraulicServo".into(),
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_not_use_memory_management_functions: true,
            max_output_derivative_order: 1,
            ..Default::default()
        }),
        unit_definitions: vec![
            unit(
                "Pa",
                BaseUnit {
                    kg: 1,
                    m: -1,
                    s: -2,
                    ..Default::default()
                },
                &[("bar", 1e-5, 0.0), ("MPa", 1e-6, 0.0)],
            ),
            unit(
                "m",
                BaseUnit {
                    m: 1,
                    ..Default::default()
                },
                &[("mm", 1000.0, 0.0)],
            ),
            unit(
                "m/s",
                BaseUnit {
                    m: 1,
                    s: -1,
                    ..Default::default()
                },
                &[("mm/s", 1000.0, 0.0)],
            ),
            unit(
                "m/s2",
                BaseUnit {
                    m: 1,
                    s: -2,
                    ..Default::default()
                },
                &[],
            ),
            unit(
                "m2",
                BaseUnit {
                    m: 2,
                    ..Default::default()
                },
                &[("cm2", 1e4, 0.0)],
            ),
            unit(
                "m3/s",
                BaseUnit {
                    m: 3,
                    s: -1,
                    ..Default::default()
                },
                &[("l/min", 60000.0, 0.0)],
            ),
            unit(
                "m3/(s.Pa)",
                BaseUnit {
                    kg: -1,
                    m: 4,
                    s: 1,
                    ..Default::default()
                },
                &[],
            ),
            unit(
                "A",
                BaseUnit {
                    a: 1,
                    ..Default::default()
                },
                &[("mA", 1000.0, 0.0)],
            ),
            unit(
                "s",
                BaseUnit {
                    s: 1,
                    ..Default::default()
                },
                &[],
            ),
            unit(
                "K",
                BaseUnit {
                    k: 1,
                    ..Default::default()
                },
                &[("degC", 1.0, -273.15)],
            ),
            Unit {
                name: "1".into(),
                base_unit: None,
                display_units: vec![],
            },
        ],
        type_definitions: vec![
            SimpleType {
                name: "Pressure".into(),
                description: Some("absolute pressure".into()),
                kind: SimpleTypeKind::Real(RealAttributes {
                    quantity: Some("Pressure".into()),
                    unit: Some("Pa".into()),
                    display_unit: Some("bar".into()),
                    min: Some(0.0),
                    max: Some(4e7),
                    nominal: Some(1e7),
                    ..Default::default()
                }),
            },
            SimpleType {
                name: "Position".into(),
                description: None,
                kind: SimpleTypeKind::Real(RealAttributes {
                    quantity: Some("Length".into()),
                    unit: Some("m".into()),
                    display_unit: Some("mm".into()),
                    min: Some(-0.1),
                    max: Some(0.1),
                    ..Default::default()
                }),
            },
            SimpleType {
                name: "ValveMode".into(),
                description: None,
                kind: SimpleTypeKind::Enumeration {
                    quantity: None,
                    items: vec![
                        EnumerationItem {
                            name: "Closed".into(),
                            value: 1,
                            description: Some("valve closed".into()),
                        },
                        EnumerationItem {
                            name: "Open".into(),
                            value: 2,
                            description: None,
                        },
                        EnumerationItem {
                            name: "Fault".into(),
                            value: -3,
                            description: None,
                        },
                    ],
                },
            },
            SimpleType {
                name: "Count".into(),
                description: None,
                kind: SimpleTypeKind::Integer {
                    quantity: Some("Count".into()),
                    min: Some(0),
                    max: None,
                },
            },
            SimpleType {
                name: "Flag".into(),
                description: None,
                kind: SimpleTypeKind::Boolean,
            },
            SimpleType {
                name: "Text".into(),
                description: None,
                kind: SimpleTypeKind::String,
            },
        ],
        log_categories: vec![
            LogCategory {
                name: "logEvents".into(),
                description: Some("events".into()),
            },
            LogCategory {
                name: "logStatusError".into(),
                description: None,
            },
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            tolerance: Some(1e-6),
            step_size: Some(1e-3),
        }),
        model_variables: vars,
        model_structure: ModelStructure {
            outputs: vec![
                unknown(4, Some(&[4]), Some(&[K::Constant])),
                unknown(
                    7,
                    Some(&[3, 4, 5]),
                    Some(&[K::Dependent, K::Fixed, K::Dependent]),
                ),
                unknown(8, Some(&[4, 5]), None),
                unknown(11, Some(&[]), None),
            ],
            derivatives: vec![
                unknown(5, Some(&[5]), Some(&[K::Constant])),
                unknown(6, Some(&[1, 3, 4, 5, 10]), None),
            ],
            initial_unknowns: vec![
                unknown(6, Some(&[2, 3, 4, 5, 10]), None),
                unknown(7, Some(&[2, 3, 4, 5]), None),
                unknown(8, None, None),
                unknown(9, Some(&[2]), Some(&[K::Constant])),
                unknown(11, Some(&[]), Some(&[])),
            ],
        },
    }
}
