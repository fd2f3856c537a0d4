//! `vts import png` and `vts import mcap`: recordings from depth frames vts did not write.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// What `vts import` reads.
#[derive(clap::Subcommand)]
pub enum ImportFrom {
    /// A folder of 16-bit depth PNGs (ordered by the number in their names), with the
    /// camera's intrinsics and depth unit.
    Png {
        /// The folder of depth PNGs.
        dir: PathBuf,
        /// The recording to write.
        #[arg(long)]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Millimetres one count of the PNGs stands for (1 for mm, 0.125 for an SR305).
        #[arg(long)]
        unit_mm: f64,
        #[command(flatten)]
        intrinsics: IntrinsicsArgs,
        /// Frame rate, frames per second (frame i is stamped i / fps).
        #[arg(long, default_value_t = 30.0)]
        fps: f32,
        /// What a sample measures: `z` (most depth images) or `radial` (distance along the ray).
        #[arg(long, value_enum, default_value = "z")]
        kind: KindArg,
        /// A folder of amplitude (IR) PNGs named as the depth PNGs.
        #[arg(long)]
        amplitude: Option<PathBuf>,
        /// A name for the camera, recorded in the sidecar.
        #[arg(long, default_value = "imported")]
        profile: String,
    },
    /// A ROS 2 bag in MCAP: the depth topic's sensor_msgs/msg/Image (16UC1 mm or 32FC1 m)
    /// with the intrinsics of its sensor_msgs/msg/CameraInfo; without --topic, lists the
    /// bag's topics.
    Mcap {
        /// The bag (`.mcap`).
        bag: PathBuf,
        /// The depth image topic.
        #[arg(long, requires = "out")]
        topic: Option<String>,
        /// The CameraInfo topic (default: the depth topic's sibling `camera_info`, else the
        /// bag's only CameraInfo topic).
        #[arg(long)]
        info_topic: Option<String>,
        /// An IR / amplitude image topic (mono16, 16UC1, mono8), stamped as the depth.
        #[arg(long)]
        amplitude_topic: Option<String>,
        /// The recording to write.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Intrinsics instead of the bag's CameraInfo.
        #[command(flatten)]
        intrinsics: IntrinsicsArgs,
        /// A name for the camera, recorded in the sidecar.
        #[arg(long, default_value = "ros2")]
        profile: String,
    },
}

/// The camera's intrinsics on the command line.
#[derive(clap::Args)]
pub struct IntrinsicsArgs {
    /// A JSON file with fx, fy, cx, cy (pixels) and optionally distortion {k1, k2, p1,
    /// p2, k3}, alone or under an "intrinsics" key; or give --fx --fy --cx --cy.
    #[arg(long, conflicts_with_all = ["fx", "fy", "cx", "cy"])]
    intrinsics: Option<PathBuf>,
    /// Focal length along x, pixels.
    #[arg(long, requires_all = ["fy", "cx", "cy"])]
    fx: Option<f32>,
    /// Focal length along y, pixels.
    #[arg(long, requires_all = ["fx", "cx", "cy"])]
    fy: Option<f32>,
    /// Principal point x, pixels.
    #[arg(long, requires_all = ["fx", "fy", "cy"])]
    cx: Option<f32>,
    /// Principal point y, pixels.
    #[arg(long, requires_all = ["fx", "fy", "cx"])]
    cy: Option<f32>,
}

impl IntrinsicsArgs {
    /// What was given, if anything.
    fn given(self) -> Option<vts::import::IntrinsicsFrom> {
        match (self.intrinsics, self.fx, self.fy, self.cx, self.cy) {
            (Some(file), ..) => Some(vts::import::IntrinsicsFrom::File(file)),
            (None, Some(fx), Some(fy), Some(cx), Some(cy)) => {
                Some(vts::import::IntrinsicsFrom::Given(vts_camera::Intrinsics {
                    fx,
                    fy,
                    cx,
                    cy,
                    distortion: Default::default(),
                }))
            }
            _ => None,
        }
    }
}

/// `--kind`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum KindArg {
    /// The z coordinate.
    Z,
    /// The distance along the pixel's ray.
    Radial,
}

/// `vts import mcap BAG` without `--topic`: the bag's topics, then an error asking for one.
fn list_bag_topics(bag: &Path) -> anyhow::Result<()> {
    let topics = vts::import::mcap::topics(bag)?;
    println!("| topic | type | encoding | messages | depth? |\n|---|---|---|---|---|");
    for t in &topics {
        println!(
            "| {} | {} | {} | {} | {} |",
            t.name,
            t.message_type,
            t.encoding,
            t.messages,
            if t.is_image() { "image" } else { "" }
        );
    }
    anyhow::bail!(
        "{}: no --topic given: choose the depth image topic above (--topic T --out REC)",
        bag.display()
    )
}

/// `vts import`.
pub fn import(from: ImportFrom) -> anyhow::Result<()> {
    let (r, from, unit) = match from {
        ImportFrom::Png {
            dir,
            out,
            force,
            unit_mm,
            intrinsics,
            fps,
            kind,
            amplitude,
            profile,
        } => {
            let Some(intrinsics) = intrinsics.given() else {
                anyhow::bail!("give --intrinsics FILE or all of --fx --fy --cx --cy");
            };
            let folder = vts::import::PngFolder {
                depth_dir: dir.clone(),
                amplitude_dir: amplitude,
                intrinsics,
                unit_mm,
                fps,
                kind: match kind {
                    KindArg::Z => vts_camera::DepthKind::Z,
                    KindArg::Radial => vts_camera::DepthKind::Radial,
                },
                profile,
            };
            let r =
                vts::import::import_png_folder(&folder, &out, vts::output::Replace::forced(force))
                    .with_context(|| format!("importing {}", dir.display()))?;
            (r, dir, format!("--unit-mm {unit_mm}"))
        }
        ImportFrom::Mcap {
            bag,
            topic,
            info_topic,
            amplitude_topic,
            out,
            force,
            intrinsics,
            profile,
        } => {
            let (Some(topic), Some(out)) = (topic, out) else {
                return list_bag_topics(&bag);
            };
            let b = vts::import::mcap::McapBag {
                bag: bag.clone(),
                topic,
                info_topic,
                amplitude_topic,
                intrinsics: intrinsics.given(),
                profile,
            };
            let r = vts::import::mcap::import_mcap(&b, &out, vts::output::Replace::forced(force))
                .with_context(|| format!("importing {}", bag.display()))?;
            (r, bag, "mm (REP 118) for 16UC1".to_owned())
        }
    };
    println!(
        "imported {} frames from {} into {}",
        r.frames,
        from.display(),
        r.path.display()
    );
    match r.median_depth_m {
        Some(m) => println!(
            "the first frame's median depth is {m:.3} m with {unit}: if the scene was not about \
             that far from the camera, the unit is wrong"
        ),
        None => eprintln!("warning: the first frame has no valid sample"),
    }
    Ok(())
}
