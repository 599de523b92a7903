//! The OleoStrut table with its Enumeration variables declared as Integer (min and max from the
//! enumeration's items), and its model information with modelIdentifier OleoStrutI: for
//! co-simulation engines that cannot set Enumeration variables (Ecos 0.7.2 drops them from the
//! model description). Derived at compile time from the standard table, so the two cannot drift.

use model_description::{Kind, ModelInfo, Variable};

use crate as base;

const N: usize = base::VARIABLES.len();

const fn item_range(type_name: &str) -> (i32, i32) {
    let types = base::MODEL_INFO.type_definitions;
    let mut t = 0;
    while t < types.len() {
        if str_eq(types[t].name, type_name) {
            let items = types[t].items;
            let (mut lo, mut hi) = (i32::MAX, i32::MIN);
            let mut i = 0;
            while i < items.len() {
                if items[i].1 < lo {
                    lo = items[i].1;
                }
                if items[i].1 > hi {
                    hi = items[i].1;
                }
                i += 1;
            }
            return (lo, hi);
        }
        t += 1;
    }
    panic!("enumeration type not defined")
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const fn integer_table() -> [Variable; N] {
    let mut out = [base::VARIABLES[0]; N];
    let mut i = 0;
    while i < N {
        let mut v = base::VARIABLES[i];
        if let Kind::Enumeration { type_name, start } = v.kind {
            let (lo, hi) = item_range(type_name);
            v.kind = Kind::Integer {
                start,
                min: Some(lo),
                max: Some(hi),
            };
        }
        out[i] = v;
        i += 1;
    }
    out
}

/// Every variable of OleoStrutI, in the order of modelDescription.xml.
pub const VARIABLES: &[Variable] = &integer_table();

pub const MODEL_INFO: ModelInfo = ModelInfo {
    model_name: "OleoStrutI",
    model_identifier: "OleoStrutI",
    description: "OleoStrut (double-stage oleo-pneumatic landing-gear strut) with the enumerations \
                  coupling (1 standalone, 2 attachment) and initial.condition (1 touchdown, 2 static) \
                  declared as Integer, for co-simulation engines that cannot set Enumeration variables",
    type_definitions: &[],
    ..base::MODEL_INFO
};
