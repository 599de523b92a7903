//! The exact Jacobian of the strut's right-hand side (docs/oleostrut.md §14.7): the partial
//! derivatives of [`StrutSystem::derivative`] with respect to the ten states and the four
//! inputs at the same instant, with the modes held, derived by hand.
//!
//! Every force law depends on the states and inputs only through six kinematic quantities
//! (stroke s, its rate ṡ, tyre deflection δ and its rate δ̇, the upper-end velocity v_up and the
//! road rate ṙ). Their gradients over the 14 variables `[x_0 .. x_9, z_r, ż_r, y_A, v_A]` are
//! constant vectors of ±1 entries; the physics helpers give the scalar slopes of each law
//! ([`crate::strut::physics::Strut::force_partials`], `Tire::force_partials`,
//! `Stops::elastic_slope`); each row below is the chain rule applied to one line of
//! `derivative`. Where a law is clamped (stops and tyre never pull) the derivative is the one
//! of the branch the value takes; on a kink itself it is the one-sided slope of that branch.

use super::dynamics::{
    StrutSystem, CONTACT, D_E, D_F, D_H, D_T, N_STATES, V_L, V_U, W_A, W_R, Y_L, Y_U,
};
use super::physics::modes::mode_bit;
use crate::solver::OutOfDomain;

/// Number of inputs (docs/oleostrut.md §12), in value-reference order.
pub const N_INPUTS: usize = 4;
/// Input column `road.height` z_r.
pub const ROAD_HEIGHT: usize = 0;
/// Input column `road.rate` ż_r.
pub const ROAD_RATE: usize = 1;
/// Input column `attachment.position` y_A.
pub const ATTACHMENT_POSITION: usize = 2;
/// Input column `attachment.velocity` v_A.
pub const ATTACHMENT_VELOCITY: usize = 3;

/// States and inputs side by side: the columns of one row.
const N_VARS: usize = N_STATES + N_INPUTS;
type Row = [f64; N_VARS];

/// ∂f/∂x and ∂f/∂u at one point, rows = components of the derivative (dense; most entries
/// are structurally zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobian {
    /// `states[i][j]` = ∂f_i/∂x_j.
    pub states: [[f64; N_STATES]; N_STATES],
    /// `inputs[i][k]` = ∂f_i/∂u_k, columns [`ROAD_HEIGHT`] .. [`ATTACHMENT_VELOCITY`].
    pub inputs: [[f64; N_INPUTS]; N_STATES],
}

/// The unit row of variable `j`.
fn unit(j: usize) -> Row {
    let mut r = [0.0; N_VARS];
    r[j] = 1.0;
    r
}

/// a·p + b·q.
fn combine(a: f64, p: &Row, b: f64, q: &Row) -> Row {
    std::array::from_fn(|j| a * p[j] + b * q[j])
}

impl StrutSystem<'_> {
    /// The Jacobian of [`Self::derivative`] at `(t, x)` with `modes` held, the inputs being
    /// those of the input track at `t`. `OutOfDomain` where `derivative` fails.
    pub fn jacobian(
        &self,
        t: f64,
        x: &[f64; N_STATES],
        modes: u32,
    ) -> Result<Jacobian, OutOfDomain> {
        let st = self.strut;
        let k = self.kinematics(t, x);
        let f = st.forces(k.s, k.sdot, modes)?;
        let fp = st.force_partials(k.s, k.sdot, modes)?;
        let contact = modes & mode_bit(CONTACT) != 0;
        let tire = st.tire_force(k.delta, k.delta_dot, contact);
        let (tire_delta, tire_delta_dot) = st.tire().force_partials(k.delta, k.delta_dot, contact);
        let kt = st.tire().stiffness();

        // Gradients of the kinematic quantities.
        let (upper_y, upper_v) = if st.attachment {
            (
                unit(N_STATES + ATTACHMENT_POSITION),
                unit(N_STATES + ATTACHMENT_VELOCITY),
            )
        } else {
            (unit(Y_U), unit(V_U))
        };
        let ds = combine(1.0, &unit(Y_L), -1.0, &upper_y);
        let dsdot = combine(1.0, &unit(V_L), -1.0, &upper_v);
        let ddelta = combine(1.0, &unit(N_STATES + ROAD_HEIGHT), -1.0, &unit(Y_L));
        let ddelta_dot = combine(1.0, &unit(N_STATES + ROAD_RATE), -1.0, &unit(V_L));
        let droad_rate = unit(N_STATES + ROAD_RATE);

        let dforce = combine(fp.total_s, &ds, fp.total_sdot, &dsdot);
        let dtire = combine(tire_delta, &ddelta, tire_delta_dot, &ddelta_dot);
        let zero = [0.0; N_VARS];

        let mut rows = [zero; N_STATES];
        if st.attachment {
            // dW_A/dt = −F_s v_A.
            rows[W_A] = combine(-k.v_upper, &dforce, -f.total, &upper_v);
        } else {
            rows[Y_U] = unit(V_U);
            rows[V_U] = combine(st.inv_upper_mass, &dforce, 0.0, &zero);
        }
        rows[Y_L] = unit(V_L);
        rows[V_L] = combine(st.inv_lower_mass, &dtire, -st.inv_lower_mass, &dforce);
        // d/dt D_h = F_h ṡ and D_f = F_f ṡ: (F + ṡ F') ∇ṡ.
        rows[D_H] = combine(f.hydraulic + k.sdot * fp.hydraulic_sdot, &dsdot, 0.0, &zero);
        rows[D_F] = combine(f.friction + k.sdot * fp.friction_sdot, &dsdot, 0.0, &zero);
        if contact {
            // (F_t − k_t δ) δ̇.
            let spring = combine(1.0, &dtire, -kt, &ddelta);
            rows[D_T] = combine(k.delta_dot, &spring, tire - kt * k.delta, &ddelta_dot);
        }
        // (F_T + F_B − elastic(s)) ṡ; the elastic part is chosen by the state, not the mode.
        let stops = st.stops();
        let dstop = combine(
            fp.stop_s - stops.elastic_slope(k.s),
            &ds,
            fp.stop_sdot,
            &dsdot,
        );
        rows[D_E] = combine(k.sdot, &dstop, f.stop - stops.elastic(k.s), &dsdot);
        // F_t ż_r.
        rows[W_R] = combine(k.road_rate, &dtire, tire, &droad_rate);

        Ok(Jacobian {
            states: rows.map(|r| std::array::from_fn(|j| r[j])),
            inputs: rows.map(|r| std::array::from_fn(|j| r[N_STATES + j])),
        })
    }
}
