//! TUIO 1.1 cursors over UDP: what any TUIO client (reacTIVision's, TUIO.js, libTUIO, …)
//! understands as fingers on a screen.
//!
//! Every frame becomes one OSC bundle on the `/tuio/2Dcur` profile:
//! `source vts@HOST`, `alive s…`, one `set s x y X Y m` per cursor, then `fseq f`. A
//! cursor's session id is new each time a finger starts touching and is never reused;
//! `x, y` are the tracker's normalised screen coordinates (0..1 from the top-left, as the
//! user sees the screen), clamped to the screen; `X, Y` their velocity in screen widths and
//! heights per second, `m` the change of speed per second. A touch's first `set` is at its
//! touch-down position (from before the push, as the tracker's `TouchDown` event gives it),
//! so a client's tap lands where the finger pointed.
//!
//! Hovering fingers are sent as [`HoverMode`] says: not at all (the default); on
//! `/tuio/25Dcur` with `z` = the fingertip's distance to the touch plane in units of the
//! gap between the planes (1 at the hover plane, 0 at the touch plane), which 2D clients
//! ignore; or as 2D cursors, for clients that only need a pointer.
//!
//! Encoding is by `rosc`; [`TuioEncoder`] is pure (frames in, bytes out) and [`TuioSender`]
//! sends its bundles from a UDP socket.

use std::collections::HashMap;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::str::FromStr;

use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};
use vts_tracker::{EventKind, Output, TouchState};

use crate::HarnessError;

/// Where TUIO goes unless told otherwise (the TUIO default port).
pub const DEFAULT_ADDR: &str = "127.0.0.1:3333";

/// What hovering fingers become (`--tuio-hover off | 25d | 2d`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum HoverMode {
    /// Nothing: only touching fingers are cursors.
    #[default]
    Off,
    /// `/tuio/25Dcur` cursors with the distance to the touch plane as `z`.
    #[value(name = "25d")]
    Cursor25d,
    /// `/tuio/2Dcur` cursors, as if touching (a pointer for hover-only clients).
    #[value(name = "2d")]
    Cursor2d,
}

impl FromStr for HoverMode {
    type Err = HarnessError;

    /// The names `--tuio-hover` takes (one list: the `clap::ValueEnum` derive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::live::source::value_enum(s, "--tuio-hover")
    }
}

#[derive(Debug, Clone, Copy)]
struct Session {
    id: i32,
    pos: [f32; 2],
    vel: [f32; 2],
    time_s: f64,
}

/// One cursor's `set` message.
#[derive(Debug, Clone, Copy)]
struct CursorSet {
    id: i32,
    pos: [f32; 2],
    z: f32,
    vel: [f32; 2],
    accel: f32,
}

/// One profile's cursors (2D or 2.5D): their sessions by hand id.
#[derive(Debug, Default)]
struct Profile {
    sessions: HashMap<u32, Session>,
}

impl Profile {
    /// Updates the sessions to `cursors` (hand id, position, z) and returns the `set`
    /// arguments per cursor.
    fn update(
        &mut self,
        cursors: &[(u32, [f32; 2], f32)],
        time_s: f64,
        next_id: &mut i32,
    ) -> Vec<CursorSet> {
        self.sessions
            .retain(|hand, _| cursors.iter().any(|(h, ..)| h == hand));
        cursors
            .iter()
            .map(|&(hand, pos, z)| {
                let s = self.sessions.entry(hand).or_insert_with(|| {
                    *next_id += 1;
                    Session {
                        id: *next_id,
                        pos,
                        vel: [0.0; 2],
                        time_s,
                    }
                });
                let dt = (time_s - s.time_s) as f32;
                let (vel, accel) = if dt > 0.0 {
                    let v = [(pos[0] - s.pos[0]) / dt, (pos[1] - s.pos[1]) / dt];
                    let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
                    let old = (s.vel[0] * s.vel[0] + s.vel[1] * s.vel[1]).sqrt();
                    (v, (speed - old) / dt)
                } else {
                    (s.vel, 0.0)
                };
                *s = Session {
                    id: s.id,
                    pos,
                    vel,
                    time_s,
                };
                CursorSet {
                    id: s.id,
                    pos,
                    z,
                    vel,
                    accel,
                }
            })
            .collect()
    }
}

/// Turns tracker outputs into TUIO bundles (see the module docs).
#[derive(Debug)]
pub struct TuioEncoder {
    source: String,
    hover: HoverMode,
    plane_gap_mm: f32,
    cur2d: Profile,
    cur25d: Profile,
    next_session: i32,
    fseq: i32,
}

fn clamp01(p: [f32; 2]) -> [f32; 2] {
    [p[0].clamp(0.0, 1.0), p[1].clamp(0.0, 1.0)]
}

impl TuioEncoder {
    /// An encoder naming itself `source` (TUIO's `name@address`), for planes `plane_gap_mm`
    /// apart.
    pub fn new(source: &str, hover: HoverMode, plane_gap_mm: f32) -> Self {
        Self {
            source: source.into(),
            hover,
            plane_gap_mm: plane_gap_mm.max(1.0),
            cur2d: Profile::default(),
            cur25d: Profile::default(),
            next_session: 0,
            fseq: 0,
        }
    }

    /// The bundles for one frame: `/tuio/2Dcur`, then `/tuio/25Dcur` when hover goes there.
    pub fn encode(&mut self, o: &Output) -> Result<Vec<Vec<u8>>, HarnessError> {
        self.fseq += 1;
        let down_at = |hand: u32| {
            o.events
                .iter()
                .find(|e| e.hand == hand && e.kind == EventKind::TouchDown)
                .map(|e| e.screen)
        };
        let touching = |h: &vts_tracker::HandOutput| h.state == TouchState::Touch;
        let hovering = |h: &vts_tracker::HandOutput| h.state == TouchState::Hover;
        let mut c2: Vec<(u32, [f32; 2], f32)> = o
            .hands
            .iter()
            .filter(|h| touching(h) || (self.hover == HoverMode::Cursor2d && hovering(h)))
            .map(|h| {
                let at = down_at(h.id).unwrap_or(h.screen);
                (h.id, clamp01(at), 0.0)
            })
            .collect();
        c2.sort_by_key(|c| c.0);
        let sets2 = self.cur2d.update(&c2, o.time_s, &mut self.next_session);
        let mut out = vec![self.bundle("/tuio/2Dcur", &sets2, false)?];
        if self.hover == HoverMode::Cursor25d {
            let gap = self.plane_gap_mm;
            let mut c25: Vec<(u32, [f32; 2], f32)> = o
                .hands
                .iter()
                .filter(|h| touching(h) || hovering(h))
                .map(|h| {
                    let z = (h.plane_distance_mm[1] / gap).clamp(0.0, 1.0);
                    (h.id, clamp01(h.screen), z)
                })
                .collect();
            c25.sort_by_key(|c| c.0);
            let sets = self.cur25d.update(&c25, o.time_s, &mut self.next_session);
            out.push(self.bundle("/tuio/25Dcur", &sets, true)?);
        }
        Ok(out)
    }

    fn bundle(
        &self,
        addr: &str,
        sets: &[CursorSet],
        with_z: bool,
    ) -> Result<Vec<u8>, HarnessError> {
        let msg = |args: Vec<OscType>| {
            OscPacket::Message(OscMessage {
                addr: addr.into(),
                args,
            })
        };
        let mut content = vec![
            msg(vec!["source".into(), self.source.clone().into()]),
            msg(std::iter::once(OscType::from("alive"))
                .chain(sets.iter().map(|s| OscType::Int(s.id)))
                .collect()),
        ];
        for c in sets {
            let (p, v) = (c.pos, c.vel);
            let mut args = vec!["set".into(), OscType::Int(c.id), p[0].into(), p[1].into()];
            if with_z {
                args.push(c.z.into());
            }
            args.extend([OscType::Float(v[0]), OscType::Float(v[1])]);
            if with_z {
                args.push(OscType::Float(0.0)); // Z velocity: not estimated
            }
            args.push(OscType::Float(c.accel));
            content.push(msg(args));
        }
        content.push(msg(vec!["fseq".into(), OscType::Int(self.fseq)]));
        let b = OscPacket::Bundle(OscBundle {
            timetag: OscTime::from((0, 1)), // "immediately"
            content,
        });
        rosc::encoder::encode(&b).map_err(|e| HarnessError::Output {
            output: "tuio".into(),
            message: format!("OSC encoding failed: {e}"),
        })
    }
}

/// Sends TUIO bundles to one address over UDP.
#[derive(Debug)]
pub struct TuioSender {
    socket: UdpSocket,
    target: SocketAddr,
    encoder: TuioEncoder,
}

/// Where a sender to `target` binds: the loopback address when it sends to loopback (then
/// no other host can reach the socket), any address of the family otherwise.
pub fn bind_address(target: &SocketAddr) -> SocketAddr {
    use std::net::{IpAddr, Ipv4Addr, Ipv6Addr};
    let ip = match (target.ip().is_loopback(), target.is_ipv4()) {
        (true, true) => IpAddr::V4(Ipv4Addr::LOCALHOST),
        (true, false) => IpAddr::V6(Ipv6Addr::LOCALHOST),
        (false, true) => IpAddr::V4(Ipv4Addr::UNSPECIFIED),
        (false, false) => IpAddr::V6(Ipv6Addr::UNSPECIFIED),
    };
    SocketAddr::new(ip, 0)
}

impl TuioSender {
    /// A sender to `addr` (`HOST:PORT`).
    pub fn new(addr: &str, hover: HoverMode, plane_gap_mm: f32) -> Result<Self, HarnessError> {
        let bad = |message: String| HarnessError::Usage {
            what: "--tuio",
            value: addr.into(),
            message,
        };
        let target = addr
            .to_socket_addrs()
            .map_err(|e| bad(format!("{e}; expected HOST:PORT, e.g. {DEFAULT_ADDR}")))?
            .next()
            .ok_or_else(|| bad("resolves to no address".into()))?;
        let socket = UdpSocket::bind(bind_address(&target)).map_err(|e| HarnessError::Output {
            output: format!("tuio {addr}"),
            message: format!("cannot open a UDP socket: {e}"),
        })?;
        let host = std::env::var("HOSTNAME").unwrap_or_else(|_| "localhost".into());
        Ok(Self {
            socket,
            target,
            encoder: TuioEncoder::new(&format!("vts@{host}"), hover, plane_gap_mm),
        })
    }

    /// Sends one frame's bundles.
    pub fn send(&mut self, o: &Output) -> Result<(), HarnessError> {
        for b in self.encoder.encode(o)? {
            if let Err(e) = self.socket.send_to(&b, self.target) {
                // Nobody listening is normal for UDP (ECONNREFUSED from an ICMP reply).
                if e.kind() != std::io::ErrorKind::ConnectionRefused {
                    return Err(HarnessError::Output {
                        output: format!("tuio {}", self.target),
                        message: e.to_string(),
                    });
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::fixtures::{hand, touch_down};
    use vts_tracker::{Event, HandOutput};

    fn frame(n: u64, hands: Vec<HandOutput>, events: Vec<Event>) -> Output {
        Output {
            frame: n,
            time_s: n as f64 / 30.0,
            body_mm: None,
            hands,
            events,
        }
    }

    /// The messages of a bundle as (address, args).
    fn decode(bytes: &[u8]) -> Vec<(String, Vec<OscType>)> {
        let (_, p) = rosc::decoder::decode_udp(bytes).expect("OSC");
        let OscPacket::Bundle(b) = p else {
            panic!("expected a bundle")
        };
        b.content
            .into_iter()
            .map(|m| match m {
                OscPacket::Message(m) => (m.addr, m.args),
                OscPacket::Bundle(_) => panic!("nested bundle"),
            })
            .collect()
    }

    fn cmd(args: &[OscType]) -> &str {
        match &args[0] {
            OscType::String(s) => s,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_touch_is_a_session_from_down_to_up_and_the_bundle_has_tuio_order() {
        let mut enc = TuioEncoder::new("vts@test", HoverMode::Off, 100.0);
        let frames = [
            frame(0, vec![hand(1, TouchState::Hover, [0.5, 0.5])], vec![]),
            frame(
                1,
                vec![hand(1, TouchState::Touch, [0.52, 0.5])],
                vec![touch_down(1, [0.5, 0.49])],
            ),
            frame(2, vec![hand(1, TouchState::Touch, [0.55, 0.5])], vec![]),
            frame(3, vec![hand(1, TouchState::Hover, [0.55, 0.5])], vec![]),
            frame(4, vec![hand(1, TouchState::Touch, [0.2, 1.7])], vec![]),
        ];
        let b: Vec<_> = frames
            .iter()
            .map(|f| decode(&enc.encode(f).expect("encode")[0]))
            .collect();
        // Source, alive, sets, fseq, all on /tuio/2Dcur.
        for (i, msgs) in b.iter().enumerate() {
            assert!(msgs.iter().all(|(a, _)| a == "/tuio/2Dcur"));
            assert_eq!(cmd(&msgs[0].1), "source");
            assert_eq!(cmd(&msgs[1].1), "alive");
            let last = &msgs[msgs.len() - 1].1;
            assert_eq!((cmd(last), &last[1]), ("fseq", &OscType::Int(i as i32 + 1)));
        }
        // Hover alone: nobody alive.
        assert_eq!(b[0][1].1.len(), 1);
        // The touch starts at the touch-down position, not the current one.
        assert_eq!(
            b[1][2].1[..4],
            [
                OscType::from("set"),
                OscType::Int(1),
                0.5f32.into(),
                0.49f32.into()
            ]
        );
        // Then follows the finger, with a velocity in screens per second (0.05 in 1/30 s).
        let OscType::Float(vx) = b[2][2].1[4] else {
            panic!()
        };
        assert!((vx - 1.5).abs() < 1e-3, "{vx}");
        // Released, then a new touch is a new session, clamped to the screen.
        assert_eq!(b[3][1].1.len(), 1);
        assert_eq!(
            b[4][2].1[..4],
            [
                OscType::from("set"),
                OscType::Int(2),
                0.2f32.into(),
                1.0f32.into()
            ]
        );
    }

    #[test]
    fn hover_goes_where_it_is_configured() {
        let f = frame(
            0,
            vec![
                hand(1, TouchState::Hover, [0.3, 0.3]),
                hand(2, TouchState::Touch, [0.7, 0.7]),
                hand(3, TouchState::Away, [0.1, 0.1]),
            ],
            vec![],
        );
        let alive = |msgs: &[(String, Vec<OscType>)]| msgs[1].1.len() - 1;
        let mut off = TuioEncoder::new("s", HoverMode::Off, 100.0);
        let b = off.encode(&f).expect("encode");
        assert_eq!((b.len(), alive(&decode(&b[0]))), (1, 1));
        let mut d2 = TuioEncoder::new("s", HoverMode::Cursor2d, 100.0);
        assert_eq!(alive(&decode(&d2.encode(&f).expect("encode")[0])), 2);
        let mut d25 = TuioEncoder::new("s", HoverMode::Cursor25d, 100.0);
        let b = d25.encode(&f).expect("encode");
        let m25 = decode(&b[1]);
        assert_eq!(alive(&decode(&b[0])), 1);
        assert!(m25.iter().all(|(a, _)| a == "/tuio/25Dcur"));
        assert_eq!(alive(&m25), 2);
        // set s x y z X Y Z m, z = 40 mm over a 100 mm gap.
        assert_eq!(m25[2].1.len(), 9);
        assert_eq!(m25[2].1[4], OscType::Float(0.4));
        // Sessions never repeat across the profiles.
        let ids: Vec<_> = [&decode(&b[0])[2].1[1], &m25[2].1[1], &m25[3].1[1]]
            .into_iter()
            .cloned()
            .collect();
        assert!(
            ids[0] != ids[1] && ids[0] != ids[2] && ids[1] != ids[2],
            "{ids:?}"
        );
        let e = "hover"
            .parse::<HoverMode>()
            .expect_err("not a mode")
            .to_string();
        assert!(e.contains("\"hover\"") && e.contains("off, 25d, 2d"), "{e}");
        assert_eq!(
            "25d".parse::<HoverMode>().expect("25d"),
            HoverMode::Cursor25d
        );
    }

    #[test]
    fn bundles_arrive_on_a_loopback_socket() {
        let rx = UdpSocket::bind("127.0.0.1:0").expect("bind");
        rx.set_read_timeout(Some(std::time::Duration::from_secs(5)))
            .expect("timeout");
        let addr = rx.local_addr().expect("addr").to_string();
        let mut tx = TuioSender::new(&addr, HoverMode::Off, 100.0).expect("sender");
        // Sending to loopback, the socket is reachable from this host only.
        assert!(tx.socket.local_addr().expect("local").ip().is_loopback());
        let f = frame(0, vec![hand(4, TouchState::Touch, [0.25, 0.75])], vec![]);
        tx.send(&f).expect("send");
        let mut buf = [0u8; 1536];
        let n = rx.recv(&mut buf).expect("recv");
        let msgs = decode(&buf[..n]);
        assert_eq!(msgs[1].1, [OscType::from("alive"), OscType::Int(1)]);
        assert!(TuioSender::new("no-port", HoverMode::Off, 100.0).is_err());
        let remote: SocketAddr = "192.0.2.7:3333".parse().expect("addr");
        assert!(bind_address(&remote).ip().is_unspecified());
        let v6: SocketAddr = "[::1]:3333".parse().expect("addr");
        assert!(bind_address(&v6).ip().is_loopback());
    }
}
