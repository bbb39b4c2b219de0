//! Checking: resolve every name of a parsed model file, type-check and
//! lower its expressions into the symbolic graph, and report every mistake
//! at once, each at the offending token.

use std::collections::{HashMap, HashSet};

use awp_sym::{Graph, Id};
use proc_macro2::Span;
use syn::spanned::Spanned;
use syn::{Expr, Ident};

use crate::ast::{self, InertiaDecl, ModelFile, ParamDecl, ParamType, PlaceBase, Section};
use crate::resolved::*;

/// Collects errors, to report them all together.
#[derive(Default)]
pub struct Errors(Vec<syn::Error>);

impl Errors {
    pub fn push(&mut self, span: Span, msg: impl std::fmt::Display) {
        self.0.push(syn::Error::new(span, msg));
    }
    pub fn add(&mut self, e: syn::Error) {
        self.0.push(e);
    }
    /// All errors combined into one, or `Ok` if there were none.
    pub fn finish(self) -> syn::Result<()> {
        let mut it = self.0.into_iter();
        match it.next() {
            None => Ok(()),
            Some(mut first) => {
                for e in it {
                    first.combine(e);
                }
                Err(first)
            }
        }
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// A typed value of a model expression.
#[derive(Clone)]
enum Value {
    Scalar(Id),
    Vec3([Id; 3]),
    Inertia(String, [[Id; 3]; 3]),
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "a scalar",
            Value::Vec3(_) => "a 3-vector",
            Value::Inertia(..) => "an inertia tensor",
        }
    }
}

/// What a name in the parameter tree is.
enum Entry {
    Group(HashMap<String, Entry>, Vec<String>),
    Leaf(ParamType, Vec<Id>, String),
}

struct Scope {
    coords: HashMap<String, usize>,
    params: HashMap<String, Entry>,
    param_names: Vec<String>,
}

/// Checks a parsed model file.
pub fn check(file: ModelFile) -> syn::Result<Model> {
    let mut errors = Errors::default();
    let mut name = None;
    let mut coords: Option<(Span, Vec<Ident>)> = None;
    let mut param_decls: Option<Vec<ParamDecl>> = None;
    let mut gravity: Option<Expr> = None;
    let mut body_decls = Vec::new();
    let mut marker_decls = Vec::new();
    for s in file.sections {
        match s {
            Section::Name(lit) => {
                if name.is_some() {
                    errors.push(lit.span(), "the model's `name` is given twice");
                }
                name = Some(lit.value());
            }
            Section::Coordinates(span, list) => {
                if coords.is_some() {
                    errors.push(
                        span,
                        "`coordinates` is given twice; list them all in one place",
                    );
                }
                coords = Some((span, list));
            }
            Section::Parameters(span, list) => {
                if param_decls.is_some() {
                    errors.push(
                        span,
                        "`parameters` is given twice; declare them all in one place",
                    );
                }
                param_decls = Some(list);
            }
            Section::Gravity(span, e) => {
                if gravity.is_some() {
                    errors.push(span, "`gravity` is given twice");
                }
                gravity = Some(e);
            }
            Section::Body(b) => body_decls.push(b),
            Section::Marker(m) => marker_decls.push(m),
        }
    }
    let name = name.unwrap_or_else(|| snake_case(&file.ident.to_string()));
    let coords = match coords {
        Some((span, c)) if c.is_empty() => {
            errors.push(span, "a model needs at least one generalised coordinate");
            c
        }
        Some((_, c)) => c,
        None => {
            errors.push(
                file.ident.span(),
                "no `coordinates { … }`: list the model's generalised coordinates, in order",
            );
            Vec::new()
        }
    };
    let mut graph = Graph::new();

    // Parameters come first among the graph's symbols.
    let mut param_access = Vec::new();
    let mut params = Vec::new();
    let mut scope = Scope {
        coords: HashMap::new(),
        params: HashMap::new(),
        param_names: Vec::new(),
    };
    let decls = param_decls.unwrap_or_default();
    let (tree, entries) = lower_params(&decls, &[], &mut graph, &mut param_access, &mut errors);
    params.extend(tree);
    scope.param_names = decls
        .iter()
        .map(|d| match d {
            ParamDecl::Leaf { ident, .. } | ParamDecl::Group { ident, .. } => ident.to_string(),
        })
        .collect();
    scope.params = entries;
    let n_param_symbols = graph.symbols().len();

    // Coordinates and their rates.
    let mut q = Vec::new();
    for (i, c) in coords.iter().enumerate() {
        let s = c.to_string();
        if scope.coords.insert(s.clone(), i).is_some() {
            errors.push(c.span(), format!("coordinate `{s}` is listed twice"));
        }
        if scope.params.contains_key(&s) {
            errors.push(
                c.span(),
                format!("`{s}` is both a coordinate and a parameter; rename one of them"),
            );
        }
        if s == "ground" || s == "pi" || s == "PI" {
            errors.push(c.span(), format!("`{s}` is a reserved name"));
        }
        q.push(graph.new_symbol(s));
    }
    let qd: Vec<Id> = coords
        .iter()
        .map(|c| graph.new_symbol(format!("{c}_dot")))
        .collect();

    let mut cx = Lower {
        graph: &mut graph,
        scope: &scope,
        q: &q,
    };

    // Bodies.
    let mut body_index: HashMap<String, usize> = HashMap::new();
    for (i, b) in body_decls.iter().enumerate() {
        let s = b.ident.to_string();
        if s == "ground" {
            errors.push(
                b.ident.span(),
                "`ground` is the inertial frame; a body needs another name",
            );
        } else if body_index.insert(s.clone(), i).is_some() {
            errors.push(b.ident.span(), format!("body `{s}` is defined twice"));
        }
    }
    let body_list = || {
        let mut names: Vec<String> = body_decls.iter().map(|b| b.ident.to_string()).collect();
        names.dedup();
        names.join(", ")
    };
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    let mut joint_names = HashSet::new();
    for (i, b) in body_decls.iter().enumerate() {
        let bname = b.ident.to_string();
        let zero = cx.graph.zero();
        let mass = match &b.mass {
            Some(e) => cx.scalar(e, Some("a body's mass")).unwrap_or_else(|e| {
                errors.add(e);
                zero
            }),
            None => {
                errors.push(b.ident.span(), format!("body `{bname}` needs a `mass`"));
                zero
            }
        };
        let mass_name = b.mass.as_ref().and_then(param_name);
        let (inertia, inertia_source) = match &b.inertia {
            None => ([[zero; 3]; 3], InertiaSource::None),
            Some(InertiaDecl::Param(e)) => match cx.value(e, Some("a body's inertia")) {
                Ok(Value::Inertia(n, m)) => (m, InertiaSource::Param(n)),
                Ok(v) => {
                    errors.push(
                        e.span(),
                        format!(
                            "an inertia must be an `Inertia` parameter or `diag(Ixx, Iyy, Izz)`, not {}",
                            v.kind()
                        ),
                    );
                    ([[zero; 3]; 3], InertiaSource::None)
                }
                Err(e) => {
                    errors.add(e);
                    ([[zero; 3]; 3], InertiaSource::None)
                }
            },
            Some(InertiaDecl::Diag(_, es)) => {
                let mut m = [[zero; 3]; 3];
                for (k, e) in es.iter().enumerate() {
                    m[k][k] = cx.scalar(e, Some("a body's inertia")).unwrap_or_else(|e| {
                        errors.add(e);
                        zero
                    });
                }
                (m, InertiaSource::Diag)
            }
        };
        let cog = match &b.cog {
            None => [zero; 3],
            Some(e) => cx.vector(e, Some("a body's CoG")).unwrap_or_else(|e| {
                errors.add(e);
                [zero; 3]
            }),
        };
        let mut parent = None;
        let mut steps = Vec::new();
        match &b.place {
            None => errors.push(
                b.ident.span(),
                format!(
                    "body `{bname}` needs a `place`: e.g. `place: ground.translate([0, h + y, 0])` or `place: revolute(parent, at: [..], axis: x, angle: a)`"
                ),
            ),
            Some(place) => {
                match &place.base {
                    PlaceBase::Ground(_) => {}
                    PlaceBase::Body(other) => match body_index.get(&other.to_string()) {
                        Some(&k) => parent = Some(k),
                        None => errors.push(
                            other.span(),
                            format!(
                                "no body named `{other}` to place `{bname}` on (write `ground` for the inertial frame; bodies: {})",
                                body_list()
                            ),
                        ),
                    },
                    PlaceBase::Revolute(r) => {
                        let p = body_index.get(&r.parent.to_string()).copied();
                        if p.is_none() {
                            errors.push(
                                r.parent.span(),
                                if r.parent == "ground" {
                                    "a revolute joint to `ground` is not supported: place the body with `ground.translate(..).rotate_x(..)`".to_string()
                                } else {
                                    format!("no body named `{}` (bodies: {})", r.parent, body_list())
                                },
                            );
                        }
                        parent = p;
                        let at = cx.vector(&r.at, Some("a joint's pivot point")).unwrap_or_else(|e| {
                            errors.add(e);
                            [zero; 3]
                        });
                        let coord = scope.coords.get(&r.angle.to_string()).copied();
                        if coord.is_none() {
                            errors.push(
                                r.angle.span(),
                                format!(
                                    "the angle of a revolute joint must be one of the coordinates ({}), not `{}`",
                                    coords.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", "),
                                    r.angle
                                ),
                            );
                        }
                        let jname = r
                            .name
                            .as_ref()
                            .map(|n| n.to_string())
                            .unwrap_or_else(|| format!("pin_{bname}"));
                        if !joint_names.insert(jname.clone()) {
                            errors.push(
                                r.name.as_ref().map(|n| n.span()).unwrap_or(r.keyword),
                                format!("joint `{jname}` is defined twice"),
                            );
                        }
                        let axis = match r.axis.to_string().as_str() {
                            "x" => Some(0),
                            "y" => Some(1),
                            "z" => Some(2),
                            _ => {
                                errors.push(
                                    r.axis.span(),
                                    format!("`{}` is not an axis: a joint axis is `x`, `y` or `z` of the parent body", r.axis),
                                );
                                None
                            }
                        };
                        steps.push(Step::Translate(at));
                        if let (Some(pi), Some(ci), Some(axis)) = (p, coord, axis) {
                            steps.push(Step::Rotate(axis, q[ci]));
                            joints.push(Joint {
                                name: jname,
                                parent: pi,
                                child: i,
                                axis,
                                coordinate: ci,
                                at,
                            });
                        }
                    }
                }
                for m in &place.motions {
                    match m {
                        ast::Motion::Translate(_, e) => match cx.vector(e, None) {
                            Ok(v) => steps.push(Step::Translate(v)),
                            Err(e) => errors.add(e),
                        },
                        ast::Motion::Rotate(_, axis, e) => match cx.scalar(e, None) {
                            Ok(a) => steps.push(Step::Rotate(*axis, a)),
                            Err(e) => errors.add(e),
                        },
                    }
                }
            }
        }
        bodies.push(Body {
            ident: b.ident.clone(),
            mass,
            mass_name,
            inertia,
            inertia_source,
            cog,
            parent,
            steps,
        });
    }
    if body_decls.is_empty() {
        errors.push(file.ident.span(), "a model needs at least one `body`");
    }

    // Parents before children; a cycle is an error at each body in it.
    let body_order = order_bodies(&bodies, &body_decls, &mut errors);

    // Markers.
    let mut markers = Vec::new();
    let mut marker_names = HashSet::new();
    for m in &marker_decls {
        let s = m.ident.to_string();
        if !marker_names.insert(s.clone()) {
            errors.push(m.ident.span(), format!("marker `{s}` is defined twice"));
        }
        let body = match body_index.get(&m.body.to_string()) {
            Some(&k) => k,
            None => {
                errors.push(
                    m.body.span(),
                    format!(
                        "no body named `{}` for marker `{s}` (bodies: {})",
                        m.body,
                        body_list()
                    ),
                );
                continue;
            }
        };
        match cx.vector(&m.at, Some("a marker's position on its body")) {
            Ok(at) => markers.push(Marker {
                ident: m.ident.clone(),
                body,
                at,
            }),
            Err(e) => errors.add(e),
        }
    }

    let gravity = match &gravity {
        Some(e) => cx.vector(e, Some("gravity")).unwrap_or_else(|e| {
            errors.add(e);
            [cx.graph.zero(); 3]
        }),
        None => {
            errors.push(
                file.ident.span(),
                "no `gravity`: give the gravity vector in ground axes, e.g. `gravity [0, -g, 0];`",
            );
            [cx.graph.zero(); 3]
        }
    };

    errors.finish()?;
    let coord_spans = coords.iter().map(|c| c.span()).collect();
    Ok(Model {
        attrs: file.attrs,
        vis: file.vis,
        ident: file.ident,
        name,
        coords,
        params,
        graph,
        param_access,
        n_param_symbols,
        q,
        qd,
        gravity,
        bodies,
        body_order,
        joints,
        markers,
        coord_spans,
    })
}

fn order_bodies(bodies: &[Body], decls: &[ast::BodyDecl], errors: &mut Errors) -> Vec<usize> {
    // 0 = unvisited, 1 = on the stack, 2 = done.
    let mut state = vec![0u8; bodies.len()];
    let mut order = Vec::new();
    let mut in_cycle = vec![false; bodies.len()];
    for start in 0..bodies.len() {
        let mut chain = Vec::new();
        let mut b = Some(start);
        while let Some(i) = b {
            if state[i] == 2 {
                break;
            }
            if state[i] == 1 {
                // A cycle: the part of the chain from i onwards.
                let pos = chain.iter().position(|&k| k == i).unwrap_or(0);
                let cycle: Vec<usize> = chain[pos..].to_vec();
                let names: Vec<String> =
                    cycle.iter().map(|&k| bodies[k].ident.to_string()).collect();
                for &k in &cycle {
                    if !in_cycle[k] {
                        in_cycle[k] = true;
                        let span = placement_span(&decls[k]);
                        errors.push(
                            span,
                            format!(
                                "a cycle of joints: {} -> {} -- every chain of bodies must end at `ground`",
                                names.join(" -> "),
                                names[0]
                            ),
                        );
                    }
                }
                break;
            }
            state[i] = 1;
            chain.push(i);
            b = bodies[i].parent;
        }
        for &k in chain.iter().rev() {
            if state[k] == 1 {
                state[k] = 2;
                if !in_cycle[k] {
                    order.push(k);
                }
            }
        }
    }
    order
}

fn placement_span(b: &ast::BodyDecl) -> Span {
    match b.place.as_ref().map(|p| &p.base) {
        Some(PlaceBase::Body(i)) => i.span(),
        Some(PlaceBase::Revolute(r)) => r.parent.span(),
        _ => b.ident.span(),
    }
}

/// `sm.mass` → `Some("sm.mass")` if the expression is just a parameter path.
fn param_name(e: &Expr) -> Option<String> {
    match e {
        Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
        Expr::Field(f) => match &f.member {
            syn::Member::Named(n) => param_name(&f.base).map(|b| format!("{b}.{n}")),
            _ => None,
        },
        _ => None,
    }
}

fn lower_params(
    decls: &[ParamDecl],
    prefix: &[Ident],
    graph: &mut Graph,
    access: &mut Vec<ScalarAccess>,
    errors: &mut Errors,
) -> (Vec<ParamNode>, HashMap<String, Entry>) {
    let mut nodes = Vec::new();
    let mut entries = HashMap::new();
    for d in decls {
        match d {
            ParamDecl::Leaf { ident, ty, bound } => {
                let mut path = prefix.to_vec();
                path.push(ident.clone());
                let name = dotted(&path);
                let mut symbols = Vec::new();
                let mut sym = |graph: &mut Graph, label: String, index: Vec<usize>| {
                    access.push(ScalarAccess {
                        path: path.clone(),
                        index,
                    });
                    graph.new_symbol(label)
                };
                match ty {
                    ParamType::Scalar => symbols.push(sym(graph, name.clone(), vec![])),
                    ParamType::Vec3 => {
                        for k in 0..3 {
                            symbols.push(sym(graph, format!("{name}[{k}]"), vec![k]));
                        }
                    }
                    ParamType::Inertia => {
                        let mut m = [[None; 3]; 3];
                        #[allow(clippy::needless_range_loop)]
                        for r in 0..3 {
                            for c in r..3 {
                                let s = sym(graph, format!("{name}[{r}][{c}]"), vec![r, c]);
                                m[r][c] = Some(s);
                                m[c][r] = Some(s);
                            }
                        }
                        symbols.extend(m.iter().flatten().map(|s| s.expect("filled")));
                    }
                }
                if entries
                    .insert(
                        ident.to_string(),
                        Entry::Leaf(*ty, symbols.clone(), name.clone()),
                    )
                    .is_some()
                {
                    errors.push(
                        ident.span(),
                        format!("parameter `{name}` is declared twice"),
                    );
                }
                nodes.push(ParamNode::Leaf(ParamLeaf {
                    ident: ident.clone(),
                    name,
                    path,
                    ty: *ty,
                    bound: bound.clone(),
                    symbols,
                }));
            }
            ParamDecl::Group {
                ident,
                entries: children,
            } => {
                let mut path = prefix.to_vec();
                path.push(ident.clone());
                let (child_nodes, child_entries) =
                    lower_params(children, &path, graph, access, errors);
                let names = children
                    .iter()
                    .map(|d| match d {
                        ParamDecl::Leaf { ident, .. } | ParamDecl::Group { ident, .. } => {
                            ident.to_string()
                        }
                    })
                    .collect();
                if entries
                    .insert(ident.to_string(), Entry::Group(child_entries, names))
                    .is_some()
                {
                    errors.push(
                        ident.span(),
                        format!("parameter group `{}` is declared twice", dotted(&path)),
                    );
                }
                nodes.push(ParamNode::Group {
                    ident: ident.clone(),
                    children: child_nodes,
                });
            }
        }
    }
    (nodes, entries)
}

fn dotted(path: &[Ident]) -> String {
    path.iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(".")
}

/// `MediumAwp` → `medium_awp`.
pub fn snake_case(s: &str) -> String {
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if ch.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(ch.to_lowercase());
        } else {
            out.push(ch);
        }
    }
    out
}

/// Lowers model expressions into the graph.
struct Lower<'a> {
    graph: &'a mut Graph,
    scope: &'a Scope,
    q: &'a [Id],
}

impl Lower<'_> {
    /// `constant_context`: `Some(what)` where only parameters may appear.
    fn scalar(&mut self, e: &Expr, constant_context: Option<&str>) -> syn::Result<Id> {
        match self.value(e, constant_context)? {
            Value::Scalar(s) => Ok(s),
            v => Err(syn::Error::new(
                e.span(),
                format!("expected a scalar here, found {}", v.kind()),
            )),
        }
    }

    fn vector(&mut self, e: &Expr, constant_context: Option<&str>) -> syn::Result<[Id; 3]> {
        match self.value(e, constant_context)? {
            Value::Vec3(v) => Ok(v),
            v => Err(syn::Error::new(
                e.span(),
                format!(
                    "expected a 3-vector here (`[x, y, z]` or a `Vec3` parameter), found {}",
                    v.kind()
                ),
            )),
        }
    }

    fn value(&mut self, e: &Expr, cc: Option<&str>) -> syn::Result<Value> {
        let g = &mut *self.graph;
        match e {
            Expr::Lit(l) => match &l.lit {
                syn::Lit::Int(i) => Ok(Value::Scalar(g.constant(i.base10_parse::<f64>()?))),
                syn::Lit::Float(f) => Ok(Value::Scalar(g.constant(f.base10_parse::<f64>()?))),
                other => Err(syn::Error::new(other.span(), "expected a number")),
            },
            Expr::Paren(p) => self.value(&p.expr, cc),
            Expr::Group(p) => self.value(&p.expr, cc),
            Expr::Array(a) => {
                if a.elems.len() != 3 {
                    return Err(syn::Error::new(
                        a.span(),
                        format!("a vector has 3 components, this one has {}", a.elems.len()),
                    ));
                }
                let mut v = [self.graph.zero(); 3];
                let mut errors = Errors::default();
                for (k, x) in a.elems.iter().enumerate() {
                    match self.scalar(x, cc) {
                        Ok(s) => v[k] = s,
                        Err(e) => errors.add(e),
                    }
                }
                errors.finish()?;
                Ok(Value::Vec3(v))
            }
            Expr::Path(p) => {
                let Some(ident) = p.path.get_ident() else {
                    return Err(syn::Error::new(p.span(), "expected a coordinate or parameter name"));
                };
                let s = ident.to_string();
                if let Some(&i) = self.scope.coords.get(&s) {
                    if let Some(what) = cc {
                        return Err(syn::Error::new(
                            ident.span(),
                            format!(
                                "the coordinate `{s}` cannot appear in {what}: it is a constant of the model, a function of parameters only"
                            ),
                        ));
                    }
                    return Ok(Value::Scalar(self.q[i]));
                }
                if s == "pi" || s == "PI" {
                    return Ok(Value::Scalar(g.constant(std::f64::consts::PI)));
                }
                match self.scope.params.get(&s) {
                    Some(entry) => entry_value(entry, ident),
                    None => Err(syn::Error::new(
                        ident.span(),
                        format!(
                            "unknown name `{s}`: not a coordinate ({}) nor a parameter ({})",
                            join_or_none(self.scope.coords_in_order()),
                            join_or_none(self.scope.param_names.clone())
                        ),
                    )),
                }
            }
            Expr::Field(f) => {
                let path = field_path(e).ok_or_else(|| {
                    syn::Error::new(f.span(), "expected a parameter path such as `sm.mass`")
                })?;
                let mut entries = &self.scope.params;
                let mut so_far = String::new();
                for (k, ident) in path.iter().enumerate() {
                    let s = ident.to_string();
                    let entry = entries.get(&s).ok_or_else(|| {
                        if k == 0 {
                            syn::Error::new(
                                ident.span(),
                                format!(
                                    "unknown parameter group `{s}` (parameters: {})",
                                    join_or_none(self.scope.param_names.clone())
                                ),
                            )
                        } else {
                            let siblings = match lookup_group(&self.scope.params, &path[..k]) {
                                Some(names) => names.join(", "),
                                None => String::new(),
                            };
                            syn::Error::new(
                                ident.span(),
                                format!("no parameter `{s}` in group `{so_far}` (it has: {siblings})"),
                            )
                        }
                    })?;
                    if !so_far.is_empty() {
                        so_far.push('.');
                    }
                    so_far.push_str(&s);
                    match entry {
                        Entry::Group(children, _) if k + 1 < path.len() => entries = children,
                        Entry::Group(..) => return entry_value(entry, ident),
                        Entry::Leaf(..) if k + 1 == path.len() => return entry_value(entry, ident),
                        Entry::Leaf(..) => {
                            return Err(syn::Error::new(
                                path[k + 1].span(),
                                format!("`{so_far}` is a parameter, not a group"),
                            ))
                        }
                    }
                }
                unreachable!("a field path has at least two parts")
            }
            Expr::Index(ix) => {
                let base = self.value(&ix.expr, cc)?;
                let k = match &*ix.index {
                    Expr::Lit(syn::ExprLit {
                        lit: syn::Lit::Int(i),
                        ..
                    }) => i.base10_parse::<usize>()?,
                    other => {
                        return Err(syn::Error::new(
                            other.span(),
                            "a component index is 0, 1 or 2",
                        ))
                    }
                };
                match base {
                    Value::Vec3(v) if k < 3 => Ok(Value::Scalar(v[k])),
                    Value::Vec3(_) => Err(syn::Error::new(
                        ix.index.span(),
                        "a component index is 0, 1 or 2",
                    )),
                    v => Err(syn::Error::new(
                        ix.expr.span(),
                        format!("only a 3-vector can be indexed, this is {}", v.kind()),
                    )),
                }
            }
            Expr::Unary(u) => match u.op {
                syn::UnOp::Neg(_) => match self.value(&u.expr, cc)? {
                    Value::Scalar(s) => Ok(Value::Scalar(self.graph.neg(s))),
                    Value::Vec3(v) => Ok(Value::Vec3(v.map(|x| self.graph.neg(x)))),
                    v => Err(syn::Error::new(
                        u.span(),
                        format!("cannot negate {}", v.kind()),
                    )),
                },
                _ => Err(syn::Error::new(u.span(), "only `-` is a unary operator here")),
            },
            Expr::Binary(b) => self.binary(b, cc),
            Expr::Call(c) => {
                let fname = match &*c.func {
                    Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
                    _ => None,
                };
                let args: Vec<&Expr> = c.args.iter().collect();
                match (fname.as_deref(), args.as_slice()) {
                    (Some("sin"), [a]) => {
                        let a = self.scalar(a, cc)?;
                        Ok(Value::Scalar(self.graph.sin(a)))
                    }
                    (Some("cos"), [a]) => {
                        let a = self.scalar(a, cc)?;
                        Ok(Value::Scalar(self.graph.cos(a)))
                    }
                    (Some("powi"), [a, n]) => {
                        let a = self.scalar(a, cc)?;
                        let n = match n {
                            Expr::Lit(syn::ExprLit {
                                lit: syn::Lit::Int(i),
                                ..
                            }) => i.base10_parse::<i32>()?,
                            Expr::Unary(syn::ExprUnary {
                                op: syn::UnOp::Neg(_),
                                expr,
                                ..
                            }) => match &**expr {
                                Expr::Lit(syn::ExprLit {
                                    lit: syn::Lit::Int(i),
                                    ..
                                }) => -i.base10_parse::<i32>()?,
                                _ => return Err(syn::Error::new(n.span(), "the exponent of `powi` is an integer")),
                            },
                            _ => return Err(syn::Error::new(n.span(), "the exponent of `powi` is an integer")),
                        };
                        Ok(Value::Scalar(self.graph.pow(a, n)))
                    }
                    (Some(f @ ("sin" | "cos")), _) => Err(syn::Error::new(
                        c.span(),
                        format!("`{f}` takes one argument"),
                    )),
                    (Some("powi"), _) => Err(syn::Error::new(
                        c.span(),
                        "`powi(x, n)` takes a value and an integer exponent",
                    )),
                    _ => Err(syn::Error::new(
                        c.func.span(),
                        "unknown function: model expressions know `sin(x)`, `cos(x)` and `powi(x, n)`",
                    )),
                }
            }
            other => Err(syn::Error::new(
                other.span(),
                "not a model expression: use numbers, coordinates, parameters, `[x, y, z]`, + - * /, sin, cos and powi",
            )),
        }
    }

    fn binary(&mut self, b: &syn::ExprBinary, cc: Option<&str>) -> syn::Result<Value> {
        use syn::BinOp::*;
        if let BitXor(_) = b.op {
            return Err(syn::Error::new(
                b.op.span(),
                "`^` is not a power in Rust syntax (and binds weaker than `*`): write `powi(x, 2)`",
            ));
        }
        let l = self.value(&b.left, cc);
        let r = self.value(&b.right, cc);
        let (l, r) = match (l, r) {
            (Ok(l), Ok(r)) => (l, r),
            (Err(mut a), Err(b)) => {
                a.combine(b);
                return Err(a);
            }
            (Err(e), _) | (_, Err(e)) => return Err(e),
        };
        let g = &mut *self.graph;
        let mismatch = |what: &str| {
            Err(syn::Error::new(
                b.op.span(),
                format!("cannot {what} {} and {}", l.kind(), r.kind()),
            ))
        };
        match (b.op, &l, &r) {
            (Add(_), Value::Scalar(x), Value::Scalar(y)) => Ok(Value::Scalar(g.add(*x, *y))),
            (Sub(_), Value::Scalar(x), Value::Scalar(y)) => Ok(Value::Scalar(g.sub(*x, *y))),
            (Mul(_), Value::Scalar(x), Value::Scalar(y)) => Ok(Value::Scalar(g.mul(*x, *y))),
            (Div(_), Value::Scalar(x), Value::Scalar(y)) => {
                if g.is_const(*y, 0.0) {
                    return Err(syn::Error::new(b.right.span(), "division by zero"));
                }
                Ok(Value::Scalar(g.div(*x, *y)))
            }
            (Add(_), Value::Vec3(x), Value::Vec3(y)) => {
                Ok(Value::Vec3([0, 1, 2].map(|k| g.add(x[k], y[k]))))
            }
            (Sub(_), Value::Vec3(x), Value::Vec3(y)) => {
                Ok(Value::Vec3([0, 1, 2].map(|k| g.sub(x[k], y[k]))))
            }
            (Mul(_), Value::Scalar(s), Value::Vec3(v))
            | (Mul(_), Value::Vec3(v), Value::Scalar(s)) => {
                Ok(Value::Vec3(v.map(|x| g.mul(*s, x))))
            }
            (Div(_), Value::Vec3(v), Value::Scalar(s)) => {
                if g.is_const(*s, 0.0) {
                    return Err(syn::Error::new(b.right.span(), "division by zero"));
                }
                Ok(Value::Vec3(v.map(|x| g.div(x, *s))))
            }
            (Add(_), ..) => mismatch("add"),
            (Sub(_), ..) => mismatch("subtract"),
            (Mul(_), ..) => mismatch("multiply"),
            (Div(_), ..) => mismatch("divide"),
            _ => Err(syn::Error::new(
                b.op.span(),
                "only + - * / are operators in model expressions",
            )),
        }
    }
}

impl Scope {
    fn coords_in_order(&self) -> Vec<String> {
        let mut v: Vec<(&String, &usize)> = self.coords.iter().collect();
        v.sort_by_key(|(_, i)| **i);
        v.into_iter().map(|(s, _)| s.clone()).collect()
    }
}

fn join_or_none(v: Vec<String>) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

fn lookup_group(params: &HashMap<String, Entry>, path: &[Ident]) -> Option<Vec<String>> {
    let mut entries = params;
    let mut names = None;
    for ident in path {
        match entries.get(&ident.to_string())? {
            Entry::Group(children, n) => {
                entries = children;
                names = Some(n.clone());
            }
            Entry::Leaf(..) => return None,
        }
    }
    names
}

fn entry_value(entry: &Entry, ident: &Ident) -> syn::Result<Value> {
    match entry {
        Entry::Leaf(ParamType::Scalar, s, _) => Ok(Value::Scalar(s[0])),
        Entry::Leaf(ParamType::Vec3, s, _) => Ok(Value::Vec3([s[0], s[1], s[2]])),
        Entry::Leaf(ParamType::Inertia, s, name) => Ok(Value::Inertia(
            name.clone(),
            [[s[0], s[1], s[2]], [s[3], s[4], s[5]], [s[6], s[7], s[8]]],
        )),
        Entry::Group(_, names) => Err(syn::Error::new(
            ident.span(),
            format!(
                "`{ident}` is a parameter group; name one of its parameters ({})",
                names
                    .iter()
                    .map(|n| format!("{ident}.{n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

/// `a.b.c` → `[a, b, c]`.
fn field_path(e: &Expr) -> Option<Vec<Ident>> {
    match e {
        Expr::Path(p) => p.path.get_ident().map(|i| vec![i.clone()]),
        Expr::Field(f) => match &f.member {
            syn::Member::Named(n) => {
                let mut v = field_path(&f.base)?;
                v.push(n.clone());
                Some(v)
            }
            syn::Member::Unnamed(_) => None,
        },
        _ => None,
    }
}
