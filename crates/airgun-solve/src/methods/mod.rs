//! The workspace's own methods, each a [`crate::Stepper`] with its settings
//! and an entry point that runs it in [`crate::integrate`].

pub(crate) mod euler;
pub(crate) mod modal;
pub(crate) mod ndf;
pub(crate) mod one_step;
pub(crate) mod partitioned;
pub(crate) mod switching;
