//! The machinery every LP family of a step shares ([`Lps`]): one simplex solve of a slot's
//! LP in the workspace, the step's accounting of it, the muscle columns, and the LPs with one
//! scalar column; and what the families read of the step ([`Task`]).

use super::{Capacity, CapacityStatus, CapacityWorkspace, Contacts, Slot, CAPACITY_LP_FAMILIES};
use crate::model::{Workspace, MAX_LEG};
use crate::solver::simplex::{Lp, SimplexSettings};
use crate::solver::{SolveInfo, Status};

/// What every LP family of a step reads: the free coordinates (the rows of every LP), the
/// torques the muscles must produce, mode 0's implied ranges (the boxes of the LPs' scalar
/// variables) and whether the mass matrix factored.
pub(super) struct Task {
    free: [usize; MAX_LEG],
    nf: usize,
    /// Inverse dynamics less the supports' share (nothing at a locked coordinate: its lock's).
    pub tau: [f64; MAX_LEG],
    /// Mode 0's torque and acceleration ranges per leg coordinate.
    pub tmax0: [f64; MAX_LEG],
    pub tmin0: [f64; MAX_LEG],
    pub qmax0: [f64; MAX_LEG],
    pub qmin0: [f64; MAX_LEG],
    pub mass_ok: bool,
}

impl Task {
    pub fn new(cap: &Capacity, ws: &Workspace, contacts: &Contacts) -> Task {
        // The rows of every LP: the coordinates free to move.
        let mut free = [0usize; MAX_LEG];
        let mut nf = 0;
        for k in (0..cap.n_leg).filter(|&k| !cap.is_locked(k)) {
            free[nf] = k;
            nf += 1;
        }
        // What the muscles must produce: inverse dynamics less the supports' share (nothing
        // at a locked coordinate: its lock's).
        let mut tau = [0.0; MAX_LEG];
        for &k in &free[..nf] {
            tau[k] = ws.tau[k] - contacts.support[k];
        }
        Task {
            free,
            nf,
            tau,
            tmax0: [0.0; MAX_LEG],
            tmin0: [0.0; MAX_LEG],
            qmax0: [0.0; MAX_LEG],
            qmin0: [0.0; MAX_LEG],
            mass_ok: false,
        }
    }

    /// The free leg coordinates, in order.
    pub fn free(&self) -> &[usize] {
        &self.free[..self.nf]
    }

    pub fn nf(&self) -> usize {
        self.nf
    }
}

/// One step's LPs: the workspace they are built and solved in, and the step's status.
pub(super) struct Lps<'a> {
    pub nl: usize,
    pub nm: usize,
    /// Moment arms, muscle-major (`ws.moment_arm`).
    pub r: &'a [f64],
    pub sset: SimplexSettings,
    pub cws: &'a mut CapacityWorkspace,
    pub st: CapacityStatus,
}

impl Lps<'_> {
    /// One simplex solve of slot's LP in `cws` (`same`: leading columns unchanged since the
    /// previous LP, the polygon's), without the step's accounting.
    pub fn solve(&mut self, slot: Slot, m: usize, n: usize, same: usize) -> SolveInfo {
        let cws = &mut *self.cws;
        let lp = Lp {
            m,
            n,
            a: &cws.a[..m * n],
            b: &cws.b[..m],
            c: &cws.c[..n],
            lower: &cws.lower[..n],
            upper: &cws.upper[..n],
        };
        cws.simplex
            .solve_same_prefix(&lp, &mut cws.bases[slot.index(self.nl)], &self.sset, same)
    }

    /// The step's accounting of a slot's solve (its outcome, the recorded forces).
    pub fn account(&mut self, slot: Slot, info: SolveInfo) -> Option<f64> {
        let (cws, st) = (&mut *self.cws, &mut self.st);
        let k = slot.index(self.nl);
        cws.lp_info[k] = info;
        st.iterations += info.iterations;
        st.warm_started += info.warm_started as u32;
        match info.status {
            Status::Solved => {
                if cws.record == Some(slot) {
                    cws.recorded.copy_from_slice(&cws.simplex.x[..self.nm]);
                    cws.recorded_ok = true;
                }
                st.lp_solved += 1;
                Some(info.objective)
            }
            Status::Infeasible => {
                st.lp_infeasible += 1;
                st.feasible = false;
                cws.out.failed[slot.family()] = true;
                None
            }
            _ => {
                st.lp_failed += 1;
                st.feasible = false;
                cws.out.failed[slot.family()] = true;
                None
            }
        }
    }

    pub fn run_same(&mut self, slot: Slot, m: usize, n: usize, same: usize) -> Option<f64> {
        let info = self.solve(slot, m, n, same);
        self.account(slot, info)
    }

    pub fn run(&mut self, slot: Slot, m: usize, n: usize) -> Option<f64> {
        self.run_same(slot, m, n, 0)
    }

    /// A slot's LP that cannot be posed this step: infeasible.
    pub fn skip(&mut self, slot: Slot) {
        self.cws.lp_info[slot.index(self.nl)] = SolveInfo {
            status: Status::Infeasible,
            ..Default::default()
        };
        self.st.lp_infeasible += 1;
        self.st.feasible = false;
        self.cws.out.failed[slot.family()] = true;
    }

    /// Muscle columns into rows `rows` of A (row-major selection, column-major storage) and
    /// the muscle boxes; `extra` more columns follow, filled by the caller.
    pub fn fill_muscles(&mut self, rows: &[usize], extra: usize) {
        let (nl, nm, r) = (self.nl, self.nm, self.r);
        let cws = &mut *self.cws;
        let m = rows.len();
        for i in 0..nm {
            for (kk, &k) in rows.iter().enumerate() {
                cws.a[i * m + kk] = r[i * nl + k];
            }
            cws.lower[i] = cws.f_min[i];
            cws.upper[i] = cws.f_max[i];
            cws.c[i] = 0.0;
        }
        for j in nm..nm + extra {
            cws.c[j] = 0.0;
        }
    }

    /// LP with one scalar column: R_rows f − s g_rows = b_rows, maximise s within `bx`.
    /// Not `requested` (a zero axis, ratio or direction): 0, left `Unsolved`, and the step
    /// stays feasible; requested with no box: infeasible.
    pub fn scalar_lp(
        &mut self,
        slot: Slot,
        requested: bool,
        rows: &[usize],
        g: &[f64; MAX_LEG],
        b: &[f64; MAX_LEG],
        bx: Option<(f64, f64)>,
    ) -> f64 {
        if !requested {
            return 0.0;
        }
        let Some((lo, hi)) = bx else {
            self.skip(slot);
            return 0.0;
        };
        let nm = self.nm;
        let m = rows.len();
        self.fill_muscles(rows, 1);
        let cws = &mut *self.cws;
        for (kk, &k) in rows.iter().enumerate() {
            cws.a[nm * m + kk] = -g[k];
            cws.b[kk] = b[k];
        }
        cws.lower[nm] = lo;
        cws.upper[nm] = hi;
        cws.c[nm] = 1.0;
        self.run(slot, m, nm + 1).unwrap_or(0.0)
    }

    /// Clears the step's per-slot information and failures (mode 0's closed forms leave their
    /// slots `Unsolved`).
    pub fn clear(&mut self) {
        self.cws
            .lp_info
            .iter_mut()
            .for_each(|i| *i = SolveInfo::default());
        self.cws.out.failed = [false; CAPACITY_LP_FAMILIES.len()];
    }
}

/// Box of an LP's scalar variable from a range the constraints already imply (so it never
/// cuts the optimum), widened so rounding cannot make it bind.
pub(super) fn widen(lo: f64, hi: f64) -> (f64, f64) {
    let w = 1e-3 * (hi - lo).abs().max(lo.abs()).max(hi.abs()) + 1e-6;
    (lo - w, hi + w)
}

/// Scalar `s` times direction `g` must equal the muscles' generalized forces; its box is
/// where every s g_k lies within the mode-0 range of k.
pub(super) fn scalar_box(g: &[f64], lo0: &[f64], hi0: &[f64]) -> Option<(f64, f64)> {
    let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if gmax.is_nan() || gmax <= 0.0 {
        return None;
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..g.len() {
        if g[k].abs() > 1e-9 * gmax {
            let (a, b) = (lo0[k] / g[k], hi0[k] / g[k]);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
    }
    (lo <= hi).then(|| widen(lo, hi))
}

/// The norm of `v` over the coordinates `free`.
pub(super) fn free_norm(v: &[f64], free: &[usize]) -> f64 {
    free.iter().map(|&k| v[k] * v[k]).sum::<f64>().sqrt()
}
