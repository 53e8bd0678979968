//! `Fmu::from_dir`/`open` and `Instance`, against a minimal C test FMU built at test time.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::fs;

use common::{build_test_fmu, model_description_xml, write_zip, Entry, TempDir, GUID};
use fmi_import::{ffi, Fmu, ImportError, Instance, Status, StatusKind};

fn test_fmu(label: &str) -> (TempDir, Fmu) {
    let tmp = TempDir::new(label);
    build_test_fmu(tmp.path(), &[]);
    let fmu = Fmu::from_dir(tmp.path()).unwrap();
    (tmp, fmu)
}

fn initialized(fmu: &Fmu, name: &str) -> Instance {
    let inst = fmu.instantiate(name, false, true).unwrap();
    assert_eq!(
        inst.setup_experiment(Some(1e-6), 0.0, Some(1.0)),
        Status::Ok
    );
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    inst
}

fn messages(inst: &Instance) -> Vec<String> {
    inst.log().into_iter().map(|r| r.message).collect()
}

#[test]
fn malformed_model_description_is_a_clear_error() {
    let tmp = TempDir::new("md-malformed");
    fs::write(
        tmp.path().join("modelDescription.xml"),
        "<fmiModelDescription fmiVersion=\"2.0\"",
    )
    .unwrap();
    let error = Fmu::from_dir(tmp.path()).unwrap_err();
    assert!(
        matches!(error, ImportError::ModelDescription { .. }),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("modelDescription.xml") && message.contains("not well-formed"),
        "{message}"
    );

    let missing = TempDir::new("md-missing");
    let message = Fmu::from_dir(missing.path()).unwrap_err().to_string();
    assert!(
        message.contains("cannot read") && message.contains("modelDescription.xml"),
        "{message}"
    );
}

#[test]
fn model_exchange_only_and_wrong_versions_are_refused() {
    let tmp = TempDir::new("md-me");
    let xml = model_description_xml("TestFmu");
    let start = xml.find("<CoSimulation").unwrap();
    let end = xml[start..].find("/>").unwrap() + start + 2;
    let me_only = format!(
        "{}<ModelExchange modelIdentifier=\"TestFmu\"/>{}",
        &xml[..start],
        &xml[end..]
    );
    fs::write(tmp.path().join("modelDescription.xml"), me_only).unwrap();
    let error = Fmu::from_dir(tmp.path()).unwrap_err();
    assert!(
        matches!(error, ImportError::NotCoSimulation { .. }),
        "{error}"
    );
    assert!(error.to_string().contains("<CoSimulation>"), "{error}");

    // An FMI 2.0 document labelled 3.0 is read as FMI 3.0 and lacks its token; an unknown
    // version is refused by name.
    fs::write(
        tmp.path().join("modelDescription.xml"),
        xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\""),
    )
    .unwrap();
    let error = Fmu::from_dir(tmp.path()).unwrap_err();
    assert!(error.to_string().contains("instantiationToken"), "{error}");
    fs::write(
        tmp.path().join("modelDescription.xml"),
        xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"4.0\""),
    )
    .unwrap();
    let error = Fmu::from_dir(tmp.path()).unwrap_err();
    assert!(error.to_string().contains("\"4.0\""), "{error}");

    fs::write(
        tmp.path().join("modelDescription.xml"),
        model_description_xml("../../evil"),
    )
    .unwrap();
    let error = Fmu::from_dir(tmp.path()).unwrap_err();
    assert!(
        matches!(error, ImportError::InvalidModelIdentifier { .. }),
        "{error}"
    );
}

#[test]
fn missing_binary_names_the_path() {
    let tmp = TempDir::new("md-nobinary");
    fs::write(
        tmp.path().join("modelDescription.xml"),
        model_description_xml("TestFmu"),
    )
    .unwrap();
    let error = Fmu::from_dir(tmp.path()).unwrap_err();
    let ImportError::MissingBinary { path } = &error else {
        panic!("{error:?}")
    };
    let expected = tmp
        .path()
        .canonicalize()
        .unwrap()
        .join("binaries/linux64/TestFmu.so");
    assert_eq!(path, &expected);
    assert!(
        error.to_string().contains(&expected.display().to_string()),
        "{error}"
    );
}

#[test]
fn a_binary_that_is_not_a_library_or_lacks_a_function_is_refused() {
    let tmp = TempDir::new("md-badbinary");
    build_test_fmu(tmp.path(), &["OMIT_CANCEL_STEP"]);
    let error = Fmu::from_dir(tmp.path()).unwrap_err();
    assert!(
        matches!(
            error,
            ImportError::MissingSymbol {
                symbol: "fmi2CancelStep",
                ..
            }
        ),
        "{error:?}"
    );
    assert!(
        error.to_string().contains("fmi2CancelStep") && error.to_string().contains("TestFmu.so"),
        "{error}"
    );

    let garbage = TempDir::new("md-garbage");
    let library = build_test_fmu(garbage.path(), &[]);
    fs::write(&library, b"not an ELF file").unwrap();
    let error = Fmu::from_dir(garbage.path()).unwrap_err();
    assert!(
        matches!(error, ImportError::LoadLibrary { .. }),
        "{error:?}"
    );
}

#[test]
fn loads_and_describes_the_fmu() {
    let (tmp, fmu) = test_fmu("fmu-describe");
    assert_eq!(fmu.model_description().guid, GUID);
    assert_eq!(fmu.co_simulation().model_identifier, "TestFmu");
    assert_eq!(fmu.version(), "2.0");
    assert_eq!(fmu.types_platform(), "default");
    let dir = tmp.path().canonicalize().unwrap();
    assert_eq!(
        fmu.resource_uri(),
        format!("file://{}/resources", dir.display())
    );
    assert_eq!(fmu.library_path(), dir.join("binaries/linux64/TestFmu.so"));
    let (vr, var) = fmu.value_reference("y").unwrap();
    assert_eq!((vr, var.name.as_str()), (2, "y"));
    let error = fmu.value_reference("nope").unwrap_err();
    assert!(error.to_string().contains("\"nope\""), "{error}");
}

#[test]
fn open_unpacks_and_loads() {
    let src = TempDir::new("fmu-open-src");
    let library = build_test_fmu(src.path(), &[]);
    let tmp = TempDir::new("fmu-open");
    let archive = tmp.path().join("TestFmu.fmu");
    let md = model_description_xml("TestFmu");
    let so = fs::read(&library).unwrap();
    write_zip(
        &archive,
        &[
            Entry::File("modelDescription.xml", md.as_bytes()),
            Entry::File("binaries/linux64/TestFmu.so", &so),
            Entry::Dir("resources/"),
        ],
    );
    let fmu = Fmu::open(&archive, &tmp.path().join("unpacked")).unwrap();
    let inst = initialized(&fmu, "opened");
    assert_eq!(inst.do_step(0.0, 0.5, true), Status::Ok);
}

#[test]
fn a_full_run_and_per_instance_logs() {
    let (_tmp, fmu) = test_fmu("fmu-run");
    let a = initialized(&fmu, "a");
    let b = fmu.instantiate("b", false, false).unwrap();
    let uri = fmu.resource_uri();
    assert_eq!(a.log()[0].instance_name, "a");
    assert_eq!(
        a.log()[0].message,
        format!("instantiated \"a\" with resources at {uri}"),
        "logged during fmi2Instantiate"
    );
    assert!(b.log().is_empty(), "b has logging off and its own store");

    let (x, y) = (
        fmu.value_reference("x").unwrap().0,
        fmu.value_reference("y").unwrap().0,
    );
    assert_eq!(a.set_real(&[x, 1], &[3.0, 0.5]).unwrap(), Status::Ok);
    let mut values = [0.0; 3];
    assert_eq!(a.get_real(&[x, 1, y], &mut values).unwrap(), Status::Ok);
    assert_eq!(values, [3.0, 0.5, 6.5]);
    assert_eq!(a.do_step(0.0, 0.25, false), Status::Ok);
    assert_eq!(
        a.log().last().unwrap().message,
        "step to 0.25 done (100% of 0.25)"
    );
    assert_eq!(
        a.get_real_status(StatusKind::LastSuccessfulTime),
        (Status::Ok, 0.25)
    );
    assert_eq!(
        a.get_status(StatusKind::DoStepStatus),
        (Status::Ok, Status::Ok)
    );
    assert_eq!(
        a.get_string_status(StatusKind::PendingStatus),
        (Status::Ok, Some("no pending step".into()))
    );
    assert_eq!(
        a.get_string_status(StatusKind::Terminated),
        (Status::Discard, None)
    );
    assert_eq!(
        a.get_integer_status(StatusKind::DoStepStatus).0,
        Status::Discard
    );
    assert_eq!(
        a.get_boolean_status(StatusKind::Terminated),
        (Status::Ok, false)
    );
    assert_eq!(a.terminate(), Status::Ok);
    assert_eq!(
        a.get_boolean_status(StatusKind::Terminated),
        (Status::Ok, true)
    );
    assert_eq!(a.reset(), Status::Ok);
    let mut x_value = [0.0];
    a.get_real(&[x], &mut x_value).unwrap();
    assert_eq!(x_value, [1.0], "reset restores the start value");
}

#[test]
fn wrong_guid_returns_the_captured_log() {
    let (_tmp, fmu) = test_fmu("fmu-guid");
    let error = fmu
        .instantiate_with_guid("g", "{wrong}", false, false)
        .unwrap_err();
    let ImportError::InstantiateFailed { log, guid, .. } = &error else {
        panic!("{error:?}")
    };
    assert_eq!(guid, "{wrong}");
    assert_eq!(log.len(), 1);
    assert_eq!(log[0].status, Status::Error);
    assert_eq!(
        log[0].message,
        format!("wrong GUID \"{{wrong}}\", expected \"{GUID}\"")
    );
    assert!(error.to_string().contains("wrong GUID"), "{error}");
    let error = fmu.instantiate("nul\0name", false, false).unwrap_err();
    assert!(matches!(error, ImportError::InteriorNul { .. }), "{error}");
}

#[test]
fn wrong_call_order_is_reported_by_status_and_log() {
    let (_tmp, fmu) = test_fmu("fmu-order");
    let inst = fmu.instantiate("order", false, false).unwrap();
    assert_eq!(inst.do_step(0.0, 0.1, true), Status::Error);
    assert_eq!(inst.exit_initialization_mode(), Status::Error);
    assert_eq!(
        messages(&inst),
        [
            "fmi2DoStep called in mode instantiated",
            "fmi2ExitInitializationMode called in mode instantiated"
        ]
    );
    assert_eq!(inst.take_log().len(), 2);
    assert!(inst.log().is_empty());
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Error);
    assert_eq!(inst.cancel_step(), Status::Error);
}

#[test]
fn length_mismatches_are_errors_not_calls() {
    let (_tmp, fmu) = test_fmu("fmu-lengths");
    let inst = initialized(&fmu, "len");
    inst.take_log();
    let error = inst.get_real(&[0, 1], &mut [0.0]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "fmi2GetReal: `values` has 1 elements but `vrs` has 2"
    );
    assert!(inst.set_real(&[0], &[1.0, 2.0]).is_err());
    assert!(inst.get_integer(&[0], &mut []).is_err());
    assert!(inst.set_integer(&[], &[1]).is_err());
    assert!(inst.get_boolean(&[0, 0], &mut [false]).is_err());
    assert!(inst.set_boolean(&[0], &[]).is_err());
    assert!(inst.get_string(&[0], &mut []).is_err());
    assert!(inst.set_string(&[0, 0], &["a"]).is_err());
    assert!(inst
        .set_real_input_derivatives(&[1], &[1, 1], &[0.0])
        .is_err());
    assert!(inst
        .get_real_output_derivatives(&[2], &[1], &mut [])
        .is_err());
    let error = inst
        .get_directional_derivative(&[2], &[0, 1], &[1.0], &mut [0.0])
        .unwrap_err();
    assert!(
        error
            .to_string()
            .contains("`dv_known` has 1 elements but `knowns` has 2"),
        "{error}"
    );
    assert!(inst.log().is_empty(), "no call reached the FMU");
    // Empty slices are a valid (no-op) call.
    assert_eq!(inst.get_real(&[], &mut []).unwrap(), Status::Ok);
}

#[test]
fn typed_getters_and_setters() {
    let (_tmp, fmu) = test_fmu("fmu-types");
    let inst = initialized(&fmu, "types");
    let mut n = [0];
    assert_eq!(inst.get_integer(&[0], &mut n).unwrap(), Status::Ok);
    assert_eq!(n, [3]);
    inst.set_integer(&[0], &[-7]).unwrap();
    inst.get_integer(&[0], &mut n).unwrap();
    assert_eq!(n, [-7]);
    let mut flag = [true];
    inst.get_boolean(&[0], &mut flag).unwrap();
    assert_eq!(flag, [false]);
    assert_eq!(
        inst.set_boolean(&[0], &[true]).unwrap(),
        Status::Ok,
        "true is passed as fmi2True"
    );
    inst.get_boolean(&[0], &mut flag).unwrap();
    assert_eq!(flag, [true]);
    let mut label = [String::new()];
    inst.get_string(&[0], &mut label).unwrap();
    assert_eq!(label[0], "hello");
    inst.set_string(&[0], &["world"]).unwrap();
    inst.get_string(&[0], &mut label).unwrap();
    assert_eq!(label[0], "world");
    // An unknown value reference: the FMU's status, values untouched.
    let mut label = [String::from("kept")];
    assert_eq!(inst.get_string(&[5], &mut label).unwrap(), Status::Error);
    assert_eq!(label[0], "kept");
    // OK with a NULL string is an FMU bug the wrapper reports.
    let error = inst.get_string(&[99], &mut label).unwrap_err();
    assert!(matches!(error, ImportError::NullPointer { .. }), "{error}");
    assert!(inst.set_string(&[0], &["a\0b"]).is_err());
    // A 10 kB string goes whole through the FMU's logger call.
    let long = "L".repeat(10_000);
    inst.set_string(&[0], &[&long]).unwrap();
    assert_eq!(
        inst.log().last().unwrap().message,
        format!("label set to {long}")
    );
    assert_eq!(
        inst.set_debug_logging(true, &["logAll"]).unwrap(),
        Status::Ok
    );
    assert_eq!(
        inst.set_debug_logging(true, &["nope"]).unwrap(),
        Status::Error
    );
    assert_eq!(
        inst.log().last().unwrap().message,
        "unknown log category \"nope\""
    );
}

#[test]
fn derivatives() {
    let (_tmp, fmu) = test_fmu("fmu-derivatives");
    let inst = initialized(&fmu, "der");
    let mut dy = [0.0];
    assert_eq!(
        inst.get_directional_derivative(&[2], &[0, 1], &[1.0, 10.0], &mut dy)
            .unwrap(),
        Status::Ok
    );
    assert_eq!(dy, [12.0]);
    assert_eq!(
        inst.set_real_input_derivatives(&[1], &[1], &[4.0]).unwrap(),
        Status::Ok
    );
    assert_eq!(
        inst.get_real_output_derivatives(&[2], &[1], &mut dy)
            .unwrap(),
        Status::Ok
    );
    assert_eq!(dy, [5.0]);
    assert_eq!(
        inst.set_real_input_derivatives(&[1], &[2], &[4.0]).unwrap(),
        Status::Error
    );
}

#[test]
fn fmu_states_get_set_serialize() {
    let (_tmp, fmu) = test_fmu("fmu-state");
    let inst = initialized(&fmu, "st");
    inst.set_real(&[0], &[5.0]).unwrap();
    let mut state = inst.get_fmu_state().unwrap();
    assert!(!state.raw().is_null());
    inst.set_real(&[0], &[6.0]).unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    assert!(!bytes.is_empty());
    assert_eq!(inst.set_fmu_state(&state).unwrap(), Status::Ok);
    let mut x = [0.0];
    inst.get_real(&[0], &mut x).unwrap();
    assert_eq!(x, [5.0]);
    inst.set_real(&[0], &[7.0]).unwrap();
    assert_eq!(inst.update_fmu_state(&mut state).unwrap(), Status::Ok);
    let restored = inst.deserialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&restored).unwrap();
    inst.get_real(&[0], &mut x).unwrap();
    assert_eq!(x, [5.0], "deserialized state holds x = 5");
    inst.set_fmu_state(&state).unwrap();
    inst.get_real(&[0], &mut x).unwrap();
    assert_eq!(x, [7.0], "updated state holds x = 7");

    inst.take_log();
    assert_eq!(inst.free_fmu_state(restored).unwrap(), Status::Ok);
    assert_eq!(messages(&inst), ["state freed"]);
    drop(state);
    assert_eq!(
        messages(&inst),
        ["state freed", "state freed"],
        "dropping frees too"
    );

    let error = inst.deserialize_fmu_state(&bytes[1..]).unwrap_err();
    assert!(
        matches!(
            error,
            ImportError::CallFailed {
                function: "fmi2DeSerializeFMUstate",
                status: Status::Error
            }
        ),
        "{error}"
    );

    let other = initialized(&fmu, "other");
    let foreign = other.get_fmu_state().unwrap();
    let error = inst.set_fmu_state(&foreign).unwrap_err();
    assert!(
        matches!(error, ImportError::ForeignFmuState { .. }),
        "{error}"
    );
    assert!(inst.free_fmu_state(foreign).is_err());
}

#[test]
fn raw_calls_with_null_pointers_reach_the_fmu() {
    let (_tmp, fmu) = test_fmu("fmu-raw");
    let inst = initialized(&fmu, "raw");
    inst.take_log();
    let f = fmu.raw();
    // SAFETY: the test FMU checks for NULL arrays and components.
    unsafe {
        assert_eq!(
            (f.fmi2GetReal)(inst.raw(), std::ptr::null(), 2, std::ptr::null_mut()),
            ffi::fmi2Error
        );
        assert_eq!(
            (f.fmi2DoStep)(std::ptr::null_mut(), 0.0, 0.1, ffi::fmi2False),
            ffi::fmi2Error
        );
        let vr = [0u32];
        assert_eq!(
            (f.fmi2SetBoolean)(inst.raw(), vr.as_ptr(), 1, [7].as_ptr()),
            ffi::fmi2Error
        );
    }
    assert_eq!(
        messages(&inst),
        [
            "fmi2GetReal: NULL array with nvr = 2",
            "fmi2SetBoolean: 7 is not fmi2True/fmi2False"
        ]
    );
    // A raw instance with this crate's callbacks.
    let callbacks = fmi_import::Callbacks::new();
    let (name, guid) = (
        std::ffi::CString::new("rawinst").unwrap(),
        std::ffi::CString::new(GUID).unwrap(),
    );
    // SAFETY: valid strings; `callbacks` outlives the instance, freed below.
    unsafe {
        let c = (f.fmi2Instantiate)(
            name.as_ptr(),
            ffi::fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            callbacks.as_ptr(),
            0,
            1,
        );
        assert!(!c.is_null());
        (f.fmi2FreeInstance)(c);
    }
    let log: Vec<String> = callbacks
        .take_log()
        .into_iter()
        .map(|r| r.message)
        .collect();
    assert_eq!(
        log,
        [
            "instantiated \"rawinst\" with resources at (null)",
            "freeing rawinst"
        ]
    );
}

#[test]
fn instances_keep_the_library_alive() {
    let (_tmp, fmu) = test_fmu("fmu-lifetime");
    let inst = initialized(&fmu, "alive");
    drop(fmu);
    assert_eq!(inst.do_step(0.0, 0.1, true), Status::Ok);
    assert_eq!(inst.fmu().version(), "2.0");
}
