//! Scenarios from Python: a path, a TOML text, a dict with the scenario file's schema (layering
//! with `base` included), a `Scenario`, or `None` for the built-in forest-fire mission.

use std::path::Path;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use supertwist_sim::scenario::FOREST_FIRE_ORIGIN;
use supertwist_sim::Scenario;

use crate::errors::{scenario_error, scenario_message};

/// Origin of a scenario given as a TOML text, in error messages.
pub const STRING_ORIGIN: &str = "<string>";
/// Origin of a scenario given as a dict, in error messages.
pub const DICT_ORIGIN: &str = "<dict>";

/// A parsed, validated scenario and where it came from.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scenario.
    pub scenario: Scenario,
    /// Its origin in messages and summaries: the path as given, [`STRING_ORIGIN`],
    /// [`DICT_ORIGIN`] or the built-in's origin.
    pub origin: String,
    /// It was read from a file (campaigns name the file in their replay commands).
    pub from_file: bool,
}

/// A parsed and validated scenario (`supertwist.Scenario`): load once, run many times.
#[pyclass(name = "Scenario", module = "supertwist._core", frozen)]
#[derive(Clone)]
pub struct PyScenario {
    pub loaded: Loaded,
}

#[pymethods]
impl PyScenario {
    /// Loads a scenario: a path (str ending in `.toml`, or naming a file, or os.PathLike), a
    /// TOML text, a dict with the schema of a scenario file, another Scenario, or None (the
    /// built-in forest-fire mission). Raises ScenarioError with the CLI's message.
    #[new]
    #[pyo3(signature = (scenario=None))]
    fn new(py: Python<'_>, scenario: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(Self {
            loaded: load(py, scenario)?,
        })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.loaded.scenario.name
    }

    /// Where it came from: the path as given, "<string>", "<dict>" or the built-in's origin.
    #[getter]
    fn origin(&self) -> &str {
        &self.loaded.origin
    }

    /// Duration of a run, s.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.loaded.scenario.duration_s()
    }

    /// Plant step dt, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.loaded.scenario.sim.dt_s
    }

    /// The controller runs every this many plant steps.
    #[getter]
    fn controller_every(&self) -> u64 {
        self.loaded.scenario.sim.controller_every.max(1)
    }

    /// Plant steps of a run, ceil(duration / dt).
    #[getter]
    fn steps(&self) -> u64 {
        self.loaded.scenario.steps()
    }

    /// The vehicle's hover rotor speed, rad/s (plant parameters).
    #[getter]
    fn hover_rotor_speed(&self) -> f64 {
        self.loaded.scenario.vehicle.hover_rotor_speed()
    }

    /// The plant's rotor speed range (omega_min, omega_max), rad/s.
    #[getter]
    fn rotor_speed_range(&self) -> (f64, f64) {
        let v = &self.loaded.scenario.vehicle;
        (v.omega_min, v.omega_max)
    }

    /// The scenario as TOML, every field written out (what `supertwist run` writes as
    /// scenario.toml); it parses back to the same scenario.
    fn to_toml(&self) -> String {
        self.loaded.scenario.to_toml_string()
    }

    /// Runs of its campaign (`[campaign] runs`).
    #[getter]
    fn campaign_runs(&self) -> u64 {
        self.loaded.scenario.campaign.runs
    }

    /// Seed of its campaign (`[campaign] seed`).
    #[getter]
    fn campaign_seed(&self) -> u64 {
        self.loaded.scenario.campaign.seed
    }

    /// The scenario as a dict with the schema of a scenario file, every field written out
    /// (`Scenario(d)` gives it back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.loaded.scenario)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        py.import("json")?.getattr("loads")?.call1((text,))
    }

    /// Pickling (Ray, multiprocessing): the scenario as TOML with its origin, exactly.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py
            .import("supertwist._core")?
            .getattr("scenario_from_resolved")?;
        let args = (
            self.loaded.scenario.to_toml_string(),
            self.loaded.origin.clone(),
            self.loaded.from_file,
        );
        PyTuple::new(py, [f, args.into_pyobject(py)?.into_any()])
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, origin={:?}, duration_s={}, dt_s={})",
            self.loaded.scenario.name,
            self.loaded.origin,
            self.loaded.scenario.duration_s(),
            self.loaded.scenario.sim.dt_s
        )
    }
}

/// `supertwist.load_scenario(scenario)`: the same as `Scenario(scenario)`.
#[pyfunction]
#[pyo3(signature = (scenario=None))]
pub fn load_scenario(py: Python<'_>, scenario: Option<&Bound<'_, PyAny>>) -> PyResult<PyScenario> {
    PyScenario::new(py, scenario)
}

/// `_core.scenario_from_resolved(toml, origin, from_file)`: a scenario from the TOML of
/// `Scenario.to_toml()` (no `base`), keeping the origin it was first read from (so that a
/// campaign run elsewhere names the same file).
#[pyfunction]
pub fn scenario_from_resolved(
    py: Python<'_>,
    toml: &str,
    origin: String,
    from_file: bool,
) -> PyResult<PyScenario> {
    let scenario = Scenario::from_toml_str(toml, &origin).map_err(|e| scenario_error(py, &e))?;
    Ok(PyScenario {
        loaded: Loaded {
            scenario,
            origin,
            from_file,
        },
    })
}

/// True if a string names a file rather than holding a TOML text: one line, and it ends in
/// `.toml` or names an existing file.
fn names_a_file(s: &str) -> bool {
    !s.contains('\n') && (s.trim_end().ends_with(".toml") || Path::new(s).is_file())
}

/// Loads the scenario `obj` (see [`PyScenario::new`]).
pub fn load(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Loaded> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Loaded {
            scenario: Scenario::forest_fire(),
            origin: FOREST_FIRE_ORIGIN.to_string(),
            from_file: false,
        });
    };
    if let Ok(s) = obj.cast::<PyScenario>() {
        return Ok(s.get().loaded.clone());
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let table = table_of(py, d, "")?;
        let text = toml::to_string(&table).map_err(|e| {
            scenario_message(py, DICT_ORIGIN, format!("cannot be written as TOML: {e}"))
        })?;
        let scenario = Scenario::from_toml_str(&text, DICT_ORIGIN).map_err(|mut e| {
            // Lines and columns would be those of the TOML written from the dict: the field
            // path is what locates the error.
            e.line = 0;
            e.column = 0;
            scenario_error(py, &e)
        })?;
        return Ok(Loaded {
            scenario,
            origin: DICT_ORIGIN.to_string(),
            from_file: false,
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        let s: &str = &s;
        if names_a_file(s) {
            return from_path(py, s);
        }
        let scenario =
            Scenario::from_toml_str(s, STRING_ORIGIN).map_err(|e| scenario_error(py, &e))?;
        return Ok(Loaded {
            scenario,
            origin: STRING_ORIGIN.to_string(),
            from_file: false,
        });
    }
    if obj.hasattr("__fspath__")? {
        let p = py.import("os")?.getattr("fspath")?.call1((obj,))?;
        let s: String = p.extract()?;
        return from_path(py, &s);
    }
    Err(PyTypeError::new_err(format!(
        "a scenario is a path, a TOML string, a dict, a supertwist.Scenario or None, not {}",
        obj.get_type().name()?
    )))
}

fn from_path(py: Python<'_>, path: &str) -> PyResult<Loaded> {
    let scenario = Scenario::from_file(Path::new(path)).map_err(|e| scenario_error(py, &e))?;
    Ok(Loaded {
        scenario,
        origin: path.to_string(),
        from_file: true,
    })
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn table_of(py: Python<'_>, d: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let Ok(key) = k.cast::<PyString>() else {
            return Err(scenario_message(
                py,
                DICT_ORIGIN,
                format!(
                    "{}a key is {}, expected a str",
                    if path.is_empty() {
                        String::new()
                    } else {
                        format!("field `{path}`: ")
                    },
                    k.repr()?
                ),
            ));
        };
        let key = key.to_cow()?.into_owned();
        let p = join(path, &key);
        t.insert(key, value_of(py, &v, &p)?);
    }
    Ok(t)
}

/// The TOML value of a Python value at field `path`.
fn value_of(py: Python<'_>, v: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    use toml::Value;
    let bad = |what: String| {
        crate::errors::scenario_value_error(
            py,
            DICT_ORIGIN,
            path,
            "this value has no TOML form",
            Some(&what),
            Some(
                "a bool, an int, a float, a str, a list or a dict (leave a key out for its \
                 default)",
            ),
        )
    };
    if v.cast::<PyBool>().is_ok() {
        return Ok(Value::Boolean(v.extract()?));
    }
    if v.cast::<PyInt>().is_ok() {
        return match v.extract::<i64>() {
            Ok(i) => Ok(Value::Integer(i)),
            Err(_) => Err(bad(format!(
                "{} (beyond a 64-bit signed integer)",
                v.repr()?
            ))),
        };
    }
    if v.cast::<PyFloat>().is_ok() {
        return Ok(Value::Float(v.extract()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.to_string()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(Value::Table(table_of(py, d, path)?));
    }
    let items: Option<Vec<Bound<'_, PyAny>>> = if let Ok(l) = v.cast::<PyList>() {
        Some(l.iter().collect())
    } else if let Ok(t) = v.cast::<PyTuple>() {
        Some(t.iter().collect())
    } else {
        None
    };
    if let Some(items) = items {
        let mut out = Vec::with_capacity(items.len());
        for (i, x) in items.iter().enumerate() {
            out.push(value_of(py, x, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(out));
    }
    // numpy scalars and arrays: their Python value (`item()`, `tolist()`).
    for m in ["tolist", "item"] {
        if v.hasattr(m)? {
            if let Ok(x) = v.call_method0(m) {
                if !x.is(v)
                    && (x.cast::<PyList>().is_ok()
                        || x.cast::<PyFloat>().is_ok()
                        || x.cast::<PyInt>().is_ok()
                        || x.cast::<PyBool>().is_ok())
                {
                    return value_of(py, &x, path);
                }
            }
        }
    }
    Err(bad(v.repr()?.to_string()))
}
