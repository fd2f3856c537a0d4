//! The release binary pointed at real folders and hostile inputs: nothing it did not write
//! is deleted or overwritten, outputs are whole or absent, no input hangs it, and bad
//! values are errors that name the key, the value and what was expected.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use vts::scenario::{Scenario, DEFAULT_SCENARIO};

fn vts() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vts"));
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    c
}

/// Waits for `child` at most `limit`; a command still running then has hung.
fn finish(mut child: Child, limit: Duration, what: &str) -> Output {
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("{what}: still running after {limit:?} (hung)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn run(args: &[&str], dir: &Path, what: &str) -> Output {
    let child = vts()
        .args(args)
        .current_dir(dir)
        .spawn()
        .expect("spawn vts");
    finish(child, Duration::from_secs(120), what)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The default scenario cut to `seconds`.
fn short_scenario(dir: &Path, seconds: f32) -> PathBuf {
    let path = dir.join(format!("short-{seconds}.toml"));
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, seconds, "default").expect("cut");
    std::fs::write(&path, text).expect("scenario");
    path
}

/// Names in `dir` that a vts writer puts beside its outputs while it works.
fn work_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("list")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".vts-"))
        .collect()
}

fn user_folder(dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::create_dir_all(&p).expect("mkdir");
    std::fs::write(p.join("thesis.tex"), "three years of work").expect("write");
    p
}

#[test]
fn no_folder_command_empties_a_folder_it_did_not_write() {
    let t = tempfile::tempdir().expect("tmp");
    let sc = short_scenario(t.path(), 0.3);
    let sc = sc.to_str().expect("utf-8");
    let sim = format!("sim:{sc}");
    let commands: [(&str, Vec<&str>); 4] = [
        ("generate", vec!["generate", sc, "--quiet", "--out"]),
        ("run", vec!["run", sc, "--quiet", "--out"]),
        ("interact", vec!["interact", "--quiet", "--out"]),
        (
            "record",
            vec![
                "record", "--source", &sim, "--timing", "fast", "--quiet", "--out",
            ],
        ),
    ];
    for (name, args) in &commands {
        let folder = user_folder(t.path(), &format!("mine-{name}"));
        let mut a = args.clone();
        let f = folder.to_str().expect("utf-8");
        a.push(f);
        let o = run(&a, t.path(), name);
        assert!(!o.status.success(), "{name} replaced a user's folder");
        let e = stderr(&o);
        assert!(
            e.contains("vts did not write") && e.contains("--force"),
            "{name}: {e}"
        );
        assert_eq!(
            std::fs::read_to_string(folder.join("thesis.tex")).expect("kept"),
            "three years of work",
            "{name}"
        );
        // An existing file as --out: an error, and the file is untouched.
        let file = t.path().join(format!("notes-{name}.txt"));
        std::fs::write(&file, "notes").expect("write");
        let mut a = args.clone();
        a.push(file.to_str().expect("utf-8"));
        let o = run(&a, t.path(), name);
        assert!(!o.status.success(), "{name} wrote over a file");
        assert!(stderr(&o).contains("is a file"), "{name}: {}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&file).expect("kept"), "notes");
        assert!(
            work_files(t.path()).is_empty(),
            "{name}: {:?}",
            work_files(t.path())
        );
    }
    // --force replaces a folder that is not vts's; vts's own output is replaced without it.
    let folder = user_folder(t.path(), "forced");
    let f = folder.to_str().expect("utf-8");
    let o = run(
        &["generate", sc, "--quiet", "--force", "--out", f],
        t.path(),
        "forced",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!folder.join("thesis.tex").exists() && folder.join("vts-recording.json").is_file());
    let o = run(&["generate", sc, "--quiet", "--out", f], t.path(), "again");
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn file_outputs_replace_only_their_own_kind() {
    let t = tempfile::tempdir().expect("tmp");
    let sc = short_scenario(t.path(), 0.3);
    let o = run(
        &[
            "generate",
            sc.to_str().expect("utf-8"),
            "--quiet",
            "--out",
            "rec",
        ],
        t.path(),
        "generate",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for (args, name) in [
        (vec!["track", "rec", "--quiet", "--out"], "tracks.jsonl"),
        (vec!["cloud", "rec", "--out"], "cloud.ply"),
    ] {
        let path = t.path().join(name);
        std::fs::write(&path, "my own notes").expect("write");
        let mut a = args.clone();
        a.push(name);
        let o = run(&a, t.path(), name);
        assert!(!o.status.success(), "{name} overwrote a user's file");
        assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(&path).expect("kept"),
            "my own notes"
        );
        std::fs::remove_file(&path).expect("rm");
        let o = run(&a, t.path(), name);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let o = run(&a, t.path(), name);
        assert!(
            o.status.success(),
            "{name} over its own output: {}",
            stderr(&o)
        );
    }
    let o = run(
        &[
            "score",
            "rec",
            "--tracks",
            "tracks.jsonl",
            "--out",
            "metrics.json",
        ],
        t.path(),
        "score",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(
        &[
            "score",
            "rec",
            "--tracks",
            "tracks.jsonl",
            "--out",
            "metrics.json",
        ],
        t.path(),
        "score again",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        work_files(t.path()).is_empty(),
        "{:?}",
        work_files(t.path())
    );
}

/// Starts `vts generate` of a long scenario into `out` and waits until its staging folder
/// exists.
fn start_long_generate(dir: &Path, out: &str) -> Child {
    let sc = short_scenario(dir, 60.0);
    let child = vts()
        .args([
            "generate",
            sc.to_str().expect("utf-8"),
            "--quiet",
            "--out",
            out,
        ])
        .current_dir(dir)
        .spawn()
        .expect("spawn");
    let start = Instant::now();
    while !work_files(dir).iter().any(|n| n.contains("vts-staging")) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no staging folder appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(ok.success());
}

#[cfg(unix)]
#[test]
fn ctrl_c_leaves_nothing_and_fails() {
    let t = tempfile::tempdir().expect("tmp");
    let child = start_long_generate(t.path(), "out");
    signal(&child, "-INT");
    let o = finish(child, Duration::from_secs(30), "generate after Ctrl-C");
    assert!(!o.status.success(), "an interrupted generate exited 0");
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    assert!(!t.path().join("out").exists());
    assert!(
        work_files(t.path()).is_empty(),
        "{:?}",
        work_files(t.path())
    );
}

#[cfg(unix)]
#[test]
fn a_second_writer_is_refused_and_a_killed_run_is_cleaned_up() {
    let t = tempfile::tempdir().expect("tmp");
    let first = start_long_generate(t.path(), "out");
    let sc = short_scenario(t.path(), 0.3);
    let sc = sc.to_str().expect("utf-8");
    let o = run(
        &["generate", sc, "--quiet", "--out", "out"],
        t.path(),
        "second",
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("another vts process"), "{}", stderr(&o));
    // Killed outright: its staging folder stays until the next run to the same place.
    signal(&first, "-KILL");
    finish(first, Duration::from_secs(30), "killed generate");
    assert!(work_files(t.path())
        .iter()
        .any(|n| n.contains("vts-staging")));
    let o = run(
        &["generate", sc, "--quiet", "--out", "out"],
        t.path(),
        "after the kill",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        work_files(t.path()).is_empty(),
        "{:?}",
        work_files(t.path())
    );
}

fn scenario_error(text: &str) -> String {
    Scenario::parse(text, "test.toml")
        .expect_err("refused")
        .to_string()
}

#[test]
fn non_finite_or_impossible_scenario_values_are_errors_that_name_them() {
    let with_person = |person: &str| {
        DEFAULT_SCENARIO.replacen(
            "[[people]]\nposition_m = [0.0, 1.45]",
            &format!("[[people]]\n{person}"),
            1,
        )
    };
    assert_ne!(
        with_person("x = 1"),
        DEFAULT_SCENARIO,
        "the default's person moved"
    );
    for (text, expect) in [
        (
            with_person("position_m = [0.0, 1.45]\nyaw_deg = nan"),
            "yaw_deg = NaN",
        ),
        (
            with_person("position_m = [0.0, inf]"),
            "position_m[1] = inf",
        ),
        (
            with_person("position_m = [0.0, 1.45]\nyaw_deg = 1e999"),
            "overflowed",
        ),
        (with_person("position_m = [9.0, 1.45]"), "outside the room"),
        (with_person("position_m = [0.0, 9.0]"), "outside the room"),
        (
            with_person("position_m = [0.0, 1.45]\nyaw_deg = 1e9"),
            "-360 to 360",
        ),
        (
            DEFAULT_SCENARIO.replace("duration_s = 5.0", "duration_s = 1.0"),
            "at or after the scenario's end",
        ),
        (
            format!("{DEFAULT_SCENARIO}\n[tracker.touch.screen]\ncentre_mm = [nan, 0.0]\n"),
            "expected a finite number",
        ),
    ] {
        let e = scenario_error(&text);
        assert!(e.contains(expect), "expected {expect:?} in: {e}");
        assert!(e.starts_with("test.toml:"), "{e}");
    }
    // A target 0.7 m to the right of the right shoulder (default body, camera 1.3 m up):
    // in reach facing the camera, 1.15 m away turned round (the check ran only at yaw 0).
    let reach = |yaw: f32| {
        format!(
            "name = \"reach\"\nduration_s = 2.0\n[sensor]\nprofile = \"zcam\"\n[touch]\n\
             hover_m = 1.05\ntouch_m = 0.95\n[[people]]\nposition_m = [0.0, 1.45]\n\
             yaw_deg = {yaw}\n[[people.gestures]]\nkind = \"hold\"\nhand = \"right\"\n\
             at = [-0.93, -0.13, 1.45]\nstart_s = 0.5\nduration_s = 0.5\n"
        )
    };
    Scenario::parse(&reach(0.0), "facing").expect("in reach facing the camera");
    // A walker is checked where the walk has taken them when the gesture starts: 0.75 m on
    // and turned sideways, from a target at arm's length where they set off.
    let walker = reach(0.0).replace(
        "yaw_deg = 0\n",
        "yaw_deg = 0\n[people.walk]\nto_m = [1.5, 1.45]\nspeed_mps = 1.5\n",
    );
    assert!(walker.contains("[people.walk]"), "{walker}");
    let e = scenario_error(&walker);
    assert!(e.contains("reach"), "{e}\n{walker}");
    let e = scenario_error(&reach(180.0));
    assert!(e.contains("reach"), "{e}");
}

#[test]
fn the_documented_props_parse() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/README.md"))
            .expect("scenarios/README.md");
    let blocks: Vec<&str> = doc
        .split("```toml\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .collect();
    let props: Vec<&&str> = blocks.iter().filter(|b| b.contains("[[props]]")).collect();
    assert!(
        !props.is_empty(),
        "no [[props]] example in scenarios/README.md"
    );
    for block in blocks {
        let text = format!("{DEFAULT_SCENARIO}\n{block}");
        Scenario::parse(&text, "README example").unwrap_or_else(|e| panic!("{e}\n{block}"));
    }
    let text = format!(
        "{DEFAULT_SCENARIO}\n[[props]]\nshape = \"ball\"\nradius_m = 0.1\nposition_m = [0.0, 0.0, 2.0]\ncolour = 3\n"
    );
    assert!(
        scenario_error(&text).contains("colour"),
        "{}",
        scenario_error(&text)
    );
    let text = format!(
        "{DEFAULT_SCENARIO}\n[[props]]\nshape = \"box\"\nradius_m = 0.1\nposition_m = [0.0, 0.0, 2.0]\n"
    );
    assert!(
        scenario_error(&text).contains("half_extents_m"),
        "{}",
        scenario_error(&text)
    );
}

#[test]
fn tracker_settings_that_would_make_nan_are_errors_at_their_key() {
    let base = vts_tracker::TrackerConfig::default();
    for (text, key) in [
        ("[filter]\nkind = \"imm\"\ncalm_sigma = -1.0\n", "calm_sigma"),
        ("[filter]\nkind = \"kalman\"\nprocess = { type = \"diagonal\", q_pos = -1.0, q_vel = 1.0 }\n", "q_pos"),
        ("[touch.screen]\ncentre_mm = [nan, 0.0]\n", "centre_mm"),
        ("[touch]\nhover = { normal = [0.0, 0.0, nan], offset_mm = 1050.0 }\n", "normal"),
        ("[touch]\nhover = { normal = [0.0, 0.0, 2.0], offset_mm = 1050.0 }\n", "touch.hover"),
        ("[key]\nroi = { x = 0, y = 0, width = 0, height = 10 }\n", "key.roi"),
    ] {
        let e = vts::settings::apply_settings(&base, text, "settings.toml")
            .expect_err(text)
            .to_string();
        assert!(e.contains(key) && e.contains("settings.toml:"), "{key}: {e}");
        assert!(!e.contains("far_mm"), "blamed the key window: {e}");
    }
}

/// A recording made once, then broken in one way per case.
fn recording(dir: &Path) -> PathBuf {
    let rec = dir.join("rec");
    if !rec.exists() {
        let sc = short_scenario(dir, 0.3);
        let o = run(
            &[
                "generate",
                sc.to_str().expect("utf-8"),
                "--quiet",
                "--out",
                "rec",
            ],
            dir,
            "generate",
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    rec
}

fn with_sidecar(rec: &Path, edit: &dyn Fn(&mut serde_json::Value)) -> PathBuf {
    let broken = rec.with_file_name(format!("broken-{}", rand_suffix()));
    copy_dir(rec, &broken);
    let path = broken.join("vts-recording.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    edit(&mut v);
    std::fs::write(&path, v.to_string()).expect("write");
    broken
}

fn rand_suffix() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("list").flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).expect("copy");
        }
    }
}

#[test]
fn recordings_are_checked_when_opened_and_never_hang_the_tracker() {
    let t = tempfile::tempdir().expect("tmp");
    let rec = recording(t.path());
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|v| v["width"] = 100_000.into()), "width = 100000"),
        (
            Box::new(|v| v["intrinsics"]["fx"] = (-5.0).into()),
            "intrinsics.fx = -5",
        ),
        (
            Box::new(|v| v["intrinsics"]["cx"] = 5000.0.into()),
            "intrinsics.cx = 5000",
        ),
        (Box::new(|v| v["fps"] = 0.0.into()), "fps = 0"),
        (Box::new(|v| v["frame_count"] = 3.into()), "frame_count = 3"),
    ];
    for (edit, expect) in cases {
        let broken = with_sidecar(&rec, &*edit);
        let o = run(
            &[
                "track",
                broken.to_str().expect("utf-8"),
                "--quiet",
                "--out",
                "t.jsonl",
            ],
            t.path(),
            expect,
        );
        assert!(!o.status.success(), "{expect}: accepted");
        let e = stderr(&o);
        assert!(
            e.contains(expect) && e.contains("vts-recording.json"),
            "{expect}: {e}"
        );
    }
    // The index: times that go back, and paths that leave the folder.
    let index = std::fs::read_to_string(rec.join("depth.txt")).expect("index");
    let lines: Vec<&str> = index.lines().filter(|l| !l.starts_with('#')).collect();
    for (text, expect) in [
        (
            format!("{}\n{}\n", lines[1], lines[0]),
            "expected timestamps that increase",
        ),
        (
            "0.0 ../../etc/passwd\n".to_string(),
            "inside the recording folder",
        ),
        ("nan depth/x.png\n".to_string(), "finite number"),
    ] {
        let broken = with_sidecar(&rec, &|_| {});
        std::fs::write(broken.join("depth.txt"), text).expect("index");
        let o = run(
            &["track", broken.to_str().expect("utf-8"), "--quiet"],
            t.path(),
            expect,
        );
        assert!(!o.status.success());
        assert!(stderr(&o).contains(expect), "{expect}: {}", stderr(&o));
    }
}

#[test]
fn a_wrong_depth_unit_is_warned_about() {
    let t = tempfile::tempdir().expect("tmp");
    let sc = t.path().join("kinect.toml");
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 0.3, "default")
        .expect("cut")
        .replace("profile = \"zcam\"", "profile = \"kinect-v2\"");
    assert!(
        text.contains("kinect-v2"),
        "the default's sensor line moved"
    );
    std::fs::write(&sc, text).expect("write");
    let o = run(
        &[
            "generate",
            sc.to_str().expect("utf-8"),
            "--quiet",
            "--out",
            "rec",
        ],
        t.path(),
        "generate",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(
        &["track", "rec", "--quiet", "--out", "good.jsonl"],
        t.path(),
        "track",
    );
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
    let rec = t.path().join("rec");
    let broken = with_sidecar(&rec, &|v| v["encoding"]["unit_m"] = 1.0.into());
    let o = run(
        &[
            "track",
            broken.to_str().expect("utf-8"),
            "--quiet",
            "--out",
            "bad.jsonl",
        ],
        t.path(),
        "track, metres taken for mm",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("0 of") && e.contains("check the depth unit"),
        "{e}"
    );
    // Live on the same frames says so too.
    let source = format!("replay:{}", broken.display());
    let o = run(
        &["live", "--source", &source, "--timing", "fast"],
        t.path(),
        "live",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("check the depth unit"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn score_refuses_tracks_that_do_not_pair_with_the_truth() {
    let t = tempfile::tempdir().expect("tmp");
    let rec = recording(t.path());
    let o = run(
        &["track", "rec", "--quiet", "--out", "all.jsonl"],
        t.path(),
        "track",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let all = std::fs::read_to_string(t.path().join("all.jsonl")).expect("read");
    let lines: Vec<&str> = all.lines().collect();
    assert!(lines.len() >= 3);
    let short = lines[..2].join("\n");
    let swapped = [&[lines[1], lines[0]][..], &lines[2..]].concat().join("\n");
    let long = format!("{all}{}\n", lines[0]);
    for (name, text, expect) in [
        ("short", short, "frames of tracks for"),
        ("swapped", swapped, "line 1 is frame 1"),
        ("long", long, "frames of tracks for"),
    ] {
        let path = t.path().join(format!("{name}.jsonl"));
        std::fs::write(&path, text).expect("write");
        let o = run(
            &[
                "score",
                rec.to_str().expect("utf-8"),
                "--tracks",
                path.to_str().expect("utf-8"),
            ],
            t.path(),
            name,
        );
        assert!(!o.status.success(), "{name}: scored");
        assert!(stderr(&o).contains(expect), "{name}: {}", stderr(&o));
    }
}

#[test]
fn bad_command_line_values_are_errors_not_hangs() {
    let t = tempfile::tempdir().expect("tmp");
    let sc = short_scenario(t.path(), 0.3);
    let sc = sc.to_str().expect("utf-8");
    let library = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let library = library.to_str().expect("utf-8");
    for (args, expect) in [
        (
            vec!["regress", "--dir", library, "--only", "no-such-scenario"],
            "nothing was checked",
        ),
        (
            vec!["generate", sc, "--threads", "100000000", "--out", "x"],
            "threads = 100000000",
        ),
        (vec!["live", "--source", "sim", "--fps", "0"], "--fps 0"),
        (
            vec![
                "record",
                "--source",
                "sim",
                "--unit-mm",
                "NaN",
                "--out",
                "r",
            ],
            "--unit-mm",
        ),
    ] {
        let o = run(&args, t.path(), expect);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
    }
    assert!(!t.path().join("x").exists() && !t.path().join("r").exists());
}

#[test]
fn a_replay_whose_timestamps_jump_does_not_hang() {
    let t = tempfile::tempdir().expect("tmp");
    let rec = recording(t.path());
    let broken = with_sidecar(&rec, &|_| {});
    let index = std::fs::read_to_string(broken.join("depth.txt")).expect("index");
    // Every frame after the first a day and more later, as a clock that jumped would stamp them.
    let mut frames = 0;
    let jumped: String = index
        .lines()
        .map(|l| {
            if l.starts_with('#') {
                return format!("{l}\n");
            }
            frames += 1;
            let (ts, file) = l.split_once(' ').expect("timestamp file");
            let t: f64 = ts.parse().expect("timestamp");
            let t = if frames > 1 { t + 1e5 } else { t };
            format!("{t:.6} {file}\n")
        })
        .collect();
    std::fs::write(broken.join("depth.txt"), jumped).expect("index");
    let source = format!("replay:{}", broken.display());
    let child = vts()
        .args(["live", "--source", &source, "--timing", "real"])
        .current_dir(t.path())
        .spawn()
        .expect("spawn");
    let o = finish(child, Duration::from_secs(30), "replay with a 1e5 s jump");
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), frames);
}
