//! `wetgran network` (in progress).
