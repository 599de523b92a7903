//! What FMI 3.0 adds to a variable table, shared by the FMI 3.0 model description (`xml3`) and
//! the FMI 3.0 export layer (crate `fmi3-export`), so that the two cannot disagree.

use crate::Variable;

/// The value reference of `time`, the independent variable every FMI 3.0 model description
/// declares (FMI 2.0 leaves it implicit): the first one after the table's.
pub fn time_value_reference(vars: &[Variable]) -> u32 {
    vars.iter()
        .map(|v| v.value_reference + 1)
        .max()
        .unwrap_or(0)
}
