//! The FMI 2.0 Model Exchange functions, generic over the model. They share everything with
//! the Co-Simulation ones in `api.rs`: the instance, [`call`] (pointer and call-sequence
//! checks, panic containment, logging) and the slice checks; what is theirs is the length
//! check against the model's numbers of states and event indicators, and the phase changes of
//! the Model Exchange state machine (`phase.rs`).

use super::api::{call, slice, slice_mut, DISCARD, OK};
use super::phase;
use super::sys::*;
use super::{FmuModel, ModelExchange, Phase};

/// The model's Model Exchange interface (the call sequence already checked that the instance
/// is a Model Exchange one, which fmi2Instantiate grants only to a model that has it).
fn me<M: FmuModel>(model: &mut M) -> Result<&mut dyn ModelExchange, String> {
    model
        .model_exchange()
        .ok_or_else(|| "the model has no Model Exchange interface".to_string())
}

/// Refuses an array whose length is not the model's.
fn check_length(n: usize, expected: usize, what: &str) -> Result<(), String> {
    if n == expected {
        Ok(())
    } else {
        Err(format!("{what} is {n}, but the model has {expected}"))
    }
}

/// What the model fills in: the states (or their derivatives, nominals), or the event
/// indicators; it decides the length the array must have.
#[derive(Clone, Copy, PartialEq)]
enum Array {
    States,
    EventIndicators,
}

/// Fills the master's array of `n` reals through `read`, after checking its length against the
/// model's and its pointer; a value that is not finite is never handed out. A failure of `read`
/// (or a non-finite value) is answered with fmi2Error, or with fmi2Discard if `discard` (a point
/// outside the model's domain, which the master's solver retries with a smaller step).
///
/// # Safety
/// As [`call`]; `p` null or pointing to `n` elements.
unsafe fn read_array<M: FmuModel + Clone>(
    c: fmi2Component,
    function: &str,
    allowed: phase::Allowed,
    (p, n, array, discard): (*mut fmi2Real, usize, Array, bool),
    read: impl FnOnce(&dyn ModelExchange, &mut [f64]) -> Result<(), String>,
) -> fmi2Status {
    call::<M>(c, function, allowed, |inst| {
        let m = me(&mut inst.model)?;
        let (expected, what) = match array {
            Array::States => (m.number_of_states(), "nx"),
            Array::EventIndicators => (m.number_of_event_indicators(), "ni"),
        };
        check_length(n, expected, what)?;
        let out = slice_mut(p, n, "the array")?;
        let outcome = read(&*m, out).and_then(|()| match out.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(format!("element {i} is {}, not a finite number", out[i])),
            None => Ok(()),
        });
        match outcome {
            Ok(()) => Ok(OK),
            Err(reason) if discard => {
                inst.logger.discard(&format!("{function}: {reason}"));
                Ok(DISCARD)
            }
            Err(reason) => Err(reason),
        }
    })
}

/// # Safety
/// `c` as in the FMI 2.0 standard.
pub unsafe fn enter_event_mode<M: FmuModel + Clone>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2EnterEventMode", phase::ENTER_EVENT_MODE, |inst| {
        inst.phase = Phase::EventMode;
        Ok(OK)
    })
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn new_discrete_states<M: FmuModel + Clone>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    call::<M>(
        c,
        "fmi2NewDiscreteStates",
        phase::NEW_DISCRETE_STATES,
        |inst| {
            let info = info
                .as_mut()
                .ok_or("fmi2EventInfo pointer must not be NULL")?;
            let result = me(&mut inst.model)?.new_discrete_states(&inst.logger);
            match result {
                Ok(e) => {
                    info.newDiscreteStatesNeeded = e.new_discrete_states_needed as fmi2Boolean;
                    info.terminateSimulation = e.terminate_simulation as fmi2Boolean;
                    info.nominalsOfContinuousStatesChanged =
                        e.nominals_of_continuous_states_changed as fmi2Boolean;
                    info.valuesOfContinuousStatesChanged =
                        e.values_of_continuous_states_changed as fmi2Boolean;
                    info.nextEventTimeDefined = e.next_event_time.is_some() as fmi2Boolean;
                    info.nextEventTime = e.next_event_time.unwrap_or(0.0);
                    Ok(OK)
                }
                Err(message) => {
                    inst.phase = Phase::Error;
                    Err(message)
                }
            }
        },
    )
}

/// # Safety
/// `c` as in the FMI 2.0 standard.
pub unsafe fn enter_continuous_time_mode<M: FmuModel + Clone>(c: fmi2Component) -> fmi2Status {
    call::<M>(
        c,
        "fmi2EnterContinuousTimeMode",
        phase::ENTER_CONTINUOUS_TIME_MODE,
        |inst| {
            inst.phase = Phase::ContinuousTimeMode;
            Ok(OK)
        },
    )
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn completed_integrator_step<M: FmuModel + Clone>(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    call::<M>(
        c,
        "fmi2CompletedIntegratorStep",
        phase::COMPLETED_INTEGRATOR_STEP,
        |inst| {
            let enter = enter_event_mode
                .as_mut()
                .ok_or("enterEventMode pointer must not be NULL")?;
            let terminate = terminate_simulation
                .as_mut()
                .ok_or("terminateSimulation pointer must not be NULL")?;
            let end = me(&mut inst.model)?.completed_integrator_step(&inst.logger);
            *enter = end.enter_event_mode as fmi2Boolean;
            *terminate = end.terminate_simulation as fmi2Boolean;
            Ok(OK)
        },
    )
}

/// # Safety
/// `c` as in the FMI 2.0 standard.
pub unsafe fn set_time<M: FmuModel + Clone>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    call::<M>(c, "fmi2SetTime", phase::SET_TIME, |inst| {
        if !time.is_finite() {
            return Err(format!("time {time} is not finite"));
        }
        me(&mut inst.model)?.set_time(time)?;
        Ok(OK)
    })
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn set_continuous_states<M: FmuModel + Clone>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    call::<M>(
        c,
        "fmi2SetContinuousStates",
        phase::SET_CONTINUOUS_STATES,
        |inst| {
            let m = me(&mut inst.model)?;
            check_length(nx, m.number_of_states(), "nx")?;
            let x = slice(x, nx, "x")?;
            if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "x[{i}] = {} is not a finite number; the states were not changed",
                    x[i]
                ));
            }
            m.set_states(x)?;
            Ok(OK)
        },
    )
}

/// The four functions that fill an array of the master's: name, C name, phases, which array,
/// whether a failure is fmi2Discard, and the model's method.
macro_rules! reader {
    ($name:ident, $fmi:literal, $allowed:expr, $array:expr, $discard:expr, $read:expr) => {
        /// # Safety
        /// Pointer arguments as in the FMI 2.0 standard.
        pub unsafe fn $name<M: FmuModel + Clone>(
            c: fmi2Component,
            p: *mut fmi2Real,
            n: usize,
        ) -> fmi2Status {
            read_array::<M>(c, $fmi, $allowed, (p, n, $array, $discard), $read)
        }
    };
}

reader!(
    get_derivatives,
    "fmi2GetDerivatives",
    phase::GET_DERIVATIVES,
    Array::States,
    true,
    |m, dx| m.derivatives(dx)
);
reader!(
    get_event_indicators,
    "fmi2GetEventIndicators",
    phase::GET_EVENT_INDICATORS,
    Array::EventIndicators,
    false,
    |m, z| m.event_indicators(z)
);
reader!(
    get_continuous_states,
    "fmi2GetContinuousStates",
    phase::GET_CONTINUOUS_STATES,
    Array::States,
    false,
    |m, x| m.states(x)
);
reader!(
    get_nominals_of_continuous_states,
    "fmi2GetNominalsOfContinuousStates",
    phase::GET_NOMINALS,
    Array::States,
    false,
    |m, x| {
        m.nominals(x);
        Ok(())
    }
);
