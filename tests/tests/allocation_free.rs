//! The generated functions never touch the heap: a counting global
//! allocator sees no allocation while they run.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use awp_runtime::Model;
use models::{MediumAwp, MediumAwpParams, MEDIUM_AWP_JSON};
use nalgebra::SVector;
use tests::test_models::{Chain12, Chain12Params};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn run_all<M: Model<N>, const N: usize>(p: &M::Params) -> f64 {
    let q = SVector::<f64, N>::from_fn(|i, _| 0.1 * i as f64);
    let qd = SVector::<f64, N>::from_fn(|i, _| 0.2 - 0.05 * i as f64);
    let mut acc = M::mass_matrix(p, &q).sum() + M::bias(p, &q, &qd).sum();
    acc += M::kinetic_energy(p, &q, &qd) + M::potential_energy(p, &q) + M::gravity(p).sum();
    for m in 0..M::MARKERS.len() {
        acc += M::marker(p, m, &q, &qd).jacobian.sum();
        acc += M::marker_acceleration_bias(p, m, &q, &qd).sum();
    }
    for b in 0..M::BODIES.len() {
        acc += M::body(p, b, &q, &qd).jac_omega.sum();
    }
    for j in 0..M::JOINTS.len() {
        acc += M::joint(p, j, &q).pivot.sum();
    }
    acc
}

#[test]
fn generated_functions_do_not_allocate() {
    let p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    let c = Chain12Params {
        model: None,
        m: 1.0,
        l: 0.5,
        J: 0.02,
        g: 9.81,
    };
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let a = run_all::<MediumAwp, 5>(&p);
    let b = run_all::<Chain12, 12>(&c);
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(a.is_finite() && b.is_finite());
    assert_eq!(after - before, 0, "generated code allocated");
}
