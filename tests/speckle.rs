//! A surface whose signal is near the camera's amplitude threshold drops out as speckle, as
//! dark and far surfaces do in real frames: the threshold is applied to each pixel after its
//! noise, so about half of such a wall's pixels go, scattered, not as one block; a brighter
//! wall is measured whole and a darker one not at all.

use vts::scenario::Scenario;
use vts_camera::Preset;
use vts_sim::sensor::PresetPhysics;
use vts_sim::Simulator;

/// The back wall `wall_m` away on the kinect-v2 preset, `times` the reflectance whose
/// amplitude at the image centre is the threshold; no one in the room.
fn wall(wall_m: f32, times: f32) -> (Vec<bool>, u32) {
    let r = PresetPhysics::of(Preset::KinectV2).radiometry;
    let at_threshold = r.min_amplitude_e / r.amplitude(wall_m, 1.0, 1.0, 1.0);
    let albedo = (at_threshold * times).min(1.0);
    let text = format!(
        "name = \"speckle\"\nseed = 9\nduration_s = 0.1\n[sensor]\nprofile = \"kinect-v2\"\n\
         [room]\nwall_distance_m = {wall_m}\nwall_albedo = {albedo}\nside_walls = false\n\
         [touch]\nhover_m = 1.0\ntouch_m = 0.9\n"
    );
    let s = Scenario::parse(&text, "speckle.toml").expect("scenario");
    let mut sim = Simulator::new(s.sim_config(1).expect("cfg")).expect("sim");
    let (f, _) = sim.render(0).expect("render");
    // The centre 40 × 40, where the falloff is within a few per cent of the axis's.
    let (w, h) = (f.width(), f.height());
    let mut dropped = Vec::new();
    for y in h / 2 - 20..h / 2 + 20 {
        for x in w / 2 - 20..w / 2 + 20 {
            dropped.push(f.metres(x, y).is_none());
        }
    }
    (dropped, 40)
}

fn share(v: &[bool]) -> f64 {
    v.iter().filter(|&&x| x).count() as f64 / v.len() as f64
}

#[test]
fn a_wall_at_the_threshold_drops_out_as_speckle() {
    // The reflectance at which half the pixels drop: near the threshold's (the amplitude
    // the camera estimates is biased up by its noise, and the frequencies' amplitudes
    // differ), found by bisection.
    let (mut lo, mut hi) = (0.25f32, 8.0f32);
    let (mut d, mut n, mut times) = (Vec::new(), 0, 1.0);
    for _ in 0..12 {
        times = (lo * hi).sqrt();
        (d, n) = wall(3.0, times);
        let f = share(&d);
        if (0.4..0.6).contains(&f) {
            break;
        }
        if f > 0.5 {
            lo = times;
        } else {
            hi = times;
        }
    }
    let frac = share(&d);
    eprintln!("half the pixels drop at {times:.2} × the threshold's reflectance: {frac:.2}");
    assert!(
        (0.4..0.6).contains(&frac) && (0.5..4.0).contains(&times),
        "half the pixels drop near the threshold: {frac:.2} at {times:.2}×"
    );
    // Scattered: a dropped pixel's right neighbour drops about as often as any pixel does
    // (the noise of each pixel is its own), not nearly always as in a block.
    let n = n as usize;
    let (mut pairs, mut both) = (0, 0);
    for y in 0..n {
        for x in 0..n - 1 {
            if d[y * n + x] {
                pairs += 1;
                both += usize::from(d[y * n + x + 1]);
            }
        }
    }
    let given = both as f64 / pairs as f64;
    assert!(
        (given - frac).abs() < 0.15,
        "a dropped pixel's neighbour drops with {given:.2}, any pixel with {frac:.2}"
    );
    let (bright, _) = wall(3.0, 3.0 * times);
    let (dark, _) = wall(3.0, times / 3.0);
    assert!(
        share(&bright) < 0.02,
        "3× brighter: measured, {:.3}",
        share(&bright)
    );
    assert!(share(&dark) > 0.98, "3× darker: gone, {:.3}", share(&dark));
}
