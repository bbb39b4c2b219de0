//! The compiled-in machines, by type. The registry knows nothing of its
//! users: a user implements [`MachineVisitor`] and [`visit`] calls it once
//! per machine, with the machine's type (e.g. the command line builds one
//! runner per machine this way).
//!
//! The machines are found by the build script: every folder
//! `models/NAME/` with a model file `NAME.rs` is one (see the README's
//! tutorial). Nothing is registered by hand.

use awp_runtime::Machine;

/// Something to do with each compiled-in machine type.
pub trait MachineVisitor {
    /// Called once per machine `M` with `N` coordinates.
    fn visit<M: Machine<N>, const N: usize>(&mut self);
}

/// Calls `visitor` for every machine compiled into this build, in the
/// order of their names (as `awp models` lists them).
pub fn visit(visitor: &mut impl MachineVisitor) {
    crate::visit_all(visitor);
}

/// The folders of the machines found by the build script (under
/// `models/`), in the order [`visit`] calls them.
pub use crate::MACHINE_FOLDERS as FOLDERS;

/// Whether two names are the same, in a constant (the build script checks
/// each machine's `NAME` against its folder's name at compile time).
pub const fn same_name(a: &str, b: &str) -> bool {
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
