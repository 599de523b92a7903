//! The rigid airframe: parameters, the equations of motion and their exact solution over a
//! communication step.
//!
//! # Coordinates and signs
//! Body axes at the centre of gravity (CG): x forward, y to starboard (right), z up. The heave z
//! is the CG's height above its reference position (every attachment point at its reference
//! height: strut fully extended, tyre touching level ground, so that OleoStrut's attachment
//! mode sees y_A = 0 there). Pitch θ is nose-up positive, roll φ right-wing-down positive.
//! Linearised small-angle kinematics: attachment point i at (x_i, y_i) is at height
//!
//! ```text
//! z_i = z + x_i θ − y_i φ,     ż_i = ż + x_i θ̇ − y_i φ̇.
//! ```
//!
//! # Equations of motion
//! With upward gear forces F_i at the attachment points and the rotor lift λ M g at the CG:
//!
//! ```text
//! M z̈ = Σ F_i − (1 − λ) M g,    I_yy θ̈ = Σ x_i F_i,    I_xx φ̈ = −Σ y_i F_i.
//! ```
//!
//! The power of the gear forces is Σ F_i ż_i, which is what these equations conserve.
//!
//! # Integration
//! The right-hand side depends only on the inputs, not on the state: over a communication step
//! the master holds each force constant, or (fmi2SetRealInputDerivatives) makes it linear in
//! time. The accelerations are then constant or linear in time, and the state at the end of
//! the step is a polynomial of degree 2 or 3 in h, evaluated exactly. There is no truncation
//! error to control: one evaluation per step is exact to round-off for any h.

use crate::variables::N_GEAR;

/// Index of each degree of freedom in [`State`].
pub const HEAVE: usize = 0;
pub const PITCH: usize = 1;
pub const ROLL: usize = 2;

/// Parameters, as set through the FMI interface.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Params {
    pub gravity: f64,
    pub mass: f64,
    pub inertia_pitch: f64,
    pub inertia_roll: f64,
    pub lift_fraction: f64,
    pub sink_speed: f64,
    pub clearance: f64,
    pub pitch0: f64,
    pub pitch_rate0: f64,
    pub roll0: f64,
    pub roll_rate0: f64,
    pub angle_limit: f64,
    /// (x_i, y_i) of each attachment point.
    pub gear: [(f64, f64); N_GEAR],
}

/// Positions (z, θ, φ) and velocities (ż, θ̇, φ̇).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub q: [f64; 3],
    pub v: [f64; 3],
}

impl Params {
    /// Parameters that make the model impossible, with the name of the parameter and the bound.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("mass", self.mass),
            ("inertia.pitch", self.inertia_pitch),
            ("inertia.roll", self.inertia_roll),
            ("kinematics.angle_limit", self.angle_limit),
        ];
        for (name, value) in positive {
            if !(value > 0.0) {
                return Err(format!("{name} = {value} must be > 0"));
            }
        }
        if !(self.gravity >= 0.0) {
            return Err(format!("gravity = {} must be >= 0", self.gravity));
        }
        if !(self.lift_fraction >= 0.0) {
            return Err(format!(
                "lift_fraction = {} must be >= 0",
                self.lift_fraction
            ));
        }
        for (name, angle) in [
            ("initial.pitch.angle", self.pitch0),
            ("initial.roll.angle", self.roll0),
        ] {
            if !(angle.abs() <= self.angle_limit) {
                return Err(format!(
                    "{name} = {angle} rad is outside the small-angle limit \
                     kinematics.angle_limit = {} rad",
                    self.angle_limit
                ));
            }
        }
        Ok(())
    }

    /// Height of attachment point `i` (0-based) for positions `q` = (z, θ, φ).
    #[inline]
    pub fn point(&self, i: usize, q: &[f64; 3]) -> f64 {
        let (x, y) = self.gear[i];
        q[HEAVE] + x * q[PITCH] - y * q[ROLL]
    }

    /// Initial heave: the lowest attachment point `clearance` above its reference height.
    pub fn initial_heave(&self) -> f64 {
        let lowest = (0..N_GEAR)
            .map(|i| self.point(i, &[0.0, self.pitch0, self.roll0]))
            .fold(f64::INFINITY, f64::min);
        let lowest = if lowest.is_finite() { lowest } else { 0.0 };
        self.clearance - lowest
    }

    pub fn initial_state(&self) -> State {
        State {
            q: [self.initial_heave(), self.pitch0, self.roll0],
            v: [-self.sink_speed, self.pitch_rate0, self.roll_rate0],
        }
    }

    /// Accelerations (z̈, θ̈, φ̈) under the gear forces, with the weight net of lift.
    pub fn accelerations(&self, forces: &[f64; N_GEAR]) -> [f64; 3] {
        let mut a = [-(1.0 - self.lift_fraction) * self.gravity, 0.0, 0.0];
        let rates = self.force_response(forces);
        for (ai, ri) in a.iter_mut().zip(rates) {
            *ai += ri;
        }
        a
    }

    /// The part of the accelerations that is linear in the forces (also the response to force
    /// slopes).
    pub fn force_response(&self, forces: &[f64; N_GEAR]) -> [f64; 3] {
        let (mut f, mut mx, mut my) = (0.0, 0.0, 0.0);
        for (&(x, y), &fi) in self.gear.iter().zip(forces) {
            f += fi;
            mx += x * fi;
            my -= y * fi;
        }
        [
            f / self.mass,
            mx / self.inertia_pitch,
            my / self.inertia_roll,
        ]
    }

    pub fn kinetic_energy(&self, s: &State) -> f64 {
        0.5 * (self.mass * s.v[HEAVE] * s.v[HEAVE]
            + self.inertia_pitch * s.v[PITCH] * s.v[PITCH]
            + self.inertia_roll * s.v[ROLL] * s.v[ROLL])
    }
}

/// The exact solution over a step of length `h` with accelerations `a0 + a1 τ`.
pub fn advance(s: &State, a0: &[f64; 3], a1: &[f64; 3], h: f64) -> State {
    let mut out = *s;
    for k in 0..3 {
        out.q[k] = s.q[k] + h * (s.v[k] + h * (a0[k] / 2.0 + h * a1[k] / 6.0));
        out.v[k] = s.v[k] + h * (a0[k] + h * a1[k] / 2.0);
    }
    out
}

/// Work ∫ F_i(τ) ż_i(τ) dτ over the step, exactly, for F_i = F0_i + F1_i τ and the motion of
/// [`advance`].
pub fn gear_work(
    p: &Params,
    s: &State,
    a0: &[f64; 3],
    a1: &[f64; 3],
    f0: &[f64; N_GEAR],
    f1: &[f64; N_GEAR],
    h: f64,
) -> f64 {
    let point = |v: &[f64; 3], i: usize| p.point(i, v);
    let mut w = 0.0;
    for i in 0..N_GEAR {
        // ż_i(τ) = c0 + c1 τ + c2 τ².
        let c0 = point(&s.v, i);
        let c1 = point(a0, i);
        let c2 = point(a1, i) / 2.0;
        let (h2, h3, h4) = (h * h, h * h * h, h * h * h * h);
        w += f0[i] * (c0 * h + c1 * h2 / 2.0 + c2 * h3 / 3.0)
            + f1[i] * (c0 * h2 / 2.0 + c1 * h3 / 3.0 + c2 * h4 / 4.0);
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> Params {
        Params {
            gravity: 9.80665,
            mass: 8700.0,
            inertia_pitch: 45000.0,
            inertia_roll: 8000.0,
            lift_fraction: 2.0 / 3.0,
            sink_speed: 3.05,
            clearance: 1e-3,
            pitch0: 0.05,
            pitch_rate0: 0.01,
            roll0: -0.02,
            roll_rate0: 0.03,
            angle_limit: 0.35,
            gear: [(3.5, 0.0), (-0.85, -1.35), (-0.85, 1.35)],
        }
    }

    #[test]
    fn static_loads_balance() {
        // The default geometry carries 1700 kg on the nose and 3500 kg on each main gear.
        let p = Params {
            lift_fraction: 0.0,
            ..params()
        };
        let g = p.gravity;
        let a = p.accelerations(&[1700.0 * g, 3500.0 * g, 3500.0 * g]);
        for ak in a {
            assert!(ak.abs() < 1e-12, "{a:?}");
        }
    }

    #[test]
    fn initial_heave_puts_the_lowest_point_at_the_clearance() {
        let p = params();
        let s = p.initial_state();
        let lowest = (0..N_GEAR)
            .map(|i| p.point(i, &s.q))
            .fold(f64::INFINITY, f64::min);
        assert!((lowest - p.clearance).abs() < 1e-15);
        // Nose up: the main gears are lowest; roll left-wing-down (φ < 0): the left main.
        assert!((p.point(1, &s.q) - lowest).abs() < 1e-15);
    }

    #[test]
    fn exact_step_matches_many_small_steps_and_closes_the_energy_balance() {
        let p = params();
        let s0 = p.initial_state();
        let (f0, f1) = ([2e4, 5e4, 4e4], [1e6, -2e6, 3e6]);
        let h = 0.01;
        let a0 = p.accelerations(&f0);
        let a1 = p.force_response(&f1);
        let one = advance(&s0, &a0, &a1, h);
        let w_one = gear_work(&p, &s0, &a0, &a1, &f0, &f1, h);

        // Splitting the step into pieces (each starting from the forces at its start) gives the
        // same result: the solution is exact, not an approximation of order h.
        let n = 7;
        let (mut s, mut w) = (s0, 0.0);
        for k in 0..n {
            let tau = h * k as f64 / n as f64;
            let f: [f64; 3] = std::array::from_fn(|i| f0[i] + f1[i] * tau);
            let (b0, b1) = (p.accelerations(&f), p.force_response(&f1));
            w += gear_work(&p, &s, &b0, &b1, &f, &f1, h / n as f64);
            s = advance(&s, &b0, &b1, h / n as f64);
        }
        for k in 0..3 {
            assert!((s.q[k] - one.q[k]).abs() < 1e-14, "{k}");
            assert!((s.v[k] - one.v[k]).abs() < 1e-12, "{k}");
        }
        assert!((w - w_one).abs() < 1e-9 * w_one.abs());

        // Kinetic + potential (weight net of lift) changes by exactly the gear work.
        let pot = |s: &State| (1.0 - p.lift_fraction) * p.mass * p.gravity * s.q[HEAVE];
        let de = p.kinetic_energy(&one) + pot(&one) - p.kinetic_energy(&s0) - pot(&s0);
        assert!(
            (de - w_one).abs() < 1e-10 * p.kinetic_energy(&s0),
            "{de} vs {w_one}"
        );
    }

    #[test]
    fn validation_names_the_parameter() {
        let mut p = params();
        p.mass = 0.0;
        assert!(p.validate().unwrap_err().contains("mass"));
        let mut p = params();
        p.roll0 = 0.5;
        assert!(p.validate().unwrap_err().contains("initial.roll.angle"));
        let mut p = params();
        p.inertia_pitch = f64::NAN;
        assert!(p.validate().unwrap_err().contains("inertia.pitch"));
    }
}
