//! One channel of an output row evaluated alone (what the extremes'
//! refinement asks for each iteration) is the whole row's value, for
//! every column of every machine, and it keeps what the whole row tells
//! beyond its values: the largest |axial pin moment| where the pins were
//! evaluated, the least stability margin wherever the tyres' forces were.

use awp_runtime::pins::PinScratch;
use awp_runtime::simulate::{channel_value, output_row};
use awp_runtime::stability::Support;
use awp_runtime::{Machine, Model, State, System, Workspace};

/// Relative agreement of a channel alone with its row: the markers of
/// the fused dynamics and of the markers' own program may differ in the
/// last bits.
const ROUNDING: f64 = 1e-12;
/// States checked per machine.
const STATES: usize = 8;

/// The whole row at (t, x) with `mode`, the largest |axial moment| it
/// met, and its support (the least margin it would keep).
fn whole_row<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    x: &State<N>,
    mode: &[bool],
) -> (Vec<f64>, f64, Option<(f64, Support)>) {
    let mut ws = sys.workspace();
    let mut row = Vec::new();
    let axial = output_row(
        sys,
        &mut ws,
        &mut PinScratch::default(),
        t,
        x,
        mode,
        &mut row,
    )
    .unwrap();
    (row, axial, sys.support(&mut ws).map(|s| (t, s)))
}

fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= ROUNDING * a.abs().max(b.abs()).max(1.0)
}

fn check<M: Machine<N>, const N: usize>() {
    let sys = System::<M, N>::for_machine(tests::machine_params::<M, N>()).unwrap();
    let mut rng = tests::rng(5);
    // One workspace for every channel in turn, as the refinement keeps
    // it: each evaluation must not depend on what came before.
    let mut ws: Workspace<N> = sys.workspace();
    let mut pins = PinScratch::default();
    for s in 0..STATES {
        // Tyres off and on the road, stops in their free play and pressed.
        let q = tests::random_vector::<N>(&mut rng, if s % 2 == 0 { 0.03 } else { 0.2 });
        let x = State {
            q,
            qd: tests::random_vector::<N>(&mut rng, 0.5),
        };
        let t = 0.5 + 0.4 * s as f64;
        let mode = sys.mode_at(&mut ws, t, &x, false);
        let (row, row_axial, row_support) = whole_row(&sys, t, &x, &mode);
        for column in (0..row.len()).rev() {
            let (mut axial, mut tightest) = (0.0f64, None);
            let value = channel_value(
                &sys,
                &mut ws,
                &mut pins,
                (t, &x),
                &mode,
                column,
                &mut axial,
                &mut tightest,
            )
            .unwrap();
            let what = format!("{} state {s} column {column}", M::NAME);
            assert!(
                same(value, row[column]),
                "{what}: {value} alone, {} in the row",
                row[column]
            );
            let state_or_time = column <= 2 * N;
            let pin = column > 2 * N + sys.elements.len() && column < row.len() - 3;
            assert_eq!(
                axial,
                if pin { row_axial } else { 0.0 },
                "{what}: the axial moment"
            );
            // A NaN margin (no tyre loaded) is never the least.
            let want = row_support.filter(|(_, s)| !state_or_time && !s.margin.is_nan());
            let margins = |k: Option<(f64, Support)>| k.map(|(t, s)| (t, s.margin));
            let (got, want) = (margins(tightest), margins(want));
            let agree = match (got, want) {
                (Some((tg, g)), Some((tw, w))) => tg == tw && same(g, w),
                (g, w) => g.is_none() && w.is_none(),
            };
            assert!(
                agree,
                "{what}: the least margin {got:?} alone, {want:?} from the row"
            );
        }
    }
}

#[test]
fn a_channel_alone_is_its_rows_value_for_every_column_of_every_machine() {
    tests::check_every_machine!(check);
}
