//! The FMI 2.0 Model Exchange functions, generic over the model. They share everything with
//! the Co-Simulation ones in `api.rs`: the instance, [`call`] (pointer and call-sequence
//! checks, panic containment, logging) and the slice checks; what is theirs is the length
//! check against the model's numbers of states and event indicators, and the phase changes of
//! the Model Exchange state machine (`phase.rs`).

use super::api::{call, slice, slice_mut, CallResult, Instance, DISCARD, OK};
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

/// Runs `body` with the model's Model Exchange interface and an array of the model's number of
/// states (`states == true`) or event indicators, checked for its length and pointer.
///
/// # Safety
/// As [`call`]; `p` null or pointing to `n` elements.
unsafe fn with_array<M: FmuModel + Clone, T>(
    c: fmi2Component,
    function: &str,
    allowed: phase::Allowed,
    (p, n, states): (*mut T, usize, bool),
    body: impl FnOnce(&mut Instance<M>, &mut [T]) -> CallResult,
) -> fmi2Status {
    call::<M>(c, function, allowed, |inst| {
        let m = me(&mut inst.model)?;
        let (expected, what) = if states {
            (m.number_of_states(), "nx")
        } else {
            (m.number_of_event_indicators(), "ni")
        };
        check_length(n, expected, what)?;
        let array = slice_mut(p, n, if states { "x" } else { "eventIndicators" })?;
        body(inst, array)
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

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn get_derivatives<M: FmuModel + Clone>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_array::<M, _>(
        c,
        "fmi2GetDerivatives",
        phase::GET_DERIVATIVES,
        (dx, nx, true),
        |inst, dx| {
            // Outside the model's domain the standard's answer is fmi2Discard: the master's
            // solver retries with a smaller step.
            let outcome = me(&mut inst.model)?.derivatives(dx).and_then(|()| {
                match dx.iter().position(|v| !v.is_finite()) {
                    Some(i) => Err(format!("the derivative dx[{i}] is {}", dx[i])),
                    None => Ok(()),
                }
            });
            match outcome {
                Ok(()) => Ok(OK),
                Err(reason) => {
                    inst.logger
                        .discard(&format!("fmi2GetDerivatives: {reason}"));
                    Ok(DISCARD)
                }
            }
        },
    )
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn get_event_indicators<M: FmuModel + Clone>(
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    with_array::<M, _>(
        c,
        "fmi2GetEventIndicators",
        phase::GET_EVENT_INDICATORS,
        (z, ni, false),
        |inst, z| {
            me(&mut inst.model)?.event_indicators(z)?;
            match z.iter().position(|v| !v.is_finite()) {
                Some(i) => Err(format!("event indicator {i} is {}", z[i])),
                None => Ok(OK),
            }
        },
    )
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn get_continuous_states<M: FmuModel + Clone>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_array::<M, _>(
        c,
        "fmi2GetContinuousStates",
        phase::GET_CONTINUOUS_STATES,
        (x, nx, true),
        |inst, x| {
            me(&mut inst.model)?.states(x)?;
            Ok(OK)
        },
    )
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn get_nominals_of_continuous_states<M: FmuModel + Clone>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_array::<M, _>(
        c,
        "fmi2GetNominalsOfContinuousStates",
        phase::GET_NOMINALS,
        (x, nx, true),
        |inst, x| {
            me(&mut inst.model)?.nominals(x);
            Ok(OK)
        },
    )
}
