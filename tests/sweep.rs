//! `vts sweep` end to end: shards run as separate processes the way a Slurm job array and
//! a Kubernetes Indexed Job start them, and their merge is byte for byte what one
//! unsharded run writes, whatever the thread count; bad sweep files and incomplete parts
//! are refused with the file, the key and the value, and nothing is written.
//!
//! The Parquet table is read back with pyarrow (the engine pandas uses) under
//! `$VTS_PYTHON` (`.ci/run` installs it), else `python3`; without pyarrow that check fails
//! under CI and prints a visible skip elsewhere.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use vts::scenario::DEFAULT_SCENARIO;

/// A sweep of 6 runs of a 1 s default scenario over distance, height (normal), skin
/// (grid) and camera (choice).
fn sweep_dir(dir: &Path) -> PathBuf {
    let base = vts::scenario::cut_to(DEFAULT_SCENARIO, 1.0, "default").expect("cut");
    std::fs::write(dir.join("base.toml"), base).expect("base");
    let sweep = r#"
name = "small"
base = "base.toml"
runs = 6
seed = 7

[[param]]
key = "people.0.position_m.1"
name = "distance_m"
uniform = [1.3, 1.6]

[[param]]
key = "people.0.body.height_m"
normal = { mean = 1.71, sd = 0.09, min = 1.5, max = 1.95 }

[[param]]
key = "people.0.skin_albedo"
grid = [0.25, 0.55]

[[param]]
key = "sensor.profile"
name = "camera"
choice = ["zcam", "kinect-v2"]
"#;
    let path = dir.join("small.toml");
    std::fs::write(&path, sweep).expect("sweep");
    path
}

fn vts(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vts"));
    c.args(args).env("RUST_BACKTRACE", "0");
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(v);
    }
    c.envs(env.iter().copied());
    c.output().expect("vts runs")
}

fn ok(o: &Output) -> String {
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "{text}");
    text
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).expect("under").to_path_buf());
            }
        }
    }
    out.sort();
    out
}

fn assert_same_files(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    assert_eq!(fa, fb, "the same files");
    for f in fa {
        assert!(
            std::fs::read(a.join(&f)).expect("a") == std::fs::read(b.join(&f)).expect("b"),
            "{} differs between {} and {}",
            f.display(),
            a.display(),
            b.display()
        );
    }
}

#[test]
fn shards_as_slurm_and_kubernetes_start_them_merge_to_the_unsharded_bytes() {
    let tmp = tempfile::tempdir().expect("tmp");
    let sweep = sweep_dir(tmp.path());
    let s = sweep.to_str().expect("utf-8");
    let whole = tmp.path().join("whole");
    let w = whole.to_str().expect("utf-8");
    let said = ok(&vts(
        &["sweep", s, "--out", w, "--threads", "1", "--quiet"],
        &[],
    ));
    assert!(
        said.contains("6 runs") && said.contains("0 failed"),
        "{said}"
    );
    for f in [
        "runs.csv",
        "runs.parquet",
        "summary.md",
        "summary.csv",
        "sweep.toml",
        "base.toml",
    ] {
        assert!(whole.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(whole.join("runs.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 7, "a header and one row a run:\n{csv}");
    let header = csv.lines().next().expect("header");
    for col in [
        "\"run\"",
        "\"distance_m\"",
        "\"people.0.body.height_m\"",
        "\"camera\"",
        "\"recall\"",
        "\"touch_f1\"",
        "\"error\"",
    ] {
        assert!(header.contains(col), "{col} not in {header}");
    }
    // Grid: runs 0, 2, 4 take the first skin albedo, 1, 3, 5 the second.
    let albedo: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).expect("albedo"))
        .collect();
    assert_eq!(albedo, ["0.25", "0.55", "0.25", "0.55", "0.25", "0.55"]);

    // The same sweep on two threads: the same bytes.
    let two = tmp.path().join("two-threads");
    ok(&vts(
        &[
            "sweep",
            s,
            "--out",
            two.to_str().expect("utf-8"),
            "--threads",
            "2",
            "--quiet",
        ],
        &[],
    ));
    assert_same_files(&whole, &two);

    // A Slurm job array `--array=1-3` running the shipped batch script: three processes,
    // each with its task id.
    let slurm = tmp.path().join("slurm");
    let sl = slurm.to_str().expect("utf-8");
    for id in ["1", "2", "3"] {
        let o = Command::new("bash")
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/slurm/sweep.sbatch"))
            .envs([
                ("VTS", env!("CARGO_BIN_EXE_vts")),
                ("SWEEP", s),
                ("OUT", sl),
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_CPUS_PER_TASK", "1"),
                ("RUST_BACKTRACE", "0"),
            ])
            .env_remove("JOB_COMPLETION_INDEX")
            .output()
            .expect("bash");
        ok(&o);
    }
    let parts: Vec<String> = files(&slurm)
        .iter()
        .filter(|f| f.ends_with("shard.txt"))
        .map(|f| f.display().to_string())
        .collect();
    assert_eq!(
        parts,
        [
            "shard-0000-of-0003/shard.txt",
            "shard-0001-of-0003/shard.txt",
            "shard-0002-of-0003/shard.txt"
        ]
    );
    let merged = tmp.path().join("merged-slurm");
    let said = ok(&vts(
        &[
            "sweep",
            "merge",
            sl,
            "--out",
            merged.to_str().expect("utf-8"),
        ],
        &[],
    ));
    assert!(said.contains("merged 6 runs"), "{said}");
    assert_same_files(&whole, &merged);

    // The shipped Kubernetes Indexed Job: each pod runs the manifest's command with its
    // JOB_COMPLETION_INDEX (here 10 pods for 6 runs: some shards are empty), the parts
    // merged named one by one.
    let k8s = tmp.path().join("k8s");
    let k = k8s.to_str().expect("utf-8");
    let (command, completions) = manifest_command();
    let at = |flag: &str| command.iter().position(|a| a == flag).expect("flag") + 1;
    assert_eq!(
        command[at("--shards")],
        completions,
        "--shards is the Job's completions"
    );
    let mut args: Vec<String> = command[1..].to_vec();
    args[1] = s.into();
    args[at("--out") - 1] = k.into();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let n: u64 = completions.parse().expect("completions");
    for i in 0..n {
        ok(&vts(&args, &[("JOB_COMPLETION_INDEX", &i.to_string())]));
    }
    let mut merge = vec!["sweep".to_string(), "merge".into()];
    for i in (0..n).rev() {
        merge.push(
            k8s.join(format!("shard-{i:04}-of-{n:04}"))
                .display()
                .to_string(),
        );
    }
    let merged_k8s = tmp.path().join("merged-k8s");
    merge.extend(["--out".into(), merged_k8s.display().to_string()]);
    ok(&vts(
        &merge.iter().map(String::as_str).collect::<Vec<_>>(),
        &[],
    ));
    assert_same_files(&whole, &merged_k8s);

    // A missing shard, or parts of two different shardings, are refused; nothing written.
    std::fs::remove_dir_all(slurm.join("shard-0001-of-0003")).expect("lose a shard");
    let lost = tmp.path().join("lost");
    let o = vts(
        &["sweep", "merge", sl, "--out", lost.to_str().expect("utf-8")],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("shards [1] of 3 are missing"),
        "{err}"
    );
    let o = vts(
        &[
            "sweep",
            "merge",
            sl,
            k,
            "--out",
            lost.to_str().expect("utf-8"),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("the others are of"),
        "{err}"
    );
    assert!(!lost.exists(), "nothing written");

    // JOB_COMPLETION_INDEX without --shards, and a task id outside the array, are errors.
    let o = vts(
        &["sweep", s, "--out", k, "--quiet"],
        &[("JOB_COMPLETION_INDEX", "0")],
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shards n is not given"));
    let o = vts(
        &["sweep", s, "--out", sl, "--quiet"],
        &[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected 0 <= i < n"));

    pyarrow_reads_the_table(&whole);
}

/// The container command and `completions` of the shipped Kubernetes Job manifest.
fn manifest_command() -> (Vec<String>, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/kubernetes/sweep-job.yaml");
    let text = std::fs::read_to_string(&path).expect("manifest");
    let field = |name: &str| {
        text.lines()
            .find_map(|l| l.trim().strip_prefix(name))
            .unwrap_or_else(|| panic!("{name} in {}", path.display()))
            .trim()
            .to_string()
    };
    let command: Vec<String> = serde_json::from_str(&field("command:")).expect("a JSON array");
    assert_eq!(command[..2], ["vts", "sweep"]);
    assert_eq!(field("completionMode:"), "Indexed");
    (command, field("completions:"))
}

/// pyarrow reads runs.parquet to the same values as runs.csv.
fn pyarrow_reads_the_table(dir: &Path) {
    let py = std::env::var_os("VTS_PYTHON").map_or_else(|| PathBuf::from("python3"), PathBuf::from);
    let has = Command::new(&py)
        .args(["-c", "import pyarrow.parquet"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI: {} cannot import pyarrow (pip install pyarrow, or set VTS_PYTHON)",
            py.display()
        );
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED: the Parquet check: {} cannot import pyarrow (pip install pyarrow)",
            py.display()
        );
        return;
    }
    let script = r#"
import csv, math, sys
import pyarrow.parquet as pq
t = pq.read_table(sys.argv[1] + "/runs.parquet").to_pylist()
rows = list(csv.DictReader(open(sys.argv[1] + "/runs.csv")))
assert len(t) == len(rows), (len(t), len(rows))
for a, b in zip(t, rows):
    assert list(a.keys()) == list(b.keys()), (list(a.keys()), list(b.keys()))
    for k, v in a.items():
        s = b[k]
        if v is None:
            assert s == "", (k, v, s)
        elif isinstance(v, str):
            assert v == s, (k, v, s)
        else:
            assert float(s) == float(v), (k, v, s)
print("pyarrow", len(t), "rows", len(t[0]), "columns")
"#;
    let o = Command::new(&py)
        .args(["-c", script, dir.to_str().expect("utf-8")])
        .output()
        .expect("python");
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_sweep_files_are_refused_naming_the_file_the_key_and_the_value() {
    let tmp = tempfile::tempdir().expect("tmp");
    sweep_dir(tmp.path());
    let cases: [(&str, &[&str]); 9] = [
        ("runs = 0\n", &["runs", "0", "expected 1 to"]),
        (
            "runs = 2\n[[param]]\nkey = \"people.0.position_m.1\"\nuniform = [2.0, 1.0]\n",
            &["[[param]] 1", "people.0.position_m.1", "uniform = [2, 1]", "low < high"],
        ),
        (
            "runs = 2\n[[param]]\nkey = \"people.0.height\"\nuniform = [1.0, 2.0]\n",
            &["run 0", "people.0.height", "unknown field `height`"],
        ),
        (
            "runs = 2\n[[param]]\nkey = \"people.3.position_m.1\"\nuniform = [1.0, 2.0]\n",
            &["people.3.position_m.1", "index 3 of an array of 1"],
        ),
        (
            "runs = 4\n[[param]]\nkey = \"people.0.body.height_m\"\nnormal = { mean = 2.2, sd = 0.2 }\n",
            &["people.0.body.height_m = ", "expected 0.9 to 2.3"],
        ),
        (
            "runs = 2\n[[param]]\nkey = \"sensor.profile\"\nchoice = [\"zcam\", \"kinnect\"]\n",
            &["sensor.profile = \"kinnect\"", "kinnect"],
        ),
        (
            "runs = 2\n[[param]]\nkey = \"people.*.gestures.*.duration_s\"\nchoice = [\"fast\"]\nscale = true\n",
            &["scale = true with values that are not numbers"],
        ),
        (
            "runs = 2\n[[param]]\nkey = []\nuniform = [1.0, 2.0]\n",
            &["[[param]] 1", "key = []", "expected a dotted path"],
        ),
        (
            "runs = 2\n[[param]]\nkey = [\"duration_s\", \"duration_s\"]\nuniform = [1.0, 2.0]\n",
            &["[[param]] 1", "\"duration_s\" twice"],
        ),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let path = tmp.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, format!("base = \"base.toml\"\n{text}")).expect("write");
        let out = tmp.path().join(format!("out{i}"));
        let o = vts(
            &[
                "sweep",
                path.to_str().expect("utf-8"),
                "--out",
                out.to_str().expect("utf-8"),
                "--quiet",
            ],
            &[],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "case {i} ran:\n{text}");
        assert!(
            err.contains(&format!("bad{i}.toml")),
            "case {i} names the file: {err}"
        );
        for w in *want {
            assert!(err.contains(w), "case {i}: {w:?} not in {err}");
        }
        assert!(!out.exists(), "case {i}: nothing written");
    }
}

/// A parameter with several keys sets one draw at each: the whole script stretched in time
/// keeps every gesture's start and duration in proportion.
#[test]
fn one_draw_is_set_at_every_key_of_a_list() {
    let tmp = tempfile::tempdir().expect("tmp");
    sweep_dir(tmp.path());
    let path = tmp.path().join("stretch.toml");
    std::fs::write(
        &path,
        "base = \"base.toml\"\nruns = 3\n[[param]]\nkey = [\"duration_s\", \
         \"people.*.gestures.*.start_s\", \"people.*.gestures.*.duration_s\"]\n\
         name = \"time_scale\"\nuniform = [0.8, 1.25]\nscale = true\n",
    )
    .expect("write");
    let sweep = vts::sweep::spec::Sweep::load(&path).expect("load");
    let base = vts::scenario::Scenario::parse(
        &std::fs::read_to_string(tmp.path().join("base.toml")).expect("base"),
        "base",
    )
    .expect("base parses");
    for k in 0..3 {
        let (values, sc) = sweep.draw(k).expect("draw");
        let vts::sweep::spec::Value::Number(f) = values[0] else {
            panic!("a number")
        };
        assert!((sc.duration_s - base.duration_s * f as f32).abs() < 1e-4);
        for (g, g0) in sc.people[0].gestures.iter().zip(&base.people[0].gestures) {
            assert!(
                (g.start_s() - g0.start_s() * f as f32).abs() < 1e-4,
                "run {k}"
            );
            assert!((g.end_s() - g0.end_s() * f as f32).abs() < 1e-3, "run {k}");
        }
    }
}

/// `--print-run K` writes run K's scenario: `vts run` on it measures what the sweep measured
/// for that run.
#[test]
fn a_printed_run_runs_as_the_sweep_ran_it() {
    let tmp = tempfile::tempdir().expect("tmp");
    let sweep = sweep_dir(tmp.path());
    let s = sweep.to_str().expect("utf-8");
    let whole = tmp.path().join("whole");
    ok(&vts(
        &[
            "sweep",
            s,
            "--out",
            whole.to_str().expect("utf-8"),
            "--quiet",
        ],
        &[],
    ));
    let csv = std::fs::read_to_string(whole.join("runs.csv")).expect("csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim_matches('"') == name)
            .unwrap_or_else(|| panic!("{name} in {header:?}"))
    };
    let row: Vec<&str> = lines.nth(3).expect("run 3").split(',').collect();
    let printed = vts(&["sweep", s, "--print-run", "3"], &[]);
    ok(&printed);
    let file = tmp.path().join("run3.toml");
    std::fs::write(&file, &printed.stdout).expect("write");
    assert!(String::from_utf8_lossy(&printed.stdout).starts_with("# Run 3 of the sweep small"));
    let out = tmp.path().join("run3");
    let o = vts(
        &[
            "run",
            file.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
            "--quiet",
        ],
        &[],
    );
    assert!(out.join("metrics.json").is_file(), "{o:?}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).expect("read"))
            .expect("json");
    for name in ["recall", "precision", "truth_hands", "motp_mm"] {
        let swept: f64 = row[col(name)].trim_matches('"').parse().expect(name);
        let run = m["metrics"][name].as_f64().expect(name);
        assert!(
            (swept - run).abs() < 1e-9,
            "{name}: swept {swept}, run {run}"
        );
    }
    let past = vts(&["sweep", s, "--print-run", "6"], &[]);
    assert!(!past.status.success());
    assert!(String::from_utf8_lossy(&past.stderr).contains("the sweep has 6 runs"));
}

/// Every sweep the repository ships loads, and every run's scenario of it is drawn and
/// validated (what `vts sweep` checks before it runs anything).
#[test]
fn every_shipped_sweep_draws_valid_scenarios() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("sweeps/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    for f in &files {
        let sweep = vts::sweep::Sweep::load(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        sweep
            .check_runs(0..sweep.runs)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
}
