//! `vts live` and `vts record` end to end, against the simulator: the TUIO stream a client
//! would see holds the scripted touches, in real time; a recording replays to the very
//! frames the simulator made; bad sources fail clearly.

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rosc::{OscPacket, OscType};
use vts::live::source::{self, SourceOptions, SourceSpec, Timing};
use vts::live::{self, tuio, LiveOptions, Output};
use vts_camera::recording::Recording;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// One received `/tuio/2Dcur` bundle: fseq, alive ids, and the `set`s (id, x, y).
#[derive(Debug)]
struct Bundle {
    fseq: i32,
    alive: Vec<i32>,
    sets: Vec<(i32, f32, f32)>,
}

fn parse(bytes: &[u8]) -> Bundle {
    let (_, p) = rosc::decoder::decode_udp(bytes).expect("an OSC packet");
    let OscPacket::Bundle(b) = p else {
        panic!("TUIO sends bundles")
    };
    let mut out = Bundle {
        fseq: -1,
        alive: vec![],
        sets: vec![],
    };
    for m in b.content {
        let OscPacket::Message(m) = m else {
            panic!("nested bundle")
        };
        assert_eq!(m.addr, "/tuio/2Dcur");
        let int = |a: &OscType| match a {
            OscType::Int(i) => *i,
            other => panic!("{other:?}"),
        };
        let float = |a: &OscType| match a {
            OscType::Float(f) => *f,
            other => panic!("{other:?}"),
        };
        match &m.args[0] {
            OscType::String(s) if s == "alive" => out.alive = m.args[1..].iter().map(int).collect(),
            OscType::String(s) if s == "set" => {
                assert_eq!(m.args.len(), 7, "set s x y X Y m");
                out.sets
                    .push((int(&m.args[1]), float(&m.args[2]), float(&m.args[3])));
            }
            OscType::String(s) if s == "fseq" => out.fseq = int(&m.args[1]),
            OscType::String(s) if s == "source" => {}
            other => panic!("unexpected TUIO command {other:?}"),
        }
    }
    out
}

#[test]
fn the_tuio_stream_of_a_live_simulation_holds_the_scripted_touches() {
    let scenario = data("live-taps.toml");
    let spec: SourceSpec = format!("sim:{}", scenario.display()).parse().expect("spec");
    let options = SourceOptions::default(); // real time
    let opened = source::open(&spec, &options, &Default::default()).expect("open");
    let cfg = opened.config;
    let (sc, _) = opened.scenario.clone().expect("a scenario");

    let rx = UdpSocket::bind("127.0.0.1:0").expect("bind");
    rx.set_read_timeout(Some(Duration::from_millis(200)))
        .expect("timeout");
    let addr = rx.local_addr().expect("addr").to_string();
    let done = AtomicBool::new(false);
    let gap = cfg.touch.hover.offset_mm - cfg.touch.touch.offset_mm;
    let sender = tuio::TuioSender::new(&addr, tuio::HoverMode::Off, gap).expect("sender");

    let started = Instant::now();
    let (summary, bundles) = std::thread::scope(|s| {
        let listener = s.spawn(|| {
            let mut got = vec![];
            let mut buf = [0u8; 4096];
            loop {
                match rx.recv(&mut buf) {
                    Ok(n) => got.push(parse(&buf[..n])),
                    Err(_) if done.load(Ordering::Relaxed) => return got,
                    Err(_) => {}
                }
            }
        });
        let mut outputs = [Output::Tuio(sender)];
        let summary = live::run(
            &spec,
            &options,
            Some(opened.source),
            cfg,
            &mut outputs,
            &AtomicBool::new(false),
            &LiveOptions::default(),
            &mut |m| eprintln!("{m}"),
        )
        .expect("live run");
        done.store(true, Ordering::Relaxed);
        (summary, listener.join().expect("listener"))
    });
    let wall = started.elapsed().as_secs_f64();
    eprintln!(
        "{} frames, {} bundles in {wall:.2} s; tracker median {:.2} ms a frame",
        summary.frames,
        bundles.len(),
        summary.track_ms_median
    );

    // Real time: the 3.3 s scenario takes its own length (less the first frame's interval).
    assert_eq!(summary.frames, 99);
    assert!(wall >= 3.2, "ran in {wall:.2} s; expected real time");
    // One bundle per frame, in order (loopback drops nothing at this rate).
    assert_eq!(bundles.len() as u64, summary.frames);
    assert!(bundles.windows(2).all(|w| w[1].fseq == w[0].fseq + 1));
    // Every set cursor is alive in its bundle.
    for b in &bundles {
        assert!(b.sets.iter().all(|(id, ..)| b.alive.contains(id)), "{b:?}");
    }

    // The touches a client sees: one session per scripted tap, in order, each starting
    // where the script put the finger.
    let mut sessions: Vec<(i32, f32, f32)> = vec![];
    for b in &bundles {
        for &(id, x, y) in &b.sets {
            if !sessions.iter().any(|s| s.0 == id) {
                sessions.push((id, x, y));
            }
        }
    }
    let taps: Vec<[f32; 3]> = sc.people[0]
        .gestures
        .iter()
        .filter_map(|g| match g {
            vts_sim::script::Gesture::Tap { at, .. } => Some(*at),
            _ => None,
        })
        .collect();
    assert_eq!(taps.len(), 4);
    assert_eq!(
        sessions.len(),
        taps.len(),
        "TUIO sessions {sessions:?} for {} scripted taps",
        taps.len()
    );
    assert_eq!(summary.touch_downs, 4);
    let k = vts_camera::SensorProfile::zcam().intrinsics;
    let screen = vts::evaluate::screen_for(&cfg, 320, 240, &k);
    for ((_, x, y), at) in sessions.iter().zip(&taps) {
        let (_, want) = screen.map([at[0] * 1000.0, at[1] * 1000.0, at[2] * 1000.0]);
        let err = ((x - want[0]).powi(2) + (y - want[1]).powi(2)).sqrt();
        eprintln!(
            "TUIO touch at ({x:.3}, {y:.3}), scripted ({:.3}, {:.3}): {:.4} of the screen",
            want[0], want[1], err
        );
        assert!(
            err < 0.02,
            "touch at ({x:.3}, {y:.3}), scripted at ({:.3}, {:.3})",
            want[0],
            want[1]
        );
    }
    // Ids are never reused.
    let mut ids: Vec<_> = sessions.iter().map(|s| s.0).collect();
    ids.dedup();
    assert_eq!(ids.len(), 4);
}

#[test]
fn a_recording_of_the_simulator_replays_its_exact_frames_and_touches() {
    let dir = tempfile::tempdir().expect("tmp");
    let scenario = data("live-taps.toml");
    let fast = SourceOptions {
        timing: Timing::Fast,
        threads: 1,
        ..Default::default()
    };
    let spec: SourceSpec = format!("sim:{}", scenario.display()).parse().expect("spec");
    let mut opened = source::open(&spec, &fast, &Default::default()).expect("open");
    let rec_dir = dir.path().join("rec");
    let text = opened.scenario.as_ref().map(|(_, t)| t.clone());
    let s = live::record::record(
        opened.source.as_mut(),
        &rec_dir,
        text.as_deref(),
        &AtomicBool::new(false),
        Default::default(),
        None,
        &mut |_, _| {},
    )
    .expect("record");
    assert_eq!((s.frames_written, s.frames_dropped), (99, 0));
    assert!(s.error.is_none());

    // The same frames, byte for byte, as the simulator renders them.
    let (sc, _) = source::load_scenario(Some(&scenario)).expect("scenario");
    let sim = vts::evaluate::simulate(&sc).expect("simulate");
    let rec = Recording::open(&rec_dir).expect("recording");
    assert_eq!(rec.len(), sim.frames.len());
    for (i, f) in sim.frames.iter().enumerate() {
        let r = rec.frame(i).expect("frame");
        assert_eq!(r.samples(), f.samples(), "frame {i}");
        assert!((r.timestamp_s - f.timestamp_s).abs() < 1e-6);
    }

    // Replayed live (as fast as it reads), the tracker sees the recording's touch planes
    // and finds the same four touches as on the simulator.
    let spec: SourceSpec = format!("replay:{}", rec_dir.display())
        .parse()
        .expect("spec");
    let opened = source::open(&spec, &fast, &Default::default()).expect("open");
    let json = Shared::default();
    let summary = {
        let mut outputs = [Output::JsonLines(Box::new(json.clone()))];
        live::run(
            &spec,
            &fast,
            Some(opened.source),
            opened.config,
            &mut outputs,
            &AtomicBool::new(false),
            &LiveOptions::default(),
            &mut |_| {},
        )
        .expect("replay")
    };
    assert_eq!((summary.frames, summary.touch_downs), (99, 4));
    let bytes = json.0.lock().expect("lock").clone();
    let lines: Vec<vts_tracker::Output> = String::from_utf8(bytes)
        .expect("utf-8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line per frame"))
        .collect();
    assert_eq!(lines.len(), 99);
    // Exactly what offline tracking of the recording gives ...
    let rec_frames: Vec<_> = (0..rec.len())
        .map(|i| rec.frame(i).expect("frame"))
        .collect();
    let offline = vts::evaluate::track_frames(&rec_frames, &sim.profile, opened.config)
        .expect("offline tracking");
    assert!(lines == offline, "live replay and offline tracking differ");
    // ... and the same events, frame for frame, as tracking the simulator's own frames
    // (the recording keeps timestamps to the microsecond, so filtered values may differ in
    // their last bits).
    let kinds = |outs: &[vts_tracker::Output]| -> Vec<(u64, vts_tracker::EventKind)> {
        outs.iter()
            .flat_map(|o| o.events.iter().map(|e| (e.frame, e.kind)))
            .collect()
    };
    let direct = vts::evaluate::track_frames(&sim.frames, &sim.profile, opened.config)
        .expect("tracking the simulator");
    assert_eq!(kinds(&lines), kinds(&direct));
}

/// A `Write` into a buffer the test reads afterwards.
#[derive(Clone, Default)]
struct Shared(std::sync::Arc<std::sync::Mutex<Vec<u8>>>);

impl std::io::Write for Shared {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("poisoned"))?
            .extend_from_slice(b);
        Ok(b.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn vts(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_vts"))
        .args(args)
        .output()
        .expect("run vts");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn bad_sources_and_outputs_fail_with_what_was_expected() {
    let (ok, _, err) = vts(&["live", "--source", "kinect"]);
    assert!(
        !ok && err.contains("\"kinect\"") && err.contains("v4l2:/dev/videoN"),
        "{err}"
    );
    let (ok, _, err) = vts(&[
        "record",
        "--source",
        "replay:/nonexistent/rec",
        "--out",
        "x",
    ]);
    assert!(!ok && err.contains("/nonexistent/rec"), "{err}");
    let (ok, _, err) = vts(&["live", "--source", "sim", "--output", "midi"]);
    assert!(
        !ok && err.contains("'midi'") && err.contains("jsonl, tuio, uinput"),
        "{err}"
    );
    let (ok, _, err) = vts(&["live", "--source", "sim", "--timing", "slow"]);
    assert!(
        !ok && err.contains("'slow'") && err.contains("real, fast"),
        "{err}"
    );
    let (ok, _, err) = vts(&["live", "--source", "sim", "--tuio-hover", "3d"]);
    assert!(
        !ok && err.contains("'3d'") && err.contains("off, 25d, 2d"),
        "{err}"
    );
    #[cfg(not(feature = "driver"))]
    {
        let (ok, _, err) = vts(&["live", "--source", "orbbec"]);
        assert!(!ok && err.contains("--features driver"), "{err}");
    }
    #[cfg(feature = "driver")]
    {
        // No camera on a test machine: a clear error and a clean exit, not a hang.
        let (ok, _, err) = vts(&["live", "--source", "v4l2:/dev/video-vts-absent"]);
        assert!(!ok && err.contains("no camera"), "{err}");
    }
}

#[test]
fn vts_live_prints_one_json_line_per_frame_and_a_summary() {
    let scenario = data("live-taps.toml");
    let src = format!("sim:{}", scenario.display());
    let (ok, out, err) = vts(&[
        "live", "--source", &src, "--timing", "fast", "--frames", "30",
    ]);
    assert!(ok, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 30);
    for l in lines {
        let o: vts_tracker::Output = serde_json::from_str(l).expect("tracker output");
        assert!(o.frame < 30);
    }
    assert!(err.contains("30 frames"), "{err}");
}
