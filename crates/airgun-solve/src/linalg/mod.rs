//! The linear algebra of the Newton matrices, on plain slices: banded and
//! dense LU ([`banded`]), the banded-plus-border factorisation of a spring
//! coupled to a few other states ([`bordered_factor`]), the same after the
//! elimination of two-entry rows ([`reduced`]), and the approximate matrix
//! that leaves a non-stiff block's couplings out ([`partial`]), and the dense
//! LU that splits off the unknowns no equation reads ([`passive`]).

pub(crate) mod banded;
pub(crate) mod bordered_factor;
pub(crate) mod partial;
pub(crate) mod passive;
pub(crate) mod reduced;
