//! The discrete regimes of the force laws, as bits of the `modes` word that
//! [`super::Strut::forces`] reads and the integrator holds fixed within a step: bit `i` set
//! while regime `i` is active. Which switching function moves each bit is the equations of
//! motion's business; the indices are theirs too (switching function `i` moves bit `i`).

/// Number of regimes (mode bits).
pub const COUNT: usize = 5;
/// Tyre contact (δ > 0).
pub const CONTACT: usize = 0;
/// Secondary gas stage (separator lifted, s > s_b).
pub const STAGE2: usize = 1;
/// Top-out stop engaged (s < 0).
pub const TOP_OUT: usize = 2;
/// Bottoming stop engaged (s > s_max).
pub const BOTTOMING: usize = 3;
/// Merritt's turbulent orifice branch (u > u*).
pub const TURBULENT: usize = 4;

/// The mode bit of regime `index`.
pub const fn mode_bit(index: usize) -> u32 {
    1 << index
}
