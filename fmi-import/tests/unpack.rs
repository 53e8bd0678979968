//! `unpack`: accepted and refused archives, and that nothing lands outside `dest`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::fs;
use std::path::Path;

use common::{patch_uncompressed_size, write_zip, Entry, TempDir};
use fmi_import::{unpack, unpack_with_limits, ImportError, Limits};

/// Every file below `dir`, relative, sorted.
fn files_below(dir: &Path) -> Vec<String> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<String>) {
        if let Ok(entries) = fs::read_dir(dir) {
            for e in entries.flatten() {
                let p = e.path();
                out.push(p.strip_prefix(base).unwrap().to_string_lossy().into_owned());
                if e.file_type().unwrap().is_dir() {
                    walk(base, &p, out);
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

#[test]
fn extracts_a_normal_archive() {
    let tmp = TempDir::new("unpack-normal");
    let archive = tmp.path().join("a.fmu");
    let binary: Vec<u8> = (0..100_000u32).map(|i| (i * 7 % 251) as u8).collect();
    write_zip(
        &archive,
        &[
            Entry::File("modelDescription.xml", b"<fmiModelDescription/>"),
            Entry::Dir("resources/"),
            Entry::File("binaries/linux64/m.so", &binary),
            Entry::Stored("documentation/index.html", b"<html/>"),
            Entry::Dir("./"),
        ],
    );
    let dest = tmp.path().join("out");
    unpack(&archive, &dest).unwrap();
    assert_eq!(
        fs::read(dest.join("modelDescription.xml")).unwrap(),
        b"<fmiModelDescription/>"
    );
    assert_eq!(
        fs::read(dest.join("binaries/linux64/m.so")).unwrap(),
        binary
    );
    assert_eq!(
        fs::read(dest.join("documentation/index.html")).unwrap(),
        b"<html/>"
    );
    assert!(dest.join("resources").is_dir());
    assert_eq!(
        files_below(&dest),
        [
            "binaries",
            "binaries/linux64",
            "binaries/linux64/m.so",
            "documentation",
            "documentation/index.html",
            "modelDescription.xml",
            "resources"
        ]
    );
}

/// Unpacks an archive that must be refused; checks the message and that nothing was written,
/// neither in `dest` nor next to it.
fn refused(label: &str, entries: &[Entry<'_>], expected: &[&str]) -> ImportError {
    let tmp = TempDir::new(label);
    let archive = tmp.path().join("bad.fmu");
    write_zip(&archive, entries);
    let dest = tmp.path().join("sub/out");
    let error = unpack(&archive, &dest).unwrap_err();
    let message = error.to_string();
    for part in expected {
        assert!(message.contains(part), "{message:?} lacks {part:?}");
    }
    // Validation happens before anything is written.
    assert!(!dest.exists(), "{:?}", files_below(&dest));
    assert_eq!(files_below(tmp.path()), ["bad.fmu"]);
    error
}

#[test]
fn refuses_parent_dir_entries() {
    // The harmless first entry must not be extracted either: all entries are checked first.
    let e = refused(
        "unpack-dotdot",
        &[
            Entry::File("modelDescription.xml", b"x"),
            Entry::File("../evil", b"pwned"),
        ],
        &["\"../evil\"", "`..`"],
    );
    assert!(matches!(e, ImportError::UnsafeEntry { ref entry, .. } if entry == "../evil"));
    refused(
        "unpack-dotdot-inner",
        &[Entry::File("resources/../../../evil", b"pwned")],
        &["resources/../../../evil", "`..`"],
    );
    // Even `a/../b`, which stays inside, is refused: FMUs have no reason to use `..`.
    refused(
        "unpack-dotdot-inside",
        &[Entry::File("a/../b", b"x")],
        &["a/../b", "`..`"],
    );
    refused(
        "unpack-backslash",
        &[Entry::File("..\\evil", b"x")],
        &["`..`"],
    );
}

#[test]
fn refuses_absolute_entries() {
    let tmp = TempDir::new("unpack-absolute-target");
    let target = tmp.path().join("absolute_evil");
    let name = target.to_string_lossy().into_owned();
    refused(
        "unpack-absolute",
        &[Entry::File(&name, b"pwned")],
        &[&name, "absolute"],
    );
    assert!(!target.exists());
    refused(
        "unpack-drive",
        &[Entry::File("C:/evil", b"x")],
        &["C:/evil", "drive letter"],
    );
}

#[test]
fn refuses_symlink_entries() {
    let e = refused(
        "unpack-symlink",
        &[Entry::Symlink("resources/link", "/etc/passwd")],
        &["\"resources/link\"", "symbolic link"],
    );
    assert!(matches!(e, ImportError::UnsafeEntry { .. }));
}

#[test]
fn refuses_an_entry_declaring_a_huge_size() {
    let tmp = TempDir::new("unpack-huge");
    let archive = tmp.path().join("huge.fmu");
    write_zip(
        &archive,
        &[
            Entry::File("a.txt", b"small"),
            Entry::Stored("big.bin", b"0123456789"),
        ],
    );
    let mut bytes = fs::read(&archive).unwrap();
    assert_eq!(
        patch_uncompressed_size(&mut bytes, "big.bin", 0xF000_0000),
        2
    );
    fs::write(&archive, &bytes).unwrap();
    let dest = tmp.path().join("out");
    let error = unpack(&archive, &dest).unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(
            error,
            ImportError::EntryTooLarge {
                declared: true,
                size: 0xF000_0000,
                ..
            }
        ),
        "{message}"
    );
    assert!(
        message.contains("\"big.bin\"") && message.contains("declares 4026531840 bytes"),
        "{message}"
    );
    assert!(!dest.exists());
}

#[test]
fn refuses_archives_whose_declared_total_is_too_large() {
    let tmp = TempDir::new("unpack-total");
    let archive = tmp.path().join("total.fmu");
    let chunk = vec![b'a'; 40_000];
    write_zip(
        &archive,
        &[
            Entry::File("a", &chunk),
            Entry::File("b", &chunk),
            Entry::File("c", &chunk),
        ],
    );
    let dest = tmp.path().join("out");
    let limits = Limits {
        max_entry_size: 50_000,
        max_total_size: 100_000,
        ..Limits::default()
    };
    let error = unpack_with_limits(&archive, &dest, limits).unwrap_err();
    assert!(
        matches!(error, ImportError::ArchiveTooLarge { declared: true, ref entry, .. } if entry == "c"),
        "{error}"
    );
    // The same archive passes with the default limits.
    unpack(&archive, &dest).unwrap();
    assert_eq!(fs::read(dest.join("c")).unwrap(), chunk);
}

#[test]
fn stops_reading_at_the_limit_whatever_the_header_says() {
    // The header claims 10 bytes but the stored data is 200 kB.
    let tmp = TempDir::new("unpack-lying");
    let archive = tmp.path().join("lying.fmu");
    let data = vec![b'z'; 200_000];
    write_zip(
        &archive,
        &[
            Entry::Stored("ok.txt", b"fine"),
            Entry::Stored("liar.bin", &data),
        ],
    );
    let mut bytes = fs::read(&archive).unwrap();
    assert_eq!(patch_uncompressed_size(&mut bytes, "liar.bin", 10), 2);
    fs::write(&archive, &bytes).unwrap();
    let dest = tmp.path().join("out");
    let limits = Limits {
        max_entry_size: 64 * 1024,
        max_total_size: 1 << 20,
        ..Limits::default()
    };
    let error = unpack_with_limits(&archive, &dest, limits).unwrap_err();
    let message = error.to_string();
    assert!(message.contains("\"liar.bin\""), "{message}");
    assert_eq!(files_below(&dest), ["ok.txt"], "no partial file is left");
    // Whoever notices first (the zip reader checks against the header, our byte count against
    // the limit), the partial file is removed; the entry before it was extracted.
    assert!(!dest.join("liar.bin").exists());
    assert_eq!(fs::read(dest.join("ok.txt")).unwrap(), b"fine");
}

#[test]
fn refuses_to_write_through_a_symlink_already_in_dest() {
    let tmp = TempDir::new("unpack-preexisting-link");
    let outside = tmp.path().join("outside");
    fs::create_dir(&outside).unwrap();
    let dest = tmp.path().join("out");
    fs::create_dir(&dest).unwrap();
    std::os::unix::fs::symlink(&outside, dest.join("resources")).unwrap();
    std::os::unix::fs::symlink(outside.join("f"), dest.join("modelDescription.xml")).unwrap();
    let archive = tmp.path().join("a.fmu");
    write_zip(&archive, &[Entry::File("resources/data.txt", b"x")]);
    let message = unpack(&archive, &dest).unwrap_err().to_string();
    assert!(
        message.contains("resources/data.txt") && message.contains("not a directory"),
        "{message}"
    );
    write_zip(&archive, &[Entry::File("modelDescription.xml", b"x")]);
    let message = unpack(&archive, &dest).unwrap_err().to_string();
    assert!(message.contains("symbolic link"), "{message}");
    assert!(files_below(&outside).is_empty());
}

#[test]
fn reports_unreadable_archives_by_path() {
    let tmp = TempDir::new("unpack-garbage");
    let archive = tmp.path().join("garbage.fmu");
    fs::write(&archive, b"this is not a zip file").unwrap();
    let error = unpack(&archive, &tmp.path().join("out")).unwrap_err();
    assert!(matches!(error, ImportError::Zip { .. }));
    assert!(error.to_string().contains("garbage.fmu"), "{error}");
    let missing = tmp.path().join("missing.fmu");
    let error = unpack(&missing, &tmp.path().join("out")).unwrap_err();
    assert!(matches!(error, ImportError::Io { .. }));
    assert!(error.to_string().contains("missing.fmu"), "{error}");
}

#[test]
fn refuses_too_many_entries() {
    let tmp = TempDir::new("unpack-many");
    let archive = tmp.path().join("many.fmu");
    let names: Vec<String> = (0..20).map(|i| format!("f{i}")).collect();
    let entries: Vec<Entry<'_>> = names.iter().map(|n| Entry::Stored(n, b"")).collect();
    write_zip(&archive, &entries);
    let dest = tmp.path().join("out");
    let limits = Limits {
        max_entries: 19,
        ..Limits::default()
    };
    let error = unpack_with_limits(&archive, &dest, limits).unwrap_err();
    assert!(
        error.to_string().contains("20 entries, the limit is 19"),
        "{error}"
    );
    assert!(!dest.exists());
}

#[test]
fn replaces_existing_files_by_rename() {
    let tmp = TempDir::new("unpack-replace");
    let archive = tmp.path().join("a.fmu");
    let dest = tmp.path().join("out");
    write_zip(
        &archive,
        &[Entry::File("binaries/linux64/m.so", b"version 1")],
    );
    unpack(&archive, &dest).unwrap();
    let library = dest.join("binaries/linux64/m.so");
    // Stands in for a mapping of the loaded library: an open handle keeps the old inode.
    let mut old = fs::File::open(&library).unwrap();
    write_zip(
        &archive,
        &[Entry::File("binaries/linux64/m.so", b"version 2, longer")],
    );
    unpack(&archive, &dest).unwrap();
    assert_eq!(fs::read(&library).unwrap(), b"version 2, longer");
    let mut seen = String::new();
    std::io::Read::read_to_string(&mut old, &mut seen).unwrap();
    assert_eq!(seen, "version 1", "the old file was not modified in place");
    assert_eq!(files_below(&dest.join("binaries/linux64")), ["m.so"]);
}
