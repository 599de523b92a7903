//! Initial states (docs/oleostrut.md §8.1, §8.2, §12) for each initial condition × coupling mode.

use super::dynamics::{Inputs, N_STATES, V_L, V_U, Y_L, Y_U};
use super::params::{Coupling, InitialCondition};
use super::physics::{solve, Strut};
use crate::solver::OutOfDomain;

/// Initial state at t0 (quadratures zero) for `params.initial_condition` × `params.coupling`:
///
/// * standalone touchdown (§8.2): y_L = z_r (δ = 0), v_U = v_L = −v_0, and the in-air
///   equilibrium stroke s_air from F_g(s) + F_T(s, 0) + F_B(s, 0) = −λ M_U M_L g/(M_U + M_L)
///   (s_air < 0, on the top-out stop, for any pre-charge above ambient); y_U = y_L − s_air;
/// * standalone static (§8.1 with lift): F_g(s) + F_T(s, 0) + F_B(s, 0) = (1 − λ) M_U g,
///   δ_s = ((1 − λ) M_U + M_L) g / k_t, y_L = z_r − δ_s, y_U = y_L − s, velocities 0; refused if
///   (1 − λ) M_U + M_L ≤ 0 (the gear would not stay on the ground);
/// * attachment touchdown: y_L = z_r, v_L = −v_0 (the stroke follows from the inputs);
/// * attachment static: v_L = v_A and the y_L at which F_t = F_s(y_L − y_A, 0) + M_L g with the
///   tyre law as it is (δ̇ = ż_r − v_A); where no such y_L has δ > 0 the wheel hangs:
///   F_s(s, 0) = −M_L g. (If c_t δ̇ > 0 at δ = 0 jumps across the balance, the wheel is placed
///   exactly touching, δ = 0.)
///
/// The unused `Y_U`, `V_U` slots of the attachment mode are 0.
pub fn initial_state(
    strut: &Strut,
    lift_fraction: f64,
    inputs: &Inputs,
) -> Result<[f64; N_STATES], String> {
    let p = strut.params();
    let g = p.gravity;
    let (m_u, m_l) = (p.upper_mass, p.lower_mass);
    let z_r = inputs.road_height;
    let mut x = [0.0; N_STATES];
    match (p.coupling, p.initial_condition) {
        (Coupling::Standalone, InitialCondition::Touchdown) => {
            let load = -lift_fraction * m_u * m_l * g / (m_u + m_l);
            let s_air = equilibrium(strut, load)?;
            x[Y_L] = z_r;
            x[Y_U] = z_r - s_air;
            x[V_U] = -p.sink_speed;
            x[V_L] = -p.sink_speed;
        }
        (Coupling::Standalone, InitialCondition::Static) => {
            let carried = (1.0 - lift_fraction) * m_u + m_l;
            if carried.is_nan() || carried <= 0.0 {
                return Err(format!(
                    "initial.condition = static: no static equilibrium on the ground with lift_fraction = {lift_fraction}: \
                     the lift exceeds the weight of the gear ((1 - lift_fraction) upper.mass + lower.mass = {carried} kg must be > 0)"
                ));
            }
            let s = equilibrium(strut, (1.0 - lift_fraction) * m_u * g)?;
            let delta = carried * g / p.tire_stiffness;
            x[Y_L] = z_r - delta;
            x[Y_U] = x[Y_L] - s;
        }
        (Coupling::Attachment, InitialCondition::Touchdown) => {
            x[Y_L] = z_r;
            x[V_L] = -p.sink_speed;
        }
        (Coupling::Attachment, InitialCondition::Static) => {
            let y_a = inputs.attachment_position;
            let v_a = inputs.attachment_velocity;
            let delta_dot = inputs.road_rate - v_a;
            let k_t = p.tire_stiffness;
            // In the stroke s = y_L − y_A: F_s(s, 0) + M_L g − F_t(δ(s)) is strictly increasing.
            let residual = |s: f64| -> (f64, f64) {
                match strut.static_force(s) {
                    Ok((f, df)) => {
                        let delta = z_r - y_a - s;
                        let tire = strut.tire_force(delta, delta_dot, delta > 0.0);
                        let dtire = if tire > 0.0 { k_t } else { 0.0 };
                        (f + m_l * g - tire, df + dtire)
                    }
                    Err(OutOfDomain) => (f64::INFINITY, f64::INFINITY),
                }
            };
            let guess = (z_r - y_a).min(0.5 * strut.stroke_limit());
            let s = solve::increasing_root(residual, guess, strut.stroke_limit()).ok_or_else(|| {
                format!(
                    "initial.condition = static (attachment): no wheel position balances the strut at \
                     attachment.position = {y_a} m, road.height = {z_r} m"
                )
            })?;
            x[Y_L] = y_a + s;
            x[V_L] = v_a;
        }
    }
    Ok(x)
}

fn equilibrium(strut: &Strut, load: f64) -> Result<f64, String> {
    strut.equilibrium_stroke(load).ok_or_else(|| {
        format!(
            "no equilibrium stroke for a strut load of {load} N: the gas volume would vanish first \
             (check gas.primary.volume, gas.primary.pressure and upper.mass)"
        )
    })
}
