//! The derived equations in human-readable form, plain text or LaTeX.

use awp_sym::{Graph, Id, Printer, Style};

use crate::mechanics::Equations;
use crate::resolved::{Model, Step};

/// Display names of all graph symbols in a style.
pub fn symbol_names(model: &Model, style: Style) -> Vec<String> {
    let g = &model.graph;
    let n = model.n();
    let np = model.n_param_symbols;
    (0..g.symbols().len())
        .map(|s| {
            let raw = g.symbol_name(s as u32);
            match style {
                Style::Text => raw.to_string(),
                Style::Latex if s < np => latex_param(raw),
                Style::Latex if s < np + n => latex_name(raw),
                Style::Latex if s < np + 2 * n => format!(
                    "\\dot{{{}}}",
                    latex_name(&model.coords[s - np - n].to_string())
                ),
                // The later inputs (the pin reactions' q̈ and loads) appear
                // in no printed equation.
                Style::Latex => raw.to_string(),
            }
        })
        .collect()
}

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega",
];

/// `alpha_f` → `\alpha_{f}`, `phi` → `\varphi`, `y` → `y`.
pub fn latex_name(s: &str) -> String {
    let (head, tail) = match s.split_once('_') {
        Some((h, t)) => (h, Some(t)),
        None => (s, None),
    };
    let head = if head == "phi" {
        "\\varphi".to_string()
    } else if GREEK.contains(&head) {
        format!("\\{head}")
    } else if head.chars().count() == 1 {
        head.to_string()
    } else {
        format!("\\mathrm{{{head}}}")
    };
    match tail {
        Some(t) => format!("{head}_{{{}}}", t.replace('_', "\\_")),
        None => head,
    }
}

/// `fa.pivot[1]` → `\mathrm{fa.pivot}_{1}`.
fn latex_param(s: &str) -> String {
    let (name, index) = match s.find('[') {
        Some(k) => (
            &s[..k],
            Some(s[k..].replace("][", ",").replace(['[', ']'], "")),
        ),
        None => (s, None),
    };
    let body = format!("\\mathrm{{{}}}", name.replace('_', "\\_"));
    match index {
        Some(i) => format!("{body}_{{{i}}}"),
        None => body,
    }
}

/// Renders labelled expressions, naming large shared sub-expressions once.
pub fn render(model: &Model, style: Style, items: &[(String, Id)]) -> String {
    let g = &model.graph;
    let roots: Vec<Id> = items.iter().map(|(_, id)| *id).collect();
    let mut printer = Printer::new(g, style, symbol_names(model, style));
    let temps = Printer::plan_temps(g, &roots, 6);
    for (k, id) in temps.iter().enumerate() {
        let name = match style {
            Style::Text => format!("x{}", k + 1),
            Style::Latex => format!("x_{{{}}}", k + 1),
        };
        printer.temps.insert(*id, name);
    }
    let mut out = String::new();
    let (eq, nl) = match style {
        Style::Text => (" = ", "\n"),
        Style::Latex => (" &= ", " \\\\\n"),
    };
    if !temps.is_empty() {
        for id in &temps {
            out.push_str(&format!(
                "  {}{eq}{}{nl}",
                printer.temps[id],
                printer.definition(*id)
            ));
        }
    }
    for (label, id) in items {
        out.push_str(&format!("  {label}{eq}{}{nl}", printer.expr(*id)));
    }
    out
}

fn axis_name(a: usize) -> &'static str {
    ["x", "y", "z"][a]
}

/// A body's rotations relative to its parent, in order, successive ones
/// about the same axis merged into one about their angle sum
/// (Rz(β)·Rz(ε) = Rz(β + ε)); the sums are added to `g`.
fn merged_rotations(g: &mut Graph, steps: &[Step]) -> Vec<(usize, Id)> {
    let mut rotations: Vec<(usize, Id)> = Vec::new();
    for s in steps {
        if let Step::Rotate(axis, angle) = s {
            match rotations.last_mut() {
                Some((a, sum)) if a == axis => *sum = g.add(*sum, *angle),
                _ => rotations.push((*axis, *angle)),
            }
        }
    }
    rotations
}

/// How each body is placed, in words and symbols.
fn kinematics(model: &Model, style: Style) -> String {
    let mut graph = model.graph.clone();
    let rotations: Vec<Vec<(usize, Id)>> = model
        .bodies
        .iter()
        .map(|b| merged_rotations(&mut graph, &b.steps))
        .collect();
    let g = &graph;
    let printer = Printer::new(g, style, symbol_names(model, style));
    let vec = |v: &[Id; 3]| {
        let parts: Vec<String> = v.iter().map(|&x| printer.expr(x)).collect();
        match style {
            Style::Text => format!("({})", parts.join(", ")),
            Style::Latex => format!("\\begin{{pmatrix}}{}\\end{{pmatrix}}", parts.join(" \\\\ ")),
        }
    };
    let mut out = String::new();
    for &b in &model.body_order {
        let body = &model.bodies[b];
        let name = body.ident.to_string();
        let parent = body
            .parent
            .map(|p| model.bodies[p].ident.to_string())
            .unwrap_or_else(|| "ground".into());
        let rot: Vec<String> = rotations[b]
            .iter()
            .map(|(a, angle)| match style {
                Style::Text => format!("R{}({})", axis_name(*a), printer.expr(*angle)),
                Style::Latex => {
                    format!("R_{}\\left({}\\right)", axis_name(*a), printer.expr(*angle))
                }
            })
            .collect();
        let pos: Vec<String> = body
            .steps
            .iter()
            .filter_map(|s| match s {
                Step::Translate(v) => Some(match style {
                    Style::Text => format!("R·{}", vec(v)),
                    Style::Latex => format!("R\\,{}", vec(v)),
                }),
                Step::Rotate(..) => None,
            })
            .collect();
        match style {
            Style::Text => {
                out.push_str(&format!(
                    "  body {name}: on {parent}; R_{name} = R_{parent}{}{}; origin = r_{parent}{}{}; CoG at {} in {name} axes\n",
                    if rot.is_empty() { "" } else { "·" },
                    rot.join("·"),
                    if pos.is_empty() { "" } else { " + " },
                    pos.join(" + "),
                    vec(&body.cog),
                ));
            }
            Style::Latex => {
                out.push_str(&format!(
                    "  R_{{\\mathrm{{{name}}}}} &= R_{{\\mathrm{{{parent}}}}}\\,{} \\\\\n",
                    rot.join("\\,")
                ));
            }
        }
    }
    out
}

/// The full text: coordinates, kinematics, energies, M and h.
pub fn full(model: &Model, eq: &Equations, style: Style) -> String {
    let n = model.n();
    let mut m_items = Vec::new();
    for i in 0..n {
        for j in i..n {
            let label = match style {
                Style::Text => format!("M[{i}][{j}]"),
                Style::Latex => format!("M_{{{},{}}}", i + 1, j + 1),
            };
            m_items.push((label, eq.mass_matrix[i][j]));
        }
    }
    let h_items: Vec<(String, Id)> = (0..n)
        .map(|i| {
            let label = match style {
                Style::Text => format!("h[{i}]"),
                Style::Latex => format!("h_{{{}}}", i + 1),
            };
            (label, eq.bias[i])
        })
        .collect();
    let coords: Vec<String> = model.coords.iter().map(|c| c.to_string()).collect();
    match style {
        Style::Text => format!(
            "Equations of motion of `{}`: M(q)·q'' + h(q, q') = Q\n\
             q = [{}]   (rates: name_dot)\n\n\
             Kinematics:\n{}\n\
             Kinetic energy:\n{}\n\
             Potential energy:\n{}\n\
             Mass matrix (symmetric, upper triangle, rows/columns in the order of q):\n{}\n\
             Bias vector (velocity-product and gravity terms):\n{}",
            model.name,
            coords.join(", "),
            kinematics(model, style),
            render(model, style, &[("T".into(), eq.kinetic)]),
            render(model, style, &[("V".into(), eq.potential)]),
            render(model, style, &m_items),
            render(model, style, &h_items),
        ),
        Style::Latex => format!(
            "% Equations of motion of {}: M(q)\\ddot q + h(q, \\dot q) = Q\n\
             % q = ({})\n\
             \\begin{{align*}}\n{}\\end{{align*}}\n\
             \\begin{{align*}}\n{}{}\\end{{align*}}\n\
             \\begin{{align*}}\n{}\\end{{align*}}\n\
             \\begin{{align*}}\n{}\\end{{align*}}\n",
            model.name,
            coords.join(", "),
            kinematics(model, style),
            render(model, style, &[("T".into(), eq.kinetic)]),
            render(model, style, &[("V".into(), eq.potential)]),
            render(model, style, &m_items),
            render(model, style, &h_items),
        ),
    }
}
