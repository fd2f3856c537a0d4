//! A sweep file: a base scenario, the distributions of its parameters and how many runs;
//! and run `k`'s scenario, drawn from them.
//!
//! ```toml
//! name = "tap-population"          # the summary's title (default: the base scenario's name)
//! base = "../scenarios/tap.toml"   # relative to this file; left out: the built-in default
//! runs = 200
//! seed = 1                         # the sweep's seed: every draw of every run follows from it
//!
//! [[param]]
//! key = "people.0.position_m.1"    # a dotted path into the scenario (array elements by index)
//! name = "distance_m"              # the column (default: the key)
//! uniform = [1.0, 2.6]
//!
//! [[param]]
//! key = "people.0.body.height_m"
//! normal = { mean = 1.72, sd = 0.09, min = 1.45, max = 2.0 }
//!
//! [[param]]
//! key = "people.*.gestures.*.duration_s"   # `*`: every element; `scale`: times the base value
//! uniform = [0.6, 1.4]
//! scale = true
//!
//! [[param]]                        # one draw set at several keys: the script's time stretched
//! key = ["duration_s", "people.*.gestures.*.start_s", "people.*.gestures.*.duration_s"]
//! name = "time_scale"
//! uniform = [0.8, 1.25]
//! scale = true
//!
//! [[param]]
//! key = "sensor.profile"
//! choice = ["zcam", "kinect-v2"]
//!
//! [[param]]
//! key = "people.0.skin_albedo"
//! grid = [0.25, 0.55]
//! ```
//!
//! Run `k` is a pure function of the sweep file, the base scenario and `k`: its draws come
//! from a ChaCha8 stream (`seed`, stream `k`), so it is the same scenario on any machine,
//! in any shard, whatever the thread count. Its noise seed (the scenario's `seed`) is the
//! stream's first draw unless a parameter sets `seed`. Grid parameters are not drawn: run
//! `k` takes combination `k mod G` of their product (the first grid varies slowest), so
//! `runs` a multiple of `G` covers each combination equally. A value drawn for a key whose
//! base value is an integer is rounded to the nearest integer. A normal with `min`/`max` is
//! truncated (drawn again until inside), never clamped.

use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::scenario::Scenario;
use crate::HarnessError;

/// A value a parameter takes in a run: a number, or text (a preset's name).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Number(f64),
    /// Text.
    Text(String),
}

/// How a parameter's values are drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Uniform over `[low, high)`.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal, truncated to `[min, max]`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Lower truncation.
        min: f64,
        /// Upper truncation.
        max: f64,
    },
    /// One of the values, each as likely.
    Choice(Vec<Value>),
    /// Every value in turn (see the module's doc).
    Grid(Vec<Value>),
}

/// One swept parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The dotted paths into the scenario (`*` for every element) the value is set at: one,
    /// or several that take the same draw (a time scale on the gestures' durations and
    /// start times, and on the scenario's own `duration_s`).
    pub keys: Vec<String>,
    /// The column it is reported under.
    pub name: String,
    /// How its values are drawn.
    pub dist: Distribution,
    /// Whether the value multiplies the base value instead of replacing it.
    pub scale: bool,
}

impl Param {
    /// Whether every value it takes is a number.
    pub fn numeric(&self) -> bool {
        match &self.dist {
            Distribution::Uniform { .. } | Distribution::Normal { .. } => true,
            Distribution::Choice(v) | Distribution::Grid(v) => {
                v.iter().all(|v| matches!(v, Value::Number(_)))
            }
        }
    }
}

/// A parsed sweep file.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep file.
    pub path: PathBuf,
    /// Its name (`name`, or the base scenario's).
    pub name: String,
    /// Its text, as read.
    pub text: String,
    /// The base scenario's text.
    pub base_text: String,
    /// The base scenario's origin (its path or `<built-in default>`).
    pub base_origin: String,
    /// The base scenario as a TOML table (parameters are set on it).
    base: toml::Table,
    /// The base scenario, parsed.
    pub base_scenario: Scenario,
    /// Runs in the sweep.
    pub runs: u64,
    /// The sweep's seed.
    pub seed: u64,
    /// The swept parameters, in the order of the file.
    pub params: Vec<Param>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: Option<String>,
    base: Option<PathBuf>,
    runs: u64,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    param: Vec<ParamFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamFile {
    key: KeyFile,
    name: Option<String>,
    uniform: Option<[f64; 2]>,
    normal: Option<NormalFile>,
    choice: Option<Vec<toml::Value>>,
    grid: Option<Vec<toml::Value>>,
    #[serde(default)]
    scale: bool,
}

/// `key = "a.b"` or `key = ["a.b", "c.d"]`.
#[derive(Deserialize)]
#[serde(untagged)]
enum KeyFile {
    One(String),
    Many(Vec<String>),
}

impl KeyFile {
    fn into_vec(self) -> Vec<String> {
        match self {
            KeyFile::One(k) => vec![k],
            KeyFile::Many(ks) => ks,
        }
    }
}

impl std::fmt::Debug for KeyFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KeyFile::One(k) => write!(f, "{k:?}"),
            KeyFile::Many(ks) => write!(f, "{ks:?}"),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NormalFile {
    mean: f64,
    sd: f64,
    min: Option<f64>,
    max: Option<f64>,
}

/// The most runs a sweep may ask for.
pub const MAX_RUNS: u64 = 10_000_000;

impl Sweep {
    /// Reads and checks a sweep file and its base scenario (every run's scenario is drawn
    /// and validated before anything runs: [`Sweep::check_runs`]).
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = read(path)?;
        let file = parse_file(&text, path)?;
        let (base_text, base_origin) = match &file.base {
            None => (
                crate::scenario::DEFAULT_SCENARIO.to_string(),
                crate::scenario::DEFAULT_NAME.to_string(),
            ),
            Some(b) => {
                let p = path.parent().unwrap_or(Path::new(".")).join(b);
                (read(&p)?, p.display().to_string())
            }
        };
        Self::of(path, text, file, base_text, base_origin)
    }

    /// The sweep a folder's copies hold (`sweep.toml` and `base.toml`, as a sweep writes
    /// them): the base is the copy, wherever the sweep file's `base` pointed.
    pub fn from_copies(folder: &Path) -> Result<Self, HarnessError> {
        let path = folder.join("sweep.toml");
        let text = read(&path)?;
        let file = parse_file(&text, &path)?;
        let base = folder.join("base.toml");
        let base_text = read(&base)?;
        Self::of(&path, text, file, base_text, base.display().to_string())
    }

    fn of(
        path: &Path,
        text: String,
        file: SweepFile,
        base_text: String,
        base_origin: String,
    ) -> Result<Self, HarnessError> {
        let bad = |at: String, message: String| HarnessError::Sweep {
            path: path.into(),
            at,
            message,
        };
        if !(1..=MAX_RUNS).contains(&file.runs) {
            return Err(bad(
                "runs".into(),
                format!("{}; expected 1 to {MAX_RUNS}", file.runs),
            ));
        }
        let base_scenario = Scenario::parse(&base_text, &base_origin)?;
        let mut base: toml::Table = toml::from_str(&base_text)
            .map_err(|e| crate::located::toml_error(&base_text, &base_origin, "", &e))?;
        write_default_durations(&mut base, &base_scenario);
        let mut params = Vec::with_capacity(file.param.len());
        for (i, p) in file.param.into_iter().enumerate() {
            let at = format!("[[param]] {} (key = {:?})", i + 1, p.key);
            let param = param_of(p).map_err(|m| bad(at.clone(), m))?;
            if params.iter().any(|o: &Param| o.name == param.name) {
                return Err(bad(at, format!("column {:?} twice", param.name)));
            }
            params.push(param);
        }
        let name = file.name.unwrap_or_else(|| base_scenario.name.clone());
        Ok(Self {
            path: path.into(),
            name,
            text,
            base_text,
            base_origin,
            base,
            base_scenario,
            runs: file.runs,
            seed: file.seed,
            params,
        })
    }

    /// The grid's combinations (1 without grid parameters).
    pub fn grid_size(&self) -> u64 {
        self.params
            .iter()
            .map(|p| match &p.dist {
                Distribution::Grid(v) => v.len() as u64,
                _ => 1,
            })
            .product()
    }

    /// Run `k`'s parameter values (in the order of [`Sweep::params`]) and its scenario.
    pub fn draw(&self, k: u64) -> Result<(Vec<Value>, Scenario), HarnessError> {
        let (values, text) = self.drawn_text(k)?;
        let sc = self.parse_drawn(k, &values, &text)?;
        Ok((values, sc))
    }

    /// Run `k`'s drawn scenario `text` (its `values`), checked as any scenario file is.
    fn parse_drawn(&self, k: u64, values: &[Value], text: &str) -> Result<Scenario, HarnessError> {
        let origin = format!("{} run {k}", self.path.display());
        Scenario::parse(text, &origin).map_err(|e| {
            self.error(
                format!("run {k} ({})", describe(&self.params, values)),
                format!("the drawn scenario is refused: {e}"),
            )
        })
    }

    /// Run `k`'s scenario as a scenario file, headed by a comment naming the sweep, the run
    /// and its values: `vts run` on it runs what the sweep ran (with the same `--config`).
    pub fn run_file(&self, k: u64) -> Result<String, HarnessError> {
        if k >= self.runs {
            return Err(self.error(
                format!("run {k}"),
                format!(
                    "the sweep has {} runs; expected 0 to {}",
                    self.runs,
                    self.runs - 1
                ),
            ));
        }
        let (values, text) = self.drawn_text(k)?;
        self.parse_drawn(k, &values, &text)?;
        Ok(format!(
            "# Run {k} of the sweep {} ({}): {}\n{text}",
            self.name,
            self.path.display(),
            describe(&self.params, &values)
        ))
    }

    /// Run `k`'s parameter values and its scenario's TOML text, before it is checked.
    fn drawn_text(&self, k: u64) -> Result<(Vec<Value>, String), HarnessError> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(k);
        let noise_seed = rng.random::<u64>() >> 11;
        let mut table = self.base.clone();
        let mut values = Vec::with_capacity(self.params.len());
        let mut grid_rest = k % self.grid_size();
        let mut grid_span = self.grid_size();
        for p in &self.params {
            let v = match &p.dist {
                Distribution::Grid(vs) => {
                    grid_span /= vs.len() as u64;
                    let v = vs[(grid_rest / grid_span) as usize].clone();
                    grid_rest %= grid_span;
                    v
                }
                d => draw(d, &mut rng),
            };
            values.push(v);
        }
        if !self
            .params
            .iter()
            .any(|p| p.keys.iter().any(|k| k == "seed"))
        {
            table.insert("seed".into(), toml::Value::Integer(noise_seed as i64));
        }
        for (p, v) in self.params.iter().zip(&values) {
            let at = || format!("run {k}, [[param]] {:?}", p.name);
            for key in &p.keys {
                let set = super::path::set(&mut table, key, v, p.scale)
                    .map_err(|m| self.error(at(), m))?;
                if set == 0 {
                    return Err(self.error(at(), format!("the key {key:?} matches nothing")));
                }
            }
        }
        let text =
            toml::to_string(&table).map_err(|e| self.error(format!("run {k}"), e.to_string()))?;
        Ok((values, text))
    }

    /// Draws and validates every run's scenario of `runs`, so a distribution that reaches
    /// an impossible value is reported before hours of runs.
    pub fn check_runs(&self, runs: std::ops::Range<u64>) -> Result<(), HarnessError> {
        use rayon::prelude::*;
        runs.into_par_iter()
            .try_for_each(|k| self.draw(k).map(|_| ()))
    }

    fn error(&self, at: String, message: String) -> HarnessError {
        HarnessError::Sweep {
            path: self.path.clone(),
            at,
            message,
        }
    }
}

/// A file's text.
pub(crate) fn read(path: &Path) -> Result<String, HarnessError> {
    std::fs::read_to_string(path).map_err(|source| HarnessError::Io {
        path: path.into(),
        source,
    })
}

fn parse_file(text: &str, path: &Path) -> Result<SweepFile, HarnessError> {
    crate::located::check_finite(text, &path.display().to_string())?;
    toml::from_str(text)
        .map_err(|e| crate::located::toml_error(text, &path.display().to_string(), "", &e))
}

/// `name = value, …` of a run's parameters.
pub fn describe(params: &[Param], values: &[Value]) -> String {
    params
        .iter()
        .zip(values)
        .map(|(p, v)| match v {
            Value::Number(x) => format!("{} = {x}", p.name),
            Value::Text(t) => format!("{} = {t:?}", p.name),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn draw(d: &Distribution, rng: &mut ChaCha8Rng) -> Value {
    match d {
        Distribution::Uniform { low, high } => {
            Value::Number(low + (high - low) * rng.random::<f64>())
        }
        Distribution::Normal { mean, sd, min, max } => {
            // Checked at load: [min, max] holds at least 1e-3 of the mass.
            loop {
                let z: f64 = rng.sample(rand_distr::StandardNormal);
                let x = mean + sd * z;
                if (*min..=*max).contains(&x) {
                    return Value::Number(x);
                }
            }
        }
        Distribution::Choice(vs) => vs[rng.random_range(0..vs.len())].clone(),
        Distribution::Grid(_) => unreachable!("grids are enumerated, not drawn"),
    }
}

fn value_of(v: &toml::Value) -> Result<Value, String> {
    match v {
        toml::Value::Integer(i) => Ok(Value::Number(*i as f64)),
        toml::Value::Float(f) if f.is_finite() => Ok(Value::Number(*f)),
        toml::Value::String(s) => Ok(Value::Text(s.clone())),
        other => Err(format!(
            "the value {other} is not a finite number or a string"
        )),
    }
}

/// Writes into the base's gesture tables the `duration_s` each takes by default, so that a
/// parameter on `people.*.gestures.*.duration_s` scales every gesture's, not only those the
/// file spells out (the default scenario's taps give none).
fn write_default_durations(base: &mut toml::Table, parsed: &Scenario) {
    let Some(toml::Value::Array(people)) = base.get_mut("people") else {
        return;
    };
    for (person, spec) in people.iter_mut().zip(&parsed.people) {
        let Some(toml::Value::Array(gestures)) = person.get_mut("gestures") else {
            continue;
        };
        for (g, parsed) in gestures.iter_mut().zip(&spec.gestures) {
            if let (toml::Value::Table(t), Some(d)) = (g, parsed.duration_s()) {
                // As the file would spell it (0.8, not 0.800000011920929).
                let d = d.to_string().parse().unwrap_or(d as f64);
                t.entry("duration_s").or_insert(toml::Value::Float(d));
            }
        }
    }
}

fn param_of(p: ParamFile) -> Result<Param, String> {
    let keys = p.key.into_vec();
    if keys.is_empty() {
        return Err("key = []; expected a dotted path or a list of them".into());
    }
    if let Some(k) = keys
        .iter()
        .find(|k| k.is_empty() || k.split('.').any(str::is_empty))
    {
        return Err(format!(
            "the key {k:?} has an empty part; expected a dotted path like people.0.position_m.1"
        ));
    }
    if let Some(k) = keys
        .iter()
        .enumerate()
        .find(|(i, k)| keys[..*i].contains(k))
    {
        return Err(format!("the key {:?} twice; expected each once", k.1));
    }
    let given = [
        p.uniform.is_some(),
        p.normal.is_some(),
        p.choice.is_some(),
        p.grid.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err("expected exactly one of uniform, normal, choice, grid".into());
    }
    let dist = if let Some([low, high]) = p.uniform {
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(format!(
                "uniform = [{low}, {high}]; expected finite low < high"
            ));
        }
        Distribution::Uniform { low, high }
    } else if let Some(n) = p.normal {
        let (min, max) = (n.min.unwrap_or(f64::MIN), n.max.unwrap_or(f64::MAX));
        if !(n.mean.is_finite() && n.sd.is_finite() && n.sd > 0.0 && min < max) {
            return Err(format!(
                "normal = {{ mean = {}, sd = {}, min = {min}, max = {max} }}; expected a finite \
                 mean, sd > 0 and min < max",
                n.mean, n.sd
            ));
        }
        let mass = normal_cdf((max - n.mean) / n.sd) - normal_cdf((min - n.mean) / n.sd);
        if mass < 1e-3 {
            return Err(format!(
                "normal's [min, max] = [{min}, {max}] holds {mass:.1e} of its mass; expected at \
                 least 1e-3 (draws would rarely land inside)"
            ));
        }
        Distribution::Normal {
            mean: n.mean,
            sd: n.sd,
            min,
            max,
        }
    } else {
        let (which, vs) = match (p.choice, p.grid) {
            (Some(c), _) => ("choice", c),
            (_, Some(g)) => ("grid", g),
            _ => unreachable!("one of the four is given"),
        };
        if vs.is_empty() {
            return Err(format!("{which} = []; expected at least one value"));
        }
        let vs = vs.iter().map(value_of).collect::<Result<Vec<_>, _>>()?;
        if which == "choice" {
            Distribution::Choice(vs)
        } else {
            Distribution::Grid(vs)
        }
    };
    let param = Param {
        name: p.name.unwrap_or_else(|| keys[0].clone()),
        keys,
        dist,
        scale: p.scale,
    };
    if param.scale && !param.numeric() {
        return Err("scale = true with values that are not numbers".into());
    }
    if crate::metric::lookup(&param.name).is_some()
        || ["run", "noise_seed", "error"].contains(&param.name.as_str())
    {
        return Err(format!(
            "the column {:?} is a metric's or the table's own; give the parameter another name",
            param.name
        ));
    }
    Ok(param)
}

/// The standard normal's cumulative distribution (Abramowitz & Stegun 7.1.26, |error| <
/// 1.5e-7: enough to tell a truncation that keeps almost nothing).
fn normal_cdf(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-x * x).exp();
    if z >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}
