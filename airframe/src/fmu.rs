//! Airframe as an [`FmuModel`]: value-reference dispatch, the exact communication step and the
//! model's part of the FMU state. Everything FMI-generic (C API, state machine, argument
//! checks, logging, snapshot format) is in the `fmi2-export` layer.

use model_description::{ModelInfo, Variable};

use crate::model::{advance, gear_work, Params, State, HEAVE, PITCH, ROLL};
use crate::variables::{self, vr, N_GEAR};
use fmi2_export::bytes::{ByteReader, ByteWriter};
use fmi2_export::{FmuModel, Logger, StepOutcome};

/// Version of this model's part of the FMU state; bump it when the layout changes.
const PAYLOAD_VERSION: u16 = 1;

/// The Real parameters in value-reference order of the table (saved in the FMU state).
fn real_parameters() -> impl Iterator<Item = &'static Variable> {
    variables::VARIABLES
        .iter()
        .filter(|v| v.causality == model_description::Causality::Parameter)
}

/// Attachment point (0-based) and field of a per-gear value reference.
fn gear_field(r: u32) -> Option<(usize, u32)> {
    if r < vr::GEAR_BASE {
        return None;
    }
    let i = ((r - vr::GEAR_BASE) / vr::GEAR_STRIDE) as usize;
    let field = (r - vr::GEAR_BASE) % vr::GEAR_STRIDE;
    (i < N_GEAR).then_some((i, field))
}

/// The field of `p` that the Real parameter `r` sets (its one spelling: the defaults, the
/// setter, the getter and the FMU state all go through it).
fn param_slot(p: &mut Params, r: u32) -> Option<&mut f64> {
    Some(match r {
        vr::GRAVITY => &mut p.gravity,
        vr::MASS => &mut p.mass,
        vr::INERTIA_PITCH => &mut p.inertia_pitch,
        vr::INERTIA_ROLL => &mut p.inertia_roll,
        vr::LIFT_FRACTION => &mut p.lift_fraction,
        vr::SINK_SPEED => &mut p.sink_speed,
        vr::CLEARANCE => &mut p.clearance,
        vr::INITIAL_PITCH => &mut p.pitch0,
        vr::INITIAL_PITCH_RATE => &mut p.pitch_rate0,
        vr::INITIAL_ROLL => &mut p.roll0,
        vr::INITIAL_ROLL_RATE => &mut p.roll_rate0,
        vr::ANGLE_LIMIT => &mut p.angle_limit,
        _ => match gear_field(r) {
            Some((i, vr::GEAR_X)) => &mut p.gear[i].0,
            Some((i, vr::GEAR_Y)) => &mut p.gear[i].1,
            _ => return None,
        },
    })
}

/// The start value of the Real `r` in the table (0 if it has none).
fn start(r: u32) -> f64 {
    variables::VARIABLES
        .iter()
        .find(|v| v.value_reference == r)
        .and_then(Variable::start_real)
        .unwrap_or(0.0)
}

/// The parameters at the table's start values, each set through its slot.
fn default_params() -> Params {
    let mut p = Params::default();
    for v in real_parameters() {
        let slot = param_slot(&mut p, v.value_reference)
            .unwrap_or_else(|| panic!("the table's parameter {} has no field", v.name));
        *slot = v.start_real().unwrap_or(0.0);
    }
    p
}

/// The state of one Airframe instance.
#[derive(Clone)]
pub struct AirframeFmu {
    params: Params,
    start_time: f64,
    time: f64,
    initialized: bool,
    state: State,
    /// Gear forces as last set by the master.
    forces: [f64; N_GEAR],
    /// fmi2SetRealInputDerivatives values for the next step only.
    force_slopes: [Option<f64>; N_GEAR],
    /// State at the start time.
    initial: State,
    /// Work of the gear forces and of the rotor lift since the start.
    gear_work: f64,
    lift_work: f64,
}

impl AirframeFmu {
    fn param_slot(&mut self, r: u32) -> Option<&mut f64> {
        param_slot(&mut self.params, r)
    }

    fn param(&self, r: u32) -> Option<f64> {
        param_slot(&mut self.params.clone(), r).map(|x| *x)
    }

    /// The state now: integrated, or the provisional initial state before initialization.
    fn current(&self) -> State {
        if self.initialized {
            self.state
        } else {
            self.params.initial_state()
        }
    }

    fn slopes(&self) -> [f64; N_GEAR] {
        std::array::from_fn(|i| self.force_slopes[i].unwrap_or(0.0))
    }

    fn potential(&self, s: &State) -> f64 {
        (1.0 - self.params.lift_fraction) * self.params.mass * self.params.gravity * s.q[HEAVE]
    }

    fn balance_error(&self) -> f64 {
        if !self.initialized {
            return 0.0;
        }
        let p = &self.params;
        let (s, s0) = (&self.state, &self.initial);
        p.kinetic_energy(s) - p.kinetic_energy(s0) + p.mass * p.gravity * (s.q[HEAVE] - s0.q[HEAVE])
            - self.gear_work
            - self.lift_work
    }

    fn output(&self, r: u32) -> Result<f64, String> {
        let s = self.current();
        let p = &self.params;
        let a = p.accelerations(&self.forces);
        if let Some((i, field)) = gear_field(r) {
            return match field {
                vr::GEAR_POSITION => Ok(p.point(i, &s.q)),
                vr::GEAR_VELOCITY => Ok(p.point(i, &s.v)),
                _ => Err(format!("value reference {r} is not a Real output")),
            };
        }
        Ok(match r {
            vr::HEAVE_POSITION => s.q[HEAVE],
            vr::HEAVE_VELOCITY => s.v[HEAVE],
            vr::HEAVE_ACCELERATION => a[HEAVE],
            vr::PITCH_ANGLE => s.q[PITCH],
            vr::PITCH_RATE => s.v[PITCH],
            vr::PITCH_ACCELERATION => a[PITCH],
            vr::ROLL_ANGLE => s.q[ROLL],
            vr::ROLL_RATE => s.v[ROLL],
            vr::ROLL_ACCELERATION => a[ROLL],
            vr::LOAD_FACTOR => self.forces.iter().sum::<f64>() / (p.mass * p.gravity),
            vr::ENERGY_KINETIC => p.kinetic_energy(&s),
            vr::ENERGY_POTENTIAL => self.potential(&s),
            vr::ENERGY_GEAR_WORK => self.gear_work,
            vr::ENERGY_BALANCE_ERROR => self.balance_error(),
            vr::INITIAL_HEAVE => p.initial_heave(),
            _ => return Err(format!("value reference {r} is not a Real output")),
        })
    }
}

impl FmuModel for AirframeFmu {
    const INFO: &'static ModelInfo = &variables::MODEL_INFO;
    const VARIABLES: &'static [Variable] = variables::VARIABLES;
    const GUID: &'static str = crate::GUID;

    fn new() -> Self {
        let forces = std::array::from_fn(|i| start(vr::gear(i + 1, vr::GEAR_FORCE)));
        AirframeFmu {
            params: default_params(),
            start_time: 0.0,
            time: 0.0,
            initialized: false,
            state: State::default(),
            forces,
            force_slopes: [None; N_GEAR],
            initial: State::default(),
            gear_work: 0.0,
            lift_work: 0.0,
        }
    }

    /// The tolerance is accepted and not needed: each step is solved exactly.
    fn setup_experiment(&mut self, _tolerance: Option<f64>, start_time: f64) -> Result<(), String> {
        self.start_time = start_time;
        self.time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &Logger) -> Result<(), String> {
        self.params.validate()?;
        self.time = self.start_time;
        self.state = self.params.initial_state();
        self.initial = self.state;
        self.gear_work = 0.0;
        self.lift_work = 0.0;
        self.initialized = true;
        log.event(&format!(
            "initialized at t = {}: heave {:.6} m, pitch {} rad, roll {} rad, sink speed {} m/s",
            self.time,
            self.state.q[HEAVE],
            self.state.q[PITCH],
            self.state.q[ROLL],
            self.params.sink_speed
        ));
        Ok(())
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn do_step(&mut self, h: f64, _log: &Logger) -> StepOutcome {
        if !self.initialized {
            return StepOutcome::Discard("the model is not initialized".into());
        }
        let p = &self.params;
        let slopes = self.slopes();
        let a0 = p.accelerations(&self.forces);
        let a1 = p.force_response(&slopes);
        let next = advance(&self.state, &a0, &a1, h);
        for (name, k) in [("pitch", PITCH), ("roll", ROLL)] {
            if !(next.q[k].abs() <= p.angle_limit) {
                return StepOutcome::Discard(format!(
                    "the {name} attitude would reach {:.4} rad at t = {}: beyond the small-angle \
                     limit kinematics.angle_limit = {} rad of the linearised kinematics; state \
                     kept at t = {}",
                    next.q[k],
                    self.time + h,
                    p.angle_limit,
                    self.time
                ));
            }
        }
        if next.q.iter().chain(&next.v).any(|x| !x.is_finite()) {
            return StepOutcome::Discard(format!("non-finite state at t = {}", self.time + h));
        }
        self.gear_work += gear_work(p, &self.state, &a0, &a1, &self.forces, &slopes, h);
        self.lift_work +=
            p.lift_fraction * p.mass * p.gravity * (next.q[HEAVE] - self.state.q[HEAVE]);
        // The forces the master set stay the inputs; a slope given for this step moved them
        // along the step, so the held value at the new time follows it.
        for (f, s) in self.forces.iter_mut().zip(&slopes) {
            *f += s * h;
        }
        self.state = next;
        self.time += h;
        self.force_slopes = [None; N_GEAR];
        StepOutcome::Complete
    }

    fn get_real(&self, r: u32) -> Result<f64, String> {
        if let Some(v) = self.param(r) {
            return Ok(v);
        }
        if let Some((i, vr::GEAR_FORCE)) = gear_field(r) {
            return Ok(self.forces[i]);
        }
        self.output(r)
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        if let Some((i, vr::GEAR_FORCE)) = gear_field(r) {
            self.forces[i] = value;
            return Ok(());
        }
        match self.param_slot(r) {
            Some(slot) => {
                *slot = value;
                Ok(())
            }
            None => Err(format!("value reference {r} is not a settable Real")),
        }
    }

    fn get_integer(&self, r: u32) -> Result<i32, String> {
        Err(format!("value reference {r} is not an Integer"))
    }

    fn set_integer(&mut self, r: u32, _value: i32) -> Result<(), String> {
        Err(format!("value reference {r} is not an Integer"))
    }

    fn get_boolean(&self, r: u32) -> Result<bool, String> {
        Err(format!("value reference {r} is not a Boolean"))
    }

    fn set_boolean(&mut self, r: u32, _value: bool) -> Result<(), String> {
        Err(format!("value reference {r} is not a Boolean"))
    }

    fn set_input_derivative(&mut self, r: u32, _order: i32, value: f64) -> Result<(), String> {
        match gear_field(r) {
            Some((i, vr::GEAR_FORCE)) => {
                self.force_slopes[i] = Some(value);
                Ok(())
            }
            _ => Err(format!("value reference {r} is not an input")),
        }
    }

    /// Exact first time derivatives at the current time, with the forces (and their slopes,
    /// if the master gave them for the coming step).
    fn output_derivative(&self, r: u32, _order: i32) -> Result<f64, String> {
        let s = self.current();
        let p = &self.params;
        let a = p.accelerations(&self.forces);
        let slopes = self.slopes();
        let da = p.force_response(&slopes);
        let power: f64 = (0..N_GEAR).map(|i| self.forces[i] * p.point(i, &s.v)).sum();
        if let Some((i, field)) = gear_field(r) {
            return match field {
                vr::GEAR_POSITION => Ok(p.point(i, &s.v)),
                vr::GEAR_VELOCITY => Ok(p.point(i, &a)),
                _ => Err(format!("value reference {r} is not a Real output")),
            };
        }
        let weight = (1.0 - p.lift_fraction) * p.mass * p.gravity;
        Ok(match r {
            vr::HEAVE_POSITION => s.v[HEAVE],
            vr::HEAVE_VELOCITY => a[HEAVE],
            vr::HEAVE_ACCELERATION => da[HEAVE],
            vr::PITCH_ANGLE => s.v[PITCH],
            vr::PITCH_RATE => a[PITCH],
            vr::PITCH_ACCELERATION => da[PITCH],
            vr::ROLL_ANGLE => s.v[ROLL],
            vr::ROLL_RATE => a[ROLL],
            vr::ROLL_ACCELERATION => da[ROLL],
            vr::LOAD_FACTOR => slopes.iter().sum::<f64>() / (p.mass * p.gravity),
            vr::ENERGY_KINETIC => power - weight * s.v[HEAVE],
            vr::ENERGY_POTENTIAL => weight * s.v[HEAVE],
            vr::ENERGY_GEAR_WORK => power,
            vr::ENERGY_BALANCE_ERROR => 0.0,
            _ => return Err(format!("value reference {r} is not a Real output")),
        })
    }

    fn save(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        w.u16(PAYLOAD_VERSION);
        for v in real_parameters() {
            w.f64(self.param(v.value_reference).unwrap_or(f64::NAN));
        }
        w.f64s(&[self.start_time, self.time]);
        w.bool(self.initialized);
        for s in [&self.state, &self.initial] {
            w.f64s(&s.q);
            w.f64s(&s.v);
        }
        w.f64s(&self.forces);
        for s in &self.force_slopes {
            w.bool(s.is_some());
            w.f64(s.unwrap_or(0.0));
        }
        w.f64s(&[self.gear_work, self.lift_work]);
        w.bytes
    }

    fn restore(payload: &[u8]) -> Result<Self, String> {
        let mut r = ByteReader::new(payload);
        let version = r.u16()?;
        if version != PAYLOAD_VERSION {
            return Err(format!("Airframe state version {version} is not supported"));
        }
        let mut m = AirframeFmu::new();
        let mut numbers = Vec::new();
        for v in real_parameters() {
            let x = r.f64()?;
            let slot = m
                .param_slot(v.value_reference)
                .ok_or_else(|| format!("{} is not a parameter", v.name))?;
            *slot = x;
            numbers.push(x);
        }
        let [start_time, time] = r.f64s()?;
        let initialized = r.bool()?;
        let mut states = [State::default(); 2];
        for s in &mut states {
            s.q = r.f64s()?;
            s.v = r.f64s()?;
        }
        let forces: [f64; N_GEAR] = r.f64s()?;
        let mut force_slopes = [None; N_GEAR];
        for s in &mut force_slopes {
            let given = r.bool()?;
            let value = r.f64()?;
            *s = given.then_some(value);
        }
        let [gear_work, lift_work] = r.f64s()?;
        r.finish()?;
        numbers.extend([start_time, time, gear_work, lift_work]);
        numbers.extend(states.iter().flat_map(|s| s.q.into_iter().chain(s.v)));
        numbers.extend(forces);
        numbers.extend(force_slopes.iter().flatten());
        if numbers.iter().any(|x| !x.is_finite()) {
            return Err("non-finite number in FMU state".into());
        }
        if initialized {
            m.params
                .validate()
                .map_err(|e| format!("FMU state holds an invalid parameter: {e}"))?;
        }
        m.start_time = start_time;
        m.time = time;
        m.initialized = initialized;
        m.state = states[0];
        m.initial = states[1];
        m.forces = forces;
        m.force_slopes = force_slopes;
        m.gear_work = gear_work;
        m.lift_work = lift_work;
        Ok(m)
    }
}
