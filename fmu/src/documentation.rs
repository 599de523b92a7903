//! `documentation/index.html`: one self-contained page (inline CSS, no scripts, no external
//! resources). The prose of each model lives in HTML files ([`Prose`]: `fmu/doc/*.html` for
//! OleoStrut, `airframe/doc/*.html` for Airframe); every table that describes the interface
//! (variables, units, enumerations, capabilities, log categories, default experiment) is
//! generated here from the same variable table as modelDescription.xml.

use std::fmt::Write;

use model_description::{Causality, Initial, Kind, ModelInfo, Variability, Variable};

const STYLE: &str = include_str!("../doc/style.css");

/// A model's hand-written sections, in page order. Section 1 (`id="overview"`), 2 (`model`),
/// 4 (`departures`) and 5 (`usage`) start with their own `<h2>`; `fmi` continues section 6
/// after the generated capability table (6.2, 6.3, ...).
pub struct Prose {
    pub overview: &'static str,
    pub model: &'static str,
    /// A sentence (with a trailing space) on what the defaults describe, or empty.
    pub defaults_note: &'static str,
    /// Title of section 4 in the table of contents.
    pub departures_title: &'static str,
    pub departures: &'static str,
    pub usage: &'static str,
    pub fmi: &'static str,
}

/// Escapes text for HTML element content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Shortest round-trip representation, as in modelDescription.xml.
fn real(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_owned).unwrap_or(s)
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn opt_real(x: Option<f64>) -> String {
    x.map(real).unwrap_or_default()
}

fn opt_int(x: Option<i32>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// (type, unit, display unit, start, min, max) cells of a variable, already escaped.
fn kind_cells(info: &ModelInfo, v: &Variable) -> [String; 6] {
    match v.kind {
        Kind::Real {
            start,
            unit,
            display_unit,
            min,
            max,
        } => {
            let start = match (start, v.initial) {
                (Some(s), _) => real(s),
                (None, Some(Initial::Calculated)) | (None, None) => "(calculated)".to_owned(),
                (None, _) => String::new(),
            };
            [
                "Real".to_owned(),
                escape(unit),
                escape(display_unit),
                start,
                opt_real(min),
                opt_real(max),
            ]
        }
        Kind::Integer { start, min, max } => [
            "Integer".to_owned(),
            String::new(),
            String::new(),
            opt_int(start),
            opt_int(min),
            opt_int(max),
        ],
        Kind::Enumeration { type_name, start } => {
            let items = info
                .type_definitions
                .iter()
                .find(|t| t.name == type_name)
                .map(|t| t.items)
                .unwrap_or(&[]);
            let label = |value: i32| {
                items
                    .iter()
                    .find(|i| i.1 == value)
                    .map(|i| format!("{value} ({})", escape(i.0)))
            };
            let (lo, hi) = (
                items.iter().map(|i| i.1).min(),
                items.iter().map(|i| i.1).max(),
            );
            [
                format!("Enumeration {}", escape(type_name)),
                String::new(),
                String::new(),
                start.and_then(label).unwrap_or_else(|| opt_int(start)),
                lo.and_then(label).unwrap_or_default(),
                hi.and_then(label).unwrap_or_default(),
            ]
        }
        Kind::Boolean { start } => {
            let start = match start {
                Some(b) => b.to_string(),
                None => "(calculated)".to_owned(),
            };
            [
                "Boolean".to_owned(),
                String::new(),
                String::new(),
                start,
                String::new(),
                String::new(),
            ]
        }
    }
}

fn variables_table(out: &mut String, info: &ModelInfo, vars: &[Variable]) {
    out.push_str(
        "<table class=\"vars\">\n<tr><th>name</th><th>causality</th><th>variability</th><th>type</th>\
         <th>unit</th><th>display unit</th><th>default / start</th><th>min</th><th>max</th>\
         <th>value ref.</th><th>description</th></tr>\n",
    );
    for v in vars {
        let [ty, unit, display, start, min, max] = kind_cells(info, v);
        let c = causality(v.causality);
        let _ = writeln!(
            out,
            "<tr class=\"{c}\"><td>{}</td><td>{c}</td><td>{}</td><td>{ty}</td><td>{unit}</td>\
             <td>{display}</td><td class=\"num\">{start}</td><td class=\"num\">{min}</td>\
             <td class=\"num\">{max}</td><td class=\"num\">{}</td><td>{}</td></tr>",
            escape(v.name),
            variability(v.variability),
            v.value_reference,
            escape(v.description),
        );
    }
    out.push_str("</table>\n");
}

fn units_table(out: &mut String, info: &ModelInfo) {
    out.push_str("<table>\n<tr><th>unit</th><th>SI base units</th><th>display units (display = factor &times; value + offset)</th></tr>\n");
    for u in info.units {
        let base: Vec<String> = [("kg", u.kg), ("m", u.m), ("s", u.s)]
            .iter()
            .filter(|(_, e)| *e != 0)
            .map(|(n, e)| {
                if *e == 1 {
                    (*n).to_owned()
                } else {
                    format!("{n}<sup>{e}</sup>")
                }
            })
            .collect();
        let base = if base.is_empty() {
            "dimensionless".to_owned()
        } else {
            base.join("&middot;")
        };
        let display: Vec<String> = u
            .display
            .iter()
            .map(|d| {
                let offset = if d.offset != 0.0 {
                    format!(" + {}", real(d.offset))
                } else {
                    String::new()
                };
                format!("{} (&times;{}{offset})", escape(d.name), real(d.factor))
            })
            .collect();
        let _ = writeln!(
            out,
            "<tr><td><code>{}</code></td><td>{base}</td><td>{}</td></tr>",
            escape(u.name),
            display.join(", ")
        );
    }
    out.push_str("</table>\n");
}

fn enumerations(out: &mut String, info: &ModelInfo) {
    for t in info.type_definitions {
        let _ = writeln!(
            out,
            "<p><b>{}</b>: {}</p>\n<table>\n<tr><th>value</th><th>name</th><th>meaning</th></tr>",
            escape(t.name),
            escape(t.description)
        );
        for (name, value, description) in t.items {
            let _ = writeln!(
                out,
                "<tr><td>{value}</td><td><code>{}</code></td><td>{}</td></tr>",
                escape(name),
                escape(description)
            );
        }
        out.push_str("</table>\n");
    }
}

fn capabilities(out: &mut String, info: &ModelInfo) {
    let c = &info.capabilities;
    let rows: [(&str, String, &str); 10] = [
        (
            "canHandleVariableCommunicationStepSize",
            c.can_handle_variable_communication_step_size.to_string(),
            "any h &gt; 0 in every fmi2DoStep",
        ),
        (
            "canInterpolateInputs",
            c.can_interpolate_inputs.to_string(),
            "fmi2SetRealInputDerivatives, order 1: inputs are extrapolated linearly over the step",
        ),
        (
            "maxOutputDerivativeOrder",
            c.max_output_derivative_order.to_string(),
            "fmi2GetRealOutputDerivatives, first derivatives of the Real outputs",
        ),
        (
            "canGetAndSetFMUstate",
            c.can_get_and_set_fmu_state.to_string(),
            "fmi2GetFMUstate / fmi2SetFMUstate / fmi2FreeFMUstate",
        ),
        (
            "canSerializeFMUstate",
            c.can_serialize_fmu_state.to_string(),
            "fmi2SerializedFMUstateSize / fmi2SerializeFMUstate / fmi2DeSerializeFMUstate",
        ),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            c.can_be_instantiated_only_once_per_process.to_string(),
            "independent instances, also in different threads",
        ),
        (
            "canNotUseMemoryManagementFunctions",
            "true".to_owned(),
            "the FMU allocates its own memory and does not call allocateMemory/freeMemory",
        ),
        ("needsExecutionTool", "false".to_owned(), "self-contained"),
        (
            "canRunAsynchronuously",
            "false".to_owned(),
            "fmi2DoStep returns when the step is done (fmi2Pending is never returned)",
        ),
        ("providesDirectionalDerivative", "false".to_owned(), ""),
    ];
    out.push_str("<table>\n<tr><th>flag</th><th>value</th><th>meaning</th></tr>\n");
    for (flag, value, meaning) in rows {
        let _ = writeln!(
            out,
            "<tr><td><code>{flag}</code></td><td>{value}</td><td>{meaning}</td></tr>"
        );
    }
    out.push_str("</table>\n");
}

fn log_categories(out: &mut String, info: &ModelInfo) {
    out.push_str("<table>\n<tr><th>category</th><th>messages</th></tr>\n");
    for c in info.log_categories {
        let _ = writeln!(
            out,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            escape(c.name),
            escape(c.description)
        );
    }
    out.push_str("</table>\n<p>Enable them with <code>fmi2SetDebugLogging</code> (an empty list of categories switches all of them).</p>\n");
}

/// The complete page.
pub fn index_html(info: &ModelInfo, vars: &[Variable], guid: &str, prose: &Prose) -> String {
    let mut out = String::with_capacity(96 * 1024);
    let name = escape(info.model_name);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{name} &ndash; FMI 2.0 Co-Simulation FMU</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n\
         <h1>{name}</h1>\n<p class=\"subtitle\">{}</p>\n<table class=\"meta\">\n\
         <tr><td>FMI</td><td>2.0, Co-Simulation, modelIdentifier <code>{}</code></td></tr>\n\
         <tr><td>version</td><td>{}</td></tr>\n<tr><td>GUID</td><td><code>{}</code></td></tr>\n\
         <tr><td>generated by</td><td>{}</td></tr>\n<tr><td>license</td><td>{}</td></tr>\n</table>\n",
        escape(info.description),
        escape(info.model_identifier),
        escape(info.version),
        escape(guid),
        escape(info.generation_tool),
        escape(info.license),
    );
    let _ = write!(
        out,
        "<nav><ol>\n<li><a href=\"#overview\">What this FMU is</a></li>\n\
         <li><a href=\"#model\">The model in words and equations</a></li>\n\
         <li><a href=\"#variables\">Variables, units and defaults</a></li>\n\
         <li><a href=\"#departures\">{}</a></li>\n\
         <li><a href=\"#usage\">Using it from FMPy</a></li>\n\
         <li><a href=\"#fmi\">FMI capabilities, FMU state, errors, logging</a></li>\n</ol></nav>\n",
        escape(prose.departures_title),
    );
    out.push_str(prose.overview);
    out.push_str(prose.model);

    let count = |c: Causality| vars.iter().filter(|v| v.causality == c).count();
    let _ = writeln!(
        out,
        "<h2 id=\"variables\">3. Variables, units and defaults</h2>\n<p>All {} variables of \
         modelDescription.xml ({} parameters, {} inputs, {} outputs, {} calculated parameters), in its \
         order. {}Values are in the SI unit; the display unit is \
         what tools may show. Names follow <code>variableNamingConvention=\"structured\"</code>.</p>",
        vars.len(),
        count(Causality::Parameter),
        count(Causality::Input),
        count(Causality::Output),
        count(Causality::CalculatedParameter),
        prose.defaults_note,
    );
    variables_table(&mut out, info, vars);
    out.push_str("<h3 id=\"units\">3.1 Units</h3>\n");
    units_table(&mut out, info);
    out.push_str("<h3 id=\"enumerations\">3.2 Enumerations</h3>\n");
    enumerations(&mut out, info);
    let de = &info.default_experiment;
    let _ = writeln!(
        out,
        "<h3 id=\"experiment\">3.3 Default experiment</h3>\n<p>startTime {} s, stopTime {} s, \
         stepSize {} s, tolerance {}.</p>",
        real(de.start_time),
        real(de.stop_time),
        real(de.step_size),
        real(de.tolerance),
    );

    out.push_str(prose.departures);
    out.push_str(prose.usage);
    out.push_str("<h2 id=\"fmi\">6. FMI capabilities, FMU state, errors, logging</h2>\n<h3 id=\"capabilities\">6.1 Capability flags</h3>\n<p>Each flag is true only where it is implemented and tested.</p>\n");
    capabilities(&mut out, info);
    out.push_str(prose.fmi);
    out.push_str("<h3 id=\"logging\">6.4 Log categories</h3>\n");
    log_categories(&mut out, info);
    let _ = write!(
        out,
        "<footer>{} &mdash; generated from the variable table that also generates modelDescription.xml.</footer>\n</body>\n</html>\n",
        escape(info.generation_tool)
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{Model, AIRFRAME, MODELS, OLEOSTRUT};

    fn page(m: &Model) -> (String, String) {
        let guid = model_description::xml::guid(m.info, m.variables).unwrap();
        (index_html(m.info, m.variables, &guid, m.prose), guid)
    }

    #[test]
    fn escaping() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;"
        );
    }

    #[test]
    fn page_lists_every_variable_and_is_self_contained() {
        for m in MODELS {
            let (html, guid) = page(m);
            for v in m.variables {
                assert!(
                    html.contains(&format!("<td>{}</td>", escape(v.name))),
                    "{}: {}",
                    m.key,
                    v.name
                );
                assert!(html.contains(&escape(v.description)), "{}", v.name);
            }
            for u in m.info.units {
                assert!(
                    html.contains(&format!("<code>{}</code>", escape(u.name))),
                    "{}",
                    u.name
                );
            }
            assert!(html.contains(&guid));
            for id in [
                "overview",
                "model",
                "variables",
                "departures",
                "usage",
                "fmi",
                "state",
                "errors",
            ] {
                assert!(
                    html.contains(&format!("id=\"{id}\"")),
                    "{}: section {id}",
                    m.key
                );
            }
            // No external resources.
            for needle in ["http://", "https://", "<script", "<link", "src=", "@import"] {
                assert!(!html.contains(needle), "{}: {needle}", m.key);
            }
            assert_eq!(html, page(m).0);
        }
        let (strut, _) = page(&OLEOSTRUT);
        assert!(strut.contains("0.005026548245743669"));
        assert!(strut.contains("1 (standalone)"));
        assert!(strut.contains("Lee, Lee &amp; Kim"));
        let (airframe, _) = page(&AIRFRAME);
        assert!(airframe.contains("small-angle"));
        assert!(airframe.contains("<td>gear[2].force</td>"));
    }
}
