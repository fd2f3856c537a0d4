//! Every sidecar the recording writer writes validates against the published schema
//! (`docs/vts-recording.schema.json`), and the schema is no rubber stamp: sidecars with a
//! wrong field fail it.

use serde_json::{json, Value};
use vts_camera::import::{import_png, PngFrame, PngImport};
use vts_camera::output::Replace;
use vts_camera::recording::{write_png_gray, RecordingMeta, RecordingWriter, SIDECAR};
use vts_camera::{
    DepthEncoding, DepthFrame, DepthKind, DepthSamples, DepthWindow, Distortion, Intrinsics,
    SensorProfile,
};

const SCHEMA: &str = include_str!("../../docs/vts-recording.schema.json");

fn validator() -> jsonschema::Validator {
    let schema: Value = serde_json::from_str(SCHEMA).expect("the schema is JSON");
    jsonschema::validator_for(&schema).expect("the schema is a valid JSON Schema")
}

fn errors(v: &jsonschema::Validator, sidecar: &Value) -> Vec<String> {
    v.iter_errors(sidecar)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

/// Writes a two-frame recording of `meta` (with amplitude images when `amplitude`) and
/// returns its sidecar as written.
fn written_sidecar(dir: &std::path::Path, meta: RecordingMeta, amplitude: bool) -> Value {
    let mut w = RecordingWriter::create(dir, meta.clone(), Replace::Ours).expect("create");
    for s in 0..2u64 {
        let mut f = DepthFrame::new_invalid(meta.width, meta.height, meta.encoding, meta.kind)
            .expect("frame");
        f.sequence = s;
        f.timestamp_s = s as f64 / meta.fps as f64;
        if amplitude {
            let n = (meta.width * meta.height) as usize;
            f.set_amplitude(Some(vec![100; n])).expect("amplitude");
        }
        w.write(&f).expect("write");
    }
    let dir = w.finish().expect("finish");
    let text = std::fs::read_to_string(dir.join(SIDECAR)).expect("sidecar");
    serde_json::from_str(&text).expect("the sidecar is JSON")
}

#[test]
fn every_sidecar_the_writer_writes_validates() {
    let v = validator();
    let tmp = tempfile::tempdir().expect("tmp");
    let mut metas = Vec::new();
    for p in [
        SensorProfile::zcam(),
        SensorProfile::cw20(),
        SensorProfile::kinect_v2(),
    ] {
        metas.push((RecordingMeta::for_profile(&p), false));
        metas.push((RecordingMeta::for_profile(&p), true));
    }
    // A z image in millimetres with lens distortion, as a real camera's import gives.
    let mut m = RecordingMeta::for_profile(&SensorProfile::kinect_v2());
    m.kind = DepthKind::Z;
    m.encoding = DepthEncoding::Unit16 { unit_m: 0.001 };
    m.intrinsics.distortion = Distortion {
        k1: 0.09,
        k2: -0.27,
        p1: 0.001,
        p2: -0.0004,
        k3: 0.1,
    };
    metas.push((m, false));
    let mut m = RecordingMeta::for_profile(&SensorProfile::zcam());
    m.encoding = DepthEncoding::Codes8 {
        window: DepthWindow::new(0.0, 1.5).expect("window"),
    };
    metas.push((m, false));
    for (i, (meta, amplitude)) in metas.into_iter().enumerate() {
        let sidecar = written_sidecar(&tmp.path().join(format!("r{i}")), meta, amplitude);
        let e = errors(&v, &sidecar);
        assert!(
            e.is_empty(),
            "sidecar {i} fails the schema: {e:?}\n{sidecar:#}"
        );
        assert_eq!(sidecar["amplitude"], json!(amplitude));
    }
}

#[test]
fn an_imported_folder_of_pngs_validates() {
    let tmp = tempfile::tempdir().expect("tmp");
    let (w, h) = (8u32, 6u32);
    let mut frames = Vec::new();
    for i in 0..2 {
        let path = tmp.path().join(format!("depth_{i}.png"));
        let samples = DepthSamples::Unit16(vec![1500 + i as u16; (w * h) as usize]);
        write_png_gray(&path, w, h, &samples).expect("png");
        frames.push(PngFrame {
            depth: path,
            amplitude: None,
        });
    }
    let spec = PngImport {
        profile: "a camera".into(),
        intrinsics: Intrinsics::from_hfov(w, h, 70.0),
        unit_m: 0.001,
        kind: DepthKind::Z,
        fps: 30.0,
    };
    let out = tmp.path().join("rec");
    let rec = import_png(&frames, &spec, &out, Replace::Ours).expect("import");
    let text = std::fs::read_to_string(rec.join(SIDECAR)).expect("sidecar");
    let sidecar: Value = serde_json::from_str(&text).expect("the sidecar is JSON");
    let e = errors(&validator(), &sidecar);
    assert!(
        e.is_empty(),
        "the import's sidecar fails the schema: {e:?}\n{sidecar:#}"
    );
}

/// Makes one field of a good sidecar wrong.
type Spoil = fn(&mut Value);

#[test]
fn sidecars_with_a_wrong_field_fail_the_schema() {
    let v = validator();
    let tmp = tempfile::tempdir().expect("tmp");
    let good = written_sidecar(
        &tmp.path().join("r"),
        RecordingMeta::for_profile(&SensorProfile::kinect_v2()),
        false,
    );
    assert!(errors(&v, &good).is_empty());
    let wrong: [(&str, Spoil); 9] = [
        ("a unit as text", |s| s["encoding"]["unit_m"] = json!("mm")),
        ("a zero unit", |s| s["encoding"]["unit_m"] = json!(0.0)),
        ("an unknown encoding", |s| {
            s["encoding"]["type"] = json!("float32")
        }),
        ("an unknown kind", |s| s["kind"] = json!("depth")),
        ("no intrinsics", |s| {
            s.as_object_mut().expect("object").remove("intrinsics");
        }),
        ("a negative focal length", |s| {
            s["intrinsics"]["fx"] = json!(-1.0)
        }),
        ("a size of 0", |s| s["width"] = json!(0)),
        ("another version", |s| s["version"] = json!(2)),
        ("an unknown key", |s| s["depth_scale"] = json!(1000)),
    ];
    for (what, spoil) in wrong {
        let mut s = good.clone();
        spoil(&mut s);
        assert!(
            !errors(&v, &s).is_empty(),
            "{what} passes the schema:\n{s:#}"
        );
    }
}
