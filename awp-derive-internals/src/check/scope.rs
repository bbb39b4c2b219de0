//! Parameters and scope: the parameter tree lowered into graph symbols,
//! and the names a model expression can use (coordinates and parameters).

use std::collections::HashMap;

use awp_sym::{Graph, Id};
use syn::Ident;

use crate::ast::{ParamDecl, ParamType};
use crate::ctxt::Ctxt;
use crate::resolved::{ParamLeaf, ParamNode, ScalarAccess};

/// What a name in the parameter tree is.
pub(super) enum Entry {
    /// A group: its entries, and their names in declaration order.
    Group(HashMap<String, Entry>, Vec<String>),
    /// A parameter: its type, its symbols and its dotted name.
    Leaf(ParamType, Vec<Id>, String),
}

/// The names a model expression can use.
pub(super) struct Scope {
    /// Coordinate name → its index.
    pub coords: HashMap<String, usize>,
    /// The top level of the parameter tree.
    pub params: HashMap<String, Entry>,
    /// Top-level parameter names, in declaration order (for messages).
    pub param_names: Vec<String>,
}

/// The lowered parameter tree.
pub(super) struct Parameters {
    pub nodes: Vec<ParamNode>,
    /// Access of every parameter symbol, by symbol index.
    pub access: Vec<ScalarAccess>,
}

/// Lowers the parameter declarations into symbols, which come first among
/// the graph's symbols, and the scope they make (no coordinates yet).
pub(super) fn parameters(
    decls: &[ParamDecl],
    graph: &mut Graph,
    cx: &mut Ctxt,
) -> (Parameters, Scope) {
    let mut access = Vec::new();
    let (nodes, entries) = lower_params(decls, &[], graph, &mut access, cx);
    let scope = Scope {
        coords: HashMap::new(),
        params: entries,
        param_names: decl_names(decls),
    };
    (Parameters { nodes, access }, scope)
}

/// Adds the coordinates to the scope; their symbols, then those of their
/// rates, follow the parameters' in the graph. Returns the nodes of q and q̇.
pub(super) fn coordinates(
    coords: &[Ident],
    scope: &mut Scope,
    graph: &mut Graph,
    cx: &mut Ctxt,
) -> (Vec<Id>, Vec<Id>) {
    let mut q = Vec::new();
    for (i, c) in coords.iter().enumerate() {
        let s = c.to_string();
        if scope.coords.insert(s.clone(), i).is_some() {
            cx.error_at(c.span(), format!("coordinate `{s}` is listed twice"));
        }
        if scope.params.contains_key(&s) {
            cx.error_at(
                c.span(),
                format!("`{s}` is both a coordinate and a parameter; rename one of them"),
            );
        }
        if s == "ground" || s == "pi" || s == "PI" {
            cx.error_at(c.span(), format!("`{s}` is a reserved name"));
        }
        q.push(graph.new_symbol(s));
    }
    let qd = coords
        .iter()
        .map(|c| graph.new_symbol(format!("{c}_dot")))
        .collect();
    (q, qd)
}

fn decl_names(decls: &[ParamDecl]) -> Vec<String> {
    decls
        .iter()
        .map(|d| match d {
            ParamDecl::Leaf { ident, .. } | ParamDecl::Group { ident, .. } => ident.to_string(),
        })
        .collect()
}

fn lower_params(
    decls: &[ParamDecl],
    prefix: &[Ident],
    graph: &mut Graph,
    access: &mut Vec<ScalarAccess>,
    cx: &mut Ctxt,
) -> (Vec<ParamNode>, HashMap<String, Entry>) {
    let mut nodes = Vec::new();
    let mut entries = HashMap::new();
    for d in decls {
        let (ident, what, node, entry) = match d {
            ParamDecl::Leaf { ident, ty, bound } => {
                let path = extended(prefix, ident);
                let name = dotted(&path);
                let symbols = leaf_symbols(*ty, &name, &path, graph, access);
                let entry = Entry::Leaf(*ty, symbols.clone(), name.clone());
                let what = format!("parameter `{name}`");
                let leaf = ParamLeaf {
                    ident: ident.clone(),
                    name,
                    path,
                    ty: *ty,
                    bound: bound.clone(),
                    symbols,
                };
                (ident, what, ParamNode::Leaf(leaf), entry)
            }
            ParamDecl::Group {
                ident,
                entries: children,
            } => {
                let path = extended(prefix, ident);
                let (child_nodes, child_entries) = lower_params(children, &path, graph, access, cx);
                let entry = Entry::Group(child_entries, decl_names(children));
                let what = format!("parameter group `{}`", dotted(&path));
                let node = ParamNode::Group {
                    ident: ident.clone(),
                    children: child_nodes,
                };
                (ident, what, node, entry)
            }
        };
        if entries.insert(ident.to_string(), entry).is_some() {
            cx.error_at(ident.span(), format!("{what} is declared twice"));
        }
        nodes.push(node);
    }
    (nodes, entries)
}

/// The symbols of one parameter, recording how each is accessed: one for
/// a scalar, three for a vector, the nine entries of a tensor by rows
/// (the lower triangle shares the upper triangle's symbols).
fn leaf_symbols(
    ty: ParamType,
    name: &str,
    path: &[Ident],
    graph: &mut Graph,
    access: &mut Vec<ScalarAccess>,
) -> Vec<Id> {
    let mut sym = |label: String, index: Vec<usize>| {
        access.push(ScalarAccess {
            path: path.to_vec(),
            index,
        });
        graph.new_symbol(label)
    };
    match ty {
        ParamType::Scalar => vec![sym(name.to_string(), vec![])],
        ParamType::Vec3 => (0..3)
            .map(|k| sym(format!("{name}[{k}]"), vec![k]))
            .collect(),
        ParamType::Inertia => {
            let mut m = [[None; 3]; 3];
            #[allow(clippy::needless_range_loop)]
            for r in 0..3 {
                for c in r..3 {
                    let s = sym(format!("{name}[{r}][{c}]"), vec![r, c]);
                    m[r][c] = Some(s);
                    m[c][r] = Some(s);
                }
            }
            m.iter().flatten().map(|s| s.expect("filled")).collect()
        }
    }
}

fn extended(prefix: &[Ident], ident: &Ident) -> Vec<Ident> {
    let mut path = prefix.to_vec();
    path.push(ident.clone());
    path
}

/// `[a, b, c]` → `a.b.c`.
pub(super) fn dotted(path: &[Ident]) -> String {
    path.iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(".")
}

impl Scope {
    /// Coordinate names, in order.
    pub fn coords_in_order(&self) -> Vec<String> {
        let mut v: Vec<(&String, &usize)> = self.coords.iter().collect();
        v.sort_by_key(|(_, i)| **i);
        v.into_iter().map(|(s, _)| s.clone()).collect()
    }

    /// The entry names of the group at `path`, if it is a group.
    pub fn group_names(&self, path: &[Ident]) -> Option<Vec<String>> {
        let mut entries = &self.params;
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
}

/// `a, b, c`, or `none`.
pub(super) fn join_or_none(v: Vec<String>) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}
