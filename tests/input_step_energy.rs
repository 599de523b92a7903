//! A step of an input between two communication points does work at once, and the FMU books
//! it (docs/oleostrut.md §16). `road.height` set through fmi2SetReal jumps by Δz with the wheel
//! where it is, so the tyre deflection jumps by Δz and the road has done the work ∫ F_t dδ over
//! the jump; for a tyre force that grows with the deflection it lies between F_t(before)·Δz and
//! F_t(after)·Δz, a bound from the monotone force law alone, not from the model's energy terms.
//! A step of `attachment.position` must keep the energy balance closed. Found by mutation
//! testing (docs/mutation.md): the sign of the attachment's jump work was checked by no test.

mod independent;

use independent::*;
use Value::I;

#[test]
fn a_road_step_at_rest_books_the_tyre_work_of_the_jump() {
    let settings = [
        ("coupling", I(STANDALONE)),
        ("initial.condition", I(STATIC)),
    ];
    for dz in [1e-3, -1e-3, 5e-3] {
        let mut f = Fmu::start("road step", Some(1e-9), &settings);
        f.step(1e-3);
        let before = f.get_many(&["energy.road_work", "tire.force", "tire.deflection"]);
        f.set("road.height", dz);
        f.step(1e-6);
        let after = f.get_many(&["energy.road_work", "tire.force", "tire.deflection"]);
        let work = after[0] - before[0];
        assert_close("tyre deflection jump", after[2] - before[2], dz, 1e-9, 1e-6);
        let (a, b) = (before[1] * dz, after[1] * dz);
        let (lo, hi) = (a.min(b), a.max(b));
        let slack = 1e-6 * hi.abs().max(lo.abs());
        assert!(
            work >= lo - slack && work <= hi + slack,
            "road step {dz} m: road work {work} J outside [F_before dz, F_after dz] = [{lo}, {hi}] J \
             (F_t {} -> {} N)",
            before[1],
            after[1]
        );
    }
}

/// The same for the attachment input: a step of `attachment.position` between communication
/// points moves the stroke at once, and the work the attachment does, bounded by
/// strut.force·Δy before and after the jump, must be booked so that `energy.balance_error` stays
/// closed across the jump (to a millionth of that work).
#[test]
fn an_attachment_step_keeps_the_energy_balance_closed() {
    let settings = [
        ("coupling", I(ATTACHMENT)),
        ("initial.condition", I(STATIC)),
    ];
    for dy in [-1e-3, 1e-3] {
        let mut f = Fmu::start("attachment step", Some(1e-9), &settings);
        f.step(1e-3);
        let names = ["energy.balance_error", "strut.force", "attachment.position"];
        let before = f.get_many(&names);
        f.set("attachment.position", before[2] + dy);
        f.step(1e-6);
        let after = f.get_many(&names);
        let work = (before[1] * dy).abs().max((after[1] * dy).abs());
        assert!(
            work > 1.0,
            "attachment step {dy} m: the jump's work scale {work} J is too small to test (strut.force {} -> {} N)",
            before[1],
            after[1]
        );
        let change = after[0] - before[0];
        assert_le(
            &format!("|change of energy.balance_error| across an attachment step of {dy} m (work ~ {work} J)"),
            change.abs(),
            1e-6 * work,
        );
    }
}
