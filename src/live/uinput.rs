//! A Linux virtual pointer through uinput: [`super::pointer`]'s actions as an absolute
//! pointing device (`ABS_X`, `ABS_Y` over `0..=ABS_MAX`, `BTN_LEFT`), which the desktop
//! treats like a tablet mapped to the screen.
//!
//! Opening needs write access to `/dev/uinput`; [`access_error`] says what is missing.
//! The device itself is behind the cargo feature `uinput` (crate `evdev`).

use std::path::Path;

use crate::HarnessError;

/// The uinput control node.
pub const UINPUT: &str = "/dev/uinput";

/// The error for a `/dev/uinput` that cannot be opened for writing, saying what would fix it.
pub fn access_error(path: &Path, e: &std::io::Error) -> HarnessError {
    let p = path.display();
    let message = match e.kind() {
        std::io::ErrorKind::NotFound => {
            format!("{p} does not exist; load the uinput module (`sudo modprobe uinput`)")
        }
        std::io::ErrorKind::PermissionDenied => format!(
            "no write permission on {p}; the user needs write access to it, e.g. a udev rule \
             `KERNEL==\"uinput\", GROUP=\"input\", MODE=\"0660\"` and membership of group \
             `input` (then log in again)"
        ),
        _ => format!("cannot open {p} for writing: {e}"),
    };
    HarnessError::Output {
        output: "uinput".into(),
        message,
    }
}

/// Checks that `path` can be opened for writing, as creating a virtual device needs.
pub fn check_access(path: &Path) -> Result<(), HarnessError> {
    std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map(drop)
        .map_err(|e| access_error(path, &e))
}

#[cfg(feature = "uinput")]
pub use device::VirtualPointer;

#[cfg(feature = "uinput")]
mod device {
    use evdev::uinput::VirtualDevice;
    use evdev::{
        AbsInfo, AbsoluteAxisCode, AttributeSet, EventType, InputEvent, KeyCode, UinputAbsSetup,
    };

    use super::super::pointer::{PointerAction, PointerMapper, ABS_MAX};
    use super::*;

    /// The virtual pointer.
    pub struct VirtualPointer {
        device: VirtualDevice,
        mapper: PointerMapper,
        actions: Vec<PointerAction>,
        events: Vec<InputEvent>,
    }

    impl std::fmt::Debug for VirtualPointer {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.debug_struct("VirtualPointer")
                .field("pressed", &self.mapper.pressed())
                .finish_non_exhaustive()
        }
    }

    fn failed(e: std::io::Error) -> HarnessError {
        HarnessError::Output {
            output: "uinput".into(),
            message: e.to_string(),
        }
    }

    impl VirtualPointer {
        /// Creates the device "vts spatial touch".
        pub fn open() -> Result<Self, HarnessError> {
            check_access(Path::new(UINPUT))?;
            let axis = |code| UinputAbsSetup::new(code, AbsInfo::new(0, 0, ABS_MAX, 0, 0, 1));
            let keys = AttributeSet::from_iter([KeyCode::BTN_LEFT]);
            let device = VirtualDevice::builder()
                .map_err(failed)?
                .name("vts spatial touch")
                .with_keys(&keys)
                .map_err(failed)?
                .with_absolute_axis(&axis(AbsoluteAxisCode::ABS_X))
                .map_err(failed)?
                .with_absolute_axis(&axis(AbsoluteAxisCode::ABS_Y))
                .map_err(failed)?
                .build()
                .map_err(failed)?;
            Ok(Self {
                device,
                mapper: PointerMapper::default(),
                actions: Vec::new(),
                events: Vec::new(),
            })
        }

        /// Sends one frame's actions (a SYN closes each batch; `emit` adds it).
        pub fn send(&mut self, o: &vts_tracker::Output) -> Result<(), HarnessError> {
            self.mapper.map(o, &mut self.actions);
            self.events.clear();
            for a in &self.actions {
                match *a {
                    PointerAction::Move { x, y } => {
                        let abs = EventType::ABSOLUTE.0;
                        self.events
                            .push(InputEvent::new(abs, AbsoluteAxisCode::ABS_X.0, x));
                        self.events
                            .push(InputEvent::new(abs, AbsoluteAxisCode::ABS_Y.0, y));
                    }
                    PointerAction::Press | PointerAction::Release => {
                        let v = i32::from(*a == PointerAction::Press);
                        self.events
                            .push(InputEvent::new(EventType::KEY.0, KeyCode::BTN_LEFT.0, v));
                    }
                }
            }
            if self.events.is_empty() {
                return Ok(());
            }
            self.device.emit(&self.events).map_err(failed)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_or_refused_uinput_says_what_is_needed() {
        let p = Path::new("/dev/uinput-vts-absent");
        let e = check_access(p).expect_err("absent").to_string();
        assert!(
            e.contains("modprobe uinput") && e.contains(&p.display().to_string()),
            "{e}"
        );
        let e = access_error(
            Path::new(UINPUT),
            &std::io::Error::from(std::io::ErrorKind::PermissionDenied),
        )
        .to_string();
        assert!(e.contains("write permission") && e.contains("group"), "{e}");
    }

    /// On a machine without uinput access (CI) the device refuses clearly; with access it
    /// opens and takes a frame.
    #[cfg(feature = "uinput")]
    #[test]
    fn the_virtual_pointer_opens_or_says_why_not() {
        match (check_access(Path::new(UINPUT)), VirtualPointer::open()) {
            (Err(expected), Err(got)) => assert_eq!(expected.to_string(), got.to_string()),
            (Ok(()), Ok(mut p)) => p.send(&vts_tracker::Output::default()).expect("send"),
            (a, b) => panic!("access check {a:?} but open {b:?}"),
        }
    }
}
