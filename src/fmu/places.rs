//! The bridge's expansion of the variable table (`interface::for_each_variable!`, one row a
//! variable): where each variable's value lives in a [`State`], for both directions of the
//! value dispatch ([`State::place`], [`State::place_mut`]), the finiteness check of the
//! outputs ([`State::outputs_finite`]) and the sizes a decoded state must have
//! ([`State::sizes`]). The rows' metadata (names, units, ranges...) is the interface's; here
//! only their kind and place are read.

use super::app::State;
use super::interface::Role;
use crate::choices::IntegerChoice;

/// A variable's value, read.
pub enum Place<'a> {
    Real(&'a f64),
    Integer(i32),
    Boolean(bool),
    Str(&'a str),
}

/// Where a variable's value is written.
pub enum PlaceMut<'a> {
    Real(&'a mut f64),
    Integer(&'a mut dyn IntegerChoice),
    // No Boolean is set yet: every one is an output.
    #[allow(dead_code)]
    Boolean(&'a mut bool),
    Str(&'a mut String),
}

macro_rules! place {
    (int_par, $e:expr) => {
        Place::Integer(IntegerChoice::get(&$e))
    };
    (bool_out, $e:expr) => {
        Place::Boolean($e)
    };
    (str_par, $e:expr) => {
        Place::Str(&$e)
    };
    (str_out, $e:expr) => {
        Place::Str(&$e)
    };
    ($real:ident, $e:expr) => {
        Place::Real(&$e)
    };
}

macro_rules! place_mut {
    (int_par, $e:expr) => {
        PlaceMut::Integer(&mut $e)
    };
    (bool_out, $e:expr) => {
        PlaceMut::Boolean(&mut $e)
    };
    (str_par, $e:expr) => {
        PlaceMut::Str(&mut $e)
    };
    (str_out, $e:expr) => {
        PlaceMut::Str(&mut $e)
    };
    ($real:ident, $e:expr) => {
        PlaceMut::Real(&mut $e)
    };
}

/// A Real output adds `x * 0` for each of its values: 0 for finite ones, NaN otherwise. A
/// family's values are its whole array, in one pass.
macro_rules! finite {
    (real_out, $acc:ident, $root:ident $(.$p:ident)* [$idx:expr]) => {
        $acc += $root$(.$p)*.iter().map(|x| x * 0.0).sum::<f64>();
    };
    (real_out, $acc:ident, $root:ident $(.$p:ident)*) => {
        $acc += $root$(.$p)* * 0.0;
    };
    ($kind:ident, $($t:tt)*) => {};
}

/// A family's array, by its length.
macro_rules! size {
    ($v:ident, $root:ident $(.$p:ident)* [$idx:expr] $(.$q:ident)*) => {
        $v.push($root$(.$p)*.len());
    };
    ($v:ident, $($t:tt)*) => {};
}

macro_rules! bridge_rows {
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
        impl State {
            /// The value of the variable of this role.
            pub(super) fn place(&self, role: Role) -> Place<'_> {
                let $st = self;
                match role {
                    $( $( Role::$var $(($($a),*))? $({$($fname: $fb),*})? =>
                        place!($kind, $root $(.$p)* $([$idx] $(.$q)*)?), )* )*
                }
            }

            /// Where the variable of this role is set (outputs too: the bridge refuses
            /// setting them before it gets here).
            pub(super) fn place_mut(&mut self, role: Role) -> PlaceMut<'_> {
                let $st = self;
                match role {
                    $( $( Role::$var $(($($a),*))? $({$($fname: $fb),*})? =>
                        place_mut!($kind, $root $(.$p)* $([$idx] $(.$q)*)?), )* )*
                }
            }

            /// Whether every Real output is finite: a fast pass over the arrays (the
            /// caller names the variable only when one is not).
            pub(super) fn outputs_finite(&self) -> bool {
                let $st = self;
                let mut acc = 0.0;
                $( $( finite!($kind, acc, $root $(.$p)* $([$idx])?); )* )*
                acc == 0.0
            }

            /// The length of every array a family of variables indexes, in table order.
            #[allow(clippy::vec_init_then_push)] // one push a row, from the table
            pub(super) fn sizes(&self) -> Vec<usize> {
                let $st = self;
                let mut v = Vec::new();
                $( $( size!(v, $root $(.$p)* $([$idx] $(.$q)*)?); )* )*
                v
            }
        }
    };
}

super::interface::for_each_variable!(bridge_rows);
