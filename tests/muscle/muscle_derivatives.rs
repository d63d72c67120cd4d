//! The muscle state derivatives (`Thelen::activation_rate`, `Thelen::fiber_rate`) and the
//! initial fiber lengths (`Thelen::equilibrium_fiber_length`) against OpenSim 4.6 at random
//! states (`myofmu_tools.opensim.muscle_rates`: random leg postures and speeds, activations,
//! excitations and fiber lengths, 43 right-leg muscles), with OpenSim's muscle-tendon length
//! and speed as inputs, so the muscle's own arithmetic is what is compared.
use crate::support::common;
use myofmu::model::Model;
use myofmu::muscle::Thelen;

#[test]
fn derivatives_match_opensim() {
    let Some(t) = common::opensim_csv(
        "opensim.muscle_rates",
        "gait2392_thelen2003muscle.osim",
        &["60", "9"],
    ) else {
        return;
    };
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let muscles: Vec<Thelen> = model
        .muscles
        .iter()
        .map(|m| Thelen::new(&m.params))
        .collect();
    let rel = |a: f64, b: f64, floor: f64| (a - b).abs() / b.abs().max(floor);
    let (mut w_adot, mut w_v, mut w_f, mut w_eq) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut clamped, mut eq_n, mut eq_far, mut where_eq) = (0, 0, 0, String::new());
    for r in 0..t.rows.len() {
        let name = t.s(r, "muscle");
        let i = model.muscles.iter().position(|m| m.name == name).unwrap();
        let m = &muscles[i];
        let (lmt, vmt) = (t.f(r, "length"), t.f(r, "speed"));
        let (a, u, lce) = (
            t.f(r, "activation"),
            t.f(r, "excitation"),
            t.f(r, "fiber_length"),
        );
        w_adot = w_adot.max(rel(
            m.activation_rate(a, u),
            t.f(r, "activation_rate"),
            1e-3,
        ));
        let fr = m.fiber_rate(a, lce, lmt);
        clamped += fr.clamped as usize;
        // Floors: 1e-9 m/s and 1e-9 N, far below anything a step would notice.
        w_v = w_v.max(rel(fr.fiber_velocity, t.f(r, "fiber_velocity"), 1e-9));
        w_f = w_f.max(rel(fr.tendon_force, t.f(r, "tendon_force"), 1e-9));
        if !t.s(r, "equilibrium_fiber_length").is_empty() {
            let theirs = t.f(r, "equilibrium_fiber_length");
            let e =
                (m.equilibrium_fiber_length(a, lmt, vmt) - theirs).abs() / m.optimal_fiber_length;
            eq_n += 1;
            eq_far += (e > 1e-6) as usize;
            if e > w_eq {
                w_eq = e;
                where_eq = format!("sample {} {name}", t.s(r, "sample"));
            }
        }
    }
    eprintln!(
        "{} muscle states against OpenSim 4.6: worst relative error of the activation rate \
         {w_adot:.2e}, of the fiber velocity {w_v:.2e} ({clamped} held at the minimum length), \
         of the tendon force {w_f:.2e}; equilibrium fiber lengths: {eq_n}, worst {w_eq:.2e} \
         optimal lengths ({where_eq}), {eq_far} beyond 1e-6",
        t.rows.len()
    );
    assert!(w_adot < 1e-12 && w_v < 1e-9 && w_f < 1e-9);
    assert!(
        clamped > 0,
        "no state at the minimum fiber length was drawn"
    );
    // OpenSim stops at 1e-8 F_iso of force error; a few states may have two equilibria
    // (Thelen::equilibrium_warm's note) or none in OpenSim (muscle_bounds.rs).
    assert!(
        eq_far * 200 <= eq_n,
        "{eq_far} of {eq_n} equilibria beyond 1e-6 l_opt"
    );
}

/// `Thelen::normalized_fiber_velocity` is the inverse of the force-velocity multiplier
/// (`ForceVelocity::multiplier`) inside the curve and on both extrapolations.
#[test]
fn fiber_velocity_inverts_force_velocity() {
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let m = Thelen::new(&model.muscles[0].params);
    for a in [0.01, 0.3, 1.0] {
        for fal in [0.2, 1.0] {
            for k in 0..=200 {
                let v = -1.2 + 2.4 * k as f64 / 200.0;
                let fv = m.force_velocity.multiplier(a, v);
                if fv <= 0.0 {
                    continue;
                }
                let back = m.normalized_fiber_velocity(a, fal, a * fal * fv);
                assert!((back - v).abs() < 1e-12, "a {a} fal {fal} v {v}: {back}");
            }
        }
    }
}
