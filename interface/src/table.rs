//! Every variable of the FMU, declared once: [`for_each_variable!`](crate::for_each_variable).
//!
//! The table is a callback macro: `for_each_variable!(m)` calls `m!` with every row, so that
//! two crates expand the same rows in two ways. This crate expands them into [`Role`] (one
//! variant a row) and the [`Variable`] metadata (the rows' method chains, see
//! [`Variable`]'s builder methods), ignoring where values live; the library's bridge
//! (`myofmu::fmu`) expands them into the value dispatch (get and set by value reference), the
//! finiteness check of the outputs and the size check of a decoded FMU state, ignoring the
//! metadata. build.rs compiles only this crate, which is why the places are tokens here and
//! are resolved there, against the bridge's `State` (`st`: its `inputs`, `params` and
//! `outputs`, the pipeline's types of `myofmu::leg`, and the bridge's own fields).
//!
//! The shape, which both expansions parse:
//!
//! ```text
//! ctx(st, spec);                        // the names the rows use for the state and the Spec
//! for (i, c) in (iterator) {            // a block: one loop (or none: `{ ... }`) over rows
//!     /// doc of the Role variant
//!     kind Variant(i) [for (k, a) in (iterator)] = st.path.to[index].field => { builder }
//! }
//! ```
//!
//! `kind` is one of `real_in`, `real_par`, `real_out`, `int_par`, `bool_out`, `str_par`,
//! `str_out` (causality, variability and type, [`Kind`]); the variant's fields are the loop
//! indices; the builder is a chain of [`Variable`]'s methods (`name(..).unit(..)...`) in which
//! the loop variables and `spec` are in scope. Value references are the rows' positions, in
//! loop order: append, so that earlier value references stay.
//!
//! To add a variable:
//! 1. the quantity in the pipeline's types (`myofmu::leg`: `Inputs`, `Params` or `Outputs`),
//!    and where the pipeline reads or writes it;
//! 2. its row at the end of the table below (name, unit, range, description, dependencies,
//!    the place of its value). The XML, the dispatch, the finiteness and size checks, the
//!    docs and the GUID follow;
//! 3. if it carries state across steps, the `Memory` it lives in (the FMU state follows, with
//!    a bump of `STATE_VERSION` in `myofmu/src/fmu/app.rs`); a new field of `Inputs`,
//!    `Params` or `Outputs` changes the state's encoding too;
//! 4. a test that sets or reads it through the FMU, and `docs/variables.md` regenerated
//!    (`cargo run --release --bin myofmu -- describe`; a test fails while it is stale).

/// The variable table: calls `$m!` with every row (see the [module](crate::table)'s docs).
#[macro_export]
macro_rules! for_each_variable {
    ($m:ident) => {
        $m! {
        ctx(st, spec);
        for (i, c) in (spec.coordinates.iter().enumerate()) {
            /// Coordinate `i` (model order, pelvis first).
            real_in Q(i) = st.inputs.q[i] => {
                coordinate(c, i)
                    .class(if i < PELVIS_DOF { dep::PELVIS } else { dep::LEG_Q })
            }
        }
        for (i, c) in (spec.coordinates.iter().enumerate()) {
            real_in Qd(i) = st.inputs.qd[i] => {
                derivative(c, "qd", "Speed", ["rad/s", "m/s"], [bounds::ANGULAR_SPEED, bounds::LINEAR_SPEED])
                    .class(if i < PELVIS_DOF { dep::PELVIS } else { dep::LEG_QD })
            }
        }
        for (i, c) in (spec.coordinates.iter().enumerate()) {
            real_in Qdd(i) = st.inputs.qdd[i] => {
                derivative(c, "qdd", "Acceleration", ["rad/s2", "m/s2"], [bounds::ANGULAR_ACCELERATION, bounds::LINEAR_ACCELERATION])
                    .class(dep::QDD)
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            /// Components 0..3 of the foot load.
            real_in FootForce(k) = st.inputs.load.force[k] => {
                name(format!("foot.force.{a}")).unit("N").bound(bounds::FORCE).class(dep::FOOT)
                    .text(format!("External force on the foot (calcn), ground frame, {a} component (N)"))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in FootPoint(k) = st.inputs.load.point[k] => {
                name(format!("foot.point.{a}")).unit("m").bound(bounds::POINT).class(dep::FOOT)
                    .text(format!("Point of application of foot.force, ground frame, {a} component (m)"))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in FootTorque(k) = st.inputs.load.torque[k] => {
                name(format!("foot.torque.{a}")).unit("N.m").bound(bounds::TORQUE).class(dep::FOOT)
                    .text(format!("External free torque on the foot (calcn), ground frame, {a} component (N.m)"))
            }
        }
        {
            /// 0: use the qd, qdd inputs; 1: estimate them from q.
            int_par Derivatives = st.params.derivatives => {
                name("derivatives").range(0.0, 1.0).start(0.0).text(DERIVATIVES_DESCRIPTION)
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            /// Leg coordinate `l` (0 = the first after the pelvis).
            real_out Tau(l) = st.outputs.tau[l] => {
                name(format!("tau.{}", c.name)).unit("N.m").bound(bounds::TORQUE).deps(dep::ALL)
                    .text(format!("Inverse-dynamics joint moment at {} (N.m): what the muscles must provide (at a coordinate the model locks, what its lock and the muscles carry together)", c.name))
            }
        }
        for (m, name) in (spec.muscles.iter().enumerate()) {
            real_out Length(m) = st.outputs.length[m] => {
                name(format!("muscle.{name}.length")).unit("m").bound(bounds::MUSCLE_LENGTH).min(0.0)
                    // A path moves rigidly with the pelvis: its length ignores the pelvis
                    // coordinates (under motion_input = 0; under 1 the pelvis moves the
                    // solved posture).
                    .deps(dep::POSTURE)
                    .text(format!("Muscle-tendon length of {name} (m)"))
            }
            real_out Speed(m) = st.outputs.speed[m] => {
                name(format!("muscle.{name}.speed")).unit("m/s").bound(bounds::MUSCLE_SPEED)
                    // With derivatives = 1 the speed comes from q alone, still within these.
                    .deps(dep::POSTURE.with(dep::LEG_QD))
                    .text(format!("Lengthening speed of {name}'s muscle-tendon unit (m/s)"))
            }
            real_out MomentArm { muscle: m, leg: l } for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate())
                = st.outputs.moment_arm[m * st.outputs.tau.len() + l] => {
                name(format!("muscle.{name}.moment_arm.{}", c.name)).unit("m").bound(bounds::MOMENT_ARM)
                    .deps(dep::POSTURE)
                    .text(format!("Moment arm of {name} about {} (m): -d(length)/dq", c.name))
            }
        }
        {
            /// Static-optimisation parameters.
            int_par Criterion = st.params.so.criterion => {
                name("criterion").range(1.0, 6.0).start(5.0).text(CRITERION_DESCRIPTION)
            }
            int_par Tendon = st.params.so.tendon => {
                name("tendon").range(0.0, 1.0).start(0.0).text(TENDON_DESCRIPTION)
            }
            real_par ActivationExponent = st.params.so.activation_exponent => {
                name("activation_exponent").unit("1").range(1.01, 10.0).start(2.0)
                    .text("Exponent p of criteria 5 and 6 (sum of activation^p); 2 is OpenSim's StaticOptimization default")
            }
            real_par SpecificTension = st.params.so.specific_tension => {
                name("specific_tension").unit("Pa").range(1e3, 1e7).start(25e4)
                    .text("Specific tension for criterion 3, A = max_isometric_force / specific_tension (Pa); 25 N/cm^2 as in Komura et al. 1999")
            }
            real_par ReserveTorque = st.params.so.reserve_torque => {
                name("reserve_torque").unit("N.m").range(1e-6, 1e6).start(1.0)
                    .text("Optimal torque of the reserve actuator at each leg coordinate (N.m): reserves cost like the most expensive muscle at full activation when they give this torque")
            }
            real_par ReserveTolerance = st.params.so.reserve_tolerance => {
                name("reserve_tolerance").unit("N.m").range(0.0, 1e6).start(1.0)
                    .text("feasible is true while every reserve carries less than this (N.m)")
            }
        }
        for (m, name) in (spec.muscles.iter().enumerate()) {
            /// Per-muscle strength scale (multiplies its maximum isometric force).
            real_par Strength(m) = st.params.strength[m] => {
                name(format!("muscle.{name}.strength_scale")).unit("1").range(0.0, 10.0).start(1.0)
                    .text(format!("Strength scale of {name} (training, weakness): multiplies its maximum isometric force, so its force bounds and fmax"))
            }
        }
        for (m, name) in (spec.muscles.iter().enumerate()) {
            /// Static-optimisation outputs.
            real_out Force(m) = st.outputs.force[m] => {
                name(format!("muscle.{name}.force")).unit("N").bound(bounds::FORCE).deps(dep::ALL)
                    .text(format!("Tendon force of {name} (N): from static optimisation, or of the simulated state under dynamics = 1"))
            }
            real_out Activation(m) = st.outputs.activation[m] => {
                name(format!("muscle.{name}.activation")).unit("1").range(0.0, 1.0).deps(dep::ALL)
                    .text(format!("Activation of {name} (0..1): from static optimisation, or the simulated state under dynamics = 1"))
            }
            real_out FiberLength(m) = st.outputs.fiber_length[m] => {
                name(format!("muscle.{name}.fiber_length")).unit("m").bound(bounds::MUSCLE_LENGTH).min(0.0).deps(dep::ALL)
                    .text(format!("Fiber length of {name} (m): rigid tendon at slack length (tendon 0) or in equilibrium with the solved force (tendon 1); under dynamics = 1 with tendon 1 the simulated state"))
            }
            real_out Fmax(m) = st.outputs.fmax[m] => {
                name(format!("muscle.{name}.fmax")).unit("N").bound(bounds::FORCE).min(0.0).deps(dep::ALL)
                    .text(format!("Largest tendon force {name} can give now (N): activation 1 at its current length and velocity, times strength"))
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_out Reserve(l) = st.outputs.reserve[l] => {
                name(format!("reserve.{}", c.name)).unit("N.m").bound(bounds::TORQUE).deps(dep::ALL)
                    .text(format!("Reserve actuator torque at {} (N.m, 0 at a coordinate the model locks): what the muscles could not provide; under dynamics = 1 the coordinate-limit force (limit_force.*)", c.name))
            }
        }
        {
            bool_out Feasible = st.outputs.feasible => {
                name("feasible").deps(dep::ALL)
                    .text("True while every reserve stays below reserve_tolerance: the muscles alone can produce the motion")
            }
        }
        for (j, jn) in (spec.joints.iter().enumerate()) {
            /// Reaction of leg joint `joint` (0 = the first joint after the pelvis) on its child.
            real_out ReactionForce { joint: j, k: k } for (k, a) in (AXIS.iter().enumerate())
                = st.outputs.reaction_force[3 * j + k] => {
                name(format!("reaction.{jn}.force.{a}")).unit("N").bound(bounds::FORCE).deps(dep::ALL)
                    .text(format!("Force of joint {jn} on its child body, ground frame, {a} component (N), as OpenSim's JointReaction"))
            }
            real_out ReactionMoment { joint: j, k: k } for (k, a) in (AXIS.iter().enumerate())
                = st.outputs.reaction_moment[3 * j + k] => {
                name(format!("reaction.{jn}.moment.{a}")).unit("N.m").bound(bounds::TORQUE).deps(dep::ALL)
                    .text(format!("Moment of joint {jn} on its child body about the joint centre, ground frame, {a} component (N.m)"))
            }
        }
        {
            /// Capacity (Komura et al. 1999 sections 5-8): parameters, task inputs, outputs.
            int_par CapacityMode = st.params.capacity.mode => {
                name("capacity_mode").range(0.0, 1.0).start(0.0).text(CAPACITY_MODE_DESCRIPTION)
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_par TaskFootPoint(k) = st.params.foot_point[k] => {
                name(format!("task.foot_point.{a}")).unit("m").range(-1.0, 1.0).start(default_foot_point(&spec.side)[k])
                    .text(format!("Point of the foot force and acceleration (foot.max_force, foot.max_acceleration), calcn frame, {a} (m); default under the ball of the foot: gait2392's mtp joint centre lowered 2.3 cm"))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in TaskHipAxis(k) = st.inputs.capacity.hip_axis[k] => {
                name(format!("task.hip_axis.{a}")).unit("1").bound(1e3).start(if k == 2 { 1.0 } else { 0.0 }).class(dep::TASK)
                    .text(format!("Axis of hip_axis.max_torque, pelvis frame (x forward, y up, z to the right), {a} component; normalised inside. Default z: flexion of a right hip; all zero: not computed (0)"))
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_in TaskTorqueRatio(l) = st.inputs.capacity.torque_ratio[l] => {
                name(format!("task.torque_ratio.{}", c.name)).unit("1").bound(1e3).start(0.0).class(dep::TASK)
                    .text(format!("Component of the joint-torque ratio of torque_ratio.max at {} (Komura eq. 24-27); the vector is normalised inside; all zero (default): torque_ratio.max is not computed (0)", c.name))
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_in TaskQddRatio(l) = st.inputs.capacity.acceleration_ratio[l] => {
                name(format!("task.qdd_ratio.{}", c.name)).unit("1").bound(1e3).start(0.0).class(dep::TASK)
                    .text(format!("Component of the acceleration ratio of qdd_ratio.max at {} (Komura eq. 30-31); normalised inside; all zero (default): qdd_ratio.max is not computed (0)", c.name))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in TaskFootDirection(k) = st.inputs.capacity.foot_direction[k] => {
                name(format!("task.foot_direction.{a}")).unit("1").bound(1e3).start(if k == 1 { -1.0 } else { 0.0 }).class(dep::TASK)
                    .text(format!("Direction of the force the foot exerts on its surroundings (and of the foot acceleration), ground frame, {a} component; normalised inside. Default -y: pushing down; all zero: the foot outputs are not computed (0)"))
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            // The task inputs enter only the LPs that use them; the per-coordinate torques
            // and accelerations do not depend on them.
            real_out TauMax(l) = st.outputs.tau_max[l] => {
                name(format!("tau_max.{}", c.name)).unit("N.m").bound(bounds::TORQUE).deps(dep::ALL)
                    .text(format!("Largest generalized force the muscles can exert at {} in its positive sense (N.m), capacity_mode rule for the others; 0 for a coordinate the model locks (no degree of freedom: its lock carries any moment). {CAPACITY_BOUNDS_NOTE}", c.name))
            }
            real_out TauMin(l) = st.outputs.tau_min[l] => {
                name(format!("tau_min.{}", c.name)).unit("N.m").bound(bounds::TORQUE).deps(dep::ALL)
                    .text(format!("Largest generalized force at {} in its negative sense, as a signed value (N.m, normally <= 0; passive force can make it positive)", c.name))
            }
        }
        {
            real_out HipAxisMaxTorque = st.outputs.hip_axis_max_torque => {
                name("hip_axis.max_torque").unit("N.m").bound(bounds::TORQUE).deps(dep::ALL.with(dep::TASK))
                    .text("Largest hip moment exactly along task.hip_axis (N.m), the other leg coordinates free (capacity_mode 0) or at their inverse-dynamics torques (1)")
            }
            real_out TorqueRatioMax = st.outputs.torque_ratio_max => {
                name("torque_ratio.max").unit("N.m").bound(bounds::TORQUE).deps(dep::ALL.with(dep::TASK))
                    .text("Largest N with leg generalized forces N n, n = task.torque_ratio normalised (N.m), Komura eq. 24-27")
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_out QddMax(l) = st.outputs.qdd_max[l] => {
                name(format!("qdd_max.{}", c.name)).unit("rad/s2").bound(bounds::ANGULAR_ACCELERATION).deps(dep::ALL)
                    .text(format!("Largest angular acceleration of {} in its positive sense (rad/s2) at this step's posture, speeds, gravity and foot.* load (Komura eq. 28-29); 0 for a coordinate the model locks", c.name))
            }
            real_out QddMin(l) = st.outputs.qdd_min[l] => {
                name(format!("qdd_min.{}", c.name)).unit("rad/s2").bound(bounds::ANGULAR_ACCELERATION).deps(dep::ALL)
                    .text(format!("Largest angular acceleration of {} in its negative sense, signed (rad/s2)", c.name))
            }
        }
        {
            real_out QddRatioMax = st.outputs.qdd_ratio_max => {
                name("qdd_ratio.max").unit("rad/s2").bound(bounds::ANGULAR_ACCELERATION).deps(dep::ALL.with(dep::TASK))
                    .text("Largest T with leg accelerations T n, n = task.qdd_ratio normalised (rad/s2), Komura eq. 30-31")
            }
            real_out FootMaxForce = st.outputs.foot_max_force => {
                name("foot.max_force").unit("N").bound(bounds::FORCE).deps(dep::ALL.with(dep::TASK))
                    .text("Largest force F the foot can exert on its surroundings along task.foot_direction at task.foot_point while the muscles also carry the leg's own inverse dynamics (gravity and this step's accelerations, the foot.* load left out): R f = tau_own + J^T (F d) (N). Capped at 1e4 N near a straight knee (foot.singular)")
            }
            real_out FootMaxAcceleration = st.outputs.foot_max_acceleration => {
                name("foot.max_acceleration").unit("m/s2").bound(bounds::LINEAR_ACCELERATION).deps(dep::ALL.with(dep::TASK))
                    .text("Largest acceleration of task.foot_point along task.foot_direction, foot unloaded (m/s2), Komura eq. 32-36; capped at 1e4 m/s2 (foot.singular)")
            }
            bool_out FootSingular = st.outputs.foot_singular => {
                name("foot.singular").deps(dep::ALL.with(dep::TASK))
                    .text("True when foot.max_force or foot.max_acceleration reached its cap: a singular posture (straight knee) where the LP is unbounded")
            }
            bool_out CapacityFeasible = st.outputs.capacity_feasible => {
                name("capacity.feasible").deps(dep::ALL.with(dep::TASK))
                    .text("False when a capacity LP was infeasible or failed this step (its output is then 0); capacity.failed.* say which")
            }
            /// Fatigue (section 9): parameters, the exertion input, outputs.
            int_par FatigueModel = st.params.fatigue_model => {
                name("fatigue_model").range(0.0, 2.0).start(0.0).text(FATIGUE_MODEL_DESCRIPTION)
            }
            real_par FatigueThreshold = st.params.fatigue_threshold => {
                name("fatigue_threshold").unit("1").range(0.0, 1.0).start(0.5)
                    .text("Giat model: a muscle whose drive (activation) exceeds this is in the fatigue phase, else recovering (0.5 as in Komura et al. 1999)")
            }
            int_par Exertion = st.params.exertion => {
                name("exertion").range(0.0, 2.0).start(0.0).text(EXERTION_DESCRIPTION)
            }
        }
        for (g, name) in (muscle_groups().enumerate()) {
            real_par GroupStrength(g) = st.params.group_strength[g] => {
                name(format!("strength_scale.{name}")).unit("1").range(0.0, 10.0).start(1.0)
                    .text(format!("Strength scale of the {} (training above 1, weakness below): multiplies the maximum isometric force of each of its muscles, with muscle.*.strength_scale", name.replace('_', " ")))
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_in TaskExertion(l) = st.inputs.exertion[l] => {
                name(format!("task.exertion.{}", c.name)).unit("1").bound(1.0).start(0.0)
                    .text(format!("Effort at {} for exertion = 1: -1..1, sign the sense (tau_max or tau_min), magnitude the fraction of maximal effort", c.name))
            }
        }
        for (m, name) in (spec.muscles.iter().enumerate()) {
            // Fatigue is a state: it changes across fmi2DoStep, not with this step's inputs.
            real_out Fatigue(m) = st.outputs.fatigue[m] => {
                name(format!("muscle.{name}.fatigue")).unit("1").range(0.0, 1.0).discrete().deps(dep::NONE)
                    .text(format!("Remaining capacity of {name} (0..1): f_N(pH) (fatigue_model 1), 1 - MF (2), 1 (0); multiplies its active force"))
            }
        }
        for (m, name) in (spec.muscles.iter().enumerate()) {
            real_out Ph(m) = st.outputs.ph[m] => {
                name(format!("muscle.{name}.ph")).unit("1").range(0.0, 14.0).discrete().deps(dep::NONE)
                    .text(format!("Intracellular pH of {name} (Giat model; the resting value under the other models)"))
            }
        }
        // Three-compartment rates per muscle, defaults from its group's joint (sources in
        // facts/src/groups.rs); a muscle of no group gets none (the FMU refuses it).
        for (m, (name, g)) in (grouped_muscles(spec)) {
            /// Per-muscle three-compartment rates: F, R (1/s) and the rest multiplier r.
            real_par FatigueRate(m) = st.params.three_compartment[m].fatigue_rate => {
                name(format!("muscle.{name}.fatigue_rate")).unit("1/s").range(0.0, 1.0).start(g.three_compartment_defaults().fatigue_rate)
                    .text(format!("Three-compartment fatigue rate F of {name} (1/s); default the {} value of Frey-Law, Looft and Heitsman 2012 ({} group)", joint_name(g), g.name()))
            }
            real_par RecoveryRate(m) = st.params.three_compartment[m].recovery_rate => {
                name(format!("muscle.{name}.recovery_rate")).unit("1/s").range(0.0, 1.0).start(g.three_compartment_defaults().recovery_rate)
                    .text(format!("Three-compartment recovery rate R of {name} (1/s); default the {} value of Frey-Law, Looft and Heitsman 2012", joint_name(g)))
            }
            real_par RestMultiplier(m) = st.params.three_compartment[m].rest_multiplier => {
                name(format!("muscle.{name}.rest_multiplier")).unit("1").range(0.0, 100.0).start(g.three_compartment_defaults().rest_multiplier)
                    .text(format!("Three-compartment rest multiplier r of {name}: recovery is r R while resting; default 15 (Looft, Herkert and Frey-Law 2018)"))
            }
        }
        {
            /// How the FMU reports (section 10): the status of a result that is not all it
            /// should be.
            int_par WarningStatus = st.warnings_as_ok => {
                name("warning_status").range(0.0, 1.0).start(0.0).text(WARNING_STATUS_DESCRIPTION)
            }
            /// Task-space motion (the pedal in the loop): where the posture comes from, the
            /// foot's target (components 0..3), and the posture used.
            int_par MotionInput = st.params.motion_input => {
                name("motion_input").range(0.0, 1.0).start(0.0).text(MOTION_INPUT_DESCRIPTION)
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in ContactPosition(k) = st.inputs.contact.position[k] => {
                name(format!("contact.position.{a}")).unit("m").bound(bounds::POINT).start(0.0).class(dep::CONTACT)
                    .text(format!("motion_input = 1: target of the foot point task.foot_point (on calcn_{}) in ground, {a} component (m)", spec.side))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in ContactVelocity(k) = st.inputs.contact.velocity[k] => {
                name(format!("contact.velocity.{a}")).unit("m/s").bound(bounds::LINEAR_SPEED).start(0.0).class(dep::CONTACT)
                    .text(format!("motion_input = 1: velocity of the contact target, ground frame, {a} component (m/s)"))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in ContactAcceleration(k) = st.inputs.contact.acceleration[k] => {
                name(format!("contact.acceleration.{a}")).unit("m/s2").bound(bounds::LINEAR_ACCELERATION).start(0.0).class(dep::CONTACT)
                    .text(format!("motion_input = 1: acceleration of the contact target, ground frame, {a} component (m/s2)"))
            }
        }
        {
            real_in ContactPitch = st.inputs.contact.pitch => {
                name("contact.pitch").unit("rad").bound(bounds::PELVIS_ANGLE).start(0.0).class(dep::CONTACT)
                    .text(format!("motion_input = 1: foot pitch, the angle of the calcn_{} x axis above the horizontal in the vertical plane through the pelvis x axis (rad; toes up positive)", spec.side))
            }
            real_in ContactPitchRate = st.inputs.contact.pitch_rate => {
                name("contact.pitch_rate").unit("rad/s").bound(bounds::ANGULAR_SPEED).start(0.0).class(dep::CONTACT)
                    .text("motion_input = 1: rate of contact.pitch (rad/s)")
            }
            real_in ContactPitchAcceleration = st.inputs.contact.pitch_acceleration => {
                name("contact.pitch_acceleration").unit("rad/s2").bound(bounds::ANGULAR_ACCELERATION).start(0.0).class(dep::CONTACT)
                    .text("motion_input = 1: acceleration of contact.pitch (rad/s2)")
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_out LegQ(l) = st.outputs.leg_q[l] => {
                name(format!("leg.q.{}", c.name)).unit("rad").bound(bounds::LEG_ANGLE).deps(dep::POSTURE)
                    .text(format!("Coordinate {} the step used (rad): the q input, or solved under motion_input = 1, or the simulated state under dynamics = 1; a coordinate the model locks is held at its default value", c.name))
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_out LegQd(l) = st.outputs.leg_qd[l] => {
                name(format!("leg.qd.{}", c.name)).unit("rad/s").bound(bounds::ANGULAR_SPEED).deps(dep::POSTURE.with(dep::LEG_QD))
                    .text(format!("Speed of {} the step used (rad/s): input, solved, estimated (derivatives = 1) or simulated (dynamics = 1); 0 for a coordinate the model locks", c.name))
            }
        }
        for (l, c) in (spec.coordinates[PELVIS_DOF..].iter().enumerate()) {
            real_out LegQdd(l) = st.outputs.leg_qdd[l] => {
                name(format!("leg.qdd.{}", c.name)).unit("rad/s2").bound(bounds::ANGULAR_ACCELERATION).deps(dep::ALL)
                    .text(format!("Acceleration of {} the step used (rad/s2): input, solved or estimated (derivatives = 1), or under dynamics = 1 the forward dynamics' at the simulated state under the inputs; 0 for a coordinate the model locks", c.name))
            }
        }
        {
            real_out ContactPositionError = st.outputs.contact_position_error => {
                name("contact.position_error").unit("m").bound(bounds::POINT).min(0.0).deps(dep::POSTURE)
                    .text("motion_input = 1: distance of the foot point from contact.position at the posture used (m); 0 under motion_input = 0")
            }
            real_out ContactPitchError = st.outputs.contact_pitch_error => {
                name("contact.pitch_error").unit("rad").bound(bounds::PELVIS_ANGLE).min(0.0).deps(dep::POSTURE)
                    .text("motion_input = 1: |foot pitch - contact.pitch| at the posture used (rad)")
            }
            bool_out OutOfReach = st.outputs.out_of_reach => {
                name("contact.out_of_reach").deps(dep::POSTURE)
                    .text("motion_input = 1: the contact target cannot be reached with the knee flexed and every coordinate in its range; the posture is the closest one (point and pitch errors above 1e-10)")
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            /// The seat under the thigh: parameters (point on the femur, normal in ground,
            /// largest force) and outputs (push along the normal, force vector).
            real_par SeatPoint(k) = st.params.seat.point[k] => {
                name(format!("seat.point.{a}")).unit("m").range(-1.0, 1.0).start(SEAT_POINT_R[k])
                    .text(format!("Point of femur_{0} the seat pushes, femur_{0} frame, {a} component (m); default under the middle of the thigh", spec.side))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_par SeatNormal(k) = st.params.seat.normal[k] => {
                name(format!("seat.normal.{a}")).unit("1").range(-1.0, 1.0).start(if k == 1 { 1.0 } else { 0.0 })
                    .text(format!("Direction the seat pushes, ground frame, {a} component (normalised when used; default up)"))
            }
        }
        {
            real_par SeatMaxForce = st.params.seat.max_force => {
                name("seat.max_force").unit("N").range(0.0, 1e4).start(0.0).text(SEAT_DESCRIPTION)
            }
            real_out SeatForce = st.outputs.seat_force => {
                name("seat.normal_force").unit("N").bound(bounds::FORCE).min(0.0).deps(dep::ALL)
                    .text("Push of the seat on the thigh along seat.normal (N, >= 0)")
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_out SeatForceVector(k) = st.outputs.seat_force_vector[k] => {
                name(format!("seat.force.{a}")).unit("N").bound(bounds::FORCE).deps(dep::ALL)
                    .text(format!("Force of the seat on femur_{}, ground frame, {a} component (N)", spec.side))
            }
        }
        {
            /// The foot force chosen by the leg (pedal in the loop, part 2): the mode, the
            /// pad inputs, the force applied and its direction.
            int_par FootLoad = st.params.foot_load => {
                name("foot_load").range(0.0, 2.0).start(0.0).text(FOOT_LOAD_DESCRIPTION)
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_in PadNormal(k) = st.inputs.pad.normal[k] => {
                name(format!("pad.normal.{a}")).unit("1").bound(1e3).start(if k == 0 { 1.0 } else { 0.0 }).class(dep::FOOT)
                    .text(format!("foot_load = 1 or 2: direction the foot presses the pad (into the pad), ground frame, {a} component (normalised when used)"))
            }
        }
        {
            real_in PadNormalForce = st.inputs.pad.normal_force => {
                name("pad.normal_force").unit("N").bound(bounds::FORCE).start(0.0).class(dep::FOOT)
                    .text("foot_load = 1 or 2: the force the foot presses along pad.normal (N, >= 0; below 0 counts as 0)")
            }
            real_in PadFriction = st.inputs.pad.friction => {
                name("pad.friction").unit("1").bound(10.0).start(0.6).class(dep::FOOT)
                    .text("foot_load = 1 or 2: Coulomb friction coefficient between sole and pad (>= 0; 0: the force along the normal)")
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_out FootForceApplied(k) = st.outputs.foot_force[k] => {
                name(format!("foot.applied_force.{a}")).unit("N").bound(bounds::FORCE).deps(dep::ALL)
                    .text(format!("foot_load = 1 or 2: force of the foot on the pad, ground frame, {a} component (N): minus the load on the foot"))
            }
        }
        {
            real_out FootForceAngle = st.outputs.foot_force_angle => {
                name("foot.applied_force_angle").unit("rad").bound(bounds::LEG_ANGLE).deps(dep::ALL)
                    .text("foot_load = 1 or 2: angle from pad.normal to the applied force in the pelvis' sagittal plane (both projected onto it; rad, positive about the pelvis z axis)")
            }
            real_out FootForceLateral = st.outputs.foot_force_lateral => {
                name("foot.applied_force_lateral").unit("rad").bound(bounds::LEG_ANGLE).deps(dep::ALL)
                    .text("foot_load = 1 or 2: lateral deviation: the applied force's angle out of the sagittal plane less the normal's (rad, positive along the pelvis z axis)")
            }
            real_out PadMaxForce = st.outputs.pad_max_force => {
                name("pad.max_normal_force").unit("N").bound(bounds::FORCE).min(0.0).deps(dep::ALL)
                    .text("foot_load = 1 or 2: the largest normal force the leg can press on the pad at this posture, the tangential part free in the Coulomb cone |F_t| <= pad.friction N (N; an LP over the static optimisation's force bounds and the cone's generators by column generation, within 1e-6 of it, the leg's own dynamics carried)")
            }
            real_out PadDemand = st.outputs.pad_demand => {
                name("pad.demand").unit("1").range(0.0, 1e3).deps(dep::ALL)
                    .text("foot_load = 1 or 2: pad.normal_force as a fraction of pad.max_normal_force (above 1: the muscles cannot, reserves take the rest and feasible turns false; 1000 when the leg can press nothing)")
            }
            /// The sagittal force polygon: on or off, the largest foot force along direction k.
            int_par CapacityPolygon = st.params.capacity.polygon => {
                name("capacity_polygon").range(0.0, 1.0).start(0.0)
                    .text("1: compute foot.polygon.* every step, the force feasible polygon of the foot in the pelvis' sagittal plane (36 foot-force LPs; about 1 us each)")
            }
        }
        for (k, deg) in ((0..POLYGON_DIRECTIONS).map(|k| (k, k * 360 / POLYGON_DIRECTIONS))) {
            real_out Polygon(k) = st.outputs.polygon[k] => {
                name(format!("foot.polygon.deg{deg}")).unit("N").bound(bounds::FORCE).deps(dep::ALL)
                    .text(format!("capacity_polygon = 1: largest force (N) the foot point task.foot_point can exert on its surroundings along the direction {deg} deg from the pelvis' forward axis made horizontal, turning up about the pelvis z axis (0 forward, 90 up, 180 back, 270 down), in the pelvis' sagittal plane; the leg's own gravity and accelerations carried, as foot.max_force; 0 when off"))
            }
        }
        {
            /// The model file loaded at fmi2ExitInitializationMode (empty: the built-in
            /// model), and the hash of the model data running.
            str_par ModelFile = st.model_file => {
                name("model").text(MODEL_FILE_DESCRIPTION)
            }
            // Fixed at fmi2ExitInitializationMode by the `model` parameter.
            str_out ModelHash = st.model_hash => {
                name("model_hash").deps(dep::NONE)
                    .text("The model data this instance runs: FNV-1a (64 bit, 16 hex digits) of its file's text, the built-in model's or the one `model` names (set at fmi2ExitInitializationMode)")
            }
        }
        for (k, (family, outputs)) in (CAPACITY_LP_FAMILIES.iter().zip(CAPACITY_LP_OUTPUTS).enumerate()) {
            /// `capacity.failed.<family>`, family `CAPACITY_LP_FAMILIES[k]`: after the rest.
            bool_out CapacityFailed(k) = st.outputs.capacity_failed[k] => {
                name(format!("capacity.failed.{family}")).deps(dep::ALL.with(dep::TASK))
                    .text(format!("True when an LP of {outputs} was infeasible or failed this step (reported as 0, capacity.feasible false); false when solved or not asked for"))
            }
        }
        {
            /// The forward mode (Komura et al. 2000, paper 002): the leg moves under its muscles.
            int_par Dynamics = st.params.dynamics => {
                name("dynamics").range(0.0, 1.0).start(0.0).text(DYNAMICS_DESCRIPTION)
            }
            real_par ForwardTolerance = st.params.forward.tolerance => {
                name("forward_tolerance").unit("1").range(1e-12, 1e-3).start(FORWARD_TOLERANCE)
                    .text("Relative and absolute error tolerance of the forward simulation's integrator per step (Dormand-Prince 5(4), error-controlled, ending exactly at each communication point); 1e-9 as OpenSim's Manager accuracy")
            }
            real_par LimitStiffness = st.params.forward.limit.stiffness => {
                name("limit_force.stiffness").unit("N.m/rad").range(0.0, 1e6).start(0.0)
                    .text("Stiffness of a coordinate-limit force at every free leg coordinate beyond its model range, OpenSim's CoordinateLimitForce law (N.m/rad; OpenSim's files give N.m/deg: 20 N.m/deg is 1146 N.m/rad); 0 (default): none, as the model defines none")
            }
            real_par LimitDamping = st.params.forward.limit.damping => {
                name("limit_force.damping").unit("N.m.s/rad").range(0.0, 1e6).start(LIMIT_DAMPING)
                    .text("Damping of the coordinate-limit force within its transition beyond each limit (N.m.s/rad; default 0.1 N.m.s/deg)")
            }
            real_par LimitTransition = st.params.forward.limit.transition => {
                name("limit_force.transition").unit("rad").range(1e-6, 1.0).start(LIMIT_TRANSITION)
                    .text("Width beyond each range limit over which the limit force's stiffness rises smoothly to limit_force.stiffness (rad; default 2 degrees)")
            }
        }
        for (m, name) in (spec.muscles.iter().enumerate()) {
            /// Per muscle: its excitation in the forward mode.
            real_in Excitation(m) = st.inputs.excitation[m] => {
                name(format!("excitation.{name}")).unit("1").range(0.0, 1.0).start(0.01).class(dep::EXCITATION)
                    .text(format!("Excitation of {name} under dynamics = 1, held over the communication step (below the muscle's minimum activation, 0.01, it acts as that); ignored under dynamics = 0"))
            }
        }
        for (k, a) in (AXIS.iter().enumerate()) {
            real_out FootPosition(k) = st.outputs.foot_position[k] => {
                name(format!("foot.position.{a}")).unit("m").bound(bounds::POINT).deps(dep::POSTURE)
                    .text(format!("Position of the foot point (task.foot_point on calcn) in ground, {a} component (m): what a pedal or a floor model needs back"))
            }
            real_out FootVelocity(k) = st.outputs.foot_velocity[k] => {
                name(format!("foot.velocity.{a}")).unit("m/s").bound(bounds::LINEAR_SPEED).deps(dep::POSTURE.with(dep::LEG_QD))
                    .text(format!("Velocity of the foot point in ground, {a} component (m/s)"))
            }
        }
        }
    };
}

use crate::{
    bounds, default_foot_point, groups, muscle_groups, Causality, CoordSpec, Spec, Type,
    Variability, Variable, CAPACITY_BOUNDS_NOTE, CAPACITY_LP_FAMILIES, CAPACITY_LP_OUTPUTS,
    CAPACITY_MODE_DESCRIPTION, CRITERION_DESCRIPTION, DERIVATIVES_DESCRIPTION,
    DYNAMICS_DESCRIPTION, EXERTION_DESCRIPTION, FATIGUE_MODEL_DESCRIPTION, FOOT_LOAD_DESCRIPTION,
    FORWARD_TOLERANCE, LIMIT_DAMPING, LIMIT_TRANSITION, MODEL_FILE_DESCRIPTION,
    MOTION_INPUT_DESCRIPTION, PELVIS_DOF, POLYGON_DIRECTIONS, SEAT_DESCRIPTION, SEAT_POINT_R,
    TENDON_DESCRIPTION, WARNING_STATUS_DESCRIPTION,
};

/// Which inputs an output depends on (ModelStructure), as a set of input classes: each input
/// belongs to one class ([`Variable::class`]), each output lists the classes it depends on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Deps(u8);

impl Deps {
    pub const fn with(self, other: Deps) -> Deps {
        Deps(self.0 | other.0)
    }
    pub const fn without(self, other: Deps) -> Deps {
        Deps(self.0 & !other.0)
    }
    pub const fn meets(self, other: Deps) -> bool {
        self.0 & other.0 != 0
    }
}

/// The input classes and the usual sets of them.
pub mod dep {
    use super::Deps;
    pub const NONE: Deps = Deps(0);
    /// The leg coordinates, their speeds, all accelerations, the pelvis coordinates and speeds.
    pub const LEG_Q: Deps = Deps(1);
    pub const LEG_QD: Deps = Deps(2);
    pub const QDD: Deps = Deps(4);
    pub const PELVIS: Deps = Deps(8);
    /// The foot load and the pad.
    pub const FOOT: Deps = Deps(16);
    /// The capacity task inputs (`task.hip_axis`, ratios, foot direction).
    pub const TASK: Deps = Deps(32);
    /// The foot-contact target (`contact.*` inputs): everything the posture decides, since
    /// under motion_input = 1 the posture comes from them.
    pub const CONTACT: Deps = Deps(64);
    /// The excitations (forward mode): no output depends on them directly, they drive the
    /// activations' derivatives.
    pub const EXCITATION: Deps = Deps(128);
    /// Under motion_input = 1 the leg posture follows the pelvis and the contact target.
    pub const POSTURE: Deps = LEG_Q.with(PELVIS).with(CONTACT);
    pub const ALL: Deps = POSTURE.with(LEG_QD).with(QDD).with(FOOT);
}

/// What a row is to FMI: causality, variability and type (the table's first word).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    RealIn,
    RealPar,
    RealOut,
    IntPar,
    BoolOut,
    StrPar,
    StrOut,
}

#[doc(hidden)]
#[macro_export]
macro_rules! __kind {
    (real_in) => {
        $crate::table::Kind::RealIn
    };
    (real_par) => {
        $crate::table::Kind::RealPar
    };
    (real_out) => {
        $crate::table::Kind::RealOut
    };
    (int_par) => {
        $crate::table::Kind::IntPar
    };
    (bool_out) => {
        $crate::table::Kind::BoolOut
    };
    (str_par) => {
        $crate::table::Kind::StrPar
    };
    (str_out) => {
        $crate::table::Kind::StrOut
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __usize {
    ($i:ident) => {
        usize
    };
}

/// The interface's expansion of the table: [`Role`] and the rows' [`Variable`]s.
macro_rules! interface_rows {
    (
        ctx($st:ident, $spec:ident);
        $( $(for ($i:ident, $x:pat) in ($it:expr))? {
            $( $(#[$attr:meta])*
               $kind:ident $var:ident $(($($a:ident),*))? $({$($fname:ident : $fb:ident),*})?
               $(for ($ri:ident, $rx:pat) in ($rit:expr))?
               = $root:ident $(.$p:ident)* $([$idx:expr] $(.$q:ident)*)? => { $($meta:tt)* }
            )*
        } )*
    ) => {
        /// What a variable is to the bridge, so it dispatches on this rather than on names:
        /// one variant a row of the table. Coordinate indices are model coordinate indices;
        /// leg indices count from the first leg coordinate.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Role {
            $( $( $(#[$attr])* $var $(($($crate::__usize!($a)),*))? $({$($fname: usize),*})?, )* )*
        }

        fn rows($spec: &Spec, t: &mut Vec<Variable>) {
            $( $(for ($i, $x) in $it)? {
                $( $(for ($ri, $rx) in $rit)? {
                    let role = Role::$var $(($($a),*))? $({$($fname: $fb),*})?;
                    let v = Variable::of($crate::__kind!($kind), role).$($meta)*;
                    t.push(Variable { vr: t.len() as u32, ..v });
                } )*
            } )*
        }
    };
}

crate::for_each_variable!(interface_rows);

/// Builds the variable table. Value references are the table positions, so adding
/// variables at the end keeps the existing ones.
pub fn variables(spec: &Spec) -> Vec<Variable> {
    let mut t = Vec::with_capacity(4096);
    rows(spec, &mut t);
    t
}

const AXIS: [&str; 3] = ["x", "y", "z"];

/// The muscles that have a fatigue group, with it (the three-compartment parameters).
fn grouped_muscles(spec: &Spec) -> impl Iterator<Item = (usize, (&String, groups::MuscleGroup))> {
    spec.muscles
        .iter()
        .enumerate()
        .filter_map(|(m, name)| spec.muscle_groups[m].map(|g| (m, (name, g))))
}

fn joint_name(g: groups::MuscleGroup) -> String {
    format!("{:?}", g.joint()).to_lowercase()
}

/// The table rows' builder: [`Variable::of`] a kind and role, then what the row says.
impl Variable {
    pub fn of(kind: Kind, role: Role) -> Variable {
        use Causality::*;
        use Variability::*;
        let (causality, variability, ty) = match kind {
            Kind::RealIn => (Input, Continuous, Type::Real),
            Kind::RealPar => (Parameter, Fixed, Type::Real),
            Kind::RealOut => (Output, Continuous, Type::Real),
            Kind::IntPar => (Parameter, Fixed, Type::Integer),
            Kind::BoolOut => (Output, Discrete, Type::Boolean),
            Kind::StrPar => (Parameter, Fixed, Type::String),
            Kind::StrOut => (Output, Discrete, Type::String),
        };
        Variable {
            name: String::new(),
            vr: 0,
            role,
            causality,
            variability,
            ty,
            // A String parameter's start is the empty string.
            start: (causality != Output).then_some(0.0),
            min: 0.0,
            max: if ty == Type::Boolean { 1.0 } else { 0.0 },
            unit: None,
            description: String::new(),
            warn_range: None,
            // An output depends on every input unless its row says otherwise.
            deps: (causality == Output).then_some(crate::table::dep::ALL),
            class: crate::table::dep::NONE,
        }
    }
    fn name(self, name: impl Into<String>) -> Self {
        Variable {
            name: name.into(),
            ..self
        }
    }
    fn text(self, description: impl Into<String>) -> Self {
        Variable {
            description: description.into(),
            ..self
        }
    }
    fn unit(self, unit: &'static str) -> Self {
        Variable {
            unit: Some(unit),
            ..self
        }
    }
    fn bound(self, b: f64) -> Self {
        self.range(-b, b)
    }
    fn range(self, min: f64, max: f64) -> Self {
        Variable { min, max, ..self }
    }
    fn min(self, min: f64) -> Self {
        Variable { min, ..self }
    }
    fn start(self, x: f64) -> Self {
        Variable {
            start: Some(x),
            ..self
        }
    }
    fn discrete(self) -> Self {
        Variable {
            variability: Variability::Discrete,
            ..self
        }
    }
    fn deps(self, d: Deps) -> Self {
        Variable {
            deps: Some(d),
            ..self
        }
    }
    fn class(self, c: Deps) -> Self {
        Variable { class: c, ..self }
    }

    /// `q.<coordinate>`: unit and bound by kind, never narrower than the model's own range or
    /// default; outside the model's range only warns.
    fn coordinate(self, c: &CoordSpec, i: usize) -> Self {
        let pelvis = i < PELVIS_DOF;
        let (unit, bound) = match (c.rotational, pelvis) {
            (true, true) => ("rad", bounds::PELVIS_ANGLE),
            (true, false) => ("rad", bounds::LEG_ANGLE),
            (false, true) => ("m", bounds::PELVIS_TRANSLATION),
            (false, false) => ("m", bounds::LEG_TRANSLATION),
        };
        let bound = [c.range[0], c.range[1], c.default_value]
            .iter()
            .fold(bound, |b, x| b.max(x.abs()));
        Variable {
            warn_range: Some(c.range),
            ..self.name(format!("q.{}", c.name)).unit(unit).bound(bound).start(c.default_value).text(format!(
                "Coordinate {} ({unit}); model range [{}, {}]: a value outside is used as given, with one warning",
                c.name, c.range[0], c.range[1]
            ))
        }
    }

    /// `qd.*`, `qdd.*`: the unit and bound of a rotational or translational coordinate.
    fn derivative(
        self,
        c: &CoordSpec,
        prefix: &str,
        what: &str,
        units: [&'static str; 2],
        bounds: [f64; 2],
    ) -> Self {
        let k = usize::from(!c.rotational);
        let unit = units[k];
        self.name(format!("{prefix}.{}", c.name))
            .unit(unit)
            .bound(bounds[k])
            .start(0.0)
            .text(format!(
                "{what} of coordinate {} ({unit}); ignored when derivatives = 1",
                c.name
            ))
    }
}
