//! `cosim run` with a scenario whose plant is a hostile archive, made from the real
//! `dist/HydraulicServo.fmu`: an entry escaping the folder, a symlink entry, an entry declaring
//! a huge size, a modelDescription that is not well-formed, one that breaks the rules (two
//! variables with one name), a wrong GUID and a missing binary. Proves each is a failed run
//! (exit 1, no CSV) with an error naming the FMU and the reason, and that nothing is written
//! outside the unpack folder. (The importer's own refusals are in fmi-import/tests/.)
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::io::{Read, Write};
use std::path::Path;
use std::process::Command;

use common::{repo, require_fmus, Scratch};
use zip::write::SimpleFileOptions;

/// The entries of the real plant archive.
/// The entries of an archive: (path inside it, contents).
type Entries = Vec<(String, Vec<u8>)>;

/// A hostile case: (label, archive entries, what the error must mention).
type Case = (&'static str, Entries, Vec<String>);

fn plant_entries() -> Entries {
    let (plant, _) = require_fmus();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(plant).unwrap()).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).unwrap();
            let mut bytes = vec![];
            f.read_to_end(&mut bytes).unwrap();
            (f.name().unwrap().to_string(), bytes)
        })
        .collect()
}

/// Writes `entries` to `path`; a name starting with `link:` becomes a symlink to its bytes.
fn write_archive(path: &Path, entries: &[(String, Vec<u8>)]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in entries {
        if let Some(link) = name.strip_prefix("link:") {
            zip.add_symlink(link, String::from_utf8(bytes.clone()).unwrap(), options)
                .unwrap();
        } else {
            zip.start_file(name, options).unwrap();
            zip.write_all(bytes).unwrap();
        }
    }
    zip.finish().unwrap();
}

/// Sets the declared uncompressed size of the entry named `name` (in the central directory
/// and the local header) to 4 GiB − 1.
fn declare_huge(archive: &Path, name: &str) {
    let mut bytes = std::fs::read(archive).unwrap();
    let mut patched = 0;
    for (signature, size_at, name_len_at, name_at) in
        [(b"PK\x03\x04", 22, 26, 30), (b"PK\x01\x02", 24, 28, 46)]
    {
        let mut k = 0;
        while k + name_at <= bytes.len() {
            if &bytes[k..k + 4] == signature {
                let n = u16::from_le_bytes([bytes[k + name_len_at], bytes[k + name_len_at + 1]])
                    as usize;
                if bytes.get(k + name_at..k + name_at + n) == Some(name.as_bytes()) {
                    bytes[k + size_at..k + size_at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
                    patched += 1;
                }
            }
            k += 1;
        }
    }
    assert_eq!(patched, 2, "entry {name} not found twice");
    std::fs::write(archive, bytes).unwrap();
}

fn md(entries: &[(String, Vec<u8>)]) -> String {
    let (_, bytes) = entries
        .iter()
        .find(|(n, _)| n == "modelDescription.xml")
        .unwrap();
    String::from_utf8(bytes.clone()).unwrap()
}

fn with_md(entries: &[(String, Vec<u8>)], xml: String) -> Entries {
    entries
        .iter()
        .map(|(n, b)| {
            if n == "modelDescription.xml" {
                (n.clone(), xml.clone().into_bytes())
            } else {
                (n.clone(), b.clone())
            }
        })
        .collect()
}

/// Runs a copy of fig8.toml whose plant is `archive`: must fail with exit 1, no CSV, and
/// stderr containing every needle.
fn refused(dir: &Path, archive: &Path, needles: &[&str]) {
    let scenario = std::fs::read_to_string(repo().join("scenarios/fig8.toml")).unwrap();
    let controller = repo().join("dist/JointSpaceController.fmu");
    let scenario = scenario
        .replace(
            "\"../dist/HydraulicServo.fmu\"",
            &format!("{:?}", archive.display().to_string()),
        )
        .replace(
            "\"../dist/JointSpaceController.fmu\"",
            &format!("{:?}", controller.display().to_string()),
        );
    let file = dir.join("hostile.toml");
    std::fs::write(&file, scenario).unwrap();
    let csv = dir.join("out.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}: {stderr}",
        archive.display()
    );
    assert!(!csv.exists(), "{}: a CSV was written", archive.display());
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{}: {needle:?} not in {stderr}",
            archive.display()
        );
    }
}

#[test]
fn cosim_run_refuses_hostile_plant_archives_with_clear_errors() {
    let dir = Scratch::new("hostile");
    let entries = plant_entries();
    let xml = md(&entries);
    let escapee = format!("hostile-escape-{}.txt", std::process::id());
    let mut cases: Vec<Case> = vec![];

    let mut escaping = entries.clone();
    escaping.push((format!("resources/../../{escapee}"), b"escaped".to_vec()));
    cases.push((
        "escaping",
        escaping,
        vec!["refusing archive entry".into(), escapee.clone()],
    ));

    let mut link = entries.clone();
    link.push(("link:resources/passwd".into(), b"/etc/passwd".to_vec()));
    cases.push((
        "symlink",
        link,
        vec!["refusing archive entry".into(), "resources/passwd".into()],
    ));

    cases.push((
        "not well-formed",
        with_md(&entries, xml[..xml.len() / 2].to_owned()),
        vec!["modelDescription.xml".into()],
    ));

    // Two variables with one name: well-formed XML that violates §2.2.7.
    let first = xml.find("name=\"x_p\"").unwrap();
    let second = xml[first + 1..].find("name=\"").unwrap() + first + 1;
    let end = xml[second + 6..].find('"').unwrap() + second + 6;
    let duplicate = format!("{}name=\"x_p\"{}", &xml[..second], &xml[end + 1..]);
    cases.push((
        "rule violation",
        with_md(&entries, duplicate),
        vec!["modelDescription.xml".into(), "x_p".into()],
    ));

    let guid_at = xml.find("guid=\"").unwrap() + 6;
    let guid_end = xml[guid_at..].find('"').unwrap() + guid_at;
    let wrong = "{00000000-1111-2222-3333-444444444444}";
    let wrong_guid = format!("{}{wrong}{}", &xml[..guid_at], &xml[guid_end..]);
    cases.push((
        "wrong GUID",
        with_md(&entries, wrong_guid),
        vec!["GUID".into(), wrong.into()],
    ));

    let no_binary: Vec<_> = entries
        .iter()
        .filter(|(n, _)| !n.starts_with("binaries/"))
        .cloned()
        .collect();
    cases.push((
        "missing binary",
        no_binary,
        vec!["HydraulicServo.so".into()],
    ));

    for (label, entries, needles) in &cases {
        let archive = dir.path().join(format!("{}.fmu", label.replace(' ', "-")));
        write_archive(&archive, entries);
        let needles: Vec<&str> = needles
            .iter()
            .map(String::as_str)
            .chain(["plant"])
            .collect();
        refused(dir.path(), &archive, &needles);
    }

    let huge = dir.path().join("huge.fmu");
    write_archive(&huge, &entries);
    declare_huge(&huge, "modelDescription.xml");
    refused(dir.path(), &huge, &["plant", "modelDescription.xml"]);

    assert!(
        !std::env::temp_dir().join(&escapee).exists(),
        "an entry escaped"
    );
    assert!(
        !dir.path().parent().unwrap().join(&escapee).exists(),
        "an entry escaped"
    );
}
