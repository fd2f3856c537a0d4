//! Fuzzing every parser on stable Rust with proptest: arbitrary bytes, and structure-aware
//! mutations of valid files (numbers swapped for NaN, infinities and out-of-range values,
//! lines dropped, duplicated and swapped, bytes flipped, the file cut short) fed to the
//! scenario, tracker-settings, sidecar, depth-index, PNG, truth, tracks and PLY readers.
//! Each must return a value or an error, never panic or hang; accepted tracker settings
//! must track a real frame into output that `vts score` reads back.
//!
//! `VTS_FUZZ_CASES` (default 2000) cases a target; with `VTS_FUZZ_SECONDS` each target
//! runs that long instead, in batches of fresh seeds (`scripts/fuzz.sh`). Seeds derive
//! from `PROPTEST_RNG_SEED`, so a CI run is reproducible.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use vts::scenario::{Scenario, DEFAULT_SCENARIO};
use vts_camera::recording::Recording;
use vts_camera::PointCloud;

/// The valid files mutations start from: a real recording, its tracks and a cloud.
struct Seeds {
    _dir: tempfile::TempDir,
    rec: PathBuf,
    tracks: PathBuf,
    ply_binary: PathBuf,
    ply_ascii: PathBuf,
}

fn seeds() -> &'static Seeds {
    static SEEDS: OnceLock<Seeds> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tmp");
        let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 0.8, "default").expect("cut");
        let sc = Scenario::parse(&text, "fuzz seed").expect("scenario");
        let rec = dir.path().join("rec");
        vts::generate::generate(&sc, &text, &rec, 1, Default::default(), &mut |_, _| {})
            .expect("generate");
        let cfg = vts::settings::Settings::default()
            .for_recording(&rec)
            .expect("config")
            .0;
        let tracks = dir.path().join("tracks.jsonl");
        vts::track::track_recording(&rec, cfg, &tracks, Default::default(), &mut |_, _| {})
            .expect("track");
        let cloud = vts::cloud::cloud_of_frame(&rec, 10, None).expect("cloud");
        let ply_binary = dir.path().join("b.ply");
        let ply_ascii = dir.path().join("a.ply");
        cloud
            .write_ply(&ply_binary, vts_camera::PlyFormat::BinaryLittleEndian)
            .expect("ply");
        // A few hundred points keep the ASCII seed small.
        let mut small = cloud.clone();
        small.points.truncate(300);
        small.pixels.truncate(300);
        if let Some(a) = small.amplitude.as_mut() {
            a.truncate(300);
        }
        small
            .write_ply(&ply_ascii, vts_camera::PlyFormat::Ascii)
            .expect("ply");
        Seeds {
            _dir: dir,
            rec,
            tracks,
            ply_binary,
            ply_ascii,
        }
    })
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// One edit of a file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the `n`-th number (mod the count) with a hostile one.
    Number(usize, &'static str),
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    Insert(usize, &'static str),
    Flip(usize, u8),
    Truncate(usize),
}

const NUMBERS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e999",
    "-1",
    "0",
    "-0.0",
    "1e38",
    "3.4e39",
    "4294967296",
    "18446744073709551616",
    "1e-45",
    "65535",
    "100000",
    "2147483648",
    "0.5",
];
const TOKENS: &[&str] = &[
    "[",
    "]",
    "{",
    "}",
    "\"",
    "=",
    ",",
    ":",
    "\n",
    "[[people]]\n",
    "[tracker]\n",
    "null",
    "#",
    "\\",
    "\u{0}",
    "é",
    "../",
    " 1e999 ",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), proptest::sample::select(NUMBERS)).prop_map(|(n, v)| Mutation::Number(n, v)),
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => (any::<usize>(), proptest::sample::select(TOKENS)).prop_map(|(a, t)| Mutation::Insert(a, t)),
        2 => (any::<usize>(), 1..=255u8).prop_map(|(a, x)| Mutation::Flip(a, x)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// Byte ranges of number tokens (digits with sign, point, exponent) in `s`.
fn numbers(s: &[u8]) -> Vec<(usize, usize)> {
    let mut out = vec![];
    let mut i = 0;
    while i < s.len() {
        let starts =
            s[i].is_ascii_digit() || (s[i] == b'-' && s.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && (i == 0 || !(s[i - 1].is_ascii_alphanumeric() || s[i - 1] == b'_')) {
            let j = i
                + 1
                + s[i + 1..]
                    .iter()
                    .take_while(|c| {
                        c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'E' | b'-' | b'+')
                    })
                    .count();
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(mut s: Vec<u8>, m: &Mutation) -> Vec<u8> {
    let lines = |s: &[u8]| -> Vec<Vec<u8>> {
        s.split_inclusive(|&c| c == b'\n')
            .map(<[u8]>::to_vec)
            .collect()
    };
    match *m {
        Mutation::Number(n, v) => {
            let found = numbers(&s);
            if let Some(&(a, b)) = found.get(n % found.len().max(1)) {
                s.splice(a..b, v.bytes());
            }
            s
        }
        Mutation::DeleteLine(n) | Mutation::DuplicateLine(n) => {
            let mut l = lines(&s);
            if !l.is_empty() {
                let k = n % l.len();
                if matches!(m, Mutation::DeleteLine(_)) {
                    l.remove(k);
                } else {
                    let line = l[k].clone();
                    l.insert(k, line);
                }
            }
            l.concat()
        }
        Mutation::SwapLines(a, b) => {
            let mut l = lines(&s);
            if !l.is_empty() {
                let n = l.len();
                l.swap(a % n, b % n);
            }
            l.concat()
        }
        Mutation::Insert(at, t) => {
            let k = at % (s.len() + 1);
            s.splice(k..k, t.bytes());
            s
        }
        Mutation::Flip(at, x) => {
            if !s.is_empty() {
                let k = at % s.len();
                s[k] ^= x;
            }
            s
        }
        Mutation::Truncate(at) => {
            s.truncate(at % (s.len() + 1));
            s
        }
    }
}

/// Arbitrary bytes, or a seed with one to four mutations.
fn input(seeds: Vec<Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
    let n = seeds.len();
    prop_oneof![
        1 => proptest::collection::vec(any::<u8>(), 0..512),
        4 => (0..n, proptest::collection::vec(mutation(), 1..=4)).prop_map(move |(k, ms)| {
            ms.iter().fold(seeds[k].clone(), apply)
        }),
    ]
}

fn env_u64(key: &str) -> Option<u64> {
    std::env::var(key).ok().and_then(|v| v.parse().ok())
}

/// Runs `target` on inputs built from `seeds`; see the module docs for the budget.
fn fuzz(name: &str, seeds: Vec<Vec<u8>>, target: impl Fn(&[u8])) {
    let base = env_u64("PROPTEST_RNG_SEED").unwrap_or(20261214) ^ fnv(name);
    let seconds = env_u64("VTS_FUZZ_SECONDS");
    let cases = env_u64("VTS_FUZZ_CASES").unwrap_or(2000) as u32;
    let started = Instant::now();
    let (mut batch, mut total) = (0u64, 0u64);
    loop {
        let mut runner = TestRunner::new(Config {
            cases,
            failure_persistence: None,
            rng_seed: RngSeed::Fixed(base.wrapping_add(batch)),
            ..Config::default()
        });
        let result = runner.run(&input(seeds.clone()), |bytes| {
            target(&bytes);
            Ok(())
        });
        if let Err(e) = result {
            panic!("fuzz {name}: a crash after {total} cases: {e}");
        }
        total += cases as u64;
        batch += 1;
        if seconds.is_none_or(|s| started.elapsed().as_secs() >= s) {
            break;
        }
    }
    eprintln!(
        "fuzz {name}: {total} cases in {:.1} s, 0 crashes",
        started.elapsed().as_secs_f64()
    );
}

fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf29ce484222325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().expect("tmp")
}

#[test]
fn fuzz_scenario_toml() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut texts: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .expect("scenarios")
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
        .map(|e| read(&e.path()))
        .collect();
    texts.sort();
    assert!(texts.len() >= 10, "the scenario library is missing");
    fuzz("scenario", texts, |bytes| {
        let text = String::from_utf8_lossy(bytes);
        if let Ok(sc) = Scenario::parse(&text, "fuzz") {
            // Accepted means usable: every value the simulator reads is in range.
            sc.sim_config(1)
                .expect("an accepted scenario configures the simulator");
            sc.tracker_config(&Default::default())
                .expect("an accepted scenario's tracker settings apply");
        }
    });
}

#[test]
fn fuzz_tracker_settings() {
    let s = seeds();
    let rec = Recording::open(&s.rec).expect("seed recording");
    let frame = rec.frame(rec.len() / 2).expect("frame");
    let m = rec.meta().clone();
    let settings = [
        "max_hands = 2\nmedian = \"5x5\"\nsegmentation = \"x_depth\"\nmin_area_px = 20\ntip_band_mm = 15.0\n[key]\nnear_mm = 400.0\nfar_mm = 1800.0\nroi = { x = 10, y = 10, width = 300, height = 200 }\n[association]\ngate_mm = 150.0\ncoast_s = 0.5\n[touch]\nhysteresis_mm = 5.0\ndebounce_frames = 2\npre_push_mm = 30.0\nclick_max_s = 1.0\nhover = { normal = [0.0, 0.0, 1.0], offset_mm = 1050.0 }\ntouch = { normal = [0.0, 0.0, 1.0], offset_mm = 950.0 }\n[touch.screen]\nwidth_mm = 400.0\nheight_mm = 300.0\ncentre_mm = [0.0, 0.0]\n",
        "[filter]\nkind = \"kalman\"\nmeasurement_var = 4.0\nprocess = { type = \"diagonal\", q_pos = 1.0, q_vel = 10.0 }\n",
        "[filter]\nkind = \"one_euro\"\nmin_cutoff_hz = 1.0\nbeta = 0.01\nd_cutoff_hz = 1.0\n",
        "[filter]\nkind = \"imm\"\ncalm_sigma = 100.0\nagile_sigma = 3000.0\nmeasurement_var = 4.0\nswitch_prob = 0.05\n[depth_step]\nseed_margin_mm = 40.0\nstep_mm = 40.0\nband_mm = 130.0\nextent_mm = 180.0\nmax_cut = 0.3\n",
    ];
    let base = vts_tracker::TrackerConfig::default();
    for t in settings {
        vts::settings::apply_settings(&base, t, "seed").expect("seed settings parse");
    }
    fuzz(
        "tracker-settings",
        settings.iter().map(|t| t.as_bytes().to_vec()).collect(),
        |bytes| {
            let text = String::from_utf8_lossy(bytes);
            let Ok(cfg) = vts::settings::apply_settings(&base, &text, "fuzz") else {
                return;
            };
            let Ok(mut tracker) = vts_tracker::Tracker::new(cfg, m.intrinsics, m.width, m.height)
            else {
                return;
            };
            for _ in 0..3 {
                let o = tracker
                    .process(&frame)
                    .expect("an accepted setting tracks a frame");
                // Whatever `vts track` writes, `vts score` reads (NaN would be written as null).
                let line = serde_json::to_string(o).expect("serialise");
                serde_json::from_str::<vts_tracker::Output>(&line)
                    .unwrap_or_else(|e| panic!("unreadable output {e}: {line}"));
            }
        },
    );
}

/// Copies the seed recording's sidecar and index into a fresh folder with `file`
/// replaced by `bytes`, and opens it.
fn open_with(file: &str, bytes: &[u8]) {
    let s = seeds();
    let d = scratch();
    for f in ["vts-recording.json", "depth.txt"] {
        std::fs::copy(s.rec.join(f), d.path().join(f)).expect("copy");
    }
    std::os::unix::fs::symlink(s.rec.join("depth"), d.path().join("depth")).expect("link");
    std::fs::write(d.path().join(file), bytes).expect("write");
    if let Ok(rec) = Recording::open(d.path()) {
        // An accepted recording reads its frames or reports why not.
        let _ = rec.frame(0);
        let _ = rec.frame(rec.len().saturating_sub(1));
    }
}

#[cfg(unix)]
#[test]
fn fuzz_sidecar_json() {
    let seed = read(&seeds().rec.join("vts-recording.json"));
    fuzz("sidecar", vec![seed], |b| {
        open_with("vts-recording.json", b)
    });
}

#[cfg(unix)]
#[test]
fn fuzz_depth_index() {
    let seed = read(&seeds().rec.join("depth.txt"));
    fuzz("depth-index", vec![seed], |b| open_with("depth.txt", b));
}

#[test]
fn fuzz_png_frames() {
    let rec = &seeds().rec;
    let first = |dir: &str| -> Vec<u8> {
        let mut names: Vec<PathBuf> = std::fs::read_dir(rec.join(dir))
            .expect("frames")
            .flatten()
            .map(|e| e.path())
            .collect();
        names.sort();
        read(&names[0])
    };
    let seeds = vec![first("depth"), first("sigma"), first("labels")];
    let d = scratch();
    let path = d.path().join("f.png");
    fuzz("png", seeds, |b| {
        std::fs::write(&path, b).expect("write");
        let _ = vts_camera::recording::read_png_gray(&path, None);
        let _ = vts_camera::recording::read_png_gray(&path, Some((320, 240)));
    });
}

fn fuzz_jsonl(name: &str, seed: &Path, load: fn(&Path)) {
    let d = scratch();
    let path = d.path().join("x.jsonl");
    fuzz(name, vec![read(seed)], |b| {
        std::fs::write(&path, b).expect("write");
        load(&path);
    });
}

#[test]
fn fuzz_truth_jsonl() {
    fuzz_jsonl("truth", &seeds().rec.join("truth.jsonl"), |p| {
        let dir = p.parent().expect("dir");
        std::fs::copy(p, dir.join("truth.jsonl")).expect("copy");
        let _ = vts::evaluate::load_truth(dir);
    });
}

#[test]
fn fuzz_tracks_jsonl() {
    fuzz_jsonl("tracks", &seeds().tracks, |p| {
        if let Ok(outputs) = vts::evaluate::load_tracks(p) {
            // Scoring whatever parses never panics.
            let truth = vts::evaluate::load_truth(&seeds().rec).expect("truth");
            let cfg = vts_tracker::TrackerConfig::default();
            let rec = Recording::open(&seeds().rec).expect("rec");
            let m = rec.meta();
            let screen = vts::evaluate::screen_for(&cfg, m.width, m.height, &m.intrinsics);
            let _ = vts::score::score(&truth, &outputs, &cfg, &screen, m.fps, &Default::default());
        }
    });
}

#[test]
fn fuzz_ply() {
    let s = seeds();
    let d = scratch();
    let path = d.path().join("c.ply");
    let binary = read(&s.ply_binary);
    // The header and the first vertices: mutations then land in both.
    let binary = binary[..binary.len().min(4096)].to_vec();
    fuzz("ply", vec![binary, read(&s.ply_ascii)], |b| {
        std::fs::write(&path, b).expect("write");
        let _ = PointCloud::read_ply(&path);
    });
}
