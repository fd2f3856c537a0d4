use super::*;

fn write_text(path: &Path, text: &str) -> Result<(), CameraError> {
    write_output_file(
        path,
        Replace::Ours,
        |h| h.starts_with(b"ours"),
        |tmp| fs::write(tmp, text).map_err(io_err(tmp)),
    )
}

fn leftovers(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("list")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".vts-"))
        .collect();
    names.sort();
    names
}

#[test]
fn a_folder_vts_did_not_write_is_refused_and_kept() {
    let t = tempfile::tempdir().expect("tmp");
    let target = t.path().join("photos");
    fs::create_dir(&target).expect("mkdir");
    fs::write(target.join("holiday.jpg"), b"precious").expect("write");
    let err = StagedDir::create(&target, Replace::Ours).expect_err("refused");
    assert!(matches!(err, CameraError::OutputExists { .. }), "{err}");
    assert!(err.to_string().contains("--force"), "{err}");
    assert_eq!(
        fs::read(target.join("holiday.jpg")).expect("kept"),
        b"precious"
    );
    assert!(leftovers(t.path()).is_empty(), "{:?}", leftovers(t.path()));
    // --force replaces it, and only then.
    let dir = StagedDir::create(&target, Replace::Any).expect("forced");
    fs::write(dir.path().join("new.txt"), b"new").expect("write");
    assert!(
        target.join("holiday.jpg").exists(),
        "replaced before the commit"
    );
    dir.commit().expect("commit");
    assert!(!target.join("holiday.jpg").exists());
    assert!(target.join("new.txt").exists() && is_ours(&target));
}

#[test]
fn a_previous_output_and_an_empty_folder_are_replaced() {
    let t = tempfile::tempdir().expect("tmp");
    let target = t.path().join("out");
    for text in ["first", "second"] {
        let dir = StagedDir::create(&target, Replace::Ours).expect("create");
        fs::write(dir.path().join("a.txt"), text).expect("write");
        dir.commit().expect("commit");
        assert_eq!(
            fs::read_to_string(target.join("a.txt")).expect("read"),
            text
        );
    }
    let empty = t.path().join("empty");
    fs::create_dir(&empty).expect("mkdir");
    StagedDir::create(&empty, Replace::Ours)
        .expect("empty folder")
        .commit()
        .expect("commit");
    assert!(leftovers(t.path()).is_empty(), "{:?}", leftovers(t.path()));
}

#[test]
fn a_file_where_a_folder_goes_is_an_error_even_forced() {
    let t = tempfile::tempdir().expect("tmp");
    let target = t.path().join("notes.txt");
    fs::write(&target, b"mine").expect("write");
    for replace in [Replace::Ours, Replace::Any] {
        let err = StagedDir::create(&target, replace).expect_err("a file");
        assert!(err.to_string().contains("is a file"), "{err}");
    }
    assert_eq!(fs::read(&target).expect("kept"), b"mine");
    let err = write_text(t.path(), "x").expect_err("a folder");
    assert!(
        err.to_string().contains("expected a path ending in a name")
            || err.to_string().contains("folder"),
        "{err}"
    );
}

#[test]
fn a_dropped_output_leaves_nothing() {
    let t = tempfile::tempdir().expect("tmp");
    let target = t.path().join("out");
    let dir = StagedDir::create(&target, Replace::Ours).expect("create");
    fs::write(dir.path().join("a.txt"), b"half").expect("write");
    drop(dir);
    assert!(!target.exists());
    assert!(leftovers(t.path()).is_empty(), "{:?}", leftovers(t.path()));
    let err = write_output_file(
        &t.path().join("f.txt"),
        Replace::Ours,
        |_| false,
        |tmp| {
            fs::write(tmp, b"half").map_err(io_err(tmp))?;
            Err(CameraError::Invalid {
                what: "test",
                message: "fails midway".into(),
            })
        },
    );
    assert!(err.is_err());
    assert!(fs::read_dir(t.path()).expect("list").next().is_none());
}

#[test]
fn a_second_writer_of_the_same_output_gets_busy() {
    let t = tempfile::tempdir().expect("tmp");
    let target = t.path().join("out");
    let first = StagedDir::create(&target, Replace::Ours).expect("first");
    let err = StagedDir::create(&target, Replace::Ours).expect_err("second");
    assert!(matches!(err, CameraError::Busy { .. }), "{err}");
    assert!(err.to_string().contains("another vts process"), "{err}");
    let file = t.path().join("tracks.jsonl");
    let err = write_output_file(
        &file,
        Replace::Ours,
        |_| true,
        |_tmp| {
            write_text(&file, "ours: inner").map_err(|e| {
                assert!(matches!(e, CameraError::Busy { .. }), "{e}");
                e
            })
        },
    )
    .expect_err("inner writer is busy");
    assert!(matches!(err, CameraError::Busy { .. }));
    first.commit().expect("commit");
    StagedDir::create(&target, Replace::Ours).expect("free again");
}

#[test]
fn leftovers_of_a_killed_run_are_cleaned_and_nothing_else() {
    let t = tempfile::tempdir().expect("tmp");
    let target = t.path().join("out");
    // What a killed run leaves: its staging folder (marked), a temporary file.
    let staging = t.path().join(".out.vts-staging-99999-0");
    fs::create_dir(&staging).expect("mkdir");
    fs::write(staging.join(MARKER), b"{}").expect("marker");
    let tmp = t.path().join(".out.vts-tmp-99999-3.json");
    fs::write(&tmp, b"half").expect("tmp");
    // Look-alikes that are not ours stay.
    let unmarked = t.path().join(".out.vts-staging-1-0");
    fs::create_dir(&unmarked).expect("mkdir");
    fs::write(unmarked.join("data"), b"keep").expect("write");
    let other = t.path().join(".other.vts-tmp-1-0");
    fs::write(&other, b"keep").expect("write");
    StagedDir::create(&target, Replace::Ours)
        .expect("create")
        .commit()
        .expect("commit");
    assert!(!staging.exists() && !tmp.exists());
    assert!(unmarked.join("data").exists() && other.exists());
}

#[test]
fn files_replace_only_their_own_kind() {
    let t = tempfile::tempdir().expect("tmp");
    let path = t.path().join("tracks.jsonl");
    write_text(&path, "ours 1").expect("new");
    write_text(&path, "ours 2").expect("ours");
    assert_eq!(fs::read_to_string(&path).expect("read"), "ours 2");
    fs::write(&path, b"").expect("empty");
    write_text(&path, "ours 3").expect("empty file");
    fs::write(&path, b"thesis draft").expect("user's");
    let err = write_text(&path, "ours 4").expect_err("not ours");
    assert!(err.to_string().contains("--force"), "{err}");
    assert_eq!(fs::read(&path).expect("kept"), b"thesis draft");
    write_output_file(
        &path,
        Replace::Any,
        |_| false,
        |tmp| fs::write(tmp, "forced").map_err(io_err(tmp)),
    )
    .expect("forced");
    assert_eq!(fs::read_to_string(&path).expect("read"), "forced");
    assert_eq!(leftovers(t.path()), Vec::<String>::new());
}

#[test]
fn concurrent_writers_never_mix_their_files() {
    let t = tempfile::tempdir().expect("tmp");
    let path = t.path().join("tracks.jsonl");
    let results: Vec<Result<(), CameraError>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|k| {
                let path = &path;
                s.spawn(move || {
                    write_output_file(
                        path,
                        Replace::Ours,
                        |h| h.starts_with(b"ours"),
                        |tmp| {
                            let lines: String =
                                (0..200).map(|i| format!("ours {k} {i}\n")).collect();
                            fs::write(tmp, lines).map_err(io_err(tmp))
                        },
                    )
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("join"))
            .collect()
    });
    assert!(results.iter().any(Result::is_ok));
    for r in &results {
        if let Err(e) = r {
            assert!(matches!(e, CameraError::Busy { .. }), "{e}");
        }
    }
    let text = fs::read_to_string(&path).expect("read");
    let writer = text.split(' ').nth(1).expect("writer").to_string();
    assert_eq!(text.lines().count(), 200);
    assert!(text
        .lines()
        .all(|l| l.split(' ').nth(1) == Some(writer.as_str())));
}

#[cfg(unix)]
#[test]
fn a_link_is_never_replaced_nor_written_through() {
    let t = tempfile::tempdir().expect("tmp");
    let real = t.path().join("real");
    fs::create_dir(&real).expect("mkdir");
    fs::write(real.join(MARKER), b"{}").expect("marker");
    fs::write(real.join("keep"), b"keep").expect("write");
    let link = t.path().join("link");
    std::os::unix::fs::symlink(&real, &link).expect("link");
    for replace in [Replace::Ours, Replace::Any] {
        let err = StagedDir::create(&link, replace).expect_err("a link");
        assert!(err.to_string().contains("symbolic link"), "{err}");
    }
    let file_link = t.path().join("f.jsonl");
    std::os::unix::fs::symlink(real.join("keep"), &file_link).expect("link");
    let err = write_text(&file_link, "ours").expect_err("a link");
    assert!(err.to_string().contains("symbolic link"), "{err}");
    assert_eq!(fs::read(real.join("keep")).expect("kept"), b"keep");
}
