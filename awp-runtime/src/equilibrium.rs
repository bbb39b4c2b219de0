//! Static equilibrium (SPEC §5): q* with Q(q*, 0) = h(q*, 0) on the road at
//! the start time, by Newton's method with a backtracking line search.
//!
//! The state found is the one a machine lowered gently onto the road
//! settles into: Newton's method first finds the rest on level ground at
//! the design height (from q = 0, where every tyre just touches), then the
//! ground under each wheel is moved to its road's height in steps of at
//! most [`MAX_ROAD_STEP`], each solved from the one before. (Newton from
//! q = 0 straight on uneven ground starts with the lower wheels off the
//! road and can end in a state balanced on one tyre.) The result is then
//! checked: its stiffness must have no negative direction — a state that
//! is not a stable rest is refused, with the wheels off the ground named.
//!
//! The force laws' branches are taken on the compression side at a
//! switching point (indicator ≥ 0): at q = 0 every tyre deflection is
//! exactly 0, and a Newton step there needs the loaded tyre's stiffness.
//! Within free play a joint has no stiffness of its own; the Jacobian
//! stays regular as long as something else (the tyres) holds the body,
//! and a least-squares step is taken where it does not.

use nalgebra::{DMatrix, DVector, SVector};

use crate::elements::Tyre;
use crate::linear::{linearize, undamped};
use crate::road::{Road, WheelInput};
use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};

/// A converged, stable static equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium<const N: usize> {
    pub q: SVector<f64, N>,
    /// Newton iterations taken, over every step of the continuation.
    pub iterations: usize,
    /// max |Q − h| at q* (N or N·m).
    pub residual: f64,
    /// The wheels (indices into `System::wheels`) that do not touch the
    /// road at q*.
    pub off_ground: Vec<usize>,
}

/// Why no equilibrium was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    #[error("no static equilibrium found: after {iterations} Newton iterations the force residual is still {residual:.3e} (at q = {q:?}){}; {}", off_ground_text(.off_ground), tipping.as_deref().unwrap_or("the machine may have no equilibrium on this road"))]
    NotConverged {
        iterations: usize,
        residual: f64,
        q: Vec<f64>,
        /// Channels of the wheels off the ground there.
        off_ground: Vec<String>,
        /// Where the centre of gravity lies outside the wheels' support
        /// polygon at the design pose: the machine tips over, said so.
        tipping: Option<String>,
    },
    #[error("the machine cannot rest on this road: the equilibrium found (q = {q:?}) is unstable, ω² = {omega_squared:.3e} 1/s² along {direction}{}", off_ground_text(.off_ground))]
    Unstable {
        q: Vec<f64>,
        /// The most negative ω² (1/s²).
        omega_squared: f64,
        /// The unstable direction, by coordinate.
        direction: String,
        /// Channels of the wheels off the ground there.
        off_ground: Vec<String>,
    },
    #[error("the machine cannot rest on its tyres: at the rest found `{tyre}` deflects by {deflection:.4e} m, more than its unloaded radius R0 = {r0} m (the rim on the road, where the tyre model does not hold); its stiffness k_t cannot carry its share of the weight")]
    Bottomed {
        /// The tyre's channel.
        tyre: String,
        /// Its deflection (m).
        deflection: f64,
        /// Its unloaded radius (m).
        r0: f64,
    },
    #[error("no static equilibrium can be resolved: the stiffest force law (max |∂Q/∂q| = {stiffness:.3e} N/m or N·m/rad) is so stiff that a position known to double precision leaves a force residual of {floor:.3e}, more than {MAX_ROUNDING_FRACTION:e} of the machine's weight terms ({scale:.3e}); check the stiffnesses (a tyre's k_t is 1e5 to 1e7 N/m)")]
    TooStiff {
        stiffness: f64,
        floor: f64,
        scale: f64,
    },
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

fn off_ground_text(wheels: &[String]) -> String {
    if wheels.is_empty() {
        String::new()
    } else {
        format!("; wheels off the ground: {}", wheels.join(", "))
    }
}

/// The largest change of the ground's height under a wheel (m) from one
/// continuation step to the next, well within a loaded tyre's deflection.
pub const MAX_ROAD_STEP: f64 = 5e-3;
/// A continuation step that fails is halved, down to this fraction of the
/// road's largest height.
const MIN_CONTINUATION_STEP: f64 = 1e-6;

fn residual<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    q: &SVector<f64, N>,
    mode: Option<&[bool]>,
) -> Result<SVector<f64, N>, DynamicsError> {
    let x = State {
        q: *q,
        qd: SVector::zeros(),
    };
    let own;
    let mode = match mode {
        Some(m) => m,
        None => {
            own = sys.mode_at(ws, t, &x, true);
            &own
        }
    };
    let qf = sys.generalized_forces(ws, t, &x, mode)?;
    Ok(qf - M::bias(&sys.params, q, &SVector::zeros()))
}

/// Converged when max |Q − h| is at most this fraction of the gravity
/// terms at the start (or of 1 N).
const RESIDUAL_TOL: f64 = 1e-10;
/// The residual floor of rounding, in units of eps · max |J| · length:
/// positions of about a metre known to eps, times the stiffest law.
const ROUNDING_FLOOR: f64 = 100.0;
/// The length scale of the rounding floor (m): a machine's size.
const ROUNDING_LENGTH: f64 = 1.0;
/// The largest rounding floor, as a fraction of the weight terms: above
/// it a residual "of rounding" could hide a machine that is not at rest
/// at all (k_t 1e18 N/m left a residual of its whole weight accepted).
const MAX_ROUNDING_FRACTION: f64 = 1e-4;
/// Newton iterations at most.
const MAX_ITERATIONS: usize = 100;
/// Singular values below this fraction of the largest are dropped from a
/// least-squares Newton step.
const SVD_CUTOFF: f64 = 1e-12;
/// Armijo's sufficient decrease: the residual must fall by this fraction
/// of the step taken.
const SUFFICIENT_DECREASE: f64 = 1e-4;
/// The line search halves the step down to this fraction, then takes it.
const MIN_STEP_FRACTION: f64 = 1e-6;
/// The line search's factor on the step.
const BACKTRACK: f64 = 0.5;
/// A step below this fraction of max(1, |q|) without convergence: stuck.
const STAGNATION: f64 = 1e-15;

/// The stable resting state at time `t` (road heights at that time),
/// lowered onto the road from `q0` (normally q = 0, the design pose on
/// level ground at the design height).
pub fn static_equilibrium<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    q0: SVector<f64, N>,
) -> Result<Equilibrium<N>, EquilibriumError> {
    let eq = settle(sys, t, q0).map_err(|e| name_wheels_off(sys, t, e))?;
    check_on_its_tyres(sys, t, &eq)?;
    check_stable(sys, t, eq)
}

/// That no tyre at the rest `eq` deflects by more than its unloaded
/// radius: the rim would be on the road, where the tyre model does not
/// hold (k_t 1 N/m "rested" 21 km below the road, then was called
/// unstable).
fn check_on_its_tyres<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    eq: &Equilibrium<N>,
) -> Result<(), EquilibriumError> {
    let mut ws = sys.workspace();
    let x = State {
        q: eq.q,
        qd: SVector::zeros(),
    };
    let mut deflections = Vec::new();
    sys.tyre_deflections(&mut ws, t, &x, &mut deflections);
    let bottomed = sys
        .wheels
        .iter()
        .zip(&deflections)
        .find(|(w, d)| **d > w.tyre.r0);
    match bottomed {
        Some((w, &d)) => Err(EquilibriumError::Bottomed {
            tyre: w.channel.clone(),
            deflection: d,
            r0: w.tyre.r0,
        }),
        None => Ok(()),
    }
}

/// Newton on level ground first; then, when every wheel's road is above
/// (or every one below) the design height, the ground moved evenly to the
/// nearest wheel's road, raised in steps that double while they succeed
/// (every tyre only presses harder), lowered in steps of at most
/// [`MAX_ROAD_STEP`]; then the ground under each wheel moved to its own
/// road in steps of at most [`MAX_ROAD_STEP`]. So a plateau 1000 m up
/// costs a few dozen solves (one 1000 m down still 200 000).
fn settle<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    q0: SVector<f64, N>,
) -> Result<Equilibrium<N>, EquilibriumError> {
    let heights: Vec<f64> = sys.road.wheels.iter().map(|w| w.eval(t).0).collect();
    let ground = |f: &dyn Fn(usize) -> f64| {
        let wheels = (0..heights.len())
            .map(|i| WheelInput::Level { height: f(i) })
            .collect();
        sys.clone()
            .with_road(Road { wheels })
            .map_err(|e| DynamicsError::Setup(e.to_string()))
    };
    // Lowered until a wheel touches: the level at which the lowest wheel
    // meets the ground in the start pose (0 when one does already).
    let base = touching_level(&ground(&|_| 0.0)?, t, &q0);
    let relative: Vec<f64> = heights.iter().map(|h| h - base).collect();
    let common = base + common_height(&relative);
    let uneven: Vec<f64> = heights.iter().map(|h| h - common).collect();
    let largest = uneven.iter().fold(0.0_f64, |a, h| a.max(h.abs()));
    if base == 0.0 && common == 0.0 && largest == 0.0 {
        return newton(sys, t, q0);
    }
    let mut eq = newton(&ground(&|_| base)?, t, q0)?;
    let rise = common - base;
    if rise != 0.0 {
        // Raising the ground presses every tyre harder: any step is safe.
        // Lowering it by more than a tyre's deflection would start Newton
        // with the wheels in the air: steps stay within MAX_ROAD_STEP.
        let even = |s: f64| ground(&|_| base + s * rise);
        let first = (MAX_ROAD_STEP / rise.abs()).min(1.0);
        let growth = match rise > 0.0 {
            true => Growth::Doubling,
            false => Growth::UpTo(first),
        };
        eq = continuation(|s, q| newton(&even(s)?, t, q), eq, first, growth)?;
    }
    // The last step is onto the road itself, with its rates.
    let onto = |s: f64, q| match s == 1.0 {
        true => newton(sys, t, q),
        false => newton(&ground(&|i| common + s * uneven[i])?, t, q),
    };
    let largest_step = if largest == 0.0 {
        1.0
    } else {
        (MAX_ROAD_STEP / largest).min(1.0)
    };
    continuation(onto, eq, largest_step, Growth::UpTo(largest_step))
}

/// The level (m) of even ground at which, in the pose `q0`, the lowest
/// wheel just touches, when every wheel is above ground level 0 of `sys`
/// (a tyre radius smaller than the design pose assumes); else 0.
fn touching_level<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    q0: &SVector<f64, N>,
) -> f64 {
    let mut ws = sys.workspace();
    let x = State {
        q: *q0,
        qd: SVector::zeros(),
    };
    let mut deflections = Vec::new();
    sys.tyre_deflections(&mut ws, t, &x, &mut deflections);
    let deepest = deflections.iter().fold(f64::NEG_INFINITY, |a, &d| a.max(d));
    if deepest < 0.0 {
        -deepest
    } else {
        0.0
    }
}

/// The height (m) every wheel's road shares beyond the design height: the
/// nearest to 0 when all are on one side of it, else 0.
fn common_height(heights: &[f64]) -> f64 {
    let (lo, hi) = heights
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
            (lo.min(h), hi.max(h))
        });
    if heights.is_empty() {
        0.0
    } else if lo > 0.0 {
        lo
    } else if hi < 0.0 {
        hi
    } else {
        0.0
    }
}

/// How a continuation's step grows after a success.
#[derive(Clone, Copy, Debug)]
enum Growth {
    /// Doubles without bound.
    Doubling,
    /// Doubles back up to this, after a halving.
    UpTo(f64),
}

/// Follows the solutions `solve(s, q)` from `start` (at s = 0) to s = 1,
/// each from the one before (`q`); a failed step is halved down to
/// [`MIN_CONTINUATION_STEP`].
fn continuation<const N: usize>(
    mut solve: impl FnMut(f64, SVector<f64, N>) -> Result<Equilibrium<N>, EquilibriumError>,
    start: Equilibrium<N>,
    first: f64,
    growth: Growth,
) -> Result<Equilibrium<N>, EquilibriumError> {
    let (mut eq, mut done, mut step) = (start, 0.0, first);
    while done < 1.0 {
        let next = (done + step).min(1.0);
        match solve(next, eq.q) {
            Ok(e) => {
                let iterations = eq.iterations + e.iterations;
                (eq, done) = (e, next);
                eq.iterations = iterations;
                step = match growth {
                    Growth::Doubling => step * 2.0,
                    Growth::UpTo(largest) => (step * 2.0).min(largest),
                };
            }
            Err(_) if step > MIN_CONTINUATION_STEP => step /= 2.0,
            Err(e) => return Err(e),
        }
    }
    Ok(eq)
}

/// The wheels whose tyres do not touch the road at `q` (no load).
fn wheels_off_ground<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    q: &SVector<f64, N>,
) -> Vec<usize> {
    let mut ws = sys.workspace();
    let x = State {
        q: *q,
        qd: SVector::zeros(),
    };
    let mode = sys.mode_at(&mut ws, t, &x, false);
    (0..sys.wheels.len())
        .filter(|&w| !sys.element_mode(w, &mode)[Tyre::CONTACT])
        .collect()
}

/// Whether the machine's centre of gravity lies outside the support
/// polygon of its wheel centres projected on the ground — at the design
/// pose (q = 0), or else where the search stopped (`last`) — and by how
/// much beyond which edge: a pose that tips over. With wheels off the
/// ground (`lifted`) where it stopped, how far inside the polygon the
/// centre of gravity was there: a machine pitching over on its tyres.
fn tipping<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    last: &SVector<f64, N>,
    lifted: bool,
) -> Option<String> {
    let design = SVector::<f64, N>::zeros();
    for (q, at) in [
        (&design, "at the design pose"),
        (last, "where the search stopped"),
    ] {
        let (margin, cog, edge) = cog_in_support(sys, q)?;
        if margin < 0.0 {
            return Some(format!(
                "the machine tips over: its centre of gravity {at}, {cog}, lies {:.3} m outside the support polygon of its wheels, beyond the edge {edge}",
                -margin
            ));
        }
    }
    let (margin, cog, edge) = cog_in_support(sys, last)?;
    lifted.then(|| {
        format!(
            "the machine may be tipping over: where the search stopped its centre of gravity, {cog}, was {margin:.3} m inside the support polygon of its wheels, from the edge {edge}"
        )
    })
}

/// The signed distance (m, positive inside) from the centre of gravity
/// at pose `q` to the nearest edge of its wheels' support polygon there,
/// the centre of gravity as `x = …, z = …`, and that edge by its tyres.
fn cog_in_support<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    q: &SVector<f64, N>,
) -> Option<(f64, String, String)> {
    let cog = crate::mass::in_ground_axes::<M, N>(&sys.params, q)
        .machine
        .cog;
    let rest = SVector::<f64, N>::zeros();
    let points: Vec<[f64; 2]> = sys
        .wheels
        .iter()
        .map(|w| {
            let p = M::marker(&sys.params, w.marker, q, &rest).position;
            [p.x, p.z]
        })
        .collect();
    if points.len() < 3 || !cog.iter().all(|c| c.is_finite()) {
        return None;
    }
    let s = crate::stability::margin_of(&points, [cog.x, cog.z]);
    let edge = sys.wheel_channels(&s.edge).join("–");
    Some((
        s.margin,
        format!("x = {:.3} m, z = {:.3} m", cog.x, cog.z),
        edge,
    ))
}

/// A failure to converge, with the wheels off the ground where it stopped.
fn name_wheels_off<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    e: EquilibriumError,
) -> EquilibriumError {
    match e {
        EquilibriumError::NotConverged {
            iterations,
            residual,
            q,
            ..
        } => {
            let at = SVector::<f64, N>::from_iterator(q.iter().copied());
            let off_ground = sys.wheel_channels(&wheels_off_ground(sys, t, &at));
            let tipping = tipping(sys, &at, !off_ground.is_empty());
            EquilibriumError::NotConverged {
                iterations,
                residual,
                q,
                off_ground,
                tipping,
            }
        }
        e => e,
    }
}

/// `eq` if no direction of the stiffness there is negative; the wheels off
/// the ground recorded.
fn check_stable<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    mut eq: Equilibrium<N>,
) -> Result<Equilibrium<N>, EquilibriumError> {
    eq.off_ground = wheels_off_ground(sys, t, &eq.q);
    let lin = linearize(sys, t, &eq.q)?;
    let modes = undamped(&lin).map_err(|e| DynamicsError::Setup(format!("equilibrium: {e}")))?;
    let worst = modes
        .iter()
        .filter(|m| m.unstable)
        .min_by(|a, b| a.omega_squared.total_cmp(&b.omega_squared));
    if let Some(m) = worst {
        let direction: Vec<String> = M::COORDINATES
            .iter()
            .zip(&m.shape)
            .map(|(c, v)| format!("{c} {v:+.3}"))
            .collect();
        return Err(EquilibriumError::Unstable {
            q: eq.q.iter().copied().collect(),
            omega_squared: m.omega_squared,
            direction: direction.join(", "),
            off_ground: sys.wheel_channels(&eq.off_ground),
        });
    }
    Ok(eq)
}

/// Newton's method from `q0` at time `t` (road heights at that time).
fn newton<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    q0: SVector<f64, N>,
) -> Result<Equilibrium<N>, EquilibriumError> {
    let mut ws = sys.workspace();
    let mut q = q0;
    // Scale of the residual: the gravity terms at the start.
    let scale = M::bias(&sys.params, &q0, &SVector::zeros())
        .abs()
        .max()
        .max(1.0);
    let mut tol = RESIDUAL_TOL * scale;
    let mut r = residual(sys, &mut ws, t, &q, None)?;
    for it in 0..MAX_ITERATIONS {
        let norm = r.abs().max();
        if norm <= tol {
            return Ok(Equilibrium {
                q,
                iterations: it,
                residual: norm,
                off_ground: Vec::new(),
            });
        }
        let (step, stiffness) = newton_step(sys, &mut ws, t, &q, &r)?;
        // Very stiff laws (k_t 1e11 N/m) leave a residual of rounding:
        // eps · stiffness · length, which no iteration removes; beyond
        // MAX_ROUNDING_FRACTION of the weight nothing is resolved.
        let floor = ROUNDING_FLOOR * f64::EPSILON * stiffness * ROUNDING_LENGTH;
        // Negated so that a NaN floor is refused too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(floor <= MAX_ROUNDING_FRACTION * scale) {
            return Err(EquilibriumError::TooStiff {
                stiffness,
                floor,
                scale,
            });
        }
        tol = tol.max(floor);
        let alpha;
        (q, r, alpha) = line_search(sys, &mut ws, t, &q, &step, norm)?;
        if step.abs().max() * alpha < STAGNATION * (1.0 + q.abs().max()) && r.abs().max() > tol {
            return Err(not_converged(it + 1, &r, &q));
        }
    }
    Err(not_converged(MAX_ITERATIONS, &r, &q))
}

fn not_converged<const N: usize>(
    iterations: usize,
    r: &SVector<f64, N>,
    q: &SVector<f64, N>,
) -> EquilibriumError {
    EquilibriumError::NotConverged {
        iterations,
        residual: r.abs().max(),
        q: q.iter().copied().collect(),
        off_ground: Vec::new(),
        tipping: None,
    }
}

/// The Newton step −J⁻¹·r with the exact J = ∂(Q − h)/∂q at q̇ = 0 (the
/// negative stiffness of [`System::stiffness_and_damping`]) and the
/// branches frozen at q; a least-squares step where J is singular. Also
/// max |J|, the largest stiffness (N/m or N·m/rad).
fn newton_step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    q: &SVector<f64, N>,
    r: &SVector<f64, N>,
) -> Result<(SVector<f64, N>, f64), EquilibriumError> {
    let x = State {
        q: *q,
        qd: SVector::zeros(),
    };
    let mode = sys.mode_at(ws, t, &x, true);
    let (k, _) = sys.stiffness_and_damping(ws, t, &x, &SVector::zeros(), &mode);
    let jac = DMatrix::from_iterator(N, N, (-k).iter().copied());
    let stiffness = jac.abs().max();
    if !jac.iter().all(|v| v.is_finite()) {
        // No step: the caller refuses a stiffness beyond resolving (and
        // nalgebra's SVD of a matrix with an inf or a NaN never ends).
        return Ok((SVector::zeros(), f64::INFINITY));
    }
    let rhs = DVector::from_iterator(N, r.iter().map(|v| -v));
    let step = match jac.clone().lu().solve(&rhs) {
        Some(s) if s.iter().all(|v| v.is_finite()) => s,
        _ => jac
            .svd(true, true)
            .solve(&rhs, SVD_CUTOFF)
            .map_err(|e| DynamicsError::Setup(format!("equilibrium: {e}")))?,
    };
    Ok((
        SVector::<f64, N>::from_iterator(step.iter().copied()),
        stiffness,
    ))
}

/// Backtracking along `step` from `q` until the residual's size falls
/// enough below `norm`: the new q, its residual and the fraction taken.
fn line_search<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    q: &SVector<f64, N>,
    step: &SVector<f64, N>,
    norm: f64,
) -> Result<(SVector<f64, N>, SVector<f64, N>, f64), EquilibriumError> {
    let mut alpha = 1.0;
    loop {
        let trial = q + step * alpha;
        let rt = residual(sys, ws, t, &trial, None)?;
        if rt.abs().max() < (1.0 - SUFFICIENT_DECREASE * alpha) * norm || alpha < MIN_STEP_FRACTION
        {
            return Ok((trial, rt, alpha));
        }
        alpha *= BACKTRACK;
    }
}
