//! Shared by the independent FMU-level checks (`energy_independent.rs`, `parameter_effects.rs`,
//! `tolerance.rs`, `events_log.rs`, `attachment_drive.rs`).
//!
//! These tests see the model only as a master does: the built library's exported FMI 2.0
//! functions and the model description it was built with. Value references, start values and
//! the GUID are looked up by variable name in that XML; the physics they are compared with is
//! written here again, from the specification (docs/oleostrut.md), not taken from `src/`. So a
//! physics error applied consistently inside the model (which keeps its own energy bookkeeping
//! closed) still shows up here.
//!
//! Planted one-line bugs each of these files was run against (each fails at least one test):
//! the polytropic exponent ignored by the strut (parameter_effects, events_log,
//! energy_independent); the tolerance of fmi2SetupExperiment ignored (tolerance, events_log);
//! the attachment position held instead of extrapolated with its velocity (attachment_drive,
//! energy_independent); the friction's sign flipped (parameter_effects, energy_independent,
//! attachment_drive); the turbulent discharge coefficient 52 % high (parameter_effects,
//! energy_independent, attachment_drive).

#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use fmi2_test_support::*;

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;

/// Enumeration items of `coupling` and `initial.condition` (docs/oleostrut.md §12).
pub const STANDALONE: i32 = 1;
pub const ATTACHMENT: i32 = 2;
pub const TOUCHDOWN: i32 = 1;
pub const STATIC: i32 = 2;

pub fn lib() -> &'static Fmi2Binding {
    static LIB: OnceLock<Fmi2Binding> = OnceLock::new();
    LIB.get_or_init(|| load("oleostrut"))
}

// ---------------------------------------------------------------------------------------------
// The model description, by name.

/// One ScalarVariable of the model description.
#[derive(Debug, Clone)]
pub struct Var {
    pub vr: u32,
    pub causality: String,
    /// `Real`, `Integer`, `Boolean`, `Enumeration` or `String`.
    pub kind: String,
    pub start: Option<f64>,
}

#[derive(Debug)]
pub struct ModelDescription {
    pub guid: String,
    /// DefaultExperiment's tolerance, if declared.
    pub default_tolerance: Option<f64>,
    pub vars: HashMap<String, Var>,
    /// Variable names in document order.
    pub names: Vec<String>,
    pub source: String,
}

/// The value of `attr="..."` inside `tag` (attribute names here never end in another's name
/// after a space, so a plain search is exact).
fn attribute(tag: &str, attr: &str) -> Option<String> {
    let key = format!(" {attr}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')? + i;
    Some(tag[i..j].to_string())
}

impl ModelDescription {
    pub fn parse(xml: &str, source: String) -> ModelDescription {
        let root = &xml[xml
            .find("<fmiModelDescription")
            .expect("fmiModelDescription")..];
        let root_tag = &root[..root.find('>').expect("root tag end")];
        let guid = attribute(root_tag, "guid").expect("guid attribute");
        let default_tolerance = root.find("<DefaultExperiment").and_then(|i| {
            let tag = &root[i..i + root[i..].find('>').unwrap_or(0)];
            attribute(tag, "tolerance").and_then(|t| t.parse().ok())
        });
        let mut vars = HashMap::new();
        let mut names = Vec::new();
        let mut rest = root;
        while let Some(i) = rest.find("<ScalarVariable ") {
            rest = &rest[i..];
            let end = rest.find("</ScalarVariable>").expect("ScalarVariable end");
            let block = &rest[..end];
            rest = &rest[end..];
            let head = &block[..block.find('>').expect("tag end")];
            let name = attribute(head, "name").expect("name");
            let vr = attribute(head, "valueReference")
                .expect("valueReference")
                .parse()
                .expect("numeric valueReference");
            let causality = attribute(head, "causality").unwrap_or_else(|| "local".into());
            let body = &block[head.len() + 1..];
            let type_tag = body.trim_start();
            let kind: String = type_tag[1..]
                .chars()
                .take_while(|c| c.is_ascii_alphabetic())
                .collect();
            let type_head = &type_tag[..type_tag.find('>').unwrap_or(type_tag.len())];
            let start = attribute(type_head, "start").and_then(|s| s.parse().ok());
            names.push(name.clone());
            vars.insert(
                name,
                Var {
                    vr,
                    causality,
                    kind,
                    start,
                },
            );
        }
        assert!(!vars.is_empty(), "no ScalarVariable in {source}");
        ModelDescription {
            guid,
            default_tolerance,
            vars,
            names,
            source,
        }
    }

    pub fn var(&self, name: &str) -> &Var {
        self.vars
            .get(name)
            .unwrap_or_else(|| panic!("no variable named {name:?} in {}", self.source))
    }
    pub fn vr(&self, name: &str) -> u32 {
        self.var(name).vr
    }
    pub fn start(&self, name: &str) -> f64 {
        self.var(name)
            .start
            .unwrap_or_else(|| panic!("{name} has no start value in {}", self.source))
    }
}

fn find(hay: &[u8], needle: &[u8], from: usize) -> Option<usize> {
    hay.get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|i| i + from)
}

/// The XML embedded in the library (a link section, or a string constant), if any: the first
/// `<fmiModelDescription …>…</fmiModelDescription>` that has a GUID and variables (a format
/// string of an XML writer linked into the library would have neither).
fn embedded_xml(lib: &[u8]) -> Option<String> {
    let mut from = 0;
    while let Some(root) = find(lib, b"<fmiModelDescription", from) {
        from = root + 1;
        let Some(end) = find(lib, b"</fmiModelDescription>", root) else {
            break;
        };
        let end = end + b"</fmiModelDescription>".len();
        let Ok(xml) = std::str::from_utf8(&lib[root..end]) else {
            continue;
        };
        let head = &xml[..xml.find('>').unwrap_or(0)];
        if attribute(head, "guid").is_some() && xml.contains("<ScalarVariable ") {
            return Some(xml.to_string());
        }
    }
    None
}

/// The model description of the library under test: `OLEOSTRUT_MODEL_DESCRIPTION` if set;
/// else the one embedded in the library; else the build script's output next to it
/// (`target/<profile>/build/oleostrut-*/out/modelDescription.xml`), choosing the one whose GUID
/// the library contains (several build directories can coexist).
pub fn md() -> &'static ModelDescription {
    static MD: OnceLock<ModelDescription> = OnceLock::new();
    MD.get_or_init(|| {
        if let Ok(path) = std::env::var("OLEOSTRUT_MODEL_DESCRIPTION") {
            let xml = std::fs::read_to_string(&path).expect("OLEOSTRUT_MODEL_DESCRIPTION");
            return ModelDescription::parse(&xml, path);
        }
        let lib_path = library_path("oleostrut");
        let bytes = std::fs::read(&lib_path).expect("read the library");
        if let Some(xml) = embedded_xml(&bytes) {
            return ModelDescription::parse(&xml, format!("{} (embedded)", lib_path.display()));
        }
        let profile = lib_path
            .ancestors()
            .find(|p| p.join("build").is_dir())
            .expect("target/<profile>")
            .to_path_buf();
        let mut candidates: Vec<PathBuf> = std::fs::read_dir(profile.join("build"))
            .expect("target/<profile>/build")
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with("oleostrut-"))
            .map(|e| e.path().join("out/modelDescription.xml"))
            .filter(|p| p.exists())
            .collect();
        let mtime = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        candidates.sort_by_key(|p| std::cmp::Reverse(mtime(p)));
        let parsed: Vec<ModelDescription> = candidates
            .iter()
            .map(|p| {
                let xml = std::fs::read_to_string(p).expect("read modelDescription.xml");
                ModelDescription::parse(&xml, p.display().to_string())
            })
            .collect();
        let mut parsed = parsed.into_iter();
        let first = parsed.next().unwrap_or_else(|| {
            panic!(
                "no model description for {}: set OLEOSTRUT_MODEL_DESCRIPTION",
                lib_path.display()
            )
        });
        if find(&bytes, first.guid.as_bytes(), 0).is_some() {
            return first;
        }
        parsed
            .find(|m| find(&bytes, m.guid.as_bytes(), 0).is_some())
            .unwrap_or(first)
    })
}

pub fn vr(name: &str) -> u32 {
    md().vr(name)
}

// ---------------------------------------------------------------------------------------------
// Assertions that say what they compared.

/// |got − want| ≤ abs + rel·|want|, reported with both values and the bound.
#[track_caller]
pub fn assert_close(what: &str, got: f64, want: f64, abs: f64, rel: f64) {
    let bound = abs + rel * want.abs();
    let diff = (got - want).abs();
    if std::env::var_os("INDEPENDENT_VERBOSE").is_some() {
        eprintln!(
            "{what}: got {got:.12e}, expected {want:.12e}, |diff| {diff:.3e}, bound {bound:.3e}"
        );
    }
    assert!(
        diff <= bound,
        "{what}: got {got:.12e}, expected {want:.12e}: |difference| {diff:.3e} > bound {bound:.3e} \
         (= {abs:e} + {rel:e}·|expected|)"
    );
}

/// value ≤ bound.
#[track_caller]
pub fn assert_le(what: &str, value: f64, bound: f64) {
    assert!(value <= bound, "{what}: {value:.6e} > bound {bound:.6e}");
}

/// lo ≤ value ≤ hi.
#[track_caller]
pub fn assert_between(what: &str, value: f64, lo: f64, hi: f64) {
    assert!(
        (lo..=hi).contains(&value),
        "{what}: {value:.6e} is outside [{lo:.6e}, {hi:.6e}]"
    );
}

// ---------------------------------------------------------------------------------------------
// An instance, driven by variable names.

/// A parameter or input setting by name: Real or Integer/Enumeration, as the XML declares.
#[derive(Debug, Clone, Copy)]
pub enum Value {
    R(f64),
    I(i32),
}

pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
    /// The master's time.
    pub t: f64,
}

impl Fmu {
    pub fn instantiate(name: &str) -> Fmu {
        let log = Box::new(Log::default());
        let functions = callbacks(&log);
        let comp = instantiate(lib(), name, &md().guid, &functions);
        assert!(
            !comp.is_null(),
            "instantiate {name} with GUID {}: {:?}",
            md().guid,
            log.texts()
        );
        Fmu {
            c: comp,
            log,
            t: 0.0,
        }
    }

    /// Instantiated, `fmi2SetupExperiment(tolerance)`, the settings applied in Initialization
    /// Mode, initialized.
    pub fn start(name: &str, tolerance: Option<f64>, settings: &[(&str, Value)]) -> Fmu {
        Self::start_logging(name, tolerance, settings, false)
    }

    /// As [`Fmu::start`], with the `logEvents` category switched on first if `events`.
    pub fn start_logging(
        name: &str,
        tolerance: Option<f64>,
        settings: &[(&str, Value)],
        events: bool,
    ) -> Fmu {
        let f = Fmu::instantiate(name);
        if events {
            f.debug_logging(&["logEvents"]);
        }
        let s = unsafe { setup_experiment(lib(), f.c, tolerance) };
        assert_eq!(s, OK, "setup experiment: {:?}", f.log.texts());
        assert_eq!(unsafe { lib().fmi2EnterInitializationMode(f.c) }, OK);
        for &(name, v) in settings {
            f.set_value(name, v);
        }
        let s = unsafe { lib().fmi2ExitInitializationMode(f.c) };
        assert_eq!(
            s,
            OK,
            "exit initialization with {settings:?}: {:?}",
            f.log.texts()
        );
        f
    }

    pub fn debug_logging(&self, categories: &[&str]) {
        let owned: Vec<_> = categories.iter().map(|s| c(s)).collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        let s = unsafe { lib().fmi2SetDebugLogging(self.c, 1, ptrs.len(), ptrs.as_ptr()) };
        assert_eq!(s, OK, "fmi2SetDebugLogging {categories:?}");
    }

    pub fn set_value(&self, name: &str, v: Value) {
        let var = md().var(name);
        let s = match (var.kind.as_str(), v) {
            ("Real", Value::R(x)) => unsafe { lib().fmi2SetReal(self.c, &var.vr, 1, &x) },
            ("Integer" | "Enumeration", Value::I(i)) => unsafe {
                lib().fmi2SetInteger(self.c, &var.vr, 1, &i)
            },
            (kind, v) => panic!("{name} is {kind}, cannot set {v:?}"),
        };
        assert_eq!(s, OK, "set {name} = {v:?}: {:?}", self.log.texts());
    }

    pub fn set(&self, name: &str, x: f64) {
        self.set_value(name, Value::R(x));
    }

    /// Several Reals in one fmi2SetReal call.
    pub fn set_many(&self, names: &[&str], values: &[f64]) {
        let refs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let s = unsafe { lib().fmi2SetReal(self.c, refs.as_ptr(), refs.len(), values.as_ptr()) };
        assert_eq!(s, OK, "set {names:?} = {values:?}: {:?}", self.log.texts());
    }

    /// fmi2SetRealInputDerivatives of order 1 for the next step.
    pub fn set_derivative(&self, name: &str, value: f64) {
        let r = vr(name);
        let order = 1;
        let s = unsafe { lib().fmi2SetRealInputDerivatives(self.c, &r, 1, &order, &value) };
        assert_eq!(s, OK, "set derivative of {name}: {:?}", self.log.texts());
    }

    pub fn get(&self, name: &str) -> f64 {
        let r = vr(name);
        let mut v = f64::NAN;
        let s = unsafe { lib().fmi2GetReal(self.c, &r, 1, &mut v) };
        assert_eq!(s, OK, "get {name}: {:?}", self.log.texts().last());
        v
    }

    /// Several Reals in one fmi2GetReal call.
    pub fn get_many(&self, names: &[&str]) -> Vec<f64> {
        let refs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut v = vec![f64::NAN; refs.len()];
        let s = unsafe { lib().fmi2GetReal(self.c, refs.as_ptr(), refs.len(), v.as_mut_ptr()) };
        assert_eq!(s, OK, "get {names:?}: {:?}", self.log.texts().last());
        v
    }

    pub fn get_bool(&self, name: &str) -> bool {
        let r = vr(name);
        let mut v = -1;
        let s = unsafe { lib().fmi2GetBoolean(self.c, &r, 1, &mut v) };
        assert_eq!(s, OK, "get {name}");
        v != 0
    }

    /// One communication step that must complete (OK, or Warning for a stop contact).
    pub fn step(&mut self, h: f64) {
        let s = unsafe { lib().fmi2DoStep(self.c, self.t, h, 1) };
        assert!(
            s == OK || s == WARNING,
            "fmi2DoStep({}, {h}) returned {s}: {:?}",
            self.t,
            self.log.texts().last()
        );
        self.t += h;
    }

    /// Messages of the `logEvents` category so far.
    pub fn events(&self) -> Vec<String> {
        self.log
            .messages
            .lock()
            .unwrap()
            .iter()
            .filter(|m| m.category == "logEvents")
            .map(|m| m.text.clone())
            .collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { lib().fmi2FreeInstance(self.c) }
    }
}

// ---------------------------------------------------------------------------------------------
// The specification's force laws, written again from docs/oleostrut.md.

/// The physical parameters (docs/oleostrut.md §2, §12), from the model description's start
/// values with overrides by FMI name.
#[derive(Debug, Clone, Copy)]
pub struct Spec {
    pub g: f64,
    pub p_atm: f64,
    pub m_u: f64,
    pub m_l: f64,
    pub k_t: f64,
    pub c_t: f64,
    pub s_max: f64,
    pub a_a: f64,
    pub a_h: f64,
    pub n: f64,
    pub v10: f64,
    pub p10: f64,
    pub v20: f64,
    pub p20: f64,
    pub rho: f64,
    pub nu: f64,
    pub d_o: f64,
    pub l_o: f64,
    pub n_c: f64,
    pub n_e: f64,
    pub f_c: f64,
    pub v_f: f64,
    pub k_e: f64,
    pub d_e: f64,
    pub v_0: f64,
    pub lambda: f64,
}

impl Spec {
    /// The defaults with `settings` applied (settings of non-physical variables are ignored).
    pub fn with(settings: &[(&str, Value)]) -> Spec {
        let get = |name: &str| -> f64 {
            for &(n, v) in settings.iter().rev() {
                if n == name {
                    return match v {
                        Value::R(x) => x,
                        Value::I(i) => i as f64,
                    };
                }
            }
            md().start(name)
        };
        Spec {
            g: get("gravity"),
            p_atm: get("ambient_pressure"),
            m_u: get("upper.mass"),
            m_l: get("lower.mass"),
            k_t: get("tire.stiffness"),
            c_t: get("tire.damping"),
            s_max: get("strut.stroke_max"),
            a_a: get("strut.area_pneumatic"),
            a_h: get("strut.area_hydraulic"),
            n: get("gas.polytropic_exponent"),
            v10: get("gas.primary.volume"),
            p10: get("gas.primary.pressure"),
            v20: get("gas.secondary.volume"),
            p20: get("gas.secondary.pressure"),
            rho: get("oil.density"),
            nu: get("oil.kinematic_viscosity"),
            d_o: get("orifice.diameter"),
            l_o: get("orifice.length"),
            n_c: get("orifice.count_compression"),
            n_e: get("orifice.count_extension"),
            f_c: get("friction.force"),
            v_f: get("friction.velocity_scale"),
            k_e: get("stop.stiffness"),
            d_e: get("stop.damping"),
            v_0: get("initial.sink_speed"),
            lambda: get("lift_fraction"),
        }
    }

    pub fn defaults() -> Spec {
        Spec::with(&[])
    }

    /// Break-over stroke s_b (§4.2); infinite for a single stage (§4.4).
    pub fn breakover(&self) -> f64 {
        if self.v20 == 0.0 {
            f64::INFINITY
        } else {
            self.v10 / self.a_a * (1.0 - (self.p10 / self.p20).powf(1.0 / self.n))
        }
    }

    pub fn stage2(&self, s: f64) -> bool {
        s > self.breakover()
    }

    /// Gas volumes (V_1, V_2) at stroke s (§4.1, §4.3): V_2 = V_20 on stage 1.
    pub fn volumes(&self, s: f64) -> (f64, f64) {
        if self.stage2(s) {
            let p = self.pressure(s);
            let v2 = self.v20 * (self.p20 / p).powf(1.0 / self.n);
            (self.v10 + self.v20 - self.a_a * s - v2, v2)
        } else {
            (self.v10 - self.a_a * s, self.v20)
        }
    }

    /// Absolute gas pressure p(s) (§4.1, §4.3).
    pub fn pressure(&self, s: f64) -> f64 {
        if self.stage2(s) {
            let c2 =
                self.v10 * self.p10.powf(1.0 / self.n) + self.v20 * self.p20.powf(1.0 / self.n);
            (c2 / (self.v10 + self.v20 - self.a_a * s)).powf(self.n)
        } else {
            self.p10 * (self.v10 / (self.v10 - self.a_a * s)).powf(self.n)
        }
    }

    /// The gas volume that is compressed: V_1, or V_1 + V_2 once the separator lifts (§4.5).
    pub fn active_volume(&self, s: f64) -> f64 {
        if self.stage2(s) {
            self.v10 + self.v20 - self.a_a * s
        } else {
            self.v10 - self.a_a * s
        }
    }

    /// F_g = (p − p_atm) A_a (§4.5).
    pub fn gas_force(&self, s: f64) -> f64 {
        (self.pressure(s) - self.p_atm) * self.a_a
    }

    /// K_g = n p A_a² / V_act (§4.5).
    pub fn gas_stiffness(&self, s: f64) -> f64 {
        self.n * self.pressure(s) * self.a_a * self.a_a / self.active_volume(s)
    }

    /// Work done on the gas from s = 0, net of ambient (§4.5), written charge by charge: each
    /// polytropic charge from (p_i0, V_i0) to (p, V_i) takes (p V_i − p_i0 V_i0)/(n − 1), or
    /// p_i0 V_i0 ln(V_i0/V_i) for n = 1; the secondary charge only once the separator lifts.
    pub fn gas_energy(&self, s: f64) -> f64 {
        let p = self.pressure(s);
        let (v1, v2) = self.volumes(s);
        let charge = |p0: f64, v0: f64, v: f64| {
            if (self.n - 1.0).abs() < 1e-12 {
                p0 * v0 * (v0 / v).ln()
            } else {
                (p * v - p0 * v0) / (self.n - 1.0)
            }
        };
        let mut u = charge(self.p10, self.v10, v1);
        if self.stage2(s) {
            u += charge(self.p20, self.v20, v2);
        }
        u - self.p_atm * self.a_a * s
    }

    /// Merritt's short-tube discharge coefficient at orifice velocity u (§5.1).
    pub fn discharge_coefficient(&self, u: f64) -> f64 {
        let xi = self.l_o * self.nu / (self.d_o * self.d_o * u);
        if xi < 0.02 {
            (1.5 + 13.74 * xi.sqrt()).powf(-0.5)
        } else {
            (2.28 + 64.0 * xi).powf(-0.5)
        }
    }

    /// Orifice velocity u = A_h |ṡ| / (N A_o) with N for the direction of ṡ (§5.1).
    pub fn orifice_velocity(&self, sdot: f64) -> f64 {
        let count = if sdot > 0.0 { self.n_c } else { self.n_e };
        let area = std::f64::consts::PI * self.d_o * self.d_o / 4.0;
        self.a_h * sdot.abs() / (count * area)
    }

    /// F_h = sgn(ṡ) A_h ρ u² / (2 C_d²) (§5.1).
    pub fn hydraulic_force(&self, sdot: f64) -> f64 {
        if sdot == 0.0 {
            return 0.0;
        }
        let u = self.orifice_velocity(sdot);
        let cd = self.discharge_coefficient(u);
        sdot.signum() * self.a_h * self.rho * u * u / (2.0 * cd * cd)
    }

    /// |ṡ| at which the flow in the direction of sign(ṡ) switches regime: ξ = 0.02 (§5.1).
    pub fn regime_switch_rate(&self, compression: bool) -> f64 {
        let u_star = 50.0 * self.l_o * self.nu / (self.d_o * self.d_o);
        let count = if compression { self.n_c } else { self.n_e };
        u_star * count * std::f64::consts::PI * self.d_o * self.d_o / 4.0 / self.a_h
    }

    /// F_f = F_c tanh(ṡ / v_f) (§5.2).
    pub fn friction_force(&self, sdot: f64) -> f64 {
        self.f_c * (sdot / self.v_f).tanh()
    }

    /// F_T + F_B (§5.3).
    pub fn stop_force(&self, s: f64, sdot: f64) -> f64 {
        let top = -s;
        let bottom = s - self.s_max;
        if top > 0.0 {
            -(top * (self.k_e - self.d_e * sdot)).max(0.0)
        } else if bottom > 0.0 {
            (bottom * (self.k_e + self.d_e * sdot)).max(0.0)
        } else {
            0.0
        }
    }

    /// The stops' elastic energy ½ k_e δ² (§5.3).
    pub fn stop_energy(&self, s: f64) -> f64 {
        let d = (-s).max(0.0) + (s - self.s_max).max(0.0);
        0.5 * self.k_e * d * d
    }

    /// F_s (§5.4).
    pub fn strut_force(&self, s: f64, sdot: f64) -> f64 {
        self.gas_force(s)
            + self.hydraulic_force(sdot)
            + self.friction_force(sdot)
            + self.stop_force(s, sdot)
    }

    /// F_t (§5.5).
    pub fn tire_force(&self, delta: f64, delta_dot: f64) -> f64 {
        if delta > 0.0 {
            (self.k_t * delta + self.c_t * delta_dot).max(0.0)
        } else {
            0.0
        }
    }

    /// ½ k_t δ² while in contact (§7).
    pub fn tire_energy(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            0.5 * self.k_t * delta * delta
        } else {
            0.0
        }
    }

    /// The stroke at which the strut at rest carries `load` (gas and stops, §8.1, §8.2), by
    /// bisection: the static force is increasing in s.
    pub fn equilibrium_stroke(&self, load: f64) -> f64 {
        let f = |s: f64| self.gas_force(s) + self.stop_force(s, 0.0) - load;
        let mut lo = -0.5;
        let mut hi = (self.v10 + self.v20) / self.a_a * (1.0 - 1e-12);
        assert!(f(lo) < 0.0 && f(hi) > 0.0, "no equilibrium for {load} N");
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Static stroke s_s on the ground (§8.1, with the lift of §12's `static` condition).
    pub fn static_stroke(&self) -> f64 {
        self.equilibrium_stroke((1.0 - self.lambda) * self.m_u * self.g)
    }

    /// In-air stroke at touchdown (§8.2), on the top-out stop.
    pub fn air_stroke(&self) -> f64 {
        self.equilibrium_stroke(-self.lambda * self.m_u * self.m_l * self.g / (self.m_u + self.m_l))
    }
}

/// Trapezoidal quadrature of equally or unequally spaced samples.
pub fn trapezoid(t: &[f64], y: &[f64]) -> f64 {
    t.windows(2)
        .zip(y.windows(2))
        .map(|(t, y)| 0.5 * (t[1] - t[0]) * (y[0] + y[1]))
        .sum()
}

// ---------------------------------------------------------------------------------------------
// Recorded runs.

/// The outputs a [`Sample`] holds, in this order.
pub const SAMPLED: [&str; 12] = [
    "upper.position",
    "upper.velocity",
    "lower.position",
    "lower.velocity",
    "strut.stroke",
    "strut.stroke_rate",
    "tire.deflection",
    "strut.force",
    "strut.hydraulic_force",
    "strut.friction_force",
    "strut.stop_force",
    "tire.force",
];

/// The outputs at one instant, with the inputs the FMU holds then (as the master knows them).
#[derive(Debug, Clone, Copy, Default)]
pub struct Sample {
    pub t: f64,
    pub y_u: f64,
    pub v_u: f64,
    pub y_l: f64,
    pub v_l: f64,
    pub s: f64,
    pub sdot: f64,
    pub delta: f64,
    pub f_s: f64,
    pub f_h: f64,
    pub f_f: f64,
    pub f_stop: f64,
    pub f_t: f64,
    /// Road rate ż_r held by the FMU.
    pub road_rate: f64,
    /// Attachment velocity v_A the FMU uses at this instant (attachment mode).
    pub v_a: f64,
}

impl Sample {
    pub fn read(f: &Fmu, road_rate: f64, v_a: f64) -> Sample {
        let v = f.get_many(&SAMPLED);
        Sample {
            t: f.t,
            y_u: v[0],
            v_u: v[1],
            y_l: v[2],
            v_l: v[3],
            s: v[4],
            sdot: v[5],
            delta: v[6],
            f_s: v[7],
            f_h: v[8],
            f_f: v[9],
            f_stop: v[10],
            f_t: v[11],
            road_rate,
            v_a,
        }
    }
}

/// A master-side drive of the attachment inputs: (y_A, v_A, a_A) at t.
pub type Drive<'a> = &'a dyn Fn(f64) -> (f64, f64, f64);

/// How the master hands the attachment drive to the FMU at each communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inputs {
    /// attachment.position and attachment.velocity set; the FMU extrapolates the position with
    /// the velocity over the step (§6.2).
    Held,
    /// The same plus fmi2SetRealInputDerivatives of attachment.velocity (= a_A), so that the
    /// velocity is linear and the position quadratic over the step.
    Derivatives,
}

/// One communication step: the outputs just after the master set its inputs at its start, just
/// before it sets the next ones at its end, and the position jump e = y_A(t_k+1) − (the FMU's
/// extrapolation to t_k+1) the next set applies (0 without a drive).
#[derive(Debug, Clone, Copy)]
pub struct Step {
    pub start: Sample,
    pub end: Sample,
    /// Acceleration of the attachment over the step as the FMU sees it (0 for held inputs).
    pub a_a: f64,
}

/// Runs `f` from its current time to `t_end` in steps of `h`, driving the attachment inputs with
/// `drive` (if any) at every communication point.
pub fn record(f: &mut Fmu, h: f64, t_end: f64, drive: Option<(Drive, Inputs)>) -> Vec<Step> {
    let n = ((t_end - f.t) / h).round() as usize;
    let mut steps = Vec::with_capacity(n);
    for _ in 0..n {
        let (v_a, a_a) = match drive {
            Some((d, mode)) => {
                let (y, v, a) = d(f.t);
                f.set_many(&["attachment.position", "attachment.velocity"], &[y, v]);
                if mode == Inputs::Derivatives {
                    f.set_derivative("attachment.velocity", a);
                    (v, a)
                } else {
                    (v, 0.0)
                }
            }
            None => (0.0, 0.0),
        };
        let start = Sample::read(f, 0.0, v_a);
        f.step(h);
        let end = Sample::read(f, 0.0, v_a + a_a * h);
        steps.push(Step { start, end, a_a });
    }
    steps
}
