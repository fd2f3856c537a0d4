//! One layer of tracker settings laid over another: a TOML text (any subset of
//! [`TrackerConfig`]'s keys) merged table by table into the settings below it and checked,
//! errors at their line and column; and touch planes given in metres.

use vts_tracker::{Plane, TrackerConfig};

use crate::located::{check_finite, line_col, toml_error};
use crate::HarnessError;

/// Merges `over` into `base`, table by table (`over`'s values win).
fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    // A filter's parameters belong to its kind: a new kind replaces them.
                    Some(slot) if k != "filter" => merge(slot, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// `base` with the settings in `text` (TOML; `origin` names it in errors) laid over it.
pub fn apply_settings(
    base: &TrackerConfig,
    text: &str,
    origin: &str,
) -> Result<TrackerConfig, HarnessError> {
    let located = |e: toml::de::Error| toml_error(text, origin, "", &e);
    check_finite(text, origin)?;
    // Alone first: unknown keys and wrong types are reported where they stand.
    let _: TrackerConfig = toml::from_str(text).map_err(located)?;
    let over: toml::Value = toml::from_str(text).map_err(located)?;
    let mut value = toml::Value::try_from(base).map_err(|e| HarnessError::Scenario {
        path: origin.into(),
        line: 1,
        column: 1,
        message: format!("tracker settings do not serialise: {e}"),
    })?;
    merge(&mut value, over);
    let cfg: TrackerConfig =
        value
            .try_into()
            .map_err(|e: toml::de::Error| HarnessError::Scenario {
                path: origin.into(),
                line: 1,
                column: 1,
                message: e.message().trim().to_string(),
            })?;
    cfg.validate().map_err(|e| {
        let key = match &e {
            vts_tracker::TrackerError::Config { key, .. } => key.rsplit('.').next().unwrap_or(key),
            _ => "",
        };
        let (line, column) = text
            .find(&format!("{key} "))
            .or_else(|| text.find(&format!("{key}=")))
            .map_or((1, 1), |o| line_col(text, o));
        HarnessError::Scenario {
            path: origin.into(),
            line,
            column,
            message: e.to_string(),
        }
    })?;
    Ok(cfg)
}

/// `base` with the touch planes `planes` (hover, touch; metres), when there are two.
pub fn with_planes(base: &TrackerConfig, planes: &[vts_sim::TouchPlane]) -> TrackerConfig {
    let mut cfg = *base;
    if let [hover, touch] = planes {
        cfg.touch.hover = Plane {
            normal: hover.normal,
            offset_mm: hover.offset_m * 1000.0,
        };
        cfg.touch.touch = Plane {
            normal: touch.normal,
            offset_mm: touch.offset_m * 1000.0,
        };
    }
    cfg
}
