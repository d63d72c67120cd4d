//! Giat pH model (Komura et al. 1999, section 9): the implementation against an independent
//! closed form of eqs. 41-44 with the Table 4 constants; writes the Figure 18 data.
use myofmu::fatigue::{Fatigue, FatigueModel};
use std::io::Write;

// Table 4 of Komura et al. (1999), typed in again here on purpose (not taken from the library).
const C1: f64 = 6.70;
const C2: f64 = 0.502;
const C3: f64 = 0.0406;
const C4: f64 = 30.0;
const D1: f64 = 6.55;
const D2: f64 = 0.502;
const D3: f64 = 0.0026;
const D4: f64 = 475.806;
const D5: f64 = 1136.0;
const D6: f64 = -0.0097;
const D7: f64 = 6.0934;

/// Eq. 41.
fn ph_fatigue(t: f64) -> f64 {
    C1 - C2 * (C3 * (t - C4)).tanh()
}
/// Eq. 43.
fn force(ph: f64) -> f64 {
    D5 * (1.0 - (D6 * (ph - D7)).exp())
}
/// Eq. 44: normalised by the force at the start of the experiment (t = 0, rest).
fn f_n(ph: f64) -> f64 {
    force(ph) / force(ph_fatigue(0.0))
}
/// pH `s` seconds into recovery that started at pH `ph0`: eq. 42 entered where it equals ph0.
fn ph_recovery_from(ph0: f64, s: f64) -> f64 {
    let t0 = D4 + ((ph0 - D1) / D2).atanh() / D3;
    D1 + D2 * (D3 * (t0 + s - D4)).tanh()
}

fn one_muscle() -> Fatigue {
    Fatigue::new(&["vas_lat_r"], FatigueModel::GiatPh).unwrap()
}

#[test]
fn held_at_full_activation_then_released_matches_closed_form() {
    let mut f = one_muscle();
    let dt = 0.01;
    let mut cap = [0.0];
    let mut t_ms: u64 = 0;
    let mut checked = 0;
    // 60 s at activation 1.
    for _ in 0..6000 {
        f.advance(dt, &[1.0], &mut cap).unwrap();
        t_ms += 10;
        if [10_000, 30_000, 60_000].contains(&t_ms) {
            let t = t_ms as f64 / 1000.0;
            let want = f_n(ph_fatigue(t));
            println!(
                "fatigue t = {t:5.1} s: f_N = {:.9} (closed form {want:.9}), pH = {:.6}",
                cap[0],
                f.ph()[0]
            );
            assert!(
                (cap[0] - want).abs() < 1e-6,
                "t = {t}: {} vs {want}",
                cap[0]
            );
            assert!((f.ph()[0] - ph_fatigue(t)).abs() < 1e-9);
            checked += 1;
        }
    }
    // Released: recovery from the pH reached at 60 s.
    let ph60 = ph_fatigue(60.0);
    let mut s_ms: u64 = 0;
    for _ in 0..60_000 {
        f.advance(dt, &[0.0], &mut cap).unwrap();
        s_ms += 10;
        if [10_000, 60_000, 300_000, 600_000].contains(&s_ms) {
            let s = s_ms as f64 / 1000.0;
            let want = f_n(ph_recovery_from(ph60, s));
            println!(
                "recovery +{s:5.1} s: f_N = {:.9} (closed form {want:.9}), pH = {:.6}",
                cap[0],
                f.ph()[0]
            );
            assert!(
                (cap[0] - want).abs() < 1e-6,
                "recovery s = {s}: {} vs {want}",
                cap[0]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 7);
}

#[test]
fn table4_landmarks() {
    // Sanity of the reconstruction: resting pH ~7.12, f_N(rest) = 1, fatigue floor 6.198,
    // recovery ceiling 7.052 (below rest: Table 4 implies incomplete recovery, f_N <= 0.93).
    let f = one_muscle();
    let p = f.giat_params(0);
    assert!((p.ph_rest() - ph_fatigue(0.0)).abs() < 1e-15);
    assert!((p.ph_rest() - 7.1211).abs() < 1e-3, "{}", p.ph_rest());
    assert!((f.capacity(0) - 1.0).abs() < 1e-15);
    assert!((f_n(C1 - C2) - 0.1018).abs() < 1e-3, "{}", f_n(C1 - C2));
    assert!((f_n(D1 + D2) - 0.9331).abs() < 1e-3, "{}", f_n(D1 + D2));
}

#[test]
fn below_threshold_stays_at_rest_and_recovery_never_lowers_ph() {
    let mut f = one_muscle();
    let mut cap = [0.0];
    // 0.5 is not above the threshold of 0.5.
    for _ in 0..100 {
        f.advance(0.1, &[0.5], &mut cap).unwrap();
    }
    assert_eq!(cap[0], 1.0);
    // Short fatigue to a pH above the recovery ceiling: recovery holds it (clamp).
    f.advance(2.0, &[0.9], &mut cap).unwrap();
    let ph = f.ph()[0];
    assert!(ph > D1 + D2);
    f.advance(100.0, &[0.0], &mut cap).unwrap();
    assert_eq!(f.ph()[0], ph);
    // Fatigue again continues on the fatigue curve from that pH.
    f.advance(3.0, &[1.0], &mut cap).unwrap();
    assert!((f.ph()[0] - ph_fatigue(5.0)).abs() < 1e-12);
}

/// Writes target/fatigue/giat_fig18.csv: 150 s at activation 1 (fatigue), then 1000 s released
/// (recovery), the two panels of Komura et al. (1999) Figure 18. Plot: .venv/bin/myofmu-plot-fatigue.
#[test]
fn write_figure18_csv() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fatigue");
    std::fs::create_dir_all(&dir).unwrap();
    let mut out = std::fs::File::create(dir.join("giat_fig18.csv")).unwrap();
    writeln!(out, "time_s,phase,activation,ph,f_norm").unwrap();
    let mut f = one_muscle();
    let mut cap = [1.0];
    let dt = 0.5;
    writeln!(out, "0,fatigue,1,{},{}", f.ph()[0], cap[0]).unwrap();
    for k in 1..=2300 {
        let fatigue = k <= 300;
        let a = if fatigue { 1.0 } else { 0.0 };
        f.advance(dt, &[a], &mut cap).unwrap();
        let phase = if fatigue { "fatigue" } else { "recovery" };
        writeln!(
            out,
            "{},{phase},{a},{},{}",
            k as f64 * dt,
            f.ph()[0],
            cap[0]
        )
        .unwrap();
    }
}
