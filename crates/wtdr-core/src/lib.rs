//! `wtdr-core`: the no_std control core of WTDR.
#![no_std]
pub mod brake;
pub mod kinematics;
