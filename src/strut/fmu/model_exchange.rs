//! OleoStrut's FMI 2.0 Model Exchange interface (docs/oleostrut.md §16.7): the ten states of
//! the integrator's vector are the master's, the five switching functions are its event
//! indicators, and the modes change only at fmi2NewDiscreteStates, with the integrator's own
//! restart rule, so that an event is resolved as in Co-Simulation.

use super::super::dynamics::{StrutSystem, N_EVENTS, N_STATES};
use super::{describe, Interface, StrutFmu};
use crate::fmi2::{EventInfo, Logger, ModelExchange, StepEnd};
use crate::solver::{Event, HybridSystem, Integrator};

impl<I: Interface> StrutFmu<I> {
    /// The system at the current time with the master's inputs, the strut and the held modes:
    /// everything of Model Exchange is computed through it.
    fn with_system<T>(
        &self,
        body: impl FnOnce(&StrutSystem<'_>, u32) -> Result<T, String>,
    ) -> Result<T, String> {
        let strut = self.strut.as_ref().ok_or("the model is not initialized")?;
        let modes = self.modes.ok_or("not a Model Exchange instance")?;
        body(&self.system(strut, self.inputs), modes)
    }

    /// The gas volume vanished (the only way out of the right-hand side's domain, §16.3).
    fn out_of_domain(&self) -> String {
        format!(
            "the gas volume collapses at t = {} s (stroke {:.6} m): outside the model's domain",
            self.time,
            self.stroke()
        )
    }
}

impl<I: Interface> ModelExchange for StrutFmu<I> {
    fn number_of_states(&self) -> usize {
        N_STATES
    }

    fn number_of_event_indicators(&self) -> usize {
        N_EVENTS
    }

    fn start(&mut self, log: &Logger) -> Result<(), String> {
        let strut = self.strut.clone().ok_or("the model is not initialized")?;
        let sys = self.system(&strut, self.inputs);
        let modes = Integrator::<N_STATES, N_EVENTS>::restart_modes(&sys, self.time, &self.x);
        self.modes = Some(modes);
        log.event(&format!(
            "Model Exchange from t = {} s: initial modes {modes:#07b} (bit 0 touchdown, 1 \
             second stage, 2 top-out, 3 bottoming, 4 turbulent)",
            self.time
        ));
        Ok(())
    }

    fn set_time(&mut self, t: f64) -> Result<(), String> {
        self.time = t;
        Ok(())
    }

    fn states(&self, x: &mut [f64]) -> Result<(), String> {
        x.copy_from_slice(&self.x);
        Ok(())
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.x.copy_from_slice(x);
        Ok(())
    }

    /// The scales of the integrator's absolute tolerances (docs/oleostrut.md §14.2): 0.1 m,
    /// 1 m/s and the landing's energy scale.
    fn nominals(&self, nominals: &mut [f64]) {
        let scales = match self.strut() {
            Ok(strut) => self.system(&strut, self.inputs).absolute_tolerances(1.0),
            Err(_) => [1.0; N_STATES], // parameters not (yet) valid: no better scale
        };
        nominals.copy_from_slice(&scales);
    }

    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        self.with_system(|sys, modes| {
            let mut d = [0.0; N_STATES];
            sys.derivative(self.time, &self.x, modes, &mut d)
                .map_err(|_| self.out_of_domain())?;
            dx.copy_from_slice(&d);
            Ok(())
        })
    }

    fn event_indicators(&self, z: &mut [f64]) -> Result<(), String> {
        self.with_system(|sys, _| {
            let mut g = [0.0; N_EVENTS];
            sys.switching(self.time, &self.x, &mut g);
            z.copy_from_slice(&g);
            Ok(())
        })
    }

    /// The modes of the current point by the integrator's restart rule: bit i set where
    /// g_i > 0, and where g_i is exactly 0 the side the motion goes to. Each mode change is
    /// logged as the event it is; the states never jump, so the master need not re-read them.
    fn new_discrete_states(&mut self, log: &Logger) -> Result<EventInfo, String> {
        let (old, new) = self.with_system(|sys, old| {
            let new = Integrator::<N_STATES, N_EVENTS>::restart_modes(sys, self.time, &self.x);
            let mut d = [0.0; N_STATES];
            sys.derivative(self.time, &self.x, new, &mut d)
                .map_err(|_| self.out_of_domain())?;
            Ok((old, new))
        })?;
        let mut changed = old ^ new;
        while changed != 0 {
            let index = changed.trailing_zeros() as usize;
            changed &= changed - 1;
            let event = Event {
                time: self.time,
                index,
                rising: new & (1 << index) != 0,
            };
            log.event(&format!("t = {:.9} s: {}", self.time, describe(&event)));
        }
        self.modes = Some(new);
        Ok(EventInfo::default())
    }

    /// Nothing to do at an accepted step but to check that the gas still has a volume: if the
    /// accepted state left the domain, the run cannot go on (terminateSimulation).
    fn completed_integrator_step(&mut self, log: &Logger) -> StepEnd {
        let mut d = [0.0; N_STATES];
        let inside = self
            .with_system(|sys, modes| {
                sys.derivative(self.time, &self.x, modes, &mut d)
                    .map_err(|_| self.out_of_domain())
            })
            .map_err(|e| log.warning(&format!("fmi2CompletedIntegratorStep: {e}; terminate")));
        StepEnd {
            enter_event_mode: false,
            terminate_simulation: inside.is_err(),
        }
    }
}
