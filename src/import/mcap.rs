//! `vts import mcap`: a ROS 2 bag in MCAP made into a recording.
//!
//! The depth topic carries `sensor_msgs/msg/Image` in CDR: `16UC1` (or `mono16`) in mm, as
//! REP 118 has it, stored sample for sample; `32FC1` in m, rounded to whole mm (non-finite
//! and non-positive values, and depths beyond 65.535 m, are "no measurement"). Depth images
//! are z, not radial (REP 118). The intrinsics come from the first
//! `sensor_msgs/msg/CameraInfo` on the info topic (by default the depth topic's sibling
//! `camera_info`, else the bag's only CameraInfo topic): `k`'s fx, fy, cx, cy, divided by
//! the binning, and `plumb_bob` distortion (`rational_polynomial` when its extra terms are
//! 0); or from `--intrinsics` / `--fx ..`. Header stamps become the frames' timestamps and
//! must increase. An IR topic (`--amplitude-topic`, `mono16` / `16UC1` / `mono8`) becomes
//! the frames' amplitude, each image paired with the depth frame of the same header stamp.
//!
//! The bag is read twice, as a stream (chunks decompressed one at a time, zstd and lz4):
//! once for its topics, the camera info and the stamps, once to write the frames, so a bag
//! of any length takes the memory of one chunk and one frame. Everything is checked before
//! the recording is written, and a bag that fails halfway leaves nothing behind.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader};
use vts_camera::recording::{RecordingMeta, RecordingWriter};
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples, Distortion, Intrinsics};

use super::cdr::{CameraInfo, Image};
use super::{median_depth_of, read_intrinsics, Imported, IntrinsicsFrom};
use crate::output::Replace;
use crate::HarnessError;

/// The ROS 2 type of depth images.
pub const IMAGE_TYPE: &str = "sensor_msgs/msg/Image";
/// The ROS 2 type of camera calibrations.
pub const CAMERA_INFO_TYPE: &str = "sensor_msgs/msg/CameraInfo";

/// One `vts import mcap` run.
#[derive(Debug, Clone, PartialEq)]
pub struct McapBag {
    /// The bag.
    pub bag: PathBuf,
    /// The depth image topic.
    pub topic: String,
    /// The CameraInfo topic (`None`: the depth topic's sibling `camera_info`, else the
    /// bag's only one).
    pub info_topic: Option<String>,
    /// The IR / amplitude image topic (`mono16`, `16UC1` or `mono8`), each image stamped
    /// as its depth frame.
    pub amplitude_topic: Option<String>,
    /// Intrinsics given instead of a CameraInfo topic.
    pub intrinsics: Option<IntrinsicsFrom>,
    /// A name for the camera (the sidecar's `profile`).
    pub profile: String,
}

/// A topic of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topic {
    /// Its name.
    pub name: String,
    /// Its message type (the schema's name).
    pub message_type: String,
    /// Its message encoding (`cdr` for ROS 2).
    pub encoding: String,
    /// Messages on it.
    pub messages: u64,
}

impl Topic {
    /// Whether it can be the depth topic.
    pub fn is_image(&self) -> bool {
        self.message_type == IMAGE_TYPE && self.encoding == "cdr"
    }
}

fn bag_error(bag: &Path, at: impl Into<String>, message: impl Into<String>) -> HarnessError {
    HarnessError::Bag {
        path: bag.into(),
        at: at.into(),
        message: message.into(),
    }
}

/// Calls `each(topic, data)` for every message of `bag`, in file order, until it returns
/// `Ok(false)`; returns the topics seen.
fn for_each_message(
    bag: &Path,
    mut each: impl FnMut(&Topic, &[u8]) -> Result<bool, HarnessError>,
) -> Result<Vec<Topic>, HarnessError> {
    let mut file = std::fs::File::open(bag).map_err(|source| HarnessError::Io {
        path: bag.into(),
        source,
    })?;
    let not_mcap =
        |e: mcap::McapError| bag_error(bag, "reading", format!("{e}; expected an MCAP file"));
    let mut reader = LinearReader::new();
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut topics: BTreeMap<u16, Topic> = BTreeMap::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(not_mcap)? {
            LinearReadEvent::ReadRequest(need) => {
                let n = file
                    .read(reader.insert(need))
                    .map_err(|source| HarnessError::Io {
                        path: bag.into(),
                        source,
                    })?;
                reader.notify_read(n);
            }
            LinearReadEvent::Record { opcode, data } => {
                match mcap::parse_record(opcode, data).map_err(not_mcap)? {
                    Record::Schema { header, .. } => {
                        schemas.insert(header.id, header.name);
                    }
                    // The summary section repeats schemas and channels: keep the first.
                    Record::Channel(c) => {
                        let message_type = schemas.get(&c.schema_id).cloned().unwrap_or_default();
                        topics.entry(c.id).or_insert(Topic {
                            name: c.topic,
                            message_type,
                            encoding: c.message_encoding,
                            messages: 0,
                        });
                    }
                    Record::Message { header, data } => {
                        let Some(t) = topics.get_mut(&header.channel_id) else {
                            return Err(bag_error(
                                bag,
                                format!(
                                    "message {} of channel {}",
                                    header.sequence, header.channel_id
                                ),
                                "a message before its channel; expected a channel record first",
                            ));
                        };
                        t.messages += 1;
                        if !each(t, &data)? {
                            break;
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(topics.into_values().collect())
}

/// The topics of `bag`, with their types and message counts.
pub fn topics(bag: &Path) -> Result<Vec<Topic>, HarnessError> {
    for_each_message(bag, |_, _| Ok(true))
}

/// The intrinsics a CameraInfo gives for images of `width × height`.
pub fn intrinsics_from(info: &CameraInfo, width: u32, height: u32) -> Result<Intrinsics, String> {
    let [bx, by] = info.binning.map(|b| b.max(1));
    if info.width / bx != width || info.height / by != height {
        return Err(format!(
            "width × height = {} × {} (binning {bx} × {by}); expected the depth images' {width} × \
             {height}",
            info.width, info.height
        ));
    }
    let d = &info.d;
    let extra_terms = d
        .get(5..)
        .is_some_and(|rest| rest.iter().any(|&v| v != 0.0));
    let distortion = match info.distortion_model.as_str() {
        _ if d.iter().all(|&v| v == 0.0) => Distortion::default(),
        "plumb_bob" | "rational_polynomial" if !extra_terms => {
            let c = |i: usize| d.get(i).copied().unwrap_or(0.0) as f32;
            Distortion {
                k1: c(0),
                k2: c(1),
                p1: c(2),
                p2: c(3),
                k3: c(4),
            }
        }
        model => {
            return Err(format!(
                "distortion_model = {model:?} with d = {d:?}; expected plumb_bob (k1, k2, t1, t2, \
                 k3), or rational_polynomial without its k4..k6"
            ))
        }
    };
    let k = &info.k;
    Ok(Intrinsics {
        fx: (k[0] / bx as f64) as f32,
        fy: (k[4] / by as f64) as f32,
        cx: (k[2] / bx as f64) as f32,
        cy: (k[5] / by as f64) as f32,
        distortion,
    })
}

/// Checks that `img` holds `width × height` pixels of `size` bytes in rows of `step`.
fn check_size(img: &Image<'_>, size: usize) -> Result<(), String> {
    let (w, h, step) = (img.width as usize, img.height as usize, img.step as usize);
    if step < w * size || img.data.len() < step * h {
        return Err(format!(
            "step = {step} bytes and {} bytes of data for {w} × {h} pixels of {size} bytes; \
             expected step ≥ {} and step × height bytes",
            img.data.len(),
            w * size
        ));
    }
    Ok(())
}

/// The pixels of `img`, `size` bytes each, row by row.
fn pixels<'a>(img: &'a Image<'_>, size: usize) -> impl Iterator<Item = &'a [u8]> {
    let (w, h, step) = (img.width as usize, img.height as usize, img.step as usize);
    img.data
        .chunks(step)
        .take(h)
        .flat_map(move |row| row[..w * size].chunks_exact(size))
}

/// 16-bit samples in the image's byte order.
fn samples_16(img: &Image<'_>) -> Result<Vec<u16>, String> {
    check_size(img, 2)?;
    Ok(pixels(img, 2)
        .map(|p| {
            let b = [p[0], p[1]];
            if img.is_bigendian {
                u16::from_be_bytes(b)
            } else {
                u16::from_le_bytes(b)
            }
        })
        .collect())
}

/// The samples of a depth image, mm.
pub fn depth_mm(img: &Image<'_>) -> Result<Vec<u16>, String> {
    match img.encoding.as_str() {
        "16UC1" | "mono16" => samples_16(img),
        "32FC1" => {
            check_size(img, 4)?;
            Ok(pixels(img, 4)
                .map(|p| {
                    let b = [p[0], p[1], p[2], p[3]];
                    let m = if img.is_bigendian {
                        f32::from_be_bytes(b)
                    } else {
                        f32::from_le_bytes(b)
                    };
                    let mm = (m as f64 * 1000.0).round();
                    if m.is_finite() && mm > 0.0 && mm <= u16::MAX as f64 {
                        mm as u16
                    } else {
                        0
                    }
                })
                .collect())
        }
        other => Err(format!(
            "encoding = {other:?}; expected a depth image: 16UC1 (mm) or 32FC1 (m)"
        )),
    }
}

/// What the first pass found on the depth topic.
struct Scan {
    topics: Vec<Topic>,
    size: Option<(u32, u32, String)>,
    stamps: (f64, f64),
    frames: usize,
    info: Option<(String, CameraInfo)>,
}

fn scan(b: &McapBag) -> Result<Scan, HarnessError> {
    let sibling = match b.topic.rsplit_once('/') {
        Some((dir, _)) => format!("{dir}/camera_info"),
        None => "camera_info".into(),
    };
    let wanted_info = b.info_topic.clone();
    let mut size = None;
    let mut stamps = (f64::NAN, f64::NAN);
    let mut frames = 0usize;
    let mut infos: BTreeMap<String, CameraInfo> = BTreeMap::new();
    let topics = for_each_message(&b.bag, |t, data| {
        let at = || format!("message {} on {}", t.messages, t.name);
        if t.name == b.topic && t.is_image() {
            let img = Image::decode(data).map_err(|e| bag_error(&b.bag, at(), e.to_string()))?;
            let this = (img.width, img.height, img.encoding.clone());
            match &size {
                None => size = Some(this),
                Some(first) if *first != this => {
                    return Err(bag_error(
                        &b.bag,
                        at(),
                        format!(
                            "{} × {} {}; expected every image as the first: {} × {} {}",
                            this.0, this.1, this.2, first.0, first.1, first.2
                        ),
                    ))
                }
                Some(_) => {}
            }
            let t_s = img.header.stamp_s;
            if frames > 0 && t_s <= stamps.1 + 1e-6 {
                return Err(bag_error(
                    &b.bag,
                    at(),
                    format!(
                        "header.stamp = {t_s:.9} s after {:.9} s; expected stamps that \
                         increase (by more than 1 µs)",
                        stamps.1
                    ),
                ));
            }
            if frames == 0 {
                stamps.0 = t_s;
            }
            stamps.1 = t_s;
            frames += 1;
        } else if t.message_type == CAMERA_INFO_TYPE && !infos.contains_key(&t.name) {
            let info =
                CameraInfo::decode(data).map_err(|e| bag_error(&b.bag, at(), e.to_string()))?;
            infos.insert(t.name.clone(), info);
        }
        Ok(true)
    })?;
    let info = match wanted_info {
        Some(name) => infos.remove_entry(&name),
        None => infos
            .remove_entry(&sibling)
            .or_else(|| (infos.len() == 1).then(|| infos.pop_first()).flatten()),
    };
    Ok(Scan {
        topics,
        size,
        stamps,
        frames,
        info,
    })
}

/// Imports the depth topic of `b` into a recording at `out`.
pub fn import_mcap(b: &McapBag, out: &Path, replace: Replace) -> Result<Imported, HarnessError> {
    let s = scan(b)?;
    let names = |pick: &dyn Fn(&Topic) -> bool| {
        let v: Vec<&str> = s
            .topics
            .iter()
            .filter(|t| pick(t))
            .map(|t| t.name.as_str())
            .collect();
        if v.is_empty() {
            "none".to_owned()
        } else {
            v.join(", ")
        }
    };
    let Some((width, height, _)) = s.size.clone() else {
        return Err(bag_error(
            &b.bag,
            format!("--topic {}", b.topic),
            format!(
                "no {IMAGE_TYPE} messages on it; expected one of the bag's image topics: {}",
                names(&Topic::is_image)
            ),
        ));
    };
    if let Some(a) = &b.amplitude_topic {
        if !s.topics.iter().any(|t| &t.name == a && t.is_image()) {
            return Err(bag_error(
                &b.bag,
                format!("--amplitude-topic {a}"),
                format!(
                    "no {IMAGE_TYPE} topic of that name; expected one of the bag's image \
                     topics: {}",
                    names(&Topic::is_image)
                ),
            ));
        }
    }
    let intrinsics = match (&b.intrinsics, &s.info) {
        (Some(IntrinsicsFrom::File(p)), _) => read_intrinsics(p)?,
        (Some(IntrinsicsFrom::Given(k)), _) => *k,
        (None, Some((name, info))) => intrinsics_from(info, width, height)
            .map_err(|m| bag_error(&b.bag, format!("{name}: first {CAMERA_INFO_TYPE}"), m))?,
        (None, None) => {
            return Err(bag_error(
                &b.bag,
                b.info_topic
                    .as_deref()
                    .map_or("camera info".to_owned(), |t| format!("--info-topic {t}")),
                format!(
                    "no {CAMERA_INFO_TYPE} to take the intrinsics from; expected --info-topic \
                     (the bag's CameraInfo topics: {}) or --intrinsics / --fx --fy --cx --cy",
                    names(&|t: &Topic| t.message_type == CAMERA_INFO_TYPE)
                ),
            ))
        }
    };
    let span = s.stamps.1 - s.stamps.0;
    let fps = if s.frames > 1 && span > 0.0 {
        ((s.frames - 1) as f64 / span) as f32
    } else {
        30.0
    };
    let encoding_mm = DepthEncoding::Unit16 { unit_m: 0.001 };
    let meta = RecordingMeta::new(
        &b.profile,
        width,
        height,
        fps,
        intrinsics,
        DepthKind::Z,
        encoding_mm,
    );
    meta.validate(&b.bag)?;
    let mut writer = RecordingWriter::create(out, meta, replace)?;
    let mut pairing = Pairing::default();
    for_each_message(&b.bag, |t, data| {
        let is_depth = t.name == b.topic;
        if !(t.is_image() && (is_depth || b.amplitude_topic.as_deref() == Some(&t.name))) {
            return Ok(true);
        }
        let at = || format!("message {} on {}", t.messages, t.name);
        let img = Image::decode(data).map_err(|e| bag_error(&b.bag, at(), e.to_string()))?;
        if (img.width, img.height) != (width, height) {
            return Err(bag_error(
                &b.bag,
                at(),
                format!(
                    "{} × {}; expected the depth images' {width} × {height}",
                    img.width, img.height
                ),
            ));
        }
        let stamp = img.header.stamp_s;
        if is_depth {
            let samples = depth_mm(&img).map_err(|m| bag_error(&b.bag, at(), m))?;
            let mut f = DepthFrame::from_samples(
                width,
                height,
                encoding_mm,
                DepthKind::Z,
                DepthSamples::Unit16(samples),
            )?;
            f.timestamp_s = stamp;
            pairing.depth.push_back(f);
        } else {
            let ir = amplitude(&img).map_err(|m| bag_error(&b.bag, at(), m))?;
            pairing.amplitude.insert(stamp.to_bits(), ir);
        }
        pairing.write_ready(&mut writer, b.amplitude_topic.is_some())?;
        Ok(true)
    })?;
    if let Some(f) = pairing.depth.front() {
        return Err(bag_error(
            &b.bag,
            format!(
                "--amplitude-topic {}",
                b.amplitude_topic.as_deref().unwrap_or_default()
            ),
            format!(
                "no image with header.stamp = {:.9} s (depth frame {}); expected one for every \
                 depth frame, stamped as it",
                f.timestamp_s, pairing.written
            ),
        ));
    }
    Ok(Imported {
        path: writer.finish()?,
        frames: pairing.written as usize,
        median_depth_m: pairing.median,
    })
}

/// Depth frames waiting for their amplitude image (same header stamp), written in order.
#[derive(Default)]
struct Pairing {
    depth: std::collections::VecDeque<DepthFrame>,
    amplitude: BTreeMap<u64, Vec<u16>>,
    written: u64,
    median: Option<f64>,
}

impl Pairing {
    fn write_ready(
        &mut self,
        writer: &mut RecordingWriter,
        with_amplitude: bool,
    ) -> Result<(), HarnessError> {
        while let Some(f) = self.depth.front_mut() {
            if with_amplitude {
                let Some(ir) = self.amplitude.remove(&f.timestamp_s.to_bits()) else {
                    break;
                };
                f.set_amplitude(Some(ir))?;
            }
            let Some(mut f) = self.depth.pop_front() else {
                break;
            };
            f.sequence = self.written;
            if self.written == 0 {
                self.median = median_depth_of(&f);
            }
            writer.write(&f)?;
            self.written += 1;
        }
        Ok(())
    }
}

/// The samples of an IR / amplitude image (`mono16`, `16UC1`, `mono8`).
pub fn amplitude(img: &Image<'_>) -> Result<Vec<u16>, String> {
    match img.encoding.as_str() {
        "mono16" | "16UC1" => samples_16(img),
        "mono8" | "8UC1" => {
            check_size(img, 1)?;
            Ok(pixels(img, 1).map(|p| p[0] as u16).collect())
        }
        other => Err(format!(
            "encoding = {other:?}; expected an IR image: mono16, 16UC1 or mono8"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(model: &str, d: Vec<f64>) -> CameraInfo {
        CameraInfo {
            header: super::super::cdr::Header {
                stamp_s: 0.0,
                frame_id: String::new(),
            },
            height: 480,
            width: 640,
            distortion_model: model.into(),
            d,
            k: [500.0, 0.0, 320.0, 0.0, 501.0, 240.0, 0.0, 0.0, 1.0],
            binning: [0, 0],
        }
    }

    #[test]
    fn camera_info_gives_intrinsics_with_binning_and_plumb_bob() {
        let k = intrinsics_from(
            &info("plumb_bob", vec![0.1, -0.2, 0.001, 0.002, 0.05]),
            640,
            480,
        )
        .expect("intrinsics");
        assert_eq!((k.fx, k.fy, k.cx, k.cy), (500.0, 501.0, 320.0, 240.0));
        assert_eq!(k.distortion.k3, 0.05);
        let mut binned = info("", vec![]);
        binned.binning = [2, 2];
        let k = intrinsics_from(&binned, 320, 240).expect("binned");
        assert_eq!((k.fx, k.cx), (250.0, 160.0));
        let e = intrinsics_from(&info("equidistant", vec![0.1, 0.0, 0.0, 0.0]), 640, 480)
            .expect_err("fisheye");
        assert!(e.contains("equidistant"), "{e}");
        let e = intrinsics_from(&info("", vec![]), 320, 240).expect_err("size");
        assert!(e.contains("640 × 480"), "{e}");
    }

    #[test]
    fn float_metres_become_whole_millimetres_and_bad_values_none() {
        let px: Vec<u8> = [1.2344f32, f32::NAN, -1.0, 70.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let img = Image {
            header: super::super::cdr::Header {
                stamp_s: 0.0,
                frame_id: String::new(),
            },
            height: 1,
            width: 4,
            encoding: "32FC1".into(),
            is_bigendian: false,
            step: 16,
            data: &px,
        };
        assert_eq!(depth_mm(&img).expect("depth"), [1234, 0, 0, 0]);
        let rgb = Image {
            encoding: "rgb8".into(),
            ..img
        };
        assert!(depth_mm(&rgb).expect_err("rgb").contains("16UC1"));
    }
}
