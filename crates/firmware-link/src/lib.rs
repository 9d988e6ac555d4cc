//! Wire protocol between the host and a microcontroller running the `wtdr-core` controller.
#![cfg_attr(not(feature = "host"), no_std)]
