//! The compiled-in machines, by type. The registry knows nothing of its
//! users: a user implements [`MachineVisitor`] and [`visit`] calls it once
//! per machine, with the machine's type (e.g. the command line builds one
//! runner per machine this way).

use awp_runtime::Machine;

/// Something to do with each compiled-in machine type.
pub trait MachineVisitor {
    /// Called once per machine `M` with `N` coordinates.
    fn visit<M: Machine<N>, const N: usize>(&mut self);
}

/// Calls `visitor` for every machine compiled into this build, in the
/// order `awp models` lists them. To add a machine variant, add its line
/// here.
pub fn visit(visitor: &mut impl MachineVisitor) {
    visitor.visit::<crate::MediumAwp, 5>();
    visitor.visit::<crate::MediumAwpCylinders, 5>();
    visitor.visit::<crate::CompactAwp, 4>();
}
