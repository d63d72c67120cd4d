//! The fatigue group of each muscle (`strength_scale.<group>`, the three-compartment
//! defaults): by its gait2392 name, or, for a muscle gait2392 does not name, from its moment
//! arms at the model's default pose ([`group_by_moment_arms`]), which the importer then
//! writes into the model data as `fatigue_group`.

use myofmu_facts::groups::{group_by_moment_arms, group_of, MuscleGroup, GROUP_COORDINATES};

use super::{ExternalLoad, Model, Workspace};

impl Model {
    /// Every muscle's group: its data's `fatigue_group`, else its gait2392 name. An error
    /// names the first muscle of neither.
    pub fn fatigue_groups(&self) -> Result<Vec<MuscleGroup>, String> {
        self.muscles
            .iter()
            .map(|m| match &m.fatigue_group {
                Some(g) => MuscleGroup::from_name(g).ok_or_else(|| {
                    format!(
                        "muscle {}: no fatigue group {g:?} (the groups: {})",
                        m.name,
                        MuscleGroup::names()
                    )
                }),
                None => group_of(&m.name).ok_or_else(|| {
                    format!(
                        "muscle {}: no fatigue group (gait2392 has no muscle of that name, and \
                         the model data give no fatigue_group; `myofmu import` writes one)",
                        m.name
                    )
                }),
            })
            .collect()
    }

    /// Moment arms (m) of every muscle about [`GROUP_COORDINATES`] (with the side suffix) at
    /// the default pose; `None` when the model lacks one of those coordinates.
    pub fn group_moment_arms(&self) -> Option<Vec<[f64; 5]>> {
        let nl = self.n_leg();
        let first_leg = self.coordinates.len() - nl;
        let mut cols = [0usize; 5];
        for (k, c) in GROUP_COORDINATES.iter().enumerate() {
            cols[k] = self.coordinate_index(&format!("{c}_{}", self.side))? - first_leg;
        }
        let q: Vec<f64> = self.coordinates.iter().map(|c| c.default_value).collect();
        let zero = vec![0.0; q.len()];
        let mut ws = Workspace::new(self);
        self.evaluate(&mut ws, &q, &zero, &zero, &ExternalLoad::default());
        Some(
            (0..self.muscles.len())
                .map(|i| cols.map(|c| ws.moment_arm(i, c)))
                .collect(),
        )
    }

    /// Writes `fatigue_group` for each muscle gait2392 does not name, from its moment arms
    /// (the importer's step). Muscles gait2392 names keep none: their name says it.
    pub fn assign_fatigue_groups(&mut self) -> Result<(), String> {
        if self.muscles.iter().all(|m| group_of(&m.name).is_some()) {
            return Ok(());
        }
        let arms =
            self.group_moment_arms().ok_or_else(|| {
                format!(
                "muscles gait2392 does not name (such as {}) get their fatigue group from their \
                 moment arms about {}, and the model lacks one of those coordinates",
                self.muscles
                    .iter()
                    .find(|m| group_of(&m.name).is_none())
                    .map_or("", |m| m.name.as_str()),
                GROUP_COORDINATES.map(|c| format!("{c}_{}", self.side)).join(", ")
            )
            })?;
        for (m, a) in self.muscles.iter_mut().zip(&arms) {
            if group_of(&m.name).is_some() {
                continue;
            }
            let g = group_by_moment_arms(a).ok_or_else(|| {
                let why = if a.iter().all(|v| v.is_finite()) {
                    "are all below 0.1 mm"
                } else {
                    "are not all finite"
                };
                format!(
                    "muscle {}: no fatigue group: its moment arms at the default pose {why} \
                     ({a:?} m); write its fatigue_group into the model data",
                    m.name
                )
            })?;
            m.fatigue_group = Some(g.name().into());
        }
        Ok(())
    }
}
