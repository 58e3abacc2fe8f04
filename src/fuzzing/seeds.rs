//! Starting `cargo fuzz run <target>` from the committed seeds.
//!
//! `cargo fuzz run T` with no corpus argument hands libFuzzer one directory, `fuzz/corpus/T`
//! (ignored by git: new inputs must stay out of the repository), while the committed seeds live
//! in `corpus/T`. Started from an empty directory, libFuzzer begins with 4-byte inputs, and every
//! case decodes to a trivial default for a long time. So each target calls [`sync`] from its
//! `init` block (libFuzzer's `LLVMFuzzerInitialize`, which runs before libFuzzer reads its corpus
//! directories): when the first corpus directory on the command line is the default
//! `fuzz/corpus/T`, the committed seeds are copied into it (missing or changed files only, each
//! written to a temporary name and renamed). The seeds stay tracked and are never written to;
//! libFuzzer's new inputs land in the ignored directory, so a run leaves `git status` clean.
//!
//! Nothing is copied when the first corpus directory is anything else (a directory the user
//! chose, `cargo fuzz cmin`'s temporary one, a crash file being reproduced), when the seed
//! directory does not exist (an OSS-Fuzz build, which ships the seeds as a zip), or with
//! `CAVOID_FUZZ_SEEDS=0`.

use std::path::{Path, PathBuf};

/// What [`sync`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SeedSync {
    /// Seeds copied into the default corpus directory: (copied now, already present).
    Synced {
        dir: PathBuf,
        copied: usize,
        present: usize,
    },
    /// Not the default corpus directory, or disabled, or no seeds on this machine.
    Skipped(&'static str),
}

/// The corpus directories on a libFuzzer command line: the positional arguments (not `-flag`
/// ones) that name directories, in order.
pub fn corpus_dirs<I: IntoIterator<Item = String>>(args: I) -> Vec<PathBuf> {
    args.into_iter()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .map(PathBuf::from)
        .filter(|p| p.is_dir())
        .collect()
}

/// Copy the files of `seeds` into `default_dir` if `first_corpus` is that directory (see the
/// module docs); the directory must exist (cargo fuzz creates it before running).
pub fn sync_into(first_corpus: Option<&Path>, default_dir: &Path, seeds: &Path) -> SeedSync {
    if std::env::var("CAVOID_FUZZ_SEEDS").is_ok_and(|v| v == "0") {
        return SeedSync::Skipped("CAVOID_FUZZ_SEEDS=0");
    }
    let Some(first) = first_corpus else {
        return SeedSync::Skipped("no corpus directory");
    };
    let same = match (first.canonicalize(), default_dir.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same {
        return SeedSync::Skipped("not the default corpus directory");
    }
    let Ok(entries) = std::fs::read_dir(seeds) else {
        return SeedSync::Skipped("no committed seeds here");
    };
    let (mut copied, mut present) = (0, 0);
    let mut names: Vec<_> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name())
        .filter(|n| !n.to_string_lossy().starts_with('.'))
        .collect();
    names.sort();
    for name in names {
        let Ok(bytes) = std::fs::read(seeds.join(&name)) else {
            continue;
        };
        let dest = first.join(&name);
        if std::fs::read(&dest).is_ok_and(|b| b == bytes) {
            present += 1;
            continue;
        }
        if super::corpus::write_atomic(&dest, &bytes).is_ok() {
            copied += 1;
        }
    }
    SeedSync::Synced {
        dir: first.to_path_buf(),
        copied,
        present,
    }
}

/// The fuzz targets' `init`: `fuzz_dir` is the fuzz crate's directory (`CARGO_MANIFEST_DIR`),
/// `corpus_name` the committed corpus the target starts from (`adversarial_init` for `planted`).
/// Prints one line to stderr when seeds were copied.
pub fn sync(fuzz_dir: &str, target: &str, corpus_name: &str) -> SeedSync {
    let fuzz_dir = Path::new(fuzz_dir);
    let dirs = corpus_dirs(std::env::args());
    let default_dir = fuzz_dir.join("corpus").join(target);
    let seeds = fuzz_dir.join("..").join("corpus").join(corpus_name);
    let r = sync_into(dirs.first().map(PathBuf::as_path), &default_dir, &seeds);
    if let SeedSync::Synced {
        copied, present, ..
    } = &r
    {
        eprintln!(
            "cavoid: {} committed seeds of corpus/{corpus_name} in fuzz/corpus/{target} ({copied} copied now)",
            copied + present
        );
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copies_into_the_default_dir_only() {
        let root = std::env::temp_dir().join(format!("cavoid-seeds-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let seeds = root.join("seeds");
        let default = root.join("fuzz/corpus/t");
        let other = root.join("mine");
        for d in [&seeds, &default, &other] {
            std::fs::create_dir_all(d).unwrap();
        }
        std::fs::write(seeds.join("seed-a"), [1u8; 64]).unwrap();
        std::fs::write(seeds.join("seed-b"), [2u8; 64]).unwrap();
        assert_eq!(
            sync_into(Some(&other), &default, &seeds),
            SeedSync::Skipped("not the default corpus directory")
        );
        assert!(std::fs::read_dir(&other).unwrap().next().is_none());
        let r = sync_into(Some(&default), &default, &seeds);
        assert_eq!(
            r,
            SeedSync::Synced {
                dir: default.clone(),
                copied: 2,
                present: 0
            }
        );
        assert_eq!(std::fs::read(default.join("seed-b")).unwrap(), [2u8; 64]);
        // A second run copies nothing; a changed seed is copied again.
        std::fs::write(seeds.join("seed-b"), [3u8; 64]).unwrap();
        let r = sync_into(Some(&default), &default, &seeds);
        assert_eq!(
            r,
            SeedSync::Synced {
                dir: default.clone(),
                copied: 1,
                present: 1
            }
        );
        // No temporary files left behind.
        let names: Vec<_> = std::fs::read_dir(&default)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn corpus_dirs_skip_flags_and_files() {
        let d = std::env::temp_dir();
        let args = vec![
            "bin".to_string(),
            "-max_total_time=1".into(),
            d.display().to_string(),
            "/nonexistent/crash-1".into(),
        ];
        assert_eq!(corpus_dirs(args), vec![d]);
    }
}
