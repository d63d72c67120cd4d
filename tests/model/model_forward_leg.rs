//! The muscle-driven leg as an ODE (src/forward) integrated by Dormand-Prince: a relaxed leg
//! (excitations 0.01) falling from rest at mid-range, pelvis fixed, 0.2 s, rigid and
//! compliant tendons: finite, the work-energy balance (the muscles' power integrates to the
//! change of kinetic plus potential energy), the same end state for communication steps of
//! 1, 10 and 100 ms, replay bit-identical, no allocation; and the cost of one derivative.
use crate::support::alloc_counter::allocations;
use crate::support::common;
use myofmu::forward::{
    initial_state, state_derivative, ForwardLegWorkspace, Inputs, LegOde, MuscleDriven,
};
use myofmu::model::mass_matrix::mass_matrix;
use myofmu::model::{Model, MAX_LEG, PELVIS_DOF};
use myofmu::muscle::{TendonModel, Thelen};
use myofmu::solver::{DormandPrince, OdeSettings, OdeStatus};

const TOL: f64 = 1e-8;
const T_END: f64 = 0.2;

struct Case {
    model: Model,
    muscles: Vec<Thelen>,
    inputs: Inputs,
}

impl Case {
    fn new() -> Case {
        let model = Model::load(&common::data("subject01_r.json")).unwrap();
        let muscles = model.thelen_models().to_vec();
        let pelvis = std::array::from_fn(|k| model.coordinates[k].default_value);
        let inputs = Inputs::constant(&model, 0.01, pelvis);
        Case {
            model,
            muscles,
            inputs,
        }
    }
    fn sys(&self, tendon: TendonModel) -> MuscleDriven<'_> {
        MuscleDriven::new(&self.model, &self.muscles, tendon)
    }
    /// Mid-range posture, at rest.
    fn start(&self, tendon: TendonModel, fws: &mut ForwardLegWorkspace) -> Vec<f64> {
        let sys = self.sys(tendon);
        let q: Vec<f64> = self
            .model
            .leg_coordinates()
            .iter()
            .map(|c| 0.5 * (c.range[0] + c.range[1]))
            .collect();
        let mut x = vec![0.0; sys.layout().len()];
        initial_state(
            &sys,
            fws,
            &self.inputs,
            0.0,
            &q,
            &vec![0.0; q.len()],
            &mut x,
        );
        x
    }
}

/// Integrates to `T_END` in communication steps of `dt`; calls `each` at every grid point
/// (after the step, with the time); returns the end state, steps, rejections, evaluations.
fn run(
    case: &Case,
    tendon: TendonModel,
    dt: f64,
    mut each: impl FnMut(f64, &[f64], &mut ForwardLegWorkspace),
) -> (Vec<f64>, u32, u32, u64) {
    let sys = case.sys(tendon);
    let mut fws = ForwardLegWorkspace::new(&case.model);
    let mut x = case.start(tendon, &mut fws);
    each(0.0, &x, &mut fws);
    let s = OdeSettings {
        rtol: TOL,
        atol: TOL,
        ..OdeSettings::default()
    };
    let mut ode = DormandPrince::new(x.len(), s).unwrap();
    let n = (T_END / dt).round() as u32;
    let (mut steps, mut rejected, mut evals) = (0, 0, 0);
    for k in 0..n {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let mut f = LegOde {
            sys,
            fws: &mut fws,
            inputs: &case.inputs,
            evaluations: 0,
        };
        let st = ode.integrate(&mut f, t0, t1, &mut x);
        evals += f.evaluations;
        assert_eq!(st, OdeStatus::Solved, "{tendon:?} dt {dt} at {t0}");
        steps += ode.info().steps;
        rejected += ode.info().rejected;
        each(t1, &x, &mut fws);
    }
    (x, steps, rejected, evals)
}

/// Kinetic and gravitational potential energy of the leg (pelvis fixed) and the muscles'
/// power `tau · qd` at state `x` (J, W).
fn energy(
    case: &Case,
    tendon: TendonModel,
    x: &[f64],
    fws: &mut ForwardLegWorkspace,
) -> (f64, f64, f64) {
    let sys = case.sys(tendon);
    let mut dx = vec![0.0; x.len()];
    state_derivative(&sys, fws, &case.inputs, 0.0, x, &mut dx).unwrap();
    let m = &case.model;
    let nl = m.n_leg();
    let mut mm = [0.0; MAX_LEG * MAX_LEG];
    mass_matrix(m, &fws.ws, &mut mm);
    let qd = &fws.qd[PELVIS_DOF..];
    let mut ke = 0.0;
    for a in 0..nl {
        for b in 0..nl {
            ke += 0.5 * qd[a] * mm[a * nl + b] * qd[b];
        }
    }
    let mut pe = 0.0;
    for (b, body) in m.bodies.iter().enumerate().skip(1) {
        let st = &fws.ws.bodies[b];
        let c = st.pos + st.rot * nalgebra::Vector3::from(body.mass_center);
        pe -= body.mass * (m.gravity[0] * c.x + m.gravity[1] * c.y + m.gravity[2] * c.z);
    }
    let power = fws.tau.iter().zip(qd).map(|(t, v)| t * v).sum();
    (ke, pe, power)
}

#[test]
fn relaxed_leg_falls_with_its_energy_balanced() {
    let case = Case::new();
    for tendon in [TendonModel::Rigid, TendonModel::Compliant] {
        let mut e = vec![];
        let (x, steps, rejected, evals) = run(&case, tendon, 1e-3, |t, x, fws| {
            assert!(x.iter().all(|v| v.is_finite()), "{tendon:?} at {t}");
            e.push(energy(&case, tendon, x, fws));
        });
        // Trapezoid rule on the 1 ms grid for the muscles' work.
        let work: f64 = e.windows(2).map(|w| 0.5 * 1e-3 * (w[0].2 + w[1].2)).sum();
        let (e0, e1) = (e[0].0 + e[0].1, e.last().unwrap().0 + e.last().unwrap().1);
        let de = e1 - e0;
        let scale = de.abs().max(work.abs()).max(e.last().unwrap().0);
        eprintln!(
            "{tendon:?}: {steps} steps ({rejected} rejected), {evals} evaluations; \
             q_end {:?}; KE {:.4} J, ΔE {de:.5} J, muscle work {work:.5} J",
            &x[..case.model.n_leg()],
            e.last().unwrap().0
        );
        assert!(x[case.model.n_leg()..2 * case.model.n_leg()]
            .iter()
            .all(|v| v.abs() < 50.0));
        assert!(
            (de - work).abs() < 1e-3 * scale + 1e-6,
            "{tendon:?}: ΔE {de} vs work {work}"
        );
    }
}

#[test]
fn end_state_is_independent_of_the_communication_step() {
    let case = Case::new();
    let nl = case.model.n_leg();
    for tendon in [TendonModel::Rigid, TendonModel::Compliant] {
        let runs: Vec<_> = [1e-3, 1e-2, 1e-1]
            .iter()
            .map(|&dt| (dt, run(&case, tendon, dt, |_, _, _| {})))
            .collect();
        let x0 = &runs[0].1 .0;
        for (dt, (x, steps, rejected, evals)) in &runs {
            let dq = (0..nl).map(|k| (x[k] - x0[k]).abs()).fold(0.0, f64::max);
            let dall = x
                .iter()
                .zip(x0)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{tendon:?} dt {dt}: {steps} steps ({rejected} rejected), {evals} evaluations; \
                 |Δq| {dq:.2e} rad, |Δx| {dall:.2e} from 1 ms"
            );
            assert!(dq < 100.0 * TOL, "{tendon:?} dt {dt}: q differs by {dq}");
            assert!(
                dall < 1e4 * TOL,
                "{tendon:?} dt {dt}: state differs by {dall}"
            );
        }
    }
}

#[test]
fn replay_is_bit_identical_and_allocation_free() {
    let case = Case::new();
    for tendon in [TendonModel::Rigid, TendonModel::Compliant] {
        let a = run(&case, tendon, 1e-2, |_, _, _| {}).0;
        let b = run(&case, tendon, 1e-2, |_, _, _| {}).0;
        assert!(a.iter().zip(&b).all(|(u, v)| u.to_bits() == v.to_bits()));
        // A derivative and a communication step allocate nothing.
        let sys = case.sys(tendon);
        let mut fws = ForwardLegWorkspace::new(&case.model);
        let mut x = case.start(tendon, &mut fws);
        let mut dx = vec![0.0; x.len()];
        let mut ode = DormandPrince::new(x.len(), OdeSettings::default()).unwrap();
        let before = allocations();
        state_derivative(&sys, &mut fws, &case.inputs, 0.0, &x, &mut dx).unwrap();
        let mut f = LegOde {
            sys,
            fws: &mut fws,
            inputs: &case.inputs,
            evaluations: 0,
        };
        ode.integrate(&mut f, 0.0, 1e-3, &mut x);
        assert_eq!(allocations() - before, 0, "{tendon:?}");
    }
}

/// Median ns of one state derivative (43 muscles, subject01) over the relaxed fall's states.
#[test]
fn derivative_cost() {
    let case = Case::new();
    for tendon in [TendonModel::Rigid, TendonModel::Compliant] {
        let mut states = vec![];
        run(&case, tendon, 1e-2, |_, x, _| states.push(x.to_vec()));
        let sys = case.sys(tendon);
        let mut fws = ForwardLegWorkspace::new(&case.model);
        let mut dx = vec![0.0; states[0].len()];
        let mut times = vec![];
        for _ in 0..15 {
            let t = std::time::Instant::now();
            for _ in 0..20 {
                for x in &states {
                    state_derivative(&sys, &mut fws, &case.inputs, 0.0, x, &mut dx).unwrap();
                }
            }
            times.push(t.elapsed().as_nanos() as f64 / (20 * states.len()) as f64);
        }
        times.sort_by(f64::total_cmp);
        eprintln!(
            "{tendon:?}: {:.0} ns per state derivative (median of 15)",
            times[7]
        );
    }
}

/// Excitations changed at every 1 ms communication point (a master's zero-order hold): the
/// last derivative patched by `update_activation_rates` and `integrate_continuing` give the
/// bits of a fresh `integrate`, one evaluation fewer per step; both tendons, 0.05 s.
#[test]
fn continuing_with_patched_activation_rates_is_bit_identical() {
    use myofmu::forward::update_activation_rates;
    let case = Case::new();
    for tendon in [TendonModel::Rigid, TendonModel::Compliant] {
        let sys = case.sys(tendon);
        let run = |continuing: bool| {
            let mut fws = ForwardLegWorkspace::new(&case.model);
            let mut x = case.start(tendon, &mut fws);
            let s = OdeSettings {
                rtol: TOL,
                atol: TOL,
                ..OdeSettings::default()
            };
            let mut ode = DormandPrince::new(x.len(), s).unwrap();
            let mut inputs = case.inputs.clone();
            let mut evals = 0;
            for k in 0..50 {
                let (t0, t1) = (k as f64 * 1e-3, (k + 1) as f64 * 1e-3);
                for (i, u) in inputs.excitation.iter_mut().enumerate() {
                    *u = 0.01 + 0.2 * (1.0 + (7.0 * t0 + i as f64).sin());
                }
                if continuing && k > 0 {
                    update_activation_rates(&sys, &inputs, &x, ode.last_derivative_mut());
                }
                let mut f = LegOde {
                    sys,
                    fws: &mut fws,
                    inputs: &inputs,
                    evaluations: 0,
                };
                let st = if continuing {
                    ode.integrate_continuing(&mut f, t0, t1, &mut x)
                } else {
                    ode.integrate(&mut f, t0, t1, &mut x)
                };
                assert_eq!(st, OdeStatus::Solved);
                evals += f.evaluations;
            }
            (x, evals)
        };
        let (a, ea) = run(false);
        let (b, eb) = run(true);
        eprintln!("{tendon:?}: {ea} evaluations fresh, {eb} continuing");
        assert!(a.iter().zip(&b).all(|(u, v)| u.to_bits() == v.to_bits()));
        assert_eq!(ea - eb, 49);
    }
}
