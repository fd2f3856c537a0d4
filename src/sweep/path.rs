//! Setting a dotted key path (`people.0.body.height_m`, `people.*.gestures.*.duration_s`)
//! in a scenario's TOML table.
//!
//! Array elements are named by index; `*` is every element of an array (or every value of
//! a table). A missing table on the way is created, and so is the last key, except under
//! `*` (where an element without the key is left alone: a flick has no `duration_s`; every
//! other gesture's default duration is written into the sweep's base first) and when
//! scaling (there is nothing to scale). An integer in the base stays an integer (rounded),
//! a float stays a float; a created key is an integer when the value is a whole number (an
//! integer setting such as `room.clutter` refuses `2.0`, while a float setting takes `2`),
//! else a float.

use super::spec::Value;

/// Sets (or with `scale`, multiplies) every value `key` names; returns how many.
pub fn set(table: &mut toml::Table, key: &str, v: &Value, scale: bool) -> Result<usize, String> {
    let parts: Vec<&str> = key.split('.').collect();
    set_in_table(table, &parts, v, scale, false, key)
}

fn set_in_table(
    t: &mut toml::Table,
    parts: &[&str],
    v: &Value,
    scale: bool,
    under_star: bool,
    key: &str,
) -> Result<usize, String> {
    let (head, rest) = (parts[0], &parts[1..]);
    if head == "*" {
        let mut n = 0;
        for (_, item) in t.iter_mut() {
            n += set_in_value(item, rest, v, scale, true, key)?;
        }
        return Ok(n);
    }
    if rest.is_empty() {
        return match t.get_mut(head) {
            Some(old) => leaf(old, v, scale, key).map(|_| 1),
            None if under_star || scale => Ok(0),
            None => {
                t.insert(head.into(), fresh(v));
                Ok(1)
            }
        };
    }
    match t.get_mut(head) {
        Some(inner) => set_in_value(inner, rest, v, scale, under_star, key),
        None if under_star || scale => Ok(0),
        None => {
            if rest[0].parse::<usize>().is_ok() || rest[0] == "*" {
                return Err(format!("{key}: there is no array {head:?} to index"));
            }
            let mut inner = toml::Table::new();
            let n = set_in_table(&mut inner, rest, v, scale, under_star, key)?;
            t.insert(head.into(), toml::Value::Table(inner));
            Ok(n)
        }
    }
}

fn set_in_value(
    item: &mut toml::Value,
    parts: &[&str],
    v: &Value,
    scale: bool,
    under_star: bool,
    key: &str,
) -> Result<usize, String> {
    match item {
        toml::Value::Table(t) => set_in_table(t, parts, v, scale, under_star, key),
        toml::Value::Array(a) => {
            let (head, rest) = (parts[0], &parts[1..]);
            let slots: Vec<&mut toml::Value> = if head == "*" {
                a.iter_mut().collect()
            } else {
                let i: usize = head.parse().map_err(|_| {
                    format!("{key}: {head:?} indexes an array; expected a number or *")
                })?;
                let len = a.len();
                vec![a
                    .get_mut(i)
                    .ok_or_else(|| format!("{key}: index {i} of an array of {len}"))?]
            };
            let star = under_star || head == "*";
            let mut n = 0;
            for slot in slots {
                n += if rest.is_empty() {
                    leaf(slot, v, scale, key)?;
                    1
                } else {
                    set_in_value(slot, rest, v, scale, star, key)?
                };
            }
            Ok(n)
        }
        other => Err(format!(
            "{key}: passes through the value {other}, which holds no keys"
        )),
    }
}

/// Whole numbers up to 2⁵³, which an `f64` holds exactly.
const MAX_WHOLE: f64 = 9_007_199_254_740_992.0;

fn fresh(v: &Value) -> toml::Value {
    match v {
        Value::Number(x) if x.fract() == 0.0 && x.abs() <= MAX_WHOLE => {
            toml::Value::Integer(*x as i64)
        }
        Value::Number(x) => toml::Value::Float(*x),
        Value::Text(t) => toml::Value::String(t.clone()),
    }
}

fn leaf(old: &mut toml::Value, v: &Value, scale: bool, key: &str) -> Result<(), String> {
    let new = match (&*old, v, scale) {
        (toml::Value::Integer(i), Value::Number(x), true) => {
            toml::Value::Integer((*i as f64 * x).round() as i64)
        }
        (toml::Value::Float(f), Value::Number(x), true) => toml::Value::Float(f * x),
        (_, _, true) => {
            return Err(format!(
                "{key}: the base value {old} is not a number to scale"
            ));
        }
        (toml::Value::Integer(_), Value::Number(x), false) => {
            toml::Value::Integer(x.round() as i64)
        }
        (toml::Value::Float(_), Value::Number(x), false) => toml::Value::Float(*x),
        (toml::Value::Table(_) | toml::Value::Array(_), _, false) => {
            return Err(format!(
                "{key}: names a table or an array ({old}); expected a path to a value"
            ));
        }
        (_, v, false) => fresh(v),
    };
    *old = new;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).expect("toml")
    }

    #[test]
    fn sets_by_index_and_creates_missing_tables() {
        let mut t = table("[[people]]\nposition_m = [0.0, 1.4]\n");
        assert_eq!(
            set(&mut t, "people.0.position_m.1", &Value::Number(2.0), false),
            Ok(1)
        );
        assert_eq!(
            set(&mut t, "people.0.body.height_m", &Value::Number(1.6), false),
            Ok(1)
        );
        let p = &t["people"][0];
        assert_eq!(
            p["position_m"][1].as_float(),
            Some(2.0),
            "a float stays one"
        );
        assert_eq!(p["body"]["height_m"].as_float(), Some(1.6));
    }

    #[test]
    fn a_created_key_is_an_integer_when_the_value_is_whole() {
        let mut t = table("[room]\nwall_distance_m = 3.0\n");
        assert_eq!(
            set(&mut t, "room.clutter", &Value::Number(4.0), false),
            Ok(1)
        );
        assert_eq!(t["room"]["clutter"].as_integer(), Some(4));
        assert_eq!(
            set(&mut t, "touch.touch_m", &Value::Number(0.95), false),
            Ok(1)
        );
        assert_eq!(t["touch"]["touch_m"].as_float(), Some(0.95));
        assert_eq!(set(&mut t, "x", &Value::Number(1e300), false), Ok(1));
        assert_eq!(t["x"].as_float(), Some(1e300), "too large for an integer");
    }

    #[test]
    fn a_star_scales_only_the_elements_that_have_the_key() {
        let mut t = table(
            "[[g]]\nduration_s = 1.0\n[[g]]\nkind = \"tap\"\n[[g]]\nduration_s = 0.5\nn = 3\n",
        );
        assert_eq!(
            set(&mut t, "g.*.duration_s", &Value::Number(2.0), true),
            Ok(2)
        );
        assert_eq!(t["g"][0]["duration_s"].as_float(), Some(2.0));
        assert!(t["g"][1].get("duration_s").is_none());
        assert_eq!(set(&mut t, "g.*.n", &Value::Number(1.4), false), Ok(1));
        assert_eq!(t["g"][2]["n"].as_integer(), Some(1), "an integer stays one");
    }

    #[test]
    fn impossible_paths_are_named() {
        let mut t = table("a = 1\nb = [1, 2]\n");
        assert!(set(&mut t, "a.x", &Value::Number(1.0), false).is_err());
        assert!(set(&mut t, "b.2", &Value::Number(1.0), false).is_err());
        assert!(set(&mut t, "b.x", &Value::Number(1.0), false).is_err());
        assert!(set(&mut t, "c.0", &Value::Number(1.0), false).is_err());
        assert!(set(&mut t, "b", &Value::Number(1.0), false).is_err());
        assert_eq!(set(&mut t, "missing", &Value::Number(1.0), true), Ok(0));
    }
}
