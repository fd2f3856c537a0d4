//! `vts calibrate`: touch planes for a real setup from a capture of the empty surface.

use std::path::PathBuf;

use anyhow::Context;

/// `vts calibrate`'s options.
#[derive(clap::Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    pub source: super::live::SourceArgs,
    /// Frames to capture (their per-pixel median is the surface).
    #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().frames)]
    pub frames: usize,
    /// The settings file to write (for `--config` of `vts track` and `vts live`).
    #[arg(long, default_value = "planes.toml")]
    pub out: PathBuf,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    /// The touch plane's distance in front of the surface, mm (a finger resting on it
    /// measures about 15 mm in front).
    #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().touch_mm)]
    pub touch_mm: f32,
    /// The hover plane's distance in front of the surface, mm.
    #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().hover_mm)]
    pub hover_mm: f32,
    /// Largest distance of a point from the surface to count as on it, mm.
    #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().inlier_mm)]
    pub inlier_mm: f32,
    /// The part of the image the surface fills: `X,Y,WIDTH,HEIGHT` pixels (all of it
    /// when omitted).
    #[arg(long, value_parser = parse_roi)]
    pub roi: Option<[u32; 4]>,
}

/// `vts calibrate`.
pub fn calibrate(a: CalibrateArgs) -> anyhow::Result<()> {
    let opts = &vts::calibrate::CalibrateOptions {
        frames: a.frames,
        touch_mm: a.touch_mm,
        hover_mm: a.hover_mm,
        inlier_mm: a.inlier_mm,
        roi: a.roi,
    };
    let (out, force) = (a.out.as_path(), a.force);
    let (spec, options) = a.source.parse()?;
    let replace = vts::output::Replace::forced(force);
    // Before a camera is opened: a refused --out should not wait for one.
    vts_camera::output::check_file_target(out, replace, vts::calibrate::is_calibration)?;
    let opened = vts::live::source::open(&spec, &options, &Default::default())
        .with_context(|| format!("opening --source {spec}"))?;
    let mut src = opened.source;
    let c = vts::calibrate::calibrate(src.as_mut(), opts)
        .with_context(|| format!("calibrating from --source {spec}"))?;
    vts::calibrate::write_settings(out, &c, &format!("--source {spec}"), replace)?;
    let [x, y, z] = c.surface.normal;
    println!(
        "surface: normal ({x:.3}, {y:.3}, {z:.3}) facing the camera, {:.1} mm from it along \
         the normal, tilted {:.1}°; {} of {} points on it, RMS {:.2} mm over {} frames",
        -c.surface.offset_mm, c.tilt_deg, c.inliers, c.points, c.rms_mm, c.frames
    );
    println!(
        "touch plane {:.1} mm and hover plane {:.1} mm in front of it, samples within {:.1} mm \
         of it ignored; wrote {} (use it as --config)",
        opts.touch_mm,
        opts.hover_mm,
        c.clearance_mm,
        out.display()
    );
    Ok(())
}

/// `--roi X,Y,WIDTH,HEIGHT`.
fn parse_roi(s: &str) -> Result<[u32; 4], String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|p| p.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{s:?}: {e}; expected X,Y,WIDTH,HEIGHT in pixels"))?;
    match v[..] {
        [x, y, w, h] if w > 0 && h > 0 => Ok([x, y, w, h]),
        _ => Err(format!(
            "{s:?}: expected X,Y,WIDTH,HEIGHT in pixels, width and height > 0"
        )),
    }
}
