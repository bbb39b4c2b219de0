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
