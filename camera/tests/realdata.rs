//! Real recorded frames (`../shared/realdata/sr305-palm`, Intel RealSense SR305) through the
//! PNG reader and the frame contract. Skipped, saying so, when the folder is absent.

use std::path::PathBuf;

use vts_camera::recording::read_png_gray;
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples};

fn realdata() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/realdata/sr305-palm");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: {} is absent; the real-frame test did not run",
            dir.display()
        );
        None
    }
}

#[test]
fn real_sr305_frames_decode_as_16_bit_depth_in_their_unit() {
    let Some(dir) = realdata() else { return };
    let mut read = 0;
    for entry in std::fs::read_dir(&dir).expect("ls") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("png") {
            continue;
        }
        let (w, h, samples) = read_png_gray(&path, Some((640, 480))).expect("real PNG");
        assert!(
            matches!(samples, DepthSamples::Unit16(_)),
            "{}: expected 16-bit",
            path.display()
        );
        let frame = DepthFrame::from_samples(
            w,
            h,
            DepthEncoding::Unit16 { unit_m: 0.000125 },
            DepthKind::Z,
            samples,
        )
        .expect("frame");
        // The hand is the nearest thing, well inside the SR305's 0.2–1.5 m range.
        let nearest = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter_map(|(x, y)| frame.metres(x, y))
            .fold(f32::MAX, f32::min);
        assert!(
            (0.15..1.0).contains(&nearest),
            "{}: nearest {nearest} m",
            path.display()
        );
        assert!(
            frame.valid_count() > 10_000,
            "{}: {} valid samples",
            path.display(),
            frame.valid_count()
        );
        read += 1;
    }
    assert_eq!(read, 8, "expected the 8 frames of the folder");
}
