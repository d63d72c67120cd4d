//! FMU-state support: save, run, restore, re-run gives bit-identical outputs; reset; checks;
//! the muscle → group mapping covers gait2392.
use myofmu::fatigue::{
    group_of, Fatigue, FatigueError, FatigueModel, MuscleGroup, ThreeCompartmentParams,
};

fn gait2392_muscles() -> Vec<String> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/gait2392_r.json");
    let m = myofmu::model::Model::load(&p).unwrap();
    m.muscles.iter().map(|m| m.name.clone()).collect()
}

fn drive(i: usize, k: usize) -> f64 {
    (0.5 + 0.6 * ((k / 37) as f64 * 0.77 + i as f64 * 0.31).sin()).clamp(0.0, 1.0)
}

/// Capacity and pH bits of `steps` steps of 10 ms starting at step `k0`.
fn record(f: &mut Fatigue, k0: usize, steps: usize) -> Vec<u64> {
    let n = f.n_muscles();
    let mut cap = vec![0.0; n];
    let mut a = vec![0.0; n];
    let mut bits = Vec::new();
    for k in k0..k0 + steps {
        for (i, ai) in a.iter_mut().enumerate() {
            *ai = drive(i, k);
        }
        f.advance(0.01, &a, &mut cap).unwrap();
        bits.extend(cap.iter().map(|c| c.to_bits()));
        bits.extend(f.ph().iter().map(|c| c.to_bits()));
    }
    bits
}

#[test]
fn rollback_is_bit_identical() {
    for model in [FatigueModel::GiatPh, FatigueModel::ThreeCompartment] {
        let mut f = Fatigue::new(&gait2392_muscles(), model).unwrap();
        record(&mut f, 0, 1000);
        let saved = f.state().to_vec();
        let first = record(&mut f, 1000, 500);
        f.set_state(&saved).unwrap();
        assert_eq!(f.state(), &saved[..]);
        let again = record(&mut f, 1000, 500);
        assert!(first == again, "{model:?}: re-run after restore differs");
        // A fresh instance given the saved state continues identically too.
        let mut g = Fatigue::new(&gait2392_muscles(), model).unwrap();
        g.set_state(&saved).unwrap();
        assert!(record(&mut g, 1000, 500) == first);
    }
}

#[test]
fn reset_returns_to_rest() {
    let names = gait2392_muscles();
    let mut f = Fatigue::new(&names, FatigueModel::ThreeCompartment).unwrap();
    let rest = f.state().to_vec();
    record(&mut f, 0, 300);
    assert_ne!(f.state(), &rest[..]);
    f.reset();
    assert_eq!(f.state(), &rest[..]);
    assert_eq!(f.state_len(), 4 * names.len());
    for i in 0..names.len() {
        assert_eq!(f.capacity(i), 1.0);
        let x = f.compartments(i);
        assert_eq!((x.active, x.fatigued, x.resting), (0.0, 0.0, 1.0));
    }
}

#[test]
fn bad_input_is_rejected_and_changes_nothing() {
    let names = gait2392_muscles();
    let n = names.len();
    let mut f = Fatigue::new(&names, FatigueModel::GiatPh).unwrap();
    record(&mut f, 0, 10);
    let s = f.state().to_vec();
    let mut cap = vec![0.0; n];
    let mut a = vec![0.9; n];
    assert!(matches!(
        f.advance(-0.1, &a, &mut cap),
        Err(FatigueError::Step(_))
    ));
    assert!(matches!(
        f.advance(f64::NAN, &a, &mut cap),
        Err(FatigueError::Step(_))
    ));
    assert!(matches!(
        f.advance(0.1, &a[1..], &mut cap),
        Err(FatigueError::Length { .. })
    ));
    a[5] = f64::NAN;
    assert_eq!(f.advance(0.1, &a, &mut cap), Err(FatigueError::Drive(5)));
    assert_eq!(f.state(), &s[..]);
    assert!(f.set_state(&s[1..]).is_err());
    let mut bad = s.clone();
    bad[n] = 0.5; // MA + MF + MR = 1.5
    assert!(f.set_state(&bad).is_err());
    bad = s.clone();
    bad[0] = -1.0;
    assert!(f.set_state(&bad).is_err());
    assert_eq!(f.state(), &s[..]);
    assert!(Fatigue::new(&["biceps_r"], FatigueModel::GiatPh).is_err());
    let mut p: ThreeCompartmentParams = *f.three_compartment_params(0);
    p.fatigue_rate = -1.0;
    assert!(f.set_three_compartment_params(0, p).is_err());
}

#[test]
fn every_gait2392_muscle_has_a_group() {
    let names = gait2392_muscles();
    assert_eq!(names.len(), 43);
    let mut count = [0usize; MuscleGroup::COUNT];
    for m in &names {
        let g = group_of(m).unwrap_or_else(|| panic!("{m} has no group"));
        count[g.index()] += 1;
        assert_eq!(group_of(&m.replace("_r", "_l")), Some(g));
    }
    for g in MuscleGroup::ALL {
        println!("{:<22} {}", g.name(), count[g.index()]);
        assert!(count[g.index()] > 0);
        assert_eq!(MuscleGroup::from_name(g.name()), Some(g));
    }
    assert_eq!(group_of("soleus_r"), Some(MuscleGroup::AnklePlantarflexors));
    assert_eq!(group_of("vas_lat_r"), Some(MuscleGroup::KneeExtensors));
    assert_eq!(group_of("glut_max2_r"), Some(MuscleGroup::HipExtensors));
}

#[test]
fn strength_scale_multiplies_capacity() {
    let mut f = Fatigue::new(&["soleus_r", "tib_ant_r"], FatigueModel::ThreeCompartment).unwrap();
    f.set_strength_scale(MuscleGroup::AnklePlantarflexors, 1.2)
        .unwrap();
    let mut cap = [0.0; 2];
    f.advance(30.0, &[1.0, 1.0], &mut cap).unwrap();
    assert_eq!(f.force_scale(0), 1.2 * cap[0]);
    assert_eq!(f.force_scale(1), cap[1]);
    assert!(f
        .set_strength_scale(MuscleGroup::AnkleDorsiflexors, -1.0)
        .is_err());
}

#[test]
fn model_none_keeps_full_capacity() {
    let mut f = Fatigue::new(&gait2392_muscles(), FatigueModel::None).unwrap();
    let rest = f.state().to_vec();
    let mut cap = vec![0.0; 43];
    f.advance(100.0, &[1.0; 43], &mut cap).unwrap();
    assert!(cap.iter().all(|&c| c == 1.0));
    assert_eq!(f.state(), &rest[..]);
    assert_eq!(
        FatigueModel::try_from(2),
        Ok(FatigueModel::ThreeCompartment)
    );
    assert!(FatigueModel::try_from(3).is_err());
}
