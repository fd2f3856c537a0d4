//! ROS 2 messages from their CDR bytes: `sensor_msgs/msg/Image` and
//! `sensor_msgs/msg/CameraInfo`.
//!
//! ROS 2 serialises messages as OMG CDR (XCDR version 1, the encoding of `rmw_fastrtps`
//! and `rmw_cyclonedds`, and of bags' `message_encoding = "cdr"`): a 4-byte encapsulation
//! header (`00 01`: little-endian, `00 00`: big-endian, then two option bytes), then the
//! fields in order, each primitive aligned to its own size counted from the end of the
//! header; a string is a `u32` length including its NUL, the bytes and the NUL; a sequence
//! a `u32` count then its elements; a fixed array its elements only. The field lists are
//! those of the message definitions in `sensor_msgs` (ROS 2 Humble and later, unchanged
//! since Foxy).

/// Why a message did not decode: the field and what was wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CdrError {
    /// The field being read (`header.frame_id`, `data`, ...).
    pub field: &'static str,
    /// What was wrong.
    pub message: String,
}

impl std::fmt::Display for CdrError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

/// A reader over one message's CDR bytes.
#[derive(Debug)]
pub struct Cdr<'a> {
    body: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> Cdr<'a> {
    /// The reader after the encapsulation header.
    pub fn new(bytes: &'a [u8]) -> Result<Self, CdrError> {
        let bad = |message: String| CdrError {
            field: "encapsulation",
            message,
        };
        let header = bytes
            .get(..4)
            .ok_or_else(|| bad(format!("{} bytes; expected a 4-byte header", bytes.len())))?;
        let little = match (header[0], header[1]) {
            (0, 1) => true,
            (0, 0) => false,
            (a, b) => {
                return Err(bad(format!(
                    "{a:02x} {b:02x}; expected plain CDR (00 01 little-endian or 00 00 \
                     big-endian)"
                )))
            }
        };
        Ok(Self {
            body: &bytes[4..],
            pos: 0,
            little,
        })
    }

    fn take(&mut self, field: &'static str, n: usize, align: usize) -> Result<&'a [u8], CdrError> {
        let start = self.pos.div_ceil(align) * align;
        let end = start.checked_add(n).filter(|&e| e <= self.body.len());
        let Some(end) = end else {
            return Err(CdrError {
                field,
                message: format!(
                    "{n} bytes at offset {start} of a {}-byte message; it ends early",
                    self.body.len()
                ),
            });
        };
        self.pos = end;
        Ok(&self.body[start..end])
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], CdrError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(field, N, N)?);
        if !self.little {
            a.reverse();
        }
        Ok(a)
    }

    /// A `uint8` / `bool`.
    pub fn u8(&mut self, field: &'static str) -> Result<u8, CdrError> {
        Ok(self.take(field, 1, 1)?[0])
    }

    /// A `uint32`.
    pub fn u32(&mut self, field: &'static str) -> Result<u32, CdrError> {
        self.array(field).map(u32::from_le_bytes)
    }

    /// An `int32`.
    pub fn i32(&mut self, field: &'static str) -> Result<i32, CdrError> {
        self.array(field).map(i32::from_le_bytes)
    }

    /// A `float64`.
    pub fn f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        self.array(field).map(f64::from_le_bytes)
    }

    /// A `string`.
    pub fn string(&mut self, field: &'static str) -> Result<String, CdrError> {
        let n = self.u32(field)? as usize;
        let bytes = self.take(field, n, 1)?;
        let text = bytes.strip_suffix(&[0]).unwrap_or(bytes);
        String::from_utf8(text.to_vec()).map_err(|e| CdrError {
            field,
            message: format!("not UTF-8: {e}"),
        })
    }

    /// A `uint8[]` sequence, borrowed.
    pub fn bytes(&mut self, field: &'static str) -> Result<&'a [u8], CdrError> {
        let n = self.u32(field)? as usize;
        self.take(field, n, 1)
    }

    /// A `float64[]` sequence.
    pub fn f64_seq(&mut self, field: &'static str) -> Result<Vec<f64>, CdrError> {
        let n = self.u32(field)? as usize;
        if n > self.body.len() / 8 {
            return Err(CdrError {
                field,
                message: format!("{n} elements in a {}-byte message", self.body.len()),
            });
        }
        (0..n).map(|_| self.f64(field)).collect()
    }

    /// A `float64[N]` array.
    pub fn f64_array<const N: usize>(&mut self, field: &'static str) -> Result<[f64; N], CdrError> {
        let mut a = [0.0; N];
        for v in &mut a {
            *v = self.f64(field)?;
        }
        Ok(a)
    }
}

/// `std_msgs/msg/Header`: the stamp, s since the epoch, and the frame id.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// `stamp.sec` + `stamp.nanosec`, s.
    pub stamp_s: f64,
    /// `frame_id`.
    pub frame_id: String,
}

fn header(c: &mut Cdr<'_>) -> Result<Header, CdrError> {
    let sec = c.i32("header.stamp.sec")?;
    let nanosec = c.u32("header.stamp.nanosec")?;
    Ok(Header {
        stamp_s: sec as f64 + nanosec as f64 * 1e-9,
        frame_id: c.string("header.frame_id")?,
    })
}

/// `sensor_msgs/msg/Image`, its pixel data borrowed.
#[derive(Debug, Clone, PartialEq)]
pub struct Image<'a> {
    /// The header.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// The pixel encoding (`16UC1`, `32FC1`, `mono16`, ...).
    pub encoding: String,
    /// Whether multi-byte pixels are big-endian.
    pub is_bigendian: bool,
    /// Bytes per row.
    pub step: u32,
    /// The pixels, `step × height` bytes.
    pub data: &'a [u8],
}

impl<'a> Image<'a> {
    /// Decodes a CDR-serialised `sensor_msgs/msg/Image`.
    pub fn decode(bytes: &'a [u8]) -> Result<Self, CdrError> {
        let mut c = Cdr::new(bytes)?;
        Ok(Self {
            header: header(&mut c)?,
            height: c.u32("height")?,
            width: c.u32("width")?,
            encoding: c.string("encoding")?,
            is_bigendian: c.u8("is_bigendian")? != 0,
            step: c.u32("step")?,
            data: c.bytes("data")?,
        })
    }
}

/// `sensor_msgs/msg/CameraInfo`, the fields an import uses.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraInfo {
    /// The header.
    pub header: Header,
    /// Rows of the calibrated image.
    pub height: u32,
    /// Columns of the calibrated image.
    pub width: u32,
    /// `plumb_bob`, `rational_polynomial`, `equidistant`, or empty.
    pub distortion_model: String,
    /// The distortion coefficients (`plumb_bob`: k1, k2, t1, t2, k3).
    pub d: Vec<f64>,
    /// The intrinsic matrix, row-major: fx 0 cx / 0 fy cy / 0 0 1.
    pub k: [f64; 9],
    /// Binning (0 or 1: none).
    pub binning: [u32; 2],
}

impl CameraInfo {
    /// Decodes a CDR-serialised `sensor_msgs/msg/CameraInfo`.
    pub fn decode(bytes: &[u8]) -> Result<Self, CdrError> {
        let mut c = Cdr::new(bytes)?;
        let header = header(&mut c)?;
        let height = c.u32("height")?;
        let width = c.u32("width")?;
        let distortion_model = c.string("distortion_model")?;
        let d = c.f64_seq("d")?;
        let k = c.f64_array::<9>("k")?;
        let _r = c.f64_array::<9>("r")?;
        let _p = c.f64_array::<12>("p")?;
        let binning = [c.u32("binning_x")?, c.u32("binning_y")?];
        Ok(Self {
            header,
            height,
            width,
            distortion_model,
            d,
            k,
            binning,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-assembled little-endian CDR of an Image: 2×1, 16UC1, frame "cam".
    fn image_bytes() -> Vec<u8> {
        let mut b = vec![0, 1, 0, 0];
        b.extend(7i32.to_le_bytes()); // sec
        b.extend(500_000_000u32.to_le_bytes()); // nanosec
        b.extend(4u32.to_le_bytes());
        b.extend(b"cam\0");
        b.extend(1u32.to_le_bytes()); // height
        b.extend(2u32.to_le_bytes()); // width
        b.extend(6u32.to_le_bytes());
        b.extend(b"16UC1\0");
        b.push(0); // is_bigendian at offset 34; step aligned to 36
        b.push(0);
        b.extend(4u32.to_le_bytes()); // step
        b.extend(4u32.to_le_bytes()); // data length
        b.extend([0xe8, 0x03, 0xd0, 0x07]); // 1000, 2000
        b
    }

    #[test]
    fn an_image_decodes_with_its_alignment() {
        let b = image_bytes();
        let img = Image::decode(&b).expect("decode");
        assert_eq!(img.header.stamp_s, 7.5);
        assert_eq!(img.header.frame_id, "cam");
        assert_eq!((img.width, img.height, img.step), (2, 1, 4));
        assert_eq!(img.encoding, "16UC1");
        assert_eq!(img.data, [0xe8, 0x03, 0xd0, 0x07]);
    }

    #[test]
    fn a_cut_message_names_the_field_it_ended_in() {
        let b = image_bytes();
        let e = Image::decode(&b[..b.len() - 3]).expect_err("cut");
        assert_eq!(e.field, "data");
        let e = Image::decode(&[0, 1, 0]).expect_err("no header");
        assert_eq!(e.field, "encapsulation");
        let e = Image::decode(&[0, 2, 0, 0]).expect_err("parameter list");
        assert!(e.message.contains("plain CDR"), "{e}");
    }
}
