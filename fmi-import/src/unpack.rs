//! Safe extraction of an FMU archive (FMI 2.0.x §2.3: an FMU is a zip file).
//!
//! Every entry is checked before anything is written: its name must be a relative path that
//! stays inside the destination, it must be a file or directory (no symlinks), and its
//! declared size must respect the [`Limits`]. While extracting, the bytes actually produced by
//! decompression are counted and extraction stops at the limit, whatever the header says.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufReader, Read};
use std::path::{Component, Path, PathBuf};

use crate::error::io_error;
use crate::ImportError;

/// Size limits for [`unpack_with_limits`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most uncompressed bytes of one entry.
    pub max_entry_size: u64,
    /// Most uncompressed bytes of all entries together.
    pub max_total_size: u64,
    /// Most entries (files and directories) in the archive.
    pub max_entries: usize,
}

impl Default for Limits {
    /// 256 MiB per entry, 1 GiB in total, 100 000 entries.
    fn default() -> Self {
        Limits {
            max_entry_size: 256 << 20,
            max_total_size: 1 << 30,
            max_entries: 100_000,
        }
    }
}

/// Extracts the FMU `archive` into `dest` (created if missing) with the default [`Limits`].
///
/// Files already in `dest` with an entry's name are replaced (by rename, so a library still
/// loaded from an earlier unpack is not modified in place); an existing symlink or
/// non-directory in the way is an error. On error, `dest` may hold the entries extracted
/// before the failing one, never anything outside `dest`. Use a fresh `dest` per FMU: the
/// dynamic loader returns an already loaded library for the same path.
pub fn unpack(archive: &Path, dest: &Path) -> Result<(), ImportError> {
    unpack_with_limits(archive, dest, Limits::default())
}

/// [`unpack`] with explicit size limits.
pub fn unpack_with_limits(archive: &Path, dest: &Path, limits: Limits) -> Result<(), ImportError> {
    let zip_error = |source| ImportError::Zip {
        archive: archive.to_path_buf(),
        source,
    };
    let file = File::open(archive).map_err(io_error(|| {
        format!("cannot open FMU archive {}", archive.display())
    }))?;
    let mut zip = zip::ZipArchive::new(BufReader::new(file)).map_err(zip_error)?;
    if zip.len() > limits.max_entries {
        return Err(ImportError::TooManyEntries {
            archive: archive.to_path_buf(),
            count: zip.len(),
            limit: limits.max_entries,
        });
    }

    // Pass 1: validate every entry before writing anything.
    let mut plan = Vec::with_capacity(zip.len());
    let mut declared_total: u64 = 0;
    for index in 0..zip.len() {
        let entry = zip.by_index_raw(index).map_err(zip_error)?;
        let name = entry_name(entry.name_raw());
        let relative = safe_relative_path(&name)?;
        if entry.enclosed_name().is_none() {
            return Err(unsafe_entry(
                &name,
                "the zip library does not consider the path enclosed",
            ));
        }
        if entry.is_symlink() {
            return Err(unsafe_entry(&name, "symbolic links are not allowed"));
        }
        let is_dir = entry.is_dir();
        if relative.as_os_str().is_empty() {
            if is_dir {
                continue; // "./" and the like: the destination itself.
            }
            return Err(unsafe_entry(&name, "the path is empty"));
        }
        if !is_dir {
            let size = entry.size();
            if size > limits.max_entry_size {
                return Err(ImportError::EntryTooLarge {
                    entry: name,
                    size,
                    limit: limits.max_entry_size,
                    declared: true,
                });
            }
            declared_total = declared_total.saturating_add(size);
            if declared_total > limits.max_total_size {
                return Err(ImportError::ArchiveTooLarge {
                    entry: name,
                    limit: limits.max_total_size,
                    declared: true,
                });
            }
        }
        plan.push((index, name, relative, is_dir));
    }

    fs::create_dir_all(dest).map_err(io_error(|| {
        format!("cannot create destination {}", dest.display())
    }))?;

    // Pass 2: extract, counting the bytes really produced.
    let mut written_total: u64 = 0;
    for (index, name, relative, is_dir) in plan {
        if is_dir {
            create_dirs(dest, &relative, &name)?;
            continue;
        }
        if let Some(parent) = relative.parent() {
            create_dirs(dest, parent, &name)?;
        }
        let target = dest.join(&relative);
        refuse_symlink(&target, &name)?;
        // Write next to the target, then rename: a library that is still loaded from a
        // previous unpack keeps its (old) file instead of being overwritten in place.
        let file_name = relative
            .file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default();
        let partial =
            target.with_file_name(format!(".{file_name}.fmi-import-{}", std::process::id()));
        let mut out = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&partial)
            .map_err(io_error(|| {
                format!("cannot create {} (entry {name:?})", partial.display())
            }))?;

        let budget_total = limits.max_total_size.saturating_sub(written_total);
        let budget = limits.max_entry_size.min(budget_total);
        let copied = zip
            .by_index(index)
            .map_err(zip_error)
            .and_then(|mut entry| {
                copy_at_most(&mut entry, &mut out, budget).map_err(|source| ImportError::Io {
                    context: format!("cannot extract entry {name:?} of {}", archive.display()),
                    source,
                })
            });
        drop(out);
        let result = match copied {
            Err(error) => Err(error),
            Ok(n) if n > budget && budget == limits.max_entry_size => {
                Err(ImportError::EntryTooLarge {
                    entry: name.clone(),
                    size: limits.max_entry_size,
                    limit: limits.max_entry_size,
                    declared: false,
                })
            }
            Ok(n) if n > budget => Err(ImportError::ArchiveTooLarge {
                entry: name.clone(),
                limit: limits.max_total_size,
                declared: false,
            }),
            Ok(n) => {
                written_total += n;
                fs::rename(&partial, &target).map_err(io_error(|| {
                    format!(
                        "cannot move {} to {} (entry {name:?})",
                        partial.display(),
                        target.display()
                    )
                }))
            }
        };
        if let Err(error) = result {
            // Do not leave a partial file behind; the original error matters more.
            let _ = fs::remove_file(&partial);
            return Err(error);
        }
    }
    Ok(())
}

/// Copies until `src` ends or one byte more than `budget` has been copied (enough to detect
/// an overrun without trusting any header); returns the number of bytes copied.
fn copy_at_most(src: &mut impl Read, dst: &mut impl io::Write, budget: u64) -> io::Result<u64> {
    io::copy(&mut src.take(budget.saturating_add(1)), dst)
}

/// The entry name as text for paths and messages (lossy for non-UTF-8 names; the path checks
/// below then still see every `/`, `\` and `.`).
fn entry_name(raw: &[u8]) -> String {
    String::from_utf8_lossy(raw).into_owned()
}

fn unsafe_entry(name: &str, reason: &str) -> ImportError {
    ImportError::UnsafeEntry {
        entry: name.to_owned(),
        reason: reason.to_owned(),
    }
}

/// Checks an entry name and turns it into a relative path of normal components only (empty
/// for names such as `./`).
fn safe_relative_path(name: &str) -> Result<PathBuf, ImportError> {
    if name.contains('\0') {
        return Err(unsafe_entry(name, "the path contains a NUL byte"));
    }
    if name.starts_with('/') || name.starts_with('\\') {
        return Err(unsafe_entry(name, "the path is absolute"));
    }
    let bytes = name.as_bytes();
    if bytes.len() >= 2 && bytes[1] == b':' && bytes[0].is_ascii_alphabetic() {
        return Err(unsafe_entry(name, "the path starts with a drive letter"));
    }
    let mut relative = PathBuf::new();
    for part in name.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => return Err(unsafe_entry(name, "the path contains a `..` component")),
            _ => {
                // Belt and braces: a single part must be one normal component on this OS.
                let mut components = Path::new(part).components();
                match (components.next(), components.next()) {
                    (Some(Component::Normal(c)), None) => relative.push(c),
                    _ => return Err(unsafe_entry(name, "the path escapes the destination")),
                }
            }
        }
    }
    Ok(relative)
}

/// Creates `dest/relative` directory by directory, refusing to pass through anything that is
/// not a real directory (e.g. a symlink already present in `dest`).
fn create_dirs(dest: &Path, relative: &Path, name: &str) -> Result<(), ImportError> {
    let mut current = dest.to_path_buf();
    for component in relative.components() {
        current.push(component);
        match fs::symlink_metadata(&current) {
            Ok(meta) if meta.is_dir() => {}
            Ok(_) => {
                return Err(unsafe_entry(
                    name,
                    &format!("{} exists and is not a directory", current.display()),
                ))
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                fs::create_dir(&current).map_err(io_error(|| {
                    format!(
                        "cannot create directory {} (entry {name:?})",
                        current.display()
                    )
                }))?
            }
            Err(source) => {
                return Err(ImportError::Io {
                    context: format!("cannot inspect {} (entry {name:?})", current.display()),
                    source,
                })
            }
        }
    }
    Ok(())
}

/// Refuses to write through an existing symlink or over a directory at `target`.
fn refuse_symlink(target: &Path, name: &str) -> Result<(), ImportError> {
    match fs::symlink_metadata(target) {
        Ok(meta) if meta.file_type().is_symlink() => Err(unsafe_entry(
            name,
            &format!("{} exists and is a symbolic link", target.display()),
        )),
        Ok(meta) if meta.is_dir() => Err(unsafe_entry(
            name,
            &format!("{} exists and is a directory", target.display()),
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copying_stops_one_byte_past_the_budget() {
        let mut out = Vec::new();
        let n = copy_at_most(&mut io::repeat(7).take(1 << 30), &mut out, 100).ok();
        assert_eq!((n, out.len()), (Some(101), 101));
        let mut out = Vec::new();
        let n = copy_at_most(&mut &[1u8, 2, 3][..], &mut out, 3).ok();
        assert_eq!((n, out), (Some(3), vec![1, 2, 3]));
    }

    #[test]
    fn relative_paths() {
        assert_eq!(
            safe_relative_path("binaries/linux64/a.so").ok(),
            Some(PathBuf::from("binaries/linux64/a.so"))
        );
        assert_eq!(
            safe_relative_path("./a//b/").ok(),
            Some(PathBuf::from("a/b"))
        );
        assert_eq!(safe_relative_path("./").ok(), Some(PathBuf::new()));
        for (bad, why) in [
            ("../x", "`..`"),
            ("a/../../x", "`..`"),
            ("a/../b", "`..`"),
            ("a\\..\\b", "`..`"),
            ("/etc/passwd", "absolute"),
            ("\\x", "absolute"),
            ("C:/x", "drive"),
            ("a\0b", "NUL"),
        ] {
            let message = safe_relative_path(bad)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(message.contains(why), "{bad:?}: {message:?}");
            assert!(
                message.contains(&format!("{bad:?}")),
                "{bad:?}: {message:?}"
            );
        }
    }
}
